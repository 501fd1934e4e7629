//! Mode 1, straight sampling (NAVWEPS Report 8354 Figs 6, 7, 13; the 1963
//! evaluation firing), and the forward path it shares with mode 2
//! (`relay`):
//!
//! ```text
//! comparator pulses (eqs 15-18) → K1/s → (s+1)²/((s+11)(s+50)) → A1 = i4
//! drive current = bias + i4 − i7,   i7 = K4 s(s+1)/(s+2)² · drive speed   (eq 37)
//! ```
//!
//! The bias is the current for the start frequency (the "51.5 mA bias" of
//! Fig. 6). Each communication step, the comparator's constant pieces are
//! fed exactly through the forward path (zero-order hold per piece), the
//! tachometer minor loop takes the drive speed linear over the step (a
//! piece or a step whose length does not recur, at an edge or an event, by
//! the exponential's series, `StateSpace::series_for_odd_steps`).
//! `hold_compensation` corrects the output for the importer's hold of
//! `drive_current` over the next step (see [`HoldCompensation`]).
//!
//! What feeds the integrator is a [`ComparatorDrive`]: the pulses
//! themselves times E ([`StraightSampling`], mode 1) or the flip-flop's ±F
//! (`relay::Relay`, mode 2).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::blocks::{integrator, lead_compensation, preamp, tach_minor_loop, StateSpace};
use crate::controller::DriveCommand;
use crate::front_end::FrontEndOutput;
use crate::phase_comparator::{PhaseComparator, Segment};

/// How the output held by the importer over the next step is corrected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HoldCompensation {
    /// The value at the communication point.
    None,
    /// Half a step ahead (first order, the next step as long as this one).
    HalfStep,
    /// The predicted mean of the forward path's output over the next step,
    /// its comparator edges included.
    StepMean,
    /// As `StepMean`, plus the carry of the last step's hold error.
    StepMeanCarry,
}

impl HoldCompensation {
    /// The setting for the parameter value 0-3.
    pub fn from_setting(setting: i32) -> Option<Self> {
        match setting {
            0 => Some(Self::None),
            1 => Some(Self::HalfStep),
            2 => Some(Self::StepMean),
            3 => Some(Self::StepMeanCarry),
            _ => None,
        }
    }
}

/// Settings of the sampling loops (modes 1 and 2), SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SamplingParams {
    /// Integrator gain K1 [1/s].
    pub k1: f64,
    /// Preamp gain A1 [A/V] and its output limit |i4| [A].
    pub a1: f64,
    pub preamp_limit: f64,
    /// Tachometer minor-loop gain K4 [A·s/rad].
    pub k4: f64,
    /// Control current per unit steady drive speed [A·s/rad].
    pub current_per_speed: f64,
    /// Start frequency (bias) and frequency range [rad/s].
    pub w_start: f64,
    pub w_min: f64,
    pub w_max: f64,
    /// On closing the loop, start the integrator and lead on their steady
    /// ramp ([`ForwardPath::preload`]).
    pub preload_on_enable: bool,
    pub hold: HoldCompensation,
}

/// What turns the comparator's pulses into the integrator's input.
pub trait ComparatorDrive: Clone {
    /// The integrator input's constant pieces over a step, in units of
    /// [`Self::amplitude`], from the comparator's pieces `pulses`
    /// (`scratch` may hold the result).
    fn pieces<'a>(&mut self, pulses: &'a [Segment], scratch: &'a mut Vec<Segment>)
        -> &'a [Segment];
    /// The input's amplitude [V].
    fn amplitude(&self) -> f64;
    /// On closing the loop: the mean input [V] that the last sampled phase
    /// error `e0` [rad] gives from now on (sets any state that implies).
    fn closing_input(&mut self, e0: f64) -> f64;
    /// While the loop is open.
    fn reset(&mut self);
}

/// Mode 1: the pulses times the pulse amplitude E; their mean is E·e/π for
/// a phase error e (two pulses of width e per cycle).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StraightSampling {
    /// E [V].
    pub pulse_amplitude: f64,
}

impl ComparatorDrive for StraightSampling {
    fn pieces<'a>(&mut self, pulses: &'a [Segment], _: &'a mut Vec<Segment>) -> &'a [Segment] {
        pulses
    }
    fn amplitude(&self) -> f64 {
        self.pulse_amplitude
    }
    fn closing_input(&mut self, e0: f64) -> f64 {
        self.pulse_amplitude * e0 / PI
    }
    fn reset(&mut self) {}
}

