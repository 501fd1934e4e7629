//! The bridge, the 200-ft cable and the vehicle hanging on it: eqs (1)-(6)
//! and, with the cable modes, (B4)-(B6), in the generalized coordinates
//! q = [xB, φ, h1, h2] (vehicle xV = xB + l φ, small angles):
//!
//!   M q'' = Q − K q − C q',
//!   M = [[mB + mV + mc, mV l + Sc, cx1, cx2],
//!        [mV l + Sc, mV l² + Ic, cφ1, cφ2],
//!        [cx1, cφ1, M11, M12], [cx2, cφ2, M12, M22]]      (cable terms: [`CableModes`])
//!   K = diag(0, T l, modal stiffness),   Q = [F_drive + F_V, l F_V, 0, 0],
//!   C = diag(0, 0, 2 ζc ωᵢ Mᵢᵢ) (the cable's own damping; (B6) has none),
//!
//! F_drive the drive's force on the bridge (eq 4's Kφ φ + Kφ' φ' for an
//! ideal force drive), F_V the horizontal force on the vehicle (the tilted
//! lift thrust and the disturbance). With no mode modelled the cable is
//! massless: eqs (4)-(5). The restoring force is the cable tension's
//! T φ = (5/6) mV g φ, where the report's eq (2) writes mV g φ (REFERENCE
//! B1 caveat; README "Restoring force").
//!
//! The bridge's sensor measures the cable angle at the bridge:
//! φm = φ + Σ kᵢ hᵢ (the modes' slope at z = 0, Appendix B).

use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

use crate::cable::{CableData, CableModes};
use crate::params::LunarParams;

/// The facility's mechanics with its mass matrix inverted once.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Facility {
    /// M⁻¹.
    pub mass_inverse: Matrix4<f64>,
    /// K.
    pub stiffness: Matrix4<f64>,
    /// Modal damping C = diag(0, 0, 2ζc ωᵢ Mᵢᵢ).
    pub damping: Matrix4<f64>,
    /// Sensor slope per modal amplitude kᵢ (0 for a mode not modelled), 1/m.
    pub slope: [f64; 2],
    /// Pendulum length l, m.
    pub length: f64,
    /// The modes (frequencies and coefficients).
    pub modes: CableModes,
}

/// The cable data of the parameters.
pub fn cable_data(p: &LunarParams) -> CableData {
    CableData {
        tension: p.cable_tension(),
        density: p.cable_density,
        length: p.cable_length,
        whiffletree_mass: p.whiffletree_mass,
        link: p.whiffletree_link,
    }
}

impl Facility {
    /// The facility of `p`; `bridge_mass` is the mass on the bridge
    /// coordinate (the bridge, plus the geared motor for a rigid drive).
    pub fn new(p: &LunarParams, bridge_mass: f64) -> Self {
        let n = p.cable_modes.min(2);
        let modes = CableModes::new(&cable_data(p), n);
        let (mv, l) = (p.vehicle_mass, p.cable_length);
        let mut m = Matrix4::identity();
        let (mc, sc, ic) = if n > 0 {
            (modes.added_mass, modes.added_x_phi, modes.added_phi_phi)
        } else {
            (0.0, 0.0, 0.0)
        };
        m[(0, 0)] = bridge_mass + mv + mc;
        m[(0, 1)] = mv * l + sc;
        m[(1, 0)] = m[(0, 1)];
        m[(1, 1)] = mv * l * l + ic;
        let mut k = Matrix4::zeros();
        let mut c = Matrix4::zeros();
        k[(1, 1)] = p.cable_tension() * l;
        let mut slope = [0.0; 2];
        for i in 0..n {
            m[(0, 2 + i)] = modes.x_h[i];
            m[(2 + i, 0)] = modes.x_h[i];
            m[(1, 2 + i)] = modes.phi_h[i];
            m[(2 + i, 1)] = modes.phi_h[i];
            for j in 0..n {
                m[(2 + i, 2 + j)] = modes.h_h[i][j];
                k[(2 + i, 2 + j)] = modes.stiffness[i][j];
            }
            slope[i] = modes.k[i];
            c[(2 + i, 2 + i)] = 2.0 * p.cable_damping * modes.omega[i] * modes.h_h[i][i];
        }
        // M is symmetric positive definite (a kinetic energy), so it inverts.
        let mass_inverse = m.try_inverse().unwrap_or_else(Matrix4::zeros);
        Facility {
            mass_inverse,
            stiffness: k,
            damping: c,
            slope,
            length: l,
            modes,
        }
    }

    /// q'' for the coordinates `q`, their rates `qd`, the drive force on
    /// the bridge and the horizontal force on the vehicle (N).
    #[inline]
    pub fn accelerations(
        &self,
        q: &[f64; 4],
        qd: &[f64; 4],
        drive_force: f64,
        vehicle_force: f64,
    ) -> [f64; 4] {
        let q = Vector4::from_column_slice(q);
        let qd = Vector4::from_column_slice(qd);
        let force = Vector4::new(
            drive_force + vehicle_force,
            self.length * vehicle_force,
            0.0,
            0.0,
        );
        (self.mass_inverse * (force - self.stiffness * q - self.damping * qd)).into()
    }

    /// The cable angle the bridge's sensor measures, φ + Σ kᵢ hᵢ, rad.
    #[inline]
    pub fn measured_angle(&self, q: &[f64; 4]) -> f64 {
        q[1] + self.slope[0] * q[2] + self.slope[1] * q[3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::G;

    #[test]
    fn free_pivot_pendulum_is_eq_3_with_the_cable_tension() {
        // Eqs (1)-(3) with the bridge free (no drive force) and no modes:
        // ω² = (T/(mV l))(1 + mV/mB); the report's mV g for T gives its (3).
        let p = LunarParams::DEFAULT;
        let f = Facility::new(&p, p.bridge_mass);
        // With K = diag(0, T l): ω² is the nonzero eigenvalue of M⁻¹K.
        let w2 = (f.mass_inverse * f.stiffness)[(1, 1)];
        let expected = p.cable_tension() / (p.vehicle_mass * p.cable_length)
            * (1.0 + p.vehicle_mass / p.bridge_mass);
        let report = G / p.cable_length * (1.0 + p.vehicle_mass / p.bridge_mass);
        println!(
            "free-pivot pendulum {:.4} rad/s (eq 3 with T = (5/6) mV g; with mV g {:.4} rad/s; fixed pivot sqrt(g/l) {:.4})",
            w2.sqrt(),
            report.sqrt(),
            (G / p.cable_length).sqrt()
        );
        assert!((w2 / expected - 1.0).abs() < 1e-12);
    }
}
