//! Packaging of the skytop FMUs.

use std::path::{Path, PathBuf};

/// Builds and packages every skytop FMU into `out_dir`; returns the paths.
pub fn package_all(out_dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let _ = out_dir;
    anyhow::bail!("packaging not built yet")
}
