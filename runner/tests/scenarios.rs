//! Scenario parsing: typos rejected with the key named; run errors named.

use skytop::scenario::Scenario;
use skytop::{run_scenario, RunOptions};

const GOOD: &str = r#"
name = "t"
stop = 1.0

[[instance]]
name = "stand"
fmu = "ThrustStand"
parameters = { dof = 1 }

[[instance]]
name = "controller"
fmu = "MassController"

[[connection]]
from = "stand.z_sensor"
to = "controller.z_sensor"

[[action]]
kind = "set"
at = 0.5
variable = "controller.enable"
value = true
"#;

fn err(text: &str) -> String {
    match Scenario::parse(text, "typo.toml") {
        Ok(_) => panic!("expected an error"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn good_scenario_parses_with_defaults() {
    let s = Scenario::parse(GOOD, "good.toml").expect("parses");
    assert_eq!(s.step, 1e-3);
    // No [event] table: no event location; no [metrics]: no metrics.
    assert!(!s.event.enabled);
    assert!(s.metrics.is_none());
    assert_eq!(s.metrics_window(), (0.5, 1.0)); // from the loop closure
    let s = Scenario::parse(
        &format!("{GOOD}\n[event]\nsignal = 'stand.z_sensor'\n"),
        "good.toml",
    )
    .expect("parses");
    assert!(s.event.enabled);
    assert_eq!(s.event.signal, "stand.z_sensor");
    assert_eq!(s.event.tolerance, 1e-9);
}

#[test]
fn top_level_typo_names_the_key() {
    let e = err(&GOOD.replace("stop = 1.0", "stop = 1.0\nstpe = 2.0"));
    assert!(e.contains("typo.toml") && e.contains("stpe"), "{e}");
}

#[test]
fn nested_typos_name_the_key() {
    let e = err(&GOOD.replace(
        "fmu = \"MassController\"",
        "fmu = \"MassController\"\nparamters = {}",
    ));
    assert!(e.contains("paramters"), "{e}");
    let e = err(&GOOD.replace(
        "to = \"controller.z_sensor\"",
        "too = \"controller.z_sensor\"",
    ));
    assert!(e.contains("too") || e.contains("to"), "{e}");
    let e = err(&GOOD.replace("at = 0.5", "at = 0.5\nwhen = 1.0"));
    assert!(e.contains("when"), "{e}");
    let e = err(&GOOD.replace("kind = \"set\"", "kind = \"sett\""));
    assert!(e.contains("sett"), "{e}");
    let e = err(&format!("{GOOD}\n[event]\ntolerence = 1e-9\n"));
    assert!(e.contains("tolerence"), "{e}");
}

#[test]
fn structural_errors_are_named() {
    let e = err(&GOOD.replace("from = \"stand.z_sensor\"", "from = \"stnad.z_sensor\""));
    assert!(e.contains("stnad"), "{e}");
    let e = err(&GOOD.replace("stop = 1.0", "stop = -1.0"));
    assert!(e.contains("stop"), "{e}");
    let e = err(&GOOD.replace("from = \"stand.z_sensor\"", "from = \"z_sensor\""));
    assert!(e.contains("instance.variable"), "{e}");
    let e = err(&format!("{GOOD}\n[event]\ntolerance = 1e-12\n"));
    assert!(e.contains("tolerance"), "{e}");
}

#[test]
fn overrides() {
    let mut s = Scenario::parse(GOOD, "good.toml").expect("parses");
    s.apply_override("stand.dof=2").expect("override");
    assert_eq!(
        s.instances[0].parameters.get("dof"),
        Some(&toml::Value::Integer(2))
    );
    s.apply_override("controller.mode=3").expect("override");
    let e = s
        .apply_override("nobody.x=1")
        .expect_err("unknown instance");
    assert!(e.to_string().contains("nobody"), "{e}");
    assert!(s.apply_override("stand.dof").is_err());
}

/// A built-in FMU that `--fmu-dir` does not hold is packaged from the
/// binaries built beside the runner (needs `cargo build --workspace`).
#[test]
fn builtin_fmu_not_in_fmu_dir_is_packaged() {
    let s = Scenario::parse(GOOD, "good.toml").expect("parses");
    let dir = tempfile::tempdir().expect("tmp");
    let opts = RunOptions {
        fmu_dir: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    let summary = run_scenario(&s, &opts).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(summary.stats.steps > 0);
    // Packaged beside the binaries, not into the given directory.
    assert!(!dir.path().join("ThrustStand.fmu").exists());
}

#[test]
fn missing_fmu_file_is_named() {
    let text = GOOD.replace("fmu = \"ThrustStand\"", "fmu = \"nowhere/Stand.fmu\"");
    let s = Scenario::parse(&text, "x.toml").expect("parses");
    let e = format!(
        "{:#}",
        run_scenario(&s, &RunOptions::default()).expect_err("no FMU")
    );
    assert!(e.contains("nowhere/Stand.fmu"), "{e}");
}

#[test]
fn builtin_list_resolves() {
    let s = Scenario::resolve("live-firing").expect("builtin");
    assert_eq!(s.name, "live-firing");
    assert_eq!(s.instances.len(), 2);
    let e = Scenario::resolve("no-such-scenario").expect_err("unknown");
    assert!(
        e.to_string().contains("no-such-scenario") && e.to_string().contains("skytop list"),
        "{e}"
    );
}

/// A `based_on` variant is its base with the `set` assignments applied and
/// its own name and description; bases may be built-in or files relative
/// to the variant, and chains stop at a cycle with a clear error.
#[test]
fn variants_resolve_and_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let v = write(
        "v.toml",
        "name = \"mine\"\ndescription = \"live firing, 1-DOF, mode 3\"\nbased_on = \"live-firing\"\nset = [\"stand.dof=1\", \"controller.mode=3\"]\n",
    );
    let s = Scenario::from_file(&v).unwrap();
    let mut expected = Scenario::builtin("live-firing").unwrap().unwrap();
    expected.apply_override("stand.dof=1").unwrap();
    expected.apply_override("controller.mode=3").unwrap();
    expected.name = "mine".into();
    expected.description = "live firing, 1-DOF, mode 3".into();
    expected.base_dir = Some(dir.path().to_path_buf());
    assert_eq!(s, expected);

    // A variant of a variant file, relative to it.
    let w = write(
        "w.toml",
        "name = \"mine2\"\nbased_on = \"v.toml\"\nset = [\"stand.t_burn=30.5\"]\n",
    );
    let s2 = Scenario::from_file(&w).unwrap();
    let stand = &s2.instances[0].parameters;
    assert_eq!(stand["dof"].as_integer(), Some(1));
    assert_eq!(stand["t_burn"].as_float(), Some(30.5));

    let e = |p: &std::path::Path| format!("{:#}", Scenario::from_file(p).unwrap_err());
    let a = write("a.toml", "name = \"a\"\nbased_on = \"b.toml\"\n");
    write("b.toml", "name = \"b\"\nbased_on = \"a.toml\"\n");
    assert!(e(&a).contains("deep (a cycle?)"), "{}", e(&a));
    let typo = write(
        "t.toml",
        "name = \"t\"\nbased_on = \"live-firing\"\nsett = []\n",
    );
    assert!(e(&typo).contains("sett"), "{}", e(&typo));
    let nobase = write("n.toml", "name = \"n\"\nbased_on = \"no-such-scenario\"\n");
    assert!(e(&nobase).contains("no-such-scenario"), "{}", e(&nobase));
    let badset = write(
        "s.toml",
        "name = \"s\"\nbased_on = \"live-firing\"\nset = [\"rig.dof=1\"]\n",
    );
    assert!(e(&badset).contains("no instance 'rig'"), "{}", e(&badset));
}
