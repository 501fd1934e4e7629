//! SISO linear blocks `x' = A x + B u, y = C x + D u`, discretized exactly.
//!
//! A step of length `dt` is taken with the matrix exponential of the
//! augmented matrix `[[A, B, 0], [0, 0, 1/dt], [0, 0, 0]]·dt` (its ramp
//! column scaled, see `discretize`), which is exact for an input that is
//! constant (zero-order hold) or linear (first-order hold) over the step.
//! Nothing depends on the step length except through the input's own
//! interpolation. The discretizations of the recent step lengths are
//! cached; a block made with [`StateSpace::series_for_odd_steps`] steps a
//! length that does not recur by the exponential's Taylor series applied
//! to the state instead (no matrix exponential for a step cut at an event
//! or a piece of a step). A block is built from its matrices
//! ([`StateSpace::new`]), from a transfer function in controllable
//! canonical form ([`StateSpace::from_transfer_function`]), or as a gain or
//! first-/second-order lag.

use serde::{Deserialize, Serialize};

/// A small dense square matrix (row-major), enough for the few states here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mat {
    pub n: usize,
    pub a: Vec<f64>,
}

impl Mat {
    pub fn zeros(n: usize) -> Self {
        Mat {
            n,
            a: vec![0.0; n * n],
        }
    }
    pub fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n);
        for i in 0..n {
            m.a[i * n + i] = 1.0;
        }
        m
    }
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.n + j]
    }
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.a[i * self.n + j] = v;
    }
    fn mul(&self, o: &Mat) -> Mat {
        let n = self.n;
        let mut r = Mat::zeros(n);
        for i in 0..n {
            for k in 0..n {
                let x = self.a[i * n + k];
                if x != 0.0 {
                    for j in 0..n {
                        r.a[i * n + j] += x * o.a[k * n + j];
                    }
                }
            }
        }
        r
    }
    fn norm_inf(&self) -> f64 {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| self.get(i, j).abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }
    /// Matrix exponential by scaling and squaring with a Taylor series on a
    /// matrix of norm ≤ 0.5, summed until every entry's latest term is below
    /// the unit roundoff of that entry (at most degree 18, truncation
    /// error < 1e-20).
    /// Up to [`MAX_EXP`] rows on the stack ([`exp_small`], the same
    /// operations in the same order, so the same result to the bit).
    pub fn exp(&self) -> Mat {
        if self.n <= MAX_EXP {
            let e = exp_small(&self.a, self.n);
            return Mat {
                n: self.n,
                a: e[..self.n * self.n].to_vec(),
            };
        }
        self.exp_heap()
    }
    fn exp_heap(&self) -> Mat {
        let norm = self.norm_inf();
        let mut s = 0;
        if norm > 0.5 {
            s = (norm / 0.5).log2().ceil() as i32;
        }
        let scale = 0.5_f64.powi(s);
        let mut x = self.clone();
        for v in &mut x.a {
            *v *= scale;
        }
        let mut result = Mat::identity(self.n);
        let mut term = Mat::identity(self.n);
        for k in 1..=MAX_TERMS {
            term = term.mul(&x);
            let inv = 1.0 / k as f64;
            for v in &mut term.a {
                *v *= inv;
            }
            for (r, t) in result.a.iter_mut().zip(&term.a) {
                *r += t;
            }
            if k >= 3 && converged(self.n, |i, j| term.get(i, j), |i, j| result.get(i, j)) {
                break;
            }
        }
        for _ in 0..s {
            result = result.mul(&result);
        }
        result
    }
}

/// The ramp entry of the augmented matrix ([`StateSpace::discretize`]).
const RAMP: f64 = 1.0 / 1024.0;

/// Most Taylor terms of the exponential (at norm ≤ 0.5: error < 1e-20).
const MAX_TERMS: usize = 18;

/// Whether every entry of the latest Taylor term is within half the unit
/// roundoff of the same entry of the sum so far (entries, not norms: a
/// column of the augmented matrix holds the ramp entry beside the much
/// smaller Γ1). From the third term on, when the ramp column has started.
#[inline(always)]
fn converged(
    m: usize,
    term: impl Fn(usize, usize) -> f64,
    sum: impl Fn(usize, usize) -> f64,
) -> bool {
    (0..m).all(|i| (0..m).all(|j| term(i, j).abs() <= 0.5 * f64::EPSILON * sum(i, j).abs()))
}

/// Largest matrix [`exp_small`] takes (the augmented matrix of a block of up
/// to 6 states; the controller's largest block has 3).
pub const MAX_EXP: usize = 8;
/// Largest block order stepped without allocation.
pub const MAX_STATES: usize = MAX_EXP - 2;

/// How many times in a row a step length in no cache entry is stepped by
/// the series before it is discretized and cached
/// ([`StateSpace::series_for_odd_steps`]): a step cut at an event is used
/// for the step and for a prediction over it (twice); the nominal step
/// recurs for ever.
pub const RECUR: u32 = 3;

/// Most terms of [`StateSpace::step_series`] (at ‖F‖ ≤ 1 the 30th is below
/// 1/30! = 4e-33 of the first).
pub const SERIES_TERMS: usize = 30;

type Small = [f64; MAX_EXP * MAX_EXP];

/// `p·q` for M×M matrices: the loop order and zero skip of `Mat::mul`
/// (a zero of `p` skips its row of `q`: sparse structure matrices).
#[inline(always)]
pub fn mul_fixed<const M: usize>(p: &[[f64; M]; M], q: &[[f64; M]; M]) -> [[f64; M]; M] {
    let mut r = [[0.0; M]; M];
    for i in 0..M {
        for k in 0..M {
            let x = p[i][k];
            if x != 0.0 {
                for j in 0..M {
                    r[i][j] += x * q[k][j];
                }
            }
        }
    }
    r
}

