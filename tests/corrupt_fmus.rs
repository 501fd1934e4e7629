//! Corrupt copies of a packaged FMU against the importer (`skytop::fmu`):
//! a truncated archive, binaries for another machine and another OS, a
//! binary missing an FMI function, a value reference out of range, a name
//! that is not UTF-8, XML nested 100,000 deep. Each is its own named error
//! (no panic); a 50 MB attribute loads, in linear time. Nothing is written outside
//! the directories the test owns: the importer's temporary directories
//! (under a `TMPDIR` of the test's own) are all removed again. (The archive
//! attacks themselves, zip slip, symlinks, bombs, are in
//! runner/tests/importer.rs.)

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use skytop::fmu::{Fmu, FmuError};

/// `src` copied to `dst` with each entry passed through `edit`.
fn rezip(src: &Path, dst: &Path, edit: impl Fn(&str, Vec<u8>) -> Vec<u8>) {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    for i in 0..zin.len() {
        let mut e = zin.by_index(i).unwrap();
        let name = e.name().to_string();
        let mut data = Vec::new();
        e.read_to_end(&mut data).unwrap();
        zout.start_file(name.as_str(), zip::write::SimpleFileOptions::default())
            .unwrap();
        zout.write_all(&edit(&name, data)).unwrap();
    }
    zout.finish().unwrap();
}

/// `modelDescription.xml` edited as text.
fn xml_edit(f: impl Fn(String) -> Vec<u8>) -> impl Fn(&str, Vec<u8>) -> Vec<u8> {
    move |name, data| {
        if name == "modelDescription.xml" {
            f(String::from_utf8(data).unwrap())
        } else {
            data
        }
    }
}

/// The binary edited as bytes.
fn so_edit(f: impl Fn(&mut Vec<u8>)) -> impl Fn(&str, Vec<u8>) -> Vec<u8> {
    move |name, mut data| {
        if name.ends_with(".so") {
            f(&mut data);
        }
        data
    }
}

fn load_err(path: &Path) -> FmuError {
    match Fmu::load(path) {
        Ok(_) => panic!("{} loaded, expected an error", path.display()),
        Err(e) => e,
    }
}

