//! `skytop replay`: one FMU alone on the `replay.csv` a run with
//! `--record-for-replay` wrote, with that run's parameters, compared with
//! the recorded run.
//!
//! Row k of `replay.csv` holds the inputs the instance stepped with from
//! t_k to t_(k+1) ([`crate::output::write_replay_csv`]); the replay sets
//! them and calls `fmi2DoStep(t_k, t_(k+1) − t_k)`, the last row up to the
//! run's stop time: the same calls the instance got in the coupled run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

use crate::fmu::{Causality, Fmu, VarType};
use crate::master::{Slave, Value};
use crate::run::{resolve_fmu, ReplayInfo, RunOptions};
use crate::scenario::Scenario;

/// What a replay gave.
#[derive(Debug, Clone)]
pub struct ReplayResult {
    /// The result directory (`results.csv` of the instance's outputs).
    pub out_dir: PathBuf,
    /// `(instance.output, max |replayed − recorded|, max relative)` for the
    /// outputs the recorded run also recorded.
    pub differences: Vec<(String, f64, f64)>,
    pub steps: usize,
}

/// Reads a CSV of numbers with a header.
fn read_table(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let names: Vec<String> = r
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(str::to_owned)
        .collect();
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
        let row = rec
            .iter()
            .map(|v| v.trim().parse::<f64>())
            .collect::<std::result::Result<Vec<f64>, _>>()
            .map_err(|e| anyhow!("{}: row {}: {e}", path.display(), i + 2))?;
        if row.len() != names.len() {
            bail!(
                "{}: row {} has {} values, the header {}",
                path.display(),
                i + 2,
                row.len(),
                names.len()
            );
        }
        rows.push(row);
    }
    Ok((names, rows))
}

