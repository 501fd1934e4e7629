//! Mode 4's probe (`identification::Probe`) with the loop closed from the
//! first step, as an importer without timed actions runs it (`enable`'s
//! start value is true): the measured force is the drive tone plus the
//! probe the master held over the step, which is the probe's own feedback
//! path. It must behave as with the loop closed after 1 s (the shipped
//! scenarios, the operation the mode 4 tests cover), not run away, and
//! stay bounded at every ratio and level of its ranges.

use fmu_controller::identification::Probe;
use std::f64::consts::PI;

/// Runs the probe for `seconds` at drive frequency `f` [Hz], step `h`,
/// drive amplitude `f0`, the loop closed from `t_on`; returns the largest
/// |probe| and the last second's largest |probe| [N].
fn probe_run(f: f64, h: f64, f0: f64, t_on: f64, seconds: f64) -> (f64, f64) {
    probe_run_with(1.07, 2.0, f, h, f0, t_on, seconds)
}

/// As [`probe_run`] with the probe's `ratio` and `level`.
fn probe_run_with(
    ratio: f64,
    level: f64,
    f: f64,
    h: f64,
    f0: f64,
    t_on: f64,
    seconds: f64,
) -> (f64, f64) {
    let w = 2.0 * PI * f;
    let mut probe = Probe::new(ratio, level);
    let (mut held, mut max, mut last) = (0.0f64, 0.0f64, 0.0f64);
    let n = (seconds / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        let theta = w * (t + h);
        // The force at the end of the step: the drive plus the held probe.
        let force = f0 * theta.sin() + held;
        probe.split(force, theta.sin(), theta.cos(), w, h);
        held = probe.next(w, h, t >= t_on);
        max = max.max(held.abs());
        if t + h > seconds - 1.0 {
            last = last.max(held.abs());
        }
    }
    (max, last)
}

#[test]
fn the_probe_closed_from_the_start_behaves_as_closed_later() {
    let f0 = 400.0;
    for (f, h) in [(10.88, 1e-3), (35.0, 1e-3), (50.0, 2e-3)] {
        let (max, last) = probe_run(f, h, f0, 0.0, 12.0);
        let (max_late, last_late) = probe_run(f, h, f0, 1.0, 12.0);
        println!(
            "probe at {f} Hz, h = {h} s, probe_level x drive = {:.0} N: closed from the start max {max:.1} N, \
             last second {last:.1} N; closed at 1 s max {max_late:.1} N, last second {last_late:.1} N",
            2.0 * f0
        );
        // Bounded by the switch-on transient of the probe's fit, which the
        // later closing has too (it depends on the drive's phase at the
        // switch-on: up to 1.09 x the level in the runs printed, 1.6-3 x
        // with the probe scaled by the fitted amplitude itself, see
        // `PROBE_SCALE_CYCLES`); 4 x the level leaves it room, a runaway
        // passes it within a second (1e107 N at 5 s without the start
        // delay).
        assert!(max < 4.0 * 2.0 * f0, "{f} Hz: max |probe| {max:.3e} N");
        assert!(
            max_late < 4.0 * 2.0 * f0,
            "{f} Hz: closed at 1 s, max |probe| {max_late:.3e} N"
        );
        // Both are sent at probe_level x the drive amplitude in the last
        // second (of 12: the scale follows the fitted amplitude over 50
        // drive cycles), within 5 %: it is still settling from the
        // switch-on transient (1.2 % at 10.88 Hz, closed at 1 s).
        for (name, p) in [("from the start", last), ("at 1 s", last_late)] {
            assert!(
                (p / (2.0 * f0) - 1.0).abs() < 0.05,
                "{f} Hz, closed {name}: {p} N"
            );
        }
    }
}

#[test]
fn the_probe_stays_bounded_over_its_range() {
    // The corners of the ranges (ratio 0.5, 0.97, 1.03, 2; level 10) and
    // ratios between, closed at 1 s, 40 s: the probe's feedback through
    // the split (see `PROBE_SCALE_CYCLES`), whose gain is largest at the
    // highest level and the tones closest.
    let f0 = 400.0;
    for (f, h) in [(10.88, 1e-3), (35.0, 1e-3), (50.0, 2e-3)] {
        for ratio in [0.5, 0.8, 0.97, 1.03, 1.05, 1.07, 1.1, 2.0] {
            let level = 10.0;
            let (max, last) = probe_run_with(ratio, level, f, h, f0, 1.0, 40.0);
            println!(
                "probe at {f} Hz, ratio {ratio}, level {level}: max {:.2} x the level, last second {:.3} x",
                max / (level * f0),
                last / (level * f0)
            );
            // The switch-on transient: 1.0-3.3 x the level in the runs
            // printed (the tones closest the largest); a runaway passes
            // 4 x within seconds (1e151 N at 0.97 when the probe was scaled
            // by the amplitude itself).
            assert!(
                max < 4.0 * level * f0,
                "{f} Hz, ratio {ratio}: max |probe| {max:.3e} N"
            );
            // Settled to the level within 5 % by the last second; at
            // ratio 2 at 50 Hz with 2 ms steps (5 steps a probe cycle) it
            // settles 4.9 % low at levels 2, 4 and 10 alike (a bias of the
            // split's drive amplitude there, not the feedback).
            assert!(
                (last / (level * f0) - 1.0).abs() < 0.055,
                "{f} Hz, ratio {ratio}: last second {last:.1} N"
            );
        }
    }
}
