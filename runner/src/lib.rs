//! skytop: an FMI 2.0 co-simulation master for the resonance thrust stand.
//!
//! * [`fmu`]: the importer (safe unzip, model description, binary, instances);
//! * [`master`]: the algorithm behind the [`master::Slave`] trait;
//! * [`mock`]: pure-Rust slaves for tests;
//! * [`scenario`]: TOML scenarios and the built-in experiments;
//! * [`run`]: [`run_scenario`]; [`output`]: CSV, JSON, plots, summary table;
//! * [`validate`]: structural checks of an FMU; [`cli`]: the `skytop` command;
//! * [`registry`]: the FMUs of this workspace, one entry each;
//! * [`package`]: packaging of the registered FMUs; [`plot`]: the figures;
//! * [`bench`]: wall time against fmpy and libcosim;
//! * [`reproduce`]: both reports' figures beside the simulated ones.
//! * [`trivial`]: the one-state FMU of the overhead benchmark;
//! * [`sweep`]: a scenario over a grid or Latin hypercube of parameters, on all cores.

pub mod bench;
pub mod cli;
pub mod fmu;
pub mod master;
pub mod mock;
pub mod output;
pub mod package;
pub mod plot;
pub mod registry;
pub mod replay;
pub mod reproduce;
pub mod run;
pub mod scenario;
mod slave;
pub mod sweep;
pub mod trivial;
pub mod validate;

pub use run::{run_scenario, RunOptions, RunSummary};
pub use scenario::Scenario;
