//! Change points of M(t) in mode 4 (issue 8, irregular burning): a step
//! of the translational mass (a chunk expelled) detected on the equation
//! error of eq (54), M Z'' + C Z' + Kc ψ + Cc ψ' = F − K Z, and the fits
//! re-fitted with the step so that `mass` jumps.
//!
//! **Equation error against a delayed model.** e = L[F − KZ] − φᵀϑ with ϑ
//! one combined estimate, the oldest kept (`DELAY` old), carried along its
//! rates over the whole window: it has seen none of the samples after any
//! candidate change time t_c. A step d of M at t_c adds d·(φ_M − f_c) to
//! e, f_c = L[Z''·1(t < t_c)], the filter's memory of Z'' before the
//! change: the free response of L[Z]'s state at t_c less the response to
//! the impulses Z(t_c)δ' + Z'(t_c)δ that cutting Z at t_c adds (a state
//! correction, `truncated_state`; Z and Z' from a fit of the heave's two
//! tones over the last `HEAVE_MEMORY`, [`HeaveFit`]). Without the impulses
//! the step's signature has an extra jump in quadrature (≈ 2iωẐ·d beside
//! the slope −ω²Ẑ·d below), and the fitted size comes out short by a
//! fraction that falls only as the slope grows (`tests/mode4.rs`,
//! `chunk_size_without_noise`).
//!
//! **Output error from the equation error.** e is colored: the sensor noise
//! enters as (K − Mω²)n, small at the resonant drive, large off it. Its
//! complex envelope at the drive tone, E = 2e·e^(−iθ) (θ the drive phase,
//! from the noise-free references), integrated, I_e(t) = ∫E dt, is the
//! output error in envelope form: the noise (iωC + 2Mω d/dt)N_Z integrates
//! to about 2Mω·N_Z(t), white, while a step adds d·I_S(t), I_S =
//! ∫2(φ_M − f_c)e^(−iθ)dt, growing as the resonant response does.
//!
//! **The test.** Every `TEST_EVERY` grid times (a grid of `GRID`
//! seconds), for changes at grid times `LAG_MIN`-`LAG_MAX` back (a step,
//! or a ramp of `RAMPS` grid steps: the mean of the steps at its grid
//! times), a least-squares fit over [t − `LAG_MAX` − `PRE`, t] of I_e =
//! c₀ + c₁τ + c₂τ² (complex: the slowly varying model error) + b·I_Φ (an
//! error of M through the whole window, the drive's changes included) +
//! d·I_S (the change; the other unknowns continuous). The statistic is d̂
//! over its least-squares scatter (the residual variance learnt while
//! nothing changes) over its own learnt scatter per lag and duration (the
//! residuals are correlated; a plain mean while learning, then clipped at
//! 3σ). A loss of mass above `Z_FIRE` is a step, at the hypothesis of the
//! largest likelihood.
//!
//! **The size.** For `REFINE` seconds after the detection, at every grid
//! time, the change is fitted again against the model of the detection
//! (held), with all data from `PRE` before it to the present: every start
//! `LAG_MIN`-`LAG_MAX` before the detection and every duration of 1 to
//! `RMAX` grid steps ending by the present, the shape of the largest
//! likelihood re-fitted (the previous one undone). The shape is the
//! information that limits the size early: from 0.1 s of data the size's
//! Cramér–Rao bound is about four times larger with the start and
//! duration unknown than with them known (`tests/mode4.rs`).
//!
//! **The re-fit.** Each fit's normal equations are sums over samples,
//! carried and aged linearly. In terms of the post-change M every sample
//! satisfies y + Σₖ dₖ·(fₖ − φ_M)·1(t > tₖ) + D·φ_M over the sub-steps
//! (dₖ, tₖ) of total D: b ← b + D·A e_M + Σ w ζ·(that correction) over
//! the samples since the first sub-step (replayed from a buffer into an
//! empty copy of the fit). With all other unknowns continuous this moves M
//! by D and leaves the rest; the rate line's past samples are moved by D
//! alike (it keeps its slope). The samples absorbed after a re-fit carry
//! the same correction until L has forgotten the change (`tail`: the fits
//! take y + Σ dₖ fₖ).

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use super::{cholesky_solve_unrolled, cholesky_unrolled, IvFit, RateFit, SvFilterBank, CH_Z, NP};
use nalgebra::{SMatrix, SVector};

/// Age of the model the equation error is taken against, s (≥ `LAG_MAX`).
pub const DELAY: f64 = 0.08;
/// Grid of the test (the candidate change times and the tests), s: a
/// fifth of the chunk's 50 ms, a tenth of the 0.1 s in which a step must
/// show; the cost of a test and of the candidates' upkeep per second falls
/// as its square.
pub const GRID: f64 = 0.01;
/// Grid steps from one test to the next while detecting (a step's
/// re-estimate runs at every grid time): every change time 20-80 ms back
/// is tested 3 or 4 times instead of 7, the detection up to one grid step
/// later (the chunk's 69-79 ms at every grid time leaves room for one
/// below its 0.1 s). A test costs about 10k instructions (the window's
/// sums over its 29 grid samples, the candidates' products with the
/// baseline, the hypotheses): at every grid time 60 % of the detector's
/// cost; the candidates' upkeep stays at every grid time. The other cuts: a
/// screen on the baseline's residual, which bounds every hypothesis's
/// statistic (a column explains at most the residual's sum of squares),
/// would skip the hypotheses whose statistics learn the slots' scatters
/// at every test; fewer hypotheses per test would leave out lags (change
/// times tested unevenly) or ramps (the chunk's shape), and are a third
/// of a test's cost.
pub const TEST_EVERY: usize = 2;
/// Time from one test to the next while detecting, s.
const TEST_INTERVAL: f64 = GRID * TEST_EVERY as f64;
/// Lags of the candidate change times behind the present, s.
pub const LAG_MIN: f64 = 0.02;
pub const LAG_MAX: f64 = 0.08;
/// Data before the candidate change time the fit spans, s.
pub const PRE: f64 = 0.2;
/// Time after a detection over which the step is re-estimated with the
/// data since (against the model of the detection, held), s.
pub const REFINE: f64 = 0.2;
/// Scatters of d̂ above which a step is declared.
pub const Z_FIRE: f64 = 7.0;
/// Scatters at which the learning of the scatter clips d̂.
const Z_LEARN: f64 = 3.0;
/// Time constant of the learnt scatter, s.
const LEARN_MEMORY: f64 = 5.0;
/// Learning time before the test is armed, s.
const LEARN_TIME: f64 = LEARN_MEMORY;
const NLAG: usize = 7;
/// Unknowns of the local fit: c₀, c₁, c₂ (re, im), b, d (index `D`).
const NU: usize = 8;
const D: usize = NU - 1;
/// Durations of the change the test tries, in grid steps: a step, and
/// ramps (a chunk leaves over a time of its own) of 30 and 50 ms.
const RAMPS: [usize; 3] = [1, 3, 5];
/// The longest duration of a re-estimated change, grid steps (80 ms): the
/// candidates whose products a candidate keeps.
const RMAX: usize = 8;

/// The fit's unknowns without the change's: the baseline (c₀, c₁, c₂, b).
type Base = SVector<f64, D>;

