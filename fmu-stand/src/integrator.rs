//! The stand's one-step method: Lawson's integrating-factor RK4 (Lawson
//! 1967) around the structure's frozen linear part.
//!
//! The structure of eqs (4)/(29) and (54)-(55) is linear in y = [Z, Z', ψ,
//! ψ'] with coefficients that vary slowly over the burn: y' = A(t) y + b.
//! Over a step [t, t + h] A is frozen at the midpoint, A_m = A(t + h/2),
//! and the step is RK4 on v = e^(−A_m (s − t)) y, whose right-hand side is
//! what A_m leaves: the force and the moment (generator, jetavator,
//! external), the drift (A(s) − A_m) y of the coefficients and, with the
//! power train, its coupling. At resonance that remainder turns with the
//! oscillation, so in the rotating frame it is nearly constant and the
//! fourth-order quadrature of it is accurate at ωh ≈ 0.1. The only
//! matrix function per step is E = e^(A_m h/2) ([`expm`], 4×4), applied
//! to a few vectors.
//!
//! A_m depends on time only through the burned-mass fraction b (and the
//! mass step), so on the internal grid E is a smooth function E(b) of one
//! variable. [`Interpolant`] holds it on a short interval of b as the
//! polynomial through its exact values at Chebyshev nodes, checked against
//! [`expm`] where its error is largest: a step costs a polynomial
//! evaluation instead of a matrix exponential.

use numerics::mul_fixed;

/// Number of structural states, [Z, Z', ψ, ψ'].
pub const M: usize = 4;
/// A 4×4 matrix, row-major.
pub type Mat = [[f64; M]; M];
/// A structural state vector.
pub type Vector = [f64; M];

/// m·v.
#[inline(always)]
pub fn mat_vec(m: &Mat, v: &Vector) -> Vector {
    let mut out = [0.0; M];
    for (o, row) in out.iter_mut().zip(m) {
        *o = row[0] * v[0] + row[1] * v[1] + row[2] * v[2] + row[3] * v[3];
    }
    out
}

/// e^a for a 4×4 `a`, with `d` the diagonal scaling (e.g. [1, ωz, 1, ωψ])
/// under which D⁻¹aD is balanced (all entries of the order of its
/// eigenvalues). Taylor series of D⁻¹aD, truncated where the bound
/// ‖a‖^k/k! of the next term is below 1e-16 (9 terms at ‖a‖ ≈ 0.06, a 1 ms
/// step of a 17 Hz mode), with scaling and squaring when its ∞-norm
/// exceeds 1/2.
pub fn expm(a: &Mat, d: &Vector) -> Mat {
    let mut b = [[0.0; M]; M];
    let mut norm = 0.0f64;
    for i in 0..M {
        let mut row = 0.0;
        for j in 0..M {
            b[i][j] = a[i][j] * d[j] / d[i];
            row += b[i][j].abs();
        }
        norm = norm.max(row);
    }
    let mut squarings = 0;
    while norm > 0.5 {
        norm *= 0.5;
        squarings += 1;
    }
    let scale = 0.5f64.powi(squarings);
    // Terms: the k-th is bounded by norm^k/k!.
    let mut terms = 1;
    let mut bound = norm;
    while bound > 1e-16 && terms < 30 {
        terms += 1;
        bound *= norm / terms as f64;
    }
    // Horner: I + b(I + b/2(I + b/3(…))).
    let mut e = [[0.0; M]; M];
    for (i, row) in e.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for k in (1..=terms).rev() {
        let f = scale / k as f64;
        let mut t = mul_fixed(&b, &e);
        for (i, row) in t.iter_mut().enumerate() {
            for x in row.iter_mut() {
                *x *= f;
            }
            row[i] += 1.0;
        }
        e = t;
    }
    for _ in 0..squarings {
        e = mul_fixed(&e, &e);
    }
    for i in 0..M {
        for j in 0..M {
            e[i][j] *= d[i] / d[j];
        }
    }
    e
}

/// Nodes of an [`Interpolant`] (degree 6).
pub const NODES: usize = 7;

/// The largest error of an [`Interpolant`] allowed, in the balanced
/// scaling of [`expm`] (entries of E of order 1): a few ulps, 20 times
/// the rounding of the evaluation itself (≈ 9e-16).
pub const INTERPOLATION_TOLERANCE: f64 = 2e-14;

/// A 4×4 matrix function F(b) on [lo, hi] as the degree-6 polynomial
/// through F at the 7 Chebyshev nodes of the interval, in monomials of
/// x = (b − mid)/half ∈ [−1, 1] (Horner).
///
/// The interpolation error is ω(x)·F⁽⁷⁾(ξ)/7! with ω(x) = T₇(x)/2⁶ the
/// nodal polynomial; |T₇| ≤ 1 reaches 1 at x = ±1, and on an interval
/// short against F's scale of variation F⁽⁷⁾ hardly changes across it, so
/// the error is largest at the two ends, where [`Interpolant::build`]
/// measures it.
#[derive(Clone, Debug, PartialEq)]
pub struct Interpolant {
    pub lo: f64,
    pub hi: f64,
    mid: f64,
    inv_half: f64,
    /// Monomial coefficients, highest degree first, each transposed: the
    /// layout in which the entry-by-entry Horner of [`Interpolant::eval`]
    /// compiles to whole-register operations where the result is used
    /// (and not to shuffles).
    coef: [Mat; NODES],
}

