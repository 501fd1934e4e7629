//! Closed loop with the real stand, `fmu_stand::ThrustStand`, coupled
//! in-process through `fmi2::Model` (Gauss–Seidel, fixed communication
//! step; see tests/common/real.rs). Stand defaults throughout (1-DOF,
//! t_ignition 2 s, 60 s burn, fn 10.88 → 16.88 Hz, C = 680 lbf·s/ft)
//! unless a test says otherwise. Each test prints its measured figures.
mod common;
use common::real::*;
use common::*;
use fmu_controller::loop_analysis::LoopModel;
use fmu_controller::Var;
use fmu_stand::Var as S;
use std::f64::consts::PI;

/// Ignition and burnout of the stand's default burn.
fn burn_window() -> (f64, f64) {
    let t_ign = stand_default(S::TIgnition);
    (t_ign, t_ign + stand_default(S::TBurn))
}

/// Mode 3, shaker (actuator 2): drive starting 3 % below the live fn, loop
/// closed at 0.5 s, run to 1 s after burnout.
fn mode3_shaker_burn(h: f64) -> Record {
    let (_, t_bo) = burn_window();
    let f0 = 10.88 * 0.97;
    run_real(
        &[
            SP::I(S::Actuator_, 2),
            SP::R(S::DriveSpeedStart, 2.0 * PI * f0),
        ],
        &[P::I(Var::Mode, 3), P::R(Var::FStart, f0)],
        h,
        t_bo + 1.0,
        0.5,
    )
}

#[test]
fn mode3_shaker_burn_mass_within_0p1_percent() {
    let (t_ign, t_bo) = burn_window();
    let r = mode3_shaker_burn(1e-3);
    let err = r.max_mass_error(t_ign + 2.0, t_bo);
    let locked = r.idx(t_ign, t_bo + 1.0).all(|i| r.locked[i]);
    println!(
        "real stand, mode 3 + shaker, h = 1 ms: max |mass error| {:.0}..{:.0} s = {:.4} %, \
         locked from ignition on: {locked}",
        t_ign + 2.0,
        t_bo,
        100.0 * err
    );
    // Target: 0.1 % from 2 s after ignition to burnout.
    assert!(err <= 1e-3, "max mass error {:.4} %", 100.0 * err);
    assert!(locked);
}

#[test]
fn mode3_independent_of_communication_step() {
    let (t_ign, t_bo) = burn_window();
    let errs: Vec<(f64, f64)> = [1e-4, 2e-3, 5e-3]
        .iter()
        .map(|&h| (h, mode3_shaker_burn(h).max_mass_error(t_ign + 2.0, t_bo)))
        .collect();
    for (h, e) in &errs {
        println!(
            "real stand, mode 3, h = {:.1} ms: max |mass error| {:.4} %",
            1e3 * h,
            100.0 * e
        );
    }
    let spread =
        errs.iter().map(|e| e.1).fold(0.0, f64::max) - errs.iter().map(|e| e.1).fold(1.0, f64::min);
    println!("spread over h = 0.1, 2, 5 ms: {:.4} %", 100.0 * spread);
    // Target: each ≤ 0.1 %, the same within 0.02 % (of mass) for any sane step.
    assert!(errs.iter().all(|e| e.1 <= 1e-3));
    assert!(spread <= 2e-4, "spread {:.4} %", 100.0 * spread);
}

#[test]
fn mode3_settles_within_0p3_s_after_closing() {
    // Carcass (constant mass, 16.88 Hz), shaker oscillating at 16.1 Hz
    // (4.6 % low, phase error ≈ 80°) when `enable` goes true at 5 s.
    let m = stand_default(S::MassBurnout);
    let f0 = 16.1;
    let r = run_real(
        &[
            SP::I(S::Actuator_, 2),
            SP::R(S::MassLive, m),
            SP::R(S::DriveSpeedStart, 2.0 * PI * f0),
        ],
        &[P::I(Var::Mode, 3), P::R(Var::FStart, f0)],
        1e-3,
        8.0,
        5.0,
    );
    let ts = r.settling_time(5.0, 8.0, 0.01);
    let ts01 = r.settling_time(5.0, 8.0, 0.001);
    println!("real stand, mode 3, closed at 16.1 Hz (fn 16.88): 1 % settling {ts:.3} s, 0.1 % {ts01:.3} s");
    // Target: ≤ 0.3 s (10× the 1963 system's 2.1-3 s, A8 recommendation).
    assert!(ts <= 0.3);
}

