//! The facility's dynamics identified from simulated responses: the cable
//! modes (Appendix B), the drive resonance (eq 7), Fig. 4's destabilized
//! cable mode and Fig. 5's two bridge-drive settings.

mod common;

use common::{column, open_loop, oscillation, plant, pulse, rms, run, spectral_peak};
use fmu_lunar::params::LunarParams;
use fmu_lunar::simulator::{Inputs, Lunar};
use std::f64::consts::PI;

#[test]
fn cable_modes_identified_from_the_simulated_response() {
    // The modes of (B3) are those of the cable with the bridge and the
    // vehicle held; here the bridge hangs on the drive (no cable-angle
    // feedback), the vehicle swings free. A 0.1 s force pulse on the
    // vehicle excites both modes through the φ-h couplings (516, B5/B6);
    // the modal amplitudes ring for 60 s.
    let p = LunarParams {
        cable_modes: 2,
        cable_damping: 0.0,
        ..LunarParams::DEFAULT
    };
    let r = run(open_loop(p), 60.0, 0.005, pulse(5000.0, 0.1));
    let (t, h1) = column(&r, |o| o.cable_mode_1);
    let (_, h2) = column(&r, |o| o.cable_mode_2);
    let w1 = spectral_peak(&t, &h1, 7.0, 11.0);
    let w2 = spectral_peak(&t, &h2, 12.0, 17.0);
    println!("identified: first mode {w1:.4} rad/s (report 8.72), second {w2:.4} rad/s (REFERENCE B3: 14.59)");
    // The bridge's and the vehicle's inertia couple to the modes (B4-B6):
    // with them free the frequencies rise by up to ~0.5 % (the eigenvalues
    // give +0.4 % and +0.8 %); the peak is resolved to ~1e-4 over 60 s.
    assert!((w1 / 8.72 - 1.0).abs() < 0.01, "{w1}");
    assert!((w2 / 14.6 - 1.0).abs() < 0.02, "{w2}");
}

/// Amplitude ratio and phase (rad) of `y` against `u` at `omega` over the
/// samples with t ≥ t0 (an integer number of periods).
fn phasor(t: &[f64], u: &[f64], y: &[f64], omega: f64, t0: f64) -> (f64, f64) {
    let proj = |v: &[f64]| {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..t.len() {
            if t[k] >= t0 {
                let (s, c) = (omega * t[k]).sin_cos();
                re += v[k] * c;
                im -= v[k] * s;
            }
        }
        (re, im)
    };
    let (ur, ui) = proj(u);
    let (yr, yi) = proj(y);
    let gain = yr.hypot(yi) / ur.hypot(ui);
    let phase = yi.atan2(yr) - ui.atan2(ur);
    (gain, (phase + PI).rem_euclid(2.0 * PI) - PI)
}

#[test]
fn drive_resonance_from_a_simulated_frequency_response() {
    // Open loop (no cable-angle feedback), massless cable: the stroker is
    // driven sinusoidally through the acceleration command (stroker =
    // ∫ command), and the bridge velocity measured against it.
    let p = LunarParams {
        cable_modes: 0,
        ..LunarParams::DEFAULT
    };
    let h = 0.001;
    let mut points = Vec::new();
    let mut w = 5.0;
    while w <= 8.0 + 1e-9 {
        let periods = 30.0;
        let duration = (periods * 2.0 * PI / w / h).round() * h;
        let amp = 0.01;
        let r = run(open_loop(p), duration, h, move |t| Inputs {
            bridge_acceleration_command: amp * w * (w * (t + 0.5 * h)).cos(),
            ..Inputs::default()
        });
        let (t, s) = column(&r, |o| o.stroker);
        let (_, v) = column(&r, |o| o.bridge_velocity);
        // The last 10 periods (the transient of ζh = 0.2 has died by then).
        let t0 = duration - 10.0 * 2.0 * PI / w;
        let (g, ph) = phasor(&t, &s, &v, w, t0);
        points.push((w, g, ph));
        w += 0.1;
    }
    let cross = points
        .windows(2)
        .find(|q| q[0].2 > -PI / 2.0 && q[1].2 <= -PI / 2.0)
        .map(|q| q[0].0 + (q[0].2 + PI / 2.0) / (q[0].2 - q[1].2) * (q[1].0 - q[0].0));
    let peak = points
        .iter()
        .fold((0.0, 0.0), |m, q| if q.1 > m.1 { (q.0, q.1) } else { m });
    for (w, g, ph) in points.iter().step_by(5) {
        println!(
            "  {w:.2} rad/s: |xB'/stroker| {g:.3}, phase {:.1} deg",
            ph.to_degrees()
        );
    }
    let wn = cross.unwrap_or(f64::NAN);
    println!(
        "drive resonance (-90 deg point) {wn:.4} rad/s (report 6.5); amplitude peak {:.2} at {:.1} rad/s",
        peak.1, peak.0
    );
    // The −90° point of a second-order system is its natural frequency;
    // the report's 6.5 is printed to 2 figures (6.545 from its constants),
    // and the vehicle and cable inertia on the bridge shift it by < 0.5 %.
    assert!((wn / 6.5 - 1.0).abs() < 0.02, "{wn}");
}

