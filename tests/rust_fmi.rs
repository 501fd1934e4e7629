//! The packaged FMUs in the importers of the rust-fmi project: the `fmi`
//! crate and its simulator `fmi-sim` (versions in
//! `tests/importers/Cargo.lock`), built from crates.io by this test into
//! `<target>/importers/` (`tests/importers/Cargo.toml` says why it is a
//! package of its own; `.ci/run` installs the libclang its bindgen needs).
//!
//! * `rust-fmi-cosim` (`tests/importers/src/main.rs`), a fixed-step master
//!   on the `fmi` crate, runs the operational live firing
//!   (`live-firing-mode4`: the two packaged FMUs, the scenario's
//!   parameters, connections and loop closure, exported from the scenario
//!   by `cosim_spec`) to 3 s past ignition at 1 ms, in both coupling
//!   orders, against skytop's `--fixed-step` run of the same scenario;
//!   and the lunar translation (LunarSimulator and PilotModel) the same way.
//! * `fmi-sim` runs each packaged FMU alone on the inputs it had in a
//!   skytop run (`--record-for-replay`), against `skytop replay` of the
//!   same recording, the FMU alone in skytop.
//!
//! Every communication point of every recorded variable is compared.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

use skytop::master::{to_ticks, Coupling};
use skytop::registry::FMUS;
use skytop::run::{run_scenario_recorded, Recording, RunOptions};
use skytop::scenario::Scenario;

mod cosim_spec;
use cosim_spec::cosim_spec;

/// The importers run the same FMU binaries with the same parameters,
/// inputs, step, coupling order and time points (the time arguments can
/// differ in the last bit: fmi-sim passes fmi2DoStep(k·h, h) with h =
/// 0.001 at every step, skytop (t_k, t_(k+1) − t_k) with t_k = k ns / 10⁹,
/// an h that differs from 0.001 in the last bit from the step at 8 ms on;
/// the traces differ by that rounding, ~1e-14 of the peak, up to ~1e-8
/// for mode 4's mass rate, whose first estimates at 0.4 s come from a
/// nearly determined fit).
/// The 1e-6 leaves room for such rounding and nothing else: a step
/// of loop delay differs by 0.5 of the peak
/// (`the_comparison_sees_a_step_of_loop_delay`), an input a step late by
/// 4e-2 (`fmi_sim_input`).
const TOLERANCE: f64 = 1e-6;

/// The live firing's stop time [s]: ignition is at 5 s (the loop closes at
/// 1 s), so 3 s of the burn.
const LIVE_STOP: f64 = 8.0;

/// The run each FMU is replayed from: (scenario, instance, stop [s]). The
/// live firing to 5 s past ignition.
const STANDALONE: [(&str, &str, f64); 4] = [
    ("live-firing-mode4", "stand", 10.0),
    ("live-firing-mode4", "controller", 10.0),
    ("lunar-translation", "low", 10.0),
    ("lunar-translation", "pilot_low", 10.0),
];

struct Importers {
    cosim: PathBuf,
    fmi_sim: PathBuf,
}

/// Builds `tests/importers` once per test process (one cargo build of
/// both binaries: they share the `fmi` crate's build).
fn importers() -> &'static Importers {
    static BUILT: OnceLock<Importers> = OnceLock::new();
    BUILT.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(|d| root.join(d))
            .unwrap_or_else(|| root.join("target"))
            .join("importers");
        let started = Instant::now();
        let out = Command::new(env!("CARGO"))
            .args(["build", "--locked", "--manifest-path"])
            .arg(root.join("tests/importers/Cargo.toml"))
            .arg("--target-dir")
            .arg(&target)
            .args(["-p", "skytop-importers", "-p", "fmi-sim"])
            .output()
            .expect("run cargo");
        assert!(
            out.status.success(),
            "building tests/importers failed (fmi-sys runs bindgen: it needs libclang, \
             Debian's libclang-dev, which .ci/run installs):\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        println!(
            "tests/importers built in {:.1} s ({})",
            started.elapsed().as_secs_f64(),
            target.display()
        );
        let bin = target.join("debug");
        Importers {
            cosim: bin.join("rust-fmi-cosim"),
            fmi_sim: bin.join("fmi-sim"),
        }
    })
}

