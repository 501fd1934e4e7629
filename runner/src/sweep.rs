//! `skytop sweep`: one scenario run many times over a set of parameter
//! values, on all cores; `skytop sweep-merge`: the tables of a sweep's
//! shards joined.
//!
//! A sweep is a scenario, fixed overrides (`set`, as `--set`), swept
//! parameters and a design: `grid` (every combination of each
//! parameter's values) or `latin-hypercube` (`runs` points, seeded: each
//! parameter's range cut into `runs` equal strata, one point in each, the
//! strata paired across parameters by seeded random permutations). Run k
//! of a sweep is the same run in every process (the design is generated
//! whole from the seed before a shard takes its slice), so `--shard I/N`
//! runs the runs [I·R/N, (I+1)·R/N) and the shards of a job array merge
//! into the table one process would have written.
//!
//! Each finished run is written at once as one row of `results.csv` and
//! one line of `results.jsonl` (run index, parameter values, the
//! scenario's summary metrics, the sweep's own metrics, loop time, error),
//! so memory does not grow with the number of runs; rows are in completion
//! order (sweep-merge sorts by run, one shard in memory at a time). The
//! summary (`sweep.json`, printed) and the plots (distribution of the
//! primary metric, the primary metric against each swept parameter, a map
//! over two swept parameters) are made from the written table, keeping
//! only the primary metric and the parameters of each row.
//!
//! A sweep's own metrics reduce a recorded signal (or the difference of
//! two) over a time window: `max_abs`, `rms`, `mean`, `min`, `max`,
//! `final`, or `growth` (max |x| over the window's second half divided by
//! that over its first half: below 1 the signal dies out, above 1 it
//! grows).

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::run::{run_scenario_recorded, Recording, RunOptions, METRIC_DEFINITIONS};
use crate::scenario::{split_var, Scenario};

/// The shipped sweeps (`sweeps/*.toml`).
pub const BUILTIN: &[(&str, &str)] = &[
    ("noise-mode3", include_str!("../../sweeps/noise-mode3.toml")),
    ("noise-mode4", include_str!("../../sweeps/noise-mode4.toml")),
    (
        "k-calibration",
        include_str!("../../sweeps/k-calibration.toml"),
    ),
    (
        "lunar-design-chart",
        include_str!("../../sweeps/lunar-design-chart.toml"),
    ),
];

/// How the points are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Design {
    /// Every combination of the parameters' values.
    #[default]
    Grid,
    /// `runs` stratified random points (seeded).
    LatinHypercube,
}

/// A swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// `instance.variable`, as for `--set`.
    pub name: String,
    /// Explicit values (numbers or booleans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// `[low, high]`; integers if both ends are integers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[toml::Value; 2]>,
    /// Grid points over `range` (ends included); an integer range without
    /// it is every integer in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
    /// If given, the swept value u is a relative deviation and the
    /// parameter is set to base·(1 + u) (e.g. a calibration error).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<f64>,
}

/// How a sweep metric reduces its signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduce {
    MaxAbs,
    Rms,
    Mean,
    Min,
    Max,
    Final,
    Growth,
}

/// A metric of the sweep's own, from the recorded series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    pub name: String,
    /// A recorded `instance.variable` (added to the record if missing).
    pub signal: String,
    /// Subtracted from `signal` sample by sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minus: Option<String>,
    pub reduce: Reduce,
    /// `[t0, t1]` [s]; default the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
}

/// A sweep: what `sweeps/*.toml` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the result directory; default the scenario's name.
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// A built-in scenario name or a scenario file (relative to the sweep file).
    pub scenario: String,
    /// Fixed overrides, `instance.variable=value`, applied before the swept ones.
    #[serde(default)]
    pub set: Vec<String>,
    #[serde(default)]
    pub design: Design,
    /// Latin hypercube: the number of runs.
    #[serde(default)]
    pub runs: Option<usize>,
    /// Latin hypercube: the seed.
    #[serde(default)]
    pub seed: u64,
    #[serde(default, rename = "parameter")]
    pub parameters: Vec<ParameterSpec>,
    #[serde(default, rename = "metric")]
    pub metrics: Vec<MetricSpec>,
    /// The metric summarised and plotted; default the first sweep metric,
    /// else `mass_error_max_pct`.
    #[serde(default)]
    pub primary: Option<String>,
    /// Directory of the sweep file, for a relative scenario path.
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// One value of a swept parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointValue {
    Real(f64),
    Integer(i64),
    Boolean(bool),
}

impl PointValue {
    fn from_toml(v: &toml::Value) -> Result<Self> {
        Ok(match v {
            toml::Value::Float(f) => PointValue::Real(*f),
            toml::Value::Integer(i) => PointValue::Integer(*i),
            toml::Value::Boolean(b) => PointValue::Boolean(*b),
            other => bail!("value {other} is not a number or a boolean"),
        })
    }

    fn as_f64(self) -> f64 {
        match self {
            PointValue::Real(v) => v,
            PointValue::Integer(v) => v as f64,
            PointValue::Boolean(v) => f64::from(u8::from(v)),
        }
    }

    fn to_toml(self) -> toml::Value {
        match self {
            PointValue::Real(v) => toml::Value::Float(v),
            PointValue::Integer(v) => toml::Value::Integer(v),
            PointValue::Boolean(v) => toml::Value::Boolean(v),
        }
    }

    fn to_json(self) -> serde_json::Value {
        match self {
            PointValue::Real(v) => num_json(Some(v)),
            PointValue::Integer(v) => v.into(),
            PointValue::Boolean(v) => v.into(),
        }
    }
}

