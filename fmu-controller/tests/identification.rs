//! The mass identification of mode 4 (`identification`) on synthetic
//! signals with a known answer: the steady response of a frozen 2-DOF stand
//! (eqs 54-55 with the A10 ignition coefficients) to a drive tone and a
//! probe tone, computed in closed form from the 2×2 complex system.

use fmu_controller::identification::{heave_pitch, IdentificationConfig, MassEstimator, Sample};
use nalgebra::Complex;
use std::f64::consts::PI;

/// The stand: M, C, K, Kc, Cc (translation) and J, Cψ, Kψ (pitch), SI.
#[derive(Clone, Copy)]
struct Stand {
    m: f64,
    c: f64,
    k: f64,
    kc: f64,
    cc: f64,
    j: f64,
    cp: f64,
    kp: f64,
}

const LBF: f64 = 4.448_221_615_260_5;
const FT: f64 = 0.3048;
const SLUG: f64 = LBF / FT;

/// The A10 table at ignition (7e5 lbf coupling).
fn ignition() -> Stand {
    Stand {
        m: 783.37 * SLUG,
        c: 500.0 * LBF / FT,
        k: 3.72e6 * LBF / FT,
        kc: 7.0e5 * LBF,
        cc: -1500.0 * LBF,
        j: 11_590.0 * SLUG * FT * FT,
        cp: 20_000.0 * LBF * FT,
        kp: 5.92e7 * LBF * FT,
    }
}

/// (Ẑ, Ψ̂) for a unit force at the c.g. at ω.
fn response(s: &Stand, w: f64) -> (Complex<f64>, Complex<f64>) {
    let jw = Complex::new(0.0, w);
    let a11 = Complex::new(s.k - s.m * w * w, 0.0) + jw * s.c;
    let a12 = Complex::new(s.kc, 0.0) + jw * s.cc;
    let a22 = Complex::new(s.kp - s.j * w * w, 0.0) + jw * s.cp;
    let det = a11 * a22 - a12 * a12;
    (a22 / det, -a12 / det)
}

const L: f64 = 4.0 * FT;

struct Run {
    mass: f64,
    std: f64,
    theta: [f64; 8],
}

