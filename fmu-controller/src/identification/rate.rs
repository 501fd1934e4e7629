//! Mode 4's burn rate (issue 8: `mass_rate` within 2 % of dM/dt in the
//! steady burn) and the knot of M(t) at ignition.
//!
//! **The rate.** [`RateFit`]: a line through the combined mass over 5
//! memories of the mass fit, restarted where the burn changes. From the
//! knot at ignition on, [`EquationRate`]: Ṁ of the heave equation (the
//! coupling fit's unknowns and M̈ at the knot, known side L[F − KZ]),
//! demodulated at both tones and integrated, fitted with the window of the
//! same 5 memories and built at the knot (see the re-fit), so that it
//! holds the burn since the knot where the line, restarted at the
//! detection, has only what came after it. The knot's error in time δt
//! biases it (by about R·δt/(t − t_k), the post-knot line held at the
//! constant before it). It is used until the line, restarted at the
//! knot, has `LINE_SETTLED` memories of data since its last (re)start
//! ([`RateFit::settled`]): the line restarts where the burn changes
//! (burnout, a chunk), and [`Curvature`]'s correction is the line's lag.
//!
//! **After a step of M** (a chunk; the line's past moved by it, not
//! restarted) the burn's rate changes too (the stand's propellant left
//! scaled), and the line learns the new rate over its memory. Where the
//! mass equation has no coupling terms, [`ChunkRate`] gives the rate for
//! `LINE_SETTLED` rate memories after the step: the equation fit's model
//! held from before it, and M's step and change of rate (C's too) fitted
//! on the mass equation since the step's end, the step's size free (the
//! detector's error of it, moved into a fit's past, reads as a change of
//! rate), taken once its own standard deviation of Δ̂ is within
//! `CHUNK_SIGMA` of the rate (the line's until then); then the line's,
//! with its lag of the change of rate Δ̂ added back (Δ̂ times one less
//! the line's share of a hinge, [`hinge_slope_response`]). With coupling terms their fit's estimates
//! re-converge after the step and their coefficients step too: the
//! line's (`tests/mode4.rs`).
//!
//! **Why integrated.** The equation error carries the sensor noise n as
//! (K − Ms² + Cs)·L[n]: small at the drive tone near resonance (iωC·n̂),
//! growing as 2Mω·ν at an offset ν from it, up to L's corner. A fit whose
//! instruments are the tone times a window with an edge (the present, the
//! start of the data) weighs the equation by a spectrum that falls only
//! as 1/ν, and takes that noise in over the whole band: the
//! instrumental-variable fit of the equation with the drive's references
//! was 6-12× its Cramér–Rao bound 1 s after the knot. The integral E_q of
//! the demodulated equation has that noise as L[n] and its derivative at
//! the sample (about white from sample to sample: its correlation time is
//! 1/ωc) plus the small C term's random walk, and its noise at t₀ in
//! c_q: least squares on E_q weighs the equation by the least-squares
//! weights summed from the present back, a test function that vanishes at
//! both ends of the data and varies on the window's scale (the output
//! error in envelope form). 1 s after the knot its scatter is about the
//! bound of the heave equation's unknowns (`tests/mode4.rs`).
//!
//! **The curvature.** The line takes the rate constant over its window,
//! so that a curvature M̈ of the burn lags it by (18/7)·T·M̈ (T the rate
//! memory); [`Curvature`] adds the lag back, M̈ from a quadratic through
//! the combined mass over 2T (its restarts, its hinge at a chunk, and why
//! it waits 6 of its memories after the start of the burn: there); until
//! then a quadratic with uniform weights from past the fits' transient
//! gives the rate once its own standard deviation is small against it.
//! The equation fit takes M̈ as an unknown of its own where the data
//! resolve it (see [`EquationRate`]), and its constant rate otherwise.
//!
//! **The knot.** The fits model every coefficient as linear in time over
//! their memories; at ignition M(t) bends from constant to −R, and a line
//! drawn across the bend lags it for several memories (the coupling fit's
//! the longest), the mass and the line through it with it. [`Knot`]
//! detects the bend on the mass fit's own M, sampled every `KNOT_GRID`
//! over `KNOT_SPAN`: for each candidate knot `KNOT_LAG_MIN`-`KNOT_LAG_MAX`
//! back, a least-squares fit of M = a + b·(τ − t) + r·G(τ − t_k), G the
//! mass fit's own response to a unit hinge max(0, τ − t_k) (its window
//! (1 + a/τ)e^(−a/τ) and line model, in closed form; the filter L left
//! out): r̂ is the change of slope. Its mean (the fits' slow convergence,
//! over `KNOT_MEAN_MEMORY`) and scatter per lag are learnt for
//! `KNOT_LEARN_TIME` once the mass is valid, then with clipping at 3σ; a
//! loss r̂ beyond `KNOT_Z` scatters is the knot, at the lag of the largest
//! residual reduction r̂²·Σg⊥² (on the grid, and the fits' M lags the
//! data by L's delay: found tens of ms off). Its time is then refined on
//! the mass equation ([`Knot::refit`]): for candidate samples every
//! `REFINE_STEP` up to `REFINE_SPAN` before the detected knot (a quarter
//! of it after), the least squares of the mass fit's equation integrated
//! as [`EquationRate`]'s over the kept samples with the knot there (M, Ṁ,
//! C, Ċ fitted at the drive, each constant before the candidate and with
//! the hinge after it, see the re-fit; the integrals' noise about white,
//! see above); the least residual sum of squares is
//! the knot (sought every `REFINE_COARSE` candidates, then around the
//! best). With the hinge the model is exact for a knot at the
//! candidate, and the sum has one minimum (noise-free, `tests/mode4.rs`:
//! 5 ms after the stand's ignition); the noise moves it. The refinement
//! is done twice: at the
//! detection, for the re-fit of all fits, and `REFIT_AGE` after the
//! detected knot with the burn since, for the equation fit's. It is
//! sought once, for ignition (the burn starting from a constant mass):
//! the test ends `KNOT_SPAN` after the rate line's first restart or once
//! the mass has moved by `KNOT_MOVED` (the burn under way without a knot:
//! a later bend, burnout or a chunk, is no ignition).
//!
//! Where it ends without a knot (on the coupled stand the mass fit's
//! slow wander before ignition is as large as the bend), the knot is
//! sought after the fact ([`Knot::late_knot`]) over the samples kept for
//! it (`LATE_SPAN` back, `KNOT_PRE_SPAN` more): candidates every
//! `LATE_GRID`, then finer around the best (as the refinement), each the least
//! squares of the coupling fit's whole equation with the knot there (all
//! its unknowns, constant before the candidate and with the hinge after
//! it; its known side L[F − KZ], free of any fit's estimates: the mass
//! equation's known side carries the coupling fit's estimates across the
//! knot, which pull its minimum early), residuals demodulated at both
//! tones over half drive cycles. The minimum S_k is the knot if it is
//! below S₀, the same least squares with the regressors as recorded
//! (every coefficient linear over the span: no knot in it), by more than
//! `KNOT_Z`² residual variances S_k/(n − 4), n the half cycles, and is not
//! the oldest candidate (a knot at or before the span's start). The
//! fits are then re-fitted as at a detection, once (the knot already
//! older than `REFIT_AGE`). `tests/mode4.rs` counts the false alarms on
//! runs without ignition and prints where the knot is found.
//!
//! **The re-fit.** A fit's normal equations are sums over samples carried
//! along the time-linear model (the carry adds (τ − t)·ratio times a
//! value's regressor to its rate's, τ the sample's time, t the present).
//! With a knot at t_k a coefficient is constant before it and linear
//! after it: a sample before t_k has the rate regressor (t_k − t)·ratio·
//! L[u] (u the value's: Z'', Z', ψ, ψ'), one after it the hinge
//! L[(σ − t_k)₊·u] + (t_k − t)·ratio·L[u], the rate starting at t_k
//! passed through the same filter L; within L's memory after t_k it
//! differs from the recorded L[(σ − τ)·u] by L's free response from its
//! state at t_k ([`Knot::knotted`], from L's states kept with the
//! samples). The coupling and mass fits are re-fitted at the detection as
//! A = A_pre + A_post (A_post replayed from the buffer into an empty
//! copy, A_pre's rate columns replaced by (t_k − t)·ratio times its value
//! columns; b is unchanged); their memories (at most 3 of the mass fit's)
//! forget the knot's error within the first second. The equation fit is
//! built from the kept samples alone (`KNOT_PRE_SPAN` before the
//! earliest candidate on; before the knot it absorbs nothing): its 5
//! memories otherwise reach back seconds before the knot, to the run's
//! start (the loop's closing 4 s before ignition on the test's firing),
//! whose transients the model constant before t_k would pin on M(t_k),
//! C(t_k) and the rate. Its known side L[F − KZ] holds no fit's
//! estimates; the refinement's least squares takes the mass fit's known
//! side as recorded (independent of the detection's knot). The rate line
//! restarts at the detection (the masses since the knot lagged it).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::PI;

use super::{
    change_point, cholesky_columns, ExpCache, IvFit, SvFilterBank, CH_PITCH, CH_TPITCH, CH_TZ,
    CH_Z, NP,
};

/// The rate of a measured mass: a line M(τ) = M + Ṁ (τ − t) fitted
/// through it by exponentially weighted least squares (an [`IvFit`] with
/// the line's own regressors as instruments), restarted where the burn
/// changes (ignition, burnout, an event): when the mean miss of the line's
/// prediction over the last `short` seconds exceeds `RESTART_SIGMA` times
/// the misses' own scatter, the fit drops what it knew and fits a new line
/// from there (then waits `short` before it tests again).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RateFit {
    pub(super) fit: IvFit<2>,
    pub(super) memory: f64,
    pub(super) short: f64,
    /// Mass scale (the fit works in units of it), kg.
    pub(super) scale: f64,
    /// Mean miss over `short`, mean squared miss over `memory`
    /// (normalized), time left before the next test.
    pub(super) mean_miss: f64,
    pub(super) miss2: f64,
    pub(super) holdoff: f64,
    /// The scatter learnt only while the mean miss is within 2σ (see
    /// [`RateFit::learning_scatter_while_unchanged`]).
    pub(super) hold_scatter: bool,
    pub(super) exps: ExpCache,
    /// Restarts so far.
    pub(super) restarts: u32,
    /// Time since the fit started or restarted, s.
    pub(super) span: f64,
}

/// See [`RateFit`].
pub const RESTART_SIGMA: f64 = 4.0;
/// Memories of data after which the line's window (1 + a/T)e^(−a/T),
/// truncated at its start, holds 95 % of its weight ((1 + K)e^(−K) =
/// 0.05): from there `mass_rate` is the line's (see the module
/// documentation).
pub const LINE_SETTLED: f64 = 4.744;

impl RateFit {
    /// `m0`: a mass of the order of those measured [kg], and the first.
    pub fn new(memory: f64, short: f64, m0: f64) -> Self {
        let scale = m0.abs().max(f64::MIN_POSITIVE);
        RateFit {
            fit: IvFit::new(
                memory,
                &[1.0 / memory],
                SVector::<f64, 2>::new(m0 / scale, 0.0),
            ),
            memory,
            short,
            scale,
            mean_miss: 0.0,
            miss2: 0.0,
            holdoff: memory,
            hold_scatter: false,
            exps: ExpCache::new(),
            restarts: 0,
            span: 0.0,
        }
    }

    /// Whether the data since the line's (re)start span `LINE_SETTLED`
    /// memories.
    pub fn settled(&self) -> bool {
        self.span >= LINE_SETTLED * self.memory
    }

    /// Learns the scatter of the misses only while their mean is within
    /// two of its standard deviations: a change of the rate (a kink of
    /// M(t), ignition) makes the misses grow steadily, and a scatter that
    /// learnt them (clipped at the bound, it grows as fast) would never let
    /// the test see the change.
    pub fn learning_scatter_while_unchanged(mut self) -> Self {
        self.hold_scatter = true;
        self
    }

    /// Takes the mass `m` [kg] after a step `h`, at drive phase `phase`;
    /// returns the rate [kg/s].
    #[inline(always)]
    pub fn update(&mut self, h: f64, m: f64, phase: f64) -> f64 {
        let y = m / self.scale;
        let (t, _) = self.fit.estimate();
        let predicted = t[0] + h * t[1] / self.memory;
        let miss = y - predicted;
        self.mean_miss += (1.0 - self.exps.exp(-h / self.short)) * (miss - self.mean_miss);
        self.holdoff -= h;
        self.span += h;
        // The test falls on the step that ends nearest the holdoff's end:
        // the holdoff is a multiple of usual steps, so a comparison with
        // zero would be decided by the rounding of the steps' sum (and
        // differ between masters whose step sizes differ in the last bit).
        if self.holdoff <= 0.5 * h {
            if self.mean_miss.abs() > RESTART_SIGMA * self.miss2.sqrt() && self.miss2 > 0.0 {
                self.fit.restart();
                self.restarts += 1;
                self.holdoff = self.short;
                self.mean_miss = 0.0;
                self.span = 0.0;
            } else if !self.hold_scatter
                || self.miss2 == 0.0
                || self.mean_miss.abs() <= 2.0 * self.miss2.sqrt()
            {
                // The scatter from misses clipped at the test's bound, so
                // that the start and the changes themselves do not inflate it.
                let bound = RESTART_SIGMA * RESTART_SIGMA * self.miss2;
                let m2 = if self.miss2 > 0.0 {
                    (miss * miss).min(bound)
                } else {
                    miss * miss
                };
                self.miss2 += (1.0 - self.exps.exp(-h / self.memory)) * (m2 - self.miss2);
            }
        }
        self.fit
            .absorb(h, &SVector::<f64, 2>::new(1.0, 0.0), y, &[1.0], phase);
        self.fit.estimate().0[1] * self.scale / self.memory
    }
}

/// Spacing of the knot test's history of M and of its candidate knots, s.
pub const KNOT_GRID: f64 = 0.02;
/// Span of the history the hinge is fitted over, s.
pub const KNOT_SPAN: f64 = 1.2;
/// Lags of the candidate knots behind the present, s.
pub const KNOT_LAG_MIN: f64 = 0.1;
pub const KNOT_LAG_MAX: f64 = 0.5;
/// Scatters of r̂ beyond which a knot is declared.
pub const KNOT_Z: f64 = 8.0;
/// Scatters at which the learning clips r̂.
const KNOT_Z_LEARN: f64 = 3.0;
/// Learning time before the test is armed, and the learnt scatter's time
/// constant after it, s.
pub const KNOT_LEARN_TIME: f64 = 2.0;
const KNOT_LEARN_MEMORY: f64 = 5.0;
/// Time constant of the learnt mean of r̂ (the fits' slow convergence), s.
const KNOT_MEAN_MEMORY: f64 = 1.0;
/// Relative move of the mass since the test was armed after which the
/// burn is under way (a later bend is no ignition).
pub const KNOT_MOVED: f64 = 0.01;
const NLAG: usize = 21;
const NHIST: usize = 61;

/// One sample as the fits absorbed it (for the replay).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Absorbed {
    t: f64,
    h: f64,
    phi: [f64; NP],
    y: f64,
    y_m: f64,
    /// The coupling terms' gain in the mass fit's known side (see
    /// `PitchExcitation`).
    gain: f64,
    reference: [f64; 4],
    phase: f64,
    forget: f64,
}

/// L's states at a sample's time t from which a knot there starts its
/// hinge regressors (see [`Knot::knotted`]): those of the inputs Z,
/// (σ − t)Z, ψ, (σ − t)ψ, and Z itself.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct HingeStart {
    t: f64,
    states: [[f64; 6]; 4],
    z: f64,
}

impl Absorbed {
    /// The sample as the mass equation's fits (M, Ṁ, C, Ċ on the drive
    /// tone) absorb it, with the regressors `phi` and the fit's `memory`.
    fn mass_equation<'a>(
        &'a self,
        phi: &[f64; NP],
        memory: f64,
    ) -> (f64, SVector<f64, 4>, f64, &'a [f64], f64, f64) {
        self.mass_equation_with(phi, self.y_m, memory)
    }

    /// As [`Absorbed::mass_equation`] with the known side `y_m`.
    fn mass_equation_with<'a>(
        &'a self,
        phi: &[f64; NP],
        y_m: f64,
        memory: f64,
    ) -> (f64, SVector<f64, 4>, f64, &'a [f64], f64, f64) {
        (
            self.h,
            SVector::<f64, 4>::from_fn(|i, _| phi[i]),
            y_m,
            &self.reference[..2],
            self.phase,
            memory,
        )
    }
}

