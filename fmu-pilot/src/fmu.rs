//! The FMU adapter: the PilotModel variable table (declared once) and
//! `impl fmi2::Model for PilotModel`. The pilot lives in the other modules.

use fmi2::{
    variables, Causality, DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable,
};
use serde::{Deserialize, Serialize};

use crate::params::{self as d, LeadDoublePole, PilotParams, Task};
use crate::pilot::{Inputs, Outputs, Pilot};

variables! {
    /// PilotModel variables; the discriminant is the value reference.
    pub enum Var {
        // ---- inputs
        XCommand = Variable::input("x_command", 0.0)
            .describe("Commanded vehicle position (task 1); held over a step, a change is a step")
            .unit_display("m", "ft"),
        X = Variable::input("x", 0.0)
            .describe("Vehicle position (task 1), linear over a step from its previous value")
            .unit_display("m", "ft"),
        Theta = Variable::input("theta", 0.0)
            .describe("Vehicle pitch attitude, linear over a step from its previous value")
            .unit_display("rad", "deg"),
        ThetaCommand = Variable::input("theta_command", 0.0)
            .describe("Commanded attitude (task 2); held over a step, a change is a step")
            .unit_display("rad", "deg"),
        // ---- outputs
        Delta = Variable::output("delta")
            .describe("Pilot control: commanded attitude rate [rad/s] for the vehicle of eq (8), control acceleration [rad/s2] for the 2/s2 task"),
        ThetaDemand = Variable::output("theta_demand")
            .describe("Outer loop's attitude command limited to +-pitch_limit (task 1); theta_command (task 2)")
            .unit_display("rad", "deg"),
        // ---- parameters
        Task_ = Variable::integer_parameter("task", 1)
            .describe("1 = multi-loop translation task (Fig. 2), 2 = single-loop attitude task (Fig. 12)")
            .range(1.0, 2.0),
        InnerGain = Variable::parameter("inner_gain", d::INNER_GAIN)
            .describe("Inner pilot gain K of eq (9), delta = K(1+T s)/(s+p)^2 (theta_demand - theta) [1/s3]")
            .range(0.0, 1.0e6),
        InnerLead = Variable::parameter("inner_lead", d::INNER_LEAD)
            .describe("Inner pilot lead T of eq (9)").unit("s").range(0.0, 1.0e3),
        InnerPole = Variable::parameter("inner_pole", d::INNER_POLE)
            .describe("Inner pilot double pole p of eq (9)").unit("rad/s").range(0.0, 1.0e4),
        OuterGain = Variable::parameter("outer_gain", d::OUTER_GAIN)
            .describe("Outer pilot gain Kx, theta_demand = Kx(1+Tx s)/(1+Tl s)(x_command - x)")
            .unit_display("rad/m", "rad/ft").range(0.0, 1.0e3),
        OuterLead = Variable::parameter("outer_lead", d::OUTER_LEAD)
            .describe("Outer pilot lead Tx").unit("s").range(0.0, 1.0e3),
        OuterLag = Variable::parameter("outer_lag", 0.0)
            .describe("Outer pilot lag Tl (0 = the pure lead)").unit("s").range(0.0, 1.0e3),
        PitchLimit = Variable::parameter("pitch_limit", d::PITCH_LIMIT)
            .describe("Limit of theta_demand (40 deg initial study, 10 deg iterated study)")
            .unit_display("rad", "deg").range(0.0, 1.0e3),
        SingleGain = Variable::parameter("single_gain", d::SINGLE_GAIN)
            .describe("Single-loop pilot gain K of Fig. 12, delta = K(1+T s)/(s+p)^2 (theta_command - theta) [1/s4]")
            .range(0.0, 1.0e6),
        SingleLead = Variable::parameter("single_lead", d::SINGLE_LEAD)
            .describe("Single-loop pilot lead T of Fig. 12").unit("s").range(0.0, 1.0e3),
        SinglePole = Variable::parameter("single_pole", d::SINGLE_POLE)
            .describe("Single-loop pilot double pole p of Fig. 12").unit("rad/s").range(0.0, 1.0e4),
    }
}

/// The PilotModel co-simulation model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PilotModel {
    pilot: Pilot,
}

