//! No leaks and no invalid memory accesses in the packaged FMUs: every FMU
//! of the registry, loaded through the importer (`skytop::fmu`, libloading)
//! by this test binary running under valgrind's memcheck, does 1000
//! instantiate/free cycles, 10,000 get/serialize/deserialize/set/free
//! FMU-state cycles and a 2 s run with a rollback on every step. Valgrind's
//! report is parsed: "definitely lost: 0 bytes" (or "no leaks are
//! possible") and no error of any kind (invalid read/write/free,
//! uninitialised value).
//!
//! The test re-runs itself under valgrind with `SKYTOP_LEAK_HOST_FMU` set to
//! one packaged FMU; in that child it is the host doing the cycles. A second
//! test runs the `skytop` CLI under valgrind on a 2 s run of the operational
//! system (`live-firing-mode4`, with its result directory and plots); a
//! leak inside fontconfig, a system library, is suppressed there
//! (`tests/valgrind-fontconfig.supp`).

use std::path::Path;
use std::process::Command;

use skytop::fmu::{Causality, Fmu, Instance, VarType};
use skytop::registry::FMUS;

const HOST_ENV: &str = "SKYTOP_LEAK_HOST_FMU";
/// Set in the child of the negative control: it leaks FMU states.
const FORGET_ENV: &str = "SKYTOP_LEAK_HOST_FORGET";
/// States the negative control leaks.
const FORGOTTEN: usize = 100;
const INSTANTIATIONS: usize = 1000;
const STATE_CYCLES: usize = 10_000;
/// The run with rollback: 2 s of 1 ms steps.
const RUN_STEPS: usize = 2000;
const H: f64 = 1e-3;

/// Moves every Real input off its start value (by 1e-4, where its range
/// allows), so that the runs below do more than hold a rest state.
fn move_inputs(id: &str, inst: &mut Instance) {
    let entry = skytop::registry::find(id).expect("a registered FMU");
    for (vr, v) in (0u32..).zip(entry.info.variables) {
        if v.causality == fmi2::Causality::Input && v.var_type() == fmi2::VarType::Real {
            if let fmi2::Start::Real(x) = v.start {
                if v.check_real(x + 1e-4).is_ok() {
                    inst.set_real(vr, x + 1e-4).unwrap();
                }
            }
        }
    }
}

/// The cycles on the FMU at `path`, asserting each call's result; prints
/// counts so the parent sees the work was done.
fn host(path: &Path) {
    let fmu = Fmu::load(path).unwrap();
    let id = fmu
        .model_description()
        .co_simulation
        .model_identifier
        .clone();
    let outputs: Vec<u32> = fmu
        .model_description()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type == VarType::Real)
        .map(|v| v.value_reference)
        .collect();
    assert!(!outputs.is_empty(), "{id}: no Real output");
    let mut values = vec![0.0; outputs.len()];
    let clock = std::time::Instant::now();

    // 1000 instantiate/initialize/free cycles (every other one also steps
    // and terminates, so both ends of the life cycle are freed).
    for k in 0..INSTANTIATIONS {
        let mut inst = fmu.instantiate(&format!("cycle{k}"), false).unwrap();
        if k % 2 == 0 {
            inst.setup_experiment(None, 0.0, None).unwrap();
            inst.enter_initialization_mode().unwrap();
            inst.exit_initialization_mode().unwrap();
            inst.do_step(0.0, H).unwrap();
            inst.terminate().unwrap();
        }
        drop(inst);
    }

    let t_instantiate = clock.elapsed().as_secs_f64();
    // 10,000 FMU-state cycles on one instance, stepping between them so
    // the states differ.
    let mut inst = fmu.instantiate("states", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    move_inputs(&id, &mut inst);
    let mut t = 0.0;
    let mut serialized_bytes = 0usize;
    for k in 0..STATE_CYCLES {
        let state = inst.get_state().unwrap();
        let bytes = inst.serialize(&state).unwrap();
        serialized_bytes += bytes.len();
        let restored = inst.deserialize(&bytes).unwrap();
        inst.set_state(&restored).unwrap();
        drop(state);
        drop(restored);
        if k % 10 == 0 {
            inst.do_step(t, H).unwrap();
            t += H;
        }
    }
    drop(inst);

    let t_states = clock.elapsed().as_secs_f64() - t_instantiate;
    // A run with a rollback on every step, as the master's event location
    // does it: save, step, restore, the same interval in two halves.
    let mut inst = fmu.instantiate("rollback", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    move_inputs(&id, &mut inst);
    let mut saved = inst.get_state().unwrap();
    let mut checksum = 0.0f64;
    for k in 0..RUN_STEPS {
        let t = k as f64 * H;
        inst.update_state(&mut saved).unwrap();
        inst.do_step(t, H).unwrap();
        inst.set_state(&saved).unwrap();
        inst.do_step(t, H / 2.0).unwrap();
        inst.do_step(t + H / 2.0, H / 2.0).unwrap();
        inst.get_reals(&outputs, &mut values).unwrap();
        checksum += values.iter().map(|v| v.abs()).sum::<f64>();
    }
    inst.terminate().unwrap();
    drop(saved);
    drop(inst);
    drop(fmu);
    let t_run = clock.elapsed().as_secs_f64() - t_instantiate - t_states;
    println!(
        "host {id}: {INSTANTIATIONS} instantiations ({t_instantiate:.2} s), {STATE_CYCLES} \
         state cycles ({serialized_bytes} bytes serialized, {t_states:.2} s), {RUN_STEPS} \
         steps with rollback ({t_run:.2} s; sum of |outputs| {checksum:.6e})"
    );
}

/// What memcheck reported.
#[derive(Debug, PartialEq)]
struct Report {
    /// Bytes "definitely lost" (0 when valgrind found no leak possible).
    definitely_lost: u64,
    /// The "ERROR SUMMARY: N errors" count.
    errors: u64,
    /// Lines naming an invalid access ("Invalid read of size 8", ...).
    invalid: Vec<String>,
}

/// Parses memcheck's log: the leak summary and the error summary.
fn parse_memcheck(log: &str) -> Result<Report, String> {
    let number_after = |needle: &str| -> Option<u64> {
        let at = log.find(needle)? + needle.len();
        let digits: String = log[at..]
            .trim_start()
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == ',')
            .filter(|c| *c != ',')
            .collect();
        digits.parse().ok()
    };
    let definitely_lost = match number_after("definitely lost:") {
        Some(n) => n,
        None if log.contains("All heap blocks were freed -- no leaks are possible") => 0,
        None => return Err("no leak summary in the valgrind log".into()),
    };
    let errors = number_after("ERROR SUMMARY:").ok_or("no ERROR SUMMARY in the valgrind log")?;
    let invalid = log
        .lines()
        .filter(|l| {
            l.contains("Invalid read")
                || l.contains("Invalid write")
                || l.contains("Invalid free")
                || l.contains("Mismatched free")
        })
        .map(str::to_string)
        .collect();
    Ok(Report {
        definitely_lost,
        errors,
        invalid,
    })
}

