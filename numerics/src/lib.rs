//! Numerics shared by the FMUs of the workspace, in plain Rust:
//!
//! * [`state_space`]: SISO linear blocks `x' = A x + B u, y = C x + D u`
//!   ([`StateSpace`], over the small dense [`Mat`]), stepped exactly for an
//!   input held constant or ramping linearly over the step (matrix
//!   exponential of the augmented matrix), built from a transfer function,
//!   connected in series, with an output integral;
//! * [`rk4`]: one classical fourth-order Runge–Kutta step on a fixed-size
//!   state array ([`rk4_step`]).

pub mod rk4;
pub mod state_space;

pub use rk4::rk4_step;
pub use state_space::{mul_fixed, Mat, StateSpace, TransferFunctionError};