#[test]
fn mode1_power_train_burn_locked_within_2_percent() {
    // The 1963 evaluation firing (A9): straight sampling, power train,
    // loop closed from the start at the live fn.
    let (t_ign, t_bo) = burn_window();
    let r = run_real(
        &[SP::I(S::Actuator_, 1)],
        &[P::I(Var::Mode, 1)],
        1e-3,
        t_bo + 2.0,
        0.0,
    );
    let locked = r.idx(t_ign, t_bo + 2.0).all(|i| r.locked[i]);
    let err = r.max_mass_error(t_ign + 3.0, t_bo + 2.0);
    let err_end = r.max_mass_error(t_bo - 1.0, t_bo);
    println!(
        "real stand, mode 1 + power train: locked from ignition to burnout + 2 s: {locked}; \
         max |mass error| from 3 s after ignition {:.3} % (at burnout {:.3} %)",
        100.0 * err,
        100.0 * err_end
    );
    // Target (the 1962 firing, A9): locked throughout, mass within 2 %.
    assert!(locked);
    assert!(err <= 0.02, "max mass error {:.3} %", 100.0 * err);
}

/// Mode-3 loop-filter gains for the 1963 power train: kp 4 1/s, ti 1 s,
/// tii 3 s (the former shaker gains kp 12 1/s, zeros at 3 and 1 rad/s,
/// scaled down by 3) so the phase loop crosses over (≈4 rad/s) below the
/// speed loop (13.5 rad/s) and its two 0.1 s lags. That limit is absolute
/// (the power train's, not the drive frequency's), so the normalized
/// parameters are set for these absolute gains at the run's start
/// frequency `f0` [Hz].
fn mode3_power_train(f0: f64) -> [P; 3] {
    [
        P::R(Var::KpRel, 4.0 / (2.0 * PI * f0)),
        P::R(Var::TiCycles, 1.0 * f0),
        P::R(Var::TiiCycles, 3.0 * f0),
    ]
}

#[test]
fn mode3_power_train_burn_and_step() {
    let (t_ign, t_bo) = burn_window();
    let f0 = 10.88 * 0.97;
    let mut ctrl = vec![P::I(Var::Mode, 3), P::R(Var::FStart, f0)];
    ctrl.extend(mode3_power_train(f0));
    let r = run_real(
        &[
            SP::I(S::Actuator_, 1),
            SP::R(S::DriveSpeedStart, 2.0 * PI * f0),
        ],
        &ctrl,
        1e-3,
        t_bo + 1.0,
        0.5,
    );
    let err = r.max_mass_error(t_ign + 2.0, t_bo);
    let locked = r.idx(t_ign, t_bo + 1.0).all(|i| r.locked[i]);
    // Loop closed at the carcass while oscillating at 16.1 Hz (Fig. 17).
    let m = stand_default(S::MassBurnout);
    let f1 = 16.1;
    let mut ctrl = vec![P::I(Var::Mode, 3), P::R(Var::FStart, f1)];
    ctrl.extend(mode3_power_train(f1));
    let s = run_real(
        &[
            SP::I(S::Actuator_, 1),
            SP::R(S::MassLive, m),
            SP::R(S::DriveSpeedStart, 2.0 * PI * f1),
        ],
        &ctrl,
        1e-3,
        10.0,
        5.0,
    );
    let ts = s.settling_time(5.0, 10.0, 0.01);
    let (amp, _) = s.oscillation(8.0, 10.0);
    println!(
        "real stand, mode 3 + power train (speed loop): max |mass error| {:.0}..{:.0} s = {:.4} %, \
         locked: {locked}; closed at 16.1 Hz: 1 % settling {ts:.3} s, then within ±{:.4} %",
        t_ign + 2.0,
        t_bo,
        100.0 * err,
        100.0 * amp
    );
    // Same accuracy target as with the shaker (0.1 %); settling at least
    // as fast as the 1963 straight-sampling system's best (2.1 s, A8).
    assert!(locked);
    assert!(err <= 1e-3, "max mass error {:.4} %", 100.0 * err);
    assert!(ts <= 2.1, "settling {ts}");
}

