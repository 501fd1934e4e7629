//! The co-simulation master algorithm.
//!
//! Seams (after libcosim): a [`Slave`] is the raw unit (an FMU instance or a
//! mock); the [`Master`] is the algorithm; [`Observer`]s record; timed
//! [`Action`]s (the manipulators) change inputs and parameters.
//!
//! # The step
//! Gauss–Seidel in declaration order: for each slave, copy the connected
//! outputs of the others into its inputs (their latest values), apply the
//! actions due, and step it. The first slave is the stand.
//!
//! [`Coupling::Jacobi`] instead sets every slave's inputs from the outputs
//! at the start of the step (the Real ones as fetched before any input is
//! set), then steps them all: libcosim's fixed-step
//! algorithm (step every simulator, then transfer every connection). With
//! fixed steps the runner and libcosim give bit-identical results
//! (`tests/libcosim_agreement.rs`): same initialization order, same
//! action timing (an override between two `simulate_until` calls acts on
//! the next step), same time conversion ([`to_seconds`]).
//!
//! # Event location
//! A communication point lands on every zero crossing of one Real output of
//! the first slave (the stand's `z_sensor`: the comparator's sampling
//! instant). Before a stand step its FMU state is saved (into the state
//! saved before the previous step, so its memory is reused); if the output
//! changes sign over the step, the stand is rolled back and the step size is
//! root-found (Illinois regula falsi on the step size, in ticks) until the
//! bracket is no wider than the tolerance; the stand then stands at the right
//! end of the bracket (the first instant with the new sign, so the controller
//! sees the crossing at that communication point), and the other slaves step
//! to the same point. Without `canGetAndSetFMUstate` the master falls back
//! to fixed steps (crossings are counted, not located).
//!
//! # Reads
//! The Real outputs of a slave that the master copies, the event signal
//! and what the observers watch ([`Master::watch_vars`]) are read in one call
//! per slave: the first read after a call that may change them (a set, a
//! step, a restored state) fetches them all, and the reads after it, until
//! the next such call, are served from that fetch. The sources of each
//! group of connections (one source slave, one destination) sit in one run
//! of that fetch when no earlier group reads any of them, and are handed to
//! the destination's set call as they are; otherwise they are gathered.
//! The connections and actions are kept per destination slave, and an
//! action that sets a value once leaves the list when applied.
//!
//! # Time
//! Time is an integer count of ticks, t = n·tick, with [`TICKS_PER_SECOND`]
//! = 10⁹ (1 ns). Step sizes, breakpoints and located crossings are integer
//! tick counts, so nothing accumulates rounding; seconds are computed from
//! ticks at each FMI call. The located crossing is rounded to ticks, which
//! bounds the usable time tolerance from below at 1 ns.
//!
//! # Error contract
//! Any slave error aborts the run with the slave's name and the time.

use std::any::Any;
use std::fmt;

use anyhow::{bail, Context, Result};

use crate::fmu::{StepOutcome, VarType};

/// Ticks per second: one tick is 1 ns.
pub const TICKS_PER_SECOND: i64 = 1_000_000_000;

/// Time as an integer number of ticks.
pub type Ticks = i64;

/// Seconds → ticks, rounded to the nearest tick.
pub fn to_ticks(seconds: f64) -> Ticks {
    (seconds * TICKS_PER_SECOND as f64).round() as Ticks
}

/// Ticks → seconds: the nearest double to t / 10⁹, the same conversion as
/// libcosim's `to_double_time_point` (nanoseconds as a double, divided by
/// 10⁹), so both masters pass the same bits to fmi2DoStep.
pub fn to_seconds(t: Ticks) -> f64 {
    // Below 2⁵³ ns (104 days) the tick count is exact as a double and one
    // division rounds once. (Adding a whole-second part and a fraction
    // rounds twice: off by an ulp at e.g. 1.118 s.)
    const EXACT: Ticks = 1 << f64::MANTISSA_DIGITS;
    if t.abs() < EXACT {
        return t as f64 / TICKS_PER_SECOND as f64;
    }
    to_seconds_split(t)
}

/// [`to_seconds`] beyond 2⁵³ ns: split so that the fraction keeps full
/// precision (out of line: the usual path does not compute the split).
#[cold]
fn to_seconds_split(t: Ticks) -> f64 {
    let whole = t.div_euclid(TICKS_PER_SECOND);
    let frac = t.rem_euclid(TICKS_PER_SECOND);
    whole as f64 + frac as f64 / TICKS_PER_SECOND as f64
}

/// A step from `t` by `h` as fmi2DoStep's arguments: the communication
/// point and the step size, (t + h) − t in seconds, so that the slave's
/// time after the step is the master's.
#[inline]
fn step_seconds(t: Ticks, h: Ticks) -> (f64, f64) {
    let ts = to_seconds(t);
    (ts, to_seconds(t + h) - ts)
}

/// A scalar value exchanged with a slave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    pub fn as_f64(self) -> f64 {
        match self {
            Value::Real(v) => v,
            Value::Integer(v) => v as f64,
            Value::Boolean(v) => v as i32 as f64,
        }
    }

    /// Converts to the given type (Real ← Integer/Boolean, Integer ← Boolean
    /// or an integral Real, Boolean ← Integer/Real by ≠ 0).
    pub fn convert(self, to: VarType) -> Option<Value> {
        Some(match (self, to) {
            (v, VarType::Real) => Value::Real(v.as_f64()),
            (Value::Integer(i), VarType::Integer) => Value::Integer(i),
            (Value::Boolean(b), VarType::Integer) => Value::Integer(b as i32),
            (Value::Real(r), VarType::Integer)
                if r.fract() == 0.0 && r.abs() <= i32::MAX as f64 =>
            {
                Value::Integer(r as i32)
            }
            (Value::Boolean(b), VarType::Boolean) => Value::Boolean(b),
            (Value::Integer(i), VarType::Boolean) => Value::Boolean(i != 0),
            (Value::Real(r), VarType::Boolean) => Value::Boolean(r != 0.0),
            _ => return None,
        })
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
        }
    }
}

/// A variable of one slave: its value reference and type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VarRef {
    pub vr: u32,
    pub ty: VarType,
}

