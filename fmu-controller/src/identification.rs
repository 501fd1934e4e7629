//! Mode 4: the translational mass M(t) of a coupled (2-DOF) stand by
//! identification of its equation of motion (NAVWEPS 8354 eqs 47, 54):
//!
//!   M Z'' + C Z' + Kc ψ + Cc ψ' = F − K Z,
//!
//! C = Cf + Cr, Kc = ℓrKr − ℓfKf, Cc = ℓrCr − ℓfCf, with Z and ψ from the
//! front and rear sensors (z_front = Z − ℓf ψ, z_rear = Z + ℓr ψ), F the
//! measured vertical drive force and K = Kf + Kr the calibrated spring
//! constant, the only stand constant it is given. The equation is linear in
//! the unknowns M, C, Kc, Cc. Over the memory of the fit M and Kc are taken
//! as linear in time (M(τ) = M + Ṁ (τ − t), the same for C, Kc, Cc), so the fit
//! has eight unknowns θ = [M, Ṁ, C, Ċ, Kc, K̇c, Cc, Ċc] and reports M(t) and Ṁ(t)
//! without lag on a steady burn.
//!
//! Derivatives are never taken of measured signals: every signal passes
//! through the same linear filter L(s) (a state-variable filter, exactly
//! discretized for inputs linear over a step), and the equation holds
//! between the filtered signals, L[F − K Z] = M s²L[Z] + Ṁ L[(τ−t)Z''] +
//! C sL[Z] + Kc L[ψ] + K̇c L[(τ−t)ψ] + Cc sL[ψ]. L is a band-pass over the
//! drive band: (s/(s+ωh))² at ωh = w_min/2 removes offsets and slow
//! unmeasured forces, a fourth-order Butterworth low-pass at the highest
//! tone, ωc = max(1, probe ratio)·w_max, the sensor noise above the tones.
//! The corner is as low as the tones allow: the filter is the same on both
//! sides of the equation, so its gain at the tones biases nothing, while
//! the noise above the tones (the s² of the mass regressor raises it as
//! f²) reaches the fits through their window's spectrum, which falls only
//! as 1/f (full weight at the present), and the images of the linear
//! interpolation at 2π/h ± ω, which alias back onto the tones when
//! sampled, leave a bias of the mass ≈ Σ L(ω + m·2π/h)/L(ω) ∝ (ωc h)⁴.
//!
//! The fits weigh a sample of age a with the window (1 + a/τ)·e^(−a/τ)
//! (τ the memory; flat at the present; its transform τ(2 + sτ)/(1 + sτ)²
//! falls as 1/f far from the tones, as a plain exponential's: full weight
//! at the present),
//! kept as two recursive sums so that the weights do not depend on the
//! step, their normal equations carried along the time-linear parameter
//! model between steps.
//!
//! Observability: one drive tone gives one complex equation, two real
//! ones, for the four physical unknowns; a second tone at another
//! frequency, sent out through `probe_force` (see [`Probe`]), gives two
//! more. M is then fixed by the ω² difference between the tones even where
//! the pitch-to-heave ratio ψ/Z is the same at both.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, SQRT_2};

use crate::blocks::{Mat, StateSpace};
use crate::controller::{DriveCommand, Inputs};
use crate::front_end::FrontEndOutput;
use crate::phase_tracker::sin_cos_small;
use crate::probe_rejection::ProbeRejection;
use crate::series::{exp_neg, one_minus_exp_neg};
use crate::tracking_loop::TrackingLoop;

pub mod change_point;
pub mod rate;

pub use rate::{RateFit, RESTART_SIGMA};

/// Unknowns of the fit: M, Ṁ, C, Ċ, Kc, K̇c, Cc, Ċc.
pub const NP: usize = 8;
type Vec6 = SVector<f64, NP>;
const I_M: usize = 0;
const I_MDOT: usize = 1;

/// What the estimator is given: only what a test engineer knows before a
/// firing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentificationConfig {
    /// K = Kf + Kr, N/m (calibrated).
    pub k: f64,
    /// Sensor arms ahead of and behind the c.g., m.
    pub l_front: f64,
    pub l_rear: f64,
    /// Drive band, rad/s.
    pub w_min: f64,
    pub w_max: f64,
    /// Start frequency, rad/s (the mass prior K/w_start² before any data).
    pub w_start: f64,
    /// Memory (time constant of the exponential weight) of the fit, s.
    pub memory: f64,
    /// Probe frequency over the drive frequency: the highest tone is at
    /// max(1, ratio)·w_max.
    pub probe_ratio: f64,
}

/// The state-variable filter L(s) = ωc⁴ s² / ((s+ωh)² (s²+√2 ωc s+ωc²)²),
/// realized in the companion form of σ = s/ωc (all coefficients of order
/// 1): v = u/D̃(σ) and its five σ-derivatives are the states, so that
/// L[u] = v₂, sL[u] = ωc v₃, s²L[u] = ωc² v₄; applied to `C` signals (the
/// channels) with one exact discretization (`numerics::StateSpace`'s, for
/// inputs linear over the step).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SvFilterBank<const C: usize> {
    ss: StateSpace,
    wc: f64,
    /// One column per channel.
    x: SMatrix<f64, 6, C>,
    /// The step the discretization in use was asked for.
    h: f64,
    /// The discretizations of the most recent steps (at most
    /// [`DISCRETIZATIONS`]) and their order, most recently used first: the
    /// one in use is `steps[order[0]]`.
    steps: Vec<Discretization>,
    order: [usize; DISCRETIZATIONS],
}

/// Number of step lengths whose discretization the filter bank keeps, and
/// their reuse: those of `numerics::StateSpace` (least recently used
/// dropped; within a relative 1e-12 of a kept step its discretization), so
/// that the bank steps with the discretization its state space would give.
/// A master that counts time in ticks hands a few steps that differ in the
/// last bits (t(k+1) − t(k) in doubles), taken in turn.
const DISCRETIZATIONS: usize = 4;

/// The exact discretization for a step `h`: x ← Φx + Γ0 u0 + Γ1 (u1 − u0).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Discretization {
    h: f64,
    phi: SMatrix<f64, 6, 6>,
    gamma0: SVector<f64, 6>,
    gamma1: SVector<f64, 6>,
}

impl<const C: usize> SvFilterBank<C> {
    pub fn new(wh: f64, wc: f64) -> Self {
        // D̃(σ) = (σ + a)² (σ² + √2 σ + 1)², a = ωh/ωc, monic of degree 6.
        let a = wh / wc;
        let mut d = vec![1.0];
        for f in [
            vec![a, 1.0],
            vec![a, 1.0],
            vec![1.0, SQRT_2, 1.0],
            vec![1.0, SQRT_2, 1.0],
        ] {
            d = poly_mul(&d, &f);
        }
        // d[i] is the coefficient of σ^i, d[6] = 1.
        let n = 6;
        let mut m = Mat::zeros(n);
        for i in 0..n - 1 {
            m.set(i, i + 1, wc);
        }
        for (j, dj) in d.iter().take(n).enumerate() {
            m.set(n - 1, j, -wc * dj);
        }
        let mut b = vec![0.0; n];
        b[n - 1] = wc;
        let mut c = vec![0.0; n];
        c[2] = 1.0;
        SvFilterBank {
            ss: StateSpace::new(m, b, c, 0.0),
            wc,
            x: SMatrix::zeros(),
            h: 0.0,
            steps: Vec::with_capacity(DISCRETIZATIONS),
            order: [0; DISCRETIZATIONS],
        }
    }

    /// Channel `ch` at rest for the constant input `u`.
    pub fn settle(&mut self, ch: usize, u: f64) {
        self.ss.set_steady_state(u);
        self.x
            .set_column(ch, &SVector::<f64, 6>::from_column_slice(&self.ss.x));
    }

    /// The exact discretization for the step `h`, from the responses of a
    /// fresh copy of the state space (discretized at `h` itself) to unit
    /// states and inputs.
    fn discretize(&self, h: f64) -> Discretization {
        let mut ss = StateSpace::new(self.ss.a.clone(), self.ss.b.clone(), self.ss.c.clone(), 0.0);
        let mut unit = |x: Option<usize>, u0: f64, u1: f64| {
            ss.reset();
            if let Some(j) = x {
                ss.x[j] = 1.0;
            }
            ss.step_foh(u0, u1, h);
            SVector::<f64, 6>::from_column_slice(&ss.x)
        };
        let cols: [SVector<f64, 6>; 6] = std::array::from_fn(|j| unit(Some(j), 0.0, 0.0));
        let gamma0 = unit(None, 1.0, 1.0);
        let gamma1 = unit(None, 0.0, 1.0);
        Discretization {
            h,
            phi: SMatrix::from_columns(&cols),
            gamma0,
            gamma1,
        }
    }

    /// Puts the discretization for the step `h` in use: the most recently
    /// used kept one within a relative 1e-12 of `h`, else a new one (see
    /// [`DISCRETIZATIONS`]).
    #[inline(always)]
    fn use_step(&mut self, h: f64) {
        let n = self.steps.len();
        let found = (0..n).find(|&k| (self.steps[self.order[k]].h - h).abs() <= 1e-12 * h);
        match found {
            Some(k) => self.order[..=k].rotate_right(1),
            None => self.add_step(h),
        }
        self.h = h;
    }

    /// A new discretization for the step `h` put in use (see
    /// [`SvFilterBank::use_step`]), out of line: the master's few step
    /// lengths are kept.
    #[cold]
    #[inline(never)]
    fn add_step(&mut self, h: f64) {
        let n = self.steps.len();
        let d = self.discretize(h);
        if n == DISCRETIZATIONS {
            self.steps[self.order[n - 1]] = d;
            self.order.rotate_right(1);
        } else {
            self.steps.push(d);
            self.order[..=n].rotate_right(1);
            self.order[0] = n;
        }
    }

    /// Advances every channel by `h` with its input linear from `u0` to
    /// `u1` (exact).
    #[inline(always)]
    pub fn step(&mut self, u0: &[f64; C], u1: &[f64; C], h: f64) {
        self.step_on::<false>(u0, u1, h)
    }