/// The detector and re-fit of the knot at ignition (see the module
/// documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Knot {
    /// Projection weights of r̂ over the history, per age (newest first)
    /// those of every lag, and Σ(g − ḡ)² per lag.
    weights: Vec<[f64; NLAG]>,
    info: [f64; NLAG],
    /// The mass fit's M at grid times, kg (newest last).
    history: VecDeque<f64>,
    next_grid: f64,
    /// Learnt mean square of r̂ per lag, and the learning time so far.
    r2: [f64; NLAG],
    r_mean: [f64; NLAG],
    learnt: f64,
    samples: VecDeque<Absorbed>,
    /// The hinge starts of the samples that can still be candidates of the
    /// refinement (the newest).
    starts: VecDeque<HingeStart>,
    /// The detected knot time, until the equation fit's re-fit
    /// `REFIT_AGE` after it.
    pending: Option<f64>,
    /// The knot time (refined at the detection's re-fit and again at the
    /// equation fit's).
    time: Option<f64>,
    /// When the rate line first restarted (a change of the burn), and
    /// whether the test has ended without a knot.
    changed_at: Option<f64>,
    ended: bool,
    /// The rate line's restarts and the mass when the test was armed.
    restarts_armed: u32,
    m_armed: f64,
    /// The fits' parameter scales, and a copy of the filter bank (its
    /// discretizations) for the free responses of the hinge regressors.
    scale: [f64; NP],
    bank: Option<SvFilterBank<5>>,
    /// The knot found after the fact ([`Knot::late_knot`]), until its
    /// re-fit.
    late: Option<f64>,
}

/// The fitted present value of a line over the window (1 + a/τ)e^(−a/τ)
/// of age a through a unit hinge max(0, x − a) (x the knot's age), in
/// closed form: with u = a/τ, X = x/τ and the window's moments
/// s_k = ∫w·a^k da = (k! + (k+1)!)τ^(k+1) (2τ, 3τ², 8τ³), the line c − m·a
/// fitted has c = (s₂f₀ − s₁f₁)/(s₀s₂ − s₁²) with f_k = ∫₀ˣ w·a^k (x − a) da
/// = τ^(k+2)[X(J_k + J_(k+1)) − (J_(k+1) + J_(k+2))], J_k = ∫₀^X u^k e^(−u) du:
/// c = τ(8F₀ − 3F₁)/7 for F_k the bracket.
fn hinge_response(tau: f64, x: f64) -> f64 {
    hinge_brackets(tau, x).map_or(0.0, |(f0, f1)| tau * (8.0 * f0 - 3.0 * f1) / 7.0)
}

/// The brackets F₀, F₁ of [`hinge_response`] (None for x ≤ 0: no hinge
/// yet).
fn hinge_brackets(tau: f64, x: f64) -> Option<(f64, f64)> {
    if x <= 0.0 {
        return None;
    }
    let big_x = x / tau;
    let j = lower_gamma_moments(big_x);
    let f0 = big_x * (j[0] + j[1]) - (j[1] + j[2]);
    let f1 = big_x * (j[1] + j[2]) - (j[2] + j[3]);
    Some((f0, f1))
}

/// The fitted slope of the line of [`hinge_response`] through the unit
/// hinge (its share of a change of rate x = `x` ago): with the same
/// moments m = (s₁f₀ − s₀f₁)/(s₀s₂ − s₁²) = (3F₀ − 2F₁)/7, 1 for x → ∞.
pub fn hinge_slope_response(tau: f64, x: f64) -> f64 {
    hinge_brackets(tau, x).map_or(0.0, |(f0, f1)| (3.0 * f0 - 2.0 * f1) / 7.0)
}

/// J_k = ∫₀^X u^k e^(−u) du for k = 0..3: k!·(1 − e^(−X) Σ_{i≤k} X^i/i!)
/// for X ≥ 1, and k!·e^(−X) Σ_{i>k} X^i/i! (no cancellation) below.
fn lower_gamma_moments(x: f64) -> [f64; 4] {
    let factorial = [1.0, 1.0, 2.0, 6.0];
    let e = (-x).exp();
    std::array::from_fn(|k| {
        if x >= 1.0 {
            let (mut term, mut sum) = (1.0, 1.0);
            for i in 1..=k {
                term *= x / i as f64;
                sum += term;
            }
            factorial[k] * (1.0 - e * sum)
        } else {
            let mut term = 1.0;
            for i in 1..=k + 1 {
                term *= x / i as f64;
            }
            let (mut sum, mut i) = (0.0, k + 1);
            while term > 1e-17 * sum || sum == 0.0 {
                sum += term;
                i += 1;
                term *= x / i as f64;
                if i > 60 {
                    break;
                }
            }
            factorial[k] * e * sum
        }
    })
}

impl Knot {
    /// `memory`: the mass fit's; `scale`: the fits' parameter scales.
    pub fn new(memory: f64, scale: [f64; NP]) -> Self {
        let mut weights = vec![[0.0; NLAG]; NHIST];
        let mut info = [0.0; NLAG];
        let response = |x: f64| hinge_response(memory, x);
        for (l, inf) in info.iter_mut().enumerate() {
            let lag = KNOT_LAG_MIN + l as f64 * KNOT_GRID;
            let g: [f64; NHIST] = std::array::from_fn(|j| response(lag - j as f64 * KNOT_GRID));
            // g less its projection on the line a + b·(τ − t): r̂ is the
            // change of slope whatever the slope before.
            let n = NHIST as f64;
            let x: [f64; NHIST] = std::array::from_fn(|j| -(j as f64) * KNOT_GRID);
            let (mx, mg) = (x.iter().sum::<f64>() / n, g.iter().sum::<f64>() / n);
            let sxx: f64 = x.iter().map(|x| (x - mx).powi(2)).sum();
            let sxg: f64 = x.iter().zip(&g).map(|(x, g)| (x - mx) * (g - mg)).sum();
            let perp: Vec<f64> = x
                .iter()
                .zip(&g)
                .map(|(x, g)| (g - mg) - sxg / sxx * (x - mx))
                .collect();
            *inf = perp.iter().map(|p| p * p).sum();
            for (w, p) in weights.iter_mut().zip(&perp) {
                w[l] = p / *inf;
            }
        }
        Knot {
            weights,
            info,
            history: VecDeque::with_capacity(NHIST + 1),
            next_grid: f64::NEG_INFINITY,
            r2: [0.0; NLAG],
            r_mean: [0.0; NLAG],
            learnt: 0.0,
            samples: VecDeque::new(),
            starts: VecDeque::new(),
            pending: None,
            time: None,
            changed_at: None,
            ended: false,
            restarts_armed: 0,
            m_armed: 0.0,
            scale,
            bank: None,
            late: None,
        }
    }

    /// The detected knot time, if any.
    pub fn time(&self) -> Option<f64> {
        self.time
    }

