//! The assembled stand: structure (eqs 4/29 or 54-55) + force generator
//! (power train eqs 19-20, 70-73 with the mag-amp lag, or the shaker) +
//! disturbances (eq 74, external force) + sensors, integrated with RK4 on a
//! fixed internal step.
//!
//! The force phase θ is a state, θ' = ω (eq 29 with "sin f(t)t" read as
//! sin ∫ω dt), never ω(t)·t.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::disturbance::jetavator;
use crate::dynamics::{coefficients, one_dof, two_dof, Coefficients};
use crate::integrator::rk4_step;
use crate::mass::{burn, omega_n};
use crate::params::{Actuator, Dof, StandParams};
use crate::power_train::{eccentric_weights, mag_amp, DriveMotor};
use crate::sensors::{sensor_noise, sensors};
use crate::shaker::{shaker_force, shaker_rate};

/// Number of states.
pub const N: usize = 7;
/// The state vector: [Z, Z', ψ, ψ', θ, θ', e6].
pub type State = SVector<f64, N>;
/// Index of Z (m).
pub const Z: usize = 0;
/// Index of Z' (m/s).
pub const Z_RATE: usize = 1;
/// Index of ψ (rad).
pub const PITCH: usize = 2;
/// Index of ψ' (rad/s).
pub const PITCH_RATE: usize = 3;
/// Index of the force phase θ (rad).
pub const THETA: usize = 4;
/// Index of the drive speed θ' = ω (rad/s).
pub const SPEED: usize = 5;
/// Index of the mag-amp output / armature voltage e6 (V).
pub const VOLTAGE: usize = 6;

/// Inputs, held constant over a communication step.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// Mag-amp net control current, A (actuator 1).
    pub drive_current: f64,
    /// Shaker frequency command, rad/s (actuator 2).
    pub drive_frequency: f64,
    /// External vertical force, N.
    pub force_external: f64,
}

/// Outputs at one instant (names as in the signal contract).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Outputs {
    pub z: f64,
    pub z_front: f64,
    pub z_rear: f64,
    pub z_sensor: f64,
    pub pitch: f64,
    pub force: f64,
    pub force_sin: f64,
    pub force_cos: f64,
    pub drive_speed: f64,
    pub acceleration: f64,
    pub mass: f64,
    pub omega_n: f64,
}

/// The stand's state and its time grid.
///
/// Internal steps lie on the grid `origin + k·internal_step`; a
/// communication step that is a multiple of the internal step keeps the
/// grid, so the result does not depend on how the steps are grouped. A
/// communication step that is not a multiple ends with one shorter step and
/// starts a new grid at its end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stand {
    pub params: StandParams,
    pub state: State,
    origin: f64,
    k: u64,
    /// Internal steps taken since initialization (indexes the noise).
    steps: u64,
}

impl Stand {
    /// The stand at rest at `start_time` (Z = z_start, ψ = pitch_start,
    /// θ = 0, θ' = drive_speed_start, e6 = the voltage that holds it).
    pub fn new(params: StandParams, start_time: f64) -> Self {
        let mut state = State::zeros();
        state[Z] = params.z_start;
        if params.dof == Dof::Two {
            state[PITCH] = params.pitch_start;
        }
        state[SPEED] = params.drive_speed_start;
        if params.actuator == Actuator::PowerTrain {
            state[VOLTAGE] = drive_motor(&params).holding_voltage(params.drive_speed_start);
        }
        Stand {
            params,
            state,
            origin: start_time,
            k: 0,
            steps: 0,
        }
    }

    /// Time of the current state.
    pub fn time(&self) -> f64 {
        self.origin + self.k as f64 * self.params.internal_step
    }

    /// Internal steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Advances by `h` with inputs `u` held: round(h/internal_step) steps
    /// when h is a multiple of it (to 1e-6 of a step), else
    /// floor(h/internal_step) steps and one shorter final step.
    pub fn advance(&mut self, u: &Inputs, h: f64) {
        let dt = self.params.internal_step;
        let ratio = h / dt;
        let n = ratio.round();
        let multiple = (ratio - n).abs() <= 1e-6 && n >= 1.0;
        let full = if multiple {
            n as u64
        } else {
            ratio.floor().max(0.0) as u64
        };
        let t_end = self.time() + h;
        let p = &self.params;
        let at = |t: f64| schedule(p, t);
        let f = |s: &Schedule, x: &[f64; N]| rhs(p, s, x, u).0;
        let mut x: [f64; N] = self.state.into();
        for _ in 0..full {
            let t = self.origin + self.k as f64 * dt;
            x = rk4_step(at, f, t, &x, dt);
            self.k += 1;
            self.steps += 1;
        }
        if !multiple {
            let t = self.origin + self.k as f64 * dt;
            let rest = t_end - t;
            if rest > 0.0 {
                x = rk4_step(at, f, t, &x, rest);
                self.steps += 1;
            }
            self.origin = t_end;
            self.k = 0;
        }
        self.state = x.into();
    }

