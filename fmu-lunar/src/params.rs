//! LunarSimulator parameters and their defaults (NASA 1969, Adams & Goode:
//! simulator facts, eqs (7)-(12), the eq (7) drive constants, the Appendix B
//! cable data; REFERENCE B1-B6). The drive gains follow from
//! `pendulum_frequency` and `pendulum_damping` by the ideal velocity-source
//! relation of REFERENCE B1 ([`LunarParams::drive_gains`]).
//!
//! Everything is SI. The defaults are computed here, once, with `const`
//! arithmetic from the report's numbers in its own units (ft, lb, slug,
//! in, psi, deg). Values the report does not print are marked "not
//! printed" with the reason for the choice (README, "Values not in the report").

use fmi2::units::{FT, LBF, SLUG};
use serde::{Deserialize, Serialize};

const DEG: f64 = std::f64::consts::PI / 180.0;
/// 1 in, m.
pub const IN: f64 = 0.0254;
/// 1 psi, Pa.
pub const PSI: f64 = LBF / (IN * IN);

/// The report's gravity, 32.2 ft/s² (symbol list), m/s².
pub const G: f64 = 32.2 * FT;
/// The vehicle's lift thrust is 1/6 of its weight (eq 11: xV'' = (1/6) g sin θ).
pub const THRUST_FRACTION: f64 = 1.0 / 6.0;
/// Fraction of the vehicle weight the cable carries: 5/6 (simulator facts).
pub const CABLE_SUPPORT_DEFAULT: f64 = 5.0 / 6.0;
/// Cable tension T = (5/6) mV g = 8340 lb (Appendix B data), N.
pub const CABLE_TENSION_PRINTED: f64 = 8340.0 * LBF;
/// Vehicle mass from T = (5/6) mV g: 310.8 slug = 4535.9 kg.
pub const VEHICLE_MASS_DEFAULT: f64 = CABLE_TENSION_PRINTED / (CABLE_SUPPORT_DEFAULT * G);
/// Cable length l = l' = 200 ft (Appendix B), m.
pub const CABLE_LENGTH_DEFAULT: f64 = 200.0 * FT;
/// Whiffletree mass m_w = 6.2 slug (Appendix B), kg.
pub const WHIFFLETREE_MASS_DEFAULT: f64 = 6.2 * SLUG;
/// Link from the whiffletree to the vehicle, d = 6 ft (Appendix B), m.
pub const WHIFFLETREE_LINK_DEFAULT: f64 = 6.0 * FT;
/// Cable mass per length w'/g, w' = 0.8 lb/ft with the report's g (Appendix B), kg/m.
pub const CABLE_DENSITY_DEFAULT: f64 = 0.8 * LBF / FT / G;

/// Eq (8): θ/δ = 0.5/(s(s + 0.5)), the rate-command bandwidth (1/2.0 s), 1/s.
pub const RATE_COMMAND_BANDWIDTH: f64 = 0.5;
/// Vehicle 2 (Fig. 12): θ/δ = 2/s², the control-acceleration gain.
pub const SINGLE_AXIS_GAIN: f64 = 2.0;
/// Damping ratio of the second-order servo of Fig. 12(a).
pub const SERVO_DAMPING: f64 = 0.7;
/// On-off jets: angular acceleration 8°/s² (flight tests), rad/s².
pub const JET_ACCELERATION_DEFAULT: f64 = 8.0 * DEG;
/// On-off jets: maximum angular rate 30°/s (flight tests), rad/s.
pub const JET_MAX_RATE_DEFAULT: f64 = 30.0 * DEG;
/// On-off jets: rate-error deadband, 0.5°/s (not printed: the smallest band
/// that keeps the relay from firing on every internal step; 1/60 of the
/// 30°/s maximum rate), rad/s.
pub const JET_DEADBAND_DEFAULT: f64 = 0.5 * DEG;

/// Eq (7): motor displacement Dm = 28 in³/rad, m³/rad.
pub const MOTOR_DISPLACEMENT: f64 = 28.0 * IN * IN * IN;
/// Eq (7): bulk modulus β = 1e5 psi, Pa.
pub const BULK_MODULUS: f64 = 1.0e5 * PSI;
/// Eq (7): oil volume under compression V = 600 in³, m³.
pub const OIL_VOLUME: f64 = 600.0 * IN * IN * IN;
/// Eq (7): total load inertia at the motor shaft JL = 3050 in·lb·s², kg·m².
pub const LOAD_INERTIA: f64 = 3050.0 * LBF * IN;