/// [`Mat::exp`] of an M×M matrix (row-major slice) with the size known
/// at compile time: every operation as in the heap version.
fn exp_fixed<const M: usize>(f: &[f64]) -> Small {
    let norm = (0..M)
        .map(|i| (0..M).map(|j| f[i * M + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0;
    if norm > 0.5 {
        s = (norm / 0.5).log2().ceil() as i32;
    }
    let scale = 0.5_f64.powi(s);
    let mut x = [[0.0; M]; M];
    let mut result = [[0.0; M]; M];
    for i in 0..M {
        for j in 0..M {
            x[i][j] = f[i * M + j] * scale;
        }
        result[i][i] = 1.0;
    }
    let mut term = result;
    for k in 1..=MAX_TERMS {
        term = mul_fixed(&term, &x);
        let inv = 1.0 / k as f64;
        for i in 0..M {
            for j in 0..M {
                term[i][j] *= inv;
                result[i][j] += term[i][j];
            }
        }
        if k >= 3 && converged(M, |i, j| term[i][j], |i, j| result[i][j]) {
            break;
        }
    }
    for _ in 0..s {
        result = mul_fixed(&result, &result);
    }
    let mut out: Small = [0.0; MAX_EXP * MAX_EXP];
    for i in 0..M {
        out[i * M..(i + 1) * M].copy_from_slice(&result[i]);
    }
    out
}

/// `c·x` for N states, summed as `Iterator::sum` sums (the loop unrolled).
#[inline(always)]
fn dot_fixed<const N: usize>(c: &[f64], x: &[f64]) -> f64 {
    let (c, x): (&[f64; N], &[f64; N]) = match (c.try_into(), x.try_into()) {
        (Ok(c), Ok(x)) => (c, x),
        _ => return c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>(),
    };
    c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>()
}

/// `x ← Φ x + Γ0 u0 + Γ1 w` for a block of N states (the operations of
/// the general loop, in its order, unrolled).
#[inline(always)]
fn apply_fixed<const N: usize>(disc: &Discrete, x: &mut [f64], u0: f64, w: f64) {
    let (columns, gammas) = disc.packed[..N * N + 2 * N].split_at(N * N);
    let g0: &[f64; N] = gammas[..N].try_into().expect("N");
    let g1: &[f64; N] = gammas[N..].try_into().expect("N");
    let x0: [f64; N] = x[..N].try_into().expect("N");
    // Each entry's sum in the order of the general loop, the N entries
    // side by side (Φ by its columns).
    let mut s: [f64; N] = std::array::from_fn(|i| g0[i] * u0 + g1[i] * w);
    for (j, xj) in x0.iter().enumerate() {
        for (i, si) in s.iter_mut().enumerate() {
            *si += columns[j * N + i] * xj;
        }
    }
    x[..N].copy_from_slice(&s);
}

/// The state after [`StateSpace::step_series`] for a block of N states, or
/// `None` when ‖A dt‖∞ > 1 or the series has not converged in
/// [`SERIES_TERMS`] terms.
#[inline(always)]
fn series_fixed<const N: usize>(
    ss: &StateSpace,
    u0: f64,
    u1: f64,
    dt: f64,
) -> Option<[f64; MAX_STATES]> {
    let a = &ss.a.a[..N * N];
    // ‖A‖∞ as `Mat::norm_inf` sums it.
    let norm = (0..N)
        .map(|i| a[i * N..(i + 1) * N].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let reach = norm * dt;
    if reach.is_nan() || reach > 1.0 {
        return None;
    }
    // A by its columns: each entry of A·term summed in the order of j, the
    // entries side by side.
    let mut columns = [0.0; MAX_STATES * MAX_STATES];
    for (k, c) in columns[..N * N].iter_mut().enumerate() {
        *c = a[(k % N) * N + k / N];
    }
    let b: &[f64; N] = ss.b[..N].try_into().expect("N");
    let mut term: [f64; N] = ss.x[..N].try_into().expect("N");
    let mut sum = term;
    // The input entries of the term: u0, then u1 − u0, then nothing.
    let (mut tu, mut tw) = (u0, u1 - u0);
    let mut quiet = 0;
    for k in 1..=SERIES_TERMS {
        let f = dt / k as f64;
        let mut s: [f64; N] = std::array::from_fn(|i| b[i] * tu);
        for (j, tj) in term.iter().enumerate() {
            for (i, si) in s.iter_mut().enumerate() {
                *si += columns[j * N + i] * tj;
            }
        }
        (tu, tw) = (tw / k as f64, 0.0);
        term = s.map(|v| v * f);
        let mut small = true;
        for i in 0..N {
            sum[i] += term[i];
            small &= term[i].abs() <= 0.5 * f64::EPSILON * sum[i].abs();
        }
        quiet = if small && tu == 0.0 { quiet + 1 } else { 0 };
        if quiet == 2 {
            let mut x = [0.0; MAX_STATES];
            x[..N].copy_from_slice(&sum);
            return Some(x);
        }
    }
    None
}

/// [`Mat::exp`] of the m×m row-major matrix `f` (m ≤ [`MAX_EXP`]) on the
/// stack (result row-major with stride m).
fn exp_small(f: &[f64], m: usize) -> Small {
    assert!(m <= MAX_EXP && f.len() >= m * m);
    match m {
        0 => [0.0; MAX_EXP * MAX_EXP],
        1 => exp_fixed::<1>(f),
        2 => exp_fixed::<2>(f),
        3 => exp_fixed::<3>(f),
        4 => exp_fixed::<4>(f),
        5 => exp_fixed::<5>(f),
        6 => exp_fixed::<6>(f),
        7 => exp_fixed::<7>(f),
        _ => exp_fixed::<8>(f),
    }
}

/// Number of step lengths whose discretization a block keeps: the
/// nominal communication step, the partial steps of a step cut at an
/// event, and the pieces of a step split at the comparator's pulse edges
/// (least recently used dropped).
const CACHE: usize = 4;
const _: () = assert!(CACHE == 4, "StateSpace::make_recent moves four entries");

/// [`Discrete::packed`]: the entries of Φ column by column, then Γ0, then Γ1.
fn packed(phi: &Mat, gamma0: &[f64], gamma1: &[f64]) -> Vec<f64> {
    let n = phi.n;
    (0..n * n)
        .map(|k| phi.get(k % n, k / n))
        .chain(gamma0.iter().copied())
        .chain(gamma1.iter().copied())
        .collect()
}

/// The exact discretization of a block for one step length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Discrete {
    dt: f64,
    phi: Mat,
    /// What a step reads, in one block: Φᵀ row-major (Φ by its columns),
    /// then Γ0, then Γ1.
    packed: Vec<f64>,
    /// Response to a constant input (zero-order hold).
    gamma0: Vec<f64>,
    /// Extra response to an input ramping by 1 over the step (first-order hold).
    gamma1: Vec<f64>,
}

/// A SISO linear block `x' = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    pub a: Mat,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub d: f64,
    /// State.
    pub x: Vec<f64>,
    /// The discretizations of the most recent step lengths (reused while a
    /// step length recurs: the nominal step of a master that cuts steps at
    /// events, or a fixed-step master's only one), in the order they were
    /// made; `recent[..cache.len()]` indexes them most recently used first.
    cache: Vec<Discrete>,
    recent: [u8; CACHE],
    /// With [`StateSpace::series_for_odd_steps`]: the last step length
    /// found in no cache entry and how many times in a row it was so.
    #[serde(default)]
    odd: Option<(f64, u32)>,
}

impl StateSpace {
    pub fn new(a: Mat, b: Vec<f64>, c: Vec<f64>, d: f64) -> Self {
        let n = a.n;
        assert!(b.len() == n && c.len() == n, "state-space dimensions");
        StateSpace {
            a,
            b,
            c,
            d,
            x: vec![0.0; n],
            cache: Vec::with_capacity(CACHE),
            recent: [0; CACHE],
            odd: None,
        }
    }

    /// The block stepping a step length that is in no cache entry and has
    /// not yet come [`RECUR`] times in a row (an odd step: a step cut at
    /// an event, a piece of a step split at an input edge, each used for
    /// a step and perhaps a prediction over it) by the Taylor series of the
    /// exponential applied to the state ([`Self::step_series`], a few
    /// matrix-vector products), without computing or caching its
    /// discretization; a length that recurs is discretized and cached as
    /// without this. Exact to rounding either way; the results differ from
    /// the default's at the rounding level.
    pub fn series_for_odd_steps(mut self) -> Self {
        self.odd = Some((0.0, 0));
        self
    }

    /// A static gain `y = k u` (no state).
    pub fn gain(k: f64) -> Self {
        Self::new(Mat::zeros(0), vec![], vec![], k)
    }

    /// The transfer function `num(s)/den(s)` in controllable canonical form,
    /// coefficients highest power first (`(s+1)/(s²+3s+2)` is
    /// `(&[1.0, 1.0], &[1.0, 3.0, 2.0])`). For `den = s^n + a_{n-1} s^{n-1} +
    /// … + a_0` (divided by its leading coefficient first) and `num` padded
    /// to `b_n s^n + … + b_0`: A has ones on its superdiagonal and the last
    /// row `[−a_0, …, −a_{n-1}]`, B = e_n, C = `[b_0 − b_n a_0, …, b_{n-1} −
    /// b_n a_{n-1}]`, D = b_n. The state starts at zero.
    ///
    /// Errors if `den` is empty, its leading coefficient is zero, `num` has
    /// a higher degree than `den` (not proper), or a coefficient is not
    /// finite.
    pub fn from_transfer_function(num: &[f64], den: &[f64]) -> Result<Self, TransferFunctionError> {
        let Some(&lead) = den.first() else {
            return Err(TransferFunctionError::EmptyDenominator);
        };
        if num.iter().chain(den).any(|v| !v.is_finite()) {
            return Err(TransferFunctionError::NotFinite);
        }
        if lead == 0.0 {
            return Err(TransferFunctionError::ZeroLeadingCoefficient);
        }
        if num.len() > den.len() {
            return Err(TransferFunctionError::NotProper {
                num_degree: num.len() - 1,
                den_degree: den.len() - 1,
            });
        }
        let n = den.len() - 1;
        // a[k], b[k]: coefficients of s^k (monic denominator).
        let a: Vec<f64> = (0..n).map(|k| den[n - k] / lead).collect();
        let b: Vec<f64> = (0..=n)
            .map(|k| {
                if k < num.len() {
                    num[num.len() - 1 - k] / lead
                } else {
                    0.0
                }
            })
            .collect();
        let d = b[n];
        let mut am = Mat::zeros(n);
        for i in 0..n.saturating_sub(1) {
            am.set(i, i + 1, 1.0);
        }
        for (j, aj) in a.iter().enumerate() {
            am.set(n - 1, j, -aj);
        }
        let mut bv = vec![0.0; n];
        if n > 0 {
            bv[n - 1] = 1.0;
        }
        let c = (0..n).map(|k| b[k] - d * a[k]).collect();
        Ok(Self::new(am, bv, c, d))
    }

    /// The monic second-order transfer function `(b2 s² + b1 s + b0)/(s² +
    /// a1 s + a0)` in controllable canonical form: the realization
    /// [`from_transfer_function`](Self::from_transfer_function) gives for
    /// it, entry for entry, without the checks (any coefficients).
    pub fn biquad(b2: f64, b1: f64, b0: f64, a1: f64, a0: f64) -> Self {
        let mut a = Mat::zeros(2);
        a.set(0, 1, 1.0);
        a.set(1, 0, -a0);
        a.set(1, 1, -a1);
        // Strictly proper remainder: (b1 − b2 a1) s + (b0 − b2 a0).
        Self::new(a, vec![0.0, 1.0], vec![b0 - b2 * a0, b1 - b2 * a1], b2)
    }

    /// First-order lag `1/(τ s + 1)` (τ > 0): x' = (u − x)/τ, y = x.
    pub fn first_order_lag(tau: f64) -> Self {
        let mut a = Mat::zeros(1);
        a.set(0, 0, -1.0 / tau);
        Self::new(a, vec![1.0 / tau], vec![1.0], 0.0)
    }

    /// Second-order lag `ωn²/(s² + 2ζωn s + ωn²)` (unit DC gain) in
    /// controllable canonical form.
    pub fn second_order_lag(omega_n: f64, zeta: f64) -> Self {
        let w2 = omega_n * omega_n;
        let mut a = Mat::zeros(2);
        a.set(0, 1, 1.0);
        a.set(1, 0, -w2);
        a.set(1, 1, -2.0 * zeta * omega_n);
        Self::new(a, vec![0.0, 1.0], vec![w2, 0.0], 0.0)
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.n
    }

    /// Output for input `u` at the current state.
    #[inline]
    pub fn output(&self, u: f64) -> f64 {
        let cx = match self.order() {
            1 => dot_fixed::<1>(&self.c, &self.x),
            2 => dot_fixed::<2>(&self.c, &self.x),
            3 => dot_fixed::<3>(&self.c, &self.x),
            4 => dot_fixed::<4>(&self.c, &self.x),
            _ => self.c.iter().zip(&self.x).map(|(c, x)| c * x).sum::<f64>(),
        };
        cx + self.d * u
    }

    /// Rate of change of the output, `C (A x + B u) + D u'`, for input `u`
    /// changing at `du` per unit time.
    pub fn output_rate(&self, u: f64, du: f64) -> f64 {
        let n = self.order();
        let mut r = self.d * du;
        for i in 0..n {
            let xd: f64 = (0..n).map(|j| self.a.get(i, j) * self.x[j]).sum::<f64>() + self.b[i] * u;
            r += self.c[i] * xd;
        }
        r
    }

    /// Resets the state to zero.
    pub fn reset(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Sets the state to the equilibrium for a constant input `u` (needs A
    /// invertible; used for the filters with no free integrator).
    pub fn set_steady_state(&mut self, u: f64) {
        let n = self.order();
        if n == 0 {
            return;
        }
        // Solve A x = -B u by Gaussian elimination with partial pivoting.
        let mut m = self.a.a.clone();
        let mut rhs: Vec<f64> = self.b.iter().map(|b| -b * u).collect();
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&i, &j| m[i * n + col].abs().total_cmp(&m[j * n + col].abs()))
                .unwrap_or(col);
            if m[piv * n + col] == 0.0 {
                return;
            }
            for j in 0..n {
                m.swap(col * n + j, piv * n + j);
            }
            rhs.swap(col, piv);
            for i in col + 1..n {
                let f = m[i * n + col] / m[col * n + col];
                for j in col..n {
                    m[i * n + j] -= f * m[col * n + j];
                }
                rhs[i] -= f * rhs[col];
            }
        }
        for i in (0..n).rev() {
            let s: f64 = rhs[i] - (i + 1..n).map(|j| m[i * n + j] * rhs[j]).sum::<f64>();
            rhs[i] = s / m[i * n + i];
        }
        self.x = rhs;
    }

    /// The exact discretization for a step of `dt`: the exponential of the
    /// augmented matrix `[[A dt, B dt, 0], [0, 0, c], [0, 0, 0]]`, whose last
    /// column is `c` times (Γ1; 1), with `c` = [`RAMP`] rather than 1 so that
    /// the ramp entry does not set the matrix norm (no scaling and squaring
    /// for the usual steps); a power of two, so dividing by it is exact.
    fn discretize(&self, dt: f64) -> Discrete {
        let n = self.order();
        let m = n + 2;
        if m <= MAX_EXP {
            let mut f: Small = [0.0; MAX_EXP * MAX_EXP];
            for i in 0..n {
                for j in 0..n {
                    f[i * m + j] = self.a.get(i, j) * dt;
                }
                f[i * m + n] = self.b[i] * dt;
            }
            f[n * m + n + 1] = RAMP;
            let e = exp_small(&f, m);
            let mut phi = Mat::zeros(n);
            for i in 0..n {
                phi.a[i * n..(i + 1) * n].copy_from_slice(&e[i * m..i * m + n]);
            }
            let gamma0: Vec<f64> = (0..n).map(|i| e[i * m + n]).collect();
            let gamma1: Vec<f64> = (0..n).map(|i| e[i * m + n + 1] / RAMP).collect();
            return Discrete {
                dt,
                packed: packed(&phi, &gamma0, &gamma1),
                phi,
                gamma0,
                gamma1,
            };
        }
        let mut f = Mat::zeros(m);
        for i in 0..n {
            for j in 0..n {
                f.set(i, j, self.a.get(i, j) * dt);
            }
            f.set(i, n, self.b[i] * dt);
        }
        f.set(n, n + 1, RAMP);
        let e = f.exp_heap();
        let mut phi = Mat::zeros(n);
        for i in 0..n {
            for j in 0..n {
                phi.set(i, j, e.get(i, j));
            }
        }
        let gamma0: Vec<f64> = (0..n).map(|i| e.get(i, n)).collect();
        let gamma1: Vec<f64> = (0..n).map(|i| e.get(i, n + 1) / RAMP).collect();
        Discrete {
            dt,
            packed: packed(&phi, &gamma0, &gamma1),
            phi,
            gamma0,
            gamma1,
        }
    }

    /// Advances the state by `dt` with the input going linearly from `u0`
    /// to `u1` (exact). Returns the output at the end, `C x + D u1`.
    pub fn step_foh(&mut self, u0: f64, u1: f64, dt: f64) -> f64 {
        match self.order() {
            1 => self.step_foh_fixed::<1>(u0, u1, dt),
            2 => self.step_foh_fixed::<2>(u0, u1, dt),
            3 => self.step_foh_fixed::<3>(u0, u1, dt),
            4 => self.step_foh_fixed::<4>(u0, u1, dt),
            _ => self.step_foh_any(u0, u1, dt),
        }
    }

    /// [`Self::step_foh`] for a block of no or more than four states (out
    /// of line: the usual blocks' step keeps its registers).
    #[inline(never)]
    fn step_foh_any(&mut self, u0: f64, u1: f64, dt: f64) -> f64 {
        self.advance_foh(u0, u1, dt);
        self.output(u1)
    }

    /// [`Self::step_foh`] for a block of N > 0 states (one dispatch on the
    /// order for the step and the output; the same operations).
    #[inline(always)]
    fn step_foh_fixed<const N: usize>(&mut self, u0: f64, u1: f64, dt: f64) -> f64 {
        if dt > 0.0 {
            match self.cached(dt) {
                Some(k) => apply_fixed::<N>(&self.cache[k], &mut self.x, u0, u1 - u0),
                None => self.advance_uncached(u0, u1, dt),
            }
        }
        dot_fixed::<N>(&self.c, &self.x) + self.d * u1
    }

    /// [`Self::step_foh`] without the output.
    #[inline]
    pub fn advance_foh(&mut self, u0: f64, u1: f64, dt: f64) {
        let n = self.order();
        if n > 0 && dt > 0.0 {
            match self.cached(dt) {
                Some(k) => self.apply(k, u0, u1 - u0),
                None => self.advance_uncached(u0, u1, dt),
            }
        }
    }

    /// The cache entry for a step of `dt`, made the most recently used: the
    /// most recent one within 1e-12 of it. A master that counts time in
    /// ticks hands steps that differ in the last bits (t(k+1) − t(k) in
    /// doubles): within 1e-12 of a cached step they share its
    /// discretization (the exponential's change over a relative 1e-12 of
    /// the step is below 1e-12).
    #[inline(always)]
    fn cached(&mut self, dt: f64) -> Option<usize> {
        let near = |c: &Discrete| (c.dt - dt).abs() <= 1e-12 * dt;
        let len = self.cache.len().min(CACHE);
        for pos in 0..len {
            let k = usize::from(self.recent[pos]);
            if self.cache.get(k).is_some_and(near) {
                self.make_recent(pos, k);
                return Some(k);
            }
        }
        None
    }

    /// [`Self::advance_foh`] for a step length in no cache entry: by the
    /// series if it is odd ([`Self::series_for_odd_steps`]), else
    /// discretized into the cache (the least recently used entry dropped
    /// when it is full).
    #[cold]
    #[inline(never)]
    fn advance_uncached(&mut self, u0: f64, u1: f64, dt: f64) {
        if self.odd_step(dt) && self.step_series(u0, u1, dt) {
            return;
        }
        let disc = self.discretize(dt);
        let len = self.cache.len();
        let (pos, k) = if len < CACHE {
            self.cache.push(disc);
            (len, len)
        } else {
            let k = usize::from(self.recent[CACHE - 1]);
            self.cache[k] = disc;
            (CACHE - 1, k)
        };
        self.make_recent(pos, k);
        self.apply(k, u0, u1 - u0);
    }

    /// Entry `k`, at `pos` in the order of use, made the most recent: the
    /// entries before it move one place down (written out: a loop becomes
    /// a call to memmove).
    #[inline(always)]
    fn make_recent(&mut self, pos: usize, k: usize) {
        let r = &mut self.recent;
        match pos {
            0 => {}
            1 => r[1] = r[0],
            2 => [r[1], r[2]] = [r[0], r[1]],
            _ => [r[1], r[2], r[3]] = [r[0], r[1], r[2]],
        }
        r[0] = k as u8;
    }

    /// `x ← Φ x + Γ0 u0 + Γ1 w` with cache entry `k`.
    #[inline(always)]
    fn apply(&mut self, k: usize, u0: f64, w: f64) {
        let n = self.order();
        let disc = &self.cache[k];
        match n {
            1 => apply_fixed::<1>(disc, &mut self.x, u0, w),
            2 => apply_fixed::<2>(disc, &mut self.x, u0, w),
            3 => apply_fixed::<3>(disc, &mut self.x, u0, w),
            4 => apply_fixed::<4>(disc, &mut self.x, u0, w),
            5 => apply_fixed::<5>(disc, &mut self.x, u0, w),
            6 => apply_fixed::<6>(disc, &mut self.x, u0, w),
            _ => {
                let mut xn = vec![0.0; n];
                let rows = disc.phi.a.chunks_exact(n);
                for (((xi, row), g0), g1) in
                    xn.iter_mut().zip(rows).zip(&disc.gamma0).zip(&disc.gamma1)
                {
                    let mut s = g0 * u0 + g1 * w;
                    for (p, xj) in row.iter().zip(&self.x) {
                        s += p * xj;
                    }
                    *xi = s;
                }
                self.x.copy_from_slice(&xn);
            }
        }
    }

    /// With [`Self::series_for_odd_steps`], counts the miss of `dt` and
    /// tells whether it is odd (seen fewer than [`RECUR`] times in a row).
    fn odd_step(&mut self, dt: f64) -> bool {
        let Some((last, count)) = &mut self.odd else {
            return false;
        };
        if (*last - dt).abs() <= 1e-12 * dt {
            *count += 1;
        } else {
            (*last, *count) = (dt, 1);
        }
        *count < RECUR
    }

    /// Advances the state by `dt` with the input going linearly from `u0`
    /// to `u1` by the Taylor series of the exponential of the augmented
    /// matrix applied to the augmented state (x, u0, u1 − u0): with
    /// `F = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]]` and `v0` that state,
    /// `v_k = F v_(k−1)/k`, summed until two successive terms are within
    /// half the unit roundoff of every entry of the sum (the criterion of
    /// [`Mat::exp`], entries of the result rather than of the matrix).
    /// Needs ‖A dt‖∞ ≤ 1 (no scaling), so the terms fall from the first
    /// ones on and [`SERIES_TERMS`] suffice; returns false (state
    /// unchanged) when that does not hold or the block is larger than
    /// [`MAX_STATES`].
    fn step_series(&mut self, u0: f64, u1: f64, dt: f64) -> bool {
        let x = match self.order() {
            1 => series_fixed::<1>(self, u0, u1, dt),
            2 => series_fixed::<2>(self, u0, u1, dt),
            3 => series_fixed::<3>(self, u0, u1, dt),
            4 => series_fixed::<4>(self, u0, u1, dt),
            5 => series_fixed::<5>(self, u0, u1, dt),
            6 => series_fixed::<6>(self, u0, u1, dt),
            _ => None,
        };
        match x {
            Some(x) => {
                let n = self.order();
                self.x.copy_from_slice(&x[..n]);
                true
            }
            None => false,
        }
    }

    /// Advances the state by `dt` with the input held at `u` (exact).
    pub fn step_zoh(&mut self, u: f64, dt: f64) -> f64 {
        self.step_foh(u, u, dt)
    }

    /// The series connection `other ∘ self` (self's output feeds other).
    /// The states of `self` come first.
    pub fn then(&self, other: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.order(), other.order());
        let n = n1 + n2;
        let mut a = Mat::zeros(n);
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        for i in 0..n1 {
            for j in 0..n1 {
                a.set(i, j, self.a.get(i, j));
            }
        }
        b[..n1].copy_from_slice(&self.b);
        for i in 0..n2 {
            for j in 0..n1 {
                a.set(n1 + i, j, other.b[i] * self.c[j]);
            }
            for j in 0..n2 {
                a.set(n1 + i, n1 + j, other.a.get(i, j));
            }
            b[n1 + i] = other.b[i] * self.d;
        }
        for (cj, sj) in c[..n1].iter_mut().zip(&self.c) {
            *cj = other.d * sj;
        }
        c[n1..].copy_from_slice(&other.c);
        let mut s = StateSpace::new(a, b, c, other.d * self.d);
        s.x[..n1].copy_from_slice(&self.x);
        s.x[n1..].copy_from_slice(&other.x);
        s
    }

    /// The block with one more state, the integral of its output:
    /// q' = C x + D u, appended last; the new output is q. Stepping it from
    /// q = 0 over an interval gives the exact integral of the original
    /// output over it (for the inputs `step_zoh`/`step_foh` take).
    pub fn with_output_integral(&self) -> StateSpace {
        let n = self.order();
        let mut a = Mat::zeros(n + 1);
        for i in 0..n {
            for j in 0..n {
                a.set(i, j, self.a.get(i, j));
            }
        }
        for j in 0..n {
            a.set(n, j, self.c[j]);
        }
        let mut b = self.b.clone();
        b.push(self.d);
        let mut c = vec![0.0; n + 1];
        c[n] = 1.0;
        let mut s = StateSpace::new(a, b, c, 0.0);
        s.x[..n].copy_from_slice(&self.x);
        s
    }

    /// The state response to the phasor input e^{jωt}: v = (jωI − A)⁻¹ B,
    /// as (real parts, imaginary parts). In steady state the input cos ωt
    /// gives x = Re(v e^{jωt}) and sin ωt gives x = Im(v e^{jωt}).
    pub fn phasor_state(&self, omega: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.order();
        let m = 2 * n;
        let mut mat = vec![0.0; m * m];
        let mut rhs = vec![0.0; m];
        for i in 0..n {
            for j in 0..n {
                let re = -self.a.get(i, j);
                mat[i * m + j] = re;
                mat[(n + i) * m + (n + j)] = re;
            }
            mat[i * m + (n + i)] = -omega;
            mat[(n + i) * m + i] = omega;
            rhs[i] = self.b[i];
        }
        if n == 0 {
            return (vec![], vec![]);
        }
        let v = solve(&mut mat, &mut rhs, m);
        (v[..n].to_vec(), v[n..].to_vec())
    }

    /// Frequency response `C (jω I − A)⁻¹ B + D` (magnitude, phase [rad]).
    pub fn frequency_response(&self, omega: f64) -> (f64, f64) {
        let n = self.order();
        if n == 0 {
            return (
                self.d.abs(),
                if self.d < 0.0 {
                    std::f64::consts::PI
                } else {
                    0.0
                },
            );
        }
        let (vr, vi) = self.phasor_state(omega);
        let re: f64 = (0..n).map(|i| self.c[i] * vr[i]).sum::<f64>() + self.d;
        let im: f64 = (0..n).map(|i| self.c[i] * vi[i]).sum();
        (re.hypot(im), im.atan2(re))
    }
}

fn solve(mat: &mut [f64], rhs: &mut [f64], m: usize) -> Vec<f64> {
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&i, &j| mat[i * m + col].abs().total_cmp(&mat[j * m + col].abs()))
            .unwrap_or(col);
        for j in 0..m {
            mat.swap(col * m + j, piv * m + j);
        }
        rhs.swap(col, piv);
        let p = mat[col * m + col];
        for i in col + 1..m {
            let f = mat[i * m + col] / p;
            for j in col..m {
                mat[i * m + j] -= f * mat[col * m + j];
            }
            rhs[i] -= f * rhs[col];
        }
    }
    let mut x = vec![0.0; m];
    for i in (0..m).rev() {
        let mut s = rhs[i];
        for j in i + 1..m {
            s -= mat[i * m + j] * x[j];
        }
        x[i] = s / mat[i * m + i];
    }
    x
}

