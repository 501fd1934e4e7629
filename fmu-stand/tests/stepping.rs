//! Communication-step independence, sensor-noise determinism and
//! parameter validation, through the fmi2::Model trait (and the export
//! layer for what it checks).

mod common;
use common::*;
use fmi2::Values;
use fmu_stand::Var;

const OUTPUTS: [Var; 12] = [
    Var::Z,
    Var::ZFront,
    Var::ZRear,
    Var::ZSensor,
    Var::Pitch,
    Var::Force,
    Var::ForceSin,
    Var::ForceCos,
    Var::DriveSpeed,
    Var::Acceleration,
    Var::Mass,
    Var::OmegaN,
];

/// Outputs every 10 ms up to `stop` with communication step `h`.
fn record(setup: impl Fn(&mut Values), h: f64, stop: f64) -> Vec<[f64; 12]> {
    let mut sim = Sim::new(setup);
    let per = (0.01 / h).round() as usize;
    let mut out = Vec::new();
    let mut count = 0usize;
    sim.run(h, (stop / h).round() as usize, |s| {
        count += 1;
        if count.is_multiple_of(per) {
            out.push(OUTPUTS.map(|v| s.real(v)));
        }
    });
    out
}

/// Largest difference relative to each signal's peak magnitude.
fn max_rel_diff(a: &[[f64; 12]], b: &[[f64; 12]]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for k in 0..12 {
        let scale = a.iter().map(|r| r[k].abs()).fold(1e-300, f64::max);
        for (ra, rb) in a.iter().zip(b) {
            worst = worst.max((ra[k] - rb[k]).abs() / scale);
        }
    }
    worst
}

fn busy_stand(v: &mut Values) {
    // Everything on: 2-DOF, power train, burning from 0.1 s with the
    // progressive preset and a chunk whose corners fall inside steps,
    // jetavator square wave, external force (the sensor noise, a mean
    // over the communication interval, is step-dependent by design:
    // `noise_is_deterministic_per_seed`).
    v.set_integer(Var::Dof_, 2);
    v.set_integer(Var::Actuator_, 1);
    v.set_real(Var::TIgnition, 0.1);
    v.set_integer(Var::BurnProfile_, 2);
    v.set_real(Var::ChunkFraction, 0.01);
    v.set_real(Var::ChunkTime, 0.20003);
    v.set_integer(Var::JetavatorWaveform, 3);
    v.set_real(Var::JetavatorFrequency, TWO_PI * 7.0);
    v.set_real(Var::ForceExternal, 100.0);
    v.set_real(Var::DriveCurrent, 0.045);
}

#[test]
fn result_does_not_depend_on_communication_step() {
    for (name, setup) in [
        ("defaults", (|_: &mut Values| {}) as fn(&mut Values)),
        ("2-DOF power train", busy_stand),
    ] {
        let reference = record(setup, 1e-4, 0.5);
        for h in [2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2] {
            let d = max_rel_diff(&reference, &record(setup, h, 0.5));
            println!("{name}: h = {h:e} s vs 1e-4 s: max relative difference {d:.2e}");
            // The internal steps are identical (same grid, same inputs), so
            // the difference is zero; 1e-9 is the requirement.
            assert!(d <= 1e-9);
        }
    }
}

