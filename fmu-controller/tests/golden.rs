//! Regression check of the controller's numbers: a few seconds of each mode
//! (1 with every `hold_compensation` setting and without preload, 2 with
//! the loop opened and closed again, 3 with the shaker and with the power
//! train's speed loop) against the real stand, `fmu_stand::ThrustStand`,
//! in-process through `fmi2::Model` (Gauss–Seidel), with a burn (20 s from
//! 0.5 s) in the window, the 1-DOF and the 2-DOF stand and communication steps of
//! 1, 0.37 and 0.63 ms. Every controller output at the sample times is
//! compared with `tests/data/golden.txt` (written by this test when
//! `SKYTOP_WRITE_GOLDEN=1`). The check is bit for bit: a restructuring of
//! the model must not change its arithmetic; a deliberate change of the
//! numbers rewrites the file and says so in its commit.

use fmi2::{Model, Values};
use fmu_controller::{MassController, Var};
use fmu_stand::{ThrustStand, Var as S};
use std::f64::consts::PI;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.txt");

/// A controller setting.
#[derive(Clone, Copy)]
enum C {
    R(Var, f64),
    I(Var, i32),
    B(Var, bool),
}

/// One case: stand settings (dof, actuator, start speed [Hz]), controller
/// settings, the stop time and the intervals in which the loop is closed.
struct Case {
    name: &'static str,
    dof: i32,
    actuator: i32,
    f0: f64,
    ctrl: Vec<C>,
    stop: f64,
    closed: &'static [(f64, f64)],
}

/// Every controller output at the sample times, as `(label, value)`.
fn run(case: &Case) -> Vec<(String, f64)> {
    let mut sv = Values::from_table(S::VARIABLES);
    sv.set_integer(S::Dof_, case.dof);
    sv.set_integer(S::Actuator_, case.actuator);
    sv.set_real(S::DriveSpeedStart, 2.0 * PI * case.f0);
    sv.set_real(S::TIgnition, 0.5);
    sv.set_real(S::TBurn, 20.0);
    let mut cv = Values::from_table(Var::VARIABLES);
    cv.set_real(Var::FStart, case.f0);
    for c in &case.ctrl {
        match *c {
            C::R(v, x) => cv.set_real(v, x),
            C::I(v, x) => cv.set_integer(v, x),
            C::B(v, x) => cv.set_boolean(v, x),
        }
    }
    let closed = |t: f64| case.closed.iter().any(|&(a, b)| t >= a - 1e-12 && t < b);
    let to_ctrl = |sv: &Values, cv: &mut Values| {
        cv.set_real(Var::ZSensor, sv.real(S::ZSensor));
        cv.set_real(Var::ForceSin, sv.real(S::ForceSin));
        cv.set_real(Var::ForceCos, sv.real(S::ForceCos));
        cv.set_real(Var::DriveSpeed, sv.real(S::DriveSpeed));
    };
    let to_stand = |cv: &Values, sv: &mut Values| {
        sv.set_real(S::DriveCurrent, cv.real(Var::DriveCurrent));
        sv.set_real(S::DriveFrequency, cv.real(Var::DriveFrequency));
    };
    let mut stand = ThrustStand::new(&sv);
    stand.initialize(&mut sv, 0.0).expect("stand initialize");
    to_ctrl(&sv, &mut cv);
    cv.set_boolean(Var::Enable, closed(0.0));
    let mut ctrl = MassController::new(&cv);
    ctrl.initialize(&mut cv, 0.0)
        .expect("controller initialize");
    to_stand(&cv, &mut sv);
    let mut out = Vec::new();
    let mut record = |t: f64, cv: &Values| {
        let tag = |f: &str| format!("{} t={t:.2} {f}", case.name);
        for (f, var) in [
            ("drive_current", Var::DriveCurrent),
            ("drive_frequency", Var::DriveFrequency),
            ("mass", Var::Mass),
            ("frequency", Var::Frequency),
            ("phase_error", Var::PhaseError),
        ] {
            out.push((tag(f), cv.real(var)));
        }
        out.push((tag("locked"), f64::from(u8::from(cv.boolean(Var::Locked)))));
    };
    record(0.0, &cv);
    let (mut t, mut k) = (0.0f64, 0u64);
    let mut next_sample = 0.1;
    while t < case.stop - 1e-12 {
        // Mostly 1 ms, every 7th step a fraction of it (0.37, 0.63 ms), as
        // a master's located crossings give.
        let h = match k % 7 {
            3 => 0.37e-3,
            4 => 0.63e-3,
            _ => 1e-3,
        };
        stand.do_step(&mut sv, t, h).expect("stand do_step");
        to_ctrl(&sv, &mut cv);
        cv.set_boolean(Var::Enable, closed(t));
        ctrl.do_step(&mut cv, t, h).expect("controller do_step");
        to_stand(&cv, &mut sv);
        t += h;
        k += 1;
        if t >= next_sample - 1e-9 {
            record(next_sample, &cv);
            next_sample += 0.1;
        }
    }
    out
}

