//! The FMU adapter: the ThrustStand variable table (declared once) and
//! `impl fmi2::Model for ThrustStand`. Physics lives in the other modules.

use fmi2::{
    variables, Causality, DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable,
};
use serde::{Deserialize, Serialize};

use crate::disturbance::Waveform;
use crate::params::{self as d, Actuator, BurnProfile, Burning, Dof, StandParams, TwoDofParams};
use crate::stand::{Inputs, Outputs, Stand};

const P: StandParams = StandParams::DEFAULT;

variables! {
    /// ThrustStand variables; the discriminant is the value reference.
    pub enum Var {
        // ---- inputs
        DriveCurrent = Variable::input("drive_current", d::DRIVE_CURRENT_LIVE)
            .describe("Mag-amp net control current (actuator 1); steady armature voltage = magamp_gain * drive_current")
            .unit_display("A", "mA").range(-10.0, 10.0),
        DriveFrequency = Variable::input("drive_frequency", d::OMEGA_LIVE)
            .describe("Electrodynamic-shaker frequency command (actuator 2)")
            .unit_display("rad/s", "cps").range(0.0, 1.0e4),
        ForceExternal = Variable::input("force_external", 0.0)
            .describe("External vertical force added to the generator force (a probe excitation); included in force")
            .unit_display("N", "lbf"),
        // ---- outputs
        Z = Variable::output("z").describe("Vertical displacement Z of the c.g.").unit_display("m", "ft"),
        ZFront = Variable::output("z_front")
            .describe("Front sensor displacement Z - l_front*pitch (+ noise)").unit_display("m", "ft"),
        ZRear = Variable::output("z_rear")
            .describe("Rear sensor displacement Z + l_rear*pitch (+ noise)").unit_display("m", "ft"),
        ZSensor = Variable::output("z_sensor")
            .describe("Summed sensor signal z_front + z_rear (both with their noise) seen by the comparator")
            .unit_display("m", "ft"),
        Pitch = Variable::output("pitch").describe("Pitch angle psi about the c.g.").unit_display("rad", "deg"),
        Force = Variable::output("force")
            .describe("Measured drive force: generator F0*sin(theta) + force_external (not the jetavator)")
            .unit_display("N", "lbf"),
        ForceSin = Variable::output("force_sin").describe("sin(theta) of the force phase (sine-cosine pot, A)"),
        ForceCos = Variable::output("force_cos").describe("cos(theta), leads the force by 90 deg (reference, B)"),
        DriveSpeed = Variable::output("drive_speed")
            .describe("Force-generator speed theta' (tachometer)").unit_display("rad/s", "cps"),
        Acceleration = Variable::output("acceleration").describe("Vertical acceleration Z''").unit_display("m/s2", "g"),
        Mass = Variable::output("mass").describe("Ground truth vibrating mass M(t)").unit_display("kg", "slug"),
        OmegaN = Variable::output("omega_n").describe("Ground truth sqrt(K/M(t))").unit_display("rad/s", "cps"),
        // ---- calculated parameters
        MotorTimeConstant = Variable::calculated_parameter("motor_time_constant")
            .describe("Drive-motor mechanical time constant Ra*J/K^2").unit("s"),
        DriveCurrentPerSpeed = Variable::calculated_parameter("drive_current_per_speed")
            .describe("Steady no-load drive_current per rad/s of drive speed, motor_constant/magamp_gain")
            .unit("A.s/rad"),
        // ---- structure
        Dof_ = Variable::integer_parameter("dof", 1).describe("1 = vertical only, 2 = vertical + pitch").range(1.0, 2.0),
        Actuator_ = Variable::integer_parameter("actuator", 2)
            .describe("1 = mag-amp + DC motor + eccentric weights (1963), 2 = electrodynamic shaker").range(1.0, 2.0),
        K = Variable::parameter("K", P.k).describe("Spring constant Kf + Kr").unit_display("N/m", "lbf/ft").min(0.0),
        MassLive = Variable::parameter("mass_live", P.mass_live)
            .describe("Vibrating mass before ignition (default K/(2*pi*10.88)^2)").unit_display("kg", "slug").min(0.0),
        MassBurnout = Variable::parameter("mass_burnout", P.mass_burnout)
            .describe("Vibrating mass after burnout (default K/(2*pi*16.88)^2)").unit_display("kg", "slug").min(0.0),
        TIgnition = Variable::parameter("t_ignition", P.t_ignition)
            .describe("Ignition time; coefficients are constant before it").unit("s").range(-1.0e6, 1.0e6),
        TBurn = Variable::parameter("t_burn", P.t_burn).describe("Burning time").unit("s").range(0.0, 1.0e6),
        MassStep = Variable::parameter("mass_step", P.mass_step)
            .describe("Mass step (signed) at t_mass_step; 0 = off (Fig. 30)").unit_display("kg", "slug"),
        TMassStep = Variable::parameter("t_mass_step", P.t_mass_step).describe("Time of the mass step").unit("s"),
        DampingLive = Variable::parameter("damping_live", P.damping.live)
            .describe("1-DOF damping C at ignition").unit_display("N.s/m", "lbf.s/ft").min(0.0),
        DampingBurnout = Variable::parameter("damping_burnout", P.damping.burnout)
            .describe("1-DOF damping C at burnout").unit_display("N.s/m", "lbf.s/ft").min(0.0),
        // ---- 2-DOF (Appendix B)
        InertiaPitchLive = Variable::parameter("inertia_pitch_live", P.two_dof.inertia_pitch.live)
            .describe("2-DOF pitch inertia J at ignition").unit_display("kg.m2", "slug.ft2").min(0.0),
        InertiaPitchBurnout = Variable::parameter("inertia_pitch_burnout", P.two_dof.inertia_pitch.burnout)
            .describe("2-DOF pitch inertia J at burnout").unit_display("kg.m2", "slug.ft2").min(0.0),
        CfPlusCrLive = Variable::parameter("cf_plus_cr_live", P.two_dof.cf_plus_cr.live)
            .describe("2-DOF vertical damping Cf+Cr at ignition").unit_display("N.s/m", "lbf.s/ft").min(0.0),
        CfPlusCrBurnout = Variable::parameter("cf_plus_cr_burnout", P.two_dof.cf_plus_cr.burnout)
            .describe("2-DOF vertical damping Cf+Cr at burnout").unit_display("N.s/m", "lbf.s/ft").min(0.0),
        LrCrMinusLfCfLive = Variable::parameter("lrcr_minus_lfcf_live", P.two_dof.lrcr_minus_lfcf.live)
            .describe("2-DOF damping coupling lr*Cr - lf*Cf at ignition").unit_display("N.s", "lbf.s"),
        LrCrMinusLfCfBurnout = Variable::parameter("lrcr_minus_lfcf_burnout", P.two_dof.lrcr_minus_lfcf.burnout)
            .describe("2-DOF damping coupling lr*Cr - lf*Cf at burnout").unit_display("N.s", "lbf.s"),
        LrKrMinusLfKfLive = Variable::parameter("lrkr_minus_lfkf_live", P.two_dof.lrkr_minus_lfkf.live)
            .describe("2-DOF static coupling lr*Kr - lf*Kf at ignition").unit_display("N", "lbf"),
        LrKrMinusLfKfBurnout = Variable::parameter("lrkr_minus_lfkf_burnout", P.two_dof.lrkr_minus_lfkf.burnout)
            .describe("2-DOF static coupling lr*Kr - lf*Kf at burnout").unit_display("N", "lbf"),
        Lf2CfPlusLr2CrLive = Variable::parameter("lf2cf_plus_lr2cr_live", P.two_dof.lf2cf_plus_lr2cr.live)
            .describe("2-DOF pitch damping lf^2*Cf + lr^2*Cr at ignition").unit_display("N.m.s/rad", "lbf.ft.s/rad").min(0.0),
        Lf2CfPlusLr2CrBurnout = Variable::parameter("lf2cf_plus_lr2cr_burnout", P.two_dof.lf2cf_plus_lr2cr.burnout)
            .describe("2-DOF pitch damping lf^2*Cf + lr^2*Cr at burnout").unit_display("N.m.s/rad", "lbf.ft.s/rad").min(0.0),
        KPitch = Variable::parameter("k_pitch", P.two_dof.k_pitch)
            .describe("2-DOF pitch stiffness lf^2*Kf + lr^2*Kr (constant)").unit_display("N.m/rad", "lbf.ft/rad").min(0.0),
        LFront = Variable::parameter("l_front", P.l_front)
            .describe("Front sensor distance ahead of the c.g.").unit_display("m", "ft").range(0.0, 100.0),
        LRear = Variable::parameter("l_rear", P.l_rear)
            .describe("Rear sensor distance behind the c.g.").unit_display("m", "ft").range(0.0, 100.0),
        LJetavator = Variable::parameter("l_jetavator", P.l_jetavator)
            .describe("Jetavator offset lj; its pitching arm is l_rear + l_jetavator").unit_display("m", "ft").range(-100.0, 100.0),
        // ---- power train (actuator 1)
        MagampGain = Variable::parameter("magamp_gain", P.magamp_gain)
            .describe("Mag-amp static gain: armature voltage per control current").unit("V/A").range(0.0, 1.0e6),
        MagampTimeConstant = Variable::parameter("magamp_time_constant", P.magamp_time_constant)
            .describe("Mag-amp lag time constant, A2/(s+10)").unit("s").range(1.0e-4, 10.0),
        MotorResistance = Variable::parameter("motor_resistance", P.motor_resistance)
            .describe("Armature resistance Ra").unit("Ohm").range(0.0, 1.0e3),
        MotorConstant = Variable::parameter("motor_constant", P.motor_constant)
            .describe("Motor constant K (back emf V.s/rad = torque N.m/A)").unit("V.s/rad").range(0.0, 1.0e3),
        MotorInertia = Variable::parameter("motor_inertia", P.motor_inertia)
            .describe("Effective drive inertia J (default gives Ra*J/K^2 = 0.1 s)").unit_display("kg.m2", "slug.ft2").range(0.0, 1.0e3),
        MotorDamping = Variable::parameter("motor_damping", P.motor_damping)
            .describe("Motor viscous friction B").unit_display("N.m.s/rad", "lbf.ft.s/rad").range(0.0, 1.0e3),
        Unbalance = Variable::parameter("unbalance", P.unbalance)
            .describe("Eccentric-weight effective unbalance m*l (F0 = m*l*omega^2)").unit_display("kg.m", "slug.ft").range(0.0, 1.0e3),
        UnbalanceArm = Variable::parameter("unbalance_arm", P.unbalance_arm)
            .describe("Eccentric lever arm l (eq 70)").unit_display("m", "ft").range(0.0, 10.0),
        // ---- shaker (actuator 2)
        ShakerForce = Variable::parameter("shaker_force", P.shaker_force)
            .describe("Shaker force amplitude F0").unit_display("N", "lbf").range(0.0, 1.0e7),
        ShakerTimeConstant = Variable::parameter("shaker_time_constant", P.shaker_time_constant)
            .describe("Shaker frequency-response time constant").unit("s").range(1.0e-4, 10.0),
        // ---- disturbances (tunable)
        JetavatorWaveform = Variable::integer_parameter("jetavator_waveform", 0)
            .describe("Jetavator force: 0 off, 1 sine, 2 triangle, 3 square").range(0.0, 3.0).tunable_(),
        JetavatorAmplitude = Variable::tunable("jetavator_amplitude", P.jetavator_amplitude)
            .describe("Jetavator force amplitude (eq 74)").unit_display("N", "lbf").range(0.0, 1.0e8),
        JetavatorFrequency = Variable::tunable("jetavator_frequency", P.jetavator_frequency)
            .describe("Jetavator frequency omega1").unit_display("rad/s", "cps").range(0.0, 1.0e4),
        // ---- sensor noise
        NoiseStd = Variable::tunable("noise_std", P.noise_std)
            .describe("RMS of the white noise on each of z_front and z_rear (independent) as sampled at a communication step of noise_reference_step; a sample carries the noise's mean over its communication interval").unit_display("m", "in").range(0.0, 1.0),
        NoiseSeed = Variable::integer_parameter("noise_seed", P.noise_seed).describe("Seed of the sensor noise"),
        // ---- integration and start values
        InternalStep = Variable::parameter("internal_step", P.internal_step)
            .describe("Fixed internal step (RK4 around the exact structural transition)").unit_display("s", "ms").range(1.0e-7, 1.0e-2),
        ZStart = Variable::parameter("z_start", P.z_start).describe("Initial Z").unit_display("m", "ft").range(-1.0, 1.0),
        PitchStart = Variable::parameter("pitch_start", P.pitch_start)
            .describe("Initial pitch (dof = 2)").unit_display("rad", "deg").range(-1.0, 1.0),
        DriveSpeedStart = Variable::parameter("drive_speed_start", P.drive_speed_start)
            .describe("Initial force-generator speed (both actuators); default the live frequency")
            .unit_display("rad/s", "cps").range(0.0, 1.0e4),
        // ---- burn profile and irregular burning
        BurnProfile_ = Variable::integer_parameter("burn_profile", 0)
            .describe("Propellant burn: 0 linear, 1 tabulated (burn_table_1..9), 2 progressive preset, 3 regressive preset")
            .range(0.0, 3.0),
        BurnTable1 = table_point("burn_table_1", 0, "Remaining propellant fraction at 10 % of t_burn (burn_profile = 1)"),
        BurnTable2 = table_point("burn_table_2", 1, "Remaining propellant fraction at 20 % of t_burn (burn_profile = 1)"),
        BurnTable3 = table_point("burn_table_3", 2, "Remaining propellant fraction at 30 % of t_burn (burn_profile = 1)"),
        BurnTable4 = table_point("burn_table_4", 3, "Remaining propellant fraction at 40 % of t_burn (burn_profile = 1)"),
        BurnTable5 = table_point("burn_table_5", 4, "Remaining propellant fraction at 50 % of t_burn (burn_profile = 1)"),
        BurnTable6 = table_point("burn_table_6", 5, "Remaining propellant fraction at 60 % of t_burn (burn_profile = 1)"),
        BurnTable7 = table_point("burn_table_7", 6, "Remaining propellant fraction at 70 % of t_burn (burn_profile = 1)"),
        BurnTable8 = table_point("burn_table_8", 7, "Remaining propellant fraction at 80 % of t_burn (burn_profile = 1)"),
        BurnTable9 = table_point("burn_table_9", 8, "Remaining propellant fraction at 90 % of t_burn (burn_profile = 1)"),
        ChunkFraction = Variable::parameter("chunk_fraction", P.chunk_fraction)
            .describe("Irregular burning: fraction of the propellant mass expelled as a chunk; 0 = off")
            .range(0.0, 1.0),
        ChunkTime = Variable::parameter("chunk_time", P.chunk_time)
            .describe("Start of the chunk's expulsion (inside the burn)").unit("s"),
        ChunkDuration = Variable::parameter("chunk_duration", P.chunk_duration)
            .describe("Duration of the chunk's expulsion (linear mass ramp)").unit_display("s", "ms").min(0.0),
        // ---- sensor noise: the step noise_std refers to
        NoiseReferenceStep = Variable::parameter("noise_reference_step", P.noise_reference_step)
            .describe("Communication step at which noise_std is the sampled RMS; noise density noise_std*sqrt(noise_reference_step), band 5 kHz").unit_display("s", "ms").range(1.0e-4, 1.0),
    }
}

