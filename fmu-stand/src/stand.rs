//! The assembled stand: structure (eqs 4/29 or 54-55) + force generator
//! (power train eqs 19-20, 70-73 with the mag-amp lag, or the shaker) +
//! disturbances (eq 74, external force) + sensors, stepped by
//! [`crate::integrator`] through a fixed internal grid.
//!
//! The force phase θ is a state, θ' = ω (eq 29 with "sin f(t)t" read as
//! sin ∫ω dt), never ω(t)·t.

use std::sync::Arc;

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::disturbance::jetavator;
use crate::disturbance::Waveform;
use crate::dynamics::{coefficients_at, one_dof, two_dof, Coefficients};
use crate::integrator::{expm, mat_vec, Interpolant, Mat, Vector, INTERPOLATION_TOLERANCE};
use crate::mass::{burn_at, burned_fraction};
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
    /// (sin θ, cos θ) of the state's θ.
    sin_cos: (f64, f64),
}

/// Grid points at which (sin θ, cos θ) is computed afresh; in between, a
/// step rotates it by its increment of θ (rounding ~1e-16 per step, so
/// under 1e-14 over the 1024 steps from one fresh value to the next).
const FRESH_SIN_COS: u64 = 1024;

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
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Stand {
    params: StandParams,
    pub state: State,
    /// θ of the state as last stepped, with its (sin θ, cos θ).
    theta: (f64, (f64, f64)),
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

impl Clone for Stand {
    fn clone(&self) -> Self {
        Stand {
            cache: self.cache.clone(),
            ..*self
        }
    }

    /// Copies into `self` in place (fmi2GetFMUstate into a reused state,
    /// fmi2SetFMUstate): no temporary, the interpolant not re-counted.
    fn clone_from(&mut self, source: &Self) {
        self.params = source.params;
        self.state = source.state;
        self.theta = source.theta;
        self.start = source.start;
        self.t = source.t;
        self.anchor = source.anchor;
        self.sampled_from = source.sampled_from;
        self.steps = source.steps;
        self.cache.clone_from(&source.cache);
    }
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
        let sin_cos = state[THETA].sin_cos();
        Stand {
            params,
            state,
            theta: (state[THETA], sin_cos),
            start: start_time,
            t: start_time,
            sampled_from: start_time,
            anchor: Anchor {
                t: start_time,
                state,
                inputs: Inputs::default(),
                jetavator: (params.jetavator_waveform, 0.0, 0.0),
                sin_cos,
            },
            steps: 0,
            cache: Cache::default(),
        }
    }

    /// The parameters: fixed by [`Stand::new`] but for the tunables (the
    /// cached transitions and coefficients belong to them).
    pub fn params(&self) -> &StandParams {
        &self.params
    }

    /// Sets the tunable parameters: the jetavator's waveform, amplitude and
    /// frequency, and the sensor noise's standard deviation.
    pub fn set_tunables(
        &mut self,
        waveform: Waveform,
        amplitude: f64,
        frequency: f64,
        noise_std: f64,
    ) {
        let p = &mut self.params;
        p.jetavator_waveform = waveform;
        p.jetavator_amplitude = amplitude;
        p.jetavator_frequency = frequency;
        p.noise_std = noise_std;
    }

    /// (sin θ, cos θ) of the state's θ: the stepped one, or computed if the
    /// state was set otherwise.
    fn sin_cos(&self) -> (f64, f64) {
        let theta = self.state[THETA];
        if self.theta.0.to_bits() == theta.to_bits() {
            self.theta.1
        } else {
            theta.sin_cos()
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
    /// t + h is t + h), and returns the outputs there ([`Stand::outputs`]).
    pub fn advance_outputs(&mut self, u: &Inputs, h: f64) -> Outputs {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, the one feature the function enables.
            return unsafe { self.advance_outputs_avx2(u, h) };
        }
        self.advance_outputs_generic(u, h)
    }

    /// [`Stand::advance_outputs`] for any target (its own function, so that
    /// the dispatch saves no registers).
    #[inline(never)]
    fn advance_outputs_generic(&mut self, u: &Inputs, h: f64) -> Outputs {
        self.advance_with(u, h);
        self.outputs(u)
    }

    /// [`Stand::advance_outputs`] compiled for AVX2: the same operations on
    /// the same operands (IEEE arithmetic, no contraction into fused
    /// multiply-adds), so the same bits, with the matrix work and the sensor
    /// noise's hashing four lanes at a time and fewer moves between
    /// registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_outputs_avx2(&mut self, u: &Inputs, h: f64) -> Outputs {
        // SAFETY: this function has AVX2 (a safe call from Rust 1.86 on).
        #[allow(unused_unsafe)]
        unsafe {
            self.advance_avx2(u, h)
        };
        self.outputs(u)
    }

    /// The stepping of [`Stand::advance_outputs_avx2`], a function of its
    /// own: inlined, its register allocation gives a `vmovq` encoding
    /// (66 0F D6 between registers) that valgrind 3.19 cannot decode.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    fn advance_avx2(&mut self, u: &Inputs, h: f64) {
        self.advance_with(u, h)
    }

    /// The stepping of [`Stand::advance_outputs`].
    #[inline(always)]
    fn advance_with(&mut self, u: &Inputs, h: f64) {
        let p = &self.params;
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
        let (mut t, mut x, mut sc) = if self.anchor.inputs != *u || self.anchor.jetavator != jet {
            (self.t, self.state, self.sin_cos())
        } else {
            (self.anchor.t, self.anchor.state, self.anchor.sin_cos)
        };
        // The anchor is the last point of the sequence reached, written
        // once: before a partial step, or at the end.
        let anchor = |t: f64, state: State, sin_cos: (f64, f64)| Anchor {
            t,
            state,
            inputs: *u,
            jetavator: jet,
            sin_cos,
        };
        loop {
            // The next grid point after t (t ≥ start: the cast is floor;
            // i64: one instruction), then the first breakpoint before it.
            let k = ((t - self.start) / dt + 1e-6) as i64 as u64 + 1;
            let mut next = self.start + k as f64 * dt;
            // (sin θ, cos θ) afresh at breakpoints and every 1024th grid point.
            let mut fresh = k.is_multiple_of(FRESH_SIN_COS);
            if let Some(b) = next_breakpoint(p, t + tol, next - tol) {
                next = b;
                fresh = true;
            }
            if next <= t_end + tol {
                (x, sc) = step(p, u, (t, &x, sc), next, fresh, &mut self.cache);
                self.steps += 1;
                t = next;
                if next >= t_end - tol {
                    self.anchor = anchor(t, x, sc);
                    break;
                }
            } else {
                self.anchor = anchor(t, x, sc);
                (x, sc) = step(p, u, (t, &x, sc), t_end, false, &mut self.cache);
                self.steps += 1;
                t = t_end;
                break;
            }
        }
        self.t = t;
        self.state = x;
        self.theta = (x[THETA], sc);
    }

    /// The outputs at the current state with inputs `u`.
    #[inline(always)]
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        let p = &self.params;
        let t = self.time();
        let x = &self.state;
        let sin_cos = self.sin_cos();
        let force = match p.actuator {
            Actuator::PowerTrain => eccentric_weights(p.unbalance, x[SPEED], sin_cos.0),
            Actuator::Shaker => shaker_force(p.shaker_force, sin_cos.0),
        };
        let y = [x[Z], x[Z_RATE], x[PITCH], x[PITCH_RATE]];
        let vertical = vertical_force(force, u, jet_at(p, t));
        // M(t) and Z'' from the last step's end, if this is it.
        let (mass, z_accel) = match &self.cache.end {
            Some((te, _, c, rows)) if te.to_bits() == t.to_bits() => {
                (c.mass, rows.z_accel(&y, vertical))
            }
            _ => {
                let s = schedule(p, t);
                let rows = force_rows(p, &s.coefficients);
                (s.coefficients.mass, rows.z_accel(&y, vertical))
            }
        };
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
            force: force + u.force_external,
            force_sin,
            force_cos,
            drive_speed: x[SPEED],
            acceleration: z_accel,
            // M(t) and sqrt(K/M(t)) of the schedule (mass::burn, omega_n).
            mass,
            omega_n: (p.k / mass).sqrt(),
        }
    }
}

