//! `skytop bench`: the wall time of a scenario under skytop and under two
//! third-party masters driving the same FMUs at the same fixed step: fmpy
//! (a Python loop over `FMU2Slave`) and libcosim (libcosimpy's fixed-step
//! execution). The Python side is `tests/python/cosim.py` (embedded here,
//! written to a temporary file), run with `$SKYTOP_PYTHON` or the
//! workspace's `.venv/bin/python`; the spec it reads is built from the
//! scenario by [`cosim_spec`].
//!
//! # What is timed
//! Every master runs the whole scenario (by default the 70 s live firing,
//! 1 ms step) on the same `.fmu` files, packaged once before any timing.
//! The compared time is the stepping loop: skytop's
//! [`RunSummary::loop_time_s`] (initialization to the stop time, with the
//! recorder sampling the scenario's 13 variables at every communication
//! point), fmpy's loop over `doStep` and the six transfers (no recording),
//! libcosim's `simulate_until` (with its last-value observer). Loading —
//! unzip, `dlopen`, instantiation, and for Python the interpreter start and
//! imports — is reported separately for all of them (for Python: the
//! process time minus the loop) and is not in the ratios. skytop is timed
//! twice: with event location (a communication point on every zero
//! crossing of `z_sensor`, more stand steps than the fixed grid, the
//! rolled-back ones included) and fixed-step Jacobi, the algorithm the
//! other two run.
//!
//! # Master overhead and sweep scaling
//! [`overhead`] runs one FMU alone (no connections, no recording, fixed
//! 1 ms steps) under skytop, fmpy and libcosim: the `Trivial` FMU (one
//! state, no work; the example binary `runner/examples/Trivial.rs`, not a
//! product FMU) if built, else the smallest registered FMU; and skytop's
//! master on its in-process mock slave, the master alone. The time per
//! step is then each master's own cost plus the FMU's export layer, the
//! same for all. [`sweep_scaling`] runs `--sweep-runs` runs of the
//! scenario (the stand's noise seed swept) on 1 thread and on all cores.
//!
//! # Where the time goes
//! At a 1 ms step all three masters call the same two FMUs for the same
//! work, so the FMUs' own compute is a floor common to all of them; a ratio
//! R = fmpy / skytop is bounded by (fmpy's per-step master overhead + the
//! FMU compute) / the FMU compute. The report prints that bound for fmpy
//! and libcosim in the same run (the `ceilings` line), and the FMU work per step
//! each ratio target needs. The split of a coupled step between the
//! models, the export layer and the master is measured with callgrind on a
//! cut of the run (`valgrind --tool=callgrind skytop run live-firing
//! --stop 10`, each function's inclusive count over the coupled steps). The
//! step, the scenario and the FMUs' internal steps are not changed to move
//! the ratio.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};

use crate::master::Coupling;
use crate::run::{resolve_fmu, run_scenario, RunOptions, RunSummary};
use crate::scenario::{split_var, ActionSpec, Scenario};

/// The Python driver of fmpy and libcosim.
pub const COSIM_PY: &str = include_str!("../../tests/python/cosim.py");

/// Speed targets the report compares with (same run, same FMUs, same
/// step): skytop's event-located coupled step [µs], and how many times
/// faster than fmpy and libcosim it is.
pub const TARGET_STEP_US: f64 = 1.5;
pub const TARGET_FMPY: f64 = 25.0;
pub const TARGET_LIBCOSIM: f64 = 80.0;

/// Settings of [`bench`].
#[derive(Debug, Clone, Default)]
pub struct BenchOptions {
    /// Stop time instead of the scenario's.
    pub stop: Option<f64>,
    /// Python with fmpy and libcosimpy.
    pub python: Option<PathBuf>,
    /// Skip the Python runs.
    pub skytop_only: bool,
    /// Skip the master-overhead measurement.
    pub skip_overhead: bool,
    /// Runs of the sweep-scaling measurement (0: skipped).
    pub sweep_runs: usize,
}

/// The Python interpreter: `explicit`, else `$SKYTOP_PYTHON`, else
/// `.venv/bin/python` in the current directory or the workspace.
pub fn python(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        return Ok(p.to_path_buf());
    }
    if let Some(p) = std::env::var_os("SKYTOP_PYTHON") {
        return Ok(PathBuf::from(p));
    }
    let candidates = [
        PathBuf::from(".venv/bin/python"),
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.venv/bin/python")),
    ];
    candidates.into_iter().find(|p| p.is_file()).ok_or_else(|| {
        anyhow!("no Python with fmpy and libcosimpy: set SKYTOP_PYTHON or --python (`bash .ci/setup-python` creates .venv/)")
    })
}

