//! Stand parameters and their report-derived defaults (NAVWEPS Report 8354:
//! specification table and eqs (3), (8), (19)-(23); Appendix B coefficient
//! table, eqs (54)-(55); motor constants of eqs (71)-(73)).
//!
//! Everything is SI. The defaults are computed here, once, with `const`
//! arithmetic from the report's numbers in its own units (ft, lbf, slug).

use fmi2::units::{FT, LBF, SLUG};
use serde::{Deserialize, Serialize};

use crate::disturbance::Waveform;
use crate::mass::{burn_fraction, remaining_propellant};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// 1 lbf/ft in N/m.
const LBF_PER_FT: f64 = LBF / FT;
/// 1 lbf·ft in N·m.
const LBF_FT: f64 = LBF * FT;
/// 1 slug·ft² in kg·m².
const SLUG_FT2: f64 = SLUG * FT * FT;

/// Effective spring constant K = Kf + Kr, 3.72e6 lbf/ft (specification table).
pub const K_DEFAULT: f64 = 3.72e6 * LBF_PER_FT;
/// Undamped natural frequency of the live motor, 10.88 cps.
pub const OMEGA_LIVE: f64 = TWO_PI * 10.88;
/// Undamped natural frequency of the carcass (burnout), 16.88 cps.
pub const OMEGA_BURNOUT: f64 = TWO_PI * 16.88;
/// Live mass K/ωL², eq (3): 796.0 slug = 11,617 kg.
pub const MASS_LIVE_DEFAULT: f64 = K_DEFAULT / (OMEGA_LIVE * OMEGA_LIVE);
/// Burnout mass K/ωB², eq (3): 330.7 slug = 4,826 kg.
pub const MASS_BURNOUT_DEFAULT: f64 = K_DEFAULT / (OMEGA_BURNOUT * OMEGA_BURNOUT);
/// 1-DOF viscous damping C = 2ζωnM = 680 lbf·s/ft (eq (8) after eq (23));
/// ζ = 0.0097 at burnout and 0.0063 live with the default masses.
pub const DAMPING_DEFAULT: f64 = 680.0 * LBF_PER_FT;
/// Force amplitude at the burnout frequency, eq (23): 206 lbf.
pub const F0_BURNOUT: f64 = 206.0 * LBF;
/// Effective unbalance mℓ_eff = F0/ωB² (eqs 19-20): 0.0183 slug·ft.
pub const UNBALANCE_DEFAULT: f64 = F0_BURNOUT / (OMEGA_BURNOUT * OMEGA_BURNOUT);
/// Mag-amp net-control-current to armature-voltage static gain, V/A.
pub const MAGAMP_GAIN_DEFAULT: f64 = 3000.0;
/// Mag-amp lag, A2/(s+10): T = 0.1 s (Appendix C half-load step test).
pub const MAGAMP_TIME_CONSTANT_DEFAULT: f64 = 0.1;
/// Armature resistance Ra, Ω (eq 71).
pub const MOTOR_RESISTANCE_DEFAULT: f64 = 0.86;
/// Motor constant K = 1.68 V·s/rad = 1.68 N·m/A (eqs 71-72).
pub const MOTOR_CONSTANT_DEFAULT: f64 = 1.68;
/// Mechanical time constant the report's loci use, Tm = RaJ/K² = 0.1 s (s+10).
pub const MOTOR_TIME_CONSTANT_DEFAULT: f64 = 0.1;
/// Effective drive inertia chosen so that RaJ/K² = 0.1 s:
/// J = Tm·K²/Ra = 0.3282 kg·m² (0.242 slug·ft²). The printed
/// J = 0.71 slug·ft² (0.9626 kg·m²) would give 0.293 s; see README.
pub const MOTOR_INERTIA_DEFAULT: f64 =
    MOTOR_TIME_CONSTANT_DEFAULT * MOTOR_CONSTANT_DEFAULT * MOTOR_CONSTANT_DEFAULT
        / MOTOR_RESISTANCE_DEFAULT;
