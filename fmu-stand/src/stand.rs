//! The assembled stand: structure (eqs 4/29 or 54-55) + force generator
//! (power train eqs 19-20, 70-73 with the mag-amp lag, or the shaker) +
//! disturbances (eq 74, external force) + sensors, stepped by
//! [`crate::integrator`] through a fixed internal grid.
//!
//! The force phase θ is a state, θ' = ω (eq 29 with "sin f(t)t" read as
//! sin ∫ω dt), never ω(t)·t.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::disturbance::jetavator;
use crate::disturbance::Waveform;
use crate::dynamics::{coefficients, one_dof, two_dof, Coefficients};
use crate::integrator::{expm, mat_vec, Mat, Vector};
use crate::mass::{burn, omega_n};
use crate::params::{Actuator, BurnProfile, Dof, StandParams};
use crate::power_train::{eccentric_weights, mag_amp, DriveMotor};
use crate::sensors::{sensor_noise_mean, sensors};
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

/// Sensor noise cell: a new independent pair of values every 0.1 ms, held
/// in between (white noise of 5 kHz bandwidth); cell k covers
/// [start + k·0.1 ms, start + (k+1)·0.1 ms). A sample carries the mean of
/// the held values over the communication interval that ends at it.
pub const NOISE_SAMPLE_TIME: f64 = 1e-4;

/// The last point of the stepping sequence reached, with what was held.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Anchor {
    t: f64,
    state: State,
    inputs: Inputs,
    /// The tunables in use: jetavator waveform, amplitude, frequency.
    jetavator: (Waveform, f64, f64),
}

/// The stand's state and its time grid.
///
/// The stand steps through a fixed sequence of points: the grid
/// `start + k·internal_step` and the breakpoints of the model (ignition,
/// burnout, the burn table's points, the chunk's corners, the mass step,
/// the jetavator's square-wave jumps and triangle corners), so that no
/// step straddles a kink of the right-hand side. A communication point
/// off that sequence is reached by a partial step from the last point of
/// the sequence; if the next communication step holds the same inputs, it
/// continues from that point, so for constant inputs the outputs do not
/// depend on the communication step (but for the sensor noise, a mean over
/// it). When the inputs change off the sequence, the state at the
/// communication point is the new start and the sequence continues from
/// there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stand {
    pub params: StandParams,
    pub state: State,
    start: f64,
    t: f64,
    anchor: Anchor,
    /// Start of the last communication interval (the sensors' integration
    /// interval ends at `t`).
    sampled_from: f64,
    /// Integration steps taken since initialization.
    steps: u64,
    #[serde(skip)]
    cache: Cache,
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
            start: start_time,
            t: start_time,
            sampled_from: start_time,
            anchor: Anchor {
                t: start_time,
                state,
                inputs: Inputs::default(),
                jetavator: (params.jetavator_waveform, 0.0, 0.0),
            },
            steps: 0,
            cache: Cache::default(),
        }
    }

    /// Time of the current state.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Integration steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Advances by `h` with inputs `u` held, through the points of the
    /// stepping sequence up to t + h (a point within 1e-6 of a step of
    /// t + h is t + h).
    pub fn advance(&mut self, u: &Inputs, h: f64) {
        let p = self.params;
        let dt = p.internal_step;
        let tol = 1e-6 * dt;
        let jet = (
            p.jetavator_waveform,
            p.jetavator_amplitude,
            p.jetavator_frequency,
        );
        let t_end = self.t + h;
        self.sampled_from = self.t;
        // Other inputs than the anchor's: the current point starts anew.
        if self.anchor.inputs != *u || self.anchor.jetavator != jet {
            self.anchor = Anchor {
                t: self.t,
                state: self.state,
                inputs: *u,
                jetavator: jet,
            };
        }
        let (mut t, mut x) = (self.anchor.t, self.anchor.state);
        loop {
            // The next grid point after t, then the first breakpoint before it.
            let k = ((t - self.start) / dt + 1e-6).floor() + 1.0;
            let mut next = self.start + k * dt;
            if let Some(b) = next_breakpoint(&p, t + tol, next - tol) {
                next = b;
            }
            if next <= t_end + tol {
                x = step(&p, u, t, &x, next - t, &mut self.cache);
                self.steps += 1;
                t = next;
                self.anchor = Anchor {
                    t,
                    state: x,
                    inputs: *u,
                    jetavator: jet,
                };
                if next >= t_end - tol {
                    break;
                }
            } else {
                x = step(&p, u, t, &x, t_end - t, &mut self.cache);
                self.steps += 1;
                t = t_end;
                break;
            }
        }
        self.t = t;
        self.state = x;
        self.cache.theta = Some((x[THETA], x[THETA].sin_cos()));
    }

    /// The outputs at the current state with inputs `u`.
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        let p = &self.params;
        let t = self.time();
        let x = &self.state;
        let sin_cos = self.cache.sin_cos(x[THETA]);
        let (_, aux) = rhs_with(p, &schedule(p, t), &(*x).into(), u, sin_cos);
        let pitch = if p.dof == Dof::Two { x[PITCH] } else { 0.0 };
        let (mut z_front, mut z_rear, mut z_sensor) = sensors(x[Z], pitch, p.l_front, p.l_rear);
        if p.noise_std > 0.0 {
            // Each sensor its own noise, its mean over the communication
            // interval (the held value at the start); the summed signal is
            // their sum. A cell's RMS is the one whose mean over
            // `noise_reference_step` has the RMS `noise_std`.
            let cell = p.noise_std * (p.noise_reference_step / NOISE_SAMPLE_TIME).sqrt();
            let (front, rear) = sensor_noise_mean(
                p.noise_seed,
                (self.sampled_from - self.start) / NOISE_SAMPLE_TIME,
                (t - self.start) / NOISE_SAMPLE_TIME,
            );
            z_front += cell * front;
            z_rear += cell * rear;
            z_sensor = z_front + z_rear;
        }
        let (force_sin, force_cos) = sin_cos;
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

