//! Each block against its transfer function; the comparator against the
//! properties of REFERENCE A2.
use fmu_controller::blocks::*;
use fmu_controller::phase_comparator::PhaseComparator;
use std::f64::consts::PI;

#[test]
fn integrator_ramp_exact_for_any_step() {
    for h in [1e-4_f64, 1e-3, 0.05] {
        let mut b = integrator(2.0);
        let n = (1.0 / h).round() as usize;
        let mut y = 0.0;
        for _ in 0..n {
            y = b.step_zoh(3.0, h);
        }
        println!("integrator 2/s, input 3 for 1 s, h = {h}: {y}");
        assert!((y - 6.0).abs() < 1e-9); // exact up to rounding
    }
}

#[test]
fn lead_compensation_step_and_frequency_response() {
    // Step response of (s+1)²/((s+11)(s+50)): y(t) = 1/550 + r11 e^{-11t} + r50 e^{-50t},
    // residues of (s+1)²/(s(s+11)(s+50)).
    let r11 = 100.0 / (-11.0 * 39.0);
    let r50 = 2401.0 / (-50.0 * -39.0);
    let mut b = lead_compensation();
    let h = 0.01;
    for k in 1..=50 {
        let y = b.step_zoh(1.0, h);
        let t = k as f64 * h;
        let exact = 1.0 / 550.0 + r11 * (-11.0 * t).exp() + r50 * (-50.0 * t).exp();
        assert!((y - exact).abs() < 1e-12, "t = {t}: {y} vs {exact}");
    }
    let (m, ph) = lead_compensation().frequency_response(3.0);
    let exact_m = 10.0 / ((121.0f64 + 9.0).sqrt() * (2500.0f64 + 9.0).sqrt());
    let exact_ph = 2.0 * 3.0f64.atan() - (3.0f64 / 11.0).atan() - (3.0f64 / 50.0).atan();
    println!(
        "lead at 3 rad/s: |G| {m:.6} (exact {exact_m:.6}), phase {ph:.6} (exact {exact_ph:.6})"
    );
    assert!((m - exact_m).abs() < 1e-12 && (ph - exact_ph).abs() < 1e-12);
}

#[test]
fn tach_minor_loop_ramp_response() {
    // K4 s(s+1)/(s+2)² on a ramp ω = t: Y = K4 (s+1)/(s (s+2)²)
    // y(t) = K4 [1/4 − 1/4 e^{−2t} + (1/2) t e^{−2t}].
    let k4 = 1e-2;
    let mut b = tach_minor_loop(k4);
    let h = 0.02;
    for k in 1..=100 {
        let t = k as f64 * h;
        let y = b.step_foh((k - 1) as f64 * h, t, h);
        let exact = k4 * (0.25 - 0.25 * (-2.0 * t).exp() + 0.5 * t * (-2.0 * t).exp());
        assert!((y - exact).abs() < 1e-12, "t = {t}: {y} vs {exact}");
    }
    let (m, _) = tach_minor_loop(k4).frequency_response(1e-6);
    assert!(m < 1e-7); // zero DC gain: the minor loop does not shift the speed
}

#[test]
fn preamp_is_a_gain() {
    let mut b = preamp(3e-3);
    assert_eq!(b.step_zoh(10.0, 0.1), 3e-2);
}

/// Runs the comparator on A = sin θ, B = cos θ, C = sin(θ − φ) at 17 Hz.
fn comparator_widths(phi: f64, h: f64) -> (u64, Vec<f64>) {
    let w = 2.0 * PI * 17.0;
    let mut c = PhaseComparator::new();
    let mut segs = Vec::new();
    let mut widths = Vec::new();
    let n = (1.0 / h).round() as usize;
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let (th0, th1) = (w * t0 + 0.3, w * t1 + 0.3);
        if c.step(th0, th1, (th0 - phi).sin(), (th1 - phi).sin(), &mut segs) > 0 {
            widths.push(c.last_width);
        }
    }
    (c.samples, widths)
}

