//! The replay and the SSP as the READMEs show them, against skytop's own
//! runs:
//! * `skytop run live-firing-mode3 --fixed-step --record-for-replay` writes
//!   `replay.csv`; `skytop replay` on it reproduces the run's controller
//!   outputs bit for bit, and the fmpy command the run stores (run by
//!   `tests/python/readme_replay_ssp.py`) agrees within 0.01 % from the
//!   metrics window's start on (fmpy initializes with the first row);
//! * `StandWithController.ssp` in plain fmpy (`simulate_ssp(ssp,
//!   stop_time, step_size=1e-3)`, no parameter set) and in libcosim agrees
//!   within 0.01 % with skytop's run of the same system
//!   (`tests/data/ssp-system.toml`).

use std::path::{Path, PathBuf};

use skytop::run::{run_scenario, RunOptions};
use skytop::scenario::Scenario;

mod pycheck;

fn options(fmu_dir: &Path, out: &Path) -> RunOptions {
    RunOptions {
        out_dir: Some(out.to_path_buf()),
        fmu_dir: Some(fmu_dir.to_path_buf()),
        ..RunOptions::default()
    }
}

#[test]
fn replay_and_ssp_agree_with_skytop_in_fmpy_and_libcosim() {
    let dir = tempfile::tempdir().unwrap();
    let fmus_dir = dir.path().join("fmus");
    let out = dir.path().join("out");
    let fmus = skytop::package::package_all(&fmus_dir).expect("package the FMUs");
    skytop::package::package_ssp(&fmus_dir, &fmus).expect("package the SSP");

    // The SSP's system in skytop.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let ssp_system = Scenario::from_file(&root.join("tests/data/ssp-system.toml")).unwrap();
    let s = run_scenario(&ssp_system, &options(&fmus_dir, &out)).expect("skytop run");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let ssp_csv = s.out_dir.as_ref().unwrap().join("results.csv");
    // The SSP validates, bindings included.
    let checks = skytop::validate::validate_ssp(&fmus_dir.join(skytop::package::SSP_FILE));
    for c in &checks {
        assert!(c.problem.is_none(), "{}: {:?}", c.name, c.problem);
    }

    // A recorded run and its replay in skytop.
    let lf = Scenario::resolve("live-firing-mode3").unwrap();
    let rec_opts = RunOptions {
        stop: Some(20.0),
        fixed_step: true,
        record_for_replay: Some("controller".into()),
        ..options(&fmus_dir, &out)
    };
    let run = run_scenario(&lf, &rec_opts).expect("recorded run");
    let run_dir = run.out_dir.clone().unwrap();
    let replay = run.replay.as_ref().expect("replay info");
    assert_eq!(
        replay.inputs,
        [
            "z_sensor",
            "force_sin",
            "force_cos",
            "drive_speed",
            "enable",
            "z_front",
            "z_rear",
            "force"
        ]
    );
    assert!(
        replay.fmpy_command.contains("--stop-time 20 ")
            && replay.fmpy_command.contains("--start-values mode 3"),
        "{}",
        replay.fmpy_command
    );
    let header = std::fs::read_to_string(run_dir.join("replay.csv")).unwrap();
    assert_eq!(
        header.lines().next().unwrap(),
        "time,z_sensor,force_sin,force_cos,drive_speed,enable,z_front,z_rear,force"
    );
    let r = skytop::replay::replay_run(&run_dir.join("replay.csv"), &out, Some(&fmus_dir))
        .expect("skytop replay");
    println!("skytop replay: {:?}", r.differences);
    let mass = r
        .differences
        .iter()
        .find(|d| d.0 == "controller.mass")
        .expect("controller.mass compared");
    // The same calls with the same inputs to the same binary: bit for bit.
    assert_eq!((mass.1, mass.2), (0.0, 0.0));
    assert!(r.differences.len() >= 5);

    let stdout = pycheck::run_script("readme_replay_ssp.py", [&fmus_dir, &ssp_csv, &run_dir]);
    assert!(stdout.contains("replay and SSP checks passed"));
}