    /// Keeps a sample the fits absorbed at `t` (until the knot; `gain`:
    /// the coupling terms' in the mass fit's known side `y_m`), with the
    /// states of the `filters` there (`dt`: t less their epoch) and the
    /// heave `z`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn record(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        y_m: f64,
        gain: f64,
        reference: &[f64; 4],
        phase: f64,
        forget: f64,
        filters: &SvFilterBank<5>,
        dt: f64,
        z: f64,
    ) {
        if self.done() {
            return;
        }
        self.record_active(
            t, h, phi, y, y_m, gain, reference, phase, forget, filters, dt, z,
        );
    }

    /// Whether the test and the re-fits are over (nothing to keep or
    /// observe any more).
    #[inline(always)]
    fn done(&self) -> bool {
        self.ended || (self.time.is_some() && self.pending.is_none())
    }

    /// [`Knot::record`] while the test or a re-fit is to come (out of
    /// line: the steps after them pay only the test of [`Knot::done`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn record_active(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        y_m: f64,
        gain: f64,
        reference: &[f64; 4],
        phase: f64,
        forget: f64,
        filters: &SvFilterBank<5>,
        dt: f64,
        z: f64,
    ) {
        if self.bank.is_none() {
            self.bank = Some(filters.clone());
        }
        self.samples.push_back(Absorbed {
            t,
            h,
            phi: phi.as_slice().try_into().expect("NP"),
            y,
            y_m,
            gain,
            reference: *reference,
            phase,
            forget,
        });
        if self
            .pending
            .is_none_or(|tk| t <= tk + 0.25 * REFINE_SPAN + REFINE_MARGIN + SAME_INSTANT)
        {
            let column = |ch: usize| -> [f64; 6] { std::array::from_fn(|i| filters.x[(i, ch)]) };
            let (xz, xtz) = (column(CH_Z), column(CH_TZ));
            let (xp, xtp) = (column(CH_PITCH), column(CH_TPITCH));
            self.starts.push_back(HingeStart {
                t,
                states: [
                    xz,
                    std::array::from_fn(|i| xtz[i] - dt * xz[i]),
                    xp,
                    std::array::from_fn(|i| xtp[i] - dt * xp[i]),
                ],
                z,
            });
        }
        // The earliest candidate of the knot detected (before one, of the
        // search after the fact): the hinge starts back to it, the samples
        // back to `KNOT_PRE_SPAN` before it.
        self.keep_from(match self.pending {
            Some(tk) => tk - REFINE_SPAN,
            None => t - LATE_SPAN,
        });
    }

    /// Drops the hinge starts before `earliest` (less `REFINE_MARGIN`)
    /// and the samples before it less `KNOT_PRE_SPAN`.
    fn keep_from(&mut self, earliest: f64) {
        while self
            .samples
            .front()
            .is_some_and(|s| s.t < earliest - 2.0 * REFINE_MARGIN - KNOT_PRE_SPAN - SAME_INSTANT)
        {
            self.samples.pop_front();
        }
        while self
            .starts
            .front()
            .is_some_and(|s| s.t < earliest - REFINE_MARGIN - SAME_INSTANT)
        {
            self.starts.pop_front();
        }
    }

    /// Takes the mass fit's M [kg] at `t` (`valid`: the mass is valid;
    /// `rate`: the rate line, whose first restart, a change of the burn,
    /// leaves the test `KNOT_SPAN` to find the knot: after it, or once the
    /// mass has moved by `KNOT_MOVED`, the burn has begun without one, and a
    /// later bend is no ignition); returns the age of a knot detected now.
    #[inline(always)]
    pub fn observe(&mut self, t: f64, h: f64, m: f64, valid: bool, rate: &RateFit) -> Option<f64> {
        if self.done() {
            return None;
        }
        self.observe_active(t, h, m, valid, rate)
    }

    /// [`Knot::observe`] while the test or a re-fit is to come (out of
    /// line, as [`Knot::record_active`]).
    #[inline(never)]
    fn observe_active(
        &mut self,
        t: f64,
        h: f64,
        m: f64,
        valid: bool,
        rate: &RateFit,
    ) -> Option<f64> {
        if let Some(tk) = self.pending {
            // The equation fit's re-fit on the step that ends nearest
            // `REFIT_AGE` after the detected knot (see the rate line's test
            // for the half step).
            if t - tk < REFIT_AGE - 0.5 * h {
                return None;
            }
            self.pending = None;
            return Some(t - tk);
        }
        if self.learnt < KNOT_LEARN_TIME {
            self.restarts_armed = rate.restarts;
            self.m_armed = m;
        } else if (m - self.m_armed).abs() > KNOT_MOVED * self.m_armed {
            self.changed_at = Some(t - KNOT_SPAN);
        } else if rate.restarts > self.restarts_armed && self.changed_at.is_none() {
            self.changed_at = Some(t);
        }
        if self.changed_at.is_some_and(|tc| t - tc > KNOT_SPAN) {
            self.ended = true;
            if let Some(tk) = self.late_knot() {
                // The samples kept as for a knot detected at tk.
                self.keep_from(tk - REFINE_SPAN);
                self.time = Some(tk);
                self.late = Some(tk);
                return Some(t - tk);
            }
            self.samples = VecDeque::new();
            self.starts = VecDeque::new();
            return None;
        }
        if !valid {
            self.history.clear();
            return None;
        }
        if t < self.next_grid - 0.5 * h {
            return None;
        }
        self.next_grid = t + KNOT_GRID;
        self.history.push_back(m);
        if self.history.len() > NHIST {
            self.history.pop_front();
        }
        if self.history.len() < NHIST {
            return None;
        }
        // The history newest first in one array, for the projections' sums.
        let mut newest_first = [0.0; NHIST];
        for (a, &y) in newest_first.iter_mut().zip(self.history.iter().rev()) {
            *a = y;
        }
        // Every lag's sum at once, over the ages in turn (each from the
        // start value and in the order of `Iterator::sum`).
        let mut r = [[0.0f64; 0].iter().sum::<f64>(); NLAG];
        for (y, w) in newest_first.iter().zip(&self.weights) {
            for (r, w) in r.iter_mut().zip(w) {
                *r += y * w;
            }
        }
        let r: [f64; NLAG] = std::array::from_fn(|l| r[l] - self.r_mean[l]);
        if self.learnt < KNOT_LEARN_TIME {
            self.learnt += KNOT_GRID;
            let n = self.learnt / KNOT_GRID;
            let k = (1.0 / n).max(1.0 - (-KNOT_GRID / KNOT_MEAN_MEMORY).exp());
            for ((s, m), x) in self.r2.iter_mut().zip(&mut self.r_mean).zip(r) {
                *m += k * x;
                *s += (x * x * (1.0 - k) - *s) / n;
            }
            return None;
        }
        let fired = r
            .iter()
            .zip(self.r2)
            .any(|(&x, s)| x < 0.0 && x * x > KNOT_Z * KNOT_Z * s);
        if fired {
            let (l, _) = r
                .iter()
                .zip(self.info)
                .enumerate()
                .filter(|(_, (&x, _))| x < 0.0)
                .map(|(l, (&x, inf))| (l, x * x * inf))
                .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
            let lag = KNOT_LAG_MIN + l as f64 * KNOT_GRID;
            // The samples back to the earliest candidate of a knot
            // detected now.
            self.keep_from(t - KNOT_LAG_MAX - KNOT_GRID - REFINE_SPAN);
            self.time = Some(t - lag);
            self.pending = self.time;
            return Some(lag);
        }
        let k = 1.0 - (-KNOT_GRID / KNOT_LEARN_MEMORY).exp();
        let km = 1.0 - (-KNOT_GRID / KNOT_MEAN_MEMORY).exp();
        for ((s, m), x) in self.r2.iter_mut().zip(&mut self.r_mean).zip(r) {
            let clip = KNOT_Z_LEARN * s.sqrt();
            let xc = x.clamp(-clip, clip);
            *m += km * xc;
            *s += k * (xc * xc - *s);
        }
        None
    }

    /// At the knot's detection `age` ago: re-fits the coupling and mass
    /// fits with the knot, its time refined first, rebuilds the equation
    /// fit from the kept samples with it and restarts the rate line; at
    /// `REFIT_AGE` after the detected knot: refines its time again and
    /// rebuilds the equation fit alone (see the module documentation).
    /// The fits are solved again; true at the detection (the masses of the
    /// coupling and mass fits changed).
    pub(super) fn refit(
        &mut self,
        age: f64,
        coupling: &mut IvFit<NP>,
        mass: &mut IvFit<4>,
        rate: &mut RateFit,
        eq: &mut EquationRate,
        memory: f64,
    ) -> bool {
        let detection = self.pending.is_some() || self.late.is_some();
        let found = match self.late.take() {
            Some(tk) => self.sample_at(tk),
            None => self.refined_knot(age),
        };
        if let (Some(k), Some(last)) = (found, self.samples.back()) {
            let (tk, age) = (self.samples[k].t, last.t - self.samples[k].t);
            self.time = Some(tk);
            let knotted = self.knotted(k);
            let samples = || self.samples.iter().zip(&knotted);
            if detection {
                let post = || samples().skip(k + 1);
                coupling.knot(
                    age,
                    post().map(|(s, phi)| {
                        (
                            s.h,
                            SVector::<f64, NP>::from_column_slice(phi),
                            s.y,
                            &s.reference[..],
                            s.phase,
                            s.forget,
                        )
                    }),
                );
                mass.knot(age, post().map(|(s, phi)| s.mass_equation(phi, memory)));
                coupling.resolve(&last.reference, last.phase, last.forget);
                mass.resolve(&last.reference[..2], last.phase, memory);
            }
            eq.rebuild(
                tk,
                samples().map(|(s, phi)| (s.t, s.h, phi, s.y, s.gain, &s.reference)),
            );
        }
        if detection {
            rate.restart_at_knot();
            self.history.clear();
        }
        if self.pending.is_none() {
            self.samples = VecDeque::new();
            self.starts = VecDeque::new();
        }
        detection
    }

    /// The kept samples' regressors with the knot at the `k`-th sample's
    /// time t_k, each rate regressor of a value constant before t_k and
    /// linear after it (the carry of the fits adds (τ − t)·ratio times the
    /// value's regressor to it, τ the sample's time, t the present):
    /// (t_k − τ)·ratio·L[u] before t_k, so that it is carried to
    /// (t_k − t)·ratio·L[u]; after it the hinge L[(σ − t_k)₊·u] (u = Z'',
    /// Z', ψ, ψ': the rate starting at t_k, through the same filter L)
    /// instead of L[(σ − τ)·u] as recorded. Those differ by L's free
    /// response D from its state at t_k for the input before it. In L's
    /// companion form (L[u] = x₂, s L[u] = ωc x₃, s² L[u] = ωc² x₄ of the
    /// states x for the input u), with (σ − t_k)Z'' = ((σ − t_k)Z)'' − 2Z'
    /// and the δ at t_k where the hinge (σ − t_k)₊Z has its kink: D =
    /// ωc² x₄[(σ−t_k)Z] − 2ωc x₃[Z] − Z(t_k)·x₂[B] for Z'' (B the input
    /// vector: L's impulse response), ωc x₃[(σ−t_k)Z] − x₂[Z] for Z',
    /// x₂[(σ−t_k)ψ] for ψ, ωc x₃[(σ−t_k)ψ] − x₂[ψ] for ψ', each state
    /// carried from t_k by the filter's own discretization without input.
    fn knotted(&self, k: usize) -> Vec<[f64; NP]> {
        let tk = self.samples[k].t;
        let ratio = |i: usize| self.scale[i + 1] / self.scale[i];
        let pre = self.samples.iter().take(k + 1).map(|s| {
            let mut phi = s.phi;
            for i in (0..NP).step_by(2) {
                phi[i + 1] = (tk - s.t) * ratio(i) * phi[i];
            }
            phi
        });
        let mut knotted: Vec<[f64; NP]> = pre.collect();
        self.hinged(k, false, &mut knotted);
        let n = knotted.len();
        knotted.extend(self.samples.iter().skip(n).map(|s| s.phi));
        knotted
    }

    /// Appends to `out` the regressors of [`Knot::knotted`] after the
    /// `k`-th sample, the hinge's corrections from L's free response from
    /// the knot's state; with `negligible`, up to the sample after which
    /// every channel's state is below `NEGLIGIBLE` times its largest at
    /// the knot (the samples after it: their regressors as recorded).
    /// None (the recorded regressors throughout) without a hinge start.
    fn hinged(&self, k: usize, negligible: bool, out: &mut Vec<[f64; NP]>) {
        let tk = self.samples[k].t;
        let (Some(start), Some(mut bank)) = (self.start_at(tk), self.bank.clone()) else {
            return;
        };
        let [z, tz, p, tp] = start.states;
        let impulse: [f64; 6] = std::array::from_fn(|i| bank.ss.b[i] * start.z);
        let states = [tz, z, impulse, tp, p];
        for (ch, x) in states.iter().enumerate() {
            bank.x
                .set_column(ch, &SVector::<f64, 6>::from_column_slice(x));
        }
        let max_abs = |x: &[f64]| x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let floor: [f64; 5] = std::array::from_fn(|ch| NEGLIGIBLE * max_abs(&states[ch]));
        let zero = [0.0; 5];
        for s in self.samples.iter().skip(k + 1) {
            bank.step(&zero, &zero, s.h);
            let [tz, z, b, tp, p] = std::array::from_fn(|ch| bank.outputs(ch));
            let d = [tz[2] - 2.0 * z[1] - b[0], tz[1] - z[0], tp[0], tp[1] - p[0]];
            let mut phi = s.phi;
            for (i, d) in d.iter().enumerate() {
                phi[2 * i + 1] -= self.scale[2 * i + 1] * d;
            }
            out.push(phi);
            if negligible && (0..5).all(|ch| max_abs(bank.x.column(ch).as_slice()) <= floor[ch]) {
                return;
            }
        }
    }

    /// The hinge start kept for the sample at `t`.
    fn start_at(&self, t: f64) -> Option<&HingeStart> {
        let k = self.starts.partition_point(|s| s.t < t);
        self.starts.get(k).filter(|s| s.t == t)
    }

    /// The kept sample nearest the time `tc`.
    fn sample_at(&self, tc: f64) -> Option<usize> {
        let k = self.samples.partition_point(|s| s.t < tc);
        let d = |k: usize| (self.samples[k].t - tc).abs();
        match (k.checked_sub(1), k < self.samples.len()) {
            (Some(j), true) => Some(if d(j) <= d(k) { j } else { k }),
            (Some(j), false) => Some(j),
            (None, true) => Some(k),
            (None, false) => None,
        }
    }

    /// The knot's sample refined (see the module documentation): for
    /// candidate samples every `REFINE_STEP` around the knot detected
    /// `age` ago, the least squares of the mass equation's integrals over
    /// the kept samples with the knot there ([`Knot::integrated_residual`]);
    /// the sample of the least residual sum of squares.
    fn refined_knot(&self, age: f64) -> Option<usize> {
        let t = self.samples.back()?.t;
        let from = self.samples.front()?.t + REFINE_MARGIN - SAME_INSTANT;
        let detected = t - age;
        let n = (REFINE_SPAN / REFINE_STEP).round() as i32;
        let criterion = |j: i32| -> Option<(usize, f64)> {
            let k = self.sample_at(detected - j as f64 * REFINE_STEP)?;
            let tc = self.samples[k].t;
            if tc <= from || self.start_at(tc).is_none() {
                return None;
            }
            Some((k, self.integrated_residual(&self.knotted(k), tc, from)))
        };
        let coarse = (-n / 4..=n)
            .step_by(REFINE_COARSE)
            .filter_map(|j| criterion(j).map(|c| (j, c)))
            .min_by(|c, d| c.1 .1.total_cmp(&d.1 .1));
        let Some(coarse) = coarse else {
            return self.sample_at(detected);
        };
        let inside = |j: i32| {
            if (-n / 4..=n).contains(&j) {
                criterion(j)
            } else {
                None
            }
        };
        Some(finer(coarse, REFINE_COARSE as i32, &[1], inside).1 .0)
    }

    /// The least sum of squares of [`EquationRate`]'s integrals with the
    /// knot at `tk` (the regressors `knotted`, the known side as
    /// recorded), over the kept samples from the time `from` on, with
    /// uniform weights (the window of the rate's fit left out: the same
    /// knots on the test's seeds, at a fraction of the cost), from the
    /// sums of the integrals' products.
    fn integrated_residual(&self, knotted: &[[f64; NP]], tk: f64, from: f64) -> f64 {
        let ratio = self.scale[1] / self.scale[0];
        let (mut e, mut p) = ([0.0; 2], [SVector::<f64, 4>::zeros(); 2]);
        // Σh PPᵀ over both quadratures, Σh P and Σh per quadrature, Σh PE,
        // Σh E per quadrature, Σh E².
        let mut pp = SMatrix::<f64, 4, 4>::zeros();
        let (mut p1, mut n1) = ([SVector::<f64, 4>::zeros(); 2], 0.0);
        let (mut pe, mut e1, mut ee) = (SVector::<f64, 4>::zeros(), [0.0; 2], 0.0);
        let samples = self.samples.iter().zip(knotted);
        for (s, phi) in samples.filter(|(s, _)| s.t >= from) {
            let x = carried(phi, (s.t - tk) * ratio);
            let h = s.h;
            for q in 0..2 {
                let z = h * s.reference[q];
                e[q] += z * s.y_m;
                p[q] += x * z;
                let hp = p[q] * h;
                pp.ger(1.0, &hp, &p[q], 1.0);
                p1[q] += hp;
                pe += hp * e[q];
                e1[q] += h * e[q];
                ee += h * e[q] * e[q];
            }
            n1 += h;
        }
        let mut g = SMatrix::<f64, 6, 6>::zeros();
        let mut r = SVector::<f64, 6>::zeros();
        g.fixed_view_mut::<4, 4>(0, 0).copy_from(&pp);
        r.fixed_rows_mut::<4>(0).copy_from(&pe);
        for q in 0..2 {
            g.fixed_view_mut::<4, 1>(0, 4 + q).copy_from(&p1[q]);
            g.fixed_view_mut::<1, 4>(4 + q, 0)
                .copy_from(&p1[q].transpose());
            g[(4 + q, 4 + q)] = n1;
            r[4 + q] = e1[q];
        }
        least_squares(&g, &r, ee).map_or(f64::INFINITY, |(_, rss)| rss)
    }

    /// The rate regressors' carry ratios (0 at the values').
    fn ratios(&self) -> [f64; NP] {
        std::array::from_fn(|i| {
            if i % 2 == 1 {
                self.scale[i] / self.scale[i - 1]
            } else {
                0.0
            }
        })
    }

    /// Adds to the normal equations of [`LateSums::residual_coupled`] the
    /// half-cycle batch of the samples `f..=l` with the regressors `phi`.
    #[allow(clippy::too_many_arguments)]
    fn accumulate(
        &self,
        f: usize,
        l: usize,
        t: f64,
        phi: impl Fn(usize) -> [f64; NP],
        ata: &mut SMatrix<f64, NP, NP>,
        atb: &mut SVector<f64, NP>,
        btb: &mut f64,
    ) {
        add_rows(&self.rows(f, l, t, phi), ata, atb, btb);
    }

    /// The demodulated rows and known sides of the half-cycle batch of
    /// the samples `f..=l` with the regressors `phi`, carried to `t`.
    fn rows(
        &self,
        f: usize,
        l: usize,
        t: f64,
        phi: impl Fn(usize) -> [f64; NP],
    ) -> ([SVector<f64, NP>; 4], [f64; 4]) {
        let ratio = self.ratios();
        let mut y = [0.0; 4];
        let mut p = [SVector::<f64, NP>::zeros(); 4];
        for i in f..=l {
            let (s, phi) = (&self.samples[i], phi(i));
            let x = SVector::<f64, NP>::from_fn(|i, _| {
                if i % 2 == 1 {
                    phi[i] + ratio[i] * (s.t - t) * phi[i - 1]
                } else {
                    phi[i]
                }
            });
            for j in 0..4 {
                y[j] += s.y * s.reference[j];
                p[j] += x * s.reference[j];
            }
        }
        (p, y)
    }

    /// The knot sought after the fact, where the test ends without one
    /// (the burn found under way): the least squares of the coupling fit's
    /// equation ([`LateSums::residual_coupled`]) over the kept samples for
    /// candidates every `LATE_GRID` from `LATE_SPAN` back to
    /// `KNOT_LAG_MIN` back, then in the stages `LATE_STAGES` ever finer
    /// around the best so far, down to every `REFINE_STEP`. The knot if
    /// its residual sum of squares S_k is below S₀,
    /// the equation's with the samples as recorded (the fits' model,
    /// linear throughout: no knot in the span), by more than `KNOT_Z`²
    /// times the residual variance S_k/(4n − NP) (4 equations for each of
    /// the n half cycles, NP unknowns; the knot's time is the one
    /// parameter the two models differ by), and not the oldest candidate
    /// (a knot at or before the span's start).
    fn late_knot(&self) -> Option<f64> {
        let t = self.samples.back()?.t;
        let from = self.samples.front()?.t + REFINE_MARGIN - SAME_INSTANT;
        let sums = LateSums::new(self, t, from);
        let mut post = Vec::new();
        let mut candidate = |tc: f64| -> Option<(usize, f64)> {
            let k = self.sample_at(tc)?;
            let tc = self.samples[k].t;
            if tc <= from || self.start_at(tc).is_none() {
                return None;
            }
            Some((k, sums.residual(self, k, t, &mut post)))
        };
        let least = |c: &(usize, f64), d: &(usize, f64)| c.1.total_cmp(&d.1);
        let n = ((LATE_SPAN - KNOT_LAG_MIN) / LATE_GRID).round() as i32;
        let coarse: Vec<(usize, f64)> = (0..=n)
            .filter_map(|j| candidate(t - LATE_SPAN + j as f64 * LATE_GRID))
            .collect();
        let best = coarse.iter().copied().min_by(least)?;
        if best.0 == coarse[0].0 {
            return None;
        }
        let tc = self.samples[best.0].t;
        let span = (LATE_GRID / REFINE_STEP).round() as i32;
        let (_, (k, s_k)) = finer((0, best), span, &LATE_STAGES, |j| {
            candidate(tc + j as f64 * REFINE_STEP)
        });
        let (s_0, batches) = sums.residual_coupled();
        let variance = s_k / ((4 * batches).saturating_sub(NP).max(1) as f64);
        (s_0 - s_k > KNOT_Z * KNOT_Z * variance).then(|| self.samples[k].t)
    }
}

/// A coarse search's best `found` (index j, (sample, criterion)) refined
/// in `stages` ever finer: at a stage of step s, the indices j ± i·s for
/// 0 < i·s < the previous stage's step (the first's `span`), the least
/// `criterion` among them taken where below the best so far (the first of
/// equals, in the order j − s, j + s, j − 2s, ...).
fn finer(
    mut found: (i32, (usize, f64)),
    mut span: i32,
    stages: &[i32],
    mut criterion: impl FnMut(i32) -> Option<(usize, f64)>,
) -> (i32, (usize, f64)) {
    for &step in stages {
        let j0 = found.0;
        let stage = (1..span / step)
            .flat_map(|i| [j0 - i * step, j0 + i * step])
            .filter_map(|j| criterion(j).map(|c| (j, c)))
            .min_by(|c, d| c.1 .1.total_cmp(&d.1 .1));
        if let Some(c) = stage.filter(|c| c.1 .1 < found.1 .1) {
            found = c;
        }
        span = step;
    }
    found
}

/// Adds a half-cycle batch's demodulated rows and known sides to the
/// normal equations.
#[inline(always)]
fn add_rows(
    (p, y): &([SVector<f64, NP>; 4], [f64; 4]),
    ata: &mut SMatrix<f64, NP, NP>,
    atb: &mut SVector<f64, NP>,
    btb: &mut f64,
) {
    for j in 0..4 {
        *ata += p[j] * p[j].transpose();
        *atb += p[j] * y[j];
        *btb += y[j] * y[j];
    }
}

/// [`LateSums::residual_coupled`] for [`Knot::late_knot`]'s candidates from
/// per-batch sums. Before the knot t_k a sample's rate regressors carried
/// to the present t are (t_k − t)·ratio·φ_value, linear in t_k: a half
/// cycle's demodulated rows are a + (t_k − t)·c, its normal equations
/// AA + τ(AC + CA) + τ²CC (τ = t_k − t), summed over the batches before
/// the knot once. After the hinge's correction is negligible (see
/// `NEGLIGIBLE`) the regressors are the recorded ones, the same for
/// every candidate: their batches' normal equations summed once from the
/// end. Only the batches between are accumulated for each candidate.
struct LateSums {
    /// The closed half-cycle batches: first and last sample.
    batches: Vec<(usize, usize)>,
    /// Over the batches before the b-th: AA, AC + CA, CC, Ay, Cy, y².
    pre: Vec<Normal>,
    /// Over the batches from the b-th on, the recorded regressors: the
    /// normal matrix, right side and y².
    rec: Vec<(SMatrix<f64, NP, NP>, SVector<f64, NP>, f64)>,
    /// Each batch's demodulated rows and known sides, the recorded
    /// regressors.
    rows: Vec<([SVector<f64, NP>; 4], [f64; 4])>,
    /// Where every kept sample's step has one discretization Φ: L's
    /// outputs x₂, ωc x₃, ωc² x₄ n steps after a state x, as the rows
    /// r·Φⁿ (n = 1, 2, ...), up to the n after which their largest entry
    /// is below `NEGLIGIBLE` times that at n = 0 (ωc²): the hinge's free
    /// response in 8 dot products a sample instead of 5 filter steps.
    free: Option<Vec<[SVector<f64, 6>; 3]>>,
}

#[derive(Clone, Copy)]
struct Normal {
    aa: SMatrix<f64, NP, NP>,
    ac: SMatrix<f64, NP, NP>,
    cc: SMatrix<f64, NP, NP>,
    ay: SVector<f64, NP>,
    cy: SVector<f64, NP>,
    yy: f64,
}

/// The hinge's free response is negligible once L's state (each
/// channel's, or the rows r·Φⁿ that read it) is below this fraction of
/// its largest at the knot: L is stable, so from there on the corrections
/// to the rate regressors stay below 1e-13 of their bound at the knot, and
/// the residual sums change by that fraction of the corrections' share at
/// most, as little as the rounding of sums over thousands of samples
/// (1e-16 each): a candidate's residual moves only where it ties another's
/// to about 1e-13.
const NEGLIGIBLE: f64 = 1e-13;

