//! FMI 2.0 co-simulation export layer, written once for every skytop FMU.
//!
//! * [`variables`]: the variable table type and the [`variables!`] macro;
//! * [`model`]: the one trait a model implements;
//! * (in progress) the C ABI types, the call-sequence table, the export
//!   macro and the `modelDescription.xml` writer.

pub mod model;
pub mod units;
pub mod variables;

pub use model::{DefaultExperiment, Model, ModelError, ModelInfo};
pub use variables::{Causality, Initial, Start, Values, VarType, Variability, Variable};
