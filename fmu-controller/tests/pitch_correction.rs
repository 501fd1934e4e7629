//! The pitch correction (eq 52 with the coupling term) in closed loop with
//! the real 2-DOF stand, `fmu_stand::ThrustStand`, in-process: the default
//! live firing of mode 3 (scenarios/live-firing-mode3.toml: shaker, loop
//! closed at 1 s, ignition at 5 s, 60 s burn), with J, K_θ and the
//! coupling supplied at their ignition values (the stand's A10 defaults).
//! J and the coupling change over the burn (J 11,590 → 7,660 slug·ft²,
//! coupling 7e5 → 14e5 lbf), so the constants are right only at ignition;
//! the tests print the error through the burn with and without the
//! correction, in mode 3 and in mode 1 (the power train, the 1962 firing
//! scenarios/live-firing.toml). And the parameter checks of the option.
mod common;
use common::real::*;
use common::*;
use fmi2::{Model, Values};
use fmu_controller::{MassController, Var};
use fmu_stand::Var as S;

const T_IGNITION: f64 = 5.0;
const T_BURN: f64 = 60.0;

fn live_firing(mode: i32, correction: bool) -> Record {
    let mut ctrl = vec![P::I(Var::Mode, mode)];
    if correction {
        ctrl.extend([
            P::B(Var::PitchCorrection, true),
            P::R(Var::PitchInertia, stand_default(S::InertiaPitchLive)),
            P::R(Var::KPitch, stand_default(S::KPitch)),
            P::R(Var::KCoupling, stand_default(S::LrKrMinusLfKfLive)),
            P::R(Var::LFront, stand_default(S::LFront)),
            P::R(Var::LRear, stand_default(S::LRear)),
        ]);
    }
    run_real(
        &[
            SP::I(S::Dof_, 2),
            SP::I(S::Actuator_, if mode == 1 { 1 } else { 2 }),
            SP::R(S::TIgnition, T_IGNITION),
            SP::R(S::TBurn, T_BURN),
        ],
        &ctrl,
        1e-3,
        T_IGNITION + T_BURN + 5.0,
        1.0,
    )
}

/// Mean relative mass error over [t0, t1].
fn mean_error(r: &Record, t0: f64, t1: f64) -> f64 {
    let idx: Vec<usize> = r.idx(t0, t1).collect();
    idx.iter()
        .map(|&i| r.mass[i] / r.true_mass[i] - 1.0)
        .sum::<f64>()
        / idx.len() as f64
}

/// The live firing in `mode` without and with the correction: prints the
/// mean error over 1 s windows through the burn; returns (seconds from
/// ignition, K/ωn² error, corrected error) per window.
fn compare(mode: i32) -> Vec<(f64, f64, f64)> {
    let plain = live_firing(mode, false);
    let corrected = live_firing(mode, true);
    let locked = |r: &Record| r.idx(T_IGNITION, T_IGNITION + T_BURN).all(|i| r.locked[i]);
    println!(
        "2-DOF live firing, mode {mode}: locked through the burn: K/wn^2 {}, corrected {}",
        locked(&plain),
        locked(&corrected)
    );
    println!(
        "mode {mode}, mean mass error over 1 s from t - t_ignition (K/wn^2 | eq 52 with ignition J, K_theta, coupling):"
    );
    let mut rows = Vec::new();
    for k in [
        -3.0, 0.0, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 59.0,
    ] {
        let t0 = T_IGNITION + k;
        let (a, b) = (
            mean_error(&plain, t0, t0 + 1.0),
            mean_error(&corrected, t0, t0 + 1.0),
        );
        println!("  {k:5.1} s: {:+8.3} % | {:+8.3} %", 100.0 * a, 100.0 * b);
        rows.push((k, a, b));
    }
    assert!(locked(&plain) && locked(&corrected));
    rows
}

// Up to 1 s after ignition the supplied constants are the stand's (J and
// the coupling move by 0.6 % and 1.7 % in that second): the corrected mass
// is closer to the true one than K/ωn². Later the stand's J and coupling
// move away from the supplied values and nothing is asserted: the
// printout shows what the constants give there.

#[test]
fn mode3_live_firing_2dof_with_and_without_pitch_correction() {
    for (k, a, b) in compare(3).into_iter().filter(|r| r.0 <= 1.0) {
        // And within mode 3's 0.1 % target: what is left is the damping's
        // share (eq 52 is the undamped energy balance).
        assert!(
            b.abs() < a.abs() && b.abs() < 1e-3,
            "{k} s from ignition: corrected {:+.3} %, K/wn^2 {:+.3} %",
            100.0 * b,
            100.0 * a
        );
    }
}

#[test]
fn mode1_live_firing_2dof_with_and_without_pitch_correction() {
    // Mode 1 (power train, the 1962 firing): the drive speed as ωn.
    for (k, a, b) in compare(1).into_iter().filter(|r| r.0 <= 1.0) {
        assert!(
            b.abs() < a.abs(),
            "{k} s from ignition: corrected {:+.3} %, K/wn^2 {:+.3} %",
            100.0 * b,
            100.0 * a
        );
    }
}

/// `initialize` with these settings.
fn initialize(settings: &[P]) -> Result<(), fmi2::ModelError> {
    let mut v = Values::from_table(Var::VARIABLES);
    for p in settings {
        match *p {
            P::R(var, x) => v.set_real(var, x),
            P::I(var, x) => v.set_integer(var, x),
            P::B(var, x) => v.set_boolean(var, x),
        }
    }
    let mut m = MassController::new(&v);
    m.initialize(&mut v, 0.0)
}

#[test]
fn pitch_correction_rejects_a_wrong_combination() {
    let ok = [
        P::I(Var::Mode, 3),
        P::B(Var::PitchCorrection, true),
        P::R(Var::PitchInertia, 15_000.0),
        P::R(Var::KPitch, 8e7),
    ];
    assert!(initialize(&ok).is_ok());
    let mut mode1 = ok;
    mode1[0] = P::I(Var::Mode, 1);
    assert!(initialize(&mode1).is_ok());
    for (bad, names) in [
        (P::I(Var::Mode, 2), "mode"),
        (P::R(Var::PitchInertia, 0.0), "pitch_inertia"),
        (P::R(Var::LFront, 0.0), "l_front + l_rear"),
    ] {
        let mut s = ok.to_vec();
        s.push(bad);
        if let P::R(Var::LFront, _) = bad {
            s.push(P::R(Var::LRear, 0.0));
        }
        let e = initialize(&s).expect_err("a wrong combination is an error");
        println!("{}", e.message);
        assert!(!e.discard && e.message.contains(names), "{}", e.message);
    }
    // Off, the same values are not checked.
    let mut off = ok.to_vec();
    off.extend([
        P::B(Var::PitchCorrection, false),
        P::I(Var::Mode, 2),
        P::R(Var::PitchInertia, 0.0),
    ]);
    assert!(initialize(&off).is_ok());
}
