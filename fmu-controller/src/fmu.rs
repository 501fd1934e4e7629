//! The MassController FMU model: the mass-measuring controller of NAVWEPS
//! Report 8354 behind the `fmi2::Model` interface.
//!
//! * mode 1, straight sampling (the 1963 evaluation firing, Figs 6, 7, 13):
//!   comparator pulses (eqs 15-18) → K1/s → (s+1)²/((s+11)(s+50)) → A1 →
//!   mag-amp control current, minus the tachometer minor loop
//!   K4 s(s+1)/(s+2)² on the drive speed (bias winding, eq 37);
//! * mode 2, relay with sampling (Fig. 6, eqs 35-36): the pulses set a
//!   flip-flop whose ±F output feeds the integrator;
//! * mode 3, continuous phase tracking (pp. 41-42): synchronous phase
//!   detector and a type-2 loop filter driving the shaker frequency.
//!
//! In every mode: M = K/ω² (eq 3) from the measured drive frequency.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

use fmi2::{DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable};

use crate::blocks::{integrator, lead_compensation, preamp, tach_minor_loop, StateSpace};
use crate::flip_flop::FlipFlop;
use crate::phase_comparator::{PhaseComparator, Segment};
use crate::phase_tracker::{LoopFilter, SynchronousDemodulator};
use crate::tracking_filter::TrackingFilter;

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
pub const TRACKING_CORNER_DEFAULT: f64 = 0.5;
/// `hold_compensation` settings (modes 1/2): none; half a step ahead
/// (first order); the predicted mean over the next step; that plus the
/// carry of the last step's hold error (default).
pub const HOLD_NONE: i32 = 0;
pub const HOLD_HALF_STEP: i32 = 1;
pub const HOLD_STEP_MEAN: i32 = 2;
pub const HOLD_STEP_MEAN_CARRY: i32 = 3;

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
        DriveCurrent = Variable::output("drive_current").unit_display("A", "mA")
            .describe("Mag-amp net control current (1963 power train)"),
        DriveFrequency = Variable::output("drive_frequency").unit_display("rad/s", "cps")
            .describe("Electrodynamic shaker frequency command"),
        Mass = Variable::output("mass").unit_display("kg", "slug")
            .describe("Measured mass K/omega^2 from the measured drive frequency"),
        Frequency = Variable::output("frequency").unit("Hz")
            .describe("Measured drive frequency"),
        PhaseError = Variable::output("phase_error").unit_display("rad", "deg")
            .describe("Phase error 90 deg - lag of z behind the force (positive below resonance)"),
        Locked = Variable::boolean_output("locked")
            .describe("Loop closed, frequency in range and mean |phase error| below lock_phase"),
        Mode = Variable::integer_parameter("mode", 1).range(1.0, 3.0)
            .describe("1 straight sampling, 2 relay with sampling, 3 continuous phase tracking"),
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
    pub(crate) fn loop_gains(&self) -> (f64, f64, f64) {
        let f_start = self.w_start / (2.0 * PI);
        (
            self.kp_rel * self.w_start,
            self.ti_cycles / f_start,
            self.tii_cycles / f_start,
        )
    }

    /// Declared ranges and cross checks.
    fn validate(v: &Values) -> Result<Self, ModelError> {
        for (i, var) in Var::VARIABLES.iter().enumerate() {
            if var.causality != fmi2::Causality::Parameter {
                continue;
            }
            let r = match var.var_type() {
                fmi2::VarType::Real => var.check_real(v.real(i)),
                fmi2::VarType::Integer => var.check_integer(v.integer(i)),
                fmi2::VarType::Boolean => Ok(()),
            };
            r.map_err(ModelError::error)?;
        }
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
        Ok(Self::read(v))
    }
}

