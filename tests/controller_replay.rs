//! MassController as a post-test tool: stand signals recorded from a run
//! are replayed through the packaged FMU with
//! `fmpy simulate MassController.fmu --input-file recorded.csv`, and its
//! mass estimate is checked against the true mass of the recorded run:
//! mode 3 on the 1-DOF stand, mode 4 on the 2-DOF stand. The columns are
//! `time` and the controller's inputs z_sensor, force_sin, force_cos,
//! drive_speed, z_front, z_rear, force (the stand's outputs of those names).
//!
//! The recording run couples ThrustStand and MassController in-process in
//! Jacobi order (both step from t with each other's values at t), so the
//! row at time t of the CSV is exactly what the controller saw for its step
//! from t; fmpy applies the input at t before each fmi2DoStep(t, h), so the
//! replay must reproduce the in-process estimate to rounding.

use std::fmt::Write as _;
use std::process::Command;

use fmi2::{Model, Values};
use fmu_controller::{MassController, Var as C};
use fmu_stand::{ThrustStand, Var as S};

mod pycheck;
use pycheck::python;

const H: f64 = 1e-3;
const STOP: f64 = 12.0;
const T_IGNITION: f64 = 2.0;

struct Recording {
    csv: String,
    time: Vec<f64>,
    true_mass: Vec<f64>,
    estimate: Vec<f64>,
}

/// The columns a replay needs: the controller's inputs, as the stand names
/// its outputs (mode 4 needs the last three; modes 1-3 ignore them).
const COLUMNS: [(S, C); 7] = [
    (S::ZSensor, C::ZSensor),
    (S::ForceSin, C::ForceSin),
    (S::ForceCos, C::ForceCos),
    (S::DriveSpeed, C::DriveSpeed),
    (S::ZFront, C::ZFront),
    (S::ZRear, C::ZRear),
    (S::Force, C::Force),
];

/// The shaker stand (`dof`, default burn from T_IGNITION) with the
/// controller in `mode`, loop closed from the start, probe_force into
/// force_external.
fn record(mode: i32, dof: i32) -> Recording {
    let mut sv = Values::from_table(S::VARIABLES);
    sv.set_integer(S::Actuator_, 2);
    sv.set_integer(S::Dof_, dof);
    sv.set_real(S::TIgnition, T_IGNITION);
    let mut cv = Values::from_table(C::VARIABLES);
    cv.set_integer(C::Mode, mode);
    let mut stand = ThrustStand::new(&sv);
    stand.initialize(&mut sv, 0.0).unwrap();
    let mut ctrl = MassController::new(&cv);
    ctrl.initialize(&mut cv, 0.0).unwrap();
    let mut rec = Recording {
        csv: "time,z_sensor,force_sin,force_cos,drive_speed,z_front,z_rear,force\n".into(),
        time: vec![],
        true_mass: vec![],
        estimate: vec![],
    };
    let n = (STOP / H).round() as usize;
    for k in 0..n {
        let t = k as f64 * H;
        // Jacobi: both use each other's values at t.
        let mut line = format!("{t:?}");
        for (from, to) in COLUMNS {
            let v = sv.real(from);
            let _ = write!(line, ",{v:?}");
            cv.set_real(to, v);
        }
        let _ = writeln!(rec.csv, "{line}");
        sv.set_real(S::DriveFrequency, cv.real(C::DriveFrequency));
        sv.set_real(S::DriveCurrent, cv.real(C::DriveCurrent));
        sv.set_real(S::ForceExternal, cv.real(C::ProbeForce));
        stand.do_step(&mut sv, t, H).unwrap();
        ctrl.do_step(&mut cv, t, H).unwrap();
        rec.time.push(t + H);
        rec.true_mass.push(sv.real(S::Mass));
        rec.estimate.push(cv.real(C::Mass));
    }
    rec
}

#[test]
fn fmpy_replays_recorded_stand_signals_through_the_controller() {
    replay(3, 1, 1e-3);
}

/// Mode 4 on the 2-DOF stand: its probe went into the recorded force, and
/// the replay generates the same probe phase from the recorded drive
/// speed, so it reproduces the in-process estimate too.
#[test]
fn fmpy_replays_a_mode4_recording() {
    // The ignition at 2 s comes before the fits have three memories of
    // data: the mass is within 1 % from 2 s after it (the live firing's
    // band, with ignition at 5 s, is tested in fmu-controller).
    replay(4, 2, 1e-2);
}

/// Replays `record(mode, dof)` through fmpy: equal to the in-process
/// estimate to rounding, and within `band` of the true mass from 2 s after
/// ignition.
fn replay(mode: i32, dof: i32, band: f64) {
    let rec = record(mode, dof);
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    let fmu = fmus
        .iter()
        .find(|p| p.ends_with("MassController.fmu"))
        .unwrap();
    let input = dir.path().join("recorded.csv");
    std::fs::write(&input, &rec.csv).unwrap();
    let output = dir.path().join("replay.csv");
    let fmpy = python().with_file_name("fmpy");
    let out = Command::new(&fmpy)
        .arg("simulate")
        .arg(fmu)
        .args(["--input-file"])
        .arg(&input)
        .args([
            "--start-values",
            "mode",
            &mode.to_string(),
            "--stop-time",
            &STOP.to_string(),
            "--step-size",
            "0.001",
        ])
        .args([
            "--output-interval",
            "0.001",
            "--output-variables",
            "mass",
            "locked",
            "--output-file",
        ])
        .arg(&output)
        .output()
        .expect("run fmpy (installed by .ci/setup-python)");
    assert!(
        out.status.success(),
        "fmpy simulate failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(|h| h.trim_matches('"').to_string())
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (ti, mi) = (col("time"), col("mass"));
    let mut worst_replay = 0.0f64;
    let mut worst_truth = 0.0f64;
    let mut compared = 0;
    for row in reader.records() {
        let row = row.unwrap();
        let t: f64 = row[ti].parse().unwrap();
        let m: f64 = row[mi].parse().unwrap();
        // fmpy's row at t is after the step ending at t: index t/H - 1.
        let k = (t / H).round() as usize;
        if k == 0 || t < T_IGNITION + 2.0 {
            continue;
        }
        let i = k - 1;
        assert!((rec.time[i] - t).abs() < 1e-9);
        worst_replay = worst_replay.max(((m - rec.estimate[i]) / rec.estimate[i]).abs());
        worst_truth = worst_truth.max(((m - rec.true_mass[i]) / rec.true_mass[i]).abs());
        compared += 1;
    }
    println!(
        "mode {mode}, dof {dof}: fmpy replay of {compared} samples from {} s: |replay - in-process| <= {worst_replay:.2e} relative, |replay - true mass| <= {:.4} %",
        T_IGNITION + 2.0,
        100.0 * worst_truth
    );
    assert!(compared > 7000, "too few samples compared: {compared}");
    // The CSV holds the values as Rust prints them (shortest round-trip), and
    // fmpy applies them at the sample times (interpolated at its own float
    // time, which can be an ulp off the CSV's): mode 3 within 1e-12, mode
    // 4, whose fits amplify the inputs' last bits by their condition number
    // (at most 1e12 by its ridge floor) within 1e-9.
    assert!(
        worst_replay < 1e-9,
        "the replay differs from the in-process run: {worst_replay:e}"
    );
    // Mode 3 on the 1-DOF stand: its target, 0.1 %; mode 4: see the caller.
    assert!(
        worst_truth < band,
        "mass error {:.4} % exceeds {} %",
        100.0 * worst_truth,
        100.0 * band
    );
}