/// The last transition matrix e^(A_m h/2) and what it was computed from:
/// before ignition and after burnout the coefficients are constant and a
/// full step reuses it. A cache: not part of the state or of equality.
#[derive(Clone, Debug, Default)]
struct Cache {
    key: Option<(Mat, f64)>,
    e: Mat,
    /// θ of the state and its (sin θ, cos θ).
    theta: Option<(f64, (f64, f64))>,
}

impl Cache {
    /// (sin θ, cos θ), from the cache if it holds this θ.
    fn sin_cos(&self, theta: f64) -> (f64, f64) {
        match self.theta {
            Some((t, sc)) if t.to_bits() == theta.to_bits() => sc,
            _ => theta.sin_cos(),
        }
    }
}

/// (sin(θ0 + δ), cos(θ0 + δ)) from `sc0` = (sin θ0, cos θ0): the rotation
/// by δ with sin δ, cos δ from their Taylor series for |δ| ≤ 1/4 (terms
/// to δ¹²: truncation < 1e-18), else `theta` = θ0 + δ directly.
#[inline(always)]
fn rotated(sc0: (f64, f64), delta: f64, theta: f64) -> (f64, f64) {
    if delta.abs() > 0.25 {
        return theta.sin_cos();
    }
    let d2 = delta * delta;
    let sin = delta
        * (1.0
            - d2 / 6.0
                * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0 * (1.0 - d2 / 110.0)))));
    let cos = 1.0
        - d2 / 2.0
            * (1.0
                - d2 / 12.0
                    * (1.0
                        - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0 * (1.0 - d2 / 132.0)))));
    (sc0.0 * cos + sc0.1 * sin, sc0.1 * cos - sc0.0 * sin)
}

impl PartialEq for Cache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The earliest breakpoint of the right-hand side in (lo, hi), if any.
fn next_breakpoint(p: &StandParams, lo: f64, hi: f64) -> Option<f64> {
    if lo >= hi {
        return None;
    }
    let mut best = hi;
    let mut take = |b: f64| {
        if b > lo && b < best {
            best = b;
        }
    };
    take(p.t_ignition);
    take(p.t_ignition + p.t_burn);
    if let BurnProfile::Tabulated(_) = p.burn_profile {
        for i in 1..10 {
            take(p.t_ignition + p.t_burn * i as f64 / 10.0);
        }
    }
    if p.chunk_fraction != 0.0 {
        take(p.chunk_time);
        take(p.chunk_time + p.chunk_duration);
    }
    if p.mass_step != 0.0 {
        take(p.t_mass_step);
    }
    let w = p.jetavator_frequency;
    if w > 0.0 && p.jetavator_amplitude != 0.0 {
        // Square wave: jumps at sin ω1t = 0; triangle: corners at |sin| = 1.
        let offset = match p.jetavator_waveform {
            Waveform::Square => Some(0.0),
            Waveform::Triangle => Some(0.5),
            Waveform::Off | Waveform::Sine => None,
        };
        if let Some(offset) = offset {
            let pi = std::f64::consts::PI;
            let k = (lo * w / pi - offset).floor() + 1.0;
            take((k + offset) * pi / w);
        }
    }
    (best < hi).then_some(best)
}

