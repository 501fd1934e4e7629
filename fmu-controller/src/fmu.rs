//! The MassController FMU: the variable table, the parameters read from it
//! and validated, and the `fmi2::Model` adapter over the plain model
//! (`controller`: the front end, modes 1-3, lock detector, mass).
//!
//! * mode 1, straight sampling (`sampling_loop`; the 1963 evaluation
//!   firing, Figs 6, 7, 13);
//! * mode 2, relay with sampling (`relay`; Fig. 6, eqs 35-36);
//! * mode 3, continuous phase tracking (`tracking_loop`; pp. 41-42).
//!
//! In every mode M = K/ω² (eq 3) from the measured drive frequency; in
//! modes 1 and 3 optionally eq (52) with the pitch correction
//! (`pitch_correction`).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use fmi2::{DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable};

use crate::controller::{Controller, Inputs, Mode, Outputs};
use crate::front_end::FrontEnd;
use crate::identification::{
    IdentificationConfig, IdentificationLoop, IdentificationParams, LOCK_STRETCH,
};
use crate::lock_detector::{LockDetector, LockParams};
use crate::pitch_correction::{PitchCorrection, PitchParams};
use crate::relay::Relay;
use crate::sampling_loop::{HoldCompensation, SamplingLoop, SamplingParams, StraightSampling};
use crate::tracking_loop::{SpeedLoopParams, TrackingLoop, TrackingParams};

/// K = 3.72e6 lbf/ft in N/m (report's specification table).
pub const K_DEFAULT: f64 = 3.72e6 * fmi2::units::LBF / fmi2::units::FT;
/// Current per unit speed of the 1963 power train: 1/(3000 V/A / 1.68 V·s/rad).
pub const CURRENT_PER_SPEED_DEFAULT: f64 = 1.68 / 3000.0;
/// Mode-3 speed loop, proportional gain [A·s/rad]. With the integral time
/// 0.1 s cancelling the mag-amp lag, the open speed loop on the contract's
/// power train c/((0.1 s+1)²) (c = current per speed) is
/// (kp/c)/(0.1 s (0.1 s + 1)); kp = 2.14·c = 1.2e-3 crosses over at
/// 13.5 rad/s with 53° phase margin (calibrated for the default power
/// train; scale with c for another one).
pub const SPEED_KP_DEFAULT: f64 = 1.2e-3;
/// Mode 3 loop filter, normalized to the start drive frequency (see
/// `Params::loop_gains`). Calibrated as kp 8 1/s, ti 0.5 s, tii 1.0 s at the
/// live start frequency 10.55 Hz (ω 66.29 rad/s): kp_rel 0.12 (kp 7.95 1/s),
/// ti 5.3 cycles (0.502 s), tii 10.5 cycles (0.995 s).
pub const KP_REL_DEFAULT: f64 = 0.12;
pub const TI_CYCLES_DEFAULT: f64 = 5.3;
pub const TII_CYCLES_DEFAULT: f64 = 10.5;
/// Tracking high-pass on the displacement (see `tracking_filter`): three
/// sections with the corner at half the drive frequency.
pub const TRACKING_ORDER_DEFAULT: i32 = 3;
/// Mode 4: memory of the mass fit, probe frequency ratio and level (see
/// `identification`): a window time constant of about three drive cycles at the live motor's
/// 10.9 Hz, a probe 7 % above the drive (off the resonance's half-power
/// band, within the coupling fit's memory by one beat) of twice the drive
/// force (off resonance its response is a few per cent of the drive's).
pub const IDENTIFICATION_MEMORY_DEFAULT: f64 = 0.24;
pub const PROBE_RATIO_DEFAULT: f64 = 1.07;
pub const PROBE_LEVEL_DEFAULT: f64 = 2.0;
pub const TRACKING_CORNER_DEFAULT: f64 = 0.5;
/// `hold_compensation` settings (modes 1/2): none; half a step ahead
/// (first order); the predicted mean over the next step; that plus the
/// carry of the last step's hold error (default).
pub const HOLD_NONE: i32 = 0;
pub const HOLD_HALF_STEP: i32 = 1;
pub const HOLD_STEP_MEAN: i32 = 2;
pub const HOLD_STEP_MEAN_CARRY: i32 = 3;
/// Sensor arms ℓf, ℓr: the stand's, 4 ft each.
pub const L_ARM_DEFAULT: f64 = 4.0 * fmi2::units::FT;

