//! Structural dynamics of the thrust stand.
//!
//! 1-DOF: eq (4) with the burning mass of eq (29),
//!   M(t) Z'' + C(t) Z' + K Z = F.
//! 2-DOF: eqs (47)-(50) in the Appendix B form (54)-(55),
//!   M Z'' = F − (Kf+Kr)Z − (Cf+Cr)Z' − (ℓrKr−ℓfKf)ψ − (ℓrCr−ℓfCf)ψ'
//!   J ψ'' = Mψ − (ℓf²Kf+ℓr²Kr)ψ − (ℓf²Cf+ℓr²Cr)ψ' − (ℓrKr−ℓfKf)Z − (ℓrCr−ℓfCf)Z'
//! with every coefficient except Kf+Kr and K_θ varying linearly from
//! ignition to burnout (A10 table) in the burned-mass fraction, so they
//! follow the mass. F is the total vertical force, Mψ the pitching moment.

use crate::mass::{burn_at, burned_fraction};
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

/// The coefficients at time `t`, evaluated from the burn schedule: each
/// linear in the burned-mass fraction (the mass step moves the mass only).
#[inline]
pub fn coefficients(p: &StandParams, t: f64) -> Coefficients {
    let s = burned_fraction(p, t);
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

/// Steady-state response of the summed sensor z_front + z_rear to a unit
/// vertical force at ω (rad/s), with the coefficients frozen: the 2×2
/// complex system of eqs (54)-(55) at s = jω (1-DOF, whose pitch terms
/// are zero: 2·Z/F).
pub fn sensor_response(
    c: &Coefficients,
    l_front: f64,
    l_rear: f64,
    w: f64,
) -> nalgebra::Complex<f64> {
    use nalgebra::Complex;
    let s = Complex::new(0.0, w);
    let a11 = Complex::new(c.k - c.mass * w * w, 0.0) + s * c.c;
    let a12 = Complex::new(c.k_coupling, 0.0) + s * c.c_coupling;
    let a22 = Complex::new(c.k_pitch - c.inertia * w * w, 0.0) + s * c.c_pitch;
    let det = a11 * a22 - a12 * a12;
    let z = a22 / det;
    let pitch = -a12 / det;
    2.0 * z + (l_rear - l_front) * pitch
}

/// The drive frequencies (rad/s, ascending) in [w_lo, w_hi] at which the
/// summed sensor lags the force by exactly 90° with the coefficients frozen:
/// the points a phase-locked loop on z_sensor can hold. 1-DOF has one, ωn;
/// a coupled 2-DOF stand can have one or three (either side of and between
/// its two modes). Found on a 4000-point grid and refined by bisection.
pub fn lock_points(c: &Coefficients, l_front: f64, l_rear: f64, w_lo: f64, w_hi: f64) -> Vec<f64> {
    const GRID: usize = 4000;
    // 90° lag: Re H = 0 with Im H < 0.
    let re = |w: f64| sensor_response(c, l_front, l_rear, w).re;
    let at = |i: usize| w_lo + (w_hi - w_lo) * i as f64 / GRID as f64;
    let mut out = Vec::new();
    let (mut a, mut fa) = (at(0), re(at(0)));
    for i in 1..=GRID {
        let b = at(i);
        let fb = re(b);
        if fa.signum() != fb.signum() {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let fm = re(mid);
                if fm.signum() == flo.signum() {
                    (lo, flo) = (mid, fm);
                } else {
                    hi = mid;
                }
            }
            let w = 0.5 * (lo + hi);
            if sensor_response(c, l_front, l_rear, w).im < 0.0 {
                out.push(w);
            }
        }
        (a, fa) = (b, fb);
    }
    out
}