/// What a slave supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// Get/SetFMUstate: needed for rollback.
    pub can_get_set_state: bool,
    pub can_handle_variable_step: bool,
}

/// A saved slave state, opaque to the master (an `FmuState` for an FMU).
pub struct SavedState(pub Box<dyn Any + Send>);

impl fmt::Debug for SavedState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("SavedState")
    }
}

/// One co-simulation unit.
///
/// Call sequence: `setup_experiment` → `enter_initialization_mode` →
/// (`set`/`get`)* → `exit_initialization_mode` → (`set`/`get`/`do_step`/
/// `save_state`/`restore_state`)* → `terminate`. Errors name the slave.
pub trait Slave: Send {
    fn name(&self) -> &str;
    fn capabilities(&self) -> Capabilities;
    /// The variable called `name`; an error names it and the slave.
    fn lookup(&self, name: &str) -> Result<VarRef>;
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()>;
    fn enter_initialization_mode(&mut self) -> Result<()>;
    fn exit_initialization_mode(&mut self) -> Result<()>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome>;
    fn get(&mut self, var: VarRef) -> Result<Value>;
    fn set(&mut self, var: VarRef, value: Value) -> Result<()>;
    /// The values of the variables `vrs`, all of type `ty`, as f64 (Boolean
    /// 0/1): one `get` each unless the slave reads them in one call.
    fn get_f64s(&mut self, ty: VarType, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        for (&vr, o) in vrs.iter().zip(out) {
            *o = self.get(VarRef { vr, ty })?.as_f64();
        }
        Ok(())
    }
    /// Sets the Real variables `vrs`: one `set` each unless the slave
    /// writes them in one call.
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        for (&vr, &v) in vrs.iter().zip(values) {
            self.set(
                VarRef {
                    vr,
                    ty: VarType::Real,
                },
                Value::Real(v),
            )?;
        }
        Ok(())
    }
    fn save_state(&mut self) -> Result<SavedState>;
    /// Saves the current state into `state`, one this slave saved before:
    /// a new [`Slave::save_state`] unless the slave reuses its memory.
    fn save_state_into(&mut self, state: &mut SavedState) -> Result<()> {
        *state = self.save_state()?;
        Ok(())
    }
    fn restore_state(&mut self, state: &SavedState) -> Result<()>;
    fn terminate(&mut self) -> Result<()>;
}

/// `from` output of slave `from.0` → `to` input of slave `to.0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Connection {
    pub from: (usize, VarRef),
    pub to: (usize, VarRef),
}

/// The Real → Real connections from one slave into another, copied with
/// one read and one write.
#[derive(Debug, Clone, PartialEq, Eq)]
struct RealGroup {
    from: usize,
    to: usize,
    from_vrs: Vec<u32>,
    to_vrs: Vec<u32>,
    /// Where `from_vrs` sit in the reads of slave `from`.
    at: Slots,
}

/// Positions in the values of a [`Reads`].
#[derive(Debug, Clone, PartialEq, Eq)]
enum Slots {
    /// `values[start..start + n]`, in order: handed on as they are.
    Run(usize),
    /// Anywhere: gathered.
    Scattered(Vec<usize>),
}

/// Groups the Real → Real connections by (source, destination) slave;
/// returns the groups and the other connections (copied one by one, with
/// type conversion).
fn group_connections(connections: &[Connection]) -> (Vec<RealGroup>, Vec<Connection>) {
    let mut groups: Vec<RealGroup> = Vec::new();
    let mut single = Vec::new();
    for c in connections {
        if c.from.1.ty != VarType::Real || c.to.1.ty != VarType::Real {
            single.push(*c);
            continue;
        }
        let k = match groups
            .iter()
            .position(|g| g.from == c.from.0 && g.to == c.to.0)
        {
            Some(k) => k,
            None => {
                groups.push(RealGroup {
                    from: c.from.0,
                    to: c.to.0,
                    from_vrs: Vec::new(),
                    to_vrs: Vec::new(),
                    at: Slots::Run(0),
                });
                groups.len() - 1
            }
        };
        groups[k].from_vrs.push(c.from.1.vr);
        groups[k].to_vrs.push(c.to.1.vr);
    }
    (groups, single)
}

/// What an action does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ActionKind {
    /// Set the variable to `value` at `at`.
    Set { at: Ticks, value: Value },
    /// From `from` to `to`, set the variable to the linear interpolation
    /// between `v0` and `v1` at every communication point (held at `v1`
    /// from `to` on).
    Ramp {
        from: Ticks,
        to: Ticks,
        v0: f64,
        v1: f64,
    },
}

/// A timed change of one variable of one slave (a manipulator). Actions
/// are applied after the connections are copied, so they override them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    pub slave: usize,
    pub var: VarRef,
    pub kind: ActionKind,
}

impl Action {
    /// The value due at `t`, if any (a Set is due from `at` on; the master
    /// drops it once applied).
    fn due(&self, t: Ticks) -> Option<Value> {
        match self.kind {
            ActionKind::Set { at, value } => (t >= at).then_some(value),
            ActionKind::Ramp { from, to, v0, v1 } => {
                if t < from {
                    None
                } else if t >= to {
                    // Applied once more at `to`, then every point (cheap, keeps it held).
                    Some(Value::Real(v1))
                } else {
                    let s = (t - from) as f64 / (to - from) as f64;
                    Some(Value::Real(v0 + (v1 - v0) * s))
                }
            }
        }
    }

    /// Times the master must land on.
    fn breakpoints(&self) -> Vec<Ticks> {
        match self.kind {
            ActionKind::Set { at, .. } => vec![at],
            ActionKind::Ramp { from, to, .. } => vec![from, to],
        }
    }
}

/// Zero-crossing location settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventLocation {
    /// The Real output of slave 0 whose sign changes are located.
    pub var: VarRef,
    /// Stop when the bracket is at most this wide (≥ 1 tick).
    pub tolerance: Ticks,
}

