//! Mode 4's burn rate (issue 8: `mass_rate` within 2 % of dM/dt in the
//! steady burn) and the knot of M(t) at ignition.
//!
//! **The rate.** [`RateFit`]: a line through the combined mass over 5
//! memories of the mass fit, restarted where the burn changes. From the
//! knot at ignition on, [`EquationRate`]: Ṁ of the mass fit's own
//! equation (its unknowns [M, Ṁ, C, Ċ], known side and drive-tone
//! instruments) fitted over the same 5 memories and re-fitted with the
//! knot as the fits are, so that it holds the burn since the knot where
//! the line, restarted at the detection, has only what came after it.
//! The knot's error in time δt biases it (by at most R·δt/(t − t_k),
//! the post-knot line held at the constant before it), and so does the
//! re-fit's model of the samples within L's memory after the knot. Without a knot it
//! would span the bend with its line model as the line does, but without
//! the line's restarts: the line is used there.
//!
//! **The curvature.** Both take the rate constant over their window, so
//! that a curvature M̈ of the burn lags them by (18/7)·T·M̈ (T the rate
//! memory); [`Curvature`] adds the lag back, M̈ from a quadratic through
//! the combined mass over 2T (its restarts, and why it waits 6 of its
//! memories after the start of the burn: there).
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
//! data by L's delay: found tens of ms late). Its time is then refined on
//! the equation fit ([`Knot::refit`]): for candidates every `REFINE_STEP`
//! up to `REFINE_SPAN` before the detected knot (a quarter of it after),
//! the fit re-fitted with the knot there and its equation residual over
//! the kept samples, demodulated at the drive over half cycles as the
//! fits' noise batches (the broadband rest, the same for all candidates,
//! would drown the differences), summed in square; the least sum is the
//! knot. The sum is shaped more by the re-fit's model within L's memory
//! after a candidate than by the noise: it can have two near-equal minima
//! tens of ms apart, the noise picking one (`tests/mode4.rs` measures
//! it). It is sought once, for ignition (the burn
//! starting from a constant mass): the test ends `KNOT_SPAN` after the
//! rate line's first restart or once the mass has moved by `KNOT_MOVED`
//! (the burn under way without a knot: a later bend, burnout or a chunk,
//! is no ignition). `tests/mode4.rs` counts its false alarms on runs
//! without ignition and prints where it finds the knot.
//!
//! **The re-fit.** A fit's normal equations are sums over samples carried
//! along the time-linear model, A = A_pre + A_post (A_post replayed from a
//! buffer into an empty copy). Constant before the knot, a coefficient of
//! a sample there has the regressor (t_k − t)·φ_value instead of (τ − t)·
//! φ_value: A_pre's rate columns become (t_k − t)·ratio times its value
//! columns (b is unchanged). Within the filter L's memory after the knot
//! the post samples' regressors keep (τ − t) (a lag of L's group delay,
//! tens of ms). The rate line restarts at the detection (the masses since
//! the knot lagged it).

use nalgebra::{Matrix3, SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use super::{ExpCache, IvFit, NP};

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
}

/// See [`RateFit`].
pub const RESTART_SIGMA: f64 = 4.0;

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
        }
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
    pub fn update(&mut self, h: f64, m: f64, phase: f64) -> f64 {
        let y = m / self.scale;
        let (t, _) = self.fit.estimate();
        let predicted = t[0] + h * t[1] / self.memory;
        let miss = y - predicted;
        self.mean_miss += (1.0 - self.exps.exp(-h / self.short)) * (miss - self.mean_miss);
        self.holdoff -= h;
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
    reference: [f64; 4],
    phase: f64,
    forget: f64,
}

