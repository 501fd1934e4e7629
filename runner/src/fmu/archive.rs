//! Safe extraction of an `.fmu` (a zip archive) into a private directory.
//!
//! Rejected, with an error naming the archive and the entry:
//! * absolute paths and paths with `..` components (zip-slip);
//! * symbolic-link entries;
//! * more than [`Limits::max_entries`] entries, or more than
//!   [`Limits::max_total_bytes`] uncompressed bytes in total (zip bomb). The
//!   byte bound is enforced on the bytes actually inflated, not on the sizes
//!   the archive declares.

use std::fs;
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};

use crate::fmu::FmuError;

/// Bounds on what an archive may unpack to.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Maximum number of entries (files and directories).
    pub max_entries: usize,
    /// Maximum total uncompressed size, in bytes.
    pub max_total_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        // An FMU is a model description, one or two shared libraries and a
        // few resources: 10 000 entries and 1 GiB are far above any real one.
        Limits {
            max_entries: 10_000,
            max_total_bytes: 1 << 30,
        }
    }
}

/// What was extracted.
#[derive(Debug, Default)]
pub struct Extracted {
    pub entries: usize,
    pub total_bytes: u64,
    pub files: Vec<PathBuf>,
}

fn archive_error(archive: &Path, entry: Option<&str>, message: impl Into<String>) -> FmuError {
    FmuError::Archive {
        path: archive.to_path_buf(),
        entry: entry.map(str::to_owned),
        message: message.into(),
    }
}

/// Checks that an entry name is a plain relative path; returns it as a path.
fn safe_relative_path(name: &str) -> Result<PathBuf, String> {
    if name.is_empty() {
        return Err("empty entry name".into());
    }
    if name.contains('\0') {
        return Err("entry name contains a NUL byte".into());
    }
    // Zip names use '/', but some writers emit '\\': treat both as separators.
    let normalised = name.replace('\\', "/");
    if normalised.starts_with('/') {
        return Err("absolute path".into());
    }
    // A drive letter ("C:/...") is absolute on Windows.
    let bytes = normalised.as_bytes();
    if bytes.len() >= 2 && bytes[1] == b':' && bytes[0].is_ascii_alphabetic() {
        return Err("absolute path (drive letter)".into());
    }
    let mut out = PathBuf::new();
    for part in Path::new(&normalised).components() {
        match part {
            Component::Normal(p) => out.push(p),
            Component::CurDir => {}
            Component::ParentDir => return Err("path contains a '..' component".into()),
            Component::RootDir | Component::Prefix(_) => return Err("absolute path".into()),
        }
    }
    Ok(out)
}

/// Extracts `archive` into `dest` (which must exist), enforcing `limits`.
pub fn extract(archive: &Path, dest: &Path, limits: Limits) -> Result<Extracted, FmuError> {
    let file = fs::File::open(archive)
        .map_err(|e| archive_error(archive, None, format!("cannot open: {e}")))?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))
        .map_err(|e| archive_error(archive, None, format!("not a valid zip archive: {e}")))?;
    if zip.len() > limits.max_entries {
        return Err(archive_error(
            archive,
            None,
            format!(
                "{} entries, more than the limit of {} (zip bomb?)",
                zip.len(),
                limits.max_entries
            ),
        ));
    }
    let mut out = Extracted::default();
    let mut buf = vec![0u8; 64 * 1024];
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| archive_error(archive, None, format!("cannot read entry #{i}: {e}")))?;
        let name = entry.name().to_owned();
        let rel = safe_relative_path(&name).map_err(|m| archive_error(archive, Some(&name), m))?;
        if entry.is_symlink() {
            return Err(archive_error(
                archive,
                Some(&name),
                "symbolic-link entries are not allowed",
            ));
        }
        out.entries += 1;
        let target = dest.join(&rel);
        if entry.is_dir() {
            fs::create_dir_all(&target).map_err(|e| {
                archive_error(
                    archive,
                    Some(&name),
                    format!("cannot create directory: {e}"),
                )
            })?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(|e| {
                archive_error(
                    archive,
                    Some(&name),
                    format!("cannot create directory: {e}"),
                )
            })?;
        }
        let mut f = fs::File::create(&target)
            .map_err(|e| archive_error(archive, Some(&name), format!("cannot create file: {e}")))?;
        loop {
            let n = entry
                .read(&mut buf)
                .map_err(|e| archive_error(archive, Some(&name), format!("cannot inflate: {e}")))?;
            if n == 0 {
                break;
            }
            out.total_bytes += n as u64;
            if out.total_bytes > limits.max_total_bytes {
                return Err(archive_error(
                    archive,
                    Some(&name),
                    format!(
                        "uncompressed size exceeds the limit of {} bytes (zip bomb?)",
                        limits.max_total_bytes
                    ),
                ));
            }
            f.write_all(&buf[..n])
                .map_err(|e| archive_error(archive, Some(&name), format!("cannot write: {e}")))?;
        }
        out.files.push(rel);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::safe_relative_path;

    #[test]
    fn relative_paths() {
        assert!(safe_relative_path("binaries/linux64/a.so").is_ok());
        assert!(safe_relative_path("./modelDescription.xml").is_ok());
        assert!(safe_relative_path("/etc/passwd").is_err());
        assert!(safe_relative_path("a/../../x").is_err());
        assert!(safe_relative_path("..\\x").is_err());
        assert!(safe_relative_path("C:/x").is_err());
        assert!(safe_relative_path("").is_err());
    }
}
