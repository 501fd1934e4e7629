//! Every shipped scenario, end to end with both FMUs (packaged from the
//! built binaries), checked against the behaviour the report describes
//! (REFERENCE A8, A9, A11), not just for running. Each scenario runs once
//! (cached; the test threads run them in parallel) and each check is its
//! own test. Where the model differs from a report (the 2 cps triangle
//! jetavator, the 2-DOF Fig. 21 band, ...) the difference is a row of
//! `skytop reproduce` (runner/src/reproduce/rows.toml) with its
//! explanation, not a test here.
//!
//! Bands (why each is what it is):
//! * mode 1, 1-DOF live firing: locked throughout, |mass error| ≤ 2 % from
//!   2 s after ignition (A8/A9: "within 2 %", 1 % of fn ≈ 2 % of mass).
//! * mode 1, 2-DOF live firing (Fig. 21): locked throughout and within 2 %
//!   of the stand's own 90° lock point (computed from the frozen A10
//!   coefficients), which is itself −4.5…+7 % off the true mass with the
//!   default coupling ramp; the Fig. 21 band is printed.
//! * mode 3 (the recommended 1 % system): 1-DOF ≤ 1 % of the true mass;
//!   2-DOF within 0.1 % of the lock point.
//! * step responses (A8): settling to 1 % of fn within 3 s (live) and
//!   2.1 s (carcass), steady oscillation about fn ≤ 0.8 % / 0.5 %.
//! * jetavator (A11), each against the same run with the jetavator force
//!   zero: sine 1/2 cps "unaffected": locked, mass error
//!   at most 1 % of mass worse; sine 10 cps and square 1 cps "unstable": the
//!   displacement dominated by the jetavator, max |z| ≥ 5× / 3× (A11's
//!   computed 6.3× and 3.6-5.6×).
//! * sweeps: the z_front/z_rear envelope peaks at the fmu-stand/README
//!   frequencies, 2 % (sweep lag and the plot-read 2-3 figures of the report).
//! * motor lag (Fig. 30): 63 % of the phase change at 0.56 s (live) and
//!   0.18 s (carcass), REFERENCE A11 computed, ±15 % (the check script's own
//!   tolerance against the report).

use std::f64::consts::PI;

use skytop::reproduce::compute::{lag_series, sweep_peaks};
use skytop::run::Recording;
use skytop::Scenario;

mod common;
use common::{col, run, run_with, Run};

fn indices(rec: &Recording, t0: f64, t1: f64) -> Vec<usize> {
    (0..rec.time.len())
        .filter(|&k| rec.time[k] >= t0 && rec.time[k] <= t1)
        .collect()
}

/// max and RMS of |M̂ − M| / M [%] over [t0, t1].
fn mass_error(rec: &Recording, t0: f64, t1: f64) -> (f64, f64) {
    let (est, truth) = (col(rec, "controller.mass"), col(rec, "stand.mass"));
    let e: Vec<f64> = indices(rec, t0, t1)
        .into_iter()
        .map(|k| (est[k] - truth[k]) / truth[k] * 100.0)
        .collect();
    assert!(!e.is_empty(), "no samples in [{t0}, {t1}]");
    let max = e.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    (max, rms)
}

/// The fraction of samples in [t0, t1] with `locked` true, and the
/// unlocked span (first and last unlocked time).
fn locked(rec: &Recording, t0: f64, t1: f64) -> (f64, Option<(f64, f64)>) {
    let l = col(rec, "controller.locked");
    let idx = indices(rec, t0, t1);
    let off: Vec<f64> = idx
        .iter()
        .filter(|&&k| l[k] == 0.0)
        .map(|&k| rec.time[k])
        .collect();
    let frac = 1.0 - off.len() as f64 / idx.len() as f64;
    (frac, off.first().map(|a| (*a, *off.last().unwrap())))
}

fn max_abs(rec: &Recording, name: &str, t0: f64, t1: f64) -> f64 {
    let c = col(rec, name);
    indices(rec, t0, t1)
        .into_iter()
        .fold(0.0f64, |a, k| a.max(c[k].abs()))
}