/// Runs the estimator for `t_end` on the two-tone response sampled every
/// `h`, with sensor noise `noise` (m, std per sensor; seeded).
fn run(s: &Stand, h: f64, t_end: f64, noise: f64, seed: u64) -> Run {
    let w1 = (s.k / s.m).sqrt() * 1.01;
    let w2 = 1.07 * w1;
    let (f1, f2) = (900.0, 900.0);
    let (z1, p1) = response(s, w1);
    let (z2, p2) = response(s, w2);
    let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut gauss = move || {
        let mut u = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            ((rng >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    };
    let mut sample = |t: f64| {
        let e1 = Complex::from_polar(1.0, w1 * t - PI / 2.0);
        let e2 = Complex::from_polar(1.0, w2 * t - PI / 2.0);
        // force = f1 sin(w1 t) + f2 sin(w2 t): phasors f·e^(i(wt − π/2)).
        let z = (z1 * e1 * f1 + z2 * e2 * f2).re;
        let p = (p1 * e1 * f1 + p2 * e2 * f2).re;
        let (zf, zr) = (z - L * p + noise * gauss(), z + L * p + noise * gauss());
        let (z, pitch) = heave_pitch(zf, zr, L, L);
        Sample {
            z,
            pitch,
            force_smooth: f1 * (w1 * t).sin() + f2 * (w2 * t).sin(),
            force_held: 0.0,
            reference: [
                (w1 * t).sin(),
                (w1 * t).cos(),
                (w2 * t).sin(),
                (w2 * t).cos(),
            ],
        }
    };
    let cfg = IdentificationConfig {
        k: s.k,
        l_front: L,
        l_rear: L,
        w_min: 2.0 * PI * 8.0,
        w_max: 2.0 * PI * 20.0,
        w_start: 2.0 * PI * 10.0,
        memory: 0.24,
        probe_ratio: 1.07,
    };
    let mut est = MassEstimator::new(cfg, 0.0, sample(0.0));
    let n = (t_end / h).round() as usize;
    let mut e = Default::default();
    for i in 1..=n {
        e = est.update(h, sample(i as f64 * h));
    }
    let e: fmu_controller::identification::Estimate = e;
    Run {
        mass: e.mass,
        std: e.mass_std,
        theta: e.theta,
    }
}

#[test]
fn noise_free_two_tone_response_gives_the_coefficients() {
    let s = ignition();
    // At 1 ms the linear interpolation's images at 2π/h ± ω (not
    // consistent with the equation; they alias back onto the tones) leave
    // a bias ≈ Σ L(ω + m·2π/h)/L(ω) ∝ (ωc h)⁴, ωc the filter's corner:
    // 5e-7 here; bound 2e-6 (it was 6e-6 with the corner at 2 ω_max).
    let coarse = run(&s, 1e-3, 6.0, 0.0, 1);
    println!("h = 1 ms: M {:+.2e} relative", (coarse.mass - s.m) / s.m);
    assert!(((coarse.mass - s.m) / s.m).abs() < 2e-6);
    let r = run(&s, 2.5e-4, 6.0, 0.0, 1);
    let rel = |a: f64, b: f64| (a - b) / b;
    println!(
        "M {:.9e} (true {:.9e}, {:+.2e}); C {:+.2e}, Kc {:+.2e}, Cc {:+.2e} relative; rates {:.2e} {:.2e} {:.2e} {:.2e}; std {:.2e} kg",
        r.mass,
        s.m,
        rel(r.mass, s.m),
        rel(r.theta[2], s.c),
        rel(r.theta[4], s.kc),
        rel(r.theta[6], s.cc),
        r.theta[1],
        r.theta[3],
        r.theta[5],
        r.theta[7],
        r.std
    );
    // The equations hold exactly between the sampled, linearly interpolated
    // signals (the interpolation scales each tone alike on both sides), but
    // for the images (1/256 of those at 1 ms).
    assert!(rel(r.mass, s.m).abs() < 1e-6);
    assert!(rel(r.theta[2], s.c).abs() < 1e-4);
    assert!(rel(r.theta[4], s.kc).abs() < 1e-4);
    assert!(rel(r.theta[6], s.cc).abs() < 1e-3);
}

#[test]
fn with_sensor_noise_the_error_is_within_the_reported_uncertainty() {
    let s = ignition();
    // Noise 0.3 % of the heave amplitude of the drive tone.
    let w1 = (s.k / s.m).sqrt() * 1.01;
    let amp = response(&s, w1).0.norm() * 900.0;
    let noise = 3e-3 * amp;
    let runs: Vec<Run> = (0..24).map(|k| run(&s, 1e-3, 4.0, noise, k + 1)).collect();
    let errs: Vec<f64> = runs.iter().map(|r| r.mass - s.m).collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    let mean_std = runs.iter().map(|r| r.std).sum::<f64>() / runs.len() as f64;
    let within = runs
        .iter()
        .zip(&errs)
        .filter(|(r, e)| e.abs() <= 2.0 * r.std)
        .count();
    println!(
        "noise {noise:.2e} m: rms error {:.3e} kg ({:.4} %), mean reported std {:.3e} kg, ratio {:.2}; {within}/24 within 2 std",
        rms,
        100.0 * rms / s.m,
        mean_std,
        mean_std / rms
    );
    // Consistent: at least 20 of 24 within two reported standard deviations
    // (a calibrated Gaussian gives 22.9 on average, 20 or more with
    // probability 0.97), and the reported value not more than 3× the
    // actual scatter (the batch estimate of the coloured residual's
    // spectrum is conservative, not blind).
    assert!(within >= 20, "{within}/24 within 2 std");
    assert!(
        mean_std < 3.0 * rms,
        "reported {mean_std:.3e} vs actual {rms:.3e}"
    );
}
