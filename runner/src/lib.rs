//! skytop: an FMI 2.0 co-simulation master for the resonance thrust stand.
//!
//! * [`fmu`]: the importer (safe unzip, model description, binary, instances);
//! * [`master`]: the algorithm behind the [`master::Slave`] trait;
//! * [`mock`]: pure-Rust slaves for tests;
//! * [`package`]: packaging of the skytop FMUs.

pub mod fmu;
pub mod master;
pub mod mock;
pub mod package;
mod slave;