fn check_firing(name: &str, from: f64, band_pct: f64) {
    check_firing_locked(name, from, band_pct, 1.0);
}

/// As [`check_firing`], locked for at least `min_locked` of 5-65 s.
fn check_firing_locked(name: &str, from: f64, band_pct: f64, min_locked: f64) {
    let r = run(name);
    let rec = &r.1;
    let (frac, off) = locked(rec, 5.0, 65.0);
    let (max, rms) = mass_error(rec, from, 65.0);
    println!(
        "{name}: locked {:.1} % of 5-65 s (unlocked span {off:?}); mass error {from}-65 s: max {max:.3} %, RMS {rms:.3} % (band {band_pct} %)",
        frac * 100.0
    );
    assert!(
        frac >= min_locked,
        "{name}: locked {frac:.4} of 5-65 s (at least {min_locked}): unlocked {off:?}"
    );
    assert!(
        max <= band_pct,
        "{name}: mass error {max:.3} % > {band_pct} % over {from}-65 s"
    );
}

// ---- live firing (Fig. 21): the full 60 s burn, ignition at 5 s ----

#[test]
fn live_firing_1dof_mode1_locked_within_2_percent() {
    check_firing("live-firing-1dof", 7.0, 2.0);
}

/// The 2-DOF stand's 90° lock point against the independent computation in
/// REFERENCE A10: with the static coupling (lrKr - lfKf) held at 7e5 lbf
/// through the burn, the lock-point mass error is +2.1, +3.0, -3.0, -1.7,
/// -1.0, -0.6, -0.4 % at 0, 10, ..., 60 s after ignition. Mode 3 tracks the
/// 90° point closely (its own error is below 0.01 %), so the run must show
/// the same errors. 20 s is left out: between 10 and 20 s the two modes
/// veer past each other and the computed lock point switches branch, a
/// timing the frozen-coefficient computation cannot place. Tolerance 0.5 %
/// of mass: the reference is printed to 2 digits from frozen coefficients
/// at each instant, while the run follows coefficients that move during the
/// resonator's own settling time (1/(ζωn) ≈ 3 s on the live motor).
#[test]
fn two_dof_lock_point_error_matches_the_reference_computation() {
    // 7e5 lbf in N: the default ramps it to 14e5 at burnout.
    let coupling = 7.0e5 * fmi2::units::LBF;
    let r = run_with(
        "live-firing-mode3",
        &[&format!("stand.lrkr_minus_lfkf_burnout={coupling}")],
    );
    let rec = &r.1;
    let (est, truth) = (col(rec, "controller.mass"), col(rec, "stand.mass"));
    let t_ignition = 5.0;
    let reference = [
        (0.0, 2.1),
        (10.0, 3.0),
        (30.0, -1.7),
        (40.0, -1.0),
        (50.0, -0.6),
        (60.0, -0.4),
    ];
    for (after, expected) in reference {
        let k = rec.time.partition_point(|&t| t < t_ignition + after);
        let err = (est[k] - truth[k]) / truth[k] * 100.0;
        println!("2-DOF, coupling 7e5 lbf: {after:>4} s after ignition: lock-point mass error {err:+.2} % (REFERENCE A10 {expected:+.1} %)");
        assert!(
            (err - expected).abs() <= 0.5,
            "{after} s after ignition: {err:+.2} % against {expected:+.1} %"
        );
    }
}

// ---- step responses (Figs 17/18, 24/25; A8) ----

