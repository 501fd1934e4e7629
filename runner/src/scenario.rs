//! Scenarios: TOML files naming the FMUs, instances, parameters,
//! connections, times, event location, recorded variables and timed actions.
//!
//! ```toml
//! name = "step-response-live"
//! description = "Loop closed at 2 s while oscillating off resonance"
//! start = 0.0
//! stop = 8.0
//! step = 1e-3                      # maximum communication step [s]
//!
//! [event]                           # optional: no [event] table, no event location
//! enabled = true                    # the default where the table is given
//! signal = "stand.z_sensor"         # required: a Real output of the first instance
//! tolerance = 1e-9                  # [s], at least one tick (1 ns)
//!
//! [[instance]]
//! name = "stand"
//! fmu = "ThrustStand"               # built-in FMU, or a path relative to this file
//! parameters = { dof = 1, actuator = 1, t_ignition = 1000.0 }
//!
//! [[instance]]
//! name = "controller"
//! fmu = "MassController"
//! parameters = { mode = 1 }
//!
//! [[connection]]
//! from = "stand.z_sensor"
//! to = "controller.z_sensor"
//!
//! [[action]]
//! kind = "set"
//! at = 2.0
//! variable = "controller.enable"
//! value = true
//!
//! [[action]]
//! kind = "ramp"
//! variable = "stand.drive_frequency"
//! from = 0.0
//! to = 60.0
//! start_value = 59.7
//! end_value = 119.4
//!
//! record = ["stand.mass", "controller.mass"]
//!
//! [metrics]                         # optional: no [metrics] table, no metrics
//! kind = "closed-loop"              # required: closed-loop | step | sweep | identification
//! # closed-loop, step and identification (the signal defaults are shown):
//! estimate = "controller.mass"
//! truth = "stand.mass"
//! frequency = "controller.frequency"   # [Hz]
//! natural_frequency = "stand.omega_n"  # [rad/s]
//! phase_error = "controller.phase_error"
//! locked = "controller.locked"
//! window = [2.0, 60.0]              # default: from the loop closure to the stop time
//! # sweep (the defaults are shown):
//! response = "stand.z_front"        # the displacement whose envelope peaks at resonance
//! drive = "stand.drive_speed"       # [rad/s]
//! ```
//!
//! What each metric means and where it is measured from:
//! [`crate::run::METRIC_DEFINITIONS`].
//!
//! Unknown keys are errors naming the key (serde `deny_unknown_fields`);
//! unknown variables are errors naming the instance and the variable.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use serde::Deserialize;

use crate::master::Value;

/// A parsed scenario.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub start: f64,
    pub stop: f64,
    /// Maximum communication step [s].
    #[serde(default = "default_step")]
    pub step: f64,
    #[serde(default)]
    pub event: EventSpec,
    /// Gauss–Seidel (default) or Jacobi (`coupling = "jacobi"`).
    #[serde(default)]
    pub coupling: crate::master::Coupling,
    #[serde(rename = "instance")]
    pub instances: Vec<InstanceSpec>,
    #[serde(default, rename = "connection")]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default, rename = "action")]
    pub actions: Vec<ActionSpec>,
    #[serde(default)]
    pub record: Vec<String>,
    /// `None`: no metrics.
    #[serde(default)]
    pub metrics: Option<MetricsSpec>,
    /// The directory relative FMU paths are resolved against.
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// A scenario written as another one with some parameters changed:
/// `based_on` names a built-in scenario or a file (relative to this one),
/// `set` lists `instance.variable=value` assignments as `skytop run --set`
/// takes them, and `name`/`description` replace the base's.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Variant {
    name: String,
    #[serde(default)]
    description: String,
    based_on: String,
    #[serde(default)]
    set: Vec<String>,
}

/// How many `based_on` links a scenario may follow (a cycle stops here).
const MAX_VARIANT_DEPTH: usize = 8;

