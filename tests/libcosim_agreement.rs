//! The FMUs under the skytop runner give the same results as under libcosim
//! (libcosimpy) at the same fixed step.
//!
//! Two coupled scenarios with both FMUs, 5 s each at 1 ms, the loop closed
//! at 2 s by a `set` action on `controller.enable`: the mode-3 shaker step
//! response (`step-response-live-mode3`) and the mode-1 power-train step
//! response (`step-response-live`). The runner runs them with
//! `--fixed-step --coupling jacobi`; `tests/python/libcosim_agreement.py`
//! runs the same FMU files under libcosim's fixed-step algorithm with the
//! same parameters (initial values), connections and the loop closure as an
//! override between two `simulate_until` calls. Every communication point
//! t = h … 5 s is compared. The lunar scenarios `single-loop-servo` (12 s)
//! and `lunar-translation` (30 s), LunarSimulator and PilotModel pairs with
//! their commands set at 0, are compared the same way.
//!
//! libcosim semantics this relies on (libcosim's `fixed_step_algorithm`
//! and `time.hpp`; the script's docstring has the details), each confirmed
//! by the results, which are bit-identical:
//! * fixed step: every slave steps from t with the inputs transferred at t,
//!   then all outputs at t + h are transferred — the runner's
//!   [`Coupling::Jacobi`]. Gauss–Seidel (the runner's default) does not
//!   agree (`gauss_seidel_does_not_agree_with_libcosim`): there the
//!   controller sees the stand at t + h, one step of loop delay less.
//! * initialization: start values are set before initialization mode,
//!   propagated through the connections in initialization mode, and the
//!   outputs after fmi2ExitInitializationMode are transferred before the
//!   first step. The runner sets parameters before initialization mode,
//!   sets every slave's connected inputs from the others' outputs before it
//!   leaves initialization mode, and copies them again before the first
//!   step; the first communication point already agrees to the bit.
//! * an override set between two `simulate_until` calls acts on the step
//!   that starts at that time, and holds — a runner `set` action at it.
//! * time: integer nanoseconds; fmi2DoStep gets t = ns / 10⁹ rounded once
//!   and h = t(k+1) − t(k) in doubles. The runner converted ticks as
//!   whole seconds + fraction (rounded twice, an ulp off at e.g. 1.118 s),
//!   which made the runs differ by ~1e-13 from t = 1.118 s on; it now
//!   converts as libcosim does ([`skytop::master::to_seconds`]).

use std::path::Path;

use skytop::master::{to_ticks, Coupling};
use skytop::run::{run_scenario_recorded, RunOptions};
use skytop::scenario::Scenario;

mod cosim_spec;
use cosim_spec::cosim_spec;

mod pycheck;

/// Compared at every communication point.
const COMPARED: [&str; 5] = [
    "stand.mass",
    "controller.mass",
    "stand.z_sensor",
    "controller.drive_frequency",
    "controller.drive_current",
];

/// Stop time of both runs [s].
const STOP: f64 = 5.0;

/// Identical FMU binaries, the same step, coupling order, action time and
/// time conversion: the runs are bit-identical (0 measured). The issue's
/// 1e-6 leaves room only for what may legitimately differ between masters —
/// the order of start-value propagation in initialization mode, or the last
/// bit of t and h — which would show as a tiny offset; a coupling order off
/// by one step or an action one step late differs by 1e-3 and more once the
/// loop is closed.
const TOLERANCE: f64 = 1e-6;

