//! The bridge's electrohydraulic drive: a synchronous (induction) motor
//! turns a variable-displacement pump whose stroker sets the flow; the oil
//! drives fixed-displacement motors geared (R/n) to the bridge wheels.
//!
//! Linear, eq (7): xB'/stroker = (C1/Dm)(R/n) / [(JL V/(β Dm²)) s² +
//! (JL KL/Dm²) s + 1], built as its two physical equations so that the
//! cable's reaction on the bridge enters:
//!   (V/β) Pm' = C1·stroker − Dm ωm − KL Pm,   JL ωm' = Dm Pm − (R/n)·F_load.
//! Nonlinear, Appendix A (structure REFERENCE B2):
//!   Qp = Dp ωp with ωp = ωsync − Dp Pm/Km (slip of Tm = Km(ωsync − ωp) = Dp Pm),
//!   Qp = Qm + QL + QRL + Qc, Qm = Dm ωm, QL = KL Pm, Qc = (V/β) Pm',
//!   QRL the relief-valve flow above the cracking pressure,
//!   Dm Pm = Jm θm'' + TL/n, TL = Kt(θm/n − θL), xB' = R θL',
//!   the stroker a first-order lag with a displacement limit.
//!
//! Units: the stroker signal is measured in steady bridge speed (m/s), i.e.
//! C1 = Dm/(R/n) per m/s (C1 is not printed; eq (7)'s static gain is 1).
//! Only r = R/n enters, as translational equivalents: the bridge moves xB,
//! the motor shaft r·θm, the tire spring is Kt/R² between them.

use serde::{Deserialize, Serialize};

use crate::params::{
    LunarParams, BULK_MODULUS, LOAD_INERTIA, MOTOR_DISPLACEMENT, MOTOR_INERTIA_SHARE, OIL_VOLUME,
    PUMP_SLIP_AT_RELIEF, RELIEF_OVERRIDE, TIRE_FREQUENCY,
};

/// Eq (7): ωh = Dm √(β/(V JL)), rad/s.
pub fn drive_frequency() -> f64 {
    MOTOR_DISPLACEMENT * (BULK_MODULUS / (OIL_VOLUME * LOAD_INERTIA)).sqrt()
}

/// Eq (7): KL = 2 ζh Dm √(V/(β JL)), the leakage coefficient for the drive
/// damping ratio ζh, m³/(s·Pa).
pub fn leakage_coefficient(zeta_h: f64) -> f64 {
    2.0 * zeta_h * MOTOR_DISPLACEMENT * (OIL_VOLUME / (BULK_MODULUS * LOAD_INERTIA)).sqrt()
}

/// The drive's constants in translational form.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drive {
    /// Gear r = R/n, m/rad: JL = Jm + mB r².
    pub gear: f64,
    /// Dm/r, the motor's flow per bridge speed and force per pressure, m².
    pub area: f64,
    /// V/β, m³/Pa.
    pub capacitance: f64,
    /// KL, m³/(s·Pa).
    pub leakage: f64,
    /// Jm/r², the motor inertia as a bridge mass, kg.
    pub motor_mass: f64,
    /// Kt/R², the tire spring as a translational stiffness, N/m.
    pub tire_stiffness: f64,
    /// Stroker lag, s.
    pub stroker_time_constant: f64,
    /// Stroker limit, m/s.
    pub stroker_limit: f64,
    /// Relief cracking pressure, Pa.
    pub relief_pressure: f64,
    /// Relief flow per overpressure (full pump flow at the override), m³/(s·Pa).
    pub relief_gain: f64,
}

impl Drive {
    /// The drive of the parameters `p`.
    pub fn new(p: &LunarParams) -> Self {
        let jm = MOTOR_INERTIA_SHARE * LOAD_INERTIA;
        let gear = ((LOAD_INERTIA - jm) / p.bridge_mass).sqrt();
        let area = MOTOR_DISPLACEMENT / gear;
        let motor_mass = jm / (gear * gear);
        let reduced = motor_mass * p.bridge_mass / (motor_mass + p.bridge_mass);
        let max_flow = area * p.stroker_limit;
        Drive {
            gear,
            area,
            capacitance: OIL_VOLUME / BULK_MODULUS,
            leakage: leakage_coefficient(p.drive_damping),
            motor_mass,
            tire_stiffness: TIRE_FREQUENCY * TIRE_FREQUENCY * reduced,
            stroker_time_constant: p.stroker_time_constant,
            stroker_limit: p.stroker_limit,
            relief_pressure: p.relief_pressure,
            relief_gain: max_flow / (RELIEF_OVERRIDE * p.relief_pressure),
        }
    }