/// What the transitions E = e^(A_m h/2) are computed from and what was
/// computed: the last exact one with its key (burned-mass fraction b,
/// mass step applied, h/2), which a step with the same coefficients (before
/// ignition, after burnout) reuses; and the interpolant of E(b) for the
/// internal step over the burn. A cache: not part of the state or of
/// equality; cloned with the model (the FMU state), the interpolant shared.
#[derive(Debug, Default)]
struct Cache {
    key: Option<(f64, bool, f64)>,
    e: Mat,
    table: Option<Arc<Table>>,
    /// The actuator lag's time constant and internal step, with
    /// e^(−h/τ) − 1 for h = internal_step/2 and internal_step.
    lag: Option<(f64, f64, (f64, f64))>,
    /// The end of the last step: its time, burned-mass fraction,
    /// coefficients and force rows (the next step's start, the outputs'
    /// instant).
    end: Option<(f64, f64, Coefficients, ForceRows)>,
}

impl Clone for Cache {
    fn clone(&self) -> Self {
        Cache {
            table: self.table.clone(),
            ..*self
        }
    }

    /// In place; the shared interpolant's count is left alone when both
    /// already hold the same one (the usual case: a state saved every step).
    fn clone_from(&mut self, source: &Self) {
        self.key = source.key;
        self.e = source.e;
        self.lag = source.lag;
        self.end = source.end;
        let same = match (&self.table, &source.table) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        if !same {
            self.table.clone_from(&source.table);
        }
    }
}