/// The mass-measuring controller (see the crate documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MassController {
    p: Params,
    comparator: PhaseComparator,
    flip_flop: FlipFlop,
    /// K1/s → lead compensation → A1 (integrator state first).
    forward: StateSpace,
    /// Tachometer minor loop on the drive speed.
    tach: StateSpace,
    /// `forward` and `tach` with the integral of their output appended
    /// (scratch for `hold_compensation` 2: the exact mean of the output
    /// over the predicted next step).
    forward_mean: StateSpace,
    tach_mean: StateSpace,
    /// `hold_compensation` 3: the i4 output at the last communication
    /// point (held by the importer over this step), the accumulated hold
    /// error ∫(i4 − held) dt [A·s] not yet returned, and the longest step
    /// seen (the horizon over which it is returned).
    held_i4: f64,
    hold_error: f64,
    h_nominal: f64,
    demod: SynchronousDemodulator,
    filter: LoopFilter,
    /// Tracking high-pass on z (in the force phase).
    tracking: TrackingFilter,
    /// Unwrapped force phase and the last raw phase.
    theta: f64,
    theta_raw: f64,
    /// Previous raw displacement and force references (tracking-filter
    /// inputs).
    prev_z: f64,
    prev_sin: f64,
    prev_cos: f64,
    /// Phase of the filtered references (unwrapped) and its last raw value.
    theta_f: f64,
    theta_f_raw: f64,
    /// Previous offset-free displacement, drive speed, mode-3 phase error.
    prev_c: f64,
    prev_speed: f64,
    prev_e: f64,
    /// Mode 3 speed loop: previous speed error and its integral [rad].
    prev_speed_error: f64,
    speed_integral: f64,
    enabled: bool,
    /// Exponential mean of |phase error| for the locked flag.
    lock_mean: f64,
    #[serde(skip)]
    pulses: Vec<Segment>,
    #[serde(skip)]
    relay: Vec<Segment>,
    #[serde(skip)]
    pred_pulses: Vec<Segment>,
    #[serde(skip)]
    pred_relay: Vec<Segment>,
}

