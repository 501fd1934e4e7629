//! The one interface between a model and the export layer.
//!
//! A model is plain Rust: it never sees a raw pointer, a C string or an FMI
//! state. The export layer ([`crate::export_fmu!`]) owns the instance, the
//! call-sequence checks, the variable store ([`Values`]), range checks on
//! every set, logging and FMU state; it calls the model only to initialize
//! and to step.

use serde::{de::DeserializeOwned, Serialize};

use crate::variables::{Values, Variable};

/// What a model tells the export layer when it refuses a request.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// FMI status to return: `Discard` (step rejected, state unchanged) or
    /// `Error` (the instance cannot go on).
    pub discard: bool,
    /// The message logged through the importer's logger. Name the variable
    /// and the allowed range where there is one.
    pub message: String,
}

impl ModelError {
    /// An error (fmi2Error) with this message.
    pub fn error(message: impl Into<String>) -> Self {
        ModelError {
            discard: false,
            message: message.into(),
        }
    }
    /// A rejected step (fmi2Discard) with this message.
    pub fn discard(message: impl Into<String>) -> Self {
        ModelError {
            discard: true,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}

/// Static facts about a model, written to `modelDescription.xml`.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// `modelName` and `modelIdentifier` (the binary's file name).
    pub model_identifier: &'static str,
    /// One-sentence description.
    pub description: &'static str,
    /// The variable table, indexed by value reference.
    pub variables: &'static [Variable],
    /// Default experiment: start, stop, step size (the tolerance is unused).
    pub default_experiment: DefaultExperiment,
}

/// The `DefaultExperiment` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A co-simulation model. `Clone` + serde give Get/Set/Serialize FMU state;
/// fmi2GetFMUstate into a state handed back for reuse and fmi2SetFMUstate
/// copy with `Clone::clone_from`, which a model holding heap memory may
/// implement to reuse it.
pub trait Model: Sized + Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The model's static facts (identifier, variable table, experiment).
    const INFO: ModelInfo;

    /// Builds the model from the start values, at fmi2Instantiate. Must not
    /// fail: parameters are validated in [`Model::initialize`].
    fn new(values: &Values) -> Self;

    /// At fmi2ExitInitializationMode: validate every parameter (range
    /// checks beyond the declared min/max, consistency between
    /// parameters), set up the internal state at `start_time`, and write
    /// the initial outputs and calculated parameters into `values`.
    fn initialize(&mut self, values: &mut Values, start_time: f64) -> Result<(), ModelError>;

    /// Advances the model from `time` to `time + h`, reading inputs and
    /// tunable parameters from `values` and writing the outputs at
    /// `time + h` back into it. The export layer calls it with `h`
    /// positive and finite and every parameter and input within its
    /// declared range.
    fn do_step(&mut self, values: &mut Values, time: f64, h: f64) -> Result<(), ModelError>;

    /// After a successful [`Model::initialize`]: what is valid but likely
    /// not what was meant (e.g. a configuration that is unstable on its
    /// own). Each message is logged with fmi2Warning and
    /// fmi2ExitInitializationMode returns fmi2Warning.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
}
