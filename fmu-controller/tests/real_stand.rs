//! Closed loop with the real stand, `fmu_stand::ThrustStand`, coupled
//! in-process through `fmi2::Model` (Gauss–Seidel, fixed communication
//! step; see tests/common/real.rs). Stand defaults throughout (1-DOF,
//! t_ignition 2 s, 60 s burn, fn 10.88 → 16.88 Hz, C = 680 lbf·s/ft)
//! unless a test says otherwise. Each test prints its measured figures.
mod common;
use common::real::*;
use common::*;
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

/// Mode-3 loop-filter gains for the 1963 power train: the shaker's
/// defaults (kp 12 1/s, zeros at 3 and 1 rad/s) scaled down by 3 so the
/// phase loop crosses over (≈4 rad/s) below the speed loop (13.5 rad/s)
/// and its two 0.1 s lags.
const MODE3_POWER_TRAIN: [P; 3] = [P::R(Var::Kp, 4.0), P::R(Var::Ti, 1.0), P::R(Var::Tii, 3.0)];

#[test]
fn mode3_power_train_burn_and_step() {
    let (t_ign, t_bo) = burn_window();
    let f0 = 10.88 * 0.97;
    let mut ctrl = vec![P::I(Var::Mode, 3), P::R(Var::FStart, f0)];
    ctrl.extend(MODE3_POWER_TRAIN);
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
    ctrl.extend(MODE3_POWER_TRAIN);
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

/// Step response of the 1963 loop on the real stand with the power train
/// (A8, Figs 17/18): a step in mass approximated by closing the loop at
/// 8 s while the drive oscillates off resonance (carcass 16.1 Hz vs 16.88,
/// live 10.6 Hz vs 10.88; no burn). Returns (peak time, peak overshoot
/// f/fn − 1, 1 % settling, |f/fn − 1| max over 8-16 s after closing and
/// its mean-crossing frequency, the same over 30-40 s).
fn step_1963(mode: i32, live: bool) -> (f64, f64, f64, (f64, f64), (f64, f64)) {
    let f0 = if live { 10.6 } else { 16.1 };
    let mut stand = vec![
        SP::I(S::Actuator_, 1),
        SP::R(S::DriveSpeedStart, 2.0 * PI * f0),
        SP::R(S::TIgnition, 1e5),
    ];
    if !live {
        stand.push(SP::R(S::MassLive, stand_default(S::MassBurnout)));
    }
    let t_close = 8.0;
    let r = run_real(
        &stand,
        &[P::I(Var::Mode, mode), P::R(Var::FStart, f0)],
        1e-3,
        t_close + 40.0,
        t_close,
    );
    let (tp, fp) = r.peak_time(t_close, t_close + 8.0);
    let fnat = r.f_n[r.f_n.len() - 1];
    let ts = r.settling_time(t_close, t_close + 40.0, 0.01);
    let early = r.oscillation(t_close + 8.0, t_close + 16.0);
    let late = r.oscillation(t_close + 30.0, t_close + 40.0);
    println!(
        "real stand, mode {mode}, {}: closed at {f0} Hz (fn {fnat:.2}): peak {fp:.3} Hz ({:+.2} %) at \
         {tp:.2} s, 1 % settling {ts:.2} s, 8-16 s after: ±{:.3} % at {:.2} cps, 30-40 s after: \
         ±{:.3} % at {:.2} cps",
        if live { "live (Fig. 18)" } else { "carcass (Fig. 17)" },
        100.0 * (fp / fnat - 1.0),
        100.0 * early.0,
        early.1,
        100.0 * late.0,
        late.1
    );
    (tp, fp / fnat - 1.0, ts, early, late)
}

#[test]
fn mode1_step_response_carcass_and_live() {
    for live in [false, true] {
        let (tp, over, ts, _, late) = step_1963(1, live);
        // A8: settling to 1 % of fn in 2.1 s (carcass) / 3 s (live); max
        // deviation 0.5-0.8 %. Asserted: settling within the report's 3 s,
        // overshoot below 1 % of fn (the 1 % system), and the peak is the
        // loop's overshoot, not a power-train kick in the first 0.5 s.
        assert!(ts <= 3.0, "settling {ts}");
        assert!(over > 0.0 && over <= 0.01, "overshoot {over}");
        assert!(tp >= 0.5, "peak at {tp} s");
        // A stable linear loop: no sustained oscillation (the report's
        // 1/3-1/2 cps at 0.5-0.8 % is not reproduced; see README).
        assert!(late.0 < 1e-3);
    }
}

#[test]
fn mode2_relay_limit_cycle_more_pronounced() {
    let (_, _, _, _, late1) = step_1963(1, false);
    let (tp2, _, ts2, _, late2) = step_1963(2, false);
    println!("mode 2 peak at {tp2:.2} s, settles (1 %) in {ts2:.2} s");
    // A8: the relay mode shows a sustained, more pronounced limit cycle.
    assert!(
        late2.0 > 10.0 * late1.0 && late2.0 >= 1e-3,
        "limit cycle ±{}",
        late2.0
    );
    // ... that stays inside the 1 % band (the 1 % system).
    assert!(late2.0 <= 0.01);
}