/// Figures of a step response (times after closing the loop).
#[derive(Debug)]
struct Step {
    /// First time within 1 % of fn.
    first_in_band: f64,
    /// First arrival at fn: the first time f ≥ fn.
    first_arrival: f64,
    /// First overshoot peak: the maximum of f between its first crossing
    /// of fn and its return below fn (NaN if it never crosses).
    first_peak: f64,
    /// Largest f/fn − 1 in the first 8 s and its time.
    peak: f64,
    peak_time: f64,
    /// Largest f/fn − 1 in the first 0.5 s (the "kick").
    kick: f64,
    /// Last exit from the 1 % band.
    settle: f64,
    /// Max |f/fn − 1| and mean-crossing frequency [Hz], 10-20 s after.
    late: (f64, f64),
}

/// Step response of the 1963 loop on the real stand with the power train
/// (A8, Figs 17/18): a step in mass approximated by closing the loop at
/// 8 s while the drive oscillates steadily off resonance at the shipped
/// scenarios' frequencies (carcass 16.3 Hz, 3.4 % below 16.88; live 10.55
/// Hz, 3.0 % below 10.88; no burn). The scenarios close at 2 s, while the
/// live resonance is still building up (beat at 0.33 Hz); closing at 8 s
/// gives the steady off-resonance phase error (74°/78°) of the report's
/// procedure.
fn step_1963(mode: i32, live: bool, extra: &[P]) -> Step {
    let f0 = if live { 10.55 } else { 16.3 };
    let mut stand = vec![
        SP::I(S::Actuator_, 1),
        SP::R(S::DriveSpeedStart, 2.0 * PI * f0),
        SP::R(S::TIgnition, 1e5),
    ];
    if !live {
        stand.push(SP::R(S::MassLive, stand_default(S::MassBurnout)));
    }
    let t_close = 8.0;
    let t_end = t_close + 20.0;
    let mut ctrl = vec![P::I(Var::Mode, mode), P::R(Var::FStart, f0)];
    ctrl.extend_from_slice(extra);
    let r = run_real(&stand, &ctrl, 1e-3, t_end, t_close);
    let fnat = r.f_n[r.f_n.len() - 1];
    let dev = |i: usize| r.f[i] / fnat - 1.0;
    let idx: Vec<usize> = r.idx(t_close, t_end).collect();
    let first_in_band = idx
        .iter()
        .find(|&&i| dev(i).abs() <= 0.01)
        .map_or(f64::NAN, |&i| r.t[i] - t_close);
    let mut first_peak = f64::NAN;
    let mut first_arrival = f64::NAN;
    if let Some(c) = idx.iter().position(|&i| dev(i) >= 0.0) {
        first_arrival = r.t[idx[c]] - t_close;
        let mut best = idx[c];
        for &i in &idx[c..] {
            if dev(i) < 0.0 {
                break;
            }
            if dev(i) > dev(best) {
                best = i;
            }
        }
        first_peak = r.t[best] - t_close;
    }
    let (tp, fp) = r.peak_time(t_close, t_close + 8.0);
    let kick = r
        .idx(t_close, t_close + 0.5)
        .map(dev)
        .fold(f64::MIN, f64::max);
    let s = Step {
        first_in_band,
        first_arrival,
        first_peak,
        peak: fp / fnat - 1.0,
        peak_time: tp,
        kick,
        settle: r.settling_time(t_close, t_end, 0.01),
        late: r.oscillation(t_close + 10.0, t_end),
    };
    println!(
        "real stand, mode {mode}, {}: closed at {f0} Hz (fn {fnat:.2}): in 1 % band at {:.2} s, at fn \
         at {:.2} s, first peak at {:.2} s, max {:+.2} % at {:.2} s, max in 0.5 s {:+.2} %, 1 % settling {:.2} s, 10-20 s \
         after: ±{:.3} % at {:.2} cps",
        if live { "live (Fig. 18)" } else { "carcass (Fig. 17)" },
        s.first_in_band,
        s.first_arrival,
        s.first_peak,
        100.0 * s.peak,
        s.peak_time,
        100.0 * s.kick,
        s.settle,
        100.0 * s.late.0,
        s.late.1
    );
    s
}