fmi2::variables! {
    /// The MassController variable table (value reference = index).
    pub enum Var {
        ZSensor = Variable::input("z_sensor", 0.0).unit_display("m", "in")
            .describe("Summed front+rear displacement sensor signal"),
        ForceSin = Variable::input("force_sin", 0.0).range(-1.5, 1.5)
            .describe("sin of the force phase (force = F0 sin theta)"),
        ForceCos = Variable::input("force_cos", 1.0).range(-1.5, 1.5)
            .describe("cos of the force phase (the 90 deg leading reference)"),
        DriveSpeed = Variable::input("drive_speed", 0.0).unit_display("rad/s", "cps")
            .describe("Tachometer: actual drive speed"),
        Enable = Variable::boolean_input("enable", true)
            .describe("true = loop closed; false = drive held at the start frequency"),
        ZFront = Variable::input("z_front", 0.0).unit_display("m", "ft")
            .describe("Front displacement sensor, l_front ahead of the c.g. (Z - l_front*pitch)"),
        ZRear = Variable::input("z_rear", 0.0).unit_display("m", "ft")
            .describe("Rear displacement sensor, l_rear behind the c.g. (Z + l_rear*pitch)"),
        Force = Variable::input("force", 0.0).unit_display("N", "lbf")
            .describe("Measured vertical drive force"),
        DriveCurrent = Variable::output("drive_current").unit_display("A", "mA")
            .describe("Mag-amp net control current (1963 power train)"),
        DriveFrequency = Variable::output("drive_frequency").unit_display("rad/s", "cps")
            .describe("Electrodynamic shaker frequency command"),
        Mass = Variable::output("mass").unit_display("kg", "slug")
            .describe("Measured mass K/omega^2 from the measured drive frequency (eq 52 with pitch_correction)"),
        Frequency = Variable::output("frequency").unit("Hz")
            .describe("Measured drive frequency"),
        PhaseError = Variable::output("phase_error").unit_display("rad", "deg")
            .describe("Phase error 90 deg - lag of z behind the force (positive below resonance)"),
        Locked = Variable::boolean_output("locked")
            .describe("Loop closed, frequency in range and mean |phase error| below lock_phase"),
        Mode = Variable::integer_parameter("mode", 3).range(1.0, 4.0)
            .describe("1 straight sampling, 2 relay with sampling, 3 continuous phase tracking, 4 mass by identification (coupled stand; needs z_front, z_rear, force, probe_force)"),
        K = Variable::parameter("K", K_DEFAULT).unit_display("N/m", "lbf/ft").range(1e-3, 1e13)
            .describe("Spring constant for M = K/omega^2"),
        FMin = Variable::parameter("f_min", 8.0).unit("Hz").range(1e-3, 1e5)
            .describe("Lowest drive frequency (clamp and lock range)"),
        FMax = Variable::parameter("f_max", 20.0).unit("Hz").range(1e-3, 1e5)
            .describe("Highest drive frequency (clamp and lock range)"),
        FStart = Variable::parameter("f_start", 10.88).unit("Hz").range(1e-3, 1e5)
            .describe("Start frequency: drive frequency while the loop is open"),
        PulseAmplitude = Variable::parameter("pulse_amplitude", 30.0).unit("V").range(1e-9, 1e9)
            .describe("Mode 1: comparator error-pulse amplitude into the integrator (outer-loop gain)"),
        RelayOutput = Variable::parameter("relay_output", 9.0).unit("V").range(1e-9, 1e9)
            .describe("Mode 2: flip-flop output amplitude (calibrated: reaches fn earlier than mode 1)"),
        K1 = Variable::parameter("K1", 80.0).unit("1/s").range(1e-9, 1e9)
            .describe("Integrator gain K1/s"),
        A1 = Variable::parameter("A1", 3e-3).unit_display("A/V", "mA/V").range(1e-12, 1e6)
            .describe("Preamp gain i4/e3"),
        PreampLimit = Variable::parameter("preamp_limit", 0.05).unit_display("A", "mA").range(1e-9, 1e3)
            .describe("Preamp output limit |i4| (linear range to 50 mA at 16 V, Fig. 8)"),
        K4 = Variable::parameter("K4", 10.8e-3).unit("A.s/rad").range(0.0, 1e3)
            .describe("Tachometer minor-loop gain K4 s(s+1)/(s+2)^2"),
        CurrentPerSpeed = Variable::parameter("current_per_speed", CURRENT_PER_SPEED_DEFAULT)
            .unit("A.s/rad").range(1e-12, 1e3)
            .describe("Control current per unit steady drive speed (bias and mode-3 current)"),
        KpRel = Variable::parameter("kp_rel", KP_REL_DEFAULT).range(1e-9, 1e3)
            .describe("Mode 3: loop-filter gain per unit start drive frequency, kp = kp_rel*2*pi*f_start [1/s] (about the crossover as a fraction of omega)"),
        TiCycles = Variable::parameter("ti_cycles", TI_CYCLES_DEFAULT).range(1e-4, 1e8)
            .describe("Mode 3: first integral time in drive periods at f_start, ti = ti_cycles/f_start (zero at 1/ti)"),
        TiiCycles = Variable::parameter("tii_cycles", TII_CYCLES_DEFAULT).range(1e-4, 1e8)
            .describe("Mode 3: second integral time in drive periods at f_start, tii = tii_cycles/f_start (zero at 1/tii)"),
        SpeedKp = Variable::parameter("speed_kp", SPEED_KP_DEFAULT).unit("A.s/rad").range(0.0, 1e3)
            .describe("Mode 3 with the power train: speed-loop proportional gain on drive_frequency - drive_speed"),
        SpeedTi = Variable::parameter("speed_ti", 0.1).unit("s").range(1e-4, 1e6)
            .describe("Mode 3 with the power train: speed-loop integral time"),
        LockPhase = Variable::parameter("lock_phase", 0.785).unit_display("rad", "deg").range(1e-6, std::f64::consts::FRAC_PI_2)
            .describe("Locked when the mean |phase error| is below this"),
        LockTime = Variable::parameter("lock_time", 0.5).unit("s").range(1e-4, 1e4)
            .describe("Averaging time constant of |phase error| for the locked flag"),
        PreloadOnEnable = Variable::boolean_parameter("preload_on_enable", true)
            .describe("Modes 1/2: on closing the loop, start the integrator and lead at their steady ramp for the sampled phase error"),
        HoldCompensation = Variable::integer_parameter("hold_compensation", HOLD_STEP_MEAN_CARRY).range(0.0, 3.0)
            .describe("Modes 1/2, the importer's hold of drive_current over the next step: 0 none; 1 output half a step ahead (first order); 2 output the predicted mean over the next step (its comparator edges included); 3 as 2 plus the last step's hold error"),
        TrackingFilterOrder = Variable::integer_parameter("tracking_filter_order", TRACKING_ORDER_DEFAULT).range(0.0, 4.0)
            .describe("Sections of the tracking high-pass (s/(s+a))^n in the force phase on z_sensor and the references; 0 = off"),
        TrackingFilterCorner = Variable::parameter("tracking_filter_corner", TRACKING_CORNER_DEFAULT).range(1e-3, 10.0)
            .describe("Corner a of the tracking high-pass as a fraction of the drive frequency"),
        LFront = Variable::parameter("l_front", L_ARM_DEFAULT).unit_display("m", "ft").range(0.0, 100.0)
            .describe("Front sensor distance ahead of the c.g."),
        LRear = Variable::parameter("l_rear", L_ARM_DEFAULT).unit_display("m", "ft").range(0.0, 100.0)
            .describe("Rear sensor distance behind the c.g."),
        PitchCorrection = Variable::boolean_parameter("pitch_correction", false)
            .describe("Modes 1/3: mass by eq (52) with the coupling term from z_front, z_rear and pitch_inertia, k_pitch, k_coupling; false = K/omega^2"),
        PitchInertia = Variable::parameter("pitch_inertia", 0.0).unit_display("kg.m2", "slug.ft2").range(0.0, 1e12)
            .describe("pitch_correction: pitch inertia J (> 0 when used)"),
        KPitch = Variable::parameter("k_pitch", 0.0).unit_display("N.m/rad", "lbf.ft/rad").range(0.0, 1e15)
            .describe("pitch_correction: pitch stiffness lf^2*Kf + lr^2*Kr"),
        KCoupling = Variable::parameter("k_coupling", 0.0).unit_display("N", "lbf").range(-1e13, 1e13)
            .describe("pitch_correction: static coupling lr*Kr - lf*Kf"),
        MassRate = Variable::output("mass_rate").unit_display("kg/s", "slug/s")
            .describe("dM/dt: mode 4's estimate; modes 1-3 the slope of mass over 1.5 s"),
        ProbeForce = Variable::output("probe_force").unit_display("N", "lbf")
            .describe("Mode 4: probe tone to add to the stand's drive (connect to its force_external); 0 in modes 1-3"),
        IdentificationMemory = Variable::parameter("identification_memory", IDENTIFICATION_MEMORY_DEFAULT).unit("s").range(1e-3, 1e3)
            .describe("Mode 4: memory of the mass fit (the coupling fit 3x, the rate 5x)"),
        ProbeFrequencyRatio = Variable::parameter("probe_frequency_ratio", PROBE_RATIO_DEFAULT).range(0.5, 2.0)
            .describe("Mode 4: probe frequency over the drive frequency (|ratio - 1| >= 0.03)"),
        ProbeLevel = Variable::parameter("probe_level", PROBE_LEVEL_DEFAULT).range(0.0, 10.0)
            .describe("Mode 4: probe amplitude over the measured drive-force amplitude (0 = none: enough on a stand without pitch)"),
        ResonanceDrive = Variable::boolean_parameter("resonance_drive", false)
            .describe("Mode 4: once the estimate is valid, drive at its translational resonance sqrt(K/M) instead of mode 3's lock (no hunting between the coupled modes; less heave near the crossing)"),
    }
}