/// One sample as the fits absorbed it (what the replay needs; the drive
/// phase is that of `reference`, as the estimator takes it).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Absorbed {
    t: f64,
    h: f64,
    phi: [f64; NP],
    reference: [f64; 4],
    forget: f64,
}

/// A detected step of M: its size (normalized to the estimator's mass
/// scale), its start, its duration (grid steps) and the statistic.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    pub d: f64,
    pub t_c: f64,
    pub ramp: usize,
    pub z: f64,
}

/// See [`StepDetector`]: y, φ₀..φ₇, tφ₀, tφ₂, tφ₄, tφ₆.
type Ints = [[f64; 2]; 13];

/// A candidate change time: the Z channel's filter state there (`x0`),
/// and run on without input (`x`, L's response to the samples before
/// t_c), and the step's regressor integrated since, I_S = ∫2(φ_M −
/// free)e^(−iθ)dt, at each grid time after t_c. The sums the local fits
/// take of I_S are kept as the grid samples come: per component (re, im)
/// Σ I_S, Σ (t_j − t_c) I_S, Σ (t_j − t_c)² I_S and Σ (I_Φ,j − I_Φ(t_c))
/// I_S, and the products Σ I_S·I_S' with the `RMAX` candidates from it on.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Candidate {
    tc: f64,
    x0: [f64; 6],
    x: SVector<f64, 6>,
    is: [f64; 2],
    at_grid: Vec<[f64; 2]>,
    ip: [f64; 2],
    sums: [[f64; 4]; 2],
    gram: [f64; RMAX],
}

/// The detector (see the module documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StepDetector {
    memory: f64,
    /// Combined normalized estimates of the last `DELAY` (time, ϑ).
    models: VecDeque<(f64, [f64; NP])>,
    /// The integrals ∫2u e^(−iθ)dt (re, im) of u = y, the regressors φᵢ
    /// and t·φ of the four values' regressors: I_e of any model linear in
    /// time is a combination of them.
    int: Ints,
    /// Grid samples (t, the integrals) and the candidates at grid times.
    grid: VecDeque<(f64, Ints)>,
    cands: VecDeque<Candidate>,
    next_grid: f64,
    /// Grid times to the next test while detecting (`TEST_EVERY`).
    to_test: usize,
    samples: VecDeque<Absorbed>,
    /// The steps since the last grid time, common to all candidates: their
    /// composed discretization Φ, Σ (e₄ᵀΦ)ᵀ·2h e^(−iθ)·wc² (re, im: the
    /// free response's integral is xᵀ of it, x a candidate's state at the
    /// grid time) and Σ φ_M·2h e^(−iθ).
    seg_phi: Segment,
    seg_free: [SVector<f64, 6>; 2],
    seg_phi_m: [f64; 2],
    /// Learnt residual variance of I_e per grid sample (absolute), and
    /// mean square of the statistic per lag; the learning time so far.
    res_var: f64,
    z2: [[f64; NLAG]; RAMPS.len()],
    z2_count: [[u32; NLAG]; RAMPS.len()],
    learnt: f64,
    /// No test before this time (after a change: until the window refills).
    holdoff_until: f64,
    /// The staircase applied (candidate times, sizes) while the step is
    /// refined (`REFINE` after its detection), and the detection time.
    applied: Option<Vec<(f64, f64)>>,
    detected_at: f64,
    /// The model the window is taken against while a step is refined (the
    /// oldest at the detection).
    frozen: Option<(f64, [f64; NP])>,
    /// The heave's tones, for Z' at a candidate time.
    heave: HeaveFit,
    /// The free response a re-fitted step leaves in the samples after it
    /// (state of the Z channel, weighted), and the norm at which it ends.
    tail: Option<(SVector<f64, 6>, f64)>,
    /// Buffers kept from test to test (no state): a left candidate's
    /// `at_grid`, the window's data, the candidates' products, the
    /// residual variances of the test's steps.
    #[serde(skip)]
    spare: Vec<[f64; 2]>,
    #[serde(skip)]
    ys: Vec<[f64; 2]>,
    #[serde(skip)]
    per: Vec<(Base, f64, f64)>,
    #[serde(skip)]
    pre: Vec<[f64; RMAX]>,
}

/// The fraction of its start at which the free response of a step (the
/// samples' correction after the re-fit) is dropped.
const TAIL_DECAY: f64 = 1e-6;

/// What the hypotheses of a test share (see [`StepDetector::test`]): the
/// candidates, the prefix sums of their products, their products with the
/// baseline, the scale of the window and its baseline fit's figures.
struct Hypotheses<'a> {
    cands: &'a [Candidate],
    pre: &'a [[f64; RMAX]],
    per: &'a [(Base, f64, f64)],
    sphi: f64,
    ridge: f64,
    yy: f64,
    uu: f64,
    dof: f64,
}

impl Hypotheses<'_> {
    /// The change over nr grid steps from candidate c (the mean of the
    /// steps of nr candidates): d̂, its variance and the residual variance
    /// per sample (absolute), from its Schur complement.
    #[inline(always)]
    fn eval(&self, c: usize, nr: usize) -> Option<(f64, f64, f64)> {
        let sc = 1.0 / (nr as f64 * self.sphi);
        let mut ss = 0.0;
        let mut wq = Base::zeros();
        let (mut wu, mut sy) = (0.0, 0.0);
        let cands = self.cands[c..c + nr].iter();
        let pre = self.pre[c..c + nr].iter();
        for (m, ((cand, pre), (a, b, e))) in cands.zip(pre).zip(&self.per[c..c + nr]).enumerate() {
            ss += cand.gram[0] + 2.0 * pre[nr - m - 1];
            wq += a;
            wu += b;
            sy += e;
        }
        let schur = ss * sc * sc + self.ridge - wq.norm_squared() * sc * sc;
        // Positive and finite (NaN fails both; two comparisons, not a
        // test of the number's class).
        if !(schur > 0.0 && schur <= f64::MAX) {
            return None;
        }
        let smy = (sy - wu) * sc;
        let d = smy / schur;
        // d̂ in units of the mass scale (the step column and the data
        // both over sphi), the residuals absolute.
        let rss = (self.yy - self.uu - smy * d).max(0.0) / self.dof * self.sphi * self.sphi;
        Some((d, 1.0 / schur, rss))
    }
}

/// The composed discretization of the steps since the last grid time:
/// while they all had one length (within `SAME_STEP`, relative), the
/// powers Φ, Φ², … of the first one's discretization, kept from segment to
/// segment, else the explicit product.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Segment {
    powers: Vec<SMatrix<f64, 6, 6>>,
    /// The step of `powers`, the steps so far, the explicit product.
    h: f64,
    n: usize,
    explicit: Option<SMatrix<f64, 6, 6>>,
}

/// The most powers a [`Segment`] keeps (steps of a grid interval: 100 at
/// 0.1 ms).
const MAX_POWERS: usize = 128;

