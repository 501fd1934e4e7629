//! Every command of the README's and the crate READMEs' `sh` code blocks,
//! run verbatim (bash, in the workspace root of a fresh `git clone` of this
//! checkout's HEAD) with `CARGO_TARGET_DIR` unset and then set, each
//! checked on its output, not only its exit code. A command without a check
//! here fails the test, so a new README command needs one.
//!
//! `skytop` in the blocks stands for `cargo run --release -p skytop --` (the README
//! says so): the lines run after `skytop() { cargo run -q --release -p skytop -- "$@"; }`.
//! `bash .ci/run` is not run (it is the CI run this test is part of).
//!
//! CI time: the clone's `target/release` is seeded with a copy of the
//! release build this test runs from (its libraries, not its test
//! binaries), so the README's `cargo build --release --workspace`
//! recompiles only the workspace's own crates (their fingerprints hold the
//! clone's path), not the registry dependencies; for
//! the `CARGO_TARGET_DIR` case that directory is moved elsewhere and named
//! in `CARGO_TARGET_DIR`, so the build there is up to date and the same
//! binaries are reused.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The lines of every ```sh block of the READMEs (in order), with the file.
fn readme_commands() -> Vec<(String, String)> {
    let mut files = vec!["README.md".to_owned()];
    for entry in std::fs::read_dir(root()).unwrap() {
        let p = entry.unwrap().path();
        if p.join("README.md").is_file() {
            files.push(format!(
                "{}/README.md",
                p.file_name().unwrap().to_string_lossy()
            ));
        }
    }
    files.sort_by_key(|f| f != "README.md");
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(root().join(&f)).unwrap();
        let mut in_sh = false;
        for line in text.lines() {
            if let Some(rest) = line.trim_start().strip_prefix("```") {
                in_sh = !in_sh && rest.trim() == "sh";
                continue;
            }
            if in_sh && !line.trim().is_empty() {
                out.push((f.clone(), line.to_owned()));
            }
        }
    }
    out
}

struct Ran {
    stdout: String,
    stderr: String,
    ok: bool,
}

