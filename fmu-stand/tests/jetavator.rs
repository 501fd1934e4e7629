//! Jetavator disturbance, eq (74), applied as in eqs (54)-(55): the
//! steady-state response of the frozen (pre-ignition) stand to F1 = A·w(ω1t)
//! against the closed-form frequency response, for the 1-DOF and the 2-DOF
//! model and for the three waveforms (their fundamental: sine 1, square 4/π,
//! triangle 8/π²). The shaker is switched off so only F1 acts.

mod common;

use common::{Cx, Fit, Sim, TWO_PI};
use fmu_stand::Var;
use std::f64::consts::PI;

const F1_HZ: f64 = 1.0;
/// Damping raised tenfold over the A10 values so the 10-11 cps modes ring
/// down (time constant ≈ 0.3 s) before the fit window; the forced response
/// at 1 cps is what is compared.
const DAMPING_SCALE: f64 = 10.0;

/// Fitted (sin, cos) coefficients of Z and ψ at ω1 after the transient.
fn simulate(dof: i32, waveform: i32) -> (Sim, [(f64, f64); 2]) {
    let mut sim = Sim::new(|v| {
        v.set_integer(Var::Dof_, dof);
        v.set_real(Var::ShakerForce, 0.0);
        v.set_real(Var::TIgnition, 1e6);
        v.set_integer(Var::JetavatorWaveform, waveform);
        v.set_real(Var::JetavatorFrequency, TWO_PI * F1_HZ);
        for var in [
            Var::DampingLive,
            Var::CfPlusCrLive,
            Var::Lf2CfPlusLr2CrLive,
            Var::LrCrMinusLfCfLive,
        ] {
            let x = v.real(var);
            v.set_real(var, DAMPING_SCALE * x);
        }
    });
    let h = 1e-3;
    sim.settle(h, 4.0);
    let mut fits = [Fit::default(), Fit::default()];
    let w = TWO_PI * F1_HZ;
    sim.run(h, 4000, |s| {
        let (si, co) = ((w * s.time).sin(), (w * s.time).cos());
        fits[0].add(si, co, s.real(Var::Z));
        fits[1].add(si, co, s.real(Var::Pitch));
    });
    let coeff = |f: &Fit| {
        let (amp, lag) = f.solve();
        (amp * lag.cos(), -amp * lag.sin())
    };
    let out = [coeff(&fits[0]), coeff(&fits[1])];
    (sim, out)
}

/// Closed-form phasors (Z, ψ) for F1 = fundamental·A·sin ω1t.
fn closed_form(sim: &Sim, dof: i32, fundamental: f64) -> [Cx; 2] {
    let r = |v| sim.real(v);
    let w = TWO_PI * F1_HZ;
    let a = -fundamental * r(Var::JetavatorAmplitude);
    if dof == 1 {
        let d = Cx(
            r(Var::K) - r(Var::MassLive) * w * w,
            w * r(Var::DampingLive),
        );
        return [Cx(a, 0.0).div(d), Cx(0.0, 0.0)];
    }
    let m = [[r(Var::MassLive), 0.0], [0.0, r(Var::InertiaPitchLive)]];
    let c = [
        [r(Var::CfPlusCrLive), r(Var::LrCrMinusLfCfLive)],
        [r(Var::LrCrMinusLfCfLive), r(Var::Lf2CfPlusLr2CrLive)],
    ];
    let k = [
        [r(Var::K), r(Var::LrKrMinusLfKfLive)],
        [r(Var::LrKrMinusLfKfLive), r(Var::KPitch)],
    ];
    let z = |i: usize, j: usize| Cx(k[i][j] - w * w * m[i][j], w * c[i][j]);
    let f = [
        Cx(a, 0.0),
        Cx(a * (r(Var::LRear) + r(Var::LJetavator)), 0.0),
    ];
    let det = z(0, 0).mul(z(1, 1)).sub(z(0, 1).mul(z(1, 0)));
    let x0 = f[0].mul(z(1, 1)).sub(z(0, 1).mul(f[1])).div(det);
    let x1 = z(0, 0).mul(f[1]).sub(f[0].mul(z(1, 0))).div(det);
    [x0, x1]
}

#[test]
fn jetavator_response_matches_the_closed_form() {
    for dof in [1, 2] {
        for (waveform, name, fundamental) in [
            (1, "sine", 1.0),
            (2, "triangle", 8.0 / (PI * PI)),
            (3, "square", 4.0 / PI),
        ] {
            let (sim, fit) = simulate(dof, waveform);
            let expect = closed_form(&sim, dof, fundamental);
            for (i, what) in ["Z", "pitch"].iter().enumerate().take(dof as usize) {
                let (a, b) = fit[i];
                let e = expect[i];
                let size = (e.0 * e.0 + e.1 * e.1).sqrt();
                let err = ((a - e.0).powi(2) + (b - e.1).powi(2)).sqrt() / size;
                println!("{dof}-DOF {name:8} {what:5}: fitted ({a:+.6e}, {b:+.6e}), closed form ({:+.6e}, {:+.6e}), rel. error {err:.2e}", e.0, e.1);
                // The residue of the ringing modes after 4 s (e^-13) and the
                // integration error (~1e-8: the square wave's jumps and the
                // triangle's corners are breakpoints of the stepping, no step
                // straddles one) are far below 1e-6. Harmonics of the
                // triangle and square are orthogonal to the 1 cps basis over
                // the whole periods fitted.
                let tol = 1e-6;
                assert!(err < tol, "{dof}-DOF {name} {what}: relative error {err:e}");
            }
        }
    }
}

#[test]
fn external_force_pushes_the_other_way_from_the_jetavator() {
    // Quasi-static: a constant force_external F gives Z = +F/K, while eq (54)
    // subtracts the jetavator force.
    let mut sim = Sim::new(|v| {
        v.set_real(Var::ShakerForce, 0.0);
        v.set_real(Var::TIgnition, 1e6);
        v.set_real(Var::DampingLive, 50.0 * v.real(Var::DampingLive));
        v.set_real(Var::ForceExternal, 1.0e4);
    });
    sim.settle(1e-3, 3.0);
    let expected = 1.0e4 / sim.real(Var::K);
    let z = sim.real(Var::Z);
    println!("force_external 1e4 N: Z = {z:.6e} m, F/K = {expected:.6e} m");
    // ζ ≈ 0.3 rings down in 3 s to far below 1e-6 of the static value.
    assert!((z - expected).abs() < 1e-6 * expected);
}
