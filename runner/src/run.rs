//! Running a scenario: load the FMUs, build the master, record, summarise,
//! write the result directory.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};

use crate::fmu::{Fmu, VarType};
use crate::master::{
    to_seconds, to_ticks, Action, ActionKind, Connection, Coupling, EventLocation, Master,
    MasterConfig, Observer, Slave, Stats, Ticks, VarRef,
};
use crate::output;
use crate::scenario::{split_var, toml_to_value, ActionSpec, Scenario};

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Where the result directory goes; `None`: write nothing.
    pub out_dir: Option<PathBuf>,
    /// Where built-in FMUs (`<Name>.fmu`) are looked up first; default:
    /// `$SKYTOP_FMU_DIR`. Not found there: packaged from the built binaries.
    pub fmu_dir: Option<PathBuf>,
    /// Override the scenario's maximum step [s].
    pub max_step: Option<f64>,
    /// Show a progress bar on runs longer than a second.
    pub progress: bool,
    /// Turn on the FMUs' debug logging.
    pub logging: bool,
    /// Override the scenario's stop time [s].
    pub stop: Option<f64>,
    /// Fixed steps of the maximum step: no event location.
    pub fixed_step: bool,
    /// Override the scenario's coupling order.
    pub coupling: Option<Coupling>,
}

/// Figures of merit of a run (None where the signals are not recorded).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Metrics window [s].
    pub window: (f64, f64),
    /// max |M̂ − M| / M over the window after lock [%].
    pub mass_error_max_pct: Option<f64>,
    /// RMS of (M̂ − M) / M over the window after lock [%].
    pub mass_error_rms_pct: Option<f64>,
    /// First time `locked` is true in the window [s].
    pub lock_time_s: Option<f64>,
    /// Time after the window start from which |f − fn|/fn stays below 1 % [s].
    pub settling_time_s: Option<f64>,
    /// Frequency of the oscillation of f about fn after settling [Hz].
    pub limit_cycle_frequency_hz: Option<f64>,
    /// Half peak-to-peak of (f − fn)/fn after settling [%].
    pub limit_cycle_amplitude_pct: Option<f64>,
}

/// What a run produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub description: String,
    pub start_s: f64,
    pub stop_s: f64,
    pub max_step_s: f64,
    /// `None`: fixed steps.
    pub event_tolerance_s: Option<f64>,
    pub coupling: Coupling,
    pub stats: Stats,
    pub metrics: Metrics,
    /// Load, stepping loop and metrics, without writing the result
    /// directory [s].
    pub wall_time_s: f64,
    /// Locating (and, for built-in FMUs not found, packaging), unpacking,
    /// loading and instantiating the FMUs [s].
    pub load_time_s: f64,
    /// The stepping loop alone, with the recorder (initialization to the
    /// stop time; what a master's simulation time is) [s].
    pub loop_time_s: f64,
    /// The result directory, if one was written.
    pub out_dir: Option<PathBuf>,
    /// Final value of every recorded variable.
    pub final_values: Vec<(String, f64)>,
    /// Warnings (e.g. a plot that could not be drawn).
    pub warnings: Vec<String>,
}

/// Recorded time series: one column per recorded variable.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    pub columns: Vec<Vec<f64>>,
}