/// Steps within this relative difference share their powers: a master
/// that counts time in ticks hands steps t(k+1) − t(k) that differ in the
/// last bits (1 ms at 8 s: 1.2e-12 apart, beyond the bank's reuse of a
/// discretization), whose discretizations then differ by about as much
/// (Φ(h + δ) = Φ(h)(I + Aδ) + O(δ²); the free responses the candidates
/// take from them too, 1e-12 of responses that the test weighs against
/// the sensor noise).
const SAME_STEP: f64 = 1e-9;

impl Segment {
    /// Appends the step the bank took with `d`: the product so far.
    #[inline(always)]
    fn step(&mut self, d: &super::Discretization) -> &SMatrix<f64, 6, 6> {
        let same = (d.h - self.h).abs() <= SAME_STEP * self.h;
        if self.n == 0 && !same {
            self.powers.clear();
            self.h = d.h;
        }
        let same = self.n == 0 || same;
        if let Some(p) = &mut self.explicit {
            *p = d.phi * *p;
        } else if !same || self.n >= MAX_POWERS {
            self.explicit = Some(d.phi * self.product());
        } else if self.powers.len() <= self.n {
            let next = match self.powers.last() {
                Some(p) => d.phi * p,
                None => d.phi,
            };
            self.powers.push(next);
        }
        self.n += 1;
        match &self.explicit {
            Some(p) => p,
            None => &self.powers[self.n - 1],
        }
    }

    /// The product of the steps so far.
    fn product(&self) -> SMatrix<f64, 6, 6> {
        match (&self.explicit, self.n) {
            (Some(p), _) => *p,
            (None, 0) => SMatrix::identity(),
            (None, n) => self.powers[n - 1],
        }
    }

    fn reset(&mut self) {
        self.n = 0;
        self.explicit = None;
    }
}

/// Memory of [`HeaveFit`], s.
const HEAVE_MEMORY: f64 = 0.2;

/// The measured heave over the last `HEAVE_MEMORY` (weights decaying per
/// grid step) fitted as c₀ + c₁ sin θ + c₂ cos θ + c₃ sin θp + c₄ cos θp
/// (θ, θp the drive's and the probe's phases, from the references):
/// Z' = ω(c₁ cos θ − c₂ sin θ) + ωp(c₃ cos θp − c₄ sin θp) at the
/// present, ω and ωp from the phases' advance over the last step.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct HeaveFit {
    /// Σ q qᵀ (upper triangle by rows) and Σ q z.
    qq: [f64; 15],
    qz: [f64; 5],
    /// The references of the last two samples and the last step.
    reference: [[f64; 4]; 2],
    h: f64,
}

impl HeaveFit {
    #[inline(always)]
    fn absorb(&mut self, h: f64, z: f64, reference: &[f64; 4]) {
        let q = [1.0, reference[0], reference[1], reference[2], reference[3]];
        // Row 0 (q₀ = 1: the products are q itself, bit for bit).
        for (a, q) in self.qq[..5].iter_mut().zip(q) {
            *a += q;
        }
        let mut k = 5;
        for i in 1..5 {
            for j in i..5 {
                self.qq[k] += q[i] * q[j];
                k += 1;
            }
        }
        for (a, q) in self.qz.iter_mut().zip(q) {
            *a += q * z;
        }
        self.reference = [self.reference[1], *reference];
        self.h = h;
    }

    /// Ages the sums by `dt`.
    #[inline(always)]
    fn age(&mut self, dt: f64) {
        let f = (-dt / HEAVE_MEMORY).exp();
        self.qq
            .iter_mut()
            .chain(self.qz.iter_mut())
            .for_each(|x| *x *= f);
    }

    /// Z and Z' at the last sample (zero without a fit).
    #[inline(always)]
    fn value_and_rate(&self) -> (f64, f64) {
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        let mut k = 0;
        for i in 0..5 {
            for j in i..5 {
                a[(i, j)] = self.qq[k];
                a[(j, i)] = self.qq[k];
                k += 1;
            }
        }
        let ridge = 1e-9 * a.diagonal().max();
        // a + ridge·I (the entries off the diagonal gain nothing: none is
        // −0).
        let mut l = a;
        for i in 0..5 {
            l[(i, i)] += ridge;
        }
        if !cholesky_unrolled(&mut l.data.0) {
            return (0.0, 0.0);
        }
        let c = cholesky_solve_unrolled(&l.data.0, self.qz);
        let [r0, r1] = self.reference;
        // The phase advance over the last step of a (sin, cos) pair.
        let w = |i: usize| {
            let (s0, c0, s1, c1) = (r0[i], r0[i + 1], r1[i], r1[i + 1]);
            (s1 * c0 - c1 * s0).atan2(c1 * c0 + s1 * s0) / self.h
        };
        let (w, wp) = (w(0), w(2));
        let z = c[0] + c[1] * r1[0] + c[2] * r1[1] + c[3] * r1[2] + c[4] * r1[3];
        let dz = w * (c[1] * r1[1] - c[2] * r1[0]) + wp * (c[3] * r1[3] - c[4] * r1[2]);
        (z, dz)
    }
}

/// A re-fit to apply: from `t_first` on, per sample absorbed since, the
/// correction of its equation Σₖ dₖ·(freeₖ − φ_M)·1(t > tₖ) over the
/// sub-steps (dₖ, tₖ), the total change of the mass (normalized), and
/// where the step now ends.
pub struct Correction {
    pub t_first: f64,
    pub y: Vec<f64>,
    pub total: f64,
    /// The last sub-step's time of the step as now estimated.
    pub t_end: f64,
}

/// The window's sums of the test (see [`StepDetector::test`]): of the
/// polynomial block (the same for re and im) Σ τ⁰..τ⁴, per power of τ the
/// (re, im) of the b column's and of the data's, and Σ x_b², Σ x_b y,
/// Σ y² (re then im).
#[derive(Debug)]
struct Window {
    pp: [f64; 5],
    pb: [[f64; 2]; 3],
    py: [[f64; 2]; 3],
    bb: f64,
    by: f64,
    yy: f64,
}

impl Window {
    /// The sums over the grid samples against the model of `coef`, the
    /// data y = (I_e − `ie0`)/`sphi` written to `ys`, x_b = (I_Φ −
    /// `ip0`)/`sphi`, τ = (t_j − t)/`PRE`.
    #[inline(always)]
    fn sums(
        grid: &VecDeque<(f64, Ints)>,
        t: f64,
        coef: &[[f64; 3]; NP / 2],
        ie0: [f64; 2],
        ip0: [f64; 2],
        sphi: f64,
        ys: &mut [[f64; 2]],
    ) -> Self {
        #[cfg(target_arch = "x86_64")]
        return Self::sums_sse2(grid, t, coef, ie0, ip0, sphi, ys);
        #[cfg(not(target_arch = "x86_64"))]
        return Self::sums_scalar(grid, t, coef, ie0, ip0, sphi, ys);
    }

