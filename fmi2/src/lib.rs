//! FMI 2.0 co-simulation export layer, written once for every skytop FMU.
//!
//! A model crate declares its variables once ([`variables!`]), implements
//! [`Model`] (initialize and step, in plain Rust), and a one-line `cdylib`
//! crate calls [`export_fmu!`]. Everything else lives here:
//!
//! * [`abi`]: the FMI 2.0 C types, written by hand;
//! * [`states`]: the call-sequence table (one allowed-states mask per function);
//! * [`export`]: the checked, panic-safe bodies of the 34 functions;
//! * [`xml`]: `modelDescription.xml`, the GUID and the documentation's variable table;
//! * [`units`]: SI units with the report's US display units.

pub mod abi;
pub mod export;
mod macros;
pub mod model;
pub mod states;
pub mod units;
pub mod variables;
pub mod xml;

pub use model::{DefaultExperiment, Model, ModelError, ModelInfo};
pub use variables::{Causality, Initial, Start, Values, VarType, Variability, Variable};