fn bash(cwd: &Path, target_dir: Option<&Path>, line: &str) -> Ran {
    let python = std::env::var_os("SKYTOP_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python"));
    let venv_bin = python.parent().unwrap().to_path_buf();
    let path = format!(
        "{}:{}",
        venv_bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let script = format!("skytop() {{ cargo run -q --release -p skytop -- \"$@\"; }}\n{line}\n");
    let mut cmd = Command::new("bash");
    cmd.arg("-c")
        .arg(script)
        .current_dir(cwd)
        .env("PATH", path)
        .env_remove("SKYTOP_FMU_DIR")
        .env_remove("SKYTOP_LIB_DIR");
    match target_dir {
        Some(d) => cmd.env("CARGO_TARGET_DIR", d),
        None => cmd.env_remove("CARGO_TARGET_DIR"),
    };
    let out = cmd.output().expect("bash");
    Ran {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        ok: out.status.success(),
    }
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

/// The newest result directory of a scenario (`out/NAME`, `out/NAME-2`, …).
fn newest(clone: &Path, name: &str) -> PathBuf {
    let mut n = 1;
    let mut last = None;
    loop {
        let p = if n == 1 {
            clone.join("out").join(name)
        } else {
            clone.join("out").join(format!("{name}-{n}"))
        };
        if !p.is_dir() {
            return last.unwrap_or_else(|| panic!("no out/{name}"));
        }
        last = Some(p);
        n += 1;
    }
}

/// Checks a command's outcome; `None`: the command has no check.
fn check(line: &str, r: &Ran, clone: &Path, target: &Path) -> Option<()> {
    let cmd = line.split('#').next().unwrap_or("").trim();
    let all = format!("{}{}", r.stdout, r.stderr);
    assert!(r.ok, "`{cmd}` failed:\n{all}");
    let has = |s: &str| assert!(all.contains(s), "`{cmd}`: no '{s}' in\n{all}");
    match cmd {
        "cargo build --release --workspace && cargo run --release -p skytop -- run" => {
            let d = newest(clone, "live-firing-mode4");
            let s = json(&d.join("summary.json"));
            assert_eq!(s["scenario"], "live-firing-mode4");
            assert!(d.join("results.csv").is_file() && d.join("mass_error.png").is_file());
            // The implicitly packaged FMUs are beside the binaries, and the
            // summary says where.
            let fmus = target.join("release/fmus");
            assert!(fmus.join("ThrustStand.fmu").is_file(), "{}", fmus.display());
            has(&fmus.display().to_string());
            let err = s["metrics"]["mass_error_max_pct"].as_f64().unwrap();
            println!("    live-firing-mode4: mass error max {err:.3} %");
            assert!(err < 1.0, "{err}");
        }
        "bash .ci/run" => {}
        "skytop list" => {
            has("* live-firing-mode4");
            assert!(r.stdout.lines().count() >= 40);
        }
        "skytop run step-response-carcass --out out" => {
            let s = json(&newest(clone, "step-response-carcass").join("summary.json"));
            assert_eq!(s["metrics"]["kind"], "step");
            assert!(s["metrics"]["settling_time_s"].as_f64().is_some());
        }
        "skytop run live-firing --set stand.dof=1" => {
            assert!(!r.stderr.contains("warning"), "{}", r.stderr);
            let s = json(&newest(clone, "live-firing").join("summary.json"));
            assert_eq!(s["overrides"], serde_json::json!(["stand.dof=1"]));
            let err = s["metrics"]["mass_error_max_pct"].as_f64().unwrap();
            println!("    live-firing --set stand.dof=1: mass error max {err:.3} %");
            // The README: the 1-DOF stand stays within 0.5 % of the true mass.
            assert!(err < 0.5, "{err}");
        }
        "skytop run scenarios/motor-lag.toml --step 5e-4" => {
            let s = json(&newest(clone, "motor-lag").join("summary.json"));
            assert_eq!(s["max_step_s"], 5e-4);
        }
        "skytop package --out fmus" => {
            for f in [
                "ThrustStand.fmu",
                "MassController.fmu",
                "LunarSimulator.fmu",
                "PilotModel.fmu",
                "StandWithController.ssp",
            ] {
                assert!(clone.join("fmus").join(f).is_file(), "{f}");
                has(f);
            }
        }
        "skytop validate fmus/ThrustStand.fmu" => {
            has("ok    smoke run");
            assert!(!all.contains("FAIL"), "{all}");
        }
        "skytop validate fmus/StandWithController.ssp" => {
            has("ok    parameter bindings");
            assert!(!all.contains("FAIL"), "{all}");
        }
        "skytop info fmus/MassController.fmu" => {
            has("identifier    MassController");
            assert!(!all.contains("Some(") && !all.contains("None"), "{all}");
            let mode = r.stdout.lines().find(|l| l.starts_with("mode ")).unwrap();
            assert!(mode.contains("straight sampling"), "{mode}");
        }
        c if c.starts_with("python3 -c 'from fmpy.ssp.simulation import simulate_ssp;") => {
            let last: f64 = r.stdout.trim().lines().last()?.trim().parse().unwrap();
            println!("    fmpy simulate_ssp: relative mass error at 12 s {last:.3e}");
            // The operational system holds the mass within 0.1 % by 12 s
            // (the tests of the system itself are tighter).
            assert!(last.abs() < 1e-3, "{last}");
        }
        "skytop run live-firing-mode3 --stop 20 --fixed-step --record-for-replay --fmu-dir fmus" => {
            let d = newest(clone, "live-firing-mode3");
            let csv = std::fs::read_to_string(d.join("replay.csv")).unwrap();
            assert_eq!(
                csv.lines().next().unwrap(),
                "time,z_sensor,force_sin,force_cos,drive_speed,enable,z_front,z_rear,force"
            );
            assert_eq!(csv.lines().count(), 1 + 20_000);
            has("fmpy simulate");
        }
        "skytop replay out/live-firing-mode3/replay.csv --fmu-dir fmus" => {
            has("controller.mass: max |replay − recorded| = 0.000e0");
        }
        c if c.starts_with("fmpy simulate fmus/MassController.fmu --input-file out/live-firing-mode3/replay.csv") => {
            let replayed = std::fs::read_to_string(clone.join("replayed.csv")).unwrap();
            let recorded =
                std::fs::read_to_string(clone.join("out/live-firing-mode3/results.csv")).unwrap();
            let col = |text: &str, name: &str| -> Vec<f64> {
                let mut lines = text.lines();
                let header: Vec<&str> = lines.next().unwrap().split(',').collect();
                let j = header
                    .iter()
                    .position(|h| h.trim_matches('"') == name)
                    .unwrap();
                lines
                    .map(|l| l.split(',').nth(j).unwrap().parse().unwrap())
                    .collect()
            };
            let (a, b) = (col(&replayed, "mass"), col(&recorded, "controller.mass"));
            let t = col(&recorded, "time");
            assert_eq!(a.len(), b.len());
            // From the loop's ignition window (5 s) on; fmpy initializes
            // from the first row, so the first second differs.
            let worst = (0..a.len())
                .filter(|&k| t[k] >= 5.0)
                .map(|k| (a[k] / b[k] - 1.0).abs())
                .fold(0.0, f64::max);
            println!("    fmpy replay: max |mass ratio - 1| from 5 s: {worst:.3e}");
            // Rounding of the CSV's shortest round-trip digits only.
            assert!(worst < 1e-9, "{worst}");
        }
        _ => return None,
    }
    Some(())
}

fn run_all(clone: &Path, target_dir: Option<&Path>, target: &Path) {
    for (file, line) in readme_commands() {
        if line.trim_start().starts_with("bash .ci/run") {
            println!("skip  ({file}) {line}");
            continue;
        }
        let t = std::time::Instant::now();
        let r = bash(clone, target_dir, &line);
        println!("run   ({file}, {:.1} s) {line}", t.elapsed().as_secs_f64());
        check(&line, &r, clone, target)
            .unwrap_or_else(|| panic!("{file}: no check for the command `{line}`"));
    }
}

/// Copies (timestamps kept, so cargo's freshness checks hold) what the
/// build needs of `release` into `to`: the build scripts' outputs, the
/// fingerprints and the libraries and metadata of `deps`. The executables
/// in `deps` (the test binaries, the largest part of the directory) are
/// left out: no README command runs a test, and the top-level artifacts
/// are the workspace's own, rebuilt in the clone anyway.
fn seed_target(release: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("deps")).unwrap();
    let cp = |from: Vec<PathBuf>, to: &Path| {
        let st = Command::new("cp")
            .arg("-a")
            .args(&from)
            .arg(to)
            .status()
            .expect("cp");
        assert!(
            st.success(),
            "cp -a {} files to {}",
            from.len(),
            to.display()
        );
    };
    cp(
        vec![release.join("build"), release.join(".fingerprint")],
        to,
    );
    let libs: Vec<PathBuf> = std::fs::read_dir(release.join("deps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some())
        .collect();
    cp(libs, &to.join("deps"));
}

#[test]
fn readme_commands_work_on_a_fresh_clone_with_and_without_cargo_target_dir() {
    let tmp = tempfile::tempdir().unwrap();
    let clone = tmp.path().join("clone");
    let st = Command::new("git")
        .args(["clone", "-q", "--no-hardlinks"])
        .arg(root())
        .arg(&clone)
        .status()
        .expect("git clone");
    assert!(st.success());
    // Seed the clone's target/release with this build (see the top).
    let exe = std::env::current_exe().unwrap();
    let release = exe.parent().unwrap().parent().unwrap();
    seed_target(release, &clone.join("target/release"));

    // CARGO_TARGET_DIR unset: ./target.
    let target = clone.join("target");
    run_all(&clone, None, &target);

    // CARGO_TARGET_DIR set (and no ./target): the same build, moved.
    let elsewhere = tmp.path().join("cargo-target");
    std::fs::rename(&target, &elsewhere).unwrap();
    std::fs::remove_dir_all(clone.join("out")).unwrap();
    std::fs::remove_dir_all(clone.join("fmus")).unwrap();
    let _ = std::fs::remove_file(clone.join("replayed.csv"));
    run_all(&clone, Some(&elsewhere), &elsewhere);
    assert!(!clone.join("target").exists());
}