    /// [`Window::sums`], one number at a time.
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    fn sums_scalar(
        grid: &VecDeque<(f64, Ints)>,
        t: f64,
        coef: &[[f64; 3]; NP / 2],
        ie0: [f64; 2],
        ip0: [f64; 2],
        sphi: f64,
        ys: &mut [[f64; 2]],
    ) -> Self {
        let mut w = Window {
            pp: [0.0; 5],
            pb: [[0.0; 2]; 3],
            py: [[0.0; 2]; 3],
            bb: 0.0,
            by: 0.0,
            yy: 0.0,
        };
        for ((tj, g), yj) in grid.iter().zip(ys.iter_mut()) {
            let tau = (tj - t) / PRE;
            let ie = StepDetector::ie(g, coef);
            let pw = [1.0, tau, tau * tau];
            w.pp[0] += 1.0;
            w.pp[1] += tau;
            w.pp[2] += pw[2];
            w.pp[3] += pw[2] * tau;
            w.pp[4] += pw[2] * pw[2];
            let y = [(ie[0] - ie0[0]) / sphi, (ie[1] - ie0[1]) / sphi];
            let xb = [(g[1][0] - ip0[0]) / sphi, (g[1][1] - ip0[1]) / sphi];
            for ((pb, py), pw) in w.pb.iter_mut().zip(&mut w.py).zip(pw) {
                for k in 0..2 {
                    pb[k] += pw * xb[k];
                    py[k] += pw * y[k];
                }
            }
            for k in 0..2 {
                w.bb += xb[k] * xb[k];
                w.by += xb[k] * y[k];
                w.yy += y[k] * y[k];
            }
            *yj = y;
        }
        w
    }

    /// [`Window::sums`] with (re, im) in one SSE2 register: the same
    /// operations on each, the same numbers bit for bit (no fused
    /// multiply-add; 1·x = x).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn sums_sse2(
        grid: &VecDeque<(f64, Ints)>,
        t: f64,
        coef: &[[f64; 3]; NP / 2],
        ie0: [f64; 2],
        ip0: [f64; 2],
        sphi: f64,
        ys: &mut [[f64; 2]],
    ) -> Self {
        // SAFETY: SSE2 is part of the x86_64 baseline: every x86_64 CPU
        // has it (no memory is accessed through pointers here).
        #[allow(unused_unsafe)]
        unsafe {
            use std::arch::x86_64::*;
            let ld = |a: &[f64; 2]| _mm_set_pd(a[1], a[0]);
            let lo = |v: __m128d| _mm_cvtsd_f64(v);
            let hi = |v: __m128d| _mm_cvtsd_f64(_mm_unpackhi_pd(v, v));
            let c: [[__m128d; 3]; NP / 2] =
                std::array::from_fn(|p| std::array::from_fn(|i| _mm_set1_pd(coef[p][i])));
            let (ie0, ip0, sphi) = (ld(&ie0), ld(&ip0), _mm_set1_pd(sphi));
            let mut pp = [0.0; 5];
            let (mut pb, mut py) = ([_mm_setzero_pd(); 3], [_mm_setzero_pd(); 3]);
            let (mut bb, mut by, mut yy) = (0.0, 0.0, 0.0);
            // The deque's two slices in turn (a tight loop over each):
            // the data, the sums of the powers of τ, the other sums (three
            // loops: each one's numbers fit the registers).
            let (g1, g2) = grid.as_slices();
            let (y1, y2) = ys.split_at_mut(g1.len().min(ys.len()));
            for (part, ys) in [(g1, &mut *y1), (g2, &mut *y2)] {
                for ((_, g), yj) in part.iter().zip(ys.iter_mut()) {
                    let mut e = ld(&g[0]);
                    for (p, c) in c.iter().enumerate() {
                        let m = _mm_add_pd(
                            _mm_add_pd(
                                _mm_mul_pd(c[0], ld(&g[1 + 2 * p])),
                                _mm_mul_pd(c[1], ld(&g[9 + p])),
                            ),
                            _mm_mul_pd(c[2], ld(&g[2 + 2 * p])),
                        );
                        e = _mm_sub_pd(e, m);
                    }
                    let y = _mm_div_pd(_mm_sub_pd(e, ie0), sphi);
                    *yj = [lo(y), hi(y)];
                }
            }
            for part in [g1, g2] {
                for (tj, _) in part {
                    let tau = (tj - t) / PRE;
                    let tau2 = tau * tau;
                    pp[0] += 1.0;
                    pp[1] += tau;
                    pp[2] += tau2;
                    pp[3] += tau2 * tau;
                    pp[4] += tau2 * tau2;
                }
            }
            for (part, ys) in [(g1, &*y1), (g2, &*y2)] {
                for ((tj, g), yj) in part.iter().zip(ys) {
                    let tau = (tj - t) / PRE;
                    let tau2 = tau * tau;
                    let y = ld(yj);
                    let xb = _mm_div_pd(_mm_sub_pd(ld(&g[1]), ip0), sphi);
                    let (t1, t2) = (_mm_set1_pd(tau), _mm_set1_pd(tau2));
                    pb[0] = _mm_add_pd(pb[0], xb);
                    pb[1] = _mm_add_pd(pb[1], _mm_mul_pd(t1, xb));
                    pb[2] = _mm_add_pd(pb[2], _mm_mul_pd(t2, xb));
                    py[0] = _mm_add_pd(py[0], y);
                    py[1] = _mm_add_pd(py[1], _mm_mul_pd(t1, y));
                    py[2] = _mm_add_pd(py[2], _mm_mul_pd(t2, y));
                    let (xx, xy, y2) = (_mm_mul_pd(xb, xb), _mm_mul_pd(xb, y), _mm_mul_pd(y, y));
                    bb = bb + lo(xx) + hi(xx);
                    by = by + lo(xy) + hi(xy);
                    yy = yy + lo(y2) + hi(y2);
                }
            }
            Window {
                pp,
                pb: pb.map(|v| [lo(v), hi(v)]),
                py: py.map(|v| [lo(v), hi(v)]),
                bb,
                by,
                yy,
            }
        }
    }
}

impl StepDetector {
    pub fn new(memory: f64) -> Self {
        StepDetector {
            memory,
            models: VecDeque::new(),
            int: [[0.0; 2]; 13],
            grid: VecDeque::new(),
            cands: VecDeque::new(),
            next_grid: f64::NEG_INFINITY,
            to_test: 0,
            samples: VecDeque::new(),
            seg_phi: Segment::default(),
            seg_free: [SVector::zeros(); 2],
            seg_phi_m: [0.0; 2],
            res_var: 0.0,
            z2: [[0.0; NLAG]; RAMPS.len()],
            z2_count: [[0; NLAG]; RAMPS.len()],
            learnt: 0.0,
            holdoff_until: f64::NEG_INFINITY,
            applied: None,
            detected_at: f64::INFINITY,
            frozen: None,
            heave: HeaveFit::default(),
            tail: None,
            spare: Vec::new(),
            ys: Vec::new(),
            per: Vec::new(),
            pre: Vec::new(),
        }
    }

    /// The coefficients of I_e against the model ϑ of time t₀, linear in
    /// time, per pair of values: ϑᵥ − ϑᵣ t₀/memory, ϑᵣ/memory, ϑᵣ.
    fn ie_coefficients(&self, t0: f64, th: &[f64; NP]) -> [[f64; 3]; NP / 2] {
        std::array::from_fn(|p| {
            let (v, r) = (th[2 * p], th[2 * p + 1] / self.memory);
            [v - r * t0, r, th[2 * p + 1]]
        })
    }

