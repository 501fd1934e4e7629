//! Running a scenario: load the FMUs, build the master, record, summarise,
//! write the result directory.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};

use crate::fmu::{Causality, Fmu, VarType};
use crate::master::{
    to_seconds, to_ticks, Action, ActionKind, Connection, Coupling, EventLocation, Master,
    MasterConfig, Observer, Slave, Stats, Ticks, VarRef, View, Watch,
};
use crate::output;
use crate::scenario::{split_var, toml_to_value, ActionSpec, MetricsKind, Scenario};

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
    /// `instance.variable=value` parameter overrides (`--set`), applied to
    /// the scenario and recorded in the summary.
    pub overrides: Vec<String>,
    /// Also record every input of this instance and write `replay.csv`,
    /// an input file for it alone (`--record-for-replay`).
    pub record_for_replay: Option<String>,
}

/// Set by SIGINT/SIGTERM once [`catch_interrupts`] is called: the run stops
/// at the next communication point with an error, so every temporary file
/// and directory is removed on the way out.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Makes SIGINT and SIGTERM stop a run cleanly instead of killing the
/// process (which would leave the extracted FMUs and the partial result
/// directory behind).
pub fn catch_interrupts() {
    let handler = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// Whether SIGINT/SIGTERM arrived since [`catch_interrupts`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// What each metric of [`Metrics`] means, and where it is measured from;
/// `summary.json` carries the definitions of the metrics of its kind.
pub const METRIC_DEFINITIONS: &[(&str, &str)] = &[
    ("window", "[from, to] [s]: the samples the metrics are computed over; from the loop closure (the first `set` of an `enable` input) unless the scenario's [metrics] window says otherwise, to the stop time"),
    ("mass_error_max_pct", "max |estimate - truth| / truth over the window from the lock time on (from the window start where nothing reports lock) [%]"),
    ("mass_error_rms_pct", "RMS of (estimate - truth) / truth over the same samples as mass_error_max_pct [%]"),
    ("lock_time_s", "time from the window start to the first sample with `locked` true (identification: the estimate valid) [s]"),
    ("settling_time_s", "time from the window start after which |f - fn| / fn stays below 1 % to the end of the window (f the controller's frequency, fn = omega_n / 2 pi) [s]"),
    ("limit_cycle_frequency_hz", "frequency of the oscillation of (f - fn) / fn about its mean, from its mean crossings, over the window after settling (at least its second half) [Hz]"),
    ("limit_cycle_amplitude_pct", "half the peak-to-peak of (f - fn) / fn over the same samples as limit_cycle_frequency_hz [% of fn]"),
    ("drive_offset_rms_pct", "identification: RMS of (f - fn) / fn over the same samples as mass_error_max_pct: how far from the translational resonance the drive runs; mode 4 measures the mass anywhere in its frequency range, so this describes the excitation, not an error [% of fn]"),
    ("drive_offset_max_pct", "identification: max |f - fn| / fn over the same samples [% of fn]"),
    ("peak_response_frequency_hz", "sweep: the drive frequency (drive / 2 pi) at the largest |response| in the window: the resonance the sweep passes [Hz]"),
    ("peak_response", "sweep: that largest |response| (the unit of the response variable)"),
];

/// The metrics of a kind (the keys of [`METRIC_DEFINITIONS`]).
pub fn metric_names(kind: MetricsKind) -> &'static [&'static str] {
    match kind {
        MetricsKind::ClosedLoop | MetricsKind::Step => &[
            "window",
            "mass_error_max_pct",
            "mass_error_rms_pct",
            "lock_time_s",
            "settling_time_s",
            "limit_cycle_frequency_hz",
            "limit_cycle_amplitude_pct",
        ],
        MetricsKind::Sweep => &["window", "peak_response_frequency_hz", "peak_response"],
        MetricsKind::Identification => &[
            "window",
            "mass_error_max_pct",
            "mass_error_rms_pct",
            "lock_time_s",
            "drive_offset_rms_pct",
            "drive_offset_max_pct",
        ],
    }
}

