//! The cable's vibration modes, Appendix B (B1)-(B6).
//!
//! (B1) y = h sin(k a t) sin(k z), a² = T/(w'/g), z from the bridge;
//! (B2) the whiffletree at z = l: m_w y_tt = −T y_z − (T/d) y;
//! (B3) (−m_w k² a² + T/d) tan(k l) = −T k, solved here for its first two
//!      roots k1, k2 (ω = k a);
//! (B4)-(B6) the Lagrange equations of bridge, pendulum and mode: the
//!      kinetic energy of the cable, (1/2)(w'/g) ∫₀ˡ (Σ ḣᵢ sin kᵢz + ẋB +
//!      z φ̇)² dz, and of the whiffletree, (1/2) m_w (Σ ḣᵢ sin kᵢl + ẋB +
//!      l φ̇)², give the added masses and couplings; the modal stiffness is
//!      the strain energy T ∫ y_z² dz + (T/d) y(l)² (= Rayleigh's M ω², as
//!      in the report's 206). All integrals are in closed form.
//!
//! The bridge's cable-angle sensor sees the slope at z = 0: y_z(0) = Σ kᵢ hᵢ.

use serde::{Deserialize, Serialize};

/// The cable and whiffletree data (Appendix B), SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableData {
    /// Tension T, N.
    pub tension: f64,
    /// Mass per length w'/g, kg/m.
    pub density: f64,
    /// Length l' from the bridge to the whiffletree, m.
    pub length: f64,
    /// Whiffletree mass m_w, kg.
    pub whiffletree_mass: f64,
    /// Whiffletree-to-vehicle link d, m.
    pub link: f64,
}

impl CableData {
    /// Wave speed a = √(T/(w'/g)), m/s.
    pub fn wave_speed(&self) -> f64 {
        (self.tension / self.density).sqrt()
    }

    /// (B3) multiplied by cos(k l) (no poles): (−m_w k² a² + T/d) sin(k l) + T k cos(k l).
    pub fn b3(&self, k: f64) -> f64 {
        let a2 = self.tension / self.density;
        let (s, c) = (k * self.length).sin_cos();
        (-self.whiffletree_mass * k * k * a2 + self.tension / self.link) * s + self.tension * k * c
    }

    /// The first `n` positive roots of (B3), 1/m, by a scan in steps of
    /// π/(400 l) and bisection.
    pub fn wave_numbers(&self, n: usize) -> Vec<f64> {
        let dk = std::f64::consts::PI / (400.0 * self.length);
        let mut roots = Vec::with_capacity(n);
        let mut k0 = 0.5 * dk;
        let mut f0 = self.b3(k0);
        while roots.len() < n {
            let k1 = k0 + dk;
            let f1 = self.b3(k1);
            if f0 == 0.0 {
                roots.push(k0);
            } else if f0 * f1 < 0.0 {
                let (mut lo, mut hi, mut flo) = (k0, k1, f0);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    let fm = self.b3(mid);
                    if fm * flo <= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                        flo = fm;
                    }
                    if hi - lo <= 1e-15 * hi {
                        break;
                    }
                }
                roots.push(0.5 * (lo + hi));
            }
            k0 = k1;
            f0 = f1;
        }
        roots
    }
}

/// The first `n` cable modes and their Lagrange coefficients (B4)-(B6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CableModes {
    /// Wave numbers kᵢ from (B3), 1/m (the sensor slope per unit hᵢ).
    pub k: Vec<f64>,
    /// Mode frequencies kᵢ a (uncoupled, vehicle and bridge fixed), rad/s.
    pub omega: Vec<f64>,
    /// Cable + whiffletree mass added to the bridge coordinate (B4: 11.2 slug), kg.
    pub added_mass: f64,
    /// Added x-φ coupling (B4/B5: 1736 slug·ft), kg·m.
    pub added_x_phi: f64,
    /// Added φ-φ inertia (B5: 314,400 slug·ft²), kg·m².
    pub added_phi_phi: f64,
    /// x-hᵢ couplings (B4/B6: 4.14 slug), kg.
    pub x_h: Vec<f64>,
    /// φ-hᵢ couplings (B5/B6: 516 slug·ft), kg·m.
    pub phi_h: Vec<f64>,
    /// Modal mass matrix hᵢ-hⱼ (B6: 2.70 slug), kg.
    pub h_h: Vec<Vec<f64>>,
    /// Modal stiffness matrix (B6: 206 lb/ft), N/m.
    pub stiffness: Vec<Vec<f64>>,
}

/// ∫₀ˡ sin(p z) sin(q z) dz.
fn int_sin_sin(p: f64, q: f64, l: f64) -> f64 {
    let d = p - q;
    let s = p + q;
    let first = if d.abs() < 1e-12 * s {
        0.5 * l
    } else {
        (d * l).sin() / (2.0 * d)
    };
    first - (s * l).sin() / (2.0 * s)
}

/// ∫₀ˡ cos(p z) cos(q z) dz.
fn int_cos_cos(p: f64, q: f64, l: f64) -> f64 {
    let d = p - q;
    let s = p + q;
    let first = if d.abs() < 1e-12 * s {
        0.5 * l
    } else {
        (d * l).sin() / (2.0 * d)
    };
    first + (s * l).sin() / (2.0 * s)
}

