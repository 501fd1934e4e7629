//! Plants for the closed-loop tests, written here in plain Rust (not the
//! LunarSimulator FMU), and the identification of closed-loop roots from
//! a simulated response.
//!
//! * the lunar vehicle in free flight: attitude eq (8), θ/δ = 0.5/(s(s+0.5)),
//!   i.e. θ'' = 0.5 (δ − θ'), and translation eq (11), x'' = (g/6) sin θ;
//! * the single-axis task of Fig. 12: θ/δ = 2/s², optionally behind a servo
//!   τf/(s+τf) or ωf²/(s² + 1.4 ωf s + ωf²).
//!
//! Coupling as the runner's Gauss–Seidel: the plant steps with the pilot's
//! δ held, then the pilot steps to the plant's new outputs.
#![allow(dead_code)]

use fmu_pilot::pilot::{Inputs, Pilot};
use fmu_pilot::transfer::{Mat, StateSpace};
use numerics::rk4_step;

/// g = 32.2 ft/s² in m/s² (REFERENCE conventions).
pub const G: f64 = 32.2 * 0.3048;
/// Communication step of the closed-loop runs: 1 ms, so the hold of δ over
/// a step (a delay of h/2) shifts the phase at 3 rad/s by 0.0015 rad.
pub const H: f64 = 1e-3;

/// The lunar vehicle of eqs (8) and (11) in free flight: [θ, θ', x, x'].
#[derive(Clone, Debug, Default)]
pub struct Vehicle {
    pub s: [f64; 4],
}

impl Vehicle {
    /// One classical RK4 step with δ held.
    pub fn step(&mut self, delta: f64, h: f64) {
        self.s = rk4_step(
            |_| delta,
            |delta, s| [s[1], 0.5 * (delta - s[1]), s[3], G / 6.0 * s[0].sin()],
            0.0,
            &self.s,
            h,
        );
    }
    pub fn theta(&self) -> f64 {
        self.s[0]
    }
    pub fn x(&self) -> f64 {
        self.s[2]
    }
}

/// Servo ahead of the 2/s² vehicle (Fig. 12a).
#[derive(Clone, Copy, Debug)]
pub enum Servo {
    None,
    /// τf/(s + τf), τf [rad/s].
    First(f64),
    /// ωf²/(s² + 1.4 ωf s + ωf²), ωf [rad/s].
    Second(f64),
}

/// θ/δ = 2/s² behind `servo`, stepped exactly with δ held.
pub fn single_axis_plant(servo: Servo) -> StateSpace {
    let mut a = Mat::zeros(2);
    a.set(0, 1, 1.0);
    let vehicle = StateSpace::new(a, vec![0.0, 2.0], vec![1.0, 0.0], 0.0);
    match servo {
        Servo::None => vehicle,
        Servo::First(tau) => fmu_pilot::transfer::first_order_servo(tau).then(&vehicle),
        Servo::Second(w) => fmu_pilot::transfer::second_order_servo(w, 0.7).then(&vehicle),
    }
}

/// The single-loop task: a step of `theta_command` at t = 0, run for
/// `t_end`; returns θ at every communication point.
pub fn run_single_loop(servo: Servo, theta_command: f64, t_end: f64) -> Vec<f64> {
    let p = fmu_pilot::PilotParams {
        task: fmu_pilot::params::Task::SingleLoop,
        ..Default::default()
    };
    let mut plant = single_axis_plant(servo);
    let mut pilot = Pilot::new(&p, &Inputs::default());
    let n = (t_end / H).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    let mut theta = plant.output(0.0);
    out.push(theta);
    for _ in 0..n {
        let delta = pilot.outputs().delta;
        theta = plant.step_zoh(delta, H);
        pilot.step(
            &Inputs {
                theta,
                theta_command,
                ..Default::default()
            },
            H,
        );
        out.push(theta);
    }
    out
}

/// The translation task in free flight: a step of `x_command` at t = 0;
/// returns (θ, x) at every communication point. `close_outer` = false
/// leaves x at 0 for the pilot (only the inner attitude loop is closed:
/// θ_demand is then the constant Kx·x_command).
pub fn run_translation(
    p: &fmu_pilot::PilotParams,
    x_command: f64,
    close_outer: bool,
    t_end: f64,
) -> Vec<(f64, f64)> {
    let mut v = Vehicle::default();
    let mut pilot = Pilot::new(
        p,
        &Inputs {
            x_command,
            ..Default::default()
        },
    );
    let n = (t_end / H).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push((v.theta(), v.x()));
    for _ in 0..n {
        v.step(pilot.outputs().delta, H);
        pilot.step(
            &Inputs {
                x_command,
                x: if close_outer { v.x() } else { 0.0 },
                theta: v.theta(),
                theta_command: 0.0,
            },
            H,
        );
        out.push((v.theta(), v.x()));
    }
    out
}

/// Every `k`-th sample.
pub fn decimate(y: &[f64], k: usize) -> Vec<f64> {
    y.iter().step_by(k).copied().collect()
}
