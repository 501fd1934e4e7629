//! Mode 3, continuous phase tracking (NAVWEPS Report 8354 pp. 41-42, the
//! recommended operational system): the synchronous detector's phase error
//! (`front_end`, `phase_tracker`; zero at the 90° lag of eq 14) through the
//! loop filter C(s) = kp (s + 1/ti)(s + 1/tii)/s² sets the drive frequency
//! ω_cmd = ω_start + C e, so that M = K/ωn² (eq 3) from the measured drive
//! frequency. For the 1963 power train (which takes a current, not a
//! frequency) a speed loop makes the tachometer speed follow ω_cmd.
//!
//! [`TrackingLoop`] is self-contained: another mode can embed it, feed it
//! the front end's output each step and use its [`DriveCommand`].

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

use crate::controller::DriveCommand;
use crate::front_end::FrontEndOutput;
use crate::phase_tracker::LoopFilter;

/// Speed-loop settings (the 1963 power train), SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedLoopParams {
    /// Control current per unit steady drive speed c [A·s/rad] (feed-forward).
    pub current_per_speed: f64,
    /// PI gain [A·s/rad] and integral time [s].
    pub kp: f64,
    pub ti: f64,
    /// Highest drive frequency [rad/s]: the current is limited to
    /// [0, 2·c·w_max].
    pub w_max: f64,
}

/// The drive current that makes the drive speed follow ω_cmd: the
/// feed-forward c·ω_cmd plus a PI on the speed error ω_cmd − drive_speed,
/// kp (1 + 1/(ti s)). The error is taken linear over the step (exact
/// integral); the integral stops while the current is limited.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedLoop {
    p: SpeedLoopParams,
    /// Previous speed error [rad/s] and its integral [rad].
    prev_error: f64,
    integral: f64,
}

impl SpeedLoop {
    pub fn new(p: SpeedLoopParams) -> Self {
        SpeedLoop {
            p,
            prev_error: 0.0,
            integral: 0.0,
        }
    }

    /// Starts with the speed error `error` and no integral.
    pub fn initialize(&mut self, error: f64) {
        self.prev_error = error;
        self.integral = 0.0;
    }

    /// One step of length `h` ending at the command `w_cmd` and the drive
    /// speed `speed`; returns the current [A].
    pub fn step(&mut self, w_cmd: f64, speed: f64, h: f64) -> f64 {
        let err = w_cmd - speed;
        let ff = self.p.current_per_speed * w_cmd;
        let hi = 2.0 * self.p.current_per_speed * self.p.w_max;
        let integral = self.integral + 0.5 * (self.prev_error + err) * h;
        self.prev_error = err;
        let kp = self.p.kp;
        let i = ff + kp * (err + integral / self.p.ti);
        if i > hi || i < 0.0 {
            // Conditional integration: hold the integral at the limit.
            let i_lim = i.clamp(0.0, hi);
            if kp > 0.0 {
                let held = (i_lim - ff - kp * err) * self.p.ti / kp;
                self.integral = if i > hi {
                    held.min(self.integral)
                } else {
                    held.max(self.integral)
                };
            }
            i_lim
        } else {
            self.integral = integral;
            i
        }
    }
}

/// Tracking-loop settings, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingParams {
    /// Start frequency (the drive while the loop is open) and range [rad/s].
    pub w_start: f64,
    pub w_min: f64,
    pub w_max: f64,
    /// Loop filter: kp [1/s], ti, tii [s].
    pub kp: f64,
    pub ti: f64,
    pub tii: f64,
    pub speed: SpeedLoopParams,
}

/// The phase-tracking loop: loop filter and speed loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingLoop {
    p: TrackingParams,
    filter: LoopFilter,
    /// Phase error at the last communication point [rad].
    prev_e: f64,
    speed: SpeedLoop,
}

impl TrackingLoop {
    pub fn new(p: TrackingParams) -> Self {
        TrackingLoop {
            filter: LoopFilter::new(p.kp, p.ti, p.tii),
            prev_e: 0.0,
            speed: SpeedLoop::new(p.speed),
            p,
        }
    }

    /// At the drive speed `speed`, loop open: the drive at the start
    /// frequency, the current its feed-forward.
    pub fn initialize(&mut self, speed: f64) -> DriveCommand {
        let w = self.p.w_start;
        self.speed.initialize(w - speed);
        DriveCommand {
            current: self.p.speed.current_per_speed * w,
            w_cmd: w,
            w_meas: w,
            phase_error: 0.0,
        }
    }