/// The forward path K1/s → (s+1)²/((s+11)(s+50)) → A1, with the integral
/// of its output appended in a copy (for the exact mean over a step).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ForwardPath {
    k1: f64,
    /// Integrator state first, then the lead's (controllable canonical form).
    block: StateSpace,
    with_integral: StateSpace,
}

impl ForwardPath {
    pub fn new(k1: f64, a1: f64) -> Self {
        let block = integrator(k1)
            .then(&lead_compensation())
            .then(&preamp(a1))
            .series_for_odd_steps();
        ForwardPath {
            k1,
            with_integral: block.with_output_integral().series_for_odd_steps(),
            block,
        }
    }

    /// Feeds the pieces `segs` (× `amp`) of a step of length `h` through
    /// `ss`; returns the last piece's input (0 without pieces).
    fn run(ss: &mut StateSpace, segs: &[Segment], amp: f64, h: f64) -> f64 {
        let mut u_last = 0.0;
        for seg in segs {
            u_last = amp * f64::from(seg.value);
            ss.advance_foh(u_last, u_last, (seg.end - seg.start) * h);
        }
        u_last
    }

    /// The copy with the output integral, at the present state and a zero
    /// integral.
    fn load_with_integral(&mut self) {
        let n = self.block.order();
        self.with_integral.x[..n].copy_from_slice(&self.block.x);
        self.with_integral.x[n] = 0.0;
    }

    /// One step; returns the last input.
    pub fn step(&mut self, segs: &[Segment], amp: f64, h: f64) -> f64 {
        Self::run(&mut self.block, segs, amp, h)
    }

    /// One step; returns the last input and the integral of the output over
    /// the step [A·s].
    pub fn step_with_integral(&mut self, segs: &[Segment], amp: f64, h: f64) -> (f64, f64) {
        self.load_with_integral();
        let u_last = Self::run(&mut self.with_integral, segs, amp, h);
        let n = self.block.order();
        self.block.x.copy_from_slice(&self.with_integral.x[..n]);
        (u_last, self.with_integral.x[n])
    }

    /// The mean output over a step of length `h` with the pieces `segs`,
    /// from the present state (which is left unchanged).
    pub fn mean_over(&mut self, segs: &[Segment], amp: f64, h: f64) -> f64 {
        self.load_with_integral();
        Self::run(&mut self.with_integral, segs, amp, h);
        self.with_integral.x[self.block.order()] / h
    }

    /// Output i4 [A] for the input `u`, and its rate for `u` changing at `du`.
    pub fn output(&self, u: f64) -> f64 {
        self.block.output(u)
    }
    pub fn output_rate(&self, u: f64, du: f64) -> f64 {
        self.block.output_rate(u, du)
    }

    pub fn reset(&mut self) {
        self.block.reset();
    }

    /// Keeps the integrator state in [lo, hi].
    pub fn limit_integrator(&mut self, lo: f64, hi: f64) {
        self.block.x[0] = self.block.x[0].clamp(lo, hi);
    }

    /// DC gain from the integrator state to i4 [A per unit state]: K1·A1/550.
    pub fn dc_gain(a1: f64, k1: f64) -> f64 {
        a1 * k1 / 550.0
    }

    /// The integrator K1/s and the lead (s+1)²/((s+11)(s+50)) set to their
    /// steady response to a constant input `u0` from now on: the
    /// integrator output at 0, ramping at r = K1·u0, and the lead's states
    /// on that ramp, so its output is r·(t + 1.889 s)/550 (1.889 s =
    /// 2 − 1/11 − 1/50, from the lead's zeros and poles). Without this the
    /// lead starts from rest and its high-frequency gain (550× its DC gain)
    /// turns the sudden ramp into a current pulse of ≈ A1·r·0.02 s, the
    /// "kick" on closing; with it the preamp current steps by A1·r·1.889/550
    /// (≈ 8 mA at K1 80, E 30 V, e 75°).
    pub fn preload(&mut self, u0: f64) {
        // Lead in controllable canonical form: z1' = z2, z2' = −550 z1 − 61 z2 + x;
        // for x = r t the particular solution is z1 = (r/550)(t − 61/550), z2 = r/550.
        let r = self.k1 * u0;
        self.block.x[0] = 0.0;
        self.block.x[1] = -61.0 * r / (550.0 * 550.0);
        self.block.x[2] = r / 550.0;
    }
}