#[test]
fn the_memcheck_parser_sees_leaks_and_invalid_accesses() {
    let clean = "==1== HEAP SUMMARY:\n==1==     in use at exit: 0 bytes in 0 blocks\n\
                 ==1== All heap blocks were freed -- no leaks are possible\n\
                 ==1== ERROR SUMMARY: 0 errors from 0 contexts (suppressed: 0 from 0)\n";
    assert_eq!(
        parse_memcheck(clean),
        Ok(Report {
            definitely_lost: 0,
            errors: 0,
            invalid: vec![]
        })
    );
    let leaky = "==7== Invalid read of size 8\n==7==    at 0x4C2: fmi2DoStep\n\
                 ==7== LEAK SUMMARY:\n==7==    definitely lost: 1,024 bytes in 2 blocks\n\
                 ==7==    indirectly lost: 0 bytes in 0 blocks\n\
                 ==7== ERROR SUMMARY: 3 errors from 2 contexts (suppressed: 0 from 0)\n";
    let r = parse_memcheck(leaky).unwrap();
    assert_eq!(r.definitely_lost, 1024);
    assert_eq!(r.errors, 3);
    assert_eq!(r.invalid, ["==7== Invalid read of size 8"]);
    assert!(parse_memcheck("==1== killed\n").is_err());
}

/// Runs `program args` under memcheck (with `suppressions`, if any);
/// returns (log, stdout, status).
fn memcheck(
    program: &Path,
    args: &[&str],
    env: &[(&str, &Path)],
    suppressions: Option<&Path>,
) -> (String, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("memcheck.log");
    let mut cmd = Command::new("valgrind");
    if let Some(s) = suppressions {
        cmd.arg(format!("--suppressions={}", s.display()));
    }
    cmd.arg("--tool=memcheck")
        .arg("--leak-check=full")
        .arg("--show-leak-kinds=definite")
        // A leak counts as an error only when definite: the test harness's
        // thread keeps a block valgrind calls "possibly lost".
        .arg("--errors-for-leak-kinds=definite")
        .arg("--track-origins=no")
        .arg(format!("--log-file={}", log.display()))
        .arg(program)
        .args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd
        .output()
        .expect("valgrind is installed (.ci/run installs it)");
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    (
        text,
        String::from_utf8_lossy(&out.stdout).into_owned(),
        out.status.success(),
    )
}

