//! Gauss–Seidel coupling of MassController with the real stand,
//! `fmu_stand::ThrustStand`, in-process through `fmi2::Model` and
//! `fmi2::Values`: stand.do_step(t, h) with the controller's last outputs,
//! then z_sensor, force_sin, force_cos, drive_speed, z_front, z_rear and
//! force into the controller,
//! controller.do_step(t, h), then drive_current, drive_frequency back into
//! the stand. The loop is closed (`enable` true) from `t_close` on.

use fmi2::{Model, Values};
use fmu_controller::{MassController, Var};
use fmu_stand::{ThrustStand, Var as S};
use std::f64::consts::PI;

use super::{Record, P};

/// A stand parameter setting.
pub enum SP {
    R(S, f64),
    I(S, i32),
}

/// The stand's start value of a Real variable (its declared default).
pub fn stand_default(var: S) -> f64 {
    Values::from_table(S::VARIABLES).real(var)
}

/// A coupled run with the real stand; `h` fixed, `t_end` stop time.
pub fn run_real(stand: &[SP], ctrl: &[P], h: f64, t_end: f64, t_close: f64) -> Record {
    run_real_with(stand, ctrl, h, t_end, t_close, |_, _| {})
}

/// As [`run_real`], with `actions(t, stand values)` called before every
/// stand step at its start time t (tunable stand inputs, e.g. switching the
/// jetavator on).
pub fn run_real_with(
    stand: &[SP],
    ctrl: &[P],
    h: f64,
    t_end: f64,
    t_close: f64,
    mut actions: impl FnMut(f64, &mut Values),
) -> Record {
    let mut sv = stand_values(stand);
    let mut cv = controller_values(ctrl);
    let to_ctrl = |sv: &Values, cv: &mut Values| {
        cv.set_real(Var::ZSensor, sv.real(S::ZSensor));
        cv.set_real(Var::ForceSin, sv.real(S::ForceSin));
        cv.set_real(Var::ForceCos, sv.real(S::ForceCos));
        cv.set_real(Var::DriveSpeed, sv.real(S::DriveSpeed));
        cv.set_real(Var::ZFront, sv.real(S::ZFront));
        cv.set_real(Var::ZRear, sv.real(S::ZRear));
        cv.set_real(Var::Force, sv.real(S::Force));
    };
    let to_stand = |cv: &Values, sv: &mut Values| {
        sv.set_real(S::DriveCurrent, cv.real(Var::DriveCurrent));
        sv.set_real(S::DriveFrequency, cv.real(Var::DriveFrequency));
        sv.set_real(S::ForceExternal, cv.real(Var::ProbeForce));
    };
    let mut stand = ThrustStand::new(&sv);
    stand.initialize(&mut sv, 0.0).expect("stand initialize");
    to_ctrl(&sv, &mut cv);
    cv.set_boolean(Var::Enable, t_close <= 0.0);
    let mut ctrl = MassController::new(&cv);
    ctrl.initialize(&mut cv, 0.0)
        .expect("controller initialize");
    to_stand(&cv, &mut sv);
    let n = (t_end / h).round() as usize;
    let mut r = Record::default();
    for k in 0..n {
        // Time from the step count, never summed.
        let t = k as f64 * h;
        let t1 = (k + 1) as f64 * h;
        actions(t, &mut sv);
        stand.do_step(&mut sv, t, h).expect("stand do_step");
        to_ctrl(&sv, &mut cv);
        cv.set_boolean(Var::Enable, t >= t_close - 1e-12);
        ctrl.do_step(&mut cv, t, h).expect("controller do_step");
        to_stand(&cv, &mut sv);
        r.t.push(t1);
        r.mass.push(cv.real(Var::Mass));
        r.true_mass.push(sv.real(S::Mass));
        r.f.push(cv.real(Var::Frequency));
        r.f_n.push(sv.real(S::OmegaN) / (2.0 * PI));
        r.phase_error.push(cv.real(Var::PhaseError));
        r.locked.push(cv.boolean(Var::Locked));
        r.drive_frequency.push(cv.real(Var::DriveFrequency));
        r.drive_current.push(cv.real(Var::DriveCurrent));
        r.z_sensor.push(sv.real(S::ZSensor));
        r.force_sin.push(sv.real(S::ForceSin));
        r.force_cos.push(sv.real(S::ForceCos));
        r.drive_speed.push(sv.real(S::DriveSpeed));
        r.mass_rate.push(cv.real(Var::MassRate));
        r.z_front.push(sv.real(S::ZFront));
        let estimate = ctrl.controller().mode().mass();
        r.knot
            .push(estimate.and_then(|e| e.knot).unwrap_or(f64::NAN));
        r.mass_std.push(estimate.map_or(f64::NAN, |e| e.mass_std));
        r.theta.push(estimate.map_or([f64::NAN; 8], |e| e.theta));
        r.pitch_snr.push(estimate.map_or(f64::NAN, |e| e.pitch_snr));
    }
    r
}