/// The tachometer minor loop K4 s(s+1)/(s+2)² on the drive speed, with the
/// integral of its output appended in a copy.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tachometer {
    block: StateSpace,
    with_integral: StateSpace,
}

impl Tachometer {
    pub fn new(k4: f64) -> Self {
        let block = tach_minor_loop(k4).series_for_odd_steps();
        Tachometer {
            with_integral: block.with_output_integral().series_for_odd_steps(),
            block,
        }
    }

    /// At rest at the constant speed `speed`; returns the output i7 [A].
    pub fn settle(&mut self, speed: f64) -> f64 {
        self.block.set_steady_state(speed);
        self.block.output(speed)
    }

    /// One step with the speed linear from `w0` to `w1`; returns i7 at its end.
    pub fn step(&mut self, w0: f64, w1: f64, h: f64) -> f64 {
        self.block.step_foh(w0, w1, h)
    }

    /// Rate of i7 at the speed `w` changing at `dw`.
    pub fn output_rate(&self, w: f64, dw: f64) -> f64 {
        self.block.output_rate(w, dw)
    }

    /// Mean of i7 over the next step of length `h`, the speed going on
    /// from `w` at the rate `dw` (the present state is left unchanged).
    pub fn mean_over(&mut self, w: f64, dw: f64, h: f64) -> f64 {
        let n = self.block.order();
        self.with_integral.x[..n].copy_from_slice(&self.block.x);
        self.with_integral.x[n] = 0.0;
        self.with_integral.step_foh(w, w + dw * h, h) / h
    }
}

/// A sampling loop: the comparator, what it drives (`D`), the forward path
/// and the tachometer minor loop. `SamplingLoop<StraightSampling>` is mode
/// 1, `SamplingLoop<Relay>` mode 2.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SamplingLoop<D> {
    p: SamplingParams,
    comparator: PhaseComparator,
    drive: D,
    forward: ForwardPath,
    tach: Tachometer,
    /// `StepMeanCarry`: the i4 output at the last communication point (held
    /// by the importer over this step), the accumulated hold error
    /// ∫(i4 − held) dt [A·s] not yet returned, and the longest step seen
    /// (the horizon over which it is returned).
    held_i4: f64,
    hold_error: f64,
    h_nominal: f64,
    /// Drive speed at the last communication point [rad/s].
    prev_speed: f64,
    #[serde(skip)]
    pulses: Vec<Segment>,
    #[serde(skip)]
    pieces: Vec<Segment>,
    #[serde(skip)]
    pred_pulses: Vec<Segment>,
    #[serde(skip)]
    pred_pieces: Vec<Segment>,
}

/// Mode 1.
pub type StraightSamplingLoop = SamplingLoop<StraightSampling>;

impl<D: ComparatorDrive> SamplingLoop<D> {
    pub fn new(p: SamplingParams, drive: D) -> Self {
        SamplingLoop {
            comparator: PhaseComparator::new(),
            drive,
            forward: ForwardPath::new(p.k1, p.a1),
            tach: Tachometer::new(p.k4),
            held_i4: 0.0,
            hold_error: 0.0,
            h_nominal: 0.0,
            prev_speed: 0.0,
            pulses: Vec::new(),
            pieces: Vec::new(),
            pred_pulses: Vec::new(),
            pred_pieces: Vec::new(),
            p,
        }
    }

    /// Bias current for the start frequency [A].
    pub fn bias(&self) -> f64 {
        self.p.current_per_speed * self.p.w_start
    }

    /// The comparator (its last sampled error, sample count).
    pub fn comparator(&self) -> &PhaseComparator {
        &self.comparator
    }

    /// What the comparator drives (mode 1's pulses, mode 2's flip-flop).
    pub fn drive(&self) -> &D {
        &self.drive
    }