fn toml_to_json(v: &toml::Value) -> Result<serde_json::Value> {
    Ok(match v {
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Float(f) => (*f).into(),
        other => bail!("value {other} is not a number or a boolean"),
    })
}

/// The spec `cosim.py` reads for `scenario` under `tool` ("fmpy" or
/// "libcosim"): FMU paths, parameters, connections, `set` actions (ramps
/// are not supported), step, stop, and the Real variables to record
/// every step into `csv` (if given).
pub fn cosim_spec(
    scenario: &Scenario,
    tool: &str,
    record: &[&str],
    csv: Option<&Path>,
) -> Result<serde_json::Value> {
    let origin = format!("scenario '{}'", scenario.name);
    let options = RunOptions::default();
    let mut instances = Vec::new();
    for i in &scenario.instances {
        let fmu = resolve_fmu(&i.fmu, scenario, &options)
            .with_context(|| format!("{origin}: instance '{}'", i.name))?;
        let fmu = std::fs::canonicalize(&fmu).unwrap_or(fmu);
        let mut params = serde_json::Map::new();
        for (k, v) in &i.parameters {
            params.insert(
                k.clone(),
                toml_to_json(v).with_context(|| format!("{origin}: {}.{k}", i.name))?,
            );
        }
        instances.push(serde_json::json!({
            "name": i.name, "fmu": fmu, "parameters": params,
        }));
    }
    let mut connections = Vec::new();
    for c in &scenario.connections {
        let (fi, fv) = split_var(&c.from)?;
        let (ti, tv) = split_var(&c.to)?;
        connections.push(serde_json::json!([fi, fv, ti, tv]));
    }
    let mut actions = Vec::new();
    for a in &scenario.actions {
        match a {
            ActionSpec::Set(s) => {
                let (inst, var) = split_var(&s.variable)?;
                actions.push(serde_json::json!({
                    "at": s.at, "instance": inst, "variable": var,
                    "value": toml_to_json(&s.value)?,
                }));
            }
            ActionSpec::Ramp(r) => bail!(
                "{origin}: the ramp on '{}' has no fmpy/libcosim counterpart here",
                r.variable
            ),
        }
    }
    let record: Vec<serde_json::Value> = record
        .iter()
        .map(|r| split_var(r).map(|(i, v)| serde_json::json!([i, v])))
        .collect::<Result<_>>()?;
    Ok(serde_json::json!({
        "tool": tool,
        "instances": instances,
        "connections": connections,
        "actions": actions,
        "step": scenario.step,
        "stop": scenario.stop,
        "record": record,
        "csv": csv,
    }))
}

/// One run of `cosim.py`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PythonRun {
    /// The stepping loop as timed inside Python [s].
    pub loop_s: f64,
    /// The whole process, spawn to exit, as timed here [s].
    pub process_s: f64,
    pub steps: u64,
}