/// The order in which a communication step exchanges values.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Each slave's inputs are set just before it steps, from the latest
    /// outputs: the controller sees the stand at the end of the step
    /// (the default; what the 1963 loop does).
    #[default]
    GaussSeidel,
    /// All inputs are set from the outputs at the start of the step, then
    /// every slave steps: libcosim's fixed-step algorithm (every simulator
    /// steps, then the values are transferred).
    Jacobi,
}

/// Master settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MasterConfig {
    pub start: Ticks,
    pub stop: Ticks,
    /// Maximum communication step.
    pub max_step: Ticks,
    /// `None`: fixed steps of `max_step`.
    pub event: Option<EventLocation>,
    pub coupling: Coupling,
}

/// Default maximum step: 1 ms.
pub const DEFAULT_MAX_STEP: Ticks = TICKS_PER_SECOND / 1000;
/// Default time tolerance of the crossing location: 1 ns (one tick).
pub const DEFAULT_TOLERANCE: Ticks = 1;
/// [`Master::run`] reports progress after every this many steps.
pub const PROGRESS_EVERY: u32 = 256;

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// Accepted communication steps.
    pub steps: u64,
    /// Zero crossings (located, or counted in fixed-step mode).
    pub crossings: u64,
    /// Stand steps taken and rolled back while locating crossings.
    pub rejected_steps: u64,
    /// All `do_step` calls, over all slaves.
    pub do_step_calls: u64,
    /// Whether crossings were located (false: fixed-step fallback).
    pub event_location: bool,
}

/// Sees every communication point (a recorder).
pub trait Observer {
    /// Called at the start time (after initialization) and after every step.
    fn observe(&mut self, t: Ticks, view: &mut View<'_>) -> Result<()>;
}

/// Observes nothing.
#[derive(Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _t: Ticks, _view: &mut View<'_>) -> Result<()> {
        Ok(())
    }
}

/// The Real outputs of one slave read in one call, and whether they are
/// still what the slave gives (no call that may change them since).
#[derive(Debug, Default)]
struct Reads {
    vrs: Vec<u32>,
    values: Vec<f64>,
    fresh: bool,
}

impl Reads {
    /// The position of `vr` in the fetch, added if it is not there.
    fn add(&mut self, vr: u32) -> usize {
        match self.vrs.iter().position(|&v| v == vr) {
            Some(k) => k,
            None => {
                self.vrs.push(vr);
                self.values.push(0.0);
                self.fresh = false;
                self.vrs.len() - 1
            }
        }
    }

    /// Where `vrs` sit, added if needed: one run at the end when none of
    /// them is there yet (and none repeats), else wherever each one is.
    fn place(&mut self, vrs: &[u32]) -> Slots {
        let new = vrs
            .iter()
            .enumerate()
            .all(|(k, vr)| !self.vrs.contains(vr) && !vrs[..k].contains(vr));
        if new {
            let start = self.vrs.len();
            for &vr in vrs {
                self.add(vr);
            }
            Slots::Run(start)
        } else {
            Slots::Scattered(vrs.iter().map(|&vr| self.add(vr)).collect())
        }
    }

    /// The values, fetched from `slave` unless they are fresh.
    #[inline]
    fn fetch(&mut self, slave: &mut dyn Slave) -> Result<&[f64]> {
        if !self.fresh {
            slave.get_f64s(VarType::Real, &self.vrs, &mut self.values)?;
            self.fresh = true;
        }
        Ok(&self.values)
    }
}

/// Variables an observer reads at every communication point, in one order
/// (from [`Master::watch_vars`] or [`Master::watch`]; read with
/// [`View::read`] of the same master).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Watch {
    /// One per slave with watched Real variables, one per slave and other
    /// type with watched variables of that type.
    parts: Vec<WatchPart>,
    /// The number of variables.
    n: usize,
}

impl Watch {
    /// The length of a block of the watch's values ([`View::read_block`]).
    pub fn block_len(&self) -> usize {
        self.parts.iter().map(WatchPart::block_len).sum()
    }