/// E(b) = e^(A(b)·τ) over an interval of b, for one half step τ and one
/// side of the mass step; `interpolant` is None where no interval down to
/// the finest level met [`INTERPOLATION_TOLERANCE`] (then each step takes
/// the exact exponential).
#[derive(Debug)]
struct Table {
    tau: f64,
    stepped: bool,
    lo: f64,
    hi: f64,
    interpolant: Option<Interpolant>,
}

/// Interval levels: [j/2^l, (j+1)/2^l] of b for l = 5 (32 intervals over
/// the burn) and finer, until the interpolant meets the tolerance.
const LEVELS: std::ops::RangeInclusive<u32> = 5..=12;

impl Cache {
    /// E = e^(A(b)·τ) for the mass step applied or not: the exact one if
    /// the key is the last one's; else, with `interpolate`, the
    /// interpolant's (built on first use of its interval); else computed.
    #[inline(always)]
    fn transition(
        &mut self,
        p: &StandParams,
        b: f64,
        stepped: bool,
        tau: f64,
        interpolate: bool,
    ) -> Mat {
        let key = Some((b, stepped, tau));
        if self.key == key {
            return self.e;
        }
        if interpolate {
            let fits = |t: &Table| t.tau == tau && t.stepped == stepped && b >= t.lo && b <= t.hi;
            if !self.table.as_deref().is_some_and(fits) {
                self.table = Some(Arc::new(build_table(p, b, stepped, tau)));
            }
            if let Some(ip) = self.table.as_deref().and_then(|t| t.interpolant.as_ref()) {
                return ip.eval(b);
            }
        }
        let (a, d) = structure_matrix(p, &structure_at(p, b, stepped));
        self.e = expm(&scaled(&a, tau), &d);
        self.key = key;
        self.e
    }
}

/// The coefficients at burned-mass fraction `b`, the mass step applied or not.
fn structure_at(p: &StandParams, b: f64, stepped: bool) -> Coefficients {
    let mass = p.mass_live + (p.mass_burnout - p.mass_live) * b;
    let mass = if stepped { mass + p.mass_step } else { mass };
    coefficients_at(p, b, mass)
}

/// a·τ.
fn scaled(a: &Mat, tau: f64) -> Mat {
    a.map(|row| row.map(|v| v * tau))
}

/// The interpolant of E(b) on the coarsest interval around `b` on which it
/// meets the tolerance.
fn build_table(p: &StandParams, b: f64, stepped: bool, tau: f64) -> Table {
    let exact = |b: f64| {
        let (a, d) = structure_matrix(p, &structure_at(p, b, stepped));
        expm(&scaled(&a, tau), &d)
    };
    let scale = |b: f64| structure_matrix(p, &structure_at(p, b, stepped)).1;
    let (mut lo, mut hi) = (b, b);
    for level in LEVELS {
        let n = f64::from(1u32 << level);
        let j = (b * n).floor().min(n - 1.0);
        (lo, hi) = (j / n, (j + 1.0) / n);
        let (ip, err) = Interpolant::build(lo, hi, exact, scale);
        if err <= INTERPOLATION_TOLERANCE {
            return Table {
                tau,
                stepped,
                lo,
                hi,
                interpolant: Some(ip),
            };
        }
    }
    Table {
        tau,
        stepped,
        lo,
        hi,
        interpolant: None,
    }
}

