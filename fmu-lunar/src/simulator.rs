//! The assembled LunarSimulator: vehicle (eqs 8, 11; on-off jets; Fig. 12's
//! θ/δ = 2/s² with its servo) + facility (eqs 1-6, B4-B6) + bridge drive
//! (mechanization of the text: stroker = a·φm + ∫(b·φm + bridge
//! acceleration command) dt; eq 7 or Appendix A), integrated with RK4 on a
//! fixed internal grid.
//!
//! The jets' firing is decided at the start of each internal step and held
//! through it (a relay sampled on the integration grid): it is the
//! "time-dependent part" of `numerics::rk4_step`, constant over the step.

use nalgebra::{Complex, DMatrix};
use numerics::rk4_step;
use serde::{Deserialize, Serialize};

use crate::drive::Drive;
use crate::facility::Facility;
use crate::params::{AttitudeSystem, DriveGains, LunarParams, Servo, Simulator, Vehicle};
use crate::vehicle::{
    jet_firing, rate_command, servo_first_order, servo_second_order, single_axis,
    thrust_acceleration,
};

/// Number of states.
pub const N: usize = 19;
/// Facility coordinates q = [xB, φ, h1, h2] start here; their rates at `Q_RATE`.
pub const Q: usize = 0;
/// Rates q'.
pub const Q_RATE: usize = 4;
/// Free-flight vehicle position (simulator 0), m.
pub const X_FREE: usize = 8;
/// Free-flight vehicle velocity, m/s.
pub const V_FREE: usize = 9;
/// Pitch attitude θ, rad.
pub const THETA: usize = 10;
/// θ', rad/s.
pub const THETA_RATE: usize = 11;
/// Servo output δs (vehicle 2), rad/s².
pub const SERVO: usize = 12;
/// Servo output rate (second-order servo).
pub const SERVO_RATE: usize = 13;
/// ∫(b·φm + acceleration command) dt, the stroker's integral part, m/s.
pub const STROKER_INTEGRAL: usize = 14;
/// Motor pressure Pm, Pa.
pub const PRESSURE: usize = 15;
/// Motor shaft position r·θm (simulator 2), m.
pub const MOTOR_POSITION: usize = 16;
/// Motor shaft speed r·θm' (simulator 2), m/s.
pub const MOTOR_VELOCITY: usize = 17;
/// Lagged stroker position (simulator 2), m/s.
pub const STROKER: usize = 18;

/// Inputs, held constant over a communication step.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// Pilot control δ: commanded rate (vehicle 1, rad/s) or control
    /// acceleration (vehicle 2, rad/s²).
    pub delta: f64,
    /// External horizontal force on the vehicle, N.
    pub disturbance_force: f64,
    /// Open-loop bridge acceleration command (Fig. 9), m/s².
    pub bridge_acceleration_command: f64,
}

/// Outputs at one instant (names as in the signal contract).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Outputs {
    pub x: f64,
    pub velocity: f64,
    pub theta: f64,
    pub theta_rate: f64,
    pub x_bridge: f64,
    pub bridge_velocity: f64,
    pub cable_angle: f64,
    pub pendulum_angle: f64,
    pub cable_mode_1: f64,
    pub cable_mode_2: f64,
    pub drive_force: f64,
    pub stroker: f64,
}

/// Quantities computed along with the derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Aux {
    /// Drive force on the bridge, N.
    pub drive_force: f64,
    /// Stroker displacement (eq 7: the command; Appendix A: the lagged position), m/s.
    pub stroker: f64,
    /// Measured cable angle φm, rad.
    pub measured_angle: f64,
}

/// The model's constant parts, derived from the parameters once.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    pub params: LunarParams,
    pub gains: DriveGains,
    pub drive: Drive,
    /// `None` in free flight.
    pub facility: Option<Facility>,
}

impl Plant {
    /// The plant of `params` with the drive gains of its design point.
    pub fn new(params: LunarParams) -> Self {
        Self::with_gains(params, params.drive_gains())
    }

    /// The plant of `params` with explicit stroker gains.
    pub fn with_gains(params: LunarParams, gains: DriveGains) -> Self {
        let drive = Drive::new(&params);
        let facility = match params.simulator {
            Simulator::FreeFlight => None,
            Simulator::LinearDrive => Some(Facility::new(
                &params,
                params.bridge_mass + drive.motor_mass,
            )),
            Simulator::NonlinearDrive => Some(Facility::new(&params, params.bridge_mass)),
        };
        Plant {
            params,
            gains,
            drive,
            facility,
        }
    }