    /// [`SvFilterBank::step`] for a caller that knows the CPU has AVX2
    /// (`AVX2`: compiled for it, into which the step is inlined; else it
    /// checks).
    #[inline(always)]
    fn step_on<const AVX2: bool>(&mut self, u0: &[f64; C], u1: &[f64; C], h: f64) {
        // A master that counts time in ticks hands steps that differ in the
        // last bits (t(k+1) − t(k) in doubles): those share the
        // discretization (its error from a relative 1e-12 is below 1e-12).
        if self.steps.is_empty() || (h - self.h).abs() > 1e-12 * h {
            self.use_step(h);
        }
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`): inlined into
        // a caller's AVX2 build (`AVX2`), else in `advance_avx2`.
        if AVX2 {
            return self.advance(u0, u1);
        }
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.advance_avx2(u0, u1) };
        }
        self.advance(u0, u1)
    }

    /// [`SvFilterBank::advance`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn advance_avx2(&mut self, u0: &[f64; C], u1: &[f64; C]) {
        self.advance(u0, u1)
    }

    /// x ← Φx + Γ0 u0 + Γ1 (u1 − u0) with the discretization in use,
    /// channel by channel: each column of the state a fixed-length sum of
    /// Φ's columns, kept in registers.
    #[inline(always)]
    fn advance(&mut self, u0: &[f64; C], u1: &[f64; C]) {
        let d = &self.steps[self.order[0]];
        let (phi, g0, g1) = (&d.phi.data.0, &d.gamma0.data.0[0], &d.gamma1.data.0[0]);
        for ((x, &u0), &u1) in self.x.data.0.iter_mut().zip(u0).zip(u1) {
            let du = u1 - u0;
            let mut y: [f64; 6] = std::array::from_fn(|i| g0[i] * u0 + g1[i] * du);
            for (col, &xj) in phi.iter().zip(x.iter()) {
                for (yi, &p) in y.iter_mut().zip(col) {
                    *yi += p * xj;
                }
            }
            *x = y;
        }
    }

    /// L[u], sL[u], s²L[u] of channel `ch`.
    #[inline]
    pub fn outputs(&self, ch: usize) -> [f64; 3] {
        let x = self.x.column(ch);
        [x[2], self.wc * x[3], self.wc * self.wc * x[4]]
    }

    /// Channel `ch` ← channel `ch` − c·channel `from` (the state for the
    /// input u − c·w from those for u and w).
    fn subtract_scaled(&mut self, ch: usize, from: usize, c: f64) {
        let other = self.x.column(from).into_owned();
        let mut col = self.x.column_mut(ch);
        col -= other * c;
    }
}

/// The channels of the estimator's filter bank.
const CH_Z: usize = 0;
const CH_TZ: usize = 1;
const CH_PITCH: usize = 2;
const CH_TPITCH: usize = 3;
const CH_FORCE: usize = 4;

/// The regressors φ of the eight unknowns θ (SI units) from the filter
/// bank's outputs, `dt` = t − tₑ the time since the bank's epoch: with
/// τ' = τ − tₑ, (τ−t)Z'' = (τ'Z)'' − 2Z' − dt Z'', (τ−t)Z' = (τ'Z)' − Z −
/// dt Z', (τ−t)ψ = τ'ψ − dt ψ, (τ−t)ψ' = (τ'ψ)' − ψ − dt ψ'.
pub(crate) fn regressors(f: &SvFilterBank<5>, dt: f64) -> [f64; NP] {
    let [lz, slz, s2lz] = f.outputs(CH_Z);
    let [_, s_ltz, s2_ltz] = f.outputs(CH_TZ);
    let [lp, slp, _] = f.outputs(CH_PITCH);
    let [ltp, s_ltp, _] = f.outputs(CH_TPITCH);
    [
        s2lz,
        s2_ltz - 2.0 * slz - dt * s2lz,
        slz,
        s_ltz - lz - dt * slz,
        lp,
        ltp - dt * lp,
        slp,
        s_ltp - lp - dt * slp,
    ]
}

fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            r[i + j] += a * b;
        }
    }
    r
}

/// One sample of the measured stand signals.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Heave Z, m.
    pub z: f64,
    /// Pitch ψ, rad.
    pub pitch: f64,
    /// Part of the measured force that is smooth between samples (the
    /// drive), N.
    pub force_smooth: f64,
    /// Part of the measured force held constant over the step that ends at
    /// this sample (the probe as the master held it), N.
    pub force_held: f64,
    /// sin, cos of the drive phase and of the probe phase (the
    /// instruments: noise-free references at the two tones).
    pub reference: [f64; 4],
}

/// Heave and pitch from the two displacement sensors.
#[inline]
pub fn heave_pitch(z_front: f64, z_rear: f64, l_front: f64, l_rear: f64) -> (f64, f64) {
    let l = l_front + l_rear;
    (
        (l_rear * z_front + l_front * z_rear) / l,
        (z_rear - z_front) / l,
    )
}

/// The estimate at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Estimate {
    /// M(t), kg.
    pub mass: f64,
    /// dM/dt, kg/s.
    pub mass_rate: f64,
    /// Standard deviation of `mass` from the fit's own residuals, kg.
    pub mass_std: f64,
    /// All parameters [M, Ṁ, C, Ċ, Kc, K̇c, Cc, Ċc] (SI).
    pub theta: [f64; NP],
    /// The fit has data enough and its relative uncertainty is small.
    pub valid: bool,
    /// The time of the knot of M(t) detected at ignition, s.
    pub knot: Option<f64>,
    /// The pitch's content at the drive tone over its noise value (see
    /// [`PitchExcitation`]: below `PITCH_SNR_OFF` the mass fit leaves the
    /// coupling terms out).
    pub pitch_snr: f64,
}

/// Relative standard deviation of the mass below which the estimate is
/// reported valid.
pub const VALID_STD: f64 = 5e-3;

/// An exponentially weighted instrumental-variable fit of N = 2n
/// unknowns, in (value, rate) pairs [θ₀, θ̇₀, θ₁, θ̇₁, …] normalized to
/// order 1, each taken linear in time over the memory, with n base
/// instruments and the same times (τ − t)/memory as the other n.
///
/// The regressors carry the sensor noise (differentiated by L), so a
/// least-squares fit would be biased by the noise power; the normal
/// equations are instead formed with noise-free references of the tones
/// as instruments, correlated with the response but not with the noise:
/// Σ λᵏ ζ φᵀ ϑ = Σ λᵏ ζ y. The weight λ = e^(−h/memory) per step makes the
/// fit independent of the step. Between samples the matrix is carried
/// along ϑ(t+h) = T ϑ(t) and the instruments' times along ζ ← S ζ.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IvFit<const N: usize> {
    memory: f64,
    /// Rate-to-value scale ratio per pair: ϑ value += h·ratio·ϑ rate.
    rate_ratio: SVector<f64, N>,
    /// The normal equations as sums over the samples by their age a: with
    /// the weight e^(−a/τ) (index 0) and with the window (1 + a/τ)
    /// e^(−a/τ) (index 1: A ϑ = b), τ the memory, both divided by
    /// `scale`.
    a: [SMatrix<f64, N, N>; 2],
    b: [SVector<f64, N>; 2],
    /// Λ, the factor of all the sums `a` and `b` (the product of the steps'
    /// e^(−h/τ) since they were last brought to scale): aging them by a
    /// step is then W += q·A₀ alone.
    scale: f64,
    /// Batch sum of ζ·residual over half a drive cycle (longer than the
    /// residual's correlation time) and the sums of their outer products
    /// with the weights e^(−2a/τ), (a/τ)·e^(−2a/τ), (a/τ)²·e^(−2a/τ): the
    /// fit's own noise covariance is N₀ + 2N₁ + N₂, the window squared.
    batch: SVector<f64, N>,
    batch_phase: f64,
    noise: NoiseSums<N>,
    est: SVector<f64, N>,
    prior: SVector<f64, N>,
    /// Variance of unknown 0.
    var0: f64,
    /// Information, relative to the largest, below which a direction is
    /// held at the last estimate (0: none).
    hold: f64,
    exps: ExpCache,
    /// The solve of the normal equations (see [`Solving`]): the Cholesky
    /// factor of their matrix AᵀA + ρ at the last exact solve, its ridge's
    /// floor there, the steps since (`None`: the next solve is exact), and
    /// how the fit solves.
    factor: SMatrix<f64, N, N>,
    floor: f64,
    since_exact: Option<u32>,
    solving: Solving,
    /// The window's sums of the samples' weights, e^(−a/τ) and (1 + a/τ)
    /// e^(−a/τ) (the sums `a`, `b` of a sample of ones, at scale 1), and the
    /// window's at the last exact solve.
    weight: [f64; 2],
    weight_exact: f64,
    /// Only the sums are kept (no solve, no noise): a replay's copy.
    sums_only: bool,
}

/// How an [`IvFit`] solves its normal equations (AᵀA + ρ) ϑ = Aᵀb +
/// ρ·prior (+ the hold): exactly (Cholesky) every `every` steps, and in
/// the steps between one step of the iteration
///   ϑ ← ϑ + P [Aᵀ(b − Aϑ) + ρ(prior − ϑ)]
/// from the estimate carried along its rates, P the inverse of the matrix
/// of the last exact solve (its factor). Its fixed point is the exact
/// solution of the present sums; it closes the gap by I − P(AᵀA + ρ),
/// which is small where the matrix has changed little relative to itself
/// since the exact solve. The matrices are ill-conditioned (information
/// 1, 1e-2, 3e-4, 1e-6 relative on the 1-DOF live firing, the pitch terms
/// there at the hold, 1e-8), and a weak direction's information can change
/// by a large factor within a few steps: there the iteration overshoots
/// and grows. A correction larger than `limit` (normalized units: θ of
/// order 1) is therefore taken as such and the step solved exactly, as is
/// a step whose window has grown by more than [`ITERATION_GROWTH`] since
/// the exact solve (a young fit, a restart). The limit bounds a step's
/// correction, not the error left. The correction is mostly the change
/// of the solution that the step's new data make, whatever the error (on
/// the mass fit of `live-firing-mode4` the median contraction per step
/// of the iteration was 0.1 within 27 steps of the exact solve), so a fit
/// whose estimate moves by more than the limit at every step is solved
/// exactly at most steps. While the window grows the matrix of the last
/// exact solve can exceed the present one in a weak direction, where the
/// iteration then undershoots, and the error reaches a few times the
/// limit until the next exact solve; where the matrix changes by the
/// forgetting alone it stays far below the estimate's own scatter (the
/// unit test below).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Solving {
    every: u32,
    limit: f64,
}

impl Solving {
    /// The rate fits' (`rate.rs`): exactly every ninth step, a correction
    /// up to 1e-3 iterated.
    const DEFAULT: Solving = Solving {
        every: 9,
        limit: 1e-3,
    };
}

/// The mass fit's [`Solving`]: exactly every 27th step, a correction up to
/// 3e-4 iterated. Measured on the 1-DOF live firing with noise (max mass
/// error 0.0150 % solving exactly at every step): with the mass fit's limit
/// at 1e-4 and 3e-4 0.0149 %, at 1e-3 0.0219 % (the issue's limit 0.02 %);
/// 3e-4 leaves a factor 3 to that and solves exactly on fewer steps than
/// 1e-4 (160 instructions a step less on `live-firing-mode4`, the mode-4
/// figures of `tests/mode4.rs` within their bands). Solving both fits
/// exactly every 27th step instead of every ninth moved the mode-4 figures
/// by a few in their last printed digit (1-DOF seeds 1-20 worst 0.0183 →
/// 0.0182 %); every 81st step broke the independence of the communication
/// step (noise-free 2-DOF firing at 1 ms: max 0.0171 → 0.0353 %). On
/// `live-firing-mode4` the iteration was accepted on 32 % of the attempts
/// at 1e-4 (the noise moves the estimate's weak directions by more than
/// 1e-4 a step). At 1e-4, accepting by the error instead (a second step of
/// the iteration, its correction the first's error, within 1e-4, with the
/// variance of unknown 0 updated on those steps: it weighs the fit against
/// the coupling fit, and held between the exact solves it raised the 1-DOF
/// max to 0.0236 %) was accepted on 95 % but cost the same instructions per
/// step (an exact solve of four unknowns costs little more than that
/// check), its figures no closer to solving at every step: 1-DOF max
/// 0.0161 % (0.0161 % solving at every step, 0.0161 % with this solving at 1e-4),
/// 1-DOF seeds 1-20 worst 0.0188 % (0.0183, 0.0182 %), A10 ramp 0.1094 %
/// (0.1005, 0.1067 %).
pub const MASS_SOLVE_EVERY: u32 = 27;
pub const MASS_ITERATION_LIMIT: f64 = 3e-4;

/// The coupling fit's [`Solving`]: exactly every 27th step (as the mass
/// fit's), a correction up to 1e-2 iterated. Its pitch terms follow the sensor noise on a stand
/// without pitch and its corrections are large (with a limit of 1e-4 it
/// was solved exactly at 88 % of the steps of the 1-DOF live firing); with
/// 1e-3, 1e-2, 3e-2 and 1e-1 the mode-4 figures were those of solving at
/// every step (1-DOF max 0.0149 %, A10 ramp 0.102-0.103 %), without a limit
/// the iteration diverged (the A10 ramp's max 2 %, the noise-free 2-DOF
/// firing at 0.1 ms 8 %). Holding its estimate (carried along its rates)
/// instead of iterating, solving every second step, raised the 1-DOF max
/// from 0.015 to 0.026 %.
pub const COUPLING_SOLVE_EVERY: u32 = 27;
pub const COUPLING_ITERATION_LIMIT: f64 = 1e-2;

/// Growth of an [`IvFit`]'s window (its sum of weights) since the last
/// exact solve beyond which the step is solved exactly: the information of
/// a young fit grows as the square of its window, and the iteration
/// overshoots beyond a doubling.
const ITERATION_GROWTH: f64 = 0.05;

/// Below this `scale` the sums are brought to scale (far from the
/// smallest double: products of sums stay representable).
const RESCALE_BELOW: f64 = 1e-30;

impl<const N: usize> IvFit<N> {
    /// `rate_ratio[i]` for the pair starting at 2i: scale of the rate over
    /// the scale of the value, 1/s. `prior`: normalized values the ridge
    /// pulls unexcited directions towards.
    pub fn new(memory: f64, rate_ratio: &[f64], prior: SVector<f64, N>) -> Self {
        let mut rr = SVector::zeros();
        for (i, r) in rate_ratio.iter().enumerate() {
            rr[2 * i] = *r;
        }
        IvFit {
            memory,
            rate_ratio: rr,
            a: [SMatrix::zeros(); 2],
            b: [SVector::zeros(); 2],
            scale: 1.0,
            batch: SVector::zeros(),
            batch_phase: 0.0,
            noise: NoiseSums::new(),
            est: prior,
            prior,
            var0: 0.0,
            hold: 0.0,
            exps: ExpCache::new(),
            factor: SMatrix::zeros(),
            floor: 0.0,
            since_exact: None,
            solving: Solving::DEFAULT,
            weight: [0.0; 2],
            weight_exact: 0.0,
            sums_only: false,
        }
    }

    /// Holds the directions whose information is below `hold` times the
    /// largest at the last estimate: the instrumental-variable matrix A is
    /// not symmetric, its determinant can pass through zero for a few steps
    /// (the probe's response leaking into the drive-tone instruments over a
    /// window shorter than the beat), and the solution A⁻¹b then spikes
    /// where the fit's own noise (the ridge) is smaller than its model
    /// error (noise-free runs).
    pub fn holding_weak_directions(mut self, hold: f64) -> Self {
        self.hold = hold;
        self
    }

    /// Solves exactly every `every` steps and iterates at most by `limit`
    /// between (see [`Solving`]).
    pub fn solving(mut self, every: u32, limit: f64) -> Self {
        self.solving = Solving { every, limit };
        self
    }

    /// A copy with empty normal equations and noise sums into which the
    /// samples `post` (h, φ, y, instruments, phase, forgetting) are
    /// absorbed: their share of the sums (`a`, `b`, at this fit's
    /// `scale`), for the re-fits at a change.
    pub(crate) fn replayed<'a>(
        &self,
        post: impl Iterator<Item = (f64, SVector<f64, N>, f64, &'a [f64], f64, f64)>,
    ) -> Self {
        let mut empty = self.clone();
        for a in &mut empty.a {
            *a = SMatrix::zeros();
        }
        for b in &mut empty.b {
            *b = SVector::zeros();
        }
        empty.noise = NoiseSums::new();
        empty.batch = SVector::zeros();
        empty.sums_only = true;
        for (h, phi, y, base, phase, forget) in post {
            empty.absorb_forgetting(h, &phi, y, base, phase, forget);
        }
        empty.rescale(empty.scale / self.scale);
        empty.scale = self.scale;
        empty.sums_only = false;
        empty.since_exact = None;
        empty
    }

    /// The sums `a`, `b` times `f`.
    fn rescale(&mut self, f: f64) {
        for a in &mut self.a {
            *a *= f;
        }
        for b in &mut self.b {
            *b *= f;
        }
    }

    /// Forgets all data so far (keeps the estimate as the prior of what
    /// follows).
    pub fn restart(&mut self) {
        self.rescale(1e-12);
        self.noise.scale(1e-12);
        self.batch = SVector::zeros();
        self.prior = self.est;
        self.weight = self.weight.map(|w| w * 1e-12);
        self.since_exact = None;
    }

    /// The normalized estimate and the variance of its unknown 0.
    pub fn estimate(&self) -> (&SVector<f64, N>, f64) {
        (&self.est, self.var0)
    }

    /// Absorbs one equation y = φᵀϑ after a step `h`, with base
    /// instruments `base` (n = N/2 values) and the drive phase `phase`
    /// (for the noise batches).
    #[inline(always)]
    pub fn absorb(&mut self, h: f64, phi: &SVector<f64, N>, y: f64, base: &[f64], phase: f64) {
        self.absorb_forgetting(h, phi, y, base, phase, self.memory);
    }

    /// As [`IvFit::absorb`], forgetting the past with the time constant
    /// `forget` for this step instead of the memory. A step of no time
    /// (h = 0) solves exactly.
    #[inline(always)]
    pub fn absorb_forgetting(
        &mut self,
        h: f64,
        phi: &SVector<f64, N>,
        y: f64,
        base: &[f64],
        phase: f64,
        forget: f64,
    ) {
        // The same operations in AVX2's wider registers where the CPU has
        // them: the same numbers bit for bit (Rust never fuses a multiply
        // and an add), fewer instructions.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.absorb_forgetting_avx2(h, phi, y, base, phase, forget) };
        }
        self.absorb_forgetting_in::<false>(h, phi, y, base, phase, forget)
    }

    /// [`IvFit::absorb_forgetting`] for a caller that knows the CPU has
    /// AVX2 (`AVX2`: compiled for it, into which the body is inlined; else
    /// it checks).
    #[inline(always)]
    fn absorb_forgetting_on<const AVX2: bool>(
        &mut self,
        h: f64,
        phi: &SVector<f64, N>,
        y: f64,
        base: &[f64],
        phase: f64,
        forget: f64,
    ) {
        if AVX2 {
            return self.absorb_forgetting_in::<true>(h, phi, y, base, phase, forget);
        }
        self.absorb_forgetting(h, phi, y, base, phase, forget)
    }

    /// [`IvFit::absorb_forgetting`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn absorb_forgetting_avx2(
        &mut self,
        h: f64,
        phi: &SVector<f64, N>,
        y: f64,
        base: &[f64],
        phase: f64,
        forget: f64,
    ) {
        self.absorb_forgetting_in::<true>(h, phi, y, base, phase, forget)
    }

    /// The body of [`IvFit::absorb_forgetting`], inlined into the
    /// instruction set's version (`AVX2`: that of AVX2, whose eight-unknown
    /// fit takes its matrices through [`carry_age_absorb_avx2`]).
    #[inline(always)]
    fn absorb_forgetting_in<const AVX2: bool>(
        &mut self,
        h: f64,
        phi: &SVector<f64, N>,
        y: f64,
        base: &[f64],
        phase: f64,
        forget: f64,
    ) {
        let n = N / 2;
        // The window (1 + a/τ) e^(−a/τ), τ = `forget`: flat at the present
        // (w'(0) = 0), its transform τ(2 + sτ)/(1 + sτ)² twice a plain
        // exponential's near the tones, the same (1/f) far from them.
        let tau = forget;
        let lambda = self.exps.exp(-h / tau);
        let q = h / tau;
        let shift = h / self.memory;
        let rates: [f64; N] = std::array::from_fn(|i| h * self.rate_ratio[i]);
        // A ← S A T⁻¹, b ← S b, with S (the instruments' times: row n+i −=
        // shift·row i) and T⁻¹ (each value's column carries its rate's:
        // column 2i+1 −= g·column 2i) applied as the row and column
        // operations they are. Age every sample by h: the (a/τ)-weighted
        // sum A₁ gains q times the plain one A₀, both decay by λ (into
        // `scale`), so the window W = A₀ + A₁ gains q·A₀; the new sample
        // enters both with age 0.
        for k in 0..2 {
            carry_instrument_rows(&mut self.b[k], shift);
        }
        for i in (0..N).step_by(2) {
            self.prior[i] += rates[i] * self.prior[i + 1];
            self.est[i] += rates[i] * self.est[i + 1];
        }
        self.scale *= lambda;
        let unit = 1.0 / self.scale;
        let z: [f64; N] = std::array::from_fn(|i| if i < n { base[i] * unit } else { 0.0 });
        #[cfg(target_arch = "x86_64")]
        let fused = AVX2 && N == 8;
        #[cfg(not(target_arch = "x86_64"))]
        let fused = false;
        #[cfg(target_arch = "x86_64")]
        let fused4 = AVX2 && N == 4;
        #[cfg(not(target_arch = "x86_64"))]
        let fused4 = false;
        #[cfg(target_arch = "x86_64")]
        let fused2 = AVX2 && N == 2;
        #[cfg(not(target_arch = "x86_64"))]
        let fused2 = false;
        if fused2 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `AVX2` only in `absorb_forgetting_avx2` or an AVX2 build
            // (the CPU supports AVX2); N = 2, so the casts are of 2×2 arrays
            // and 2-vectors to themselves, z's first entry to one.
            unsafe {
                let [a0, w] = &mut self.a;
                let cast = |m: &mut SMatrix<f64, N, N>| {
                    &mut *(m.data.0.as_mut_ptr() as *mut [[f64; 2]; 2])
                };
                carry_age_absorb2_avx2(
                    cast(a0),
                    cast(w),
                    shift,
                    rates[0],
                    q,
                    z[0],
                    &*(phi.as_slice().as_ptr() as *const [f64; 2]),
                );
            }
        } else if fused4 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `AVX2` only in `absorb_forgetting_avx2` or an AVX2 build
            // (the CPU supports AVX2); N = 4, so the casts are of 4×4 arrays
            // and 4-vectors to themselves, z's first two entries to two.
            unsafe {
                let [a0, w] = &mut self.a;
                let cast = |m: &mut SMatrix<f64, N, N>| {
                    &mut *(m.data.0.as_mut_ptr() as *mut [[f64; 4]; 4])
                };
                carry_age_absorb4_avx2(
                    cast(a0),
                    cast(w),
                    shift,
                    &*(rates.as_ptr() as *const [f64; 4]),
                    q,
                    &*(z.as_ptr() as *const [f64; 2]),
                    &*(phi.as_slice().as_ptr() as *const [f64; 4]),
                );
            }
        } else if fused {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `AVX2` only in `absorb_forgetting_avx2` or an AVX2 build
            // (the CPU supports AVX2); N = 8, so the casts are of 8×8 arrays
            // and 8-vectors to themselves, z's first four entries to four.
            unsafe {
                let [a0, w] = &mut self.a;
                let cast = |m: &mut SMatrix<f64, N, N>| {
                    &mut *(m.data.0.as_mut_ptr() as *mut [[f64; 8]; 8])
                };
                carry_age_absorb_avx2(
                    cast(a0),
                    cast(w),
                    shift,
                    &*(rates.as_ptr() as *const [f64; 8]),
                    q,
                    &*(z.as_ptr() as *const [f64; 4]),
                    &*(phi.as_slice().as_ptr() as *const [f64; 8]),
                );
            }
        } else {
            for k in 0..2 {
                carry_instrument_rows(&mut self.a[k], shift);
                carry_rate_columns(&mut self.a[k], &rates);
            }
            let [a0, w] = &mut self.a;
            add_scaled(w.as_mut_slice(), a0.as_slice(), q);
            for ((c0, cw), &p) in a0
                .data
                .0
                .iter_mut()
                .zip(w.data.0.iter_mut())
                .zip(phi.iter())
            {
                for ((x0, xw), &zi) in c0.iter_mut().zip(cw.iter_mut()).zip(&z[..n]) {
                    *x0 += zi * p;
                    *xw += zi * p;
                }
            }
        }
        let [b0, bw] = &mut self.b;
        add_scaled(bw.as_mut_slice(), b0.as_slice(), q);
        let z = &z[..n];
        for ((x0, xw), &zi) in b0.iter_mut().zip(bw.iter_mut()).zip(z) {
            *x0 += zi * y;
            *xw += zi * y;
        }
        let [w0, ww] = self.weight;
        self.weight = [w0 * lambda + 1.0, (ww + q * w0) * lambda + 1.0];
        if self.scale < RESCALE_BELOW {
            self.rescale(self.scale);
            self.scale = 1.0;
        }
        if self.sums_only {
            return;
        }
        let est_prev = self.est;
        self.solve::<AVX2>(h == 0.0);
        let r = y - phi.dot(&est_prev);
        // The batch and the noise sums carried along S as A's rows are,
        // and aged as A's with the squared window.
        carry_instrument_rows(&mut self.batch, shift);
        self.noise.step(shift, q, lambda * lambda);
        for (i, &z) in base.iter().enumerate().take(n) {
            self.batch[i] += z * r;
        }
        if wrap_2pi(phase - self.batch_phase) > PI {
            self.noise.add(&self.batch);
            self.batch = SVector::zeros();
            self.batch_phase = phase;
        }
    }

    /// The estimate from the present sums (see [`Solving`]): one step of
    /// the iteration from the carried estimate, or the exact solution
    /// (`exact`; every `every` steps; where the window has grown by more
    /// than [`ITERATION_GROWTH`] since the last exact solve; where the
    /// iteration's correction exceeds the fit's `limit`). `AVX2`: in
    /// AVX2's build (see [`tr_mul_vec_in`]).
    #[inline(always)]
    fn solve<const AVX2: bool>(&mut self, exact: bool) {
        // The fit's noise level per unknown, the ridge before its floor
        // (see `solve_exactly`).
        let noise = self.noise.window_trace() / N as f64;
        match self.since_exact {
            Some(k)
                if !exact
                    && k + 1 < self.solving.every
                    && self.weight[1] <= (1.0 + ITERATION_GROWTH) * self.weight_exact =>
            {
                // The ridge as in `solve_exactly`; the hold term is zero at
                // the carried estimate.
                let ridge = noise.max(self.floor);
                let (w, bw) = (&self.a[1], &self.b[1]);
                let v = bw - mat_vec(w, &self.est);
                let r = tr_mul_vec_in::<N, AVX2>(w, &v) * (self.scale * self.scale)
                    + (self.prior - self.est) * ridge;
                let d = cholesky_solve(&self.factor, r);
                // Every |dᵢ| within the limit (no NaN), without an early
                // exit (the comparisons in the registers).
                let limit = self.solving.limit;
                if d.iter().fold(true, |within, x| within & (x.abs() <= limit)) {
                    self.est += d;
                    self.since_exact = Some(k + 1);
                    return;
                }
            }
            _ => {}
        }
        self.solve_exactly::<AVX2>(noise);
    }

    /// The exact solution of the normal equations at the present sums, the
    /// factor of their matrix and the variance of unknown 0; `noise` the
    /// trace of the fit's noise covariance over N.
    #[inline(always)]
    fn solve_exactly<const AVX2: bool>(&mut self, noise: f64) {
        let a = self.a[1] * self.scale;
        let b = self.b[1] * self.scale;
        let est_prev = self.est;
        // Ridge-regularized solution of A ϑ = b, the ridge the fit's own
        // noise level (the prior ϑ ~ prior ± 1 weighs as much as that
        // noise): directions the data do not excite above their noise (the
        // pitch terms on a stand without pitch) stay at the prior. Its
        // floor, 1e-12 of the largest information, keeps the solution from
        // depending on the last bits of the inputs while the fit has few
        // data (condition number at most 1e12), at a bias below 1e-8.
        let mut lhs = lower_gram(&a);
        let largest = lhs.diagonal().max();
        self.floor = 1e-12 * largest.max(f64::MIN_POSITIVE);
        let ridge = noise.max(self.floor);
        // Directions whose information is below `hold` of the largest are
        // held at the last estimate (see [`IvFit::holding_weak_directions`]).
        let hold = self.hold * largest;
        for i in 0..N {
            lhs[(i, i)] += ridge + hold;
        }
        if !cholesky(&mut lhs) {
            self.var0 = 0.0;
            self.since_exact = None;
            return;
        }
        self.est = cholesky_solve(
            &lhs,
            tr_mul_vec_in::<N, AVX2>(&a, &b) + self.prior * ridge + est_prev * hold,
        );
        // The variance of unknown 0 only (the mass, in every fit here):
        // its row of the solution's gain (AᵀA + ρ)⁻¹Aᵀ is (A x)ᵀ with
        // (AᵀA + ρ) x = e₀.
        let mut e0 = SVector::<f64, N>::zeros();
        e0[0] = 1.0;
        let gain0 = mat_vec(&a, &cholesky_solve(&lhs, e0));
        self.var0 = self.noise.window_form(&gain0);
        self.factor = lhs;
        self.since_exact = Some(0);
        self.weight_exact = self.weight[1];
    }
}

/// x += f·y elementwise.
#[inline(always)]
fn add_scaled(x: &mut [f64], y: &[f64], f: f64) {
    for (x, &y) in x.iter_mut().zip(y) {
        *x += f * y;
    }
}

/// Steps after which [`NoiseSums`] brings its frozen sums up to date even
/// without a batch (so that its composed transform stays near the
/// identity: Q and c below 64 steps' worth).
const NOISE_REFREEZE_STEPS: u32 = 64;

/// The noise sums N₀, N₁, N₂ of an [`IvFit`] (weights (a/τ)^k·e^(−2a/τ))
/// kept as they were when last brought up to date (F₀, F₁, F₂: at a batch,
/// at least every [`NOISE_REFREEZE_STEPS`]) and what the steps since did to
/// them. A step carries them along S (N ← S N Sᵀ, S: row n+i −= shift·row
/// i) and ages them, (N₀, N₁, N₂) ← λ²(N₀, N₁ + qN₀, N₂ + 2qN₁ + q²N₀);
/// the two commute, and over many steps they compose to S = I − c·E (c the
/// sum of the shifts) and the same aging with Λ = Πλ² and Q = Σq:
///   N₀ = Λ S F₀ Sᵀ,  N₁ = Λ S (F₁ + Q F₀) Sᵀ,  N₂ = Λ S (F₂ + 2Q F₁ + Q² F₀) Sᵀ,
/// so that a step costs three additions and a product, and the fit's noise
/// covariance, the window N₀ + 2N₁ + N₂ = Λ S [(1+Q)² F₀ + 2(1+Q) F₁ + F₂] Sᵀ,
/// is only ever needed through its trace and one quadratic form.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct NoiseSums<const N: usize> {
    frozen: [SMatrix<f64, N, N>; 3],
    /// Λ, Q and c since the sums were frozen, and the steps.
    scale: f64,
    age: f64,
    shift: f64,
    steps: u32,
    /// The window's M(Q) = M₀ + Q M₁ + Q² M₂ (M₀ = F₀ + 2F₁ + F₂,
    /// M₁ = 2F₀ + 2F₁, M₂ = F₀) for its quadratic form, each as its
    /// symmetric part packed into the upper triangle (M[i][j] + M[j][i]
    /// above the diagonal), and for its trace tr M, Σᵢ (M[n+i,i] +
    /// M[i,n+i]) and Σᵢ M[i,i], i < n.
    form: [SMatrix<f64, N, N>; 3],
    trace: [[f64; 3]; 3],
}

impl<const N: usize> NoiseSums<N> {
    fn new() -> Self {
        NoiseSums {
            frozen: [SMatrix::zeros(); 3],
            scale: 1.0,
            age: 0.0,
            shift: 0.0,
            steps: 0,
            form: [SMatrix::zeros(); 3],
            trace: [[0.0; 3]; 3],
        }
    }

    /// One step: carried by `shift`, aged by q and λ².
    #[inline(always)]
    fn step(&mut self, shift: f64, q: f64, l2: f64) {
        self.shift += shift;
        self.age += q;
        self.scale *= l2;
        self.steps += 1;
        if self.steps >= NOISE_REFREEZE_STEPS {
            self.refreeze();
        }
    }

    /// All sums times `f`.
    fn scale(&mut self, f: f64) {
        self.scale *= f;
    }

    /// N₀ += v vᵀ (a batch).
    #[inline(always)]
    fn add(&mut self, v: &SVector<f64, N>) {
        self.bring_up_to_date();
        self.frozen[0] += v * v.transpose();
        self.derive();
    }

    /// The sums brought up to date and frozen anew.
    #[inline(always)]
    fn refreeze(&mut self) {
        self.bring_up_to_date();
        self.derive();
    }

    /// The transform applied to the frozen sums, then reset (`form` and
    /// `trace` are left for [`Self::derive`], which follows).
    #[inline(always)]
    fn bring_up_to_date(&mut self) {
        // In place, entry by entry: F₂ + 2Q F₁ + Q² F₀ before F₁ + Q F₀.
        let (q, shift, scale) = (self.age, self.shift, self.scale);
        let (q2, qq) = (2.0 * q, q * q);
        let [f0, f1, f2] = &mut self.frozen;
        let (f0, f1, f2) = (f0.as_slice(), f1.as_mut_slice(), f2.as_mut_slice());
        for ((x0, x1), x2) in f0.iter().zip(f1.iter_mut()).zip(f2.iter_mut()) {
            *x2 = *x2 + *x1 * q2 + *x0 * qq;
            *x1 += *x0 * q;
        }
        for m in &mut self.frozen {
            carry_instrument_rows(m, shift);
            carry_instrument_columns(m, shift);
            for x in m.as_mut_slice() {
                *x *= scale;
            }
        }
        (self.scale, self.age, self.shift, self.steps) = (1.0, 0.0, 0.0, 0);
    }

    /// `form` and `trace` from the frozen sums.
    #[inline(always)]
    fn derive(&mut self) {
        let n = N / 2;
        let [f0, f1, f2] = &self.frozen;
        let m = [f0 + f1 * 2.0 + f2, (f0 + f1) * 2.0, *f0];
        for ((form, trace), m) in self.form.iter_mut().zip(&mut self.trace).zip(&m) {
            for j in 0..N {
                for i in 0..j {
                    form[(i, j)] = m[(i, j)] + m[(j, i)];
                }
                form[(j, j)] = m[(j, j)];
            }
            let (mut tr, mut cross, mut head) = (0.0, 0.0, 0.0);
            for i in 0..N {
                tr += m[(i, i)];
            }
            for i in 0..n {
                cross += m[(n + i, i)] + m[(i, n + i)];
                head += m[(i, i)];
            }
            *trace = [tr, cross, head];
        }
    }

    /// The trace of the window N₀ + 2N₁ + N₂, Λ tr(S M(Q) Sᵀ): that of
    /// S M Sᵀ is tr M − c Σᵢ (M[n+i,i] + M[i,n+i]) + c² Σᵢ M[i,i], i < n.
    #[inline(always)]
    fn window_trace(&self) -> f64 {
        let c = self.shift;
        let part = |[tr, cross, head]: [f64; 3]| tr - c * cross + c * c * head;
        let [t0, t1, t2] = self.trace.map(part);
        self.scale * (t0 + self.age * (t1 + self.age * t2))
    }

    /// gᵀ (N₀ + 2N₁ + N₂) g = Λ uᵀ M(Q) u with u = Sᵀ g (uᵢ = gᵢ − c
    /// g_{n+i} for i < n), over the upper triangle of M's symmetric part.
    #[inline(always)]
    fn window_form(&self, g: &SVector<f64, N>) -> f64 {
        let n = N / 2;
        let mut u = g.data.0[0];
        for i in 0..n {
            u[i] -= self.shift * u[n + i];
        }
        let q = self.age;
        let [p0, p1, p2] = self.form.each_ref().map(columns);
        let mut sum = 0.0;
        for j in 0..N {
            let mut col = 0.0;
            for i in 0..=j {
                col += (p0[j][i] + q * (p1[j][i] + q * p2[j][i])) * u[i];
            }
            sum += col * u[j];
        }
        self.scale * sum
    }
}

/// The instruments' rows carried along S: row n+i −= shift·row i (the
/// rows of each column; n = R/2).
#[inline(always)]
fn carry_instrument_rows<const R: usize, const C: usize>(m: &mut SMatrix<f64, R, C>, shift: f64) {
    let n = R / 2;
    for col in m.as_mut_slice().chunks_exact_mut(R) {
        let (value, time) = col.split_at_mut(n);
        for (t, v) in time.iter_mut().zip(value.iter()) {
            *t -= shift * *v;
        }
    }
}

/// The instruments' columns carried along S (Sᵀ on the right): column
/// n+i −= shift·column i.
#[inline(always)]
fn carry_instrument_columns<const N: usize>(m: &mut SMatrix<f64, N, N>, shift: f64) {
    let (value, time) = m.as_mut_slice().split_at_mut(N * N / 2);
    for (t, v) in time.iter_mut().zip(value.iter()) {
        *t -= shift * *v;
    }
}

/// T⁻¹ on the right: each value's column carries its rate's, column 2i+1
/// −= rates[2i]·column 2i.
#[inline(always)]
fn carry_rate_columns<const N: usize>(m: &mut SMatrix<f64, N, N>, rates: &[f64; N]) {
    for (pair, &g) in m
        .as_mut_slice()
        .chunks_exact_mut(2 * N)
        .zip(rates.iter().step_by(2))
    {
        let (value, rate) = pair.split_at_mut(N);
        for (r, v) in rate.iter_mut().zip(value.iter()) {
            *r -= g * *v;
        }
    }
}

/// The eight-unknown fit's A₀ and W carried (S on the rows, T⁻¹ on the
/// columns), W aged (+= q·A₀) and the sample absorbed (the value rows +=
/// z·φⱼ), a pair of columns at a time in AVX2 registers (the value rows of
/// a column in one, the time rows in the other): each entry gets the
/// operations of [`carry_instrument_rows`], [`carry_rate_columns`],
/// [`add_scaled`] and the absorption in their order, the same numbers.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn carry_age_absorb_avx2(
    a0: &mut [[f64; 8]; 8],
    w: &mut [[f64; 8]; 8],
    shift: f64,
    rates: &[f64; 8],
    q: f64,
    z: &[f64; 4],
    phi: &[f64; 8],
) {
    use std::arch::x86_64::*;
    // SAFETY: the loads and stores are of four consecutive entries of a
    // column of the 8×8 arrays (at 0 and 4) through valid references.
    unsafe {
        let (s, qv, zv) = (
            _mm256_set1_pd(shift),
            _mm256_set1_pd(q),
            _mm256_loadu_pd(z.as_ptr()),
        );
        // A pair of columns (value, rate) as (value rows, time rows) each,
        // carried: time −= shift·value; rate column −= g·value column.
        macro_rules! carried {
            ($m:expr, $j:expr, $g:expr) => {{
                let v0 = _mm256_loadu_pd($m[$j].as_ptr());
                let t0 = _mm256_loadu_pd($m[$j][4..].as_ptr());
                let v1 = _mm256_loadu_pd($m[$j + 1].as_ptr());
                let t1 = _mm256_loadu_pd($m[$j + 1][4..].as_ptr());
                let t0 = _mm256_sub_pd(t0, _mm256_mul_pd(s, v0));
                let t1 = _mm256_sub_pd(t1, _mm256_mul_pd(s, v1));
                let v1 = _mm256_sub_pd(v1, _mm256_mul_pd($g, v0));
                let t1 = _mm256_sub_pd(t1, _mm256_mul_pd($g, t0));
                [v0, t0, v1, t1]
            }};
        }
        macro_rules! store {
            ($m:expr, $j:expr, $c:expr) => {{
                _mm256_storeu_pd($m[$j].as_mut_ptr(), $c[0]);
                _mm256_storeu_pd($m[$j][4..].as_mut_ptr(), $c[1]);
                _mm256_storeu_pd($m[$j + 1].as_mut_ptr(), $c[2]);
                _mm256_storeu_pd($m[$j + 1][4..].as_mut_ptr(), $c[3]);
            }};
        }
        for pair in 0..4 {
            let j = 2 * pair;
            let g = _mm256_set1_pd(rates[j]);
            let mut c0 = carried!(a0, j, g);
            let mut cw = carried!(w, j, g);
            for k in 0..4 {
                cw[k] = _mm256_add_pd(cw[k], _mm256_mul_pd(qv, c0[k]));
            }
            let zp0 = _mm256_mul_pd(zv, _mm256_set1_pd(phi[j]));
            let zp1 = _mm256_mul_pd(zv, _mm256_set1_pd(phi[j + 1]));
            c0[0] = _mm256_add_pd(c0[0], zp0);
            cw[0] = _mm256_add_pd(cw[0], zp0);
            c0[2] = _mm256_add_pd(c0[2], zp1);
            cw[2] = _mm256_add_pd(cw[2], zp1);
            store!(a0, j, c0);
            store!(w, j, cw);
        }
    }
}

/// [`carry_age_absorb_avx2`] for the four-unknown fit: a column in one
/// AVX2 register (its two value rows and two time rows), the time rows
/// carried by the value rows moved up (the value rows less shift·0:
/// themselves), the absorption blended into the value rows alone; each
/// entry the same operations in the same order.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn carry_age_absorb4_avx2(
    a0: &mut [[f64; 4]; 4],
    w: &mut [[f64; 4]; 4],
    shift: f64,
    rates: &[f64; 4],
    q: f64,
    z: &[f64; 2],
    phi: &[f64; 4],
) {
    use std::arch::x86_64::*;
    // SAFETY: the loads and stores are of the four entries of a column of
    // the 4×4 arrays through valid references.
    unsafe {
        let (s, qv) = (_mm256_set1_pd(shift), _mm256_set1_pd(q));
        let zv = _mm256_setr_pd(z[0], z[1], 0.0, 0.0);
        // Rows 2, 3 −= shift·rows 0, 1.
        let rows =
            |c: __m256d| _mm256_sub_pd(c, _mm256_mul_pd(s, _mm256_permute2f128_pd(c, c, 0x08)));
        for j in [0, 2] {
            let g = _mm256_set1_pd(rates[j]);
            let v0 = rows(_mm256_loadu_pd(a0[j].as_ptr()));
            let v1 = rows(_mm256_loadu_pd(a0[j + 1].as_ptr()));
            let v1 = _mm256_sub_pd(v1, _mm256_mul_pd(g, v0));
            let u0 = rows(_mm256_loadu_pd(w[j].as_ptr()));
            let u1 = rows(_mm256_loadu_pd(w[j + 1].as_ptr()));
            let u1 = _mm256_sub_pd(u1, _mm256_mul_pd(g, u0));
            let u0 = _mm256_add_pd(u0, _mm256_mul_pd(qv, v0));
            let u1 = _mm256_add_pd(u1, _mm256_mul_pd(qv, v1));
            let zp0 = _mm256_mul_pd(zv, _mm256_set1_pd(phi[j]));
            let zp1 = _mm256_mul_pd(zv, _mm256_set1_pd(phi[j + 1]));
            let absorbed =
                |c: __m256d, zp: __m256d| _mm256_blend_pd(c, _mm256_add_pd(c, zp), 0b0011);
            _mm256_storeu_pd(a0[j].as_mut_ptr(), absorbed(v0, zp0));
            _mm256_storeu_pd(a0[j + 1].as_mut_ptr(), absorbed(v1, zp1));
            _mm256_storeu_pd(w[j].as_mut_ptr(), absorbed(u0, zp0));
            _mm256_storeu_pd(w[j + 1].as_mut_ptr(), absorbed(u1, zp1));
        }
    }
}

/// [`carry_age_absorb_avx2`] for the two-unknown fit: the whole 2×2
/// matrix in one AVX2 register (column 0's value and time row, then column
/// 1's), the time rows carried by the value rows moved over (the value
/// rows less shift·0: themselves), the rate column by the value column
/// moved up (the value column less g·0), the absorption blended into the
/// value rows alone; each entry the same operations in the same order.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn carry_age_absorb2_avx2(
    a0: &mut [[f64; 2]; 2],
    w: &mut [[f64; 2]; 2],
    shift: f64,
    rate: f64,
    q: f64,
    z: f64,
    phi: &[f64; 2],
) {
    use std::arch::x86_64::*;
    // SAFETY: the loads and stores are of the four entries of the 2×2
    // arrays (contiguous) through valid references.
    unsafe {
        let (s, g, qv) = (
            _mm256_set1_pd(shift),
            _mm256_set1_pd(rate),
            _mm256_set1_pd(q),
        );
        let zero = _mm256_setzero_pd();
        // Row 1 −= shift·row 0, then column 1 −= g·column 0.
        let carried = |c: __m256d| {
            let c = _mm256_sub_pd(c, _mm256_mul_pd(s, _mm256_unpacklo_pd(zero, c)));
            _mm256_sub_pd(c, _mm256_mul_pd(g, _mm256_permute2f128_pd(c, c, 0x08)))
        };
        let v = carried(_mm256_loadu_pd(a0.as_ptr().cast()));
        let u = carried(_mm256_loadu_pd(w.as_ptr().cast()));
        let u = _mm256_add_pd(u, _mm256_mul_pd(qv, v));
        let zp = _mm256_mul_pd(_mm256_set1_pd(z), _mm256_setr_pd(phi[0], 0.0, phi[1], 0.0));
        let absorbed = |c: __m256d| _mm256_blend_pd(c, _mm256_add_pd(c, zp), 0b0101);
        _mm256_storeu_pd(a0.as_mut_ptr().cast(), absorbed(v));
        _mm256_storeu_pd(w.as_mut_ptr().cast(), absorbed(u));
    }
}

/// nalgebra's dot product of two N-vectors in its order: for N = 8 the
/// sums of the products four apart, added in turn to zero; for N = 4 of
/// those two apart; for N = 2 the two products.
#[inline(always)]
fn dot<const N: usize>(x: &[f64; N], y: &[f64; N]) -> f64 {
    let p = |k: usize| x[k] * y[k];
    match N {
        2 => p(0) + p(1),
        4 => (p(0) + p(2)) + (p(1) + p(3)),
        8 => {
            let mut r = 0.0;
            r += p(0) + p(4);
            r += p(1) + p(5);
            r += p(2) + p(6);
            r += p(3) + p(7);
            r
        }
        _ => SVector::<f64, N>::from_column_slice(x).dot(&SVector::from_column_slice(y)),
    }
}

/// The columns of a square matrix.
#[inline(always)]
fn columns<const N: usize>(m: &SMatrix<f64, N, N>) -> &[[f64; N]; N] {
    // nalgebra stores a fixed-size matrix as the array of its columns.
    &m.data.0
}

/// Aᵀb, each entry the dot product of a column with b.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn tr_mul_vec<const N: usize>(a: &SMatrix<f64, N, N>, b: &SVector<f64, N>) -> SVector<f64, N> {
    let (a, b) = (columns(a), &b.data.0[0]);
    let mut r = [0.0; N];
    for i in 0..N {
        r[i] = dot(&a[i], b);
    }
    SVector::from_data(nalgebra::ArrayStorage([r]))
}

/// [`tr_mul_vec`], in AVX2's build (`AVX2`) for N = 8 and 4 by
/// [`tr_mul_vec_avx2`]: the same numbers.
#[inline(always)]
fn tr_mul_vec_in<const N: usize, const AVX2: bool>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> SVector<f64, N> {
    #[cfg(target_arch = "x86_64")]
    if AVX2 && (N == 8 || N == 4) {
        // SAFETY: `AVX2` only in `absorb_forgetting_avx2` or an AVX2 build
        // (the CPU supports AVX2).
        let r = unsafe { tr_mul_vec_avx2(columns(a), &b.data.0[0]) };
        return SVector::from_data(nalgebra::ArrayStorage([r]));
    }
    tr_mul_vec(a, b)
}

/// Aᵀb for N = 8 or 4, four columns at a time in AVX2 registers, each
/// entry [`dot`]'s: the products of a column with b (for N = 8 those four
/// apart added in one register, p_k + p_(k+4)), the four columns'
/// registers transposed, and summed across them in `dot`'s order (N = 8:
/// in turn from zero; N = 4: (p₀ + p₂) + (p₁ + p₃)).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn tr_mul_vec_avx2<const N: usize>(a: &[[f64; N]; N], b: &[f64; N]) -> [f64; N] {
    use std::arch::x86_64::*;
    assert!(N == 8 || N == 4);
    let wide = N == 8;
    let mut r = [0.0; N];
    // SAFETY: the loads are of four consecutive entries of a column of
    // `a` or of `b` (at 0 and, for N = 8, at 4), the stores of four
    // entries of `r`, through valid references (N ≥ 4).
    unsafe {
        let b0 = _mm256_loadu_pd(b.as_ptr());
        let b1 = if wide {
            _mm256_loadu_pd(b[4..].as_ptr())
        } else {
            b0
        };
        for g in 0..N / 4 {
            let p: [__m256d; 4] = std::array::from_fn(|l| {
                let col = &a[4 * g + l];
                let p = _mm256_mul_pd(_mm256_loadu_pd(col.as_ptr()), b0);
                if wide {
                    _mm256_add_pd(p, _mm256_mul_pd(_mm256_loadu_pd(col[4..].as_ptr()), b1))
                } else {
                    p
                }
            });
            // Transposed: t[k] holds term k of the four columns.
            let (u0, u1) = (
                _mm256_unpacklo_pd(p[0], p[1]),
                _mm256_unpackhi_pd(p[0], p[1]),
            );
            let (u2, u3) = (
                _mm256_unpacklo_pd(p[2], p[3]),
                _mm256_unpackhi_pd(p[2], p[3]),
            );
            let t = [
                _mm256_permute2f128_pd(u0, u2, 0x20),
                _mm256_permute2f128_pd(u1, u3, 0x20),
                _mm256_permute2f128_pd(u0, u2, 0x31),
                _mm256_permute2f128_pd(u1, u3, 0x31),
            ];
            let s = if wide {
                let s = _mm256_add_pd(_mm256_setzero_pd(), t[0]);
                let s = _mm256_add_pd(s, t[1]);
                let s = _mm256_add_pd(s, t[2]);
                _mm256_add_pd(s, t[3])
            } else {
                _mm256_add_pd(_mm256_add_pd(t[0], t[2]), _mm256_add_pd(t[1], t[3]))
            };
            _mm256_storeu_pd(r[4 * g..].as_mut_ptr(), s);
        }
    }
    r
}

/// The lower triangle (with the diagonal) of AᵀA, the rest zero.
#[inline(always)]
fn lower_gram<const N: usize>(a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let a = columns(a);
    let mut g = SMatrix::<f64, N, N>::zeros();
    let gc = &mut g.data.0;
    for j in 0..N {
        for i in j..N {
            gc[j][i] = dot(&a[i], &a[j]);
        }
    }
    g
}

/// Replaces the lower triangle of the symmetric `m` by its Cholesky factor
/// L (the upper triangle is not part of it and is left with other values);
/// false where a pivot is zero or negative. Each entry of L gets
/// nalgebra's operations in nalgebra's order (x − g·y for its x + (−g)·y,
/// the same number); the work is done on whole columns (fixed length: the
/// compiler unrolls and vectorizes it), which only changes the unused
/// upper triangle.
#[inline(always)]
fn cholesky<const N: usize>(m: &mut SMatrix<f64, N, N>) -> bool {
    cholesky_columns(&mut m.data.0)
}

/// [`cholesky`] on the columns `cols` of the matrix.
#[inline(always)]
pub(crate) fn cholesky_columns<const N: usize>(cols: &mut [[f64; N]; N]) -> bool {
    for j in 0..N {
        let mut cj = cols[j];
        for ck in &cols[..j] {
            let g = ck[j];
            for i in 0..N {
                cj[i] -= g * ck[i];
            }
        }
        let d = cj[j];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        for x in &mut cj {
            *x /= d;
        }
        cj[j] = d;
        cols[j] = cj;
    }
    true
}

/// x with L Lᵀ x = b (as nalgebra's `Cholesky::solve`).
#[inline(always)]
fn cholesky_solve<const N: usize>(l: &SMatrix<f64, N, N>, b: SVector<f64, N>) -> SVector<f64, N> {
    let l = columns(l);
    let mut x = b.data.0[0];
    for i in 0..N {
        let c = x[i] / l[i][i];
        x[i] = c;
        // The whole column, the entries up to i kept (whole-column work
        // the compiler vectorizes; the same numbers).
        let col = &l[i];
        for k in 0..N {
            let v = x[k] - c * col[k];
            x[k] = if k > i { v } else { x[k] };
        }
    }
    for i in (0..N).rev() {
        let mut dot = 0.0;
        for k in i + 1..N {
            dot += l[i][k] * x[k];
        }
        x[i] = (x[i] - dot) / l[i][i];
    }
    SVector::from_data(nalgebra::ArrayStorage([x]))
}

/// The lower Cholesky factor of the symmetric matrix of columns `c` in
/// place (its lower triangle read and replaced, the rest left); false
/// where a pivot is zero, negative or NaN. nalgebra's `cholesky` operation
/// for operation (x − g·y for its x + (−g)·y, the same number), as index
/// loops of fixed length whose conditions fold once the compiler unrolls
/// them (as iterators they do not): for code compiled without AVX2, where
/// the whole-column [`cholesky`] costs more than nalgebra's.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn cholesky_unrolled<const N: usize>(c: &mut [[f64; N]; N]) -> bool {
    for j in 0..N {
        for k in 0..N {
            if k < j {
                let g = c[k][j];
                for i in 0..N {
                    if i >= j {
                        c[j][i] -= g * c[k][i];
                    }
                }
            }
        }
        let d = c[j][j];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        c[j][j] = d;
        for i in 0..N {
            if i > j {
                c[j][i] /= d;
            }
        }
    }
    true
}

/// x with L Lᵀ x = b, L the lower triangle of the columns `l` (the factor
/// of [`cholesky_unrolled`]), as nalgebra's `Cholesky::solve` (its dot
/// products of fewer than eight terms summed in order from zero).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn cholesky_solve_unrolled<const N: usize>(
    l: &[[f64; N]; N],
    mut x: [f64; N],
) -> [f64; N] {
    for i in 0..N {
        let c = x[i] / l[i][i];
        x[i] = c;
        for k in 0..N {
            if k > i {
                x[k] -= c * l[i][k];
            }
        }
    }
    for i in (0..N).rev() {
        let mut dot = 0.0;
        for k in 0..N {
            if k > i {
                dot += l[i][k] * x[k];
            }
        }
        x[i] = (x[i] - dot) / l[i][i];
    }
    x
}

/// `x.rem_euclid(2π)` (the same value), without its division for the
/// usual |x| < 2π (where the remainder is x itself).
#[inline]
fn wrap_2pi(x: f64) -> f64 {
    let period = 2.0 * PI;
    if x.abs() < period {
        if x < 0.0 {
            x + period
        } else {
            x
        }
    } else {
        x.rem_euclid(period)
    }
}

/// e^x kept for the last few arguments: a fit's weights over a step are
/// e^(−h/τ) for one of a few memories τ and a step h that a fixed-step
/// master repeats (one that counts time in ticks varies it in its last
/// bits between a few values), so each is computed once.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct ExpCache {
    x: [f64; 4],
    e: [f64; 4],
    next: usize,
}

impl ExpCache {
    pub(crate) fn new() -> Self {
        ExpCache {
            x: [0.0; 4],
            e: [1.0; 4],
            next: 0,
        }
    }

    #[inline]
    pub(crate) fn exp(&mut self, x: f64) -> f64 {
        self.eval(x, f64::exp)
    }

    /// f(x), kept as e^x is (one cache for one f; see [`Default`]).
    #[inline]
    pub(crate) fn eval(&mut self, x: f64, f: impl FnOnce(f64) -> f64) -> f64 {
        if let Some(k) = self.x.iter().position(|&c| c == x) {
            return self.e[k];
        }
        let e = f(x);
        self.x[self.next] = x;
        self.e[self.next] = e;
        self.next = (self.next + 1) % self.x.len();
        e
    }
}

/// An empty cache (no argument kept), for a function other than e^x.
impl Default for ExpCache {
    fn default() -> Self {
        ExpCache {
            x: [f64::NAN; 4],
            e: [0.0; 4],
            next: 0,
        }
    }
}

/// A x, each row summed over the columns in order: four rows at a time
/// (one AVX2 register) where N is a multiple of four.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn mat_vec<const N: usize>(a: &SMatrix<f64, N, N>, x: &SVector<f64, N>) -> SVector<f64, N> {
    let (a, x) = (columns(a), &x.data.0[0]);
    let mut y = [0.0; N];
    if N.is_multiple_of(4) {
        for c in 0..N / 4 {
            let r = 4 * c;
            let mut acc = [0.0; 4];
            for l in 0..4 {
                acc[l] = a[0][r + l] * x[0];
            }
            for j in 1..N {
                for l in 0..4 {
                    acc[l] += a[j][r + l] * x[j];
                }
            }
            y[r..r + 4].copy_from_slice(&acc);
        }
    } else {
        for i in 0..N {
            y[i] = a[0][i] * x[0];
        }
        for j in 1..N {
            for i in 0..N {
                y[i] += a[j][i] * x[j];
            }
        }
    }
    SVector::from_data(nalgebra::ArrayStorage([y]))
}

/// Squared disagreement of the two fits' masses, in units of their
/// combined variance, above which the coupling fit is taken to span a
/// change of the burn: one standard deviation (their variances are
/// conservative, see the tests; a larger bound lets the coupling fit carry
/// a change of the burn rate for seconds, a smaller one forgets on noise).
pub const CONSISTENT_CHI2: f64 = 1.0;

/// Squared disagreement beyond which the coupling fit's mass loses weight
/// in the combined mass (its variance widened by the excess): two standard
/// deviations.
pub const WEIGHT_CHI2: f64 = 4.0;

/// Information (relative to the largest) below which the coupling and mass
/// fits hold a direction at its last estimate ([`IvFit::holding_weak_directions`]):
/// singular values of A below 1e-4 of the largest. Scanned on the
/// noise-free 2-DOF firing at 1 ms with `resonance_drive` (where the fit's
/// own noise does not regularize): 1e-10 left a 0.016 % one-step spike of
/// the mass, 1e-6 held real changes of the burn (0.33 % with noise).
pub const HOLD_INFORMATION: f64 = 1e-8;

/// Memory of the rate fit relative to the mass fit's.
pub const RATE_MEMORY_RATIO: f64 = 5.0;

/// Memory of the curvature fit ([`rate::Curvature`]) relative to the mass
/// fit's: twice the rate memory, where the correction's scatter,
/// (18/7)·T·√(e₂·S/T_c⁵), is a third of the line's own √(e₁·S/T³) (at
/// T_c = T twice it; e₁, e₂ the window's noise energies, computed in
/// `tests/mode4.rs`), and its bias from M''' (−3.6·T_c·M''' in M̈) grows
/// only linearly with T_c.
pub const CURVATURE_MEMORY_RATIO: f64 = 10.0;

/// Memory of the coupling fit relative to the mass fit's.
pub const COUPLING_MEMORY_RATIO: f64 = 3.0;
/// Rate memories after a step of M during which `mass_rate` is
/// [`rate::ChunkRate`]'s: until the line's window holds 95 % of data
/// after it (`rate::LINE_SETTLED`).
pub const CHUNK_RATE_SPAN: f64 = rate::LINE_SETTLED;
/// The share of a step's change of rate the line still lacks below which
/// its correction ends (a thousandth of it).
pub const CHUNK_LAG_END: f64 = 1e-3;

/// Noise batches of the growing quadratic ([`rate::Curvature`]) relative
/// to the mass fit's memory: twice it, where the combined mass's error is
/// uncorrelated (its correlation time 0.13 s on the coupled stand,
/// printed by `tests/mode4.rs`). Its data start a coupling fit's memory after a
/// restart, when the fits have forgotten the knot's error.
pub const GROWING_BATCH_RATIO: f64 = 2.0;

/// The pitch's content at the drive tone, in units of its noise value,
/// below which the coupling terms are left out of the mass fit's known
/// side, and above which they are taken in full (see [`PitchExcitation`]).
pub const PITCH_SNR_OFF: f64 = 50.0;
pub const PITCH_SNR_FULL: f64 = 200.0;

/// Memory of [`PitchExcitation`] relative to the mass fit's.
pub const PITCH_MEMORY_RATIO: f64 = 18.0;

/// How far the pitch is excited at the drive tone, the one whose
/// instruments the mass fit uses: L[ψ] demodulated by the drive's
/// references over `PITCH_MEMORY_RATIO` memories of the mass fit (plain
/// exponential weight), |c|² with c = Σ λᵏ ζ L[ψ], against what noise
/// alone would give, E|c|² = Σ λ²ᵏ E|β|², β the same sums over half drive
/// cycles (as the fits' noise batches), E|β|² from the differences of
/// consecutive batches, |βₖ − βₖ₋₁|²/2 (the pitch's own tone content, the
/// same in consecutive batches, drops out). On a stand without pitch ψ is
/// the sensors' noise: the coupling fit's Kc, Cc are then fitted to noise
/// (instruments uncorrelated with their regressors; of the order of K·ℓ
/// on the 1-DOF stand) and their terms Kc·L[ψ] + … bring that noise, times
/// the estimate, into the mass fit's known side. Their gain rises from 0
/// at SNR = |c|²/E|c|² = `PITCH_SNR_OFF` to 1 at `PITCH_SNR_FULL`; where
/// the pitch is at its noise, leaving the terms out biases M by no more
/// than they would bring in. At the noise the SNR would be χ²₂/2 with
/// independent batches; consecutive ones correlate (the noise through L
/// has a correlation time of the order of a half cycle) and the
/// differences underestimate E|β|²: measured over the noise seeds 1-20
/// of the live firing, at most 20 on the 1-DOF stand, at least 2190 on
/// the 2-DOF one (`tests/mode4.rs` prints both). The memory is long
/// against the noise estimate's own scatter (with the coupling fit's
/// memory the 1-DOF SNR reached 40, the 2-DOF one fell to 170 at times).
/// Until the fits have data enough to be valid, while the SNR is still
/// building up on any stand, the terms are in.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct PitchExcitation {
    memory: f64,
    coherent: [f64; 2],
    batch: [f64; 2],
    last_batch: Option<[f64; 2]>,
    batch_phase: f64,
    noise: f64,
    exps: ExpCache,
}

impl PitchExcitation {
    fn new(memory: f64) -> Self {
        PitchExcitation {
            memory,
            coherent: [0.0; 2],
            batch: [0.0; 2],
            last_batch: None,
            batch_phase: 0.0,
            noise: 0.0,
            exps: ExpCache::new(),
        }
    }

    /// Takes L[ψ] after a step `h` with the drive's references and phase;
    /// returns the SNR.
    #[inline(always)]
    fn update(&mut self, h: f64, lp: f64, drive: &[f64], phase: f64) -> f64 {
        let lambda = self.exps.exp(-h / self.memory);
        self.noise *= lambda * lambda;
        for ((c, b), z) in self.coherent.iter_mut().zip(&mut self.batch).zip(drive) {
            *c = lambda * *c + z * lp;
            *b += z * lp;
        }
        if wrap_2pi(phase - self.batch_phase) > PI {
            if let Some(last) = self.last_batch {
                let d2: f64 = self
                    .batch
                    .iter()
                    .zip(&last)
                    .map(|(b, l)| (b - l).powi(2))
                    .sum();
                self.noise += 0.5 * d2;
            }
            self.last_batch = Some(self.batch);
            self.batch = [0.0; 2];
            self.batch_phase = phase;
        }
        if self.noise > 0.0 {
            self.coherent.iter().map(|c| c * c).sum::<f64>() / self.noise
        } else {
            0.0
        }
    }

    /// The gain of the coupling terms at the SNR `snr`.
    fn gain(snr: f64) -> f64 {
        ((snr - PITCH_SNR_OFF) / (PITCH_SNR_FULL - PITCH_SNR_OFF)).clamp(0.0, 1.0)
    }
}

/// The identification of M(t) (see the module documentation), in two
/// fits on the same filtered signals:
/// * the coupling fit, all eight unknowns [M, Ṁ, C, Ċ, Kc, K̇c, Cc, Ċc]
///   at both tones, with the longer memory (the coupling terms need the
///   probe tone, whose response is weaker);
/// * the mass fit, [M, Ṁ, C, Ċ] at the drive tone alone, with the
///   coupling terms of the coupling fit moved to the known side,
///   M s²L[Z] + … = L[F − K Z] − Kc L[ψ] − …, and the shorter memory.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MassEstimator {
    cfg: IdentificationConfig,
    /// The filter on Z, (τ−tₑ)Z, ψ, (τ−tₑ)ψ and the force.
    filters: SvFilterBank<5>,
    /// Epoch tₑ of the time-weighted channels.
    epoch: f64,
    /// Time of the last sample and the sample.
    t: f64,
    last: Sample,
    /// Parameter scales (θ = s ⊙ ϑ with ϑ of order 1).
    scale: [f64; NP],
    /// The coupling fit (all unknowns, both tones, the longer memory) and
    /// the mass fit (the drive tone, the shorter memory).
    coupling: IvFit<NP>,
    mass: IvFit<4>,
    /// The rate of the combined mass.
    rate: RateFit,
    /// The rate's line has started at a valid mass.
    rate_started: bool,
    /// The last disagreement of the mass and coupling fits' masses.
    chi2: f64,
    /// Largest |s²L[Z]| and |L[F − K Z]| seen (zero: not excited).
    excitation: [f64; 2],
    started: f64,
    /// Time the filters need to forget their start (ten time constants of
    /// the high-pass).
    settle_time: f64,
    /// Steps of M (a chunk): detected and re-fitted.
    change: change_point::StepDetector,
    /// The knot of M(t) at ignition: detected and re-fitted.
    knot: rate::Knot,
    /// `mass_rate` from the knot at ignition on.
    rate_eq: rate::EquationRate,
    /// The curvature of the combined mass: the rate's lag of it.
    curvature: rate::Curvature,
    /// The rate after a step of M.
    chunk_rate: rate::ChunkRate,
    /// The pitch's excitation at the drive tone and its last SNR.
    pitch: PitchExcitation,
    pitch_snr: f64,
}

impl MassEstimator {
    pub fn new(cfg: IdentificationConfig, t0: f64, first: Sample) -> Self {
        let wh = 0.5 * cfg.w_min;
        let wc = cfg.probe_ratio.max(1.0) * cfg.w_max;
        let filters = SvFilterBank::new(wh, wc);
        let m0 = cfg.k / (cfg.w_start * cfg.w_start);
        let c0 = (cfg.k * m0).sqrt() * 0.02;
        let l = 0.5 * (cfg.l_front + cfg.l_rear).max(1e-9);
        let rate = 1.0 / cfg.memory;
        let scale = [
            m0,
            m0 * rate,
            c0,
            c0 * rate,
            cfg.k * l,
            cfg.k * l * rate,
            c0 * l,
            c0 * l * rate,
        ];
        let mut prior = Vec6::zeros();
        prior[I_M] = 1.0;
        let long = cfg.memory * COUPLING_MEMORY_RATIO;
        let coupling = IvFit::new(long, &[rate; 4], prior)
            .holding_weak_directions(HOLD_INFORMATION)
            .solving(COUPLING_SOLVE_EVERY, COUPLING_ITERATION_LIMIT);
        let m_prior = SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0);
        let mass = IvFit::new(cfg.memory, &[rate; 2], m_prior)
            .holding_weak_directions(HOLD_INFORMATION)
            .solving(MASS_SOLVE_EVERY, MASS_ITERATION_LIMIT);
        let rate_fit = RateFit::new(cfg.memory * RATE_MEMORY_RATIO, cfg.memory, m0)
            .learning_scatter_while_unchanged();
        let mut e = MassEstimator {
            cfg,
            filters,
            epoch: t0,
            t: t0,
            last: first,
            scale,
            coupling,
            mass,
            rate: rate_fit,
            rate_started: false,
            chi2: 0.0,
            excitation: [0.0; 2],
            started: t0,
            settle_time: 10.0 / wh,
            change: change_point::StepDetector::new(cfg.memory),
            knot: rate::Knot::new(cfg.memory, scale),
            rate_eq: rate::EquationRate::new(cfg.memory, cfg.memory * RATE_MEMORY_RATIO, m0, wc),
            curvature: rate::Curvature::new(
                cfg.memory * CURVATURE_MEMORY_RATIO,
                cfg.memory * COUPLING_MEMORY_RATIO,
                cfg.memory * GROWING_BATCH_RATIO,
            ),
            chunk_rate: rate::ChunkRate::new(cfg.memory, m0),
            pitch: PitchExcitation::new(cfg.memory * PITCH_MEMORY_RATIO),
            pitch_snr: 0.0,
        };
        e.settle(first);
        e
    }

    /// Starts the filters at rest on the first sample's values (their
    /// high-pass then starts from that offset, not from a jump to it).
    fn settle(&mut self, s: Sample) {
        self.filters.settle(CH_Z, s.z);
        self.filters.settle(CH_PITCH, s.pitch);
        self.filters.settle(CH_FORCE, s.force_smooth + s.force_held);
    }

    /// Takes the sample at `t + h` (the inputs of a step from t to t+h)
    /// and returns the estimate at t + h.
    pub fn update(&mut self, h: f64, s: Sample) -> Estimate {
        let phase = s.reference[0].atan2(s.reference[1]);
        self.update_at_phase(h, s, phase)
    }

    /// [`MassEstimator::update`] with the drive phase `phase` =
    /// atan2(reference[0], reference[1]) given (the front end's force
    /// phase, wrapped).
    #[inline(always)]
    pub fn update_at_phase(&mut self, h: f64, s: Sample, phase: f64) -> Estimate {
        self.update_at_phase_on::<false>(h, s, phase)
    }

    /// [`MassEstimator::update_at_phase`] for a caller that knows the CPU
    /// has AVX2 (`AVX2`: the fits and filters take their AVX2 builds
    /// without checking; else they check).
    #[inline(always)]
    fn update_at_phase_on<const AVX2: bool>(&mut self, h: f64, s: Sample, phase: f64) -> Estimate {
        let t0 = self.t;
        let t1 = t0 + h;
        let p = self.last;
        let (a0, a1) = (t0 - self.epoch, t1 - self.epoch);
        // The held part of the force is constant over the step.
        self.filters.step_on::<AVX2>(
            &[
                p.z,
                a0 * p.z,
                p.pitch,
                a0 * p.pitch,
                p.force_smooth + s.force_held,
            ],
            &[
                s.z,
                a1 * s.z,
                s.pitch,
                a1 * s.pitch,
                s.force_smooth + s.force_held,
            ],
            h,
        );
        self.t = t1;
        self.last = s;
        // Move the epoch of the time-weighted channels up now and then
        // (exact: the filters are linear).
        if a1 > 1.0 {
            self.move_epoch(t1, a1);
        }
        let dt = t1 - self.epoch;
        let phi_si = regressors(&self.filters, dt);
        let lz = self.filters.outputs(CH_Z)[0];
        let lf = self.filters.outputs(CH_FORCE)[0];
        // The fits take y with the free response a re-fitted step of M
        // leaves (the detector the measured y).
        let y_measured = lf - self.cfg.k * lz;
        let y = y_measured + self.change.tail(&self.filters, self.scale[I_M]);
        let phi = Vec6::from_fn(|i, _| phi_si[i] * self.scale[i]);
        self.pitch_snr = self.pitch.update(
            h,
            self.filters.outputs(CH_PITCH)[0],
            &s.reference[..2],
            phase,
        );
        // The coupling terms in until the fits have data enough (see
        // `valid`), while the gate's SNR builds up on any stand.
        let coupling_gain = if self.data_enough() {
            PitchExcitation::gain(self.pitch_snr)
        } else {
            1.0
        };
        // Excited: the heave and the force (less the spring) have moved.
        self.excitation[0] = self.excitation[0].max(phi[I_M].abs());
        self.excitation[1] = self.excitation[1].max(y.abs());
        if self.t - self.started < self.settle_time {
            // The filters' start-up transient (from rest at the first
            // sample's values) does not satisfy the equation: no fit yet.
            return Estimate {
                mass: self.cfg.k / (self.cfg.w_start * self.cfg.w_start),
                ..Default::default()
            };
        }
        // While the coupling fit disagrees with the mass fit it spans a
        // change of the burn (ignition, a chunk): it forgets with the mass
        // fit's memory until they agree again.
        let forget = if self.chi2 > CONSISTENT_CHI2 {
            self.cfg.memory
        } else {
            self.cfg.memory * COUPLING_MEMORY_RATIO
        };
        self.coupling
            .absorb_forgetting_on::<AVX2>(h, &phi, y, &s.reference, phase, forget);
        let (th, var_long) = self.coupling.estimate();
        let th = *th;
        let coupling_force = coupling_gain * (4..NP).map(|i| phi[i] * th[i]).sum::<f64>();
        let phi_m = SVector::<f64, 4>::from_fn(|i, _| phi[i]);
        let y_m = y - coupling_force;
        let drive = &s.reference[..2];
        let memory = self.mass.memory;
        self.mass
            .absorb_forgetting_on::<AVX2>(h, &phi_m, y_m, drive, phase, memory);
        self.rate_eq
            .absorb(t1, h, &phi, y, coupling_gain, &s.reference);
        let keep = coupling_gain == 0.0;
        self.chunk_rate
            .absorb(t1, h, &phi_m, y_m, drive, &mut self.rate_eq, keep);
        let (f, z) = (&self.filters, s.z);
        self.knot.record(
            t1,
            h,
            &phi,
            y,
            y_m,
            coupling_gain,
            &s.reference,
            phase,
            forget,
            f,
            dt,
            z,
        );
        let armed = self.rate_started;
        let ch = &mut self.change;
        let (f, sm) = (&self.filters, self.scale[I_M]);
        let th = match ch.observe(
            t1,
            h,
            &phi,
            y_measured,
            &s.reference,
            forget,
            s.z,
            f,
            sm,
            armed,
        ) {
            Some(corr) => self.refit_step(&corr, coupling_gain),
            None => th,
        };
        let m_fit = self.mass.estimate().0[I_M] * self.scale[I_M];
        let th = match self
            .knot
            .observe(t1, h, m_fit, self.rate_started, &self.rate)
        {
            Some(age) => self.refit_knot(age),
            None => th,
        };
        // M from both fits, weighted by their own variances, the coupling
        // fit's widened by its excess disagreement with the mass fit.
        let (&tm, var_mass) = self.mass.estimate();
        let (m_s, v_s) = (tm[0], var_mass.max(1e-300));
        let (m_l, v_l) = (th[I_M], var_long.max(1e-300));
        self.chi2 = (m_s - m_l).powi(2) / (v_s + v_l);
        let (w_s, w_l) = (1.0 / v_s, 1.0 / (v_l * (self.chi2 / WEIGHT_CHI2).max(1.0)));
        let m = (w_s * m_s + w_l * m_l) / (w_s + w_l);
        let mass = m * self.scale[I_M];
        let mass_std = (1.0 / (w_s + w_l)).sqrt() * self.scale[I_M];
        let valid = self.valid(mass, mass_std);
        // The rate from a line through the combined mass over the rate
        // memory (the fits' own rates are noisier by their short memories).
        if !self.rate_started && valid {
            self.start_rate(mass);
        }
        // From the knot on, the equation fit's rate until the line,
        // restarted there, has settled (see `rate.rs`).
        let restarts = self.rate.restarts;
        let line_rate = self.rate.update(h, mass, phase);
        if self.rate.restarts != restarts {
            self.curvature.restart();
        }
        let rate_memory = self.cfg.memory * RATE_MEMORY_RATIO;
        let lagging = if self.knot.time().is_some() && !self.rate.settled() {
            self.rate_eq.rate().unwrap_or(line_rate)
        } else {
            line_rate
        };
        // Both take the rate constant over the rate memory: the lag of the
        // curvature added back, before that the growing quadratic's rate
        // (see [`rate::Curvature`]).
        let mass_rate = if self.rate_started {
            self.curvature.update(h, mass);
            self.curvature.mass_rate(lagging, rate_memory)
        } else {
            lagging
        };
        // After a step of M (where `rate::ChunkRate` has a fit): its rate
        // once it resolves the change of rate Δ̂, then the line's with its
        // lag of Δ̂ added back (the line's share of a hinge,
        // `rate::hinge_slope_response`), until the line holds all but
        // `CHUNK_LAG_END` of it; the line's while Δ̂ is not resolved, and
        // after the span without it.
        let chunk = self.chunk_rate.rate();
        if chunk.is_none()
            && self
                .chunk_rate
                .since()
                .is_some_and(|since| since >= CHUNK_RATE_SPAN * rate_memory)
        {
            self.chunk_rate.forget();
        }
        let mass_rate = match chunk {
            Some((rate, _, since)) if since < CHUNK_RATE_SPAN * rate_memory => rate,
            Some((_, delta, since)) => {
                let lag = 1.0 - rate::hinge_slope_response(rate_memory, since);
                if lag < CHUNK_LAG_END {
                    self.chunk_rate.forget();
                }
                mass_rate + lag * delta
            }
            None => mass_rate,
        };
        let mut theta: [f64; NP] = std::array::from_fn(|i| th[i] * self.scale[i]);
        theta[I_M] = mass;
        theta[I_MDOT] = mass_rate;
        theta[2] = tm[2] * self.scale[2];
        theta[3] = tm[3] * self.scale[3];
        let model: [f64; NP] = std::array::from_fn(|i| match i {
            I_M => m,
            I_MDOT => mass_rate / self.scale[I_MDOT],
            2 | 3 => tm[i],
            _ => th[i],
        });
        self.change.push_model(t1, model);
        Estimate {
            mass,
            mass_rate,
            mass_std,
            theta,
            valid,
            knot: self.knot.time(),
            pitch_snr: self.pitch_snr,
        }
    }
}

/// The rare events of [`MassEstimator::update_at_phase`], out of line (and
/// out of the hot path's code).
impl MassEstimator {
    /// Moves the epoch of the time-weighted channels up to `t1`, `a1`
    /// after it (exact: the filters are linear).
    #[cold]
    #[inline(never)]
    fn move_epoch(&mut self, t1: f64, a1: f64) {
        self.filters.subtract_scaled(CH_TZ, CH_Z, a1);
        self.filters.subtract_scaled(CH_TPITCH, CH_PITCH, a1);
        self.epoch = t1;
    }

    /// The re-fits at a step of M the detector found (`corr`) and the
    /// rates' response to it; returns the coupling fit's estimate after
    /// them.
    #[cold]
    #[inline(never)]
    fn refit_step(&mut self, corr: &change_point::Correction, coupling_gain: f64) -> Vec6 {
        let (c, m, r) = (&mut self.coupling, &mut self.mass, &mut self.rate);
        change_point::refit(&self.change, corr, c, m, r, self.scale[I_M]);
        self.rate_eq.step(corr.total);
        // The rate after the step from the mass equation where it has no
        // coupling terms (see `rate::ChunkRate`).
        if coupling_gain == 0.0 {
            self.chunk_rate
                .step(corr.t_first, &corr.y, corr.total, corr.t_end);
        } else {
            self.chunk_rate.forget();
        }
        self.curvature.step(corr.total * self.scale[I_M]);
        *self.coupling.estimate().0
    }

    /// The re-fits at the knot of M(t) found `age` ago; returns the
    /// coupling fit's estimate after them.
    #[cold]
    #[inline(never)]
    fn refit_knot(&mut self, age: f64) -> Vec6 {
        let (c, m, r) = (&mut self.coupling, &mut self.mass, &mut self.rate);
        let e = &mut self.rate_eq;
        if self.knot.refit(age, c, m, r, e, self.cfg.memory) {
            self.curvature.restart();
        }
        *self.coupling.estimate().0
    }

    /// Starts the rate's line at the first valid mass `mass` (the fits' own
    /// convergence before it is not scatter of the mass).
    #[cold]
    #[inline(never)]
    fn start_rate(&mut self, mass: f64) {
        self.rate = RateFit::new(self.cfg.memory * RATE_MEMORY_RATIO, self.cfg.memory, mass)
            .learning_scatter_while_unchanged();
        self.rate_started = true;
        self.curvature.restart();
    }
}

impl MassEstimator {
    /// Two memories of the coupling fit since the start.
    fn data_enough(&self) -> bool {
        self.t - self.started > 2.0 * self.cfg.memory * COUPLING_MEMORY_RATIO
    }

    /// The fit has data enough, has been excited (the heave and the force
    /// less the spring have moved) and the mass's relative uncertainty is
    /// small.
    fn valid(&self, mass: f64, mass_std: f64) -> bool {
        let excited = self.excitation.iter().all(|&x| x > 0.0);
        self.data_enough()
            && excited
            // Finite and positive (two comparisons: false for NaN).
            && mass > 0.0
            && mass < f64::INFINITY
            && mass_std > 0.0
            && mass_std < VALID_STD * mass
    }
}

/// The probe: a second tone at `ratio` times the drive frequency with an
/// amplitude `level` times the measured drive-force amplitude (followed
/// over `PROBE_SCALE_CYCLES` once the probe is sent), and the
/// split of the measured force into its smooth (drive) part and the part
/// the master held over the last step (the probe): the drive part is fitted
/// as a·sinθ + b·cosθ, together with the probe tone, by exponentially
/// weighted least squares over `PROBE_FIT_CYCLES` drive cycles. The probe
/// stays off until that fit has seen `PROBE_START_CYCLES` drive cycles.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Probe {
    pub ratio: f64,
    pub level: f64,
    /// sin, cos of the probe's phase: turned by each step's advance, kept
    /// at unit length.
    sin_cos: (f64, f64),
    /// Probe frequency of the last step, rad/s.
    omega: f64,
    info: SMatrix<f64, 4, 4>,
    rhs: SVector<f64, 4>,
    coef: SVector<f64, 4>,
    amplitude: f64,
    /// The probe's scale: `amplitude` while no probe is sent, then it
    /// low-passed over `PROBE_SCALE_CYCLES` drive cycles.
    scale: f64,
    /// Drive cycles the fit has seen.
    cycles: f64,
}

const PROBE_FIT_CYCLES: f64 = 4.0;

/// Drive cycles of the fit before the probe is sent: two of its memories.
/// On fewer, the split of the force between the drive tone and the probe
/// tone (1.07 times its frequency) is barely determined, part of the probe
/// is taken for the drive, and the probe, scaled by that amplitude, feeds
/// back on itself and grows without bound (measured: 1e34 N within 2 s
/// with the loop closed from the start).
const PROBE_START_CYCLES: f64 = 2.0 * PROBE_FIT_CYCLES;

/// Drive cycles over which the probe's scale follows the fitted drive
/// amplitude once the probe is sent. A change of the probe's amplitude is
/// not a tone of the fit's basis: part of it is taken for the drive, and
/// the probe scaled by that amplitude feeds back on itself, with a gain
/// that grows with `level` and as the tones close (the split's memory
/// holds fewer beats); scaled by the amplitude itself the probe ran away
/// (to a non-finite force) at level 4 at ratios 0.97-1.05 and at level 10
/// at 0.8-1.1 (the split alone), and on 22 of the 48 designs of
/// `tests/mode4.rs`'s probe scan in closed loop. Of 10, 20, 50 and 100
/// cycles, 50 is the shortest with the loop stable over the whole range
/// (level 10, ratios 0.5-2, 11-50 Hz: `tests/probe_start.rs`; 20 ran away
/// at 0.97 and 1.03); the drive's own slow changes (the eccentric's ω²
/// over a burn) are still followed.
const PROBE_SCALE_CYCLES: f64 = 50.0;

impl Probe {
    pub fn new(ratio: f64, level: f64) -> Self {
        Probe {
            ratio,
            level,
            sin_cos: (0.0, 1.0),
            omega: 0.0,
            info: SMatrix::zeros(),
            rhs: SVector::zeros(),
            coef: SVector::zeros(),
            amplitude: 0.0,
            scale: 0.0,
            cycles: 0.0,
        }
    }

    /// Splits the measured `force` at drive phase θ (sin, cos given) into
    /// (smooth, held) and updates the fit. `w` is the drive frequency.
    #[inline(always)]
    pub fn split(&mut self, force: f64, sin: f64, cos: f64, w: f64, h: f64) -> (f64, f64) {
        let (ps, pc) = self.sin_cos;
        let basis = SVector::<f64, 4>::new(sin, cos, ps, pc);
        let lambda = exp_neg(h * w.max(1e-9) / (2.0 * PI * PROBE_FIT_CYCLES));
        self.info = self.info * lambda + basis * basis.transpose();
        self.rhs = self.rhs * lambda + basis * force;
        let ridge = 1e-12 * self.info.diagonal().max().max(f64::MIN_POSITIVE);
        let mut m = self.info;
        for i in 0..4 {
            m[(i, i)] += ridge;
        }
        if cholesky(&mut m) {
            self.coef = cholesky_solve(&m, self.rhs);
        }
        // √(a² + b²) (not `hypot`, which guards against an overflow and
        // underflow of the squares that forces and displacements do not
        // reach, at a few times the cost).
        self.amplitude = (self.coef[0] * self.coef[0] + self.coef[1] * self.coef[1]).sqrt();
        self.cycles += h * w.max(0.0) / (2.0 * PI);
        let smooth = self.coef[0] * sin + self.coef[1] * cos;
        // The estimator interpolates the sampled displacements linearly,
        // which scales a tone at ω by G = sinc²(ωh/2) (the triangle
        // kernel's gain) and the smooth force alike; the held part is fed
        // as held, exactly, so it is scaled by the same G at the probe
        // frequency to keep both sides of the equation consistent.
        let x = 0.5 * self.omega * h;
        let g = if x.abs() < 1e-4 {
            1.0 - x * x / 3.0
        } else {
            (x.sin() / x).powi(2)
        };
        (smooth, (force - smooth) * g)
    }

    /// Advances the probe phase over a step at drive frequency `w` and
    /// returns the probe force to hold over the next step (0 when off or
    /// before the fit has seen `PROBE_START_CYCLES` drive cycles): `level`
    /// times the scale (see `PROBE_SCALE_CYCLES`).
    #[inline(always)]
    pub fn next(&mut self, w: f64, h: f64, on: bool) -> f64 {
        self.omega = self.ratio * w;
        let (sd, cd) = sin_cos_small(self.omega * h);
        let (s, c) = self.sin_cos;
        let (s, c) = (s * cd + c * sd, c * cd - s * sd);
        let r = (s * s + c * c).sqrt();
        self.sin_cos = (s / r, c / r);
        let sending = on && self.cycles >= PROBE_START_CYCLES;
        if sending && self.scale > 0.0 {
            let weight = one_minus_exp_neg(h * w.max(0.0) / (2.0 * PI * PROBE_SCALE_CYCLES));
            self.scale += (self.amplitude - self.scale) * weight;
        } else {
            self.scale = self.amplitude;
        }
        if sending {
            self.level * self.scale * self.sin_cos.0
        } else {
            0.0
        }
    }

    /// sin, cos of the probe phase.
    pub fn reference(&self) -> (f64, f64) {
        self.sin_cos
    }

    /// The measured drive-force amplitude, N.
    pub fn drive_amplitude(&self) -> f64 {
        self.amplitude
    }
}

/// Mode-4 settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentificationParams {
    /// The estimator's settings (with the probe's frequency ratio).
    pub estimator: IdentificationConfig,
    /// Probe amplitude over the measured drive-force amplitude.
    pub probe_level: f64,
    /// Drive at √(K/M̂) once the estimate is valid (else mode 3's lock).
    pub resonance_drive: bool,
}

/// Time after the start within which mode 4 must have seen its inputs
/// z_front, z_rear and force move, s (longer than any stand's start).
pub const INPUTS_DEADLINE: f64 = 2.0;

/// Mode 4: the drive as mode 3 (the heave resonance, where the response
/// is largest), the probe tone out through `probe_force`, and the mass
/// from [`MassEstimator`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IdentificationLoop {
    p: IdentificationParams,
    tracking: TrackingLoop,
    probe: Probe,
    /// The probe removed from the displacement the lock sees.
    rejection: ProbeRejection,
    estimator: Option<MassEstimator>,
    estimate: Estimate,
    probe_force: f64,
    /// Start time, the time now, and whether each of z_front, z_rear and
    /// force has left its start value.
    t0: f64,
    t: f64,
    moved: [bool; 3],
    start: [f64; 3],
    /// The drive at the estimate's resonance √(K/M̂) while the estimate
    /// has been valid for [`DRIVE_VALID_TIME`] (`None`: mode 3's
    /// tracking), how long it has been valid, the last command [rad/s].
    resonance_drive: Option<f64>,
    valid_for: f64,
    w_cmd: f64,
    /// Mean drive-tone amplitude in z_sensor over [`AMPLITUDE_MEMORY`] [m].
    amplitude_mean: f64,
    /// What the lock detector is given, rad: on the resonance drive the
    /// phase error of the identified translational resonator at the drive,
    /// else the detector's.
    lock_error: f64,
    /// −expm1(−h/[`AMPLITUDE_MEMORY`]) for the last few steps h.
    #[serde(skip)]
    amplitude_weight: ExpCache,
}

/// Mode 4 with a probe runs mode 3's lock with its time scale stretched by
/// this factor (kp/2, ti and tii ×2: the same loop shape in twice the
/// drive cycles), so that its crossover (≈ kp, 0.12 ω_start by default)
/// lies below the beat of the probe with the drive (|ratio − 1|·ω, 0.07 ω
/// at the default ratio), where what is left of the probe after
/// [`ProbeRejection`] would otherwise swing the drive. Of 1, 2, 3 on the
/// 2-DOF live firing: 1 hunts between the coupled modes, 3 lags the lock
/// point's move at the crossing of the modes (`tests/mode4.rs`).
pub const LOCK_STRETCH: f64 = 2.0;

/// Memory of the mean drive-tone amplitude in z_sensor, s (about the
/// resonator's ring time 1/(ζω), 2.4 s at the live fn). With a probe, the
/// lock's phase error is weighted by the amplitude over that mean (at most
/// 1), the gain of a multiplying phase detector: near the heave's
/// antiresonance, where the coupled modes cross, the drive tone fades and
/// its phase, measured against the probe's residual and the noise, is
/// meaningless; the loop then coasts on its integrators (the burn's ramp)
/// instead of thrashing. Of 3, 5, 7 and 10 s over 200 noise seeds, 3 s
/// gave the smallest worst mass error (10 s: the thrash returns).
pub const AMPLITUDE_MEMORY: f64 = 3.0;

/// Time the estimate must have been valid before the drive leaves mode 3's
/// lock for the estimate's resonance, s.
pub const DRIVE_VALID_TIME: f64 = 0.5;
/// Time constant of the drive's approach to √(K/M̂), s.
pub const DRIVE_TIME_CONSTANT: f64 = 0.3;
/// Largest rate of the drive frequency, relative per second.
pub const DRIVE_MAX_RATE: f64 = 0.02;

impl IdentificationLoop {
    pub fn new(p: IdentificationParams, tracking: TrackingLoop) -> Self {
        IdentificationLoop {
            probe: Probe::new(p.estimator.probe_ratio, p.probe_level),
            rejection: ProbeRejection::new(p.estimator.probe_ratio),
            p,
            tracking,
            estimator: None,
            estimate: Estimate::default(),
            probe_force: 0.0,
            t0: 0.0,
            t: 0.0,
            moved: [false; 3],
            start: [0.0; 3],
            resonance_drive: None,
            valid_for: 0.0,
            w_cmd: 0.0,
            amplitude_mean: 0.0,
            lock_error: 0.0,
            amplitude_weight: ExpCache::default(),
        }
    }

    #[inline(always)]
    fn sample(&mut self, u: &Inputs, h: f64) -> Sample {
        let cfg = &self.p.estimator;
        let (z, pitch) = heave_pitch(u.z_front, u.z_rear, cfg.l_front, cfg.l_rear);
        let (smooth, held) = if h > 0.0 {
            self.probe
                .split(u.force, u.force_sin, u.force_cos, u.drive_speed, h)
        } else {
            (u.force, 0.0)
        };
        let (ps, pc) = self.probe.reference();
        Sample {
            z,
            pitch,
            force_smooth: smooth,
            force_held: held,
            reference: [u.force_sin, u.force_cos, ps, pc],
        }
    }

    /// At the inputs `u` of the start `t0`, loop open.
    pub fn initialize(&mut self, u: &Inputs, t0: f64) -> DriveCommand {
        self.t0 = t0;
        self.amplitude_mean = 0.0;
        self.t = t0;
        self.start = [u.z_front, u.z_rear, u.force];
        let first = self.sample(u, 0.0);
        self.estimator = Some(MassEstimator::new(self.p.estimator, t0, first));
        let cfg = &self.p.estimator;
        self.estimate = Estimate {
            mass: cfg.k / (cfg.w_start * cfg.w_start),
            ..Default::default()
        };
        self.resonance_drive = None;
        self.valid_for = 0.0;
        let cmd = self.tracking.initialize(u.drive_speed);
        self.w_cmd = cmd.w_cmd;
        cmd
    }

    /// One communication step of length `h`, inputs `u` at its end.
    #[inline(always)]
    pub fn step(&mut self, fe: &FrontEndOutput, u: &Inputs, enabled: bool, h: f64) -> DriveCommand {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.step_avx2(fe, u, enabled, h) };
        }
        self.step_in::<false>(fe, u, enabled, h)
    }

    /// [`IdentificationLoop::step`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(
        &mut self,
        fe: &FrontEndOutput,
        u: &Inputs,
        enabled: bool,
        h: f64,
    ) -> DriveCommand {
        self.step_in::<true>(fe, u, enabled, h)
    }

    /// The body of [`IdentificationLoop::step`], inlined into the
    /// instruction set's version (`AVX2`: that of AVX2, whose estimator
    /// then takes the AVX2 builds of its parts without checking).
    #[inline(always)]
    fn step_in<const AVX2: bool>(
        &mut self,
        fe: &FrontEndOutput,
        u: &Inputs,
        enabled: bool,
        h: f64,
    ) -> DriveCommand {
        self.t += h;
        for (k, x) in [u.z_front, u.z_rear, u.force].into_iter().enumerate() {
            self.moved[k] |= x != self.start[k];
        }
        let s = self.sample(u, h);
        if let Some(e) = &mut self.estimator {
            // The front end's phase of the same references.
            self.estimate = e.update_at_phase_on::<AVX2>(h, s, fe.force_phase);
        }
        self.valid_for = if enabled && self.estimate.valid {
            self.valid_for + h
        } else {
            0.0
        };
        let cmd = if self.p.resonance_drive && self.valid_for >= DRIVE_VALID_TIME {
            let cfg = &self.p.estimator;
            let target = (cfg.k / self.estimate.mass).sqrt();
            let w = self.resonance_drive.unwrap_or(self.w_cmd);
            let step = (target - w) * -(-h / DRIVE_TIME_CONSTANT).exp_m1();
            let limit = DRIVE_MAX_RATE * w * h;
            let w = w + step.clamp(-limit, limit);
            self.resonance_drive = Some(w);
            let cmd = self.tracking.step_commanded(fe, u.drive_speed, w, h);
            // 90° − the lag of K − ω²M + iωC at the measured drive.
            let (m, c, wm) = (self.estimate.mass, self.estimate.theta[2], cmd.w_meas);
            self.lock_error = FRAC_PI_2 - (wm * c).atan2(cfg.k - wm * wm * m);
            cmd
        } else {
            self.resonance_drive = None;
            let cmd = if self.p.probe_level > 0.0 {
                // The lock's gain follows the drive tone's amplitude in
                // z_sensor against its mean over AMPLITUDE_MEMORY (see
                // there); the reported phase error is the detector's.
                let a = self.rejection.drive_amplitude();
                self.amplitude_mean = if self.amplitude_mean > 0.0 {
                    let weight = self
                        .amplitude_weight
                        .eval(h, |h| -(-h / AMPLITUDE_MEMORY).exp_m1());
                    self.amplitude_mean + (a - self.amplitude_mean) * weight
                } else {
                    a
                };
                let weight = if self.amplitude_mean > 0.0 {
                    (a / self.amplitude_mean).min(1.0)
                } else {
                    1.0
                };
                let weighted = FrontEndOutput {
                    phase_error: fe.phase_error.map(|e| e * weight),
                    ..*fe
                };
                let mut cmd = self.tracking.step(&weighted, u.drive_speed, enabled, h);
                cmd.phase_error = fe
                    .phase_error
                    .map_or(0.0, |e| e.clamp(-FRAC_PI_2, FRAC_PI_2));
                cmd
            } else {
                self.tracking.step(fe, u.drive_speed, enabled, h)
            };
            self.lock_error = cmd.phase_error;
            cmd
        };
        self.w_cmd = cmd.w_cmd;
        self.probe_force = self.probe.next(u.drive_speed, h, enabled);
        cmd
    }

    /// z_sensor at the end of a step of length `h` without the probe's
    /// response, for mode 3's detector (see [`ProbeRejection`]).
    #[inline(always)]
    pub fn lock_signal(&mut self, u: &Inputs, h: f64) -> f64 {
        if h > 0.0 && self.p.probe_level > 0.0 {
            self.rejection.reject(
                u.z_sensor,
                (u.force_sin, u.force_cos),
                self.probe.reference(),
                u.drive_speed,
                h,
            )
        } else {
            u.z_sensor
        }
    }

    /// The phase error the lock detector takes, rad: the drive's at the
    /// identified resonance (on the resonance drive, where the detector's
    /// phase error of z_sensor is not the drive's aim), else mode 3's.
    pub fn lock_error(&self) -> f64 {
        self.lock_error
    }

    /// The mass estimate of the last step.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// The probe force to hold over the next step [N].
    pub fn probe_force(&self) -> f64 {
        self.probe_force
    }

    /// A message when the inputs mode 4 needs have not moved by
    /// [`INPUTS_DEADLINE`] (not connected).
    #[inline]
    pub fn fault(&self) -> Option<String> {
        if self.t - self.t0 < INPUTS_DEADLINE || self.moved.iter().all(|&m| m) {
            return None;
        }
        Some(self.fault_message())
    }

    /// The message of [`IdentificationLoop::fault`] (out of line: the check
    /// before it runs at every step).
    #[cold]
    fn fault_message(&self) -> String {
        let missing: Vec<&str> = ["z_front", "z_rear", "force"]
            .into_iter()
            .zip(self.moved)
            .filter_map(|(name, moved)| (!moved).then_some(name))
            .collect();
        format!(
            "mode 4 needs {}: unchanged for {INPUTS_DEADLINE} s since the start (not connected?); \
             connect the stand's front and rear displacement sensors and measured drive force",
            missing.join(", ")
        )
    }
}

/// Uniform deviates in [0, 1) from a xorshift64 generator seeded with
/// `state`: the tests' reproducible data.
#[cfg(test)]
pub(crate) fn xorshift(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unrolled Cholesky factor and solve give nalgebra's numbers bit
    /// for bit (5×5 information matrices of sums of outer products of
    /// mixed magnitudes, from a fixed generator, with a ridge as the
    /// probe canceller's), and fail where nalgebra does (a negative pivot).
    #[test]
    fn unrolled_cholesky_gives_nalgebras_bits() {
        let mut uniform = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut next = || uniform() * 2.0 - 1.0;
        for case in 0..200 {
            let mut m = SMatrix::<f64, 5, 5>::zeros();
            for _ in 0..(1 + case % 9) {
                let v = SVector::<f64, 5>::from_fn(|i, _| next() * 10f64.powi(i as i32 - 2));
                m += v * v.transpose();
            }
            let ridge = 1e-12 * m.diagonal().max();
            m += SMatrix::<f64, 5, 5>::identity() * ridge;
            let b = SVector::<f64, 5>::from_fn(|_, _| next());
            let reference = m.cholesky().map(|ch| ch.solve(&b));
            let mut l = m.data.0;
            let ours = cholesky_unrolled(&mut l).then(|| cholesky_solve_unrolled(&l, b.data.0[0]));
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            match (reference, ours) {
                (Some(r), Some(o)) => assert_eq!(bits(r.as_slice()), bits(&o), "case {case}"),
                (r, o) => assert_eq!(r.is_some(), o.is_some(), "case {case}"),
            }
        }
        let mut indefinite = SMatrix::<f64, 5, 5>::identity();
        indefinite[(3, 3)] = -1.0;
        assert!(indefinite.cholesky().is_none());
        assert!(!cholesky_unrolled(&mut indefinite.data.0));
    }

    /// The AVX2 build of [`IvFit::absorb_forgetting`] gives the baseline's
    /// numbers bit for bit, for the eight unknowns of the coupling fit, the
    /// four of the mass fit and the two of the rate fits (on a CPU without
    /// AVX2 there is nothing to compare: both calls take the baseline).
    #[test]
    fn absorb_gives_the_same_bits_with_and_without_avx2() {
        fn compare<const N: usize>() {
            let prior = SVector::<f64, N>::from_fn(|i, _| if i == 0 { 1.0 } else { 0.0 });
            let mut fast = IvFit::new(0.3, &[3.3; 4][..N / 2], prior).holding_weak_directions(1e-8);
            let mut plain = fast.clone();
            for k in 0..3000 {
                let t = k as f64 * 1e-3;
                let (w, p) = (70.0 * t, 75.0 * t);
                let phi = SVector::<f64, N>::from_fn(|i, _| {
                    let x = i as f64;
                    (w * (1.0 + 0.1 * x)).sin() + 0.3 * (p + x).cos()
                });
                let y = 2.0 * w.sin() + 0.5 * p.cos() + 1e-3 * (1e3 * t).sin();
                let base = [w.sin(), w.cos(), p.sin(), p.cos()];
                let forget = if k % 500 < 20 { 0.3 } else { 0.9 };
                fast.absorb_forgetting(1e-3, &phi, y, &base, w, forget);
                plain.absorb_forgetting_in::<false>(1e-3, &phi, y, &base, w, forget);
                let (ef, vf) = fast.estimate();
                let (ep, vp) = plain.estimate();
                assert_eq!(vf.to_bits(), vp.to_bits(), "N = {N}: variance at step {k}");
                for (a, b) in ef.iter().zip(ep.iter()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "N = {N}: estimate at step {k}");
                }
            }
            let (e, v) = plain.estimate();
            // The data excite the fit: it moved from its prior.
            assert!(v > 0.0 && (e - prior).norm() > 1e-3, "N = {N}: {e} {v}");
        }
        compare::<8>();
        compare::<4>();
        compare::<2>();
        #[cfg(target_arch = "x86_64")]
        println!(
            "AVX2 on this CPU (compared with the baseline): {}",
            std::is_x86_feature_detected!("avx2")
        );
    }

    /// Between its exact solves a fit iterates (see [`Solving`]): on
    /// synthetic data of known coefficients with noise (two tones, a switch
    /// of the forgetting, a restart), the iterated estimate after each step
    /// against the exact solution of the same sums (a copy of the fit
    /// before the step, solving exactly).
    #[test]
    fn the_iteration_between_exact_solves_follows_the_exact_solution() {
        let truth =
            SVector::<f64, 8>::from_fn(|i, _| [1.2, 0.1, -0.4, 0.05, 0.3, 0.0, -0.2, 0.02][i]);
        let mut prior = SVector::<f64, 8>::zeros();
        prior[0] = 1.0;
        let mut fit = IvFit::new(0.72, &[1.0 / 0.24; 4], prior).holding_weak_directions(1e-8);
        let mut uniform = xorshift(0x2545_f491_4f6c_dd1d);
        let mut noise = || uniform() - 0.5;
        // Per phase (growing window 0-2 s, steady 2-4 s with the switch,
        // restarted 4-6 s): the largest |ϑ − exact| over the iterated
        // steps; the steady phase's scatter of the exact M about the truth.
        let (mut worst, mut iterated, mut scatter) = ([0.0f64; 3], 0, (0.0, 0.0));
        for k in 0..6000 {
            let t = k as f64 * 1e-3;
            let (w, p) = (70.0 * t, 75.0 * t);
            // The value regressors of two tones (the rates' are zero at the
            // present, as the fits take them).
            let phi = SVector::<f64, 8>::from_fn(|i, _| {
                let x = i as f64;
                if i % 2 == 0 {
                    (w + 0.7 * x).sin() + 0.5 * (p + x).cos()
                } else {
                    0.0
                }
            });
            let y = phi.dot(&truth) + 1e-3 * noise();
            let base = [w.sin(), w.cos(), p.sin(), p.cos()];
            let forget = if (2500..2800).contains(&k) {
                0.24
            } else {
                0.72
            };
            if k == 4000 {
                fit.restart();
            }
            let mut exact = fit.clone().solving(1, 0.0);
            fit.absorb_forgetting(1e-3, &phi, y, &base, w, forget);
            exact.absorb_forgetting(1e-3, &phi, y, &base, w, forget);
            let phase = k / 2000;
            if phase == 1 {
                let m = exact.estimate().0[0] - truth[0];
                scatter = (scatter.0 + m * m, scatter.1 + 1.0);
            }
            if fit.since_exact != Some(0) {
                iterated += 1;
                let d = (fit.estimate().0 - exact.estimate().0).amax();
                worst[phase] = worst[phase].max(d);
            }
        }
        let scatter = (scatter.0 / scatter.1).sqrt();
        let m = fit.estimate().0[0];
        println!(
            "{iterated} of 6000 steps iterated; worst |ϑ − exact| growing {:.1e}, steady {:.1e}, \
             restarted {:.1e} (limit {:.0e}); steady scatter of the exact M {scatter:.1e}; M {m:.6} (true {})",
            worst[0],
            worst[1],
            worst[2],
            Solving::DEFAULT.limit,
            truth[0]
        );
        assert!(iterated > 3000, "{iterated}");
        // Where the matrix changes by the forgetting alone the iteration
        // adds under 1 % to the estimate's own variance. While the window
        // grows (from the start, from a restart) the matrix of the last
        // exact solve can be larger than the present one in a weak
        // direction, the iteration undershoots there and the error reaches
        // a few times the limit (printed) until the next exact solve: the
        // estimator reports nothing valid before two coupling memories.
        assert!(worst[1] < 0.1 * scatter, "{:.2e} {scatter:.2e}", worst[1]);
        // The fit finds M (within five of its own standard deviations).
        assert!((m - truth[0]).abs() < 5.0 * scatter, "{m}");
    }
}