/// Open loop on the real stand: the stand's `drive_frequency` input
/// follows `drive(t)` (shaker), `drive_current` is the controller's; the
/// controller runs with `enable` false and its comparator measures the
/// phase error (`phase_error`: signed width of the last pulse).
pub fn run_real_open(
    stand: &[SP],
    ctrl: &[P],
    h: f64,
    t_end: f64,
    drive: impl Fn(f64) -> f64,
) -> Record {
    let mut sv = stand_values(stand);
    let mut cv = controller_values(ctrl);
    cv.set_boolean(Var::Enable, false);
    let mut stand = ThrustStand::new(&sv);
    stand.initialize(&mut sv, 0.0).expect("stand initialize");
    let mut ctrl = MassController::new(&cv);
    ctrl.initialize(&mut cv, 0.0)
        .expect("controller initialize");
    let n = (t_end / h).round() as usize;
    let mut r = Record::default();
    for k in 0..n {
        let t = k as f64 * h;
        let t1 = (k + 1) as f64 * h;
        sv.set_real(S::DriveFrequency, drive(t));
        sv.set_real(S::DriveCurrent, cv.real(Var::DriveCurrent));
        stand.do_step(&mut sv, t, h).expect("stand do_step");
        cv.set_real(Var::ZSensor, sv.real(S::ZSensor));
        cv.set_real(Var::ForceSin, sv.real(S::ForceSin));
        cv.set_real(Var::ForceCos, sv.real(S::ForceCos));
        cv.set_real(Var::DriveSpeed, sv.real(S::DriveSpeed));
        ctrl.do_step(&mut cv, t, h).expect("controller do_step");
        r.t.push(t1);
        r.mass.push(cv.real(Var::Mass));
        r.true_mass.push(sv.real(S::Mass));
        r.f.push(cv.real(Var::Frequency));
        r.f_n.push(sv.real(S::OmegaN) / (2.0 * PI));
        r.phase_error.push(cv.real(Var::PhaseError));
        r.locked.push(cv.boolean(Var::Locked));
        r.drive_frequency.push(drive(t));
        r.drive_current.push(cv.real(Var::DriveCurrent));
        r.drive_speed.push(sv.real(S::DriveSpeed));
    }
    r
}

/// The stand's start values with the settings applied.
fn stand_values(stand: &[SP]) -> Values {
    let mut sv = Values::from_table(S::VARIABLES);
    for p in stand {
        match *p {
            SP::R(var, x) => sv.set_real(var, x),
            SP::I(var, x) => sv.set_integer(var, x),
        }
    }
    sv
}

/// The controller's start values with the settings applied.
fn controller_values(ctrl: &[P]) -> Values {
    let mut cv = Values::from_table(Var::VARIABLES);
    for p in ctrl {
        match *p {
            P::R(var, x) => cv.set_real(var, x),
            P::I(var, x) => cv.set_integer(var, x),
            P::B(var, x) => cv.set_boolean(var, x),
        }
    }
    cv
}
