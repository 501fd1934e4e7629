//! Packaging of the FMUs of [`registry::FMUS`]: `DIR/<modelIdentifier>.fmu` with
//! `modelDescription.xml` (generated from the model's variable table),
//! `binaries/linux64/<modelIdentifier>.so` (the built `cdylib`) and
//! `documentation/` (equations and the variable table).
//!
//! The archive is deterministic: fixed entry order, fixed timestamps and
//! permissions, so the same sources give byte-identical FMUs.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::registry::{self, FmuEntry};

/// Directories searched for the built shared libraries: `$SKYTOP_LIB_DIR`
/// if set, then the directory of the running executable and its parent
/// (cargo puts test executables one level down, in `deps/`).
pub fn library_search_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(d) = std::env::var_os("SKYTOP_LIB_DIR") {
        dirs.push(PathBuf::from(d));
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe.parent() {
            dirs.push(dir.to_path_buf());
            if let Some(up) = dir.parent() {
                dirs.push(up.to_path_buf());
            }
        }
    }
    dirs
}

/// Finds the shared library of `fmu` in [`library_search_dirs`].
pub fn find_library(fmu: &FmuEntry) -> Result<PathBuf> {
    let name = fmu.library_file_name();
    let dirs = library_search_dirs();
    for d in &dirs {
        let p = d.join(&name);
        if p.is_file() {
            return Ok(p);
        }
    }
    let searched: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    bail!(
        "{name} not found (searched {}); build the FMU binaries first with `cargo build --release --workspace`, or set SKYTOP_LIB_DIR",
        searched.join(", ")
    )
}

fn options(unix_mode: u32) -> SimpleFileOptions {
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(unix_mode)
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `documentation/index.html`: the description, the variable table and the
/// equations (the model crate's README, shown as text).
pub fn documentation_html(fmu: &FmuEntry) -> String {
    let info = &fmu.info;
    let mut rows = String::new();
    for (vr, v) in info.variables.iter().enumerate() {
        let unit = match (v.unit, v.display_unit) {
            (Some(u), Some(d)) => format!("{u} (display {d})"),
            (Some(u), None) => u.to_string(),
            _ => String::new(),
        };
        let start = if v.has_start() {
            match v.start {
                fmi2::Start::Real(x) => format!("{x:?}"),
                fmi2::Start::Integer(x) => x.to_string(),
                fmi2::Start::Boolean(x) => x.to_string(),
            }
        } else {
            "calculated".to_string()
        };
        let range = if v.min.is_some() || v.max.is_some() {
            v.range_text()
        } else {
            String::new()
        };
        rows.push_str(&format!(
            "<tr><td>{vr}</td><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(v.name),
            v.causality,
            v.variability,
            html_escape(&start),
            html_escape(&unit),
            html_escape(&range),
            html_escape(v.description)
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}</p>\n<p>GUID <code>{guid}</code></p>\n\
         <h2>Variables</h2>\n<table border=\"1\" cellspacing=\"0\" cellpadding=\"3\">\n\
         <tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>range</th><th>description</th></tr>\n\
         {rows}</table>\n<h2>Equations and modelling choices</h2>\n<pre>{readme}</pre>\n</body></html>\n",
        id = html_escape(info.model_identifier),
        desc = html_escape(info.description),
        guid = fmi2::xml::guid(info),
        readme = html_escape(fmu.readme),
    )
}

/// The files of the FMU `fmu` with the binary `library`: (name, data, unix mode).
fn fmu_entries(fmu: &FmuEntry, library: &Path) -> Result<[(String, Vec<u8>, u32); 4]> {
    let id = fmu.model_identifier();
    let xml = fmi2::xml::model_description(&fmu.info).map_err(|e| anyhow::anyhow!("{id}: {e}"))?;
    let binary =
        std::fs::read(library).with_context(|| format!("reading {}", library.display()))?;
    Ok([
        ("modelDescription.xml".to_string(), xml.into_bytes(), 0o644),
        (format!("binaries/linux64/{id}.so"), binary, 0o755),
        (
            "documentation/index.html".to_string(),
            documentation_html(fmu).into_bytes(),
            0o644,
        ),
        (
            "documentation/variables.md".to_string(),
            fmi2::xml::variable_table_markdown(&fmu.info).into_bytes(),
            0o644,
        ),
    ])
}

/// Writes `out_dir/<id>.fmu` for `fmu` with the binary `library`.
/// The archive is assembled in memory and written through a temporary file
/// renamed into place, so a failed run never leaves a truncated FMU.
pub fn package(fmu: &FmuEntry, library: &Path, out_dir: &Path) -> Result<PathBuf> {
    let name = fmu.fmu_file_name();
    let bytes = zip_entries(&name, fmu_entries(fmu, library)?)?;
    write_archive(out_dir, &name, &bytes)
}

/// [`package`], skipped when `out_dir` already holds the FMU of exactly
/// these contents: a key file beside it records a hash of the entries and
/// the archive's size and modification time, written after the archive.
/// Compressing the binary is most of a short run's time, and `skytop run`
/// packages the built-in FMUs on every run.
pub fn package_reusing(fmu: &FmuEntry, library: &Path, out_dir: &Path) -> Result<PathBuf> {
    use std::hash::{Hash, Hasher};
    let name = fmu.fmu_file_name();
    let entries = fmu_entries(fmu, library)?;
    let mut h = std::hash::DefaultHasher::new();
    entries.hash(&mut h);
    let contents = h.finish();
    let target = out_dir.join(&name);
    let key_file = format!(".{name}.key");
    let key_of = |target: &Path| -> Option<String> {
        let m = std::fs::metadata(target).ok()?;
        let mtime = m
            .modified()
            .ok()?
            .duration_since(std::time::UNIX_EPOCH)
            .ok()?;
        Some(format!("{contents:016x} {} {}", m.len(), mtime.as_nanos()))
    };
    if let (Some(key), Ok(stored)) = (
        key_of(&target),
        std::fs::read_to_string(out_dir.join(&key_file)),
    ) {
        if stored == key {
            return Ok(target);
        }
    }
    let bytes = zip_entries(&name, entries)?;
    let target = write_archive(out_dir, &name, &bytes)?;
    if let Some(key) = key_of(&target) {
        write_archive(out_dir, &key_file, key.as_bytes())?;
    }
    Ok(target)
}

/// A deterministic zip archive of `(name, data, unix mode)` entries.
fn zip_entries(
    archive: &str,
    entries: impl IntoIterator<Item = (String, Vec<u8>, u32)>,
) -> Result<Vec<u8>> {
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), options(mode))
            .with_context(|| format!("{archive}: adding {name}"))?;
        zip.write_all(&data)
            .with_context(|| format!("{archive}: writing {name}"))?;
    }
    Ok(zip
        .finish()
        .with_context(|| format!("{archive}: finishing the archive"))?
        .into_inner())
}