    /// I_e of grid sample `g` against the model of `coef`
    /// ([`Self::ie_coefficients`]): e = y − Σ (ϑᵥ + ϑᵣ (t − t₀)/memory) φᵥ
    /// − ϑᵣ φᵣ over the pairs.
    fn ie(g: &Ints, coef: &[[f64; 3]; NP / 2]) -> [f64; 2] {
        std::array::from_fn(|k| {
            let mut e = g[0][k];
            for (p, c) in coef.iter().enumerate() {
                e -= c[0] * g[1 + 2 * p][k] + c[1] * g[9 + p][k] + c[2] * g[2 + 2 * p][k];
            }
            e
        })
    }

    /// acc += u(i)·w for each pair of the integrals (re, im), with (re, im)
    /// in one SSE2 register on x86_64: the same operations on each, the
    /// same numbers bit for bit.
    #[inline(always)]
    fn accumulate(int: &mut Ints, w: [f64; 2], u: impl Fn(usize) -> f64) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE2 is part of the x86_64 baseline; the loads and
        // stores are of the pairs of `int` through valid references.
        unsafe {
            use std::arch::x86_64::*;
            let wv = _mm_set_pd(w[1], w[0]);
            for (i, acc) in int.iter_mut().enumerate() {
                let a = _mm_loadu_pd(acc.as_ptr());
                let r = _mm_add_pd(a, _mm_mul_pd(_mm_set1_pd(u(i)), wv));
                _mm_storeu_pd(acc.as_mut_ptr(), r);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        for (i, acc) in int.iter_mut().enumerate() {
            let u = u(i);
            acc[0] += u * w[0];
            acc[1] += u * w[1];
        }
    }

    /// Takes the sample the fits absorbed over the step `h` ending at `t`
    /// (`phi`, `y` of the coupling fit, the instruments `reference`, whose
    /// first two are the drive's sin θ, cos θ, the coupling fit's
    /// `forget`; `filters` after the step, `scale_m` the mass regressor's
    /// scale), and, on the grid, tests for a step. `armed`: the estimate
    /// is valid (the scatter is learnt only then).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn observe(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        reference: &[f64; 4],
        forget: f64,
        z: f64,
        filters: &SvFilterBank<5>,
        scale_m: f64,
        armed: bool,
    ) -> Option<Correction> {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe {
                self.observe_avx2(t, h, phi, y, reference, forget, z, filters, scale_m, armed)
            };
        }
        self.observe_in(t, h, phi, y, reference, forget, z, filters, scale_m, armed)
    }

    /// [`StepDetector::observe`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn observe_avx2(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        reference: &[f64; 4],
        forget: f64,
        z: f64,
        filters: &SvFilterBank<5>,
        scale_m: f64,
        armed: bool,
    ) -> Option<Correction> {
        self.observe_in(t, h, phi, y, reference, forget, z, filters, scale_m, armed)
    }

    /// The body of [`StepDetector::observe`], inlined into the instruction
    /// set's version.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn observe_in(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        reference: &[f64; 4],
        forget: f64,
        z: f64,
        filters: &SvFilterBank<5>,
        scale_m: f64,
        armed: bool,
    ) -> Option<Correction> {
        self.heave.absorb(h, z, reference);
        // While a step is refined, everything since its earliest candidate
        // is kept.
        let keep = t.min(self.detected_at);
        self.samples.push_back(Absorbed {
            t,
            h,
            phi: std::array::from_fn(|i| phi[i]),
            reference: *reference,
            forget,
        });
        while self
            .samples
            .front()
            .is_some_and(|s| s.t < keep - LAG_MAX - 2.0 * GRID)
        {
            self.samples.pop_front();
        }
        // 2e^(−iθ) = 2(cos θ − i sin θ), reference = [sin θ, cos θ, ..].
        let (sn, cs) = (2.0 * h * reference[0], 2.0 * h * reference[1]);
        let wc2 = filters.wc * filters.wc * scale_m;
        // The discretization the bank stepped with.
        let r = self
            .seg_phi
            .step(&filters.steps[filters.order[0]])
            .row(4)
            .transpose();
        self.seg_free[0] += r * (wc2 * cs);
        self.seg_free[1] -= r * (wc2 * sn);
        self.seg_phi_m[0] += phi[0] * cs;
        self.seg_phi_m[1] -= phi[0] * sn;
        // a − u·s = a + u·(−s) exactly: re and im the same operation.
        let w = [cs, -sn];
        let u = |i: usize| match i {
            0 => y,
            1..=NP => phi[i - 1],
            _ => t * phi[2 * (i - 1 - NP)],
        };
        Self::accumulate(&mut self.int, w, u);
        self.models.front()?;
        if t < self.next_grid - 0.5 * h {
            return None;
        }
        self.next_grid = if self.next_grid.is_finite() {
            self.next_grid + GRID
        } else {
            t + GRID
        };
        self.grid.push_back((t, self.int));
        self.heave.age(GRID);
        // The candidates brought to the grid time: I_S += ∫(φ_M −
        // free)·2e^(−iθ) over the steps since the last, x ← Φx.
        let seg_phi = self.seg_phi.product();
        for c in &mut self.cands {
            for (k, is) in c.is.iter_mut().enumerate() {
                *is += self.seg_phi_m[k] - c.x.dot(&self.seg_free[k]);
            }
            c.x = seg_phi * c.x;
        }
        self.seg_phi.reset();
        self.seg_free = [SVector::zeros(); 2];
        self.seg_phi_m = [0.0; 2];
        let ip = self.int[1];
        let cands = self.cands.make_contiguous();
        let nc = cands.len();
        for k in 0..nc {
            let (head, after) = cands.split_at_mut(k + 1);
            let c = &mut head[k];
            let s = c.is;
            c.gram[0] += s[0] * s[0] + s[1] * s[1];
            for (g, c2) in c.gram[1..].iter_mut().zip(after.iter()) {
                *g += s[0] * c2.is[0] + s[1] * c2.is[1];
            }
            let dt = t - c.tc;
            for (p, sums) in c.sums.iter_mut().enumerate() {
                let v = s[p];
                sums[0] += v;
                sums[1] += dt * v;
                sums[2] += dt * dt * v;
                sums[3] += (ip[p] - c.ip[p]) * v;
            }
            c.at_grid.push(s);
        }
        let xz = self.truncated_state(filters);
        // The oldest candidates leave first (the new one is not among
        // them), so that the new one takes a left one's buffer.
        while self
            .cands
            .front()
            .is_some_and(|c| c.tc < keep - LAG_MAX - 0.5 * GRID)
        {
            if let Some(mut c) = self.cands.pop_front() {
                c.at_grid.clear();
                self.spare = c.at_grid;
            }
        }
        self.cands.push_back(Candidate {
            tc: t,
            x0: std::array::from_fn(|i| xz[i]),
            x: xz,
            is: [0.0; 2],
            at_grid: std::mem::take(&mut self.spare),
            ip,
            sums: [[0.0; 4]; 2],
            gram: [0.0; RMAX],
        });
        while self
            .grid
            .front()
            .is_some_and(|g| g.0 < keep - LAG_MAX - PRE - 0.5 * GRID)
        {
            self.grid.pop_front();
        }
        if t < self.holdoff_until
            || self
                .grid
                .front()
                .is_none_or(|g| g.0 > keep - LAG_MAX - PRE + 0.5 * GRID)
        {
            return None;
        }
        // Detecting: a test every TEST_EVERY grid times; a step's
        // re-estimate at every one.
        if self.applied.is_none() {
            if self.to_test > 0 {
                self.to_test -= 1;
                return None;
            }
            self.to_test = TEST_EVERY - 1;
        }
        let (steps, total, t_end) = self.test(t, armed)?;
        self.correction(steps, total, t_end, filters, wc2)
    }

    /// The samples' corrections of the sub-steps `steps` (size, time, the
    /// Z channel's state then): their free responses summed in one state,
    /// each entering after its time, run over the samples since the first
    /// with the discretizations the bank stepped with.
    fn correction(
        &self,
        mut steps: Vec<(f64, f64, [f64; 6])>,
        total: f64,
        t_end: f64,
        filters: &SvFilterBank<5>,
        wc2: f64,
    ) -> Option<Correction> {
        steps.sort_by(|a, b| a.1.total_cmp(&b.1));
        let t_first = steps.first()?.1;
        let mut x = SVector::<f64, 6>::zeros();
        let (mut next, mut size) = (0, 0.0);
        let mut enter = |x: &mut SVector<f64, 6>, size: &mut f64, t: f64| {
            while let Some((d, _, x0)) = steps.get(next).filter(|s| s.1 < t + 0.5e-9) {
                *x += SVector::<f64, 6>::from_column_slice(x0) * *d;
                *size += d;
                next += 1;
            }
        };
        enter(&mut x, &mut size, t_first);
        let y = self
            .after(t_first)
            .map(|s| {
                let kept = filters
                    .order
                    .iter()
                    .take(filters.steps.len())
                    .map(|&k| &filters.steps[k])
                    .find(|d| (d.h - s.h).abs() <= 1e-12 * s.h);
                x = match kept {
                    Some(d) => d.phi * x,
                    None => filters.discretize(s.h).phi * x,
                };
                let y = wc2 * x[4] - size * s.phi[0];
                enter(&mut x, &mut size, s.t);
                y
            })
            .collect();
        Some(Correction {
            t_first,
            y,
            total,
            t_end,
        })
    }

    /// The Z channel's state whose free response is L[Z''·1(τ < t)] (the
    /// pre-change part of L[M Z''] for a step of M at t), read as s²L: the
    /// state x of L[Z] less the response to the impulses Z(t)δ' and
    /// Z'(t)δ that cutting Z at t adds, x₀, x₁ ← x₀ + δ₀, x₁ + δ₁ with
    /// a₀δ₁ = −Z'/ωc, a₀δ₀ + a₁δ₁ = −Z (D̃(σ) = σ⁶ + … + a₁σ + a₀; Z the
    /// sample, Z' from [`HeaveFit`]).
    #[inline(always)]
    fn truncated_state(&self, filters: &SvFilterBank<5>) -> SVector<f64, 6> {
        let mut x = filters.x.column(CH_Z).into_owned();
        let (z, dz) = self.heave.value_and_rate();
        let wc = filters.wc;
        let a0 = -filters.ss.a.get(5, 0) / wc;
        let a1 = -filters.ss.a.get(5, 1) / wc;
        let d1 = -dz / (a0 * wc);
        let d0 = (-z - a1 * d1) / a0;
        x[0] += d0;
        x[1] += d1;
        x
    }

    /// The local fit for every candidate lag: learns the scatter, returns a
    /// step where one is declared (the sub-steps: size, time, the Z
    /// channel's state then; and the total).
    ///
    /// The baseline (c₀, c₁, c₂, b) is common to all hypotheses: it is
    /// solved once (A₀ = L Lᵀ, u = L⁻¹ r₀), and each hypothesis's column s
    /// enters through its Schur complement, sᵀs − |L⁻¹A₀ₛ|², and sᵀy −
    /// (L⁻¹A₀ₛ)·u, from the candidates' kept sums.
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    fn test(&mut self, t: f64, armed: bool) -> Option<(Vec<(f64, f64, [f64; 6])>, f64, f64)> {
        // Refining: the candidates are those of the detection, with the
        // data since.
        let refining = self.applied.is_some();
        let anchor = t.min(self.detected_at);
        let armed = armed && !refining;
        let mut best: Option<Step> = None;
        let mut fire = false;
        let ready = self.learnt >= LEARN_TIME;
        if !armed && !refining && !ready {
            // Nothing to learn and nothing can be declared.
            return None;
        }
        let w = 1.0 - (-TEST_INTERVAL / LEARN_MEMORY).exp();
        // One model for the whole window, the oldest kept (it has seen no
        // sample after any candidate), and the baseline's rows, common to
        // all candidates: the window is [t − LAG_MAX − PRE, t] for every
        // lag, τ = (t_j − t)/PRE; I_e = c₀ + c₁τ + c₂τ² + b·I_Φ + d·I_S.
        let model = if refining {
            self.frozen?
        } else {
            *self.models.front()?
        };
        let (t0, th) = model;
        let n = self.grid.len();
        let coef = self.ie_coefficients(t0, &th);
        let ie0 = Self::ie(&self.grid[0].1, &coef);
        let ip0 = self.grid[0].1[1];
        let ip1 = self.grid[n - 1].1[1];
        let sphi = (ip1[0] - ip0[0])
            .hypot(ip1[1] - ip0[1])
            .max(f64::MIN_POSITIVE);
        let mut ys = std::mem::take(&mut self.ys);
        ys.clear();
        ys.resize(n, [0.0; 2]);
        let Window {
            pp,
            pb,
            py,
            bb,
            by,
            yy,
        } = Window::sums(&self.grid, t, &coef, ie0, ip0, sphi, &mut ys);
        let mut r0 = Base::zeros();
        for k in 0..2 {
            for p in 0..3 {
                r0[3 * k + p] = py[p][k];
            }
        }
        r0[6] = by;
        let mut a0 = SMatrix::<f64, D, D>::zeros();
        for k in 0..2 {
            for p in 0..3 {
                for q in 0..3 {
                    a0[(3 * k + p, 3 * k + q)] = pp[p + q];
                }
                a0[(3 * k + p, 6)] = pb[p][k];
                a0[(6, 3 * k + p)] = pb[p][k];
            }
        }
        a0[(6, 6)] = bb;
        let ridge = 1e-12 * a0.diagonal().max();
        // a0 + ridge·I (the entries off the diagonal gain nothing: sums
        // from +0, none is −0).
        for i in 0..D {
            a0[(i, i)] += ridge;
        }
        let l = a0.cholesky()?.unpack();
        let u = l.solve_lower_triangular(&r0)?;
        let uu = u.norm_squared();
        // Per candidate: L⁻¹ of its column's products with the baseline,
        // that and u, and its product with the data.
        self.cands.make_contiguous();
        let cands = self.cands.as_slices().0;
        let nc = cands.len();
        let g_first = n - nc;
        let mut per = std::mem::take(&mut self.per);
        per.clear();
        for (k, c) in cands.iter().enumerate() {
            let dl = c.tc - t;
            let mut q = Base::zeros();
            for (p, s) in c.sums.iter().enumerate() {
                q[3 * p] = s[0];
                q[3 * p + 1] = (s[1] + dl * s[0]) / PRE;
                q[3 * p + 2] = (s[2] + 2.0 * dl * s[1] + dl * dl * s[0]) / (PRE * PRE);
                q[6] += s[3] + (c.ip[p] - ip0[p]) * s[0];
            }
            q[6] /= sphi;
            let wq = l.solve_lower_triangular(&q).unwrap_or_else(Base::zeros);
            let sy: f64 = c
                .at_grid
                .iter()
                .zip(&ys[g_first + k + 1..])
                .map(|(s, y)| s[0] * y[0] + s[1] * y[1])
                .sum();
            per.push((wq, wq.dot(&u), sy));
        }
        // Per candidate the sums g₁ + … + g_L of its products with those
        // after it (the order of `iter().sum()`, from its empty sum).
        let lmax = if refining {
            RMAX
        } else {
            RAMPS[RAMPS.len() - 1]
        };
        let mut pre = std::mem::take(&mut self.pre);
        pre.resize(nc, [0.0; RMAX]);
        for (p, c) in pre.iter_mut().zip(cands) {
            let mut acc = [0.0f64; 0].iter().sum::<f64>();
            p[0] = acc;
            for (p, g) in p[1..lmax].iter_mut().zip(&c.gram[1..lmax]) {
                acc += g;
                *p = acc;
            }
        }
        let dof = (2 * n).saturating_sub(NU).max(1) as f64;
        let hyp = Hypotheses {
            cands,
            pre: &pre,
            per: &per,
            sphi,
            ridge,
            yy,
            uu,
            dof,
        };
        let (mut res, mut nres) = ([0.0; NLAG], 0);
        // Detecting: the hypotheses of the test (none while refining).
        let lags = if refining { 0 } else { NLAG };
        for lag in 0..lags {
            let lag_t = LAG_MIN + lag as f64 * GRID;
            for (ri, &nr) in RAMPS.iter().enumerate() {
                // The change from t − lag − (nr − 1)·GRID over nr grid
                // steps.
                let start_t = anchor - lag_t - (nr - 1) as f64 * GRID;
                // The first candidate within half a grid step (the times
                // increase): where the candidates are one a grid time up
                // to the newest at t, the one (LAG_MIN/GRID + lag + nr −
                // 1) grid steps back, checked; else the search.
                let before = |c: &Candidate| c.tc - start_t <= -0.5 * GRID;
                let back = (LAG_MIN / GRID).round() as usize + lag + nr;
                let guess = nc.saturating_sub(back);
                let c = if (guess == 0 || before(&cands[guess - 1]))
                    && (guess == nc || !before(&cands[guess]))
                {
                    guess
                } else {
                    cands.partition_point(before)
                };
                if c == nc || cands[c].tc - start_t >= 0.5 * GRID || c + nr > nc {
                    continue;
                }
                let Some((d, var_d, rss)) = hyp.eval(c, nr) else {
                    continue;
                };
                if ri == 0 {
                    res[nres] = rss;
                    nres += 1;
                }
                // The statistic in units of the learnt residual scatter, and
                // over its own learnt scatter per lag (the residuals are
                // correlated).
                let z_ls2 = d * d * sphi * sphi / (var_d * self.res_var.max(f64::MIN_POSITIVE));
                let v = self.z2[ri][lag];
                if armed && self.res_var > 0.0 {
                    // The plain mean while learning (a mean begun from a
                    // small first value and clipped could not grow), then
                    // the exponential mean clipped at Z_LEARN.
                    let n = &mut self.z2_count[ri][lag];
                    *n = n.saturating_add(1);
                    self.z2[ri][lag] = if !ready {
                        v + (z_ls2 - v) / *n as f64
                    } else {
                        v + w * (z_ls2.min(Z_LEARN * Z_LEARN * v) - v)
                    };
                }
                if ready && v > 0.0 {
                    let z = (z_ls2 / v).sqrt();
                    fire |= z > Z_FIRE && d < 0.0;
                }
                // The hypothesis of the largest likelihood (a loss of mass:
                // a motor gains none).
                if d < 0.0 && best.is_none_or(|b| z_ls2 > b.z) {
                    best = Some(Step {
                        d,
                        t_c: cands[c].tc,
                        ramp: nr,
                        z: z_ls2,
                    });
                }
            }
        }
        // Refining: the change's shape by likelihood, every start from
        // LAG_MAX to LAG_MIN before the detection and every duration up to
        // RMAX grid steps ending by the present, with all data since.
        let mut shape: Option<Step> = None;
        if refining {
            let first = cands.partition_point(|c| c.tc < anchor - LAG_MAX - 0.5 * GRID);
            let last = cands.partition_point(|c| c.tc <= anchor - LAG_MIN + 0.5 * GRID);
            for (c, cand) in cands.iter().enumerate().take(last).skip(first) {
                for nr in 1..=RMAX.min(nc - c) {
                    let Some((d, var_d, _)) = hyp.eval(c, nr) else {
                        continue;
                    };
                    let z = d * d / var_d;
                    if d < 0.0 && shape.is_none_or(|b| z > b.z) {
                        shape = Some(Step {
                            d,
                            t_c: cand.tc,
                            ramp: nr,
                            z,
                        });
                    }
                }
            }
        }
        if !fire && !refining {
            best = None;
        }
        self.ys = ys;
        self.per = per;
        self.pre = pre;
        if armed && best.is_none() && nres > 0 {
            let r = res[..nres].iter().sum::<f64>() / nres as f64;
            self.res_var = if self.res_var > 0.0 {
                self.res_var + w * (r.min(Z_LEARN * Z_LEARN * self.res_var) - self.res_var)
            } else {
                r
            };
            self.learnt += TEST_INTERVAL;
        }
        // A staircase's sub-steps (size × sign, time, the Z channel's
        // state then).
        let sub = |st: &[(f64, f64)], sign: f64, cands: &VecDeque<Candidate>| {
            st.iter()
                .filter_map(|&(tc, d)| {
                    let c = cands.iter().find(|c| (c.tc - tc).abs() < 0.5 * GRID)?;
                    Some((sign * d, c.tc, c.x0))
                })
                .collect::<Vec<_>>()
        };
        let staircase = |st: &Step| -> Vec<(f64, f64)> {
            let k0 = cands.partition_point(|c| c.tc - st.t_c <= -0.5 * GRID);
            cands[k0..(k0 + st.ramp).min(nc)]
                .iter()
                .map(|c| (c.tc, st.d / st.ramp as f64))
                .collect()
        };
        let total = |st: &[(f64, f64)]| st.iter().map(|s| s.1).sum::<f64>();
        let end = |st: &[(f64, f64)]| st.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
        let mut out = None;
        match (self.applied.take(), best) {
            (None, Some(b)) if fire => {
                let st = staircase(&b);
                out = Some((sub(&st, 1.0, &self.cands), b.d, end(&st)));
                self.tail = self.tail_state(&st);
                self.applied = Some(st);
                self.detected_at = t;
                self.frozen = Some(model);
            }
            (Some(a), _) => match shape.map(|b| staircase(&b)) {
                // The previous staircase undone, the new one applied.
                Some(st) if st != a => {
                    let mut steps = sub(&a, -1.0, &self.cands);
                    steps.extend(sub(&st, 1.0, &self.cands));
                    out = Some((steps, total(&st) - total(&a), end(&st)));
                    self.tail = self.tail_state(&st);
                    self.applied = Some(st);
                }
                _ => self.applied = Some(a),
            },
            _ => {}
        }
        if refining && t >= self.detected_at + REFINE - 0.5 * GRID {
            // The window holds the change: no test until it has left; the
            // models before the re-fit are not the stand's any more.
            self.applied = None;
            self.frozen = None;
            self.detected_at = f64::INFINITY;
            self.holdoff_until = t + LAG_MAX + PRE;
            self.grid.clear();
            self.cands.clear();
            self.models.clear();
        }
        out
    }

    /// The free response of a step's sub-steps from their candidates'
    /// states now, weighted by their sizes (see [`Self::tail`]).
    fn tail_state(&self, st: &[(f64, f64)]) -> Option<(SVector<f64, 6>, f64)> {
        let x = st
            .iter()
            .filter_map(|&(tc, d)| {
                let c = self.cands.iter().find(|c| (c.tc - tc).abs() < 0.5 * GRID)?;
                Some(c.x * d)
            })
            .fold(SVector::<f64, 6>::zeros(), |x, y| x + y);
        let n = x.norm();
        (n > 0.0).then_some((x, TAIL_DECAY * n))
    }

    /// The term a step applied adds to the next sample's y: L's free
    /// response from the Z channel's states at its sub-steps (their sum,
    /// weighted by the sizes), which the samples after the re-fit carry
    /// (the re-fits correct the samples before them: y + d·free),
    /// advanced over the step the filter bank just took (`filters`), times
    /// ωc²·`scale_m`, until it has decayed to `TAIL_DECAY` of its start.
    pub fn tail(&mut self, filters: &SvFilterBank<5>, scale_m: f64) -> f64 {
        let Some((x, end)) = &mut self.tail else {
            return 0.0;
        };
        *x = filters.steps[filters.order[0]].phi * *x;
        let y = filters.wc * filters.wc * scale_m * x[4];
        if x.norm() < *end {
            self.tail = None;
        }
        y
    }

    /// The samples absorbed after `t_c`, in order.
    fn after(&self, t_c: f64) -> impl Iterator<Item = &Absorbed> {
        self.samples.iter().filter(move |s| s.t > t_c)
    }

    /// Keeps the combined normalized estimate ϑ of time `t`.
    pub fn push_model(&mut self, t: f64, theta: [f64; NP]) {
        self.models.push_back((t, theta));
        while self.models.len() > 1 && self.models[1].0 <= t - DELAY {
            self.models.pop_front();
        }
    }
}