impl Absorbed {
    /// The sample as the mass equation's fits (M, Ṁ, C, Ċ on the drive
    /// tone) absorb it, with the fit's `memory`.
    fn mass_equation(&self, memory: f64) -> (f64, SVector<f64, 4>, f64, &[f64], f64, f64) {
        (
            self.h,
            SVector::<f64, 4>::from_fn(|i, _| self.phi[i]),
            self.y_m,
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
    /// Projection weights of r̂ per lag over the history (newest first),
    /// and Σ(g − ḡ)² per lag.
    weights: Vec<Vec<f64>>,
    info: [f64; NLAG],
    /// The mass fit's M at grid times, kg (newest last).
    history: VecDeque<f64>,
    next_grid: f64,
    /// Learnt mean square of r̂ per lag, and the learning time so far.
    r2: [f64; NLAG],
    r_mean: [f64; NLAG],
    learnt: f64,
    samples: VecDeque<Absorbed>,
    /// The detected knot time.
    time: Option<f64>,
    /// When the rate line first restarted (a change of the burn), and
    /// whether the test has ended without a knot.
    changed_at: Option<f64>,
    ended: bool,
    /// The rate line's restarts and the mass when the test was armed.
    restarts_armed: u32,
    m_armed: f64,
}

/// The fitted present value of a line over the window (1 + a/τ)e^(−a/τ)
/// of age a through a unit hinge max(0, x − a) (x the knot's age), in
/// closed form: with u = a/τ, X = x/τ and the window's moments
/// s_k = ∫w·a^k da = (k! + (k+1)!)τ^(k+1) (2τ, 3τ², 8τ³), the line c − m·a
/// fitted has c = (s₂f₀ − s₁f₁)/(s₀s₂ − s₁²) with f_k = ∫₀ˣ w·a^k (x − a) da
/// = τ^(k+2)[X(J_k + J_(k+1)) − (J_(k+1) + J_(k+2))], J_k = ∫₀^X u^k e^(−u) du:
/// c = τ(8F₀ − 3F₁)/7 for F_k the bracket.
fn hinge_response(tau: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let big_x = x / tau;
    let j = lower_gamma_moments(big_x);
    let f0 = big_x * (j[0] + j[1]) - (j[1] + j[2]);
    let f1 = big_x * (j[1] + j[2]) - (j[2] + j[3]);
    tau * (8.0 * f0 - 3.0 * f1) / 7.0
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
    /// `memory`: the mass fit's.
    pub fn new(memory: f64) -> Self {
        let mut weights = Vec::with_capacity(NLAG);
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
            weights.push(perp.iter().map(|p| p / *inf).collect());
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
            time: None,
            changed_at: None,
            ended: false,
            restarts_armed: 0,
            m_armed: 0.0,
        }
    }

    /// The detected knot time, if any.
    pub fn time(&self) -> Option<f64> {
        self.time
    }

    /// Keeps a sample the fits absorbed at `t` (until the knot).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        t: f64,
        h: f64,
        phi: &SVector<f64, NP>,
        y: f64,
        y_m: f64,
        reference: &[f64; 4],
        phase: f64,
        forget: f64,
    ) {
        if self.time.is_some() || self.ended {
            return;
        }
        self.samples.push_back(Absorbed {
            t,
            h,
            phi: phi.as_slice().try_into().expect("NP"),
            y,
            y_m,
            reference: *reference,
            phase,
            forget,
        });
        while self
            .samples
            .front()
            .is_some_and(|s| s.t < t - KNOT_LAG_MAX - KNOT_GRID - REFINE_SPAN - 2.0 * REFINE_MARGIN)
        {
            self.samples.pop_front();
        }
    }