    /// One communication step of length `h` with the front end's `fe` and
    /// the drive speed `speed` at its end; `enabled`: loop closed (open,
    /// the drive stays at the start frequency). The measured frequency is
    /// the detector's (the phase advance over the last cycle), or the
    /// force phase's rate over the step until the detector has one.
    pub fn step(&mut self, fe: &FrontEndOutput, speed: f64, enabled: bool, h: f64) -> DriveCommand {
        let e1 = fe
            .phase_error
            .map_or(0.0, |e| e.clamp(-FRAC_PI_2, FRAC_PI_2));
        let dw = if enabled {
            let ws = self.p.w_start;
            self.filter
                .step(self.prev_e, e1, h, self.p.w_min - ws, self.p.w_max - ws)
        } else {
            self.filter.reset();
            0.0
        };
        self.prev_e = e1;
        let w_cmd = self.p.w_start + dw;
        self.command(fe, speed, w_cmd, e1, h)
    }

    /// As [`TrackingLoop::step`] with the drive frequency set from
    /// outside, `w_cmd` [rad/s] (clamped to the range): the speed loop
    /// follows it, the loop filter is held on it so that the tracking
    /// resumes from there without a jump.
    pub fn step_commanded(
        &mut self,
        fe: &FrontEndOutput,
        speed: f64,
        w_cmd: f64,
        h: f64,
    ) -> DriveCommand {
        let e1 = fe
            .phase_error
            .map_or(0.0, |e| e.clamp(-FRAC_PI_2, FRAC_PI_2));
        let w_cmd = w_cmd.clamp(self.p.w_min, self.p.w_max);
        self.filter.hold(w_cmd - self.p.w_start, e1);
        self.prev_e = e1;
        self.command(fe, speed, w_cmd, e1, h)
    }

