//! Classical fourth-order Runge–Kutta step on a fixed-size state array. The
//! right-hand side is split into a time-dependent part (in the thrust stand,
//! the burn schedule of the coefficients M(t), J(t), C(t) of NAVWEPS Report
//! 8354 eqs (29), (54)-(55), and the disturbances), evaluated at the stage
//! times t, t + h/2 and t + h, and a state-dependent part. The two middle
//! stages share the time t + h/2, so the time-dependent part is evaluated
//! three times per step, not four; the arithmetic is exactly that of the
//! textbook formula.

/// One RK4 step of length `h` from (`t`, `y`) for y' = f(at(t), y).
///
/// `at(t)` is the time-dependent part of the right-hand side at time t,
/// `f(&at(t), y)` the derivative.
#[inline(always)]
pub fn rk4_step<const N: usize, C>(
    at: impl Fn(f64) -> C,
    f: impl Fn(&C, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    h: f64,
) -> [f64; N] {
    // y + k·s, element by element.
    let axpy = |k: &[f64; N], s: f64| -> [f64; N] { std::array::from_fn(|i| y[i] + k[i] * s) };
    let c_mid = at(t + 0.5 * h);
    let k1 = f(&at(t), y);
    let k2 = f(&c_mid, &axpy(&k1, 0.5 * h));
    let k3 = f(&c_mid, &axpy(&k2, 0.5 * h));
    let k4 = f(&at(t + h), &axpy(&k3, h));
    let w = h / 6.0;
    std::array::from_fn(|i| y[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_oscillator_is_fourth_order() {
        // y'' = -y from (1, 0): exact cos t. Halving h must cut the error ~16×.
        let run = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut y = [1.0, 0.0];
            for i in 0..n {
                y = rk4_step(|_| (), |_, y| [y[1], -y[0]], i as f64 * h, &y, h);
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

    #[test]
    fn time_dependent_part_is_sampled_at_the_stage_times() {
        // y' = t²: RK4 (Simpson) is exact for it.
        let y = rk4_step(|t| t * t, |c, _| [*c], 1.0, &[0.0], 0.5);
        let exact = (1.5f64.powi(3) - 1.0) / 3.0;
        assert!((y[0] - exact).abs() < 1e-15, "{} vs {exact}", y[0]);
    }
}
