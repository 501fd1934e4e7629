//! The packaged FMUs in third-party FMI tools: fmpy (validate, simulate),
//! libcosim (libcosimpy) and fmu-manipulation-toolbox (`fmutool -check`);
//! the coupled system's SSP in fmpy's SSP simulation and in libcosim.
//! The checks themselves are in `tests/python/third_party.py`; this test
//! packages the FMUs and runs it with the Python environment that
//! `.ci/run` installs (`.venv/`, or `$SKYTOP_PYTHON`).

mod pycheck;

#[test]
fn fmpy_libcosim_and_fmutool_accept_the_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    assert!(!fmus.is_empty());
    skytop::package::package_ssp(dir.path(), &fmus).expect("package the coupled system");
    let stdout = pycheck::run_script("third_party.py", [dir.path()]);
    assert!(stdout.contains(&format!(
        "{} FMUs passed the third-party checks",
        fmus.len()
    )));
}