/// Why a transfer function has no state-space realization here.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TransferFunctionError {
    /// The denominator has no coefficients.
    EmptyDenominator,
    /// The denominator's leading coefficient is zero.
    ZeroLeadingCoefficient,
    /// The numerator's degree exceeds the denominator's.
    NotProper {
        num_degree: usize,
        den_degree: usize,
    },
    /// A coefficient is NaN or infinite.
    NotFinite,
}

impl std::fmt::Display for TransferFunctionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::EmptyDenominator => write!(f, "transfer function: empty denominator"),
            Self::ZeroLeadingCoefficient => {
                write!(f, "transfer function: the denominator's leading coefficient is zero")
            }
            Self::NotProper { num_degree, den_degree } => write!(
                f,
                "transfer function: numerator degree {num_degree} exceeds denominator degree {den_degree} (not proper)"
            ),
            Self::NotFinite => write!(f, "transfer function: a coefficient is not finite"),
        }
    }
}

impl std::error::Error for TransferFunctionError {}

#[cfg(test)]
mod tests {
    use super::*;

    /// The discretization of a first-order lag against its closed form,
    /// from 1e-9 s to 10 s steps (|a dt| from 1e-8 to 100): Φ = e^x,
    /// Γ0 = b (e^x − 1)/a, Γ1 = b (e^x − 1 − x)/(a x) with x = a dt. Within
    /// 8 units of roundoff of each entry (the series is summed until every
    /// entry has converged, Γ1 too, of size b·dt/2 beside the ramp entry),
    /// or 1e-30 where Φ = e^-100 vanishes and squaring costs relative
    /// digits.
    #[test]
    fn discretization_matches_the_closed_form_to_roundoff() {
        // (e^x − 1 − x)/x², by its series where it cancels.
        let ramp = |x: f64| -> f64 {
            if x.abs() <= 1.0 {
                let (mut term, mut sum) = (0.5, 0.0);
                for k in 0..30 {
                    sum += term;
                    term *= x / (k + 3) as f64;
                }
                sum
            } else {
                (x.exp_m1() - x) / (x * x)
            }
        };
        for tau in [0.01, 0.1, 1.0] {
            let block = StateSpace::first_order_lag(tau);
            let (a, b) = (-1.0 / tau, 1.0 / tau);
            for dt in [1e-9, 1e-7, 1e-5, 3.7e-4, 1e-3, 2e-3, 1e-2, 0.1, 1.0, 10.0] {
                let d = block.discretize(dt);
                let x = a * dt;
                let close = |got: f64, want: f64, what: &str| {
                    assert!(
                        (got - want).abs() <= 8.0 * f64::EPSILON * want.abs() + 1e-30,
                        "tau {tau}, dt {dt}: {what} {got:e} vs {want:e}"
                    );
                };
                close(d.phi.get(0, 0), x.exp(), "phi");
                close(d.gamma0[0], b * x.exp_m1() / a, "gamma0");
                close(d.gamma1[0], b * ramp(x) * x / a, "gamma1");
            }
        }
    }

