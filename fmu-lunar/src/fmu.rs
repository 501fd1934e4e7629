//! The FMU adapter: the LunarSimulator variable table (declared once) and
//! `impl fmi2::Model for LunarSimulator`. Physics lives in the other modules.

use fmi2::{
    variables, Causality, DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable,
};
use serde::{Deserialize, Serialize};

use crate::drive::drive_frequency;
use crate::params::{AttitudeSystem, LunarParams, Servo, Simulator, Vehicle};
use crate::simulator::{Inputs, Lunar, Outputs, Plant};

const P: LunarParams = LunarParams::DEFAULT;

variables! {
    /// LunarSimulator variables; the discriminant is the value reference.
    pub enum Var {
        // ---- inputs
        Delta = Variable::input("delta", 0.0)
            .describe("Pilot control: commanded attitude rate in rad/s (vehicle 1) or control acceleration in rad/s2 (vehicle 2)"),
        DisturbanceForce = Variable::input("disturbance_force", 0.0)
            .describe("External horizontal force on the vehicle (the thrust pulses of Figs 4, 5, 7)")
            .unit_display("N", "lbf"),
        BridgeAccelerationCommand = Variable::input("bridge_acceleration_command", 0.0)
            .describe("Open-loop bridge acceleration command, integrated into the stroker (Fig. 9)")
            .unit_display("m/s2", "ft/s2"),
        // ---- outputs
        X = Variable::output("x").describe("Vehicle position xV = xB + l*phi (free flight: from eq 11)").unit_display("m", "ft"),
        Velocity = Variable::output("velocity").describe("Vehicle velocity xV'").unit_display("m/s", "ft/s"),
        Theta = Variable::output("theta").describe("Pitch attitude theta").unit_display("rad", "deg"),
        ThetaRate = Variable::output("theta_rate").describe("Pitch rate theta'").unit("rad/s"),
        XBridge = Variable::output("x_bridge").describe("Bridge position xB (0 in free flight)").unit_display("m", "ft"),
        BridgeVelocity = Variable::output("bridge_velocity").describe("Bridge velocity xB'").unit_display("m/s", "ft/s"),
        CableAngle = Variable::output("cable_angle")
            .describe("Cable angle as the bridge's sensor measures it, phi + sum k_i h_i (the drive's input)")
            .unit_display("rad", "deg"),
        PendulumAngle = Variable::output("pendulum_angle").describe("True pendulum angle phi").unit_display("rad", "deg"),
        CableMode1 = Variable::output("cable_mode_1").describe("Modal amplitude h1 of the first cable mode (0 if not modelled)").unit_display("m", "ft"),
        CableMode2 = Variable::output("cable_mode_2").describe("Modal amplitude h2 of the second cable mode (0 if not modelled)").unit_display("m", "ft"),
        DriveForce = Variable::output("drive_force").describe("Hydraulic drive force on the bridge").unit_display("N", "lbf"),
        Stroker = Variable::output("stroker")
            .describe("Pump stroker displacement, in steady bridge speed (eq 7: the command; Appendix A: the lagged, limited position)")
            .unit_display("m/s", "ft/s"),
        // ---- calculated parameters
        StrokerGain = Variable::calculated_parameter("stroker_gain")
            .describe("Stroker per rad of cable angle, a = 2*pendulum_damping*pendulum_frequency*l (bridge acceleration ~ phi')")
            .unit_display("m/s", "ft/s").tunable_(),
        StrokerIntegralGain = Variable::calculated_parameter("stroker_integral_gain")
            .describe("Stroker rate per rad of cable angle, b = pendulum_frequency^2*l - T/mV (bridge acceleration ~ phi)")
            .unit_display("m/s2", "ft/s2").tunable_(),
        KPhi = Variable::calculated_parameter("k_phi")
            .describe("Eq (4) force gain per rad equivalent to the ideal drive, mB*b - T").unit_display("N", "lbf").tunable_(),
        KPhiRate = Variable::calculated_parameter("k_phi_rate")
            .describe("Eq (4) damping gain per rad/s equivalent to the ideal drive, mB*a").unit_display("N.s", "lbf.s").tunable_(),
        DriveFrequency = Variable::calculated_parameter("drive_frequency")
            .describe("Eq (7) drive natural frequency Dm*sqrt(beta/(V*JL))").unit("rad/s"),
        CableFrequency1 = Variable::calculated_parameter("cable_frequency_1")
            .describe("First cable mode k1*a from (B3) (0 if not modelled)").unit("rad/s"),
        CableFrequency2 = Variable::calculated_parameter("cable_frequency_2")
            .describe("Second cable mode k2*a from (B3) (0 if not modelled)").unit("rad/s"),
        // ---- structure
        Vehicle_ = Variable::integer_parameter("vehicle", 1)
            .describe("1 = lunar vehicle (eq 8/jets, eq 11), 2 = single-axis task of Fig. 12 (theta/delta = 2/s^2)").range(1.0, 2.0),
        AttitudeSystem_ = Variable::integer_parameter("attitude_system", 1)
            .describe("Vehicle 1: 1 = proportional rate command (eq 8), 2 = on-off jets (8 deg/s2, 30 deg/s)").range(1.0, 2.0),
        Simulator_ = Variable::integer_parameter("simulator", 1)
            .describe("0 = free flight (no facility), 1 = bridge with the linear drive (eq 7), 2 = nonlinear hydraulics (Appendix A)")
            .range(0.0, 2.0),
        CableModes = Variable::integer_parameter("cable_modes", 0)
            .describe("Cable vibration modes modelled (Appendix B); 0 = massless cable, eqs (4)-(5)").range(0.0, 2.0),
        PendulumFrequency = Variable::tunable("pendulum_frequency", P.pendulum_frequency)
            .describe("Bridge-drive design pendulum frequency (the stroker gains follow by the ideal velocity-source rule)")
            .unit("rad/s").range(1.0e-3, 100.0),
        PendulumDamping = Variable::tunable("pendulum_damping", P.pendulum_damping)
            .describe("Bridge-drive design damping ratio").range(0.0, 10.0),
        CableLength = Variable::parameter("cable_length", P.cable_length)
            .describe("Cable (pendulum) length l, bridge to whiffletree").unit_display("m", "ft").range(1.0, 1.0e3),
        VehicleMass = Variable::parameter("vehicle_mass", P.vehicle_mass)
            .describe("Vehicle mass mV (default from T = (5/6) mV g = 8340 lb)").unit_display("kg", "slug").range(1.0, 1.0e6),
        BridgeMass = Variable::parameter("bridge_mass", P.bridge_mass)
            .describe("Bridge mass mB (not in the report: 2 mV)").unit_display("kg", "slug").range(1.0, 1.0e7),
        CableSupport = Variable::parameter("cable_support", P.cable_support)
            .describe("Fraction of the vehicle weight the cable carries (tension T = support*mV*g)").range(1.0e-3, 1.0),
        CableDensity = Variable::parameter("cable_density", P.cable_density)
            .describe("Cable mass per length w'/g (w' = 0.8 lb/ft)").unit_display("kg/m", "lbm/ft").range(0.0, 1.0e3),
        WhiffletreeMass = Variable::parameter("whiffletree_mass", P.whiffletree_mass)
            .describe("Whiffletree mass m_w").unit_display("kg", "slug").range(0.0, 1.0e5),
        WhiffletreeLink = Variable::parameter("whiffletree_link", P.whiffletree_link)
            .describe("Link d from the whiffletree to the vehicle").unit_display("m", "ft").range(1.0e-3, 1.0e2),
        CableDamping = Variable::parameter("cable_damping", P.cable_damping)
            .describe("Damping ratio of each cable mode ((B6) has none; not in the report)").range(0.0, 1.0),
        ServoOrder = Variable::integer_parameter("servo_order", 0)
            .describe("Vehicle 2 servo: 0 none, 1 = tau_f/(s+tau_f), 2 = wf^2/(s^2+2*0.7*wf*s+wf^2)").range(0.0, 2.0),
        ServoFrequency = Variable::parameter("servo_frequency", P.servo_frequency)
            .describe("Servo breakpoint tau_f or wf").unit("rad/s").range(1.0e-2, 1.0e3),
        JetAcceleration = Variable::parameter("jet_acceleration", P.jet_acceleration)
            .describe("On-off jets: angular acceleration (8 deg/s2)").unit("rad/s2").range(0.0, 10.0),
        JetMaxRate = Variable::parameter("jet_max_rate", P.jet_max_rate)
            .describe("On-off jets: maximum angular rate (30 deg/s)").unit("rad/s").range(0.0, 10.0),
        JetDeadband = Variable::parameter("jet_deadband", P.jet_deadband)
            .describe("On-off jets: rate-error deadband (not in the report)").unit("rad/s").range(0.0, 1.0),
        DriveDamping = Variable::parameter("drive_damping", P.drive_damping)
            .describe("Eq (7) drive damping ratio; sets the leakage coefficient KL (not in the report)").range(0.0, 10.0),
        StrokerTimeConstant = Variable::parameter("stroker_time_constant", P.stroker_time_constant)
            .describe("Appendix A stroker lag (not in the report)").unit_display("s", "ms").range(1.0e-4, 10.0),
        StrokerLimit = Variable::parameter("stroker_limit", P.stroker_limit)
            .describe("Appendix A stroker displacement limit, in steady bridge speed (not in the report)")
            .unit_display("m/s", "ft/s").range(1.0e-3, 1.0e3),
        ReliefPressure = Variable::parameter("relief_pressure", P.relief_pressure)
            .describe("Appendix A relief-valve cracking pressure (not in the report)").unit_display("Pa", "psi").range(1.0e4, 1.0e9),
        InternalStep = Variable::parameter("internal_step", P.internal_step)
            .describe("Fixed RK4 step").unit_display("s", "ms").range(1.0e-6, 0.1),
        ThetaStart = Variable::parameter("theta_start", P.theta_start)
            .describe("Initial pitch attitude").unit_display("rad", "deg").range(-1.5, 1.5),
    }
}