/// The version of `package` in `tests/importers/Cargo.lock` (`fmi-sim
/// --version` prints it as an error and exits 1).
fn locked_version(package: &str) -> String {
    let lock = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/importers/Cargo.lock"),
    )
    .expect("tests/importers/Cargo.lock");
    let entry = format!("name = \"{package}\"\nversion = \"");
    let at = lock.find(&entry).expect("package in Cargo.lock") + entry.len();
    lock[at..].split('"').next().unwrap_or_default().to_owned()
}

/// A CSV of numbers (`true`/`false` read as 1/0) with a header.
struct Table {
    names: Vec<String>,
    time: Vec<f64>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let mut r =
            csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let names: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
        let t = names
            .iter()
            .position(|n| n == "time")
            .unwrap_or_else(|| panic!("{}: no time column", path.display()));
        let mut table = Table {
            names: names.clone(),
            time: Vec::new(),
            columns: vec![Vec::new(); names.len()],
        };
        for row in r.records() {
            let row = row.unwrap();
            for (c, x) in table.columns.iter_mut().zip(row.iter()) {
                c.push(match x.trim() {
                    "true" => 1.0,
                    "false" => 0.0,
                    x => x
                        .parse()
                        .unwrap_or_else(|e| panic!("{}: '{x}': {e}", path.display())),
                });
            }
        }
        table.time = table.columns[t].clone();
        table
    }

    fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }
}

/// max |ours − theirs| / peak |value| of one variable over the run (the
/// displacements, phases and currents pass through zero, where a
/// point-by-point relative difference means nothing); the first time the
/// two differ at all.
fn difference(ours: &[f64], theirs: &[f64], time: &[f64]) -> (f64, Option<f64>) {
    let (rel, first, _) = difference_at(ours, theirs, time);
    (rel, first)
}

/// [`difference`], and the time of the largest difference.
fn difference_at(ours: &[f64], theirs: &[f64], time: &[f64]) -> (f64, Option<f64>, f64) {
    assert_eq!(ours.len(), theirs.len(), "samples");
    let peak = ours
        .iter()
        .chain(theirs)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let (worst, at) = ours
        .iter()
        .zip(theirs)
        .zip(time)
        .map(|((a, b), t)| ((a - b).abs(), *t))
        .fold((0.0f64, time[0]), |m, d| if d.0 > m.0 { d } else { m });
    let first = ours
        .iter()
        .zip(theirs)
        .position(|(a, b)| a != b)
        .map(|k| time[k]);
    (if peak > 0.0 { worst / peak } else { worst }, first, at)
}

/// Both time columns hold the same communication points (to the tick).
fn same_points(what: &str, ours: &[f64], theirs: &[f64]) {
    assert_eq!(ours.len(), theirs.len(), "{what}: communication points");
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        assert_eq!(to_ticks(*a), to_ticks(*b), "{what}: point {k}");
    }
}

fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// What [`coupled`] gives: each recorded variable's (name, difference,
/// first time it differs), rust-fmi's table and skytop's recording.
type Coupled = (Vec<(String, f64, Option<f64>)>, Table, Recording);

