//! The single-loop pilot of Fig. 12 (Adams & Goode 1969; REFERENCE B6):
//! δ = K (1 + T s)/(s + p)² (θ_command − θ), printed as
//! 56 (1 + 1.35 s)/(s + 7)².
//!
//! Over a communication step θ is linear from its previous to its present
//! value and θ_command is held at its present value, so the error is
//! linear and the pilot is stepped exactly.

use serde::{Deserialize, Serialize};

use crate::params::LeadDoublePole;
use crate::transfer::{lead_double_pole, StateSpace};

/// The single-loop pilot's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SingleLoopPilot {
    pilot: StateSpace,
    prev_theta: f64,
    delta: f64,
}

impl SingleLoopPilot {
    /// The pilot at rest, seeing attitude `theta` at the start.
    pub fn new(p: &LeadDoublePole, theta: f64) -> Self {
        SingleLoopPilot {
            pilot: lead_double_pole(p.gain, p.lead, p.pole),
            prev_theta: theta,
            delta: 0.0,
        }
    }

    /// The pilot's control δ at the present time.
    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// Advances by `h` to attitude `theta`, the command `theta_command`
    /// held over the step.
    pub fn step(&mut self, theta_command: f64, theta: f64, h: f64) {
        let e0 = theta_command - self.prev_theta;
        let e1 = theta_command - theta;
        self.delta = self.pilot.step_foh(e0, e1, h);
        self.prev_theta = theta;
    }
}
