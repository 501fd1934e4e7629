//! Pilot parameters and their defaults (Adams & Goode 1969, eqs (9), (13)-(15)
//! and Fig. 12, as reconstructed in REFERENCE B4 and B6). SI units: the
//! report's outer gain of 0.0100 rad/ft is stored per metre.

use fmi2::units::FT;
use serde::{Deserialize, Serialize};

/// Which task the pilot flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Task {
    /// The multi-loop translation task of Fig. 2: outer translation loop
    /// (eqs 13/14) commanding the inner attitude loop (eq 9).
    MultiLoop,
    /// The single-loop attitude task of Fig. 12.
    SingleLoop,
}

impl Task {
    /// From the FMU's `task` code (1 or 2).
    pub fn from_code(code: i32) -> Option<Task> {
        match code {
            1 => Some(Task::MultiLoop),
            2 => Some(Task::SingleLoop),
            _ => None,
        }
    }
}

/// Inner pilot gain Kp of eq (9), REFERENCE B4 reconstruction: 95.5.
pub const INNER_GAIN: f64 = 95.5;
/// Inner pilot lead T of eq (9), REFERENCE B4 reconstruction: 0.415 s.
pub const INNER_LEAD: f64 = 0.415;
/// Inner pilot double pole of eq (9): (s + 6)².
pub const INNER_POLE: f64 = 6.0;
/// Outer pilot gain Kx, REFERENCE B4 pure-lead form: 0.0100 rad/ft.
pub const OUTER_GAIN: f64 = 0.0100 / FT;
/// Outer pilot lead Tx, REFERENCE B4 pure-lead form: 8.97 s.
pub const OUTER_LEAD: f64 = 8.97;
/// Pitch-command limit of the initial study: 40°.
pub const PITCH_LIMIT: f64 = 40.0 * std::f64::consts::PI / 180.0;
/// Pitch-command limit of the iterated study (Fig. 11): 10°.
pub const PITCH_LIMIT_ITERATED: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Single-loop pilot of Fig. 12: 56 (1 + 1.35 s)/(s + 7)².
pub const SINGLE_GAIN: f64 = 56.0;
pub const SINGLE_LEAD: f64 = 1.35;
pub const SINGLE_POLE: f64 = 7.0;

/// `K (1 + T s)/(s + p)²`: gain K, lead T [s], double pole p [rad/s].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LeadDoublePole {
    pub gain: f64,
    pub lead: f64,
    pub pole: f64,
}

/// All pilot parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PilotParams {
    pub task: Task,
    /// Inner attitude pilot, eq (9): δ = K(1+Ts)/(s+p)² (θ_demand − θ).
    pub inner: LeadDoublePole,
    /// Outer pilot gain Kx [rad/m].
    pub outer_gain: f64,
    /// Outer pilot lead Tx [s].
    pub outer_lead: f64,
    /// Outer pilot lag Tl [s] (0: the pure lead).
    pub outer_lag: f64,
    /// Limit of θ_demand [rad].
    pub pitch_limit: f64,
    /// Single-loop pilot of Fig. 12: δ = K(1+Ts)/(s+p)² (θ_command − θ).
    pub single: LeadDoublePole,
}

impl PilotParams {
    pub const DEFAULT: PilotParams = PilotParams {
        task: Task::MultiLoop,
        inner: LeadDoublePole {
            gain: INNER_GAIN,
            lead: INNER_LEAD,
            pole: INNER_POLE,
        },
        outer_gain: OUTER_GAIN,
        outer_lead: OUTER_LEAD,
        outer_lag: 0.0,
        pitch_limit: PITCH_LIMIT,
        single: LeadDoublePole {
            gain: SINGLE_GAIN,
            lead: SINGLE_LEAD,
            pole: SINGLE_POLE,
        },
    };

    /// Checks what the declared ranges cannot: gains and poles strictly
    /// positive, everything finite. The message names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("inner_gain", self.inner.gain),
            ("inner_pole", self.inner.pole),
            ("outer_gain", self.outer_gain),
            ("pitch_limit", self.pitch_limit),
            ("single_gain", self.single.gain),
            ("single_pole", self.single.pole),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("{name} = {v} is out of range; allowed (0, inf)"));
            }
        }
        let non_negative = [
            ("inner_lead", self.inner.lead),
            ("outer_lead", self.outer_lead),
            ("outer_lag", self.outer_lag),
            ("single_lead", self.single.lead),
        ];
        for (name, v) in non_negative {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!("{name} = {v} is out of range; allowed [0, inf)"));
            }
        }
        Ok(())
    }
}

impl Default for PilotParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}