impl LateSums {
    fn new(knot: &Knot, t: f64, from: f64) -> Self {
        let ratio = knot.ratios();
        let samples = &knot.samples;
        let mut batches = Vec::new();
        let mut first = None::<usize>;
        for (i, s) in samples.iter().enumerate().filter(|(_, s)| s.t >= from) {
            let f = *first.get_or_insert(i);
            if (s.phase - samples[f].phase).rem_euclid(2.0 * PI) > PI {
                batches.push((f, i));
                first = None;
            }
        }
        let zero = Normal {
            aa: SMatrix::zeros(),
            ac: SMatrix::zeros(),
            cc: SMatrix::zeros(),
            ay: SVector::zeros(),
            cy: SVector::zeros(),
            yy: 0.0,
        };
        let mut pre = vec![zero];
        for &(f, l) in &batches {
            let mut a = [SVector::<f64, NP>::zeros(); 4];
            let mut c = [SVector::<f64, NP>::zeros(); 4];
            let mut y = [0.0; 4];
            for s in samples.range(f..=l) {
                let xa =
                    SVector::<f64, NP>::from_fn(|i, _| if i % 2 == 1 { 0.0 } else { s.phi[i] });
                let xc = SVector::<f64, NP>::from_fn(|i, _| {
                    if i % 2 == 1 {
                        ratio[i] * s.phi[i - 1]
                    } else {
                        0.0
                    }
                });
                for j in 0..4 {
                    y[j] += s.y * s.reference[j];
                    a[j] += xa * s.reference[j];
                    c[j] += xc * s.reference[j];
                }
            }
            let mut n = *pre.last().expect("the empty sum");
            for j in 0..4 {
                n.aa += a[j] * a[j].transpose();
                n.ac += a[j] * c[j].transpose() + c[j] * a[j].transpose();
                n.cc += c[j] * c[j].transpose();
                n.ay += a[j] * y[j];
                n.cy += c[j] * y[j];
                n.yy += y[j] * y[j];
            }
            pre.push(n);
        }
        let rows: Vec<_> = batches
            .iter()
            .map(|&(f, l)| knot.rows(f, l, t, |i| samples[i].phi))
            .collect();
        let mut rec = vec![(SMatrix::zeros(), SVector::zeros(), 0.0); batches.len() + 1];
        for (b, rows) in rows.iter().enumerate().rev() {
            let (mut ata, mut atb, mut btb) = rec[b + 1];
            add_rows(rows, &mut ata, &mut atb, &mut btb);
            rec[b] = (ata, atb, btb);
        }
        let free = knot.bank.as_ref().and_then(|bank| {
            let h = samples.front()?.h;
            if samples.iter().any(|s| (s.h - h).abs() > 1e-12 * h) {
                return None;
            }
            let mut bank = bank.clone();
            bank.use_step(h);
            let phi_t = bank.steps[bank.order[0]].phi.transpose();
            let e =
                |i: usize, g: f64| SVector::<f64, 6>::from_fn(|j, _| if j == i { g } else { 0.0 });
            let mut rows = [e(2, 1.0), e(3, bank.wc), e(4, bank.wc * bank.wc)];
            let max_abs = |r: &[SVector<f64, 6>; 3]| r.iter().map(|r| r.amax()).fold(0.0, f64::max);
            let floor = NEGLIGIBLE * max_abs(&rows);
            let mut free = Vec::new();
            while free.len() < samples.len() {
                rows = rows.map(|r| phi_t * r);
                free.push(rows);
                if max_abs(&rows) <= floor {
                    break;
                }
            }
            Some(free)
        });
        LateSums {
            batches,
            pre,
            rec,
            rows,
            free,
        }
    }

    /// The least sum of squares of the coupling fit's equation over the
    /// batches (the kept samples from [`LateSums::new`]'s `from` to the
    /// present `t`) with the regressors as recorded: all its NP unknowns fitted, its known side
    /// L[F − KZ], the residuals demodulated at both tones over half drive
    /// cycles (4 equations a half cycle); the sum and the half cycles.
    fn residual_coupled(&self) -> (f64, usize) {
        let (mut ata, mut atb, mut btb) = (SMatrix::<f64, NP, NP>::zeros(), SVector::zeros(), 0.0);
        for rows in &self.rows {
            add_rows(rows, &mut ata, &mut atb, &mut btb);
        }
        match ata.cholesky() {
            Some(c) => (btb - atb.dot(&c.solve(&atb)), self.batches.len()),
            None => (f64::INFINITY, self.batches.len()),
        }
    }

    /// The corrections of [`Knot::hinged`] (with `negligible`) to the
    /// rate regressors after the `k`-th sample, from the rows `free`.
    #[inline(always)]
    fn hinged(&self, knot: &Knot, k: usize, post: &mut Vec<[f64; 4]>) {
        let Some(free) = &self.free else {
            let mut phi = Vec::new();
            knot.hinged(k, true, &mut phi);
            let rate = |(s, phi): (&Absorbed, &[f64; NP])| -> [f64; 4] {
                std::array::from_fn(|i| s.phi[2 * i + 1] - phi[2 * i + 1])
            };
            return post.extend(knot.samples.iter().skip(k + 1).zip(&phi).map(rate));
        };
        let samples = &knot.samples;
        let (Some(start), Some(bank)) = (knot.start_at(samples[k].t), &knot.bank) else {
            return;
        };
        let [z, tz, p, tp] = start.states.map(SVector::<f64, 6>::from);
        let b = SVector::<f64, 6>::from_fn(|i, _| bank.ss.b[i] * start.z);
        // The corrections d = [r₄·tz − 2 r₃·z − r₂·b, r₃·tz − r₂·z, r₂·tp,
        // r₃·tp − r₂·p], the dot products summed as `Matrix::dot` sums them
        // (from zero, in index order) four to a lane: r₂ with
        // [b, z, tp, p], r₃ with [z, tz, 0, tp] (the same numbers).
        let with_r2: [[f64; 4]; 6] = std::array::from_fn(|i| [b[i], z[i], tp[i], p[i]]);
        let with_r3: [[f64; 4]; 6] = std::array::from_fn(|i| [z[i], tz[i], 0.0, tp[i]]);
        let scale: [f64; 4] = std::array::from_fn(|q| knot.scale[2 * q + 1]);
        post.resize(free.len().min(samples.len() - k - 1), [0.0; 4]);
        for (c, [r2, r3, r4]) in post.iter_mut().zip(free) {
            let (mut a, mut e, mut r4_tz) = ([0.0; 4], [0.0; 4], 0.0);
            for i in 0..6 {
                a = std::array::from_fn(|q| a[q] + r2[i] * with_r2[i][q]);
                e = std::array::from_fn(|q| e[q] + r3[i] * with_r3[i][q]);
                r4_tz += r4[i] * tz[i];
            }
            let d = [r4_tz - 2.0 * e[0] - a[0], e[1] - a[1], a[2], e[3] - a[3]];
            *c = std::array::from_fn(|q| scale[q] * d[q]);
        }
    }

    /// The residual sum of squares with the knot at the `k`-th sample
    /// (`post`: room for the hinge's regressors).
    fn residual(&self, knot: &Knot, k: usize, t: f64, post: &mut Vec<[f64; 4]>) -> f64 {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.residual_avx2(knot, k, t, post) };
        }
        self.residual_in(knot, k, t, post)
    }

    /// [`LateSums::residual`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn residual_avx2(&self, knot: &Knot, k: usize, t: f64, post: &mut Vec<[f64; 4]>) -> f64 {
        self.residual_in(knot, k, t, post)
    }

    /// The body of [`LateSums::residual`], inlined into the instruction
    /// set's version.
    #[inline(always)]
    fn residual_in(&self, knot: &Knot, k: usize, t: f64, post: &mut Vec<[f64; 4]>) -> f64 {
        let samples = &knot.samples;
        let tk = samples[k].t;
        post.clear();
        self.hinged(knot, k, post);
        let m = k + 1 + post.len();
        let b0 = self.batches.partition_point(|b| b.1 <= k);
        let b1 = self.batches.partition_point(|b| b.0 < m).max(b0);
        let n = &self.pre[b0];
        let tau = tk - t;
        let mut ata = n.aa + n.ac * tau + n.cc * (tau * tau);
        let mut atb = n.ay + n.cy * tau;
        let mut btb = n.yy;
        let (r_ata, r_atb, r_btb) = &self.rec[b1];
        ata += r_ata;
        atb += r_atb;
        btb += r_btb;
        let ratio = |i: usize| knot.scale[i + 1] / knot.scale[i];
        let phi = |i: usize| -> [f64; NP] {
            let s = &samples[i];
            let mut phi = s.phi;
            if i <= k {
                for i in (0..NP).step_by(2) {
                    phi[i + 1] = (tk - s.t) * ratio(i) * phi[i];
                }
            } else if i < m {
                for (q, c) in post[i - k - 1].iter().enumerate() {
                    phi[2 * q + 1] -= c;
                }
            }
            phi
        };
        for (b, &(f, l)) in self.batches.iter().enumerate().take(b1).skip(b0) {
            if f <= k {
                knot.accumulate(f, l, t, phi, &mut ata, &mut atb, &mut btb);
                continue;
            }
            // After the knot: the recorded rows less the corrections.
            // (The rate entries apart, each one's operations as they
            // come: the same numbers, in lanes.)
            let (mut p, y) = self.rows[b];
            let mut rates: [[f64; 4]; 4] = std::array::from_fn(|q| p.map(|p| p[2 * q + 1]));
            let corrections = &post[f - k - 1..=l.min(m - 1) - k - 1];
            let (front, back) = samples.as_slices();
            let (front, back) = match front.get(f..) {
                Some(front) => (front, back),
                None => (&[][..], &back[f - front.len()..]),
            };
            for (s, c) in front.iter().chain(back).zip(corrections) {
                let r = s.reference;
                for (rates, c) in rates.iter_mut().zip(c) {
                    *rates = std::array::from_fn(|j| rates[j] - c * r[j]);
                }
            }
            for (q, rates) in rates.into_iter().enumerate() {
                for (p, rate) in p.iter_mut().zip(rates) {
                    p[2 * q + 1] = rate;
                }
            }
            for (p, y) in p.iter().zip(y) {
                ata += p * p.transpose();
                atb += p * y;
                btb += y * y;
            }
        }
        match ata.cholesky() {
            Some(c) => btb - atb.dot(&c.solve(&atb)),
            None => f64::INFINITY,
        }
    }
}

/// The refinement of the knot's time: candidates up to `REFINE_SPAN`
/// earlier (a quarter of it later) than the detected one, every
/// `REFINE_STEP` (the detection is late by L's delay and the grid), the
/// residuals over the kept samples less the oldest `REFINE_MARGIN`.
const REFINE_SPAN: f64 = 0.1;
const REFINE_STEP: f64 = 0.001;
/// The refinement's candidates first every `REFINE_COARSE` of its steps,
/// then every step around the best of those (the criterion is smooth on
/// that scale: the same knots as every step on the test's seeds).
const REFINE_COARSE: usize = 4;
const REFINE_MARGIN: f64 = 0.01;
/// Times closer than this are one instant, s: the span's edges fall on
/// step boundaries, whose times two masters round differently (a sum of
/// steps against a count of nanoseconds, 1e-12 apart after minutes), so
/// that an edge compared exactly would take or leave a sample, and with
/// it shift every half-cycle batch, by the rounding (far below any step).
const SAME_INSTANT: f64 = 1e-7;
/// How far back the knot is sought after the fact, s (the samples kept
/// before a knot, `KNOT_PRE_SPAN` more): beyond the time from ignition to
/// the test's end (the mass moved by `KNOT_MOVED`, or `KNOT_SPAN` after
/// the rate line's restart; printed in `tests/mode4.rs`); an older knot is
/// found at the span's start, and rejected.
const LATE_SPAN: f64 = 2.5;
/// [`Knot::late_knot`]'s first candidates every this, s: far below the
/// criterion's basin (on live-firing-mode4's noise seeds 1-12 and
/// irregular-burn the residual falls monotonically towards its minimum
/// over more than 1.1 s either side; grids of 20-100 ms found the same
/// knots as every `REFINE_STEP` over the span).
const LATE_GRID: f64 = 0.1;
/// [`Knot::late_knot`]'s later stages, in `REFINE_STEP`s: candidates
/// every this many within the previous stage's step of its best.
const LATE_STAGES: [i32; 3] = [20, 4, 1];
/// Age of the detected knot at which its time is refined again and the
/// equation fit rebuilt, s: the longer the burn after the knot, the better
/// its time is found (the mass before the knot against the burn after
/// it); the latest within the first second after ignition, which the
/// target of `mass_rate` leaves out, with 0.1 s for the detected knot's
/// error (tens of ms); after the detection (at most `KNOT_LAG_MAX` +
/// `KNOT_GRID` after the knot). With 0.7 s and 0.8 s the worst of
/// `mass_rate` from 1 s after ignition over the 1-DOF noise seeds 1-12 was
/// 1.38 % and 1.35 % (0.9 s: 1.35 %; `tests/mode4.rs`).
const REFIT_AGE: f64 = 0.9;
const _: () = assert!(KNOT_LAG_MAX + KNOT_GRID < REFIT_AGE);
/// Span of the samples kept before the earliest candidate, s (two of the
/// mass fit's default memories): the equation fit's mass before the knot
/// from them alone (see the module documentation).
const KNOT_PRE_SPAN: f64 = 0.5;
/// The data the equation fit has before the knot, s: from the
/// refinement's earliest candidate (`REFINE_SPAN` before the knot),
/// `KNOT_PRE_SPAN` more (the margins aside).
pub const KNOT_DATA_BEFORE: f64 = REFINE_SPAN + KNOT_PRE_SPAN;

impl<const N: usize> IvFit<N> {
    /// Re-fits with every coefficient constant before a knot `age` ago:
    /// `post`, the samples absorbed since (h, φ with the hinge's rate
    /// regressors of [`Knot::knotted`], y, instruments, phase,
    /// forgetting), replayed into an empty copy give A_post; A_pre = A −
    /// A_post has its rate columns replaced by −age·ratio times its value
    /// columns.
    fn knot<'a>(
        &mut self,
        age: f64,
        post: impl Iterator<Item = (f64, SVector<f64, N>, f64, &'a [f64], f64, f64)>,
    ) {
        let empty = self.replayed(post);
        for k in 0..2 {
            let mut pre = self.a[k] - empty.a[k];
            for i in (0..N).step_by(2) {
                let value = pre.column(i) * (-age * self.rate_ratio[i]);
                pre.set_column(i + 1, &value);
            }
            self.a[k] = empty.a[k] + pre;
        }
    }

    /// Solves the normal equations again (a step of no time and no data).
    fn resolve(&mut self, base: &[f64], phase: f64, forget: f64) {
        self.absorb_forgetting(0.0, &SVector::zeros(), 0.0, base, phase, forget);
    }
}

impl RateFit {
    /// A new line from the knot's detection on (as a restart, not counted
    /// as one): the masses since the knot lagged it.
    fn restart_at_knot(&mut self) {
        self.fit.restart();
        self.holdoff = self.short;
        self.mean_miss = 0.0;
        self.span = 0.0;
    }
}

/// Mode 4's `mass_rate` from the knot at ignition on: the heave equation
/// M Z'' + C Z' + Kc ψ + Cc ψ' = F − K Z as the fits filter it (known
/// side L[F − KZ], the mass fit's regressors), its unknowns θ = [M, Ṁ, C,
/// Ċ, M̈, Kc, K̇c, Cc, Ċc] at the knot t_k (each coefficient constant
/// before it and linear after it, M(τ) = M + Ṁ·(τ − t_k)₊ + ½M̈·(τ −
/// t_k)₊²), demodulated at both tones and integrated from the first kept
/// sample t₀,
///   E_q(τ) = ∫_t₀^τ ζ_q y dσ = P_q(τ)ᵀθ + c_q,  P_q(τ) = ∫_t₀^τ ζ_q φ dσ,
/// ζ_q the tones' noise-free references (q = sin, cos of the drive and of
/// the probe; c_q the noise at t₀ the integrals share), fitted by least
/// squares (the four equations with equal weights) over every sample
/// since t₀ with the rate line's window (1 + a/T)e^(−a/T). See the module
/// documentation for why.
///
/// **The coupling terms** are unknowns of its own, as in the heave
/// equation's information limit (`tests/mode4.rs`), not the coupling
/// fit's estimates moved to the known side (as the mass fit has them):
/// that fit's error wanders on its memory, shorter than the window, and
/// in the known side it is a slow error that the fit over the window
/// reads as M's rate and curvature (noise-free too; both measured
/// against the bound in `tests/mode4.rs`, `tabulated_burn_and_a_chunk`'s
/// tried list). Their regressors are the mass
/// fit's times the coupling terms' gain there (see `PitchExcitation`):
/// on a stand without pitch they are zero, and their unknowns are held
/// at zero.
///
/// **The curvature.** M̈'s regressor is L[½(σ − t_k)₊²·Z''] (normalized:
/// ½c²·L[Z''] + c·L[(σ − τ)Z''], c = (τ − t_k)/memory, from the recorded
/// channels; the term ½L[(σ − τ)²Z''] left out is (L's delay/memory)²
/// ≈ 1e-3 of L[Z''] times M̈'s normalized ~1e-5: far below the mass's
/// noise). A constant rate over the window lags a curving burn (the
/// regressive grain's by up to 3.5 % 2-6 s after ignition), while fitting
/// M̈ where there is none widens the rate's scatter several times (a
/// quadratic's slope at the window's end against a line's: about 4× its
/// σ with uniform weights). So the model is chosen from the data, M̈
/// taken where it is resolved: F = (RSS₀ − RSS₁)/(batch·v) (RSS₀
/// without M̈, RSS₁ with it, v the variance of the batch means of the
/// curving model's residuals over `batch`, weighted by the window) above
/// t²(ν) at `CURVE_Z` (Student's t with the batches' degrees of freedom
/// ν). With a residual white on the batches' scale, F ≤ z² of M̈
/// (weighted least squares: var M̂̈ ≤ σ²(G⁻¹)_M̈ for the window W ≤ 1),
/// so the test is conservative. The residuals are not white: their
/// density grows with the batch (see `BATCH_RATIO`), and the plain
/// per-sample F was 100-1000 on the linear burn; batches of half the
/// window's memory measure it on the window's scale.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquationRate {
    /// The knot, s (None: not built yet).
    knot: Option<f64>,
    /// The window's memory T, s.
    memory: f64,
    /// Rate-to-value scale ratio of the unknowns, 1/s.
    ratio: f64,
    /// Ṁ's scale (the normalized rate's unit), kg/s.
    rate_scale: f64,
    /// The integrals E_q and P_q.
    e: [f64; NQ],
    p: [SVector<f64, NT>; NQ],
    /// The normal equations of [θ, c_q] as sums with the weights
    /// e^(−a/T) (index 0) and (1 + a/T)e^(−a/T) (index 1), divided by
    /// `scale` (the product of the steps' e^(−h/T) since they were last
    /// brought to scale: aging them is then g₁ += q·g₀ alone), the
    /// matrices' lower triangles packed by rows ((i, j), j ≤ i, at
    /// i(i+1)/2 + j), and their right-hand sides.
    g: [SVector<f64, PACKED>; 2],
    r: [SVector<f64, NU>; 2],
    scale: f64,
    /// The last sample's time, s; the rows' step and the time since the
    /// last rows were taken, s (see `ROWS_PER_CYCLE`).
    t: f64,
    row_step: f64,
    since_rows: f64,
    /// The solution of the model chosen (M̈ zero without the curvature),
    /// the curving model's (solved where it is chosen and as a batch
    /// closes, for the batch variance), M̈'s F statistic and its critical
    /// value, and whether they are those of the present sums (solved when
    /// the rate is asked for).
    est: SVector<f64, NU>,
    full: SVector<f64, NU>,
    f_curve: f64,
    f_critical: f64,
    solved: bool,
    exps: ExpCache,
    /// The open batch of the residuals' density (Σh, Σh·E_q, Σh·P_q),
    /// the closed batches' means, their residuals' variance and degrees
    /// of freedom (see [`EquationRate::batch_residual_variance`], updated
    /// as a batch closes) and the batch length, s.
    open: (f64, [f64; NQ], [SVector<f64, NT>; NQ]),
    batches: VecDeque<Batch>,
    batch_variance: Option<(f64, f64)>,
    batch: f64,
}

