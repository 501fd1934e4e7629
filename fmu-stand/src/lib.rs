//! ThrustStand: the resonance thrust stand of NAVWEPS Report 8354 (1963) as
//! plain Rust physics plus an FMI 2.0 co-simulation adapter.
//!
//! * [`params`] — parameters and report-derived defaults;
//! * [`mass`] — the burn schedule M(t), eqs (3), (29): burn profiles, the
//!   irregular-burning chunk, the mass step;
//! * [`dynamics`] — 1-DOF eq (4) and 2-DOF eqs (47)-(50), (54)-(55);
//! * [`power_train`] — `mag_amp`, `DriveMotor` (eqs 71-73, load eq 70),
//!   `eccentric_weights` (eqs 19-20);
//! * [`shaker`] — the electrodynamic shaker;
//! * [`disturbance`] — the jetavator, eq (74);
//! * [`sensors`] — front/rear/summed displacement sensors and noise;
//! * [`integrator`] — the one-step method (RK4 around the exact structural transition);
//! * [`stand`] — the assembled system and its fixed-step time grid;
//! * [`fmu`] — the variable table and `impl fmi2::Model for ThrustStand`.

pub mod disturbance;
pub mod dynamics;
pub mod fmu;
pub mod integrator;
pub mod mass;
pub mod params;
pub mod power_train;
pub mod sensors;
pub mod shaker;
pub mod stand;
mod ziggurat;

pub use fmu::{ThrustStand, Var};
pub use params::StandParams;