/// The LunarSimulator co-simulation model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LunarSimulator {
    lunar: Lunar,
}

/// Builds the parameters from the values (no range checks).
fn params_from_values(v: &Values) -> Result<LunarParams, String> {
    let vehicle = match v.integer(Var::Vehicle_) {
        1 => Vehicle::Lunar,
        2 => Vehicle::SingleAxis,
        x => return Err(format!("vehicle = {x} is out of range; allowed {{1, 2}}")),
    };
    let attitude_system = match v.integer(Var::AttitudeSystem_) {
        1 => AttitudeSystem::RateCommand,
        2 => AttitudeSystem::OnOffJets,
        x => {
            return Err(format!(
                "attitude_system = {x} is out of range; allowed {{1, 2}}"
            ))
        }
    };
    let simulator = match v.integer(Var::Simulator_) {
        0 => Simulator::FreeFlight,
        1 => Simulator::LinearDrive,
        2 => Simulator::NonlinearDrive,
        x => {
            return Err(format!(
                "simulator = {x} is out of range; allowed {{0, 1, 2}}"
            ))
        }
    };
    let servo = match v.integer(Var::ServoOrder) {
        0 => Servo::None,
        1 => Servo::FirstOrder,
        2 => Servo::SecondOrder,
        x => {
            return Err(format!(
                "servo_order = {x} is out of range; allowed {{0, 1, 2}}"
            ))
        }
    };
    let cable_modes = match v.integer(Var::CableModes) {
        x @ 0..=2 => x as usize,
        x => {
            return Err(format!(
                "cable_modes = {x} is out of range; allowed {{0, 1, 2}}"
            ))
        }
    };
    Ok(LunarParams {
        vehicle,
        attitude_system,
        simulator,
        cable_modes,
        pendulum_frequency: v.real(Var::PendulumFrequency),
        pendulum_damping: v.real(Var::PendulumDamping),
        cable_length: v.real(Var::CableLength),
        vehicle_mass: v.real(Var::VehicleMass),
        bridge_mass: v.real(Var::BridgeMass),
        cable_support: v.real(Var::CableSupport),
        cable_density: v.real(Var::CableDensity),
        whiffletree_mass: v.real(Var::WhiffletreeMass),
        whiffletree_link: v.real(Var::WhiffletreeLink),
        cable_damping: v.real(Var::CableDamping),
        servo,
        servo_frequency: v.real(Var::ServoFrequency),
        jet_acceleration: v.real(Var::JetAcceleration),
        jet_max_rate: v.real(Var::JetMaxRate),
        jet_deadband: v.real(Var::JetDeadband),
        drive_damping: v.real(Var::DriveDamping),
        stroker_time_constant: v.real(Var::StrokerTimeConstant),
        stroker_limit: v.real(Var::StrokerLimit),
        relief_pressure: v.real(Var::ReliefPressure),
        internal_step: v.real(Var::InternalStep),
        theta_start: v.real(Var::ThetaStart),
    })
}

