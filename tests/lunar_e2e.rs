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
//! * Fig. 4: the first cable mode's swing grows (> 1.5× from 5-10 s to
//!   15-20 s) with the high pendulum damping gain and decays with the low.
//! * Fig. 5: "well" and "poorly" damped as ζ ≥ 0.3 and ≤ 0.15; the periods
//!   are printed (the drive moves them off the design point).
//! * Figs 7, 9: pendulum periods 2π/ωn within 10 % of 4.5/8 s and 5/8 s.
//! * Figs 6, 11: the free-flight reference within 10 % of REFERENCE B4's
//!   time to 90 %, no overshoot at its 0.1 % resolution; Fig. 11's low gain
//!   overshoots more than the high gain. Fig. 6's low-gain instability is
//!   not reproduced (printed, see the test).
//! * jets: printed; the translation ends within 5 % of the mark.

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
    for (plant, states, want) in [
        ("lag20", 1, 0.26),
        ("lag10", 1, 0.17),
        ("second10", 2, 0.084),
    ] {
        let m = single_loop_mode(rec, plant, states);
        assert!(
            (m.zeta() - want).abs() < 0.02,
            "{plant}: ζ = {} (want {want})",
            m.zeta()
        );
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

// ------------------------------------------------- open-loop facility tests

/// The samples of `name` from `t0` on, every `every` points.
fn tail(rec: &Recording, name: &str, t0: f64, every: usize) -> Vec<f64> {
    let y = col(rec, name);
    (0..rec.time.len())
        .filter(|&k| rec.time[k] >= t0 - 1e-9)
        .step_by(every)
        .map(|k| y[k])
        .collect()
}

/// The oscillatory root of `name` (recorded from `t0` on, when the input
/// is held again) with ωn in `band` [rad/s]: the pendulum mode among the
/// drive's and the cable's. Order 8 covers the facility with a massless
/// cable (xB, φ and rates), the drive's pressure and the stroker
/// integral, with room for the stroker lag of Appendix A.
fn mode_in_band(rec: &Recording, name: &str, t0: f64, band: (f64, f64)) -> Root {
    let every = 20;
    let y = tail(rec, name, t0, every);
    let roots = identify(&y, step_of(rec) * every as f64, 8);
    let m = roots
        .iter()
        .filter(|r| r.im > 1e-6 && r.wn() > band.0 && r.wn() < band.1)
        .min_by(|a, b| a.zeta().total_cmp(&b.zeta()))
        .copied()
        .unwrap_or_else(|| panic!("{name}: no root in {band:?}: {}", fmt_roots(&roots)));
    println!(
        "{name}: mode ωn = {:.3} rad/s, ζ = {:.3}, period 2π/ωn = {:.2} s; roots {}",
        m.wn(),
        m.zeta(),
        period(&m),
        fmt_roots(&roots)
    );
    m
}

/// The report's period of a mode, 2π/ωn ("1.57 rad/sec (a period of 4
/// seconds)").
fn period(m: &Root) -> f64 {
    2.0 * std::f64::consts::PI / m.wn()
}

/// Peak-to-peak of `name` over [t0, t1].
fn swing(rec: &Recording, name: &str, t0: f64, t1: f64) -> f64 {
    let y = col(rec, name);
    let w: Vec<f64> = (0..rec.time.len())
        .filter(|&k| rec.time[k] >= t0 && rec.time[k] <= t1)
        .map(|k| y[k])
        .collect();
    let hi = w.iter().copied().fold(f64::MIN, f64::max);
    let lo = w.iter().copied().fold(f64::MAX, f64::min);
    hi - lo
}

/// Fig. 4: with the high pendulum damping gain the first cable mode's
/// swing grows, with the low one it does not. The ratio of the swing over
/// the last 5 s to that over 5-10 s: > 1.5 is growth beyond the step's
/// transient, < 1 decay (measured figures printed).
#[test]
fn fig_4_high_damping_gain_destabilizes_the_first_cable_mode() {
    let r = run("lunar-cable-mode");
    let rec = &r.1;
    for (inst, grows) in [("low_gain", false), ("high_gain", true)] {
        let name = format!("{inst}.cable_mode_1");
        let (early, late) = (swing(rec, &name, 5.0, 10.0), swing(rec, &name, 15.0, 20.0));
        println!(
            "{inst}: first cable mode swing 5-10 s {early:.4e} m, 15-20 s {late:.4e} m, ratio {:.2}",
            late / early
        );
        if grows {
            assert!(late / early > 1.5, "{inst}: ratio {}", late / early);
        } else {
            assert!(late / early < 1.0, "{inst}: ratio {}", late / early);
        }
        // The FMU says so at initialization, from its own linearization,
        // and the run's summary keeps the warning.
        let warned =
            r.0.warnings
                .iter()
                .any(|w| w.starts_with(&format!("{inst}: ")) && w.contains("unstable on its own"));
        assert_eq!(warned, grows, "{inst}: {:?}", r.0.warnings);
    }
}

/// Fig. 5: the vehicle velocity after the 2-s impulse oscillates with
/// the pendulum mode, well damped at the 1.57 rad/s setting (period 4 s),
/// poorly at 2.5 rad/s (2.5 s). Checked: the 1.57 setting's mode is better
/// damped than the 2.5 setting's and ζ ≥ 0.3 vs ≤ 0.15 ("well" and
/// "poorly" damped); the damped periods are printed beside the report's
/// (the actual drive moves the mode off the design point).
#[test]
fn fig_5_well_and_poorly_damped_settings() {
    let r = run("lunar-thrust-impulse");
    let rec = &r.1;
    let well = mode_in_band(rec, "p157.velocity", 3.0, (0.5, 4.0));
    let poor = mode_in_band(rec, "p250.velocity", 3.0, (0.5, 4.0));
    println!(
        "Fig. 5: 1.57 setting period {:.2} s (report 4), 2.5 setting period {:.2} s (report 2.5)",
        period(&well),
        period(&poor)
    );
    assert!(well.zeta() >= 0.3 && poor.zeta() <= 0.15);
}

/// Fig. 7: the cable angle after the impulse shows the 4.5 s (1.4 rad/s)
/// and the 8 s (0.785 rad/s) pendulum modes. Periods 2π/ωn within 10 %:
/// the actual drive (eq 7, 6.5 rad/s) moves the closed-loop mode off the
/// ideal-source design point the gains are set from (fmu-lunar README).
#[test]
fn fig_7_pendulum_periods() {
    let r = run("lunar-cable-angle");
    let rec = &r.1;
    for (inst, want) in [("p140", 4.5), ("p0785", 8.0)] {
        let m = mode_in_band(rec, &format!("{inst}.cable_angle"), 3.0, (0.3, 3.0));
        let t = period(&m);
        println!("Fig. 7 {inst}: period {t:.2} s (report {want})");
        assert!((t / want - 1.0).abs() < 0.10, "{inst}: period {t}");
    }
}

/// Fig. 9: the cable angle after a bridge-acceleration step with the
/// refined drive (Appendix A), periods 5 s and 8 s; within 10 % as Fig. 7.
#[test]
fn fig_9_refined_drive_periods() {
    let r = run("lunar-refined-drive");
    let rec = &r.1;
    for (inst, want) in [("p5s", 5.0), ("p8s", 8.0)] {
        let m = mode_in_band(rec, &format!("{inst}.cable_angle"), 1.0, (0.3, 3.0));
        let t = period(&m);
        println!(
            "Fig. 9 {inst}: period {t:.2} s (report {want}), ζ {:.3}",
            m.zeta()
        );
        assert!((t / want - 1.0).abs() < 0.10, "{inst}: period {t}");
    }
}

// ------------------------------------------------ closed-loop translations

/// 225 ft in metres.
const STEP_225_FT: f64 = 225.0 * 0.3048;

/// Figures of one translation: time to 90 %, overshoot [%], max |θ| [deg],
/// final position [ft], max |x − x_free| [ft] and max |θ − θ_free| [deg]
/// (the report's Figs. 6 and 11 show θ).
struct Translation {
    t90: f64,
    overshoot: f64,
    theta_max: f64,
    x_final_ft: f64,
    off_free_ft: f64,
    off_free_theta: f64,
}

fn translation(rec: &Recording, vehicle: &str) -> Translation {
    let x = col(rec, &format!("{vehicle}.x"));
    let th = col(rec, &format!("{vehicle}.theta"));
    let free = col(rec, "free.x");
    let theta_free = col(rec, "free.theta");
    let t90 = x
        .iter()
        .position(|v| *v >= 0.9 * STEP_225_FT)
        .map_or(f64::NAN, |k| rec.time[k]);
    let f = Translation {
        t90,
        overshoot: (x.iter().copied().fold(f64::MIN, f64::max) / STEP_225_FT - 1.0) * 100.0,
        theta_max: th.iter().map(|v| v.abs()).fold(0.0, f64::max).to_degrees(),
        x_final_ft: x[x.len() - 1] / 0.3048,
        off_free_ft: x
            .iter()
            .zip(free)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / 0.3048,
        off_free_theta: th
            .iter()
            .zip(theta_free)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            .to_degrees(),
    };
    println!(
        "{vehicle}: t90 = {:.2} s, overshoot {:.3} %, max |θ| {:.1}°, x(end) {:.1} ft, max |x − x_free| {:.2} ft, \
         max |θ − θ_free| {:.2}°",
        f.t90, f.overshoot, f.theta_max, f.x_final_ft, f.off_free_ft, f.off_free_theta
    );
    f
}

/// Fig. 6, 40° limit. The free-flight reference: 90 % at 19.5 s, no
/// overshoot (REFERENCE B4's computed table, ±10 %; "no overshoot" at the
/// table's 0.1 % resolution, the pure lead's residual attitude mode ripples
/// below it), as `fmu-pilot/tests/multi_loop.rs` finds with the test's own
/// plant. With the simulator the report finds the response influenced and,
/// with the low gain, unstable. This reconstruction does not reproduce the
/// instability: with the massless cable (the cable modes are unstable on
/// their own at these gains, fmu-lunar README) both drives follow the
/// vehicle closely; the runs are printed, and checked only to complete the
/// translation within 1 % (they are the finding, not a target). The
/// closed loop's eigenvalues (`fmu-lunar/tests/closed_loop.rs`) find no B4
/// form and no plausible unprinted value that makes the low gain unstable.
#[test]
fn fig_6_translation_40_deg() {
    let r = run("lunar-translation");
    let rec = &r.1;
    let free = translation(rec, "free");
    assert!((free.t90 / 19.5 - 1.0).abs() < 0.10, "t90 {}", free.t90);
    assert!(free.overshoot < 0.1, "overshoot {} %", free.overshoot);
    for v in ["high", "low"] {
        let f = translation(rec, v);
        assert!(
            (f.x_final_ft / 225.0 - 1.0).abs() < 0.01,
            "{v}: x(end) {} ft",
            f.x_final_ft
        );
    }
}

/// Fig. 11, 10° limit: free flight 90 % at 25.5 s, no overshoot (B4,
/// bands as Fig. 6). The report: the high gain (4.5 s, poorly damped)
/// gives a well-controlled translation, the low gain (8 s, well damped)
/// a deterioration in damping. Checked: the low gain overshoots more than
/// the high gain and the free flight (figures printed).
#[test]
fn fig_11_translation_10_deg() {
    let r = run("lunar-translation-iterated");
    let rec = &r.1;
    let free = translation(rec, "free");
    assert!((free.t90 / 25.5 - 1.0).abs() < 0.10, "t90 {}", free.t90);
    assert!(free.overshoot < 0.1, "overshoot {} %", free.overshoot);
    let high = translation(rec, "high");
    let low = translation(rec, "low");
    assert!(
        low.overshoot > high.overshoot && low.overshoot > free.overshoot,
        "low {} %, high {} %",
        low.overshoot,
        high.overshoot
    );
}

/// The simulator's on-off jets (8°/s², 30°/s) under the pilot model made
/// for eq (8)'s proportional system: printed. Checked only that the pilot
/// still ends the translation near the mark (within 5 % after 60 s; the
/// relay leaves a limit cycle of a few feet).
#[test]
fn jets_translation() {
    let r = run("lunar-jets");
    let rec = &r.1;
    for v in ["free", "high", "low"] {
        let f = translation(rec, v);
        assert!(
            (f.x_final_ft / 225.0 - 1.0).abs() < 0.05,
            "{v}: x(end) {} ft",
            f.x_final_ft
        );
    }
}
