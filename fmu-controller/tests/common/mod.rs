//! A small test stand (1-DOF, burning mass, the 1963 power train or an
//! electrodynamic shaker), signals per the skytop contract, and the
//! Gauss–Seidel coupling with MassController through `fmi2::Model`.
#![allow(dead_code)]

pub mod real;

use fmi2::{Model, Values};
use fmu_controller::{MassController, Var};
use std::f64::consts::PI;

pub const LBF: f64 = fmi2::units::LBF;
pub const FT: f64 = fmi2::units::FT;
pub const K_STAND: f64 = 3.72e6 * LBF / FT;

/// Test stand parameters.
#[derive(Clone, Debug)]
pub struct StandParams {
    pub k: f64,
    pub m_live: f64,
    pub m_burn: f64,
    pub t_ign: f64,
    pub t_burn: f64,
    /// Viscous damping [N·s/m].
    pub c: f64,
    /// 1 = eccentric weights + DC motor + mag-amp, 2 = electrodynamic shaker.
    pub actuator: u8,
    pub magamp_tau: f64,
    pub magamp_gain: f64,
    pub kb: f64,
    pub ra: f64,
    pub motor_tau: f64,
    /// Eccentric unbalance m·l [kg·m] (F0 = m l ω²).
    pub ml: f64,
    pub shaker_tau: f64,
    pub shaker_f0: f64,
    /// Add the static sag M g / K to the sensor signal.
    pub sag: bool,
    /// Initial drive speed [rad/s].
    pub w0: f64,
    /// Largest internal RK4 step [s].
    pub max_substep: f64,
}

impl StandParams {
    /// The report's stand: fn 10.88 → 16.88 Hz over 60 s, ζ 0.01 at burnout.
    pub fn report(actuator: u8) -> Self {
        let k = K_STAND;
        let wl = 2.0 * PI * 10.88;
        let wb = 2.0 * PI * 16.88;
        let m_live = k / (wl * wl);
        let m_burn = k / (wb * wb);
        let c = 2.0 * 0.01 * m_burn * wb;
        let f0 = 206.0 * LBF;
        StandParams {
            k,
            m_live,
            m_burn,
            t_ign: 1.0,
            t_burn: 60.0,
            c,
            actuator,
            magamp_tau: 0.1,
            magamp_gain: 3000.0,
            kb: 1.68,
            ra: 0.86,
            motor_tau: 0.2,
            ml: f0 / (wb * wb),
            shaker_tau: 0.01,
            shaker_f0: f0,
            sag: true,
            w0: wl,
            max_substep: 1e-4,
        }
    }
    pub fn mass(&self, t: f64) -> f64 {
        let u = ((t - self.t_ign) / self.t_burn).clamp(0.0, 1.0);
        self.m_live + u * (self.m_burn - self.m_live)
    }
}

/// Stand state: z, z', θ, ω, mag-amp voltage.
#[derive(Clone, Debug)]
pub struct TestStand {
    pub p: StandParams,
    pub x: [f64; 5],
    pub t: f64,
}

impl TestStand {
    pub fn new(p: StandParams) -> Self {
        let w0 = p.w0;
        let v0 = p.kb * w0;
        TestStand {
            x: [0.0, 0.0, 0.0, w0, v0],
            t: 0.0,
            p,
        }
    }

    fn deriv(&self, t: f64, x: &[f64; 5], current: f64, w_cmd: f64) -> [f64; 5] {
        let p = &self.p;
        let m = p.mass(t);
        let (z, zd, th, w, v) = (x[0], x[1], x[2], x[3], x[4]);
        let f = if p.actuator == 1 {
            p.ml * w * w * th.sin()
        } else {
            p.shaker_f0 * th.sin()
        };
        let zdd = (f - p.c * zd - p.k * z) / m;
        let (dw, dv) = if p.actuator == 1 {
            let j = p.motor_tau * p.kb * p.kb / p.ra;
            let ia = (v - p.kb * w) / p.ra;
            let t_load = p.ml * zdd * th.cos();
            (
                (p.kb * ia - t_load) / j,
                (p.magamp_gain * current - v) / p.magamp_tau,
            )
        } else {
            ((w_cmd - w) / p.shaker_tau, 0.0)
        };
        [zd, zdd, w, dw, dv]
    }

