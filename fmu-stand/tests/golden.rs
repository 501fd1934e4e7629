//! Regression check of the stand's numbers: a 2 s run of the 2-DOF stand
//! with the 1963 power train, a burn inside the window, the jetavator (each
//! waveform), sensor noise, varying inputs and communication steps that are
//! and are not multiples of the internal step (as the master's crossing
//! location takes them). The outputs and the state at a few times are
//! compared with `tests/data/golden.txt` (written by this test when
//! `SKYTOP_WRITE_GOLDEN=1`); any change of the arithmetic beyond 1e-12
//! relative fails, and the test reports how many values are bit-identical.

use fmu_stand::disturbance::Waveform;
use fmu_stand::params::{Actuator, Dof, DRIVE_CURRENT_LIVE, OMEGA_LIVE};
use fmu_stand::stand::{Inputs, Stand, N};
use fmu_stand::StandParams;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.txt");

/// Every output and state value at the sample times, as `(label, value)`.
fn run(name: &str, p: StandParams) -> Vec<(String, f64)> {
    let mut stand = Stand::new(p, 0.0);
    let mut out = Vec::new();
    let mut t = 0.0f64;
    let mut k = 0u64;
    let mut next_sample = 0.25;
    while t < 2.0 - 1e-12 {
        // Mostly 1 ms, every 7th step a fraction of it (0.37 ms, 0.63 ms):
        // off the internal grid, as located crossings are.
        let h = match k % 7 {
            3 => 0.37e-3,
            4 => 0.63e-3,
            _ => 1e-3,
        };
        let u = Inputs {
            drive_current: DRIVE_CURRENT_LIVE * (1.0 + 0.2 * (3.0 * t).sin()),
            drive_frequency: OMEGA_LIVE * (1.0 + 0.1 * (2.0 * t).sin()),
            force_external: 500.0 * (5.0 * t).cos(),
        };
        let o = stand.advance_outputs(&u, h);
        t += h;
        k += 1;
        if t >= next_sample - 1e-9 {
            let tag = |f: &str| format!("{name} t={next_sample:.2} {f}");
            for (f, v) in [
                ("z", o.z),
                ("z_front", o.z_front),
                ("z_rear", o.z_rear),
                ("z_sensor", o.z_sensor),
                ("pitch", o.pitch),
                ("force", o.force),
                ("force_sin", o.force_sin),
                ("force_cos", o.force_cos),
                ("drive_speed", o.drive_speed),
                ("acceleration", o.acceleration),
                ("mass", o.mass),
                ("omega_n", o.omega_n),
            ] {
                out.push((tag(f), v));
            }
            for i in 0..N {
                out.push((tag(&format!("x{i}")), stand.state[i]));
            }
            next_sample += 0.25;
        }
    }
    out
}

fn cases() -> Vec<(String, f64)> {
    let mut all = Vec::new();
    for (name, w) in [
        ("sine", Waveform::Sine),
        ("triangle", Waveform::Triangle),
        ("square", Waveform::Square),
    ] {
        let mut p = StandParams::DEFAULT;
        p.dof = Dof::Two;
        p.actuator = Actuator::PowerTrain;
        p.t_ignition = 0.5;
        p.t_burn = 1.0;
        p.jetavator_waveform = w;
        p.jetavator_frequency = 2.0 * std::f64::consts::PI * 3.0;
        p.noise_std = 1e-5;
        p.noise_seed = 3;
        p.mass_step = -100.0;
        p.t_mass_step = 1.2;
        all.extend(run(&format!("2dof-power-train-{name}"), p));
    }
    // The defaults: 1-DOF shaker, with a burn in the window.
    let mut p = StandParams::DEFAULT;
    p.t_ignition = 0.5;
    p.t_burn = 1.0;
    all.extend(run("1dof-shaker", p));
    all
}

#[test]
fn outputs_match_the_recorded_ones() {
    golden::check(GOLDEN, &cases(), 1e-12);
}