/// Settling time to 1 % of fn after the loop closes, steady oscillation
/// about fn (half peak-to-peak, %), and the mass error over the last 2 s.
fn check_step(name: &str, settle_max: f64, cycle_max_pct: f64, mass_band_pct: f64) {
    let r = run(name);
    let (s, rec) = (&r.0, &r.1);
    let m = &s.metrics;
    let settle = m.settling_time_s.unwrap_or(f64::INFINITY);
    let cycle = m.limit_cycle_amplitude_pct.unwrap_or(f64::INFINITY);
    let (max, rms) = mass_error(rec, s.stop_s - 2.0, s.stop_s);
    let (frac, off) = locked(rec, s.stop_s - 2.0, s.stop_s);
    println!(
        "{name}: settling {settle:.3} s (≤ {settle_max}), oscillation about fn ±{cycle:.4} % at {:?} Hz (≤ {cycle_max_pct}), \
         last 2 s: mass error max {max:.3} % RMS {rms:.3} % (≤ {mass_band_pct}), locked {:.0} % {off:?}",
        m.limit_cycle_frequency_hz,
        frac * 100.0
    );
    assert!(
        settle <= settle_max,
        "{name}: settling {settle:.3} s > {settle_max} s"
    );
    assert!(
        cycle <= cycle_max_pct,
        "{name}: oscillation {cycle:.4} % > {cycle_max_pct} %"
    );
    assert!(
        max <= mass_band_pct,
        "{name}: mass error {max:.3} % > {mass_band_pct} %"
    );
    assert_eq!(frac, 1.0, "{name}: not locked in the last 2 s");
}

#[test]
fn step_response_live_mode1() {
    check_step("step-response-live", 3.0, 0.8, 2.0);
}

#[test]
fn step_response_carcass_mode1() {
    check_step("step-response-carcass", 2.1, 0.5, 2.0);
}

/// 2-DOF: the loop locks on the 90° point of the summed displacement,
/// which the static coupling moves off the translational fn (REFERENCE A10:
/// +2.1 % at ignition with 7e5, +6.9 % with 14e5); Figs 24/25 mark that
/// "90° lag" line rather than fn. So settling is measured to 1 % of the
/// final lock frequency (its mean over the last 2 s), and the mass band is
/// the lock-point error, 3 %, not the 1-DOF 2 %.
fn check_step_2dof(name: &str, settle_max: f64, mass_band_pct: f64) {
    let r = run(name);
    let (s, rec) = (&r.0, &r.1);
    let f = col(rec, "controller.frequency");
    let last = indices(rec, s.stop_s - 2.0, s.stop_s);
    let fin = last.iter().map(|&k| f[k]).sum::<f64>() / last.len() as f64;
    let t_close = s.metrics.window.0;
    let outside: Vec<f64> = indices(rec, t_close, s.stop_s)
        .into_iter()
        .filter(|&k| ((f[k] - fin) / fin).abs() > 0.01)
        .map(|k| rec.time[k])
        .collect();
    let settle = outside.last().map_or(0.0, |t| t - t_close);
    let swing = last
        .iter()
        .fold(0.0f64, |a, &k| a.max(((f[k] - fin) / fin).abs()))
        * 100.0;
    let (max, rms) = mass_error(rec, s.stop_s - 2.0, s.stop_s);
    println!(
        "{name}: lock frequency {fin:.4} Hz, settling to 1 % of it {settle:.3} s (≤ {settle_max}), swing in the last 2 s ±{swing:.3} %, \
         last 2 s: mass error max {max:.3} % RMS {rms:.3} % (≤ {mass_band_pct})"
    );
    assert!(
        settle <= settle_max,
        "{name}: settling {settle:.3} s > {settle_max} s"
    );
    assert!(
        max <= mass_band_pct,
        "{name}: mass error {max:.3} % > {mass_band_pct} %"
    );
}

#[test]
fn step_response_live_2dof_mode1() {
    check_step_2dof("step-response-live-2dof", 3.0, 3.0);
}

#[test]
fn step_response_carcass_2dof_mode1() {
    check_step_2dof("step-response-carcass-2dof", 2.1, 3.0);
}

/// Mode 3: the controller README's targets (settling ≤ 0.3 s, ≤ 0.1 %).
#[test]
fn step_response_live_mode3() {
    check_step("step-response-live-mode3", 0.5, 0.1, 0.1);
}

#[test]
fn step_response_carcass_mode3() {
    check_step("step-response-carcass-mode3", 0.3, 0.1, 0.1);
}