/// The printed motor + force-generator inertia, 0.71 slug·ft², in kg·m².
pub const MOTOR_INERTIA_PRINTED: f64 = 0.71 * SLUG_FT2;
/// Eccentric lever arm ℓ = 0.096 ft (eq 26).
pub const UNBALANCE_ARM_DEFAULT: f64 = 0.096 * FT;
/// Electrodynamic shaker frequency lag: 10× faster than the 0.1 s power train.
pub const SHAKER_TIME_CONSTANT_DEFAULT: f64 = 0.01;
/// Jetavator force amplitude, eq (74): 10,000 lbf.
pub const JETAVATOR_AMPLITUDE_DEFAULT: f64 = 10_000.0 * LBF;
/// Steady drive current for the live frequency: ωL·K/gain = 38.28 mA.
pub const DRIVE_CURRENT_LIVE: f64 = OMEGA_LIVE * MOTOR_CONSTANT_DEFAULT / MAGAMP_GAIN_DEFAULT;

/// Which degrees of freedom are simulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dof {
    /// Vertical Z only, eq (4)/(29).
    One,
    /// Vertical Z and pitch ψ, eqs (47)-(50), (54)-(55).
    Two,
}

/// Which force generator drives the stand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Actuator {
    /// 1963 power train: mag-amp → DC motor → eccentric weights.
    PowerTrain,
    /// Electrodynamic shaker with a fast first-order frequency response.
    Shaker,
}

/// Remaining propellant fraction at 10 %, 20 %, …, 90 % of `t_burn` of the
/// shipped progressive grain: burn rate rising linearly from 0.5 to 1.5
/// times the mean, r(τ) = 1 − τ/2 − τ²/2.
pub const BURN_TABLE_PROGRESSIVE: [f64; 9] =
    [0.945, 0.88, 0.805, 0.72, 0.625, 0.52, 0.405, 0.28, 0.145];
/// The shipped regressive grain: burn rate falling linearly from 1.5 to 0.5
/// times the mean, r(τ) = 1 − 3τ/2 + τ²/2.
pub const BURN_TABLE_REGRESSIVE: [f64; 9] =
    [0.855, 0.72, 0.595, 0.48, 0.375, 0.28, 0.195, 0.12, 0.055];
/// The table of the linear profile, r(τ) = 1 − τ (the `burn_table_*` start values).
pub const BURN_TABLE_LINEAR: [f64; 9] = [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1];

/// How the propellant burns over `t_burn` (FMU parameter `burn_profile`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum BurnProfile {
    /// Remaining propellant 1 − τ (τ the burn time fraction), eq (29).
    Linear,
    /// Remaining propellant tabulated at τ = 0.1 … 0.9 (1 at ignition and 0
    /// at burnout implied), monotone cubic (PCHIP) between the points.
    Tabulated([f64; 9]),
}

/// A coefficient that varies linearly in the burned-mass fraction
/// (ignition → burnout, A10 table).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Burning {
    pub live: f64,
    pub burnout: f64,
}

impl Burning {
    pub const fn new(live: f64, burnout: f64) -> Self {
        Burning { live, burnout }
    }
    /// The value at burned-mass fraction `s` ∈ [0, 1].
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        self.live + (self.burnout - self.live) * s
    }
}

/// The Appendix B (A10 table) 2-DOF coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwoDofParams {
    /// Pitch inertia J(t), kg·m².
    pub inertia_pitch: Burning,
    /// Cf + Cr, N·s/m.
    pub cf_plus_cr: Burning,
    /// ℓrCr − ℓfCf, N·s.
    pub lrcr_minus_lfcf: Burning,
    /// ℓrKr − ℓfKf (static coupling), N.
    pub lrkr_minus_lfkf: Burning,
    /// ℓf²Cf + ℓr²Cr, N·m·s/rad.
    pub lf2cf_plus_lr2cr: Burning,
    /// K_θ = ℓf²Kf + ℓr²Kr, constant, N·m/rad.
    pub k_pitch: f64,
}

