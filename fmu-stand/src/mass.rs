//! Burning mass schedule M(t) of eqs (2)-(3) and (29): the propellant
//! mass_live − mass_burnout burns over `t_burn` with a linear or tabulated
//! profile, optionally losing a chunk (irregular burning); every variable
//! coefficient follows the burned-mass fraction linearly (Appendix B, A10
//! table: linear from ignition to burnout, which for the linear profile is
//! linear in time). Plus the optional mass step of the Fig. 30
//! rocket-motor-lag experiment, which moves the mass only.

use crate::params::{BurnProfile, StandParams};

/// Burn time fraction τ(t): 0 before ignition, linear to 1 over `t_burn`, 1 after.
#[inline]
pub fn burn_fraction(t: f64, t_ignition: f64, t_burn: f64) -> f64 {
    ((t - t_ignition) / t_burn).clamp(0.0, 1.0)
}

/// Remaining propellant fraction r(τ) of the profile (no chunk), τ ∈ [0, 1]:
/// 1 − τ, or the table's monotone cubic.
#[inline]
pub fn remaining_propellant(profile: &BurnProfile, tau: f64) -> f64 {
    match profile {
        BurnProfile::Linear => 1.0 - tau,
        BurnProfile::Tabulated(table) => pchip(table, tau),
    }
}

/// Burned-mass fraction b(t) = (mass_live − M(t))/(mass_live − mass_burnout)
/// without the mass step: 0 before ignition, 1 after burnout.
///
/// The chunk removes `chunk_fraction` of the propellant linearly over
/// [tc, te] = [`chunk_time`, `chunk_time` + `chunk_duration`] on top of the
/// profile; from te on, the propellant left is the profile's scaled by
/// (r(te) − f)/r(te), so it still reaches 0 at burnout.
#[inline(always)]
pub fn burned_fraction(p: &StandParams, t: f64) -> f64 {
    // The linear profile before any chunk (or without one) inline; the
    // rest in a function of its own.
    if let BurnProfile::Linear = p.burn_profile {
        if p.chunk_fraction == 0.0 || t <= p.chunk_time {
            return burn_fraction(t, p.t_ignition, p.t_burn);
        }
    }
    burned_fraction_profile(p, t)
}

/// [`burned_fraction`] for any profile and chunk.
fn burned_fraction_profile(p: &StandParams, t: f64) -> f64 {
    let tau = burn_fraction(t, p.t_ignition, p.t_burn);
    if p.chunk_fraction == 0.0 || t <= p.chunk_time {
        return match &p.burn_profile {
            BurnProfile::Linear => tau,
            profile => 1.0 - remaining_propellant(profile, tau),
        };
    }
    let f = p.chunk_fraction;
    let r = remaining_propellant(&p.burn_profile, tau);
    let t_end = p.chunk_time + p.chunk_duration;
    let left = if t < t_end {
        r - f * (t - p.chunk_time) / p.chunk_duration
    } else {
        let r_end = remaining_propellant(
            &p.burn_profile,
            burn_fraction(t_end, p.t_ignition, p.t_burn),
        );
        r * ((r_end - f) / r_end)
    };
    1.0 - left
}

/// The burn schedule M(t): mass_live → mass_burnout with the burned-mass
/// fraction, plus `mass_step` from `t_mass_step` on (if non-zero).
#[inline]
pub fn burn(p: &StandParams, t: f64) -> f64 {
    burn_at(p, t, burned_fraction(p, t))
}

/// [`burn`] at time `t` with its burned-mass fraction `b` = b(t) already known.
#[inline]
pub fn burn_at(p: &StandParams, t: f64, b: f64) -> f64 {
    let m = p.mass_live + (p.mass_burnout - p.mass_live) * b;
    if p.mass_step != 0.0 && t >= p.t_mass_step {
        m + p.mass_step
    } else {
        m
    }
}

/// Undamped natural frequency ωn(t) = sqrt(K / M(t)), eq (3).
pub fn omega_n(p: &StandParams, t: f64) -> f64 {
    (p.k / burn(p, t)).sqrt()
}

