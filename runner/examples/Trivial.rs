//! The `Trivial` FMU binary (one state, no work) for `skytop bench`'s
//! master-overhead measurement; not a product FMU (see `skytop::trivial`).
#![allow(non_snake_case)]

fmi2::export_fmu!(skytop::trivial::Trivial);