    /// At rest at the drive speed `speed`, loop open: the drive at the
    /// start frequency.
    pub fn initialize(&mut self, speed: f64) -> DriveCommand {
        self.prev_speed = speed;
        let i7 = self.tach.settle(speed);
        let w = self.p.w_start;
        DriveCommand {
            current: self.bias() - i7,
            w_cmd: w,
            w_meas: w,
            phase_error: 0.0,
        }
    }

    /// On closing the loop: with `preload_on_enable`, the forward path
    /// starts on its steady ramp for the comparator's last sampled error.
    pub fn close(&mut self) {
        if self.p.preload_on_enable {
            let u0 = self.drive.closing_input(self.comparator.last_width);
            self.forward.preload(u0);
        }
    }

    /// Integrator limits that keep the commanded speed in [ω_min, ω_max] at DC.
    fn integrator_limits(&self) -> (f64, f64) {
        let dc = ForwardPath::dc_gain(self.p.a1, self.p.k1);
        let c = self.p.current_per_speed;
        (
            (c * self.p.w_min - self.bias()) / dc,
            (c * self.p.w_max - self.bias()) / dc,
        )
    }

    /// `StepMean`: the mean of i4 over the next communication step, which
    /// an importer's zero-order hold must carry so that its integral equals
    /// the continuous signal's. The loop is run forward over the step from
    /// its present state on predicted inputs: the filtered force phase goes
    /// on at this step's rate, the offset-free displacement on its chord
    /// through this step (its zero crossing is then located to third order
    /// in ω·h: a sinusoid has no curvature at its zero), the next step as
    /// long as this one (`h`).
    fn predicted_mean_i4(&mut self, fe: &FrontEndOutput, h: f64) -> f64 {
        let ((thf0, thf1), (c0, c1)) = (fe.theta_f, fe.c);
        let mut comparator = self.comparator.clone();
        comparator.step(
            thf1,
            2.0 * thf1 - thf0,
            c1,
            2.0 * c1 - c0,
            &mut self.pred_pulses,
        );
        let mut drive = self.drive.clone();
        let amp = drive.amplitude();
        let segs = drive.pieces(&self.pred_pulses, &mut self.pred_pieces);
        self.forward.mean_over(segs, amp, h)
    }

    /// One communication step of length `h` with the front end's `fe` and
    /// the drive speed `speed` at its end; `enabled`: loop closed.
    pub fn step(&mut self, fe: &FrontEndOutput, speed: f64, enabled: bool, h: f64) -> DriveCommand {
        let ((thf0, thf1), (c0, c1)) = (fe.theta_f, fe.c);
        self.comparator.step(thf0, thf1, c0, c1, &mut self.pulses);
        let amp = self.drive.amplitude();
        let segs = self.drive.pieces(&self.pulses, &mut self.pieces);
        let mut u_last = 0.0;
        let carry = self.p.hold == HoldCompensation::StepMeanCarry;
        if enabled && carry {
            // The integral of the continuous i4 over this step, against
            // what the importer held.
            let (u, integral) = self.forward.step_with_integral(segs, amp, h);
            u_last = u;
            self.hold_error += integral - self.held_i4 * h;
            let (lo, hi) = self.integrator_limits();
            self.forward.limit_integrator(lo, hi);
        } else if enabled {
            u_last = self.forward.step(segs, amp, h);
            let (lo, hi) = self.integrator_limits();
            self.forward.limit_integrator(lo, hi);
        } else {
            self.forward.reset();
            self.drive.reset();
        }
        // The preamp saturates outside its linear range (Fig. 8).
        let lim = self.p.preamp_limit;
        let i4_lin = self.forward.output(u_last);
        let mut i4 = i4_lin.clamp(-lim, lim);
        let mut i7 = self.tach.step(self.prev_speed, speed, h);
        let in_range = i4_lin.abs() < lim && enabled;
        let dspeed = (speed - self.prev_speed) / h;
        match self.p.hold {
            HoldCompensation::HalfStep => {
                // Half a step ahead: the held value is the step's mean to
                // second order between pulse edges.
                let half = 0.5 * h;
                if in_range {
                    i4 = (i4 + half * self.forward.output_rate(u_last, 0.0)).clamp(-lim, lim);
                }
                i7 += half * self.tach.output_rate(speed, dspeed);
            }
            HoldCompensation::StepMean | HoldCompensation::StepMeanCarry => {
                if in_range {
                    let mut mean = self.predicted_mean_i4(fe, h);
                    if carry {
                        // Return the hold error accumulated so far over the
                        // longest step seen: a step at most that long
                        // returns a fraction ≤ 1 of it, so a short step (cut
                        // at an event) followed by a long one never
                        // over-corrects.
                        self.h_nominal = self.h_nominal.max(h);
                        mean += self.hold_error / self.h_nominal;
                    }
                    i4 = mean.clamp(-lim, lim);
                } else {
                    self.hold_error = 0.0;
                }
                self.held_i4 = i4;
                i7 = self.tach.mean_over(speed, dspeed, h);
            }
            HoldCompensation::None => {}
        }
        self.prev_speed = speed;
        let i_cmd = self.bias() + i4;
        let w_cmd = (i_cmd / self.p.current_per_speed).clamp(self.p.w_min, self.p.w_max);
        DriveCommand {
            current: i_cmd - i7,
            w_cmd,
            w_meas: speed,
            phase_error: self.comparator.last_width,
        }
    }
}

