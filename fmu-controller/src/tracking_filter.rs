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
//! by the step's phase increment Δθ with its exact first-order-hold
//! transition, and the references likewise from their samples: no
//! dependence on the communication step beyond the inputs' own
//! interpolation. Δθ changes every step, so the transition is in closed
//! form ([`Cascade`]): the n identical sections make A = −a·I + N with N
//! nilpotent, e^(Aσ) = e^(−aσ) Σ_{k<n} N^k σ^k/k!, and the hold integrals
//! are scalar series in aΔθ. The reference channels start in the steady
//! state of e^{jθ} (no start-up transient).

use serde::{Deserialize, Serialize};

use crate::blocks::{Mat, StateSpace};

/// The tracking high-pass (see the module documentation): one block, three
/// channels (z, sin θ, cos θ) with identical discretization.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingFilter {
    /// n first-order sections s/(s + a) in series, in the phase variable;
    /// `None` when the filter is off (n = 0).
    ss: Option<StateSpace>,
    /// States of the z, sin and cos channels (the first `n` of each).
    xz: [f64; MAX_ORDER],
    xs: [f64; MAX_ORDER],
    xc: [f64; MAX_ORDER],
    /// Phase lead ψ = n·atan(a) at the drive frequency [rad].
    pub phase: f64,
    /// Gain |H(j)| = (1 + a²)^(−n/2) at the drive frequency.
    pub gain: f64,
    /// Envelope lag n·a/(1 + a²) [rad of θ].
    pub lag: f64,
    /// The closed-form transition of `ss`.
    cascade: Option<Cascade>,
}

/// Largest filter order.
const MAX_ORDER: usize = 4;

/// Terms of the series of [`Cascade::transition`]: at |z| ≤ 1 the 20th is
/// below 1/20! = 4e-19 of the sum.
const TERMS: usize = 20;

/// Terms of the series for |z| ≤ 1/16.
const SHORT: usize = 11;

/// F_k(z), G_k(z), k < [`MAX_ORDER`] (all of them: the orders side by
/// side, a wide register's lanes), by Horner on the first `T`
/// coefficients of [`SERIES`] (as [`SERIES_BY_TERM`]).
#[inline(always)]
fn horner<const T: usize>(z: f64, f: &mut [f64], g: &mut [f64]) {
    let (mut s0, mut s1) = ([0.0; MAX_ORDER], [0.0; MAX_ORDER]);
    for m in (0..T).rev() {
        let (c0, c1) = (&SERIES_BY_TERM[0][m], &SERIES_BY_TERM[1][m]);
        for k in 0..MAX_ORDER {
            s0[k] = s0[k] * z + c0[k];
            s1[k] = s1[k] * z + c1[k];
        }
    }
    f[..MAX_ORDER].copy_from_slice(&s0);
    g[..MAX_ORDER].copy_from_slice(&s1);
}

/// [`SERIES`] with the orders innermost: `[series][m][k]`.
const SERIES_BY_TERM: [[[f64; MAX_ORDER]; TERMS]; 2] = by_term(&SERIES);

const fn by_term(c: &Series) -> [[[f64; MAX_ORDER]; TERMS]; 2] {
    let mut t = [[[0.0; MAX_ORDER]; TERMS]; 2];
    let mut s = 0;
    while s < 2 {
        let mut m = 0;
        while m < TERMS {
            let mut k = 0;
            while k < MAX_ORDER {
                t[s][m][k] = c[s][k][m];
                k += 1;
            }
            m += 1;
        }
        s += 1;
    }
    t
}

/// The coefficients 1/(m! k! (m+k+1)) and 1/(m! k! (m+k+1)(m+k+2)) of the
/// series F_k(z), G_k(z) in z^m, k < [`MAX_ORDER`], m < [`TERMS`].
type Series = [[[f64; TERMS]; MAX_ORDER]; 2];
const SERIES: Series = series();

