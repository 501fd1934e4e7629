//! The FMI 2.0 co-simulation call-sequence rules as a data table: one
//! allowed-states mask per function, checked in one place
//! ([`Function::allowed_in`]).
//!
//! `fmi2DoStep` is synchronous here, so the states "step in progress" and
//! "step canceled" of the standard's state machine never occur; the
//! functions allowed only there (`fmi2CancelStep`) are always illegal.

use serde::{Deserialize, Serialize};

/// State of one instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// After a DoStep that returned fmi2Discard.
    StepFailed,
    Terminated,
    /// After fmi2Error from DoStep or a caught panic: only get, reset,
    /// set-state and free are allowed.
    Error,
}

impl State {
    /// Every state, in the order of the standard's state machine.
    pub const ALL: [State; 6] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
    ];

    const fn bit(self) -> u8 {
        match self {
            State::Instantiated => 1 << 0,
            State::InitializationMode => 1 << 1,
            State::StepComplete => 1 << 2,
            State::StepFailed => 1 << 3,
            State::Terminated => 1 << 4,
            State::Error => 1 << 5,
        }
    }
}

const INST: u8 = State::Instantiated.bit();
const INIT: u8 = State::InitializationMode.bit();
const STEP: u8 = State::StepComplete.bit();
const FAIL: u8 = State::StepFailed.bit();
const TERM: u8 = State::Terminated.bit();
const ERR: u8 = State::Error.bit();
const ANY: u8 = INST | INIT | STEP | FAIL | TERM | ERR;
const NONE: u8 = 0;

/// The instance functions of the co-simulation interface (the two
/// inquiry functions and fmi2Instantiate take no instance).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// The C name, used in every log message.
    pub const fn name(self) -> &'static str {
        match self {
            Function::SetDebugLogging => "fmi2SetDebugLogging",
            Function::FreeInstance => "fmi2FreeInstance",
            Function::SetupExperiment => "fmi2SetupExperiment",
            Function::EnterInitializationMode => "fmi2EnterInitializationMode",
            Function::ExitInitializationMode => "fmi2ExitInitializationMode",
            Function::Terminate => "fmi2Terminate",
            Function::Reset => "fmi2Reset",
            Function::GetReal => "fmi2GetReal",
            Function::GetInteger => "fmi2GetInteger",
            Function::GetBoolean => "fmi2GetBoolean",
            Function::GetString => "fmi2GetString",
            Function::SetReal => "fmi2SetReal",
            Function::SetInteger => "fmi2SetInteger",
            Function::SetBoolean => "fmi2SetBoolean",
            Function::SetString => "fmi2SetString",
            Function::GetFMUstate => "fmi2GetFMUstate",
            Function::SetFMUstate => "fmi2SetFMUstate",
            Function::FreeFMUstate => "fmi2FreeFMUstate",
            Function::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Function::SerializeFMUstate => "fmi2SerializeFMUstate",
            Function::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Function::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Function::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Function::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Function::DoStep => "fmi2DoStep",
            Function::CancelStep => "fmi2CancelStep",
            Function::GetStatus => "fmi2GetStatus",
            Function::GetRealStatus => "fmi2GetRealStatus",
            Function::GetIntegerStatus => "fmi2GetIntegerStatus",
            Function::GetBooleanStatus => "fmi2GetBooleanStatus",
            Function::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The allowed-states mask (FMI 2.0 section 4.2.4, co-simulation).
    const fn mask(self) -> u8 {
        match self {
            Function::SetDebugLogging | Function::FreeInstance | Function::Reset => ANY,
            Function::SetupExperiment | Function::EnterInitializationMode => INST,
            Function::ExitInitializationMode => INIT,
            Function::Terminate => STEP | FAIL,
            Function::GetReal
            | Function::GetInteger
            | Function::GetBoolean
            | Function::GetString
            | Function::GetDirectionalDerivative => INIT | STEP | FAIL | TERM | ERR,
            Function::SetReal
            | Function::SetInteger
            | Function::SetBoolean
            | Function::SetString => INST | INIT | STEP,
            Function::GetFMUstate
            | Function::SetFMUstate
            | Function::FreeFMUstate
            | Function::SerializedFMUstateSize
            | Function::SerializeFMUstate
            | Function::DeSerializeFMUstate => ANY,
            Function::SetRealInputDerivatives => INST | INIT | STEP,
            Function::GetRealOutputDerivatives => STEP | FAIL | TERM | ERR,
            Function::DoStep => STEP,
            Function::CancelStep => NONE,
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => STEP | FAIL | TERM,
        }
    }

    /// Whether this function may be called in `state`.
    pub const fn allowed_in(self, state: State) -> bool {
        self.mask() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(!Function::DoStep.allowed_in(State::Instantiated));
        assert!(!Function::DoStep.allowed_in(State::InitializationMode));
        assert!(Function::DoStep.allowed_in(State::StepComplete));
        assert!(!Function::DoStep.allowed_in(State::Terminated));
        assert!(!Function::DoStep.allowed_in(State::Error));
    }

    #[test]
    fn cancel_step_is_never_legal_for_a_synchronous_slave() {
        for s in State::ALL {
            assert!(!Function::CancelStep.allowed_in(s));
            assert!(Function::FreeInstance.allowed_in(s));
        }
    }

    #[test]
    fn no_set_after_terminate() {
        assert!(!Function::SetReal.allowed_in(State::Terminated));
        assert!(Function::GetReal.allowed_in(State::Terminated));
    }
}