/// What is wrong with a memcheck run, if anything: the program failed or
/// did not print `expect`, the log is unreadable, memory was definitely
/// lost, or an error was reported.
fn judge(
    name: &str,
    started: std::time::Instant,
    run: &(String, String, bool),
    expect: &str,
) -> Option<String> {
    let (log, stdout, ok) = run;
    let report = parse_memcheck(log);
    println!(
        "{name}: memcheck {:.1} s: {report:?}",
        started.elapsed().as_secs_f64()
    );
    let line = stdout
        .lines()
        .find_map(|l| l.find(expect).map(|at| &l[at..]));
    println!("  {}", line.unwrap_or("(no output)"));
    let problem = match (&report, ok, line) {
        (_, false, _) | (_, _, None) => Some(format!("the program failed:\n{stdout}\n{log}")),
        (Err(e), ..) => Some(format!("{e}:\n{log}")),
        (Ok(r), ..) if r.definitely_lost != 0 || r.errors != 0 || !r.invalid.is_empty() => {
            Some(format!("{r:?}:\n{log}"))
        }
        _ => None,
    };
    problem.map(|p| format!("{name}: {p}"))
}

/// The negative control's host: FMU states made by the FMU and never freed.
fn leaking_host(path: &Path) {
    let fmu = Fmu::load(path).unwrap();
    let mut inst = fmu.instantiate("leaky", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for _ in 0..FORGOTTEN {
        std::mem::forget(inst.get_state().unwrap());
    }
    println!("leaking host: {FORGOTTEN} FMU states not freed");
}

/// Valgrind sees what the packaged binaries allocate: FMU states the host
/// never frees are reported definitely lost.
#[test]
fn memcheck_reports_fmu_states_that_are_never_freed() {
    if let Some(path) = std::env::var_os(FORGET_ENV) {
        leaking_host(Path::new(&path));
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    let (log, stdout, ok) = memcheck(
        &std::env::current_exe().unwrap(),
        &[
            "--exact",
            "memcheck_reports_fmu_states_that_are_never_freed",
            "--test-threads=1",
            "--nocapture",
        ],
        &[(FORGET_ENV, &fmus[0])],
        None,
    );
    assert!(ok && stdout.contains("leaking host"), "{stdout}\n{log}");
    let report = parse_memcheck(&log).unwrap();
    println!(
        "{FORGOTTEN} states of {} leaked: {report:?}",
        FMUS[0].model_identifier()
    );
    // Each state holds the model and its variable values (hundreds of
    // bytes); most of the forgotten ones must be found lost.
    assert!(
        report.definitely_lost >= 100 * FORGOTTEN as u64 && report.errors > 0,
        "{report:?}\n{log}"
    );
}

#[test]
fn every_packaged_fmu_is_leak_free_under_valgrind() {
    if let Some(path) = std::env::var_os(HOST_ENV) {
        host(Path::new(&path));
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmus = skytop::package::package_all(dir.path()).expect("package the FMUs");
    let me = std::env::current_exe().unwrap();
    // One valgrind process per FMU, two at a time (each is single-threaded;
    // CI has two cores).
    let jobs: Vec<_> = FMUS.iter().zip(&fmus).collect();
    let mut failures: Vec<String> = Vec::new();
    for pair in jobs.chunks(2) {
        let runs: Vec<_> = pair
            .iter()
            .map(|(entry, path)| {
                let (me, path) = (me.clone(), path.to_path_buf());
                let started = std::time::Instant::now();
                let child = std::thread::spawn(move || {
                    memcheck(
                        &me,
                        &[
                            "--exact",
                            "every_packaged_fmu_is_leak_free_under_valgrind",
                            "--test-threads=1",
                            "--nocapture",
                        ],
                        &[(HOST_ENV, &path)],
                        None,
                    )
                });
                (entry.model_identifier(), started, child)
            })
            .collect();
        for (id, started, child) in runs {
            let run = child.join().unwrap();
            failures.extend(judge(id, started, &run, &format!("host {id}:")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// `skytop run live-firing-mode4 --stop 2` under valgrind, on the packaged
/// FMUs: the importer, the master, the recorder, the CSV, JSON and plot
/// writers.
#[test]
fn the_cli_is_leak_free_under_valgrind() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    // The test binary is target/<profile>/deps/<name>; skytop is built by
    // `cargo build --workspace` into target/<profile>/.
    let skytop = std::env::current_exe()
        .unwrap()
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("skytop"))
        .unwrap();
    assert!(
        skytop.is_file(),
        "{} not built: run `cargo build --release --workspace` first",
        skytop.display()
    );
    let out = dir.path().join("out");
    let started = std::time::Instant::now();
    let run = memcheck(
        &skytop,
        &[
            "run",
            "live-firing-mode4",
            "--stop",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
        &[("SKYTOP_FMU_DIR", dir.path())],
        Some(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/valgrind-fontconfig.supp")),
    );
    let problem = judge(
        "skytop run live-firing-mode4 --stop 2",
        started,
        &run,
        "live-firing-mode4",
    );
    assert!(
        out.join("live-firing-mode4/summary.json").is_file(),
        "no result directory: {}",
        run.1
    );
    assert!(problem.is_none(), "{}", problem.unwrap_or_default());
}