/// Validated parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Params {
    mode: i32,
    k: f64,
    w_min: f64,
    w_max: f64,
    w_start: f64,
    pulse_amplitude: f64,
    relay_output: f64,
    k1: f64,
    preload_on_enable: bool,
    a1: f64,
    preamp_limit: f64,
    k4: f64,
    current_per_speed: f64,
    kp_rel: f64,
    ti_cycles: f64,
    tii_cycles: f64,
    speed_kp: f64,
    speed_ti: f64,
    lock_phase: f64,
    lock_time: f64,
    tracking_order: i32,
    tracking_corner: f64,
    hold_compensation: i32,
    l_front: f64,
    l_rear: f64,
    pitch_correction: bool,
    pitch_inertia: f64,
    k_pitch: f64,
    k_coupling: f64,
    identification_memory: f64,
    probe_ratio: f64,
    probe_level: f64,
    resonance_drive: bool,
}

impl Params {
    fn read(v: &Values) -> Self {
        Params {
            mode: v.integer(Var::Mode),
            k: v.real(Var::K),
            w_min: 2.0 * PI * v.real(Var::FMin),
            w_max: 2.0 * PI * v.real(Var::FMax),
            w_start: 2.0 * PI * v.real(Var::FStart),
            pulse_amplitude: v.real(Var::PulseAmplitude),
            relay_output: v.real(Var::RelayOutput),
            k1: v.real(Var::K1),
            preload_on_enable: v.boolean(Var::PreloadOnEnable),
            a1: v.real(Var::A1),
            preamp_limit: v.real(Var::PreampLimit),
            k4: v.real(Var::K4),
            current_per_speed: v.real(Var::CurrentPerSpeed),
            kp_rel: v.real(Var::KpRel),
            ti_cycles: v.real(Var::TiCycles),
            tii_cycles: v.real(Var::TiiCycles),
            speed_kp: v.real(Var::SpeedKp),
            speed_ti: v.real(Var::SpeedTi),
            lock_phase: v.real(Var::LockPhase),
            lock_time: v.real(Var::LockTime),
            tracking_order: v.integer(Var::TrackingFilterOrder),
            tracking_corner: v.real(Var::TrackingFilterCorner),
            hold_compensation: v.integer(Var::HoldCompensation),
            l_front: v.real(Var::LFront),
            l_rear: v.real(Var::LRear),
            pitch_correction: v.boolean(Var::PitchCorrection),
            pitch_inertia: v.real(Var::PitchInertia),
            k_pitch: v.real(Var::KPitch),
            k_coupling: v.real(Var::KCoupling),
            identification_memory: v.real(Var::IdentificationMemory),
            probe_ratio: v.real(Var::ProbeFrequencyRatio),
            probe_level: v.real(Var::ProbeLevel),
            resonance_drive: v.boolean(Var::ResonanceDrive),
        }
    }