/// Checks the current values of `vars` against their declared ranges.
fn check_declared(v: &Values, vars: impl IntoIterator<Item = Var>) -> Result<(), String> {
    v.check_declared(Var::VARIABLES, vars)
}

const INPUTS: [Var; 3] = [
    Var::Delta,
    Var::DisturbanceForce,
    Var::BridgeAccelerationCommand,
];

fn inputs(v: &Values) -> Inputs {
    Inputs {
        delta: v.real(Var::Delta),
        disturbance_force: v.real(Var::DisturbanceForce),
        bridge_acceleration_command: v.real(Var::BridgeAccelerationCommand),
    }
}

fn write_outputs(v: &mut Values, o: &Outputs) {
    v.set_real(Var::X, o.x);
    v.set_real(Var::Velocity, o.velocity);
    v.set_real(Var::Theta, o.theta);
    v.set_real(Var::ThetaRate, o.theta_rate);
    v.set_real(Var::XBridge, o.x_bridge);
    v.set_real(Var::BridgeVelocity, o.bridge_velocity);
    v.set_real(Var::CableAngle, o.cable_angle);
    v.set_real(Var::PendulumAngle, o.pendulum_angle);
    v.set_real(Var::CableMode1, o.cable_mode_1);
    v.set_real(Var::CableMode2, o.cable_mode_2);
    v.set_real(Var::DriveForce, o.drive_force);
    v.set_real(Var::Stroker, o.stroker);
}

