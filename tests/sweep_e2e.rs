//! `skytop sweep` end to end with the built FMUs: a small noise Monte Carlo
//! of the mode-3 live firing (cut to 12 s), run whole on two threads and as
//! three shards on one thread each, merged: the merged table has the same
//! rows as the whole run (the runs are deterministic, bit-identical values),
//! and a run's row is the summary `skytop run` gives for the same
//! parameters.

use std::collections::BTreeMap;
use std::path::Path;

use skytop::sweep::{merge, parse_param, sweep, Shard, SweepOptions, SweepSpec};
use skytop::{run_scenario, RunOptions, Scenario};

fn spec() -> SweepSpec {
    let mut s = SweepSpec::parse(
        r#"
        name = "noise-test"
        scenario = "live-firing-mode3"
        set = ["stand.noise_std=3.48e-6"]
        primary = "mass_error_max_pct"
        "#,
        "test sweep",
    )
    .unwrap();
    s.parameters
        .push(parse_param("stand.noise_seed=1:5").unwrap());
    s
}

fn options(out: &Path, shard: Option<Shard>, jobs: usize) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        shard,
        jobs: Some(jobs),
        run: RunOptions {
            stop: Some(12.0),
            ..RunOptions::default()
        },
        progress: false,
        no_plots: false,
    }
}

/// The rows of a table, by run, without the loop time (wall clock).
fn rows(dir: &Path) -> BTreeMap<u64, serde_json::Map<String, serde_json::Value>> {
    std::fs::read_to_string(dir.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut r: serde_json::Map<String, serde_json::Value> =
                serde_json::from_str(l).unwrap();
            r.remove("loop_time_s");
            (r["run"].as_u64().unwrap(), r)
        })
        .collect()
}

#[test]
fn shards_merge_into_the_whole_sweep_and_a_row_is_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = sweep(&spec(), &options(tmp.path(), None, 2)).unwrap();
    assert_eq!((whole.runs, whole.failed), (5, 0));
    let stats = whole.stats.expect("a mass error in every run");
    assert_eq!(stats.n, 5);
    assert!(whole.out_dir.join("results.csv").is_file());
    assert!(whole
        .out_dir
        .join("mass_error_max_pct-distribution.png")
        .is_file());
    let mut dirs = Vec::new();
    for index in 0..3 {
        let s = sweep(
            &spec(),
            &options(tmp.path(), Some(Shard { index, count: 3 }), 1),
        )
        .unwrap();
        dirs.push(s.out_dir);
    }
    // A missing shard is an error unless asked for.
    assert!(merge(&dirs[..2], &tmp.path().join("partial"), false).is_err());
    let merged = merge(&dirs, &tmp.path().join("merged"), false).unwrap();
    assert_eq!(merged.runs, 5);
    assert_eq!(rows(&merged.out_dir), rows(&whole.out_dir));
    assert_eq!(merged.stats, whole.stats);
    // The merged CSV is sorted by run.
    let csv = std::fs::read_to_string(merged.out_dir.join("results.csv")).unwrap();
    let runs: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(runs, ["0", "1", "2", "3", "4"]);

    // Run 2 (noise_seed 3) as a plain run.
    let mut s = Scenario::resolve("live-firing-mode3").unwrap();
    s.apply_override("stand.noise_std=3.48e-6").unwrap();
    s.apply_override("stand.noise_seed=3").unwrap();
    let single = run_scenario(
        &s,
        &RunOptions {
            stop: Some(12.0),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let row = &rows(&whole.out_dir)[&2];
    assert_eq!(row["stand.noise_seed"], 3);
    assert_eq!(
        row["mass_error_max_pct"].as_f64(),
        single.metrics.mass_error_max_pct
    );
}

/// A run that fails is a row with its error; the others go on.
#[test]
fn a_failing_run_is_a_row_with_its_error() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = spec();
    s.parameters.clear();
    // noise_std is range-checked to [0, 1] m by the stand.
    s.parameters
        .push(parse_param("stand.noise_std=0.0,2.0").unwrap());
    let r = sweep(&s, &options(tmp.path(), None, 2)).unwrap();
    assert_eq!((r.runs, r.failed), (2, 1));
    let rows = rows(&r.out_dir);
    assert!(rows[&0]["error"].is_null());
    assert!(!rows[&1]["error"].as_str().unwrap().is_empty());
}