/// One step of length h from (t, x) with inputs `u`: Lawson's RK4
/// ([`crate::integrator`]) for the structure; the actuator's linear lags
/// in closed form (the mag-amp voltage e6, or the shaker's speed and
/// phase); the power train's θ, θ' (eq 70's load couples them to Z, Z'')
/// by classical RK4 in the same stages.
fn step(p: &StandParams, u: &Inputs, t: f64, x: &State, h: f64, cache: &mut Cache) -> State {
    let half = 0.5 * h;
    let (mut s0, sm, mut s1) = (schedule(p, t), schedule(p, t + half), schedule(p, t + h));
    if p.jetavator_waveform == Waveform::Square {
        // No step straddles a jump: the level is the one at the midpoint
        // (at the ends sin ω1t is 0 up to rounding, its sign arbitrary).
        s0.jet = sm.jet;
        s1.jet = sm.jet;
    }
    if p.mass_step != 0.0 && t < p.t_mass_step && t + h >= p.t_mass_step {
        // A step that ends at the mass step (a breakpoint) sees the mass
        // before it.
        s1.coefficients.mass -= p.mass_step;
    }
    let (a, d) = structure_matrix(p, &sm.coefficients);
    let key = (a, half);
    if cache.key != Some(key) {
        let mut ah = a;
        for row in ah.iter_mut() {
            for v in row.iter_mut() {
                *v *= half;
            }
        }
        cache.e = expm(&ah, &d);
        cache.key = Some(key);
    }
    let e = &cache.e;
    let x0: [f64; N] = (*x).into();
    // The actuator's closed-form lags at 0, h/2, h.
    let exact = |s: f64, xs: &mut [f64; N]| match p.actuator {
        Actuator::PowerTrain => {
            let target = p.magamp_gain * u.drive_current;
            xs[VOLTAGE] = target + (x0[VOLTAGE] - target) * (-s / p.magamp_time_constant).exp();
        }
        Actuator::Shaker => {
            let tau = p.shaker_time_constant;
            let (w0, wc) = (x0[SPEED], u.drive_frequency);
            let decay = (-s / tau).exp_m1();
            xs[SPEED] = wc + (w0 - wc) * (1.0 + decay);
            xs[THETA] = x0[THETA] + wc * s - (w0 - wc) * tau * decay;
        }
    };
    let power_train = p.actuator == Actuator::PowerTrain;
    let y = |xs: &[f64; N]| [xs[Z], xs[Z_RATE], xs[PITCH], xs[PITCH_RATE]];
    // The remainder of the structure's right-hand side after A_m y.
    let remainder = |f: &[f64; N], ys: &Vector| {
        let ay = mat_vec(&a, ys);
        [
            f[Z] - ay[0],
            f[Z_RATE] - ay[1],
            f[PITCH] - ay[2],
            f[PITCH_RATE] - ay[3],
        ]
    };
    let axpy = |v: &Vector, c: f64, w: &Vector| {
        [
            v[0] + c * w[0],
            v[1] + c * w[1],
            v[2] + c * w[2],
            v[3] + c * w[3],
        ]
    };
    let assemble = |ys: &Vector, base: &[f64; N]| {
        let mut xs = *base;
        xs[Z] = ys[0];
        xs[Z_RATE] = ys[1];
        xs[PITCH] = ys[2];
        xs[PITCH_RATE] = ys[3];
        xs
    };
    let y0 = y(&x0);
    let sc0 = cache.sin_cos(x0[THETA]);
    let stage_sc = |xs: &[f64; N]| rotated(sc0, xs[THETA] - x0[THETA], xs[THETA]);
    let f1 = rhs_with(p, &s0, &x0, u, sc0).0;
    let n1 = remainder(&f1, &y0);
    let ey0 = mat_vec(e, &y0);

    let y2 = mat_vec(e, &axpy(&y0, half, &n1));
    let mut x2 = assemble(&y2, &x0);
    exact(half, &mut x2);
    if power_train {
        x2[THETA] = x0[THETA] + half * f1[THETA];
        x2[SPEED] = x0[SPEED] + half * f1[SPEED];
    }
    let f2 = rhs_with(p, &sm, &x2, u, stage_sc(&x2)).0;
    let n2 = remainder(&f2, &y2);

    let y3 = axpy(&ey0, half, &n2);
    let mut x3 = assemble(&y3, &x2);
    if power_train {
        x3[THETA] = x0[THETA] + half * f2[THETA];
        x3[SPEED] = x0[SPEED] + half * f2[SPEED];
    }
    let f3 = rhs_with(p, &sm, &x3, u, stage_sc(&x3)).0;
    let n3 = remainder(&f3, &y3);

    let y4 = mat_vec(e, &axpy(&ey0, h, &n3));
    let mut x4 = assemble(&y4, &x0);
    exact(h, &mut x4);
    if power_train {
        x4[THETA] = x0[THETA] + h * f3[THETA];
        x4[SPEED] = x0[SPEED] + h * f3[SPEED];
    }
    let f4 = rhs_with(p, &s1, &x4, u, stage_sc(&x4)).0;
    let n4 = remainder(&f4, &y4);

    let inner = mat_vec(e, &axpy(&y0, h / 6.0, &n1));
    let mid = [
        inner[0] + h / 3.0 * (n2[0] + n3[0]),
        inner[1] + h / 3.0 * (n2[1] + n3[1]),
        inner[2] + h / 3.0 * (n2[2] + n3[2]),
        inner[3] + h / 3.0 * (n2[3] + n3[3]),
    ];
    let y1 = axpy(&mat_vec(e, &mid), h / 6.0, &n4);
    let mut x1 = assemble(&y1, &x4);
    if power_train {
        let rk = |i: usize| x0[i] + h / 6.0 * (f1[i] + 2.0 * (f2[i] + f3[i]) + f4[i]);
        x1[THETA] = rk(THETA);
        x1[SPEED] = rk(SPEED);
    }
    x1.into()
}

