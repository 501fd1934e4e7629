//! The multi-loop pilot of Fig. 2 (Adams & Goode 1969): the outer
//! translation pilot, eqs (13)/(14) (REFERENCE B4, low-confidence
//! reconstruction)
//!
//!   θ_raw = Kx (1 + Tx s)/(1 + Tl s) (x_command − x),
//!   θ_demand = θ_raw limited to ±pitch_limit,
//!
//! commanding the inner attitude pilot, eq (9) with REFERENCE B4's
//! numerator, δ = Kp (1 + T s)/(s + p)² (θ_demand − θ).
//!
//! # Stepping (exact)
//! Over a communication step the measured inputs x and θ are linear from
//! their values at the previous step to the present ones (the vehicle's
//! outputs at the end of the step); x_command is held at its present
//! value (a command set at a communication point is a step there). The
//! error e = x_command − x is then linear over the step and its rate e' is
//! the slope of that line, so the lead's output Kx (e + Tx e') is linear
//! too: the lead acts on the error as the pilot sees it, a step in
//! x_command passes through it as a step of Kx·Δx_command (its derivative,
//! an impulse, is not formed). The lag (if Tl > 0) and the inner pilot are
//! stepped exactly on that linear input. Where θ_raw crosses ±pitch_limit
//! inside a step, the crossing is found by bisection on the exact response
//! and the step is split there: within the limit the lag and the inner
//! pilot are one block driven by the lead's output, at the limit the inner
//! pilot is driven by the constant limit. The inner pilot is linear, so
//! its response to θ is a separate block on the linear θ. Further
//! crossings inside the same step are resolved the same way (at most
//! `MAX_PIECES` pieces a step). With Tl = 0 θ_raw is linear over a step,
//! so every crossing is found; with Tl > 0 a θ_raw that leaves the band
//! and comes back within one step (one extremum of the lag's response
//! inside it) is not seen.

use serde::{Deserialize, Serialize};

use crate::params::PilotParams;
use crate::transfer::{lag, lead_double_pole, StateSpace};

/// Most pieces a communication step is split into at limit crossings.
const MAX_PIECES: usize = 8;
/// Bisection steps on a crossing time (2⁻⁶⁰ of the step: below roundoff).
const BISECTIONS: usize = 60;

/// The measured and commanded signals of the translation task.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MultiLoopInputs {
    /// Commanded position [m].
    pub x_command: f64,
    /// Vehicle position [m].
    pub x: f64,
    /// Vehicle pitch attitude [rad].
    pub theta: f64,
}

/// The multi-loop pilot's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MultiLoopPilot {
    kx: f64,
    tx: f64,
    limit: f64,
    /// The outer lag 1/(1 + Tl s) (unit gain for Tl = 0), on Kx (e + Tx e').
    lag: StateSpace,
    /// The inner pilot's response to θ_demand.
    inner_demand: StateSpace,
    /// `lag` then `inner_demand` (states: lag's first), within the limit.
    lag_inner: StateSpace,
    /// The inner pilot's response to θ.
    inner_theta: StateSpace,
    prev_x: f64,
    prev_theta: f64,
    theta_demand: f64,
    delta: f64,
}

/// −1 below the limit band, 0 within it, 1 above.
fn region(raw: f64, limit: f64) -> i8 {
    if raw > limit {
        1
    } else if raw < -limit {
        -1
    } else {
        0
    }
}

impl MultiLoopPilot {
    /// The pilot at rest, seeing `inputs` at the start.
    pub fn new(p: &PilotParams, inputs: &MultiLoopInputs) -> Self {
        let l = lag(p.outer_lag);
        let inner = lead_double_pole(p.inner.gain, p.inner.lead, p.inner.pole);
        let mut s = MultiLoopPilot {
            kx: p.outer_gain,
            tx: p.outer_lead,
            limit: p.pitch_limit,
            lag_inner: l.then(&inner),
            lag: l,
            inner_demand: inner.clone(),
            inner_theta: inner,
            prev_x: inputs.x,
            prev_theta: inputs.theta,
            theta_demand: 0.0,
            delta: 0.0,
        };
        let raw = s.lag.output(s.kx * (inputs.x_command - inputs.x));
        s.theta_demand = raw.clamp(-s.limit, s.limit);
        s
    }

    /// The limited attitude command θ_demand [rad] at the present time.
    pub fn theta_demand(&self) -> f64 {
        self.theta_demand
    }

    /// The pilot's control δ at the present time.
    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// The lag's output after `dt` from state `x_lag`, its input going
    /// linearly from `ua` to `ub` (exact).
    fn raw_after(&self, x_lag: &[f64], ua: f64, ub: f64, dt: f64) -> f64 {
        let mut l = self.lag.clone();
        l.x.copy_from_slice(x_lag);
        l.step_foh(ua, ub, dt)
    }