/// A `burn_table_*` parameter: start value the linear profile's point.
const fn table_point(name: &'static str, i: usize, description: &'static str) -> Variable {
    Variable::parameter(name, d::BURN_TABLE_LINEAR[i])
        .describe(description)
        .range(0.0, 1.0)
}

/// The ThrustStand co-simulation model.
#[derive(Debug, Serialize, Deserialize)]
pub struct ThrustStand {
    stand: Stand,
}

impl Clone for ThrustStand {
    fn clone(&self) -> Self {
        ThrustStand {
            stand: self.stand.clone(),
        }
    }

    /// In place (the FMU state saved before every step reuses its memory).
    fn clone_from(&mut self, source: &Self) {
        self.stand.clone_from(&source.stand);
    }
}

fn burning(v: &Values, live: Var, burnout: Var) -> Burning {
    Burning::new(v.real(live), v.real(burnout))
}

/// Builds the parameters from the values (no range checks).
fn params_from_values(v: &Values) -> Result<StandParams, String> {
    let dof = match v.integer(Var::Dof_) {
        1 => Dof::One,
        2 => Dof::Two,
        x => return Err(format!("dof = {x} is out of range; allowed {{1, 2}}")),
    };
    let actuator = match v.integer(Var::Actuator_) {
        1 => Actuator::PowerTrain,
        2 => Actuator::Shaker,
        x => return Err(format!("actuator = {x} is out of range; allowed {{1, 2}}")),
    };
    let jetavator_waveform = waveform(v)?;
    let burn_profile = match v.integer(Var::BurnProfile_) {
        0 => BurnProfile::Linear,
        1 => BurnProfile::Tabulated(BURN_TABLE.map(|var| v.real(var))),
        2 => BurnProfile::Tabulated(d::BURN_TABLE_PROGRESSIVE),
        3 => BurnProfile::Tabulated(d::BURN_TABLE_REGRESSIVE),
        x => {
            return Err(format!(
                "burn_profile = {x} is out of range; allowed {{0, 1, 2, 3}}"
            ))
        }
    };
    Ok(StandParams {
        dof,
        actuator,
        k: v.real(Var::K),
        mass_live: v.real(Var::MassLive),
        mass_burnout: v.real(Var::MassBurnout),
        t_ignition: v.real(Var::TIgnition),
        t_burn: v.real(Var::TBurn),
        burn_profile,
        chunk_fraction: v.real(Var::ChunkFraction),
        chunk_time: v.real(Var::ChunkTime),
        chunk_duration: v.real(Var::ChunkDuration),
        mass_step: v.real(Var::MassStep),
        t_mass_step: v.real(Var::TMassStep),
        damping: burning(v, Var::DampingLive, Var::DampingBurnout),
        two_dof: TwoDofParams {
            inertia_pitch: burning(v, Var::InertiaPitchLive, Var::InertiaPitchBurnout),
            cf_plus_cr: burning(v, Var::CfPlusCrLive, Var::CfPlusCrBurnout),
            lrcr_minus_lfcf: burning(v, Var::LrCrMinusLfCfLive, Var::LrCrMinusLfCfBurnout),
            lrkr_minus_lfkf: burning(v, Var::LrKrMinusLfKfLive, Var::LrKrMinusLfKfBurnout),
            lf2cf_plus_lr2cr: burning(v, Var::Lf2CfPlusLr2CrLive, Var::Lf2CfPlusLr2CrBurnout),
            k_pitch: v.real(Var::KPitch),
        },
        l_front: v.real(Var::LFront),
        l_rear: v.real(Var::LRear),
        l_jetavator: v.real(Var::LJetavator),
        magamp_gain: v.real(Var::MagampGain),
        magamp_time_constant: v.real(Var::MagampTimeConstant),
        motor_resistance: v.real(Var::MotorResistance),
        motor_constant: v.real(Var::MotorConstant),
        motor_inertia: v.real(Var::MotorInertia),
        motor_damping: v.real(Var::MotorDamping),
        unbalance: v.real(Var::Unbalance),
        unbalance_arm: v.real(Var::UnbalanceArm),
        shaker_force: v.real(Var::ShakerForce),
        shaker_time_constant: v.real(Var::ShakerTimeConstant),
        jetavator_waveform,
        jetavator_amplitude: v.real(Var::JetavatorAmplitude),
        jetavator_frequency: v.real(Var::JetavatorFrequency),
        noise_std: v.real(Var::NoiseStd),
        noise_reference_step: v.real(Var::NoiseReferenceStep),
        noise_seed: v.integer(Var::NoiseSeed),
        internal_step: v.real(Var::InternalStep),
        z_start: v.real(Var::ZStart),
        pitch_start: v.real(Var::PitchStart),
        drive_speed_start: v.real(Var::DriveSpeedStart),
    })
}