/// Means of E_q and P_q over a batch of samples, and its middle time.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Batch {
    t: f64,
    e: [f64; NQ],
    p: [SVector<f64, NT>; NQ],
}

/// The equation fit's unknowns θ = [M, Ṁ, C, Ċ, M̈, Kc, K̇c, Cc, Ċc], its
/// demodulated equations (sin and cos of the drive and of the probe),
/// with one constant c_q each, and the lower triangle's entries.
const NT: usize = 9;
const NQ: usize = 4;
/// The mass equation's part of θ, [M, Ṁ, C, Ċ, M̈].
const NM: usize = 5;
const NU: usize = NT + NQ;
const PACKED: usize = NU * (NU + 1) / 2;
/// NT rounded up to whole blocks of four.
const NT_BLOCKS: usize = NT.div_ceil(4) * 4;
/// M̈'s index in θ, and the first of the coupling terms'.
const I_CURVE: usize = 4;
const I_COUPLING: usize = 5;

/// The significance of M̈ at which the equation fit takes the
/// curvature, as the normal quantile: 3 (two-sided 0.27 %), taken with
/// Student's t for the residual variance's degrees of freedom.
pub const CURVE_Z: f64 = 3.0;

/// Student's t quantile with `nu` degrees of freedom at the normal
/// quantile `z` (Cornish–Fisher, Abramowitz–Stegun 26.7.5: for ν ≥ 3
/// within 3 % of the exact at z = 3).
fn t_quantile(z: f64, nu: f64) -> f64 {
    let z2 = z * z;
    let g = [
        z * (z2 + 1.0) / 4.0,
        z * ((5.0 * z2 + 16.0) * z2 + 3.0) / 96.0,
        z * (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) / 384.0,
        z * ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) / 92160.0,
    ];
    z + g.iter().rev().fold(0.0, |acc, gk| (acc + gk) / nu)
}

/// The batches of [`EquationRate`]'s residual density, in window
/// memories: half of one long (the scale on which the window's test
/// functions vary; the batch means' density grew with the batch, about
/// 40, 190, 480 and 1000 times the per-sample one at 0.02, 0.1, 0.3 and
/// 0.6 s on the 2-DOF linear burn; with a quarter, the curvature was
/// taken 2 s after ignition 4 % off on the regressive burn), kept over 8
/// of them (their window weight there 0.3 %).
const BATCH_RATIO: f64 = 0.5;
const BATCH_KEEP: f64 = 8.0;

/// The least squares' rows per period of the highest tone ω_h (taken
/// every 2π/(16ω_h), each weighing the time since the last; the
/// integrals themselves every sample): the squared residual's fastest
/// component, at about 4ω_h (the tones' products, squared), has 4 rows
/// a period, far from the one a period at which it would alias onto the
/// sum's mean.
const ROWS_PER_CYCLE: f64 = 16.0;

/// The mass equation's regressors [M, Ṁ, C, Ċ] (the first four of
/// `phi`) with the rate regressors carried by `carry` times their values'
/// (the hinge L[(σ − t_k)₊u] from L[(σ − τ)u], `carry` = (τ − t_k)·ratio).
#[inline(always)]
fn carried(phi: &[f64], carry: f64) -> SVector<f64, 4> {
    SVector::<f64, 4>::new(
        phi[0],
        phi[1] + carry * phi[0],
        phi[2],
        phi[3] + carry * phi[2],
    )
}

/// [`carried`] with M̈'s regressor L[½(σ − t_k)₊²Z''], approximately
/// c·(L[(σ − τ)Z''] + ½c·L[Z'']), c = `carry` (zero before the knot; see
/// [`EquationRate`]).
#[inline(always)]
fn carried_curving(phi: &[f64], carry: f64) -> SVector<f64, NM> {
    let curve = if carry > 0.0 {
        carry * (phi[1] + 0.5 * carry * phi[0])
    } else {
        0.0
    };
    carried(phi, carry).push(curve)
}

/// The equation fit's regressors of θ from the fits' `phi`: the mass
/// equation's ([`carried_curving`]) and the coupling terms' (their rate
/// regressors carried alike) times `gain`.
#[inline(always)]
fn at_knot(phi: &[f64; NP], carry: f64, gain: f64) -> SVector<f64, NT> {
    let m = carried_curving(phi, carry);
    SVector::<f64, NT>::from([
        m[0],
        m[1],
        m[2],
        m[3],
        m[4],
        gain * phi[4],
        gain * (phi[5] + carry * phi[4]),
        gain * phi[6],
        gain * (phi[7] + carry * phi[6]),
    ])
}

/// The least squares of G x = r with G scaled to a unit diagonal (M̈'s
/// column is c²-large against M's), and its residual sum ee − rᵀx.
#[inline(always)]
fn least_squares<const N: usize>(
    g: &SMatrix<f64, N, N>,
    r: &SVector<f64, N>,
    ee: f64,
) -> Option<(SVector<f64, N>, f64)> {
    let d = g
        .diagonal()
        .map(|x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 });
    let m = SMatrix::<f64, N, N>::from_fn(|i, j| g[(i, j)] * d[i] * d[j]);
    let x = m.cholesky()?.solve(&r.component_mul(&d)).component_mul(&d);
    Some((x, ee - r.dot(&x)))
}

/// The unknowns in the order the equation fit factors them (M̈ last, see
/// [`EquationRate::solve_in`]), and the packed index of G's entry of
/// each pair of them (symmetric).
const ORDER: [usize; NU] = {
    let mut o = [0; NU];
    let mut i = 0;
    while i < NU {
        o[i] = if i < I_CURVE {
            i
        } else if i < NU - 1 {
            i + 1
        } else {
            I_CURVE
        };
        i += 1;
    }
    o
};
const PACKED_AT: [[usize; NU]; NU] = {
    let mut at = [[0; NU]; NU];
    let mut i = 0;
    while i < NU {
        let mut j = 0;
        while j < NU {
            let (a, b) = (ORDER[i], ORDER[j]);
            let (a, b) = if a > b { (a, b) } else { (b, a) };
            at[i][j] = a * (a + 1) / 2 + b;
            j += 1;
        }
        i += 1;
    }
    at
};

/// L⁻¹b, L the lower triangle of the columns `l`, as nalgebra's
/// `solve_lower_triangular` (no pivot zero): on whole columns, the rows
/// up to the pivot's kept (the same numbers).
#[inline(always)]
fn solve_lower<const N: usize>(l: &[[f64; N]; N], mut x: [f64; N]) -> [f64; N] {
    for (i, col) in l.iter().enumerate() {
        let c = x[i] / col[i];
        x[i] = c;
        for k in 0..N {
            let v = x[k] - c * col[k];
            x[k] = if k > i { v } else { x[k] };
        }
    }
    x
}

/// Σ aₖbₖ in the order of nalgebra's `dot` of vectors of dynamic length
/// (those of its triangular solves): eight partial sums from zero over
/// the whole blocks of eight terms, added to the sum from zero in pairs
/// (0 + 4, 1 + 5, 2 + 6, 3 + 7), then the remaining terms in turn.
#[inline(always)]
fn dot_as_nalgebra(a: &[f64], b: &[f64]) -> f64 {
    let (mut res, mut acc) = (0.0, [0.0; 8]);
    let blocks = a.len() / 8 * 8;
    for (a, b) in a[..blocks].chunks_exact(8).zip(b[..blocks].chunks_exact(8)) {
        for k in 0..8 {
            acc[k] += a[k] * b[k];
        }
    }
    for k in 0..4 {
        res += acc[k] + acc[k + 4];
    }
    for (a, b) in a[blocks..].iter().zip(&b[blocks..]) {
        res += a * b;
    }
    res
}

/// x with Lᵀx = b in place (`b` the first n rows), L the lower triangle of
/// the columns `l` (its leading n × n block): nalgebra's
/// `tr_solve_lower_triangular`, operation for operation (no pivot zero).
#[inline(always)]
fn tr_solve_lower<const N: usize>(l: &[[f64; N]; N], b: &mut [f64]) {
    let n = b.len();
    for i in (0..n).rev() {
        let dot = dot_as_nalgebra(&l[i][i + 1..n], &b[i + 1..]);
        b[i] = (b[i] - dot) / l[i][i];
    }
}

impl EquationRate {
    /// `memory`: the mass fit's (the ratio of the parameters' scales);
    /// `rate_memory`: the window's; `mass_scale`: the mass fit's mass
    /// scale, kg; `highest`: the highest tone, rad/s.
    pub fn new(memory: f64, rate_memory: f64, mass_scale: f64, highest: f64) -> Self {
        EquationRate {
            knot: None,
            memory: rate_memory,
            ratio: 1.0 / memory,
            rate_scale: mass_scale / memory,
            e: [0.0; NQ],
            p: [SVector::zeros(); NQ],
            g: [SVector::zeros(); 2],
            r: [SVector::zeros(); 2],
            scale: 1.0,
            t: 0.0,
            row_step: 2.0 * PI / (ROWS_PER_CYCLE * highest.max(f64::MIN_POSITIVE)),
            since_rows: 0.0,
            est: SVector::zeros(),
            full: SVector::zeros(),
            f_curve: 0.0,
            f_critical: f64::INFINITY,
            solved: true,
            exps: ExpCache::new(),
            open: (0.0, [0.0; NQ], [SVector::zeros(); NQ]),
            batches: VecDeque::new(),
            batch_variance: None,
            batch: rate_memory * BATCH_RATIO,
        }
    }

    /// Starts anew with the knot at `tk` from `samples` (t, h, the fits'
    /// scaled regressors with the rate regressors of [`Knot::knotted`],
    /// known side L[F − KZ], the coupling terms' gain, the references).
    fn rebuild<'a>(
        &mut self,
        tk: f64,
        samples: impl Iterator<Item = (f64, f64, &'a [f64; NP], f64, f64, &'a [f64; 4])>,
    ) {
        let (memory, highest) = (
            1.0 / self.ratio,
            2.0 * PI / (ROWS_PER_CYCLE * self.row_step),
        );
        *self = EquationRate {
            knot: Some(tk),
            ..EquationRate::new(memory, self.memory, self.rate_scale * memory, highest)
        };
        for (t, h, phi, y, gain, reference) in samples {
            self.add(t, h, phi, y, gain, reference);
        }
    }

    /// Absorbs the step that ends at `t`: the fits' scaled regressors
    /// `phi` (the rate regressors as recorded), the known side `y` =
    /// L[F − KZ], the coupling terms' `gain` in the mass fit, the
    /// references of both tones; nothing before the knot.
    #[inline(always)]
    pub fn absorb(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        gain: f64,
        reference: &[f64; 4],
    ) {
        if self.knot.is_none() {
            return;
        }
        let phi: &[f64; NP] = phi.as_slice().try_into().expect("NP");
        self.add(t, h, phi, y, gain, reference);
    }

    /// Adds a sample: its rate regressors L[(σ − τ)u] carried to the knot
    /// (+ (τ − t_k)·ratio·L[u]: the hinge L[(σ − t_k)₊u], L's free
    /// response from t_k long gone; zero before it as knotted) and M̈'s
    /// ([`at_knot`]), into the integrals, and every `row_step` their rows
    /// [P_q, e_q] (e_q the unit vector of c_q) into the normal equations
    /// ([`EquationRate::add_rows`]).
    #[inline(always)]
    fn add(&mut self, t: f64, h: f64, phi: &[f64; NP], y: f64, gain: f64, reference: &[f64; 4]) {
        let tk = self.knot.expect("built");
        let x = at_knot(phi, (t - tk) * self.ratio, gain);
        for (k, &z) in reference[..NQ].iter().enumerate() {
            self.e[k] += h * z * y;
            self.p[k] += x * (h * z);
        }
        self.since_rows += h;
        if self.since_rows > self.row_step - 0.5 * h {
            let dt = std::mem::take(&mut self.since_rows);
            self.add_rows(dt);
        }
        self.t = t;
        // The batch means of E_q and P_q.
        self.open.0 += h;
        for k in 0..NQ {
            self.open.1[k] += h * self.e[k];
            self.open.2[k] += self.p[k] * h;
        }
        if self.open.0 > self.batch - 0.5 * h {
            let (n, e, p) =
                std::mem::replace(&mut self.open, (0.0, [0.0; NQ], [SVector::zeros(); NQ]));
            self.batches.push_back(Batch {
                t: t - 0.5 * n,
                e: e.map(|e| e / n),
                p: p.map(|p| p / n),
            });
            while self
                .batches
                .front()
                .is_some_and(|b| b.t < t - BATCH_KEEP * self.memory)
            {
                self.batches.pop_front();
            }
            self.solved = false;
            self.solve_as(true);
            self.batch_variance = self.batch_residual_variance();
        }
    }

    /// The integrals' present rows [P_q, e_q] into the normal equations,
    /// each weighing the `dt` since the last rows, every row before aged
    /// by dt (the (a/T)-weighted sum gains dt/T times the plain one, both
    /// decay by e^(−dt/T), into `scale`: exact for any dt).
    #[inline(always)]
    fn add_rows(&mut self, dt: f64) {
        self.scale *= self.exps.exp(-dt / self.memory);
        let q = dt / self.memory;
        let [r0, r1] = &mut self.r;
        *r1 += *r0 * q;
        let w = dt / self.scale;
        // The rows' outer products summed over q: P Pᵀ, then row NT + k:
        // Pᵀ and 1.
        let mut outer = [0.0; PACKED];
        let pw: [SVector<f64, NT>; NQ] = std::array::from_fn(|k| self.p[k] * w);
        // P Pᵀ's lower triangle by rows, each entry summed over q in
        // order from zero (as the rows come), in blocks of four entries of
        // a row (vectors): a row's last block runs on into the next row,
        // which is written after it, as is P Pᵀ's last row's by the rows
        // NT + k.
        let p: [[f64; NT_BLOCKS]; NQ] = std::array::from_fn(|k| {
            std::array::from_fn(|j| self.p[k].get(j).copied().unwrap_or(0.0))
        });
        let mut at = 0;
        for i in 0..NT {
            for b in (0..=i).step_by(4) {
                let mut v = [0.0; 4];
                for (pw, p) in pw.iter().zip(&p) {
                    for (v, p) in v.iter_mut().zip(&p[b..b + 4]) {
                        *v += pw[i] * p;
                    }
                }
                outer[at + b..at + b + 4].copy_from_slice(&v);
            }
            at += i + 1;
        }
        let mut right = SVector::<f64, NU>::zeros();
        for (k, (pw, &e)) in pw.iter().zip(&self.e).enumerate() {
            let row = (NT + k) * (NT + k + 1) / 2;
            outer[row..row + NT].copy_from_slice(pw.as_slice());
            outer[row + NT + k] = w;
            for i in 0..NT {
                right[i] += pw[i] * e;
            }
            right[NT + k] = w * e;
        }
        // The sums aged (G₁ += q·G₀) and the rows added, in one pass (on
        // the packed sums as slices: nalgebra's element iterators walk a
        // general matrix's strides, several times the cost).
        let [g0, g1] = &mut self.g;
        for ((a0, a1), o) in g0
            .as_mut_slice()
            .iter_mut()
            .zip(g1.as_mut_slice())
            .zip(&outer)
        {
            *a1 = *a1 + q * *a0 + o;
            *a0 += o;
        }
        for r in &mut self.r {
            *r += right;
        }
        if self.scale < 1e-30 {
            for (g, r) in self.g.iter_mut().zip(&mut self.r) {
                *g *= self.scale;
                *r *= self.scale;
            }
            self.scale = 1.0;
        }
        self.solved = false;
    }

    /// The least squares of the present sums (their common factor
    /// `scale` cancels) with and without M̈, and the model chosen (see
    /// [`EquationRate`]).
    #[inline(always)]
    fn solve(&mut self) {
        self.solve_as(false)
    }

    /// [`EquationRate::solve`], the curving model's solution also where it
    /// is not chosen if `full`.
    #[inline(always)]
    fn solve_as(&mut self, full: bool) {
        if self.solved {
            return;
        }
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.solve_avx2(full) };
        }
        self.solve_in(full)
    }

    /// [`EquationRate::solve`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_avx2(&mut self, full: bool) {
        self.solve_in(full)
    }

    /// The body of [`EquationRate::solve`] past its `solved` test, inlined
    /// into the instruction set's version.
    #[inline(always)]
    fn solve_in(&mut self, full: bool) {
        let (g, r) = (&self.g[1], &self.r[1]);
        // One factorization for both models: with the unknowns ordered M̈
        // last, the Cholesky factor L's leading block is that of the model
        // without M̈, and z = L⁻¹r gives their residual sums' difference
        // z_M̈² (the sums are ΣW·E² − |z|² with M̈ and without it less z_M̈²;
        // G scaled to a unit diagonal as in `least_squares`: M̈'s column is
        // c²-large against M's). G read from its packed lower triangle.
        let order = |i: usize| ORDER[i];
        // The coupling terms' columns are empty where their gain was zero
        // throughout (no pitch): their unknowns held at zero (r is zero
        // there too). M̈'s column is empty at the knot: M̈ held at zero
        // there.
        let diagonal: [f64; NU] = std::array::from_fn(|i| {
            let o = order(i);
            let held = o == I_CURVE || (I_COUPLING..NT).contains(&o);
            match g[PACKED_AT[i][i]] {
                x if held && x <= 0.0 => 1.0,
                x => x,
            }
        });
        let d = diagonal.map(|x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 });
        // The scaled G by columns (the factorization and the triangular
        // solves read its lower triangle only).
        // (Whole columns: the entries above the diagonal are G's too.)
        let mut l = [[0.0; NU]; NU];
        for (j, col) in l.iter_mut().enumerate() {
            for (x, &at) in col.iter_mut().zip(&PACKED_AT[j]) {
                *x = g[at];
            }
            col[j] = diagonal[j];
            for (x, di) in col.iter_mut().zip(&d) {
                *x = *x * di * d[j];
            }
        }
        let z: [f64; NU] = std::array::from_fn(|i| r[order(i)] * d[i]);
        self.solved = true;
        if !cholesky_columns(&mut l) {
            self.f_curve = 0.0;
            return;
        }
        // z = L⁻¹r and the solution L⁻ᵀz, as nalgebra's triangular solves
        // (the pivots are square roots of positive numbers: none is zero).
        let z = solve_lower(&l, z);
        self.f_curve = match self.batch_variance {
            Some((v, nu)) if v > 0.0 => {
                self.f_critical = t_quantile(CURVE_Z, nu).powi(2);
                z[NU - 1] * z[NU - 1] * self.scale / (self.batch * v)
            }
            _ => 0.0,
        };
        let curving = self.f_curve > self.f_critical;
        if full || curving {
            let mut with = z;
            tr_solve_lower(&l, &mut with);
            for i in 0..NU {
                self.full[order(i)] = with[i] * d[i];
            }
        }
        if curving {
            self.est = self.full;
            return;
        }
        // Without M̈: L's leading block, z's leading rows.
        let mut without = z;
        tr_solve_lower(&l, &mut without[..NU - 1]);
        self.est[I_CURVE] = 0.0;
        for i in 0..NU - 1 {
            self.est[order(i)] = without[i] * d[i];
        }
    }

    /// The variance of the batch means of the residuals of the curving
    /// model's solution, weighted by the window at the batches' ages, with
    /// the degrees of freedom the fit takes (n_eff/(n_eff − NU), n_eff =
    /// (ΣW)²/ΣW²); None with too few batches.
    fn batch_residual_variance(&self) -> Option<(f64, f64)> {
        let x = &self.full;
        let theta = x.fixed_rows::<NT>(0);
        let (mut sw, mut sw2, mut swe) = (0.0, 0.0, 0.0);
        for b in &self.batches {
            let a = (self.t - b.t) / self.memory;
            let w = (1.0 + a) * (-a).exp();
            for q in 0..NQ {
                let e = b.e[q] - b.p[q].dot(&theta) - x[NT + q];
                sw += w;
                sw2 += w * w;
                swe += w * e * e;
            }
        }
        let n_eff = sw * sw / sw2.max(f64::MIN_POSITIVE);
        let nu = n_eff - self.fitted() as f64;
        (nu >= 3.0).then(|| (swe / sw * n_eff / nu, nu))
    }

    /// The unknowns fitted: all but the coupling terms' without data (see
    /// [`EquationRate::solve_in`]).
    fn fitted(&self) -> usize {
        let diagonal = |i: usize| self.g[1][i * (i + 1) / 2 + i];
        NU - (I_COUPLING..NT).filter(|&i| diagonal(i) <= 0.0).count()
    }

    /// A step `d` of the mass (a chunk; normalized as the mass fit's M):
    /// the past samples moved by it (E_q += d·P_q,0, the normal equations
    /// with it: r += d·G e₀, G's column 0 the first entry of each packed
    /// row; the batches' means alike).
    pub fn step(&mut self, d: f64) {
        if self.knot.is_none() {
            return;
        }
        for k in 0..NQ {
            self.e[k] += d * self.p[k][0];
            self.open.1[k] += d * self.open.2[k][0];
            for b in &mut self.batches {
                b.e[k] += d * b.p[k][0];
            }
        }
        for (g, r) in self.g.iter().zip(&mut self.r) {
            for i in 0..NU {
                r[i] += d * g[i * (i + 1) / 2];
            }
        }
        self.solved = false;
    }

    /// The rate at the last sample, kg/s, once built at a knot.
    pub fn rate(&mut self) -> Option<f64> {
        let tk = self.knot?;
        self.solve();
        let c = (self.t - tk) * self.ratio;
        Some((self.est[1] + c * self.est[I_CURVE]) * self.rate_scale)
    }
}

