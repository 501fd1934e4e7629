//! The mass-measuring controller of NAVWEPS Report 8354 assembled from its
//! parts: the front end (`front_end`), one mode (`sampling_loop` mode 1,
//! `relay` mode 2, `tracking_loop` mode 3), the lock detector
//! (`lock_detector`) and the mass, M = K/ω² (eq 3) from the measured drive
//! frequency, or eq (52) with the pitch correction (`pitch_correction`).
//!
//! Each communication step: inputs → [`FrontEnd::step`] → [`Mode::step`]
//! → [`DriveCommand`] → mass ([`Mode::mass`], else at `w_meas`), lock →
//! [`Outputs`].

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::front_end::{FrontEnd, FrontEndOutput};
use crate::identification::{Estimate, IdentificationLoop, RateFit};
use crate::lock_detector::LockDetector;
use crate::pitch_correction::PitchCorrection;
use crate::relay::RelayLoop;
use crate::sampling_loop::StraightSamplingLoop;
use crate::tracking_loop::TrackingLoop;

/// What a mode commands for one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveCommand {
    /// Mag-amp net control current (1963 power train) [A].
    pub current: f64,
    /// Electrodynamic-shaker frequency command [rad/s].
    pub w_cmd: f64,
    /// Measured drive frequency [rad/s] (the mass is K/w_meas²).
    pub w_meas: f64,
    /// Phase error 90° − lag of z behind the force [rad].
    pub phase_error: f64,
}

/// The control law.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Mode {
    /// Mode 1, straight sampling.
    Sampling(Box<StraightSamplingLoop>),
    /// Mode 2, relay with sampling.
    Relay(Box<RelayLoop>),
    /// Mode 3, continuous phase tracking.
    Tracking(Box<TrackingLoop>),
    /// Mode 4, mass by identification (mode 3's drive, a probe tone).
    Identification(Box<IdentificationLoop>),
}

impl Mode {
    /// At the inputs `u` of the start, loop open.
    pub fn initialize(&mut self, u: &Inputs, start_time: f64) -> DriveCommand {
        let speed = u.drive_speed;
        match self {
            Mode::Sampling(l) => l.initialize(speed),
            Mode::Relay(l) => l.initialize(speed),
            Mode::Tracking(l) => l.initialize(speed),
            Mode::Identification(l) => l.initialize(u, start_time),
        }
    }

    /// On closing the loop (before the step in which it is closed).
    pub fn close(&mut self) {
        match self {
            Mode::Sampling(l) => l.close(),
            Mode::Relay(l) => l.close(),
            Mode::Tracking(_) | Mode::Identification(_) => {}
        }
    }

    /// One communication step of length `h` with the front end's `fe` and
    /// the inputs `u` at its end (each mode takes what it uses; modes 1-3
    /// the drive speed).
    #[inline(always)]
    pub fn step(&mut self, fe: &FrontEndOutput, u: &Inputs, enabled: bool, h: f64) -> DriveCommand {
        let speed = u.drive_speed;
        match self {
            Mode::Sampling(l) => l.step(fe, speed, enabled, h),
            Mode::Relay(l) => l.step(fe, speed, enabled, h),
            Mode::Tracking(l) => l.step(fe, speed, enabled, h),
            Mode::Identification(l) => l.step(fe, u, enabled, h),
        }
    }

    /// The displacement the front end (and so the phase lock) takes at the
    /// end of a step of length `h`: z_sensor, in mode 4 without its probe
    /// tone ([`IdentificationLoop::lock_signal`]).
    #[inline(always)]
    pub fn lock_signal(&mut self, u: &Inputs, h: f64) -> f64 {
        match self {
            Mode::Identification(l) => l.lock_signal(u, h),
            _ => u.z_sensor,
        }
    }

    /// The mode's own mass estimate, if it makes one; `None`: the mass
    /// is K/ω² (or eq 52) at the command's `w_meas`. Modes 1-3 make none.
    pub fn mass(&self) -> Option<&Estimate> {
        match self {
            Mode::Sampling(_) | Mode::Relay(_) | Mode::Tracking(_) => None,
            Mode::Identification(l) => Some(l.estimate()),
        }
    }

    /// The probe force to hold over the next step [N] (mode 4; else 0).
    pub fn probe_force(&self) -> f64 {
        match self {
            Mode::Identification(l) => l.probe_force(),
            _ => 0.0,
        }
    }

    /// The phase error the lock detector takes: the command's, or mode 4's
    /// own ([`IdentificationLoop::lock_error`]).
    pub fn lock_error(&self, cmd: &DriveCommand) -> f64 {
        match self {
            Mode::Identification(l) => l.lock_error(),
            _ => cmd.phase_error,
        }
    }

    /// A condition that makes the mode's answer meaningless (mode 4's
    /// inputs not connected).
    #[inline]
    pub fn fault(&self) -> Option<String> {
        match self {
            Mode::Identification(l) => l.fault(),
            _ => None,
        }
    }
}

/// The controller's inputs at a communication point (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// Summed front + rear displacement sensor signal [m].
    pub z_sensor: f64,
    /// sin θ, cos θ of the force phase.
    pub force_sin: f64,
    pub force_cos: f64,
    /// Tachometer [rad/s].
    pub drive_speed: f64,
    /// Loop closed.
    pub enable: bool,
    /// Front and rear displacement sensors [m].
    pub z_front: f64,
    pub z_rear: f64,
    /// Measured drive force [N].
    pub force: f64,
}