impl Cache {
    /// e^(−s/τ) − 1 at s = h/2 and h for the actuator's lag τ (mag-amp or
    /// shaker). A full internal step (h = internal_step + δ, δ a rounding
    /// of the grid's times, |δ/τ| < 1e-8) corrects the cached values of
    /// internal_step: e^(−(dt+δ)/τ) − 1 = D + (1 + D)(e^(−δ/τ) − 1) with
    /// the last factor to second order (the third, < 1e-24, is below
    /// rounding).
    #[inline(always)]
    fn lag_decays(&mut self, p: &StandParams, h: f64) -> (f64, f64) {
        let tau = match p.actuator {
            Actuator::PowerTrain => p.magamp_time_constant,
            Actuator::Shaker => p.shaker_time_constant,
        };
        let dt = p.internal_step;
        if (h - dt).abs() > 1e-9 * dt {
            return ((-0.5 * h / tau).exp_m1(), (-h / tau).exp_m1());
        }
        let (d_half, d_full) = match self.lag {
            Some((tc, step, d)) if tc == tau && step == dt => d,
            _ => {
                let d = ((-0.5 * dt / tau).exp_m1(), (-dt / tau).exp_m1());
                self.lag = Some((tau, dt, d));
                d
            }
        };
        let correct = |d: f64, delta: f64| {
            let x = -delta / tau;
            d + (1.0 + d) * (x + 0.5 * x * x)
        };
        let delta = h - dt;
        (correct(d_half, 0.5 * delta), correct(d_full, delta))
    }

    /// The [`Schedule`] at `t` and its [`ForceRows`], from the cache if
    /// they are those of the last step's end.
    #[inline(always)]
    fn start(&self, p: &StandParams, t: f64) -> (Schedule, ForceRows) {
        match self.end {
            Some((te, burned, coefficients, rows)) if te.to_bits() == t.to_bits() => (
                Schedule {
                    burned,
                    coefficients,
                    jet: jet_at(p, t),
                },
                rows,
            ),
            _ => {
                let s = schedule(p, t);
                (s, force_rows(p, &s.coefficients))
            }
        }
    }
}

/// (sin(θ0 + δ), cos(θ0 + δ)) from `sc0` = (sin θ0, cos θ0): the rotation
/// by δ with sin δ, cos δ from their Taylor series for |δ| ≤ 1/8 (to δ⁹
/// and δ¹⁰: truncation below 3e-17 relative), else `theta` = θ0 + δ
/// directly.
#[inline(always)]
fn rotated(sc0: (f64, f64), delta: f64, theta: f64) -> (f64, f64) {
    if delta.abs() > 0.125 {
        return theta.sin_cos();
    }
    // 1/k! for k = 2 … 10.
    const F: [f64; 9] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
    ];
    let d2 = delta * delta;
    let sin = delta * (1.0 - d2 * (F[1] - d2 * (F[3] - d2 * (F[5] - d2 * F[7]))));
    let cos = 1.0 - d2 * (F[0] - d2 * (F[2] - d2 * (F[4] - d2 * (F[6] - d2 * F[8]))));
    (sc0.0 * cos + sc0.1 * sin, sc0.1 * cos - sc0.0 * sin)
}