impl<const N: usize> IvFit<N> {
    /// Re-fits with a change `total` of unknown 0 whose samples `post`
    /// (those absorbed since its first sub-step, in order: h, φ, the
    /// correction of y, instruments, phase, forgetting) are corrected:
    /// b ← b + total·A e₀ + Σ w ζ·correction, the estimate moved by
    /// `total`.
    fn step_unknown0<'a>(
        &mut self,
        total: f64,
        post: impl Iterator<Item = (f64, SVector<f64, N>, f64, &'a [f64], f64, f64)>,
    ) {
        let empty = self.replayed(post);
        for k in 0..2 {
            let col = self.a[k].column(0).into_owned();
            self.b[k] += col * total + empty.b[k];
        }
        self.est[0] += total;
        self.prior[0] += total;
    }
}

impl RateFit {
    /// A step `d` [kg] of the mass: the line's past samples moved by it
    /// (b ← b + d·A e₀), so that the line keeps its slope.
    fn step(&mut self, d: f64) {
        let dn = d / self.scale;
        let f = &mut self.fit;
        for k in 0..2 {
            let col = f.a[k].column(0).into_owned();
            f.b[k] += col * dn;
        }
        f.est[0] += dn;
        f.prior[0] += dn;
        self.mean_miss = 0.0;
        self.holdoff = self.short;
    }
}

