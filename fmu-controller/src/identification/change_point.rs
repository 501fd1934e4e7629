//! Change points of M(t) in mode 4 (issue 8, irregular burning): a step
//! of the translational mass (a chunk expelled) detected on the equation
//! error of eq (54), M Z'' + C Z' + Kc ψ + Cc ψ' = F − K Z, and the fits
//! re-fitted with the step so that `mass` jumps.
//!
//! **Equation error against a delayed model.** e = L[F − KZ] − φᵀϑ with ϑ
//! one combined estimate, the oldest kept (`DELAY` old), carried along its
//! rates over the whole window: it has seen none of the samples after any
//! candidate change time t_c. A step d of M at t_c adds d·(φ_M − f_c) to
//! e, f_c the free response of L's Z channel from its state at t_c (the
//! filter's memory of the samples before the change).
//!
//! **Output error from the equation error.** e is colored: the sensor noise
//! enters as (K − Mω²)n, small at the resonant drive, large off it. Its
//! complex envelope at the drive tone, E = 2e·e^(−iθ) (θ the drive phase,
//! from the noise-free references), integrated, I_e(t) = ∫E dt, is the
//! output error in envelope form: the noise (iωC + 2Mω d/dt)N_Z integrates
//! to about 2Mω·N_Z(t), white, while a step adds d·I_S(t), I_S =
//! ∫2(φ_M − f_c)e^(−iθ)dt, growing as the resonant response does.
//!
//! **The test.** On a grid of `GRID` seconds, for changes starting
//! `LAG_MIN`-`LAG_MAX` back (a step, or a ramp of `RAMPS` grid steps: the
//! mean of the steps at its grid times), a least-squares fit over [t −
//! `LAG_MAX` − `PRE`, t] of I_e = c₀ + c₁τ + c₂τ² (complex: the slowly
//! varying model error) + b·I_Φ (an error of M through the whole window,
//! the drive's changes included) + d·I_S (the change; the other unknowns
//! continuous). The statistic is d̂ over its least-squares scatter (the
//! residual variance learnt while nothing changes) over its own learnt
//! scatter per lag and duration (clipped at 3σ; the residuals are
//! correlated). A loss of mass above `Z_FIRE` is a step, at the hypothesis
//! of the largest likelihood; it is re-estimated with the data of the next
//! `REFINE` seconds (the previous one undone, the new one applied).
//!
//! **The re-fit.** Each fit's normal equations are sums over samples,
//! carried and aged linearly, so A = A_pre + A_post, A_post those of the
//! samples after t_c (replayed from a buffer into an empty copy of the
//! fit). In terms of the post-change M every sample satisfies y + d·f_c
//! (f_c = φ_M before t_c): b ← b + d·(A_pre e_M + Σ w ζ f_c). With all
//! other unknowns continuous this moves M by d and leaves the rest; the
//! rate line's past samples are moved by d alike (it keeps its slope).

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use super::{IvFit, RateFit, SvFilterBank, CH_Z, NP};
use nalgebra::{SMatrix, SVector};

/// Age of the model the equation error is taken against, s (≥ `LAG_MAX`).
pub const DELAY: f64 = 0.08;
/// Grid of the test, s.
pub const GRID: f64 = 0.005;
/// Lags of the candidate change times behind the present, s.
pub const LAG_MIN: f64 = 0.02;
pub const LAG_MAX: f64 = 0.08;
/// Data before the candidate change time the fit spans, s.
pub const PRE: f64 = 0.2;
/// Time after a detection over which the step is re-estimated with the
/// data since (less than `DELAY`: the window's model stays one from before
/// the change), s.
pub const REFINE: f64 = 0.03;
/// Scatters of d̂ above which a step is declared.
pub const Z_FIRE: f64 = 7.0;
/// Scatters at which the learning of the scatter clips d̂.
const Z_LEARN: f64 = 3.0;
/// Time constant of the learnt scatter, s.
const LEARN_MEMORY: f64 = 5.0;
/// Learning time before the test is armed, s.
const LEARN_TIME: f64 = LEARN_MEMORY;
const NLAG: usize = 13;
/// Unknowns of the local fit: c₀, c₁, c₂ (re, im), b, d (index `D`).
const NU: usize = 8;
const D: usize = NU - 1;
/// Durations of the change the test tries, in grid steps: a step, and
/// ramps (a chunk leaves over a time of its own) of 25 and 50 ms.
const RAMPS: [usize; 3] = [1, 5, 10];
/// The longest duration (grid steps): the candidates whose products a
/// candidate keeps.
const RMAX: usize = 10;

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
    samples: VecDeque<Absorbed>,
    /// The steps since the last grid time, common to all candidates: their
    /// composed discretization Φ, Σ (e₄ᵀΦ)ᵀ·2h e^(−iθ)·wc² (re, im: the
    /// free response's integral is xᵀ of it, x a candidate's state at the
    /// grid time) and Σ φ_M·2h e^(−iθ).
    seg_phi: SMatrix<f64, 6, 6>,
    seg_free: [SVector<f64, 6>; 2],
    seg_phi_m: [f64; 2],
    /// Learnt residual variance of I_e per grid sample (absolute), and
    /// mean square of the statistic per lag; the learning time so far.
    res_var: f64,
    z2: [[f64; NLAG]; RAMPS.len()],
    learnt: f64,
    /// No test before this time (after a change: until the window refills).
    holdoff_until: f64,
    /// The step applied while it is refined (until `DELAY` after its
    /// detection), and the detection time.
    applied: Option<Step>,
    detected_at: f64,
}