/// Test support: the sampling loop's settings on the live stand (the
/// FMU's defaults, started at 10.55 cps), without hold compensation.
#[cfg(test)]
pub(crate) fn live_params() -> SamplingParams {
    SamplingParams {
        k1: 80.0,
        a1: 3e-3,
        preamp_limit: 0.05,
        k4: 10.8e-3,
        current_per_speed: 1.68 / 3000.0,
        w_start: 2.0 * PI * 10.55,
        w_min: 2.0 * PI * 8.0,
        w_max: 2.0 * PI * 20.0,
        preload_on_enable: true,
        hold: HoldCompensation::None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front_end::steady_drive;
    use std::f64::consts::FRAC_PI_2;

    /// Mode 1 with the pulse amplitude E = 30 V.
    fn straight(p: SamplingParams) -> StraightSamplingLoop {
        SamplingLoop::new(
            p,
            StraightSampling {
                pulse_amplitude: 30.0,
            },
        )
    }

    /// Runs `n` steps of `h` with the loop open at a steady lag φ, then
    /// one closed step; returns the loop and the current before/after.
    fn close_after_open(preload: bool, phi: f64) -> (StraightSamplingLoop, f64, f64) {
        let p = SamplingParams {
            preload_on_enable: preload,
            ..live_params()
        };
        let w = p.w_start;
        let mut l = straight(p);
        let h = 1e-4;
        let mut cmd = l.initialize(w);
        let n = 2000;
        for k in 0..n {
            cmd = l.step(&steady_drive(w, phi, k as f64 * h, h), w, false, h);
        }
        let before = cmd.current;
        l.close();
        let after = l.step(&steady_drive(w, phi, n as f64 * h, h), w, true, h);
        (l, before, after.current)
    }

    #[test]
    fn open_loop_samples_the_phase_error_and_holds_the_bias() {
        // A steady lag of 15° below 90°: both pulses per cycle are e = 75°
        // wide; the drive stays at the bias current (tachometer at rest).
        let phi = 15f64.to_radians();
        let (l, before, _) = close_after_open(true, phi);
        let e = l.comparator().last_width;
        // 1e-7 rad: the zero crossing of C is located on the chord of each
        // step, an error of order (ω h)³ (ω h = 0.0066).
        assert!((e - (FRAC_PI_2 - phi)).abs() < 1e-7, "e = {e}");
        // 0.2 s = 2.1 cycles of 10.55 Hz, two pulses each.
        assert!(l.comparator().samples >= 4);
        // 1e-12 A: rounding of the tachometer's steps at rest.
        assert!((before - l.bias()).abs() < 1e-12, "{before}");
    }

    #[test]
    fn preload_puts_the_forward_path_on_its_steady_ramp() {
        // Preloaded for the input u0 and fed u0: the output is the steady
        // ramp A1·K1·u0·(t + 1.889 s)/550 from the first instant (1.889 s =
        // 2 − 1/11 − 1/50). From rest the lead's high-frequency gain (550×
        // its DC gain) passes the ramp as A1·K1·u0·t at first: the "kick",
        // tens of mA above the steady ramp within the lead's 0.1 s.
        let (k1, a1, u0) = (80.0, 3e-3, 12.5);
        let tau = 2.0 - 1.0 / 11.0 - 1.0 / 50.0;
        let ramp = |t: f64| a1 * k1 * u0 * (t + tau) / 550.0;
        let piece = [Segment {
            start: 0.0,
            end: 1.0,
            value: 1,
        }];
        let mut pre = ForwardPath::new(k1, a1);
        pre.preload(u0);
        let mut rest = ForwardPath::new(k1, a1);
        let h = 1e-3;
        let mut worst = 0.0f64;
        let mut kick = 0.0f64;
        for k in 1..=1000 {
            pre.step(&piece, u0, h);
            rest.step(&piece, u0, h);
            let t = k as f64 * h;
            worst = worst.max((pre.output(u0) / ramp(t) - 1.0).abs());
            kick = kick.max(rest.output(u0) - ramp(t));
        }
        println!(
            "preloaded forward path: max |i4/ramp - 1| over 1 s = {worst:.1e}; from rest, up to {:.2} mA above the ramp",
            1e3 * kick
        );
        // 1e-12: rounding of 1000 exact steps.
        assert!(worst < 1e-12);
        // 10 mA: a fifth of the preamp's 50 mA range.
        assert!(kick > 0.01);
    }

    #[test]
    fn closing_with_and_without_preload() {
        // Closing at e = 75° (u0 = E e/π): after the first closed step of h
        // the preload adds its state's response, A1·K1·u0·(1.889 − 549 h)/550
        // to first order in h (the lead's output moves at −549·K1·u0/550
        // from the preloaded state with no input); without the preload the
        // current is continuous at closing: one step of pulses adds at most
        // A1·K1·E·h through the lead's unit high-frequency gain.
        let phi = 15f64.to_radians();
        let u0 = 30.0 * (FRAC_PI_2 - phi) / PI;
        let p = live_params();
        let h = 1e-4;
        let expected = p.a1 * p.k1 * u0 * (2.0 - 1.0 / 11.0 - 1.0 / 50.0 - 549.0 * h) / 550.0;
        let (_, before, with) = close_after_open(true, phi);
        let (_, _, without) = close_after_open(false, phi);
        println!(
            "closing at e = 75 deg: preload adds {:.4} mA (expected {:.4} mA); without, the current moves {:.4} mA",
            1e3 * (with - without),
            1e3 * expected,
            1e3 * (without - before)
        );
        // 1e-3: the second-order term, 59·K1·u0·h²/2 against 1.889·K1·u0: 1e-4.
        assert!(((with - without) / expected - 1.0).abs() < 1e-3);
        assert!((without - before).abs() <= p.a1 * p.k1 * 30.0 * h);
    }

    #[test]
    fn integrator_limited_to_the_frequency_range() {
        // The phase error held at +90° for 20 s: the integrator stops at the
        // limit for ω_max (wound up it would be at 20 s × 15 V = 300 against
        // the limit's 76), the command stays at or below ω_max (the pulses
        // ripple through the lead while the integrator is pinned).
        // Reversed to −90°, it comes down within a second.
        let p = live_params();
        let w = p.w_start;
        let mut l = straight(p);
        let h = 1e-3;
        l.initialize(w);
        let n = 20_000;
        let (mut top, mut sum) = (0.0f64, 0.0);
        for k in 0..n {
            let cmd = l.step(&steady_drive(w, 0.0, k as f64 * h, h), w, true, h);
            top = top.max(cmd.w_cmd);
            if k >= n - 1000 {
                sum += cmd.w_cmd;
            }
        }
        let mean = sum / 1000.0;
        let mut cmd = l.step(&steady_drive(w, PI, n as f64 * h, h), w, true, h);
        for k in n + 1..n + 1000 {
            cmd = l.step(&steady_drive(w, PI, k as f64 * h, h), w, true, h);
        }
        println!(
            "after 20 s at +90 deg: w_cmd max {top:.3}, mean over the last s {mean:.3} rad/s (w_max {:.3}); 1 s at -90 deg: {:.3}",
            p.w_max, cmd.w_cmd
        );
        assert!(top <= p.w_max);
        // 5 %: the ripple of the pulses (21 per s, ±2 %) about the limit.
        assert!(mean > 0.95 * p.w_max);
        assert!(cmd.w_cmd < 0.9 * p.w_max, "{}", cmd.w_cmd);
    }
}
