//! 1-DOF stand against the closed forms of eqs (12) and (14), and the
//! default natural frequencies (eq 3, specification table).

mod common;
use common::*;
use fmu_stand::Var;

/// Steady-state amplitude and lag of eq (12): Z = (F0/M) sin(ωt − θ1)/D.
fn eq12_steady(f0: f64, m: f64, wn: f64, zeta: f64, w: f64) -> (f64, f64) {
    let d = (w.powi(4) - 2.0 * w * w * wn * wn + wn.powi(4) + 4.0 * zeta * zeta * wn * wn * w * w)
        .sqrt();
    (f0 / (m * d), (2.0 * zeta * wn * w).atan2(wn * wn - w * w))
}

/// The complete solution of eq (12) from rest.
fn eq12_complete(f0: f64, m: f64, wn: f64, zeta: f64, w: f64, t: f64) -> f64 {
    let d = (w.powi(4) - 2.0 * w * w * wn * wn + wn.powi(4) + 4.0 * zeta * zeta * wn * wn * w * w)
        .sqrt();
    let th1 = (2.0 * zeta * wn * w).atan2(wn * wn - w * w);
    let r = (1.0 - zeta * zeta).sqrt();
    let th2 = (-2.0 * zeta * r * wn * wn).atan2(2.0 * zeta * zeta * wn * wn - wn * wn + w * w);
    f0 / m
        * ((w * t - th1).sin() / d
            + w * (-zeta * wn * t).exp() * (wn * r * t - th2).sin() / (wn * r * d))
}

/// A constant-mass 1-DOF stand with damping ratio `zeta`.
fn stand(zeta: f64, omega: f64) -> Sim {
    Sim::new(|v| {
        frozen_live(v);
        let (k, m) = (v.real(Var::K), v.real(Var::MassLive));
        v.set_real(Var::DampingLive, 2.0 * zeta * (k * m).sqrt());
        fixed_shaker(v, omega);
    })
}

#[test]
fn resonance_lags_90_degrees_with_eq14_amplitude() {
    // ζ raised from 0.006 to 0.05 so the transient (τ = 1/(ζωn) = 0.29 s)
    // is gone (e^-27) after 8 s; eq (14) holds for any ζ.
    let zeta = 0.05;
    let p = fmu_stand::StandParams::DEFAULT;
    let wn = (p.k / p.mass_live).sqrt();
    let mut sim = stand(zeta, wn);
    sim.settle(1e-3, 8.0);
    let fit = sim.demodulate(&[Var::Z, Var::ZSensor], 1e-4, 20_000);
    let (amp, lag) = fit[0];
    let expected = p.shaker_force / (2.0 * p.mass_live * zeta * wn * wn); // eq (14)
    let lag_deg = lag.to_degrees();
    println!(
        "at w = wn = {wn:.4} rad/s: amplitude {amp:.6e} m (eq 14: {expected:.6e}, rel {:.2e}), lag {lag_deg:.5} deg",
        amp / expected - 1.0
    );
    // The stand's step is accurate to ~1e-9 at ωh = 0.07; the fit over 2 s (21.8
    // periods) of a pure sinusoid is exact; the tolerances are the
    // requirement's, leaving orders of magnitude of margin.
    assert!((lag_deg - 90.0).abs() < 0.05);
    assert!((amp / expected - 1.0).abs() < 1e-3);
    // 1-DOF: z_sensor = z_front + z_rear = 2Z.
    assert!((fit[1].0 / (2.0 * amp) - 1.0).abs() < 1e-9);
    assert!(wrap(fit[1].1 - lag).abs() < 1e-9);
}

#[test]
fn frequency_sweep_follows_eq12() {
    let zeta = 0.05;
    let p = fmu_stand::StandParams::DEFAULT;
    let wn = (p.k / p.mass_live).sqrt();
    println!("  w/wn   amplitude [m]   eq(12) [m]    rel err    lag [deg]  eq(12) [deg]");
    for ratio in [0.5, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.5] {
        let w = ratio * wn;
        let mut sim = stand(zeta, w);
        sim.settle(1e-3, 8.0);
        let (amp, lag) = sim.demodulate(&[Var::Z], 1e-4, 20_000)[0];
        let (ea, el) = eq12_steady(p.shaker_force, p.mass_live, wn, zeta, w);
        println!(
            "  {ratio:4.2}  {amp:.6e}  {ea:.6e}  {:+.2e}  {:9.4}  {:9.4}",
            amp / ea - 1.0,
            lag.to_degrees(),
            el.to_degrees()
        );
        // Same margins as at resonance: the fit is exact for a sinusoid and
        // the transient is e^-27 of its initial size.
        assert!((amp / ea - 1.0).abs() < 1e-3);
        assert!(wrap(lag - el).to_degrees().abs() < 0.05);
    }
}

#[test]
fn transient_from_rest_matches_complete_eq12() {
    // The report's ζ = 0.01, drive at 0.9 ωn, from rest: the complete
    // solution including the decaying free response.
    let zeta = 0.01;
    let p = fmu_stand::StandParams::DEFAULT;
    let wn = (p.k / p.mass_live).sqrt();
    let w = 0.9 * wn;
    let mut sim = stand(zeta, w);
    let mut worst = 0.0f64;
    let scale = eq12_steady(p.shaker_force, p.mass_live, wn, zeta, w).0;
    sim.run(1e-3, 3000, |s| {
        let e = eq12_complete(p.shaker_force, p.mass_live, wn, zeta, w, s.time);
        worst = worst.max((s.real(Var::Z) - e).abs() / scale);
    });
    println!(
        "complete eq (12) vs simulation over 3 s: max error {worst:.2e} of the steady amplitude"
    );
    // Global error of the 4th-order step at ωh = 0.068 over 200 periods:
    // ~1e-8; 1e-7 leaves margin.
    assert!(worst < 1e-7);
}

#[test]
fn natural_frequencies_at_defaults() {
    // Defaults: dof 1, t_ignition 2 s, t_burn 60 s. internal_step 1e-2
    // (the coarsest allowed) only to get past burnout quickly: `mass` is
    // the schedule, independent of the integration.
    let mut sim = Sim::new(|v| v.set_real(Var::InternalStep, 1e-2));
    let k = sim.real(Var::K);
    sim.settle(0.1, 1.0);
    let f_live = (k / sim.real(Var::Mass)).sqrt() / TWO_PI;
    let f_live_out = sim.real(Var::OmegaN) / TWO_PI;
    sim.settle(0.1, 64.0);
    let f_burnout = (k / sim.real(Var::Mass)).sqrt() / TWO_PI;
    println!(
        "fn live {f_live:.6} Hz (omega_n output {f_live_out:.6}), burnout {f_burnout:.6} Hz; mass {:.2} -> {:.2} slug",
        (k / (TWO_PI * f_live).powi(2)) / SLUG,
        sim.real(Var::Mass) / SLUG
    );
    // Specification table: 10.88 and 16.88 cps within 0.01 Hz.
    assert!((f_live - 10.88).abs() < 0.01);
    assert!((f_live_out - 10.88).abs() < 0.01);
    assert!((f_burnout - 16.88).abs() < 0.01);
}
