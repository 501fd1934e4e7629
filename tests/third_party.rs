//! The packaged FMUs in third-party FMI tools: fmpy (validate, simulate),
//! libcosim (libcosimpy) and fmu-manipulation-toolbox (`fmutool -check`);
//! the coupled system's SSP in fmpy's SSP simulation and in libcosim.
//! The checks themselves are in `tests/python/third_party.py`; this test
//! packages the FMUs and runs it with the Python environment that
//! `.ci/run` installs (`.venv/`, or `$SKYTOP_PYTHON`).

use std::path::PathBuf;
use std::process::Command;

fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("SKYTOP_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    assert!(
        venv.is_file(),
        "no Python environment with fmpy, libcosimpy and fmu-manipulation-toolbox: \
         run `bash .ci/setup-python` (creates .venv/) or set SKYTOP_PYTHON"
    );
    venv
}

#[test]
fn fmpy_libcosim_and_fmutool_accept_the_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    assert!(!fmus.is_empty());
    skytop::package::package_ssp(dir.path(), &fmus).expect("package the coupled system");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/third_party.py");
    let out = Command::new(python())
        .arg(&script)
        .arg(dir.path())
        .output()
        .expect("run the Python checks");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "third-party checks failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(&format!(
        "{} FMUs passed the third-party checks",
        fmus.len()
    )));
}