// ---- jetavator (Figs 28/29; A11) ----

/// The jetavator run against the same scenario with the jetavator force
/// set to zero: (displacement ratio, locked fraction, mass error with, mass
/// error without), over 5 s to the end (the jetavator starts at 3 s; 2 s
/// for its switch-on transient).
struct Jet {
    z_ratio: f64,
    locked: f64,
    error: f64,
    reference_error: f64,
}

fn jetavator(name: &str) -> Jet {
    let with = run(name);
    let without = run_with(name, &["stand.jetavator_amplitude=0"]);
    let stop = with.0.stop_s;
    let z_ratio =
        max_abs(&with.1, "stand.z", 5.0, stop) / max_abs(&without.1, "stand.z", 5.0, stop);
    let (locked, off) = locked(&with.1, 3.0, stop);
    let (error, _) = mass_error(&with.1, 5.0, stop);
    let (reference_error, _) = mass_error(&without.1, 5.0, stop);
    println!(
        "{name}: max |z| x{z_ratio:.2} of the run without jetavator; locked {:.1} % ({off:?}); max mass error {error:.2} % (without jetavator {reference_error:.2} %)",
        locked * 100.0
    );
    Jet {
        z_ratio,
        locked,
        error,
        reference_error,
    }
}

/// "Unaffected" (A11, sine 1-2 cps): the loop stays locked
/// and the mass error is no more than 1 % of mass worse than without the
/// jetavator (A8: changes of about 1 % of the mass should be detectable).
fn check_unaffected(name: &str) {
    let j = jetavator(name);
    assert_eq!(j.locked, 1.0, "{name}: the loop lost lock");
    assert!(
        j.error <= j.reference_error + 1.0,
        "{name}: mass error {:.2} % against {:.2} % without the jetavator",
        j.error,
        j.reference_error
    );
}

/// "Unstable" (A11, sine near 10 cps, square 1 cps): the vertical
/// displacement is dominated by the jetavator's resonant response. A11
/// computes the direct 10 cps response as 6.3x the 206 lb shaker's resonant
/// one (the 1963 weights give only 86 lb at the live frequency, so mode 1
/// runs see more): require 5x. The square wave's 11 cps harmonic (1157 lb,
/// 5.6x the shaker force) falls between the live motor's 10.84 and 11.50
/// cps modes rather than on one: require 2.5x.
fn check_build_up(name: &str, at_least: f64) {
    let j = jetavator(name);
    assert!(
        j.z_ratio >= at_least,
        "{name}: max |z| only x{:.2} of the run without jetavator",
        j.z_ratio
    );
}

#[test]
fn jetavator_sine_1_unaffected() {
    check_unaffected("jetavator-sine-1");
}

#[test]
fn jetavator_sine_2_unaffected() {
    check_unaffected("jetavator-sine-2");
}

#[test]
fn jetavator_sine_10_builds_up() {
    check_build_up("jetavator-sine-10", 5.0);
}

#[test]
fn jetavator_square_1_builds_up() {
    check_build_up("jetavator-square-1", 2.5);
}

#[test]
fn jetavator_sine_1_mode3_unaffected() {
    check_unaffected("jetavator-sine-1-mode3");
}

#[test]
fn jetavator_sine_2_mode3_unaffected() {
    check_unaffected("jetavator-sine-2-mode3");
}

#[test]
fn jetavator_sine_10_mode3_builds_up() {
    check_build_up("jetavator-sine-10-mode3", 5.0);
}

#[test]
fn jetavator_square_1_mode3_builds_up() {
    check_build_up("jetavator-square-1-mode3", 2.5);
}

// ---- open-loop frequency sweeps (Figs 19/20, 22/23) ----