impl PartialEq for Cache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The earliest breakpoint of the right-hand side in (lo, hi), if any.
#[inline(always)]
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
///
/// The remainder that RK4 integrates is what A_m leaves of the rows of
/// Z'' and ψ'' (the rows of Z' and ψ' are A's own): the force and the
/// moment scaled by 1/M and 1/J at the stage's time, plus the drift
/// (A(s) − A_m)·y, which is zero at the midpoint. With the shaker, whose
/// phase is known in closed form, the two midpoint stages are therefore
/// the same and independent of y.
///
/// The step starts at (t, x) with (sin θ, cos θ) of x's θ and ends at t1;
/// it returns the state there with its (sin θ, cos θ), computed afresh
/// if `fresh`, else rotated from the start's.
///
/// One instance per actuator (`SHAKER`), each compiled for its own stages.
#[inline(always)]
fn step_with<const SHAKER: bool>(
    p: &StandParams,
    u: &Inputs,
    (t, x, sc0): (f64, &State, (f64, f64)),
    t1: f64,
    fresh: bool,
    cache: &mut Cache,
) -> (State, (f64, f64)) {
    let h = t1 - t;
    let half = 0.5 * h;
    let ((mut s0, r0), sm, mut s1) = (cache.start(p, t), schedule(p, t + half), schedule(p, t1));
    let mut r1 = force_rows(p, &s1.coefficients);
    cache.end = Some((t1, s1.burned, s1.coefficients, r1));
    if p.jetavator_waveform == Waveform::Square {
        // No step straddles a jump: the level is the one at the midpoint
        // (at the ends sin ω1t is 0 up to rounding, its sign arbitrary).
        s0.jet = sm.jet;
        s1.jet = sm.jet;
    }
    if p.mass_step != 0.0 && t < p.t_mass_step && t1 >= p.t_mass_step {
        // A step that ends at the mass step (a breakpoint) sees the mass
        // before it.
        s1.coefficients.mass -= p.mass_step;
        r1 = force_rows(p, &s1.coefficients);
    }
    // A full internal step (to rounding of the grid's times) during the
    // burn takes E from the interpolant of E(b) for h = internal_step.
    let dt = p.internal_step;
    let stepped = p.mass_step != 0.0 && t + half >= p.t_mass_step;
    let full = (h - dt).abs() <= 1e-9 * dt;
    let e = &if full {
        cache.transition(
            p,
            sm.burned,
            stepped,
            0.5 * dt,
            sm.burned > 0.0 && sm.burned < 1.0,
        )
    } else {
        cache.transition(p, sm.burned, stepped, half, false)
    };
    let rm = force_rows(p, &sm.coefficients);
    let (d0, d1) = (r0.drift(&rm), r1.drift(&rm));
    let arm = -(p.l_rear + p.l_jetavator);
    // The remainder at a stage with jetavator force `jet` and generator
    // force `force` ([`remainder`]).
    let remainder = |d: &ForceRows, drift: bool, jet: f64, ys: &Vector, force: f64| {
        remainder(d, drift, vertical_force(force, u, jet), arm * jet, ys)
    };
    let x0: [f64; N] = (*x).into();
    let y0 = [x0[Z], x0[Z_RATE], x0[PITCH], x0[PITCH_RATE]];
    let (lag_half, lag_full) = cache.lag_decays(p, h);
    // E·y0 and E·n1 (n has entries in the force rows only): E(y0 + c·n1)
    // is their combination.
    let ey0 = mat_vec(e, &y0);
    let mut x1 = x0;
    // The remainders, and (sin θ, cos θ) at the end where a stage has it.
    let actuator = if SHAKER {
        Actuator::Shaker
    } else {
        Actuator::PowerTrain
    };
    let (en1, n2, n3, n4, sc_end) = match actuator {
        Actuator::PowerTrain => {
            let motor = drive_motor(p);
            let target = p.magamp_gain * u.drive_current;
            let voltage = |decay: f64| target + (x0[VOLTAGE] - target) * (1.0 + decay);
            let (e_half, e_full) = (voltage(lag_half), voltage(lag_full));
            let stages = PowerTrainStages {
                p,
                u,
                motor,
                arm,
                theta0: x0[THETA],
                sc0,
            };
            let (th0, w0) = (x0[THETA], x0[SPEED]);
            let force0 = eccentric_weights(p.unbalance, w0, sc0.0);
            let z_accel0 = r0.z_accel(&y0, vertical_force(force0, u, s0.jet));
            let a1 = motor.acceleration_sin_cos(x0[VOLTAGE], w0, sc0, y0[0], z_accel0);
            let n1 = remainder(&d0, true, s0.jet, &y0, force0);

            let en1 = force_columns(e, &n1);
            let y2 = axpy(&ey0, half, &en1);
            let w2 = w0 + half * a1;
            let (n2, a2) = stages.stage(&rm, sm.jet, &y2, th0 + half * w0, w2, e_half);

            let y3 = axpy(&ey0, half, &n2);
            let w3 = w0 + half * a2;
            let (n3, a3) = stages.stage(&rm, sm.jet, &y3, th0 + half * w2, w3, e_half);

            let y4 = mat_vec(e, &axpy(&ey0, h, &n3));
            let w4 = w0 + h * a3;
            let (mut n4, a4) = stages.stage(&r1, s1.jet, &y4, th0 + h * w3, w4, e_full);
            n4[1] += dot(&d1.z, &y4);
            n4[3] += dot(&d1.pitch, &y4);

            x1[THETA] = th0 + h / 6.0 * (w0 + 2.0 * (w2 + w3) + w4);
            x1[SPEED] = w0 + h / 6.0 * (a1 + 2.0 * (a2 + a3) + a4);
            x1[VOLTAGE] = e_full;
            (en1, n2, n3, n4, None)
        }
        Actuator::Shaker => {
            let tau = p.shaker_time_constant;
            let (w0, wc) = (x0[SPEED], u.drive_frequency);
            let phase = |decay: f64, s: f64| x0[THETA] + wc * s - (w0 - wc) * tau * decay;
            let force = |theta: f64| {
                let sc = rotated(sc0, theta - x0[THETA], theta);
                shaker_force(p.shaker_force, sc.0)
            };
            let n1 = remainder(&d0, true, s0.jet, &y0, shaker_force(p.shaker_force, sc0.0));
            // Both midpoint stages: the phase at h/2, no drift.
            let n2 = remainder(&rm, false, sm.jet, &y0, force(phase(lag_half, half)));
            let y4 = mat_vec(e, &axpy(&ey0, h, &n2));
            // The last stage's phase is the end's.
            let theta1 = phase(lag_full, h);
            let sc1 = rotated(sc0, theta1 - x0[THETA], theta1);
            let n4 = remainder(&d1, true, s1.jet, &y4, shaker_force(p.shaker_force, sc1.0));
            x1[THETA] = theta1;
            x1[SPEED] = wc + (w0 - wc) * (1.0 + lag_full);
            (force_columns(e, &n1), n2, n2, n4, Some(sc1))
        }
    };
    // y1 = E(E(y0 + h/6·n1) + h/3·(n2 + n3)) + h/6·n4.
    let inner = axpy(&ey0, h / 6.0, &en1);
    let mid = [
        inner[0],
        inner[1] + h / 3.0 * (n2[1] + n3[1]),
        inner[2],
        inner[3] + h / 3.0 * (n2[3] + n3[3]),
    ];
    let y1 = axpy(&mat_vec(e, &mid), h / 6.0, &n4);
    x1[Z] = y1[0];
    x1[Z_RATE] = y1[1];
    x1[PITCH] = y1[2];
    x1[PITCH_RATE] = y1[3];
    let sc1 = if fresh {
        x1[THETA].sin_cos()
    } else {
        sc_end.unwrap_or_else(|| rotated(sc0, x1[THETA] - x0[THETA], x1[THETA]))
    };
    (x1.into(), sc1)
}