const BURN_TABLE: [Var; 9] = [
    Var::BurnTable1,
    Var::BurnTable2,
    Var::BurnTable3,
    Var::BurnTable4,
    Var::BurnTable5,
    Var::BurnTable6,
    Var::BurnTable7,
    Var::BurnTable8,
    Var::BurnTable9,
];

fn waveform(v: &Values) -> Result<Waveform, String> {
    let code = v.integer(Var::JetavatorWaveform);
    Waveform::from_code(code).ok_or_else(|| {
        format!("jetavator_waveform = {code} is out of range; allowed {{0, 1, 2, 3}}")
    })
}

/// Checks the current values of `vars` against their declared ranges.
fn check_declared(v: &Values, vars: impl IntoIterator<Item = Var>) -> Result<(), String> {
    v.check_declared(Var::VARIABLES, vars)
}

const INPUTS: [Var; 3] = [Var::DriveCurrent, Var::DriveFrequency, Var::ForceExternal];

fn inputs(v: &Values) -> Inputs {
    Inputs {
        drive_current: v.real(Var::DriveCurrent),
        drive_frequency: v.real(Var::DriveFrequency),
        force_external: v.real(Var::ForceExternal),
    }
}

fn write_outputs(v: &mut Values, o: &Outputs) {
    // The values hold every variable of the table (Values::from_table):
    // one check for the twelve stores.
    assert!(v.len() > Var::OmegaN as usize, "values of another table");
    v.set_real(Var::Z, o.z);
    v.set_real(Var::ZFront, o.z_front);
    v.set_real(Var::ZRear, o.z_rear);
    v.set_real(Var::ZSensor, o.z_sensor);
    v.set_real(Var::Pitch, o.pitch);
    v.set_real(Var::Force, o.force);
    v.set_real(Var::ForceSin, o.force_sin);
    v.set_real(Var::ForceCos, o.force_cos);
    v.set_real(Var::DriveSpeed, o.drive_speed);
    v.set_real(Var::Acceleration, o.acceleration);
    v.set_real(Var::Mass, o.mass);
    v.set_real(Var::OmegaN, o.omega_n);
}