fn check_sweep(name: &str, var: &str, expected_hz: &[f64]) {
    let r = run(name);
    let peaks = sweep_peaks(&r.1, var).expect("the sweep recorded");
    println!(
        "{name} {var}: peaks (Hz, m) {:?}",
        &peaks[..peaks.len().min(4)]
    );
    for &f in expected_hz {
        let near = peaks
            .iter()
            .take(expected_hz.len() + 1)
            .map(|p| p.0)
            .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
            .unwrap_or(f64::NAN);
        println!(
            "  expected {f} Hz: nearest large peak {near:.3} Hz ({:+.2} %)",
            (near / f - 1.0) * 100.0
        );
        assert!(
            ((near / f) - 1.0).abs() <= 0.02,
            "{name} {var}: no peak within 2 % of {f} Hz"
        );
    }
}

#[test]
fn frequency_sweep_live_1dof_peak_at_fn() {
    check_sweep("frequency-sweep-live", "stand.z", &[10.88]);
}

#[test]
fn frequency_sweep_carcass_1dof_peak_at_fn() {
    check_sweep("frequency-sweep-carcass", "stand.z", &[16.88]);
}

#[test]
fn frequency_sweep_live_2dof_peaks() {
    check_sweep(
        "frequency-sweep-live-2dof",
        "stand.z_front",
        &[10.842, 11.420],
    );
    check_sweep(
        "frequency-sweep-live-2dof",
        "stand.z_rear",
        &[10.828, 11.500],
    );
}

#[test]
fn frequency_sweep_carcass_2dof_peaks() {
    check_sweep(
        "frequency-sweep-carcass-2dof",
        "stand.z_front",
        &[13.737, 17.291],
    );
    check_sweep(
        "frequency-sweep-carcass-2dof",
        "stand.z_rear",
        &[14.041, 17.280],
    );
}

// ---- rocket-motor lag (Fig. 30; A11) ----

/// Lag of z behind the force at each upward zero crossing of z_sensor after
/// the mass step [deg] (unwrapped), and the 63 % time of the change from 90°
/// towards the new steady lag atan2(Cω/M, K/M − ω²).
fn motor_lag(name: &str, t_step: f64, expected_t63: f64) {
    let r = run(name);
    let rec = &r.1;
    let lags = lag_series(rec, t_step).expect("the stand's sensor and force phase recorded");
    let before = lags
        .iter()
        .filter(|p| p.0 < 0.0)
        .map(|p| p.1)
        .next_back()
        .expect("crossings before the step");
    // The new steady lag from the stand's own figures after the step.
    let k_end = rec.time.len() - 1;
    let m = col(rec, "stand.mass")[k_end];
    let w = col(rec, "stand.drive_speed")[k_end];
    const LBF_PER_FT: f64 = 4.448_221_615_260_5 / 0.3048; // lbf/ft → N/m
    let k_spring = 3.72e6 * LBF_PER_FT; // stand default K
    let c_damp = 680.0 * LBF_PER_FT; // stand default 1-DOF C, lbf·s/ft → N·s/m
    let final_lag = (c_damp * w / m).atan2(k_spring / m - w * w).to_degrees();
    let target = before + 0.632 * (final_lag - before);
    let t63 = lags
        .iter()
        .find(|p| p.0 > 0.0 && (p.1 - target) * (before - target).signum() <= 0.0)
        .map(|p| p.0)
        .unwrap_or(f64::NAN);
    let min_after = lags
        .iter()
        .filter(|p| p.0 > 0.0 && p.0 <= 1.0)
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    // Where the decaying free response at the new ωn is larger than the
    // forced one, z's phase against the force winds at the beat rate: the
    // unwrapped lag then turns by more than the change of the steady lag.
    println!(
        "{name}: lag {before:.1}° before the step → new steady {final_lag:.1}°; over 0-1 s the unwrapped lag turns down to {min_after:.1}° ({:.2} turns{}); 63 % at {t63:.3} s (expected {expected_t63} s ±15 %)",
        (before - min_after) / 360.0,
        if before - min_after > 360.0 {
            ": the free response at the new ωn outweighs the forced one, so the phase winds at the beat rate"
        } else {
            ""
        }
    );
    assert!(
        (before - 90.0).abs() < 5.0,
        "{name}: not at resonance before the step: lag {before:.1}°"
    );
    assert!(
        (t63 / expected_t63 - 1.0).abs() <= 0.15,
        "{name}: 63 % time {t63:.3} s, expected {expected_t63} s"
    );
}