fn wrap(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y <= -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

impl MassController {
    fn build(p: Params) -> Self {
        let forward = integrator(p.k1)
            .then(&lead_compensation())
            .then(&preamp(p.a1));
        let tach = tach_minor_loop(p.k4);
        MassController {
            comparator: PhaseComparator::new(),
            flip_flop: FlipFlop::new(),
            forward_mean: forward.with_output_integral(),
            tach_mean: tach.with_output_integral(),
            forward,
            tach,
            held_i4: 0.0,
            hold_error: 0.0,
            h_nominal: 0.0,
            demod: SynchronousDemodulator::new(),
            filter: {
                let (kp, ti, tii) = p.loop_gains();
                LoopFilter::new(kp, ti, tii)
            },
            tracking: TrackingFilter::new(p.tracking_order.max(0) as u32, p.tracking_corner),
            theta: 0.0,
            theta_raw: 0.0,
            prev_z: 0.0,
            prev_sin: 0.0,
            prev_cos: 1.0,
            theta_f: 0.0,
            theta_f_raw: 0.0,
            prev_c: 0.0,
            prev_speed: 0.0,
            prev_e: 0.0,
            prev_speed_error: 0.0,
            speed_integral: 0.0,
            enabled: false,
            lock_mean: FRAC_PI_2,
            pulses: Vec::new(),
            relay: Vec::new(),
            pred_pulses: Vec::new(),
            pred_relay: Vec::new(),
            p,
        }
    }

    /// Bias current for the start frequency (the "51.5 mA bias" of Fig. 6).
    fn bias(&self) -> f64 {
        self.p.current_per_speed * self.p.w_start
    }

    /// Modes 1/2, on closing the loop: the integrator K1/s and the lead
    /// (s+1)²/((s+11)(s+50)) are set to their steady response to the
    /// comparator's present mean output u0 (mode 1: E·e/π for the last
    /// sampled error e; mode 2: ±F, and the flip-flop set to sign e): the
    /// integrator output at 0, ramping at K1·u0, and the lead's states on
    /// that ramp, so its output is K1·u0·(t + 1.889 s)/550 (1.889 s =
    /// 2 − 1/11 − 1/50, from the lead's zeros and poles). Without this the
    /// lead starts from rest and its high-frequency gain (550× its DC gain)
    /// turns the sudden ramp into a current pulse of ≈ A1·K1·u0·0.02 s, the
    /// "kick" on closing. The preamp current steps by A1·K1·u0·1.889/550
    /// instead (≈ 8 mA at K1 80, E 30 V, e 75°).
    fn preload_compensator(&mut self) {
        let e0 = self.comparator.last_width;
        let u0 = if self.p.mode == 1 {
            self.p.pulse_amplitude * e0 / PI
        } else {
            self.flip_flop.state = if e0 >= 0.0 { 1 } else { -1 };
            self.p.relay_output * f64::from(self.flip_flop.state)
        };
        // Lead in controllable canonical form: z1' = z2, z2' = −550 z1 − 61 z2 + x;
        // for x = r t the particular solution is z1 = (r/550)(t − 61/550), z2 = r/550.
        let r = self.p.k1 * u0;
        self.forward.x[0] = 0.0;
        self.forward.x[1] = -61.0 * r / (550.0 * 550.0);
        self.forward.x[2] = r / 550.0;
    }

    /// `hold_compensation` 2: the mean of the forward path's output i4
    /// over the next communication step, which an importer's zero-order
    /// hold must carry so that its integral equals the continuous signal's.
    /// The controller's own model is run forward over the step from its
    /// present state on predicted inputs: the filtered force phase goes on
    /// at this step's rate, the offset-free displacement on its chord
    /// through this step (its zero crossing is then located to third order
    /// in ω·h: a sinusoid has no curvature at its zero), the next step as
    /// long as this one (`h`). The comparator (and flip-flop) give the
    /// pulse pieces of that step, the forward block with the integral of
    /// its output appended is stepped exactly over each piece.
    fn predicted_mean_i4(&mut self, thf0: f64, thf1: f64, c0: f64, c1: f64, h: f64) -> f64 {
        let mut comparator = self.comparator.clone();
        comparator.step(
            thf1,
            2.0 * thf1 - thf0,
            c1,
            2.0 * c1 - c0,
            &mut self.pred_pulses,
        );
        let (amp, segs) = if self.p.mode == 1 {
            (self.p.pulse_amplitude, &self.pred_pulses)
        } else {
            let mut ff = self.flip_flop.clone();
            ff.apply(&self.pred_pulses, &mut self.pred_relay);
            (self.p.relay_output, &self.pred_relay)
        };
        let n = self.forward.order();
        self.forward_mean.x[..n].copy_from_slice(&self.forward.x);
        self.forward_mean.x[n] = 0.0;
        for seg in segs.iter() {
            self.forward_mean
                .step_zoh(amp * f64::from(seg.value), (seg.end - seg.start) * h);
        }
        self.forward_mean.x[n] / h
    }

    /// Integrator limits that keep the commanded speed in [ω_min, ω_max] at DC.
    fn integrator_limits(&self) -> (f64, f64) {
        let dc = self.p.a1 * self.p.k1 / 550.0;
        let c = self.p.current_per_speed;
        (
            (c * self.p.w_min - self.bias()) / dc,
            (c * self.p.w_max - self.bias()) / dc,
        )
    }

    /// Mode 3 with the 1963 power train: the drive current that makes the
    /// drive speed follow `w_cmd`, i.e. the feed-forward `current_per_speed`·ω_cmd
    /// plus a PI on the speed error ω_cmd − drive_speed (tachometer),
    /// `speed_kp` (1 + 1/(`speed_ti` s)). The error is taken linear over
    /// the step (exact integral). The current is limited to
    /// [0, 2·current_per_speed·ω_max] and the integral stops while it is.
    fn speed_loop(&mut self, w_cmd: f64, speed: f64, h: f64) -> f64 {
        let err = w_cmd - speed;
        let ff = self.p.current_per_speed * w_cmd;
        let hi = 2.0 * self.p.current_per_speed * self.p.w_max;
        let integral = self.speed_integral + 0.5 * (self.prev_speed_error + err) * h;
        self.prev_speed_error = err;
        let kp = self.p.speed_kp;
        let i = ff + kp * (err + integral / self.p.speed_ti);
        if i > hi || i < 0.0 {
            // Conditional integration: hold the integral at the limit.
            let i_lim = i.clamp(0.0, hi);
            if kp > 0.0 {
                let held = (i_lim - ff - kp * err) * self.p.speed_ti / kp;
                self.speed_integral = if i > hi {
                    held.min(self.speed_integral)
                } else {
                    held.max(self.speed_integral)
                };
            }
            i_lim
        } else {
            self.speed_integral = integral;
            i
        }
    }

    fn write_outputs(&self, v: &mut Values, current: f64, w_cmd: f64, w_meas: f64, e: f64) {
        v.set_real(Var::DriveCurrent, current);
        v.set_real(Var::DriveFrequency, w_cmd);
        let mass = if w_meas > 0.0 {
            self.p.k / (w_meas * w_meas)
        } else {
            0.0
        };
        v.set_real(Var::Mass, mass);
        v.set_real(Var::Frequency, w_meas / (2.0 * PI));
        v.set_real(Var::PhaseError, e);
        let in_range = w_meas >= self.p.w_min && w_meas <= self.p.w_max;
        v.set_boolean(
            Var::Locked,
            self.enabled && in_range && self.lock_mean < self.p.lock_phase,
        );
    }
}

impl Model for MassController {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "MassController",
        description:
            "Resonance mass-measuring controller (NAVWEPS Report 8354): sampling phase comparator \
                      with flip-flop and compensation, or continuous phase tracking; M = K/omega^2",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 60.0,
            step_size: 1e-3,
        },
    };

    fn new(values: &Values) -> Self {
        Self::build(Params::read(values))
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), ModelError> {
        let p = Params::validate(values)?;
        *self = Self::build(p);
        let (s, c) = (values.real(Var::ForceSin), values.real(Var::ForceCos));
        self.theta_raw = s.atan2(c);
        self.theta = self.theta_raw;
        let z = values.real(Var::ZSensor);
        self.prev_z = z;
        (self.prev_sin, self.prev_cos) = (s, c);
        let (zf, sf, cf) = self.tracking.settle(z, self.theta);
        self.theta_f_raw = sf.atan2(cf);
        self.theta_f = self.theta_f_raw;
        self.demod.update(start_time, self.theta_f, zf);
        self.prev_c = zf;
        let speed = values.real(Var::DriveSpeed);
        self.prev_speed = speed;
        self.prev_speed_error = self.p.w_start - speed;
        self.tach.set_steady_state(speed);
        let current = self.bias() - self.tach.output(speed);
        let w = self.p.w_start;
        self.write_outputs(values, current, w, w, 0.0);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, time: f64, h: f64) -> Result<(), ModelError> {
        if h.is_nan() || h <= 0.0 {
            return Err(ModelError::discard(format!(
                "communication step h = {h} must be > 0"
            )));
        }
        let z = v.real(Var::ZSensor);
        let (s, c) = (v.real(Var::ForceSin), v.real(Var::ForceCos));
        let speed = v.real(Var::DriveSpeed);
        let enable = v.boolean(Var::Enable);
        for (name, x) in [
            ("z_sensor", z),
            ("force_sin", s),
            ("force_cos", c),
            ("drive_speed", speed),
        ] {
            if !x.is_finite() {
                return Err(ModelError::discard(format!("{name} = {x} is not finite")));
            }
        }
        if enable && !self.enabled {
            self.lock_mean = FRAC_PI_2;
            if self.p.preload_on_enable && (self.p.mode == 1 || self.p.mode == 2) {
                self.preload_compensator();
            }
        }
        self.enabled = enable;

        // Force phase, unwrapped (needs |ω h| < π).
        let raw = if s == 0.0 && c == 0.0 {
            self.theta_raw
        } else {
            s.atan2(c)
        };
        let theta0 = self.theta;
        let theta1 = theta0 + wrap(raw - self.theta_raw);
        self.theta_raw = raw;
        self.theta = theta1;
        let w_phase = (theta1 - theta0) / h;

        // Tracking high-pass on z and, identically, on the references; the
        // comparator and the detector use the phase of the filtered
        // references (see `tracking_filter`).
        let (zf, sf, cf) = self.tracking.step(
            (self.prev_z, z),
            (self.prev_sin, s),
            (self.prev_cos, c),
            theta1 - theta0,
        );
        (self.prev_z, self.prev_sin, self.prev_cos) = (z, s, c);
        let raw_f = if sf == 0.0 && cf == 0.0 {
            self.theta_f_raw
        } else {
            sf.atan2(cf)
        };
        let thf0 = self.theta_f;
        let thf1 = thf0 + wrap(raw_f - self.theta_f_raw);
        self.theta_f_raw = raw_f;
        self.theta_f = thf1;
        // Displacement offset (mean over the last cycle) and mode-3 detector.
        self.demod.update(time + h, thf1, zf);
        let c1 = zf - self.demod.offset;
        let c0 = self.prev_c;
        self.prev_c = c1;

        let (w_lo, w_hi) = (self.p.w_min, self.p.w_max);
        let (current, w_cmd, w_meas, e) = match self.p.mode {
            1 | 2 => {
                self.comparator.step(thf0, thf1, c0, c1, &mut self.pulses);
                let (amp, segs) = if self.p.mode == 1 {
                    (self.p.pulse_amplitude, &self.pulses)
                } else {
                    self.flip_flop.apply(&self.pulses, &mut self.relay);
                    (self.p.relay_output, &self.relay)
                };
                let mut u_last = 0.0;
                let carry = self.p.hold_compensation == HOLD_STEP_MEAN_CARRY;
                if self.enabled && carry {
                    // The same exact pieces on the block with its output
                    // integral appended: the integral of the continuous i4
                    // over this step, against what the importer held.
                    let n = self.forward.order();
                    self.forward_mean.x[..n].copy_from_slice(&self.forward.x);
                    self.forward_mean.x[n] = 0.0;
                    for seg in segs.iter() {
                        u_last = amp * f64::from(seg.value);
                        self.forward_mean
                            .step_zoh(u_last, (seg.end - seg.start) * h);
                    }
                    self.forward.x.copy_from_slice(&self.forward_mean.x[..n]);
                    self.hold_error += self.forward_mean.x[n] - self.held_i4 * h;
                    let (lo, hi) = self.integrator_limits();
                    self.forward.x[0] = self.forward.x[0].clamp(lo, hi);
                } else if self.enabled {
                    for seg in segs.iter() {
                        u_last = amp * f64::from(seg.value);
                        self.forward.step_zoh(u_last, (seg.end - seg.start) * h);
                    }
                    let (lo, hi) = self.integrator_limits();
                    self.forward.x[0] = self.forward.x[0].clamp(lo, hi);
                } else {
                    self.forward.reset();
                    self.flip_flop.reset();
                }
                // The preamp saturates outside its linear range (Fig. 8).
                let lim = self.p.preamp_limit;
                let i4_lin = self.forward.output(u_last);
                let mut i4 = i4_lin.clamp(-lim, lim);
                let mut i7 = self.tach.step_foh(self.prev_speed, speed, h);
                let in_range = i4_lin.abs() < lim && self.enabled;
                let dspeed = (speed - self.prev_speed) / h;
                match self.p.hold_compensation {
                    HOLD_HALF_STEP => {
                        // Output half a step ahead (first order, the next
                        // step assumed as long as this one): the held value
                        // is the step's mean to second order between pulse
                        // edges.
                        let half = 0.5 * h;
                        if in_range {
                            i4 = (i4 + half * self.forward.output_rate(u_last, 0.0))
                                .clamp(-lim, lim);
                        }
                        i7 += half * self.tach.output_rate(speed, dspeed);
                    }
                    HOLD_STEP_MEAN | HOLD_STEP_MEAN_CARRY => {
                        if in_range {
                            let mut mean = self.predicted_mean_i4(thf0, thf1, c0, c1, h);
                            if carry {
                                // Return the hold error accumulated so far
                                // over the longest step seen: a step at
                                // most that long returns a fraction ≤ 1 of
                                // it, so a short step (cut at an event)
                                // followed by a long one never over-corrects.
                                self.h_nominal = self.h_nominal.max(h);
                                mean += self.hold_error / self.h_nominal;
                            }
                            i4 = mean.clamp(-lim, lim);
                        } else {
                            self.hold_error = 0.0;
                        }
                        self.held_i4 = i4;
                        self.tach_mean.x[..2].copy_from_slice(&self.tach.x);
                        self.tach_mean.x[2] = 0.0;
                        i7 = self.tach_mean.step_foh(speed, speed + dspeed * h, h) / h;
                    }
                    _ => {}
                }
                let i_cmd = self.bias() + i4;
                let w_cmd = (i_cmd / self.p.current_per_speed).clamp(w_lo, w_hi);
                (i_cmd - i7, w_cmd, speed, self.comparator.last_width)
            }
            _ => {
                let e1 = if self.demod.valid {
                    self.demod.phase_error.clamp(-FRAC_PI_2, FRAC_PI_2)
                } else {
                    0.0
                };
                let dw = if self.enabled {
                    let ws = self.p.w_start;
                    self.filter.step(self.prev_e, e1, h, w_lo - ws, w_hi - ws)
                } else {
                    self.filter.reset();
                    0.0
                };
                self.prev_e = e1;
                let w_cmd = self.p.w_start + dw;
                self.tach.step_foh(self.prev_speed, speed, h);
                let w_meas = if self.demod.frequency > 0.0 {
                    self.demod.frequency
                } else {
                    w_phase
                };
                let current = self.speed_loop(w_cmd, speed, h);
                (current, w_cmd, w_meas, e1)
            }
        };
        self.prev_speed = speed;
        let a = 1.0 - (-h / self.p.lock_time).exp();
        self.lock_mean += a * (e.abs() - self.lock_mean);
        self.write_outputs(v, current, w_cmd, w_meas, e);
        Ok(())
    }
}