/// What the power train's stages of one step share: the parameters, the
/// inputs, the motor, the jetavator's pitching arm, and θ at the step's
/// start with its (sin θ, cos θ).
struct PowerTrainStages<'a> {
    p: &'a StandParams,
    u: &'a Inputs,
    motor: DriveMotor,
    arm: f64,
    theta0: f64,
    sc0: (f64, f64),
}

impl PowerTrainStages<'_> {
    /// One stage with the rows `r` at phase θ = `theta`, speed `w` and
    /// armature voltage `e6`: the remainder without the drift term, and θ''.
    #[inline(always)]
    fn stage(
        &self,
        r: &ForceRows,
        jet: f64,
        ys: &Vector,
        theta: f64,
        w: f64,
        e6: f64,
    ) -> (Vector, f64) {
        let sc = rotated(self.sc0, theta - self.theta0, theta);
        let force = eccentric_weights(self.p.unbalance, w, sc.0);
        let vertical = vertical_force(force, self.u, jet);
        let z_accel = r.z_accel(ys, vertical);
        let accel = self.motor.acceleration_sin_cos(e6, w, sc, ys[0], z_accel);
        (remainder(r, false, vertical, self.arm * jet, ys), accel)
    }
}

/// [`step_with`] for the stand's actuator.
#[inline(always)]
fn step(
    p: &StandParams,
    u: &Inputs,
    start: (f64, &State, (f64, f64)),
    t1: f64,
    fresh: bool,
    cache: &mut Cache,
) -> (State, (f64, f64)) {
    match p.actuator {
        Actuator::PowerTrain => step_with::<false>(p, u, start, t1, fresh, cache),
        Actuator::Shaker => step_with::<true>(p, u, start, t1, fresh, cache),
    }
}

/// The remainder b(s) + (A(s) − A_m)·y of a stage in the rows of Z'' and
/// ψ'' for the vertical force and the pitching moment, with the drift rows
/// `d` (and the stage's 1/M, 1/J); at the midpoint (`drift` false)
/// A(s) = A_m and `d` gives the gains only.
#[inline(always)]
fn remainder(d: &ForceRows, drift: bool, vertical: f64, moment: f64, ys: &Vector) -> Vector {
    let (dz, dpitch) = if drift {
        (dot(&d.z, ys), dot(&d.pitch, ys))
    } else {
        (0.0, 0.0)
    };
    [
        0.0,
        dz + vertical * d.inv_mass,
        0.0,
        dpitch + moment * d.inv_inertia,
    ]
}