    /// Advances by h with the controller outputs held (RK4 sub-steps).
    pub fn step(&mut self, h: f64, current: f64, w_cmd: f64) {
        let n = (h / self.p.max_substep).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        for _ in 0..n {
            let t = self.t;
            let x = self.x;
            let k1 = self.deriv(t, &x, current, w_cmd);
            let add = |a: &[f64; 5], b: &[f64; 5], s: f64| {
                let mut r = *a;
                for i in 0..5 {
                    r[i] += s * b[i];
                }
                r
            };
            let k2 = self.deriv(t + dt / 2.0, &add(&x, &k1, dt / 2.0), current, w_cmd);
            let k3 = self.deriv(t + dt / 2.0, &add(&x, &k2, dt / 2.0), current, w_cmd);
            let k4 = self.deriv(t + dt, &add(&x, &k3, dt), current, w_cmd);
            for i in 0..5 {
                self.x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            self.t += dt;
        }
    }

    /// Summed front + rear displacement (1-DOF: 2 z), plus the static sag.
    pub fn z_sensor(&self) -> f64 {
        let sag = if self.p.sag {
            self.p.mass(self.t) * fmi2::units::G0 / self.p.k
        } else {
            0.0
        };
        2.0 * (self.x[0] + sag)
    }
    pub fn omega_n(&self) -> f64 {
        (self.p.k / self.p.mass(self.t)).sqrt()
    }
}

/// One coupled run's record (every communication point).
#[derive(Debug, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub mass: Vec<f64>,
    pub true_mass: Vec<f64>,
    /// Measured drive frequency [Hz] and true fn [Hz].
    pub f: Vec<f64>,
    pub f_n: Vec<f64>,
    pub phase_error: Vec<f64>,
    pub locked: Vec<bool>,
    pub drive_frequency: Vec<f64>,
    pub drive_current: Vec<f64>,
    /// Tachometer (the stand's drive speed) [rad/s].
    pub drive_speed: Vec<f64>,
    /// The stand's summed displacement and force references (real-stand
    /// runs only).
    pub z_sensor: Vec<f64>,
    pub force_sin: Vec<f64>,
    pub force_cos: Vec<f64>,
    /// The controller's dM/dt and the stand's front sensor (real-stand runs).
    pub mass_rate: Vec<f64>,
    pub z_front: Vec<f64>,
    /// Mode 4's detected knot time (NaN: none).
    pub knot: Vec<f64>,
    /// Mode 4's own standard deviation of `mass` (NaN: none) and its
    /// parameters [M, Ṁ, C, Ċ, Kc, K̇c, Cc, Ċc] (real-stand runs).
    pub mass_std: Vec<f64>,
    pub theta: Vec<[f64; 8]>,
    /// Mode 4's SNR of the pitch at the drive tone.
    pub pitch_snr: Vec<f64>,
}

/// A controller parameter setting.
#[derive(Clone, Copy)]
pub enum P {
    R(Var, f64),
    I(Var, i32),
    B(Var, bool),
}