/// Mode-3 loop-filter gains for the power train (as in real_stand.rs:
/// kp 4 1/s, ti 1 s, tii 3 s at the start frequency `f0`).
fn power_train_gains(f0: f64) -> [C; 3] {
    [
        C::R(Var::KpRel, 4.0 / (2.0 * PI * f0)),
        C::R(Var::TiCycles, f0),
        C::R(Var::TiiCycles, 3.0 * f0),
    ]
}

fn cases() -> Vec<(String, f64)> {
    let f_live = 10.55;
    let mut list = Vec::new();
    for hc in 0..=3 {
        list.push(Case {
            name: ["mode1-hold0", "mode1-hold1", "mode1-hold2", "mode1-hold3"][hc as usize],
            dof: 1,
            actuator: 1,
            f0: f_live,
            ctrl: vec![C::I(Var::Mode, 1), C::I(Var::HoldCompensation, hc)],
            stop: 5.0,
            closed: &[(0.3, 1e9)],
        });
    }
    list.push(Case {
        name: "mode1-2dof-no-preload-order0",
        dof: 2,
        actuator: 1,
        f0: f_live,
        ctrl: vec![
            C::I(Var::Mode, 1),
            C::B(Var::PreloadOnEnable, false),
            C::I(Var::TrackingFilterOrder, 0),
        ],
        stop: 5.0,
        closed: &[(0.0, 1e9)],
    });
    list.push(Case {
        name: "mode2-reopened",
        dof: 1,
        actuator: 1,
        f0: f_live,
        ctrl: vec![C::I(Var::Mode, 2)],
        stop: 5.0,
        closed: &[(0.3, 1.8), (2.1, 1e9)],
    });
    list.push(Case {
        name: "mode2-2dof",
        dof: 2,
        actuator: 1,
        f0: f_live,
        ctrl: vec![C::I(Var::Mode, 2), C::I(Var::HoldCompensation, 1)],
        stop: 5.0,
        closed: &[(0.3, 1e9)],
    });
    list.push(Case {
        name: "mode3-shaker-2dof",
        dof: 2,
        actuator: 2,
        f0: f_live,
        ctrl: vec![C::I(Var::Mode, 3)],
        stop: 5.0,
        closed: &[(0.3, 1.8), (2.1, 1e9)],
    });
    let mut ctrl = vec![C::I(Var::Mode, 3), C::I(Var::TrackingFilterOrder, 2)];
    ctrl.extend(power_train_gains(f_live));
    list.push(Case {
        name: "mode3-power-train",
        dof: 1,
        actuator: 1,
        f0: f_live,
        ctrl,
        stop: 5.0,
        closed: &[(0.3, 1e9)],
    });
    list.iter().flat_map(run).collect()
}

#[test]
fn outputs_match_the_recorded_ones_bit_for_bit() {
    golden::check(GOLDEN, &cases(), 0.0);
}
