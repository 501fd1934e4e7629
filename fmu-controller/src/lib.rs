//! MassController: the resonance mass-measuring controller of NAVWEPS
//! Report 8354 (1963), in plain Rust, and its FMI 2.0 model
//! ([`MassController`], an [`fmi2::Model`]).
//!
//! * [`phase_comparator`]: the sampling comparator, eqs (15)-(18);
//! * [`flip_flop`]: the relay of the relay-with-sampling mode, eq (36);
//! * [`blocks`]: integrator, lead compensation, preamp, tachometer minor
//!   loop, exactly discretized;
//! * [`phase_tracker`]: continuous phase detector and loop filter (mode 3);
//! * [`tracking_filter`]: tracking high-pass on the displacement (all modes);
//! * [`fmu`]: the variable table and the model.

pub mod blocks;
pub mod flip_flop;
pub mod fmu;
pub mod loop_analysis;
pub mod phase_comparator;
pub mod phase_tracker;
pub mod tracking_filter;

pub use fmu::{MassController, Var};