impl EquationRate {
    /// The knot and the mass equation's part θ = [M, Ṁ, C, Ċ, M̈] of the
    /// model chosen at the last sample (normalized; M̈ zero without the
    /// curvature), once built at a knot.
    pub fn model(&mut self) -> Option<(f64, SVector<f64, NM>)> {
        let tk = self.knot?;
        self.solve();
        Some((tk, self.est.fixed_rows::<NM>(0).into_owned()))
    }
}

/// One sample of the mass equation as [`ChunkRate`] keeps it: time,
/// step, the mass fit's scaled regressors (rate regressors as recorded),
/// the known side with the step applied so far taken out (M continuous
/// through the chunk), the drive references.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ChunkSample {
    t: f64,
    h: f64,
    phi: [f64; 4],
    y: f64,
    drive: [f64; 2],
}

/// Mode 4's rate after a detected step of M (a chunk): the equation fit's
/// model from before the step (held, [`EquationRate::model`] at the
/// latest grid time before its first sub-step), and the mass equation
/// since the step's end t_e fitted for what changed there: M's step s
/// and change of rate Δ (the hinge (τ − t_e)₊), C's step and change of
/// rate, M(τ) = M_pre(τ) + s + Δ·(τ − t_e)₊. The residual of the held
/// model ε = y − φᵀθ_pre (y with the detected step taken out: the
/// detector's corrections of the samples since it, L's free response of
/// it included) is demodulated at the drive and integrated from
/// `CHUNK_SKIP` after t_e as the equation fit's, R_q = ∫ζ_q ε, and fitted
/// by least squares with uniform weights as [s, Δ, δC, δĊ]ᵀ∫ζ_q x + c_q
/// (c_q the noise where the integrals start). The rate is the held
/// model's at the present plus Δ̂. The step's size is free (the
/// detector's error of it, a few kg, read as a hinge over a second of
/// data, is percents of the rate), and the step's shape is not needed
/// (the samples from t_e + `CHUNK_SKIP` on).
///
/// **Resolved.** Δ̂ over the first tenths of a second scatters by many
/// times Δ (the hinge's variance falls as the span's cube), so the rate
/// is given only once Δ̂'s standard deviation σ_Δ = √(S·(G⁻¹)_ΔΔ) (G the
/// normal equations above) is below `CHUNK_SIGMA` of the held model's
/// rate, and from then on (its span only grows). S, the density of the
/// fit's residual at the scale of the span, is measured: the residual's
/// density grows with the batch it is averaged over (as the equation
/// fit's, see [`EquationRate`]), so its batch means over an eighth of
/// the data since t_e + `CHUNK_SKIP` ([`chunk_density`]), S = B·RSS/(n −
/// 6) over the n = 16 batch rows (two per batch: 10 degrees of freedom).
/// It is measured once the detector has ended its re-estimates of the
/// step (`change_point::REFINE` after its detection): before, the step
/// and the corrections of the samples move with every re-estimate and
/// the fit is rebuilt, and the unknowns absorb the model's misfit of them
/// where the residuals do not show it (noise-free 0.1 s after t_e: σ_Δ
/// 0.6 kg/s, Δ̂ 14 kg/s off).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ChunkRate {
    samples: VecDeque<ChunkSample>,
    /// The equation fit's models at grid times: (t, knot, θ).
    models: VecDeque<(f64, f64, SVector<f64, NM>)>,
    next_model: f64,
    /// The detected step so far (normalized), and the earliest sub-step
    /// of the last, s.
    step: f64,
    first: f64,
    /// The detection of the last step, s.
    detected: f64,
    /// Rate-to-value scale ratio of the unknowns, 1/s; Ṁ's scale, kg/s.
    ratio: f64,
    rate_scale: f64,
    post: Option<ChunkPost>,
}

/// The fit after the step (see [`ChunkRate`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ChunkPost {
    /// The step's end (the data start `CHUNK_SKIP` after it, see
    /// [`ChunkPost::start`]), the held model's knot and θ.
    t_e: f64,
    tk: f64,
    theta: SVector<f64, NM>,
    /// The integrals of the columns and of the residual.
    a: [SVector<f64, CHUNK_NX>; 2],
    r: [f64; 2],
    /// The normal equations of [s, Δ, δC, δĊ, c_sin, c_cos] (uniform
    /// weights).
    g: SMatrix<f64, CHUNK_NU, CHUNK_NU>,
    b: SVector<f64, CHUNK_NU>,
    t: f64,
    /// The step's detection, s: the density is measured from
    /// `change_point::REFINE` after it.
    t_detect: f64,
    /// The open fine batch (Σh, Σh·A_q, Σh·R_q) and the closed ones' means
    /// (A_q, R_q), kept until the fit is resolved.
    open: (f64, [SVector<f64, CHUNK_NX>; 2], [f64; 2]),
    fine: Vec<([SVector<f64, CHUNK_NX>; 2], [f64; 2])>,
    /// Whether σ_Δ has been below `CHUNK_SIGMA` of the rate.
    resolved: bool,
}

const CHUNK_NX: usize = 4;
const CHUNK_NU: usize = CHUNK_NX + 2;
/// Time after the step's end from which the data are fitted, s.
pub const CHUNK_SKIP: f64 = 0.05;
/// Time the samples and models are kept, s (the step's earliest sub-step
/// is at most `change_point::LAG_MAX` and a few grid steps before its
/// detection, re-estimated for `change_point::REFINE` after it).
const CHUNK_KEEP: f64 = 0.6;
const CHUNK_MODEL_EVERY: f64 = 0.01;
/// σ_Δ relative to the rate below which [`ChunkRate`]'s rate is given: a
/// third of the issue's 2 % band (an excursion of 3σ within it), as the
/// growing quadratic's ([`GROWING_SIGMA`]). Taken where σ_Δ is about the
/// lag it replaces (the line's, of Δ itself) it would trade that bias for
/// a scatter whose excursions are three times it.
pub const CHUNK_SIGMA: f64 = GROWING_SIGMA;
/// The fine batches the density's batches are built of, s (its
/// batches' resolution).
const CHUNK_FINE: f64 = 0.005;
/// Batches of the density per span of the data.
const CHUNK_BATCHES: f64 = 8.0;

/// The density S of the residuals e = R̄ − Āᵀx − c of the fine batches'
/// means `fine` (A_q, R_q) with the solution `x`: their means over
/// batches of `CHUNK_BATCHES`-th of the span (whole fine batches, counted
/// from the latest), S = B·Σe²/(n − `CHUNK_NU`) over the n batch rows;
/// None without degrees of freedom.
fn chunk_density(
    fine: &[([SVector<f64, CHUNK_NX>; 2], [f64; 2])],
    x: &SVector<f64, CHUNK_NU>,
) -> Option<f64> {
    let per = ((fine.len() as f64 / CHUNK_BATCHES).floor() as usize).max(1);
    let theta = x.fixed_rows::<CHUNK_NX>(0);
    let (mut ss, mut n) = (0.0, 0usize);
    for batch in fine.rchunks_exact(per) {
        for k in 0..2 {
            let e = batch
                .iter()
                .map(|(a, r)| r[k] - a[k].dot(&theta) - x[CHUNK_NX + k])
                .sum::<f64>()
                / per as f64;
            ss += e * e;
            n += 1;
        }
    }
    let dof = n.checked_sub(CHUNK_NU).filter(|&d| d > 0)? as f64;
    Some(per as f64 * CHUNK_FINE * ss / dof)
}

impl ChunkPost {
    /// The start of the data fitted, s.
    fn start(&self) -> f64 {
        self.t_e + CHUNK_SKIP
    }

    #[inline(always)]
    fn add(&mut self, s: &ChunkSample, ratio: f64) {
        if s.t < self.start() - 0.5 * s.h {
            return;
        }
        let p = &s.phi;
        let pred = carried_curving(p, (s.t - self.tk) * ratio).dot(&self.theta);
        let eps = s.y - pred;
        let c = (s.t - self.t_e) * ratio;
        let x = SVector::<f64, CHUNK_NX>::new(p[0], p[1] + c * p[0], p[2], p[3] + c * p[2]);
        for k in 0..2 {
            self.a[k] += x * (s.h * s.drive[k]);
            self.r[k] += s.h * s.drive[k] * eps;
            let mut row = SVector::<f64, CHUNK_NU>::zeros();
            row.fixed_rows_mut::<CHUNK_NX>(0).copy_from(&self.a[k]);
            row[CHUNK_NX + k] = 1.0;
            self.g += row * row.transpose() * s.h;
            self.b += row * (s.h * self.r[k]);
        }
        self.t = s.t;
        if self.resolved {
            return;
        }
        self.open.0 += s.h;
        for k in 0..2 {
            self.open.1[k] += self.a[k] * s.h;
            self.open.2[k] += self.r[k] * s.h;
        }
        if self.open.0 > CHUNK_FINE - 0.5 * s.h {
            let (n, a, r) =
                std::mem::replace(&mut self.open, (0.0, [SVector::zeros(); 2], [0.0; 2]));
            self.fine.push((a.map(|a| a / n), r.map(|r| r / n)));
            if s.t >= self.t_detect + change_point::REFINE - 0.5 * s.h {
                self.resolve(ratio);
            }
        }
    }

    /// Whether σ_Δ is below `CHUNK_SIGMA` of the held model's rate (see
    /// [`ChunkRate`]); latched, the fine batches then let go.
    fn resolve(&mut self, ratio: f64) {
        let Some((x, var)) = self.solution() else {
            return;
        };
        let Some(density) = chunk_density(&self.fine, &x) else {
            return;
        };
        let held = self.theta[1] + (self.t - self.tk) * ratio * self.theta[I_CURVE];
        if density * var < (CHUNK_SIGMA * held).powi(2) {
            self.resolved = true;
            self.fine = Vec::new();
        }
    }

    /// The least squares of [s, Δ, δC, δĊ, c_sin, c_cos] and (G⁻¹)_ΔΔ (G
    /// scaled to a unit diagonal to solve).
    fn solution(&self) -> Option<(SVector<f64, CHUNK_NU>, f64)> {
        let d = self
            .g
            .diagonal()
            .map(|x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 });
        if d.iter().any(|&x| x == 0.0) {
            return None;
        }
        let m = SMatrix::<f64, CHUNK_NU, CHUNK_NU>::from_fn(|i, j| self.g[(i, j)] * d[i] * d[j]);
        let chol = m.cholesky()?;
        let x = chol.solve(&self.b.component_mul(&d)).component_mul(&d);
        let mut e = SVector::<f64, CHUNK_NU>::zeros();
        e[1] = 1.0;
        Some((x, chol.solve(&e)[1] * d[1] * d[1]))
    }

    /// Δ̂ (normalized), once the data resolve it (see [`ChunkRate`]).
    fn change_of_rate(&self) -> Option<f64> {
        if !self.resolved {
            return None;
        }
        Some(self.solution()?.0[1])
    }
}

impl ChunkRate {
    /// `memory`: the mass fit's (the ratio of the parameters' scales);
    /// `mass_scale`: its mass scale, kg.
    pub fn new(memory: f64, mass_scale: f64) -> Self {
        ChunkRate {
            samples: VecDeque::new(),
            models: VecDeque::new(),
            next_model: f64::NEG_INFINITY,
            step: 0.0,
            first: f64::NEG_INFINITY,
            detected: f64::NEG_INFINITY,
            ratio: 1.0 / memory,
            rate_scale: mass_scale / memory,
            post: None,
        }
    }

