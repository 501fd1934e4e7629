//! The committed `modelDescription/*.xml` files are the ones the variable
//! tables generate. When a table changes on purpose, regenerate them with
//! `SKYTOP_BLESS=1 cargo test --test model_description` and commit both.

use std::path::PathBuf;

use fmi2::ModelInfo;

fn check(info: &ModelInfo) {
    let generated = fmi2::xml::model_description(info).expect("the variable table is consistent");
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("modelDescription")
        .join(format!("{}.xml", info.model_identifier));
    if std::env::var_os("SKYTOP_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the model description");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or(0, |i| i + 1);
        panic!(
            "{} differs from the generated model description (first difference at line {line}); \
             regenerate with SKYTOP_BLESS=1 cargo test --test model_description and commit it",
            path.display()
        );
    }
}

#[test]
fn thrust_stand_model_description_is_up_to_date() {
    check(&<fmu_stand::ThrustStand as fmi2::Model>::INFO);
}

#[test]
fn mass_controller_model_description_is_up_to_date() {
    check(&<fmu_controller::MassController as fmi2::Model>::INFO);
}