    /// Takes the mass fit's M [kg] at `t` (`valid`: the mass is valid;
    /// `rate`: the rate line, whose first restart, a change of the burn,
    /// leaves the test `KNOT_SPAN` to find the knot: after it, or once the
    /// mass has moved by `KNOT_MOVED`, the burn has begun without one, and a
    /// later bend is no ignition); returns the age of a knot detected now.
    pub fn observe(&mut self, t: f64, h: f64, m: f64, valid: bool, rate: &RateFit) -> Option<f64> {
        if self.time.is_some() || self.ended {
            return None;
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
            self.samples = VecDeque::new();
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
        let r: [f64; NLAG] = std::array::from_fn(|l| {
            let w = &self.weights[l];
            let r: f64 = self
                .history
                .iter()
                .rev()
                .zip(w.iter())
                .map(|(y, p)| y * p)
                .sum();
            r - self.r_mean[l]
        });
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
            self.time = Some(t - lag);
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

    /// Re-fits the coupling and mass fits with the knot detected `age` ago
    /// and restarts the rate line (see the module documentation); the fits
    /// are solved again.
    pub(super) fn refit(
        &mut self,
        age: f64,
        coupling: &mut IvFit<NP>,
        mass: &mut IvFit<4>,
        rate: &mut RateFit,
        eq: &mut EquationRate,
        memory: f64,
    ) {
        let age = self.refined_age(age, eq);
        if let Some(last) = self.samples.back() {
            self.time = Some(last.t - age);
        }
        let tk = self.time.expect("knot");
        let post = || self.samples.iter().filter(move |s| s.t > tk + 1e-9);
        coupling.knot(
            age,
            post().map(|s| {
                (
                    s.h,
                    SVector::<f64, NP>::from_column_slice(&s.phi),
                    s.y,
                    &s.reference[..],
                    s.phase,
                    s.forget,
                )
            }),
        );
        mass.knot(age, post().map(|s| s.mass_equation(memory)));
        let rate_memory = eq.fit.memory;
        eq.fit
            .knot(age, post().map(|s| s.mass_equation(rate_memory)));
        if let Some(last) = self.samples.back() {
            coupling.resolve(&last.reference, last.phase, last.forget);
            mass.resolve(&last.reference[..2], last.phase, memory);
            eq.fit
                .resolve(&last.reference[..2], last.phase, rate_memory);
        }
        rate.restart_at_knot();
        self.samples = VecDeque::new();
        self.history.clear();
    }
}

impl Knot {
    /// The knot's age refined on the equation fit (see the module
    /// documentation): for candidate ages around the detected one, the
    /// fit re-fitted with the knot there, and its equation residuals over
    /// the kept samples (M constant before the candidate, linear after it;
    /// C linear throughout) demodulated at the drive over half cycles and
    /// summed in square; the age of the least sum.
    fn refined_age(&self, age: f64, eq: &EquationRate) -> f64 {
        let Some(last) = self.samples.back() else {
            return age;
        };
        let Some(first) = self.samples.front() else {
            return age;
        };
        let t = last.t;
        let oldest = t - first.t - REFINE_MARGIN;
        let ratio = eq.fit.rate_ratio[0];
        let memory = eq.fit.memory;
        let mut best = (age, f64::INFINITY);
        let n = (REFINE_SPAN / REFINE_STEP).round() as i32;
        for j in -n / 4..=n {
            let a = age + j as f64 * REFINE_STEP;
            if a <= 0.0 || a > oldest {
                continue;
            }
            let tc = t - a;
            let mut f = eq.fit.clone();
            f.knot(
                a,
                self.samples
                    .iter()
                    .filter(|s| s.t > tc + 1e-9)
                    .map(|s| s.mass_equation(memory)),
            );
            f.resolve(&last.reference[..2], last.phase, memory);
            let th = *f.estimate().0;
            // The residuals demodulated at the drive over half cycles (as the
            // fits' noise batches): the broadband rest left out.
            let (mut crit, mut bs, mut bc, mut start) = (0.0, 0.0, 0.0, None::<f64>);
            for s in self.samples.iter().filter(|s| s.t >= t - oldest) {
                let (m, mdot) = if s.t > tc {
                    (th[0] + ratio * (s.t - t) * th[1], th[1])
                } else {
                    (th[0] - ratio * a * th[1], 0.0)
                };
                let c = th[2] + ratio * (s.t - t) * th[3];
                let r = s.y_m - (s.phi[0] * m + s.phi[1] * mdot + s.phi[2] * c + s.phi[3] * th[3]);
                let p0 = *start.get_or_insert(s.phase);
                bs += r * s.reference[0];
                bc += r * s.reference[1];
                if (s.phase - p0).rem_euclid(2.0 * std::f64::consts::PI) > std::f64::consts::PI {
                    crit += bs * bs + bc * bc;
                    (bs, bc, start) = (0.0, 0.0, None);
                }
            }
            if crit < best.1 {
                best = (a, crit);
            }
        }
        best.0
    }
}

/// The refinement of the knot's age: candidates up to `REFINE_SPAN`
/// earlier (a quarter of it later) than the detected one, every
/// `REFINE_STEP` (the detection is late by L's delay and the grid; the
/// bias of the rate 1 s after the knot grows with the knot's error: the
/// figures in `tests/mode4.rs`), the residuals over the kept samples less
/// `REFINE_MARGIN`.
/// One re-fit of the equation fit per candidate, once: 18M instructions.
const REFINE_SPAN: f64 = 0.1;
const REFINE_STEP: f64 = 0.004;
const REFINE_MARGIN: f64 = 0.01;

impl<const N: usize> IvFit<N> {
    /// Re-fits with every coefficient constant before a knot `age` ago:
    /// `post`, the samples absorbed since (h, φ, y, instruments, phase,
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
    }
}

/// Mode 4's `mass_rate` from the knot at ignition on: the equation fit,
/// the mass fit's unknowns [M, Ṁ, C, Ċ], equation and instruments over
/// the rate memory, re-fitted with the knot as the mass fit is (see the
/// module documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EquationRate {
    fit: IvFit<4>,
    /// Ṁ's scale (the normalized rate's unit), kg/s.
    rate_scale: f64,
}