fn num_json(v: Option<f64>) -> serde_json::Value {
    v.and_then(serde_json::Number::from_f64)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// A parameter's levels: a finite list, or a range to sample.
#[derive(Debug, Clone)]
enum Levels {
    List(Vec<PointValue>),
    Real(f64, f64),
    Integer(i64, i64),
}

impl ParameterSpec {
    fn levels(&self, design: Design) -> Result<Levels> {
        let what = || format!("parameter '{}'", self.name);
        split_var(&self.name).with_context(what)?;
        match (&self.values, &self.range) {
            (Some(v), None) => {
                if v.is_empty() {
                    bail!("{}: no values", what());
                }
                let list = v
                    .iter()
                    .map(PointValue::from_toml)
                    .collect::<Result<Vec<_>>>()
                    .with_context(what)?;
                Ok(Levels::List(list))
            }
            (None, Some([a, b])) => {
                let (a, b) = (
                    PointValue::from_toml(a).with_context(what)?,
                    PointValue::from_toml(b).with_context(what)?,
                );
                let levels = match (a, b) {
                    (PointValue::Integer(a), PointValue::Integer(b)) if a <= b => {
                        Levels::Integer(a, b)
                    }
                    (PointValue::Boolean(_), _) | (_, PointValue::Boolean(_)) => {
                        bail!("{}: a range of booleans; list them in `values`", what())
                    }
                    (a, b) => {
                        let (a, b) = (a.as_f64(), b.as_f64());
                        if !(a.is_finite() && b.is_finite() && a <= b) {
                            bail!("{}: range [{a}, {b}] is not low ≤ high", what());
                        }
                        Levels::Real(a, b)
                    }
                };
                match (design, self.points, &levels) {
                    (Design::Grid, Some(n), _) if n < 2 => {
                        bail!("{}: points must be ≥ 2, not {n}", what())
                    }
                    (Design::Grid, Some(n), Levels::Real(a, b)) => Ok(Levels::List(
                        (0..n)
                            .map(|k| {
                                let (k, m) = (k as f64, (n - 1) as f64);
                                PointValue::Real(((m - k) * a + k * b) / m)
                            })
                            .collect(),
                    )),
                    (Design::Grid, Some(n), Levels::Integer(a, b)) => {
                        let mut v: Vec<i64> = (0..n)
                            .map(|k| {
                                a + ((b - a) as f64 * k as f64 / (n - 1) as f64).round() as i64
                            })
                            .collect();
                        v.dedup();
                        Ok(Levels::List(
                            v.into_iter().map(PointValue::Integer).collect(),
                        ))
                    }
                    (Design::Grid, None, Levels::Real(..)) => {
                        bail!("{}: a real range needs `points` in a grid", what())
                    }
                    (Design::Grid, None, Levels::Integer(a, b)) => {
                        Ok(Levels::List((*a..=*b).map(PointValue::Integer).collect()))
                    }
                    _ => Ok(levels),
                }
            }
            _ => bail!("{}: give exactly one of `values` and `range`", what()),
        }
    }
}

/// splitmix64: a small, well-mixed seeded generator for the design.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in 0..n.
    fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

/// The points of a sweep: run k's parameter values.
#[derive(Debug, Clone)]
pub struct Points {
    kind: PointsKind,
    pub runs: usize,
}

#[derive(Debug, Clone)]
enum PointsKind {
    /// Mixed radix over the lists, the first parameter slowest.
    Grid(Vec<Vec<PointValue>>),
    /// Every run's values, generated whole.
    Table(Vec<Vec<PointValue>>),
}

impl Points {
    pub fn get(&self, k: usize) -> Vec<PointValue> {
        match &self.kind {
            PointsKind::Grid(lists) => {
                let mut rest = k;
                let mut v = vec![PointValue::Integer(0); lists.len()];
                for (i, l) in lists.iter().enumerate().rev() {
                    v[i] = l[rest % l.len()];
                    rest /= l.len();
                }
                v
            }
            PointsKind::Table(rows) => rows[k].clone(),
        }
    }
}

impl SweepSpec {
    /// Parses a sweep file's text.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        let spec: SweepSpec = toml::from_str(text).with_context(|| origin.to_owned())?;
        Ok(spec)
    }

    /// A built-in sweep by name, or a sweep file.
    pub fn resolve(name_or_path: &str) -> Result<Self> {
        if let Some((n, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(text, &format!("built-in sweep '{n}'"));
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading sweep file {}", path.display()))?;
        let mut spec = Self::parse(&text, &format!("sweep file {}", path.display()))?;
        spec.base_dir = path.parent().map(Path::to_path_buf);
        if spec.name.is_empty() {
            spec.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        Ok(spec)
    }

    /// Whether `name_or_path` names a sweep (a built-in sweep, or a TOML
    /// file with a top-level `scenario` key) rather than a scenario.
    pub fn is_sweep(name_or_path: &str) -> bool {
        if BUILTIN.iter().any(|(n, _)| *n == name_or_path) {
            return true;
        }
        std::fs::read_to_string(name_or_path)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .is_some_and(|t| t.get("scenario").is_some_and(toml::Value::is_str))
    }

    /// The scenario with the fixed overrides applied.
    pub fn base_scenario(&self) -> Result<Scenario> {
        let path = match (&self.base_dir, Path::new(&self.scenario)) {
            (Some(dir), p) if p.is_relative() && dir.join(p).is_file() => dir.join(p),
            (_, p) => p.to_path_buf(),
        };
        self.prepare(Scenario::resolve(&path.to_string_lossy())?)
    }

    /// `scenario` with the fixed overrides applied and the metrics'
    /// signals recorded.
    pub fn prepare(&self, mut s: Scenario) -> Result<Scenario> {
        for a in &self.set {
            s.apply_override(a)?;
        }
        for m in &self.metrics {
            for v in std::iter::once(&m.signal).chain(&m.minus) {
                if !s.record.contains(v) {
                    s.record.push(v.clone());
                }
            }
        }
        Ok(s)
    }

    /// The design's points.
    pub fn points(&self) -> Result<Points> {
        if self.parameters.is_empty() {
            bail!("sweep '{}': no swept parameter", self.name);
        }
        let mut names = BTreeSet::new();
        for p in &self.parameters {
            if !names.insert(&p.name) {
                bail!("sweep '{}': parameter '{}' twice", self.name, p.name);
            }
        }
        let levels = self
            .parameters
            .iter()
            .map(|p| p.levels(self.design))
            .collect::<Result<Vec<_>>>()?;
        match self.design {
            Design::Grid => {
                if self.runs.is_some() {
                    bail!("sweep '{}': `runs` is for the latin-hypercube design; a grid has one run per combination", self.name);
                }
                let lists: Vec<Vec<PointValue>> = levels
                    .into_iter()
                    .map(|l| match l {
                        Levels::List(v) => v,
                        _ => Vec::new(),
                    })
                    .collect();
                let runs = lists
                    .iter()
                    .try_fold(1usize, |n, l| n.checked_mul(l.len()))
                    .ok_or_else(|| anyhow!("sweep '{}': too many grid points", self.name))?;
                Ok(Points {
                    kind: PointsKind::Grid(lists),
                    runs,
                })
            }
            Design::LatinHypercube => {
                let runs = self.runs.filter(|&n| n > 0).ok_or_else(|| {
                    anyhow!("sweep '{}': latin-hypercube needs `runs` ≥ 1", self.name)
                })?;
                let mut rng = SplitMix(self.seed);
                let mut rows = vec![Vec::with_capacity(levels.len()); runs];
                for l in &levels {
                    // Fisher–Yates permutation of the strata.
                    let mut perm: Vec<usize> = (0..runs).collect();
                    for i in (1..runs).rev() {
                        perm.swap(i, rng.below(i + 1));
                    }
                    for (row, &stratum) in rows.iter_mut().zip(&perm) {
                        let u = (stratum as f64 + rng.uniform()) / runs as f64;
                        row.push(match l {
                            Levels::Real(a, b) => PointValue::Real(a + (b - a) * u),
                            Levels::Integer(a, b) => {
                                let n = (b - a + 1) as f64;
                                PointValue::Integer((a + (u * n) as i64).min(*b))
                            }
                            Levels::List(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
                        });
                    }
                }
                Ok(Points {
                    kind: PointsKind::Table(rows),
                    runs,
                })
            }
        }
    }

    /// The metric summarised and plotted.
    pub fn primary(&self) -> String {
        self.primary
            .clone()
            .or_else(|| self.metrics.first().map(|m| m.name.clone()))
            .unwrap_or_else(|| "mass_error_max_pct".to_owned())
    }

    /// A fingerprint of what decides the runs (not the name or
    /// description): shards of one sweep have the same.
    pub fn fingerprint(&self) -> String {
        let key = serde_json::json!({
            "scenario": self.scenario, "set": self.set, "design": self.design,
            "runs": self.runs, "seed": self.seed, "parameters": self.parameters,
            "metrics": self.metrics,
        });
        // FNV-1a 64.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in key.to_string().bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

/// `--shard I/N`: slice I (0-based) of N.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("'{s}' is not I/N"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("'{i}' is not an index"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("'{n}' is not a count"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: the index is 0-based and below the count"
            ));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The runs of this shard among `runs`.
    pub fn range(self, runs: usize) -> std::ops::Range<usize> {
        (self.index * runs / self.count)..((self.index + 1) * runs / self.count)
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Parent of the sweep's result directory.
    pub out: PathBuf,
    pub shard: Option<Shard>,
    /// Worker threads; default all cores.
    pub jobs: Option<usize>,
    /// For every run (stop, step, FMU directory, fixed step, coupling).
    pub run: RunOptions,
    /// Show the progress bar.
    pub progress: bool,
    /// No plots (e.g. a benchmark).
    pub no_plots: bool,
}

/// What a sweep (or a merge) produced.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSummary {
    pub name: String,
    pub scenario: String,
    pub fingerprint: String,
    /// Runs of the whole sweep.
    pub total_runs: usize,
    pub shard: Option<Shard>,
    /// Rows in this table.
    pub runs: usize,
    pub failed: usize,
    pub primary: String,
    /// Of the primary metric over the successful runs.
    pub stats: Option<Stats>,
    /// The sweep's wall time (a merge: none) [s].
    pub wall_time_s: Option<f64>,
    pub jobs: Option<usize>,
    pub out_dir: PathBuf,
    pub columns: Vec<String>,
    pub parameters: Vec<String>,
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Order statistics of a metric (percentiles by linear interpolation).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub min: f64,
    pub p2_5: f64,
    pub median: f64,
    pub mean: f64,
    pub p95: f64,
    pub p97_5: f64,
    pub max: f64,
}

impl Stats {
    pub fn of(mut v: Vec<f64>) -> Option<Stats> {
        v.retain(|x| x.is_finite());
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let x = p * (v.len() - 1) as f64;
            let (i, f) = (x.floor() as usize, x - x.floor());
            if i + 1 < v.len() {
                v[i] + f * (v[i + 1] - v[i])
            } else {
                v[i]
            }
        };
        Some(Stats {
            n: v.len(),
            min: v[0],
            p2_5: q(0.025),
            median: q(0.5),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p95: q(0.95),
            p97_5: q(0.975),
            max: v[v.len() - 1],
        })
    }
}

/// The scenario summary metrics' names: those of
/// [`METRIC_DEFINITIONS`] but the window (a pair); a run's summary has the
/// ones of its scenario's kind.
fn scenario_metric_names() -> Vec<String> {
    METRIC_DEFINITIONS
        .iter()
        .map(|(name, _)| (*name).to_owned())
        .filter(|name| name != "window")
        .collect()
}

/// A sweep metric from a recording.
pub fn reduce(m: &MetricSpec, rec: &Recording) -> Result<Option<f64>> {
    let col = |n: &str| {
        rec.column(n)
            .ok_or_else(|| anyhow!("metric '{}': '{n}' is not recorded", m.name))
    };
    let a = col(&m.signal)?;
    let b = m.minus.as_deref().map(col).transpose()?;
    let (w0, w1) = m
        .window
        .map(|[a, b]| (a, b))
        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let xs: Vec<(f64, f64)> = rec
        .time
        .iter()
        .enumerate()
        .filter(|(_, t)| **t >= w0 && **t <= w1)
        .map(|(k, t)| (*t, a[k] - b.map_or(0.0, |b| b[k])))
        .collect();
    if xs.is_empty() {
        return Ok(None);
    }
    let n = xs.len() as f64;
    let maxabs = |s: &[(f64, f64)]| s.iter().fold(0.0f64, |m, x| m.max(x.1.abs()));
    Ok(Some(match m.reduce {
        Reduce::MaxAbs => maxabs(&xs),
        Reduce::Rms => (xs.iter().map(|x| x.1 * x.1).sum::<f64>() / n).sqrt(),
        Reduce::Mean => xs.iter().map(|x| x.1).sum::<f64>() / n,
        Reduce::Min => xs.iter().fold(f64::INFINITY, |m, x| m.min(x.1)),
        Reduce::Max => xs.iter().fold(f64::NEG_INFINITY, |m, x| m.max(x.1)),
        Reduce::Final => xs[xs.len() - 1].1,
        Reduce::Growth => {
            let mid = 0.5 * (xs[0].0 + xs[xs.len() - 1].0);
            let split = xs.partition_point(|x| x.0 < mid);
            let (first, second) = xs.split_at(split);
            let f = maxabs(first);
            if first.is_empty() || second.is_empty() || f == 0.0 {
                return Ok(None);
            }
            maxabs(second) / f
        }
    }))
}

/// The table's columns.
struct Columns {
    /// Per swept parameter: its column(s).
    parameters: Vec<String>,
    scenario_metrics: Vec<String>,
    sweep_metrics: Vec<String>,
}

impl Columns {
    fn new(spec: &SweepSpec) -> Self {
        let mut parameters = Vec::new();
        for p in &spec.parameters {
            parameters.push(p.name.clone());
            if p.base.is_some() {
                parameters.push(format!("{}.deviation", p.name));
            }
        }
        Columns {
            parameters,
            scenario_metrics: scenario_metric_names(),
            sweep_metrics: spec.metrics.iter().map(|m| m.name.clone()).collect(),
        }
    }

    fn all(&self) -> Vec<String> {
        let mut v = vec!["run".to_owned()];
        v.extend(self.parameters.iter().cloned());
        v.extend(self.scenario_metrics.iter().cloned());
        v.extend(self.sweep_metrics.iter().cloned());
        v.push("loop_time_s".to_owned());
        v.push("error".to_owned());
        v
    }
}

/// One run's row: (column, value) in column order.
fn run_one(
    spec: &SweepSpec,
    base: &Scenario,
    values: &[PointValue],
    options: &RunOptions,
    columns: &Columns,
    k: usize,
) -> Vec<(String, serde_json::Value)> {
    let mut row: Vec<(String, serde_json::Value)> = vec![("run".into(), k.into())];
    let mut s = base.clone();
    let mut err: Option<String> = None;
    for (p, &u) in spec.parameters.iter().zip(values) {
        let applied = match p.base {
            Some(b) => PointValue::Real(b * (1.0 + u.as_f64())),
            None => u,
        };
        row.push((p.name.clone(), applied.to_json()));
        if p.base.is_some() {
            row.push((format!("{}.deviation", p.name), u.to_json()));
        }
        let set = split_var(&p.name).and_then(|(inst, var)| {
            s.instances
                .iter_mut()
                .find(|i| i.name == inst)
                .map(|i| {
                    i.parameters.insert(var.to_owned(), applied.to_toml());
                })
                .ok_or_else(|| anyhow!("parameter '{}': no instance '{inst}'", p.name))
        });
        if let Err(e) = set {
            err.get_or_insert(format!("{e:#}"));
        }
    }
    let result = match err {
        Some(e) => Err(anyhow!(e)),
        None => run_scenario_recorded(&s, options),
    };
    let (scenario_metrics, sweep_metrics, loop_time, error) = match result {
        Ok((summary, rec)) => {
            let m = serde_json::to_value(&summary.metrics).unwrap_or_default();
            let sm: Vec<serde_json::Value> = columns
                .scenario_metrics
                .iter()
                .map(|c| num_json(m.get(c).and_then(serde_json::Value::as_f64)))
                .collect();
            let mut error = None;
            let wm: Vec<serde_json::Value> = spec
                .metrics
                .iter()
                .map(|mspec| match reduce(mspec, &rec) {
                    Ok(v) => num_json(v),
                    Err(e) => {
                        error.get_or_insert(format!("{e:#}"));
                        serde_json::Value::Null
                    }
                })
                .collect();
            let lt = serde_json::to_value(&summary)
                .ok()
                .and_then(|v| v.get("loop_time_s").and_then(serde_json::Value::as_f64));
            (sm, wm, num_json(lt), error)
        }
        Err(e) => (
            vec![serde_json::Value::Null; columns.scenario_metrics.len()],
            vec![serde_json::Value::Null; columns.sweep_metrics.len()],
            serde_json::Value::Null,
            Some(format!("{e:#}")),
        ),
    };
    row.extend(
        columns
            .scenario_metrics
            .iter()
            .cloned()
            .zip(scenario_metrics),
    );
    row.extend(columns.sweep_metrics.iter().cloned().zip(sweep_metrics));
    row.push(("loop_time_s".into(), loop_time));
    row.push((
        "error".into(),
        error.map(serde_json::Value::String).unwrap_or_default(),
    ));
    row
}

/// A JSON cell as CSV text (null: empty).
fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The result files of one table.
struct Table {
    csv: csv::Writer<BufWriter<std::fs::File>>,
    jsonl: BufWriter<std::fs::File>,
    failed: usize,
}

impl Table {
    fn create(dir: &Path, columns: &[String]) -> Result<Self> {
        let csv_path = dir.join("results.csv");
        let mut csv = csv::Writer::from_writer(BufWriter::new(
            std::fs::File::create(&csv_path)
                .with_context(|| format!("creating {}", csv_path.display()))?,
        ));
        csv.write_record(columns)?;
        csv.flush()?;
        let jsonl_path = dir.join("results.jsonl");
        let jsonl = BufWriter::new(
            std::fs::File::create(&jsonl_path)
                .with_context(|| format!("creating {}", jsonl_path.display()))?,
        );
        Ok(Table {
            csv,
            jsonl,
            failed: 0,
        })
    }

    /// Writes one row to both files and flushes them.
    fn write(&mut self, row: &[(String, serde_json::Value)]) -> Result<()> {
        self.csv.write_record(row.iter().map(|(_, v)| cell(v)))?;
        self.csv.flush()?;
        let obj: serde_json::Map<String, serde_json::Value> = row.iter().cloned().collect();
        serde_json::to_writer(&mut self.jsonl, &obj)?;
        self.jsonl.write_all(b"\n")?;
        self.jsonl.flush()?;
        if row
            .iter()
            .any(|(k, v)| k == "error" && !v.is_null() && v.as_str() != Some(""))
        {
            self.failed += 1;
        }
        Ok(())
    }
}

/// The result directory of a sweep (or shard) under `out`.
fn result_dir(out: &Path, name: &str, shard: Option<Shard>) -> PathBuf {
    let dir = out.join(format!("sweep-{name}"));
    match shard {
        Some(s) => dir.join(format!("shard-{}-of-{}", s.index, s.count)),
        None => dir,
    }
}

/// Runs the sweep (or its shard): writes the table, `sweep.json` and the
/// plots into `<out>/sweep-<name>[/shard-I-of-N]/`.
pub fn sweep(spec: &SweepSpec, options: &SweepOptions) -> Result<SweepSummary> {
    let base = spec.base_scenario()?;
    sweep_scenario(spec, base, options)
}

/// [`sweep`] over an already resolved scenario (`spec.scenario` names it;
/// its `set` and the metrics' signals are applied to it here).
pub fn sweep_scenario(
    spec: &SweepSpec,
    scenario: Scenario,
    options: &SweepOptions,
) -> Result<SweepSummary> {
    let wall = std::time::Instant::now();
    let mut spec = spec.clone();
    if spec.name.is_empty() {
        spec.name = spec.scenario.clone();
    }
    let base = spec.prepare(scenario)?;
    if spec.name.contains('/') || spec.name.contains('\\') {
        spec.name = base.name.clone();
    }
    let points = spec.points()?;
    for m in &spec.metrics {
        if m.name.is_empty() {
            bail!("sweep '{}': a metric without a name", spec.name);
        }
    }
    let columns = Columns::new(&spec);
    let all = columns.all();
    let primary = spec.primary();
    if !all.contains(&primary) {
        bail!(
            "sweep '{}': primary metric '{primary}' is not a column ({})",
            spec.name,
            all.join(", ")
        );
    }
    // Every run must find the FMUs packaged: package once, before the workers.
    let mut run_options = options.run.clone();
    run_options.out_dir = None;
    run_options.progress = false;
    if run_options.fmu_dir.is_none() {
        run_options.fmu_dir = crate::run::builtin_fmu_dir(&base, &options.run)?;
    }
    let range = options
        .shard
        .map_or(0..points.runs, |s| s.range(points.runs));
    let dir = result_dir(&options.out, &spec.name, options.shard);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let table = Mutex::new(Table::create(&dir, &all)?);
    let jobs = options
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("starting the worker threads")?;
    let bar = if options.progress {
        indicatif::ProgressBar::new(range.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} runs ({elapsed} / {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_message(format!("sweep {}", spec.name));
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    pool.install(|| {
        range.clone().into_par_iter().for_each(|k| {
            let row = run_one(&spec, &base, &points.get(k), &run_options, &columns, k);
            let r = table
                .lock()
                .map_err(|_| anyhow!("results table poisoned"))
                .and_then(|mut t| t.write(&row));
            if let Err(e) = r {
                if let Ok(mut w) = write_error.lock() {
                    w.get_or_insert(e);
                }
            }
            bar.inc(1);
        });
    });
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner().ok().flatten() {
        return Err(e.context(format!("writing the results into {}", dir.display())));
    }
    let failed = table
        .into_inner()
        .map_err(|_| anyhow!("results table poisoned"))?
        .failed;
    let mut summary = SweepSummary {
        name: spec.name.clone(),
        scenario: base.name.clone(),
        fingerprint: spec.fingerprint(),
        total_runs: points.runs,
        shard: options.shard,
        runs: range.len(),
        failed,
        primary,
        stats: None,
        wall_time_s: Some(wall.elapsed().as_secs_f64()),
        jobs: Some(jobs),
        out_dir: dir.clone(),
        columns: all,
        parameters: columns.parameters.clone(),
        warnings: Vec::new(),
    };
    finish(&mut summary, !options.no_plots)?;
    Ok(summary)
}

type Row = serde_json::Map<String, serde_json::Value>;

/// Calls `f` on each row of a written table (JSON lines), one at a time.
fn for_each_row(path: &Path, mut f: impl FnMut(Row) -> Result<()>) -> Result<()> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line = line.with_context(|| format!("reading {}", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        let v: Row =
            serde_json::from_str(&line).with_context(|| format!("{}:{}", path.display(), i + 1))?;
        f(v)?;
    }
    Ok(())
}

/// A written table's rows.
fn read_rows(path: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for_each_row(path, |r| {
        rows.push(r);
        Ok(())
    })?;
    Ok(rows)
}

/// Statistics, `sweep.json` and the plots from the written table.
fn finish(summary: &mut SweepSummary, plots: bool) -> Result<()> {
    // Only the primary metric and the parameters of each row are kept
    // (8 bytes each), read line by line.
    struct Compact {
        primary: Option<f64>,
        parameters: Vec<Option<f64>>,
    }
    let primary = summary.primary.clone();
    let get = |r: &Row, c: &str| r.get(c).and_then(serde_json::Value::as_f64);
    let mut rows = Vec::new();
    for_each_row(&summary.out_dir.join("results.jsonl"), |r| {
        let ok = r
            .get("error")
            .and_then(|e| e.as_str())
            .unwrap_or("")
            .is_empty();
        rows.push(Compact {
            primary: if ok { get(&r, &primary) } else { None },
            parameters: summary.parameters.iter().map(|p| get(&r, p)).collect(),
        });
        Ok(())
    })?;
    summary.stats = Stats::of(rows.iter().filter_map(|r| r.primary).collect());
    if plots {
        let values: Vec<f64> = rows.iter().filter_map(|r| r.primary).collect();
        let png = summary.out_dir.join(format!("{primary}-distribution.png"));
        if let Err(e) = draw_histogram(&png, &primary, &values) {
            summary
                .warnings
                .push(format!("plot {}: {e}", png.display()));
        }
        for (k, p) in summary.parameters.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|r| Some((r.parameters[k]?, r.primary?)))
                .collect();
            let png = summary.out_dir.join(format!("{primary}-vs-{p}.png"));
            if let Err(e) = draw_scatter(&png, p, &primary, &pts) {
                summary
                    .warnings
                    .push(format!("plot {}: {e}", png.display()));
            }
        }
    }
    if plots && summary.parameters.len() == 2 {
        let (px, py) = (&summary.parameters[0], &summary.parameters[1]);
        let pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                Some((
                    r.parameters[0]?,
                    r.parameters[1]?,
                    r.primary.unwrap_or(f64::NAN),
                ))
            })
            .collect();
        let png = summary.out_dir.join(format!("{primary}-map.png"));
        if let Err(e) = draw_map(&png, px, py, &primary, &pts) {
            summary
                .warnings
                .push(format!("plot {}: {e}", png.display()));
        }
    }
    let path = summary.out_dir.join("sweep.json");
    std::fs::write(&path, serde_json::to_vec_pretty(summary)?)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn finite_bounds(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return None;
    }
    let pad = ((hi - lo) * 0.05)
        .max(hi.abs().max(lo.abs()) * 1e-6)
        .max(1e-12);
    Some((lo - pad, hi + pad))
}

/// Values over more than three decades (e.g. unstable runs among stable
/// ones) as log10: (the values, whether they are logs).
fn log_if_wide(values: impl Iterator<Item = f64> + Clone) -> (Vec<f64>, bool) {
    let finite = values.clone().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let log = lo > 0.0 && hi / lo > 1e3;
    (
        values.map(|v| if log { v.log10() } else { v }).collect(),
        log,
    )
}

fn draw_histogram(path: &Path, label: &str, values: &[f64]) -> std::result::Result<(), String> {
    use plotters::prelude::*;
    let (values, log) = log_if_wide(values.iter().copied());
    let values = &values[..];
    let label = if log {
        format!("log10 {label}")
    } else {
        label.to_owned()
    };
    let (lo, hi) = finite_bounds(values.iter().copied()).ok_or("no finite values")?;
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for v in values.iter().filter(|v| v.is_finite()) {
        counts[(((v - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let area = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&area)
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi, 0u32..top + 1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(label.as_str())
        .y_desc("runs")
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x0 = lo + width * i as f64;
            Rectangle::new([(x0, 0), (x0 + width, c)], BLUE.mix(0.6).filled())
        }))
        .map_err(|e| err(&e))?;
    area.present().map_err(|e| err(&e))?;
    Ok(())
}

fn draw_scatter(
    path: &Path,
    xlabel: &str,
    ylabel: &str,
    pts: &[(f64, f64)],
) -> std::result::Result<(), String> {
    use plotters::prelude::*;
    let (ys, log) = log_if_wide(pts.iter().map(|p| p.1));
    let ylabel = if log {
        format!("log10 {ylabel}")
    } else {
        ylabel.to_owned()
    };
    let x = crate::plot::Axis {
        values: pts.iter().map(|p| p.0).collect(),
        label: xlabel.to_owned(),
    };
    let runs = crate::plot::Series {
        label: "runs".into(),
        x: None,
        values: ys,
        color: BLUE,
        dots: Some(3),
    };
    crate::plot::draw(
        BitMapBackend::new(path, (1000, 600)).into_drawing_area(),
        "",
        &x,
        &ylabel,
        &[runs],
    )
}

/// Two swept parameters: the primary metric as a coloured map over them
/// (blue lowest, red highest, grey failed or not finite; log10 over more
/// than three decades), one cell per distinct pair of values.
fn draw_map(
    path: &Path,
    xlabel: &str,
    ylabel: &str,
    label: &str,
    pts: &[(f64, f64, f64)],
) -> std::result::Result<(), String> {
    use plotters::prelude::*;
    let distinct = |mut v: Vec<f64>| {
        v.retain(|x| x.is_finite());
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let xs = distinct(pts.iter().map(|p| p.0).collect());
    let ys = distinct(pts.iter().map(|p| p.1).collect());
    if xs.is_empty() || ys.is_empty() {
        return Err("no finite parameter values".into());
    }
    let (vs, log) = log_if_wide(pts.iter().map(|p| p.2));
    let (lo, hi) = vs
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let index = |v: &[f64], x: f64| v.iter().position(|&y| y == x);
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let area = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let caption = format!(
        "{}{label}: blue {lo:.4} ... red {hi:.4}, grey failed",
        if log { "log10 " } else { "" }
    );
    let mut chart = ChartBuilder::on(&area)
        .caption(caption, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..xs.len() as f64, 0.0..ys.len() as f64)
        .map_err(|e| err(&e))?;
    let (xs_c, ys_c) = (xs.clone(), ys.clone());
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_labels(xs.len() + 1)
        .y_labels(ys.len() + 1)
        .x_label_formatter(&move |v| {
            xs_c.get(v.floor() as usize)
                .map(|x| format!("{x:.3}"))
                .unwrap_or_default()
        })
        .y_label_formatter(&move |v| {
            ys_c.get(v.floor() as usize)
                .map(|y| format!("{y:.3}"))
                .unwrap_or_default()
        })
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(pts.iter().zip(&vs).filter_map(|(p, &v)| {
            let (i, j) = (index(&xs, p.0)?, index(&ys, p.1)?);
            let color = if v.is_finite() {
                let u = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                HSLColor(0.66 * (1.0 - u), 0.9, 0.5).filled()
            } else {
                RGBColor(160, 160, 160).filled()
            };
            let (x, y) = (i as f64, j as f64);
            Some(Rectangle::new([(x, y), (x + 1.0, y + 1.0)], color))
        }))
        .map_err(|e| err(&e))?;
    area.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Joins the tables of a sweep's shard directories into `out`: checks
/// they are shards of one sweep (same fingerprint and count, no shard
/// twice), sorts the rows by run and writes `results.csv`,
/// `results.jsonl`, `sweep.json` and the plots. Missing shards are an
/// error unless `partial`.
pub fn merge(shards: &[PathBuf], out: &Path, partial: bool) -> Result<SweepSummary> {
    if shards.is_empty() {
        bail!("sweep-merge: no shard directories");
    }
    // The manifests first (small), then one shard's rows at a time in
    // shard order: the shards are contiguous slices of the runs, so the
    // merged table is sorted with one shard in memory.
    let mut first: Option<SweepSummary> = None;
    let mut parts: Vec<(Shard, &PathBuf, usize)> = Vec::new();
    for d in shards {
        let path = d.join("sweep.json");
        let s: SweepSummary = serde_json::from_slice(
            &std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?,
        )
        .with_context(|| format!("{}", path.display()))?;
        let shard = s.shard.unwrap_or(Shard { index: 0, count: 1 });
        if let Some(f) = &first {
            let fc = f.shard.map_or(1, |x| x.count);
            if s.fingerprint != f.fingerprint || shard.count != fc || s.columns != f.columns {
                bail!(
                    "sweep-merge: {} is not a shard of the same sweep as {} (fingerprint {} vs {}, {} vs {fc} shards)",
                    d.display(),
                    f.out_dir.display(),
                    s.fingerprint,
                    f.fingerprint,
                    shard.count
                );
            }
        }
        if parts.iter().any(|(p, _, _)| p.index == shard.index) {
            bail!(
                "sweep-merge: shard {}/{} given twice",
                shard.index,
                shard.count
            );
        }
        parts.push((shard, d, s.runs));
        first.get_or_insert(s);
    }
    let mut summary = first.ok_or_else(|| anyhow!("sweep-merge: nothing to merge"))?;
    let count = summary.shard.map_or(1, |s| s.count);
    let missing: Vec<usize> = (0..count)
        .filter(|i| !parts.iter().any(|(p, _, _)| p.index == *i))
        .collect();
    if !missing.is_empty() && !partial {
        bail!(
            "sweep-merge: shards {missing:?} of {count} missing (--partial merges what is there)"
        );
    }
    parts.sort_by_key(|(p, _, _)| p.index);
    let run_of = |r: &Row| {
        r.get("run")
            .and_then(serde_json::Value::as_u64)
            .unwrap_or(u64::MAX)
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut table = Table::create(out, &summary.columns)?;
    let mut written = 0;
    for (shard, d, runs) in &parts {
        let mut rows = read_rows(&d.join("results.jsonl"))?;
        if rows.len() != *runs {
            bail!(
                "sweep-merge: {} has {} rows, its sweep.json says {runs} (an unfinished shard?)",
                d.display(),
                rows.len(),
            );
        }
        rows.sort_by_key(run_of);
        let range = shard.range(summary.total_runs);
        let expected: Vec<u64> = range.map(|k| k as u64).collect();
        if rows.iter().map(run_of).collect::<Vec<_>>() != expected {
            bail!(
                "sweep-merge: {} does not hold exactly the runs of shard {}/{}",
                d.display(),
                shard.index,
                shard.count
            );
        }
        for r in &rows {
            let row: Vec<(String, serde_json::Value)> = summary
                .columns
                .iter()
                .map(|c| (c.clone(), r.get(c).cloned().unwrap_or_default()))
                .collect();
            table.write(&row)?;
        }
        written += rows.len();
    }
    summary.runs = written;
    summary.failed = table.failed;
    summary.shard = None;
    summary.wall_time_s = None;
    summary.jobs = None;
    summary.out_dir = out.to_path_buf();
    summary.warnings = missing
        .iter()
        .map(|i| format!("shard {i}/{count} missing"))
        .collect();
    finish(&mut summary, true)?;
    Ok(summary)
}

/// The printed summary of a sweep.
pub fn summary_text(s: &SweepSummary) -> String {
    let mut out = String::new();
    let shard = s
        .shard
        .map(|x| format!(" (shard {}/{})", x.index, x.count))
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "sweep {}{shard}: scenario {}, {} of {} runs, {} failed",
        s.name, s.scenario, s.runs, s.total_runs, s.failed
    );
    if let (Some(w), Some(j)) = (s.wall_time_s, s.jobs) {
        let _ = writeln!(out, "wall time {w:.2} s on {j} threads");
    }
    match &s.stats {
        Some(st) => {
            let _ = writeln!(
                out,
                "{}: min {:.6}  median {:.6}  mean {:.6}  max {:.6}\n  95 % of runs ≤ {:.6}; central 95 % band [{:.6}, {:.6}] (n = {})",
                s.primary, st.min, st.median, st.mean, st.max, st.p95, st.p2_5, st.p97_5, st.n
            );
        }
        None => {
            let _ = writeln!(out, "{}: no finite value", s.primary);
        }
    }
    for w in &s.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    let _ = writeln!(out, "results in {}", s.out_dir.display());
    out
}

/// Parses a `--param` option: `NAME=LOW:HIGH[:POINTS]` (a range) or
/// `NAME=V1,V2,...` (values).
pub fn parse_param(text: &str) -> Result<ParameterSpec> {
    let (name, rhs) = text.split_once('=').ok_or_else(|| {
        anyhow!("--param '{text}': expected NAME=LOW:HIGH[:POINTS] or NAME=V1,V2,...")
    })?;
    let value = |s: &str| -> Result<toml::Value> {
        let s = s.trim();
        Ok(match s {
            "true" => toml::Value::Boolean(true),
            "false" => toml::Value::Boolean(false),
            _ => match s.parse::<i64>() {
                Ok(i) => toml::Value::Integer(i),
                Err(_) => toml::Value::Float(
                    s.parse::<f64>()
                        .map_err(|_| anyhow!("--param '{text}': '{s}' is not a number"))?,
                ),
            },
        })
    };
    let mut p = ParameterSpec {
        name: name.trim().to_owned(),
        values: None,
        range: None,
        points: None,
        base: None,
    };
    let parts: Vec<&str> = rhs.split(':').collect();
    match parts.as_slice() {
        [one] => p.values = Some(one.split(',').map(value).collect::<Result<_>>()?),
        [a, b] => p.range = Some([value(a)?, value(b)?]),
        [a, b, n] => {
            p.range = Some([value(a)?, value(b)?]);
            p.points = Some(
                n.trim()
                    .parse()
                    .map_err(|_| anyhow!("--param '{text}': '{n}' is not a point count"))?,
            );
        }
        _ => bail!("--param '{text}': expected NAME=LOW:HIGH[:POINTS] or NAME=V1,V2,..."),
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(design: Design, runs: Option<usize>, params: &[&str]) -> SweepSpec {
        SweepSpec {
            name: "t".into(),
            description: String::new(),
            scenario: "live-firing".into(),
            set: Vec::new(),
            design,
            runs,
            seed: 7,
            parameters: params.iter().map(|p| parse_param(p).unwrap()).collect(),
            metrics: Vec::new(),
            primary: None,
            base_dir: None,
        }
    }

    #[test]
    fn a_grid_is_every_combination_first_parameter_slowest() {
        let s = spec(Design::Grid, None, &["a.x=0.0:1.0:3", "b.y=1,2"]);
        let p = s.points().unwrap();
        assert_eq!(p.runs, 6);
        let all: Vec<Vec<f64>> = (0..6)
            .map(|k| p.get(k).iter().map(|v| v.as_f64()).collect())
            .collect();
        assert_eq!(
            all,
            vec![
                vec![0.0, 1.0],
                vec![0.0, 2.0],
                vec![0.5, 1.0],
                vec![0.5, 2.0],
                vec![1.0, 1.0],
                vec![1.0, 2.0]
            ]
        );
        // An integer range without points: every integer.
        let s = spec(Design::Grid, None, &["a.seed=3:7"]);
        assert_eq!(s.points().unwrap().runs, 5);
        // A real range in a grid needs points.
        assert!(spec(Design::Grid, None, &["a.x=0.0:1.5"]).points().is_err());
    }

    /// Latin hypercube: each parameter has exactly one point in each of the
    /// `runs` strata, and the same seed gives the same design.
    #[test]
    fn latin_hypercube_has_one_point_per_stratum_and_is_seeded() {
        let n = 50;
        let s = spec(
            Design::LatinHypercube,
            Some(n),
            &["a.x=0.0:2.0", "b.y=-1.0:1.0"],
        );
        let p = s.points().unwrap();
        for (j, (lo, hi)) in [(0.0, 2.0), (-1.0, 1.0)].into_iter().enumerate() {
            let mut strata: Vec<usize> = (0..n)
                .map(|k| {
                    let v = p.get(k)[j].as_f64();
                    assert!((lo..hi).contains(&v));
                    ((v - lo) / (hi - lo) * n as f64) as usize
                })
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        let again = s.points().unwrap();
        assert!((0..n).all(|k| p.get(k) == again.get(k)));
        let mut other = s.clone();
        other.seed = 8;
        let q = other.points().unwrap();
        assert!((0..n).any(|k| p.get(k) != q.get(k)));
    }

    #[test]
    fn shards_cover_the_runs_once() {
        for runs in [0, 1, 7, 200] {
            for count in 1..=5 {
                let mut covered = Vec::new();
                for index in 0..count {
                    covered.extend(Shard { index, count }.range(runs));
                }
                assert_eq!(covered, (0..runs).collect::<Vec<_>>());
            }
        }
        assert!("2/2".parse::<Shard>().is_err());
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { index: 1, count: 3 }));
    }

    #[test]
    fn reductions_over_a_window() {
        let rec = Recording {
            names: vec!["a.x".into(), "a.y".into()],
            time: (0..=10).map(f64::from).collect(),
            columns: vec![
                (0..=10).map(|k| f64::from(k) * 2.0).collect(),
                (0..=10).map(f64::from).collect(),
            ],
        };
        let m = |reduce, minus: Option<&str>, window| MetricSpec {
            name: "m".into(),
            signal: "a.x".into(),
            minus: minus.map(str::to_owned),
            reduce,
            window,
        };
        let r = |spec| reduce(&spec, &rec).unwrap().unwrap();
        assert_eq!(r(m(Reduce::MaxAbs, Some("a.y"), None)), 10.0);
        assert_eq!(r(m(Reduce::Final, None, Some([0.0, 4.0]))), 8.0);
        assert_eq!(r(m(Reduce::Mean, Some("a.y"), Some([2.0, 4.0]))), 3.0);
        // x − y = t over [0, 10]: max over [5, 10] / max over [0, 5).
        assert_eq!(r(m(Reduce::Growth, Some("a.y"), None)), 10.0 / 4.0);
        assert!(reduce(
            &MetricSpec {
                signal: "a.z".into(),
                ..m(Reduce::Max, None, None)
            },
            &rec
        )
        .is_err());
    }

    #[test]
    fn plots_go_logarithmic_over_three_decades_only() {
        let (v, log) = log_if_wide([1.0, 10.0, 1e4].into_iter());
        assert!(log);
        assert_eq!(v, vec![0.0, 1.0, 4.0]);
        assert!(!log_if_wide([1.0, 999.0].into_iter()).1);
        assert!(!log_if_wide([-1.0, 1e6].into_iter()).1);
    }

    #[test]
    fn percentiles_interpolate() {
        let s = Stats::of((0..=100).map(f64::from).collect()).unwrap();
        assert_eq!((s.min, s.median, s.p95, s.max), (0.0, 50.0, 95.0, 100.0));
        assert_eq!(s.p2_5, 2.5);
        assert!(Stats::of(vec![f64::NAN]).is_none());
    }

    #[test]
    fn the_shipped_sweeps_parse_and_have_points() {
        for (name, text) in BUILTIN {
            let s = SweepSpec::parse(text, name).unwrap();
            let p = s.points().unwrap();
            assert!(p.runs > 1, "{name}");
            s.base_scenario().unwrap();
        }
    }
}