/// Figures of merit of a run, those of the scenario's `[metrics] kind`
/// (none without one); each is defined in [`METRIC_DEFINITIONS`]. A metric
/// of the kind that cannot be measured is `None`, and `note` says why.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// The scenario's `[metrics] kind`; `None`: no metrics.
    pub kind: Option<MetricsKind>,
    /// Metrics window [s].
    pub window: (f64, f64),
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_error_max_pct: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_error_rms_pct: Option<f64>,
    /// From the window start [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lock_time_s: Option<f64>,
    /// From the window start [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settling_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_cycle_frequency_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_cycle_amplitude_pct: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive_offset_rms_pct: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive_offset_max_pct: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_response_frequency_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_response: Option<f64>,
    /// Why a metric of the kind has no value (a window outside the run, a
    /// signal not recorded, no lock), one line each.
    pub notes: Vec<String>,
    /// The definition of each metric of the kind.
    pub definitions: BTreeMap<String, String>,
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
    /// The FMU file each instance ran (built-in FMUs: where they were
    /// found or packaged).
    pub fmu_files: BTreeMap<String, PathBuf>,
    /// The `--set` overrides, as given.
    pub overrides: Vec<String>,
    /// Every parameter of every instance as the run used it: the
    /// scenario's value (after the overrides), else the FMU's start value;
    /// `instance → variable → value`.
    pub parameters: Parameters,
    /// Warnings: known-bad combinations found before the run, and e.g. a
    /// plot that could not be drawn.
    pub warnings: Vec<String>,
    /// With `--record-for-replay`: what `replay.csv` is for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replay: Option<ReplayInfo>,
}

/// `replay.csv` of a run with `--record-for-replay`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ReplayInfo {
    /// The instance whose inputs it holds.
    pub instance: String,
    /// Its FMU's model identifier (or path).
    pub fmu: String,
    /// The input variables, the file's columns after `time`.
    pub inputs: Vec<String>,
    /// The fmpy command that replays it (in the result directory).
    pub fmpy_command: String,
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

/// Records every communication point as one row of blocks: the watch's
/// block ([`View::read_block`]: each slave's fetched values copied as a
/// block, not value by value) in a buffer made as long as the rows
/// expected (zeroed memory, only touched where written); at the end the
/// recorded variables' columns are picked out of the rows, in the
/// recording's order.
struct Recorder {
    watch: Watch,
    /// The place in a row of each recorded variable ([`Watch::block_places`]).
    places: Vec<usize>,
    names: Vec<String>,
    time: Vec<f64>,
    /// The rows, each [`Watch::block_len`] values.
    rows: Vec<f64>,
    width: usize,
}

impl Recorder {
    /// Room for `rows` rows of `watch`, whose variables are called `names`
    /// (more are made room for as needed).
    fn new(watch: Watch, names: Vec<String>, rows: usize) -> Self {
        let width = watch.block_len();
        Recorder {
            places: watch.block_places(),
            watch,
            time: Vec::with_capacity(rows),
            rows: vec![0.0; rows * width],
            names,
            width,
        }
    }

    /// Room for another eighth of the rows (at least one more).
    #[cold]
    fn grow(&mut self) {
        let rows = self.rows.len() / self.width.max(1);
        let room = rows + (rows / 8).max(1);
        self.rows.resize(room * self.width, 0.0);
    }

    /// The recording: each variable's column picked out of the rows
    /// recorded, in the order of the names.
    fn into_recording(mut self) -> Recording {
        let rows = self.time.len();
        self.time.shrink_to_fit();
        let width = self.width.max(1);
        let recorded = &self.rows[..rows * self.width];
        let columns = self
            .places
            .iter()
            .map(|&p| recorded.chunks_exact(width).map(|row| row[p]).collect())
            .collect();
        Recording {
            names: self.names,
            time: self.time,
            columns,
        }
    }
}

