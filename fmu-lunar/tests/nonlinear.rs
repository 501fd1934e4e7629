//! The Appendix A hydraulics against eq (7): the same small-signal
//! response, and the relief valve and stroker limit for large signals.

mod common;

use common::{column, open_loop, plant, pulse, run};
use fmi2::units::LBF;
use fmu_lunar::drive::Drive;
use fmu_lunar::params::{LunarParams, Simulator, RELIEF_OVERRIDE};
use fmu_lunar::simulator::Inputs;

fn with(simulator: Simulator, stroker_time_constant: f64, internal_step: f64) -> LunarParams {
    LunarParams {
        simulator,
        stroker_time_constant,
        internal_step,
        ..LunarParams::DEFAULT
    }
}

/// max |a − b| / max |b|.
fn rel_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn small_signals_reduce_to_eq_7() {
    // A 100-lb, 2-s pulse: the pressure stays ~1/1000 of the relief
    // pressure, the stroker far from its limit, the pump slip ~1e-5.
    let input = pulse(100.0 * LBF, 2.0);
    let linear = run(
        plant(with(Simulator::LinearDrive, 0.02, 2.5e-4)),
        30.0,
        0.01,
        &input,
    );
    let (_, v_lin) = column(&linear, |o| o.velocity);
    let (_, b_lin) = column(&linear, |o| o.bridge_velocity);
    let mut diffs = Vec::new();
    for tau in [0.02, 0.002] {
        let r = run(
            plant(with(Simulator::NonlinearDrive, tau, 2.5e-4)),
            30.0,
            0.01,
            &input,
        );
        let (_, v) = column(&r, |o| o.velocity);
        let (_, b) = column(&r, |o| o.bridge_velocity);
        let (dv, db) = (rel_difference(&v, &v_lin), rel_difference(&b, &b_lin));
        let peak_force = r.iter().fold(0.0f64, |m, s| m.max(s.o.drive_force.abs()));
        println!(
            "stroker lag {tau} s: vehicle velocity differs by {:.2} %, bridge velocity by {:.2} % of peak; \
             peak drive force {peak_force:.0} N",
            100.0 * dv,
            100.0 * db
        );
        diffs.push((dv, db));
    }
    // What differs for small signals: the stroker lag τs (a phase lag
    // ωτs = 0.03 rad at the pendulum frequency, in a loop dominated by the
    // pendulum: the vehicle's response moves by a fraction of that) and
    // the tire spring, whose 50 rad/s mode rings undamped (Bm = BL = 0) in
    // the bridge velocity at ~1 % of its peak. Hence 1 % for the vehicle,
    // 3 % for the bridge, and a smaller difference for a faster stroker.
    assert!(diffs[0].0 < 0.01 && diffs[1].0 < 0.01, "{diffs:?}");
    assert!(diffs[0].1 < 0.03 && diffs[1].1 < 0.03, "{diffs:?}");
    assert!(
        diffs[1].0 < diffs[0].0 && diffs[1].1 < diffs[0].1,
        "{diffs:?}"
    );
}

#[test]
fn relief_valve_limits_the_drive_force() {
    // A 10,000-lb, 2-s pulse with the design-point gains: the linear drive
    // asks for more force than 3000 psi gives; the nonlinear one is held
    // near the relief pressure.
    let p = with(Simulator::NonlinearDrive, 0.02, 1e-3);
    let f_relief = Drive::new(&p).area * p.relief_pressure;
    let input = pulse(10_000.0 * LBF, 2.0);
    let peak = |sim| {
        let r = run(
            plant(LunarParams {
                simulator: sim,
                ..p
            }),
            20.0,
            0.01,
            &input,
        );
        r.iter().fold(0.0f64, |m, s| m.max(s.o.drive_force.abs()))
    };
    let (lin, nonlin) = (
        peak(Simulator::LinearDrive),
        peak(Simulator::NonlinearDrive),
    );
    println!(
        "force at the relief pressure {f_relief:.0} N; peak drive force: eq (7) {lin:.0} N, Appendix A {nonlin:.0} N"
    );
    assert!(lin > 1.2 * f_relief);
    // Above the cracking pressure the valve passes the pump flow within the
    // override (10 %); the tire spring's ringing adds a little.
    assert!(nonlin < (1.0 + 1.5 * RELIEF_OVERRIDE) * f_relief);
    assert!(nonlin > f_relief);
}

#[test]
fn stroker_limit_caps_the_bridge_speed() {
    // Open loop, a 2 m/s² acceleration command for 10 s: the stroker
    // command ramps to 20 m/s, past the 30 ft/s (9.14 m/s) limit.
    let p = with(Simulator::NonlinearDrive, 0.02, 1e-3);
    let r = run(open_loop(p), 12.0, 0.01, |t| Inputs {
        bridge_acceleration_command: if t < 10.0 { 2.0 } else { 0.0 },
        ..Inputs::default()
    });
    let (_, s) = column(&r, |o| o.stroker);
    let (_, v) = column(&r, |o| o.bridge_velocity);
    let s_max = s.iter().fold(0.0f64, |m, x| m.max(*x));
    let v_end = v[v.len() - 1];
    println!(
        "stroker limit {:.3} m/s: stroker max {s_max:.6} m/s, bridge speed at 12 s {v_end:.4} m/s",
        p.stroker_limit
    );
    // The lagged stroker approaches the limit exponentially from below.
    assert!(s_max <= p.stroker_limit && s_max > 0.999 * p.stroker_limit);
    // The bridge runs at the limited stroke, give or take the leakage flow
    // of the swinging vehicle's pull on the bridge (KL·F/(Dm/r)², < 2 %).
    assert!((v_end / p.stroker_limit - 1.0).abs() < 0.02);
}