#[test]
fn comparator_two_pulses_per_cycle_width_equals_phase_error() {
    for deg in [60.0, 80.0, 89.0, 95.0, 120.0] {
        let phi = deg * PI / 180.0;
        for h in [1e-4, 2e-3] {
            let (n, widths) = comparator_widths(phi, h);
            let mean = widths[1..].iter().sum::<f64>() / (widths.len() - 1) as f64;
            let worst = widths[1..]
                .iter()
                .map(|w| (w - (PI / 2.0 - phi)).abs())
                .fold(0.0, f64::max);
            println!("φ = {deg}°, h = {h}: {n} pulses in 1 s (17 Hz), mean width {:.4}°, worst error {:.2e}°",
                mean * 180.0 / PI, worst * 180.0 / PI);
            // 2 pulses per cycle (34 ± 1 in 1 s); width = 90° − φ (signed: positive below
            // resonance, i.e. φ < 90°) to within the linear interpolation of C (1e-3 rad at 2 ms).
            assert!((33..=35).contains(&n));
            assert!(worst < 1e-3);
        }
    }
}

#[test]
fn segment_integrals_match_fine_quadrature() {
    use fmu_controller::phase_tracker::segment_integrals;
    // z linear in θ over one step of 0.5 rad, partial window to 0.3 rad.
    let (th0, z0, th1, z1, tha) = (1.1_f64, 0.7, 1.6, -0.2, 1.4);
    let n = 200_000;
    let (mut iz, mut is, mut ic) = (0.0, 0.0, 0.0);
    let d = (tha - th0) / n as f64;
    for k in 0..n {
        // Midpoint rule, error O(d²) ≈ 1e-12.
        let th = th0 + (k as f64 + 0.5) * d;
        let z = z0 + (z1 - z0) * (th - th0) / (th1 - th0);
        iz += z * d;
        is += z * th.sin() * d;
        ic += z * th.cos() * d;
    }
    let (ez, es, ec) = segment_integrals(th0, z0, th1, z1, tha);
    println!(
        "segment integrals: {ez:.12} {es:.12} {ec:.12} vs quadrature {iz:.12} {is:.12} {ic:.12}"
    );
    assert!((ez - iz).abs() < 1e-10 && (es - is).abs() < 1e-10 && (ec - ic).abs() < 1e-10);
}

/// Phase error of the demodulator on z = a sin(θ − φ) + d0 + d1 t at 17 Hz
/// with a large phase advance per step.
fn demod_error(phi: f64, h: f64) -> f64 {
    use fmu_controller::phase_tracker::SynchronousDemodulator;
    let w = 2.0 * PI * 17.0;
    let mut dm = SynchronousDemodulator::new();
    let mut worst: f64 = 0.0;
    let n = (1.0 / h).round() as usize;
    for k in 0..=n {
        let t = k as f64 * h;
        let th = w * t + 0.3;
        // Offset 4× the amplitude, drifting (as the static sag of a burning motor).
        let z = 1e-3 * (th - phi).sin() + 4e-3 - 1e-3 * t;
        dm.update(t, th, z);
        if t > 0.2 {
            worst = worst.max((dm.phase_error - (PI / 2.0 - phi)).abs());
        }
    }
    worst
}

#[test]
fn demodulator_phase_independent_of_step() {
    for h in [1e-4, 2e-3, 5e-3] {
        for deg in [60.0, 89.0, 95.0] {
            let e = demod_error(deg * PI / 180.0, h);
            println!(
                "demodulator, φ = {deg}°, h = {h} (Δθ = {:.3} rad): worst phase error {e:.2e} rad",
                2.0 * PI * 17.0 * h
            );
            // Exact in-step integrals: what remains is the chord (linear
            // interpolation) error of the sinusoid itself, nearly the same
            // for I and Q, so the ratio keeps only an O(Δθ³) part (measured
            // 3.5e-5 rad at 0.21 rad, 5.8e-4 at 0.53 rad); 2e-3 rad = 0.11°.
            assert!(e < 2e-3, "h = {h}, φ = {deg}: {e}");
        }
    }
}