    /// The place in a block ([`View::read_block`]) of each value, in the
    /// order the watch was made with.
    pub fn block_places(&self) -> Vec<usize> {
        let mut places = vec![0; self.n];
        let mut at = 0;
        for part in &self.parts {
            match &part.how {
                WatchKind::Fetched { from, to, .. } => {
                    for (&k, &o) in from.iter().zip(to) {
                        places[o] = at + k;
                    }
                }
                WatchKind::Direct { to, .. } => {
                    for (j, &o) in to.iter().enumerate() {
                        places[o] = at + j;
                    }
                }
            }
            at += part.block_len();
        }
        places
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
struct WatchPart {
    slave: usize,
    how: WatchKind,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum WatchKind {
    /// Real: value `from[j]` of the slave's [`Reads`] is the watch's value
    /// `to[j]`; all `from` are below `end`.
    Fetched {
        from: Vec<usize>,
        to: Vec<usize>,
        end: usize,
    },
    /// Integer or Boolean: `vrs` read in one call, value `j` the watch's
    /// value `to[j]`.
    Direct {
        ty: VarType,
        vrs: Vec<u32>,
        to: Vec<usize>,
    },
}

impl WatchPart {
    /// Its values in a block ([`View::read_block`]): a Real part's
    /// fetched values up to the last watched one, or the Direct values.
    fn block_len(&self) -> usize {
        match &self.how {
            WatchKind::Fetched { end, .. } => *end,
            WatchKind::Direct { vrs, .. } => vrs.len(),
        }
    }
}

/// What an observer sees: the watched values, and the slaves.
pub struct View<'a> {
    slaves: &'a mut [Box<dyn Slave>],
    reads: &'a mut [Reads],
    /// Values of a [`WatchKind::Direct`] part in transit to their places.
    scratch: &'a mut Vec<f64>,
}

impl View<'_> {
    /// The values of `watch`, in the order it was made with, as f64
    /// (Boolean 0/1). `out` holds at least as many values.
    pub fn read(&mut self, watch: &Watch, out: &mut [f64]) -> Result<()> {
        if out.len() < watch.n {
            bail!(
                "room for {} values to read a watch of {}",
                out.len(),
                watch.n
            );
        }
        self.read_each(watch, |o, v| out[o] = v)
    }

    /// The values of `watch` as f64 (Boolean 0/1), each handed to
    /// `put(o, value)` with its place `o` in the order the watch was made
    /// with (each place once), part by part.
    #[inline]
    pub fn read_each(&mut self, watch: &Watch, mut put: impl FnMut(usize, f64)) -> Result<()> {
        for part in &watch.parts {
            let (slave, reads) = watched_slave(self.slaves, self.reads, part.slave)?;
            match &part.how {
                WatchKind::Fetched { from, to, end } => {
                    let values = reads.fetch(slave)?;
                    if *end > values.len() {
                        bail!("a watch of another master (slave {})", part.slave);
                    }
                    for (&k, &o) in from.iter().zip(to) {
                        put(o, values[k]);
                    }
                }
                WatchKind::Direct { ty, vrs, to } => {
                    self.scratch.resize(vrs.len(), 0.0);
                    slave.get_f64s(*ty, vrs, self.scratch)?;
                    for (&v, &o) in self.scratch.iter().zip(to) {
                        put(o, v);
                    }
                }
            }
        }
        Ok(())
    }

    /// The values of `watch` as one block (f64, Boolean 0/1) in `out`, as
    /// long as [`Watch::block_len`]: per part, in the watch's order, a
    /// slave's fetched Real values (the watched ones among them, at
    /// [`Watch::block_places`]) copied as they are, or the values of
    /// another type read straight into their places. A row of a recording
    /// in a few copies, not one per value.
    #[inline]
    pub fn read_block(&mut self, watch: &Watch, out: &mut [f64]) -> Result<()> {
        let mut rest = out;
        for part in &watch.parts {
            let (slave, reads) = watched_slave(self.slaves, self.reads, part.slave)?;
            let n = part.block_len();
            if n > rest.len() {
                bail!("room for {} values to read a watch block", rest.len());
            }
            let (block, after) = rest.split_at_mut(n);
            match &part.how {
                WatchKind::Fetched { .. } => {
                    let Some(values) = reads.fetch(slave)?.get(..n) else {
                        bail!("a watch of another master (slave {})", part.slave);
                    };
                    block.copy_from_slice(values);
                }
                WatchKind::Direct { ty, vrs, .. } => slave.get_f64s(*ty, vrs, block)?,
            }
            rest = after;
        }
        Ok(())
    }

    /// Slave `i`, for anything else (its fetched values count as changed).
    pub fn slave(&mut self, i: usize) -> &mut dyn Slave {
        self.reads[i].fresh = false;
        &mut *self.slaves[i]
    }
}

/// Slave `i` of a view and its fetched values, for a watch part naming
/// it (an error where the watch is of another master).
#[inline]
fn watched_slave<'s>(
    slaves: &'s mut [Box<dyn Slave>],
    reads: &'s mut [Reads],
    i: usize,
) -> Result<(&'s mut dyn Slave, &'s mut Reads)> {
    match (slaves.get_mut(i), reads.get_mut(i)) {
        (Some(slave), Some(reads)) => Ok((&mut **slave, reads)),
        _ => bail!("a watch of another master (slave {i})"),
    }
}

/// Sign change from `a` to `b`: strictly opposite signs, or landing on zero.
fn crossed(a: f64, b: f64) -> bool {
    (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0)
}

/// What [`Master::update_inputs`] copies and applies into one slave, in
/// this order.
#[derive(Debug, Default)]
struct Inputs {
    /// The Real → Real connections into it, grouped by source slave.
    groups: Vec<RealGroup>,
    /// The other connections into it, one by one.
    single: Vec<Connection>,
    /// The actions on it still to apply (a Set leaves once applied).
    actions: Vec<Action>,
}

/// The master: slaves, connections, actions, settings.
pub struct Master {
    slaves: Vec<Box<dyn Slave>>,
    /// Per slave: the connections into it and the actions on it.
    inputs: Vec<Inputs>,
    /// Values in transit through a group whose sources are scattered.
    scratch: Vec<f64>,
    breakpoints: Vec<Ticks>,
    /// The index of the first breakpoint after the current time.
    next_breakpoint: usize,
    /// The first point of the grid start + n·max_step after the current
    /// time.
    next_grid: Ticks,
    config: MasterConfig,
    stats: Stats,
    t: Ticks,
    /// `t` in seconds ([`to_seconds`]).
    t_seconds: f64,
    /// Value of the event signal at the current communication point.
    event_value: f64,
    /// The stand's rollback state, kept between steps so that saving it
    /// reuses its memory.
    saved: Option<SavedState>,
    /// Per slave: its Real outputs read in one call (see "Reads").
    reads: Vec<Reads>,
    /// The position of the event signal in the reads of slave 0.
    event_at: usize,
    /// See [`View`]'s `scratch`.
    watch_scratch: Vec<f64>,
}

impl fmt::Debug for Master {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Master")
            .field(
                "slaves",
                &self
                    .slaves
                    .iter()
                    .map(|s| s.name().to_owned())
                    .collect::<Vec<_>>(),
            )
            .field("config", &self.config)
            .field("t", &self.t)
            .finish()
    }
}