/// Replays `replay_csv` (beside its run's `summary.json` and
/// `results.csv`); writes `<out>/<scenario>-replay` (numbered like a run).
pub fn replay_run(replay_csv: &Path, out: &Path, fmu_dir: Option<&Path>) -> Result<ReplayResult> {
    let dir = replay_csv.parent().unwrap_or(Path::new("."));
    let summary_path = dir.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&summary_path).with_context(|| {
            format!(
                "{}: cannot read (skytop replay needs the summary.json of the run that wrote the file)",
                summary_path.display()
            )
        })?,
    )
    .with_context(|| format!("{}: not JSON", summary_path.display()))?;
    let info: ReplayInfo = serde_json::from_value(summary["replay"].clone()).map_err(|_| {
        anyhow!(
            "{}: no \"replay\" entry: the run was not made with --record-for-replay",
            summary_path.display()
        )
    })?;
    let scenario_name = summary["scenario"].as_str().unwrap_or("run").to_owned();
    let start = summary["start_s"]
        .as_f64()
        .context("summary.json: start_s")?;
    let stop = summary["stop_s"].as_f64().context("summary.json: stop_s")?;
    let parameters = summary["parameters"][&info.instance]
        .as_object()
        .cloned()
        .unwrap_or_default();

    let (names, rows) = read_table(replay_csv)?;
    if names.first().map(String::as_str) != Some("time") || rows.is_empty() {
        bail!(
            "{}: expected a header time,<input>,... and rows",
            replay_csv.display()
        );
    }

    // The FMU: a built-in name resolves as for `skytop run`.
    let scenario = Scenario {
        name: scenario_name.clone(),
        description: String::new(),
        start,
        stop,
        step: 1e-3,
        event: Default::default(),
        coupling: Default::default(),
        instances: Vec::new(),
        connections: Vec::new(),
        actions: Vec::new(),
        record: Vec::new(),
        metrics: None,
        base_dir: Some(dir.to_path_buf()),
    };
    let options = RunOptions {
        fmu_dir: fmu_dir.map(Path::to_path_buf),
        ..RunOptions::default()
    };
    let path = resolve_fmu(&info.fmu, &scenario, &options)?;
    let fmu = Fmu::load(&path)?;
    let md = fmu.model_description().clone();
    let mut inst: Box<dyn Slave> = Box::new(fmu.instantiate(&info.instance, false)?);

    let inputs: Vec<_> = names[1..]
        .iter()
        .map(|n| {
            inst.lookup(n)
                .with_context(|| format!("{}: column '{n}'", replay_csv.display()))
        })
        .collect::<Result<_>>()?;
    let outputs: Vec<(String, _)> = md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type != VarType::String)
        .map(|v| Ok((v.name.clone(), inst.lookup(&v.name)?)))
        .collect::<Result<_>>()?;
    for (k, v) in &parameters {
        let Some(sv) = md.variable(k) else { continue };
        if sv.causality != Causality::Parameter {
            continue;
        }
        let var = inst.lookup(k)?;
        let value = match v {
            serde_json::Value::Bool(b) => Value::Boolean(*b),
            serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
                (Some(i), _) if var.ty != VarType::Real => Value::Integer(i32::try_from(i)?),
                (_, Some(x)) => Value::Real(x),
                _ => continue,
            },
            _ => continue,
        };
        let value = value
            .convert(var.ty)
            .ok_or_else(|| anyhow!("parameter {k} = {value} does not fit {}", var.ty.as_str()))?;
        inst.set(var, value)
            .with_context(|| format!("parameter {k}"))?;
    }
    let set_row = |inst: &mut Box<dyn Slave>, row: &[f64]| -> Result<()> {
        for (var, &x) in inputs.iter().zip(&row[1..]) {
            let value = match var.ty {
                VarType::Real => Value::Real(x),
                VarType::Integer => Value::Integer(x as i32),
                VarType::Boolean => Value::Boolean(x != 0.0),
                VarType::String => continue,
            };
            inst.set(*var, value)?;
        }
        Ok(())
    };
    // Initialization: the inputs the instance had at the start time,
    // which the recorded run's results.csv holds (the run recorded every
    // input as `instance.input`); row 0 of replay.csv where it does not.
    let results = dir.join("results.csv");
    let recorded = read_table(&results).ok();
    let mut init = rows[0].clone();
    if let Some((rnames, rrows)) = &recorded {
        if let Some(r0) = rrows.first() {
            for (j, name) in names.iter().enumerate().skip(1) {
                let full = format!("{}.{name}", info.instance);
                if let Some(c) = rnames.iter().position(|n| *n == full) {
                    init[j] = r0[c];
                }
            }
        }
    }
    inst.setup_experiment(start, Some(stop))?;
    inst.enter_initialization_mode()?;
    set_row(&mut inst, &init)?;
    inst.exit_initialization_mode()?;

    let mut time = vec![start];
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); outputs.len()];
    let read = |inst: &mut Box<dyn Slave>, columns: &mut Vec<Vec<f64>>| -> Result<()> {
        for ((_, var), c) in outputs.iter().zip(columns.iter_mut()) {
            c.push(inst.get(*var)?.as_f64());
        }
        Ok(())
    };
    read(&mut inst, &mut columns)?;
    for (k, row) in rows.iter().enumerate() {
        if crate::run::interrupted() {
            bail!("interrupted");
        }
        let t = row[0];
        let t_next = rows.get(k + 1).map(|r| r[0]).unwrap_or(stop);
        if t_next <= t {
            bail!(
                "{}: time does not increase after row {}",
                replay_csv.display(),
                k + 2
            );
        }
        set_row(&mut inst, row)?;
        inst.do_step(t, t_next - t)
            .with_context(|| format!("{}: at t = {t} s", info.instance))?;
        time.push(t_next);
        read(&mut inst, &mut columns)?;
    }
    inst.terminate()?;

    // Against the recorded run's results.csv, where it recorded the outputs.
    let mut differences = Vec::new();
    if let Some((rnames, rrows)) = &recorded {
        for ((name, _), c) in outputs.iter().zip(&columns) {
            let full = format!("{}.{name}", info.instance);
            let Some(j) = rnames.iter().position(|n| *n == full) else {
                continue;
            };
            let (mut abs, mut rel) = (0.0f64, 0.0f64);
            for (k, v) in c.iter().enumerate() {
                let Some(r) = rrows.get(k) else { break };
                let d = (v - r[j]).abs();
                abs = abs.max(d);
                if r[j] != 0.0 {
                    rel = rel.max(d / r[j].abs());
                }
            }
            differences.push((full, abs, rel));
        }
    }

    let rec = crate::run::Recording {
        names: outputs
            .iter()
            .map(|(n, _)| format!("{}.{n}", info.instance))
            .collect(),
        time,
        columns,
    };
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    let target = crate::output::free_result_dir(out, &format!("{scenario_name}-replay"));
    let tmp = tempfile::Builder::new()
        .prefix(".replay.partial-")
        .tempdir_in(out)
        .with_context(|| format!("{}: cannot create a temporary directory", out.display()))?;
    crate::output::write_csv(&tmp.path().join("results.csv"), &rec)?;
    std::fs::rename(tmp.path(), &target)
        .with_context(|| format!("{}: cannot move the result into place", target.display()))?;
    let _ = tmp.keep();
    Ok(ReplayResult {
        out_dir: target,
        differences,
        steps: rows.len(),
    })
}

/// [`replay_run`], as the printed report of `skytop replay`.
pub fn replay(replay_csv: &Path, out: &Path, fmu_dir: Option<&Path>) -> Result<String> {
    let r = replay_run(replay_csv, out, fmu_dir)?;
    let mut s = String::new();
    let _ = writeln!(s, "  replayed    {} steps", r.steps);
    for (name, abs, rel) in &r.differences {
        let _ = writeln!(
            s,
            "  {name}: max |replay − recorded| = {abs:.3e} ({:.3e} %)",
            rel * 100.0
        );
    }
    let _ = writeln!(s, "  output      {}", r.out_dir.display());
    Ok(s)
}
