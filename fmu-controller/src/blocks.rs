//! Linear blocks of the 1963 control loop (NAVWEPS Report 8354, Figs 7, 13;
//! eqs (37)-(43); Appendix C), as [`numerics::StateSpace`] blocks (exact
//! zero-/first-order-hold stepping):
//!
//! * integrator `K1/s` (Fig. 7, eq 39: K1 = 1 s⁻¹ in the report);
//! * lead compensation `(s+1)²/((s+11)(s+50))` (Fig. 13, DC gain 1/550);
//! * preamp `A1` [A/V] (3 mA/V, Fig. 8);
//! * tachometer minor loop `K4 s(s+1)/(s+2)²` on the drive speed θ' (eq 37).

pub use numerics::{Mat, StateSpace};

/// Integrator `K1/s` (Fig. 7).
pub fn integrator(k1: f64) -> StateSpace {
    StateSpace::new(Mat::zeros(1), vec![1.0], vec![k1], 0.0)
}

/// Lead compensation `(s+1)²/((s+11)(s+50))` (Fig. 13, "determined
/// experimentally"; DC gain 1/550, high-frequency gain 1).
pub fn lead_compensation() -> StateSpace {
    StateSpace::biquad(1.0, 2.0, 1.0, 61.0, 550.0)
}

/// Preamp `i4/e3 = A1` [A/V] (Fig. 8: 3 mA/V).
pub fn preamp(a1: f64) -> StateSpace {
    StateSpace::gain(a1)
}

/// Tachometer minor loop `i7/θ' = K4 s(s+1)/(s+2)²` [A per rad/s] (eq 37,
/// Appendix C: differentiator with filter, lead circuit).
pub fn tach_minor_loop(k4: f64) -> StateSpace {
    StateSpace::biquad(k4, k4, 0.0, 4.0, 4.0)
}
