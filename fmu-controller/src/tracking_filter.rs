//! Tracking high-pass on the displacement signal: rejects content far
//! below the drive frequency (a jetavator at 1-2 cps, the static sag, a
//! drifting offset) before the phase comparator (modes 1/2) and the
//! synchronous demodulator (mode 3), without biasing the measured phase.
//!
//! **The filter runs in the force phase θ, not in time.** Its transfer
//! function in the phase variable (s_θ = d/dθ) is
//!
//! ```text
//! H(s_θ) = (s_θ / (s_θ + a))ⁿ,   a = `corner` (fraction of the drive frequency)
//! ```
//!
//! For a steady drive at ω this is the time-domain high-pass
//! (s/(s + aω))ⁿ, whose corner follows the drive frequency: a content at Ω
//! is seen at ν = Ω/ω and attenuated by (ν/√(ν² + a²))ⁿ, and the drive
//! frequency itself is at ν = 1 whatever ω is.
//!
//! **The references pass the identical filter.** sin θ and cos θ are
//! filtered by the same discretized system as z (same states, same step
//! matrices), and the comparator and the demodulator use the phase of the
//! filtered pair, θf = atan2(filtered sin, filtered cos). In the phase
//! variable the references are exactly the unit-frequency phasor e^{jθ},
//! so θf = θ + ψ with ψ = arg H(j) = n·atan(a) (gain |H(j)| = (1 + a²)^(−n/2),
//! which atan2 ignores). The displacement's component at the drive
//! frequency is turned by exactly the same ψ, including the (small) phase
//! error of the discretization at a coarse step, which the analytical ψ
//! would not share: the relative phase of z behind the force is preserved
//! (no phase bias). Only changes of that phase reach the detector through
//! the filter's envelope lag, the phase slope −dψ/dν at ν = 1,
//! n·a/(1 + a²) radians of θ (n·a/((1 + a²) ω) seconds).
//!
//! **Discretization.** Within a communication step θ is taken linear in
//! time and z linear in time, so z is linear in θ; the filter is advanced
//! by the step's phase increment Δθ with the matrix exponential of the
//! first-order-hold augmented matrix (`blocks::StateSpace::step_foh`),
//! exact for that input, and the references likewise from their samples:
//! no dependence on the communication step beyond the inputs' own
//! interpolation. The reference channels start in the steady state of
//! e^{jθ} (no start-up transient).

use serde::{Deserialize, Serialize};

use crate::blocks::{Mat, StateSpace};

/// The tracking high-pass (see the module documentation): one block, three
/// channels (z, sin θ, cos θ) with identical discretization.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingFilter {
    /// n first-order sections s/(s + a) in series, in the phase variable;
    /// `None` when the filter is off (n = 0).
    ss: Option<StateSpace>,
    /// States of the z, sin and cos channels.
    xz: Vec<f64>,
    xs: Vec<f64>,
    xc: Vec<f64>,
    /// Phase lead ψ = n·atan(a) at the drive frequency [rad].
    pub phase: f64,
    /// Gain |H(j)| = (1 + a²)^(−n/2) at the drive frequency.
    pub gain: f64,
    /// Envelope lag n·a/(1 + a²) [rad of θ].
    pub lag: f64,
}

/// One section s/(s + a): x' = −a x + u, y = u − a x.
fn section(a: f64) -> StateSpace {
    let mut m = Mat::zeros(1);
    m.set(0, 0, -a);
    StateSpace::new(m, vec![1.0], vec![-a], 1.0)
}

/// Output of the filter at its current state for input `u`.
fn out(ss: &StateSpace, x: &[f64], u: f64) -> f64 {
    ss.c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>() + ss.d * u
}

impl TrackingFilter {
    /// `order` sections with corner `corner` (relative to the drive
    /// frequency); order 0 is a pass-through.
    pub fn new(order: u32, corner: f64) -> Self {
        let n = f64::from(order);
        let ss = (1..=order).fold(None, |acc: Option<StateSpace>, _| {
            Some(match acc {
                None => section(corner),
                Some(s) => s.then(&section(corner)),
            })
        });
        let k = order as usize;
        let (phase, gain, lag) = if ss.is_some() {
            (
                n * corner.atan(),
                (1.0 + corner * corner).powf(-0.5 * n),
                n * corner / (1.0 + corner * corner),
            )
        } else {
            (0.0, 1.0, 0.0)
        };
        TrackingFilter {
            ss,
            xz: vec![0.0; k],
            xs: vec![0.0; k],
            xc: vec![0.0; k],
            phase,
            gain,
            lag,
        }
    }

    /// Whether the filter is on.
    pub fn is_on(&self) -> bool {
        self.ss.is_some()
    }

    /// The filter as a state-space block in the phase variable (frequency
    /// response in units of the drive frequency).
    pub fn block(&self) -> Option<&StateSpace> {
        self.ss.as_ref()
    }

    /// Starts the filter in steady state: the z channel for a constant
    /// input `z` (output 0), the reference channels for the phasor e^{jθ}
    /// at phase `theta`. Returns (z, sin, cos) filtered.
    pub fn settle(&mut self, z: f64, theta: f64) -> (f64, f64, f64) {
        let Some(ss) = &mut self.ss else {
            return (z, theta.sin(), theta.cos());
        };
        ss.set_steady_state(z);
        self.xz.clone_from(&ss.x);
        let (vr, vi) = ss.phasor_state(1.0);
        let (s, c) = theta.sin_cos();
        self.xc = vr.iter().zip(&vi).map(|(r, i)| r * c - i * s).collect();
        self.xs = vr.iter().zip(&vi).map(|(r, i)| r * s + i * c).collect();
        (
            out(ss, &self.xz, z),
            out(ss, &self.xs, s),
            out(ss, &self.xc, c),
        )
    }

    /// Advances the three channels over a phase increment `dtheta` [rad]
    /// with each input going linearly (in θ) from its previous to its new
    /// value: z from `z.0` to `z.1`, sin θ from `s.0` to `s.1`, cos θ from
    /// `c.0` to `c.1`. Returns the filtered (z, sin, cos) at the end. A
    /// phase that does not advance leaves the states unchanged.
    pub fn step(
        &mut self,
        z: (f64, f64),
        s: (f64, f64),
        c: (f64, f64),
        dtheta: f64,
    ) -> (f64, f64, f64) {
        let Some(ss) = &mut self.ss else {
            return (z.1, s.1, c.1);
        };
        let mut run = |x: &mut Vec<f64>, u: (f64, f64)| {
            std::mem::swap(&mut ss.x, x);
            let y = if dtheta > 0.0 {
                ss.step_foh(u.0, u.1, dtheta)
            } else {
                ss.output(u.1)
            };
            std::mem::swap(&mut ss.x, x);
            y
        };
        // The same step matrices for the three channels (cached by Δθ).
        (
            run(&mut self.xz, z),
            run(&mut self.xs, s),
            run(&mut self.xc, c),
        )
    }
}
