//! The report's pitch correction of the mass on a coupled (2-DOF) stand,
//! NAVWEPS Report 8354 eq (52) with the static-coupling term of the
//! reference sheet's A9 note:
//!
//! ```text
//! M = [K Zm² + K_θ θm² + 2 (ℓrKr − ℓfKf) Zm θm − J ωn² θm²] / (ωn² Zm²)
//! ```
//!
//! with K = Kf + Kr, K_θ = ℓf²Kf + ℓr²Kr, J the pitch inertia, ωn the
//! measured drive frequency, Zm and θm the translational and pitch
//! amplitudes. Z and ψ come from the two sensors (front ℓf ahead of the
//! c.g., rear ℓr behind: z_front = Z − ℓf ψ, z_rear = Z + ℓr ψ):
//!
//! ```text
//! Z = (ℓr z_front + ℓf z_rear)/(ℓf + ℓr),   ψ = (z_rear − z_front)/(ℓf + ℓr)
//! ```
//!
//! Their complex amplitudes Ẑ, Ψ̂ against the force phase are measured by
//! synchronous demodulation (`phase_tracker::SynchronousDemodulator`, half-
//! cycle window, offsets removed), and only their ratio ρ = Ψ̂/Ẑ enters.
//!
//! **Which amplitudes.** Eq (52) is the energy balance of a harmonic motion
//! at a natural frequency: the cycle means of the potential and the
//! kinetic energy are equal. For Z = Im(Ẑ e^{iθ}), ψ = Im(Ψ̂ e^{iθ}) the
//! cycle means are ⟨Z²⟩ = |Ẑ|²/2, ⟨ψ²⟩ = |Ψ̂|²/2, ⟨Zψ⟩ = Re(Ẑ Ψ̂*)/2 =
//! |Ẑ|² Re(ρ)/2, and ⟨Ż²⟩, ⟨ψ̇²⟩ ω² times those, so
//!
//! ```text
//! K + 2 (ℓrKr − ℓfKf) Re ρ + K_θ |ρ|² = ωn² (M + J |ρ|²)
//! M = [K + K_θ |ρ|² + 2 (ℓrKr − ℓfKf) Re ρ − J ωn² |ρ|²] / ωn²
//! ```
//!
//! i.e. θm²/Zm² = |ρ|² and the signed θm/Zm of the coupling term is Re ρ,
//! the part of the pitch in phase with Z (the quadrature part stores no
//! coupling energy over a cycle). For a normal mode of the undamped stand
//! ρ is real and this is eq (52) exactly; damping makes ρ slightly complex.
//!
//! J, K_θ and the coupling are supplied by the user and held constant,
//! while on a burning motor J and the coupling change (A10 table): the
//! correction is exact only where the supplied values are the stand's.
//! Elsewhere the term (K_θ − J ωn²)|ρ|² carries the error of J ωn², and
//! where the pitch amplitude is large (near the crossing of the two modes)
//! the corrected mass can be much worse than K/ωn²
//! (tests/pitch_correction.rs prints both through a burn).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::phase_tracker::SynchronousDemodulator;

/// The correction's constants, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PitchParams {
    /// K = Kf + Kr [N/m].
    pub k: f64,
    /// K_θ = ℓf²Kf + ℓr²Kr [N·m/rad].
    pub k_pitch: f64,
    /// ℓrKr − ℓfKf [N].
    pub k_coupling: f64,
    /// Pitch inertia J [kg·m²].
    pub pitch_inertia: f64,
    /// Sensor arms ℓf, ℓr [m], ℓf + ℓr > 0.
    pub l_front: f64,
    pub l_rear: f64,
}

/// Eq (52) with the coupling term for the amplitude ratio ρ = Ψ̂/Ẑ
/// [rad/m] at the drive frequency `w` [rad/s].
pub fn corrected_mass(p: &PitchParams, w: f64, rho: Complex<f64>) -> f64 {
    let r2 = rho.norm_sqr();
    let w2 = w * w;
    (p.k + p.k_pitch * r2 + 2.0 * p.k_coupling * rho.re - p.pitch_inertia * w2 * r2) / w2
}

/// Z and ψ from the front and rear sensors.
pub fn translation_and_pitch(p: &PitchParams, z_front: f64, z_rear: f64) -> (f64, f64) {
    let l = p.l_front + p.l_rear;
    (
        (p.l_rear * z_front + p.l_front * z_rear) / l,
        (z_rear - z_front) / l,
    )
}

/// The amplitude measurement and the corrected mass.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PitchCorrection {
    p: PitchParams,
    z: SynchronousDemodulator,
    psi: SynchronousDemodulator,
}

impl PitchCorrection {
    pub fn new(p: PitchParams) -> Self {
        PitchCorrection {
            p,
            z: SynchronousDemodulator::new(),
            psi: SynchronousDemodulator::new(),
        }
    }

    pub fn params(&self) -> &PitchParams {
        &self.p
    }

    /// Adds the sensor signals at time `t` and unwrapped force phase `theta`.
    pub fn update(&mut self, t: f64, theta: f64, z_front: f64, z_rear: f64) {
        let (z, psi) = translation_and_pitch(&self.p, z_front, z_rear);
        self.z.update(t, theta, z);
        self.psi.update(t, theta, psi);
    }