impl Observer for Recorder {
    fn observe(&mut self, t: Ticks, view: &mut View<'_>) -> Result<()> {
        if interrupted() {
            bail!("interrupted");
        }
        let start = self.time.len() * self.width;
        let end = start + self.width;
        if end > self.rows.len() {
            self.grow();
        }
        self.time.push(to_seconds(t));
        view.read_block(&self.watch, &mut self.rows[start..end])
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

/// The directory of the scenario's built-in FMUs, each resolved (and
/// packaged if its binary changed) as [`resolve_fmu`] does with `options`:
/// for runs that should not repackage, e.g. a sweep's workers. Each is
/// resolved with the options as given, so that a directory found for one
/// cannot serve another's archive from an earlier build. `None`: the
/// scenario has no built-in FMU.
pub fn builtin_fmu_dir(scenario: &Scenario, options: &RunOptions) -> Result<Option<PathBuf>> {
    let mut dir = None;
    for i in &scenario.instances {
        if crate::registry::find(&i.fmu).is_some() {
            let path = resolve_fmu(&i.fmu, scenario, options)?;
            dir = dir.or_else(|| path.parent().map(Path::to_path_buf));
        }
    }
    Ok(dir)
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
    for a in &options.overrides {
        scenario.apply_override(a)?;
    }
    if let Some(stop) = options.stop {
        scenario.stop = stop;
        if let Some(w) = scenario.metrics.as_mut().and_then(|m| m.window.as_mut()) {
            // A window that starts after the new stop stays as it is (and
            // is warned about as outside the run).
            if stop > w[0] {
                w[1] = w[1].min(stop);
            }
        }
    }
    if options.fixed_step {
        scenario.event.enabled = false;
    }
    if let Some(c) = options.coupling {
        scenario.coupling = c;
    }
    if let Some(inst) = &options.record_for_replay {
        if !scenario.instances.iter().any(|i| &i.name == inst) {
            bail!("--record-for-replay {inst}: {origin} has no instance '{inst}'");
        }
    }
    let scenario = &scenario;
    scenario.check().with_context(|| origin.clone())?;
    let max_step = options.max_step.unwrap_or(scenario.step);
    check_run_options(scenario, max_step)?;
    let wall = Instant::now();

    // Load each FMU once; keep them alive for the whole run.
    let mut fmus: HashMap<PathBuf, Fmu> = HashMap::new();
    let mut slaves: Vec<Box<dyn Slave>> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut fmu_files = BTreeMap::new();
    let mut fmu_logs = Vec::new();
    for spec in &scenario.instances {
        let path = resolve_fmu(&spec.fmu, scenario, options)
            .with_context(|| format!("{origin}: instance '{}'", spec.name))?;
        fmu_files.insert(spec.name.clone(), path.clone());
        if !fmus.contains_key(&path) {
            let fmu = Fmu::load(&path)?;
            fmus.insert(path.clone(), fmu);
        }
        let fmu = fmus
            .get(&path)
            .ok_or_else(|| anyhow!("internal: FMU {} not loaded", path.display()))?;
        let inst = fmu.instantiate(&spec.name, spec.logging || options.logging)?;
        fmu_logs.push((spec.name.clone(), inst.log_handle()));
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
    let mut record_names = scenario.record.clone();
    // The inputs of the replayed instance, in variable-table order.
    let mut replay_columns: Vec<(String, usize)> = Vec::new();
    if let Some(inst) = &options.record_for_replay {
        let md = fmu_files
            .get(inst)
            .and_then(|path| fmus.get(path))
            .ok_or_else(|| anyhow!("internal: FMU of '{inst}' not loaded"))?
            .model_description();
        for v in md
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            if v.var_type == VarType::String {
                continue;
            }
            let full = format!("{inst}.{}", v.name);
            let column = match record_names.iter().position(|r| *r == full) {
                Some(c) => c,
                None => {
                    record_names.push(full);
                    record_names.len() - 1
                }
            };
            replay_columns.push((v.name.clone(), column));
        }
    }
    let mut recorded = Vec::new();
    for r in &record_names {
        recorded.push(lookup(&slaves, r, "record")?);
    }
    let (resolved, models) = resolve_parameters(scenario, &fmu_files, &fmus)?;
    let mut warnings = combination_warnings(scenario, &resolved, &models);
    warnings.extend(metrics_warnings(scenario));
    for w in &warnings {
        eprintln!("warning: {w}");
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
    let mut fmu_warnings = FmuWarnings::new(fmu_logs);
    fmu_warnings.collect(&mut warnings);

    let watch = master.watch_vars(&recorded)?;
    // Room for every row: one per step of the grid, plus an eighth for the
    // points event location adds (a few per drive period), so that the
    // columns are not copied as they grow.
    let grid_rows = ((scenario.stop - scenario.start) / max_step) as usize + 2;
    let rows = grid_rows + grid_rows / 8;
    let mut recorder = Recorder::new(watch, record_names.clone(), rows);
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
    // Called every PROGRESS_EVERY-th step: the clock is read and the bar
    // moved only then.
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
    fmu_warnings.collect(&mut warnings);
    master
        .terminate()
        .with_context(|| format!("{origin}: terminate"))?;
    drop(master);
    drop(fmus);

    let rec = recorder.into_recording();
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
        fmu_files,
        overrides: options.overrides.clone(),
        parameters: resolved,
        warnings,
        replay: None,
    };
    let replay = options.record_for_replay.as_ref().map(|inst| {
        let (fmu, names) = &models[inst];
        let set: Vec<(String, serde_json::Value)> = scenario
            .instances
            .iter()
            .filter(|i| &i.name == inst)
            .flat_map(|i| i.parameters.keys())
            .filter(|k| names.contains(k))
            .filter_map(|k| Some((k.clone(), summary.parameters.get(inst)?.get(k)?.clone())))
            .collect();
        summary.replay = Some(ReplayInfo {
            instance: inst.clone(),
            fmu: scenario
                .instances
                .iter()
                .find(|i| &i.name == inst)
                .map(|i| i.fmu.clone())
                .unwrap_or_else(|| fmu.clone()),
            inputs: replay_columns.iter().map(|(n, _)| n.clone()).collect(),
            fmpy_command: replay_command(
                &summary
                    .fmu_files
                    .get(inst)
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| format!("{fmu}.fmu")),
                &set,
                scenario,
                max_step,
            ),
        });
        output::Replay {
            columns: replay_columns.clone(),
        }
    });
    if let Some(parent) = &options.out_dir {
        let dir = output::write_results(parent, &mut summary, &rec, replay.as_ref())?;
        summary.out_dir = Some(dir);
    }
    Ok((summary, rec))
}

fn master_time_hint(rec: &Recorder) -> Ticks {
    rec.time.last().map(|t| to_ticks(*t)).unwrap_or(0)
}

/// Refuses, before anything is loaded, options that cannot give a
/// meaningful run: a step that is not positive or is longer than the run,
/// or results that would fill gigabytes.
pub fn check_run_options(scenario: &Scenario, max_step: f64) -> Result<()> {
    if !(max_step.is_finite() && max_step > 0.0) {
        bail!("step must be a positive number of seconds, not {max_step}");
    }
    if max_step < 1e-9 {
        bail!("step {max_step} s is below the master's time resolution (1 ns)");
    }
    let span = scenario.stop - scenario.start;
    if max_step > span {
        bail!(
            "step {max_step} s is longer than the run ({} → {} s, {span} s): give a shorter --step or a later --stop",
            scenario.start,
            scenario.stop
        );
    }
    // One row per step, about 20 bytes per recorded value (event location
    // adds a few rows per drive period, not counted).
    let bytes = span / max_step * 20.0 * (scenario.record.len() + 1) as f64;
    if bytes > MAX_RESULT_BYTES {
        bail!(
            "results.csv would be about {:.1} GB ({:.3e} steps of {} recorded variables): give a longer --step or record fewer variables",
            bytes / 1e9,
            span / max_step,
            scenario.record.len()
        );
    }
    Ok(())
}

/// The largest `results.csv` [`check_run_options`] lets a run write [bytes].
const MAX_RESULT_BYTES: f64 = 2e9;

/// Resolved parameters: `instance → variable → value`.
pub type Parameters = BTreeMap<String, BTreeMap<String, serde_json::Value>>;

/// Per instance: the model identifier and the names of its parameters
/// (causality parameter).
pub type Models = BTreeMap<String, (String, Vec<String>)>;

/// Every parameter of every instance as the run sets it (the scenario's
/// value, else the FMU's start value), and which model each instance is.
fn resolve_parameters(
    scenario: &Scenario,
    fmu_files: &BTreeMap<String, PathBuf>,
    fmus: &HashMap<PathBuf, Fmu>,
) -> Result<(Parameters, Models)> {
    let mut resolved = BTreeMap::new();
    let mut models = BTreeMap::new();
    for spec in &scenario.instances {
        let md = fmu_files
            .get(&spec.name)
            .and_then(|path| fmus.get(path))
            .ok_or_else(|| anyhow!("internal: FMU of '{}' not loaded", spec.name))?
            .model_description();
        let mut values = BTreeMap::new();
        let mut names = Vec::new();
        for v in md
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            names.push(v.name.clone());
            if let Some(start) = &v.start {
                values.insert(v.name.clone(), start_json(start, v.var_type));
            }
        }
        for (k, tv) in &spec.parameters {
            let value = toml_to_value(tv)?;
            values.insert(k.clone(), value_json(value));
        }
        resolved.insert(spec.name.clone(), values);
        models.insert(
            spec.name.clone(),
            (md.co_simulation.model_identifier.clone(), names),
        );
    }
    Ok((resolved, models))
}