#[test]
fn off_grid_points_are_partial_steps_from_the_last_grid_point() {
    let mut sim = Sim::new(|_| {});
    sim.run(2.5e-4, 4, |_| {});
    // 0.25, 0.5 and 0.75 ms: one partial step each from the grid point 0
    // (same inputs); 1 ms: the full internal step, as a 1 ms run takes it.
    assert_eq!(sim.model.stand().steps(), 4);
    assert_eq!(sim.model.stand().time(), 1e-3);
    let mut reference = Sim::new(|_| {});
    reference.run(1e-3, 1, |_| {});
    assert_eq!(sim.real(Var::Z), reference.real(Var::Z));
    // Inputs that change off the grid start there: 0.3 ms with 10 mA, 0.3 ms
    // with 20 mA, 0.4 ms with 10 mA is not 1 ms of 10 mA.
    let with_current = |i: f64| {
        move |v: &mut Values| {
            v.set_integer(Var::Actuator_, 1);
            v.set_real(Var::DriveCurrent, i);
        }
    };
    let mut constant = Sim::new(with_current(0.01));
    constant.run(1e-3, 1, |_| {});
    let mut switched = Sim::new(with_current(0.01));
    for (i, h) in [(0.01, 3e-4), (0.02, 3e-4), (0.01, 4e-4)] {
        switched.values.set_real(Var::DriveCurrent, i);
        switched.run(h, 1, |_| {});
    }
    let (a, b) = (
        constant.real(Var::DriveSpeed),
        switched.real(Var::DriveSpeed),
    );
    println!("drive speed after 1 ms: constant current {a:.12}, switched {b:.12}");
    assert!(b > a);
}

fn noisy(seed: i32) -> impl Fn(&mut Values) {
    move |v: &mut Values| {
        v.set_real(Var::NoiseStd, 1e-5);
        v.set_integer(Var::NoiseSeed, seed);
    }
}

#[test]
fn noise_is_deterministic_per_seed() {
    let noise = |seed: i32, h: f64| -> Vec<f64> {
        let clean = record(|_| {}, h, 0.2);
        let dirty = record(noisy(seed), h, 0.2);
        clean.iter().zip(&dirty).map(|(c, d)| d[3] - c[3]).collect()
    };
    let a = noise(1, 1e-3);
    let b = noise(1, 1e-3);
    let c = noise(2, 1e-3);
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    let differs = a.iter().zip(&c).filter(|(x, y)| x != y).count();
    println!(
        "noise rms {rms:.3e} m over {} samples (std 1e-5); seed 2 differs in {differs}",
        a.len()
    );
    assert_eq!(a, b);
    assert_eq!(differs, a.len());
    // 20 samples: rms within a factor 2 of √2 std (z_sensor carries both
    // sensors' noise; chi-square, 20 dof).
    assert!(rms > 0.7e-5 && rms < 2.8e-5);
    // Same seed, other communication step: a sample carries the noise's
    // mean over its interval, so a 5 ms sample is the mean of the five
    // 1 ms samples over it (the same noise process, integrated).
    let every_step = |h: f64| -> Vec<f64> {
        let mut out = Vec::new();
        let mut sim = Sim::new(noisy(1));
        let mut clean = Sim::new(|_| {});
        for _ in 0..(0.2 / h).round() as usize {
            sim.run(h, 1, |_| {});
            clean.run(h, 1, |_| {});
            out.push(sim.real(Var::ZFront) - clean.real(Var::ZFront));
        }
        out
    };
    let (fine, coarse) = (every_step(1e-3), every_step(5e-3));
    let worst = coarse
        .iter()
        .zip(fine.chunks(5))
        .map(|(c, f)| (c - f.iter().sum::<f64>() / 5.0).abs())
        .fold(0.0, f64::max);
    println!("5 ms samples against the mean of the 1 ms ones: max difference {worst:.2e} m");
    // Rounding of the displacement (1e-3 m) the noise rides on.
    assert!(worst < 1e-15);
    // The displacement sensors carry the noise, z_sensor their sum; the
    // state (z) and the other outputs are untouched.
    let clean = record(|_| {}, 1e-3, 0.05);
    let dirty = record(noisy(1), 1e-3, 0.05);
    for (c, d) in clean.iter().zip(&dirty) {
        assert_eq!(c[0], d[0]);
        assert_ne!(c[1], d[1]);
        assert_ne!(c[2], d[2]);
        assert_eq!(d[3], d[1] + d[2]);
        assert_eq!(c[4..], d[4..]);
    }
}

