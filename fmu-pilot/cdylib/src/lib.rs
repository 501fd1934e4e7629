//! The PilotModel FMU binary: the 34 FMI 2.0 co-simulation functions for
//! `fmu_pilot::PilotModel`. The library is named after the model identifier.
#![allow(non_snake_case)]

fmi2::export_fmu!(fmu_pilot::PilotModel);
