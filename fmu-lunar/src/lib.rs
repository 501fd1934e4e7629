//! LunarSimulator: the lunar-landing simulator of NASA (Adams & Goode,
//! 1969) as plain Rust physics plus an FMI 2.0 co-simulation adapter.
//!
//! * [`params`] — parameters, report-derived defaults, the drive-gain rule;
//! * [`vehicle`] — attitude eq (8), on-off jets, Fig. 12's 2/s² with its
//!   servo, translation eq (11);
//! * [`cable`] — the cable modes, Appendix B (B1)-(B6);
//! * [`facility`] — bridge, pendulum and modes, eqs (1)-(6), (B4)-(B6);
//! * [`drive`] — the electrohydraulic drive, eq (7) and Appendix A;
//! * [`simulator`] — the assembled model and its fixed-step time grid;
//! * [`linear`] — its small-signal linear model, closed-loop and loop-gain analysis;
//! * [`fmu`] — the variable table and `impl fmi2::Model for LunarSimulator`.

pub mod cable;
pub mod drive;
pub mod facility;
pub mod fmu;
pub mod linear;
pub mod params;
pub mod simulator;
pub mod vehicle;

pub use fmu::{LunarSimulator, Var};
pub use params::LunarParams;