    /// The right-hand side x' = f(x, u) with the jets' firing `jets`.
    #[inline]
    pub fn rhs(&self, jets: f64, x: &[f64; N], u: &Inputs) -> ([f64; N], Aux) {
        let p = &self.params;
        let mut dx = [0.0; N];
        // Attitude.
        dx[THETA] = x[THETA_RATE];
        dx[THETA_RATE] = match p.vehicle {
            Vehicle::Lunar => match p.attitude_system {
                AttitudeSystem::RateCommand => rate_command(u.delta, x[THETA_RATE]),
                AttitudeSystem::OnOffJets => jets * p.jet_acceleration,
            },
            Vehicle::SingleAxis => match p.servo {
                Servo::None => single_axis(u.delta),
                Servo::FirstOrder => {
                    dx[SERVO] = servo_first_order(x[SERVO], u.delta, p.servo_frequency);
                    single_axis(x[SERVO])
                }
                Servo::SecondOrder => {
                    dx[SERVO] = x[SERVO_RATE];
                    dx[SERVO_RATE] =
                        servo_second_order(x[SERVO], x[SERVO_RATE], u.delta, p.servo_frequency);
                    single_axis(x[SERVO])
                }
            },
        };
        // Horizontal force on the vehicle: lift thrust (eq 11) + disturbance.
        let vehicle_force = p.vehicle_mass * thrust_acceleration(x[THETA]) + u.disturbance_force;
        let Some(f) = &self.facility else {
            dx[X_FREE] = x[V_FREE];
            dx[V_FREE] = vehicle_force / p.vehicle_mass;
            return (dx, Aux::default());
        };
        let q: [f64; 4] = std::array::from_fn(|i| x[Q + i]);
        let measured_angle = f.measured_angle(&q);
        let command = self.gains.a * measured_angle + x[STROKER_INTEGRAL];
        dx[STROKER_INTEGRAL] = self.gains.b * measured_angle + u.bridge_acceleration_command;
        let d = &self.drive;
        let (drive_force, stroker) = match p.simulator {
            Simulator::NonlinearDrive => {
                let tire = d.tire_force(x[MOTOR_POSITION], x[Q]);
                dx[STROKER] = d.stroker_rate(x[STROKER], command);
                dx[PRESSURE] =
                    d.pressure_rate_nonlinear(x[PRESSURE], x[STROKER], x[MOTOR_VELOCITY]);
                dx[MOTOR_POSITION] = x[MOTOR_VELOCITY];
                dx[MOTOR_VELOCITY] = d.motor_acceleration(x[PRESSURE], tire);
                (tire, x[STROKER])
            }
            _ => {
                dx[PRESSURE] = d.pressure_rate_linear(x[PRESSURE], command, x[Q_RATE]);
                (d.force(x[PRESSURE]), command)
            }
        };
        let qd: [f64; 4] = std::array::from_fn(|i| x[Q_RATE + i]);
        let qdd = f.accelerations(&q, &qd, drive_force, vehicle_force);
        dx[Q..Q + 4].copy_from_slice(&qd);
        dx[Q_RATE..Q_RATE + 4].copy_from_slice(&qdd);
        (
            dx,
            Aux {
                drive_force,
                stroker,
                measured_angle,
            },
        )
    }

    /// The Jacobian ∂f/∂x at rest (zero state and inputs, jets off), by
    /// central differences (the model is linear there except for the
    /// relief valve, which is closed, and the jets).
    pub fn jacobian(&self) -> DMatrix<f64> {
        let u = Inputs::default();
        let mut a = DMatrix::zeros(N, N);
        for j in 0..N {
            // Perturbations sized to each state's scale (the pressure is ~1e7 Pa).
            let e = if j == PRESSURE { 1.0 } else { 1e-6 };
            let mut xp = [0.0; N];
            let mut xm = [0.0; N];
            xp[j] = e;
            xm[j] = -e;
            let (fp, _) = self.rhs(0.0, &xp, &u);
            let (fm, _) = self.rhs(0.0, &xm, &u);
            for i in 0..N {
                a[(i, j)] = (fp[i] - fm[i]) / (2.0 * e);
            }
        }
        a
    }