/// The structure's linear part y' = A y (+ force terms) for the
/// coefficients `c`, y = [Z, Z', ψ, ψ'] (eqs 4/29 and 54-55; 1-DOF: the
/// pitch rows are zero), and the scaling [1, ωz, 1, ωψ] that balances it.
fn structure_matrix(p: &StandParams, c: &Coefficients) -> (Mat, Vector) {
    let mut a = [[0.0; 4]; 4];
    a[0][1] = 1.0;
    a[1][0] = -c.k / c.mass;
    a[1][1] = -c.c / c.mass;
    let wz = (c.k / c.mass).sqrt();
    let mut d = [1.0, wz, 1.0, 1.0];
    if p.dof == Dof::Two {
        a[1][2] = -c.k_coupling / c.mass;
        a[1][3] = -c.c_coupling / c.mass;
        a[2][3] = 1.0;
        a[3][0] = -c.k_coupling / c.inertia;
        a[3][1] = -c.c_coupling / c.inertia;
        a[3][2] = -c.k_pitch / c.inertia;
        a[3][3] = -c.c_pitch / c.inertia;
        d[3] = (c.k_pitch / c.inertia).sqrt();
    }
    (a, d)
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
/// force F1(t) of eq (74). A step evaluates it at t, t + h/2 and t + h.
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
    rhs_with(p, s, x, u, x[THETA].sin_cos())
}

/// [`rhs`] with (sin θ, cos θ) of x[THETA] given.
#[inline(always)]
fn rhs_with(
    p: &StandParams,
    s: &Schedule,
    x: &[f64; N],
    u: &Inputs,
    sin_cos: (f64, f64),
) -> ([f64; N], Aux) {
    let c = &s.coefficients;
    let speed = x[SPEED];
    // The force uses sin θ, the motor's load torque both.
    let force = match p.actuator {
        Actuator::PowerTrain => eccentric_weights(p.unbalance, speed, sin_cos.0),
        Actuator::Shaker => shaker_force(p.shaker_force, sin_cos.0),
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
