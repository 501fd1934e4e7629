//! The 1963 power train (actuator 1): mag-amp lag + DC motor eqs (71)-(73)
//! time constants, the drive_current ↔ speed contract, and the eccentric
//! weights' F0 ∝ ω² (eqs 19-20, 23).

mod common;
use common::*;
use fmu_stand::params::{DRIVE_CURRENT_LIVE, MOTOR_INERTIA_PRINTED, OMEGA_BURNOUT, OMEGA_LIVE};
use fmu_stand::Var;

/// Steady speed for a current: Em = gain·i = K·ω (no load, B = 0).
fn unloaded_speed(i: f64) -> f64 {
    3000.0 * i / 1.68
}

/// Power train only (no unbalance, so no load torque), started at the
/// live speed and stepped to the carcass-speed current at t = 0.
fn step_response(
    setup: impl FnOnce(&mut fmi2::Values),
    h: f64,
    n: usize,
) -> (Vec<(f64, f64)>, f64, f64) {
    let i1 = OMEGA_BURNOUT * 1.68 / 3000.0;
    let mut sim = Sim::new(|v| {
        v.set_integer(Var::Actuator_, 1);
        frozen_live(v);
        v.set_real(Var::Unbalance, 0.0);
        setup(v);
    });
    let w0 = sim.real(Var::DriveSpeed);
    sim.values.set_real(Var::DriveCurrent, i1);
    let mut trace = vec![(0.0, w0)];
    sim.run(h, n, |s| trace.push((s.time, s.real(Var::DriveSpeed))));
    (trace, w0, unloaded_speed(i1))
}

/// Time constant from a log-linear least-squares fit of ln(w1 − w) over
/// [t_a, t_b] (first-order tail).
fn fit_tau(trace: &[(f64, f64)], w1: f64, t_a: f64, t_b: f64) -> f64 {
    let pts: Vec<(f64, f64)> = trace
        .iter()
        .filter(|(t, _)| *t >= t_a && *t <= t_b)
        .map(|&(t, w)| (t, (w1 - w).ln()))
        .collect();
    let n = pts.len() as f64;
    let (st, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mt, my) = (st / n, sy / n);
    let (num, den) = pts.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mt) * (p.1 - my), a.1 + (p.0 - mt).powi(2))
    });
    -den / num
}

#[test]
fn start_speed_and_current_contract() {
    println!(
        "drive_current for live {:.4} mA, for carcass {:.4} mA",
        1e3 * DRIVE_CURRENT_LIVE,
        1e3 * OMEGA_BURNOUT * 1.68 / 3000.0
    );
    // Contract: 3000 V/A, K = 1.68 → 68.36 rad/s ↔ 38.3 mA, 106.06 ↔ 59.4 mA.
    assert!((DRIVE_CURRENT_LIVE - 0.0383).abs() < 5e-5);
    assert!((OMEGA_BURNOUT * 1.68 / 3000.0 - 0.0594).abs() < 5e-5);
    let sim = Sim::new(|v| v.set_integer(Var::Actuator_, 1));
    assert_eq!(sim.real(Var::DriveSpeed), OMEGA_LIVE);
    assert!((sim.real(Var::DriveCurrentPerSpeed) - 1.68 / 3000.0).abs() < 1e-15);
}

#[test]
fn motor_time_constant_is_0_1_s() {
    // Mag-amp lag made negligible (1e-4 s) to see the motor alone; internal
    // step 2e-5 s to resolve that lag.
    let (trace, w0, w1) = step_response(
        |v| {
            v.set_real(Var::MagampTimeConstant, 1e-4);
            v.set_real(Var::InternalStep, 2e-5);
        },
        1e-3,
        600,
    );
    let tau = fit_tau(&trace, w1, 0.02, 0.5);
    println!("motor alone: speed {w0:.3} -> {w1:.3} rad/s, fitted time constant {tau:.5} s (Ra J/K^2 = 0.1 s)");
    // The 1e-4 s mag-amp lag only shifts the tail in time, not its slope;
    // integration error ~1e-10. 0.2 % covers the fit over a finite window.
    assert!((tau / 0.1 - 1.0).abs() < 2e-3);
    // No load: the final speed is gain·i/K.
    assert!((trace.last().map(|p| p.1).unwrap_or(0.0) / w1 - 1.0).abs() < 1e-2);

    let (trace, _, w1) = step_response(
        |v| {
            v.set_real(Var::MagampTimeConstant, 1e-4);
            v.set_real(Var::InternalStep, 2e-5);
            v.set_real(Var::MotorInertia, MOTOR_INERTIA_PRINTED);
        },
        1e-3,
        2000,
    );
    let tau = fit_tau(&trace, w1, 0.05, 1.5);
    println!("with the printed J = 0.71 slug.ft2 (SI): fitted time constant {tau:.4} s");
    // SI: 0.86·0.9626/1.68² = 0.2933 s.
    assert!((tau - 0.2933).abs() < 2e-3);
}

