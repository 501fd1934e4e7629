//! Concurrency: 8 instances of each packaged FMU (one loaded binary), each
//! with its own inputs, stepped on 8 threads at once give bit-identical
//! results to the same 8 runs done one after another; and several scenarios
//! run by skytop in one process at once give bit-identical recordings to
//! the same scenarios run one after another.

use std::sync::{Arc, Barrier};

use skytop::fmu::{Fmu, Instance};
use skytop::registry::{FmuEntry, FMUS};
use skytop::run::{run_scenario_recorded, RunOptions};
use skytop::scenario::Scenario;

const THREADS: usize = 8;
const STEPS: usize = 2000;
const H: f64 = 1e-3;
/// The threads wait for each other every this many steps, so that they
/// really step at the same time.
const SYNC_EVERY: usize = 50;

/// Real inputs of `fmu` that can be moved from their start value by
/// `offset` within their range: (value reference, new value).
fn moved_inputs(fmu: &FmuEntry, offset: f64) -> Vec<(u32, f64)> {
    (0u32..)
        .zip(fmu.info.variables)
        .filter(|(_, v)| {
            v.causality == fmi2::Causality::Input && v.var_type() == fmi2::VarType::Real
        })
        .filter_map(|(vr, v)| match v.start {
            fmi2::Start::Real(x) if v.check_real(x + offset).is_ok() => Some((vr, x + offset)),
            _ => None,
        })
        .collect()
}

fn real_outputs(fmu: &FmuEntry) -> Vec<u32> {
    (0u32..)
        .zip(fmu.info.variables)
        .filter(|(_, v)| {
            v.causality == fmi2::Causality::Output && v.var_type() == fmi2::VarType::Real
        })
        .map(|(vr, _)| vr)
        .collect()
}

/// Run `k` of `entry`: its own inputs (offset (k + 1)·1e-4), 2 s of 1 ms
/// steps; the bits of every Real output after each step. `barrier`, if
/// given, is waited on every [`SYNC_EVERY`] steps.
fn run(entry: &FmuEntry, fmu: &Fmu, k: usize, barrier: Option<&Barrier>) -> Vec<u64> {
    let outputs = real_outputs(entry);
    let mut inst: Instance = fmu.instantiate(&format!("run{k}"), false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for (vr, v) in moved_inputs(entry, (k + 1) as f64 * 1e-4) {
        inst.set_real(vr, v).unwrap();
    }
    let mut values = vec![0.0; outputs.len()];
    let mut bits = Vec::with_capacity(STEPS * outputs.len());
    for step in 0..STEPS {
        if let Some(b) = barrier {
            if step % SYNC_EVERY == 0 {
                b.wait();
            }
        }
        inst.do_step(step as f64 * H, H).unwrap();
        inst.get_reals(&outputs, &mut values).unwrap();
        bits.extend(values.iter().map(|v| v.to_bits()));
    }
    inst.terminate().unwrap();
    bits
}

#[test]
fn eight_instances_on_eight_threads_match_the_same_runs_in_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let paths = skytop::package::package_all(dir.path()).expect("package the FMUs");
    for (entry, path) in FMUS.iter().zip(&paths) {
        let id = entry.model_identifier();
        let fmu = Arc::new(Fmu::load(path).unwrap());
        let sequential: Vec<Vec<u64>> = (0..THREADS).map(|k| run(entry, &fmu, k, None)).collect();
        // The runs differ from each other (where the FMU has inputs to
        // move), so an instance reading another's data would show.
        let distinct = (1..THREADS)
            .filter(|&k| sequential[k] != sequential[0])
            .count();
        let inputs = moved_inputs(entry, 1e-4).len();
        println!(
            "{id}: {inputs} inputs moved; {distinct} of {} runs differ from run 0",
            THREADS - 1
        );
        if inputs > 0 {
            assert_eq!(
                distinct,
                THREADS - 1,
                "{id}: the runs with different inputs coincide"
            );
        }
        let barrier = Arc::new(Barrier::new(THREADS));
        let handles: Vec<_> = (0..THREADS)
            .map(|k| {
                let (fmu, barrier) = (fmu.clone(), barrier.clone());
                std::thread::spawn(move || run(entry, &fmu, k, Some(&barrier)))
            })
            .collect();
        for (k, h) in handles.into_iter().enumerate() {
            let concurrent = h.join().unwrap();
            assert!(
                concurrent == sequential[k],
                "{id}: run {k} on a thread differs from the same run in sequence"
            );
        }
    }
}

/// Three scenarios of both studies at once in one process (each loading
/// its FMUs, so the binaries are shared by the instances of several runs).
#[test]
fn scenarios_run_at_once_record_the_same_as_in_sequence() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    let options = RunOptions {
        fmu_dir: Some(dir.path().to_path_buf()),
        stop: Some(5.0),
        ..RunOptions::default()
    };
    let names = ["live-firing", "live-firing-mode4", "lunar-translation"];
    let scenarios: Vec<Scenario> = names
        .iter()
        .map(|n| Scenario::builtin(n).expect("a built-in scenario").unwrap())
        .collect();
    let record = |s: &Scenario, options: &RunOptions| {
        let (summary, rec) = run_scenario_recorded(s, options).unwrap();
        let bits: Vec<Vec<u64>> = rec
            .columns
            .iter()
            .map(|c| c.iter().map(|v| v.to_bits()).collect())
            .collect();
        let time: Vec<u64> = rec.time.iter().map(|t| t.to_bits()).collect();
        (summary.stats, time, bits)
    };
    let sequential: Vec<_> = scenarios.iter().map(|s| record(s, &options)).collect();
    let concurrent: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = scenarios
            .iter()
            .map(|s| scope.spawn(|| record(s, &options)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((name, seq), con) in names.iter().zip(&sequential).zip(&concurrent) {
        println!(
            "{name}: {} samples of {} variables, stats {:?}",
            seq.1.len(),
            seq.2.len(),
            seq.0
        );
        assert!(seq.1.len() > 1000, "{name}: too short to compare");
        assert!(
            seq.1 == con.1 && seq.2 == con.2,
            "{name}: the concurrent run differs from the sequential one"
        );
        assert_eq!(seq.0, con.0, "{name}: stats");
    }
}