/// Writes `out_dir/file_name` through a temporary file renamed into place,
/// so a failed run never leaves a truncated archive; an unchanged file is
/// left alone (another run may be reading it).
fn write_archive(out_dir: &Path, file_name: &str, bytes: &[u8]) -> Result<PathBuf> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let target = out_dir.join(file_name);
    if std::fs::read(&target).is_ok_and(|old| old == bytes) {
        return Ok(target);
    }
    // A temporary name of its own per process and call, so that concurrent
    // runs packaging into the same directory never write the same file.
    static SEQ: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let seq = SEQ.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = out_dir.join(format!(".{file_name}.{}.{seq}.partial", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &target)
        .with_context(|| format!("renaming {} to {}", tmp.display(), target.display()))?;
    Ok(target)
}

/// File name of the coupled system that `skytop package` writes beside the
/// FMUs.
pub const SSP_FILE: &str = "StandWithController.ssp";

/// The operational system as an SSP: the connections from stand outputs to
/// controller inputs and back (`(from instance, variable, to instance,
/// variable)`), with the shaker stand and the controller's mode 3.
const SSP_CONNECTIONS: [(&str, &str, &str, &str); 5] = [
    ("stand", "z_sensor", "controller", "z_sensor"),
    ("stand", "force_sin", "controller", "force_sin"),
    ("stand", "force_cos", "controller", "force_cos"),
    ("stand", "drive_speed", "controller", "drive_speed"),
    ("controller", "drive_frequency", "stand", "drive_frequency"),
];
/// Outputs exposed as connectors for recording, beyond the connected ones.
const SSP_RECORDED: [(&str, &str); 4] = [
    ("stand", "mass"),
    ("stand", "omega_n"),
    ("controller", "mass"),
    ("controller", "frequency"),
];
/// Parameters bound in the SSD (`(instance, variable, Integer value)`).
const SSP_PARAMETERS: [(&str, &str, i32); 2] =
    [("stand", "actuator", 2), ("controller", "mode", 3)];

fn ssp_instances() -> [(&'static str, &'static FmuEntry); 2] {
    let get = |id: &str| registry::find(id).expect("a registered FMU");
    [
        ("stand", get("ThrustStand")),
        ("controller", get("MassController")),
    ]
}