/// One test (the only one in this binary), because it points `TMPDIR` at a
/// directory of its own to see what the importer leaves behind.
#[test]
fn corrupt_fmus_are_named_errors_and_leave_nothing_behind() {
    let tmp = tempfile::tempdir().unwrap();
    let sandbox = tmp.path().join("tmp");
    std::fs::create_dir(&sandbox).unwrap();
    std::env::set_var("TMPDIR", &sandbox);
    let zoo = tmp.path().join("zoo");
    std::fs::create_dir(&zoo).unwrap();
    let packaged = skytop::package::package_all(&zoo).expect("package the FMUs");
    let src = &packaged[0];
    let mut made: Vec<PathBuf> = packaged.clone();
    let mut case = |name: &str, edit: &dyn Fn(&Path)| -> (FmuError, String) {
        let p = zoo.join(name);
        edit(&p);
        made.push(p.clone());
        let e = load_err(&p);
        let text = e.to_string();
        println!("{name}: {text}");
        (e, text)
    };

    // Half of the archive: its central directory is gone.
    let (e, s) = case("truncated.fmu", &|p| {
        let bytes = std::fs::read(src).unwrap();
        std::fs::write(p, &bytes[..bytes.len() / 2]).unwrap();
    });
    assert!(matches!(e, FmuError::Archive { .. }), "{s}");
    assert!(s.contains("truncated.fmu") && s.contains("zip"), "{s}");

    // The ELF header says AArch64 (e_machine 0xB7): refused before the
    // loader, with both platforms named.
    let (e, s) = case("aarch64.fmu", &|p| {
        rezip(
            src,
            p,
            so_edit(|d| {
                d[18] = 0xB7;
                d[19] = 0;
            }),
        )
    });
    assert!(matches!(e, FmuError::Load { .. }), "{s}");
    assert!(
        s.contains(".so") && s.contains("aarch64") && s.contains("x86_64"),
        "{s}"
    );

    // A Windows DLL shipped under binaries/linux64 (PE header "MZ").
    let (e, s) = case("windows-dll.fmu", &|p| {
        rezip(
            src,
            p,
            so_edit(|d| {
                d[..4].copy_from_slice(b"MZ\x90\0");
            }),
        )
    });
    assert!(matches!(e, FmuError::Load { .. }), "{s}");
    assert!(s.contains("Windows (PE)"), "{s}");

    // fmi2DoStep renamed in the dynamic string table: not exported.
    let (e, s) = case("no-dostep.fmu", &|p| {
        rezip(
            src,
            p,
            so_edit(|d| {
                let pat = b"\0fmi2DoStep\0";
                let hits: Vec<usize> = (0..d.len() - pat.len())
                    .filter(|&i| &d[i..i + pat.len()] == pat)
                    .collect();
                assert!(!hits.is_empty(), "fmi2DoStep not in the binary");
                for i in hits {
                    d[i + 1] = b'x';
                }
            }),
        )
    });
    assert!(
        matches!(&e, FmuError::MissingSymbol { symbol, .. } if symbol == "fmi2DoStep"),
        "{s}"
    );

    // A value reference beyond u32.
    let (e, s) = case("vr-out-of-range.fmu", &|p| {
        rezip(
            src,
            p,
            xml_edit(|x| {
                x.replacen("valueReference=\"1\"", "valueReference=\"4294967296\"", 1)
                    .into_bytes()
            }),
        )
    });
    assert!(matches!(e, FmuError::Xml { line: Some(_), .. }), "{s}");
    assert!(s.contains("4294967296"), "{s}");

    // A byte 0xFF in the first name attribute.
    let (e, s) = case("non-utf8.fmu", &|p| {
        rezip(
            src,
            p,
            xml_edit(|x| {
                let at = x.find("name=\"").unwrap() + "name=\"".len();
                let mut b = x.into_bytes();
                b.insert(at, 0xFF);
                b
            }),
        )
    });
    assert!(matches!(e, FmuError::Xml { .. }), "{s}");
    assert!(s.contains("UTF-8"), "{s}");

    // Vendor annotations nested 100,000 deep: refused at the depth limit.
    let (e, s) = case("deeply-nested.fmu", &|p| {
        rezip(
            src,
            p,
            xml_edit(|x| {
                let n = 100_000;
                let deep = format!(
                    "<VendorAnnotations>{}{}</VendorAnnotations>",
                    "<a>".repeat(n),
                    "</a>".repeat(n)
                );
                x.replacen("<ModelVariables>", &format!("{deep}<ModelVariables>"), 1)
                    .into_bytes()
            }),
        )
    });
    assert!(matches!(e, FmuError::Xml { line: Some(_), .. }), "{s}");
    assert!(s.contains("nested deeper than"), "{s}");

    // A 50 MB description attribute is legal XML and no limit is reached:
    // the FMU loads, in time linear in the text (the line numbers of the
    // error messages are counted incrementally).
    let p = zoo.join("huge-attribute.fmu");
    rezip(
        src,
        &p,
        xml_edit(|x| {
            let huge = format!("description=\"{}", "x".repeat(50_000_000));
            x.replacen("description=\"", &huge, 1).into_bytes()
        }),
    );
    made.push(p.clone());
    let started = std::time::Instant::now();
    let fmu = Fmu::load(&p).expect("a long attribute is accepted");
    let took = started.elapsed().as_secs_f64();
    println!("huge-attribute.fmu: loaded in {took:.2} s");
    // 10 s: 50 MB parsed linearly takes well under a second; the quadratic
    // line count this guards against took 20 s.
    assert!(took < 10.0, "loading took {took} s");
    drop(fmu);

    // Nothing left behind: the importer's temporary directories are gone,
    // and the zoo holds exactly the files the test made.
    let left: Vec<_> = std::fs::read_dir(&sandbox)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let mut in_zoo: Vec<PathBuf> = std::fs::read_dir(&zoo)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    in_zoo.sort();
    made.sort();
    assert_eq!(in_zoo, made);
}
