//! The committed `modelDescription/<modelIdentifier>.xml` of every FMU of
//! the registry (`skytop::registry::FMUS`) is the one its variable table
//! generates. When a table changes on purpose, or an FMU is added,
//! regenerate them with `SKYTOP_BLESS=1 cargo test --test model_description`
//! and commit them.

use std::path::PathBuf;

use skytop::registry::{FmuEntry, FMUS};

/// The first line where `committed` and `generated` differ (1-based; a
/// missing file differs at line 1).
fn first_difference(committed: &str, generated: &str) -> usize {
    committed
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b)
        .map_or_else(
            || committed.lines().count().min(generated.lines().count()) + 1,
            |i| i + 1,
        )
}

/// The problem with `fmu`'s committed model description, if any (written
/// anew first under `SKYTOP_BLESS`).
fn check(fmu: &FmuEntry) -> Option<String> {
    let generated = match fmi2::xml::model_description(&fmu.info) {
        Ok(xml) => xml,
        Err(e) => {
            return Some(format!(
                "{}: inconsistent variable table: {e}",
                fmu.model_identifier()
            ))
        }
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(fmu.model_description_file());
    if std::env::var_os("SKYTOP_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the model description");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    (committed != generated).then(|| {
        format!(
            "{} differs from the generated model description (first difference at line {})",
            path.display(),
            first_difference(&committed, &generated)
        )
    })
}

#[test]
fn committed_model_descriptions_are_up_to_date() {
    assert!(!FMUS.is_empty());
    let problems: Vec<String> = FMUS.iter().filter_map(check).collect();
    for fmu in FMUS {
        println!("{}: checked", fmu.model_description_file());
    }
    assert!(
        problems.is_empty(),
        "{}
regenerate with SKYTOP_BLESS=1 cargo test --test model_description and commit",
        problems.join("\n")
    );
}

/// Every committed model description belongs to a registered FMU (a
/// removed or renamed FMU leaves no stale file).
#[test]
fn every_committed_model_description_is_registered() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    let registered: Vec<String> = FMUS
        .iter()
        .map(|f| format!("{}.xml", f.model_identifier()))
        .collect();
    for entry in std::fs::read_dir(&dir).expect("modelDescription/") {
        let name = entry
            .expect("directory entry")
            .file_name()
            .to_string_lossy()
            .into_owned();
        assert!(
            registered.contains(&name),
            "modelDescription/{name} belongs to no registered FMU (registered: {registered:?})"
        );
    }
}