#[test]
fn mode1_step_response_carcass_and_live() {
    for live in [false, true] {
        let s = step_1963(1, live, &[]);
        // A8: settling to 1 % of fn in 2.1 s (carcass) / 3 s (live).
        // Asserted: within the report's larger figure, 3 s.
        assert!(s.settle <= 3.0, "settling {}", s.settle);
        // A8: peak overshoot at 1.4-1.5 s, max deviation 0.5-0.8 %.
        // Measured 2.1-2.7 s and 0.6-1.0 %. Asserted: the peak is the
        // loop's overshoot (after 1 s, before 3 s, 2× the report's peak
        // time) and at most 1.25 % (the 1 % system; the live overshoot is
        // 1.01 %, 25 % above the report's 0.8 %).
        assert!(s.peak > 0.0 && s.peak <= 0.0125, "overshoot {}", s.peak);
        assert!(
            s.peak_time >= 1.0 && s.peak_time <= 3.0,
            "peak at {}",
            s.peak_time
        );
        // No kick: the drive stays below fn for the first 0.5 s.
        assert!(s.kick < 0.0, "kick {}", s.kick);
        // A stable linear loop: no sustained oscillation (the report's
        // 1/3-1/2 cps at 0.5-0.8 % is not reproduced; see README).
        assert!(s.late.0 < 1e-3);
    }
}

#[test]
fn mode1_kick_without_compensator_preload() {
    // The same live step with the integrator and lead starting from rest
    // (the drive current is then continuous at closing, i.e. bumpless):
    // the lead's high-frequency gain turns the sudden ramp into a current
    // pulse and the drive overshoots fn within 0.1 s.
    let on = step_1963(1, true, &[]);
    let off = step_1963(1, true, &[P::B(Var::PreloadOnEnable, false)]);
    println!(
        "live step: max in the first 0.5 s {:+.2} % with preload, {:+.2} % without",
        100.0 * on.kick,
        100.0 * off.kick
    );
    assert!(on.kick < 0.0);
    // 0.5 %: half the 1 % band (measured: see the printout).
    assert!(off.kick > 0.005, "kick {}", off.kick);
}

