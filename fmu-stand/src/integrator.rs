//! Classical fourth-order Runge–Kutta step on a nalgebra state vector. The
//! right-hand side is evaluated at the stage times, so time-varying
//! coefficients (M(t), J(t), C(t) of eqs (29), (54)-(55)) are sampled where
//! RK4 needs them.

use nalgebra::SVector;

/// One RK4 step of length `h` from (`t`, `y`) for y' = f(t, y).
pub fn rk4_step<const N: usize>(
    f: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &(y + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(y + k2 * (0.5 * h)));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn harmonic_oscillator_is_fourth_order() {
        // y'' = -y from (1, 0): exact cos t. Halving h must cut the error ~16×.
        let run = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut y = Vector2::new(1.0, 0.0);
            for i in 0..n {
                y = rk4_step(|_, y| Vector2::new(y[1], -y[0]), i as f64 * h, &y, h);
            }
            (y[0] - 1.0f64.cos()).abs()
        };
        let (e1, e2) = (run(0.1), run(0.05));
        println!(
            "RK4 error h=0.1: {e1:.3e}, h=0.05: {e2:.3e}, ratio {:.2}",
            e1 / e2
        );
        // Ratio 16 for an exact 4th-order method; 14..18 allows the h⁵ term.
        assert!((14.0..18.0).contains(&(e1 / e2)));
    }
}