fn value_json(v: crate::master::Value) -> serde_json::Value {
    use crate::master::Value;
    match v {
        Value::Real(x) => serde_json::json!(x),
        Value::Integer(i) => serde_json::json!(i),
        Value::Boolean(b) => serde_json::json!(b),
    }
}

fn start_json(start: &str, ty: VarType) -> serde_json::Value {
    match ty {
        VarType::Real => start
            .parse::<f64>()
            .map(|x| serde_json::json!(x))
            .unwrap_or_else(|_| serde_json::json!(start)),
        VarType::Integer => start
            .parse::<i64>()
            .map(|x| serde_json::json!(x))
            .unwrap_or_else(|_| serde_json::json!(start)),
        VarType::Boolean => serde_json::json!(start == "true" || start == "1"),
        VarType::String => serde_json::json!(start),
    }
}

/// The fmi2Warning messages the FMUs log (the logger prints them as they
/// come), kept once each in the run's summary, at most [`Self::MAX`].
struct FmuWarnings {
    logs: Vec<(String, Arc<Mutex<Vec<crate::fmu::LogRecord>>>)>,
    /// Per instance, how many records were already looked at.
    seen: Vec<usize>,
    passed_on: usize,
}

impl FmuWarnings {
    const MAX: usize = 20;

    fn new(logs: Vec<(String, Arc<Mutex<Vec<crate::fmu::LogRecord>>>)>) -> Self {
        let seen = vec![0; logs.len()];
        FmuWarnings {
            logs,
            seen,
            passed_on: 0,
        }
    }

