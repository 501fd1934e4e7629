//! One hour of simulated time of the operational system: `live-firing-mode4`
//! (2-DOF stand, shaker, controller mode 4 with sensor noise, 1 ms fixed
//! steps) with its stop time at 3600 s. The 60 s burn ends at 65 s; the hour
//! then holds the motor's carcass, a constant mass, which is what a stand
//! does between firings and what the identification must keep estimating
//! without drift. Nothing is recorded (the master is built here with an
//! observer that keeps nothing), so the process's resident memory measures
//! the FMUs and the master alone: it must stay flat (within 1 MB from 100 s,
//! after the burn, to 3600 s). The step count and the master's integer
//! clock must land exactly on 3,600,000 steps and 3600 s, and the mass
//! estimate at the end must stay within the band it held after burnout.
//!
//! `#[ignore]`d in CI (it costs about as much CPU as the whole valgrind
//! test); run with `cargo test --release --test long_run -- --ignored
//! --nocapture`.

use std::collections::HashMap;
use std::path::PathBuf;

use skytop::fmu::Fmu;
use skytop::master::{
    to_seconds, to_ticks, Action, ActionKind, Connection, Master, MasterConfig, Slave, Ticks,
    Value, VarRef,
};
use skytop::run::{resolve_fmu, RunOptions};
use skytop::scenario::{split_var, toml_to_value, ActionSpec, Scenario};

const STOP_S: f64 = 3600.0;
/// After the burn (ignition 5 s + 60 s) and the estimate's settling.
const FLAT_FROM_S: f64 = 100.0;

/// Resident memory of this process [bytes] (`VmRSS` of /proc/self/status).
fn resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb * 1024
}

/// What [`build`] makes: the master, the parameters to initialize it
/// with, the (slave, variable) of the masses, and the loaded FMUs (which
/// must outlive the master).
struct Built {
    master: Master,
    parameters: Vec<(usize, VarRef, Value)>,
    estimate: (usize, VarRef),
    truth: (usize, VarRef),
    _fmus: HashMap<PathBuf, Fmu>,
}

/// The scenario's master with its FMUs loaded (from `options.fmu_dir`), its
/// parameters, connections and actions, as `skytop run` builds it.
type Result<T> = std::result::Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn build(scenario: &Scenario, options: &RunOptions) -> Result<Built> {
    let mut fmus: HashMap<PathBuf, Fmu> = HashMap::new();
    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    let mut index = HashMap::new();
    for spec in &scenario.instances {
        let path = resolve_fmu(&spec.fmu, scenario, options)?;
        if !fmus.contains_key(&path) {
            fmus.insert(path.clone(), Fmu::load(&path)?);
        }
        let inst = fmus[&path].instantiate(&spec.name, false)?;
        index.insert(spec.name.clone(), slaves.len());
        slaves.push(Box::new(inst));
    }
    let find = |slaves: &[Box<dyn Slave>], full: &str| -> Result<(usize, VarRef)> {
        let (inst, var) = split_var(full)?;
        let &i = index
            .get(inst)
            .ok_or_else(|| format!("no instance '{inst}'"))?;
        Ok((i, slaves[i].lookup(var)?))
    };
    let mut parameters = Vec::new();
    for spec in &scenario.instances {
        for (k, tv) in &spec.parameters {
            let (i, v) = find(&slaves, &format!("{}.{k}", spec.name))?;
            let value = toml_to_value(tv)?
                .convert(v.ty)
                .ok_or_else(|| format!("{}.{k}: type", spec.name))?;
            parameters.push((i, v, value));
        }
    }
    let mut connections = Vec::new();
    for c in &scenario.connections {
        connections.push(Connection {
            from: find(&slaves, &c.from)?,
            to: find(&slaves, &c.to)?,
        });
    }
    let mut actions = Vec::new();
    for a in &scenario.actions {
        let (variable, kind) = match a {
            ActionSpec::Set(s) => (
                &s.variable,
                ActionKind::Set {
                    at: to_ticks(s.at),
                    value: toml_to_value(&s.value)?,
                },
            ),
            ActionSpec::Ramp(r) => (
                &r.variable,
                ActionKind::Ramp {
                    from: to_ticks(r.from),
                    to: to_ticks(r.to),
                    v0: r.start_value,
                    v1: r.end_value,
                },
            ),
        };
        let (slave, var) = find(&slaves, variable)?;
        actions.push(Action { slave, var, kind });
    }
    assert!(
        !scenario.event.enabled,
        "the operational scenario runs fixed steps"
    );
    let config = MasterConfig {
        start: to_ticks(scenario.start),
        stop: to_ticks(scenario.stop),
        max_step: to_ticks(scenario.step),
        event: None,
        coupling: scenario.coupling,
    };
    let estimate = find(&slaves, "controller.mass")?;
    let truth = find(&slaves, "stand.mass")?;
    Ok(Built {
        master: Master::new(slaves, connections, actions, config)?,
        parameters,
        estimate,
        truth,
        _fmus: fmus,
    })
}