    /// The outputs at the current state with inputs `u`.
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        let p = &self.params;
        let t = self.time();
        let x = &self.state;
        let (_, aux) = derivatives(p, t, x, u);
        let pitch = if p.dof == Dof::Two { x[PITCH] } else { 0.0 };
        let (mut z_front, mut z_rear, mut z_sensor) = sensors(x[Z], pitch, p.l_front, p.l_rear);
        if p.noise_std > 0.0 {
            // Each sensor its own noise; the summed signal is their sum.
            let (front, rear) = sensor_noise(p.noise_seed, self.steps);
            z_front += p.noise_std * front;
            z_rear += p.noise_std * rear;
            z_sensor = z_front + z_rear;
        }
        let (force_sin, force_cos) = x[THETA].sin_cos();
        Outputs {
            z: x[Z],
            z_front,
            z_rear,
            z_sensor,
            pitch,
            // The measured drive force: generator + external (the probe);
            // the jetavator's force is not measured.
            force: aux.force + u.force_external,
            force_sin,
            force_cos,
            drive_speed: x[SPEED],
            acceleration: aux.z_accel,
            mass: burn(p, t),
            omega_n: omega_n(p, t),
        }
    }
}

/// Quantities computed along with the derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aux {
    /// Force-generator force, N.
    pub force: f64,
    /// Z'', m/s².
    pub z_accel: f64,
}

/// The drive motor described by the parameters.
#[inline]
pub fn drive_motor(p: &StandParams) -> DriveMotor {
    DriveMotor {
        resistance: p.motor_resistance,
        constant: p.motor_constant,
        inertia: p.motor_inertia,
        damping: p.motor_damping,
        unbalance: p.unbalance,
        arm: p.unbalance_arm,
    }
}

/// The time-dependent part of the right-hand side at one instant: the
/// structural coefficients of the burn schedule (A10) and the jetavator
/// force F1(t) of eq (74). RK4 evaluates it once per stage time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    pub coefficients: Coefficients,
    /// Jetavator force, N.
    pub jet: f64,
}

/// The [`Schedule`] at time `t`.
#[inline(always)]
pub fn schedule(p: &StandParams, t: f64) -> Schedule {
    Schedule {
        coefficients: coefficients(p, t),
        jet: jetavator(
            p.jetavator_waveform,
            p.jetavator_amplitude,
            p.jetavator_frequency,
            t,
        ),
    }
}

/// The right-hand side x' = f(t, x, u).
pub fn derivatives(p: &StandParams, t: f64, x: &State, u: &Inputs) -> (State, Aux) {
    let (dx, aux) = rhs(p, &schedule(p, t), &(*x).into(), u);
    (dx.into(), aux)
}

/// The right-hand side x' = f(t, x, u) with the time-dependent part `s` at t.
#[inline(always)]
pub fn rhs(p: &StandParams, s: &Schedule, x: &[f64; N], u: &Inputs) -> ([f64; N], Aux) {
    let c = &s.coefficients;
    let (theta, speed) = (x[THETA], x[SPEED]);
    // sin θ, cos θ once: the force uses sin θ, the motor's load torque both.
    let (force, sin_cos) = match p.actuator {
        Actuator::PowerTrain => {
            let sc = theta.sin_cos();
            (eccentric_weights(p.unbalance, speed, sc.0), sc)
        }
        Actuator::Shaker => (shaker_force(p.shaker_force, theta.sin()), (0.0, 0.0)),
    };
    let jet = s.jet;
    let vertical = force + u.force_external - jet;
    let mut dx = [0.0; N];
    dx[Z] = x[Z_RATE];
    let z_accel = match p.dof {
        Dof::One => one_dof(c, x[Z], x[Z_RATE], vertical),
        Dof::Two => {
            let moment = -(p.l_rear + p.l_jetavator) * jet;
            let (za, pa) = two_dof(
                c,
                x[Z],
                x[Z_RATE],
                x[PITCH],
                x[PITCH_RATE],
                vertical,
                moment,
            );
            dx[PITCH] = x[PITCH_RATE];
            dx[PITCH_RATE] = pa;
            za
        }
    };
    dx[Z_RATE] = z_accel;
    dx[THETA] = speed;
    match p.actuator {
        Actuator::PowerTrain => {
            dx[VOLTAGE] = mag_amp(
                x[VOLTAGE],
                u.drive_current,
                p.magamp_gain,
                p.magamp_time_constant,
            );
            dx[SPEED] =
                drive_motor(p).acceleration_sin_cos(x[VOLTAGE], speed, sin_cos, x[Z], z_accel);
        }
        Actuator::Shaker => {
            dx[SPEED] = shaker_rate(speed, u.drive_frequency, p.shaker_time_constant);
        }
    }
    (dx, Aux { force, z_accel })
}