impl Master {
    pub fn new(
        slaves: Vec<Box<dyn Slave>>,
        connections: Vec<Connection>,
        actions: Vec<Action>,
        config: MasterConfig,
    ) -> Result<Self> {
        if slaves.is_empty() {
            bail!("no slaves to simulate");
        }
        if config.stop < config.start {
            bail!("stop time is before the start time");
        }
        if config.max_step <= 0 {
            bail!("the maximum step must be positive");
        }
        for c in &connections {
            if c.from.0 >= slaves.len() || c.to.0 >= slaves.len() {
                bail!("connection refers to a slave that does not exist");
            }
        }
        if let Some(ev) = config.event {
            if ev.var.ty != VarType::Real {
                bail!("the event signal must be a Real output");
            }
            if ev.tolerance < 1 {
                bail!("the event time tolerance must be at least one tick (1 ns)");
            }
        }
        for a in &actions {
            if a.slave >= slaves.len() {
                bail!("action on slave {}, which does not exist", a.slave);
            }
        }
        let mut breakpoints: Vec<Ticks> = actions.iter().flat_map(Action::breakpoints).collect();
        breakpoints.sort_unstable();
        breakpoints.dedup();
        let mut stats = Stats::default();
        let caps = slaves[0].capabilities();
        stats.event_location =
            config.event.is_some() && caps.can_get_set_state && caps.can_handle_variable_step;
        let t = config.start;
        let (groups, single) = group_connections(&connections);
        // The reads of each slave: each group's sources in one run where
        // they can be (handed to the destination as they are), then the
        // event signal.
        let mut reads: Vec<Reads> = slaves.iter().map(|_| Reads::default()).collect();
        let mut inputs: Vec<Inputs> = slaves.iter().map(|_| Inputs::default()).collect();
        let mut scratch_len = 0;
        for mut g in groups {
            g.at = reads[g.from].place(&g.from_vrs);
            if matches!(g.at, Slots::Scattered(_)) {
                scratch_len = scratch_len.max(g.from_vrs.len());
            }
            inputs[g.to].groups.push(g);
        }
        for c in single {
            inputs[c.to.0].single.push(c);
        }
        for a in actions {
            inputs[a.slave].actions.push(a);
        }
        let event_at = config.event.map_or(0, |ev| reads[0].add(ev.var.vr));
        let next_breakpoint = breakpoints.partition_point(|&b| b <= t);
        Ok(Master {
            slaves,
            inputs,
            scratch: vec![0.0; scratch_len],
            breakpoints,
            next_breakpoint,
            next_grid: t + config.max_step,
            config,
            stats,
            t,
            t_seconds: to_seconds(t),
            event_value: 0.0,
            saved: None,
            reads,
            event_at,
            watch_scratch: Vec::new(),
        })
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn time(&self) -> Ticks {
        self.t
    }

    /// The slaves (their fetched values count as changed).
    pub fn slaves_mut(&mut self) -> &mut [Box<dyn Slave>] {
        for r in &mut self.reads {
            r.fresh = false;
        }
        &mut self.slaves
    }

    /// Variables `vrs` of type `ty` of slave `slave` that an observer reads
    /// at every communication point: Real ones are then fetched with the
    /// master's own reads of that slave (see "Reads").
    pub fn watch(&mut self, slave: usize, ty: VarType, vrs: &[u32]) -> Result<Watch> {
        let vars: Vec<(usize, VarRef)> = vrs.iter().map(|&vr| (slave, VarRef { vr, ty })).collect();
        self.watch_vars(&vars)
    }

    /// Variables (slave, variable) of any slaves that an observer reads at
    /// every communication point, read in one [`View::read`], in this
    /// order: the Real ones are fetched with the master's own reads of
    /// their slave (see "Reads"), the others read in one call per slave and
    /// type.
    pub fn watch_vars(&mut self, vars: &[(usize, VarRef)]) -> Result<Watch> {
        let mut parts: Vec<WatchPart> = Vec::new();
        for (o, &(slave, var)) in vars.iter().enumerate() {
            let Some(reads) = self.reads.get_mut(slave) else {
                bail!("watch on slave {slave}, which does not exist");
            };
            if var.ty == VarType::Real {
                let k = reads.add(var.vr);
                let part = parts
                    .iter_mut()
                    .find(|p| p.slave == slave && matches!(p.how, WatchKind::Fetched { .. }));
                match part {
                    Some(WatchPart {
                        how: WatchKind::Fetched { from, to, end },
                        ..
                    }) => {
                        from.push(k);
                        to.push(o);
                        *end = (*end).max(k + 1);
                    }
                    _ => parts.push(WatchPart {
                        slave,
                        how: WatchKind::Fetched {
                            from: vec![k],
                            to: vec![o],
                            end: k + 1,
                        },
                    }),
                }
                continue;
            }
            let part = parts.iter_mut().find(|p| {
                p.slave == slave && matches!(p.how, WatchKind::Direct { ty, .. } if ty == var.ty)
            });
            match part {
                Some(WatchPart {
                    how: WatchKind::Direct { vrs, to, .. },
                    ..
                }) => {
                    vrs.push(var.vr);
                    to.push(o);
                }
                _ => parts.push(WatchPart {
                    slave,
                    how: WatchKind::Direct {
                        ty: var.ty,
                        vrs: vec![var.vr],
                        to: vec![o],
                    },
                }),
            }
        }
        Ok(Watch {
            parts,
            n: vars.len(),
        })
    }

    /// Slave `i` before a call that may change its outputs.
    #[inline]
    fn changing(&mut self, i: usize) -> &mut dyn Slave {
        self.reads[i].fresh = false;
        &mut *self.slaves[i]
    }

    /// Gives the slaves back (e.g. to read their logs).
    pub fn into_slaves(self) -> Vec<Box<dyn Slave>> {
        self.slaves
    }

    /// Copies the connections into slave `i`, then applies the actions due.
    fn update_inputs(&mut self, i: usize) -> Result<()> {
        self.update_inputs_from(i, false)
    }

    /// As [`Master::update_inputs`]; with `fetched`, the Real sources are
    /// taken from the values last fetched, fresh or not (Jacobi: the
    /// outputs at the start of the step, fetched by [`Master::fetch_all`]
    /// before any input of this step was set).
    #[inline(always)]
    fn update_inputs_from(&mut self, i: usize, fetched: bool) -> Result<()> {
        let Master {
            slaves,
            inputs,
            reads,
            scratch,
            ..
        } = self;
        for g in &inputs[i].groups {
            let values = if fetched {
                &reads[g.from].values[..]
            } else {
                reads[g.from].fetch(&mut *slaves[g.from])?
            };
            let values = match &g.at {
                Slots::Run(start) => &values[*start..*start + g.to_vrs.len()],
                Slots::Scattered(at) => {
                    let buf = &mut scratch[..at.len()];
                    for (b, &k) in buf.iter_mut().zip(at) {
                        *b = values[k];
                    }
                    buf
                }
            };
            slaves[i].set_reals(&g.to_vrs, values)?;
            reads[i].fresh = false;
        }
        if inputs[i].single.is_empty() && inputs[i].actions.is_empty() {
            return Ok(());
        }
        self.update_others(i)
    }

    /// Copies the connections into slave `i` other than Real → Real, then
    /// applies the actions due.
    #[inline(never)]
    fn update_others(&mut self, i: usize) -> Result<()> {
        for k in 0..self.inputs[i].single.len() {
            let c = self.inputs[i].single[k];
            let v = self.slaves[c.from.0].get(c.from.1)?;
            let v = v.convert(c.to.1.ty).with_context(|| {
                format!(
                    "connection {} → {}: cannot convert {v} to {}",
                    self.slaves[c.from.0].name(),
                    self.slaves[c.to.0].name(),
                    c.to.1.ty.as_str()
                )
            })?;
            self.changing(i).set(c.to.1, v)?;
        }
        let mut k = 0;
        while k < self.inputs[i].actions.len() {
            let a = self.inputs[i].actions[k];
            let Some(v) = a.due(self.t) else {
                k += 1;
                continue;
            };
            let v = v.convert(a.var.ty).with_context(|| {
                format!(
                    "action on {}: cannot convert {v} to {}",
                    self.slaves[i].name(),
                    a.var.ty.as_str()
                )
            })?;
            self.changing(i).set(a.var, v)?;
            if matches!(a.kind, ActionKind::Set { .. }) {
                self.inputs[i].actions.remove(k);
            } else {
                k += 1;
            }
        }
        Ok(())
    }

    /// Fetches the reads of every slave that are not fresh.
    fn fetch_all(&mut self) -> Result<()> {
        for (reads, slave) in self.reads.iter_mut().zip(&mut self.slaves) {
            if !reads.vrs.is_empty() {
                reads.fetch(&mut **slave)?;
            }
        }
        Ok(())
    }

    /// Sets up and initializes all slaves. `parameters` are applied in the
    /// instantiated state, before fmi2SetupExperiment (as libcosim applies
    /// start values: some FMUs only see them there).
    pub fn initialize(&mut self, parameters: &[(usize, VarRef, Value)]) -> Result<()> {
        let start = to_seconds(self.config.start);
        let stop = to_seconds(self.config.stop);
        for r in &mut self.reads {
            r.fresh = false;
        }
        for (i, var, value) in parameters {
            let s = &mut self.slaves[*i];
            s.set(*var, *value)
                .with_context(|| format!("setting a parameter of '{}'", s.name()))?;
        }
        for s in &mut self.slaves {
            s.setup_experiment(start, Some(stop))?;
            s.enter_initialization_mode()?;
        }
        for i in 0..self.slaves.len() {
            self.update_inputs(i)?;
        }
        // Exit in declaration order, each slave after copying the outputs of
        // those already initialized: a slave whose outputs are only
        // computed at exit (the stand's drive speed and force phase read 0
        // in initialization mode) still initializes the next one (the
        // controller's tachometer filter) from its real start values.
        for i in 0..self.slaves.len() {
            if i > 0 {
                self.update_inputs(i)?;
            }
            self.changing(i).exit_initialization_mode()?;
        }
        if let Some(ev) = self.config.event {
            self.event_value = self.read_event(ev.var)?;
        }
        Ok(())
    }

    /// The next step size from the current time: to the next point of the
    /// grid start + n·max_step (so a crossing or a breakpoint off the grid
    /// does not shift it), cut at the stop time and at the next action
    /// breakpoint.
    fn next_step(&self) -> Ticks {
        debug_assert_eq!(
            self.next_grid,
            self.config.start
                + ((self.t - self.config.start).div_euclid(self.config.max_step) + 1)
                    * self.config.max_step
        );
        let mut end = self.next_grid.min(self.config.stop);
        if let Some(&b) = self.breakpoints.get(self.next_breakpoint) {
            end = end.min(b);
        }
        end - self.t
    }

    /// The event signal `var` of slave 0, fetched with its other reads.
    fn read_event(&mut self, var: VarRef) -> Result<f64> {
        debug_assert_eq!(self.reads[0].vrs.get(self.event_at), Some(&var.vr));
        Ok(self.reads[0].fetch(&mut *self.slaves[0])?[self.event_at])
    }

    #[inline(always)]
    fn step_slave(&mut self, i: usize, t: Ticks, h: Ticks) -> Result<()> {
        let (ts, hs) = step_seconds(t, h);
        self.step_slave_at(i, ts, hs)
    }

    /// [`Master::step_slave`] with the step in seconds ([`step_seconds`]).
    #[inline(always)]
    fn step_slave_at(&mut self, i: usize, ts: f64, hs: f64) -> Result<()> {
        self.stats.do_step_calls += 1;
        match self.changing(i).do_step(ts, hs) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.step_failed(e, i, ts, hs)),
        }
    }

    #[cold]
    fn step_failed(&self, e: anyhow::Error, i: usize, ts: f64, hs: f64) -> anyhow::Error {
        e.context(format!(
            "step of '{}' from t = {ts} s (h = {hs} s) failed",
            self.slaves[i].name()
        ))
    }

    /// Steps the stand by `h` from the current time (`seconds`: the step
    /// as [`step_seconds`] gives it); on a sign change of the event signal,
    /// rolls back and locates the crossing. Returns the step actually taken
    /// (the stand is left at `t + step`).
    fn step_stand(&mut self, h: Ticks, seconds: (f64, f64)) -> Result<Ticks> {
        let (ts, hs) = seconds;
        let ev = match self.config.event {
            Some(ev) if self.stats.event_location => ev,
            Some(ev) => {
                // Fixed-step fallback: count crossings, do not locate them.
                self.step_slave_at(0, ts, hs)?;
                let z = self.read_event(ev.var)?;
                if crossed(self.event_value, z) {
                    self.stats.crossings += 1;
                }
                self.event_value = z;
                return Ok(h);
            }
            None => {
                self.step_slave_at(0, ts, hs)?;
                return Ok(h);
            }
        };
        let state = match self.saved.take() {
            Some(mut state) => {
                self.slaves[0].save_state_into(&mut state)?;
                state
            }
            None => self.slaves[0].save_state()?,
        };
        let z0 = self.event_value;
        self.step_slave_at(0, ts, hs)?;
        let z1 = self.read_event(ev.var)?;
        if !crossed(z0, z1) {
            self.event_value = z1;
            self.saved = Some(state);
            return Ok(h);
        }
        let (b, fb_true) = self.locate(ev, h, (z0, z1), &state)?;
        self.saved = Some(state);
        self.stats.crossings += 1;
        self.event_value = fb_true;
        Ok(b)
    }

    /// Locates the crossing of the event signal over the stand's step by
    /// `h` from the current time (from `z0` to `z1`), rolling back to
    /// `state` (the stand at the current time): the step actually taken
    /// and the signal there (the stand is left at its end). Out of line:
    /// the steps without a crossing do not carry it.
    #[inline(never)]
    fn locate(
        &mut self,
        ev: EventLocation,
        h: Ticks,
        (z0, z1): (f64, f64),
        state: &SavedState,
    ) -> Result<(Ticks, f64)> {
        let t = self.t;
        // Illinois on the step size: [a, b] brackets the crossing, with
        // f(a) on the old side and f(b) on the new side (or zero).
        let mut stand_steps = 1u64; // the full step above, now rejected
        let (mut a, mut b) = (0 as Ticks, h);
        let (mut fa, mut fb) = (z0, z1);
        let mut fb_true = z1;
        let mut last = b; // where the stand stands now
        let mut side = 0i8;
        let mut iterations = 0;
        while b - a > ev.tolerance {
            iterations += 1;
            if iterations > 200 {
                bail!(
                    "crossing of '{}' near t = {} s not located after 200 iterations",
                    self.slaves[0].name(),
                    to_seconds(t + b)
                );
            }
            let mut x = if fa != fb {
                a as f64 + (b - a) as f64 * fa / (fa - fb)
            } else {
                (a + b) as f64 / 2.0
            };
            if !x.is_finite() {
                x = (a + b) as f64 / 2.0;
            }
            let x = (x.round() as Ticks).clamp(a + 1, b - 1);
            self.changing(0).restore_state(state)?;
            self.step_slave(0, t, x)?;
            stand_steps += 1;
            last = x;
            let fx = self.read_event(ev.var)?;
            if crossed(z0, fx) {
                b = x;
                fb = fx;
                fb_true = fx;
                if side == 1 {
                    fa /= 2.0;
                }
                side = 1;
            } else {
                a = x;
                fa = fx;
                if side == -1 {
                    fb /= 2.0;
                }
                side = -1;
            }
        }
        if last != b {
            self.changing(0).restore_state(state)?;
            self.step_slave(0, t, b)?;
            stand_steps += 1;
            fb_true = self.read_event(ev.var)?;
        }
        // All stand steps but the last (the accepted one) were rolled back.
        self.stats.rejected_steps += stand_steps - 1;
        Ok((b, fb_true))
    }

    /// One communication step. Returns false at the stop time.
    pub fn step(&mut self) -> Result<bool> {
        if self.t >= self.config.stop {
            return Ok(false);
        }
        let h_grid = self.next_step();
        let jacobi = self.config.coupling == Coupling::Jacobi;
        let n = self.slaves.len();
        if jacobi {
            self.fetch_all()?;
            for i in 0..n {
                self.update_inputs_from(i, true)?;
            }
        } else {
            self.update_inputs_from(0, false)?;
        }
        let t = self.t;
        // The step in seconds as [`step_seconds`] gives it, its start the
        // time carried from the last step's end.
        let ts = self.t_seconds;
        let t1s = to_seconds(t + h_grid);
        let h = self.step_stand(h_grid, (ts, t1s - ts))?;
        let t1s = if h == h_grid { t1s } else { to_seconds(t + h) };
        let hs = t1s - ts;
        for i in 1..n {
            if !jacobi {
                self.update_inputs_from(i, false)?;
            }
            self.step_slave_at(i, ts, hs)?;
        }
        self.t = t + h;
        self.t_seconds = t1s;
        // No step passes the next grid point: it is reached or not.
        if self.t == self.next_grid {
            self.next_grid += self.config.max_step;
        }
        while self
            .breakpoints
            .get(self.next_breakpoint)
            .is_some_and(|&b| b <= self.t)
        {
            self.next_breakpoint += 1;
        }
        self.stats.steps += 1;
        Ok(true)
    }

    /// Runs from the current time to the stop time. `progress` is called
    /// after every [`PROGRESS_EVERY`]th step with the current time.
    pub fn run(
        &mut self,
        observer: &mut dyn Observer,
        progress: &mut dyn FnMut(Ticks),
    ) -> Result<Stats> {
        observer.observe(self.t, &mut self.view())?;
        let mut steps = 0u32;
        while self.step()? {
            observer.observe(self.t, &mut self.view())?;
            steps = steps.wrapping_add(1);
            if steps.is_multiple_of(PROGRESS_EVERY) {
                progress(self.t);
            }
        }
        Ok(self.stats)
    }

    fn view(&mut self) -> View<'_> {
        View {
            slaves: &mut self.slaves,
            reads: &mut self.reads,
            scratch: &mut self.watch_scratch,
        }
    }

    pub fn terminate(&mut self) -> Result<()> {
        for i in 0..self.slaves.len() {
            self.changing(i).terminate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_round_trip() {
        assert_eq!(to_ticks(1.0), TICKS_PER_SECOND);
        assert_eq!(to_ticks(0.001), 1_000_000);
        assert_eq!(to_seconds(60 * TICKS_PER_SECOND + 1), 60.000_000_001);
        // 60 s in 1 ms steps: exact, unlike a float sum of 0.001.
        let n: i64 = 60_000;
        assert_eq!(to_seconds(n * to_ticks(0.001)), 60.0);
        // Rounded once, as libcosim does: 1 + 0.118 is an ulp off.
        assert_eq!(to_seconds(1_118_000_000), 1.118);
        assert_ne!(1.0 + 0.118, 1.118);
        for k in [1i64, 999, 1_118, 2_119, 59_999, 3_600_000] {
            let t = k * 1_000_000;
            assert_eq!(to_seconds(t), t as f64 / 1e9, "{k} ms");
        }
        // Past 2^53 ns the split takes over, continuously.
        let big: Ticks = 1 << 53;
        assert!((to_seconds(big) - to_seconds(big - 1) - 1e-9).abs() < 1e-8);
    }

    #[test]
    fn crossing_rule() {
        assert!(crossed(-1.0, 1.0));
        assert!(crossed(1.0, 0.0));
        assert!(!crossed(0.0, 1.0)); // a point landed on zero is not crossed again
        assert!(!crossed(1.0, 2.0));
    }

    fn real_ref(vr: u32) -> VarRef {
        VarRef {
            vr,
            ty: VarType::Real,
        }
    }

    fn boolean_ref(vr: u32) -> VarRef {
        VarRef {
            vr,
            ty: VarType::Boolean,
        }
    }

    #[test]
    fn connections_grouped_by_slave_pair_and_real_type() {
        let (r, b) = (real_ref, boolean_ref);
        let c = |from: (usize, VarRef), to: (usize, VarRef)| Connection { from, to };
        let conns = [
            c((0, r(1)), (1, r(10))),
            c((1, r(2)), (0, r(20))),
            c((0, r(3)), (1, r(11))),
            c((0, b(4)), (1, r(12))),
            c((2, r(5)), (1, r(13))),
        ];
        let (groups, single) = group_connections(&conns);
        let summary: Vec<(usize, usize, Vec<u32>, Vec<u32>)> = groups
            .into_iter()
            .map(|g| (g.from, g.to, g.from_vrs, g.to_vrs))
            .collect();
        assert_eq!(
            summary,
            vec![
                (0, 1, vec![1, 3], vec![10, 11]),
                (1, 0, vec![2], vec![20]),
                (2, 1, vec![5], vec![13]),
            ]
        );
        assert_eq!(single, vec![conns[3]]);
    }

    #[test]
    fn reads_place_new_sources_in_one_run_and_shared_ones_where_they_are() {
        let mut reads = Reads::default();
        assert_eq!(reads.place(&[7, 3, 9]), Slots::Run(0));
        assert_eq!(reads.place(&[4, 5]), Slots::Run(3));
        // 3 is read already: positions, the new one appended.
        assert_eq!(reads.place(&[3, 6]), Slots::Scattered(vec![1, 5]));
        // A source repeated within one group is read once.
        assert_eq!(reads.place(&[8, 8]), Slots::Scattered(vec![6, 6]));
        assert_eq!(reads.vrs, vec![7, 3, 9, 4, 5, 6, 8]);
    }

    /// A master over two mock oscillators "a" and "b" (each its frequency
    /// [Hz] and phase), damping ratio 0.1, 1 s, Gauss–Seidel, unconnected.
    fn two_oscillators(a: (f64, f64), b: (f64, f64)) -> Master {
        use crate::mock::Oscillator;
        let slaves: Vec<Box<dyn Slave>> = vec![
            Box::new(Oscillator::new("a", a.0, 0.1, a.1)),
            Box::new(Oscillator::new("b", b.0, 0.1, b.1)),
        ];
        let config = MasterConfig {
            start: 0,
            stop: TICKS_PER_SECOND,
            max_step: DEFAULT_MAX_STEP,
            event: None,
            coupling: Coupling::GaussSeidel,
        };
        Master::new(slaves, Vec::new(), Vec::new(), config).unwrap()
    }

    #[test]
    fn one_watch_reads_each_slave_once_and_each_other_type_of_it_in_one_call() {
        let mut master = two_oscillators((1.0, 0.3), (2.0, 0.0));
        master.initialize(&[]).unwrap();
        master.step().unwrap();
        let (r, b) = (real_ref, boolean_ref);
        // The two slaves' Booleans told apart.
        master.slaves_mut()[0]
            .set(b(4), Value::Boolean(true))
            .unwrap();
        // Reals and Booleans of both slaves, interleaved, one repeated.
        let vars = [
            (0, r(1)),
            (1, r(0)),
            (0, b(4)),
            (1, b(4)),
            (0, r(3)),
            (0, b(4)),
        ];
        let watch = master.watch_vars(&vars).unwrap();
        let fetched = |slave, from: Vec<usize>, to: Vec<usize>, end| WatchPart {
            slave,
            how: WatchKind::Fetched { from, to, end },
        };
        let direct = |slave, vrs, to| WatchPart {
            slave,
            how: WatchKind::Direct {
                ty: VarType::Boolean,
                vrs,
                to,
            },
        };
        assert_eq!(
            watch.parts,
            vec![
                fetched(0, vec![0, 1], vec![0, 4], 2),
                fetched(1, vec![0], vec![1], 1),
                direct(0, vec![4, 4], vec![2, 5]),
                direct(1, vec![4], vec![3]),
            ]
        );
        assert_eq!(watch.n, 6);
        // Each value in its place.
        let mut row = [f64::NAN; 6];
        master.view().read(&watch, &mut row).unwrap();
        for (o, &(slave, var)) in vars.iter().enumerate() {
            let v = master.slaves_mut()[slave].get(var).unwrap().as_f64();
            assert_eq!(row[o].to_bits(), v.to_bits(), "value {o}");
        }
        assert_eq!((row[2], row[3], row[5]), (1.0, 0.0, 1.0));
        assert!(master.view().read(&watch, &mut row[..5]).is_err());
        // As a block: each slave's fetched values up to its last watched
        // one (2 and 1), then the Booleans (2 and 1); each value in its place.
        assert_eq!(watch.block_len(), 6);
        let mut block = [f64::NAN; 6];
        master.view().read_block(&watch, &mut block).unwrap();
        for (o, &p) in watch.block_places().iter().enumerate() {
            assert_eq!(
                block[p].to_bits(),
                row[o].to_bits(),
                "value {o} in the block"
            );
        }
        assert!(master.view().read_block(&watch, &mut block[..5]).is_err());
        assert!(master.watch_vars(&[(2, r(0))]).is_err());
    }

    #[test]
    fn value_conversion() {
        assert_eq!(
            Value::Boolean(true).convert(VarType::Real),
            Some(Value::Real(1.0))
        );
        assert_eq!(
            Value::Real(2.0).convert(VarType::Integer),
            Some(Value::Integer(2))
        );
        assert_eq!(Value::Real(2.5).convert(VarType::Integer), None);
        assert_eq!(Value::Real(1.0).convert(VarType::String), None);
    }
}
