//! Accuracy of the master with the real FMUs: the event-located run (a
//! communication point on every zero crossing of z_sensor, 1 ms maximum
//! step) against a fixed 10 µs-step run of the same short scenario; and a
//! smoke run of `skytop bench` (timings printed, not asserted).

use skytop::run::{run_scenario_recorded, Recording};
use skytop::{RunOptions, Scenario};

fn at(rec: &Recording, name: &str, t: f64) -> f64 {
    let k = rec
        .time
        .iter()
        .position(|&x| (x - t).abs() < 1e-12)
        .unwrap_or_else(|| panic!("no point at {t} s"));
    rec.column(name).expect("recorded")[k]
}

/// step-response-live cut to 5 s (loop closed at 2 s, 1963 power train,
/// mode 1): the controller's mass on the 1 ms grid, 2.5-5 s, event-located
/// against fixed 10 µs steps.
///
/// What differs between the two is not where the crossings are (located to
/// 1 ns; the fixed run's linear interpolation is exact to (ωh)² ≈ 5e-7) but
/// the stand's hold of `drive_current` over each communication step: the
/// comparator's pulses reach the mag-amp through a zero-order hold as long
/// as the step, which the controller compensates (`hold_compensation`: it
/// outputs the predicted mean over the coming step and carries the hold
/// error). The remaining difference shrinks with the maximum step, which the
/// test shows at 1, 0.5 and 0.2 ms, and at the default 1 ms the event-located
/// run is within 1e-4 with 100x fewer steps (asserted: at least 10x).
#[test]
fn event_location_matches_a_fixed_10us_run_with_far_fewer_steps() {
    let s = Scenario::builtin("step-response-live")
        .expect("built-in")
        .expect("parses");
    let base = RunOptions {
        stop: Some(5.0),
        ..RunOptions::default()
    };
    let fixed_opts = RunOptions {
        fixed_step: true,
        max_step: Some(1e-5),
        ..base.clone()
    };
    let (fx, rec_fx) = run_scenario_recorded(&s, &fixed_opts).expect("fixed-step run");
    let mut diffs = Vec::new();
    for max_step in [1e-3, 5e-4, 2e-4] {
        let opts = RunOptions {
            max_step: Some(max_step),
            ..base.clone()
        };
        let (ev, rec_ev) = run_scenario_recorded(&s, &opts).expect("event-located run");
        let mut worst: f64 = 0.0;
        for k in 2500..=5000 {
            let t = k as f64 * 1e-3;
            let a = at(&rec_ev, "controller.mass", t);
            let b = at(&rec_fx, "controller.mass", t);
            worst = worst.max((a - b).abs() / b.abs());
        }
        println!(
            "max step {max_step:e} s: controller mass 2.5-5 s, max relative difference {worst:.3e}; \
             event-located {} steps ({} rolled back, {} crossings, {:.2} s wall), fixed 10 µs {} steps ({:.2} s wall)",
            ev.stats.steps, ev.stats.rejected_steps, ev.stats.crossings, ev.wall_time_s, fx.stats.steps, fx.wall_time_s
        );
        assert!(ev.stats.steps * 10 <= fx.stats.steps, "not far fewer steps");
        diffs.push(worst);
    }
    assert!(
        diffs[0] > diffs[1] && diffs[1] > diffs[2],
        "the hold error does not shrink with the step: {diffs:?}"
    );
    assert!(
        diffs[0] <= 1e-4,
        "max relative difference {:.3e} > 1e-4 at the default 1 ms",
        diffs[0]
    );
}

/// `skytop bench` with a short stop time: it runs all three masters and
/// prints the ratios (timing is not asserted).
#[test]
fn bench_smoke() {
    let s = Scenario::builtin("live-firing")
        .expect("built-in")
        .expect("parses");
    let options = skytop::bench::BenchOptions {
        stop: Some(2.0),
        ..Default::default()
    };
    let report = skytop::bench::bench(&s, &options).unwrap_or_else(|e| panic!("{e:#}"));
    println!("{report}");
    for tool in ["skytop", "fmpy", "libcosim"] {
        assert!(report.contains(tool), "{report}");
    }
}
