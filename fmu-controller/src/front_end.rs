//! The controller's front end, shared by every mode: the force phase θ
//! recovered from the sine–cosine potentiometer (the signals A = sin θ,
//! B = cos θ of eqs 15-18), the tracking high-pass on the displacement and
//! the references (`tracking_filter`), the displacement offset (the mean
//! over the last cycle, removed before the comparator, C of eqs 15-18) and
//! the synchronous phase detector of mode 3 (`phase_tracker`, eq 14).
//!
//! Each step gives a [`FrontEndOutput`]: the phases and the offset-free
//! displacement at both ends of the step, the detector's phase error and
//! its frequency estimate.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::phase_tracker::SynchronousDemodulator;
use crate::series::atan2_small;
use crate::tracking_filter::TrackingFilter;

/// What the front end gives the modes for one communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontEndOutput {
    /// Unwrapped force phase θ at the start and end of the step [rad].
    pub theta: (f64, f64),
    /// Mean force-phase rate over the step, Δθ/h [rad/s].
    pub w_phase: f64,
    /// The force phase θ at the end of the step wrapped into (−π, π] (0
    /// for sin = cos = 0) [rad].
    pub force_phase: f64,
    /// Unwrapped phase of the tracking-filtered references at the start and
    /// end of the step [rad]: the phase the comparator and the detector use.
    pub theta_f: (f64, f64),
    /// Filtered displacement with its offset removed, at the start and end
    /// of the step [m] (the comparator's C).
    pub c: (f64, f64),
    /// Synchronous detector: phase error e = 90° − φ [rad] (positive below
    /// resonance), `None` until half a cycle has been seen or with the
    /// detector off ([`FrontEnd::without_detector`]).
    pub phase_error: Option<f64>,
    /// Drive frequency from the detector's phase advance [rad/s]; 0 while
    /// unknown or with the detector off.
    pub w_detector: f64,
}

/// Front-end state: unwrapped phases, the tracking high-pass, the
/// demodulator and the previous samples.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrontEnd {
    tracking: TrackingFilter,
    demod: SynchronousDemodulator,
    /// Unwrapped force phase, the same wrapped into (−π, π] (the output's
    /// `force_phase`) and the last references not both zero.
    theta: f64,
    theta_raw: f64,
    ref_sin: f64,
    ref_cos: f64,
    /// Previous raw displacement and force references (tracking-filter inputs).
    prev_z: f64,
    prev_sin: f64,
    prev_cos: f64,
    /// Phase of the filtered references (unwrapped) and the last filtered
    /// references not both zero.
    theta_f: f64,
    filtered_sin: f64,
    filtered_cos: f64,
    /// Previous offset-free displacement.
    prev_c: f64,
}