/// The controller's outputs (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    pub drive_current: f64,
    pub drive_frequency: f64,
    pub mass: f64,
    /// dM/dt [kg/s]: mode 4's own; else the slope of the measured mass
    /// over [`MASS_RATE_MEMORY`].
    pub mass_rate: f64,
    /// The force to add to the stand's drive over the next step [N] (mode 4).
    pub probe_force: f64,
    /// Measured drive frequency [Hz].
    pub frequency: f64,
    pub phase_error: f64,
    pub locked: bool,
}

/// Memory of the line through the measured mass that gives `mass_rate`
/// in modes 1-3, s (a few periods of the loops' residual oscillation).
pub const MASS_RATE_MEMORY: f64 = 1.5;

/// The assembled controller.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Controller {
    /// K for M = K/ω² [N/m].
    k: f64,
    front_end: FrontEnd,
    mode: Mode,
    lock: LockDetector,
    pitch: Option<PitchCorrection>,
    enabled: bool,
    /// Modes 1-3: the rate of the measured mass.
    rate: RateFit,
    mass_rate: f64,
}

impl Controller {
    pub fn new(
        k: f64,
        front_end: FrontEnd,
        mode: Mode,
        lock: LockDetector,
        pitch: Option<PitchCorrection>,
    ) -> Self {
        // Modes 1 and 2 take the offset-free displacement only, not the
        // synchronous detector's phase error and frequency.
        let front_end = match mode {
            Mode::Sampling(_) | Mode::Relay(_) => front_end.without_detector(),
            Mode::Tracking(_) | Mode::Identification(_) => front_end,
        };
        Controller {
            k,
            front_end,
            mode,
            lock,
            pitch,
            enabled: false,
            rate: RateFit::new(MASS_RATE_MEMORY, MASS_RATE_MEMORY, 1.0),
            mass_rate: 0.0,
        }
    }

    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    /// Starts at `start_time` with the loop open (it closes at the first
    /// step with `enable`).
    pub fn initialize(&mut self, u: &Inputs, start_time: f64) -> Outputs {
        self.front_end
            .initialize(u.z_sensor, u.force_sin, u.force_cos, start_time);
        if let Some(pc) = &mut self.pitch {
            pc.update(start_time, self.front_end.theta(), u.z_front, u.z_rear);
        }
        let cmd = self.mode.initialize(u, start_time);
        self.rate = RateFit::new(MASS_RATE_MEMORY, MASS_RATE_MEMORY, self.mass(cmd.w_meas));
        self.mass_rate = 0.0;
        self.outputs(&cmd)
    }

    /// One communication step from `time` to `time + h`, the inputs at its end.
    #[inline(always)]
    pub fn step(&mut self, u: &Inputs, time: f64, h: f64) -> Outputs {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in the identification's fits).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.step_avx2(u, time, h) };
        }
        self.step_generic(u, time, h)
    }

    /// [`Controller::step`] for a CPU without AVX2, out of line: the
    /// caller's frame stays that of a call.
    #[inline(never)]
    fn step_generic(&mut self, u: &Inputs, time: f64, h: f64) -> Outputs {
        self.step_in(u, time, h)
    }

    /// [`Controller::step`] compiled for AVX2. The identification loop,
    /// the step detector, the demodulator and the probe canceller keep
    /// their own AVX2 entry points: with them inlined whole into this one,
    /// LLVM emits an instruction encoding that valgrind 3.19 cannot decode
    /// (`tests/valgrind.rs`).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(&mut self, u: &Inputs, time: f64, h: f64) -> Outputs {
        self.step_in(u, time, h)
    }

    /// The body of [`Controller::step`], inlined into the instruction set's
    /// version.
    #[inline(always)]
    fn step_in(&mut self, u: &Inputs, time: f64, h: f64) -> Outputs {
        if u.enable && !self.enabled {
            self.lock.restart();
            self.mode.close();
        }
        self.enabled = u.enable;
        let z = self.mode.lock_signal(u, h);
        let fe = self.front_end.step(z, u.force_sin, u.force_cos, time, h);
        let cmd = self.mode.step(&fe, u, self.enabled, h);
        if let Some(pc) = &mut self.pitch {
            pc.update(time + h, fe.theta.1, u.z_front, u.z_rear);
        }
        self.lock.update(self.mode.lock_error(&cmd), h);
        if self.mode.mass().is_none() {
            let m = self.mass(cmd.w_meas);
            self.mass_rate = self.rate.update(h, m, fe.theta.1);
        }
        self.outputs(&cmd)
    }

    /// A condition that makes the answer meaningless (see [`Mode::fault`]).
    #[inline]
    pub fn fault(&self) -> Option<String> {
        self.mode.fault()
    }

    /// The mass for the measured drive frequency `w` [rad/s]: eq (52) once
    /// the pitch correction has its amplitudes, else K/ω² (0 for ω ≤ 0).
    pub fn mass(&self, w: f64) -> f64 {
        if w > 0.0 {
            self.pitch
                .as_ref()
                .and_then(|pc| pc.mass(w))
                .unwrap_or(self.k / (w * w))
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn outputs(&self, cmd: &DriveCommand) -> Outputs {
        let own: Option<&Estimate> = self.mode.mass();
        Outputs {
            drive_current: cmd.current,
            drive_frequency: cmd.w_cmd,
            mass: own.map_or_else(|| self.mass(cmd.w_meas), |e| e.mass),
            mass_rate: own.map_or(self.mass_rate, |e| e.mass_rate),
            probe_force: self.mode.probe_force(),
            frequency: cmd.w_meas / (2.0 * PI),
            phase_error: cmd.phase_error,
            // Mode 4: also its estimate's own uncertainty small.
            locked: self.lock.locked(self.enabled, cmd.w_meas) && own.is_none_or(|e| e.valid),
        }
    }
}