/// Bridge mass, not printed: twice the vehicle mass, so that eq (3)'s
/// free-pivot term raises the pendulum frequency "somewhat" (by √1.5 − 1 =
/// 22 %), kg.
pub const BRIDGE_MASS_DEFAULT: f64 = 2.0 * VEHICLE_MASS_DEFAULT;
/// Drive damping ratio ζh of eq (7), which fixes the unprinted leakage
/// coefficient KL; not printed: 0.2, the value REFERENCE B1 uses for its
/// illustrative drive-mode roots (README).
pub const DRIVE_DAMPING_DEFAULT: f64 = 0.2;
/// Stroker time constant, not printed (Appendix A names it): 0.02 s, a
/// break frequency (50 rad/s) well above the 6.5 rad/s drive and the cable
/// modes, so that the drive's linear design (eq 7) holds.
pub const STROKER_TIME_CONSTANT_DEFAULT: f64 = 0.02;
/// Stroker displacement limit, not printed (Appendix A names it), in the
/// unit of the stroker signal (steady bridge speed): 30 ft/s, above the
/// speeds of the report's 225-ft translations, m/s.
pub const STROKER_LIMIT_DEFAULT: f64 = 30.0 * FT;
/// Relief-valve cracking pressure, not printed: 3000 psi, the usual rating
/// of a 1960s industrial hydraulic system, Pa.
pub const RELIEF_PRESSURE_DEFAULT: f64 = 3000.0 * PSI;
/// Relief-valve override: the valve passes the full pump flow at this
/// fraction above the cracking pressure (not printed).
pub const RELIEF_OVERRIDE: f64 = 0.1;
/// Pump-motor slip at full stroke and the relief pressure, Tm = Km(ωsync −
/// ωp) (Appendix A); not printed: 5 %, a standard induction-motor slip.
pub const PUMP_SLIP_AT_RELIEF: f64 = 0.05;
/// Share of JL that is the hydraulic motor's own inertia Jm (Appendix A);
/// not printed: 10 %. The rest is the bridge reflected through R/n.
pub const MOTOR_INERTIA_SHARE: f64 = 0.1;
/// Tire torsional spring Kt (Appendix A) as the frequency of the motor
/// inertia against the bridge; not printed: 50 rad/s, well above the drive
/// and cable modes so that small signals see the rigid eq (7).
pub const TIRE_FREQUENCY: f64 = 50.0;

/// Damping ratio of the cable modes, not printed ((B6) has no damping
/// term): 2 %, a usual figure for stranded wire rope; with none, every
/// stroker gain destabilizes the first mode a little, where the report
/// finds only a too-high gain does (README).
pub const CABLE_DAMPING_DEFAULT: f64 = 0.02;
/// Bridge-drive design point (Fig. 5, well damped): 1.57 rad/s.
pub const PENDULUM_FREQUENCY_DEFAULT: f64 = 1.57;
/// Bridge-drive design damping ratio (not printed: "well damped").
pub const PENDULUM_DAMPING_DEFAULT: f64 = 0.5;
/// Servo breakpoint of Fig. 12(a), default 100 rad/s.
pub const SERVO_FREQUENCY_DEFAULT: f64 = 100.0;
/// Fixed internal step of the integrator, s.
pub const INTERNAL_STEP_DEFAULT: f64 = 1.0e-3;

/// The vehicle model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Vehicle {
    /// The lunar vehicle: attitude eq (8) or the on-off jets, translation eq (11).
    Lunar,
    /// The single-axis task of Fig. 12: θ/δ = 2/s² (with the servo).
    SingleAxis,
}

/// The lunar vehicle's attitude control system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AttitudeSystem {
    /// Proportional rate command, eq (8), as in the analysis.
    RateCommand,
    /// The simulator's on-off jets with rate feedback (8°/s², 30°/s).
    OnOffJets,
}

/// What carries the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Simulator {
    /// Free flight, no facility: the reference the report compares against.
    FreeFlight,
    /// The bridge with the linear drive of eq (7).
    LinearDrive,
    /// The bridge with the nonlinear hydraulics of Appendix A.
    NonlinearDrive,
}

/// The servo inserted ahead of the single-axis vehicle (Fig. 12(a)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Servo {
    /// None.
    None,
    /// First-order lag τf/(s + τf).
    FirstOrder,
    /// Second-order servo ωf²/(s² + 2·0.7·ωf s + ωf²).
    SecondOrder,
}

/// The stroker gains of the drive mechanization (REFERENCE B1): stroker =
/// `a`·φm + `b`·∫φm dt, in the unit of the stroker signal (steady bridge
/// speed, m/s), so that an ideal velocity source gives bridge acceleration
/// `a`·φm' + `b`·φm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveGains {
    /// Stroker per cable angle (acceleration ∝ φ'), m/s per rad.
    pub a: f64,
    /// Stroker rate per cable angle (acceleration ∝ φ), m/s² per rad.
    pub b: f64,
}

