//! Electrodynamic shaker, the report's recommended force generator (A8:
//! "response times ÷ 10"): constant force amplitude F = F0 sin θ (eq 13 with
//! the phase θ = ∫ω dt of eq 29), and a first-order frequency response
//! ω' = (ω_cmd − ω)/τ with τ = 0.01 s, ten times faster than the 0.1 s
//! power-train lags of eqs (32)-(33).

/// Rate of change of the shaker's frequency, rad/s².
#[inline]
pub fn shaker_rate(omega: f64, command: f64, time_constant: f64) -> f64 {
    (command - omega) / time_constant
}

/// Shaker force F0 sin θ, N (`sin_theta` = sin θ).
#[inline]
pub fn shaker_force(amplitude: f64, sin_theta: f64) -> f64 {
    amplitude * sin_theta
}