const fn series() -> Series {
    let mut c = [[[0.0; TERMS]; MAX_ORDER]; 2];
    let mut k = 0;
    while k < MAX_ORDER {
        let mut kf = 1.0;
        let mut i = 2;
        while i <= k {
            kf *= i as f64;
            i += 1;
        }
        let mut mf = 1.0;
        let mut m = 0;
        while m < TERMS {
            if m > 0 {
                mf *= m as f64;
            }
            let r = (m + k + 1) as f64;
            c[0][k][m] = 1.0 / (mf * kf * r);
            c[1][k][m] = 1.0 / (mf * kf * r * (r + 1.0));
            m += 1;
        }
        k += 1;
    }
    c
}

/// (Φ, Γ0, Γ1) of [`Cascade::transition`], Φ row-major with stride n.
pub type Transition = (
    [f64; MAX_ORDER * MAX_ORDER],
    [f64; MAX_ORDER],
    [f64; MAX_ORDER],
);

/// The exact first-order-hold transition of a block x' = A x + B u with
/// A = λI + N, N strictly lower triangular (so N^n = 0), for any step Δ:
///
/// ```text
/// Φ  = e^(λΔ) Σ_{k<n} N^k Δ^k/k!
/// Γ0 = ∫_0^Δ e^(Aσ) dσ B          = Σ_k N^k B Δ^(k+1) Σ_m z^m/(m! k! (m+k+1))
/// Γ1 = (1/Δ) ∫_0^Δ e^(Aσ)(Δ−σ) dσ B = Σ_k N^k B Δ^(k+1) Σ_m z^m/(m! k! (m+k+1)(m+k+2))
/// ```
///
/// with z = λΔ; x(Δ) = Φ x + Γ0 u0 + Γ1 (u1 − u0) for u linear from u0 to
/// u1, as `StateSpace::step_foh` (which computes the same matrices by the
/// exponential of the augmented matrix).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cascade {
    n: usize,
    lambda: f64,
    /// N^k, k < n (row-major n×n; zero for k ≥ n).
    n_pow: [[f64; MAX_ORDER * MAX_ORDER]; MAX_ORDER],
    /// N^k B, k < n (zero for k ≥ n).
    n_pow_b: [[f64; MAX_ORDER]; MAX_ORDER],
}

impl Cascade {
    /// The decomposition of `ss`; `None` if its A is not λI + N with N
    /// strictly lower triangular, or it is larger than [`MAX_ORDER`].
    pub fn new(ss: &StateSpace) -> Option<Self> {
        let n = ss.order();
        if n == 0 || n > MAX_ORDER {
            return None;
        }
        let lambda = ss.a.get(0, 0);
        let mut nil = [0.0; MAX_ORDER * MAX_ORDER];
        for i in 0..n {
            for j in 0..n {
                let v = ss.a.get(i, j);
                if (i == j && v != lambda) || (j > i && v != 0.0) {
                    return None;
                }
                if j < i {
                    nil[i * n + j] = v;
                }
            }
        }
        let mut power = [0.0; MAX_ORDER * MAX_ORDER];
        for i in 0..n {
            power[i * n + i] = 1.0;
        }
        let mut n_pow = [[0.0; MAX_ORDER * MAX_ORDER]; MAX_ORDER];
        let mut n_pow_b = [[0.0; MAX_ORDER]; MAX_ORDER];
        for k in 0..n {
            let mut pb = [0.0; MAX_ORDER];
            for (i, v) in pb.iter_mut().enumerate().take(n) {
                *v = (0..n).map(|j| power[i * n + j] * ss.b[j]).sum();
            }
            n_pow[k] = power;
            n_pow_b[k] = pb;
            let mut next = [0.0; MAX_ORDER * MAX_ORDER];
            for i in 0..n {
                for j in 0..n {
                    next[i * n + j] = (0..n).map(|k| power[i * n + k] * nil[k * n + j]).sum();
                }
            }
            power = next;
        }
        Some(Cascade {
            n,
            lambda,
            n_pow,
            n_pow_b,
        })
    }

    /// (Φ, Γ0, Γ1) for a step of `dt` (row-major Φ).
    pub fn transition(&self, dt: f64) -> Transition {
        match self.n {
            1 => self.transition_fixed::<1>(dt),
            2 => self.transition_fixed::<2>(dt),
            3 => self.transition_fixed::<3>(dt),
            _ => self.transition_fixed::<MAX_ORDER>(dt),
        }
    }