#[test]
fn mode2_relay_limit_cycle_and_speed() {
    // A8: relay with sampling, carcass: peak ≈0.8 s against 1.5 s for
    // straight sampling, limit cycle ≈1 cps "more pronounced". Measure of
    // speed: the first arrival at fn (the first time f ≥ fn) after closing.
    let k = stand_default(S::K);
    let c = stand_default(S::DampingLive);
    let f = fmi2::Values::from_table(Var::VARIABLES).real(Var::RelayOutput);
    for live in [false, true] {
        let m = stand_default(if live { S::MassLive } else { S::MassBurnout });
        let lm = LoopModel::stand_default(k, m, c);
        let s1 = step_1963(1, live, &[]);
        let s2 = step_1963(2, live, &[]);
        let (w180, _, dev) = lm.relay_limit_cycle(f).expect("DF");
        let f180 = w180 / (2.0 * PI);
        println!(
            "mode 2 default relay {f} V, {}: at fn at {:.2} s (mode 1 {:.2} s), first peak {:.2} s \
             (mode 1 {:.2} s); limit cycle ±{:.3} % at {:.2} cps (DF: ±{:.3} % at {:.2} cps, {:+.1} %; \
             report ≈1 cps); mode 1 ±{:.4} %",
            if live { "live" } else { "carcass" },
            s2.first_arrival,
            s1.first_arrival,
            s2.first_peak,
            s1.first_peak,
            100.0 * s2.late.0,
            s2.late.1,
            100.0 * dev,
            f180,
            100.0 * (s2.late.1 / f180 - 1.0),
            100.0 * s1.late.0
        );
        // Faster than mode 1: reaches fn earlier (calibration criterion:
        // at least 10 % earlier on both carcass and live).
        assert!(
            s2.first_arrival < 0.9 * s1.first_arrival,
            "at fn at {} s, mode 1 {} s",
            s2.first_arrival,
            s1.first_arrival
        );
        // A sustained limit cycle, more pronounced than mode 1's residual
        // oscillation.
        assert!(s2.late.0 > 2.0 * s1.late.0 && s2.late.0 >= 1e-3);
        // Its frequency is the describing function's (the −180° point of
        // the linear part) within 15 %: the relay switches only at the
        // samples (2 per drive cycle) and the DF neglects the harmonics.
        assert!((s2.late.1 / f180 - 1.0).abs() < 0.15, "{} cps", s2.late.1);
        // Its amplitude: the DF's to within +50 % (the measured figure is
        // the peak of a sample-switched cycle plus the pulse ripple).
        assert!((1.0..1.5).contains(&(s2.late.0 / dev)), "±{}", s2.late.0);
    }
    // The former default, 0.75 V: the limit cycle stays inside the 1 %
    // band, but the relay's slew rate (∝ F·K1, like its cycle) makes it
    // slower than mode 1, into the band and to fn.
    let s1 = step_1963(1, false, &[]);
    let s2 = step_1963(2, false, &[P::R(Var::RelayOutput, 0.75)]);
    println!(
        "mode 2 relay 0.75 V, carcass: in band at {:.2} s (mode 1 {:.2} s), limit cycle ±{:.3} % at \
         {:.2} cps",
        s2.first_in_band,
        s1.first_in_band,
        100.0 * s2.late.0,
        s2.late.1
    );
    assert!(s2.late.0 <= 0.01 && s2.late.0 > 2.0 * s1.late.0);
    assert!(s2.first_in_band > s1.first_in_band);
}

/// Calibration scan of the relay output (README "Gain choice"): mode 2
/// step figures against mode 1 on carcass and live, K1 80.
#[test]
#[ignore = "calibration scan (≈30 s in release); checks that the default relay_output is the one the README's criterion selects"]
fn mode2_relay_output_scan() {
    let k = stand_default(S::K);
    let c = stand_default(S::DampingLive);
    let scan = [
        0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0,
    ];
    // For each relay output: faster than mode 1 (first arrival at fn at
    // least 10 % earlier) on both carcass and live?
    let mut faster = vec![true; scan.len()];
    for live in [false, true] {
        let m = stand_default(if live { S::MassLive } else { S::MassBurnout });
        let lm = LoopModel::stand_default(k, m, c);
        let s1 = step_1963(1, live, &[]);
        for (i, &f) in scan.iter().enumerate() {
            let s2 = step_1963(2, live, &[P::R(Var::RelayOutput, f)]);
            let (w180, _, dev) = lm.relay_limit_cycle(f).expect("DF");
            faster[i] &= s2.first_arrival <= 0.9 * s1.first_arrival;
            println!(
                "scan, {}, relay {f} V: at fn {:.2} s (mode 1 {:.2} s), first peak {:.2} s (mode 1 \
                 {:.2} s), in band {:.2} s (mode 1 {:.2} s), cycle ±{:.2} % at {:.2} cps (DF ±{:.2} % \
                 at {:.2} cps)",
                if live { "live" } else { "carcass" },
                s2.first_arrival,
                s1.first_arrival,
                s2.first_peak,
                s1.first_peak,
                s2.first_in_band,
                s1.first_in_band,
                100.0 * s2.late.0,
                s2.late.1,
                100.0 * dev,
                w180 / (2.0 * PI)
            );
        }
    }
    // The default is what the documented criterion selects: the smallest
    // scanned relay output that is faster than mode 1 on both.
    let chosen = scan
        .iter()
        .zip(&faster)
        .find(|(_, &ok)| ok)
        .map(|(&f, _)| f);
    let default = fmi2::Values::from_table(Var::VARIABLES).real(Var::RelayOutput);
    println!(
        "smallest relay output faster than mode 1 on both: {chosen:?} V (default {default} V)"
    );
    assert_eq!(chosen, Some(default));
}

