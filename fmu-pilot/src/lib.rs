//! PilotModel: the human-operator transfer functions of Adams & Goode
//! (NASA Langley, 1969) as plain Rust plus an FMI 2.0 co-simulation
//! adapter.
//!
//! * [`params`] — parameters and the report's (reconstructed) values;
//! * [`transfer`] — the transfer functions as exactly stepped state-space blocks;
//! * [`multi_loop`] — the translation pilot of Fig. 2, eqs (9), (13)-(15);
//! * [`linear`] — the multi-loop pilot as one linear system, for closed-loop eigenvalues;
//! * [`single_loop`] — the attitude pilot of Fig. 12;
//! * [`pilot`] — the pilot of one task, its inputs and outputs;
//! * [`identify`] — closed-loop roots from a sampled response (Prony), for the tests;
//! * [`fmu`] — the variable table and `impl fmi2::Model for PilotModel`.

pub mod fmu;
pub mod identify;
pub mod linear;
pub mod multi_loop;
pub mod params;
pub mod pilot;
pub mod single_loop;
pub mod transfer;

pub use fmu::{PilotModel, Var};
pub use params::PilotParams;