/// The libcosim run: (time, one column per [`COMPARED`]) at t = h … stop.
fn run_libcosim(spec: &serde_json::Value, dir: &Path, n: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let spec_path = dir.join("spec.json");
    let csv_path = dir.join("libcosim.csv");
    std::fs::write(&spec_path, spec.to_string()).expect("write the spec");
    pycheck::run_script("libcosim_agreement.py", [&spec_path, &csv_path]);
    let mut reader = csv::Reader::from_path(&csv_path).expect("libcosim CSV");
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); n];
    for row in reader.records() {
        let row = row.expect("CSV row");
        let v: Vec<f64> = row.iter().map(|x| x.parse().expect("number")).collect();
        assert_eq!(v.len(), n + 1, "CSV columns");
        time.push(v[0]);
        for (c, x) in columns.iter_mut().zip(&v[1..]) {
            c.push(*x);
        }
    }
    (time, columns)
}

/// How far one variable of the two runs is apart.
#[derive(Debug, Clone, Copy)]
struct Difference {
    var: &'static str,
    /// max |skytop − libcosim| over the run / the variable's peak |value|
    /// (z_sensor and the drive current pass through zero, where a
    /// point-by-point relative difference means nothing).
    relative: f64,
    /// The first communication point where the two differ at all [s].
    first: Option<f64>,
}

/// Runs `name` under the runner (fixed steps, `coupling`) and under
/// libcosim and compares every communication point: [`COMPARED`] over
/// [`STOP`] for the stand's scenarios.
fn compare(name: &str, coupling: Coupling) -> Vec<Difference> {
    compare_vars(name, coupling, &COMPARED, STOP)
}