impl EquationRate {
    /// `memory`: the mass fit's (the ratio of the parameters' scales);
    /// `rate_memory`: the fit's; `mass_scale`: the mass fit's mass scale,
    /// kg.
    pub fn new(memory: f64, rate_memory: f64, mass_scale: f64) -> Self {
        EquationRate {
            fit: IvFit::new(
                rate_memory,
                &[1.0 / memory; 2],
                SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0),
            )
            .holding_weak_directions(super::HOLD_INFORMATION),
            rate_scale: mass_scale / memory,
        }
    }

    /// Absorbs the mass fit's equation of the step (its scaled regressors
    /// `phi`, known side `y`, drive instruments and phase).
    pub fn absorb(&mut self, h: f64, phi: &SVector<f64, 4>, y: f64, drive: &[f64], phase: f64) {
        self.fit.absorb(h, phi, y, drive, phase);
    }

    /// A step `d` of the mass (a chunk; normalized as the mass fit's M):
    /// the past samples moved by it, as the line's.
    pub fn step(&mut self, d: f64) {
        self.fit.shift_unknown0(d);
    }

    /// The rate, kg/s.
    pub fn rate(&self) -> f64 {
        self.fit.estimate().0[1] * self.rate_scale
    }
}

impl<const N: usize> IvFit<N> {
    /// Unknown 0 moved by `d` (normalized) with all past samples: b ← b +
    /// d·A e₀.
    fn shift_unknown0(&mut self, d: f64) {
        for k in 0..2 {
            let col = self.a[k].column(0).into_owned();
            self.b[k] += col * d;
        }
        self.est[0] += d;
        self.prior[0] += d;
    }
}

/// The curvature M̈ of the measured mass and the lag it leaves in the rate
/// (see [`Curvature::correction`]): a quadratic M(τ) = M + Ṁ(τ − t) +
/// ½M̈(τ − t)² fitted through the combined mass ([`Quadratic`]) over a
/// memory T, restarted with the rate line (a change of the burn), at the
/// knot, and once the mass has moved by `KNOT_MOVED` since the fit started
/// (the burn under way where neither saw its start: ignition on a coupled
/// stand); its past moved with a step of the mass (a chunk).
///
/// The fits' own transient after the start of the burn (on the coupled
/// stand a swing of `mass` of up to 0.5 % over its first 2 s) is no noise
/// to the quadratic but a curvature of the order of 100 kg/s²: the
/// correction is applied once the data since the restart span
/// `CURVATURE_SPAN` memories, when the window weighs the transient by
/// (1 + K)e^(−K) (2 % at K = 6).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Curvature {
    fit: Quadratic,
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

