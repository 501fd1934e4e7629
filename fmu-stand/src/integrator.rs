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
//! five times to a vector.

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

/// a·b, skipping the zeros of `a` (the structure's matrix has 6 of 16).
#[inline(always)]
fn mat_mul(a: &Mat, b: &Mat) -> Mat {
    let mut out = [[0.0; M]; M];
    for i in 0..M {
        for k in 0..M {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..M {
                    out[i][j] += aik * b[k][j];
                }
            }
        }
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
        let mut t = mat_mul(&b, &e);
        for (i, row) in t.iter_mut().enumerate() {
            for x in row.iter_mut() {
                *x *= f;
            }
            row[i] += 1.0;
        }
        e = t;
    }
    for _ in 0..squarings {
        e = mat_mul(&e, &e);
    }
    for i in 0..M {
        for j in 0..M {
            e[i][j] *= d[i] / d[j];
        }
    }
    e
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