/// `SystemStructure.ssd` of [`SSP_FILE`]: SSP 1.0, connector types taken
/// from the FMUs' variable tables.
pub fn system_structure() -> Result<String> {
    use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
    let instances = ssp_instances();
    let type_of = |inst: &str, var: &str| -> Result<&'static str> {
        let (_, fmu) = instances
            .iter()
            .find(|(n, _)| *n == inst)
            .context("SSP instance")?;
        let v = fmu
            .info
            .variables
            .iter()
            .find(|v| v.name == var)
            .with_context(|| format!("SSP: {} has no variable '{var}'", fmu.model_identifier()))?;
        Ok(match v.var_type() {
            fmi2::VarType::Real => "Real",
            fmi2::VarType::Integer => "Integer",
            fmi2::VarType::Boolean => "Boolean",
        })
    };
    let mut w = quick_xml::Writer::new_with_indent(Vec::new(), b' ', 2);
    let io = |e: std::io::Error| anyhow::anyhow!("writing SystemStructure.ssd: {e}");
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(io)?;
    let root = BytesStart::new("ssd:SystemStructureDescription").with_attributes([
        (
            "xmlns:ssc",
            "http://ssp-standard.org/SSP1/SystemStructureCommon",
        ),
        (
            "xmlns:ssd",
            "http://ssp-standard.org/SSP1/SystemStructureDescription",
        ),
        (
            "xmlns:ssv",
            "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        ),
        ("version", "1.0"),
        ("name", "ResonanceMassMeasurement"),
    ]);
    w.write_event(Event::Start(root)).map_err(io)?;
    w.write_event(Event::Start(BytesStart::new("ssd:System").with_attributes([
        ("name", "stand_and_controller"),
        ("description", "ThrustStand with the electrodynamic shaker, MassController in the operational mode 3"),
    ])))
    .map_err(io)?;
    w.write_event(Event::Start(BytesStart::new("ssd:Elements")))
        .map_err(io)?;
    for (inst, fmu) in &instances {
        let source = format!("resources/{}", fmu.fmu_file_name());
        w.write_event(Event::Start(
            BytesStart::new("ssd:Component").with_attributes([
                ("name", *inst),
                ("type", "application/x-fmu-sharedlibrary"),
                ("source", source.as_str()),
            ]),
        ))
        .map_err(io)?;
        w.write_event(Event::Start(BytesStart::new("ssd:Connectors")))
            .map_err(io)?;
        let mut connectors: Vec<(&str, &str)> = Vec::new();
        for (fi, fv, ti, tv) in SSP_CONNECTIONS {
            if fi == *inst {
                connectors.push((fv, "output"));
            }
            if ti == *inst {
                connectors.push((tv, "input"));
            }
        }
        connectors.extend(
            SSP_RECORDED
                .iter()
                .filter(|(i, _)| i == inst)
                .map(|(_, v)| (*v, "output")),
        );
        for (var, kind) in connectors {
            w.write_event(Event::Start(
                BytesStart::new("ssd:Connector").with_attributes([("name", var), ("kind", kind)]),
            ))
            .map_err(io)?;
            let ty = format!("ssc:{}", type_of(inst, var)?);
            w.write_event(Event::Empty(BytesStart::new(ty.as_str())))
                .map_err(io)?;
            w.write_event(Event::End(BytesEnd::new("ssd:Connector")))
                .map_err(io)?;
        }
        w.write_event(Event::End(BytesEnd::new("ssd:Connectors")))
            .map_err(io)?;
        let params: Vec<_> = SSP_PARAMETERS
            .iter()
            .filter(|(i, _, _)| i == inst)
            .collect();
        if !params.is_empty() {
            for tag in [
                "ssd:ParameterBindings",
                "ssd:ParameterBinding",
                "ssd:ParameterValues",
            ] {
                w.write_event(Event::Start(BytesStart::new(tag)))
                    .map_err(io)?;
            }
            w.write_event(Event::Start(
                BytesStart::new("ssv:ParameterSet")
                    .with_attributes([("version", "1.0"), ("name", *inst)]),
            ))
            .map_err(io)?;
            w.write_event(Event::Start(BytesStart::new("ssv:Parameters")))
                .map_err(io)?;
            for (_, var, value) in params {
                type_of(inst, var)?;
                w.write_event(Event::Start(
                    BytesStart::new("ssv:Parameter").with_attributes([("name", *var)]),
                ))
                .map_err(io)?;
                let value = value.to_string();
                w.write_event(Event::Empty(
                    BytesStart::new("ssv:Integer").with_attributes([("value", value.as_str())]),
                ))
                .map_err(io)?;
                w.write_event(Event::End(BytesEnd::new("ssv:Parameter")))
                    .map_err(io)?;
            }
            for tag in [
                "ssv:Parameters",
                "ssv:ParameterSet",
                "ssd:ParameterValues",
                "ssd:ParameterBinding",
                "ssd:ParameterBindings",
            ] {
                w.write_event(Event::End(BytesEnd::new(tag))).map_err(io)?;
            }
        }
        w.write_event(Event::End(BytesEnd::new("ssd:Component")))
            .map_err(io)?;
    }
    w.write_event(Event::End(BytesEnd::new("ssd:Elements")))
        .map_err(io)?;
    w.write_event(Event::Start(BytesStart::new("ssd:Connections")))
        .map_err(io)?;
    for (fi, fv, ti, tv) in SSP_CONNECTIONS {
        type_of(fi, fv)?;
        type_of(ti, tv)?;
        w.write_event(Event::Empty(
            BytesStart::new("ssd:Connection").with_attributes([
                ("startElement", fi),
                ("startConnector", fv),
                ("endElement", ti),
                ("endConnector", tv),
            ]),
        ))
        .map_err(io)?;
    }
    w.write_event(Event::End(BytesEnd::new("ssd:Connections")))
        .map_err(io)?;
    w.write_event(Event::End(BytesEnd::new("ssd:System")))
        .map_err(io)?;
    w.write_event(Event::Empty(
        BytesStart::new("ssd:DefaultExperiment")
            .with_attributes([("startTime", "0"), ("stopTime", "70")]),
    ))
    .map_err(io)?;
    w.write_event(Event::End(BytesEnd::new("ssd:SystemStructureDescription")))
        .map_err(io)?;
    let mut xml = String::from_utf8(w.into_inner()).context("SystemStructure.ssd is not UTF-8")?;
    xml.push('\n');
    Ok(xml)
}