    /// The stack exponential is the heap one to the bit, and a block's
    /// cached discretizations step exactly as fresh ones.
    #[test]
    fn stack_exp_and_cache_bit_identical() {
        for m in 1..=MAX_EXP {
            let mut f = Mat::zeros(m);
            for i in 0..m {
                for j in 0..m {
                    let v = ((i * 7 + j * 3) % 11) as f64 - 5.0;
                    f.set(i, j, if (i + j) % 3 == 0 { 0.0 } else { 0.37 * v });
                }
            }
            assert_eq!(f.exp(), f.exp_heap(), "m = {m}");
        }
        // (s+1)²/((s+11)(s+50)), the controller's lead compensation.
        let mut a =
            StateSpace::from_transfer_function(&[1.0, 2.0, 1.0], &[1.0, 61.0, 550.0]).unwrap();
        let mut b = a.clone();
        for k in 0..40 {
            let dt = [1e-3, 3.7e-4, 6.3e-4, 1e-3, 2.1e-5, 5e-4][k % 6];
            let u = (k as f64 * 0.3).sin();
            let ya = a.step_foh(u, u + 0.1, dt);
            b.cache.clear();
            let yb = b.step_foh(u, u + 0.1, dt);
            assert_eq!(ya.to_bits(), yb.to_bits());
            assert_eq!(a.x, b.x);
        }
    }

