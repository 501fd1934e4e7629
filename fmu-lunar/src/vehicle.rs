//! The vehicle.
//!
//! Attitude, vehicle 1: eq (8), θ/δ = 0.5/(s(s + 0.5)), i.e. θ'' =
//! 0.5(δ − θ') with δ the commanded rate (proportional rate command, as in
//! the analysis); or the simulator's on-off jets with rate feedback: ±8°/s²
//! while the rate error (δ limited to ±30°/s) − θ' is outside a deadband.
//! Attitude, vehicle 2: the single-axis task of Fig. 12, θ/δ = 2/s², behind
//! the servo τf/(s + τf) or ωf²/(s² + 2·0.7·ωf s + ωf²).
//! Translation: eq (11), xV'' = (1/6) g sin θ (the lunar thrust tilted by θ;
//! eqs (10), (12) are its small-angle form, xV/θ = 5.36/s² in ft).

use crate::params::{G, RATE_COMMAND_BANDWIDTH, SERVO_DAMPING, SINGLE_AXIS_GAIN, THRUST_FRACTION};

/// Eq (8): θ'' for the rate command δ at the rate θ', rad/s².
#[inline]
pub fn rate_command(delta: f64, theta_rate: f64) -> f64 {
    RATE_COMMAND_BANDWIDTH * (delta - theta_rate)
}

/// The on-off jets' firing (−1, 0 or +1) for the rate command δ at the
/// rate θ': the command is limited to ±`max_rate`, and the jets fire
/// against a rate error larger than `deadband`.
#[inline]
pub fn jet_firing(delta: f64, theta_rate: f64, max_rate: f64, deadband: f64) -> f64 {
    let error = delta.clamp(-max_rate, max_rate) - theta_rate;
    if error > deadband {
        1.0
    } else if error < -deadband {
        -1.0
    } else {
        0.0
    }
}

/// Vehicle 2: θ'' = 2 δs for the servo output δs, rad/s².
#[inline]
pub fn single_axis(delta_servo: f64) -> f64 {
    SINGLE_AXIS_GAIN * delta_servo
}

/// First-order servo τf/(s + τf): the output's rate.
#[inline]
pub fn servo_first_order(output: f64, delta: f64, tau_f: f64) -> f64 {
    tau_f * (delta - output)
}

/// Second-order servo ωf²/(s² + 2·0.7·ωf s + ωf²): the output's acceleration.
#[inline]
pub fn servo_second_order(output: f64, output_rate: f64, delta: f64, omega_f: f64) -> f64 {
    omega_f * omega_f * (delta - output) - 2.0 * SERVO_DAMPING * omega_f * output_rate
}

/// Eq (11): the horizontal acceleration (1/6) g sin θ of the lift thrust, m/s².
#[inline]
pub fn thrust_acceleration(theta: f64) -> f64 {
    THRUST_FRACTION * G * theta.sin()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::units::FT;

    #[test]
    fn eq_10_gain_is_5_36_ft_per_s2_per_rad() {
        let k = thrust_acceleration(1e-6) / 1e-6 / FT;
        println!("xV/theta gain {k:.4} ft/s2/rad");
        // Printed 5.36; g/6 = 5.3667 (REFERENCE B4).
        assert!((k - 5.36).abs() < 0.01);
    }

    #[test]
    fn jets_fire_outside_the_deadband_only() {
        let (max, db) = (0.5, 0.01);
        assert_eq!(jet_firing(0.1, 0.0, max, db), 1.0);
        assert_eq!(jet_firing(-0.1, 0.0, max, db), -1.0);
        assert_eq!(jet_firing(0.105, 0.1, max, db), 0.0);
        // The command is limited to the maximum rate.
        assert_eq!(jet_firing(10.0, 0.495, max, db), 0.0);
        assert_eq!(jet_firing(10.0, 0.6, max, db), -1.0);
    }
}