    fn collect(&mut self, warnings: &mut Vec<String>) {
        for ((name, log), seen) in self.logs.iter().zip(&mut self.seen) {
            let Ok(records) = log.lock() else { continue };
            for r in &records[(*seen).min(records.len())..] {
                if r.status != crate::fmu::Status::Warning || self.passed_on >= Self::MAX {
                    continue;
                }
                let w = format!("{name}: {}", r.message);
                if !warnings.contains(&w) {
                    warnings.push(w);
                    self.passed_on += 1;
                }
            }
            *seen = records.len();
        }
    }
}

/// Known-bad combinations of this workspace's FMUs in a scenario, one
/// sentence each: a MassController mode that does not fit the actuator of
/// the ThrustStand it drives, and mode 4 without the signals it identifies
/// the mass from.
pub fn combination_warnings(
    scenario: &Scenario,
    resolved: &Parameters,
    models: &Models,
) -> Vec<String> {
    let mut out = Vec::new();
    let int = |inst: &str, var: &str| resolved.get(inst)?.get(var)?.as_i64();
    let of_model = |id: &str| -> Vec<&str> {
        models
            .iter()
            .filter(|(_, (m, _))| m == id)
            .map(|(n, _)| n.as_str())
            .collect()
    };
    let connected = |from: &str, to: &str| {
        scenario
            .connections
            .iter()
            .any(|c| c.from == from && c.to == to)
    };
    for ctrl in of_model("MassController") {
        let Some(mode) = int(ctrl, "mode") else {
            continue;
        };
        for stand in of_model("ThrustStand") {
            // Only the stand this controller drives.
            let drives = |var: &str| connected(&format!("{ctrl}.{var}"), &format!("{stand}.{var}"));
            if !drives("drive_current") && !drives("drive_frequency") {
                continue;
            }
            let Some(actuator) = int(stand, "actuator") else {
                continue;
            };
            match (mode, actuator) {
                (1 | 2, 2) => out.push(format!(
                    "{ctrl}.mode = {mode} is tuned for the 1963 power train ({stand}.actuator = 1), but {stand}.actuator = 2 (shaker): the estimate will be off; use mode 3 or 4 with the shaker"
                )),
                (3 | 4, 1) => out.push(format!(
                    "{ctrl}.mode = {mode} is tuned for the electrodynamic shaker ({stand}.actuator = 2), but {stand}.actuator = 1 (1963 power train): the loop is not tuned for its lag and the estimate will be off; use mode 1 or 2, or set {stand}.actuator=2"
                )),
                _ => {}
            }
            if mode == 4 {
                let missing: Vec<&str> = ["z_front", "z_rear", "force"]
                    .into_iter()
                    .filter(|v| !connected(&format!("{stand}.{v}"), &format!("{ctrl}.{v}")))
                    .collect();
                if !missing.is_empty() {
                    out.push(format!(
                        "{ctrl}.mode = 4 identifies the mass from {stand}'s z_front, z_rear and force, but {} not connected: the controller stops with an error after 2 s",
                        missing.join(", ")
                            + if missing.len() == 1 { " is" } else { " are" }
                    ));
                }
                if !connected(
                    &format!("{ctrl}.probe_force"),
                    &format!("{stand}.force_external"),
                ) {
                    out.push(format!(
                        "{ctrl}.mode = 4: its probe tone ({ctrl}.probe_force) is not connected to {stand}.force_external, so the identification has no second tone"
                    ));
                }
            }
        }
    }
    out
}

/// A metrics window that lies outside the run.
fn metrics_warnings(scenario: &Scenario) -> Vec<String> {
    if scenario.metrics.is_none() {
        return Vec::new();
    }
    let (w0, w1) = scenario.metrics_window();
    if w0 >= scenario.stop || w1 <= scenario.start || w1 <= w0 {
        vec![format!(
            "the metrics window {w0} → {w1} s lies outside the run ({} → {} s): no metrics",
            scenario.start, scenario.stop
        )]
    } else {
        Vec::new()
    }
}

/// The fmpy command that replays `replay.csv` through the instance's FMU
/// alone, with the parameters the run set (its inputs come from the file).
fn replay_command(
    fmu_file: &str,
    set: &[(String, serde_json::Value)],
    scenario: &Scenario,
    max_step: f64,
) -> String {
    let mut cmd = format!(
        "fmpy simulate {fmu_file} --input-file replay.csv --start-time {} --stop-time {} --output-interval {max_step}",
        scenario.start, scenario.stop
    );
    if !set.is_empty() {
        cmd.push_str(" --start-values");
        for (k, v) in set {
            cmd.push_str(&format!(" {k} {v}"));
        }
    }
    cmd
}