    /// The speed loop on the drive frequency `w_cmd`, and what the step
    /// reports: the measured frequency (the detector's, else the phase
    /// front end's) and the phase error `e1`.
    fn command(
        &mut self,
        fe: &FrontEndOutput,
        speed: f64,
        w_cmd: f64,
        e1: f64,
        h: f64,
    ) -> DriveCommand {
        let w_meas = if fe.w_detector > 0.0 {
            fe.w_detector
        } else {
            fe.w_phase
        };
        let current = self.speed.step(w_cmd, speed, h);
        DriveCommand {
            current,
            w_cmd,
            w_meas,
            phase_error: e1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front_end::FrontEnd;
    use std::f64::consts::PI;

    const C: f64 = 1.68 / 3000.0;

    fn params(f_start: f64) -> TrackingParams {
        // The crate's default normalized gains at f_start (kp_rel 0.12,
        // ti 5.3 and tii 10.5 cycles) and speed loop.
        let ws = 2.0 * PI * f_start;
        TrackingParams {
            w_start: ws,
            w_min: 2.0 * PI * 8.0,
            w_max: 2.0 * PI * 20.0,
            kp: 0.12 * ws,
            ti: 5.3 / f_start,
            tii: 10.5 / f_start,
            speed: SpeedLoopParams {
                current_per_speed: C,
                kp: 1.2e-3,
                ti: 0.1,
                w_max: 2.0 * PI * 20.0,
            },
        }
    }

    /// A resonator z'' + 2ζωn z' + ωn² z = ωn² sin θ with fn(t) = 10.88 Hz +
    /// `rate`·t, driven by an ideal shaker (θ' = ω, ω' = (ω_cmd − ω)/0.01 s)
    /// starting at `f0` × 10.88 Hz, tracked by the front end and the loop
    /// from `t_close` on. Returns the largest |ω_meas/ωn − 1| over
    /// [t_check, t_end] and the largest |ω_cmd/ω_start − 1| while open.
    fn track(f0: f64, rate: f64, t_close: f64, t_check: f64, t_end: f64) -> (f64, f64) {
        let wn = |t: f64| 2.0 * PI * (10.88 + rate * t);
        let zeta = 0.01;
        let f_start = 10.88 * f0;
        let mut fe = FrontEnd::new(3, 0.5);
        let mut lp = TrackingLoop::new(params(f_start));
        let mut w = 2.0 * PI * f_start;
        // Resonator and drive state: z, z', θ.
        let mut x = [0.0f64, 0.0, 0.0];
        let f = |t: f64, x: &[f64; 3], w: f64| {
            let wn = wn(t);
            [
                x[1],
                wn * wn * (x[2].sin() - x[0]) - 2.0 * zeta * wn * x[1],
                w,
            ]
        };
        let add = |a: &[f64; 3], b: &[f64; 3], s: f64| {
            [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
        };
        fe.initialize(x[0], x[2].sin(), x[2].cos(), 0.0);
        let mut cmd = lp.initialize(w);
        let h = 1e-3;
        let sub = 20;
        let dt = h / f64::from(sub);
        let (mut worst, mut open_dev) = (0.0f64, 0.0f64);
        let n = (t_end / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            for j in 0..sub {
                // RK4, the shaker frequency held over the sub-step.
                let ts = t + f64::from(j) * dt;
                let k1 = f(ts, &x, w);
                let k2 = f(ts + dt / 2.0, &add(&x, &k1, dt / 2.0), w);
                let k3 = f(ts + dt / 2.0, &add(&x, &k2, dt / 2.0), w);
                let k4 = f(ts + dt, &add(&x, &k3, dt), w);
                for i in 0..3 {
                    x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
                w += dt * (cmd.w_cmd - w) / 0.01;
            }
            let enabled = t >= t_close;
            let out = fe.step(x[0], x[2].sin(), x[2].cos(), t, h);
            cmd = lp.step(&out, w, enabled, h);
            let t1 = t + h;
            if !enabled {
                open_dev = open_dev.max((cmd.w_cmd / (2.0 * PI * f_start) - 1.0).abs());
            }
            if t1 >= t_check {
                worst = worst.max((cmd.w_meas / wn(t1) - 1.0).abs());
            }
        }
        (worst, open_dev)
    }

    #[test]
    fn tracks_a_resonator_ramping_like_the_burn() {
        // Closed at 0.5 s from 3 % below fn; fn rising 0.1 Hz/s (10.88 →
        // 16.88 Hz in 60 s). From 3 s on, the measured frequency is fn's.
        let (worst, open_dev) = track(0.97, 0.1, 0.5, 3.0, 10.0);
        println!(
            "synthetic resonator, fn ramping 0.1 Hz/s: max |w_meas/wn - 1| from 3 s = {worst:.2e}"
        );
        // Open: the drive stays at the start frequency.
        assert_eq!(open_dev, 0.0);
        // 0.05 % (half the mode's 0.1 % mass target, which is 2× in
        // frequency): the type-2 loop follows a ramp with zero steady
        // error; what is left is the resonator's damping shift of the 90°
        // point and the detector's half-cycle window.
        assert!(worst < 5e-4, "max relative frequency error {worst:.2e}");
    }

    #[test]
    fn speed_loop_follows_the_command_on_the_power_train() {
        // The power train's speed per current: 1/c through two 0.1 s lags.
        let mut sl = SpeedLoop::new(params(10.88).speed);
        let h = 1e-3;
        let w0 = 2.0 * PI * 10.88;
        let (mut v, mut speed) = (C * w0, w0);
        sl.initialize(0.0);
        // At rest on the command: the current is the feed-forward.
        assert_eq!(sl.step(w0, w0, h), C * w0);
        let w1 = 1.05 * w0;
        let mut i = 0.0;
        for _ in 0..3000 {
            i = sl.step(w1, speed, h);
            for _ in 0..10 {
                v += h / 10.0 * (i - v) / 0.1;
                speed += h / 10.0 * (v / C - speed) / 0.1;
            }
        }
        println!(
            "speed loop: 3 s after a 5 % step, speed error {:.2e} rad/s",
            w1 - speed
        );
        // 1e-4 rad/s: the PI removes the steady error; the loop settles in
        // well under 3 s (crossover 13.5 rad/s).
        assert!((w1 - speed).abs() < 1e-4);
        assert!((i - C * w1).abs() < 1e-6);

        // The command at ω_max with the drive stalled at ω0 for 1 s: the
        // current stops at 2·c·ω_max and the integral is held there; back
        // on ω0 the current is within 10 % of the feed-forward at once
        // (winding up 1 s of the 57 rad/s error would give kp·57/ti = 0.68 A,
        // clamped at 2·c·ω_max = 0.14 A).
        let w_max = 2.0 * PI * 20.0;
        let mut sl = SpeedLoop::new(params(10.88).speed);
        sl.initialize(0.0);
        for _ in 0..1000 {
            i = sl.step(w_max, w0, h);
        }
        assert_eq!(i, 2.0 * C * w_max);
        let back = sl.step(w0, w0, h);
        println!(
            "speed loop: back from the limit {:.2} mA (feed-forward {:.2} mA)",
            1e3 * back,
            1e3 * C * w0
        );
        assert!((back / (C * w0) - 1.0).abs() < 0.1, "{back}");
    }
}