/// Scenario `name` to `stop` under rust-fmi-cosim and skytop (fixed steps)
/// in `coupling`.
fn coupled(name: &str, stop: f64, coupling: Coupling, fmu_dir: &Path) -> Coupled {
    let scenario = Scenario::builtin(name)
        .expect("built-in scenario")
        .expect("parses");
    let options = RunOptions {
        fmu_dir: Some(fmu_dir.to_path_buf()),
        stop: Some(stop),
        fixed_step: true,
        coupling: Some(coupling),
        ..RunOptions::default()
    };
    let (summary, rec) = run_scenario_recorded(&scenario, &options).expect("skytop run");
    assert!(!summary.stats.event_location, "fixed steps");

    let names: Vec<&str> = scenario.record.iter().map(String::as_str).collect();
    let mut spec = cosim_spec(&scenario, fmu_dir, &names, stop);
    spec["coupling"] = serde_json::to_value(coupling).unwrap();
    let spec_path = fmu_dir.join(format!("spec-{name}-{coupling:?}.json"));
    let csv = fmu_dir.join(format!("rust-fmi-{name}-{coupling:?}.csv"));
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let said = run(
        Command::new(&importers().cosim).arg(&spec_path).arg(&csv),
        "rust-fmi-cosim",
    );
    print!("{said}");
    let theirs = Table::read(&csv);
    same_points("rust-fmi", &rec.time, &theirs.time);
    let figures = names
        .iter()
        .map(|n| {
            let ours = rec.column(n).expect("recorded");
            let t = theirs.column(n).unwrap_or_else(|| panic!("rust-fmi: no {n}"));
            let (rel, first) = difference(ours, t, &rec.time);
            println!(
                "{name} ({coupling:?}): {n}: max |skytop - rust-fmi| / peak = {rel:.3e}, first difference at {}",
                first.map_or("never".to_owned(), |t| format!("{t} s"))
            );
            ((*n).to_owned(), rel, first)
        })
        .collect();
    (figures, theirs, rec)
}

fn assert_agree(name: &str, coupling: Coupling, figures: &[(String, f64, Option<f64>)]) {
    for (n, rel, _) in figures {
        assert!(
            *rel <= TOLERANCE,
            "{name} ({coupling:?}): {n} differs from skytop by {rel:.3e} of its peak (> {TOLERANCE:e})"
        );
    }
}

/// The operational live firing through ThrustStand.fmu and
/// MassController.fmu imported by the `fmi` crate, in skytop's default
/// coupling (Gauss–Seidel) and in Jacobi order, agrees with skytop's
/// fixed-step runs of the scenario.
#[test]
fn rust_fmi_runs_the_live_firing_as_skytop() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    for coupling in [Coupling::GaussSeidel, Coupling::Jacobi] {
        let (figures, theirs, _) = coupled("live-firing-mode4", LIVE_STOP, coupling, dir.path());
        assert_agree("live-firing-mode4", coupling, &figures);
        // The run covers the burn: the motor lost mass after ignition.
        let mass = theirs.column("stand.mass").unwrap();
        let at = |t: f64| mass[theirs.time.iter().position(|x| *x >= t).unwrap()];
        assert!(at(LIVE_STOP) < at(5.0), "no burn in the compared run");
    }
}

/// LunarSimulator.fmu and PilotModel.fmu under the `fmi` crate: Fig. 6's
/// translation (three vehicle-pilot pairs, the commands set at 0), 20 s
/// at 1 ms, the scenario's Gauss–Seidel order.
#[test]
fn rust_fmi_runs_the_lunar_translation_as_skytop() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    let (figures, theirs, _) =
        coupled("lunar-translation", 20.0, Coupling::GaussSeidel, dir.path());
    assert_agree("lunar-translation", Coupling::GaussSeidel, &figures);
    // The vehicles moved toward the 68.58 m command.
    let x = theirs.column("low.x").unwrap();
    assert!(x[x.len() - 1] > 10.0, "low.x = {} at 20 s", x[x.len() - 1]);
}