/// Runs `cosim.py` with `spec`.
pub fn run_python(python: &Path, spec: &serde_json::Value) -> Result<PythonRun> {
    let dir = tempfile::tempdir().context("creating a temporary directory")?;
    let script = dir.path().join("cosim.py");
    std::fs::write(&script, COSIM_PY).context("writing cosim.py")?;
    let spec_path = dir.path().join("spec.json");
    std::fs::write(&spec_path, serde_json::to_vec_pretty(spec)?).context("writing spec.json")?;
    let t0 = Instant::now();
    let out = Command::new(python)
        .arg(&script)
        .arg(&spec_path)
        .output()
        .with_context(|| format!("running {}", python.display()))?;
    let process_s = t0.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "{} cosim.py ({}) failed: {}{}",
            python.display(),
            spec["tool"],
            stdout.trim(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let line = stdout
        .lines()
        .last()
        .ok_or_else(|| anyhow!("cosim.py printed nothing"))?;
    let v: serde_json::Value =
        serde_json::from_str(line).with_context(|| format!("cosim.py output '{line}'"))?;
    let loop_s = v["wall_s"]
        .as_f64()
        .ok_or_else(|| anyhow!("cosim.py output '{line}': no wall_s"))?;
    let steps = v["steps"].as_u64().unwrap_or(0);
    Ok(PythonRun {
        loop_s,
        process_s,
        steps,
    })
}

fn skytop_run(s: &Scenario, fmu_dir: Option<&Path>, fixed: bool) -> Result<RunSummary> {
    let options = RunOptions {
        fixed_step: fixed,
        coupling: fixed.then_some(Coupling::Jacobi),
        fmu_dir: fmu_dir.map(Path::to_path_buf),
        ..RunOptions::default()
    };
    run_scenario(s, &options)
}

/// The time per step [µs] of a loop of `steps` steps taking `loop_s` [s].
fn us_per_step(loop_s: f64, steps: u64) -> f64 {
    loop_s / steps.max(1) as f64 * 1e6
}

/// One row of the table.
struct Row {
    master: String,
    load_s: Option<f64>,
    loop_s: f64,
    steps: u64,
    note: String,
}

/// Times the scenario under skytop (event location, and fixed-step Jacobi
/// as the others do), fmpy and libcosim; returns the printed report: a
/// table of load and loop wall times, the time per communication step and
/// the ratios of the others' loop time to skytop's.
pub fn bench(scenario: &Scenario, options: &BenchOptions) -> Result<String> {
    let mut s = scenario.clone();
    if let Some(stop) = options.stop {
        s.stop = stop;
    }
    s.check()?;
    let fmu_dir = crate::run::builtin_fmu_dir(&s, &RunOptions::default())?;
    let mut out = String::new();
    let steps = (s.stop - s.start) / s.step;
    writeln!(
        out,
        "scenario {}: {} → {} s, step {} s ({steps:.0} communication steps); loop = stepping loop only, load = unzip/load/instantiate (Python: process − loop)",
        s.name, s.start, s.stop, s.step
    )?;
    let event = skytop_run(&s, fmu_dir.as_deref(), false)?;
    let fixed = skytop_run(&s, fmu_dir.as_deref(), true)?;
    let mut rows = vec![
        Row {
            master: "skytop event-located".into(),
            load_s: Some(event.load_time_s),
            loop_s: event.loop_time_s,
            steps: event.stats.steps,
            note: format!(
                "{} crossings located, {} stand steps rolled back, {} do_step calls, recording {} variables",
                event.stats.crossings,
                event.stats.rejected_steps,
                event.stats.do_step_calls,
                s.record.len()
            ),
        },
        Row {
            master: "skytop fixed-step Jacobi".into(),
            load_s: Some(fixed.load_time_s),
            loop_s: fixed.loop_time_s,
            steps: fixed.stats.steps,
            note: format!(
                "{} do_step calls, recording {} variables",
                fixed.stats.do_step_calls,
                s.record.len()
            ),
        },
    ];
    if !options.skytop_only {
        let py = python(options.python.as_deref())?;
        for (tool, label) in [
            ("fmpy", "fmpy FMU2Slave loop"),
            ("libcosim", "libcosim fixed-step"),
        ] {
            let spec = cosim_spec(&s, tool, &[], None)?;
            let r = run_python(&py, &spec)?;
            rows.push(Row {
                master: label.into(),
                load_s: Some((r.process_s - r.loop_s).max(0.0)),
                loop_s: r.loop_s,
                steps: r.steps,
                note: format!("process {:.3} s, Jacobi", r.process_s),
            });
        }
    }
    let width = rows.iter().map(|r| r.master.len()).max().unwrap_or(0);
    writeln!(
        out,
        "{:<width$}  {:>9}  {:>9}  {:>8}  {:>8}  {:>11}  {:>11}  notes",
        "master", "load [s]", "loop [s]", "steps", "µs/step", "÷ skytop ev", "÷ skytop fx"
    )?;
    for r in &rows {
        writeln!(
            out,
            "{:<width$}  {:>9}  {:>9.3}  {:>8}  {:>8.2}  {:>10.2}×  {:>10.2}×  {}",
            r.master,
            r.load_s
                .map(|l| format!("{l:.3}"))
                .unwrap_or_else(|| "–".into()),
            r.loop_s,
            r.steps,
            us_per_step(r.loop_s, r.steps),
            r.loop_s / event.loop_time_s,
            r.loop_s / fixed.loop_time_s,
            r.note
        )?;
    }
    if let (Some(fmpy), Some(libcosim)) = (rows.get(2), rows.get(3)) {
        writeln!(
            out,
            "skytop event-located is {:.1}× faster than fmpy and {:.2}× than libcosim; fixed-step Jacobi {:.1}× and {:.2}× (loop times)",
            fmpy.loop_s / event.loop_time_s,
            libcosim.loop_s / event.loop_time_s,
            fmpy.loop_s / fixed.loop_time_s,
            libcosim.loop_s / fixed.loop_time_s,
        )?;
    }
    let us = us_per_step(event.loop_time_s, event.stats.steps);
    let verdict = |ok: bool| if ok { "met" } else { "not met" };
    write!(
        out,
        "targets: coupled step ≤ {TARGET_STEP_US} µs event-located: {us:.2} µs ({})",
        verdict(us <= TARGET_STEP_US)
    )?;
    if let (Some(fmpy), Some(libcosim)) = (rows.get(2), rows.get(3)) {
        let (rf, rl) = (
            fmpy.loop_s / event.loop_time_s,
            libcosim.loop_s / event.loop_time_s,
        );
        write!(
            out,
            "; ≥ {TARGET_FMPY}× fmpy: {rf:.1}× ({}); ≥ {TARGET_LIBCOSIM}× libcosim: {rl:.1}× ({})",
            verdict(rf >= TARGET_FMPY),
            verdict(rl >= TARGET_LIBCOSIM)
        )?;
    }
    writeln!(out)?;
    if let (Some(fmpy), Some(libcosim)) = (rows.get(2), rows.get(3)) {
        let per_step = |r: &Row| us_per_step(r.loop_s, r.steps);
        // Both skytop runs call the FMUs for at least the fixed grid's
        // work: the faster bounds it and its master's cost from above.
        let skytop_us = per_step(&rows[0]).min(per_step(&rows[1]));
        let (mock_steps, mock_s) = mock_master()?;
        let master_us = s.instances.len() as f64 * us_per_step(mock_s, mock_steps);
        out.push_str(&ceilings(
            skytop_us,
            master_us,
            &[
                ("fmpy", per_step(fmpy), TARGET_FMPY),
                ("libcosim", per_step(libcosim), TARGET_LIBCOSIM),
            ],
        )?);
    }
    if !options.skip_overhead {
        out.push_str(&overhead(options)?);
    }
    if options.sweep_runs > 0 {
        out.push_str(&sweep_scaling(&s, options.sweep_runs)?);
    }
    Ok(out)
}

/// What the FMUs' own work allows: every master calls the same FMUs for
/// the same work `c` per step, so a master whose loop takes `L` per step
/// is at most `L / c` times slower than one of no cost of its own. `c` is
/// taken as skytop's faster step, fixed or event-located (both do at
/// least the fixed grid's FMU work), less its master's cost, `master_us` (the mock slave's step, once
/// per instance: the mock's own trivial step is in it, so `c` is rather
/// under- than overestimated and the ceilings rather high than low). For
/// each `(master, L, target)` the line gives the ceiling and the FMU work
/// per step the target needs with that master's own cost `L − c`
/// unchanged: `(L − c + c') / (c' + master_us) ≥ target`.
fn ceilings(skytop_us: f64, master_us: f64, others: &[(&str, f64, f64)]) -> Result<String> {
    let mut out = String::new();
    let c = skytop_us - master_us;
    if c <= 0.0 {
        return Ok(out);
    }
    write!(
        out,
        "ceilings: the FMUs' own work ≈ {c:.2} µs per step (skytop's faster run {skytop_us:.2} µs less its master alone, {master_us:.3} µs); a master of no cost of its own would be"
    )?;
    for (i, &(name, l, target)) in others.iter().enumerate() {
        let need = work_needed(l, c, master_us, target);
        let need = if need > 0.0 {
            format!("≤ {need:.2} µs")
        } else {
            "< 0 µs: unreachable".to_owned()
        };
        let sep = if i == 0 { "" } else { "," };
        write!(
            out,
            "{sep} ≤ {:.1}× faster than {name} ({target}× needs the FMUs' work {need})",
            l / c
        )?;
    }
    writeln!(out)?;
    Ok(out)
}

/// The FMU work per step `c'` at which a master of cost `master_us` per
/// step is `target` times faster than one whose loop takes `l` with FMU
/// work `c` (its own cost `l − c` unchanged): the root of
/// `(l − c + c') / (c' + master_us) = target`. Negative when no work is
/// small enough.
fn work_needed(l: f64, c: f64, master_us: f64, target: f64) -> f64 {
    (l - c - target * master_us) / (target - 1.0)
}

/// skytop's master on its in-process mock slave (one state, no work, no
/// FFI), 20,000 fixed 1 ms steps: the steps and the loop's wall time [s].
fn mock_master() -> Result<(u64, f64)> {
    use crate::master::{to_ticks, Master, MasterConfig, NoObserver};
    let n_steps: u64 = 20_000;
    let config = MasterConfig {
        start: 0,
        stop: to_ticks(n_steps as f64 * 1e-3),
        max_step: to_ticks(1e-3),
        event: None,
        coupling: Coupling::Jacobi,
    };
    let slaves: Vec<Box<dyn crate::master::Slave>> = vec![Box::new(crate::mock::Oscillator::new(
        "mock", 10.0, 0.01, 0.0,
    ))];
    let mut master = Master::new(slaves, Vec::new(), Vec::new(), config)?;
    master.initialize(&[])?;
    let t0 = Instant::now();
    let stats = master.run(&mut NoObserver, &mut |_| {})?;
    let loop_s = t0.elapsed().as_secs_f64();
    master.terminate()?;
    Ok((stats.steps, loop_s))
}

/// The smallest registered FMU: the overhead FMU when the `Trivial`
/// example is not built.
const FALLBACK_FMU: &str = "PilotModel";

/// The built `Trivial` example binary (`examples/libTrivial.so` beside
/// skytop or the test binary's directory), if any.
fn trivial_library() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let mut dirs = Vec::new();
    for d in exe.ancestors().skip(1).take(3) {
        dirs.push(d.join("examples"));
    }
    dirs.into_iter()
        .map(|d| d.join(crate::trivial::ENTRY.library_file_name()))
        .find(|p| p.is_file())
}