    /// One piece [ta, tb] of a step in one region of the limit.
    fn piece(&mut self, ua: f64, ub: f64, dt: f64, region: i8) {
        if dt <= 0.0 {
            return;
        }
        if region == 0 {
            let n = self.lag.order();
            self.lag_inner.x[..n].copy_from_slice(&self.lag.x);
            self.lag_inner.x[n..].copy_from_slice(&self.inner_demand.x);
            self.lag_inner.step_foh(ua, ub, dt);
            self.lag.x.copy_from_slice(&self.lag_inner.x[..n]);
            self.inner_demand.x.copy_from_slice(&self.lag_inner.x[n..]);
        } else {
            self.lag.step_foh(ua, ub, dt);
            self.inner_demand
                .step_zoh(f64::from(region) * self.limit, dt);
        }
    }

    /// Advances by `h` to the present inputs (see the module comment).
    pub fn step(&mut self, inputs: &MultiLoopInputs, h: f64) {
        let e0 = inputs.x_command - self.prev_x;
        let e1 = inputs.x_command - inputs.x;
        let rate = (e1 - e0) / h;
        let (kx, tx, limit) = (self.kx, self.tx, self.limit);
        let u = |tau: f64| kx * (e0 + rate * tau + tx * rate);
        self.inner_theta.step_foh(self.prev_theta, inputs.theta, h);
        let mut ta = 0.0;
        let mut reg = region(self.lag.output(u(0.0)), limit);
        for _ in 0..MAX_PIECES {
            let x_lag = self.lag.x.clone();
            let raw_end = self.raw_after(&x_lag, u(ta), u(h), h - ta);
            let reg_end = region(raw_end, limit);
            if reg_end == reg {
                break;
            }
            // The first boundary on the way from `reg` to `reg_end`.
            let (boundary, next) = if reg == 0 {
                (f64::from(reg_end) * limit, reg_end)
            } else {
                (f64::from(reg) * limit, 0)
            };
            let side = |raw: f64| raw > boundary;
            let start_side = !side(raw_end);
            let (mut lo, mut hi) = (ta, h);
            for _ in 0..BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if side(self.raw_after(&x_lag, u(ta), u(mid), mid - ta)) == start_side {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            self.piece(u(ta), u(hi), hi - ta, reg);
            ta = hi;
            reg = next;
            if ta >= h {
                break;
            }
        }
        self.piece(u(ta), u(h), h - ta, reg);
        self.theta_demand = self.lag.output(u(h)).clamp(-limit, limit);
        self.delta = self.inner_demand.output(0.0) - self.inner_theta.output(0.0);
        self.prev_x = inputs.x;
        self.prev_theta = inputs.theta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pilot(limit: f64, lag: f64) -> MultiLoopPilot {
        let p = PilotParams {
            pitch_limit: limit,
            outer_lag: lag,
            ..PilotParams::DEFAULT
        };
        MultiLoopPilot::new(&p, &MultiLoopInputs::default())
    }

    /// A step of x_command passes through the pure lead as a step of
    /// Kx·Δx_command (no impulse), whatever the step length.
    #[test]
    fn command_step_passes_the_lead_as_a_step() {
        for h in [1e-3, 2e-2] {
            let mut m = pilot(10.0, 0.0);
            let inputs = MultiLoopInputs {
                x_command: 1.0,
                ..Default::default()
            };
            m.step(&inputs, h);
            let want = PilotParams::DEFAULT.outer_gain;
            assert!(
                (m.theta_demand() - want).abs() < 1e-15,
                "h {h}: {}",
                m.theta_demand()
            );
        }
    }

    /// With x moving at a constant speed v toward the command the lead
    /// gives Kx (e − Tx v), the error's rate from the interpolated input.
    #[test]
    fn lead_uses_the_rate_of_the_interpolated_error() {
        let (h, v) = (5e-3, 0.4);
        let mut m = pilot(10.0, 0.0);
        let p = PilotParams::DEFAULT;
        for k in 1..=100 {
            let x = v * h * f64::from(k);
            let inputs = MultiLoopInputs {
                x_command: 3.0,
                x,
                theta: 0.0,
            };
            m.step(&inputs, h);
            let want = p.outer_gain * ((3.0 - x) - p.outer_lead * v);
            assert!((m.theta_demand() - want).abs() < 1e-12, "step {k}");
        }
    }

    /// The limit holds θ_demand at ±pitch_limit, with and without the lag.
    #[test]
    fn limit_holds() {
        for lag in [0.0, 0.5] {
            let mut m = pilot(0.1, lag);
            let inputs = MultiLoopInputs {
                x_command: 100.0,
                ..Default::default()
            };
            for _ in 0..1000 {
                m.step(&inputs, 1e-2);
                assert!(m.theta_demand().abs() <= 0.1);
            }
            assert_eq!(m.theta_demand(), 0.1);
        }
    }
}