/// The comparison sees a step of loop delay: rust-fmi in Jacobi order
/// against skytop in Gauss–Seidel differs by far more than the tolerance.
#[test]
fn the_comparison_sees_a_step_of_loop_delay() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    let name = "live-firing-mode4";
    let (_, _, gauss_seidel) = coupled(name, LIVE_STOP, Coupling::GaussSeidel, dir.path());
    let (_, jacobi, _) = coupled(name, LIVE_STOP, Coupling::Jacobi, dir.path());
    let (worst, _) = difference(
        gauss_seidel.column("controller.mass").unwrap(),
        jacobi.column("controller.mass").unwrap(),
        &gauss_seidel.time,
    );
    println!(
        "skytop Gauss–Seidel vs rust-fmi Jacobi: controller.mass differs by {worst:.3e} of its peak"
    );
    assert!(
        worst > 1e3 * TOLERANCE,
        "Jacobi agrees with Gauss–Seidel to {worst:.3e}: the comparison does not see the coupling order"
    );
}

/// A parameter value as `--init-values` text.
fn init_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) if n.is_f64() => format!("{:e}", n.as_f64().unwrap()),
        other => other.to_string(),
    }
}

/// Each packaged FMU alone under `fmi-sim` (co-simulation, fixed output
/// interval = step) on the inputs it had in a skytop run, against `skytop
/// replay` of the same inputs.
#[test]
fn fmi_sim_runs_each_fmu_alone_as_skytop() {
    let imp = importers();
    println!(
        "fmi-sim {} (fmi {})",
        locked_version("fmi-sim"),
        locked_version("fmi")
    );
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = dir.path().join("fmus");
    skytop::package::package_all(&fmu_dir).expect("package the FMUs");
    let mut covered = Vec::new();
    let mut failures = Vec::new();
    for (scenario_name, instance, stop) in STANDALONE {
        let scenario = Scenario::builtin(scenario_name).unwrap().unwrap();
        let spec = scenario
            .instances
            .iter()
            .find(|i| i.name == instance)
            .unwrap_or_else(|| panic!("{scenario_name}: no instance {instance}"));
        covered.push(spec.fmu.clone());
        let fmu_file = fmu_dir.join(format!("{}.fmu", spec.fmu));
        let out = dir.path().join(format!("{scenario_name}-{instance}"));
        let options = RunOptions {
            out_dir: Some(out.clone()),
            fmu_dir: Some(fmu_dir.clone()),
            stop: Some(stop),
            fixed_step: true,
            // Jacobi: the inputs of the first step are those at t = 0,
            // which the FMU also had in initialization mode, so both
            // replays initialize it as the coupled run did.
            coupling: Some(Coupling::Jacobi),
            record_for_replay: Some(instance.to_owned()),
            ..RunOptions::default()
        };
        let (summary, _) = run_scenario_recorded(&scenario, &options).expect("skytop run");
        let replay_csv = summary
            .out_dir
            .expect("result directory")
            .join("replay.csv");
        let ours =
            skytop::replay::replay_run(&replay_csv, &out, Some(&fmu_dir)).expect("skytop replay");
        let ours = Table::read(&ours.out_dir.join("results.csv"));

        let input = fmi_sim_input(&replay_csv, &spec.fmu, scenario.step, dir.path());
        let result = dir.path().join(format!("fmi-sim-{instance}.csv"));
        let mut cmd = Command::new(&imp.fmi_sim);
        cmd.arg("--model")
            .arg(&fmu_file)
            .arg("--input-file")
            .arg(&input)
            .arg("--output-file")
            .arg(&result)
            .args(["co-simulation", "-s", "0", "-f", &stop.to_string()])
            .args(["--output-interval", &scenario.step.to_string()]);
        for (k, v) in &spec.parameters {
            let v = init_value(&serde_json::to_value(v).unwrap());
            cmd.arg("--init-values").arg(format!("{k}={v}"));
        }
        run(&mut cmd, &format!("fmi-sim {}", spec.fmu));
        let theirs = Table::read(&result);
        same_points(&spec.fmu, &ours.time, &theirs.time);

        let fmu = FMUS
            .iter()
            .find(|f| f.model_identifier() == spec.fmu)
            .unwrap();
        let outputs: Vec<&str> = fmu
            .info
            .variables
            .iter()
            .filter(|v| v.causality == fmi2::Causality::Output)
            .map(|v| v.name)
            .collect();
        assert!(!outputs.is_empty());
        for name in outputs {
            let o = ours
                .column(&format!("{instance}.{name}"))
                .unwrap_or_else(|| panic!("skytop replay: no {instance}.{name}"));
            let t = theirs
                .column(name)
                .unwrap_or_else(|| panic!("fmi-sim: no {name}"));
            let (rel, first, at) = difference_at(o, t, &ours.time);
            println!(
                "{} alone ({scenario_name}.{instance}, {stop} s): {name}: max |skytop - fmi-sim| / peak = {rel:.3e} (at {at} s), first difference at {}",
                spec.fmu,
                first.map_or("never".to_owned(), |t| format!("{t} s"))
            );
            if rel > TOLERANCE {
                failures.push(format!("{}.{name}: {rel:.3e}", spec.fmu));
            }
        }
    }
    for fmu in FMUS {
        assert!(
            covered.iter().any(|c| c == fmu.model_identifier()),
            "{} is not run under fmi-sim",
            fmu.model_identifier()
        );
    }
    assert!(
        failures.is_empty(),
        "fmi-sim differs from skytop by more than {TOLERANCE:e} of the peak:\n{}",
        failures.join("\n")
    );
}