/// mᵀ.
#[inline(always)]
fn transposed(m: &Mat) -> Mat {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

impl Interpolant {
    /// The interpolant of `f` on [lo, hi] and its largest error at the two
    /// ends against `f` itself, each entry (i, j) weighted by
    /// `scale(b)[j] / scale(b)[i]` (the balancing of [`expm`]).
    pub fn build(
        lo: f64,
        hi: f64,
        f: impl Fn(f64) -> Mat,
        scale: impl Fn(f64) -> Vector,
    ) -> (Self, f64) {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let n = NODES;
        let node = |j: usize, k: usize| {
            (j as f64 * (2 * k + 1) as f64 * std::f64::consts::PI / (2 * n) as f64).cos()
        };
        let values: [Mat; NODES] = std::array::from_fn(|k| f(mid + half * node(1, k)));
        // Chebyshev coefficients c_j = (2/n) Σ_k F(x_k) T_j(x_k) (c_0 halved),
        // T_j(x_k) = cos(j·θ_k), then T_j in monomials (T_{j+1} = 2x T_j − T_{j−1}).
        let mut t = [[0.0f64; NODES]; NODES]; // t[j][m]: coefficient of x^m in T_j
        t[0][0] = 1.0;
        t[1][1] = 1.0;
        for j in 1..n - 1 {
            for m in 0..n {
                let up = if m > 0 { 2.0 * t[j][m - 1] } else { 0.0 };
                t[j + 1][m] = up - t[j - 1][m];
            }
        }
        let mut mono = [[[0.0; M]; M]; NODES]; // mono[m]: coefficient of x^m
        for (j, tj_mono) in t.iter().enumerate() {
            let w = if j == 0 { 1.0 } else { 2.0 } / n as f64;
            let mut c = [[0.0; M]; M];
            for (k, v) in values.iter().enumerate() {
                let tj = node(j, k);
                for (cr, vr) in c.iter_mut().zip(v) {
                    for (ce, ve) in cr.iter_mut().zip(vr) {
                        *ce += w * tj * ve;
                    }
                }
            }
            for (mm, &tjm) in mono.iter_mut().zip(tj_mono) {
                if tjm != 0.0 {
                    for (mr, cr) in mm.iter_mut().zip(&c) {
                        for (me, ce) in mr.iter_mut().zip(cr) {
                            *me += tjm * ce;
                        }
                    }
                }
            }
        }
        let mut coef = [[[0.0; M]; M]; NODES];
        for (m, c) in mono.into_iter().enumerate() {
            coef[n - 1 - m] = transposed(&c);
        }
        let p = Interpolant {
            lo,
            hi,
            mid,
            inv_half: 1.0 / half,
            coef,
        };
        let mut worst = 0.0f64;
        for b in [lo, hi] {
            let (exact, approx, d) = (f(b), p.eval(b), scale(b));
            for i in 0..M {
                for j in 0..M {
                    worst = worst.max((approx[i][j] - exact[i][j]).abs() * d[j] / d[i]);
                }
            }
        }
        (p, worst)
    }

    /// The interpolant at `b` (Horner, entry by entry).
    #[inline(always)]
    pub fn eval(&self, b: f64) -> Mat {
        let x = (b - self.mid) * self.inv_half;
        let mut e = self.coef[0];
        for c in &self.coef[1..] {
            for (er, cr) in e.iter_mut().zip(c) {
                for (ee, ce) in er.iter_mut().zip(cr) {
                    *ee = *ee * x + ce;
                }
            }
        }
        transposed(&e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e^(At) of the damped oscillator z'' + 2ζω z' + ω² z = 0 in closed form.
    fn oscillator(w: f64, zeta: f64, t: f64) -> [[f64; 2]; 2] {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let s = zeta * w;
        let e = (-s * t).exp();
        let (sn, cs) = (wd * t).sin_cos();
        [
            [e * (cs + s / wd * sn), e * sn / wd],
            [-e * w * w / wd * sn, e * (cs - s / wd * sn)],
        ]
    }

    #[test]
    fn exponential_matches_the_closed_form() {
        for (w, zeta, t) in [(106.0, 0.01, 5e-4), (68.0, 0.3, 5e-3), (106.0, 0.01, 0.1)] {
            let mut a = [[0.0; M]; M];
            a[0][1] = 1.0;
            a[1][0] = -w * w;
            a[1][1] = -2.0 * zeta * w;
            a[2][3] = 1.0;
            a[3][2] = -4.0 * w * w;
            for row in a.iter_mut() {
                for x in row.iter_mut() {
                    *x *= t;
                }
            }
            let e = expm(&a, &[1.0, w, 1.0, 2.0 * w]);
            let z = oscillator(w, zeta, t);
            let p = oscillator(2.0 * w, 0.0, t);
            let mut worst = 0.0f64;
            for i in 0..2 {
                for j in 0..2 {
                    let scale = [1.0, w][i] / [1.0, w][j];
                    worst = worst.max((e[i][j] - z[i][j]).abs() / scale);
                    let scale = [1.0, 2.0 * w][i] / [1.0, 2.0 * w][j];
                    worst = worst.max((e[2 + i][2 + j] - p[i][j]).abs() / scale);
                }
            }
            assert_eq!(e[0][2], 0.0);
            println!("w = {w}, zeta = {zeta}, t = {t}: largest scaled error {worst:.2e}");
            // A few ulps, times the squarings' growth at ωt = 10.
            assert!(worst < 1e-13, "{worst}");
        }
    }
}