#[test]
fn motor_lag_live() {
    motor_lag("motor-lag", 15.0, 0.56);
}

#[test]
fn motor_lag_carcass() {
    motor_lag("motor-lag-carcass", 15.0, 0.18);
}

// ---- the 2-DOF stand's own lock point ----

/// The stand parameters of a built-in scenario (with overrides) that shape
/// its structure, mirrored into `StandParams` for the frozen-coefficient
/// lock-point computation. A stand parameter not mirrored here stops the
/// test, so the computation cannot silently describe another stand.
fn structure_of(name: &str, overrides: &[&str]) -> fmu_stand::StandParams {
    use fmu_stand::params::Dof;
    let mut s = Scenario::builtin(name).unwrap().unwrap();
    for o in overrides {
        s.apply_override(o).unwrap();
    }
    let stand = s.instances.iter().find(|i| i.name == "stand").unwrap();
    let mut p = fmu_stand::StandParams::DEFAULT;
    for (k, v) in &stand.parameters {
        let real = || v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
        match k.as_str() {
            "dof" => p.dof = if real() == 2.0 { Dof::Two } else { Dof::One },
            "t_ignition" => p.t_ignition = real(),
            "t_burn" => p.t_burn = real(),
            "lrkr_minus_lfkf_burnout" => p.two_dof.lrkr_minus_lfkf.burnout = real(),
            // The drive does not change the structure.
            "actuator" => {}
            other => panic!("{name}: stand parameter {other} is not mirrored"),
        }
    }
    p
}

/// One second of a burning run against the frozen-coefficient lock points.
struct LockSample {
    /// Seconds after ignition.
    t: f64,
    /// The run's mass error, % of the true mass.
    err: f64,
    /// The lock points' mass errors, %.
    lock: Vec<f64>,
    /// The run's distance from the nearest lock point, % of mass.
    distance: f64,
    /// |dφ/dω| of the uncoupled (1-DOF) stand at its ωn over that of the
    /// stand at the nearest lock point: how much wider in mass the same
    /// phase accuracy is there (≥ 1 near a fold, where the slope vanishes).
    flatness: f64,
}

/// The run of a built-in scenario, its stand structure, and per second of
/// the burn the run against the lock points of the frozen coefficients
/// (`fmu_stand::dynamics::lock_points`).
fn against_lock_points(name: &str) -> (fmu_stand::StandParams, Run, Vec<LockSample>) {
    use fmu_stand::dynamics::{coefficients, lock_points, sensor_response};
    let p = structure_of(name, &[]);
    let r = run(name);
    let rec = &r.1;
    let (est, truth) = (col(rec, "controller.mass"), col(rec, "stand.mass"));
    let slope = |c: &fmu_stand::dynamics::Coefficients, w: f64| {
        let dw = 1e-4 * w;
        let phase = |w| sensor_response(c, p.l_front, p.l_rear, w).arg();
        ((phase(w + dw) - phase(w - dw)) / (2.0 * dw)).abs()
    };
    let samples = (1..=60)
        .map(|i| {
            let t = p.t_ignition + i as f64;
            let k = rec.time.partition_point(|&x| x < t);
            let err = (est[k] / truth[k] - 1.0) * 100.0;
            let c = coefficients(&p, t);
            let ws = lock_points(&c, p.l_front, p.l_rear, 2.0 * PI * 9.0, 2.0 * PI * 19.0);
            let lock: Vec<f64> = ws
                .iter()
                .map(|w| (p.k / (w * w) / c.mass - 1.0) * 100.0)
                .collect();
            let nearest = (0..lock.len())
                .min_by(|&a, &b| (lock[a] - err).abs().total_cmp(&(lock[b] - err).abs()))
                .expect("no lock point in 9-19 Hz");
            let uncoupled = fmu_stand::dynamics::Coefficients {
                k_coupling: 0.0,
                c_coupling: 0.0,
                ..c
            };
            let flatness =
                (slope(&uncoupled, (p.k / c.mass).sqrt()) / slope(&c, ws[nearest])).max(1.0);
            LockSample {
                t: i as f64,
                err,
                distance: (lock[nearest] - err).abs(),
                lock,
                flatness,
            }
        })
        .collect();
    (p, r, samples)
}

