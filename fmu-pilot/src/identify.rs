//! Identification of a linear system's roots from a sampled response
//! (Prony's linear prediction), used by the closed-loop tests of the pilot
//! with its plants (Adams & Goode 1969, eqs (9), (15), Fig. 12a): the
//! roots are read from simulated time histories, not from transfer
//! functions.

use nalgebra::{DMatrix, DVector};

/// A root s = σ + jω.
#[derive(Clone, Copy, Debug)]
pub struct Root {
    pub re: f64,
    pub im: f64,
}

impl Root {
    pub fn wn(&self) -> f64 {
        self.re.hypot(self.im)
    }
    pub fn zeta(&self) -> f64 {
        -self.re / self.wn()
    }
}

/// The roots of a linear system identified from its response `y` sampled
/// at `dt` (Prony's linear prediction): the differences d_k = y_{k+1} − y_k
/// (which removes a constant final value) obey d_{k+n} = Σ α_j d_{k+n−j}
/// for a system of order n driven by a held input; α by least squares
/// (SVD), the roots z of z^n − Σ α_j z^{n−j} as the eigenvalues of the
/// companion matrix, s = ln z / dt. Roots with Im s < 0 are dropped.
pub fn identify(y: &[f64], dt: f64, n: usize) -> Vec<Root> {
    if y.len() < 2 * n + 2 {
        return Vec::new();
    }
    let d: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
    let rows = d.len() - n;
    let mut a = DMatrix::zeros(rows, n);
    let mut b = DVector::zeros(rows);
    for k in 0..rows {
        for j in 1..=n {
            a[(k, j - 1)] = d[k + n - j];
        }
        b[k] = d[k + n];
    }
    let alpha = a
        .svd(true, true)
        .solve(&b, 1e-300)
        .unwrap_or_else(|_| DVector::zeros(n));
    let mut c = DMatrix::zeros(n, n);
    for j in 0..n {
        c[(0, j)] = alpha[j];
    }
    for i in 1..n {
        c[(i, i - 1)] = 1.0;
    }
    c.complex_eigenvalues()
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let s = z.ln() / dt;
            Root { re: s.re, im: s.im }
        })
        .collect()
}

/// The least-damped oscillatory root.
pub fn least_damped(roots: &[Root]) -> Option<Root> {
    roots
        .iter()
        .filter(|r| r.im > 1e-6)
        .min_by(|a, b| a.zeta().total_cmp(&b.zeta()))
        .copied()
}

/// The roots as text, `-1.2000±j3.0000, -0.9650`.
pub fn fmt_roots(roots: &[Root]) -> String {
    roots
        .iter()
        .map(|r| {
            if r.im.abs() < 1e-9 {
                format!("{:.4}", r.re)
            } else {
                format!("{:.4}±j{:.4}", r.re, r.im)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A known response, 2 + e^{−t} + 0.5 e^{−0.3 t} cos(2t + 0.4), gives
    /// back its roots −1 and −0.3 ± 2j (to 1e-9: the least-squares solve
    /// on 400 exact samples loses a few digits to conditioning).
    #[test]
    fn recovers_known_roots() {
        let dt = 0.05;
        let y: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 * dt;
                2.0 + (-t).exp() + 0.5 * (-0.3 * t).exp() * (2.0 * t + 0.4).cos()
            })
            .collect();
        let mut r = identify(&y, dt, 3);
        r.sort_by(|a, b| a.re.total_cmp(&b.re));
        println!("{}", fmt_roots(&r));
        assert_eq!(r.len(), 2);
        assert!((r[0].re + 1.0).abs() < 1e-9 && r[0].im.abs() < 1e-9);
        assert!((r[1].re + 0.3).abs() < 1e-9 && (r[1].im - 2.0).abs() < 1e-9);
        let m = least_damped(&r).expect("oscillatory");
        assert!((m.wn() - 0.3f64.hypot(2.0)).abs() < 1e-9);
    }
}