    /// With [`StateSpace::series_for_odd_steps`], steps of ever new lengths
    /// (each stepped by the series) against the same steps discretized:
    /// the lead compensation and the controller's forward path with its
    /// output integral, FOH inputs, lengths from 1e-7 to 1.4 ms (‖A dt‖∞ up
    /// to 0.97). The difference of each entry is measured in units of the
    /// roundoff of its terms, ε·(Σ_j |Φ_ij x_j| + |Γ0_i u0| + |Γ1_i (u1 −
    /// u0)|): an entry that cancels (a lead's state beside its input's
    /// response) is only known to that. The nominal step, recurring, is
    /// cached after [`RECUR`] uses; a step with ‖A dt‖∞ > 1 is discretized.
    #[test]
    fn series_for_odd_steps_matches_the_discretization() {
        let lead = tf(&[1.0, 2.0, 1.0], &[1.0, 61.0, 550.0]);
        let forward = StateSpace::new(Mat::zeros(1), vec![1.0], vec![80.0], 0.0)
            .then(&lead)
            .then(&StateSpace::gain(3e-3))
            .with_output_integral();
        let mut worst = 0.0f64;
        for block in [lead, forward] {
            let n = block.order();
            let mut series = block.clone().series_for_odd_steps();
            let mut exact = block;
            exact.x = (0..n).map(|i| 1e-3 * (i as f64 + 1.0)).collect();
            for k in 0..300 {
                let dt = 1.4e-3 * ((k as f64 * 0.618).fract()).powi(3) + 1e-7;
                let (u0, u1) = ((k as f64 * 0.3).sin(), (k as f64 * 0.7).cos());
                let d = exact.discretize(dt);
                let scale: Vec<f64> = (0..n)
                    .map(|i| {
                        (0..n)
                            .map(|j| (d.phi.get(i, j) * exact.x[j]).abs())
                            .sum::<f64>()
                            + (d.gamma0[i] * u0).abs()
                            + (d.gamma1[i] * (u1 - u0)).abs()
                    })
                    .collect();
                series.x.clone_from(&exact.x);
                series.step_foh(u0, u1, dt);
                exact.step_foh(u0, u1, dt);
                for ((a, b), scale) in series.x.iter().zip(&exact.x).zip(&scale) {
                    worst = worst.max((a - b).abs() / (f64::EPSILON * scale));
                }
            }
            // Every length was new: nothing cached.
            assert!(series.cache.is_empty());
            for _ in 0..RECUR {
                series.step_zoh(1.0, 1e-3);
            }
            assert_eq!(series.cache.len(), 1);
            let long = 2.0 / series.a.norm_inf();
            series.step_zoh(1.0, long);
            assert_eq!(series.cache[usize::from(series.recent[0])].dt, long);
        }
        println!("series vs discretization: largest difference {worst:.2} units of roundoff");
        // Both exact to rounding: the discretization's entries are each
        // within half an ulp, the series sums a dozen terms: 8 units.
        assert!(worst < 8.0, "{worst}");
    }