fn write_gains(v: &mut Values, p: &LunarParams) {
    let g = p.drive_gains();
    let (k_phi, k_phi_rate) = p.force_gains();
    v.set_real(Var::StrokerGain, g.a);
    v.set_real(Var::StrokerIntegralGain, g.b);
    v.set_real(Var::KPhi, k_phi);
    v.set_real(Var::KPhiRate, k_phi_rate);
}

impl LunarSimulator {
    /// The physics state (for inspection in tests and tools).
    pub fn lunar(&self) -> &Lunar {
        &self.lunar
    }
}

impl Model for LunarSimulator {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "LunarSimulator",
        description: "Lunar-landing simulator of NASA (Adams & Goode, 1969): vehicle hanging on a 200-ft cable \
                      (5/6 weight support) under a bridge driven by an electrohydraulic drive from the measured \
                      cable angle, with the cable's vibration modes; or the vehicle in free flight",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 30.0, step_size: 1e-2 },
    };

    fn new(values: &Values) -> Self {
        let params = params_from_values(values).unwrap_or(LunarParams::DEFAULT);
        LunarSimulator {
            lunar: Lunar::new(Plant::new(params), 0.0),
        }
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), ModelError> {
        let params_vars = Var::ALL
            .iter()
            .copied()
            .filter(|v| v.def().causality == Causality::Parameter);
        check_declared(values, params_vars).map_err(ModelError::error)?;
        let params = params_from_values(values).map_err(ModelError::error)?;
        params.validate().map_err(ModelError::error)?;
        check_declared(values, INPUTS).map_err(ModelError::error)?;
        let plant = Plant::new(params);
        plant.check_step().map_err(ModelError::error)?;
        let omega = |i: usize| {
            plant
                .facility
                .as_ref()
                .and_then(|f| f.modes.omega.get(i).copied())
                .unwrap_or(0.0)
        };
        values.set_real(Var::DriveFrequency, drive_frequency());
        values.set_real(Var::CableFrequency1, omega(0));
        values.set_real(Var::CableFrequency2, omega(1));
        write_gains(values, &params);
        self.lunar = Lunar::new(plant, start_time);
        write_outputs(values, &self.lunar.outputs(&inputs(values)));
        Ok(())
    }

    fn warnings(&self) -> Vec<String> {
        crate::linear::unstable_modes(&self.lunar.plant)
            .iter()
            .map(|l| {
                format!(
                    "the facility is unstable on its own (no pilot): a mode at {:.2} rad/s \
                     grows at {:.3} 1/s (damping ratio {:.3}); see fmu-lunar's README on \
                     the cable modes and the stroker lag",
                    l.im,
                    l.re,
                    -l.re / l.norm()
                )
            })
            .collect()
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64) -> Result<(), ModelError> {
        let (w, z) = (
            values.real(Var::PendulumFrequency),
            values.real(Var::PendulumDamping),
        );
        let plant = &mut self.lunar.plant;
        if (w, z)
            != (
                plant.params.pendulum_frequency,
                plant.params.pendulum_damping,
            )
        {
            // A rejected value leaves the model as it was.
            let mut tuned = plant.clone();
            tuned.params.pendulum_frequency = w;
            tuned.params.pendulum_damping = z;
            tuned.params.validate().map_err(ModelError::error)?;
            tuned.gains = tuned.params.drive_gains();
            tuned.check_step().map_err(ModelError::error)?;
            *plant = tuned;
            let params = plant.params;
            write_gains(values, &params);
        }
        let u = inputs(values);
        self.lunar.advance(&u, h);
        write_outputs(values, &self.lunar.outputs(&u));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::Variability;

    /// The parameters `do_step` reads at every step.
    const TUNABLES: [Var; 2] = [Var::PendulumFrequency, Var::PendulumDamping];

    #[test]
    fn table_is_consistent() {
        for i in 0..Var::VARIABLES.len() {
            assert_eq!(Var::ALL[i].vr() as usize, i);
        }
        fmi2::variables::check_table(Var::VARIABLES).unwrap_or_else(|e| panic!("{e}"));
        for t in TUNABLES {
            assert_eq!(
                t.def().variability,
                Variability::Tunable,
                "{}",
                t.def().name
            );
        }
        assert!(fmi2::xml::model_description(&LunarSimulator::INFO).is_ok());
    }

    /// A change to the start values.
    type Setter = Box<dyn Fn(&mut Values)>;

    fn initialized(set: impl Fn(&mut Values)) -> Result<LunarSimulator, ModelError> {
        let mut v = Values::from_table(Var::VARIABLES);
        set(&mut v);
        let mut m = LunarSimulator::new(&v);
        m.initialize(&mut v, 0.0).map(|_| m)
    }

    #[test]
    fn a_facility_unstable_on_its_own_is_warned_about() {
        let default = initialized(|_| {}).expect("defaults initialize");
        assert!(default.warnings().is_empty(), "{:?}", default.warnings());
        let cable = initialized(|v| v.set_integer(Var::CableModes, 2)).expect("initializes");
        let w = cable.warnings();
        println!("{w:?}");
        assert!(
            w.len() == 1 && w[0].contains("unstable on its own"),
            "{w:?}"
        );
    }

    #[test]
    fn bad_parameters_are_named_in_the_error() {
        let cases: [(&str, Setter); 4] = [
            ("vehicle", Box::new(|v| v.set_integer(Var::Vehicle_, 3))),
            (
                "simulator",
                Box::new(|v| v.set_integer(Var::Simulator_, -1)),
            ),
            (
                "bridge_mass",
                Box::new(|v| v.set_real(Var::BridgeMass, f64::NAN)),
            ),
            (
                "internal_step",
                Box::new(|v| {
                    v.set_integer(Var::Vehicle_, 2);
                    v.set_integer(Var::ServoOrder, 2);
                    v.set_real(Var::InternalStep, 0.05);
                }),
            ),
        ];
        for (name, set) in cases {
            let e = initialized(set)
                .err()
                .map(|e| e.message)
                .unwrap_or_default();
            println!("{name}: {e}");
            assert!(e.starts_with(name), "{name}: {e}");
        }
        assert!(initialized(|_| {}).is_ok());
    }

    #[test]
    fn every_structure_initializes_with_the_default_step() {
        for sim in 0..=2 {
            for modes in 0..=2 {
                for (vehicle, attitude, servo) in [(1, 1, 0), (1, 2, 0), (2, 1, 1), (2, 1, 2)] {
                    let r = initialized(|v| {
                        v.set_integer(Var::Simulator_, sim);
                        v.set_integer(Var::CableModes, modes);
                        v.set_integer(Var::Vehicle_, vehicle);
                        v.set_integer(Var::AttitudeSystem_, attitude);
                        v.set_integer(Var::ServoOrder, servo);
                    });
                    assert!(
                        r.is_ok(),
                        "{sim} {modes} {vehicle} {attitude} {servo}: {:?}",
                        r.err()
                    );
                }
            }
        }
    }

    #[test]
    fn tuning_the_design_point_updates_the_gains() {
        let mut v = Values::from_table(Var::VARIABLES);
        let mut m = LunarSimulator::new(&v);
        m.initialize(&mut v, 0.0).expect("defaults initialize");
        let a = v.real(Var::StrokerGain);
        v.set_real(Var::PendulumDamping, 0.25);
        m.do_step(&mut v, 0.0, 0.01).expect("step");
        assert_eq!(v.real(Var::StrokerGain), 0.5 * a);
        assert_eq!(m.lunar().plant.gains.a, 0.5 * a);
    }

    #[test]
    fn defaults_in_the_table_are_the_parameter_defaults() {
        let v = Values::from_table(Var::VARIABLES);
        assert_eq!(params_from_values(&v), Ok(LunarParams::DEFAULT));
    }
}