/// All stand parameters, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StandParams {
    pub dof: Dof,
    pub actuator: Actuator,
    /// K = Kf + Kr, N/m.
    pub k: f64,
    pub mass_live: f64,
    pub mass_burnout: f64,
    pub t_ignition: f64,
    pub t_burn: f64,
    pub burn_profile: BurnProfile,
    /// Irregular burning: fraction of the propellant mass (mass_live −
    /// mass_burnout) expelled as a chunk; 0 = off.
    pub chunk_fraction: f64,
    /// Start of the chunk's expulsion, s.
    pub chunk_time: f64,
    /// Duration of the chunk's expulsion (linear mass ramp), s.
    pub chunk_duration: f64,
    /// Mass step (kg, signed) applied at `t_mass_step`; 0 = off.
    pub mass_step: f64,
    pub t_mass_step: f64,
    /// 1-DOF damping C(t), N·s/m.
    pub damping: Burning,
    pub two_dof: TwoDofParams,
    /// Front sensor (and support) distance ahead of the c.g., m.
    pub l_front: f64,
    /// Rear sensor distance behind the c.g., m.
    pub l_rear: f64,
    /// Jetavator nozzle offset ℓj beyond the rear support, m (arm ℓr + ℓj).
    pub l_jetavator: f64,
    pub magamp_gain: f64,
    pub magamp_time_constant: f64,
    pub motor_resistance: f64,
    pub motor_constant: f64,
    pub motor_inertia: f64,
    pub motor_damping: f64,
    /// Effective unbalance mℓ, kg·m.
    pub unbalance: f64,
    /// Eccentric lever arm ℓ, m.
    pub unbalance_arm: f64,
    pub shaker_force: f64,
    pub shaker_time_constant: f64,
    pub jetavator_waveform: Waveform,
    pub jetavator_amplitude: f64,
    /// Jetavator frequency ω1, rad/s.
    pub jetavator_frequency: f64,
    /// RMS of each displacement sensor's noise as sampled at a
    /// communication step of `noise_reference_step`, m.
    pub noise_std: f64,
    /// The communication step at which `noise_std` is the sampled RMS, s:
    /// the noise density is `noise_std`·√`noise_reference_step`.
    pub noise_reference_step: f64,
    pub noise_seed: i32,
    pub internal_step: f64,
    pub z_start: f64,
    pub pitch_start: f64,
    pub drive_speed_start: f64,
}

impl StandParams {
    /// The report's stand (see the constants above and README.md).
    pub const DEFAULT: StandParams = StandParams {
        dof: Dof::One,
        actuator: Actuator::Shaker,
        k: K_DEFAULT,
        mass_live: MASS_LIVE_DEFAULT,
        mass_burnout: MASS_BURNOUT_DEFAULT,
        t_ignition: 2.0,
        t_burn: 60.0,
        burn_profile: BurnProfile::Linear,
        chunk_fraction: 0.0,
        chunk_time: 32.0,
        chunk_duration: 0.05,
        mass_step: 0.0,
        t_mass_step: 5.0,
        damping: Burning::new(DAMPING_DEFAULT, DAMPING_DEFAULT),
        two_dof: TwoDofParams {
            inertia_pitch: Burning::new(11_590.0 * SLUG_FT2, 7_660.0 * SLUG_FT2),
            cf_plus_cr: Burning::new(500.0 * LBF_PER_FT, 1_125.0 * LBF_PER_FT),
            lrcr_minus_lfcf: Burning::new(-1_500.0 * LBF, 1_500.0 * LBF),
            lrkr_minus_lfkf: Burning::new(7.0e5 * LBF, 14.0e5 * LBF),
            lf2cf_plus_lr2cr: Burning::new(20_000.0 * LBF_FT, 34_780.0 * LBF_FT),
            k_pitch: 5.92e7 * LBF_FT,
        },
        l_front: 4.0 * FT,
        l_rear: 4.0 * FT,
        l_jetavator: 1.0 * FT,
        magamp_gain: MAGAMP_GAIN_DEFAULT,
        magamp_time_constant: MAGAMP_TIME_CONSTANT_DEFAULT,
        motor_resistance: MOTOR_RESISTANCE_DEFAULT,
        motor_constant: MOTOR_CONSTANT_DEFAULT,
        motor_inertia: MOTOR_INERTIA_DEFAULT,
        motor_damping: 0.0,
        unbalance: UNBALANCE_DEFAULT,
        unbalance_arm: UNBALANCE_ARM_DEFAULT,
        shaker_force: F0_BURNOUT,
        shaker_time_constant: SHAKER_TIME_CONSTANT_DEFAULT,
        jetavator_waveform: Waveform::Off,
        jetavator_amplitude: JETAVATOR_AMPLITUDE_DEFAULT,
        jetavator_frequency: TWO_PI,
        noise_std: 0.0,
        noise_reference_step: 1e-3,
        noise_seed: 1,
        internal_step: 1e-3,
        z_start: 0.0,
        pitch_start: 0.0,
        drive_speed_start: OMEGA_LIVE,
    };

    /// Mechanical time constant of the drive, RaJ/K² (s).
    pub fn motor_time_constant(&self) -> f64 {
        self.motor_resistance * self.motor_inertia / (self.motor_constant * self.motor_constant)
    }

