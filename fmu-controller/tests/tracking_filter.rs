//! The tracking high-pass (`tracking_filter`): the filtered displacement
//! keeps its phase relative to the identically filtered references
//! exactly, at any phase advance per step; content far below the drive
//! frequency is rejected as designed. Each test prints its figures.
use fmu_controller::tracking_filter::TrackingFilter;
use nalgebra::Complex;

/// Runs the filter on z = sin(θ − φ) + b·sin(ν θ) sampled every `dth`
/// [rad of θ] for `cycles` drive cycles; returns, over the last half of the
/// run, the worst |zf − r sin(θf − φ)| / r (r = |filtered references|,
/// θf their phase) with b = 0, or the amplitude of zf relative to r.
fn run(order: u32, corner: f64, dth: f64, phi: f64, b: f64, nu: f64, cycles: f64) -> f64 {
    let mut f = TrackingFilter::new(order, corner);
    let z = |th: f64| (th - phi).sin() + b * (nu * th).sin();
    let n = (cycles * 2.0 * std::f64::consts::PI / dth).round() as usize;
    f.settle(z(0.0), 0.0);
    let mut worst: f64 = 0.0;
    let mut amp: f64 = 0.0;
    let mut r_last = 1.0;
    for k in 0..n {
        let (t0, t1) = (k as f64 * dth, (k + 1) as f64 * dth);
        let (zf, sf, cf) = f.step(
            (z(t0), z(t1)),
            (t0.sin(), t1.sin()),
            (t0.cos(), t1.cos()),
            dth,
        );
        if k > n / 2 {
            let r = sf.hypot(cf);
            let thf = sf.atan2(cf);
            worst = worst.max((zf - r * (thf - phi).sin()).abs() / r);
            amp = amp.max(zf.abs());
            r_last = r;
        }
    }
    if b == 0.0 {
        worst
    } else {
        amp / r_last
    }
}

#[test]
fn relative_phase_preserved_at_any_step() {
    for dth in [0.01, 0.1, 0.3, 0.6] {
        let worst = run(3, 0.5, dth, 1.2, 0.0, 0.0, 40.0);
        println!("tracking high-pass 3 x 0.5, Δθ = {dth} rad per step: worst |zf − r sin(θf − φ)|/r = {worst:.2e}");
        // The references pass the same discrete system as z, so a sinusoid
        // at the drive frequency keeps its phase behind them to rounding
        // (at Δθ = 0.6 the discretization alone turns both by ≈ 0.04 rad).
        assert!(worst < 1e-9, "Δθ {dth}: {worst:e}");
    }
}

#[test]
fn low_frequency_rejection_as_designed() {
    let h = |nu: f64| {
        let s = Complex::new(0.0, nu);
        (s / (s + 0.5)).powu(3).norm()
    };
    // 1 and 2 cps at the live 10.88 cps; 2 cps at the burnout 16.88 cps.
    for nu in [1.0 / 10.88, 2.0 / 10.88, 2.0 / 16.88] {
        let measured = run(3, 0.5, 0.05, 0.0, 1.0, nu, 60.0);
        // The drive-frequency component is 1 before the filter: its output
        // amplitude is r; a far content of amplitude 1 comes out ≈ |H(ν)|/|H(1)|
        // plus the residual of the sinusoid (bounded by its own amplitude).
        let expected = h(nu) / h(1.0);
        println!(
            "content at ν = {nu:.3} of the drive frequency: passed {measured:.4} against the drive frequency \
             (|H(ν)/H(1)| = {expected:.4}, rejection {:.1}x)",
            1.0 / expected
        );
        // |zf|/r ≤ 1 + |H(ν)/H(1)|: the sum of the two components' peaks.
        assert!(measured <= 1.0 + expected * 1.01);
        assert!(measured >= 1.0 - expected * 1.01);
    }
}

/// Why a high-pass: for the same rejection of 1-2 cps a band-pass centred
/// on the drive frequency needs several times the envelope lag (the delay
/// the phase loop sees). Printed for the record; asserted: the default
/// rejects 2 cps at the live frequency more than 3× better than the
/// band-pass Q 1 with less lag, and its lag, phase and gain are the
/// filter's own figures.
#[test]
fn design_comparison() {
    type C = Complex<f64>;
    let lag = |g: &dyn Fn(f64) -> C| {
        let d = 1e-6;
        -(g(1.0 + d) / g(1.0 - d)).arg() / (2.0 * d)
    };
    let hp = |n: u32, a: f64| move |nu: f64| (C::new(0.0, nu) / (C::new(0.0, nu) + a)).powu(n);
    let bp = |q: f64| {
        move |nu: f64| {
            let s = C::new(0.0, nu);
            (s / q) / (s * s + s / q + 1.0)
        }
    };
    let nu2 = 2.0 / 10.88;
    type Response = Box<dyn Fn(f64) -> C>;
    let designs: Vec<(String, Response)> = vec![
        ("band-pass Q 1".into(), Box::new(bp(1.0))),
        ("band-pass Q 5".into(), Box::new(bp(5.0))),
        ("high-pass 2 x 0.5".into(), Box::new(hp(2, 0.5))),
        ("high-pass 3 x 0.5 (default)".into(), Box::new(hp(3, 0.5))),
        ("high-pass 4 x 0.7".into(), Box::new(hp(4, 0.7))),
    ];
    for (name, g) in &designs {
        let rej = (g(1.0) / g(nu2)).norm();
        println!(
            "{name}: envelope lag {:.2} rad of θ ({:.1} ms at 10.88 cps), rejects 2 cps {rej:.1}x, 1 cps {:.1}x",
            lag(g.as_ref()),
            1e3 * lag(g.as_ref()) / (2.0 * std::f64::consts::PI * 10.88),
            (g(1.0) / g(1.0 / 10.88)).norm()
        );
    }
    let def = hp(3, 0.5);
    let f = TrackingFilter::new(3, 0.5);
    assert!((lag(&def) - f.lag).abs() < 1e-6);
    assert!((g_phase(&def) - f.phase).abs() < 1e-12);
    assert!((def(1.0).norm() - f.gain).abs() < 1e-12);
    let q1 = bp(1.0);
    assert!((def(1.0) / def(nu2)).norm() > 3.0 * (q1(1.0) / q1(nu2)).norm());
    assert!(lag(&def) < lag(&q1));
}

fn g_phase(g: &dyn Fn(f64) -> Complex<f64>) -> f64 {
    g(1.0).arg()
}