    /// Mode 3's absolute loop-filter gains (kp [1/s], ti [s], tii [s]) from
    /// the normalized parameters, evaluated at the start frequency:
    /// kp = kp_rel·ω_start, ti = ti_cycles/f_start, tii = tii_cycles/f_start.
    /// The whole loop C(s)/(s + ζωn) with the detector's delay (a quarter
    /// period plus the tracking high-pass's 1.2 rad of θ, both ∝ 1/ω) is
    /// then the same function of s/ω_start on any stand, up to the
    /// resonator pole ζωn: crossover, margins and settling in drive cycles
    /// carry over, and the integral gain kp/(ti·tii) grows as ω³.
    fn loop_gains(&self) -> (f64, f64, f64) {
        let f_start = self.w_start / (2.0 * PI);
        (
            self.kp_rel * self.w_start,
            self.ti_cycles / f_start,
            self.tii_cycles / f_start,
        )
    }

    /// Declared ranges and cross checks.
    fn validate(v: &Values) -> Result<Self, ModelError> {
        let parameters = (0..Var::VARIABLES.len())
            .filter(|&i| Var::VARIABLES[i].causality == fmi2::Causality::Parameter);
        v.check_declared(Var::VARIABLES, parameters)
            .map_err(ModelError::error)?;
        let (f_min, f_max, f_start) = (v.real(Var::FMin), v.real(Var::FMax), v.real(Var::FStart));
        if f_max <= f_min {
            return Err(ModelError::error(format!(
                "f_max = {f_max} is out of range; allowed (f_min = {f_min}, 1e5] Hz"
            )));
        }
        if f_start < f_min || f_start > f_max {
            return Err(ModelError::error(format!(
                "f_start = {f_start} is out of range; allowed [f_min, f_max] = [{f_min}, {f_max}] Hz"
            )));
        }
        let p = Self::read(v);
        if p.mode == 4 {
            if p.l_front + p.l_rear <= 0.0 {
                return Err(ModelError::error(format!(
                    "l_front + l_rear = {} m with mode = 4; allowed (0, 200] m: heave and pitch \
                     come from the two sensors at these arms",
                    p.l_front + p.l_rear
                )));
            }
            if (p.probe_ratio - 1.0).abs() < 0.03 {
                return Err(ModelError::error(format!(
                    "probe_frequency_ratio = {} is out of range; allowed [0.5, 0.97] or [1.03, 2]: \
                     a probe this close to the drive cannot be told from it within the fit's memory",
                    p.probe_ratio
                )));
            }
            if p.pitch_correction {
                return Err(ModelError::error(
                    "pitch_correction = true needs mode 1 or 3; mode 4 identifies the coupling \
                     itself",
                ));
            }
        }
        if p.pitch_correction {
            if p.mode == 2 {
                return Err(ModelError::error(
                    "pitch_correction = true needs mode 1 or 3; mode = 2 (relay) cycles about \
                     resonance, and eq (52) holds for a drive held at a natural frequency",
                ));
            }
            if p.l_front + p.l_rear <= 0.0 {
                return Err(ModelError::error(format!(
                    "l_front + l_rear = {} m with pitch_correction = true; allowed (0, 200] m",
                    p.l_front + p.l_rear
                )));
            }
            if p.pitch_inertia <= 0.0 {
                return Err(ModelError::error(format!(
                    "pitch_inertia = {} with pitch_correction = true; allowed (0, 1e12] kg.m2",
                    p.pitch_inertia
                )));
            }
        }
        Ok(p)
    }