    /// Steps `block` with a unit step input held over `steps` steps of `h`
    /// and compares each output with `exact(t)`. The stepping is exact, so
    /// the error is roundoff accumulated over at most a few hundred steps
    /// (~1e-14 at outputs of order 1); 1e-12 leaves room for it.
    fn check_step_response(
        mut block: StateSpace,
        h: f64,
        steps: usize,
        exact: impl Fn(f64) -> f64,
    ) {
        for k in 1..=steps {
            let y = block.step_zoh(1.0, h);
            let t = k as f64 * h;
            let want = exact(t);
            assert!((y - want).abs() < 1e-12, "t = {t}: {y} vs {want}");
        }
    }

    fn tf(num: &[f64], den: &[f64]) -> StateSpace {
        StateSpace::from_transfer_function(num, den).unwrap()
    }

    /// The canonical form of a monic second-order transfer function is the
    /// realization written out by hand and [`StateSpace::biquad`]'s (entry
    /// by entry, to the bit).
    #[test]
    fn transfer_function_realization_entries() {
        let (b2, b1, b0, a1, a0) = (0.3, 2.0, 1.0, 61.0, 550.0);
        let s = tf(&[b2, b1, b0], &[1.0, a1, a0]);
        assert_eq!(s, StateSpace::biquad(b2, b1, b0, a1, a0));
        let mut a = Mat::zeros(2);
        a.set(0, 1, 1.0);
        a.set(1, 0, -a0);
        a.set(1, 1, -a1);
        assert_eq!(s.a, a);
        assert_eq!(s.b, vec![0.0, 1.0]);
        assert_eq!(s.c, vec![b0 - b2 * a0, b1 - b2 * a1]);
        assert_eq!(s.d, b2);
        assert_eq!(s.x, vec![0.0, 0.0]);
    }

