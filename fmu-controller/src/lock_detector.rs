//! Lock detector: the loop is "locked" (the displacement held 90° behind
//! the force, eq 14, so that M = K/ω², eq 3, holds) while it is closed,
//! the measured drive frequency is inside [ω_min, ω_max] and the mean
//! |phase error| is below `lock_phase`. The mean is an exponential one
//! with time constant `lock_time`, exact for any step length.

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

use crate::identification::ExpCache;

/// Lock-detector settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LockParams {
    /// Threshold of the mean |phase error| [rad].
    pub lock_phase: f64,
    /// Averaging time constant [s].
    pub lock_time: f64,
    /// Frequency range [rad/s].
    pub w_min: f64,
    pub w_max: f64,
}

/// Exponential mean of |phase error|.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LockDetector {
    p: LockParams,
    mean: f64,
    /// The weights 1 − e^(−h/lock_time) of the last few step lengths h.
    #[serde(skip)]
    weight: ExpCache,
}

impl LockDetector {
    /// Starts unlocked (mean |e| = 90°).
    pub fn new(p: LockParams) -> Self {
        LockDetector {
            p,
            mean: FRAC_PI_2,
            weight: ExpCache::default(),
        }
    }

    /// On closing the loop: the mean starts again from 90°.
    pub fn restart(&mut self) {
        self.mean = FRAC_PI_2;
    }

    /// Adds the phase error `e` [rad] at the end of a step of length `h`.
    pub fn update(&mut self, e: f64, h: f64) {
        let tau = self.p.lock_time;
        let a = self.weight.eval(h, |h| 1.0 - (-h / tau).exp());
        self.mean += a * (e.abs() - self.mean);
    }

    /// The present mean |phase error| [rad].
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Locked: loop closed, `w_meas` in range, mean |e| below the threshold.
    pub fn locked(&self, enabled: bool, w_meas: f64) -> bool {
        let in_range = w_meas >= self.p.w_min && w_meas <= self.p.w_max;
        enabled && in_range && self.mean < self.p.lock_phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detector() -> LockDetector {
        LockDetector::new(LockParams {
            lock_phase: 0.1,
            lock_time: 0.5,
            w_min: 10.0,
            w_max: 20.0,
        })
    }

    #[test]
    fn mean_is_exact_for_any_step() {
        // A constant |e| = 0.05 from 90°: mean(t) = 0.05 + (π/2 − 0.05) e^(−t/τ),
        // reached the same in 1000 steps of 1 ms or 7 uneven ones.
        let mut a = detector();
        for _ in 0..1000 {
            a.update(-0.05, 1e-3);
        }
        let mut b = detector();
        for h in [0.1, 0.05, 0.3, 0.05, 0.2, 0.25, 0.05] {
            b.update(0.05, h);
        }
        let exact = 0.05 + (FRAC_PI_2 - 0.05) * (-2.0f64).exp();
        // 1e-12: the rounding of 1000 exponential updates.
        assert!((a.mean() - exact).abs() < 1e-12, "{}", a.mean());
        assert!((b.mean() - exact).abs() < 1e-12, "{}", b.mean());
    }

    #[test]
    fn locked_needs_loop_range_and_phase() {
        let mut d = detector();
        assert!(!d.locked(true, 15.0));
        for _ in 0..100 {
            d.update(0.0, 0.1);
        }
        assert!(d.locked(true, 15.0));
        assert!(!d.locked(false, 15.0));
        assert!(!d.locked(true, 25.0));
        assert!(!d.locked(true, 5.0));
        d.restart();
        assert!(!d.locked(true, 15.0));
    }
}
