//! The Python side of the third-party checks: the interpreter (with fmpy,
//! libcosimpy and fmu-manipulation-toolbox: `bash .ci/setup-python`) and
//! one run of a script of `tests/python/`.

#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;

/// `$SKYTOP_PYTHON`, else the workspace's `.venv/bin/python`, as `skytop
/// bench` finds it.
pub fn python() -> PathBuf {
    skytop::bench::python(None).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Runs `tests/python/<script>` with `args`, prints its standard output
/// and returns it; fails the test, with both outputs, unless it exits 0.
pub fn run_script<I, A>(script: &str, args: I) -> String
where
    I: IntoIterator<Item = A>,
    A: AsRef<OsStr>,
{
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python")
        .join(script);
    let out = Command::new(python())
        .arg(&path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("run {}: {e}", path.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{script} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}