/// E·n for n with entries in the force rows (1 and 3) only.
#[inline(always)]
fn force_columns(e: &Mat, n: &Vector) -> Vector {
    std::array::from_fn(|i| e[i][1] * n[1] + e[i][3] * n[3])
}

/// v + c·w.
#[inline(always)]
fn axpy(v: &Vector, c: f64, w: &Vector) -> Vector {
    [
        v[0] + c * w[0],
        v[1] + c * w[1],
        v[2] + c * w[2],
        v[3] + c * w[3],
    ]
}

/// a·b.
#[inline(always)]
fn dot(a: &Vector, b: &Vector) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// The rows of A that carry the forces (Z'' and ψ'', rows 1 and 3; the
/// others are [0, 1, 0, 0] and [0, 0, 0, 1]) at one instant, and 1/M, 1/J,
/// which scale the force and the moment into them (1-DOF: the pitch row
/// and 1/J zero).
#[derive(Clone, Copy, Debug)]
struct ForceRows {
    z: Vector,
    pitch: Vector,
    inv_mass: f64,
    inv_inertia: f64,
}

impl ForceRows {
    /// Z'' at `y` under the total vertical force `vertical`.
    #[inline(always)]
    fn z_accel(&self, y: &Vector, vertical: f64) -> f64 {
        dot(&self.z, y) + vertical * self.inv_mass
    }

    /// These rows minus `m`'s, with these gains: the drift rows A(s) − A_m.
    #[inline(always)]
    fn drift(&self, m: &ForceRows) -> ForceRows {
        let sub = |a: &Vector, b: &Vector| [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]];
        ForceRows {
            z: sub(&self.z, &m.z),
            pitch: sub(&self.pitch, &m.pitch),
            ..*self
        }
    }
}

/// The total vertical force on the structure: the generator's `force`
/// plus the external force, less the jetavator's `jet` (eq 74).
#[inline(always)]
fn vertical_force(force: f64, u: &Inputs, jet: f64) -> f64 {
    force + u.force_external - jet
}

/// The [`ForceRows`] of the coefficients `c`.
#[inline(always)]
fn force_rows(p: &StandParams, c: &Coefficients) -> ForceRows {
    let inv_mass = 1.0 / c.mass;
    match p.dof {
        Dof::One => ForceRows {
            z: [-c.k * inv_mass, -c.c * inv_mass, 0.0, 0.0],
            pitch: [0.0; 4],
            inv_mass,
            inv_inertia: 0.0,
        },
        Dof::Two => {
            let inv_inertia = 1.0 / c.inertia;
            ForceRows {
                z: [
                    -c.k * inv_mass,
                    -c.c * inv_mass,
                    -c.k_coupling * inv_mass,
                    -c.c_coupling * inv_mass,
                ],
                pitch: [
                    -c.k_coupling * inv_inertia,
                    -c.c_coupling * inv_inertia,
                    -c.k_pitch * inv_inertia,
                    -c.c_pitch * inv_inertia,
                ],
                inv_mass,
                inv_inertia,
            }
        }
    }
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
    /// Burned-mass fraction b(t).
    pub burned: f64,
    pub coefficients: Coefficients,
    /// Jetavator force, N.
    pub jet: f64,
}

/// The [`Schedule`] at time `t`.
#[inline(always)]
pub fn schedule(p: &StandParams, t: f64) -> Schedule {
    let burned = burned_fraction(p, t);
    Schedule {
        burned,
        coefficients: coefficients_at(p, burned, burn_at(p, t, burned)),
        jet: jet_at(p, t),
    }
}

