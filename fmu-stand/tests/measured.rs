//! What a controller measures: the drive force `force` (generator +
//! `force_external`, not the jetavator) and the two displacement sensors,
//! each with its own noise, summed into `z_sensor`.

mod common;
use common::*;
use fmi2::Values;
use fmu_stand::Var;

/// 2-DOF stand, shaker at the live frequency, constant external force.
fn probed(v: &mut Values) {
    v.set_integer(Var::Dof_, 2);
    fixed_shaker(v, TWO_PI * 10.88);
    v.set_real(Var::ForceExternal, 1234.5);
}

#[test]
fn force_is_the_shaker_force_plus_the_external_force() {
    for jetavator in [0, 1] {
        let mut sim = Sim::new(|v| {
            probed(v);
            v.set_integer(Var::JetavatorWaveform, jetavator);
        });
        let f0 = sim.real(Var::ShakerForce);
        let mut worst = 0.0f64;
        let mut forces = Vec::new();
        sim.run(1e-3, 500, |s| {
            let expected = f0 * s.real(Var::ForceSin) + 1234.5;
            worst = worst.max((s.real(Var::Force) - expected).abs());
            forces.push(s.real(Var::Force));
        });
        println!(
            "jetavator {jetavator}: max |force - (F0 sin theta + force_external)| = {worst:.2e} N (F0 = {f0:.1} N)"
        );
        // F0·sinθ computed the same way, added to 1234.5: a few ulps of F0.
        assert!(worst <= 1e-12 * f0);
        if jetavator == 1 {
            // The jetavator's 44 kN moves the stand, not the measured force
            // (the shaker's phase does not depend on the structure).
            let mut clean = Sim::new(probed);
            let mut same = true;
            let mut k = 0;
            clean.run(1e-3, 500, |s| {
                same &= s.real(Var::Force) == forces[k];
                k += 1;
            });
            assert!(same);
        }
    }
}

#[test]
fn force_of_the_power_train_includes_the_external_force() {
    let mut sim = Sim::new(|v| {
        v.set_integer(Var::Actuator_, 1);
        v.set_real(Var::ForceExternal, -500.0);
    });
    let ml = sim.real(Var::Unbalance);
    let mut worst = 0.0f64;
    sim.run(1e-3, 500, |s| {
        let w = s.real(Var::DriveSpeed);
        let expected = ml * w * w * s.real(Var::ForceSin) - 500.0;
        worst = worst.max((s.real(Var::Force) - expected).abs());
    });
    println!("power train: max |force - (m l w^2 sin theta + force_external)| = {worst:.2e} N");
    // Same products (eqs 19-20) plus −500 N: rounding of a ~400 N force.
    assert!(worst <= 1e-12);
}

#[test]
fn both_sensors_carry_independent_noise_of_the_set_std() {
    let std = 2e-6;
    // (communication step, samples, the sampled RMS the noise model gives:
    // `noise_std` at `noise_reference_step` (1 ms), scaled by √(1 ms/h)
    // (the mean over h of a white noise), capped at h = 0.1 ms, the
    // noise's cell, below which a sample is the cell's held value).
    for (h, n, expected) in [
        (1e-3, 20_000, std),
        (1e-4, 20_000, std * 10f64.sqrt()),
        (4e-3, 5_000, std / 2.0),
        (5e-5, 20_000, std * 10f64.sqrt()),
    ] {
        noise_at_step(std, h, n, expected);
    }
}

fn noise_at_step(std: f64, h: f64, n: usize, expected: f64) {
    let record = |noise: f64| {
        let mut sim = Sim::new(|v| {
            probed(v);
            v.set_real(Var::NoiseStd, noise);
            v.set_integer(Var::NoiseSeed, 11);
        });
        let mut out = Vec::with_capacity(n);
        sim.run(h, n, |s| {
            out.push([
                s.real(Var::Z),
                s.real(Var::ZFront),
                s.real(Var::ZRear),
                s.real(Var::ZSensor),
            ]);
        });
        out
    };
    let (clean, noisy) = (record(0.0), record(std));
    let mut front = Vec::with_capacity(n);
    let mut rear = Vec::with_capacity(n);
    for (c, d) in clean.iter().zip(&noisy) {
        // The noise is on the measurements only, not the state.
        assert_eq!(c[0], d[0]);
        // z_sensor is the sum of the two noisy sensors.
        assert_eq!(d[3], d[1] + d[2]);
        front.push(d[1] - c[1]);
        rear.push(d[2] - c[2]);
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let (sf, sr) = (rms(&front), rms(&rear));
    let corr = front.iter().zip(&rear).map(|(a, b)| a * b).sum::<f64>() / n as f64 / (sf * sr);
    let sum: Vec<f64> = front.iter().zip(&rear).map(|(a, b)| a + b).collect();
    println!(
        "noise_std {std:e} m, h {h:e} s, {n} samples: front rms {sf:.4e} (mean {:.2e}), rear rms {sr:.4e} \
         (mean {:.2e}) against {expected:.4e}, correlation {corr:.4}, z_sensor noise rms {:.4e} (sqrt(2) times {:.4e})",
        mean(&front),
        mean(&rear),
        rms(&sum),
        expected * 2f64.sqrt()
    );
    // Samples of successive intervals are independent (disjoint cells; at
    // 0.05 ms two samples share a cell: n/2 independent ones). Standard
    // error of an rms estimate is 1/sqrt(2n) of it, of a correlation and of
    // a mean (in rms) 1/sqrt(n): 4 standard errors of the n/2 case.
    let se = 1.0 / (n as f64 / 2.0).sqrt();
    for s in [sf, sr] {
        assert!((s / expected - 1.0).abs() < 4.0 * se / 2f64.sqrt());
    }
    assert!(corr.abs() < 4.0 * se);
    assert!(mean(&front).abs() < 4.0 * se * expected && mean(&rear).abs() < 4.0 * se * expected);
    assert!((rms(&sum) / (expected * 2f64.sqrt()) - 1.0).abs() < 4.0 * se / 2f64.sqrt());
}