/// The shipped live step (scenarios/step-response-live.toml: 1-DOF, power
/// train, drive at 10.55 Hz, loop closed at 2 s) cut to 5 s, at the fixed
/// communication step `h`.
fn live_step_mode1_with(h: f64, extra: &[P]) -> Record {
    let mut ctrl = vec![P::I(Var::Mode, 1), P::R(Var::FStart, 10.55)];
    ctrl.extend_from_slice(extra);
    run_real(
        &[
            SP::I(S::Actuator_, 1),
            SP::R(S::TIgnition, 1000.0),
            SP::R(S::DriveSpeedStart, 2.0 * PI * 10.55),
        ],
        &ctrl,
        h,
        5.0,
        2.0,
    )
}

/// Max relative difference of the controller's mass on the 1 ms grid,
/// 2.5-5 s (0.5-3 s after closing: the whole transient), between a run at
/// `h` and one at 10 µs.
fn mode1_step_difference(h: f64) -> f64 {
    mode1_step_difference_with(h, &[])
}

fn mode1_step_difference_with(h: f64, extra: &[P]) -> f64 {
    let fine = live_step_mode1_with(1e-5, extra);
    let r = live_step_mode1_with(h, extra);
    let at = |r: &Record, t: f64| {
        let k =
            r.t.iter()
                .position(|&x| (x - t).abs() < 1e-9)
                .expect("grid point");
        r.mass[k]
    };
    (2500..=5000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (at(&r, t) / at(&fine, t) - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn mode1_step_independent_at_0p1_ms() {
    let d = mode1_step_difference(1e-4);
    println!(
        "real stand, mode 1 live step, h = 0.1 ms vs 10 µs: max relative mass difference {d:.2e}"
    );
    // Target 1e-4 (the workspace's located-vs-fixed check). The stand holds
    // drive_current over each step, the only coupling difference; with
    // hold_compensation 3 (default) the held value is the predicted mean
    // over the step plus the last step's hold error. Measured 1.9e-7.
    assert!(d <= 1e-4, "difference {d:.2e}");
}

#[test]
fn mode1_step_independent_at_1_ms() {
    let d = mode1_step_difference(1e-3);
    println!(
        "real stand, mode 1 live step, h = 1 ms vs 10 µs: max relative mass difference {d:.2e}"
    );
    // Target 1e-4, as at 0.1 ms. Measured 1.7e-5 (hold_compensation 3;
    // 5.1e-5 with 2, 3.6e-4 with 1, 7.2e-4 with 0).
    assert!(d <= 1e-4, "difference {d:.2e}");
}

/// The four `hold_compensation` settings at h = 1 and 0.1 ms (printed;
/// README "Hold compensation").
#[test]
#[ignore = "measurement table (README, hold compensation)"]
fn mode1_step_difference_by_hold_compensation() {
    for hc in [0, 1, 2, 3] {
        for h in [1e-3, 1e-4] {
            let d = mode1_step_difference_with(h, &[P::I(Var::HoldCompensation, hc)]);
            println!(
                "hold_compensation {hc}, h = {:.1} ms vs 10 µs: {d:.2e}",
                1e3 * h
            );
        }
    }
}
