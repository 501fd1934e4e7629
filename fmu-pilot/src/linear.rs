//! The multi-loop pilot of Fig. 2 (Adams & Goode 1969, eqs (9), (13)/(14),
//! REFERENCE B4) as one linear system for closed-loop eigenvalue analysis,
//! built from the same blocks [`crate::multi_loop`] steps:
//!
//!   θ_raw = Kx (1 + Tx s)/(1 + Tl s) (x_command − x),
//!   δ = Kp (1 + T s)/(s + p)² (N·θ_raw − θ),
//!
//! about a constant x_command, with the lead formed on the measured
//! velocity (e' = −x'), so the system is proper in the inputs [x, x', θ].
//! N scales the outer loop: 1 within the pitch limit; the describing
//! function of the limit, N(A) = (2/π)[asin(L/A) + (L/A)√(1 − (L/A)²)] ∈
//! (0, 1] for a θ_raw swinging with amplitude A > L, where it saturates.

use nalgebra::{DMatrix, DVector};

use crate::params::PilotParams;
use crate::transfer::{lag, lead_double_pole, StateSpace};

/// A linear system x' = A x + B u, y = C x + D u.
#[derive(Clone, Debug, PartialEq)]
pub struct Lti {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// The describing function of a symmetric limit at ±`limit` for a sine
/// of amplitude `amplitude` (1 when the sine stays within the limit).
pub fn limit_describing_function(limit: f64, amplitude: f64) -> f64 {
    if amplitude <= limit {
        return 1.0;
    }
    let r = limit / amplitude;
    2.0 / std::f64::consts::PI * (r.asin() + r * (1.0 - r * r).sqrt())
}

fn block_matrices(s: &StateSpace) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
    let n = s.order();
    (
        DMatrix::from_fn(n, n, |i, j| s.a.get(i, j)),
        DVector::from_column_slice(&s.b),
        DVector::from_column_slice(&s.c),
        s.d,
    )
}

/// The multi-loop pilot of `p` with its outer loop scaled by `outer_scale`
/// (N above): inputs [x, x', θ] (m, m/s, rad), output δ (rad/s); states
/// the outer lag's (none for Tl = 0), then the inner pilot's two.
pub fn multi_loop(p: &PilotParams, outer_scale: f64) -> Lti {
    let (al, bl, cl, dl) = block_matrices(&lag(p.outer_lag));
    let (ai, bi, ci, di) =
        block_matrices(&lead_double_pole(p.inner.gain, p.inner.lead, p.inner.pole));
    let (nl, ni) = (al.nrows(), ai.nrows());
    let n = nl + ni;
    // The lag's input: Kx (e + Tx e') = −Kx (x + Tx x') about the command.
    let kx = p.outer_gain;
    let u_lag = [-kx, -kx * p.outer_lead, 0.0];
    // The inner pilot's input: N θ_raw − θ, θ_raw = cl·xl + dl·u_lag.
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 3);
    a.view_mut((0, 0), (nl, nl)).copy_from(&al);
    a.view_mut((nl, nl), (ni, ni)).copy_from(&ai);
    for i in 0..ni {
        for j in 0..nl {
            a[(nl + i, j)] = bi[i] * outer_scale * cl[j];
        }
    }
    for k in 0..3 {
        for i in 0..nl {
            b[(i, k)] = bl[i] * u_lag[k];
        }
        let theta = if k == 2 { -1.0 } else { 0.0 };
        for i in 0..ni {
            b[(nl + i, k)] = bi[i] * (outer_scale * dl * u_lag[k] + theta);
        }
    }
    let mut c = DMatrix::zeros(1, n);
    let mut d = DMatrix::zeros(1, 3);
    for j in 0..nl {
        c[(0, j)] = di * outer_scale * cl[j];
    }
    for j in 0..ni {
        c[(0, nl + j)] = ci[j];
    }
    for k in 0..3 {
        let theta = if k == 2 { -1.0 } else { 0.0 };
        d[(0, k)] = di * (outer_scale * dl * u_lag[k] + theta);
    }
    Lti { a, b, c, d }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describing_function_limits() {
        assert_eq!(limit_describing_function(1.0, 0.5), 1.0);
        assert!((limit_describing_function(1.0, 1.0 + 1e-12) - 1.0).abs() < 1e-5);
        // Large amplitude: 4L/(πA).
        let n = limit_describing_function(1.0, 1e4);
        assert!((n / (4.0 / (std::f64::consts::PI * 1e4)) - 1.0).abs() < 1e-6);
    }
}