/// [`compare`] of the variables `compared` over `stop` seconds.
fn compare_vars(
    name: &str,
    coupling: Coupling,
    compared: &[&'static str],
    stop: f64,
) -> Vec<Difference> {
    compare_runs(name, coupling, compared, stop).0
}

/// [`compare_vars`], and libcosim's time and columns.
fn compare_runs(
    name: &str,
    coupling: Coupling,
    compared: &[&'static str],
    stop: f64,
) -> (Vec<Difference>, Vec<f64>, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().expect("temp dir");
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    let mut scenario = Scenario::builtin(name)
        .expect("built-in scenario")
        .expect("parses");
    scenario.record = compared.iter().map(|s| (*s).to_owned()).collect();
    let options = RunOptions {
        fmu_dir: Some(dir.path().to_path_buf()),
        stop: Some(stop),
        fixed_step: true,
        coupling: Some(coupling),
        ..RunOptions::default()
    };
    let (summary, rec) = run_scenario_recorded(&scenario, &options).expect("skytop run");
    assert!(!summary.stats.event_location, "fixed-step fallback mode");

    let spec = cosim_spec(&scenario, dir.path(), compared, stop);
    let (time, columns) = run_libcosim(&spec, dir.path(), compared.len());
    let h = scenario.step;
    let n = (stop / h).round() as usize;
    // The runner records t = 0 too; libcosim from the first step on.
    assert_eq!(rec.time.len(), n + 1, "skytop samples");
    assert_eq!(time.len(), n, "libcosim samples");
    for (k, t) in time.iter().enumerate() {
        assert_eq!(
            to_ticks(*t),
            to_ticks(rec.time[k + 1]),
            "communication point {k}"
        );
    }
    let figures = compared
        .iter()
        .zip(&columns)
        .map(|(var, theirs)| {
            let ours = &rec.column(var).expect("recorded")[1..];
            let peak = theirs
                .iter()
                .chain(ours)
                .fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = ours
                .iter()
                .zip(theirs)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f64, f64::max);
            Difference {
                var,
                relative: if peak > 0.0 { worst / peak } else { worst },
                first: ours
                    .iter()
                    .zip(theirs)
                    .position(|(a, b)| a != b)
                    .map(|k| time[k]),
            }
        })
        .collect();
    (figures, time, columns)
}

fn report(name: &str, coupling: Coupling, figures: &[Difference]) {
    for d in figures {
        let first = d.first.map_or("never".to_owned(), |t| format!("{t} s"));
        println!(
            "{name} ({coupling:?}): {}: max |skytop - libcosim| / peak = {:.3e}, first difference at {first}",
            d.var, d.relative
        );
    }
}

fn check(name: &str) {
    check_vars(name, &COMPARED, STOP);
}

fn check_vars(name: &str, compared: &[&'static str], stop: f64) {
    let figures = compare_vars(name, Coupling::Jacobi, compared, stop);
    report(name, Coupling::Jacobi, &figures);
    for d in &figures {
        assert!(
            d.relative <= TOLERANCE,
            "{name}: {} differs from libcosim by {:.3e} of its peak (> {TOLERANCE:e})",
            d.var,
            d.relative
        );
    }
}

#[test]
fn mode3_shaker_step_response_agrees_with_libcosim() {
    check("step-response-live-mode3");
}

#[test]
fn mode1_power_train_step_response_agrees_with_libcosim() {
    check("step-response-live");
}

/// The operational system, mode 4 on the 2-DOF live firing with sensor
/// noise (70 s at 1 ms), through the packaged FMUs: libcosim agrees with
/// the runner, and the mass measured under libcosim (the controller one
/// step behind the stand, as libcosim couples) is within the 2-DOF band of
/// the in-process runs from 2 s after ignition to burnout.
#[test]
fn live_firing_mode4_agrees_with_libcosim_and_measures_the_mass() {
    let compared = [
        "stand.mass",
        "controller.mass",
        "controller.probe_force",
        "controller.mass_rate",
    ];
    let (figures, time, columns) =
        compare_runs("live-firing-mode4", Coupling::Jacobi, &compared, 70.0);
    report("live-firing-mode4", Coupling::Jacobi, &figures);
    for d in &figures {
        assert!(d.relative <= TOLERANCE, "{}: {:.3e}", d.var, d.relative);
    }
    let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0usize);
    for (k, t) in time.iter().enumerate() {
        if (7.0..=65.0).contains(t) {
            let e = columns[1][k] / columns[0][k] - 1.0;
            max = max.max(e.abs());
            sum += e * e;
            n += 1;
        }
    }
    let rms = (sum / n as f64).sqrt();
    println!(
        "live-firing-mode4 under libcosim: mass error max {:.4} %, RMS {:.4} % from 2 s after ignition",
        100.0 * max,
        100.0 * rms
    );
    // The in-process Gauss–Seidel run's figures are 0.08 % / 0.015 %; a
    // step of loop delay more changes the noise's path, not the method.
    assert!(max < 3e-3 && rms < 5e-4);
}

/// The lunar scenarios with the PilotModel: Fig. 12a's single-loop task
/// (four pilot-vehicle pairs, 12 s at 1 ms) and Fig. 6's translation
/// (free flight and both simulator drives, 30 s at 1 ms).
#[test]
fn single_loop_servo_agrees_with_libcosim() {
    check_vars(
        "single-loop-servo",
        &[
            "none.theta",
            "lag10.theta",
            "second10.theta",
            "pilot_second10.delta",
        ],
        12.0,
    );
}

#[test]
fn lunar_translation_agrees_with_libcosim() {
    check_vars(
        "lunar-translation",
        &[
            "free.x",
            "high.x",
            "low.x",
            "low.cable_angle",
            "pilot_low.theta_demand",
        ],
        30.0,
    );
}

/// The comparison sees the coupling order: Gauss–Seidel (the controller
/// steps with the stand's outputs at the end of the step) is one step of
/// loop delay away from libcosim's fixed-step algorithm, and differs by far
/// more than the tolerance once the loop is closed.
#[test]
fn gauss_seidel_does_not_agree_with_libcosim() {
    let name = "step-response-live-mode3";
    let figures = compare(name, Coupling::GaussSeidel);
    report(name, Coupling::GaussSeidel, &figures);
    let worst = figures.iter().map(|d| d.relative).fold(0.0f64, f64::max);
    assert!(
        worst > 1e3 * TOLERANCE,
        "Gauss–Seidel agrees with libcosim to {worst:.3e}: the comparison does not see the coupling order"
    );
}