    /// ρ = Ψ̂/Ẑ over the last half cycle; `None` before half a cycle is
    /// seen or while Ẑ = 0.
    pub fn ratio(&self) -> Option<Complex<f64>> {
        if !(self.z.valid && self.psi.valid) {
            return None;
        }
        let z = Complex::new(self.z.i, self.z.q);
        let psi = Complex::new(self.psi.i, self.psi.q);
        (z.norm_sqr() > 0.0).then(|| psi / z)
    }

    /// The corrected mass at the drive frequency `w` [rad/s], once the
    /// amplitudes are measured.
    pub fn mass(&self, w: f64) -> Option<f64> {
        self.ratio().map(|rho| corrected_mass(&self.p, w, rho))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::units::{FT, LBF, SLUG};

    /// The A10 ignition values: M 783.37 slug, J 11,590 slug·ft²,
    /// K 3.72e6 lbf/ft, K_θ 5.92e7 lbf·ft/rad, coupling 7e5 lbf; sensor
    /// arms 1.5 and 0.9 m (unequal, so that Z and ψ are not just the sum
    /// and the difference).
    fn stand() -> (PitchParams, f64) {
        let p = PitchParams {
            k: 3.72e6 * LBF / FT,
            k_pitch: 5.92e7 * LBF * FT,
            k_coupling: 7e5 * LBF,
            pitch_inertia: 11_590.0 * SLUG * FT * FT,
            l_front: 1.5,
            l_rear: 0.9,
        };
        (p, 783.37 * SLUG)
    }

    /// The undamped 2-DOF normal modes: det(K − ω² M) = 0 with
    /// K = [[K, Kc], [Kc, K_θ]], M = diag(M, J); each as (ω, ψ/Z).
    fn normal_modes(p: &PitchParams, m: f64) -> [(f64, f64); 2] {
        let (k, kc, kt, j) = (p.k, p.k_coupling, p.k_pitch, p.pitch_inertia);
        let mat = nalgebra::Matrix2::new(k / m, kc / (m * j).sqrt(), kc / (m * j).sqrt(), kt / j);
        let eig = mat.symmetric_eigen();
        [0, 1].map(|i| {
            let v = eig.eigenvectors.column(i);
            // Back from the mass-normalized coordinates.
            let (z, psi) = (v[0] / m.sqrt(), v[1] / j.sqrt());
            (eig.eigenvalues[i].sqrt(), psi / z)
        })
    }

    #[test]
    fn eq52_with_coupling_is_exact_on_a_normal_mode() {
        let (p, m) = stand();
        for (w, rho) in normal_modes(&p, m) {
            let corrected = corrected_mass(&p, w, Complex::new(rho, 0.0));
            let plain = p.k / (w * w);
            println!(
                "normal mode {:.3} cps, psi/Z = {rho:+.4} rad/m: corrected {:.3e}, K/wn^2 {:+.3e} relative error",
                w / (2.0 * std::f64::consts::PI),
                corrected / m - 1.0,
                plain / m - 1.0
            );
            // 1e-10: rounding of the eigen-solution and of the sums.
            assert!((corrected / m - 1.0).abs() < 1e-10);
            // K/ωn² misses by the pitch mode's share: 2.4 % on the
            // translational mode (10.84 cps), far more on the pitch mode.
            assert!((plain / m - 1.0).abs() > 0.01);
        }
        // Without the coupling term (eq 52 as printed) it is not exact.
        let (w, rho) = normal_modes(&p, m)[0];
        let printed = PitchParams {
            k_coupling: 0.0,
            ..p
        };
        let e = corrected_mass(&printed, w, Complex::new(rho, 0.0)) / m - 1.0;
        println!("eq 52 without the coupling term: {e:+.3e}");
        assert!(e.abs() > 1e-3);
    }

    #[test]
    fn measured_from_the_two_sensors_on_a_normal_mode() {
        // The translational mode as the two sensors see it, lagging the
        // force by 90°, each sensor with its own static offset, sampled
        // every 1 ms over 1 s: the demodulated ratio gives M to 1e-10 (the
        // demodulator is linear and removes a constant offset exactly, so
        // the ratio of two proportional signals is exact to rounding).
        let (p, m) = stand();
        let (w, rho) = normal_modes(&p, m)[0];
        let zm = 1e-3;
        let mut pc = PitchCorrection::new(p);
        let h = 1e-3;
        for k in 0..=1000 {
            let t = k as f64 * h;
            let theta = w * t;
            let z = zm * (theta - std::f64::consts::FRAC_PI_2).sin();
            let psi = rho * z;
            let (zf, zr) = (z - p.l_front * psi + 2e-3, z + p.l_rear * psi - 1e-3);
            pc.update(t, theta, zf, zr);
        }
        let r = pc.ratio().expect("half a cycle seen");
        let mass = pc.mass(w).expect("measured");
        println!(
            "from the sensors: rho = {:.6e} {:+.1e}i (exact {rho:.6e}), mass error {:.2e}",
            r.re,
            r.im,
            mass / m - 1.0
        );
        assert!((mass / m - 1.0).abs() < 1e-10);
        assert!(r.im.abs() < 1e-10 * rho.abs());
    }

    #[test]
    fn sensors_to_translation_and_pitch() {
        let (p, _) = stand();
        let (z, psi) = (0.3, -0.02);
        let (zz, pp) = translation_and_pitch(&p, z - p.l_front * psi, z + p.l_rear * psi);
        // 1e-15: rounding.
        assert!((zz - z).abs() < 1e-15 && (pp - psi).abs() < 1e-15);
    }
}