    /// The model for these parameters.
    fn controller(&self) -> Controller {
        let sampling = SamplingParams {
            k1: self.k1,
            a1: self.a1,
            preamp_limit: self.preamp_limit,
            k4: self.k4,
            current_per_speed: self.current_per_speed,
            w_start: self.w_start,
            w_min: self.w_min,
            w_max: self.w_max,
            preload_on_enable: self.preload_on_enable,
            // Outside 0-3 (unvalidated, at instantiation): none.
            hold: HoldCompensation::from_setting(self.hold_compensation)
                .unwrap_or(HoldCompensation::None),
        };
        let mode = match self.mode {
            1 => Mode::Sampling(Box::new(SamplingLoop::new(
                sampling,
                StraightSampling {
                    pulse_amplitude: self.pulse_amplitude,
                },
            ))),
            2 => Mode::Relay(Box::new(SamplingLoop::new(
                sampling,
                Relay::new(self.relay_output),
            ))),
            m => {
                let (kp, ti, tii) = self.loop_gains();
                // Mode 4 with a probe: the lock's crossover below the
                // probe's beat with the drive (see LOCK_STRETCH).
                let stretch = if m == 4 && self.probe_level > 0.0 {
                    LOCK_STRETCH
                } else {
                    1.0
                };
                let (kp, ti, tii) = (kp / stretch, ti * stretch, tii * stretch);
                let tracking = TrackingLoop::new(TrackingParams {
                    w_start: self.w_start,
                    w_min: self.w_min,
                    w_max: self.w_max,
                    kp,
                    ti,
                    tii,
                    speed: SpeedLoopParams {
                        current_per_speed: self.current_per_speed,
                        kp: self.speed_kp,
                        ti: self.speed_ti,
                        w_max: self.w_max,
                    },
                });
                if m == 4 {
                    Mode::Identification(Box::new(IdentificationLoop::new(
                        IdentificationParams {
                            estimator: IdentificationConfig {
                                k: self.k,
                                l_front: self.l_front,
                                l_rear: self.l_rear,
                                w_min: self.w_min,
                                w_max: self.w_max,
                                w_start: self.w_start,
                                memory: self.identification_memory,
                                probe_ratio: self.probe_ratio,
                            },
                            probe_level: self.probe_level,
                            resonance_drive: self.resonance_drive,
                        },
                        tracking,
                    )))
                } else {
                    Mode::Tracking(Box::new(tracking))
                }
            }
        };
        let lock = LockDetector::new(LockParams {
            lock_phase: self.lock_phase,
            lock_time: self.lock_time,
            w_min: self.w_min,
            w_max: self.w_max,
        });
        let pitch = self.pitch_correction.then(|| {
            PitchCorrection::new(PitchParams {
                k: self.k,
                k_pitch: self.k_pitch,
                k_coupling: self.k_coupling,
                pitch_inertia: self.pitch_inertia,
                l_front: self.l_front,
                l_rear: self.l_rear,
            })
        });
        Controller::new(
            self.k,
            FrontEnd::new(self.tracking_order.max(0) as u32, self.tracking_corner),
            mode,
            lock,
            pitch,
        )
    }
}

