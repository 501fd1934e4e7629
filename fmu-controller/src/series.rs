//! Small-argument forms of the elementary functions the controller
//! evaluates at every step (a phase advance, a forgetting factor): the
//! series to within an ulp or two of the library's functions at a fifth
//! to a third of their cost, and the library's functions outside the
//! ranges where the series are that accurate.

/// 1/(2k + 1) for k = 10, 9, …, 0: atan's series in t² from its last
/// term (compile-time constants: a loop dividing at run time is not
/// always unrolled and folded).
const ATAN_COEFFICIENTS: [f64; 11] = {
    let mut c = [0.0; 11];
    let mut i = 0;
    while i < 11 {
        c[i] = 1.0 / (21 - 2 * i) as f64;
        i += 1;
    }
    c
};

/// 1/k for k = 10, 9, …, 2: the exponential's nested series from its
/// last term.
const RECIPROCALS: [f64; 9] = {
    let mut r = [0.0; 9];
    let mut i = 0;
    while i < 9 {
        r[i] = 1.0 / (10 - i) as f64;
        i += 1;
    }
    r
};

/// atan2(y, x), for an angle below 0.2 rad from the series
/// atan t = Σ (−1)ᵏ t²ᵏ⁺¹/(2k + 1), t = y/x, whose terms from k = 11 on
/// are below 2e-17 of t there (0.04¹¹/23); otherwise, and for x ≤ 0,
/// from `f64::atan2`.
#[inline(always)]
pub fn atan2_small(y: f64, x: f64) -> f64 {
    if x > 0.0 && y.abs() <= 0.2 * x {
        let t = y / x;
        let t2 = t * t;
        let mut p = ATAN_COEFFICIENTS[0];
        for &c in &ATAN_COEFFICIENTS[1..] {
            p = c - t2 * p;
        }
        t * p
    } else {
        y.atan2(x)
    }
}

/// 1 − e^(−x): for 0 ≤ x ≤ 1/32 (a forgetting factor's step: h ω/(2π n)
/// at 1 ms is below 1e-2) from x(1 − x/2 (1 − x/3 (… (1 − x/10)))),
/// truncated below 1e-20 of the value ((1/32)⁹/10!); otherwise
/// −expm1(−x).
#[inline(always)]
pub fn one_minus_exp_neg(x: f64) -> f64 {
    if (0.0..=1.0 / 32.0).contains(&x) {
        let mut p = 1.0;
        for &r in &RECIPROCALS {
            p = 1.0 - x * r * p;
        }
        x * p
    } else {
        -(-x).exp_m1()
    }
}

/// e^(−x): 1 − [`one_minus_exp_neg`]`(x)`.
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    if (0.0..=1.0 / 32.0).contains(&x) {
        1.0 - one_minus_exp_neg(x)
    } else {
        (-x).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative difference in units of the value's ulp.
    fn ulps(got: f64, exact: f64) -> f64 {
        (got - exact).abs() / (f64::EPSILON * exact.abs())
    }

    /// The exponential's series against the library over their range and
    /// beyond (where they are the library's): within 2 ulp.
    #[test]
    fn exponential_series_are_the_library_functions() {
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..=20_000 {
            let x = 0.04 * f64::from(i) / 20_000.0;
            let (q, e) = (one_minus_exp_neg(x), exp_neg(x));
            if x > 1.0 / 32.0 {
                assert_eq!(q, -(-x).exp_m1());
                assert_eq!(e, (-x).exp());
                continue;
            }
            if x == 0.0 {
                assert_eq!((q, e), (0.0, 1.0));
                continue;
            }
            let (dq, de) = (ulps(q, -(-x).exp_m1()), ulps(e, (-x).exp()));
            worst = (worst.0.max(dq), worst.1.max(de));
            assert!(dq <= 2.0 && de <= 2.0, "x = {x}: {dq} and {de} ulp off");
        }
        println!(
            "1 − e^(−x) worst {} ulp, e^(−x) worst {} ulp",
            worst.0, worst.1
        );
    }
}
