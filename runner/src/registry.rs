//! The FMUs this workspace builds: one entry each. Packaging
//! (`skytop package`), the built-in FMU names of scenarios, `skytop run`'s
//! on-demand packaging, and the packaging, ABI and model-description tests
//! iterate [`FMUS`]; everything per FMU (binary, archive, committed XML,
//! documentation) is derived from its entry.
//!
//! Adding an FMU: its model crate (`impl fmi2::Model`) and cdylib crate
//! (`fmi2::export_fmu!`, library named after the model identifier), the
//! workspace members and `[workspace.dependencies]` line in the root
//! `Cargo.toml`, a dependency of this crate on the model crate, and one
//! entry below.

use fmi2::{Model, ModelInfo};

/// One FMU of this workspace.
#[derive(Clone, Copy, Debug)]
pub struct FmuEntry {
    /// The model's static facts: identifier, description, variable table,
    /// default experiment (`<Model as fmi2::Model>::INFO`).
    pub info: ModelInfo,
    /// The model crate's README (equations, choices, defaults), shipped as
    /// the FMU's `documentation/index.html`.
    pub readme: &'static str,
}

impl FmuEntry {
    /// The entry of model `M` with its crate's README.
    pub const fn of<M: Model>(readme: &'static str) -> Self {
        FmuEntry {
            info: M::INFO,
            readme,
        }
    }

    /// The model identifier: the FMU's file stem, the binary's name, the
    /// built-in name a scenario uses.
    pub const fn model_identifier(&self) -> &'static str {
        self.info.model_identifier
    }

    /// File name of the shared library cargo builds for this FMU
    /// (`lib<modelIdentifier>.so`).
    pub fn library_file_name(&self) -> String {
        format!("lib{}.so", self.model_identifier())
    }

    /// File name of the packaged FMU (`<modelIdentifier>.fmu`).
    pub fn fmu_file_name(&self) -> String {
        format!("{}.fmu", self.model_identifier())
    }

    /// The committed model description, relative to the workspace root
    /// (`modelDescription/<modelIdentifier>.xml`).
    pub fn model_description_file(&self) -> String {
        format!("modelDescription/{}.xml", self.model_identifier())
    }
}

/// The FMUs of this workspace.
pub const FMUS: &[FmuEntry] = &[
    FmuEntry::of::<fmu_stand::ThrustStand>(include_str!("../../fmu-stand/README.md")),
    FmuEntry::of::<fmu_controller::MassController>(include_str!("../../fmu-controller/README.md")),
    FmuEntry::of::<fmu_lunar::LunarSimulator>(include_str!("../../fmu-lunar/README.md")),
    FmuEntry::of::<fmu_pilot::PilotModel>(include_str!("../../fmu-pilot/README.md")),
];

/// The FMU with this model identifier.
pub fn find(model_identifier: &str) -> Option<&'static FmuEntry> {
    FMUS.iter()
        .find(|f| f.model_identifier() == model_identifier)
}

/// The model identifiers of [`FMUS`], for messages.
pub fn identifiers() -> Vec<&'static str> {
    FMUS.iter().map(FmuEntry::model_identifier).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_unique_and_found() {
        let ids = identifiers();
        for (k, id) in ids.iter().enumerate() {
            assert!(!ids[..k].contains(id), "{id} is registered twice");
            assert_eq!(find(id).map(FmuEntry::model_identifier), Some(*id));
        }
        assert!(find("NoSuchModel").is_none());
    }
}