    #[test]
    fn first_order_lag_step_response() {
        // 1/(τ s + 1): y = 1 − e^{−t/τ}, both as the named lag and as a
        // transfer function with a non-monic denominator.
        let tau = 0.25;
        let exact = |t: f64| -(-t / tau).exp_m1();
        check_step_response(StateSpace::first_order_lag(tau), 0.01, 200, exact);
        check_step_response(tf(&[1.0], &[tau, 1.0]), 0.01, 200, exact);
    }

    #[test]
    fn second_order_lag_step_response() {
        // ωn²/(s² + 2ζωn s + ωn²), ζ < 1:
        // y = 1 − e^{−ζωn t} (cos ωd t + ζ/√(1−ζ²) sin ωd t), ωd = ωn √(1−ζ²).
        let (wn, zeta): (f64, f64) = (6.0, 0.3);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let exact = |t: f64| {
            1.0 - (-zeta * wn * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
        };
        check_step_response(StateSpace::second_order_lag(wn, zeta), 0.005, 400, exact);
        check_step_response(
            tf(&[wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn]),
            0.005,
            400,
            exact,
        );
    }

    #[test]
    fn lead_over_double_pole_step_response() {
        // (1 + T s)/(s + p)²: Y(s) = (1 + T s)/(s (s + p)²) =
        // 1/(p² s) − 1/(p² (s+p)) + (T p − 1)/(p (s+p)²), so
        // y = (1 − e^{−pt})/p² + (T p − 1)/p · t e^{−pt}.
        for (t_lead, p) in [(0.5, 2.0), (2.0, 0.7)] {
            let exact =
                |t: f64| -(-p * t).exp_m1() / (p * p) + (t_lead * p - 1.0) / p * t * (-p * t).exp();
            check_step_response(tf(&[t_lead, 1.0], &[1.0, 2.0 * p, p * p]), 0.01, 300, exact);
            // The same function with every coefficient doubled.
            check_step_response(
                tf(&[2.0 * t_lead, 2.0], &[2.0, 4.0 * p, 2.0 * p * p]),
                0.01,
                300,
                exact,
            );
        }
    }

    #[test]
    fn third_order_and_biproper_step_responses() {
        // 1/(s+1)³: y = 1 − e^{−t} (1 + t + t²/2).
        check_step_response(tf(&[1.0], &[1.0, 3.0, 3.0, 1.0]), 0.02, 250, |t| {
            1.0 - (-t).exp() * (1.0 + t + 0.5 * t * t)
        });
        // (s + 3)/(s + 1), a feedthrough D = 1: y = 3 − 2 e^{−t}.
        let s = tf(&[1.0, 3.0], &[1.0, 1.0]);
        assert_eq!(s.d, 1.0);
        check_step_response(s, 0.02, 250, |t| 3.0 - 2.0 * (-t).exp());
        // A constant: no state.
        let g = tf(&[5.0], &[2.0]);
        assert_eq!(g.order(), 0);
        check_step_response(g, 0.1, 3, |_| 2.5);
    }

    #[test]
    fn transfer_function_frequency_response() {
        // (1 + T s)/(s + p)² at ω: |G| = √(1 + T²ω²)/(p² + ω²),
        // arg G = atan(Tω) − 2 atan(ω/p). Solved by elimination: 1e-12.
        let (t_lead, p, w) = (0.5, 2.0, 3.0);
        let (m, ph) = tf(&[t_lead, 1.0], &[1.0, 2.0 * p, p * p]).frequency_response(w);
        let exact_m = (1.0 + t_lead * t_lead * w * w).sqrt() / (p * p + w * w);
        let exact_ph = (t_lead * w).atan() - 2.0 * (w / p).atan();
        assert!((m - exact_m).abs() < 1e-12, "{m} vs {exact_m}");
        assert!((ph - exact_ph).abs() < 1e-12, "{ph} vs {exact_ph}");
    }

    #[test]
    fn transfer_function_errors() {
        use TransferFunctionError::*;
        let err = |n: &[f64], d: &[f64]| StateSpace::from_transfer_function(n, d).unwrap_err();
        assert_eq!(err(&[1.0], &[]), EmptyDenominator);
        assert_eq!(err(&[1.0], &[0.0, 1.0]), ZeroLeadingCoefficient);
        assert_eq!(
            err(&[1.0, 0.0, 0.0], &[1.0, 1.0]),
            NotProper {
                num_degree: 2,
                den_degree: 1
            }
        );
        assert_eq!(err(&[f64::NAN], &[1.0, 1.0]), NotFinite);
        assert!(err(&[1.0, 0.0, 0.0], &[1.0, 1.0])
            .to_string()
            .contains("not proper"));
    }

    #[test]
    fn series_and_output_integral() {
        // 1/(s+1) then 1/(s+2) is 1/((s+1)(s+2)): y = 1/2 − e^{−t} + e^{−2t}/2;
        // its output integral is t/2 − (1 − e^{−t}) + (1 − e^{−2t})/4.
        let series = tf(&[1.0], &[1.0, 1.0]).then(&tf(&[1.0], &[1.0, 2.0]));
        assert_eq!(series.order(), 2);
        let y = |t: f64| 0.5 - (-t).exp() + 0.5 * (-2.0 * t).exp();
        check_step_response(series.clone(), 0.01, 300, y);
        check_step_response(series.with_output_integral(), 0.01, 300, |t| {
            0.5 * t + (-t).exp_m1() - 0.25 * (-2.0 * t).exp_m1()
        });
    }

    #[test]
    fn steady_state_and_output_rate() {
        // (1 + T s)/(s + p)² at its equilibrium for u = 2: y = 2/p², y' = 0;
        // from rest with u = 1 held, y'(0) = C B = T (first Markov parameter).
        let (t_lead, p) = (0.5, 2.0);
        let mut s = tf(&[t_lead, 1.0], &[1.0, 2.0 * p, p * p]);
        assert_eq!(s.output_rate(1.0, 0.0), t_lead);
        s.set_steady_state(2.0);
        assert!((s.output(2.0) - 2.0 / (p * p)).abs() < 1e-15);
        assert!(s.output_rate(2.0, 0.0).abs() < 1e-15);
        s.reset();
        assert_eq!(s.x, vec![0.0, 0.0]);
    }
}
