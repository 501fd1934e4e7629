//! The binaries inside the packaged FMUs load on an old Linux: no glibc
//! symbol version newer than GLIBC_2.17 (`objdump -T`), and no shared
//! library beyond libc, libm, libgcc_s, libpthread, libdl and the loader
//! (`readelf -d`). Checked on the `.so` taken out of each `.fmu` that
//! `skytop package` writes, so it is exactly what is shipped.
//!
//! `.ci/build-portable` builds the glibc 2.17 binaries (cargo-zigbuild) and
//! `.ci/run` packages from them (`SKYTOP_LIB_DIR`) with
//! `SKYTOP_REQUIRE_PORTABLE=1`, which makes the glibc limit an assertion. A
//! plain `cargo build` links against the build machine's glibc; without that
//! variable the test prints the newest version those binaries need and
//! checks the library list only.

use std::io::Read;
use std::path::Path;
use std::process::Command;

use skytop::registry::FMUS;

/// The newest glibc symbol version the packaged binaries may reference.
const GLIBC_LIMIT: [u32; 3] = [2, 17, 0];

/// The shared libraries a packaged binary may need: glibc's parts, the
/// unwinder, the loader.
const ALLOWED_NEEDED: [&str; 6] = [
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "libpthread.so.0",
    "libdl.so.2",
    "ld-linux-x86-64.so.2",
];

/// `GLIBC_2.17` → `[2, 17, 0]`.
fn parse_version(v: &str) -> Option<[u32; 3]> {
    let mut out = [0u32; 3];
    let mut parts = v.split('.');
    for slot in &mut out {
        match parts.next() {
            Some(p) => *slot = p.parse().ok()?,
            None => break,
        }
    }
    parts.next().is_none().then_some(out)
}

/// Every `GLIBC_x.y[.z]` symbol version `objdump -T` lists, with the symbol
/// (from the dynamic symbol table's lines, `... (GLIBC_2.34) name`).
fn glibc_versions(objdump_t: &str) -> Vec<([u32; 3], String)> {
    let mut out = Vec::new();
    for line in objdump_t.lines() {
        let Some(start) = line.find("GLIBC_") else {
            continue;
        };
        let rest = &line[start + "GLIBC_".len()..];
        let end = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(rest.len());
        let symbol = line.split_whitespace().last().unwrap_or("").to_string();
        if let Some(v) = parse_version(&rest[..end]) {
            out.push((v, symbol));
        }
    }
    out
}

/// The `NEEDED` entries of `readelf -d`.
fn needed(readelf_d: &str) -> Vec<String> {
    readelf_d
        .lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| {
            let a = l.find('[')?;
            let b = l.rfind(']')?;
            Some(l[a + 1..b].to_string())
        })
        .collect()
}

fn tool(name: &str, args: &[&str], file: &Path) -> String {
    let out = Command::new(name)
        .args(args)
        .arg(file)
        .output()
        .unwrap_or_else(|e| panic!("{name} (binutils) is not installed: {e}"));
    assert!(
        out.status.success(),
        "{name} {args:?} {} failed: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn version_text(v: [u32; 3]) -> String {
    if v[2] == 0 {
        format!("GLIBC_{}.{}", v[0], v[1])
    } else {
        format!("GLIBC_{}.{}.{}", v[0], v[1], v[2])
    }
}

/// The parsers on `objdump`/`readelf` lines of a binary linked against a
/// new glibc: what the check below must catch.
#[test]
fn the_checks_see_a_new_glibc_symbol_and_a_foreign_library() {
    let objdump = "\
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.2.5) malloc
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.34) __libc_start_main
0000000000000000  w   D  *UND*\t0000000000000000              statx
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.3.4) __memcpy_chk
";
    let v = glibc_versions(objdump);
    assert_eq!(
        v,
        vec![
            ([2, 2, 5], "malloc".to_string()),
            ([2, 34, 0], "__libc_start_main".to_string()),
            ([2, 3, 4], "__memcpy_chk".to_string()),
        ]
    );
    let too_new: Vec<_> = v.iter().filter(|(v, _)| *v > GLIBC_LIMIT).collect();
    assert_eq!(too_new.len(), 1);
    assert_eq!(version_text(too_new[0].0), "GLIBC_2.34");
    let readelf = " 0x0000000000000001 (NEEDED)             Shared library: [libstdc++.so.6]\n \
                   0x0000000000000001 (NEEDED)             Shared library: [libc.so.6]\n \
                   0x000000000000000e (SONAME)             Library soname: [libX.so]\n";
    assert_eq!(needed(readelf), ["libstdc++.so.6", "libc.so.6"]);
    assert!(!ALLOWED_NEEDED.contains(&"libstdc++.so.6"));
}

#[test]
fn packaged_binaries_need_glibc_2_17_and_only_the_system_libraries() {
    let required = std::env::var_os("SKYTOP_REQUIRE_PORTABLE").is_some_and(|v| v == "1");
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    let mut too_new = Vec::new();
    for (fmu, path) in FMUS.iter().zip(&fmus) {
        let id = fmu.model_identifier();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
        let mut so = Vec::new();
        zip.by_name(&format!("binaries/linux64/{id}.so"))
            .unwrap()
            .read_to_end(&mut so)
            .unwrap();
        // What is packaged is the binary found for packaging (the portable
        // build when SKYTOP_LIB_DIR names it).
        let lib = skytop::package::find_library(fmu).unwrap();
        assert_eq!(
            so,
            std::fs::read(&lib).unwrap(),
            "{id}: the packaged binary is not {}",
            lib.display()
        );
        let file = dir.path().join(format!("{id}.so"));
        std::fs::write(&file, &so).unwrap();

        let versions = glibc_versions(&tool("objdump", &["-T"], &file));
        // Every binary calls malloc and friends: no versions at all means
        // the parse failed, not that the binary is portable.
        assert!(
            versions.len() > 10,
            "{id}: objdump -T shows {} glibc symbol versions",
            versions.len()
        );
        let newest = versions.iter().map(|(v, _)| *v).max().unwrap();
        let newer: Vec<String> = versions
            .iter()
            .filter(|(v, _)| *v > GLIBC_LIMIT)
            .map(|(v, s)| format!("{s}@{}", version_text(*v)))
            .collect();
        println!(
            "{id}: {} ({} bytes): newest symbol version {}; {} symbols newer than {}",
            lib.display(),
            so.len(),
            version_text(newest),
            newer.len(),
            version_text(GLIBC_LIMIT)
        );
        if !newer.is_empty() {
            too_new.push(format!("{id}: {}", newer.join(", ")));
        }

        let libs = needed(&tool("readelf", &["-d"], &file));
        println!("{id}: NEEDED {libs:?}");
        assert!(libs.iter().any(|l| l == "libc.so.6"), "{id}: {libs:?}");
        let foreign: Vec<&String> = libs
            .iter()
            .filter(|l| !ALLOWED_NEEDED.contains(&l.as_str()))
            .collect();
        assert!(
            foreign.is_empty(),
            "{id} needs libraries beyond glibc, libgcc_s and the loader: {foreign:?}"
        );
    }
    if required {
        assert!(
            too_new.is_empty(),
            "packaged binaries need a glibc newer than {}:\n{}",
            version_text(GLIBC_LIMIT),
            too_new.join("\n")
        );
    } else if !too_new.is_empty() {
        println!(
            "not portable (SKYTOP_REQUIRE_PORTABLE is not 1, so not asserted; \
             build with .ci/build-portable and set SKYTOP_LIB_DIR):\n{}",
            too_new.join("\n")
        );
    }
}
