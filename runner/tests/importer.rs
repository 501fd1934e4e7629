//! The importer against malicious and broken archives, built here with the
//! zip crate.

use std::io::Write;
use std::path::{Path, PathBuf};

use skytop::fmu::{Fmu, FmuError, Limits};
use zip::write::SimpleFileOptions;
use zip::ZipWriter;

const MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Probe" guid="{1234}" someFutureAttribute="1">
  <CoSimulation modelIdentifier="Probe" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <LogCategories><Category name="logAll"/></LogCategories>
  <VendorAnnotations><Tool name="x"><Whatever a="b"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="z" valueReference="0" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
"#;

enum Entry<'a> {
    File(&'a str, Vec<u8>),
    Symlink(&'a str, &'a str),
}

fn build_fmu(dir: &Path, name: &str, entries: &[Entry<'_>]) -> PathBuf {
    let path = dir.join(name);
    let file = std::fs::File::create(&path).expect("create zip");
    let mut z = ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for e in entries {
        match e {
            Entry::File(n, data) => {
                z.start_file(*n, opts).expect("start");
                z.write_all(data).expect("write");
            }
            Entry::Symlink(n, target) => {
                z.add_symlink(*n, *target, opts).expect("symlink");
            }
        }
    }
    z.finish().expect("finish");
    path
}

fn md() -> Entry<'static> {
    Entry::File("modelDescription.xml", MD.as_bytes().to_vec())
}

fn load_err(path: &Path, limits: Limits) -> (FmuError, String) {
    match Fmu::load_with_limits(path, limits) {
        Ok(_) => panic!("{} loaded, expected an error", path.display()),
        Err(e) => {
            let s = e.to_string();
            (e, s)
        }
    }
}

#[test]
fn zip_slip_rejected_naming_the_entry() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(
        dir.path(),
        "slip.fmu",
        &[md(), Entry::File("resources/../../evil.txt", b"x".to_vec())],
    );
    let (e, s) = load_err(&p, Limits::default());
    assert!(matches!(e, FmuError::Archive { .. }), "{s}");
    assert!(
        s.contains("slip.fmu") && s.contains("resources/../../evil.txt") && s.contains(".."),
        "{s}"
    );
    // Nothing was written outside the extraction directory.
    assert!(!dir.path().join("evil.txt").exists());
    assert!(!dir
        .path()
        .parent()
        .map(|p| p.join("evil.txt").exists())
        .unwrap_or(false));
}

#[test]
fn absolute_path_rejected() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(
        dir.path(),
        "abs.fmu",
        &[md(), Entry::File("/tmp/skytop-abs-evil", b"x".to_vec())],
    );
    let (_, s) = load_err(&p, Limits::default());
    assert!(s.contains("abs.fmu") && s.contains("absolute"), "{s}");
    assert!(!Path::new("/tmp/skytop-abs-evil").exists());
}

#[test]
fn symlink_entry_rejected() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(
        dir.path(),
        "link.fmu",
        &[md(), Entry::Symlink("resources/passwd", "/etc/passwd")],
    );
    let (_, s) = load_err(&p, Limits::default());
    assert!(
        s.contains("link.fmu") && s.contains("resources/passwd") && s.contains("symbolic"),
        "{s}"
    );
}

#[test]
fn zip_bomb_rejected_by_inflated_size() {
    // 4 MiB of zeros deflates to a few KiB; the limit is 1 MiB.
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(
        dir.path(),
        "bomb.fmu",
        &[md(), Entry::File("resources/zeros.bin", vec![0u8; 4 << 20])],
    );
    assert!(std::fs::metadata(&p).expect("meta").len() < 64 * 1024);
    let limits = Limits {
        max_entries: 100,
        max_total_bytes: 1 << 20,
    };
    let (_, s) = load_err(&p, limits);
    assert!(
        s.contains("bomb.fmu") && s.contains("resources/zeros.bin") && s.contains("limit"),
        "{s}"
    );
}