/// Builds the parameters from the values (no range checks).
fn params_from_values(v: &Values) -> Result<PilotParams, String> {
    let code = v.integer(Var::Task_);
    let task = Task::from_code(code)
        .ok_or_else(|| format!("task = {code} is out of range; allowed {{1, 2}}"))?;
    Ok(PilotParams {
        task,
        inner: LeadDoublePole {
            gain: v.real(Var::InnerGain),
            lead: v.real(Var::InnerLead),
            pole: v.real(Var::InnerPole),
        },
        outer_gain: v.real(Var::OuterGain),
        outer_lead: v.real(Var::OuterLead),
        outer_lag: v.real(Var::OuterLag),
        pitch_limit: v.real(Var::PitchLimit),
        single: LeadDoublePole {
            gain: v.real(Var::SingleGain),
            lead: v.real(Var::SingleLead),
            pole: v.real(Var::SinglePole),
        },
    })
}

/// Checks the current values of `vars` against their declared ranges.
fn check_declared(v: &Values, vars: impl IntoIterator<Item = Var>) -> Result<(), String> {
    v.check_declared(Var::VARIABLES, vars)
}

const INPUTS: [Var; 4] = [Var::XCommand, Var::X, Var::Theta, Var::ThetaCommand];

fn inputs(v: &Values) -> Inputs {
    Inputs {
        x_command: v.real(Var::XCommand),
        x: v.real(Var::X),
        theta: v.real(Var::Theta),
        theta_command: v.real(Var::ThetaCommand),
    }
}

fn write_outputs(v: &mut Values, o: &Outputs) {
    v.set_real(Var::Delta, o.delta);
    v.set_real(Var::ThetaDemand, o.theta_demand);
}

impl PilotModel {
    /// The pilot (for inspection in tests and tools).
    pub fn pilot(&self) -> &Pilot {
        &self.pilot
    }
}

impl Model for PilotModel {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "PilotModel",
        description: "Human-operator model of Adams & Goode (NASA 1969): the multi-loop translation pilot \
                      of Fig. 2 (outer position loop with pitch-command limit over the inner attitude loop) \
                      or the single-loop attitude pilot of Fig. 12",
        variables: Var::VARIABLES,
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 60.0, step_size: 1e-2 },
    };

    fn new(values: &Values) -> Self {
        let params = params_from_values(values).unwrap_or(PilotParams::DEFAULT);
        PilotModel {
            pilot: Pilot::new(&params, &inputs(values)),
        }
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64) -> Result<(), ModelError> {
        let params_vars = Var::ALL
            .iter()
            .copied()
            .filter(|v| v.def().causality == Causality::Parameter);
        check_declared(values, params_vars).map_err(ModelError::error)?;
        let params = params_from_values(values).map_err(ModelError::error)?;
        params.validate().map_err(ModelError::error)?;
        check_declared(values, INPUTS).map_err(ModelError::error)?;
        self.pilot = Pilot::new(&params, &inputs(values));
        write_outputs(values, &self.pilot.outputs());
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, _time: f64, h: f64) -> Result<(), ModelError> {
        self.pilot.step(&inputs(values), h);
        write_outputs(values, &self.pilot.outputs());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_consistent() {
        for i in 0..Var::VARIABLES.len() {
            assert_eq!(Var::ALL[i].vr() as usize, i);
        }
        fmi2::variables::check_table(Var::VARIABLES).unwrap_or_else(|e| panic!("{e}"));
    }

    /// A gain of zero and a NaN lead are refused with the parameter's name.
    #[test]
    fn bad_parameters_are_named() {
        let mut v = Values::from_table(Var::VARIABLES);
        v.set_real(Var::InnerGain, 0.0);
        let mut m = PilotModel::new(&v);
        let e = m.initialize(&mut v, 0.0).unwrap_err();
        assert!(e.message.contains("inner_gain"), "{e}");
        let mut v = Values::from_table(Var::VARIABLES);
        v.set_real(Var::OuterLead, f64::NAN);
        let e = m.initialize(&mut v, 0.0).unwrap_err();
        assert!(e.message.contains("outer_lead"), "{e}");
        let mut v = Values::from_table(Var::VARIABLES);
        v.set_integer(Var::Task_, 3);
        let e = m.initialize(&mut v, 0.0).unwrap_err();
        assert!(e.message.contains("task"), "{e}");
    }
}