    /// [`Self::transition`] for n = N (the loops unrolled).
    #[inline(always)]
    fn transition_fixed<const N: usize>(&self, dt: f64) -> Transition {
        let n = N;
        let z = self.lambda * dt;
        let e = z.exp();
        let (mut phi, mut g0, mut g1) = (
            [0.0; MAX_ORDER * MAX_ORDER],
            [0.0; MAX_ORDER],
            [0.0; MAX_ORDER],
        );
        // F_k = ∫_0^1 e^(zτ) τ^k/k! dτ (the Γ0 sums) and G_k = F_k − (k+1)F_(k+1)
        // (the Γ1 sums): the series ([`SERIES`]) for |z| ≤ 1, else the
        // recurrence F_k = (e^z/k! − F_(k−1))/z, F_0 = (e^z − 1)/z, which
        // damps its rounding for |z| > 1.
        let (mut f, mut g) = ([0.0; MAX_ORDER + 1], [0.0; MAX_ORDER]);
        if z.abs() <= 1.0 / 16.0 {
            // The usual step (aΔθ = 0.03-0.06 at the default corner): the
            // terms to z^(SHORT−1); |z|^SHORT/SHORT! < 2e-21 there, and the
            // coefficients fall at least as 1/m! while each sum is at least
            // e^(−|z|) of its first term, so the rest is below 1e-20 of it.
            horner::<SHORT>(z, &mut f, &mut g);
        } else if z.abs() <= 1.0 {
            horner::<TERMS>(z, &mut f, &mut g);
        } else {
            f[0] = (e - 1.0) / z;
            let mut fact = 1.0;
            for k in 1..=n {
                fact *= k as f64;
                f[k] = (e / fact - f[k - 1]) / z;
            }
            for k in 0..n {
                g[k] = f[k] - (k + 1) as f64 * f[k + 1];
            }
        }
        // Φ's Σ N^k dt^k/k!, and dt^(k+1) for the Γs. N^k is zero but
        // where i − j ≥ k (N strictly lower triangular), N⁰ = I but on its
        // diagonal: the terms of those zeros, ±0 added to sums that start
        // at +0, are left out (the same sums to the bit).
        let (n_pow, n_pow_b) = (&self.n_pow, &self.n_pow_b);
        let mut pk = 1.0;
        let mut dk = dt;
        for k in 0..n {
            let ek = e * pk;
            for i in k..n {
                let first = if k == 0 { i } else { 0 };
                for j in first..=i - k {
                    phi[i * n + j] += ek * n_pow[k][i * n + j];
                }
                g0[i] += dk * f[k] * n_pow_b[k][i];
                g1[i] += dk * g[k] * n_pow_b[k][i];
            }
            pk *= dt / (k + 1) as f64;
            dk *= dt;
        }
        (phi, g0, g1)
    }
}

/// The three channels `x` over a phase increment `dtheta` with the inputs
/// `u` (from, to) by the closed-form transition of `cascade` (n = N, the
/// same transition for all three); their outputs at the end.
#[inline(always)]
fn channels<const N: usize>(
    cascade: &Cascade,
    ss: &StateSpace,
    x: [&mut [f64; MAX_ORDER]; 3],
    u: [(f64, f64); 3],
    dtheta: f64,
) -> [f64; 3] {
    let (phi, g0, g1) = cascade.transition_fixed::<N>(dtheta);
    let c: &[f64; N] = ss.c[..N].try_into().expect("N outputs");
    let [xz, xs, xc] = x;
    let [uz, us, uc] = u;
    let step =
        &|x: &mut [f64; MAX_ORDER], u: (f64, f64)| channel::<N>(&phi, &g0, &g1, c, ss.d, x, u);
    [step(xz, uz), step(xs, us), step(xc, uc)]
}