/// Writes `out_dir/`[`SSP_FILE`]: the stand and the controller coupled as
/// the operational system, for fmpy (`fmpy.ssp.simulation.simulate_ssp`),
/// libcosim and other SSP tools. `fmus` are the packaged FMUs.
pub fn package_ssp(out_dir: &Path, fmus: &[PathBuf]) -> Result<PathBuf> {
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        system_structure()?.into_bytes(),
        0o644,
    )];
    for (_, fmu) in ssp_instances() {
        let name = fmu.fmu_file_name();
        let path = fmus
            .iter()
            .find(|p| p.file_name().is_some_and(|f| f == name.as_str()))
            .with_context(|| format!("{SSP_FILE}: {name} was not packaged"))?;
        let data = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        entries.push((format!("resources/{name}"), data, 0o644));
    }
    let bytes = zip_entries(SSP_FILE, entries)?;
    write_archive(out_dir, SSP_FILE, &bytes)
}

/// Packages every FMU of [`registry::FMUS`] into `out_dir`; returns the
/// paths, in registry order.
pub fn package_all(out_dir: &Path) -> Result<Vec<PathBuf>> {
    registry::FMUS
        .iter()
        .map(|fmu| {
            let lib = find_library(fmu)?;
            package(fmu, &lib, out_dir)
        })
        .collect()
}

/// The packaged built-in FMU `fmu`, (re)packaged into
/// `<executable dir>/fmus/` from the binaries built beside the runner.
pub fn builtin_fmu_path(fmu: &FmuEntry) -> Result<PathBuf> {
    let lib = find_library(fmu)?;
    let dir = lib
        .parent()
        .map(|d| d.join("fmus"))
        .unwrap_or_else(|| PathBuf::from("fmus"));
    package_reusing(fmu, &lib, &dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second packaging of the same contents leaves the archive alone; a
    /// changed binary is packaged anew.
    #[test]
    fn reuses_an_unchanged_package_and_repackages_a_changed_one() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("libAny.so");
        std::fs::write(&lib, b"first binary").unwrap();
        let fmu = &registry::FMUS[0];
        let out = dir.path().join("fmus");
        let path = package_reusing(fmu, &lib, &out).unwrap();
        let first = std::fs::read(&path).unwrap();
        let stamp = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(package_reusing(fmu, &lib, &out).unwrap(), path);
        assert_eq!(std::fs::metadata(&path).unwrap().modified().unwrap(), stamp);
        assert_eq!(std::fs::read(&path).unwrap(), first);
        // The reused archive is what `package` writes.
        let fresh = dir.path().join("fresh");
        assert_eq!(
            std::fs::read(package(fmu, &lib, &fresh).unwrap()).unwrap(),
            first
        );
        std::fs::write(&lib, b"second binary").unwrap();
        package_reusing(fmu, &lib, &out).unwrap();
        let second = std::fs::read(&path).unwrap();
        assert_ne!(second, first);
        assert_eq!(
            std::fs::read(package(fmu, &lib, &fresh).unwrap()).unwrap(),
            second
        );
    }
}