fn init_error(setup: impl FnOnce(&mut Values)) -> String {
    match Sim::try_new(setup) {
        Ok(_) => String::from("<accepted>"),
        Err(e) => {
            assert!(!e.discard);
            e.message
        }
    }
}

#[test]
fn invalid_parameters_are_rejected_by_name() {
    type Setter = Box<dyn Fn(&mut Values)>;
    let cases: Vec<(&str, Setter)> = vec![
        ("mass_live", Box::new(|v| v.set_real(Var::MassLive, -5.0))),
        ("mass_live", Box::new(|v| v.set_real(Var::MassLive, 0.0))),
        (
            "mass_burnout",
            Box::new(|v| v.set_real(Var::MassBurnout, f64::NAN)),
        ),
        ("K", Box::new(|v| v.set_real(Var::K, 0.0))),
        ("K", Box::new(|v| v.set_real(Var::K, f64::INFINITY))),
        ("t_burn", Box::new(|v| v.set_real(Var::TBurn, 0.0))),
        (
            "internal_step",
            Box::new(|v| v.set_real(Var::InternalStep, 0.0)),
        ),
        (
            "internal_step",
            Box::new(|v| {
                // The stages must resolve the 1 ms mag-amp lag: h <= 2·τ.
                v.set_integer(Var::Actuator_, 1);
                v.set_real(Var::MagampTimeConstant, 1e-3);
                v.set_real(Var::InternalStep, 5e-3);
            }),
        ),
        ("dof", Box::new(|v| v.set_integer(Var::Dof_, 3))),
        ("actuator", Box::new(|v| v.set_integer(Var::Actuator_, 0))),
        (
            "jetavator_waveform",
            Box::new(|v| v.set_integer(Var::JetavatorWaveform, 4)),
        ),
        (
            "damping_live",
            Box::new(|v| v.set_real(Var::DampingLive, -1.0)),
        ),
        ("mass_step", Box::new(|v| v.set_real(Var::MassStep, -1e5))),
        ("noise_std", Box::new(|v| v.set_real(Var::NoiseStd, -1e-3))),
        (
            "motor_inertia",
            Box::new(|v| {
                v.set_integer(Var::Actuator_, 1);
                v.set_real(Var::MotorInertia, 0.0);
            }),
        ),
        (
            "lrkr_minus_lfkf_burnout",
            Box::new(|v| {
                v.set_integer(Var::Dof_, 2);
                v.set_real(Var::LrKrMinusLfKfBurnout, 1e9);
            }),
        ),
        (
            "inertia_pitch_live",
            Box::new(|v| {
                v.set_integer(Var::Dof_, 2);
                v.set_real(Var::InertiaPitchLive, 0.0);
            }),
        ),
        (
            "drive_frequency",
            Box::new(|v| v.set_real(Var::DriveFrequency, f64::NAN)),
        ),
        (
            "burn_profile",
            Box::new(|v| v.set_integer(Var::BurnProfile_, 4)),
        ),
        (
            "burn_table_4",
            Box::new(|v| {
                // Rises above burn_table_3 = 0.7: not monotone.
                v.set_integer(Var::BurnProfile_, 1);
                v.set_real(Var::BurnTable4, 0.75);
            }),
        ),
        (
            "burn_table_1",
            Box::new(|v| {
                v.set_integer(Var::BurnProfile_, 1);
                v.set_real(Var::BurnTable1, 1.2);
            }),
        ),
        (
            "chunk_fraction",
            Box::new(|v| v.set_real(Var::ChunkFraction, 1.0)),
        ),
        (
            "chunk_fraction",
            Box::new(|v| v.set_real(Var::ChunkFraction, -0.01)),
        ),
        (
            "chunk_fraction",
            Box::new(|v| {
                // 5 % of the propellant asked for with 2 % left at the end.
                v.set_real(Var::ChunkFraction, 0.05);
                v.set_real(Var::ChunkTime, 2.0 + 0.98 * 60.0 - 0.05);
            }),
        ),
        (
            "chunk_time",
            Box::new(|v| {
                // After burnout (2 s + 60 s).
                v.set_real(Var::ChunkFraction, 0.01);
                v.set_real(Var::ChunkTime, 100.0);
            }),
        ),
        (
            "chunk_time",
            Box::new(|v| {
                // Before ignition.
                v.set_real(Var::ChunkFraction, 0.01);
                v.set_real(Var::ChunkTime, 1.0);
            }),
        ),
        (
            "chunk_time",
            Box::new(|v| {
                // Starts inside the burn, ends 0.04 s after burnout.
                v.set_real(Var::ChunkFraction, 0.01);
                v.set_real(Var::ChunkTime, 61.99);
            }),
        ),
        (
            "chunk_duration",
            Box::new(|v| {
                v.set_real(Var::ChunkFraction, 0.01);
                v.set_real(Var::ChunkDuration, 0.0);
            }),
        ),
    ];
    for (name, setup) in cases {
        let msg = init_error(setup);
        println!("{name}: {msg}");
        assert!(msg.starts_with(name), "{name}: {msg}");
        assert!(msg.contains("allowed"), "{name}: {msg}");
    }
    // The defaults and the 2-DOF / power-train variants are accepted, as
    // are the presets, a flat table segment, and a chunk inside the burn.
    assert!(Sim::try_new(|_| {}).is_ok());
    for profile in 0..=3 {
        assert!(Sim::try_new(|v| v.set_integer(Var::BurnProfile_, profile)).is_ok());
    }
    assert!(Sim::try_new(|v| {
        v.set_integer(Var::BurnProfile_, 1);
        v.set_real(Var::BurnTable4, 0.7);
        v.set_real(Var::ChunkFraction, 0.01);
    })
    .is_ok());
    assert!(Sim::try_new(|v| {
        v.set_integer(Var::Dof_, 2);
        v.set_integer(Var::Actuator_, 1);
    })
    .is_ok());
}

