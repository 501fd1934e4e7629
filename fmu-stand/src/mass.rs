//! Burning mass schedule M(t) of eqs (2)-(3) and (29), and the Appendix B
//! rule that every variable coefficient varies linearly from ignition to
//! burnout (A10 table), plus the optional mass step of the Fig. 30
//! rocket-motor-lag experiment.

use crate::params::StandParams;

/// Burn fraction s(t): 0 before ignition, linear to 1 over `t_burn`, 1 after.
#[inline]
pub fn burn_fraction(t: f64, t_ignition: f64, t_burn: f64) -> f64 {
    ((t - t_ignition) / t_burn).clamp(0.0, 1.0)
}

/// The burn schedule: M(t) = mass_live → mass_burnout linearly over the
/// burn, plus `mass_step` from `t_mass_step` on (if non-zero).
#[inline]
pub fn burn(p: &StandParams, t: f64) -> f64 {
    burn_at(p, t, burn_fraction(t, p.t_ignition, p.t_burn))
}

/// [`burn`] at time `t` with its burn fraction `s` = s(t) already known.
#[inline]
pub fn burn_at(p: &StandParams, t: f64, s: f64) -> f64 {
    let m = p.mass_live + (p.mass_burnout - p.mass_live) * s;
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