fn real(master: &mut Master, (i, v): (usize, VarRef)) -> f64 {
    master.slaves_mut()[i].get(v).unwrap().as_f64()
}

#[test]
#[ignore = "one hour of simulated time: 26 s CPU in release (7.4 µs per step); run with --ignored"]
fn an_hour_of_the_operational_system_holds_memory_time_and_estimate() {
    let dir = tempfile::tempdir().unwrap();
    skytop::package::package_all(dir.path()).expect("package the FMUs");
    let options = RunOptions {
        fmu_dir: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    let mut scenario = Scenario::builtin("live-firing-mode4").unwrap().unwrap();
    scenario.stop = STOP_S;
    let built = build(&scenario, &options).unwrap();
    let (estimate, truth) = (built.estimate, built.truth);
    let mut master = built.master;
    master.initialize(&built.parameters).unwrap();
    let wall = std::time::Instant::now();
    let rss_start = resident_bytes();
    let flat_from: Ticks = to_ticks(FLAT_FROM_S);
    let mut rss_flat_from = None;
    // Relative error of the estimate once a second from FLAT_FROM_S.
    let mut errors: Vec<(f64, f64)> = Vec::new();
    let mut steps: u64 = 0;
    while master.step().unwrap() {
        steps += 1;
        let t = master.time();
        if t >= flat_from && (t - flat_from) % to_ticks(1.0) == 0 {
            if rss_flat_from.is_none() {
                rss_flat_from = Some(resident_bytes());
            }
            let (m_est, m) = (real(&mut master, estimate), real(&mut master, truth));
            errors.push((to_seconds(t), (m_est - m) / m));
        }
    }
    let rss_end = resident_bytes();
    let elapsed = wall.elapsed().as_secs_f64();
    let stats = master.stats();
    master.terminate().unwrap();
    let rss_flat_from = rss_flat_from.unwrap();
    println!(
        "{steps} steps to t = {} s in {elapsed:.1} s ({:.2} µs per step); \
         resident memory {:.2} MB after initialization, {:.2} MB at {FLAT_FROM_S} s, \
         {:.2} MB at {STOP_S} s",
        to_seconds(master.time()),
        elapsed / steps as f64 * 1e6,
        rss_start as f64 / 1e6,
        rss_flat_from as f64 / 1e6,
        rss_end as f64 / 1e6,
    );
    // Time counted exactly: integer ticks, 1 ms steps, no step lost or added.
    assert_eq!(master.time(), to_ticks(STOP_S));
    assert_eq!(steps, 3_600_000);
    assert_eq!(stats.steps, steps);
    // Flat memory: nothing grows with simulated time.
    let growth = rss_end as i64 - rss_flat_from as i64;
    assert!(
        growth.abs() <= 1 << 20,
        "resident memory moved by {growth} bytes from {FLAT_FROM_S} s to {STOP_S} s"
    );
    // The estimate after burnout: its band over the first 100 s of the
    // carcass (100-200 s) against the last 100 s of the hour.
    let band = |from: f64, to: f64| {
        errors
            .iter()
            .filter(|(t, _)| *t >= from && *t < to)
            .fold(0.0f64, |m, (_, e)| m.max(e.abs()))
    };
    let early = band(FLAT_FROM_S, FLAT_FROM_S + 100.0);
    let late = band(STOP_S - 100.0, STOP_S + 1.0);
    let last = errors.last().unwrap();
    println!(
        "mass estimate error: max {:.4} % over {}-{} s, max {:.4} % over {}-{} s, {:.4} % at {} s",
        early * 100.0,
        FLAT_FROM_S,
        FLAT_FROM_S + 100.0,
        late * 100.0,
        STOP_S - 100.0,
        STOP_S,
        last.1 * 100.0,
        last.0
    );
    // No drift over the hour: the last 100 s stay within twice the band of
    // the first 100 s after burnout (twice: the band is the max of noisy
    // samples, and a fresh 100 s of the same noise may exceed it).
    assert!(
        late <= 2.0 * early.max(1e-6),
        "the estimate drifted: {late} vs {early}"
    );
}