/// A NaN tunable and a non-positive step are refused by the export layer
/// (fmi2SetReal, fmi2DoStep), which checks them for every FMU: the model
/// steps on as before.
#[test]
fn invalid_tunable_or_step_is_an_error() {
    use fmi2::abi::*;
    use fmi2::export as x;
    use fmu_stand::ThrustStand;
    use std::ffi::CString;
    use std::ptr::{null, null_mut};
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    let name = CString::new("stand").expect("name");
    let guid = CString::new(fmi2::xml::guid(&<ThrustStand as fmi2::Model>::INFO)).expect("GUID");
    // SAFETY: valid strings and callbacks; the instance is used and freed here.
    unsafe {
        let c = x::instantiate::<ThrustStand>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            x::setup_experiment::<ThrustStand>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            x::enter_initialization_mode::<ThrustStand>(c),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            x::exit_initialization_mode::<ThrustStand>(c),
            fmi2Status::fmi2OK
        );
        let vr = Var::JetavatorAmplitude.vr();
        let (nan, mut got) = (f64::NAN, 0.0);
        assert_eq!(
            x::set_real::<ThrustStand>(c, &vr, 1, &nan),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::get_real::<ThrustStand>(c, &vr, 1, &mut got),
            fmi2Status::fmi2OK
        );
        assert!(got.is_finite(), "the refused value is not stored");
        for h in [-1e-3, 0.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                x::do_step::<ThrustStand>(c, 0.0, h, 0),
                fmi2Status::fmi2Error,
                "h = {h}"
            );
        }
        assert_eq!(
            x::do_step::<ThrustStand>(c, 0.0, 1e-3, 0),
            fmi2Status::fmi2OK
        );
        x::free_instance::<ThrustStand>(c);
    }
}