    /// Cross-parameter consistency (single-value ranges are in the variable
    /// table). The message names the parameter and its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        positive("K", self.k, "N/m")?;
        positive("mass_live", self.mass_live, "kg")?;
        positive("mass_burnout", self.mass_burnout, "kg")?;
        positive("t_burn", self.t_burn, "s")?;
        positive("internal_step", self.internal_step, "s")?;
        positive("noise_reference_step", self.noise_reference_step, "s")?;
        let lightest = self.mass_live.min(self.mass_burnout);
        if self.mass_step <= -lightest {
            return Err(format!(
                "mass_step = {} makes the mass non-positive; allowed ({}, inf) kg",
                self.mass_step, -lightest
            ));
        }
        if let BurnProfile::Tabulated(table) = &self.burn_profile {
            // Remaining propellant: non-increasing from 1 at ignition to 0 at
            // burnout, so every table point lies in [0, the previous one].
            let mut previous = 1.0;
            for (i, &r) in table.iter().enumerate() {
                if !(0.0..=previous).contains(&r) {
                    return Err(format!(
                        "burn_table_{} = {r} makes the remaining propellant fraction increase or leave [0, 1]; \
                         allowed [0, {previous}] (non-increasing from 1 at ignition)",
                        i + 1
                    ));
                }
                previous = r;
            }
        }
        if self.chunk_fraction != 0.0 {
            self.validate_chunk()?;
        }
        if self.actuator == Actuator::PowerTrain {
            positive("magamp_time_constant", self.magamp_time_constant, "s")?;
            positive("motor_resistance", self.motor_resistance, "Ohm")?;
            positive("motor_constant", self.motor_constant, "V.s/rad")?;
            positive("motor_inertia", self.motor_inertia, "kg.m2")?;
        } else {
            positive("shaker_time_constant", self.shaker_time_constant, "s")?;
        }
        // The step samples the forces and the power train's coupling at
        // t, t + h/2, t + h (RK4 stages): require |λh| <= 2 for the fastest
        // structural mode (ω² <= K/M + K_θ/J bounds both 2-DOF modes) and
        // for the fastest actuator lag.
        let mut w2 = self.k / (lightest + self.mass_step.min(0.0));
        if self.dof == Dof::Two {
            let j = self
                .two_dof
                .inertia_pitch
                .live
                .min(self.two_dof.inertia_pitch.burnout);
            if j > 0.0 {
                w2 += self.two_dof.k_pitch / j;
            }
        }
        let tau = match self.actuator {
            Actuator::PowerTrain => self.magamp_time_constant.min(self.motor_time_constant()),
            Actuator::Shaker => self.shaker_time_constant,
        };
        let h_max = (2.0 / w2.sqrt()).min(2.0 * tau);
        if self.internal_step > h_max {
            return Err(format!(
                "internal_step = {} is too coarse for this stand (fastest mode {:.4} rad/s, fastest lag {} s); \
                 allowed (0, {h_max}] s",
                self.internal_step,
                w2.sqrt(),
                tau
            ));
        }
        if self.dof == Dof::Two {
            let c = &self.two_dof;
            positive("inertia_pitch_live", c.inertia_pitch.live, "kg.m2")?;
            positive("inertia_pitch_burnout", c.inertia_pitch.burnout, "kg.m2")?;
            positive("k_pitch", c.k_pitch, "N.m/rad")?;
            // Stiffness matrix [[K, Kc], [Kc, Kθ]] positive definite. Kc is
            // linear in the burned-mass fraction, which stays in [0, 1], so
            // its extreme values are at the two ends.
            let kc_max = (self.k * c.k_pitch).sqrt();
            for (name, kc) in [
                ("lrkr_minus_lfkf_live", c.lrkr_minus_lfkf.live),
                ("lrkr_minus_lfkf_burnout", c.lrkr_minus_lfkf.burnout),
            ] {
                if kc.abs() >= kc_max {
                    return Err(format!(
                        "{name} = {kc} makes the stiffness matrix indefinite; allowed (-{kc_max}, {kc_max}) N \
                         (|value| < sqrt(K·k_pitch))"
                    ));
                }
            }
            // Damping matrix [[C, Cc], [Cc, Cψ]] positive semidefinite at both ends.
            for (name, cz, cc, cp) in [
                (
                    "lrcr_minus_lfcf_live",
                    c.cf_plus_cr.live,
                    c.lrcr_minus_lfcf.live,
                    c.lf2cf_plus_lr2cr.live,
                ),
                (
                    "lrcr_minus_lfcf_burnout",
                    c.cf_plus_cr.burnout,
                    c.lrcr_minus_lfcf.burnout,
                    c.lf2cf_plus_lr2cr.burnout,
                ),
            ] {
                let cc_max = (cz * cp).sqrt();
                if cc.abs() > cc_max {
                    return Err(format!(
                        "{name} = {cc} makes the damping matrix indefinite (negative damping); \
                         allowed [-{cc_max}, {cc_max}] N.s (|value| <= sqrt((Cf+Cr)·(lf²Cf+lr²Cr)))"
                    ));
                }
            }
        }
        Ok(())
    }
}