impl ThrustStand {
    /// The physics state (for inspection in tests and tools).
    pub fn stand(&self) -> &Stand {
        &self.stand
    }
}

impl Model for ThrustStand {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "ThrustStand",
        description: "Resonance thrust stand of NAVWEPS Report 8354 (1963): burning rocket motor on springs, \
                      1-DOF or 2-DOF, driven by the 1963 mag-amp/DC-motor/eccentric-weight power train or an \
                      electrodynamic shaker",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3 },
    };

    fn new(values: &Values) -> Self {
        let params = params_from_values(values).unwrap_or(StandParams::DEFAULT);
        ThrustStand {
            stand: Stand::new(params, 0.0),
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
        self.stand = Stand::new(params, start_time);
        values.set_real(Var::MotorTimeConstant, params.motor_time_constant());
        values.set_real(
            Var::DriveCurrentPerSpeed,
            params.motor_constant / params.magamp_gain,
        );
        write_outputs(values, &self.stand.outputs(&inputs(values)));
        Ok(())
    }

    /// `h` positive and finite, the inputs and tunables in their declared
    /// ranges: the export layer checks the step and every value set or
    /// restored.
    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64) -> Result<(), ModelError> {
        self.stand.set_tunables(
            waveform(values).map_err(ModelError::error)?,
            values.real(Var::JetavatorAmplitude),
            values.real(Var::JetavatorFrequency),
            values.real(Var::NoiseStd),
        );
        let o = self.stand.advance_outputs(&inputs(values), h);
        write_outputs(values, &o);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::Variability;

    #[test]
    fn table_is_consistent() {
        for i in 0..Var::VARIABLES.len() {
            assert_eq!(Var::ALL[i].vr() as usize, i);
        }
        fmi2::variables::check_table(Var::VARIABLES).unwrap_or_else(|e| panic!("{e}"));
        // What do_step reads as tunables (Stand::set_tunables).
        let tunables = [
            Var::JetavatorWaveform,
            Var::JetavatorAmplitude,
            Var::JetavatorFrequency,
            Var::NoiseStd,
        ];
        for t in tunables {
            assert_eq!(
                t.def().variability,
                Variability::Tunable,
                "{}",
                t.def().name
            );
        }
    }
}