/// Runs Fig. 4/5's open-loop test: a 2-s thrust pulse of 1000 lb on the vehicle.
fn thrust_pulse(p: LunarParams, duration: f64) -> Vec<common::Sample> {
    run(
        plant(p),
        duration,
        0.005,
        pulse(1000.0 * fmi2::units::LBF, 2.0),
    )
}

#[test]
fn fig_4_a_high_damping_gain_destabilizes_the_first_cable_mode() {
    // At the low-gain pendulum setting (0.785 rad/s, the 8 s period), two
    // damping gains: pendulum_damping 0.1 and 0.3 (stroker gains a = 9.6
    // and 28.7 m/s per rad). The first mode's amplitude is compared over
    // two 20 s windows after the pendulum mode has settled.
    let mut growth = Vec::new();
    for z in [0.1, 0.3] {
        let p = LunarParams {
            pendulum_frequency: 0.785,
            pendulum_damping: z,
            cable_modes: 2,
            ..LunarParams::DEFAULT
        };
        let r = thrust_pulse(p, 100.0);
        let (t, h1) = column(&r, |o| o.cable_mode_1);
        let (a, b) = (rms(&t, &h1, 40.0, 60.0), rms(&t, &h1, 80.0, 100.0));
        let k = t.iter().position(|&x| x >= 60.0).unwrap_or(0);
        let w = spectral_peak(&t[k..], &h1[k..], 5.0, 12.0);
        println!(
            "pendulum_damping {z}: h1 rms {a:.3e} m (40-60 s) -> {b:.3e} m (80-100 s), ratio {:.3}, at {w:.3} rad/s",
            b / a
        );
        growth.push((b / a, w));
    }
    // The boundary from the linearized model (eigenvalues of the Jacobian):
    // the largest damping gain at which the first mode (7.5-12 rad/s) still
    // decays, at the quoted pendulum frequencies.
    for w in [0.785, 1.4, 1.57, 2.5] {
        let first_mode_growth = |z: f64| {
            let p = LunarParams {
                pendulum_frequency: w,
                pendulum_damping: z,
                cable_modes: 2,
                ..LunarParams::DEFAULT
            };
            plant(p)
                .eigenvalues()
                .iter()
                .filter(|l| (7.5..12.0).contains(&l.norm()) && l.im > 0.0)
                .fold(f64::NEG_INFINITY, |m, l| m.max(l.re))
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        if first_mode_growth(lo) > 0.0 {
            println!("  {w} rad/s: the first mode grows even with no damping gain");
            continue;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if first_mode_growth(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let p = LunarParams {
            pendulum_frequency: w,
            pendulum_damping: lo,
            ..LunarParams::DEFAULT
        };
        println!(
            "  {w} rad/s: first cable mode stable up to pendulum_damping {lo:.3} (a = {:.1} m/s per rad, K_phi' = {:.3e} N.s/rad)",
            p.drive_gains().a,
            p.force_gains().1
        );
    }
    // Decay (ratio < 1) at the lower gain, growth at the higher; the growing
    // oscillation is the first cable mode (8.72 rad/s, shifted by the
    // feedback by a few %).
    assert!(growth[0].0 < 1.0, "{growth:?}");
    assert!(growth[1].0 > 1.0, "{growth:?}");
    assert!((growth[1].1 / 8.72 - 1.0).abs() < 0.05, "{growth:?}");
}

#[test]
fn fig_5_well_damped_and_poorly_damped_drive() {
    // Vehicle velocity after a 2-s thrust pulse (Fig. 5), with the massless
    // cable of eqs (4)-(5) (the drive's pendulum mode alone; the cable
    // modes are Fig. 4's subject and destabilize both settings at these
    // gains, printed below). The oscillation is identified about the final
    // velocity from t = 2 s on.
    // The third case is printed only: 2.5 rad/s with the first case's
    // damping gain Kφ' (a = 2ζωl held: ζ = 0.5·1.57/2.5), the reading of
    // "the limit on Kφ'" that the model does not make poorly damped.
    let cases = [
        ("1.57 rad/s, pendulum_damping 0.5", 1.57, 0.5, 4.0),
        ("2.5 rad/s, pendulum_damping 0.1", 2.5, 0.1, 2.5),
        (
            "2.5 rad/s at the same K_phi' (pendulum_damping 0.314)",
            2.5,
            0.5 * 1.57 / 2.5,
            2.5,
        ),
    ];
    let mut found = Vec::new();
    for (name, w, z, period) in cases {
        let p = LunarParams {
            pendulum_frequency: w,
            pendulum_damping: z,
            ..LunarParams::DEFAULT
        };
        let r = thrust_pulse(p, 120.0);
        let (t, v) = column(&r, |o| o.velocity);
        let v_end = v[v.len() - 1];
        let dv: Vec<f64> = v.iter().map(|x| x - v_end).collect();
        let osc = oscillation(&t, &dv, 2.0);
        let late = rms(&t, &dv, 100.0, 120.0) / rms(&t, &dv, 2.0, 22.0);
        println!(
            "{name}: natural period {:.3} s (report {period} s), damped period {:.3} s, zeta {:.3}; \
             rms 100-120 s / 2-22 s = {late:.2e}",
            osc.natural_period(),
            osc.damped_period,
            osc.zeta
        );
        found.push((osc, late));
        // With the cable modes:
        let with_modes = fmu_lunar::simulator::Plant::new(LunarParams {
            cable_modes: 2,
            ..p
        });
        let unstable: Vec<String> = with_modes
            .eigenvalues()
            .iter()
            .filter(|l| l.re > 1e-9 && l.im > 1e-6)
            .map(|l| format!("{:.2} rad/s (zeta {:.3})", l.norm(), -l.re / l.norm()))
            .collect();
        println!("  with 2 cable modes, unstable: {}", unstable.join(", "));
    }
    // Periods 2π/ωn (the report pairs 1.57 rad/s with "4 s", 2.5 with
    // "2.5 s"), identified as Td √(1 − ζ²); ±10 % covers the drive lag's
    // shift of the pendulum frequency (+5 % and +10 % from the eigenvalues).
    assert!((found[0].0.natural_period() / 4.0 - 1.0).abs() < 0.1);
    assert!((found[1].0.natural_period() / 2.5 - 1.0).abs() < 0.1);
    // "Well damped": ζ ≥ 0.4; "poorly damped": ζ ≤ 0.15, but decaying.
    assert!(found[0].0.zeta >= 0.4);
    assert!(found[1].0.zeta <= 0.15 && found[1].0.zeta > 0.0);
    assert!(found[1].1 < 1.0);
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    let p = LunarParams {
        simulator: fmu_lunar::params::Simulator::NonlinearDrive,
        cable_modes: 2,
        ..LunarParams::DEFAULT
    };
    let end = |h: f64| {
        let mut l = Lunar::new(plant(p), 0.0);
        let u = Inputs {
            disturbance_force: 1000.0,
            delta: 0.01,
            ..Inputs::default()
        };
        for _ in 0..(2.0 / h).round() as usize {
            l.advance(&u, h);
        }
        l.state
    };
    let reference = end(0.001);
    for h in [0.002, 0.01, 0.05, 0.1] {
        let x = end(h);
        println!(
            "h = {h}: max state difference {:.1e}",
            x.iter()
                .zip(&reference)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        );
        // Same internal grid, same arithmetic.
        assert_eq!(x, reference, "h = {h}");
    }
}

#[test]
fn quoted_pendulum_settings() {
    // The drive gains the ideal velocity-source rule gives for the
    // settings the report quotes, and where the eq (7) drive puts the
    // pendulum mode (massless cable), identified from a 2-s thrust pulse.
    let settings = [
        ("Fig. 5 well damped", 1.57, 0.5),
        ("Fig. 5 poorly damped", 2.5, 0.1),
        (
            "post-analysis / Fig. 11 high gain, 4.5 s poorly damped",
            1.4,
            0.1,
        ),
        ("Fig. 9 refined high gain, 5 s", 2.0 * PI / 5.0, 0.5),
        ("Fig. 7/9/11 low gain, 8 s well damped", 2.0 * PI / 8.0, 0.7),
    ];
    for (name, w, z) in settings {
        let p = LunarParams {
            pendulum_frequency: w,
            pendulum_damping: z,
            ..LunarParams::DEFAULT
        };
        let g = p.drive_gains();
        let (k_phi, k_phi_rate) = p.force_gains();
        let r = thrust_pulse(p, 120.0);
        let (t, v) = column(&r, |o| o.velocity);
        let v_end = v[v.len() - 1];
        let dv: Vec<f64> = v.iter().map(|x| x - v_end).collect();
        let osc = oscillation(&t, &dv, 2.0);
        let late = rms(&t, &dv, 100.0, 120.0) / rms(&t, &dv, 2.0, 22.0);
        println!(
            "{name}: design {w:.3} rad/s, zeta {z}: a = {:.1} m/s/rad, b = {:.1} m/s2/rad, \
             K_phi = {k_phi:.4e} N/rad, K_phi' = {k_phi_rate:.4e} N.s/rad; simulated natural period {:.2} s \
             (design {:.2} s), zeta {:.3}, late/early rms {late:.1e}",
            g.a,
            g.b,
            osc.natural_period(),
            2.0 * PI / w,
            osc.zeta
        );
        // Every quoted setting is stable with the massless cable.
        assert!(late < 1.0, "{name}");
    }
}
