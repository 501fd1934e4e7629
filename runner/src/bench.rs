//! `skytop bench`: the wall time of a scenario under skytop and under two
//! third-party masters driving the same FMUs at the same fixed step: fmpy
//! (a Python loop over `FMU2Slave`) and libcosim (libcosimpy's fixed-step
//! execution). The Python side is `tests/python/cosim.py` (embedded here,
//! written to a temporary file), run with `$SKYTOP_PYTHON` or the
//! workspace's `.venv/bin/python`; the spec it reads is built from the
//! scenario by [`cosim_spec`].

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

/// Settings of [`bench`].
#[derive(Debug, Clone, Default)]
pub struct BenchOptions {
    /// Stop time instead of the scenario's.
    pub stop: Option<f64>,
    /// Python with fmpy and libcosimpy.
    pub python: Option<PathBuf>,
    /// Skip the Python runs.
    pub skytop_only: bool,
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

fn skytop_run(s: &Scenario, fixed: bool) -> Result<RunSummary> {
    let options = RunOptions {
        fixed_step: fixed,
        coupling: fixed.then_some(Coupling::Jacobi),
        ..RunOptions::default()
    };
    run_scenario(s, &options)
}

/// Times the scenario under skytop (event location, and fixed-step Jacobi
/// as the others do), fmpy and libcosim; returns the printed report.
pub fn bench(scenario: &Scenario, options: &BenchOptions) -> Result<String> {
    let mut s = scenario.clone();
    if let Some(stop) = options.stop {
        s.stop = stop;
    }
    s.check()?;
    let mut out = String::new();
    let steps = (s.stop - s.start) / s.step;
    writeln!(
        out,
        "scenario {}: {} → {} s, step {} s ({steps:.0} communication steps)",
        s.name, s.start, s.stop, s.step
    )?;
    let event = skytop_run(&s, false)?;
    let fixed = skytop_run(&s, true)?;
    writeln!(
        out,
        "skytop   event-located     {:8.3} s  ({} steps, {} rolled back, {} do_step calls)",
        event.wall_time_s, event.stats.steps, event.stats.rejected_steps, event.stats.do_step_calls
    )?;
    writeln!(
        out,
        "skytop   fixed-step Jacobi {:8.3} s  ({} steps, {} do_step calls)",
        fixed.wall_time_s, fixed.stats.steps, fixed.stats.do_step_calls
    )?;
    if options.skytop_only {
        return Ok(out);
    }
    let py = python(options.python.as_deref())?;
    for tool in ["fmpy", "libcosim"] {
        let spec = cosim_spec(&s, tool, &[], None)?;
        let r = run_python(&py, &spec)?;
        writeln!(
            out,
            "{tool:<8} fixed-step Jacobi {:8.3} s  (process {:.3} s); skytop is {:.1}× faster fixed-step, {:.1}× event-located",
            r.loop_s,
            r.process_s,
            r.loop_s / fixed.wall_time_s,
            r.loop_s / event.wall_time_s
        )?;
    }
    Ok(out)
}