    /// The eigenvalues of [`Plant::jacobian`] (the small-signal modes), 1/s.
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        self.jacobian()
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect()
    }

    /// Checks that RK4 at `internal_step` is stable and accurate: |λ|·h ≤
    /// 0.5 for the fastest small-signal mode (≥ 12 steps per cycle of an
    /// oscillatory one: amplitude error ~1e-4 per cycle), and ≤ 1 for the
    /// open relief valve (a real pole: RK4 gives e^{−1} to 2 % per step on
    /// a transient gone in a few steps).
    pub fn check_step(&self) -> Result<(), String> {
        let fastest = self
            .eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        let mut h_max = 0.5 / fastest;
        let mut what = format!("fastest mode {fastest:.1} 1/s");
        if self.params.simulator == Simulator::NonlinearDrive {
            let d = &self.drive;
            let relief = (d.leakage + d.relief_gain) / d.capacitance;
            if 1.0 / relief < h_max {
                h_max = 1.0 / relief;
                what = format!("open relief valve {relief:.1} 1/s");
            }
        }
        if self.params.internal_step > h_max {
            return Err(format!(
                "internal_step = {} is too coarse for these parameters ({what}); allowed (0, {h_max:.3e}] s",
                self.params.internal_step
            ));
        }
        Ok(())
    }

    /// The jets' firing at the state `x` for the inputs `u` (0 unless the
    /// lunar vehicle flies on the jets).
    #[inline]
    pub fn jets(&self, x: &[f64; N], u: &Inputs) -> f64 {
        let p = &self.params;
        if p.vehicle == Vehicle::Lunar && p.attitude_system == AttitudeSystem::OnOffJets {
            jet_firing(u.delta, x[THETA_RATE], p.jet_max_rate, p.jet_deadband)
        } else {
            0.0
        }
    }

    /// The outputs at the state `x` with inputs `u`.
    pub fn outputs(&self, jets: f64, x: &[f64; N], u: &Inputs) -> Outputs {
        let (_, aux) = self.rhs(jets, x, u);
        let mut o = Outputs {
            theta: x[THETA],
            theta_rate: x[THETA_RATE],
            ..Outputs::default()
        };
        match &self.facility {
            None => {
                o.x = x[X_FREE];
                o.velocity = x[V_FREE];
            }
            Some(f) => {
                o.x = x[Q] + f.length * x[Q + 1];
                o.velocity = x[Q_RATE] + f.length * x[Q_RATE + 1];
                o.x_bridge = x[Q];
                o.bridge_velocity = x[Q_RATE];
                o.cable_angle = aux.measured_angle;
                o.pendulum_angle = x[Q + 1];
                o.cable_mode_1 = x[Q + 2];
                o.cable_mode_2 = x[Q + 3];
                o.drive_force = aux.drive_force;
                o.stroker = aux.stroker;
            }
        }
        o
    }
}

/// The simulator's state and its time grid.
///
/// Internal steps lie on the grid `origin + k·internal_step`; a
/// communication step that is a multiple of the internal step keeps the
/// grid, so the result does not depend on how the steps are grouped. A
/// communication step that is not a multiple ends with one shorter step and
/// starts a new grid at its end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lunar {
    pub plant: Plant,
    pub state: [f64; N],
    /// The jets' firing of the last internal step.
    pub jets: f64,
    origin: f64,
    k: u64,
}

impl Lunar {
    /// The simulator at rest at `start_time`, θ = `theta_start`.
    pub fn new(plant: Plant, start_time: f64) -> Self {
        let mut state = [0.0; N];
        state[THETA] = plant.params.theta_start;
        Lunar {
            plant,
            state,
            jets: 0.0,
            origin: start_time,
            k: 0,
        }
    }

    /// Time of the current state.
    pub fn time(&self) -> f64 {
        self.origin + self.k as f64 * self.plant.params.internal_step
    }

    /// Advances by `h` with inputs `u` held.
    pub fn advance(&mut self, u: &Inputs, h: f64) {
        let dt = self.plant.params.internal_step;
        let ratio = h / dt;
        let n = ratio.round();
        let multiple = (ratio - n).abs() <= 1e-6 && n >= 1.0;
        let full = if multiple {
            n as u64
        } else {
            ratio.floor().max(0.0) as u64
        };
        let t_end = self.time() + h;
        let plant = &self.plant;
        let mut x = self.state;
        let mut jets = self.jets;
        for _ in 0..full {
            jets = plant.jets(&x, u);
            let t = self.origin + self.k as f64 * dt;
            x = rk4_step(|_| jets, |j, y| plant.rhs(*j, y, u).0, t, &x, dt);
            self.k += 1;
        }
        if !multiple {
            let t = self.origin + self.k as f64 * dt;
            let rest = t_end - t;
            if rest > 0.0 {
                jets = plant.jets(&x, u);
                x = rk4_step(|_| jets, |j, y| plant.rhs(*j, y, u).0, t, &x, rest);
            }
            self.origin = t_end;
            self.k = 0;
        }
        self.state = x;
        self.jets = jets;
    }

    /// The outputs at the current state with inputs `u`.
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        self.plant.outputs(self.jets, &self.state, u)
    }
}