impl CableModes {
    /// The first `n` modes of the cable described by `c`.
    pub fn new(c: &CableData, n: usize) -> Self {
        let l = c.length;
        let rho = c.density;
        let mw = c.whiffletree_mass;
        let k = if n == 0 {
            Vec::new()
        } else {
            c.wave_numbers(n)
        };
        let a = c.wave_speed();
        let omega = k.iter().map(|k| k * a).collect();
        let end: Vec<f64> = k.iter().map(|k| (k * l).sin()).collect();
        let x_h = k
            .iter()
            .zip(&end)
            .map(|(k, e)| rho * (1.0 - (k * l).cos()) / k + mw * e)
            .collect();
        let phi_h = k
            .iter()
            .zip(&end)
            .map(|(k, e)| rho * (e / (k * k) - l * (k * l).cos() / k) + mw * l * e)
            .collect();
        let h_h = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| rho * int_sin_sin(k[i], k[j], l) + mw * end[i] * end[j])
                    .collect()
            })
            .collect();
        let stiffness = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        c.tension * k[i] * k[j] * int_cos_cos(k[i], k[j], l)
                            + c.tension / c.link * end[i] * end[j]
                    })
                    .collect()
            })
            .collect();
        CableModes {
            k,
            omega,
            added_mass: rho * l + mw,
            added_x_phi: rho * l * l / 2.0 + mw * l,
            added_phi_phi: rho * l * l * l / 3.0 + mw * l * l,
            x_h,
            phi_h,
            h_h,
            stiffness,
        }
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.k.len()
    }

    /// Whether no mode is modelled.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::LunarParams;
    use fmi2::units::{FT, LBF, SLUG};

    fn report_cable() -> CableData {
        let p = LunarParams::DEFAULT;
        CableData {
            tension: p.cable_tension(),
            density: p.cable_density,
            length: p.cable_length,
            whiffletree_mass: p.whiffletree_mass,
            link: p.whiffletree_link,
        }
    }

    #[test]
    fn b3_roots_give_the_printed_first_mode() {
        let c = report_cable();
        let m = CableModes::new(&c, 2);
        let (k1, k2) = (m.k[0] * FT, m.k[1] * FT);
        println!(
            "a = {:.1} ft/s; k1 = {k1:.5}/ft, omega1 = {:.3} rad/s; k2 = {k2:.5}/ft, omega2 = {:.3} rad/s",
            c.wave_speed() / FT,
            m.omega[0],
            m.omega[1]
        );
        // REFERENCE B3: a = 579.4 ft/s, k1 = 0.01503/ft (printed 0.015),
        // ω1 = 8.71 (printed 8.72), k2 = 0.02518/ft, ω2 = 14.59; the
        // tolerances are the printed digits.
        assert!((c.wave_speed() / FT - 579.4).abs() < 0.1);
        assert!((k1 - 0.01503).abs() < 0.00001);
        assert!((m.omega[0] - 8.72).abs() / 8.72 < 0.005);
        assert!((k2 - 0.02518).abs() < 0.00001);
        assert!((m.omega[1] - 14.59).abs() < 0.01);
        for k in &m.k {
            assert!(c.b3(*k).abs() < 1e-9 * c.tension * k);
        }
    }

    #[test]
    fn lagrange_coefficients_reproduce_b4_to_b6() {
        let m = CableModes::new(&report_cable(), 2);
        let slug_ft = SLUG * FT;
        let got = [
            ("11.2 (B4 xB'')", m.added_mass / SLUG, 11.2),
            ("1736 (B4/B5 x-phi)", m.added_x_phi / slug_ft, 1736.0),
            (
                "314,400 (B5 phi'')",
                m.added_phi_phi / (slug_ft * FT),
                314_400.0,
            ),
            ("4.14 (B4/B6 x-h)", m.x_h[0] / SLUG, 4.14),
            ("516 (B5/B6 phi-h)", m.phi_h[0] / slug_ft, 516.0),
            ("2.70 (B6 h'')", m.h_h[0][0] / SLUG, 2.70),
            ("206 (B6 h)", m.stiffness[0][0] / (LBF / FT), 206.0),
        ];
        for (name, v, printed) in got {
            println!("{name}: {v:.4}");
            // The report evaluates them at k = 0.015 and rounds sin 3 to
            // 0.139; REFERENCE B3 finds the printed values within 1.1 %
            // (4.14 vs 4.17); 1.5 % covers k1 = 0.01503 as well.
            assert!((v - printed).abs() / printed < 0.015, "{name}: {v}");
        }
    }

    #[test]
    fn modal_stiffness_is_rayleighs_and_the_modes_are_orthogonal() {
        let m = CableModes::new(&report_cable(), 2);
        for i in 0..2 {
            let w2 = m.stiffness[i][i] / m.h_h[i][i];
            println!(
                "mode {i}: sqrt(K/M) = {:.6}, k a = {:.6}",
                w2.sqrt(),
                m.omega[i]
            );
            // Exact modes: the Rayleigh quotient is the eigenvalue (rounding only).
            assert!((w2.sqrt() / m.omega[i] - 1.0).abs() < 1e-9);
        }
        println!(
            "M12 = {:.3e} kg, K12 = {:.3e} N/m",
            m.h_h[0][1], m.stiffness[0][1]
        );
        // (B2) is a Sturm-Liouville problem with the whiffletree in the
        // weight: the modes are orthogonal in mass and stiffness.
        assert!(m.h_h[0][1].abs() < 1e-9 * m.h_h[0][0]);
        assert!(m.stiffness[0][1].abs() < 1e-9 * m.stiffness[0][0]);
    }
}