/// fmi-sim's input file from a `replay.csv`: row k holds the inputs of the
/// step from t_k. fmi-sim (0.7.0, `sim/io.rs`, `sim/interpolation.rs`)
/// sets each input at t_k before the step: a continuous input interpolated
/// linearly at t_k (at a row's time: that row), a discrete one (Boolean,
/// Integer) from the last row *before* t_k (`find_index` with
/// `after_event = false`: the left limit). Given `replay.csv` as it is,
/// MassController's `enable` reaches it a step late and its drive current
/// differs from skytop's by 4e-2 of the peak from 1.001 s on. So the
/// discrete columns are written one row earlier, and the times as fmi-sim
/// computes them (k·h, which can be an ulp off t_k = k ns / 10⁹: a
/// discrete lookup would then land on the wrong row). Every number is
/// written in exponent form: fmi-sim infers each column's type from its
/// first 100 rows, and a Real input written `0` there is read as an
/// integer column ("Parser error: Error while parsing value
/// '-675.8080887750447' as type 'Int64' for column 8 at line 151").
fn fmi_sim_input(replay_csv: &Path, fmu: &str, step: f64, dir: &Path) -> PathBuf {
    let table = Table::read(replay_csv);
    let entry = FMUS.iter().find(|f| f.model_identifier() == fmu).unwrap();
    // fmi-sim's split (`sim/fmi2/schema.rs`): continuous variability or not.
    let discrete: Vec<bool> = table
        .names
        .iter()
        .map(|n| {
            entry.info.variables.iter().any(|v| {
                v.name == n
                    && v.causality == fmi2::Causality::Input
                    && v.variability != fmi2::Variability::Continuous
            })
        })
        .collect();
    let n = table.time.len();
    for (c, d) in discrete.iter().enumerate() {
        // The step from t_0 gets row 1's value: it must be row 0's.
        assert!(
            !d || n < 2 || table.columns[c][0] == table.columns[c][1],
            "{}: {} changes at the first step",
            replay_csv.display(),
            table.names[c]
        );
    }
    let mut text = table.names.join(",");
    text.push('\n');
    for k in 0..n {
        for (c, name) in table.names.iter().enumerate() {
            if c > 0 {
                text.push(',');
            }
            let x = if name == "time" {
                0.0 + k as f64 * step
            } else if discrete[c] {
                table.columns[c][(k + 1).min(n - 1)]
            } else {
                table.columns[c][k]
            };
            text.push_str(&format!("{x:e}"));
        }
        text.push('\n');
    }
    let path = dir.join(format!("fmi-sim-input-{fmu}.csv"));
    std::fs::write(&path, text).unwrap();
    path
}
