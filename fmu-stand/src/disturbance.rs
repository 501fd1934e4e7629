//! Disturbances: the jetavator force of eq (74), F1 = 10,000 sin ω1t lbf
//! (sinusoidal, triangular or square, Appendix A), applied as in eqs
//! (54)-(55): subtracted from the vertical force and, with the arm
//! (ℓr + ℓj), from the pitching moment.

use serde::{Deserialize, Serialize};

/// Jetavator waveform (FMU parameter `jetavator_waveform`, 0..3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Waveform {
    Off,
    Sine,
    Triangle,
    Square,
}

impl Waveform {
    /// From the FMU integer code 0 = off, 1 = sine, 2 = triangle, 3 = square.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Waveform::Off),
            1 => Some(Waveform::Sine),
            2 => Some(Waveform::Triangle),
            3 => Some(Waveform::Square),
            _ => None,
        }
    }
}

/// Unit-amplitude waveform of phase `phase` (rad); all three waveforms are
/// in phase with sin(phase) (same zero crossings and sign).
#[inline]
pub fn waveform(w: Waveform, phase: f64) -> f64 {
    match w {
        Waveform::Off => 0.0,
        Waveform::Sine => phase.sin(),
        Waveform::Triangle => std::f64::consts::FRAC_2_PI * phase.sin().asin(),
        Waveform::Square => {
            let s = phase.sin();
            if s > 0.0 {
                1.0
            } else if s < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
    }
}

/// Jetavator force F1(t) = amplitude · w(ω1 t), eq (74), N.
#[inline]
pub fn jetavator(w: Waveform, amplitude: f64, frequency: f64, t: f64) -> f64 {
    amplitude * waveform(w, frequency * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn waveforms() {
        assert_eq!(jetavator(Waveform::Off, 1.0, 1.0, 0.3), 0.0);
        assert!((waveform(Waveform::Sine, PI / 2.0) - 1.0).abs() < 1e-15);
        assert!((waveform(Waveform::Triangle, PI / 4.0) - 0.5).abs() < 1e-12);
        assert!((waveform(Waveform::Triangle, PI / 2.0) - 1.0).abs() < 1e-12);
        assert_eq!(waveform(Waveform::Square, 0.1), 1.0);
        assert_eq!(waveform(Waveform::Square, PI + 0.1), -1.0);
        assert_eq!(Waveform::from_code(4), None);
    }
}