/// A re-fit to apply: sub-steps (size, time, the free response after it)
/// and the total change of the mass (normalized).
pub struct Correction {
    steps: Vec<(f64, f64, Vec<f64>)>,
    pub total: f64,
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
            samples: VecDeque::new(),
            seg_phi: SMatrix::identity(),
            seg_free: [SVector::zeros(); 2],
            seg_phi_m: [0.0; 2],
            res_var: 0.0,
            z2: [[0.0; NLAG]; RAMPS.len()],
            learnt: 0.0,
            holdoff_until: f64::NEG_INFINITY,
            applied: None,
            detected_at: f64::INFINITY,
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

    /// Takes the sample the fits absorbed over the step `h` ending at `t`
    /// (`phi`, `y` of the coupling fit, the instruments `reference`, whose
    /// first two are the drive's sin θ, cos θ, the coupling fit's
    /// `forget`; `filters` after the step, `scale_m` the mass regressor's
    /// scale), and, on the grid, tests for a step. `armed`: the estimate
    /// is valid (the scatter is learnt only then).
    #[allow(clippy::too_many_arguments)]
    pub fn observe(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        reference: &[f64; 4],
        forget: f64,
        filters: &SvFilterBank<5>,
        scale_m: f64,
        armed: bool,
    ) -> Option<Correction> {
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
        let phi_l = &filters.steps[filters.order[0]].phi;
        self.seg_phi = phi_l * self.seg_phi;
        let r = self.seg_phi.row(4).transpose();
        self.seg_free[0] += r * (wc2 * cs);
        self.seg_free[1] -= r * (wc2 * sn);
        self.seg_phi_m[0] += phi[0] * cs;
        self.seg_phi_m[1] -= phi[0] * sn;
        let u: [f64; 13] = std::array::from_fn(|i| match i {
            0 => y,
            1..=8 => phi[i - 1],
            _ => t * phi[2 * (i - 9)],
        });
        for (acc, u) in self.int.iter_mut().zip(u) {
            acc[0] += u * cs;
            acc[1] -= u * sn;
        }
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
        // The candidates brought to the grid time: I_S += ∫(φ_M −
        // free)·2e^(−iθ) over the steps since the last, x ← Φx.
        for c in &mut self.cands {
            for (k, is) in c.is.iter_mut().enumerate() {
                *is += self.seg_phi_m[k] - c.x.dot(&self.seg_free[k]);
            }
            c.x = self.seg_phi * c.x;
        }
        self.seg_phi = SMatrix::identity();
        self.seg_free = [SVector::zeros(); 2];
        self.seg_phi_m = [0.0; 2];
        let ip = self.int[1];
        let cands = self.cands.make_contiguous();
        let nc = cands.len();
        for k in 0..nc {
            let s = cands[k].is;
            let mut gram = [0.0; RMAX];
            for (m, g) in gram.iter_mut().enumerate().take(nc - k) {
                let s2 = cands[k + m].is;
                *g = s[0] * s2[0] + s[1] * s2[1];
            }
            let c = &mut cands[k];
            for (acc, g) in c.gram.iter_mut().zip(gram) {
                *acc += g;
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
        let xz = filters.x.column(CH_Z);
        self.cands.push_back(Candidate {
            tc: t,
            x0: std::array::from_fn(|i| xz[i]),
            x: xz.into_owned(),
            is: [0.0; 2],
            at_grid: Vec::new(),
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
        while self
            .cands
            .front()
            .is_some_and(|c| c.tc < keep - LAG_MAX - 0.5 * GRID)
        {
            self.cands.pop_front();
        }
        if t < self.holdoff_until
            || self
                .grid
                .front()
                .is_none_or(|g| g.0 > keep - LAG_MAX - PRE + 0.5 * GRID)
        {
            return None;
        }
        let (steps, total) = self.test(t, armed)?;
        let steps = steps
            .into_iter()
            .map(|(d, tc, x0)| (d, tc, self.free_response(tc, &x0, filters, wc2)))
            .collect();
        Some(Correction { steps, total })
    }

    /// L's free response (times `wc2`, normalized as φ_M) from the Z
    /// channel's state `x0` at `tc` at each sample since, with the
    /// discretization the bank stepped with.
    fn free_response(
        &self,
        tc: f64,
        x0: &[f64; 6],
        filters: &SvFilterBank<5>,
        wc2: f64,
    ) -> Vec<f64> {
        let mut x = SVector::<f64, 6>::from_column_slice(x0);
        self.after(tc)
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
                wc2 * x[4]
            })
            .collect()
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
    fn test(&mut self, t: f64, armed: bool) -> Option<(Vec<(f64, f64, [f64; 6])>, f64)> {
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
        let w = 1.0 - (-GRID / LEARN_MEMORY).exp();
        // One model for the whole window, the oldest kept (it has seen no
        // sample after any candidate), and the baseline's rows, common to
        // all candidates: the window is [t − LAG_MAX − PRE, t] for every
        // lag, τ = (t_j − t)/PRE; I_e = c₀ + c₁τ + c₂τ² + b·I_Φ + d·I_S.
        let (t0, th) = *self.models.front()?;
        let n = self.grid.len();
        let coef = self.ie_coefficients(t0, &th);
        let ie0 = Self::ie(&self.grid[0].1, &coef);
        let ip0 = self.grid[0].1[1];
        let ip1 = self.grid[n - 1].1[1];
        let sphi = (ip1[0] - ip0[0])
            .hypot(ip1[1] - ip0[1])
            .max(f64::MIN_POSITIVE);
        let mut ys: Vec<[f64; 2]> = Vec::with_capacity(n);
        // The polynomial block (the same for re and im), the b column and
        // the data.
        let mut pp = [0.0; 5];
        let mut pb = [[0.0; 3]; 2];
        let mut bb = 0.0;
        let mut r0 = Base::zeros();
        let mut yy = 0.0;
        for (tj, g) in self.grid.iter() {
            let tau = (tj - t) / PRE;
            let ie = Self::ie(g, &coef);
            let pw = [1.0, tau, tau * tau];
            pp[0] += 1.0;
            pp[1] += tau;
            pp[2] += pw[2];
            pp[3] += pw[2] * tau;
            pp[4] += pw[2] * pw[2];
            let y: [f64; 2] = std::array::from_fn(|k| {
                let y = (ie[k] - ie0[k]) / sphi;
                let xb = (g[1][k] - ip0[k]) / sphi;
                for p in 0..3 {
                    pb[k][p] += pw[p] * xb;
                    r0[3 * k + p] += pw[p] * y;
                }
                bb += xb * xb;
                r0[6] += xb * y;
                yy += y * y;
                y
            });
            ys.push(y);
        }
        let mut a0 = SMatrix::<f64, D, D>::zeros();
        for k in 0..2 {
            for p in 0..3 {
                for q in 0..3 {
                    a0[(3 * k + p, 3 * k + q)] = pp[p + q];
                }
                a0[(3 * k + p, 6)] = pb[k][p];
                a0[(6, 3 * k + p)] = pb[k][p];
            }
        }
        a0[(6, 6)] = bb;
        let ridge = 1e-12 * a0.diagonal().max();
        let l = (a0 + SMatrix::<f64, D, D>::identity() * ridge)
            .cholesky()?
            .unpack();
        let u = l.solve_lower_triangular(&r0)?;
        let uu = u.norm_squared();
        // Per candidate: L⁻¹ of its column's products with the baseline,
        // that and u, and its product with the data.
        self.cands.make_contiguous();
        let cands = self.cands.as_slices().0;
        let nc = cands.len();
        let g_first = n - nc;
        let per: Vec<(Base, f64, f64)> = cands
            .iter()
            .enumerate()
            .map(|(k, c)| {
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
                (wq, wq.dot(&u), sy)
            })
            .collect();
        let dof = (2 * n).saturating_sub(NU).max(1) as f64;
        let mut res = Vec::new();
        for lag in 0..NLAG {
            let lag_t = LAG_MIN + lag as f64 * GRID;
            for (ri, &nr) in RAMPS.iter().enumerate() {
                // The change from t − lag − (nr − 1)·GRID over nr grid
                // steps: the mean of the steps of nr candidates.
                let start_t = anchor - lag_t - (nr - 1) as f64 * GRID;
                // The first candidate within half a grid step (the times
                // increase).
                let c = cands.partition_point(|c| c.tc - start_t <= -0.5 * GRID);
                if c == nc || cands[c].tc - start_t >= 0.5 * GRID {
                    continue;
                }
                if c + nr > nc {
                    continue;
                }
                let sc = 1.0 / (nr as f64 * sphi);
                let mut ss = 0.0;
                let mut wq = Base::zeros();
                let (mut wu, mut sy) = (0.0, 0.0);
                for m in 0..nr {
                    let g = &cands[c + m].gram;
                    ss += g[0] + 2.0 * g[1..nr - m].iter().sum::<f64>();
                    let (a, b, e) = &per[c + m];
                    wq += a;
                    wu += b;
                    sy += e;
                }
                let schur = ss * sc * sc + ridge - wq.norm_squared() * sc * sc;
                if schur <= 0.0 || !schur.is_finite() {
                    continue;
                }
                let smy = (sy - wu) * sc;
                let (d, var_d) = (smy / schur, 1.0 / schur);
                let rss = (yy - uu - smy * d).max(0.0) / dof;
                // d̂ in units of the mass scale (the step column and the
                // data both over sphi), the residuals absolute.
                let rss = rss * sphi * sphi;
                if ri == 0 {
                    res.push(rss);
                }
                // The statistic in units of the learnt residual scatter, and
                // over its own learnt scatter per lag (the residuals are
                // correlated).
                let z_ls2 = d * d * sphi * sphi / (var_d * self.res_var.max(f64::MIN_POSITIVE));
                let v = self.z2[ri][lag];
                if armed && self.res_var > 0.0 {
                    let z2 = if v > 0.0 {
                        z_ls2.min(Z_LEARN * Z_LEARN * v)
                    } else {
                        z_ls2
                    };
                    self.z2[ri][lag] = if v > 0.0 { v + w * (z2 - v) } else { z2 };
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
        if !fire && !refining {
            best = None;
        }
        if armed && best.is_none() && !res.is_empty() {
            let r = res.iter().sum::<f64>() / res.len() as f64;
            self.res_var = if self.res_var > 0.0 {
                self.res_var + w * (r.min(Z_LEARN * Z_LEARN * self.res_var) - self.res_var)
            } else {
                r
            };
            self.learnt += GRID;
        }
        let sub = |st: &Step, sign: f64, cands: &VecDeque<Candidate>| {
            let k0 = cands
                .iter()
                .position(|c| (c.tc - st.t_c).abs() < 0.5 * GRID);
            k0.map(|k0| {
                (k0..k0 + st.ramp)
                    .filter_map(|k| cands.get(k))
                    .map(|c| (sign * st.d / st.ramp as f64, c.tc, c.x0))
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default()
        };
        let mut out = None;
        match (self.applied, best) {
            (None, Some(b)) if fire => {
                out = Some((sub(&b, 1.0, &self.cands), b.d));
                self.applied = Some(b);
                self.detected_at = t;
            }
            (Some(a), Some(b)) if a != b => {
                let mut steps = sub(&a, -1.0, &self.cands);
                steps.extend(sub(&b, 1.0, &self.cands));
                out = Some((steps, b.d - a.d));
                self.applied = Some(b);
            }
            _ => {}
        }
        if refining && t >= self.detected_at + REFINE - 0.5 * GRID {
            // The window holds the change: no test until it has left; the
            // models before the re-fit are not the stand's any more.
            self.applied = None;
            self.detected_at = f64::INFINITY;
            self.holdoff_until = t + LAG_MAX + PRE;
            self.grid.clear();
            self.cands.clear();
            self.models.clear();
        }
        out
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
    /// Re-fits with a step `d` of unknown 0 after the samples `post` (those
    /// absorbed since the change, in order: h, φ, y, instruments, phase,
    /// forgetting): b ← b + d·(A − A_post)e₀, the estimate moved by d.
    fn step_unknown0<'a>(
        &mut self,
        d: f64,
        post: impl Iterator<Item = (f64, SVector<f64, N>, f64, &'a [f64], f64, f64)>,
    ) {
        // Each post sample enters with y = its free response: b_post then
        // holds Σ w ζ·free, the correction of the post samples.
        let empty = self.replayed(post);
        for k in 0..2 {
            let pre = (self.a[k] - empty.a[k]).column(0).into_owned();
            self.b[k] += (pre + empty.b[k]) * d;
        }
        self.est[0] += d;
        self.prior[0] += d;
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
    for (d, tc, free) in &corr.steps {
        coupling.step_unknown0(
            *d,
            det.after(*tc).zip(free).map(|(s, &free)| {
                (
                    s.h,
                    SVector::<f64, NP>::from_column_slice(&s.phi),
                    free,
                    &s.reference[..],
                    s.reference[0].atan2(s.reference[1]),
                    s.forget,
                )
            }),
        );
        mass.step_unknown0(
            *d,
            det.after(*tc).zip(free).map(|(s, &free)| {
                (
                    s.h,
                    SVector::<f64, 4>::from_fn(|i, _| s.phi[i]),
                    free,
                    &s.reference[..2],
                    s.reference[0].atan2(s.reference[1]),
                    memory,
                )
            }),
        );
    }
    rate.step(corr.total * mass_scale);
}