    /// Keeps the sample of the step that ends at `t` (as the equation fit
    /// takes it) and, at grid times, the equation fit's model, while
    /// `keep` (the mass equation without coupling terms, where a step
    /// uses them); otherwise lets them go (a fit after a step goes on).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn absorb(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, 4>,
        y: f64,
        drive: &[f64],
        eq: &mut EquationRate,
        keep: bool,
    ) {
        let s = ChunkSample {
            t,
            h,
            phi: [phi[0], phi[1], phi[2], phi[3]],
            y: y - self.step * phi[0],
            drive: [drive[0], drive[1]],
        };
        if let Some(post) = &mut self.post {
            post.add(&s, self.ratio);
        }
        if !keep {
            self.samples.clear();
            self.models.clear();
            self.next_model = f64::NEG_INFINITY;
            return;
        }
        self.samples.push_back(s);
        while self.samples.front().is_some_and(|s| s.t < t - CHUNK_KEEP) {
            self.samples.pop_front();
        }
        if t >= self.next_model - 0.5 * h {
            self.next_model = t + CHUNK_MODEL_EVERY;
            if let Some((tk, theta)) = eq.model() {
                self.models.push_back((t, tk, theta));
            }
            while self.models.front().is_some_and(|m| m.0 < t - CHUNK_KEEP) {
                self.models.pop_front();
            }
        }
    }

    /// A step of M (normalized) detected or re-estimated: the samples
    /// since `t_first` corrected by `y` (the detector's corrections of
    /// them), `total` the change of the step, `t_end` the last sub-step
    /// of the step as now estimated; the fit rebuilt from the kept
    /// samples.
    pub fn step(&mut self, t_first: f64, y: &[f64], total: f64, t_end: f64) {
        for (s, dy) in self.samples.iter_mut().filter(|s| s.t > t_first).zip(y) {
            s.y += dy;
        }
        self.step += total;
        // The step's earliest sub-step and its detection over its
        // re-estimates (a step starting after the fit's data is another
        // one).
        let now = self.samples.back().map_or(t_end, |s| s.t);
        (self.first, self.detected) = match &self.post {
            Some(p) if t_first <= p.start() => (self.first.min(t_first), self.detected),
            _ => (t_first, now),
        };
        let first = self.first;
        let held = self
            .models
            .iter()
            .rev()
            .find(|m| m.0 < first - 0.5 * CHUNK_MODEL_EVERY);
        let Some(&(_, tk, theta)) = held else {
            self.post = None;
            return;
        };
        let mut post = ChunkPost {
            t_e: t_end,
            tk,
            theta,
            a: [SVector::zeros(); 2],
            r: [0.0; 2],
            g: SMatrix::zeros(),
            b: SVector::zeros(),
            t: t_end,
            t_detect: self.detected,
            open: (0.0, [SVector::zeros(); 2], [0.0; 2]),
            fine: Vec::new(),
            resolved: false,
        };
        for s in &self.samples {
            post.add(s, self.ratio);
        }
        self.post = Some(post);
    }

    /// No fit after the step (the step's rate left to the line).
    pub fn forget(&mut self) {
        self.post = None;
    }

    /// The time since the step's end of a fit after it, resolved or not,
    /// s.
    pub fn since(&self) -> Option<f64> {
        self.post.as_ref().map(|p| p.t - p.t_e)
    }

    /// The rate at the last sample and Δ̂, kg/s, and the time since the
    /// step's end, s, once the fit resolves Δ (see [`ChunkRate`]).
    pub fn rate(&self) -> Option<(f64, f64, f64)> {
        let post = self.post.as_ref()?;
        let delta = post.change_of_rate()?;
        let c = (post.t - post.tk) * self.ratio;
        let held = post.theta[1] + c * post.theta[I_CURVE];
        Some((
            (held + delta) * self.rate_scale,
            delta * self.rate_scale,
            post.t - post.t_e,
        ))
    }
}

/// The curvature M̈ of the measured mass and the lag it leaves in the rate
/// (see [`Curvature::correction`]): a quadratic M(τ) = M + Ṁ(τ − t) +
/// ½M̈(τ − t)² fitted through the combined mass ([`Quadratic`]) over a
/// memory T, restarted with the rate line (a change of the burn), at the
/// knot, and once the mass has moved by `KNOT_MOVED` since the fit started
/// (the burn under way where neither saw its start: ignition on a coupled
/// stand); its past moved with a step of the mass (a chunk), with a
/// hinge from the step on: the burn's rate changes with a chunk (the
/// stand's propellant left scaled), and a kink of M read as a curvature
/// would bias the correction for many memories.
///
/// The fits' own transient after the start of the burn (on the coupled
/// stand a swing of `mass` of up to 0.5 % over its first 2 s) is no noise
/// to the quadratic but a curvature of the order of 100 kg/s²: the
/// correction is applied once the data since the restart span
/// `CURVATURE_SPAN` memories, when the window weighs the transient by
/// (1 + K)e^(−K) (2 % at K = 6). Until then [`Growing`], a quadratic
/// with uniform weights over the mass from `settle` after the restart
/// (past the transient), gives the rate once its own standard deviation
/// is below `GROWING_SIGMA` of it ([`Curvature::mass_rate`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Curvature {
    fit: Quadratic,
    growing: Growing,
    /// The mass the fit is taken relative to, kg, and the time since the
    /// restart, s.
    m_ref: f64,
    started: bool,
    span: f64,
    /// Whether the fit has restarted on the mass's move.
    moved: bool,
}

/// Memories of data after which [`Curvature`] applies its correction.
pub const CURVATURE_SPAN: f64 = 6.0;

/// The growing quadratic's standard deviation of the rate, relative to
/// the rate, below which `mass_rate` is its rate: a third of the issue's
/// 2 % band (an excursion of 3σ within it).
pub const GROWING_SIGMA: f64 = 0.02 / 3.0;

/// Noise batches the growing quadratic needs before it reports its
/// standard deviation: 5 degrees of freedom of the residual (n − 3).
pub const GROWING_BATCHES: f64 = 8.0;

impl Curvature {
    /// `memory`: T, s; `settle`: the time after a restart from which the
    /// growing quadratic takes the mass, s; `batch`: the length of its
    /// noise batches, s.
    pub fn new(memory: f64, settle: f64, batch: f64) -> Self {
        Curvature {
            fit: Quadratic::new(memory),
            growing: Growing::new(settle, batch),
            m_ref: 0.0,
            started: false,
            span: 0.0,
            moved: false,
        }
    }

    /// Forgets the data (a change of the burn).
    pub fn restart(&mut self) {
        self.fit.restart();
        self.growing.restart();
        self.started = false;
        self.span = 0.0;
    }

    /// A step `d` of the mass [kg] (a chunk): the past samples moved by it,
    /// the quadratic's hinge from here.
    pub fn step(&mut self, d: f64) {
        self.fit.step(d);
        self.growing.step(d);
    }

    /// Takes the mass `m` [kg] after a step `h`.
    #[inline(always)]
    pub fn update(&mut self, h: f64, m: f64) {
        if self.started && !self.moved && (m - self.m_ref).abs() > KNOT_MOVED * self.m_ref.abs() {
            self.restart();
            self.moved = true;
        }
        if !self.started {
            self.m_ref = m;
            self.started = true;
        }
        self.span += h;
        self.fit.update(h, m - self.m_ref);
        // The growing quadratic is needed until the correction applies
        // (its sums are not carried further: their powers of the span).
        if !self.applied() {
            self.growing.update(h, m - self.m_ref);
        }
    }

    /// Whether the data span `CURVATURE_SPAN` memories.
    fn applied(&self) -> bool {
        self.span >= CURVATURE_SPAN * self.fit.memory
    }

    /// M̈, kg/s² (zero before the fit is solved).
    pub fn curvature(&self) -> f64 {
        if self.fit.solved {
            self.fit.mdd
        } else {
            0.0
        }
    }

    /// The lag of a line with the window (1 + a/T)e^(−a/T), T =
    /// `line_memory`, fitted through a quadratic M: its slope at the
    /// present is Ṁ − (18/7)·T·M̈ (the window's moments s_k = (k! +
    /// (k+1)!)T^(k+1)); the correction (18/7)·T·M̈ once the data span
    /// `CURVATURE_SPAN` memories (zero before), kg/s.
    pub fn correction(&self, line_memory: f64) -> f64 {
        if !self.applied() {
            return 0.0;
        }
        18.0 / 7.0 * line_memory * self.curvature()
    }

    /// `mass_rate` from the rate `lagging` of a line with the window of
    /// `line_memory` [kg/s]: with the correction once it applies; before,
    /// the growing quadratic's rate once it has been within
    /// `GROWING_SIGMA` of its own standard deviation (held from then on:
    /// its span only grows); else `lagging`.
    pub fn mass_rate(&self, lagging: f64, line_memory: f64) -> f64 {
        if self.applied() {
            lagging + self.correction(line_memory)
        } else if self.growing.on {
            self.growing.rate
        } else {
            lagging
        }
    }
}

/// A quadratic y = c₀ + c₁u + c₂u² fitted with uniform weights to the
/// samples from `settle` after its (re)start on (u the time since the
/// first, s): sums P_j = Σ h u^j (j ≤ 4), Y_j = Σ h u^j y (j ≤ 2), the
/// normal equations G c = b with G_kl = P_(k+l), b_k = Y_k. Its rate at
/// the present is c₁ + 2c₂u; for residuals of density S (two-sided, at
/// the low frequencies the fit sees) the rate's variance is S·gᵀG⁻¹g, g =
/// (0, 1, 2u). S from batch means: the residuals' means over batches of
/// length B (longer than the mass's error is correlated) have the
/// variance S/B, estimated as RSS/(n − 3) over the n batches, RSS from
/// the batches' sums (Σ ū^j, Σ ū^j ȳ, Σ ȳ²) with the present c.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Growing {
    settle: f64,
    batch: f64,
    /// Time left before the samples are taken, s; the time of the last
    /// since the first, s; y of the first (the origin of y).
    wait: f64,
    u: f64,
    y0: Option<f64>,
    p: [f64; 5],
    y: [f64; 3],
    /// The open batch: Σh, Σh·u, Σh·y.
    open: [f64; 3],
    /// The closed batches: Σ ū^j (j ≤ 4), Σ ū^j ȳ (j ≤ 2), Σ ȳ².
    bp: [f64; 5],
    by: [f64; 3],
    byy: f64,
    /// Rate [in y's unit per s], its standard deviation, and whether it
    /// is given.
    rate: f64,
    sd: f64,
    on: bool,
}

impl Growing {
    fn new(settle: f64, batch: f64) -> Self {
        Growing {
            settle,
            batch,
            wait: settle,
            u: 0.0,
            y0: None,
            p: [0.0; 5],
            y: [0.0; 3],
            open: [0.0; 3],
            bp: [0.0; 5],
            by: [0.0; 3],
            byy: 0.0,
            rate: 0.0,
            sd: f64::INFINITY,
            on: false,
        }
    }

    fn restart(&mut self) {
        *self = Growing::new(self.settle, self.batch);
    }

    /// A step `d` of y: the past samples moved by it.
    fn step(&mut self, d: f64) {
        if self.y0.is_none() {
            return;
        }
        for (y, p) in self.y.iter_mut().zip(&self.p) {
            *y += d * p;
        }
        self.open[2] += d * self.open[0];
        // Σ(ȳ + d)² = Σȳ² + 2d·Σȳ + n·d² (before Σȳ moves).
        self.byy += 2.0 * d * self.by[0] + d * d * self.bp[0];
        for (y, p) in self.by.iter_mut().zip(&self.bp) {
            *y += d * p;
        }
    }

    #[inline(always)]
    fn update(&mut self, h: f64, y: f64) {
        // As the rate line's holdoff: the step nearest the end.
        if self.wait > 0.5 * h {
            self.wait -= h;
            return;
        }
        let y0 = *self.y0.get_or_insert(y);
        let (u, y) = (self.u, y - y0);
        let mut uj = 1.0;
        for j in 0..5 {
            self.p[j] += h * uj;
            if j < 3 {
                self.y[j] += h * uj * y;
            }
            uj *= u;
        }
        self.open[0] += h;
        self.open[1] += h * u;
        self.open[2] += h * y;
        if self.open[0] > self.batch - 0.5 * h {
            let (ub, yb) = (self.open[1] / self.open[0], self.open[2] / self.open[0]);
            let mut uj = 1.0;
            for j in 0..5 {
                self.bp[j] += uj;
                if j < 3 {
                    self.by[j] += uj * yb;
                }
                uj *= ub;
            }
            self.byy += yb * yb;
            self.open = [0.0; 3];
        }
        let n = self.bp[0];
        let gram = Matrix3::from_fn(|k, l| self.p[k + l]);
        let Some(chol) = (n >= GROWING_BATCHES).then(|| gram.cholesky()).flatten() else {
            self.u += h;
            return;
        };
        let c = chol.solve(&Vector3::new(self.y[0], self.y[1], self.y[2]));
        let bgram = Matrix3::from_fn(|k, l| self.bp[k + l]);
        let by = Vector3::new(self.by[0], self.by[1], self.by[2]);
        let rss = (self.byy - 2.0 * c.dot(&by) + c.dot(&(bgram * c))).max(0.0);
        let density = self.batch * rss / (n - 3.0);
        let g = Vector3::new(0.0, 1.0, 2.0 * u);
        self.sd = (density * g.dot(&chol.solve(&g))).sqrt();
        self.rate = c[1] + 2.0 * c[2] * u;
        if !self.on && self.sd < GROWING_SIGMA * self.rate.abs() {
            self.on = true;
        }
        self.u += h;
    }
}

/// A quadratic y = c₀ + c₁u + c₂u² (u = a/T, a the age, T the memory)
/// fitted by weighted least squares with the window (1 + u)e^(−u). The
/// sums are the window's moments: P_j = Σ e^(−u) u^j h (j ≤ 5) and Y_j = Σ
/// e^(−u) u^j y h (j ≤ 3), aged by δ = h/T as u → u + δ (binomially,
/// exact). The normal equations G c = b have G_kl = P_(k+l) + P_(k+l+1),
/// b_k = Y_k + Y_(k+1). M̈ = 2c₂/T².
///
/// From a step of y on (a chunk: the burn's rate changes with it, the
/// stand's propellant left scaled), with a hinge c₃·v, v = (τ − t_s)₊/T
/// (t_s the step's first report; its re-estimates within
/// `change_point::REFINE` keep it): a sample's v is fixed, so its sums
/// H_j = Σ e^(−u) u^j v h (j ≤ 3), V_j = Σ e^(−u) u^j v² h and W_j = Σ
/// e^(−u) u^j v y h (j ≤ 1) age as P_j; G gains the row H_k + H_(k+1),
/// V₀ + V₁ and b the entry W₀ + W₁.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Quadratic {
    memory: f64,
    p: [f64; 6],
    y: [f64; 4],
    /// The hinge's age in memories (None: no step yet) and its sums.
    hinge: Option<f64>,
    hp: [f64; 4],
    hv: [f64; 2],
    hy: [f64; 2],
    solved: bool,
    mdd: f64,
    exps: ExpCache,
}

/// Binomial coefficients C(j, k), j ≤ 5.
const BINOMIAL: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
];

impl Quadratic {
    fn new(memory: f64) -> Self {
        Quadratic {
            memory,
            p: [0.0; 6],
            y: [0.0; 4],
            hinge: None,
            hp: [0.0; 4],
            hv: [0.0; 2],
            hy: [0.0; 2],
            solved: false,
            mdd: 0.0,
            exps: ExpCache::new(),
        }
    }

    fn restart(&mut self) {
        *self = Quadratic::new(self.memory);
    }

    /// A step `d` of y: the past samples moved by it (Y_j += d·P_j,
    /// W_j += d·H_j), and the hinge from now on unless this is a
    /// re-estimate of the last step.
    fn step(&mut self, d: f64) {
        for (y, p) in self.y.iter_mut().zip(&self.p) {
            *y += d * p;
        }
        for (y, p) in self.hy.iter_mut().zip(&self.hp) {
            *y += d * p;
        }
        let refine = (change_point::REFINE + change_point::GRID) / self.memory;
        if self.hinge.is_none_or(|x| x > refine) {
            self.hinge = Some(0.0);
            self.hp = [0.0; 4];
            self.hv = [0.0; 2];
            self.hy = [0.0; 2];
        }
    }

    /// Ages the sums `p` by δ with the decay `lambda`: p_j ← λ Σ_k C(j,k)
    /// δ^(j−k) p_k (from the highest j down, in place).
    #[inline(always)]
    fn age<const J: usize>(p: &mut [f64; J], delta: f64, lambda: f64) {
        for j in (0..J).rev() {
            let (mut sum, mut dp) = (0.0, 1.0);
            for k in (0..=j).rev() {
                sum += BINOMIAL[j][k] * dp * p[k];
                dp *= delta;
            }
            p[j] = lambda * sum;
        }
    }