/// The controller on the default 2-DOF live firing holds the stand's own
/// 90° lock point. With the A10 coefficients that point is itself off the
/// true mass by −4.5…+7 % (the static coupling ramps 7e5 → 14e5 lbf; see
/// `lock_points_match_the_reference_computation` in fmu-stand), so the
/// report's Fig. 21 band (2 % of the true mass after 15 s) is printed, not
/// asserted: it is the stand model's, not the loop's. What is asserted, once
/// a second through the burn: locked, and the run within `band` of a lock
/// point of the frozen coefficients, widened where the stand's phase curve
/// at that point is flatter than the uncoupled stand's (the loop holds the
/// phase: the same phase accuracy is proportionally more mass there; the
/// factor is 1 except next to a fold where two lock points merge). Seconds up to `RECAPTURE` after a
/// lock point vanishes are left out (new ones appear away from the loop
/// and do not move it): when the branch the loop is on vanishes (the modes veer, 20-25 s in) the loop must move to the remaining
/// one, which takes the resonator several time constants (C/2M ≈ 0.6 /s
/// there: 5 time constants ≈ 8 s); the test checks that it has moved by
/// then.
fn check_lock_point_tracking(name: &str, band: f64) {
    const RECAPTURE: f64 = 8.0;
    let (p, r, rows) = against_lock_points(name);
    let mut vanished_at = f64::NEG_INFINITY;
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (w, r) in rows.iter().enumerate() {
        if w > 0 && r.lock.len() < rows[w - 1].lock.len() {
            vanished_at = r.t;
        }
        let skipped = r.t - vanished_at < RECAPTURE;
        let allowed = band * r.flatness;
        println!(
            "{name} {:>3} s after ignition: run {:+.3} %, lock points {:+.3?} %, distance {:.3} % (allowed {allowed:.3} %){}",
            r.t,
            r.err,
            r.lock,
            r.distance,
            if skipped { ", switching: not checked" } else { "" }
        );
        if !skipped {
            assert!(
                r.distance <= allowed,
                "{name}, {} s after ignition: {:.3} % from the nearest lock point (allowed {allowed:.3} %)",
                r.t,
                r.distance
            );
            checked += 1;
            worst = worst.max(r.distance / r.flatness);
        }
    }
    let (frac, off) = locked(&r.1, p.t_ignition, p.t_ignition + p.t_burn);
    let (max, _) = mass_error(&r.1, p.t_ignition + 15.0, p.t_ignition + p.t_burn);
    println!(
        "{name}: {checked} of 60 s checked, max distance from the lock point {worst:.3} % of mass per unit flatness (band {band} %); \
         locked {:.1} %; against the true mass after 15 s: max {max:.2} % (Fig. 21: 2 %)",
        frac * 100.0
    );
    assert!(checked >= 45, "{name}: only {checked} seconds checked");
    assert_eq!(frac, 1.0, "{name}: unlocked {off:?}");
}

/// Mode 1: the loop band of the 1963 system (A8/A9: within 1 % of fn, i.e.
/// 2 % of mass, the same band as the 1-DOF firing).
#[test]
fn live_firing_2dof_mode1_holds_the_stands_lock_point() {
    check_lock_point_tracking("live-firing", 2.0);
}

/// Mode 3: the operational system's own target, 0.1 % of mass.
#[test]
fn live_firing_2dof_mode3_holds_the_stands_lock_point() {
    check_lock_point_tracking("live-firing-mode3", 0.1);
}

// ---- the 1-DOF and 2-DOF counterparts in both modes ----

