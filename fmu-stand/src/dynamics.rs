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
    coefficients_at(p, s, burn_at(p, t, s))
}

/// The coefficients at burned-mass fraction `s` with the vibrating mass
/// `mass` (M(t), which the mass step moves alone).
#[inline]
pub fn coefficients_at(p: &StandParams, s: f64, mass: f64) -> Coefficients {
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
/// its two modes).
///
/// With x = ω², each entry of the 2×2 system at s = jω is P(x) + jωQ(x)
/// with real polynomials P, Q, and so are the determinant and the sensor's
/// numerator N = 2·a22 − (ℓr − ℓf)·a12. Re H = Re(N·conj(det))/|det|² has
/// the sign of R(x) = Pn·Pd + x·Qn·Qd, a cubic in x: between the zeros of
/// R' it is monotone, so each of those (at most three) pieces holds at
/// most one crossing, which bisection on Re H itself then locates to the
/// last bit (a double zero, where Re H touches 0 without crossing, is no
/// lock point).
pub fn lock_points(c: &Coefficients, l_front: f64, l_rear: f64, w_lo: f64, w_hi: f64) -> Vec<f64> {
    if w_lo.is_nan() || w_hi.is_nan() || w_lo >= w_hi {
        return Vec::new();
    }
    // Polynomials in x, lowest degree first: P + jωQ of a11, a12, a22.
    let mul = |a: &[f64], b: &[f64]| -> [f64; 4] {
        let mut out = [0.0; 4];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    };
    let (p11, q11) = ([c.k, -c.mass], [c.c]);
    let (p12, q12) = ([c.k_coupling], [c.c_coupling]);
    let (p22, q22) = ([c.k_pitch, -c.inertia], [c.c_pitch]);
    // det = a11·a22 − a12²: Pd = P11P22 − xQ11Q22 − P12² + xQ12²,
    // Qd = P11Q22 + Q11P22 − 2P12Q12.
    let (a, b) = (mul(&p11, &p22), mul(&q11, &q22));
    let q2 = q12[0] * q12[0] - b[0];
    let pd = [a[0] - p12[0] * p12[0], a[1] + q2, a[2]];
    let (a, b) = (mul(&p11, &q22), mul(&q11, &p22));
    let qd = [a[0] + b[0] - 2.0 * p12[0] * q12[0], a[1] + b[1]];
    let delta = l_rear - l_front;
    let pn = [2.0 * p22[0] - delta * p12[0], 2.0 * p22[1]];
    let qn = 2.0 * q22[0] - delta * q12[0];
    // R(x) = Pn·Pd + x·Qn·Qd.
    let r = {
        let mut r = mul(&pn, &pd);
        r[1] += qn * qd[0];
        r[2] += qn * qd[1];
        r
    };
    // Zeros of R' = r1 + 2r2·x + 3r3·x² in (w_lo², w_hi²), as frequencies.
    let mut cuts = vec![w_lo];
    let (qa, qb, qc) = (3.0 * r[3], 2.0 * r[2], r[1]);
    let mut stationary = Vec::new();
    if qa != 0.0 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc > 0.0 {
            // The cancellation-free pair of roots.
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            stationary.push(q / qa);
            if q != 0.0 {
                stationary.push(qc / q);
            }
        }
    } else if qb != 0.0 {
        stationary.push(-qc / qb);
    }
    stationary.sort_by(f64::total_cmp);
    for x in stationary {
        let w = x.max(0.0).sqrt();
        if w > w_lo && w < w_hi {
            cuts.push(w);
        }
    }
    cuts.push(w_hi);
    // 90° lag: Re H = 0 with Im H < 0.
    let re = |w: f64| sensor_response(c, l_front, l_rear, w).re;
    let mut out = Vec::new();
    for piece in cuts.windows(2) {
        let Some(w) = bisect_sign_change(re, piece[0], piece[1]) else {
            continue;
        };
        if sensor_response(c, l_front, l_rear, w).im < 0.0 {
            out.push(w);
        }
    }
    out
}

/// The zero of `f` in [lo, hi] where its sign changes there, bisected to
/// the last bit of the bracket (the bracket's midpoint); `None` if the
/// signs at the ends agree.
pub fn bisect_sign_change(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let (mut lo, mut hi) = (lo, hi);
    let mut flo = f(lo);
    if flo.signum() == f(hi).signum() {
        return None;
    }
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if fm.signum() == flo.signum() {
            (lo, flo) = (mid, fm);
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}