/// All LunarSimulator parameters, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LunarParams {
    pub vehicle: Vehicle,
    pub attitude_system: AttitudeSystem,
    pub simulator: Simulator,
    /// Cable vibration modes modelled: 0, 1 or 2.
    pub cable_modes: usize,
    /// Bridge-drive design pendulum frequency, rad/s.
    pub pendulum_frequency: f64,
    /// Bridge-drive design damping ratio.
    pub pendulum_damping: f64,
    /// Cable (pendulum) length l, m.
    pub cable_length: f64,
    pub vehicle_mass: f64,
    pub bridge_mass: f64,
    /// Fraction of the vehicle weight the cable carries (tension T = support·mV·g).
    pub cable_support: f64,
    /// Cable mass per length w'/g, kg/m.
    pub cable_density: f64,
    pub whiffletree_mass: f64,
    /// Whiffletree-to-vehicle link d, m.
    pub whiffletree_link: f64,
    /// Damping ratio ζc of each cable mode.
    pub cable_damping: f64,
    pub servo: Servo,
    /// Servo breakpoint τf or ωf, rad/s.
    pub servo_frequency: f64,
    pub jet_acceleration: f64,
    pub jet_max_rate: f64,
    pub jet_deadband: f64,
    /// ζh of eq (7) (sets the leakage coefficient KL).
    pub drive_damping: f64,
    pub stroker_time_constant: f64,
    /// Stroker limit, in steady bridge speed, m/s.
    pub stroker_limit: f64,
    pub relief_pressure: f64,
    pub internal_step: f64,
    /// Initial pitch attitude θ(0), rad.
    pub theta_start: f64,
}

impl LunarParams {
    /// The report's simulator (constants above, README).
    pub const DEFAULT: LunarParams = LunarParams {
        vehicle: Vehicle::Lunar,
        attitude_system: AttitudeSystem::RateCommand,
        simulator: Simulator::LinearDrive,
        cable_modes: 0,
        pendulum_frequency: PENDULUM_FREQUENCY_DEFAULT,
        pendulum_damping: PENDULUM_DAMPING_DEFAULT,
        cable_length: CABLE_LENGTH_DEFAULT,
        vehicle_mass: VEHICLE_MASS_DEFAULT,
        bridge_mass: BRIDGE_MASS_DEFAULT,
        cable_support: CABLE_SUPPORT_DEFAULT,
        cable_density: CABLE_DENSITY_DEFAULT,
        whiffletree_mass: WHIFFLETREE_MASS_DEFAULT,
        whiffletree_link: WHIFFLETREE_LINK_DEFAULT,
        cable_damping: CABLE_DAMPING_DEFAULT,
        servo: Servo::None,
        servo_frequency: SERVO_FREQUENCY_DEFAULT,
        jet_acceleration: JET_ACCELERATION_DEFAULT,
        jet_max_rate: JET_MAX_RATE_DEFAULT,
        jet_deadband: JET_DEADBAND_DEFAULT,
        drive_damping: DRIVE_DAMPING_DEFAULT,
        stroker_time_constant: STROKER_TIME_CONSTANT_DEFAULT,
        stroker_limit: STROKER_LIMIT_DEFAULT,
        relief_pressure: RELIEF_PRESSURE_DEFAULT,
        internal_step: INTERNAL_STEP_DEFAULT,
        theta_start: 0.0,
    };

    /// Cable tension T = support·mV·g, N: the pendulum's restoring force is
    /// T·φ (README, "Restoring force").
    pub fn cable_tension(&self) -> f64 {
        self.cable_support * self.vehicle_mass * G
    }

    /// T/mV, the pendulum's restoring acceleration per radian, m/s².
    pub fn restoring_acceleration(&self) -> f64 {
        self.cable_support * G
    }

    /// The stroker gains from the design point by the ideal velocity-source
    /// relation (REFERENCE B1): l s² + a s + (T/mV + b) = 0 has ωn =
    /// `pendulum_frequency` and ζ = `pendulum_damping`, so
    /// a = 2ζωn·l and b = ωn²·l − T/mV.
    pub fn drive_gains(&self) -> DriveGains {
        let (w, z, l) = (
            self.pendulum_frequency,
            self.pendulum_damping,
            self.cable_length,
        );
        DriveGains {
            a: 2.0 * z * w * l,
            b: w * w * l - self.restoring_acceleration(),
        }
    }