impl StandParams {
    /// The chunk (irregular burning) lies inside the burn and takes no more
    /// propellant than remains at its end.
    fn validate_chunk(&self) -> Result<(), String> {
        let f = self.chunk_fraction;
        if !(0.0..1.0).contains(&f) {
            return Err(format!(
                "chunk_fraction = {f} is out of range; allowed [0, 1) (fraction of the propellant mass)"
            ));
        }
        positive("chunk_duration", self.chunk_duration, "s")?;
        let latest = self.t_ignition + self.t_burn - self.chunk_duration;
        if !(self.chunk_time >= self.t_ignition && self.chunk_time <= latest) {
            return Err(format!(
                "chunk_time = {} puts the chunk outside the burn; allowed [{}, {latest}] s \
                 (t_ignition to t_ignition + t_burn - chunk_duration)",
                self.chunk_time, self.t_ignition
            ));
        }
        let end = burn_fraction(
            self.chunk_time + self.chunk_duration,
            self.t_ignition,
            self.t_burn,
        );
        let left = remaining_propellant(&self.burn_profile, end);
        if f > left {
            return Err(format!(
                "chunk_fraction = {f} exceeds the propellant left at the chunk's end; allowed [0, {left}]"
            ));
        }
        Ok(())
    }
}

impl Default for StandParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

fn positive(name: &str, value: f64, unit: &str) -> Result<(), String> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "{name} = {value} is out of range; allowed (0, inf) {unit}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_reproduce_the_specification_table() {
        let p = StandParams::DEFAULT;
        let fl = (p.k / p.mass_live).sqrt() / TWO_PI;
        let fb = (p.k / p.mass_burnout).sqrt() / TWO_PI;
        println!("fn live {fl:.6} Hz, burnout {fb:.6} Hz");
        println!(
            "mass live {:.2} slug, burnout {:.2} slug",
            p.mass_live / SLUG,
            p.mass_burnout / SLUG
        );
        println!("unbalance {:.5} slug.ft", p.unbalance / (SLUG * FT));
        println!(
            "motor time constant {:.4} s (printed J would give {:.4} s)",
            p.motor_time_constant(),
            {
                let mut q = p;
                q.motor_inertia = MOTOR_INERTIA_PRINTED;
                q.motor_time_constant()
            }
        );
        // Rounding only: the masses are defined from these frequencies.
        assert!((fl - 10.88).abs() < 1e-9);
        assert!((fb - 16.88).abs() < 1e-9);
        assert!((p.unbalance / (SLUG * FT) - 0.0183).abs() < 1e-4);
        assert!((p.motor_time_constant() - 0.1).abs() < 1e-12);
        assert!(p.validate().is_ok());
        // ζ at burnout ≈ 0.01 (eq 8 with C = 680 lbf·s/ft).
        let zeta = p.damping.burnout / (2.0 * (p.k * p.mass_burnout).sqrt());
        println!("zeta at burnout {zeta:.5}");
        assert!((zeta - 0.01).abs() < 0.0005);
    }

    #[test]
    fn burn_tables_are_checked_point_by_point() {
        let mut p = StandParams::DEFAULT;
        for table in [
            BURN_TABLE_LINEAR,
            BURN_TABLE_PROGRESSIVE,
            BURN_TABLE_REGRESSIVE,
        ] {
            p.burn_profile = BurnProfile::Tabulated(table);
            assert!(p.validate().is_ok());
        }
        let mut bad = BURN_TABLE_LINEAR;
        bad[8] = -0.1;
        p.burn_profile = BurnProfile::Tabulated(bad);
        let e = p.validate().unwrap_err();
        println!("{e}");
        assert!(e.starts_with("burn_table_9 = -0.1"));
        bad[8] = f64::NAN;
        p.burn_profile = BurnProfile::Tabulated(bad);
        assert!(p.validate().unwrap_err().starts_with("burn_table_9"));
    }
}