/// Couples the stand and the controller (Gauss–Seidel, fixed step h):
/// stand.step(t, h) with the controller's last outputs, then the stand's
/// outputs into the controller inputs, then controller.do_step(t, h).
/// The loop is closed from `t_close` on.
pub fn run(stand: &mut TestStand, params: &[P], h: f64, t_end: f64, t_close: f64) -> Record {
    let mut v = Values::from_table(Var::VARIABLES);
    for p in params {
        match *p {
            P::R(var, x) => v.set_real(var, x),
            P::I(var, x) => v.set_integer(var, x),
            P::B(var, x) => v.set_boolean(var, x),
        }
    }
    let set_inputs = |v: &mut Values, s: &TestStand| {
        v.set_real(Var::ZSensor, s.z_sensor());
        v.set_real(Var::ForceSin, s.x[2].sin());
        v.set_real(Var::ForceCos, s.x[2].cos());
        v.set_real(Var::DriveSpeed, s.x[3]);
    };
    set_inputs(&mut v, stand);
    v.set_boolean(Var::Enable, t_close <= 0.0);
    let mut ctrl = MassController::new(&v);
    ctrl.initialize(&mut v, 0.0).expect("initialize");
    let n = (t_end / h).round() as usize;
    let mut r = Record::default();
    for k in 0..n {
        let t = k as f64 * h;
        stand.step(h, v.real(Var::DriveCurrent), v.real(Var::DriveFrequency));
        set_inputs(&mut v, stand);
        let t1 = (k + 1) as f64 * h;
        v.set_boolean(Var::Enable, t >= t_close - 1e-12);
        ctrl.do_step(&mut v, t, h).expect("do_step");
        r.t.push(t1);
        r.mass.push(v.real(Var::Mass));
        r.true_mass.push(stand.p.mass(t1));
        r.f.push(v.real(Var::Frequency));
        r.f_n.push(stand.omega_n() / (2.0 * PI));
        r.phase_error.push(v.real(Var::PhaseError));
        r.locked.push(v.boolean(Var::Locked));
        r.drive_frequency.push(v.real(Var::DriveFrequency));
        r.drive_current.push(v.real(Var::DriveCurrent));
        r.drive_speed.push(stand.x[3]);
    }
    r
}

impl Record {
    /// Max |mass error| / true mass over [t0, t1].
    pub fn max_mass_error(&self, t0: f64, t1: f64) -> f64 {
        self.mass_errors(t0, t1).0
    }
    /// Max |relative mass error| over [t0, t1], where it is, and the RMS.
    pub fn mass_errors(&self, t0: f64, t1: f64) -> (f64, f64, f64) {
        let (mut max, mut at, mut sum, mut n) = (0.0f64, 0.0, 0.0, 0usize);
        for i in self.idx(t0, t1) {
            let e = self.mass[i] / self.true_mass[i] - 1.0;
            if e.abs() > max {
                (max, at) = (e.abs(), self.t[i]);
            }
            sum += e * e;
            n += 1;
        }
        (max, at, (sum / n as f64).sqrt())
    }
    pub fn idx(&self, t0: f64, t1: f64) -> impl Iterator<Item = usize> + '_ {
        (0..self.t.len()).filter(move |&i| self.t[i] >= t0 && self.t[i] <= t1)
    }
    /// Last time in [t0, t1] at which |f − fn|/fn exceeded `tol`, minus t0.
    pub fn settling_time(&self, t0: f64, t1: f64, tol: f64) -> f64 {
        let mut last = t0;
        for i in self.idx(t0, t1) {
            if (self.f[i] / self.f_n[i] - 1.0).abs() > tol {
                last = self.t[i];
            }
        }
        last - t0
    }
    /// Time (after t0) of the largest value of f in [t0, t1].
    pub fn peak_time(&self, t0: f64, t1: f64) -> (f64, f64) {
        let mut best = (t0, f64::MIN);
        for i in self.idx(t0, t1) {
            if self.f[i] > best.1 {
                best = (self.t[i], self.f[i]);
            }
        }
        (best.0 - t0, best.1)
    }
    /// Max |f/fn − 1| and the oscillation frequency [Hz] of f − fn
    /// (mean-crossing count) over [t0, t1].
    pub fn oscillation(&self, t0: f64, t1: f64) -> (f64, f64) {
        let idx: Vec<usize> = self.idx(t0, t1).collect();
        let dev: Vec<f64> = idx.iter().map(|&i| self.f[i] / self.f_n[i] - 1.0).collect();
        let mean = dev.iter().sum::<f64>() / dev.len() as f64;
        let amp = dev.iter().map(|d| d.abs()).fold(0.0, f64::max);
        let crossings = dev
            .windows(2)
            .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
            .count();
        (amp, crossings as f64 / 2.0 / (t1 - t0))
    }
}
