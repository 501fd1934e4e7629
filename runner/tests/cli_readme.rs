//! The README's first command, `cargo build --release --workspace &&
//! ./target/release/skytop run`: the built `skytop` binary, with no
//! `--fmu-dir` and no `SKYTOP_FMU_DIR`, packages the built-in FMUs from the
//! binaries beside it and runs the default scenario (live-firing), writing
//! `out/live-firing/` in the current directory. `--stop 3` keeps it short
//! (the full burn runs in tests/scenarios_e2e.rs).

use std::process::Command;

#[test]
fn skytop_run_default_scenario_from_a_fresh_directory() {
    let cwd = tempfile::tempdir().expect("tmp");
    let out = Command::new(env!("CARGO_BIN_EXE_skytop"))
        .args(["run", "--stop", "3"])
        .current_dir(cwd.path())
        .env_remove("SKYTOP_FMU_DIR")
        .env_remove("SKYTOP_LIB_DIR")
        .output()
        .expect("run skytop");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}{stderr}");
    assert!(
        out.status.success(),
        "exit {:?}: {stderr}",
        out.status.code()
    );
    let dir = cwd.path().join("out/live-firing");
    for f in ["results.csv", "summary.json", "mass.svg", "frequency.svg"] {
        assert!(dir.join(f).is_file(), "{f} missing in {}", dir.display());
    }
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv");
    let mut lines = csv.lines();
    let header = lines.next().expect("header");
    assert!(header.starts_with("time,stand."), "header: {header}");
    for col in ["stand.mass", "controller.mass", "controller.locked"] {
        assert!(header.split(',').any(|c| c == col), "no {col} in {header}");
    }
    // 3 s in 1 ms steps plus the located crossings, plus t = 0.
    let rows = lines.count();
    assert!(rows > 3000, "{rows} rows");
    let last: f64 = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .expect("last time");
    assert_eq!(last, 3.0);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["scenario"], "live-firing");
    assert!(stdout.contains("live-firing"), "{stdout}");
}