    /// The eq (4) force gains (Kφ, Kφ') equivalent to the stroker gains: an
    /// ideal velocity source accelerates the bridge by a·φ' + b·φ, which
    /// eqs (4)-(5) give for Kφ = mB·b − T and Kφ' = mB·a (N/rad, N·s/rad).
    pub fn force_gains(&self) -> (f64, f64) {
        let g = self.drive_gains();
        (
            self.bridge_mass * g.b - self.cable_tension(),
            self.bridge_mass * g.a,
        )
    }

    /// Cross-parameter consistency (single-value ranges are in the variable
    /// table). The message names the parameter and its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        positive("cable_length", self.cable_length, "m")?;
        positive("vehicle_mass", self.vehicle_mass, "kg")?;
        positive("bridge_mass", self.bridge_mass, "kg")?;
        positive("cable_support", self.cable_support, "1")?;
        positive("internal_step", self.internal_step, "s")?;
        positive("pendulum_frequency", self.pendulum_frequency, "rad/s")?;
        if self.cable_modes > 2 {
            return Err(format!(
                "cable_modes = {} is out of range; allowed {{0, 1, 2}}",
                self.cable_modes
            ));
        }
        if self.cable_modes > 0 {
            positive("cable_density", self.cable_density, "kg/m")?;
            positive("whiffletree_mass", self.whiffletree_mass, "kg")?;
            positive("whiffletree_link", self.whiffletree_link, "m")?;
        }
        if self.vehicle == Vehicle::SingleAxis && self.servo != Servo::None {
            positive("servo_frequency", self.servo_frequency, "rad/s")?;
        }
        if self.attitude_system == AttitudeSystem::OnOffJets {
            positive("jet_acceleration", self.jet_acceleration, "rad/s2")?;
            positive("jet_max_rate", self.jet_max_rate, "rad/s")?;
        }
        if self.simulator == Simulator::NonlinearDrive {
            positive("stroker_time_constant", self.stroker_time_constant, "s")?;
            positive("stroker_limit", self.stroker_limit, "m/s")?;
            positive("relief_pressure", self.relief_pressure, "Pa")?;
        }
        Ok(())
    }
}

impl Default for LunarParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// `Ok` if `value` is positive and finite, else the range message.
pub fn positive(name: &str, value: f64, unit: &str) -> Result<(), String> {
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
    fn defaults_reproduce_the_printed_data() {
        let p = LunarParams::DEFAULT;
        let mv_slug = p.vehicle_mass / SLUG;
        let t_lb = p.cable_tension() / LBF;
        let wh = MOTOR_DISPLACEMENT * (BULK_MODULUS / (OIL_VOLUME * LOAD_INERTIA)).sqrt();
        println!("vehicle mass {mv_slug:.2} slug, tension {t_lb:.1} lb, omega_h {wh:.5} rad/s");
        println!(
            "SI: Dm {:.1} cm3/rad, beta {:.3e} Pa, V {:.0} cm3, JL {:.1} kg.m2",
            MOTOR_DISPLACEMENT * 1e6,
            BULK_MODULUS,
            OIL_VOLUME * 1e6,
            LOAD_INERTIA
        );
        // Rounding only: these are the printed values converted.
        assert!((mv_slug - 310.8).abs() < 0.05);
        assert!((t_lb - 8340.0).abs() < 1e-9);
        // REFERENCE B2: 6.545 rad/s in the report's units (6.555 from the printed SI values).
        assert!((wh - 6.545).abs() < 0.005, "{wh}");
        // The printed SI values 460 cm3, 6.9e8 Pa, 9850 cm3, 345 m-N-s²,
        // rounded to 2-3 figures (0.5 %).
        for (v, printed) in [
            (MOTOR_DISPLACEMENT * 1e6, 460.0),
            (BULK_MODULUS, 6.9e8),
            (OIL_VOLUME * 1e6, 9850.0),
            (LOAD_INERTIA, 345.0),
        ] {
            assert!((v / printed - 1.0).abs() < 0.005, "{v} vs {printed}");
        }
        assert!(p.validate().is_ok());
    }

    #[test]
    fn ideal_velocity_source_gains_match_reference_b1() {
        // REFERENCE B1 tabulates b = l ωn² − g (the report's mV g restoring
        // force) in ft/s² per rad: 461, 1218, 360, 91.
        for (w, b_ft) in [(1.57, 461.0), (2.5, 1218.0), (1.4, 360.0), (0.785, 91.0)] {
            let p = LunarParams {
                pendulum_frequency: w,
                cable_support: 1.0,
                ..LunarParams::DEFAULT
            };
            let b = p.drive_gains().b / FT;
            println!("{w} rad/s: b = {b:.1} ft/s2/rad (B1: {b_ft})");
            // The table is printed to 3-4 figures.
            assert!((b - b_ft).abs() < 0.6, "{b}");
        }
    }
}