impl Recording {
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

struct Recorder {
    groups: Vec<ReadGroup>,
    /// Values read by one group.
    scratch: Vec<f64>,
    rec: Recording,
}

/// The recorded variables of one slave and one type, read in one call.
struct ReadGroup {
    slave: usize,
    ty: VarType,
    vrs: Vec<u32>,
    /// The recording's column of each.
    columns: Vec<usize>,
}

/// Groups `vars` (slave, variable) by slave and type.
fn read_groups(vars: &[(usize, VarRef)]) -> Vec<ReadGroup> {
    let mut groups: Vec<ReadGroup> = Vec::new();
    for (column, &(slave, v)) in vars.iter().enumerate() {
        match groups.iter_mut().find(|g| g.slave == slave && g.ty == v.ty) {
            Some(g) => {
                g.vrs.push(v.vr);
                g.columns.push(column);
            }
            None => groups.push(ReadGroup {
                slave,
                ty: v.ty,
                vrs: vec![v.vr],
                columns: vec![column],
            }),
        }
    }
    groups
}

impl Observer for Recorder {
    fn observe(&mut self, t: Ticks, slaves: &mut [Box<dyn Slave>]) -> Result<()> {
        self.rec.time.push(to_seconds(t));
        for g in &self.groups {
            let buf = &mut self.scratch[..g.vrs.len()];
            slaves[g.slave].get_f64s(g.ty, &g.vrs, buf)?;
            for (&column, &value) in g.columns.iter().zip(buf.iter()) {
                self.rec.columns[column].push(value);
            }
        }
        Ok(())
    }
}

/// The file of an FMU a scenario names: a built-in name (the model
/// identifier of an FMU of [`crate::registry::FMUS`], e.g. `ThrustStand`)
/// is looked up as `<Name>.fmu` in `--fmu-dir`, else in
/// `$SKYTOP_FMU_DIR`; if neither is given or holds it, the built-in FMU is
/// (re)packaged from the binaries built beside the runner
/// ([`crate::package::builtin_fmu_path`]). Anything else is a path,
/// relative to the scenario file.
pub fn resolve_fmu(spec: &str, scenario: &Scenario, options: &RunOptions) -> Result<PathBuf> {
    if let Some(fmu) = crate::registry::find(spec) {
        let dir = options
            .fmu_dir
            .clone()
            .or_else(|| std::env::var_os("SKYTOP_FMU_DIR").map(PathBuf::from));
        if let Some(dir) = &dir {
            let p = dir.join(fmu.fmu_file_name());
            if p.is_file() {
                return Ok(p);
            }
        }
        return crate::package::builtin_fmu_path(fmu).with_context(|| match &dir {
            Some(d) => format!(
                "built-in FMU '{spec}': not in {} and cannot be packaged",
                d.display()
            ),
            None => format!("built-in FMU '{spec}': cannot be packaged"),
        });
    }
    let p = Path::new(spec);
    Ok(match (&scenario.base_dir, p.is_relative()) {
        (Some(base), true) => base.join(p),
        _ => p.to_path_buf(),
    })
}

/// Runs a scenario to its stop time.
pub fn run_scenario(scenario: &Scenario, options: &RunOptions) -> Result<RunSummary> {
    run_scenario_recorded(scenario, options).map(|(summary, _)| summary)
}

/// Runs a scenario to its stop time and also returns the recorded series.
pub fn run_scenario_recorded(
    scenario: &Scenario,
    options: &RunOptions,
) -> Result<(RunSummary, Recording)> {
    let origin = format!("scenario '{}'", scenario.name);
    let mut scenario = scenario.clone();
    if let Some(stop) = options.stop {
        scenario.stop = stop;
        if let Some(w) = &mut scenario.metrics.window {
            w[1] = w[1].min(stop);
        }
    }
    if options.fixed_step {
        scenario.event.enabled = false;
    }
    if let Some(c) = options.coupling {
        scenario.coupling = c;
    }
    let scenario = &scenario;
    scenario.check().with_context(|| origin.clone())?;
    let wall = Instant::now();

    // Load each FMU once; keep them alive for the whole run.
    let mut fmus: HashMap<PathBuf, Fmu> = HashMap::new();
    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    for spec in &scenario.instances {
        let path = resolve_fmu(&spec.fmu, scenario, options)
            .with_context(|| format!("{origin}: instance '{}'", spec.name))?;
        if !fmus.contains_key(&path) {
            let fmu = Fmu::load(&path)?;
            fmus.insert(path.clone(), fmu);
        }
        let fmu = fmus
            .get(&path)
            .ok_or_else(|| anyhow!("internal: FMU {} not loaded", path.display()))?;
        let inst = fmu.instantiate(&spec.name, spec.logging || options.logging)?;
        index.insert(spec.name.clone(), slaves.len());
        slaves.push(Box::new(inst));
    }

    let lookup = |slaves: &[Box<dyn Slave>], full: &str, what: &str| -> Result<(usize, VarRef)> {
        let (inst, var) = split_var(full).with_context(|| format!("{origin}: {what}"))?;
        let &i = index
            .get(inst)
            .ok_or_else(|| anyhow!("{origin}: {what} '{full}': no instance '{inst}'"))?;
        let v = slaves[i]
            .lookup(var)
            .with_context(|| format!("{origin}: {what} '{full}'"))?;
        Ok((i, v))
    };

    let mut parameters = Vec::new();
    for spec in &scenario.instances {
        for (k, tv) in &spec.parameters {
            let full = format!("{}.{k}", spec.name);
            let (i, v) = lookup(&slaves, &full, "parameter")?;
            let value =
                toml_to_value(tv).with_context(|| format!("{origin}: parameter '{full}'"))?;
            let value = value.convert(v.ty).ok_or_else(|| {
                anyhow!(
                    "{origin}: parameter '{full}' = {value} does not fit type {}",
                    v.ty.as_str()
                )
            })?;
            parameters.push((i, v, value));
        }
    }
    let mut connections = Vec::new();
    for c in &scenario.connections {
        let from = lookup(&slaves, &c.from, "connection from")?;
        let to = lookup(&slaves, &c.to, "connection to")?;
        if from.1.ty == VarType::String || to.1.ty == VarType::String {
            bail!(
                "{origin}: connection {} → {}: String variables cannot be connected",
                c.from,
                c.to
            );
        }
        connections.push(Connection { from, to });
    }
    let mut actions = Vec::new();
    for a in &scenario.actions {
        match a {
            ActionSpec::Set(s) => {
                let (slave, var) = lookup(&slaves, &s.variable, "action")?;
                let value = toml_to_value(&s.value)?;
                actions.push(Action {
                    slave,
                    var,
                    kind: ActionKind::Set {
                        at: to_ticks(s.at),
                        value,
                    },
                });
            }
            ActionSpec::Ramp(r) => {
                let (slave, var) = lookup(&slaves, &r.variable, "action")?;
                actions.push(Action {
                    slave,
                    var,
                    kind: ActionKind::Ramp {
                        from: to_ticks(r.from),
                        to: to_ticks(r.to),
                        v0: r.start_value,
                        v1: r.end_value,
                    },
                });
            }
        }
    }
    let mut recorded = Vec::new();
    for r in &scenario.record {
        recorded.push(lookup(&slaves, r, "record")?);
    }
    let event = if scenario.event.enabled {
        let (i, var) = lookup(&slaves, &scenario.event.signal, "event.signal")?;
        if i != 0 {
            bail!(
                "{origin}: event.signal '{}' must belong to the first instance (stepped first)",
                scenario.event.signal
            );
        }
        Some(EventLocation {
            var,
            tolerance: to_ticks(scenario.event.tolerance).max(1),
        })
    } else {
        None
    };
    let max_step = options.max_step.unwrap_or(scenario.step);
    if !(max_step.is_finite() && max_step > 0.0) {
        bail!("{origin}: step must be positive, not {max_step}");
    }
    let config = MasterConfig {
        start: to_ticks(scenario.start),
        stop: to_ticks(scenario.stop),
        max_step: to_ticks(max_step).max(1),
        event,
        coupling: scenario.coupling,
    };
    let load_time_s = wall.elapsed().as_secs_f64();
    let mut master =
        Master::new(slaves, connections, actions, config).with_context(|| origin.clone())?;
    let loop_start = Instant::now();
    master
        .initialize(&parameters)
        .with_context(|| format!("{origin}: initialization"))?;

    let groups = read_groups(&recorded);
    let mut recorder = Recorder {
        scratch: vec![0.0; groups.iter().map(|g| g.vrs.len()).max().unwrap_or(0)],
        groups,
        rec: Recording {
            names: scenario.record.clone(),
            time: Vec::new(),
            columns: vec![Vec::new(); scenario.record.len()],
        },
    };
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length(1000);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} {msg} [{bar:40}] {percent}% ({elapsed} / {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_message(scenario.name.clone());
    let (t0, t1) = (to_ticks(scenario.start), to_ticks(scenario.stop));
    let mut shown = false;
    let show_progress = options.progress;
    let mut progress = |t: Ticks| {
        if !show_progress {
            return;
        }
        if !shown && wall.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            shown = true;
        }
        if shown {
            bar.set_position(((t - t0) as f64 / (t1 - t0).max(1) as f64 * 1000.0) as u64);
        }
    };
    let stats = master.run(&mut recorder, &mut progress).with_context(|| {
        format!(
            "{origin}: at t = {} s",
            to_seconds(master_time_hint(&recorder))
        )
    })?;
    let loop_time_s = loop_start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    master
        .terminate()
        .with_context(|| format!("{origin}: terminate"))?;
    drop(master);
    drop(fmus);

    let rec = recorder.rec;
    let metrics = compute_metrics(scenario, &rec);
    let final_values = rec
        .names
        .iter()
        .zip(&rec.columns)
        .filter_map(|(n, c)| c.last().map(|v| (n.clone(), *v)))
        .collect();
    let mut summary = RunSummary {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        start_s: scenario.start,
        stop_s: scenario.stop,
        max_step_s: max_step,
        event_tolerance_s: scenario.event.enabled.then_some(scenario.event.tolerance),
        coupling: scenario.coupling,
        stats,
        metrics,
        wall_time_s: wall.elapsed().as_secs_f64(),
        load_time_s,
        loop_time_s,
        out_dir: None,
        final_values,
        warnings: Vec::new(),
    };
    if let Some(parent) = &options.out_dir {
        let dir = output::write_results(parent, &mut summary, &rec)?;
        summary.out_dir = Some(dir);
    }
    Ok((summary, rec))
}

fn master_time_hint(rec: &Recorder) -> Ticks {
    rec.rec.time.last().map(|t| to_ticks(*t)).unwrap_or(0)
}

/// Figures of merit from the recorded series.
pub fn compute_metrics(scenario: &Scenario, rec: &Recording) -> Metrics {
    let (w0, w1) = scenario.metrics_window();
    let m = &scenario.metrics;
    let mut out = Metrics {
        window: (w0, w1),
        ..Metrics::default()
    };
    let in_window: Vec<usize> = (0..rec.time.len())
        .filter(|&k| rec.time[k] >= w0 && rec.time[k] <= w1)
        .collect();
    if in_window.is_empty() {
        return out;
    }
    if let Some(locked) = rec.column(&m.locked) {
        out.lock_time_s = in_window
            .iter()
            .find(|&&k| locked[k] != 0.0)
            .map(|&k| rec.time[k]);
    }
    // Mass error: after lock if a lock signal exists, else over the window.
    let from = out.lock_time_s.unwrap_or(w0);
    if let (Some(est), Some(truth)) = (rec.column(&m.estimate), rec.column(&m.truth)) {
        let errs: Vec<f64> = in_window
            .iter()
            .filter(|&&k| rec.time[k] >= from && truth[k] > 0.0 && est[k].is_finite())
            .map(|&k| (est[k] - truth[k]) / truth[k] * 100.0)
            .collect();
        if !errs.is_empty() {
            out.mass_error_max_pct = Some(errs.iter().fold(0.0f64, |a, e| a.max(e.abs())));
            out.mass_error_rms_pct =
                Some((errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt());
        }
    }
    if let (Some(f), Some(wn)) = (rec.column(&m.frequency), rec.column(&m.natural_frequency)) {
        // Relative frequency error e = f/fn − 1, fn = ωn/2π.
        let e: Vec<(f64, f64)> = in_window
            .iter()
            .filter(|&&k| wn[k] > 0.0)
            .map(|&k| {
                (
                    rec.time[k],
                    f[k] / (wn[k] / (2.0 * std::f64::consts::PI)) - 1.0,
                )
            })
            .collect();
        if let Some(last_out) = e.iter().rposition(|(_, x)| x.abs() >= 0.01) {
            if last_out + 1 < e.len() {
                out.settling_time_s = Some(e[last_out + 1].0 - w0);
            }
        } else if !e.is_empty() {
            out.settling_time_s = Some(0.0);
        }
        // Limit cycle: over the settled part (or the second half of the window).
        let t_from = out
            .settling_time_s
            .map(|s| w0 + s)
            .unwrap_or((w0 + w1) / 2.0)
            .max((w0 + w1) / 2.0);
        let tail: Vec<(f64, f64)> = e.iter().copied().filter(|(t, _)| *t >= t_from).collect();
        if tail.len() > 2 {
            let mean = tail.iter().map(|p| p.1).sum::<f64>() / tail.len() as f64;
            let (lo, hi) = tail
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.1), hi.max(p.1))
                });
            out.limit_cycle_amplitude_pct = Some((hi - lo) / 2.0 * 100.0);
            let crossings = tail
                .windows(2)
                .filter(|w| (w[0].1 - mean) * (w[1].1 - mean) < 0.0)
                .count();
            let span = tail[tail.len() - 1].0 - tail[0].0;
            if span > 0.0 && crossings >= 2 {
                out.limit_cycle_frequency_hz = Some(crossings as f64 / (2.0 * span));
            }
        }
    }
    out
}
