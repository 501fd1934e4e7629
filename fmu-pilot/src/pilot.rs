//! The pilot model as one system: the task of Fig. 2 or Fig. 12 with its
//! inputs and outputs (Adams & Goode 1969, eqs (9), (13)-(15), Fig. 12).

use serde::{Deserialize, Serialize};

use crate::multi_loop::{MultiLoopInputs, MultiLoopPilot};
use crate::params::{PilotParams, Task};
use crate::single_loop::SingleLoopPilot;

/// What the pilot sees.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Inputs {
    /// Commanded position [m] (task 1).
    pub x_command: f64,
    /// Vehicle position [m] (task 1).
    pub x: f64,
    /// Vehicle pitch attitude [rad].
    pub theta: f64,
    /// Commanded attitude [rad] (task 2).
    pub theta_command: f64,
}

/// What the pilot does.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Outputs {
    /// The control to the vehicle: commanded attitude rate [rad/s] for the
    /// vehicle of eq (8), control acceleration [rad/s²] for Fig. 12's.
    pub delta: f64,
    /// The attitude the pilot aims at [rad]: the outer loop's limited
    /// command (task 1), `theta_command` (task 2).
    pub theta_demand: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Loops {
    Multi(Box<MultiLoopPilot>),
    Single(SingleLoopPilot),
}

/// The pilot of one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pilot {
    loops: Loops,
    theta_command: f64,
}

impl Pilot {
    /// The pilot at rest, seeing `inputs` at the start.
    pub fn new(p: &PilotParams, inputs: &Inputs) -> Self {
        let loops = match p.task {
            Task::MultiLoop => Loops::Multi(Box::new(MultiLoopPilot::new(p, &multi(inputs)))),
            Task::SingleLoop => Loops::Single(SingleLoopPilot::new(&p.single, inputs.theta)),
        };
        Pilot {
            loops,
            theta_command: inputs.theta_command,
        }
    }

    /// Advances by `h` (> 0) to the present `inputs`.
    pub fn step(&mut self, inputs: &Inputs, h: f64) {
        self.theta_command = inputs.theta_command;
        match &mut self.loops {
            Loops::Multi(m) => m.step(&multi(inputs), h),
            Loops::Single(s) => s.step(inputs.theta_command, inputs.theta, h),
        }
    }

    /// The outputs at the present time.
    pub fn outputs(&self) -> Outputs {
        match &self.loops {
            Loops::Multi(m) => Outputs {
                delta: m.delta(),
                theta_demand: m.theta_demand(),
            },
            Loops::Single(s) => Outputs {
                delta: s.delta(),
                theta_demand: self.theta_command,
            },
        }
    }
}

fn multi(i: &Inputs) -> MultiLoopInputs {
    MultiLoopInputs {
        x_command: i.x_command,
        x: i.x,
        theta: i.theta,
    }
}