    /// Eq (7): the motor force on the (rigidly geared) bridge, Dm Pm/r, N.
    #[inline]
    pub fn force(&self, pressure: f64) -> f64 {
        self.area * pressure
    }

    /// Eq (7): Pm' for the stroker (m/s) and the bridge speed, Pa/s.
    #[inline]
    pub fn pressure_rate_linear(&self, pressure: f64, stroker: f64, bridge_velocity: f64) -> f64 {
        (self.area * (stroker - bridge_velocity) - self.leakage * pressure) / self.capacitance
    }

    /// Appendix A: the pump flow Dp ωp with the motor slip, m³/s.
    #[inline]
    pub fn pump_flow(&self, stroker: f64, pressure: f64) -> f64 {
        let slip = PUMP_SLIP_AT_RELIEF
            * (stroker / self.stroker_limit)
            * (pressure / self.relief_pressure);
        self.area * stroker * (1.0 - slip)
    }

    /// Appendix A: the relief-valve flow QRL, m³/s (zero below the cracking pressure).
    #[inline]
    pub fn relief_flow(&self, pressure: f64) -> f64 {
        let over = pressure.abs() - self.relief_pressure;
        if over > 0.0 {
            self.relief_gain * over * pressure.signum()
        } else {
            0.0
        }
    }

    /// Appendix A: Pm' = (Qp − Qm − QL − QRL)/(V/β), Pa/s.
    #[inline]
    pub fn pressure_rate_nonlinear(&self, pressure: f64, stroker: f64, motor_velocity: f64) -> f64 {
        (self.pump_flow(stroker, pressure)
            - self.area * motor_velocity
            - self.leakage * pressure
            - self.relief_flow(pressure))
            / self.capacitance
    }

    /// Appendix A: the stroker's rate toward the limited command, m/s².
    #[inline]
    pub fn stroker_rate(&self, stroker: f64, command: f64) -> f64 {
        (command.clamp(-self.stroker_limit, self.stroker_limit) - stroker)
            / self.stroker_time_constant
    }

    /// Appendix A: the tire-spring force TL/R on the bridge, N.
    #[inline]
    pub fn tire_force(&self, motor_position: f64, bridge_position: f64) -> f64 {
        self.tire_stiffness * (motor_position - bridge_position)
    }

    /// Appendix A: the motor shaft's acceleration (as r·θm''), m/s².
    #[inline]
    pub fn motor_acceleration(&self, pressure: f64, tire_force: f64) -> f64 {
        (self.area * pressure - tire_force) / self.motor_mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leakage_gives_the_drive_damping() {
        // ζh = (KL/(2Dm)) √(β JL/V), eq (7).
        let kl = leakage_coefficient(0.2);
        let zeta =
            kl / (2.0 * MOTOR_DISPLACEMENT) * (BULK_MODULUS * LOAD_INERTIA / OIL_VOLUME).sqrt();
        println!("KL = {kl:.4e} m3/(s.Pa), zeta_h = {zeta}");
        assert!((zeta - 0.2).abs() < 1e-12);
    }

    #[test]
    fn gear_splits_the_load_inertia() {
        let p = LunarParams::DEFAULT;
        let d = Drive::new(&p);
        let jl = (d.motor_mass + p.bridge_mass) * d.gear * d.gear;
        println!(
            "R/n = {:.4} m/rad, motor mass {:.0} kg, JL {jl:.2} kg.m2",
            d.gear, d.motor_mass
        );
        assert!((jl / LOAD_INERTIA - 1.0).abs() < 1e-12);
        // Relief: zero below the cracking pressure, full pump flow at the override.
        assert_eq!(d.relief_flow(0.99 * d.relief_pressure), 0.0);
        let full = d.relief_flow(-(1.0 + RELIEF_OVERRIDE) * d.relief_pressure);
        assert!((full + d.area * d.stroker_limit).abs() < 1e-9 * d.area * d.stroker_limit);
    }
}