/// `x` wrapped into (−π, π].
pub fn wrap(x: f64) -> f64 {
    let shifted = x + PI;
    // rem_euclid leaves a value in [0, 2π) as it is (the usual case, a
    // phase advance of one step).
    let y = if (0.0..2.0 * PI).contains(&shifted) {
        shifted
    } else {
        shifted.rem_euclid(2.0 * PI)
    } - PI;
    if y <= -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

/// The phase advance in (−π, π] from the pair (sin, cos) `from` to `to`
/// (neither both zero; any common or changing amplitude):
/// atan2(s₁c₀ − c₁s₀, c₁c₀ + s₁s₀) by [`atan2_small`] (a step of the
/// drive is 0.13 rad at 20 Hz and 1 ms).
#[inline(always)]
pub fn phase_advance(from: (f64, f64), to: (f64, f64)) -> f64 {
    let ((s0, c0), (s1, c1)) = (from, to);
    atan2_small(s1 * c0 - c1 * s0, c1 * c0 + s1 * s0)
}

/// The pair (s, c) scaled to unit length: (sin, cos) of its phase.
#[inline(always)]
fn unit_pair((s, c): (f64, f64)) -> (f64, f64) {
    let r = (s * s + c * c).sqrt();
    (s / r, c / r)
}

impl FrontEnd {
    /// A front end with a tracking high-pass of `order` sections, corner
    /// `corner` × the drive frequency (order 0: off).
    pub fn new(order: u32, corner: f64) -> Self {
        FrontEnd {
            tracking: TrackingFilter::new(order, corner),
            demod: SynchronousDemodulator::new(),
            theta: 0.0,
            theta_raw: 0.0,
            ref_sin: 0.0,
            ref_cos: 1.0,
            prev_z: 0.0,
            prev_sin: 0.0,
            prev_cos: 1.0,
            theta_f: 0.0,
            filtered_sin: 0.0,
            filtered_cos: 1.0,
            prev_c: 0.0,
        }
    }

    /// The same front end without the synchronous detector (its phase error
    /// and frequency): for the modes that take only the offset-free
    /// displacement (1 and 2), whose numbers it leaves bit for bit.
    pub fn without_detector(mut self) -> Self {
        self.demod = SynchronousDemodulator::offset_only();
        self
    }

    /// Starts at `start_time` from the displacement `z` and the references
    /// `s` = sin θ, `c` = cos θ (the high-pass settled on them).
    pub fn initialize(&mut self, z: f64, s: f64, c: f64, start_time: f64) {
        self.theta_raw = s.atan2(c);
        self.theta = self.theta_raw;
        self.prev_z = z;
        (self.prev_sin, self.prev_cos) = (s, c);
        if s != 0.0 || c != 0.0 {
            (self.ref_sin, self.ref_cos) = (s, c);
        }
        let (zf, sf, cf) = self.tracking.settle(z, self.theta);
        self.theta_f = sf.atan2(cf);
        if sf != 0.0 || cf != 0.0 {
            (self.filtered_sin, self.filtered_cos) = (sf, cf);
        }
        let unit = unit_pair((self.filtered_sin, self.filtered_cos));
        self.demod.update_at(start_time, self.theta_f, unit, zf);
        self.prev_c = zf;
    }

    /// Unwrapped force phase θ at the last communication point [rad].
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// One step of length `h` from `time`, with the inputs at its end.
    /// Needs |ω h| < π (the phase is unwrapped step to step).
    #[inline(always)]
    pub fn step(&mut self, z: f64, s: f64, c: f64, time: f64, h: f64) -> FrontEndOutput {
        // Force phase, unwrapped: advanced by the references' phase
        // advance since the last pair that was not zero (held while both
        // are zero, when the output's raw phase is 0).
        let theta0 = self.theta;
        let force_phase = if s == 0.0 && c == 0.0 {
            0.0
        } else {
            let d = phase_advance((self.ref_sin, self.ref_cos), (s, c));
            (self.ref_sin, self.ref_cos) = (s, c);
            self.theta += d;
            self.theta_raw = wrap(self.theta_raw + d);
            self.theta_raw
        };
        let theta1 = self.theta;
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
        let thf0 = self.theta_f;
        if sf != 0.0 || cf != 0.0 {
            self.theta_f += phase_advance((self.filtered_sin, self.filtered_cos), (sf, cf));
            (self.filtered_sin, self.filtered_cos) = (sf, cf);
        }
        let thf1 = self.theta_f;
        // Displacement offset (mean over the last cycle) and the detector.
        let unit = unit_pair((self.filtered_sin, self.filtered_cos));
        self.demod.update_at(time + h, thf1, unit, zf);
        let c1 = zf - self.demod.offset;
        let c0 = self.prev_c;
        self.prev_c = c1;
        FrontEndOutput {
            theta: (theta0, theta1),
            w_phase,
            force_phase,
            theta_f: (thf0, thf1),
            c: (c0, c1),
            phase_error: self.demod.valid.then_some(self.demod.phase_error),
            w_detector: self.demod.frequency,
        }
    }
}

/// Test support: the front end's output for a steady drive at `w` [rad/s]
/// (θ = w·t) with the offset-free displacement sin(θ − φ), over the step
/// from `t` to `t + h` (the detector's phase error 90° − φ).
#[cfg(test)]
pub(crate) fn steady_drive(w: f64, phi: f64, t: f64, h: f64) -> FrontEndOutput {
    let (th0, th1) = (w * t, w * (t + h));
    FrontEndOutput {
        theta: (th0, th1),
        w_phase: w,
        force_phase: th1.sin().atan2(th1.cos()),
        theta_f: (th0, th1),
        c: ((th0 - phi).sin(), (th1 - phi).sin()),
        phase_error: Some(std::f64::consts::FRAC_PI_2 - phi),
        w_detector: w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series against atan2 over advances up to its bound and beyond,
    /// from pairs of several amplitudes and phases: within 2 ulp of the
    /// advance (the products and the quotient each round once; the
    /// series' truncation is below 2e-17 of it), and equal to atan2
    /// beyond 0.2 rad, where atan2 is what it calls.
    #[test]
    fn phase_advance_is_atan2_of_the_advance() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let th0 = -3.0 + 0.003 * i as f64;
            let a = 1.0 + 0.25 * (i % 7) as f64;
            for j in 0..200 {
                let d = -0.25 + 0.0025 * j as f64;
                let (from, to) = (
                    (th0.sin(), th0.cos()),
                    (a * (th0 + d).sin(), a * (th0 + d).cos()),
                );
                let y = to.0 * from.1 - to.1 * from.0;
                let x = to.1 * from.1 + to.0 * from.0;
                let exact = y.atan2(x);
                let got = phase_advance(from, to);
                if y.abs() > 0.2 * x {
                    assert_eq!(got, exact);
                    continue;
                }
                let ulp = f64::EPSILON * exact.abs().max(f64::MIN_POSITIVE);
                let err = (got - exact).abs() / ulp;
                worst = worst.max(err);
                assert!(err <= 2.0, "advance {exact}: {got} is {err} ulp off");
            }
        }
        println!("phase_advance: worst {worst} ulp of atan2 within 0.2 rad");
    }
}