/// Applies a correction to the estimator's fits (see the module
/// documentation): the coupling fit with all its samples since each
/// sub-step, the mass fit with its own, the rate line's past moved.
pub(super) fn refit(
    det: &StepDetector,
    corr: &Correction,
    coupling: &mut IvFit<NP>,
    mass: &mut IvFit<4>,
    rate: &mut RateFit,
    mass_scale: f64,
) {
    let memory = det.memory;
    let post = || det.after(corr.t_first).zip(&corr.y);
    coupling.step_unknown0(
        corr.total,
        post().map(|(s, &y)| {
            (
                s.h,
                SVector::<f64, NP>::from_column_slice(&s.phi),
                y,
                &s.reference[..],
                s.reference[0].atan2(s.reference[1]),
                s.forget,
            )
        }),
    );
    mass.step_unknown0(
        corr.total,
        post().map(|(s, &y)| {
            (
                s.h,
                SVector::<f64, 4>::from_fn(|i, _| s.phi[i]),
                y,
                &s.reference[..2],
                s.reference[0].atan2(s.reference[1]),
                memory,
            )
        }),
    );
    rate.step(corr.total * mass_scale);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE2 window sums are the scalar ones bit for bit (a window of
    /// samples of mixed magnitudes and signs, from a fixed generator).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn window_sums_give_the_same_bits_with_and_without_sse2() {
        let mut uniform = crate::identification::xorshift(0x2545_f491_4f6c_dd1d);
        let mut next = || uniform() * 2.0 - 1.0;
        let grid: VecDeque<(f64, Ints)> = (0..57)
            .map(|j| {
                let ints: Ints = std::array::from_fn(|i| {
                    let scale = 10f64.powi(i as i32 % 5 - 2);
                    [next() * scale, next() * scale]
                });
                (10.0 + j as f64 * GRID, ints)
            })
            .collect();
        let coef: [[f64; 3]; NP / 2] = std::array::from_fn(|_| [next(), next() * 1e-3, next()]);
        let t = grid[56].0;
        let (ie0, ip0, sphi) = ([next(), next()], [next(), next()], 0.37);
        let mut ys_scalar = vec![[0.0; 2]; 57];
        let mut ys_sse2 = vec![[0.0; 2]; 57];
        let scalar = Window::sums_scalar(&grid, t, &coef, ie0, ip0, sphi, &mut ys_scalar);
        let sse2 = Window::sums_sse2(&grid, t, &coef, ie0, ip0, sphi, &mut ys_sse2);
        let bits = |w: &Window| {
            let mut v: Vec<u64> = w.pp.iter().map(|x| x.to_bits()).collect();
            v.extend(w.pb.iter().chain(&w.py).flatten().map(|x| x.to_bits()));
            v.extend([w.bb, w.by, w.yy].map(f64::to_bits));
            v
        };
        assert_eq!(bits(&scalar), bits(&sse2));
        let ybits =
            |ys: &[[f64; 2]]| -> Vec<u64> { ys.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(ybits(&ys_scalar), ybits(&ys_sse2));
    }
}