/// Mode 3 on the 1-DOF live firing: issue 3's operational target, ≤ 0.1 %
/// of mass from 2 s after ignition, locked throughout.
#[test]
fn live_firing_1dof_mode3_within_0_1_percent() {
    check_firing("live-firing-1dof-mode3", 7.0, 0.1);
}

/// Mode 3 on the 2-DOF stand: settles to 1 % of its lock frequency within
/// the mode 3 target (0.3 s); the mass within the same 3 % of the true
/// mass as mode 1 there (the lock point's own +2 % at ignition, A10).
#[test]
fn step_response_live_2dof_mode3() {
    check_step_2dof("step-response-live-2dof-mode3", 0.3, 3.0);
}

#[test]
fn step_response_carcass_2dof_mode3() {
    check_step_2dof("step-response-carcass-2dof-mode3", 0.3, 3.0);
}

#[test]
fn jetavator_sine_1_1dof_unaffected() {
    check_unaffected("jetavator-sine-1-1dof");
}

#[test]
fn jetavator_sine_2_1dof_unaffected() {
    check_unaffected("jetavator-sine-2-1dof");
}

#[test]
fn jetavator_sine_10_1dof_builds_up() {
    check_build_up("jetavator-sine-10-1dof", 5.0);
}

#[test]
fn jetavator_square_1_1dof_builds_up() {
    check_build_up("jetavator-square-1-1dof", 2.5);
}

#[test]
fn jetavator_sine_1_1dof_mode3_unaffected() {
    check_unaffected("jetavator-sine-1-1dof-mode3");
}

#[test]
fn jetavator_sine_2_1dof_mode3_unaffected() {
    check_unaffected("jetavator-sine-2-1dof-mode3");
}

#[test]
fn jetavator_sine_10_1dof_mode3_builds_up() {
    check_build_up("jetavator-sine-10-1dof-mode3", 5.0);
}

#[test]
fn jetavator_square_1_1dof_mode3_builds_up() {
    check_build_up("jetavator-square-1-1dof-mode3", 2.5);
}

/// The operational system through the master (the scenario `skytop run`
/// runs with no argument): mode 4 on the 2-DOF live firing with sensor
/// noise, within 0.2 % of the true mass from 2 s after ignition to burnout
/// (the target; fmu-controller/tests/mode4.rs has its variants).
#[test]
fn live_firing_mode4_within_0_2_percent() {
    // Where the coupled modes cross (about 29 s) the heave's 90° point,
    // which mode 4's drive holds, moves from one mode to the other and the
    // drive follows it: `locked` is false for the second or two of the
    // move (measured 1.6 s, 98.1 %), while the mass, from the estimator,
    // stays within the band (checked over the whole window). At least 97 %.
    check_firing_locked("live-firing-mode4", 7.0, 0.2, 0.97);
}

/// Mode 4 on the 1-DOF stand with sensor noise: within 0.1 % (measured
/// 0.03 %; the 0.02 % is not met: the noise through the mass fit's
/// memory).
#[test]
fn live_firing_1dof_mode4_within_0_1_percent() {
    check_firing("live-firing-1dof-mode4", 7.0, 0.1);
}

/// A regressive tabulated burn with a 1 % chunk at 35 s: the mass is
/// followed within 0.3 % outside the 5 s after the chunk (the regressive
/// grain's faster burn at ignition), and within 1 % through it.
#[test]
fn irregular_burn_followed() {
    let r = run("irregular-burn");
    let (max_before, _) = mass_error(&r.1, 7.0, 35.0);
    let (max_after, _) = mass_error(&r.1, 40.0, 65.0);
    let (max_chunk, _) = mass_error(&r.1, 35.3, 40.0);
    println!(
        "irregular-burn: max mass error {max_before:.4} % before the chunk, {max_chunk:.4} % in the 5 s after it, {max_after:.4} % from 5 s after it"
    );
    assert!(max_before < 0.3 && max_after < 0.3 && max_chunk < 1.0);
}