    /// Takes y after a step `h`; solved once the data span half a memory
    /// (G well conditioned).
    #[inline(always)]
    fn update(&mut self, h: f64, y: f64) {
        let delta = h / self.memory;
        let lambda = self.exps.exp(-delta);
        Self::age(&mut self.p, delta, lambda);
        Self::age(&mut self.y, delta, lambda);
        self.p[0] += h;
        self.y[0] += h * y;
        if let Some(x) = &mut self.hinge {
            *x += delta;
            let v = *x;
            Self::age(&mut self.hp, delta, lambda);
            Self::age(&mut self.hv, delta, lambda);
            Self::age(&mut self.hy, delta, lambda);
            self.hp[0] += h * v;
            self.hv[0] += h * v * v;
            self.hy[0] += h * v * y;
        }
        // G is a Hankel matrix, G_kl = g_(k+l).
        let g: [f64; 5] = std::array::from_fn(|n| self.p[n] + self.p[n + 1]);
        let b = Vector3::from_fn(|k, _| self.y[k] + self.y[k + 1]);
        let gram = Matrix3::from_fn(|k, l| g[k + l]);
        let enough = self.p[0] > 0.5 * self.memory;
        let c2 = if self.hinge.is_some() && self.hv[0] > 0.0 {
            let gh = SMatrix::<f64, 4, 4>::from_fn(|k, l| match (k, l) {
                (3, 3) => self.hv[0] + self.hv[1],
                (3, j) | (j, 3) => self.hp[j] + self.hp[j + 1],
                (k, l) => g[k + l],
            });
            let bh = SVector::<f64, 4>::from_fn(|k, _| {
                if k == 3 {
                    self.hy[0] + self.hy[1]
                } else {
                    b[k]
                }
            });
            enough
                .then(|| least_squares(&gh, &bh, 0.0))
                .flatten()
                .map(|(c, _)| c[2])
        } else {
            enough
                .then(|| gram.cholesky())
                .flatten()
                .map(|c| c.solve(&b)[2])
        };
        self.solved = c2.is_some();
        if let Some(c2) = c2 {
            self.mdd = 2.0 * c2 / (self.memory * self.memory);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window's moments s₀, s₁, s₂ over ages a and the hinge's
    /// (x − a)₊ moments f₀, f₁, by midpoint integration over 30 memories.
    fn hinge_moments(tau: f64, x: f64) -> [f64; 5] {
        let n = 60000;
        let da = 30.0 * tau / n as f64;
        let mut m = [0.0; 5];
        for i in 0..n {
            let a = (i as f64 + 0.5) * da;
            let w = (1.0 + a / tau) * (-a / tau).exp() * da;
            let f = (x - a).max(0.0);
            for (m, v) in m.iter_mut().zip([w, w * a, w * a * a, w * f, w * a * f]) {
                *m += v;
            }
        }
        m
    }

    /// The hinge response by [`hinge_moments`]: the fitted line's value.
    fn hinge_response_numerical(tau: f64, x: f64) -> f64 {
        let [s0, s1, s2, f0, f1] = hinge_moments(tau, x);
        (s2 * f0 - s1 * f1) / (s0 * s2 - s1 * s1)
    }

    #[test]
    fn hinge_response_closed_form_matches_the_integral() {
        // Ages from far inside the memory to many memories (where the
        // line has followed the hinge: c → x), both branches of J_k. The
        // integral's midpoint error is (30τ/60000)²-relative, ~1e-7.
        let mut worst = 0.0f64;
        for tau in [0.01, 0.24, 3.0] {
            for x in [1e-3, 0.02, 0.1, 0.3, 0.5, 1.0, 3.0, 10.0].map(|r| r * tau) {
                let (c, n) = (hinge_response(tau, x), hinge_response_numerical(tau, x));
                worst = worst.max((c - n).abs() / x);
            }
        }
        println!("hinge response: closed form against the integral, worst |Δ|/x {worst:.1e}");
        assert!(worst < 1e-6);
        // Far past the window the fitted line is the hinge itself.
        assert!((hinge_response(0.24, 40.0 * 0.24) / (40.0 * 0.24) - 1.0).abs() < 1e-12);
        // Continuity at the branch X = 1.
        let (below, above) = (hinge_response(1.0, 1.0 - 1e-12), hinge_response(1.0, 1.0));
        assert!((below - above).abs() < 1e-12);
    }

    #[test]
    fn hinge_slope_closed_form_matches_the_integral() {
        // The fitted slope (s₁f₀ − s₀f₁)/(s₀s₂ − s₁²) by the same midpoint
        // integration; 0 at the hinge, 1 far past the window.
        let numerical = |tau: f64, x: f64| {
            let [s0, s1, s2, f0, f1] = hinge_moments(tau, x);
            (s1 * f0 - s0 * f1) / (s0 * s2 - s1 * s1)
        };
        let mut worst = 0.0f64;
        for tau in [0.24, 1.2] {
            for x in [1e-3, 0.1, 0.5, 1.0, 3.0, 4.744, 10.0].map(|r| r * tau) {
                worst = worst.max((hinge_slope_response(tau, x) - numerical(tau, x)).abs());
            }
        }
        println!("hinge slope: closed form against the integral, worst |Δ| {worst:.1e}");
        assert!(worst < 1e-6);
        assert_eq!(hinge_slope_response(1.2, 0.0), 0.0);
        assert!((hinge_slope_response(1.2, 40.0 * 1.2) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quadratic_fit_is_exact_on_a_quadratic_and_moves_with_a_step() {
        // y = 3 − 40τ + ½·1.9τ² sampled every 1 ms over 20 memories: the
        // fit's M̈ is the quadratic's to the rounding of the moments'
        // recursion; a step of y moved into the past leaves it unchanged.
        let (memory, h, mdd) = (2.4, 1e-3, 1.9);
        let y = |t: f64| 3.0 - 40.0 * t + 0.5 * mdd * t * t;
        let mut q = Quadratic::new(memory);
        let n = (20.0 * memory / h) as usize;
        for i in 1..=n {
            q.update(h, y(i as f64 * h));
        }
        assert!(q.solved);
        println!("quadratic fit: M̈ {:.9} against {mdd}", q.mdd);
        assert!((q.mdd / mdd - 1.0).abs() < 1e-6);
        let mut stepped = Quadratic::new(memory);
        for i in 1..=n {
            let d = if i > n / 2 { -50.0 } else { 0.0 };
            if i == n / 2 + 1 {
                stepped.step(-50.0);
            }
            stepped.update(h, y(i as f64 * h) + d);
        }
        assert!((stepped.mdd / mdd - 1.0).abs() < 1e-6, "{}", stepped.mdd);
        // A step with a change of rate (a chunk): the hinge from the step
        // takes the change, M̈ is the quadratic's two memories after it;
        // without the hinge the kink reads as a curvature.
        let mut hinged = Quadratic::new(memory);
        let mut plain = Quadratic::new(memory);
        for i in 1..=n / 2 + (2.0 * memory / h) as usize {
            let after = i > n / 2;
            let d = if after { -50.0 } else { 0.0 };
            let kink = if after {
                1.2 * (i - n / 2) as f64 * h
            } else {
                0.0
            };
            if i == n / 2 + 1 {
                hinged.step(-50.0);
                plain
                    .y
                    .iter_mut()
                    .zip(&plain.p)
                    .for_each(|(y, p)| *y -= 50.0 * p);
            }
            let yi = y(i as f64 * h) + d + kink;
            hinged.update(h, yi);
            plain.update(h, yi);
        }
        println!(
            "quadratic fit with a change of rate at a step: M̈ {:.9} with the hinge, {:.4} without",
            hinged.mdd, plain.mdd
        );
        assert!((hinged.mdd / mdd - 1.0).abs() < 1e-6, "{}", hinged.mdd);
        assert!((plain.mdd / mdd - 1.0).abs() > 1e-2);
        // The line's lag of the curvature: (18/7)·T·M̈.
        let mut c = Curvature::new(memory, 0.72, 0.48);
        for i in 1..=n {
            c.update(h, 1e4 + y(i as f64 * h));
        }
        let lag = c.correction(1.2);
        assert!((lag / (18.0 / 7.0 * 1.2 * mdd) - 1.0).abs() < 1e-6, "{lag}");
    }

    #[test]
    fn growing_quadratic_is_exact_and_reports_its_scatter() {
        // Noise-free, y = 3 − 40τ + ½·1.9τ² over 6 s after a settling of
        // 0.72 s: the rate at the present exact (to the rounding of the
        // sums), with a step of y moved into the past too, and switched on
        // (its residuals zero).
        let (h, mdd) = (1e-3, 1.9);
        let y = |t: f64| 3.0 - 40.0 * t + 0.5 * mdd * t * t;
        let n = 6000;
        for stepped in [false, true] {
            let mut g = Growing::new(0.72, 0.48);
            for i in 1..=n {
                let d = if stepped && i > n / 2 { -50.0 } else { 0.0 };
                if stepped && i == n / 2 + 1 {
                    g.step(-50.0);
                }
                g.update(h, y(i as f64 * h) + d);
            }
            let truth = -40.0 + mdd * n as f64 * h;
            println!(
                "growing quadratic (step {stepped}): rate {:.9} against {truth}",
                g.rate
            );
            assert!((g.rate / truth - 1.0).abs() < 1e-6 && g.on);
        }
        // White noise of variance s² per 1 ms sample (density S = s²h) on
        // a line: over 200 runs the rate's scatter after 4 s of data
        // against the mean reported standard deviation √(S·gᵀG⁻¹g) (about
        // √(192·S/L³)), within the sampling error of 200 draws (5 %) and the
        // batch estimate's own (8 batches: biased low by a few %), 15 %.
        let (s, runs, n) = (0.05, 200, 4000);
        let mut uniform = crate::identification::xorshift(0x2545_f491_4f6c_dd1d);
        // Box–Muller.
        let mut normal = || {
            let (a, b) = (uniform().max(1e-300), uniform());
            (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
        };
        let (mut sum2, mut sd_sum) = (0.0, 0.0);
        for _ in 0..runs {
            let mut g = Growing::new(0.0, 0.48);
            let mut sd = 0.0;
            for i in 0..n {
                g.update(h, -40.0 * i as f64 * h + s * normal());
                sd = g.sd;
            }
            sum2 += (g.rate + 40.0).powi(2);
            sd_sum += sd;
        }
        let (scatter, reported) = ((sum2 / runs as f64).sqrt(), sd_sum / runs as f64);
        let formula = (192.0 * s * s * h / (n as f64 * h).powi(3)).sqrt();
        println!("growing quadratic: scatter {scatter:.4}, reported {reported:.4}, 192·S/L³ {formula:.4}");
        assert!((reported / scatter - 1.0).abs() < 0.15);
    }

    /// [`Knot::knotted`]'s rate regressors after a knot at t_k against the
    /// hinge filtered directly: L[(σ − t_k)₊·u] for u = Z'', Z', ψ, ψ' of
    /// analytic signals (a drive and a probe tone), through a bank of its
    /// own, the regressors recorded as the estimator forms them (from the
    /// channels Z, τZ, ψ, τψ; with unit scales).
    #[test]
    fn knotted_regressors_are_the_filtered_hinge() {
        let (w, wp) = (70.0, 75.0);
        let z = |t: f64| [(w * t).sin() + 0.3 * (wp * t + 0.5).sin(), 0.0];
        let zd = |t: f64| w * (w * t).cos() + 0.3 * wp * (wp * t + 0.5).cos();
        let zdd = |t: f64| -w * w * (w * t).sin() - 0.3 * wp * wp * (wp * t + 0.5).sin();
        let p = |t: f64| 0.4 * (w * t + 1.0).cos() + 0.1 * (wp * t).sin();
        let pd = |t: f64| -0.4 * w * (w * t + 1.0).sin() + 0.1 * wp * (wp * t).cos();
        let (wh, wc) = (25.0, 134.0);
        let mut bank = SvFilterBank::<5>::new(wh, wc);
        let mut knot = Knot::new(0.24, [1.0; NP]);
        let h = 1e-4;
        let n = 4000;
        let tk = 0.2;
        // The hinge inputs u(σ)·(σ − t_k)₊, filtered from rest at t_k.
        let mut direct = SvFilterBank::<4>::new(wh, wc);
        let hinge = |t: f64| {
            let a = (t - tk).max(0.0);
            [a * zdd(t), a * zd(t), a * p(t), a * pd(t)]
        };
        let mut reference = Vec::new();
        for i in 0..n {
            let (t0, t1) = (i as f64 * h, (i + 1) as f64 * h);
            let input = |t: f64| [z(t)[0], t * z(t)[0], p(t), t * p(t), 0.0];
            bank.step(&input(t0), &input(t1), h);
            direct.step(&hinge(t0), &hinge(t1), h);
            let dt = t1;
            let phi = SVector::<f64, NP>::from(crate::identification::regressors(&bank, dt));
            let refs = [0.0, 1.0, 0.0, 1.0];
            knot.record(
                t1,
                h,
                &phi,
                0.0,
                0.0,
                0.0,
                &refs,
                0.0,
                0.24,
                &bank,
                dt,
                z(t1)[0],
            );
            reference.push(std::array::from_fn::<f64, 4, _>(|j| direct.outputs(j)[0]));
        }
        let k = knot.sample_at(tk).expect("sample");
        let t_k = knot.samples[k].t;
        assert!((t_k - tk).abs() < 1e-9);
        let knotted = knot.knotted(k);
        // Before the knot the rate regressors are (t_k − τ)·L[u]; after it,
        // less (t_k − τ)·L[u], the hinge.
        let (mut worst, mut worst_recorded, mut scale) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
        for (i, (s, phi)) in knot.samples.iter().zip(&knotted).enumerate() {
            let first = n - knot.samples.len();
            let want = reference[first + i];
            for j in 0..4 {
                let (value, rate) = (phi[2 * j], phi[2 * j + 1]);
                let got = rate - (t_k - s.t) * value;
                if s.t <= t_k {
                    assert!(got.abs() < 1e-9 * (1.0 + value.abs()), "pre {j} at {}", s.t);
                    continue;
                }
                let recorded = s.phi[2 * j + 1] - (t_k - s.t) * s.phi[2 * j];
                worst[j] = worst[j].max((got - want[j]).abs());
                worst_recorded[j] = worst_recorded[j].max((recorded - want[j]).abs());
                scale[j] = scale[j].max(want[j].abs());
            }
        }
        for j in 0..4 {
            let (rel, recorded) = (worst[j] / scale[j], worst_recorded[j] / scale[j]);
            println!(
                "rate regressor {j}: knotted against the filtered hinge {rel:.1e} of its largest, \
                 as recorded {recorded:.1e}"
            );
            // What is left is the interpolation between samples (linear in
            // τZ and Z, against linear in the hinge input), of the order
            // (ωh)² ≈ 6e-5 per step and averaged down by the filter
            // (measured 3e-7 at most): bounded at 1e-5.
            assert!(rel < 1e-5, "regressor {j}: {rel:.2e}");
            // The correction matters: the recorded regressors are off by
            // L's memory of the input before the knot.
            assert!(recorded > 1e-2, "regressor {j}: recorded {recorded:.2e}");
        }
    }

    #[test]
    fn chunk_density_measures_a_white_residual() {
        // Fine batches of R_q = A_qᵀx + c_q + w over 0.8 s, A_q smooth
        // over the span, w the means over `CHUNK_FINE` of a white noise of
        // density S (variance S/CHUNK_FINE), x fitted by least squares on
        // the fine batches: the mean of the density over 400 draws within
        // 8 % of S: 3σ of the mean (each draw has 10 degrees of freedom,
        // the mean's σ √(2/10/400) = 2.2 %) and the estimator's own bias,
        // +3.6 % over 8000 draws (the fit's six directions are not wholly
        // in the space of the 16 batch rows: fewer than six are taken out
        // of them; conservative).
        let s_true = 2.0e-6;
        let n_fine = 160;
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let x_true = SVector::<f64, CHUNK_NU>::from_column_slice(&[0.3, -1.2, 0.7, 2.0, 0.1, -0.4]);
        let draws = 400;
        let mut mean = 0.0;
        for _ in 0..draws {
            let mut fine = Vec::with_capacity(n_fine);
            let mut g = SMatrix::<f64, CHUNK_NU, CHUNK_NU>::zeros();
            let mut b = SVector::<f64, CHUNK_NU>::zeros();
            for i in 0..n_fine {
                let tau = (i as f64 + 0.5) / n_fine as f64;
                let mut a = [SVector::<f64, CHUNK_NX>::zeros(); 2];
                let mut r = [0.0; 2];
                for k in 0..2 {
                    let phase = 2.0 * PI * tau + k as f64;
                    a[k] = SVector::<f64, CHUNK_NX>::new(tau, tau * tau, phase.sin(), tau.powi(3));
                    let mut row = SVector::<f64, CHUNK_NU>::zeros();
                    row.fixed_rows_mut::<CHUNK_NX>(0).copy_from(&a[k]);
                    row[CHUNK_NX + k] = 1.0;
                    let (u1, u2) = (uniform().max(1e-300), uniform());
                    let w = (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos();
                    r[k] = row.dot(&x_true) + w * (s_true / CHUNK_FINE).sqrt();
                    g += row * row.transpose();
                    b += row * r[k];
                }
                fine.push((a, r));
            }
            let x = g.cholesky().expect("full rank").solve(&b);
            mean += chunk_density(&fine, &x).expect("degrees of freedom") / draws as f64;
        }
        assert!((mean / s_true - 1.0).abs() < 0.08, "{}", mean / s_true);
    }
}
