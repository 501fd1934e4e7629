//! The fixed-grid RK4 step the stand integrates with ([`numerics::rk4`]).

pub use numerics::rk4_step;