/// The overhead scenario: one instance of `fmu` alone, no connections,
/// 20 s at 1 ms, fixed steps, nothing recorded.
fn overhead_scenario(fmu: &str) -> Result<Scenario> {
    Scenario::parse(
        &format!(
            r#"
name = "overhead"
description = "One FMU alone, fixed 1 ms steps: the master's own cost per step"
start = 0.0
stop = 20.0
step = 0.001
record = []
[event]
enabled = false
[[instance]]
name = "only"
fmu = {fmu:?}
"#
        ),
        "overhead scenario",
    )
}

/// The master's own cost per step: skytop's [`Master`] on its mock slave
/// (one state, no work, no FFI), and skytop, fmpy and libcosim each on
/// one FMU alone (no connections, no recording): the `Trivial` FMU (one
/// state, no work) when its example binary is built, else the smallest
/// registered FMU (PilotModel, whose own step is then in every master's
/// time).
///
/// [`Master`]: crate::master::Master
pub fn overhead(options: &BenchOptions) -> Result<String> {
    let mut out = String::new();
    let (mock_steps, mock_s) = mock_master()?;
    let dir = tempfile::tempdir().context("creating a temporary directory")?;
    let (label, s, fmu_dir) = match trivial_library() {
        Some(lib) => {
            let path = crate::package::package(&crate::trivial::ENTRY, &lib, dir.path())?;
            let s = overhead_scenario(&path.to_string_lossy())?;
            ("Trivial.fmu (one state, no work)".to_owned(), s, None)
        }
        None => {
            writeln!(
                out,
                "\n(the Trivial FMU is not built: `cargo build --release -p skytop --example Trivial`; measuring on {FALLBACK_FMU}, whose own step is in every row)"
            )?;
            let s = overhead_scenario(FALLBACK_FMU)?;
            let d = crate::run::builtin_fmu_dir(&s, &RunOptions::default())?;
            (format!("{FALLBACK_FMU}.fmu"), s, d)
        }
    };
    let fmu = skytop_run(&s, fmu_dir.as_deref(), true)?;
    writeln!(
        out,
        "\nmaster overhead (one instance, no connections, no recording, fixed 1 ms steps):"
    )?;
    writeln!(
        out,
        "{:<44}  {:>8}  {:>9}  {:>9}",
        "master", "steps", "µs/step", "÷ skytop"
    )?;
    let fmu_us = us_per_step(fmu.loop_time_s, fmu.stats.steps);
    writeln!(
        out,
        "{:<44}  {:>8}  {:>9.3}  {:>9}",
        "skytop, mock slave (in process, no work)",
        mock_steps,
        us_per_step(mock_s, mock_steps),
        "–"
    )?;
    writeln!(
        out,
        "{:<44}  {:>8}  {:>9.3}  {:>9}",
        format!("skytop, {label}"),
        fmu.stats.steps,
        fmu_us,
        "–"
    )?;
    if !options.skytop_only {
        let py = python(options.python.as_deref())?;
        for tool in ["fmpy", "libcosim"] {
            let spec = cosim_spec(&s, tool, &[], None)?;
            let r = run_python(&py, &spec)?;
            let u = us_per_step(r.loop_s, r.steps);
            writeln!(
                out,
                "{:<44}  {:>8}  {:>9.3}  {:>8.1}×",
                format!("{tool}, {label}"),
                r.steps,
                u,
                u / fmu_us
            )?;
        }
    }
    Ok(out)
}

