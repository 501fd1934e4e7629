//! The lunar-landing scenarios (Adams & Goode 1969; REFERENCE Part B), end
//! to end with the LunarSimulator and PilotModel FMUs packaged from the
//! built binaries, checked against what the report describes. Each
//! scenario runs once (cached); each check is its own test and prints the
//! figures it measured. Closed-loop roots are identified from the recorded
//! responses (Prony, `fmu_pilot::identify`).
//!
//! Bands (why each is what it is):
//! * single-loop-servo (Fig. 12a): ζ within 0.02 of the plot-read 0.36,
//!   0.26, 0.17 and of REFERENCE B6's computed 0.084 for the second-order
//!   servo at 10 rad/s; ωn within 0.06 rad/s of the printed 3.3 (two
//!   digits); instability onset bracketed by ±5 % of τf = 3.35 rad/s.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use fmu_pilot::identify::{fmt_roots, identify, least_damped, Root};
use skytop::run::{run_scenario_recorded, Recording};
use skytop::{RunOptions, RunSummary, Scenario};

type Run = Arc<(RunSummary, Recording)>;

/// Runs a built-in scenario with `--set`-style overrides, once per test
/// process for each distinct override list.
fn run_with(name: &str, overrides: &[&str]) -> Run {
    static CACHE: OnceLock<Mutex<HashMap<String, Arc<OnceLock<Run>>>>> = OnceLock::new();
    let key = std::iter::once(name)
        .chain(overrides.iter().copied())
        .collect::<Vec<_>>()
        .join(" ");
    let cell = {
        let mut map = CACHE
            .get_or_init(|| Mutex::new(HashMap::new()))
            .lock()
            .unwrap();
        map.entry(key.clone()).or_default().clone()
    };
    cell.get_or_init(|| {
        let mut s = Scenario::builtin(name)
            .unwrap_or_else(|| panic!("no built-in scenario {name}"))
            .unwrap_or_else(|e| panic!("{name}: {e:#}"));
        for o in overrides {
            s.apply_override(o)
                .unwrap_or_else(|e| panic!("{key}: {e:#}"));
        }
        let (summary, rec) = run_scenario_recorded(&s, &RunOptions::default())
            .unwrap_or_else(|e| panic!("{key}: {e:#}"));
        println!(
            "{key}: {} steps, {:.2} s wall",
            summary.stats.steps, summary.wall_time_s
        );
        Arc::new((summary, rec))
    })
    .clone()
}

fn run(name: &str) -> Run {
    run_with(name, &[])
}

fn col<'a>(rec: &'a Recording, name: &str) -> &'a [f64] {
    rec.column(name)
        .unwrap_or_else(|| panic!("{name} not recorded"))
}

/// The recording's communication step [s] (a fixed-step run).
fn step_of(rec: &Recording) -> f64 {
    rec.time[1] - rec.time[0]
}

/// Roots of order `n` identified from `name` sampled every `every` points.
fn roots_of(rec: &Recording, name: &str, every: usize, n: usize) -> Vec<Root> {
    let y: Vec<f64> = col(rec, name).iter().step_by(every).copied().collect();
    identify(&y, step_of(rec) * every as f64, n)
}

// ---------------------------------------------------------------- Fig. 12a

/// The least-damped root of one single-loop pair (vehicle 2 + pilot 2 +
/// servo states), from θ sampled every 10 ms.
fn single_loop_mode(rec: &Recording, plant: &str, servo_states: usize) -> Root {
    let roots = roots_of(rec, &format!("{plant}.theta"), 10, 4 + servo_states);
    let m = least_damped(&roots).unwrap_or_else(|| panic!("{plant}: no oscillatory root"));
    println!(
        "{plant}: ζ = {:.4}, ωn = {:.4} rad/s; roots {}",
        m.zeta(),
        m.wn(),
        fmt_roots(&roots)
    );
    m
}

#[test]
fn single_loop_servo_damping() {
    let r = run("single-loop-servo");
    let rec = &r.1;
    let none = single_loop_mode(rec, "none", 0);
    assert!((none.zeta() - 0.36).abs() < 0.02 && (none.wn() - 3.3).abs() < 0.06);
    for (plant, states, want) in [("lag20", 1, 0.26), ("lag10", 1, 0.17), ("second10", 2, 0.084)] {
        let m = single_loop_mode(rec, plant, states);
        assert!((m.zeta() - want).abs() < 0.02, "{plant}: ζ = {} (want {want})", m.zeta());
    }
}

/// τf 5 % below the report's onset of 3.35 rad/s is unstable, 5 % above
/// is stable (the lag10 pair with its frequency overridden).
#[test]
fn single_loop_first_order_onset_bracketed() {
    for (tau, unstable) in [(3.35 * 0.95, true), (3.35 * 1.05, false)] {
        let set = format!("lag10.servo_frequency={tau}");
        let r = run_with("single-loop-servo", &[&set]);
        let m = single_loop_mode(&r.1, "lag10", 1);
        println!("τf = {tau:.3} rad/s: ζ = {:.4}", m.zeta());
        assert_eq!(m.zeta() < 0.0, unstable, "τf = {tau}: ζ = {}", m.zeta());
    }
}
