//! Mode 4: the probe tone removed from the displacement the phase lock
//! sees. The lock (mode 3's detector, pp. 41-42) holds the 90° point of the
//! drive tone; the probe's response at `ratio`·ω, which the controller
//! itself sends, would reach the detector as a beat at |ratio − 1|·ω and
//! swing the drive. The controller generates the probe, so it knows the
//! probe's phase φp: z_sensor is fitted, by exponentially weighted least
//! squares, as
//!
//!   z ≈ a sin θ + b cos θ + c sin φp + d cos φp + e,
//!
//! both tones and the offset together (the tones are separated by the fit,
//! not by a filter), and c sin φp + d cos φp is subtracted. The window's
//! time constant is `BEATS` beat periods of the two tones, where their
//! regressors are nearly orthogonal; nothing of the drive tone is removed
//! but what the fit mistakes for the probe.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::identification::{cholesky_solve_unrolled, cholesky_unrolled};

/// Time constant of the fit's window in beat periods 2π/(|ratio − 1|·ω).
pub const BEATS: f64 = 1.0;

/// The probe canceller's fit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProbeRejection {
    /// Probe frequency over the drive frequency.
    ratio: f64,
    /// The fit's information matrix: its lower triangle (what the
    /// factorization reads; the upper one is left at 0).
    info: SMatrix<f64, 5, 5>,
    rhs: SVector<f64, 5>,
    coef: SVector<f64, 5>,
}

impl ProbeRejection {
    pub fn new(ratio: f64) -> Self {
        ProbeRejection {
            ratio,
            info: SMatrix::zeros(),
            rhs: SVector::zeros(),
            coef: SVector::zeros(),
        }
    }

    /// Updates the fit with the displacement `z` at drive phase θ and probe
    /// phase φp (sines and cosines given) after a step `h` at drive
    /// frequency `w`, and returns `z` without the fitted probe response.
    #[inline(always)]
    pub fn reject(&mut self, z: f64, drive: (f64, f64), probe: (f64, f64), w: f64, h: f64) -> f64 {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.reject_avx2(z, drive, probe, w, h) };
        }
        self.reject_in(z, drive, probe, w, h)
    }

    /// [`ProbeRejection::reject`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn reject_avx2(
        &mut self,
        z: f64,
        drive: (f64, f64),
        probe: (f64, f64),
        w: f64,
        h: f64,
    ) -> f64 {
        self.reject_in(z, drive, probe, w, h)
    }

    /// The body of [`ProbeRejection::reject`], inlined into the instruction
    /// set's version.
    #[inline(always)]
    fn reject_in(&mut self, z: f64, drive: (f64, f64), probe: (f64, f64), w: f64, h: f64) -> f64 {
        let basis = SVector::<f64, 5>::new(drive.0, drive.1, probe.0, probe.1, 1.0);
        let beat = (self.ratio - 1.0).abs() * w.max(1e-9);
        let lambda = (-h * beat / (2.0 * PI * BEATS)).exp();
        // info·λ + b bᵀ and rhs·λ + b z by columns (the entries nalgebra's
        // products give: bᵢbⱼ, bᵢz); of info only the lower triangle, the
        // part the factorization reads (the rest stays 0).
        // (Index loops of fixed length, whose condition folds once the
        // compiler unrolls them, as in `cholesky_unrolled`.)
        let b = &basis.data.0[0];
        for (j, col) in self.info.data.0.iter_mut().enumerate() {
            for i in 0..5 {
                if i >= j {
                    col[i] = col[i] * lambda + b[i] * b[j];
                }
            }
        }
        for (x, bi) in self.rhs.iter_mut().zip(basis.iter()) {
            *x = *x * lambda + bi * z;
        }
        let ridge = 1e-12 * self.info.diagonal().max().max(f64::MIN_POSITIVE);
        // The ridge on the diagonal (off it, adding 0·ρ would change at most
        // the sign of a zero).
        let mut l = self.info.data.0;
        for (i, col) in l.iter_mut().enumerate() {
            col[i] += ridge;
        }
        if cholesky_unrolled(&mut l) {
            self.coef = SVector::from(cholesky_solve_unrolled(&l, self.rhs.data.0[0]));
        }
        z - self.coef[2] * probe.0 - self.coef[3] * probe.1
    }

    /// The fitted amplitude of the drive tone in z (√(a² + b²), as the
    /// probe's amplitude: not `hypot`, see [`crate::identification::Probe`]).
    pub fn drive_amplitude(&self) -> f64 {
        (self.coef[0] * self.coef[0] + self.coef[1] * self.coef[1]).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_the_probe_and_keeps_the_drive_tone() {
        // Drive tone 1.0 at 11 Hz, probe response 0.3 at 1.07 × 11 Hz with
        // its own phase, an offset; sampled at 1 ms.
        let (w, ratio, h) = (2.0 * PI * 11.0, 1.07, 1e-3);
        let mut pr = ProbeRejection::new(ratio);
        let mut worst = 0.0f64;
        for k in 1..=20_000 {
            let t = k as f64 * h;
            let (th, ph) = (w * t, ratio * w * t);
            let drive = (th - 1.2).sin();
            let z = drive + 0.3 * (ph + 0.7).sin() + 0.05;
            let out = pr.reject(z, th.sin_cos(), ph.sin_cos(), w, h);
            if t > 10.0 {
                // What is left: the drive tone and the offset.
                worst = worst.max((out - drive - 0.05).abs());
            }
        }
        println!("probe rejection: largest residual after 10 s {worst:.2e} of the drive tone");
        // Constant tones: the fit is exact up to the ridge and rounding.
        assert!(worst < 1e-9);
    }
}
