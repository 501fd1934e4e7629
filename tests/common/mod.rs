//! What the end-to-end scenario tests share: each built-in scenario run
//! once per test process (for each distinct override list) and its
//! recorded columns looked up by name.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use skytop::run::{run_scenario_recorded, Recording};
use skytop::{RunOptions, RunSummary, Scenario};

pub type Run = Arc<(RunSummary, Recording)>;

/// Runs a built-in scenario once per test process.
pub fn run(name: &str) -> Run {
    run_with(name, &[])
}

/// Runs a built-in scenario with `--set`-style overrides, once per test
/// process for each distinct override list.
pub fn run_with(name: &str, overrides: &[&str]) -> Run {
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
            "{key}: {} steps, {} crossings, {:.2} s wall; metrics {:?}",
            summary.stats.steps, summary.stats.crossings, summary.wall_time_s, summary.metrics
        );
        Arc::new((summary, rec))
    })
    .clone()
}

/// The recorded column `name` (a test error if it was not recorded).
pub fn col<'a>(rec: &'a Recording, name: &str) -> &'a [f64] {
    rec.column(name)
        .unwrap_or_else(|| panic!("{name} not recorded"))
}