#[test]
fn power_train_step_is_two_equal_lags() {
    // Defaults: mag-amp 0.1 s and motor 0.1 s: θ'/i = (gain/K)/((0.1s+1)²),
    // step response 1 − (1 + t/τ)e^(−t/τ).
    let (trace, w0, w1) = step_response(|_| {}, 1e-3, 1500);
    let tau = 0.1;
    let mut worst = 0.0f64;
    let mut t63 = f64::NAN;
    for w in trace.windows(2) {
        let (t, x) = w[1];
        let y = (x - w0) / (w1 - w0);
        let expected = 1.0 - (1.0 + t / tau) * (-t / tau).exp();
        worst = worst.max((y - expected).abs());
        let y_prev = (w[0].1 - w0) / (w1 - w0);
        if t63.is_nan() && y >= 0.632_120_6 {
            t63 = w[0].0 + (t - w[0].0) * (0.632_120_6 - y_prev) / (y - y_prev);
        }
    }
    println!(
        "mag-amp + motor: max deviation from 1-(1+t/tau)e^(-t/tau) {worst:.2e}; 63 % at {t63:.4} s"
    );
    // Linear 2nd-order system: the mag-amp lag in closed form, the motor by
    // RK4 at h/τ = 1e-2: error ~1e-11; 1e-6 margin.
    assert!(worst < 1e-6);
    // 2.1462 τ: the report's "power train time constant ≈ 200 ms" (p. 9).
    assert!((t63 - 0.21462).abs() < 1e-3);
}

#[test]
fn eccentric_force_scales_with_speed_squared() {
    let mut f0 = Vec::new();
    for omega in [OMEGA_LIVE, OMEGA_BURNOUT] {
        let i = omega * 1.68 / 3000.0;
        let mut sim = Sim::new(|v| {
            v.set_integer(Var::Actuator_, 1);
            frozen_burnout(v);
            v.set_real(Var::DriveCurrent, i);
            v.set_real(Var::DriveSpeedStart, omega);
        });
        sim.settle(1e-3, 2.0);
        let mut mean_w2 = 0.0;
        let n = 10_000;
        let mut fit = Fit::default();
        sim.run(1e-4, n, |s| {
            mean_w2 += s.real(Var::DriveSpeed).powi(2) / n as f64;
            fit.add(
                s.real(Var::ForceSin),
                s.real(Var::ForceCos),
                s.real(Var::Force),
            );
        });
        let (amp, _) = fit.solve();
        let speed = mean_w2.sqrt();
        println!(
            "current {:.3} mA: speed {speed:.4} rad/s (unloaded {:.4}), F0 = {:.3} lbf, F0/w^2 = {:.6} slug.ft",
            i * 1e3,
            unloaded_speed(i),
            amp / LBF,
            amp / mean_w2 / (SLUG * FT)
        );
        // Load torque of eq (70) averages ~0 at steady state: speed within 0.1 %.
        assert!((speed / unloaded_speed(i) - 1.0).abs() < 1e-3);
        // F = mℓθ'² sin θ exactly; the speed ripple is < 1e-4 so F0 = mℓ⟨θ'²⟩ to 1e-6.
        assert!((amp / mean_w2 / sim.real(Var::Unbalance) - 1.0).abs() < 1e-5);
        f0.push(amp);
    }
    println!(
        "F0 ratio {:.5}, (w_live/w_burnout)^2 = {:.5}",
        f0[0] / f0[1],
        (OMEGA_LIVE / OMEGA_BURNOUT).powi(2)
    );
    // Eq (23): 206 lbf at 16.88 cps; 86 lbf at 10.88 cps (A3). 0.1 % for the speed droop.
    assert!((f0[1] / LBF / 206.0 - 1.0).abs() < 2e-3);
    assert!((f0[0] / LBF - 85.6).abs() < 0.3);
    assert!((f0[0] / f0[1] / (OMEGA_LIVE / OMEGA_BURNOUT).powi(2) - 1.0).abs() < 2e-3);
}
