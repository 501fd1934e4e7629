//! The pilot transfer functions of Adams & Goode (1969) as state-space
//! blocks (REFERENCE B4, B6): the inner attitude pilot of eq (9)
//! `K(1 + T s)/(s + p)²`, the single-loop pilot of Fig. 12 (the same form)
//! and the outer translation pilot's lag `1/(1 + Tl s)` of eq (14).
//!
//! The blocks are `numerics::StateSpace`, stepped exactly for an input
//! constant or linear over a step.

pub use numerics::{Mat, StateSpace};

/// `K (1 + T s)/(s + p)²` in controllable canonical form: states (w, w')
/// with w'' + 2p w' + p² w = u, output K (w + T w'). Strictly proper.
pub fn lead_double_pole(gain: f64, lead: f64, pole: f64) -> StateSpace {
    StateSpace::biquad(0.0, gain * lead, gain, 2.0 * pole, pole * pole)
}

/// `1/(1 + Tl s)`; the unit gain (no state) for `Tl = 0`.
pub fn lag(tl: f64) -> StateSpace {
    if tl == 0.0 {
        StateSpace::gain(1.0)
    } else {
        StateSpace::first_order_lag(tl)
    }
}

/// A first-order servo `τf/(s + τf)` (Fig. 12a).
pub fn first_order_servo(tau_f: f64) -> StateSpace {
    StateSpace::first_order_lag(1.0 / tau_f)
}

/// A second-order servo `ωf²/(s² + 2ζf ωf s + ωf²)` (Fig. 12a, ζf = 0.7).
pub fn second_order_servo(omega_f: f64, zeta_f: f64) -> StateSpace {
    StateSpace::second_order_lag(omega_f, zeta_f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DC gains and high-frequency behaviour from the frequency response.
    #[test]
    fn blocks_have_their_transfer_functions() {
        let p = lead_double_pole(95.5, 0.415, 6.0);
        let (m, _) = p.frequency_response(1e-9);
        assert!((m - 95.5 / 36.0).abs() < 1e-9);
        // At ω = 2: |K(1 + 2jT)| / |(2j + 6)²| = K √(1 + 4T²)/40.
        let (m, ph) = p.frequency_response(2.0);
        let want = 95.5 * (1.0 + 4.0 * 0.415f64.powi(2)).sqrt() / 40.0;
        assert!((m - want).abs() < 1e-12 * want, "{m} vs {want}");
        let want_ph = (2.0 * 0.415f64).atan() - 2.0 * (2.0f64 / 6.0).atan();
        assert!((ph - want_ph).abs() < 1e-12);
        let (m, ph) = second_order_servo(10.0, 0.7).frequency_response(10.0);
        assert!((m - 1.0 / 1.4).abs() < 1e-12 && (ph + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let (m, _) = first_order_servo(4.0).frequency_response(4.0);
        assert!((m - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(lag(0.0).order(), 0);
    }
}