/// Figures of merit from the recorded series: those of the scenario's
/// `[metrics] kind` (see [`METRIC_DEFINITIONS`]).
pub fn compute_metrics(scenario: &Scenario, rec: &Recording) -> Metrics {
    let (w0, w1) = scenario.metrics_window();
    let mut out = Metrics {
        window: (w0, w1),
        ..Metrics::default()
    };
    let Some(m) = &scenario.metrics else {
        return out;
    };
    out.kind = Some(m.kind);
    for name in metric_names(m.kind) {
        if let Some((_, d)) = METRIC_DEFINITIONS.iter().find(|(n, _)| n == name) {
            out.definitions.insert((*name).to_owned(), (*d).to_owned());
        }
    }
    let in_window: Vec<usize> = (0..rec.time.len())
        .filter(|&k| rec.time[k] >= w0 && rec.time[k] <= w1)
        .collect();
    if in_window.is_empty() {
        out.notes.push(format!(
            "no sample in the window {w0} → {w1} s (the run ends at {} s)",
            rec.time.last().copied().unwrap_or(scenario.start)
        ));
        return out;
    }
    let missing = |name: &str, notes: &mut Vec<String>| {
        notes.push(format!("'{name}' is not recorded"));
    };
    if m.kind == MetricsKind::Sweep {
        match (rec.column(&m.response), rec.column(&m.drive)) {
            (Some(resp), Some(drive)) => {
                if let Some(&k) = in_window
                    .iter()
                    .filter(|&&k| resp[k].is_finite())
                    .max_by(|&&a, &&b| resp[a].abs().total_cmp(&resp[b].abs()))
                {
                    out.peak_response = Some(resp[k].abs());
                    out.peak_response_frequency_hz = Some(drive[k] / (2.0 * std::f64::consts::PI));
                }
            }
            (r, _) => missing(
                if r.is_none() { &m.response } else { &m.drive },
                &mut out.notes,
            ),
        }
        return out;
    }
    match rec.column(&m.locked) {
        Some(locked) => {
            out.lock_time_s = in_window
                .iter()
                .find(|&&k| locked[k] != 0.0)
                .map(|&k| rec.time[k] - w0);
            if out.lock_time_s.is_none() {
                out.notes.push(format!(
                    "'{}' is never true in the window: no lock time; the mass error is over the whole window",
                    m.locked
                ));
            }
        }
        None => missing(&m.locked, &mut out.notes),
    }
    // Mass error: after lock if a lock signal exists, else over the window.
    let from = out.lock_time_s.map(|t| t + w0).unwrap_or(w0);
    match (rec.column(&m.estimate), rec.column(&m.truth)) {
        (Some(est), Some(truth)) => {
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
        (e, _) => missing(
            if e.is_none() { &m.estimate } else { &m.truth },
            &mut out.notes,
        ),
    }
    let (Some(f), Some(wn)) = (rec.column(&m.frequency), rec.column(&m.natural_frequency)) else {
        let name = if rec.column(&m.frequency).is_none() {
            &m.frequency
        } else {
            &m.natural_frequency
        };
        missing(name, &mut out.notes);
        return out;
    };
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
    if m.kind == MetricsKind::Identification {
        let after: Vec<f64> = e.iter().filter(|p| p.0 >= from).map(|p| p.1).collect();
        if !after.is_empty() {
            let n = after.len() as f64;
            out.drive_offset_rms_pct =
                Some((after.iter().map(|x| x * x).sum::<f64>() / n).sqrt() * 100.0);
            out.drive_offset_max_pct =
                Some(after.iter().fold(0.0f64, |a, x| a.max(x.abs())) * 100.0);
        }
        return out;
    }
    if let Some(last_out) = e.iter().rposition(|(_, x)| x.abs() >= 0.01) {
        if last_out + 1 < e.len() {
            out.settling_time_s = Some(e[last_out + 1].0 - w0);
        } else {
            out.notes.push(
                "|f - fn| / fn is still above 1 % at the window end: no settling time".into(),
            );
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
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::BUILTIN;

    /// A recording of two mock oscillators over 0.1 s in 1 ms steps, with
    /// room for `rows` rows at the start.
    fn record_oscillators(rows: usize) -> Recording {
        use crate::master::{
            Coupling, MasterConfig, Slave, VarRef, DEFAULT_MAX_STEP, TICKS_PER_SECOND,
        };
        use crate::mock::Oscillator;
        let slaves: Vec<Box<dyn Slave>> = vec![
            Box::new(Oscillator::new("a", 3.0, 0.1, 0.3)),
            Box::new(Oscillator::new("b", 5.0, 0.2, 0.0)),
        ];
        let config = MasterConfig {
            start: 0,
            stop: TICKS_PER_SECOND / 10,
            max_step: DEFAULT_MAX_STEP,
            event: None,
            coupling: Coupling::GaussSeidel,
        };
        let mut master = Master::new(slaves, Vec::new(), Vec::new(), config).unwrap();
        master.initialize(&[]).unwrap();
        let real = |vr| VarRef {
            vr,
            ty: VarType::Real,
        };
        // z and v of a, z of b.
        let vars = [(0, real(0)), (0, real(1)), (1, real(0))];
        let watch = master.watch_vars(&vars).unwrap();
        let names = vec!["a.z".into(), "a.v".into(), "b.z".into()];
        let mut recorder = Recorder::new(watch, names, rows);
        master.run(&mut recorder, &mut |_| {}).unwrap();
        recorder.into_recording()
    }

    #[test]
    fn the_recorder_grows_its_columns_without_changing_them() {
        let roomy = record_oscillators(1000);
        let grown = record_oscillators(1);
        assert_eq!(roomy.time.len(), 101);
        assert_eq!(grown.time, roomy.time);
        assert_eq!(grown.columns.len(), 3);
        for (g, r) in grown.columns.iter().zip(&roomy.columns) {
            assert_eq!(g.len(), 101);
            assert!(g.iter().zip(r).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
        // The columns are the variables asked for, not copies of one.
        assert_ne!(roomy.columns[0], roomy.columns[1]);
        assert_ne!(roomy.columns[0], roomy.columns[2]);
        assert_eq!(roomy.column("b.z"), Some(&roomy.columns[2][..]));
    }

    /// A scenario's resolved parameters and models from the registry's
    /// variable tables (what the loaded FMUs report, without loading them).
    fn resolve_from_registry(s: &Scenario) -> (Parameters, Models) {
        let mut resolved = BTreeMap::new();
        let mut models = BTreeMap::new();
        for spec in &s.instances {
            let fmu = crate::registry::find(&spec.fmu).expect("a built-in FMU");
            let mut values = BTreeMap::new();
            let mut names = Vec::new();
            for v in fmu.info.variables {
                if v.causality == fmi2::Causality::Parameter {
                    names.push(v.name.to_owned());
                    values.insert(
                        v.name.to_owned(),
                        match v.start {
                            fmi2::Start::Real(x) => serde_json::json!(x),
                            fmi2::Start::Integer(i) => serde_json::json!(i),
                            fmi2::Start::Boolean(b) => serde_json::json!(b),
                            #[allow(unreachable_patterns)]
                            _ => continue,
                        },
                    );
                }
            }
            for (k, tv) in &spec.parameters {
                values.insert(k.clone(), value_json(toml_to_value(tv).unwrap()));
            }
            resolved.insert(spec.name.clone(), values);
            models.insert(
                spec.name.clone(),
                (fmu.info.model_identifier.to_owned(), names),
            );
        }
        (resolved, models)
    }

    fn warnings_of(s: &Scenario) -> Vec<String> {
        let (r, m) = resolve_from_registry(s);
        combination_warnings(s, &r, &m)
    }

    #[test]
    fn shipped_scenarios_have_no_known_bad_combination() {
        for (name, _) in BUILTIN {
            let s = Scenario::builtin(name).unwrap().unwrap();
            assert_eq!(warnings_of(&s), Vec::<String>::new(), "{name}");
            assert!(metrics_warnings(&s).is_empty(), "{name}");
        }
    }

    #[test]
    fn a_controller_mode_that_does_not_fit_the_actuator_is_warned_about() {
        // The 1963 power train with the shaker's mode 3.
        let mut s = Scenario::builtin("live-firing").unwrap().unwrap();
        s.apply_override("controller.mode=3").unwrap();
        let w = warnings_of(&s);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("controller.mode = 3") && w[0].contains("actuator = 1"),
            "{w:?}"
        );
        // The shaker with the power-train mode 1.
        let mut s = Scenario::builtin("live-firing-mode3").unwrap().unwrap();
        s.apply_override("controller.mode=1").unwrap();
        let w = warnings_of(&s);
        assert!(w.len() == 1 && w[0].contains("actuator = 2"), "{w:?}");
        // Mode 4 without its identification signals and probe connection.
        let mut s = Scenario::builtin("live-firing-mode3").unwrap().unwrap();
        s.apply_override("controller.mode=4").unwrap();
        let w = warnings_of(&s);
        assert!(
            w.iter()
                .any(|w| w.contains("z_front, z_rear, force are not connected"))
                && w.iter().any(|w| w.contains("probe_force")),
            "{w:?}"
        );
    }

    #[test]
    fn the_fmus_default_start_values_are_a_working_pair() {
        // ThrustStand's default actuator and MassController's default mode
        // fit each other: a scenario that sets neither gets no warning.
        let mut s = Scenario::builtin("live-firing-mode3").unwrap().unwrap();
        for i in &mut s.instances {
            i.parameters.remove("actuator");
            i.parameters.remove("mode");
        }
        assert_eq!(warnings_of(&s), Vec::<String>::new());
        let (r, _) = resolve_from_registry(&s);
        assert_eq!(r["stand"]["actuator"], serde_json::json!(2));
        assert_eq!(r["controller"]["mode"], serde_json::json!(3));
    }

    #[test]
    fn options_that_cannot_be_right_are_refused() {
        let s = Scenario::builtin("live-firing").unwrap().unwrap();
        let e = check_run_options(&s, -1.0).unwrap_err().to_string();
        assert!(e.contains("positive"), "{e}");
        let e = check_run_options(&s, 100.0).unwrap_err().to_string();
        assert!(e.contains("longer than the run"), "{e}");
        // 70 s at 1 ns steps: terabytes.
        let e = check_run_options(&s, 1e-9).unwrap_err().to_string();
        assert!(e.contains("GB"), "{e}");
        assert!(check_run_options(&s, 1e-3).is_ok());
    }

    /// Mode 4's metrics: the mass error and the drive's offset from fn
    /// over the samples from the lock on; no settling time or limit cycle.
    #[test]
    fn identification_metrics_describe_the_drive_offset() {
        let s = Scenario::builtin("live-firing-mode4").unwrap().unwrap();
        let (w0, _) = s.metrics_window();
        let wn = 2.0 * std::f64::consts::PI * 20.0;
        let rec = Recording {
            names: [
                "controller.mass",
                "stand.mass",
                "controller.frequency",
                "stand.omega_n",
                "controller.locked",
            ]
            .map(String::from)
            .to_vec(),
            time: vec![w0, w0 + 1.0, w0 + 2.0, w0 + 3.0],
            columns: vec![
                vec![1010.0, 1002.0, 999.0, 1001.0],
                vec![1000.0; 4],
                vec![25.0, 21.0, 19.0, 20.0],
                vec![wn; 4],
                vec![0.0, 1.0, 1.0, 1.0],
            ],
        };
        let m = compute_metrics(&s, &rec);
        assert_eq!(m.kind, Some(MetricsKind::Identification));
        assert_eq!(m.lock_time_s, Some(1.0));
        // From the lock on: errors 0.2, -0.1, 0.1 %; offsets 5, -5, 0 %.
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-9;
        assert!(close(m.mass_error_max_pct, 0.2));
        assert!(close(m.drive_offset_max_pct, 5.0));
        assert!(close(m.drive_offset_rms_pct, (50.0f64 / 3.0).sqrt()));
        assert!(m.settling_time_s.is_none() && m.limit_cycle_frequency_hz.is_none());
        assert!(m.definitions.contains_key("drive_offset_rms_pct"));
        assert!(!m.definitions.contains_key("settling_time_s"));
    }

    #[test]
    fn metrics_follow_the_kind_and_say_why_one_is_missing() {
        let rec = Recording {
            names: vec!["stand.drive_speed".into(), "stand.z_front".into()],
            time: vec![0.0, 1.0, 2.0, 3.0],
            columns: vec![vec![60.0, 62.0, 64.0, 66.0], vec![0.1, -0.5, 0.2, 0.1]],
        };
        let mut s = Scenario::builtin("frequency-sweep-live").unwrap().unwrap();
        let m = compute_metrics(&s, &rec);
        assert_eq!(m.kind, Some(MetricsKind::Sweep));
        assert_eq!(m.peak_response, Some(0.5));
        assert_eq!(
            m.peak_response_frequency_hz,
            Some(62.0 / (2.0 * std::f64::consts::PI))
        );
        assert!(m.mass_error_max_pct.is_none() && m.lock_time_s.is_none());
        assert!(m.definitions.contains_key("peak_response_frequency_hz"));
        assert!(!m.definitions.contains_key("mass_error_max_pct"));
        // No [metrics]: no metrics.
        s.metrics = None;
        let m = compute_metrics(&s, &rec);
        assert!(m.kind.is_none() && m.definitions.is_empty() && m.peak_response.is_none());
        // A closed loop whose signals are not recorded says so.
        let mut s = Scenario::builtin("live-firing").unwrap().unwrap();
        let m = compute_metrics(&s, &rec);
        assert!(
            m.notes
                .iter()
                .any(|n| n.contains("no sample in the window")),
            "{:?}",
            m.notes
        );
        s.metrics.as_mut().unwrap().window = Some([0.0, 3.0]);
        let m = compute_metrics(&s, &rec);
        assert!(
            m.notes
                .iter()
                .any(|n| n.contains("'controller.locked' is not recorded")),
            "{:?}",
            m.notes
        );
    }
}