/// Monotone piecewise-cubic Hermite interpolation (PCHIP, Fritsch–Carlson
/// with the Fritsch–Butland harmonic-mean slopes, as SciPy's
/// `PchipInterpolator`) through (0, 1), (0.1, table[0]) … (0.9, table[8]),
/// (1, 0), at τ ∈ [0, 1]. Monotone data give a monotone curve without
/// overshoot, and the burn rate is continuous.
fn pchip(table: &[f64; 9], tau: f64) -> f64 {
    let y = |i: usize| match i {
        0 => 1.0,
        10 => 0.0,
        _ => table[i - 1],
    };
    // Secant over interval i, per interval (uniform spacing 0.1).
    let delta = |i: usize| y(i + 1) - y(i);
    let slope = |i: usize| -> f64 {
        let end = |d0: f64, d1: f64| {
            let d = 0.5 * (3.0 * d0 - d1);
            if d * d0 <= 0.0 {
                0.0
            } else if d0.signum() != d1.signum() && d.abs() > 3.0 * d0.abs() {
                3.0 * d0
            } else {
                d
            }
        };
        match i {
            0 => end(delta(0), delta(1)),
            10 => end(delta(9), delta(8)),
            _ => {
                let (a, b) = (delta(i - 1), delta(i));
                if a * b <= 0.0 {
                    0.0
                } else {
                    2.0 * a * b / (a + b)
                }
            }
        }
    };
    let x = 10.0 * tau.clamp(0.0, 1.0);
    let i = (x.floor() as usize).min(9);
    let s = x - i as f64;
    // Hermite basis with h00 + h01 = 1 folded in: y(i) + Δ·h01 + …, so a
    // flat segment (Δ = 0, zero slopes) is constant to the last bit.
    let (s2, s3) = (s * s, s * s * s);
    let h01 = 3.0 * s2 - 2.0 * s3;
    let h10 = s3 - 2.0 * s2 + s;
    let h11 = s3 - s2;
    y(i) + delta(i) * h01 + h10 * slope(i) + h11 * slope(i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{BURN_TABLE_LINEAR, BURN_TABLE_PROGRESSIVE, BURN_TABLE_REGRESSIVE};

    #[test]
    fn schedule_is_constant_linear_constant() {
        let p = StandParams::DEFAULT;
        let mid = p.t_ignition + 0.5 * p.t_burn;
        assert_eq!(burn(&p, 0.0), p.mass_live);
        assert_eq!(burn(&p, p.t_ignition), p.mass_live);
        assert!((burn(&p, mid) - 0.5 * (p.mass_live + p.mass_burnout)).abs() < 1e-9);
        assert_eq!(burn(&p, p.t_ignition + p.t_burn + 10.0), p.mass_burnout);
    }

    #[test]
    fn mass_step_applies_from_its_time() {
        let mut p = StandParams::DEFAULT;
        p.t_ignition = 1e6;
        p.mass_step = -583.8; // 40 slug
        p.t_mass_step = 1.0;
        assert_eq!(burn(&p, 0.999), p.mass_live);
        assert_eq!(burn(&p, 1.0), p.mass_live - 583.8);
    }

    #[test]
    fn pchip_passes_the_points_and_keeps_linear_data_linear() {
        for table in [BURN_TABLE_PROGRESSIVE, BURN_TABLE_REGRESSIVE] {
            let profile = BurnProfile::Tabulated(table);
            assert_eq!(remaining_propellant(&profile, 0.0), 1.0);
            assert_eq!(remaining_propellant(&profile, 1.0), 0.0);
            for (i, r) in table.iter().enumerate() {
                let at = remaining_propellant(&profile, (i + 1) as f64 / 10.0);
                // 0.1·(i+1) is not exact in binary: a few ulps of τ.
                assert!((at - r).abs() < 1e-15, "{at} vs {r}");
            }
        }
        let linear = BurnProfile::Tabulated(BURN_TABLE_LINEAR);
        let worst = (0..=10_000)
            .map(|k| {
                let tau = k as f64 / 10_000.0;
                (remaining_propellant(&linear, tau) - (1.0 - tau)).abs()
            })
            .fold(0.0, f64::max);
        println!("linear table vs 1 - tau: max difference {worst:.2e}");
        // The table's decimals are rounded to doubles (1 ulp of 1 = 2.2e-16).
        assert!(worst <= 1e-15);
    }
}