/// One channel of [`channels`]: `x ← Φ x + Γ0 u0 + Γ1 (u1 − u0)` (each
/// entry's sum in the order of the row), the output `C x + D u1`.
#[inline(always)]
fn channel<const N: usize>(
    phi: &[f64; MAX_ORDER * MAX_ORDER],
    g0: &[f64; MAX_ORDER],
    g1: &[f64; MAX_ORDER],
    c: &[f64; N],
    d: f64,
    x: &mut [f64; MAX_ORDER],
    u: (f64, f64),
) -> f64 {
    let x: &mut [f64; N] = (&mut x[..N]).try_into().expect("N states");
    let du = u.1 - u.0;
    let mut next = [0.0; N];
    for (i, v) in next.iter_mut().enumerate() {
        *v = g0[i] * u.0 + g1[i] * du;
        for (j, xj) in x.iter().enumerate() {
            *v += phi[i * N + j] * xj;
        }
    }
    *x = next;
    c.iter().zip(x.iter()).map(|(c, x)| c * x).sum::<f64>() + d * u.1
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
            cascade: ss.as_ref().and_then(Cascade::new),
            ss,
            xz: [0.0; MAX_ORDER],
            xs: [0.0; MAX_ORDER],
            xc: [0.0; MAX_ORDER],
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
        let (vr, vi) = ss.phasor_state(1.0);
        let (s, c) = theta.sin_cos();
        for (i, x) in ss.x.iter().enumerate() {
            self.xz[i] = *x;
            self.xc[i] = vr[i] * c - vi[i] * s;
            self.xs[i] = vr[i] * s + vi[i] * c;
        }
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
    #[inline(always)]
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
        if let (Some(cascade), true) = (&self.cascade, dtheta > 0.0) {
            let x = [&mut self.xz, &mut self.xs, &mut self.xc];
            let u = [z, s, c];
            let y = match cascade.n {
                1 => channels::<1>(cascade, ss, x, u, dtheta),
                2 => channels::<2>(cascade, ss, x, u, dtheta),
                3 => channels::<3>(cascade, ss, x, u, dtheta),
                _ => channels::<MAX_ORDER>(cascade, ss, x, u, dtheta),
            };
            return (y[0], y[1], y[2]);
        }
        // Each channel's states through the block's (given back after).
        let swap = |ss: &mut StateSpace, x: &mut [f64; MAX_ORDER]| {
            for (a, b) in ss.x.iter_mut().zip(x.iter_mut()) {
                std::mem::swap(a, b);
            }
        };
        let mut run = |x: &mut [f64; MAX_ORDER], u: (f64, f64)| {
            swap(ss, x);
            let y = if dtheta > 0.0 {
                ss.step_foh(u.0, u.1, dtheta)
            } else {
                ss.output(u.1)
            };
            swap(ss, x);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_transition_matches_the_augmented_exponential() {
        let mut worst = 0.0f64;
        for order in 1..=MAX_ORDER as u32 {
            for corner in [1e-3, 0.2, 1.0, 10.0] {
                for dtheta in [1e-4, 0.068, 0.5, 3.0] {
                    let mut f = TrackingFilter::new(order, corner);
                    let ss = f.ss.clone().expect("on");
                    let x0: Vec<f64> = (0..order).map(|i| 0.3 - 0.7 * i as f64).collect();
                    f.xz[..x0.len()].copy_from_slice(&x0);
                    let (y, _, _) = f.step((0.4, -1.1), (0.0, 0.0), (1.0, 1.0), dtheta);
                    let mut reference = ss;
                    reference.x = x0;
                    let r = reference.step_foh(0.4, -1.1, dtheta);
                    let scale = 1.0f64.max(r.abs());
                    worst = worst.max((y - r).abs() / scale);
                    for (a, b) in f.xz.iter().zip(&reference.x) {
                        worst = worst.max((a - b).abs() / 1.0f64.max(b.abs()));
                    }
                }
            }
        }
        println!("closed form vs augmented exponential: largest difference {worst:.2e}");
        // Both exact to rounding (a few ulps of O(1) entries); 1e-12 leaves
        // room for the rounding of either at aΔθ up to 30.
        assert!(worst < 1e-12, "{worst:e}");
    }
}