#[test]
fn too_many_entries_rejected() {
    let dir = tempfile::tempdir().expect("tmp");
    let names: Vec<String> = (0..50).map(|i| format!("resources/f{i}")).collect();
    let mut entries = vec![md()];
    entries.extend(names.iter().map(|n| Entry::File(n.as_str(), vec![1])));
    let p = build_fmu(dir.path(), "many.fmu", &entries);
    let limits = Limits {
        max_entries: 10,
        max_total_bytes: 1 << 20,
    };
    let (_, s) = load_err(&p, limits);
    assert!(s.contains("many.fmu") && s.contains("51 entries"), "{s}");
}

#[test]
fn missing_binary_reported_with_its_path() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(dir.path(), "nobin.fmu", &[md()]);
    let (e, s) = load_err(&p, Limits::default());
    assert!(matches!(e, FmuError::MissingBinary { .. }), "{s}");
    assert!(
        s.contains("nobin.fmu") && s.contains("binaries/linux64/Probe.so"),
        "{s}"
    );
}

#[test]
fn corrupt_binary_reported() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(
        dir.path(),
        "junk.fmu",
        &[
            md(),
            Entry::File("binaries/linux64/Probe.so", b"not an ELF file".to_vec()),
        ],
    );
    let (e, s) = load_err(&p, Limits::default());
    assert!(matches!(e, FmuError::Load { .. }), "{s}");
    assert!(s.contains("Probe.so"), "{s}");
}

#[test]
fn not_a_zip_and_missing_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("text.fmu");
    std::fs::write(&p, "hello").expect("write");
    let (_, s) = load_err(&p, Limits::default());
    assert!(s.contains("text.fmu") && s.contains("zip"), "{s}");
    let (_, s) = load_err(&dir.path().join("absent.fmu"), Limits::default());
    assert!(s.contains("absent.fmu"), "{s}");
}

#[test]
fn unknown_xml_accepted_and_missing_parts_rejected() {
    let dir = tempfile::tempdir().expect("tmp");
    // Unknown elements/attributes: parsing passes, the binary is what is missing.
    let p = build_fmu(dir.path(), "ok.fmu", &[md()]);
    let (e, _) = load_err(&p, Limits::default());
    assert!(matches!(e, FmuError::MissingBinary { .. }));
    // No modelDescription.xml at all.
    let p = build_fmu(
        dir.path(),
        "nomd.fmu",
        &[Entry::File("readme.txt", b"x".to_vec())],
    );
    let (_, s) = load_err(&p, Limits::default());
    assert!(
        s.contains("nomd.fmu") && s.contains("modelDescription.xml"),
        "{s}"
    );
    // No guid: error names the file inside the archive.
    let bad = MD.replace(r#"guid="{1234}""#, "");
    let p = build_fmu(
        dir.path(),
        "noguid.fmu",
        &[Entry::File("modelDescription.xml", bad.into_bytes())],
    );
    let (e, s) = load_err(&p, Limits::default());
    assert!(matches!(e, FmuError::Xml { .. }), "{s}");
    assert!(
        s.contains("noguid.fmu/modelDescription.xml") && s.contains("guid"),
        "{s}"
    );
    // Wrong FMI version: error names the line.
    let bad = MD.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#);
    let p = build_fmu(
        dir.path(),
        "v1.fmu",
        &[Entry::File("modelDescription.xml", bad.into_bytes())],
    );
    let (_, s) = load_err(&p, Limits::default());
    assert!(s.contains("line 2") && s.contains("fmiVersion"), "{s}");
}

#[test]
fn validate_reports_the_first_failing_check() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = build_fmu(dir.path(), "nobin.fmu", &[md()]);
    let checks = skytop::validate::validate(&p);
    assert!(checks[0].problem.is_none(), "{checks:?}");
    let last = checks.last().expect("checks");
    assert!(
        last.problem
            .as_deref()
            .unwrap_or("")
            .contains("binaries/linux64/Probe.so"),
        "{checks:?}"
    );
}
