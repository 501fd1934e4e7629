//! `skytop package` for every FMU of the registry (`skytop::registry::FMUS`):
//! the archive layout, byte-identical output from the same sources, the
//! exported symbol set of each binary, and `skytop validate`'s checks.

use std::io::Read;
use std::process::Command;

use skytop::package::{find_library, package};
use skytop::registry::FMUS;

#[test]
fn fmus_have_the_standard_layout_and_are_reproducible() {
    for fmu in FMUS {
        let lib = find_library(fmu).expect("the FMU binaries are built (cargo build --workspace)");
        let a = tempfile::tempdir().unwrap();
        let b = tempfile::tempdir().unwrap();
        let pa = package(fmu, &lib, a.path()).unwrap();
        let pb = package(fmu, &lib, b.path()).unwrap();
        let bytes_a = std::fs::read(&pa).unwrap();
        assert_eq!(
            bytes_a,
            std::fs::read(&pb).unwrap(),
            "{}: two packagings differ",
            fmu.model_identifier()
        );
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes_a)).unwrap();
        let names: Vec<String> = zip.file_names().map(str::to_string).collect();
        let id = fmu.model_identifier();
        for required in [
            "modelDescription.xml".to_string(),
            format!("binaries/linux64/{id}.so"),
            "documentation/index.html".to_string(),
        ] {
            assert!(
                names.contains(&required),
                "{id}.fmu lacks {required}: {names:?}"
            );
        }
        let mut xml = String::new();
        zip.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut xml)
            .unwrap();
        assert_eq!(xml, fmi2::xml::model_description(&fmu.info).unwrap());
        let mut doc = String::new();
        zip.by_name("documentation/index.html")
            .unwrap()
            .read_to_string(&mut doc)
            .unwrap();
        for v in fmu.info.variables {
            assert!(
                doc.contains(&format!("<code>{}</code>", v.name)),
                "documentation lacks variable {}",
                v.name
            );
        }
    }
}

#[test]
fn binaries_export_exactly_the_34_cosimulation_functions() {
    for fmu in FMUS {
        let lib = find_library(fmu).unwrap();
        let out = Command::new("nm")
            .args(["-D", "--defined-only"])
            .arg(&lib)
            .output()
            .expect("nm (binutils) is installed");
        assert!(out.status.success(), "nm failed on {}", lib.display());
        let text = String::from_utf8_lossy(&out.stdout);
        let mut exported: Vec<&str> = text
            .lines()
            .filter_map(|l| {
                let mut parts = l.split_whitespace();
                let (_addr, kind, name) = (parts.next()?, parts.next()?, parts.next()?);
                (kind == "T").then_some(name)
            })
            .collect();
        exported.sort_unstable();
        let mut expected: Vec<&str> = fmi2::abi::COSIMULATION_FUNCTIONS.to_vec();
        expected.sort_unstable();
        assert_eq!(
            exported,
            expected,
            "{}: exported functions differ from the FMI 2.0 co-simulation set",
            lib.display()
        );
    }
}

#[test]
fn every_packaged_fmu_passes_validate() {
    let dir = tempfile::tempdir().unwrap();
    let paths = skytop::package::package_all(dir.path()).unwrap();
    assert_eq!(paths.len(), FMUS.len());
    for (fmu, path) in FMUS.iter().zip(&paths) {
        assert_eq!(
            path.file_name().unwrap().to_string_lossy(),
            fmu.fmu_file_name()
        );
        let checks = skytop::validate::validate(path);
        for c in &checks {
            println!("{}: {} {:?}", fmu.model_identifier(), c.name, c.problem);
        }
        // The five checks: archive, model description, binary, symbols,
        // smoke run (validate stops early only on a failure).
        assert_eq!(checks.len(), 5, "{}: {checks:?}", fmu.model_identifier());
        assert!(
            checks.iter().all(|c| c.problem.is_none()),
            "{}: {checks:?}",
            fmu.model_identifier()
        );
    }
}

#[test]
fn the_coupled_system_ssp_holds_both_fmus_and_is_reproducible() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let fa = skytop::package::package_all(a.path()).unwrap();
    let fb = skytop::package::package_all(b.path()).unwrap();
    let sa = skytop::package::package_ssp(a.path(), &fa).unwrap();
    let sb = skytop::package::package_ssp(b.path(), &fb).unwrap();
    let bytes = std::fs::read(&sa).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(&sb).unwrap(),
        "two packagings of the SSP differ"
    );
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    // The system's two FMUs, each exactly as packaged.
    for id in ["ThrustStand", "MassController"] {
        let name = format!("{id}.fmu");
        let packaged = fa
            .iter()
            .find(|p| p.file_name().is_some_and(|f| *f == *name))
            .unwrap();
        let mut inner = Vec::new();
        zip.by_name(&format!("resources/{name}"))
            .unwrap()
            .read_to_end(&mut inner)
            .unwrap();
        assert_eq!(
            inner,
            std::fs::read(packaged).unwrap(),
            "resources/{name} is not the packaged FMU"
        );
    }
    let mut ssd = String::new();
    zip.by_name("SystemStructure.ssd")
        .unwrap()
        .read_to_string(&mut ssd)
        .unwrap();
    assert_eq!(ssd, skytop::package::system_structure().unwrap());
    for needle in [
        r#"<ssd:Connection startElement="controller" startConnector="drive_frequency" endElement="stand" endConnector="drive_frequency"/>"#,
        r#"<ssv:Parameter name="mode">"#,
    ] {
        assert!(ssd.contains(needle), "SystemStructure.ssd lacks {needle}");
    }
}
