//! Packaging of the skytop FMUs: `DIR/<modelIdentifier>.fmu` with
//! `modelDescription.xml` (generated from the model's variable table),
//! `binaries/linux64/<modelIdentifier>.so` (the built `cdylib`) and
//! `documentation/` (equations and the variable table).
//!
//! The archive is deterministic: fixed entry order, fixed timestamps and
//! permissions, so the same sources give byte-identical FMUs.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use fmi2::{Model, ModelInfo};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One FMU this workspace builds.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinFmu {
    /// The model's static facts (identifier, variable table).
    pub info: ModelInfo,
    /// The model crate's README: equations, choices, defaults.
    pub readme: &'static str,
}

impl BuiltinFmu {
    /// The model identifier, also the FMU's file stem.
    pub fn identifier(&self) -> &'static str {
        self.info.model_identifier
    }

    /// File name of the shared library cargo builds for this FMU.
    pub fn library_file_name(&self) -> String {
        format!("lib{}.so", self.identifier())
    }
}

/// The FMUs of this workspace.
pub fn builtin_fmus() -> Vec<BuiltinFmu> {
    vec![
        BuiltinFmu {
            info: fmu_stand::ThrustStand::INFO,
            readme: include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../fmu-stand/README.md"
            )),
        },
        BuiltinFmu {
            info: fmu_controller::MassController::INFO,
            readme: include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../fmu-controller/README.md"
            )),
        },
    ]
}

/// The built-in FMU with this model identifier.
pub fn builtin(identifier: &str) -> Option<BuiltinFmu> {
    builtin_fmus()
        .into_iter()
        .find(|f| f.identifier() == identifier)
}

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
pub fn find_library(fmu: &BuiltinFmu) -> Result<PathBuf> {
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
pub fn documentation_html(fmu: &BuiltinFmu) -> String {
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

/// Writes `out_dir/<id>.fmu` for `fmu` with the binary `library`.
/// The archive is assembled in memory and written through a temporary file
/// renamed into place, so a failed run never leaves a truncated FMU.
pub fn package(fmu: &BuiltinFmu, library: &Path, out_dir: &Path) -> Result<PathBuf> {
    let id = fmu.identifier();
    let xml = fmi2::xml::model_description(&fmu.info).map_err(|e| anyhow::anyhow!("{id}: {e}"))?;
    let binary =
        std::fs::read(library).with_context(|| format!("reading {}", library.display()))?;
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let entries: [(String, Vec<u8>, u32); 4] = [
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
    ];
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), options(mode))
            .with_context(|| format!("{id}.fmu: adding {name}"))?;
        zip.write_all(&data)
            .with_context(|| format!("{id}.fmu: writing {name}"))?;
    }
    let bytes = zip
        .finish()
        .with_context(|| format!("{id}.fmu: finishing the archive"))?
        .into_inner();
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let target = out_dir.join(format!("{id}.fmu"));
    // Unchanged: leave the file alone (another run may be reading it).
    if std::fs::read(&target).is_ok_and(|old| old == bytes) {
        return Ok(target);
    }
    // A temporary name of its own per process and call, so that concurrent
    // runs packaging into the same directory never write the same file.
    static SEQ: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let seq = SEQ.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = out_dir.join(format!(".{id}.fmu.{}.{seq}.partial", std::process::id()));
    std::fs::write(&tmp, &bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &target)
        .with_context(|| format!("renaming {} to {}", tmp.display(), target.display()))?;
    Ok(target)
}

/// Packages every skytop FMU into `out_dir`; returns the paths.
pub fn package_all(out_dir: &Path) -> Result<Vec<PathBuf>> {
    builtin_fmus()
        .iter()
        .map(|fmu| {
            let lib = find_library(fmu)?;
            package(fmu, &lib, out_dir)
        })
        .collect()
}

/// The packaged built-in FMU `identifier`, (re)packaged into
/// `<executable dir>/fmus/` from the binaries built beside the runner.
pub fn builtin_fmu_path(identifier: &str) -> Result<PathBuf> {
    let fmu = builtin(identifier).with_context(|| {
        let known: Vec<&str> = builtin_fmus().iter().map(|f| f.identifier()).collect();
        format!(
            "'{identifier}' is not a built-in FMU (built-in: {})",
            known.join(", ")
        )
    })?;
    let lib = find_library(&fmu)?;
    let dir = lib
        .parent()
        .map(|d| d.join("fmus"))
        .unwrap_or_else(|| PathBuf::from("fmus"));
    package(&fmu, &lib, &dir)
}