/// The mass-measuring controller FMU (see the crate documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MassController {
    controller: Controller,
}

impl MassController {
    /// The plain model.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
}

/// The values hold every variable of the table (`Values::from_table`):
/// one check for all the loads of [`inputs`] or the stores of
/// [`write_outputs`].
#[inline]
fn assert_table_values(v: &Values) {
    assert!(v.len() >= Var::VARIABLES.len(), "values of another table");
}

#[inline]
fn inputs(v: &Values) -> Inputs {
    assert_table_values(v);
    Inputs {
        z_sensor: v.real(Var::ZSensor),
        force_sin: v.real(Var::ForceSin),
        force_cos: v.real(Var::ForceCos),
        drive_speed: v.real(Var::DriveSpeed),
        enable: v.boolean(Var::Enable),
        z_front: v.real(Var::ZFront),
        z_rear: v.real(Var::ZRear),
        force: v.real(Var::Force),
    }
}

#[inline]
fn write_outputs(v: &mut Values, o: &Outputs) {
    assert_table_values(v);
    v.set_real(Var::DriveCurrent, o.drive_current);
    v.set_real(Var::DriveFrequency, o.drive_frequency);
    v.set_real(Var::Mass, o.mass);
    v.set_real(Var::Frequency, o.frequency);
    v.set_real(Var::PhaseError, o.phase_error);
    v.set_boolean(Var::Locked, o.locked);
    v.set_real(Var::MassRate, o.mass_rate);
    v.set_real(Var::ProbeForce, o.probe_force);
}

impl Model for MassController {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "MassController",
        description:
            "Resonance mass-measuring controller (NAVWEPS Report 8354): sampling phase comparator \
                      with flip-flop and compensation, or continuous phase tracking, M = K/omega^2; \
                      or mass by identification on a coupled (pitching) stand (mode 4)",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 60.0,
            step_size: 1e-3,
        },
    };

    fn new(values: &Values) -> Self {
        MassController {
            controller: Params::read(values).controller(),
        }
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), ModelError> {
        self.controller = Params::validate(values)?.controller();
        let out = self.controller.initialize(&inputs(values), start_time);
        write_outputs(values, &out);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, time: f64, h: f64) -> Result<(), ModelError> {
        // h positive and finite, the inputs finite: the export layer checks
        // the step, every set against its declared range (within the
        // finite numbers) and a restored state once.
        let u = inputs(v);
        let out = self.controller.step(&u, time, h);
        write_outputs(v, &out);
        match self.controller.fault() {
            Some(message) => Err(ModelError::error(message)),
            None => Ok(()),
        }
    }
}
