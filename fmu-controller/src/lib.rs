//! MassController: the resonance mass-measuring controller of NAVWEPS
//! Report 8354 (1963), in plain Rust, and its FMI 2.0 model
//! ([`MassController`], an [`fmi2::Model`]).
//!
//! * [`controller`]: the assembled model (front end → mode → mass, lock);
//! * [`front_end`]: force phase, tracking high-pass, displacement offset,
//!   synchronous detector (all modes);
//! * [`sampling_loop`]: mode 1, straight sampling, and the forward path
//!   and tachometer loop shared with mode 2;
//! * [`relay`]: mode 2, relay with sampling;
//! * [`tracking_loop`]: mode 3, continuous phase tracking with the speed
//!   loop for the 1963 power train;
//! * [`lock_detector`]: the `locked` flag;
//! * [`pitch_correction`]: eq (52) on a coupled stand (modes 1, 3);
//! * [`identification`]: mode 4, the mass by identification of the
//!   equation of motion on a coupled stand;
//! * [`probe_rejection`]: mode 4's probe tone removed from what the
//!   phase lock sees;
//! * [`phase_comparator`]: the sampling comparator, eqs (15)-(18);
//! * [`flip_flop`]: the relay of mode 2, eq (36);
//! * [`blocks`]: integrator, lead compensation, preamp, tachometer minor
//!   loop, exactly discretized;
//! * [`phase_tracker`]: continuous phase detector and loop filter (mode 3);
//! * [`tracking_filter`]: tracking high-pass on the displacement (all modes);
//! * [`loop_analysis`]: linear models of the loops;
//! * [`fmu`]: the variable table, the parameters and the FMI adapter.

pub mod blocks;
pub mod controller;
pub mod flip_flop;
pub mod fmu;
pub mod front_end;
pub mod identification;
pub mod lock_detector;
pub mod loop_analysis;
pub mod phase_comparator;
pub mod phase_tracker;
pub mod pitch_correction;
pub mod probe_rejection;
pub mod relay;
pub mod sampling_loop;
pub mod series;
pub mod tracking_filter;
pub mod tracking_loop;

pub use fmu::{MassController, Var};
