//! `Trivial`: a model with one state and no work (x' = u, one Euler step
//! per communication step; y = x), for measuring a master's own cost per
//! step (`skytop bench`). Not a product FMU: it is not in
//! [`crate::registry::FMUS`]; its binary is the example
//! `runner/examples/Trivial.rs` (`cargo build --release -p skytop
//! --example Trivial`), packaged by the bench into a temporary directory.

use fmi2::{variables, DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

variables! {
    /// Trivial variables; the discriminant is the value reference.
    pub enum Var {
        U = Variable::input("u", 0.0).describe("Rate of the state"),
        Y = Variable::output("y").describe("The state"),
    }
}

/// One state, integrated by one multiply-add per step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Trivial {
    x: f64,
}

impl Model for Trivial {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "Trivial",
        description: "One state, no work: the master-overhead benchmark's FMU",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 1e-3,
        },
    };

    fn new(_values: &Values) -> Self {
        Trivial { x: 0.0 }
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64) -> Result<(), ModelError> {
        self.x = 0.0;
        values.set_real(Var::Y, self.x);
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64) -> Result<(), ModelError> {
        self.x += values.real(Var::U) * h;
        values.set_real(Var::Y, self.x);
        Ok(())
    }
}

/// Its packaging entry (outside the registry).
pub const ENTRY: crate::registry::FmuEntry = crate::registry::FmuEntry::of::<Trivial>(
    "# Trivial\n\nOne state x, input u, output y = x; each step x += u·h. \
     The master-overhead benchmark's FMU (`skytop bench`).\n",
);
