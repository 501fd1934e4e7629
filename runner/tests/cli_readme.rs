//! The `skytop` binary as a new user meets it: the default run from a fresh
//! directory (no `--fmu-dir`, no `SKYTOP_FMU_DIR`: the built-in FMUs are
//! packaged beside the binary), numbered result directories, the overrides
//! and resolved parameters in `summary.json`, the warning for a controller
//! mode that does not fit the stand's actuator, options refused before the
//! run, an interrupted run leaving no temporary files, a scenario of an FMU
//! that is not the thrust stand, `info` and `validate` of the SSP.

use std::path::Path;
use std::process::{Command, Output};

fn skytop(cwd: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_skytop"))
        .args(args)
        .current_dir(cwd)
        .env_remove("SKYTOP_FMU_DIR")
        .env_remove("SKYTOP_LIB_DIR")
        .output()
        .expect("run skytop");
    println!(
        "$ skytop {}\n{}{}",
        args.join(" "),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn ok(cwd: &Path, args: &[&str]) -> (String, String) {
    let out = skytop(cwd, args);
    let (o, e) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "skytop {args:?}: {e}");
    (o, e)
}

fn refused(cwd: &Path, args: &[&str]) -> String {
    let out = skytop(cwd, args);
    assert_eq!(out.status.code(), Some(1), "skytop {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
        .expect("json")
}

#[test]
fn default_run_from_a_fresh_directory_and_a_second_run_beside_it() {
    let cwd = tempfile::tempdir().expect("tmp");
    let (stdout, _) = ok(cwd.path(), &["run", "--stop", "3"]);
    let dir = cwd.path().join("out/live-firing-mode4");
    for f in ["results.csv", "summary.json", "mass.png", "mass_error.png"] {
        assert!(dir.join(f).is_file(), "{f} missing in {}", dir.display());
    }
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv");
    let header = csv.lines().next().expect("header");
    for col in ["stand.mass", "controller.mass", "controller.locked"] {
        assert!(header.split(',').any(|c| c == col), "no {col} in {header}");
    }
    // 3 s in fixed 1 ms steps, plus t = 0.
    assert_eq!(csv.lines().count(), 1 + 3001);
    let s = summary(&dir);
    assert_eq!(s["scenario"], "live-firing-mode4");
    assert_eq!(s["parameters"]["controller"]["mode"], 4);
    // The window starts at 7 s, after --stop 3: said, not dashes alone.
    assert!(stdout.contains("lies outside the run"), "{stdout}");
    assert!(
        stdout.contains("FMUs") && stdout.contains("fmus"),
        "{stdout}"
    );

    // A second run does not replace the first.
    let before = std::fs::read(dir.join("results.csv")).unwrap();
    let (stdout, _) = ok(cwd.path(), &["run", "--stop", "2"]);
    let second = cwd.path().join("out/live-firing-mode4-2");
    assert!(stdout.contains("out/live-firing-mode4-2"), "{stdout}");
    assert_eq!(std::fs::read(dir.join("results.csv")).unwrap(), before);
    assert_eq!(
        std::fs::read_to_string(second.join("results.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 2001
    );
}

#[test]
fn a_mode_that_does_not_fit_the_actuator_is_warned_and_overrides_are_recorded() {
    let cwd = tempfile::tempdir().expect("tmp");
    let (stdout, stderr) = ok(
        cwd.path(),
        &[
            "run",
            "live-firing",
            "--set",
            "controller.mode=3",
            "--stop",
            "6",
        ],
    );
    assert!(stderr.contains("warning: controller.mode = 3"), "{stderr}");
    assert!(stdout.contains("warning: controller.mode = 3"), "{stdout}");
    let s = summary(&cwd.path().join("out/live-firing"));
    assert_eq!(s["overrides"], serde_json::json!(["controller.mode=3"]));
    assert_eq!(s["parameters"]["controller"]["mode"], 3);
    assert_eq!(s["parameters"]["stand"]["actuator"], 1);
    let w = s["warnings"].as_array().expect("warnings");
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("actuator = 1")),
        "{w:?}"
    );
    // The metrics carry their definitions; a closed loop has no sweep metric.
    let defs = &s["metrics"]["definitions"];
    assert!(defs["lock_time_s"]
        .as_str()
        .unwrap()
        .contains("window start"));
    assert!(defs.get("peak_response_frequency_hz").is_none());

    // The README's 1-DOF example runs without a warning.
    let (_, stderr) = ok(
        cwd.path(),
        &["run", "live-firing", "--set", "stand.dof=1", "--stop", "6"],
    );
    assert!(!stderr.contains("warning"), "{stderr}");
}

#[test]
fn options_that_cannot_be_right_are_refused_before_the_run() {
    let cwd = tempfile::tempdir().expect("tmp");
    let e = refused(cwd.path(), &["run", "live-firing", "--step", "-1"]);
    assert!(
        e.contains("step must be a positive number of seconds, not -1"),
        "{e}"
    );
    let e = refused(cwd.path(), &["run", "live-firing", "--step", "100"]);
    assert!(e.contains("longer than the run"), "{e}");
    let e = refused(cwd.path(), &["run", "live-firing", "--step", "1e-8"]);
    assert!(e.contains("GB"), "{e}");
    let e = refused(cwd.path(), &["run", "live-firing", "--fmu-dir", "nowhere"]);
    assert!(e.contains("--fmu-dir nowhere: no such directory"), "{e}");
    let e = refused(cwd.path(), &["run", "live-firing", "--stop", "-5"]);
    assert!(e.contains("--stop -5"), "{e}");
    let e = refused(cwd.path(), &["run", "no-such-scenario"]);
    assert!(
        e.contains("skytop list") && !e.contains("live-firing"),
        "{e}"
    );
    // Nothing was written.
    assert!(!cwd.path().join("out").exists());
}

#[test]
fn an_interrupted_run_leaves_no_temporary_files() {
    let cwd = tempfile::tempdir().expect("tmp");
    let tmp = tempfile::tempdir().expect("tmp");
    // About 30 s of wall time: 3e6 fixed steps.
    let child = Command::new(env!("CARGO_BIN_EXE_skytop"))
        .args([
            "run",
            "live-firing",
            "--stop",
            "30",
            "--step",
            "1e-5",
            "--fixed-step",
        ])
        .current_dir(cwd.path())
        .env("TMPDIR", tmp.path())
        .env_remove("SKYTOP_FMU_DIR")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Wait until the FMUs are extracted (the run is stepping).
    let started = std::time::Instant::now();
    while std::fs::read_dir(tmp.path()).unwrap().count() < 2 {
        assert!(
            started.elapsed().as_secs() < 60,
            "the FMUs were never extracted"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: signalling our own child.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stderr}");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let out_dir = cwd.path().join("out");
    if out_dir.exists() {
        let left: Vec<_> = std::fs::read_dir(&out_dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "left in out/: {left:?}");
    }
}

#[test]
fn a_scenario_of_another_fmu_needs_no_event_or_metrics_table() {
    let cwd = tempfile::tempdir().expect("tmp");
    std::fs::write(
        cwd.path().join("vehicle.toml"),
        r#"
name = "vehicle"
stop = 2.0
record = ["v.velocity"]
[[instance]]
name = "v"
fmu = "LunarSimulator"
"#,
    )
    .unwrap();
    let (stdout, stderr) = ok(cwd.path(), &["run", "vehicle.toml"]);
    assert!(!stderr.contains("warning"), "{stderr}");
    assert!(
        stdout.contains("none (the scenario has no [metrics])"),
        "{stdout}"
    );
    for absent in ["mass error", "lock time", "limit-cycle"] {
        assert!(!stdout.contains(absent), "{absent} in {stdout}");
    }
    let s = summary(&cwd.path().join("out/vehicle"));
    assert!(s["metrics"]["kind"].is_null());
    assert!(s["event_tolerance_s"].is_null());
}

#[test]
fn info_is_readable_and_validate_checks_the_ssp() {
    let cwd = tempfile::tempdir().expect("tmp");
    ok(cwd.path(), &["package", "--out", "fmus"]);
    let (info, _) = ok(cwd.path(), &["info", "fmus/MassController.fmu"]);
    for debug in ["Some(", "None"] {
        assert!(!info.contains(debug), "{debug} in {info}");
    }
    assert!(info.contains("experiment    start 0 s"), "{info}");
    assert!(info.contains("description"), "{info}");
    // A variable's description is on its line.
    let mode = info
        .lines()
        .find(|l| l.starts_with("mode "))
        .expect("mode line");
    assert!(mode.contains("straight sampling"), "{mode}");

    let (v, _) = ok(cwd.path(), &["validate", "fmus/StandWithController.ssp"]);
    assert!(v.contains("ok    parameter bindings"), "{v}");
    assert!(v.contains("ok    controller: smoke run"), "{v}");
    assert!(!v.contains("FAIL"), "{v}");

    // An SSP whose binding differs from the FMU's start value (a system
    // fmpy's simulate_ssp would run differently) fails validation.
    let src = std::fs::File::open(cwd.path().join("fmus/StandWithController.ssp")).unwrap();
    let mut zin = zip::ZipArchive::new(src).unwrap();
    let dst = std::fs::File::create(cwd.path().join("bad.ssp")).unwrap();
    let mut zout = zip::ZipWriter::new(dst);
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_owned();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut bytes).unwrap();
        if name == "SystemStructure.ssd" {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains(r#"<ssv:Integer value="3"/>"#));
            bytes = text
                .replace(r#"<ssv:Integer value="3"/>"#, r#"<ssv:Integer value="1"/>"#)
                .into_bytes();
        }
        zout.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut zout, &bytes).unwrap();
    }
    zout.finish().unwrap();
    let e = refused(cwd.path(), &["validate", "bad.ssp"]);
    assert!(e.contains("controller.mode = 1 differs"), "{e}");
}
