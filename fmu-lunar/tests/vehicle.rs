//! The vehicle in free flight (simulator 0) against the analytic solutions
//! of eqs (8), (11) and Fig. 12's θ/δ = 2/s², and the on-off jets.

mod common;

use common::{column, run};
use fmu_lunar::params::{AttitudeSystem, LunarParams, Servo, Simulator, Vehicle, G};
use fmu_lunar::simulator::{Inputs, Plant};

const FREE: LunarParams = LunarParams {
    simulator: Simulator::FreeFlight,
    ..LunarParams::DEFAULT
};

fn delta(d: f64) -> impl Fn(f64) -> Inputs {
    move |_| Inputs {
        delta: d,
        ..Inputs::default()
    }
}

/// Largest |a − b| over a run, relative to the largest |b|.
fn rel_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn eq_8_step_rate_command() {
    // θ/δ = 0.5/(s(s+0.5)): θ(t) = δ (t − 2(1 − e^{−t/2})).
    let d = 0.05;
    let r = run(Plant::new(FREE), 10.0, 0.01, delta(d));
    let (t, theta) = column(&r, |o| o.theta);
    let exact: Vec<f64> = t
        .iter()
        .map(|t| d * (t - 2.0 * (1.0 - (-t / 2.0).exp())))
        .collect();
    let e = rel_error(&theta, &exact);
    println!(
        "eq (8) step: theta(10 s) = {:.6} rad (exact {:.6}), max rel error {e:.2e}",
        theta[theta.len() - 1],
        exact[exact.len() - 1]
    );
    // RK4 at 1 ms on a 2 s lag: truncation ~1e-12; 1e-9 leaves room for rounding.
    assert!(e < 1e-9);
}

#[test]
fn eq_11_translation_at_constant_attitude() {
    // δ = 0 holds θ = θ0 (θ' = 0): x = (g/6) sin θ0 · t²/2.
    let theta0 = 10f64.to_radians();
    let p = LunarParams {
        theta_start: theta0,
        ..FREE
    };
    let r = run(Plant::new(p), 20.0, 0.01, delta(0.0));
    let (t, x) = column(&r, |o| o.x);
    let exact: Vec<f64> = t
        .iter()
        .map(|t| G / 6.0 * theta0.sin() * t * t / 2.0)
        .collect();
    let e = rel_error(&x, &exact);
    println!(
        "eq (11) at 10 deg: x(20 s) = {:.4} m (exact {:.4}), max rel error {e:.2e}",
        x[x.len() - 1],
        exact[exact.len() - 1]
    );
    // A polynomial of degree 2: RK4 is exact up to rounding.
    assert!(e < 1e-12);
    // The disturbance force accelerates the vehicle by F/mV.
    let f = 1000.0;
    let r = run(Plant::new(FREE), 5.0, 0.01, |_| Inputs {
        disturbance_force: f,
        ..Inputs::default()
    });
    let v = r[r.len() - 1].o.velocity;
    let exact = f / FREE.vehicle_mass * 5.0;
    println!("disturbance {f} N for 5 s: v = {v:.6} m/s (exact {exact:.6})");
    assert!((v / exact - 1.0).abs() < 1e-12);
}

#[test]
fn eq_11_with_the_eq_8_attitude() {
    // Small angles (eq 12): x'' = (g/6)θ with θ from eq (8):
    // x = (g/6) δ (t³/6 − t² + 4t − 8(1 − e^{−t/2})). Against the full
    // sin θ the difference is the small-angle error θ³/6 (θ ≤ 0.03 rad).
    let d = 0.005;
    let r = run(Plant::new(FREE), 6.0, 0.01, delta(d));
    let (t, x) = column(&r, |o| o.x);
    let exact: Vec<f64> = t
        .iter()
        .map(|t| G / 6.0 * d * (t.powi(3) / 6.0 - t * t + 4.0 * t - 8.0 * (1.0 - (-t / 2.0).exp())))
        .collect();
    let e = rel_error(&x, &exact);
    println!(
        "eqs (8)+(12): x(6 s) = {:.6} m (small-angle {:.6}), max rel difference {e:.2e}",
        x[x.len() - 1],
        exact[exact.len() - 1]
    );
    // θ ≤ 0.021 rad here: sin θ/θ − 1 ≥ −θ²/6 = −7.4e-5.
    assert!(e < 1e-4);
}

#[test]
fn single_axis_vehicle_and_its_servos() {
    // θ/δ = 2/s²: θ' = 2δt with no servo; behind a servo the ramp lags by
    // 1/τf (first order) or 2ζ/ωf (second order, ζ = 0.7) once the servo's
    // transient (e^{−τf t}, e^{−ζωf t}) has died.
    let d = 0.1;
    for (servo, lag) in [
        (Servo::None, 0.0),
        (Servo::FirstOrder, 1.0 / 20.0),
        (Servo::SecondOrder, 1.4 / 20.0),
    ] {
        let p = LunarParams {
            vehicle: Vehicle::SingleAxis,
            servo,
            servo_frequency: 20.0,
            ..FREE
        };
        let r = run(Plant::new(p), 2.0, 0.01, delta(d));
        let rate = r[r.len() - 1].o.theta_rate;
        let exact = 2.0 * d * (2.0 - lag);
        println!("{servo:?}: theta_rate(2 s) = {rate:.9} (ramp {exact:.9})");
        // e^{−20·2} and e^{−14·2} are below 1e-12; RK4 rounding 1e-12.
        assert!((rate - exact).abs() < 1e-9, "{servo:?}");
    }
}

#[test]
fn on_off_jets_accelerate_at_8_deg_s2_up_to_the_command_or_30_deg_s() {
    let p = LunarParams {
        attitude_system: AttitudeSystem::OnOffJets,
        ..FREE
    };
    let db = p.jet_deadband;
    for (cmd, target) in [
        (10f64.to_radians(), 10f64.to_radians()),
        (2.0, 30f64.to_radians()),
    ] {
        let r = run(Plant::new(p), 6.0, 0.01, delta(cmd));
        let (t, rate) = column(&r, |o| o.theta_rate);
        let k = t.iter().position(|&x| x >= 0.5).unwrap_or(0);
        let accel = rate[k] / t[k];
        let end = rate[rate.len() - 1];
        println!(
            "command {:.1} deg/s: initial acceleration {:.4} deg/s2, final rate {:.4} deg/s",
            cmd.to_degrees(),
            accel.to_degrees(),
            end.to_degrees()
        );
        // Exactly the jet acceleration while firing (constant θ'').
        assert!((accel - p.jet_acceleration).abs() < 1e-12);
        // The rate stops inside the deadband below the (limited) command,
        // overshooting it by at most one internal step of acceleration.
        let step = p.jet_acceleration * p.internal_step;
        assert!(
            end <= target - db + step && end >= target - db - step,
            "{end}"
        );
    }
}