/// The jetavator force F1(t) of eq (74), N (none when it is off).
#[inline(always)]
fn jet_at(p: &StandParams, t: f64) -> f64 {
    if p.jetavator_waveform == Waveform::Off {
        return 0.0;
    }
    jetavator(
        p.jetavator_waveform,
        p.jetavator_amplitude,
        p.jetavator_frequency,
        t,
    )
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
    let vertical = vertical_force(force, u, jet);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The stand compiled for AVX2 and for any target step to the same
    /// bits: three stands (2-DOF shaker with noise, a mass step and the
    /// square jetavator; 1-DOF power train, a tabulated burn and a chunk;
    /// 2-DOF power train with the triangle jetavator), through a burn, at
    /// communication steps from 0.3 to 2.5 internal steps, the inputs
    /// changed every step.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_build_gives_the_generic_bits() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            println!("no AVX2 on this CPU: one build only");
            return;
        }
        let mut shaker = StandParams::DEFAULT;
        shaker.dof = Dof::Two;
        shaker.noise_std = 1e-5;
        shaker.mass_step = 50.0;
        shaker.t_mass_step = 2.0;
        shaker.jetavator_waveform = Waveform::Square;
        let mut power = StandParams::DEFAULT;
        power.actuator = Actuator::PowerTrain;
        power.burn_profile = BurnProfile::Tabulated(crate::params::BURN_TABLE_REGRESSIVE);
        power.chunk_fraction = 0.01;
        power.chunk_time = 2.5;
        let mut power_two = power;
        power_two.dof = Dof::Two;
        power_two.chunk_fraction = 0.0;
        power_two.jetavator_waveform = Waveform::Triangle;
        let bits = |o: &Outputs| {
            [
                o.z,
                o.z_front,
                o.z_rear,
                o.z_sensor,
                o.pitch,
                o.force,
                o.force_sin,
                o.force_cos,
                o.drive_speed,
                o.acceleration,
                o.mass,
                o.omega_n,
            ]
            .map(f64::to_bits)
        };
        for (name, mut p) in [
            ("shaker", shaker),
            ("power train", power),
            ("2-DOF power train", power_two),
        ] {
            p.t_ignition = 0.5;
            p.t_burn = 3.0;
            let mut fast = Stand::new(p, 0.0);
            let mut plain = Stand::new(p, 0.0);
            let steps = [1e-3, 1e-3, 0.3e-3, 2.5e-3, 1e-3, 0.7e-3];
            let (mut t, mut k) = (0.0, 0usize);
            while t < 4.0 {
                let h = steps[k % steps.len()];
                let u = Inputs {
                    drive_current: 0.5 + 0.01 * (k % 7) as f64,
                    drive_frequency: 68.0 + 0.001 * (k % 11) as f64,
                    force_external: 10.0 * ((k % 5) as f64 - 2.0),
                };
                // SAFETY: the CPU has AVX2 (checked above).
                let o = unsafe { fast.advance_outputs_avx2(&u, h) };
                let o_plain = plain.advance_outputs_generic(&u, h);
                let state = |s: &Stand| s.state.map(f64::to_bits);
                assert_eq!(state(&fast), state(&plain), "{name}: state at step {k}");
                assert_eq!(bits(&o), bits(&o_plain), "{name}: outputs at step {k}");
                assert_eq!(
                    bits(&o),
                    bits(&plain.outputs(&u)),
                    "{name}: outputs alone at step {k}"
                );
                t += h;
                k += 1;
            }
            println!("{name}: {k} steps, the same bits");
        }
    }

    /// The interpolated E(b) of the internal step against the exact
    /// exponential at 20 points in each interval of b over the whole burn
    /// (the build checks only the two ends): the default 1-DOF and 2-DOF
    /// stands, and a 2-DOF stand burning to a tenth of its mass (the
    /// intervals refine where 1/M varies fast).
    #[test]
    fn interpolated_transitions_are_exact_to_the_tolerance() {
        let mut light = StandParams::DEFAULT;
        light.dof = Dof::Two;
        light.mass_burnout = light.mass_live / 10.0;
        let mut two = StandParams::DEFAULT;
        two.dof = Dof::Two;
        for (name, p) in [
            ("1-DOF", StandParams::DEFAULT),
            ("2-DOF", two),
            ("2-DOF, M/10", light),
        ] {
            let tau = 0.5 * p.internal_step;
            let mut cache = Cache::default();
            let (mut worst, mut intervals, mut b) = (0.0f64, 0, 1e-9);
            while b < 1.0 {
                let e = cache.transition(&p, b, false, tau, true);
                let table = cache.table.clone().expect("a table");
                let ip = table.interpolant.as_ref().expect("an interpolant");
                intervals += 1;
                for k in 0..20 {
                    let bk = ip.lo + (ip.hi - ip.lo) * (k as f64 + 0.5) / 20.0;
                    let (a, d) = structure_matrix(&p, &structure_at(&p, bk, false));
                    let exact = expm(&scaled(&a, tau), &d);
                    let approx = ip.eval(bk);
                    for i in 0..4 {
                        for j in 0..4 {
                            worst = worst.max((approx[i][j] - exact[i][j]).abs() * d[j] / d[i]);
                        }
                    }
                }
                assert_eq!(e, ip.eval(b));
                b = table.hi + 1e-12;
            }
            println!("{name}: {intervals} intervals of b, largest scaled error {worst:.2e}");
            assert!(worst <= INTERPOLATION_TOLERANCE, "{name}: {worst:e}");
        }
    }
}