impl Variant {
    fn resolve(self, origin: &str, dir: Option<&Path>, depth: usize) -> Result<Scenario> {
        if depth >= MAX_VARIANT_DEPTH {
            bail!(
                "{origin}: based_on '{}': more than {MAX_VARIANT_DEPTH} scenarios deep (a cycle?)",
                self.based_on
            );
        }
        let mut s = match Scenario::builtin_at(&self.based_on, depth + 1) {
            Some(s) => s,
            None => match dir {
                Some(d) => Scenario::from_file_at(&d.join(&self.based_on), depth + 1),
                None => Err(anyhow!("not a built-in scenario")),
            },
        }
        .with_context(|| format!("{origin}: based_on '{}'", self.based_on))?;
        for a in &self.set {
            s.apply_override(a)
                .with_context(|| format!("{origin}: set"))?;
        }
        s.name = self.name;
        s.description = self.description;
        s.check().with_context(|| origin.to_owned())?;
        Ok(s)
    }
}

fn default_step() -> f64 {
    1e-3
}

fn default_true() -> bool {
    true
}

fn default_tolerance() -> f64 {
    1e-9
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    #[serde(default = "default_true")]
    pub enabled: bool,
    /// `instance.variable` of a Real output of the first instance; required
    /// where `enabled`.
    #[serde(default)]
    pub signal: String,
    /// Time tolerance [s].
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

/// A scenario without an `[event]` table locates no events.
impl Default for EventSpec {
    fn default() -> Self {
        EventSpec {
            enabled: false,
            signal: String::new(),
            tolerance: default_tolerance(),
        }
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    pub name: String,
    /// A built-in FMU name (a model identifier of `registry::FMUS`, e.g.
    /// `ThrustStand`) or a path.
    pub fmu: String,
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// Turn on the FMU's debug logging.
    #[serde(default)]
    pub logging: bool,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ActionSpec {
    /// Set `variable` to `value` at time `at`.
    Set(SetAction),
    /// Ramp `variable` linearly from `start_value` at `from` to `end_value` at `to`.
    Ramp(RampAction),
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SetAction {
    pub at: f64,
    pub variable: String,
    pub value: toml::Value,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RampAction {
    pub variable: String,
    pub from: f64,
    pub to: f64,
    pub start_value: f64,
    pub end_value: f64,
}

/// Which metrics a scenario's summary has.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MetricsKind {
    /// A locked loop measuring mass: mass error, lock, settling, limit cycle.
    ClosedLoop,
    /// A loop closed off resonance: the same metrics, the transient being
    /// the point.
    Step,
    /// An open-loop frequency sweep: the drive frequency of the peak response.
    Sweep,
    /// Mass by identification (controller mode 4): mass error, the time the
    /// estimate is valid from, and how far the drive runs from fn, which the
    /// estimate does not need to be zero (no settling or limit cycle).
    Identification,
}

impl MetricsKind {
    pub fn as_str(self) -> &'static str {
        match self {
            MetricsKind::ClosedLoop => "closed-loop",
            MetricsKind::Step => "step",
            MetricsKind::Sweep => "sweep",
            MetricsKind::Identification => "identification",
        }
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    pub kind: MetricsKind,
    #[serde(default = "m_estimate")]
    pub estimate: String,
    #[serde(default = "m_truth")]
    pub truth: String,
    #[serde(default = "m_frequency")]
    pub frequency: String,
    #[serde(default = "m_natural")]
    pub natural_frequency: String,
    #[serde(default = "m_phase")]
    pub phase_error: String,
    #[serde(default = "m_locked")]
    pub locked: String,
    /// [from, to] in seconds; default: from the first `set` of a variable
    /// named `enable` (the loop closure), else the start, to the stop time.
    #[serde(default)]
    pub window: Option<[f64; 2]>,
    /// Sweep: the response whose envelope is searched for its peak.
    #[serde(default = "m_response")]
    pub response: String,
    /// Sweep: the drive speed [rad/s].
    #[serde(default = "m_drive")]
    pub drive: String,
}

fn m_estimate() -> String {
    "controller.mass".into()
}
fn m_truth() -> String {
    "stand.mass".into()
}
fn m_frequency() -> String {
    "controller.frequency".into()
}
fn m_natural() -> String {
    "stand.omega_n".into()
}
fn m_phase() -> String {
    "controller.phase_error".into()
}
fn m_locked() -> String {
    "controller.locked".into()
}
fn m_response() -> String {
    "stand.z_front".into()
}
fn m_drive() -> String {
    "stand.drive_speed".into()
}

/// Splits `instance.variable` (the variable may itself contain dots).
pub fn split_var(s: &str) -> Result<(&str, &str)> {
    s.split_once('.')
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .ok_or_else(|| anyhow!("'{s}' is not of the form instance.variable"))
}

/// A TOML scalar as a master value.
pub fn toml_to_value(v: &toml::Value) -> Result<Value> {
    Ok(match v {
        toml::Value::Boolean(b) => Value::Boolean(*b),
        toml::Value::Integer(i) => Value::Integer(
            i32::try_from(*i)
                .map_err(|_| anyhow!("integer {i} does not fit a 32-bit FMI Integer"))?,
        ),
        toml::Value::Float(f) => Value::Real(*f),
        other => bail!("value {other} is not a number or a boolean"),
    })
}

/// Parses a `--set` value: `true`/`false`, an integer, or a real.
pub fn parse_value(s: &str) -> Result<Value> {
    let s = s.trim();
    match s {
        "true" => return Ok(Value::Boolean(true)),
        "false" => return Ok(Value::Boolean(false)),
        _ => {}
    }
    if let Ok(i) = s.parse::<i32>() {
        return Ok(Value::Integer(i));
    }
    s.parse::<f64>()
        .map(Value::Real)
        .map_err(|_| anyhow!("'{s}' is not a number or a boolean"))
}

/// The built-in scenarios: (name, TOML text).
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "live-firing",
        include_str!("../../scenarios/live-firing.toml"),
    ),
    (
        "live-firing-1dof",
        include_str!("../../scenarios/live-firing-1dof.toml"),
    ),
    (
        "live-firing-mode4",
        include_str!("../../scenarios/live-firing-mode4.toml"),
    ),
    (
        "live-firing-1dof-mode4",
        include_str!("../../scenarios/live-firing-1dof-mode4.toml"),
    ),
    (
        "irregular-burn",
        include_str!("../../scenarios/irregular-burn.toml"),
    ),
    (
        "live-firing-mode3",
        include_str!("../../scenarios/live-firing-mode3.toml"),
    ),
    (
        "live-firing-1dof-mode3",
        include_str!("../../scenarios/live-firing-1dof-mode3.toml"),
    ),
    (
        "step-response-carcass",
        include_str!("../../scenarios/step-response-carcass.toml"),
    ),
    (
        "step-response-carcass-2dof",
        include_str!("../../scenarios/step-response-carcass-2dof.toml"),
    ),
    (
        "step-response-carcass-mode3",
        include_str!("../../scenarios/step-response-carcass-mode3.toml"),
    ),
    (
        "step-response-carcass-2dof-mode3",
        include_str!("../../scenarios/step-response-carcass-2dof-mode3.toml"),
    ),
    (
        "step-response-live",
        include_str!("../../scenarios/step-response-live.toml"),
    ),
    (
        "step-response-live-2dof",
        include_str!("../../scenarios/step-response-live-2dof.toml"),
    ),
    (
        "step-response-live-mode3",
        include_str!("../../scenarios/step-response-live-mode3.toml"),
    ),
    (
        "step-response-live-2dof-mode3",
        include_str!("../../scenarios/step-response-live-2dof-mode3.toml"),
    ),
    (
        "frequency-sweep-carcass",
        include_str!("../../scenarios/frequency-sweep-carcass.toml"),
    ),
    (
        "frequency-sweep-carcass-2dof",
        include_str!("../../scenarios/frequency-sweep-carcass-2dof.toml"),
    ),
    (
        "frequency-sweep-live",
        include_str!("../../scenarios/frequency-sweep-live.toml"),
    ),
    (
        "frequency-sweep-live-2dof",
        include_str!("../../scenarios/frequency-sweep-live-2dof.toml"),
    ),
    ("motor-lag", include_str!("../../scenarios/motor-lag.toml")),
    (
        "motor-lag-carcass",
        include_str!("../../scenarios/motor-lag-carcass.toml"),
    ),
    (
        "jetavator-sine-1",
        include_str!("../../scenarios/jetavator-sine-1.toml"),
    ),
    (
        "jetavator-sine-1-mode3",
        include_str!("../../scenarios/jetavator-sine-1-mode3.toml"),
    ),
    (
        "jetavator-sine-1-1dof",
        include_str!("../../scenarios/jetavator-sine-1-1dof.toml"),
    ),
    (
        "jetavator-sine-1-1dof-mode3",
        include_str!("../../scenarios/jetavator-sine-1-1dof-mode3.toml"),
    ),
    (
        "jetavator-sine-2",
        include_str!("../../scenarios/jetavator-sine-2.toml"),
    ),
    (
        "jetavator-sine-2-mode3",
        include_str!("../../scenarios/jetavator-sine-2-mode3.toml"),
    ),
    (
        "jetavator-sine-2-1dof",
        include_str!("../../scenarios/jetavator-sine-2-1dof.toml"),
    ),
    (
        "jetavator-sine-2-1dof-mode3",
        include_str!("../../scenarios/jetavator-sine-2-1dof-mode3.toml"),
    ),
    (
        "jetavator-sine-10",
        include_str!("../../scenarios/jetavator-sine-10.toml"),
    ),
    (
        "jetavator-sine-10-mode3",
        include_str!("../../scenarios/jetavator-sine-10-mode3.toml"),
    ),
    (
        "jetavator-sine-10-1dof",
        include_str!("../../scenarios/jetavator-sine-10-1dof.toml"),
    ),
    (
        "jetavator-sine-10-1dof-mode3",
        include_str!("../../scenarios/jetavator-sine-10-1dof-mode3.toml"),
    ),
    (
        "jetavator-triangle-2",
        include_str!("../../scenarios/jetavator-triangle-2.toml"),
    ),
    (
        "jetavator-triangle-2-mode3",
        include_str!("../../scenarios/jetavator-triangle-2-mode3.toml"),
    ),
    (
        "jetavator-triangle-2-1dof",
        include_str!("../../scenarios/jetavator-triangle-2-1dof.toml"),
    ),
    (
        "jetavator-triangle-2-1dof-mode3",
        include_str!("../../scenarios/jetavator-triangle-2-1dof-mode3.toml"),
    ),
    (
        "jetavator-square-1",
        include_str!("../../scenarios/jetavator-square-1.toml"),
    ),
    (
        "jetavator-square-1-mode3",
        include_str!("../../scenarios/jetavator-square-1-mode3.toml"),
    ),
    (
        "jetavator-square-1-1dof",
        include_str!("../../scenarios/jetavator-square-1-1dof.toml"),
    ),
    (
        "jetavator-square-1-1dof-mode3",
        include_str!("../../scenarios/jetavator-square-1-1dof-mode3.toml"),
    ),
    (
        "lunar-cable-mode",
        include_str!("../../scenarios/lunar-cable-mode.toml"),
    ),
    (
        "lunar-thrust-impulse",
        include_str!("../../scenarios/lunar-thrust-impulse.toml"),
    ),
    (
        "lunar-translation",
        include_str!("../../scenarios/lunar-translation.toml"),
    ),
    (
        "lunar-cable-angle",
        include_str!("../../scenarios/lunar-cable-angle.toml"),
    ),
    (
        "lunar-refined-drive",
        include_str!("../../scenarios/lunar-refined-drive.toml"),
    ),
    (
        "lunar-translation-iterated",
        include_str!("../../scenarios/lunar-translation-iterated.toml"),
    ),
    (
        "lunar-jets",
        include_str!("../../scenarios/lunar-jets.toml"),
    ),
    (
        "single-loop-servo",
        include_str!("../../scenarios/single-loop-servo.toml"),
    ),
];

/// The default scenario: the operational system (mode 4 on the 2-DOF stand).
pub const DEFAULT: &str = "live-firing-mode4";

impl Scenario {
    /// Parses TOML text; `origin` (a file or `builtin:NAME`) names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        Self::parse_in(text, origin, None, 0)
    }

    /// [`Scenario::parse`] of a file in `dir` (where a `based_on` file is
    /// looked for), `depth` variants deep.
    fn parse_in(text: &str, origin: &str, dir: Option<&Path>, depth: usize) -> Result<Self> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| anyhow!("{origin}: {}", one_line(&e.to_string())))?;
        if table.contains_key("based_on") {
            let v: Variant = table
                .try_into()
                .map_err(|e| anyhow!("{origin}: {}", one_line(&e.to_string())))?;
            return v.resolve(origin, dir, depth);
        }
        // Parsed again from the text rather than from `table`: the text's
        // errors carry the line and column of a typo.
        let s: Scenario =
            toml::from_str(text).map_err(|e| anyhow!("{origin}: {}", one_line(&e.to_string())))?;
        s.check().with_context(|| origin.to_owned())?;
        Ok(s)
    }

    /// Reads a scenario file.
    pub fn from_file(path: &Path) -> Result<Self> {
        Self::from_file_at(path, 0)
    }

    fn from_file_at(path: &Path, depth: usize) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let dir = path.parent();
        let mut s = Self::parse_in(&text, &path.display().to_string(), dir, depth)?;
        if s.base_dir.is_none() {
            s.base_dir = dir.map(Path::to_path_buf);
        }
        Ok(s)
    }

    /// A built-in scenario by name.
    pub fn builtin(name: &str) -> Option<Result<Self>> {
        Self::builtin_at(name, 0)
    }

    fn builtin_at(name: &str, depth: usize) -> Option<Result<Self>> {
        BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| Self::parse_in(text, &format!("builtin scenario '{n}'"), None, depth))
    }

    /// A built-in name, else a file path.
    pub fn resolve(name_or_path: &str) -> Result<Self> {
        if let Some(s) = Self::builtin(name_or_path) {
            return s;
        }
        let p = Path::new(name_or_path);
        if p.exists() {
            return Self::from_file(p);
        }
        bail!("'{name_or_path}' is neither a built-in scenario nor a file (`skytop list` lists the built-in ones)")
    }

    /// Structural checks that do not need the FMUs.
    pub fn check(&self) -> Result<()> {
        if !(self.stop.is_finite() && self.start.is_finite() && self.stop > self.start) {
            bail!("stop ({}) must be after start ({})", self.stop, self.start);
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            bail!("step must be positive, not {}", self.step);
        }
        if self.event.enabled && (self.event.tolerance.is_nan() || self.event.tolerance < 1e-9) {
            bail!(
                "event.tolerance must be at least 1e-9 s (one tick), not {}",
                self.event.tolerance
            );
        }
        if self.instances.is_empty() {
            bail!("no [[instance]]");
        }
        let mut names = std::collections::HashSet::new();
        for i in &self.instances {
            if i.name.is_empty() || i.name.contains('.') {
                bail!(
                    "instance name '{}' must be non-empty and without '.'",
                    i.name
                );
            }
            if !names.insert(i.name.as_str()) {
                bail!("instance '{}' is declared twice", i.name);
            }
        }
        let known = |s: &str, what: &str| -> Result<()> {
            let (inst, _) = split_var(s).with_context(|| what.to_owned())?;
            if !names.contains(inst) {
                bail!("{what}: '{s}' names an unknown instance '{inst}'");
            }
            Ok(())
        };
        for c in &self.connections {
            known(&c.from, "connection.from")?;
            known(&c.to, "connection.to")?;
        }
        for a in &self.actions {
            match a {
                ActionSpec::Set(s) => {
                    known(&s.variable, "action.variable")?;
                    toml_to_value(&s.value)
                        .with_context(|| format!("action on '{}'", s.variable))?;
                }
                ActionSpec::Ramp(r) => {
                    known(&r.variable, "action.variable")?;
                    if r.to.partial_cmp(&r.from) != Some(std::cmp::Ordering::Greater) {
                        bail!(
                            "ramp on '{}': 'to' ({}) must be after 'from' ({})",
                            r.variable,
                            r.to,
                            r.from
                        );
                    }
                }
            }
        }
        for r in &self.record {
            known(r, "record")?;
        }
        for i in &self.instances {
            for (k, v) in &i.parameters {
                toml_to_value(v).with_context(|| format!("parameter {}.{k}", i.name))?;
            }
        }
        if self.event.enabled {
            if self.event.signal.is_empty() {
                bail!("[event]: name the signal whose zero crossings are located (signal = \"instance.variable\"), or set enabled = false");
            }
            known(&self.event.signal, "event.signal")?;
        }
        if let Some(m) = &self.metrics {
            if let Some([a, b]) = m.window {
                if !(a.is_finite() && b.is_finite() && b > a) {
                    bail!("metrics.window [{a}, {b}]: the end must be after the start");
                }
            }
        }
        Ok(())
    }

    /// Applies a `--set inst.var=value` override: a parameter of that
    /// instance (start value, applied before initialization).
    pub fn apply_override(&mut self, assignment: &str) -> Result<()> {
        let (lhs, rhs) = assignment
            .split_once('=')
            .ok_or_else(|| anyhow!("--set '{assignment}': expected instance.variable=value"))?;
        let (inst, var) = split_var(lhs.trim()).with_context(|| format!("--set '{assignment}'"))?;
        let value = parse_value(rhs).with_context(|| format!("--set '{assignment}'"))?;
        let spec = self
            .instances
            .iter_mut()
            .find(|i| i.name == inst)
            .ok_or_else(|| anyhow!("--set '{assignment}': no instance '{inst}'"))?;
        let tv = match value {
            Value::Real(v) => toml::Value::Float(v),
            Value::Integer(v) => toml::Value::Integer(v.into()),
            Value::Boolean(v) => toml::Value::Boolean(v),
        };
        spec.parameters.insert(var.to_owned(), tv);
        Ok(())
    }

    /// The start of the metrics window: explicit, else the first `set` of a
    /// variable named `enable`, else the start time.
    pub fn metrics_window(&self) -> (f64, f64) {
        if let Some([a, b]) = self.metrics.as_ref().and_then(|m| m.window) {
            return (a, b);
        }
        let close = self.actions.iter().find_map(|a| match a {
            ActionSpec::Set(s) if s.variable.ends_with(".enable") => Some(s.at),
            _ => None,
        });
        (close.unwrap_or(self.start), self.stop)
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_builtin_scenarios_parse() {
        for (name, _) in BUILTIN {
            let s = Scenario::builtin(name)
                .expect("listed")
                .unwrap_or_else(|e| panic!("{name}: {e:#}"));
            // The stand's scenarios step it first and record its mass.
            if s.instances[0].fmu == "ThrustStand" {
                assert_eq!(s.instances[0].name, "stand", "{name}");
                assert!(s.record.iter().any(|r| r == "stand.mass"), "{name}");
            }
        }
        assert!(Scenario::builtin(DEFAULT).is_some());
    }

    #[test]
    fn event_location_and_metrics_only_where_a_scenario_asks() {
        let base = r#"
            name = "vdp"
            stop = 1.0
            [[instance]]
            name = "osc"
            fmu = "VanDerPol.fmu"
        "#;
        let s = Scenario::parse(base, "test").unwrap();
        assert!(!s.event.enabled);
        assert!(s.metrics.is_none());
        // An [event] table is on by default and must name its signal.
        let e = format!(
            "{:#}",
            Scenario::parse(&format!("{base}\n[event]\n"), "test").unwrap_err()
        );
        assert!(e.contains("name the signal"), "{e}");
        let with = |extra: &str| Scenario::parse(&format!("{base}\n{extra}\n"), "test");
        let s = with("[event]\nsignal = 'osc.x'").unwrap();
        assert!(s.event.enabled && s.event.signal == "osc.x");
        // [metrics] needs its kind.
        assert!(with("[metrics]").is_err());
        let s = with("[metrics]\nkind = 'sweep'").unwrap();
        assert_eq!(s.metrics.map(|m| m.kind), Some(MetricsKind::Sweep));
    }

    #[test]
    fn an_unknown_scenario_points_to_skytop_list() {
        let e = Scenario::resolve("no-such-scenario")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("skytop list") && !e.contains("live-firing"),
            "{e}"
        );
    }

    #[test]
    fn values() {
        assert_eq!(parse_value("true").ok(), Some(Value::Boolean(true)));
        assert_eq!(parse_value("3").ok(), Some(Value::Integer(3)));
        assert_eq!(parse_value("3.5e6").ok(), Some(Value::Real(3.5e6)));
        assert!(parse_value("fast").is_err());
    }
}