impl Curvature {
    /// `memory`: T, s.
    pub fn new(memory: f64) -> Self {
        Curvature {
            fit: Quadratic::new(memory),
            m_ref: 0.0,
            started: false,
            span: 0.0,
            moved: false,
        }
    }

    /// Forgets the data (a change of the burn).
    pub fn restart(&mut self) {
        self.fit.restart();
        self.started = false;
        self.span = 0.0;
    }

    /// A step `d` of the mass [kg] (a chunk): the past samples moved by it.
    pub fn step(&mut self, d: f64) {
        self.fit.step(d);
    }

    /// Takes the mass `m` [kg] after a step `h`.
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
        if self.span < CURVATURE_SPAN * self.fit.memory {
            return 0.0;
        }
        18.0 / 7.0 * line_memory * self.curvature()
    }
}

/// A quadratic y = c₀ + c₁u + c₂u² (u = a/T, a the age, T the memory)
/// fitted by weighted least squares with the window (1 + u)e^(−u). The
/// sums are the window's moments: P_j = Σ e^(−u) u^j h (j ≤ 5) and Y_j = Σ
/// e^(−u) u^j y h (j ≤ 3), aged by δ = h/T as u → u + δ (binomially,
/// exact). The normal equations G c = b have G_kl = P_(k+l) + P_(k+l+1),
/// b_k = Y_k + Y_(k+1). M̈ = 2c₂/T².
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Quadratic {
    memory: f64,
    p: [f64; 6],
    y: [f64; 4],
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
            solved: false,
            mdd: 0.0,
            exps: ExpCache::new(),
        }
    }

    fn restart(&mut self) {
        *self = Quadratic::new(self.memory);
    }

    /// A step `d` of y: the past samples moved by it (Y_j += d·P_j).
    fn step(&mut self, d: f64) {
        for (y, p) in self.y.iter_mut().zip(&self.p) {
            *y += d * p;
        }
    }

    /// Ages the sums `p` by δ with the decay `lambda`: p_j ← λ Σ_k C(j,k)
    /// δ^(j−k) p_k (from the highest j down, in place).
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
    fn update(&mut self, h: f64, y: f64) {
        let delta = h / self.memory;
        let lambda = self.exps.exp(-delta);
        Self::age(&mut self.p, delta, lambda);
        Self::age(&mut self.y, delta, lambda);
        self.p[0] += h;
        self.y[0] += h * y;
        // G is a Hankel matrix, G_kl = g_(k+l).
        let g: [f64; 5] = std::array::from_fn(|n| self.p[n] + self.p[n + 1]);
        let b = Vector3::from_fn(|k, _| self.y[k] + self.y[k + 1]);
        let gram = Matrix3::from_fn(|k, l| g[k + l]);
        let solution = (self.p[0] > 0.5 * self.memory)
            .then(|| gram.cholesky())
            .flatten()
            .map(|c| c.solve(&b));
        self.solved = solution.is_some();
        if let Some(c) = solution {
            let c2 = c[2];
            self.mdd = 2.0 * c2 / (self.memory * self.memory);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hinge response by midpoint integration of the window over 30
    /// memories (its moments and the hinge's, then the line's value).
    fn hinge_response_numerical(tau: f64, x: f64) -> f64 {
        let n = 60000;
        let da = 30.0 * tau / n as f64;
        let (mut s0, mut s1, mut s2, mut f0, mut f1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let a = (i as f64 + 0.5) * da;
            let w = (1.0 + a / tau) * (-a / tau).exp() * da;
            let f = (x - a).max(0.0);
            s0 += w;
            s1 += w * a;
            s2 += w * a * a;
            f0 += w * f;
            f1 += w * a * f;
        }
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
        // The line's lag of the curvature: (18/7)·T·M̈.
        let mut c = Curvature::new(memory);
        for i in 1..=n {
            c.update(h, 1e4 + y(i as f64 * h));
        }
        let lag = c.correction(1.2);
        assert!((lag / (18.0 / 7.0 * 1.2 * mdd) - 1.0).abs() < 1e-6, "{lag}");
    }
}