/// The sweep's scaling: `runs` runs of the scenario (the stand's noise
/// seed swept, which changes no work) on 1 thread and on all cores; the
/// ratio of the wall times.
pub fn sweep_scaling(s: &Scenario, runs: usize) -> Result<String> {
    use crate::sweep::{parse_param, sweep_scenario, SweepOptions, SweepSpec};
    let mut out = String::new();
    let Some(inst) = s
        .instances
        .iter()
        .find(|i| i.fmu == "ThrustStand")
        .map(|i| i.name.clone())
    else {
        writeln!(
            out,
            "\nsweep scaling: skipped (no ThrustStand instance to sweep the noise seed of)"
        )?;
        return Ok(out);
    };
    let dir = tempfile::tempdir().context("creating a temporary directory")?;
    let mut spec = SweepSpec::parse(
        &format!("name = \"scaling\"\nscenario = {:?}\n", s.name),
        "bench sweep",
    )?;
    spec.parameters
        .push(parse_param(&format!("{inst}.noise_seed=1:{runs}"))?);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut times = Vec::new();
    for jobs in [1, cores] {
        let options = SweepOptions {
            out: dir.path().join(format!("jobs-{jobs}")),
            shard: None,
            jobs: Some(jobs),
            run: RunOptions::default(),
            progress: false,
            no_plots: true,
        };
        let r = sweep_scenario(&spec, s.clone(), &options)?;
        if r.failed > 0 {
            bail!("bench sweep: {} of {} runs failed", r.failed, r.runs);
        }
        times.push((jobs, r.wall_time_s.unwrap_or(f64::NAN)));
    }
    writeln!(
        out,
        "\nsweep scaling ({runs} runs of {}, results streamed to CSV/JSON lines):",
        s.name
    )?;
    for (jobs, t) in &times {
        writeln!(
            out,
            "  {jobs} thread(s): {t:.2} s ({:.3} s per run)",
            t / runs as f64
        )?;
    }
    writeln!(
        out,
        "  {} cores are {:.2}× faster than 1",
        cores,
        times[0].1 / times[1].1
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FMU work the targets need solves the ratio equation, and a
    /// master's own cost that no FMU work can beat reads as unreachable.
    #[test]
    fn ceilings_solve_the_ratio() {
        let (l, c, m) = (16.4, 0.71, 0.05);
        for target in [25.0, 80.0] {
            let need = work_needed(l, c, m, target);
            assert!(need > 0.0 && need < c, "{need}");
            let ratio = (l - c + need) / (need + m);
            assert!((ratio - target).abs() < 1e-9 * target, "{ratio}");
        }
        assert!(work_needed(l, c, 0.25, 80.0) < 0.0);
        let line = ceilings(c + m, m, &[("libcosim", l, 80.0)]).unwrap();
        assert!(
            line.contains(&format!("≤ {:.1}× faster than libcosim", l / c)),
            "{line}"
        );
        let line = ceilings(c + 0.25, 0.25, &[("libcosim", l, 80.0)]).unwrap();
        assert!(line.contains("unreachable"), "{line}");
    }
}
