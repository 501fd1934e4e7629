//! Structural dynamics of the thrust stand.
//!
//! 1-DOF: eq (4) with the burning mass of eq (29),
//!   M(t) Z'' + C(t) Z' + K Z = F.
//! 2-DOF: eqs (47)-(50) in the Appendix B form (54)-(55),
//!   M Z'' = F − (Kf+Kr)Z − (Cf+Cr)Z' − (ℓrKr−ℓfKf)ψ − (ℓrCr−ℓfCf)ψ'
//!   J ψ'' = Mψ − (ℓf²Kf+ℓr²Kr)ψ − (ℓf²Cf+ℓr²Cr)ψ' − (ℓrKr−ℓfKf)Z − (ℓrCr−ℓfCf)Z'
//! with every coefficient except Kf+Kr and K_θ varying linearly over the
//! burn (A10 table). F is the total vertical force, Mψ the pitching moment.

use crate::mass::{burn_at, burn_fraction};
use crate::params::{Dof, StandParams};

/// The structural coefficients at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// M(t), kg.
    pub mass: f64,
    /// Kf + Kr, N/m.
    pub k: f64,
    /// Cf + Cr (1-DOF: C), N·s/m.
    pub c: f64,
    /// J(t), kg·m² (unused in 1-DOF).
    pub inertia: f64,
    /// ℓf²Kf + ℓr²Kr, N·m/rad.
    pub k_pitch: f64,
    /// ℓf²Cf + ℓr²Cr, N·m·s/rad.
    pub c_pitch: f64,
    /// ℓrKr − ℓfKf, N.
    pub k_coupling: f64,
    /// ℓrCr − ℓfCf, N·s.
    pub c_coupling: f64,
}

/// The coefficients at time `t`, evaluated from the burn schedule.
#[inline]
pub fn coefficients(p: &StandParams, t: f64) -> Coefficients {
    let s = burn_fraction(t, p.t_ignition, p.t_burn);
    let mass = burn_at(p, t, s);
    match p.dof {
        Dof::One => Coefficients {
            mass,
            k: p.k,
            c: p.damping.at(s),
            inertia: 1.0,
            k_pitch: 0.0,
            c_pitch: 0.0,
            k_coupling: 0.0,
            c_coupling: 0.0,
        },
        Dof::Two => {
            let c = &p.two_dof;
            Coefficients {
                mass,
                k: p.k,
                c: c.cf_plus_cr.at(s),
                inertia: c.inertia_pitch.at(s),
                k_pitch: c.k_pitch,
                c_pitch: c.lf2cf_plus_lr2cr.at(s),
                k_coupling: c.lrkr_minus_lfkf.at(s),
                c_coupling: c.lrcr_minus_lfcf.at(s),
            }
        }
    }
}

/// Vertical acceleration Z'' of the 1-DOF stand, eq (4)/(29).
#[inline]
pub fn one_dof(c: &Coefficients, z: f64, z_rate: f64, force: f64) -> f64 {
    (force - c.k * z - c.c * z_rate) / c.mass
}

/// (Z'', ψ'') of the 2-DOF stand, eqs (54)-(55).
#[inline]
pub fn two_dof(
    c: &Coefficients,
    z: f64,
    z_rate: f64,
    pitch: f64,
    pitch_rate: f64,
    force: f64,
    moment: f64,
) -> (f64, f64) {
    let z_acc = (force - c.k * z - c.c * z_rate - c.k_coupling * pitch - c.c_coupling * pitch_rate)
        / c.mass;
    let pitch_acc = (moment
        - c.k_pitch * pitch
        - c.c_pitch * pitch_rate
        - c.k_coupling * z
        - c.c_coupling * z_rate)
        / c.inertia;
    (z_acc, pitch_acc)
}
