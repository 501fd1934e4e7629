//! The generic bodies of the FMI 2.0 co-simulation functions. The
//! [`crate::export_fmu!`] macro emits the 34 `extern "C"` symbols of one
//! binary, each a one-line call into this module.
//!
//! Every body runs inside [`guard`]: the component pointer is checked, the
//! call-sequence table is consulted, and `catch_unwind` turns any panic into
//! fmi2Error (the instance then goes to the error state), so no panic ever
//! crosses the C ABI. Every pointer and length is checked, and every
//! failure is logged through the importer's logger naming the function and,
//! where there is one, the variable and its allowed range.

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use serde::{Deserialize, Serialize};

use crate::abi::*;
use crate::model::{Model, ModelError};
use crate::states::{Function, State};
use crate::variables::{Causality, Values, VarType, Variability, Variable};

/// Tag at the start of every live instance, checked on each call to catch
/// a freed or foreign component pointer early.
const MAGIC: u64 = 0x736b_7974_6f70_4649; // "skytopFI"

/// Header of a serialized FMU state: header, GUID, the postcard body, and
/// the FNV-1a hash of all of them (8 bytes, little-endian).
const STATE_HEADER: &[u8; 8] = b"SKYTOPS2";

/// FNV-1a, 64 bit: each byte enters through a bijection of the hash, so
/// every change of one byte, and of the length, changes it.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The log categories every skytop FMU declares.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Instance life cycle and mode changes (debug logging)",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard"),
    (
        "logStatusError",
        "Messages with status fmi2Error: bad arguments, illegal calls, invalid parameters",
    ),
    ("logAll", "All messages"),
];

/// The serializable part of an instance: everything an FMU state holds.
#[derive(Serialize, Deserialize)]
#[serde(bound = "M: Model")]
struct Core<M: Model> {
    state: State,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    values: Values,
    model: M,
}

impl<M: Model> Clone for Core<M> {
    fn clone(&self) -> Self {
        Core {
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            model: self.model.clone(),
        }
    }

    /// Copies into the memory `self` already holds: fmi2GetFMUstate into
    /// a state handed back for reuse, and fmi2SetFMUstate, allocate
    /// nothing for the values (nor for the model, if its `Clone` has a
    /// `clone_from` of its own).
    fn clone_from(&mut self, source: &Self) {
        self.state = source.state;
        self.time = source.time;
        self.start_time = source.start_time;
        self.stop_time = source.stop_time;
        self.values.clone_from(&source.values);
        self.model.clone_from(&source.model);
    }
}

/// Who may set a variable (FMI 2.0 table 4.2.4, co-simulation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Settable {
    Never,
    /// Before fmi2ExitInitializationMode (fixed parameters).
    BeforeInitDone,
    /// In every state in which fmi2Set* may be called.
    Always,
}

impl Settable {
    fn of(var: &Variable) -> Self {
        match (var.causality, var.variability) {
            (_, Variability::Constant) => Settable::Never,
            (Causality::Parameter, Variability::Tunable) => Settable::Always,
            (Causality::Parameter, _) => Settable::BeforeInitDone,
            (Causality::Input, _) => Settable::Always,
            _ => Settable::Never,
        }
    }

    fn allows(self, state: State) -> bool {
        match self {
            Settable::Never => false,
            Settable::BeforeInitDone => {
                matches!(state, State::Instantiated | State::InitializationMode)
            }
            Settable::Always => true,
        }
    }

    /// The phase of `state` that [`Table::set_ranges`] are indexed by: 0
    /// before fmi2ExitInitializationMode, 1 after it.
    #[inline]
    fn phase(state: State) -> usize {
        usize::from(!matches!(
            state,
            State::Instantiated | State::InitializationMode
        ))
    }
}

/// What the set bodies need of one variable (its [`SetRange`]s are made of
/// it), read from the variable table once per instance.
#[derive(Clone, Copy, Debug)]
struct Slot {
    ty: VarType,
    /// The declared range within the finite numbers (±f64::MAX where
    /// there is no bound), so that being in it is also being finite.
    lo: f64,
    hi: f64,
}

/// What fmi2Set* of one base type in one phase admits for one variable:
/// the range of the values it may be set to (its [`Slot`]'s), or none
/// (lo > hi: not of that type, or not settable in that phase).
type SetRange = (f64, f64);

/// The [`SetRange`] that admits nothing.
const NOT_SETTABLE: SetRange = (f64::INFINITY, f64::NEG_INFINITY);

impl Slot {
    fn new(var: &Variable) -> Self {
        let (lo, hi) = var.finite_range();
        Slot {
            ty: var.var_type(),
            lo,
            hi,
        }
    }
}

/// The variable table as the hot paths use it: the type of each value
/// reference, what fmi2Set* admits of each, and the Real outputs, whose
/// values every step checks, as runs of consecutive value references.
/// Error messages are built from the declarations, on the error path only.
struct Table {
    /// The variables' types (what a get checks).
    types: Box<[VarType]>,
    /// Per base type (by [`VarType`]) and phase ([`Settable::phase`]), per
    /// value reference: what fmi2Set* may set it to (the type, the
    /// settability and the range in one test).
    set_ranges: [[Box<[SetRange]>; 2]; 3],
    real_outputs: Box<[std::ops::Range<usize>]>,
}

impl Table {
    fn new(variables: &[Variable]) -> Self {
        let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
        let outputs = variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output && v.var_type() == VarType::Real);
        for (vr, _) in outputs {
            match runs.last_mut() {
                Some(run) if run.end == vr => run.end = vr + 1,
                _ => runs.push(vr..vr + 1),
            }
        }
        let in_phase = [State::Instantiated, State::StepComplete];
        let ranges = |ty: VarType, state: State| -> Box<[SetRange]> {
            variables
                .iter()
                .map(|var| {
                    let slot = Slot::new(var);
                    if slot.ty == ty && Settable::of(var).allows(state) {
                        (slot.lo, slot.hi)
                    } else {
                        NOT_SETTABLE
                    }
                })
                .collect()
        };
        let types = [VarType::Real, VarType::Integer, VarType::Boolean];
        Table {
            types: variables.iter().map(Variable::var_type).collect(),
            set_ranges: types.map(|ty| in_phase.map(|state| ranges(ty, state))),
            real_outputs: runs.into(),
        }
    }
}

/// One FMU instance (behind an `fmi2Component`).
struct Instance<M: Model> {
    magic: u64,
    name: CString,
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    logging_on: bool,
    /// The model's GUID, computed once: it heads every serialized state.
    guid: String,
    table: Table,
    core: Core<M>,
}

/// What a function body reports: the status and an optional message.
type Outcome = Result<fmi2Status, (fmi2Status, String)>;

fn to_cstring(text: &str) -> CString {
    // A message with an interior NUL is cut there rather than dropped.
    let bytes: Vec<u8> = text.bytes().take_while(|&b| b != 0).collect();
    CString::new(bytes).unwrap_or_default()
}

fn category_of(status: fmi2Status) -> &'static CStr {
    match status {
        fmi2Status::fmi2Warning => c"logStatusWarning",
        fmi2Status::fmi2Discard => c"logStatusDiscard",
        fmi2Status::fmi2Error | fmi2Status::fmi2Fatal => c"logStatusError",
        _ => c"logEvents",
    }
}

/// Calls the importer's logger with format "%s", so a '%' in a message can
/// never be read as a conversion.
fn call_logger(
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    message: &str,
) {
    let Some(log) = logger else { return };
    let msg = to_cstring(message);
    // SAFETY: the logger was supplied by the importer for this purpose; all
    // strings are valid NUL-terminated C strings that outlive the call, and
    // the format "%s" consumes exactly the one variadic argument.
    unsafe {
        log(
            env,
            name.as_ptr(),
            status,
            category_of(status).as_ptr(),
            c"%s".as_ptr(),
            msg.as_ptr(),
        );
    }
}

impl<M: Model> Instance<M> {
    fn log(&self, status: fmi2Status, message: &str) {
        let debug = matches!(status, fmi2Status::fmi2OK | fmi2Status::fmi2Pending);
        if debug && !self.logging_on {
            return;
        }
        call_logger(self.logger, self.env, &self.name, status, message);
    }

    fn fresh_core(start: &Values) -> Core<M> {
        Core {
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            values: start.clone(),
            model: M::new(start),
        }
    }

    fn variable(
        &self,
        f: Function,
        vr: fmi2ValueReference,
        ty: VarType,
    ) -> Result<&'static Variable, String> {
        let table = M::INFO.variables;
        let var = table.get(vr as usize).ok_or_else(|| {
            format!(
                "{}: unknown value reference {vr} (this FMU has 0..{})",
                f.name(),
                table.len()
            )
        })?;
        if var.var_type() != ty {
            return Err(format!(
                "{}: variable '{}' (vr {vr}) is of type {:?}, not {ty:?}",
                f.name(),
                var.name,
                var.var_type()
            ));
        }
        Ok(var)
    }

    #[cold]
    fn variable_error(&self, f: Function, vr: fmi2ValueReference, ty: VarType) -> String {
        match self.variable(f, vr, ty) {
            Err(message) => message,
            Ok(var) => format!("{}: variable '{}' (vr {vr}) refused", f.name(), var.name),
        }
    }

    /// Whether `var` may be set in the current state (FMI 2.0 table 4.2.4).
    fn check_settable(
        &self,
        f: Function,
        vr: fmi2ValueReference,
        var: &Variable,
    ) -> Result<(), String> {
        if Settable::of(var).allows(self.core.state) {
            return Ok(());
        }
        let what = match (var.causality, var.variability) {
            (Causality::Parameter, Variability::Fixed) => {
                "a fixed parameter and can only be set before fmi2ExitInitializationMode"
            }
            (Causality::Output, _) => "an output and cannot be set",
            (Causality::CalculatedParameter, _) => "a calculated parameter and cannot be set",
            _ => "not settable",
        };
        Err(format!(
            "{}: variable '{}' (vr {vr}) is {what}",
            f.name(),
            var.name
        ))
    }
}

/// Why a `(pointer, length)` pair is not an array: NULL with a length, or
/// a length no array of `T` can have; `None` if it is one.
#[inline]
fn bad_array<T>(f: Function, what: &str, null: bool, n: usize) -> Option<String> {
    if n == 0 {
        return None;
    }
    if null {
        return Some(null_array(f, what, n));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Some(too_long(f, what, n));
    }
    None
}

#[cold]
fn null_array(f: Function, what: &str, n: usize) -> String {
    format!(
        "{}: argument {what} is NULL but its length is {n}",
        f.name()
    )
}

#[cold]
fn too_long(f: Function, what: &str, n: usize) -> String {
    format!(
        "{}: length {n} of {what} is not a valid array length",
        f.name()
    )
}

/// Turns a possibly NULL `(pointer, length)` pair into a slice.
///
/// # Safety
/// If `ptr` is not NULL it must point to `n` valid, initialized elements.
#[inline]
unsafe fn slice<'a, T>(
    f: Function,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], String> {
    if let Some(message) = bad_array::<T>(f, what, ptr.is_null(), n) {
        return Err(message);
    }
    if n == 0 {
        return Ok(&[]);
    }
    // SAFETY: non-NULL, length bounded, validity guaranteed by the caller.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Like [`slice`] for an output array.
///
/// # Safety
/// If `ptr` is not NULL it must point to `n` writable elements.
#[inline]
unsafe fn slice_mut<'a, T>(
    f: Function,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], String> {
    if let Some(message) = bad_array::<T>(f, what, ptr.is_null(), n) {
        return Err(message);
    }
    if n == 0 {
        return Ok(&mut []);
    }
    // SAFETY: as above, and the caller guarantees the memory is writable.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs one function body for instance `c`: NULL and tag check, the
/// call-sequence check, `catch_unwind`, and logging of the outcome.
///
/// # Safety
/// `c` must be NULL or a component returned by [`instantiate`] for the
/// same model type and not yet freed.
unsafe fn guard<M: Model>(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::fmi2Error;
    }
    let inst = c as *mut Instance<M>;
    // SAFETY: non-NULL; the caller guarantees it came from instantiate.
    let inst = unsafe { &mut *inst };
    if inst.magic != MAGIC {
        return fmi2Status::fmi2Error;
    }
    if !f.allowed_in(inst.core.state) {
        return illegal_call(inst, f);
    }
    let result = catch_unwind(AssertUnwindSafe(|| body(&mut *inst)));
    match result {
        Ok(Ok(status)) => status,
        failed => failure(inst, f, failed),
    }
}

/// [`guard`]'s answer to a call the instance's state does not allow: the
/// error logged (out of line, so that the path of a call that proceeds
/// keeps its registers).
#[cold]
#[inline(never)]
fn illegal_call<M: Model>(inst: &mut Instance<M>, f: Function) -> fmi2Status {
    inst.log(
        fmi2Status::fmi2Error,
        &format!(
            "{}: illegal call sequence (the instance is in state {:?})",
            f.name(),
            inst.core.state
        ),
    );
    fmi2Status::fmi2Error
}

/// [`guard`]'s answer to a body that failed or panicked: the message
/// logged, and after a panic the instance in the error state (out of
/// line, as [`illegal_call`]).
#[cold]
#[inline(never)]
fn failure<M: Model>(
    inst: &mut Instance<M>,
    f: Function,
    result: std::thread::Result<Outcome>,
) -> fmi2Status {
    match result {
        Ok(Ok(status)) => status,
        Ok(Err((status, message))) => {
            inst.log(status, &message);
            status
        }
        Err(payload) => {
            inst.core.state = State::Error;
            let text = panic_text(payload.as_ref());
            inst.log(
                fmi2Status::fmi2Error,
                &format!(
                    "{}: internal error ({text}); the instance is now in the error state",
                    f.name()
                ),
            );
            fmi2Status::fmi2Error
        }
    }
}

fn err(message: String) -> (fmi2Status, String) {
    (fmi2Status::fmi2Error, message)
}

// ---------------------------------------------------------------------------
// Inquiry, instantiation, logging
// ---------------------------------------------------------------------------

pub fn get_types_platform() -> fmi2String {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> fmi2String {
    VERSION.as_ptr()
}

/// # Safety
/// Arguments as in the FMI 2.0 standard: C strings NUL-terminated or NULL,
/// `functions` NULL or pointing to a valid `fmi2CallbackFunctions`.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, points to the importer's callback struct.
        let cb = unsafe { *functions };
        let fail = |name: &CStr, message: String| {
            call_logger(
                cb.logger,
                cb.componentEnvironment,
                name,
                fmi2Status::fmi2Error,
                &message,
            );
            std::ptr::null_mut()
        };
        if instance_name.is_null() {
            return fail(
                c"?",
                "fmi2Instantiate: argument instanceName is NULL".to_string(),
            );
        }
        // SAFETY: non-NULL C string from the importer.
        let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
        if name.is_empty() {
            return fail(
                c"?",
                "fmi2Instantiate: argument instanceName is empty".to_string(),
            );
        }
        if fmu_type != fmi2CoSimulation {
            return fail(
                &name,
                format!(
                    "fmi2Instantiate: fmuType {fmu_type} is not supported; {} provides CoSimulation (fmuType 1) only",
                    M::INFO.model_identifier
                ),
            );
        }
        let expected = crate::xml::guid(&M::INFO);
        if guid.is_null() {
            return fail(
                &name,
                format!("fmi2Instantiate: argument fmuGUID is NULL; expected {expected}"),
            );
        }
        // SAFETY: non-NULL C string from the importer.
        let given = unsafe { CStr::from_ptr(guid) }
            .to_string_lossy()
            .into_owned();
        if given != expected {
            return fail(
                &name,
                format!("fmi2Instantiate: fmuGUID {given} does not match this binary's {expected}; the modelDescription.xml belongs to another build"),
            );
        }
        let start = Values::from_table(M::INFO.variables);
        let inst = Box::new(Instance::<M> {
            magic: MAGIC,
            name,
            logger: cb.logger,
            env: cb.componentEnvironment,
            logging_on: logging_on != fmi2False,
            guid: expected,
            table: Table::new(M::INFO.variables),
            core: Instance::<M>::fresh_core(&start),
        });
        inst.log(fmi2Status::fmi2OK, "fmi2Instantiate: instance created");
        Box::into_raw(inst) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or a live component of this model; after the call it is freed.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    let status = unsafe { guard::<M>(c, Function::FreeInstance, |_| Ok(fmi2Status::fmi2OK)) };
    if status == fmi2Status::fmi2OK {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: guard verified c is a live instance of M; we take back
            // ownership of the Box created in instantiate.
            let mut inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
            inst.magic = 0;
            drop(inst);
        }));
    }
}

/// # Safety
/// `categories` is NULL or points to `n` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetDebugLogging;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            // SAFETY: forwarded contract.
            let cats = slice(f, "categories", categories, n).map_err(err)?;
            for &cat in cats {
                if cat.is_null() {
                    return Err(err(format!("{}: a category is NULL", f.name())));
                }
                // SAFETY: non-NULL C string.
                let cat = CStr::from_ptr(cat).to_string_lossy();
                if !LOG_CATEGORIES.iter().any(|(name, _)| *name == cat) {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(err(format!(
                        "{}: unknown log category '{cat}'; known: {}",
                        f.name(),
                        known.join(", ")
                    )));
                }
            }
            inst.logging_on = on != fmi2False;
            Ok(fmi2Status::fmi2OK)
        })
    }
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let f = Function::SetupExperiment;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if !start_time.is_finite() {
                return Err(err(format!(
                    "{}: startTime = {start_time} is not finite",
                    f.name()
                )));
            }
            let stop = if stop_time_defined != fmi2False {
                if !(stop_time.is_finite() && stop_time >= start_time) {
                    return Err(err(format!(
                        "{}: stopTime = {stop_time} must be finite and >= startTime = {start_time}",
                        f.name()
                    )));
                }
                Some(stop_time)
            } else {
                None
            };
            inst.core.start_time = start_time;
            inst.core.time = start_time;
            inst.core.stop_time = stop;
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        transition::<M>(
            c,
            Function::EnterInitializationMode,
            State::InitializationMode,
        )
    }
}

/// A body whose only effect is the state change to `to`.
///
/// # Safety
/// `c` is NULL or a live component of this model.
unsafe fn transition<M: Model>(c: fmi2Component, f: Function, to: State) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            inst.core.state = to;
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    let f = Function::ExitInitializationMode;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            // Values were range-checked when set; check again so that no
            // path (reset, deserialized state) can skip the check.
            for (vr, var) in M::INFO.variables.iter().enumerate() {
                let checked = match var.var_type() {
                    VarType::Real => var.check_real(inst.core.values.real(vr)),
                    VarType::Integer => var.check_integer(inst.core.values.integer(vr)),
                    VarType::Boolean => Ok(()),
                };
                checked.map_err(|m| err(format!("{}: {m}", f.name())))?;
            }
            // Initialize a copy, so a rejected parameter set loses nothing:
            // the instance stays in initialization mode with its values.
            let mut core = inst.core.clone();
            core.model
                .initialize(&mut core.values, core.start_time)
                .map_err(|e| err(format!("{}: {}", f.name(), e.message)))?;
            if let Some(m) = non_finite_output(&inst.table, M::INFO.variables, &core.values) {
                return Err(err(format!("{}: initialization gave {m}", f.name())));
            }
            core.state = State::StepComplete;
            core.time = core.start_time;
            let warnings = core.model.warnings();
            inst.core = core;
            inst.log(
                fmi2Status::fmi2OK,
                "fmi2ExitInitializationMode: initialized",
            );
            for w in &warnings {
                inst.log(
                    fmi2Status::fmi2Warning,
                    &format!("fmi2ExitInitializationMode: {w}"),
                );
            }
            Ok(if warnings.is_empty() {
                fmi2Status::fmi2OK
            } else {
                fmi2Status::fmi2Warning
            })
        })
    }
}

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { transition::<M>(c, Function::Terminate, State::Terminated) }
}

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, Function::Reset, |inst| {
            let start = Values::from_table(M::INFO.variables);
            inst.core = Instance::<M>::fresh_core(&start);
            Ok(fmi2Status::fmi2OK)
        })
    }
}

// ---------------------------------------------------------------------------
// Get and set
// ---------------------------------------------------------------------------

/// In initialization mode, outputs and calculated parameters are the ones
/// the current parameters and inputs give (FMI 2.0: initial unknowns are
/// computed on request): the model is initialized on a copy. `None` if
/// that fails; the failure is reported by fmi2ExitInitializationMode.
fn initial_values<M: Model>(core: &Core<M>) -> Option<Values> {
    let mut values = core.values.clone();
    let mut model = core.model.clone();
    model.initialize(&mut values, core.start_time).ok()?;
    Some(values)
}

/// How one FMI base type is read, checked and stored.
trait BaseType {
    /// The C type of the value arrays.
    type C: Copy;
    /// The type the values of this base type are held in.
    type Held: Copy;
    const TYPE: VarType;
    /// The held values of this base type, by value reference.
    fn column(values: &Values) -> &[Self::Held];
    fn to_c(held: Self::Held) -> Self::C;
    /// Whether `value` is in `range` (a [`SetRange`]): for a variable of
    /// this type and its range, whether it passes [`BaseType::check`],
    /// without its message.
    fn admits(range: SetRange, value: Self::C) -> bool;
    fn check(var: &Variable, value: Self::C) -> Result<(), String>;
    fn store(values: &mut Values, vr: usize, value: Self::C);
}

struct RealType;
struct IntegerType;
struct BooleanType;

impl BaseType for RealType {
    type C = fmi2Real;
    type Held = f64;
    const TYPE: VarType = VarType::Real;
    fn column(values: &Values) -> &[f64] {
        values.reals()
    }
    fn to_c(held: f64) -> fmi2Real {
        held
    }
    /// The test of [`Variable::check_real`] without its message (for a
    /// [`Slot`]'s range): finite and in the declared range (NaN fails
    /// every comparison, ±inf the finite bounds).
    fn admits((lo, hi): SetRange, value: fmi2Real) -> bool {
        value >= lo && value <= hi
    }
    fn check(var: &Variable, value: fmi2Real) -> Result<(), String> {
        var.check_real(value)
    }
    fn store(values: &mut Values, vr: usize, value: fmi2Real) {
        values.set_real(vr, value);
    }
}

impl BaseType for IntegerType {
    type C = fmi2Integer;
    type Held = i32;
    const TYPE: VarType = VarType::Integer;
    fn column(values: &Values) -> &[i32] {
        values.integers()
    }
    fn to_c(held: i32) -> fmi2Integer {
        held
    }
    fn admits(range: SetRange, value: fmi2Integer) -> bool {
        RealType::admits(range, f64::from(value))
    }
    fn check(var: &Variable, value: fmi2Integer) -> Result<(), String> {
        var.check_integer(value)
    }
    fn store(values: &mut Values, vr: usize, value: fmi2Integer) {
        values.set_integer(vr, value);
    }
}

impl BaseType for BooleanType {
    type C = fmi2Boolean;
    type Held = bool;
    const TYPE: VarType = VarType::Boolean;
    fn column(values: &Values) -> &[bool] {
        values.booleans()
    }
    fn to_c(held: bool) -> fmi2Boolean {
        if held {
            fmi2True
        } else {
            fmi2False
        }
    }
    fn admits((lo, hi): SetRange, _value: fmi2Boolean) -> bool {
        lo <= hi
    }
    fn check(_var: &Variable, _value: fmi2Boolean) -> Result<(), String> {
        Ok(())
    }
    fn store(values: &mut Values, vr: usize, value: fmi2Boolean) {
        values.set_boolean(vr, value != fmi2False);
    }
}

/// Shared body of fmi2GetReal/Integer/Boolean.
///
/// # Safety
/// `vr` and `value` are NULL or point to `n` elements (`value` writable).
unsafe fn get_values<M: Model, B: BaseType>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut B::C,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            let vrs = slice(f, "vr[]", vr, n).map_err(err)?;
            let out = slice_mut(f, "value[]", value, n).map_err(err)?;
            let loaded = if inst.core.state == State::InitializationMode && n > 0 {
                load_initial::<M, B>(inst, vrs, out)
            } else {
                load_values::<B>(&inst.table.types, &inst.core.values, vrs, out)
            };
            match loaded {
                Ok(()) => Ok(fmi2Status::fmi2OK),
                Err(r) => Err(err(inst.variable_error(f, r, B::TYPE))),
            }
        })
    }
}

/// [`load_values`] in initialization mode: from the values the current
/// parameters and inputs give ([`initial_values`]; the instance's own if
/// initialization fails).
#[cold]
fn load_initial<M: Model, B: BaseType>(
    inst: &Instance<M>,
    vrs: &[fmi2ValueReference],
    out: &mut [B::C],
) -> Result<(), fmi2ValueReference> {
    let initial = initial_values(&inst.core);
    let values = initial.as_ref().unwrap_or(&inst.core.values);
    load_values::<B>(&inst.table.types, values, vrs, out)
}

/// `values` of `vrs` into `out` (as many as both have); the first value
/// reference that is not a variable of type `B` stops it. (A function of
/// its own: its references do not alias, so the tables' addresses are
/// loaded once, not at every value.)
#[inline]
fn load_values<B: BaseType>(
    types: &[VarType],
    values: &Values,
    vrs: &[fmi2ValueReference],
    out: &mut [B::C],
) -> Result<(), fmi2ValueReference> {
    // The column is as long as the table (Values::from_table), so a value
    // reference found in the table indexes it without a second check.
    let column = &B::column(values)[..types.len()];
    for (slot, &r) in out.iter_mut().zip(vrs) {
        let i = r as usize;
        match types.get(i) {
            Some(&ty) if ty == B::TYPE => *slot = B::to_c(column[i]),
            _ => return Err(r),
        }
    }
    Ok(())
}

/// Shared body of fmi2SetReal/Integer/Boolean: every value is checked
/// before any is stored, so a rejected call changes nothing.
///
/// # Safety
/// `vr` and `value` are NULL or point to `n` elements.
unsafe fn set_values<M: Model, B: BaseType>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const B::C,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            let vrs = slice(f, "vr[]", vr, n).map_err(err)?;
            let vals = slice(f, "value[]", value, n).map_err(err)?;
            let ranges = &inst.table.set_ranges[B::TYPE as usize][Settable::phase(inst.core.state)];
            if let Some(i) = first_refused::<B>(ranges, vrs, vals) {
                return Err(err(refused::<M, B>(inst, f, vrs[i], vals[i])));
            }
            store_values::<B>(&mut inst.core.values, vrs, vals);
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// The index of the first of `vrs` (with its value in `vals`) that may not
/// be set now, by the `ranges` of type `B` in the current phase: not a
/// variable of type `B`, not settable now, or its value out of range (one
/// test for all three; [`refused`] tells which). (A function of its own,
/// as [`load_values`].)
#[inline]
fn first_refused<B: BaseType>(
    ranges: &[SetRange],
    vrs: &[fmi2ValueReference],
    vals: &[B::C],
) -> Option<usize> {
    vrs.iter().zip(vals).position(|(&r, &v)| {
        !ranges
            .get(r as usize)
            .is_some_and(|&range| B::admits(range, v))
    })
}

/// Stores `vals` at `vrs` (checked by [`first_refused`]).
#[inline]
fn store_values<B: BaseType>(values: &mut Values, vrs: &[fmi2ValueReference], vals: &[B::C]) {
    for (&r, &v) in vrs.iter().zip(vals) {
        B::store(values, r as usize, v);
    }
}

/// Why fmi2Set* refuses `value` for `vr` ([`first_refused`]'s find): the
/// function and the variable, or that there is no variable of type `B`
/// with that value reference.
#[cold]
#[inline(never)]
fn refused<M: Model, B: BaseType>(
    inst: &Instance<M>,
    f: Function,
    vr: fmi2ValueReference,
    value: B::C,
) -> String {
    match inst.table.types.get(vr as usize) {
        Some(&ty) if ty == B::TYPE => refusal::<M, B>(inst, f, vr, value),
        _ => inst.variable_error(f, vr, B::TYPE),
    }
}

/// Why fmi2Set* refuses `value` for `vr` (a variable of type `B` that the
/// table found not settable now or the value out of its range): the
/// function, the variable and its allowed range.
#[cold]
fn refusal<M: Model, B: BaseType>(
    inst: &Instance<M>,
    f: Function,
    vr: fmi2ValueReference,
    value: B::C,
) -> String {
    let var = match inst.variable(f, vr, B::TYPE) {
        Ok(var) => var,
        Err(message) => return message,
    };
    if let Err(message) = inst.check_settable(f, vr, var) {
        return message;
    }
    match B::check(var, value) {
        Err(message) => format!("{}: {message}", f.name()),
        Ok(()) => format!("{}: variable '{}' (vr {vr}) refused", f.name(), var.name),
    }
}

/// # Safety
/// FMI 2.0 contract for fmi2GetReal.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_values::<M, RealType>(c, Function::GetReal, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2GetInteger.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_values::<M, IntegerType>(c, Function::GetInteger, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2GetBoolean.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_values::<M, BooleanType>(c, Function::GetBoolean, vr, n, value) }
}

/// Shared body of fmi2GetString/SetString: the skytop FMUs have no String
/// variables, so an empty request succeeds and any other is an error
/// naming the first value reference.
///
/// # Safety
/// `vr` and `value` are NULL or point to `n` elements.
unsafe fn no_strings<M: Model>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |_| {
            let vrs = slice(f, "vr[]", vr, n).map_err(err)?;
            slice(f, "value[]", value, n).map_err(err)?;
            match vrs.first() {
                None => Ok(fmi2Status::fmi2OK),
                Some(&r) => Err(err(format!(
                    "{}: this FMU has no String variables (vr {r})",
                    f.name()
                ))),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 contract for fmi2GetString.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_strings::<M>(c, Function::GetString, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2SetReal.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_values::<M, RealType>(c, Function::SetReal, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2SetInteger.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_values::<M, IntegerType>(c, Function::SetInteger, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2SetBoolean.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_values::<M, BooleanType>(c, Function::SetBoolean, vr, n, value) }
}

/// # Safety
/// FMI 2.0 contract for fmi2SetString.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_strings::<M>(c, Function::SetString, vr, n, value) }
}

// ---------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------

fn serialize_core<M: Model>(core: &Core<M>, guid: &str) -> Result<Vec<u8>, String> {
    let mut bytes = STATE_HEADER.to_vec();
    bytes.extend_from_slice(guid.as_bytes());
    let body =
        postcard::to_allocvec(core).map_err(|e| format!("cannot serialize the state: {e}"))?;
    bytes.extend_from_slice(&body);
    let hash = fnv1a(&bytes);
    bytes.extend_from_slice(&hash.to_le_bytes());
    Ok(bytes)
}

fn deserialize_core<M: Model>(bytes: &[u8], guid: &str) -> Result<Core<M>, String> {
    let head_len = STATE_HEADER.len() + guid.len();
    if bytes.len() < head_len + 8 || &bytes[..STATE_HEADER.len()] != STATE_HEADER {
        return Err("the bytes are not a serialized skytop FMU state".to_string());
    }
    if &bytes[STATE_HEADER.len()..head_len] != guid.as_bytes() {
        return Err(format!(
            "the serialized state belongs to another model or build (expected GUID {guid})"
        ));
    }
    let (data, hash) = bytes.split_at(bytes.len() - 8);
    if hash != fnv1a(data).to_le_bytes() {
        return Err(format!(
            "the serialized state is corrupt: its checksum does not match its {} bytes (truncated, extended or altered)",
            bytes.len()
        ));
    }
    let core: Core<M> = postcard::from_bytes(&data[head_len..])
        .map_err(|e| format!("the serialized state is corrupt: {e}"))?;
    if core.values.len() != M::INFO.variables.len() {
        return Err("the serialized state has a different variable table".to_string());
    }
    check_settable_values(M::INFO.variables, &core.values)
        .map_err(|m| format!("the serialized state holds {m}"))?;
    Ok(core)
}

/// Checks the values of the variables that fmi2Set* may set (parameters
/// and inputs) against their declared ranges: what fmi2Set* admitted,
/// and so what any state this model made holds. A deserialized state is
/// checked once here, so that fmi2SetFMUstate and fmi2DoStep can trust it.
fn check_settable_values(variables: &[Variable], values: &Values) -> Result<(), String> {
    let settable =
        (0..variables.len()).filter(|&vr| Settable::of(&variables[vr]) != Settable::Never);
    values.check_declared(variables, settable)
}

/// # Safety
/// `state` is NULL or points to an `fmi2FMUstate` that is NULL or was made
/// by this model's fmi2GetFMUstate / fmi2DeSerializeFMUstate.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::GetFMUstate;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if state.is_null() {
                return Err(err(format!("{}: argument FMUstate is NULL", f.name())));
            }
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(inst.core.clone())) as fmi2FMUstate;
            } else {
                // Overwrite the state the importer handed back for reuse,
                // in its own memory.
                (*(*state as *mut Core<M>)).clone_from(&inst.core);
            }
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// The state's values need no check: a state made by fmi2GetFMUstate holds
/// values fmi2Set* admitted, one made by fmi2DeSerializeFMUstate was
/// checked there ([`check_settable_values`]).
///
/// # Safety
/// `state` is NULL or a state made by this model.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let f = Function::SetFMUstate;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if state.is_null() {
                return Err(err(format!("{}: argument FMUstate is NULL", f.name())));
            }
            inst.core.clone_from(&*(state as *const Core<M>));
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `state` is NULL or points to an `fmi2FMUstate` that is NULL or made by
/// this model.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::FreeFMUstate;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |_| {
            if state.is_null() {
                return Err(err(format!("{}: argument FMUstate is NULL", f.name())));
            }
            if !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Core<M>));
                *state = std::ptr::null_mut();
            }
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `state` is NULL or a state made by this model; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let f = Function::SerializedFMUstateSize;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if state.is_null() || size.is_null() {
                return Err(err(format!(
                    "{}: argument FMUstate or size is NULL",
                    f.name()
                )));
            }
            let bytes = serialize_core(&*(state as *const Core<M>), &inst.guid)
                .map_err(|m| err(format!("{}: {m}", f.name())))?;
            *size = bytes.len();
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `state` is NULL or a state made by this model; `bytes` NULL or `size`
/// writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = Function::SerializeFMUstate;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if state.is_null() {
                return Err(err(format!("{}: argument FMUstate is NULL", f.name())));
            }
            let data = serialize_core(&*(state as *const Core<M>), &inst.guid)
                .map_err(|m| err(format!("{}: {m}", f.name())))?;
            if size < data.len() {
                return Err(err(format!(
                    "{}: buffer of {size} bytes is too small; fmi2SerializedFMUstateSize gives {}",
                    f.name(),
                    data.len()
                )));
            }
            let out = slice_mut(f, "serializedState", bytes as *mut u8, data.len()).map_err(err)?;
            out.copy_from_slice(&data);
            Ok(fmi2Status::fmi2OK)
        })
    }
}

/// # Safety
/// `bytes` NULL or `size` readable bytes; `state` NULL or pointing to an
/// `fmi2FMUstate` that is NULL or made by this model.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Function::DeSerializeFMUstate;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if state.is_null() {
                return Err(err(format!("{}: argument FMUstate is NULL", f.name())));
            }
            let data = slice(f, "serializedState", bytes as *const u8, size).map_err(err)?;
            let core = deserialize_core::<M>(data, &inst.guid)
                .map_err(|m| err(format!("{}: {m}", f.name())))?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(core)) as fmi2FMUstate;
            } else {
                *(*state as *mut Core<M>) = core;
            }
            Ok(fmi2Status::fmi2OK)
        })
    }
}

// ---------------------------------------------------------------------------
// Unsupported optional functions
// ---------------------------------------------------------------------------

fn unsupported<M: Model>(c: fmi2Component, f: Function, why: &'static str) -> fmi2Status {
    // SAFETY: callers pass the component they were given; guard checks it.
    unsafe {
        guard::<M>(c, f, |_| {
            Err(err(format!("{}: not supported ({why})", f.name())))
        })
    }
}

/// Not provided (`providesDirectionalDerivative` is false).
pub fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    unsupported::<M>(
        c,
        Function::GetDirectionalDerivative,
        "providesDirectionalDerivative=\"false\"",
    )
}

/// Not provided (`canInterpolateInputs` is false).
pub fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsupported::<M>(
        c,
        Function::SetRealInputDerivatives,
        "canInterpolateInputs=\"false\"",
    )
}

/// Not provided (`maxOutputDerivativeOrder` is 0).
pub fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsupported::<M>(
        c,
        Function::GetRealOutputDerivatives,
        "maxOutputDerivativeOrder=\"0\"",
    )
}

/// fmi2DoStep is synchronous, so there is never a step to cancel.
pub fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsupported::<M>(c, Function::CancelStep, "fmi2DoStep is synchronous")
}

// ---------------------------------------------------------------------------
// Stepping
// ---------------------------------------------------------------------------

/// The first Real output that is not finite, as "name = value (not
/// finite; ...)": a model whose inputs or parameters carry it out of the
/// range of f64 (an input of 1e308 through a gain) must not report it as a
/// result.
#[inline]
fn non_finite_output(table: &Table, variables: &[Variable], values: &Values) -> Option<String> {
    // All finite, each run without a branch per value (0·x is ±0 for a
    // finite x, NaN for ±∞ and NaN); the first that is not, only then.
    let reals = values.reals();
    let finite = |run: &std::ops::Range<usize>| {
        reals[run.clone()]
            .iter()
            .fold(true, |all, &x| all & (0.0 * x == 0.0))
    };
    if table.real_outputs.iter().all(finite) {
        return None;
    }
    first_non_finite(table, variables, reals)
}

#[cold]
fn first_non_finite(table: &Table, variables: &[Variable], reals: &[f64]) -> Option<String> {
    let vr = table
        .real_outputs
        .iter()
        .flat_map(|run| run.clone())
        .find(|&vr| !reals[vr].is_finite())?;
    Some(format!(
        "output '{}' = {}, not finite (an input or parameter beyond what the model can compute with)",
        variables[vr].name,
        reals[vr]
    ))
}

/// Tolerance on the communication point: the master's time may differ from
/// the instance's by rounding only.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// # Safety
/// `c` is NULL or a live component of this model.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_state_prior: fmi2Boolean,
) -> fmi2Status {
    let f = Function::DoStep;
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            // Positive and finite in two comparisons (NaN fails both).
            if !(h > 0.0 && h <= f64::MAX) {
                return Err(bad_step_size(f, h));
            }
            // Within the tolerance of the instance time (a NaN or infinite
            // t fails the comparison).
            let on_time = (t - inst.core.time).abs() <= time_tolerance(inst.core.time);
            if !on_time {
                return Err(off_time(f, t, inst.core.time));
            }
            let core = &mut inst.core;
            match core.model.do_step(&mut core.values, t, h) {
                Ok(()) => {
                    if let Some(m) = non_finite_output(&inst.table, M::INFO.variables, &core.values)
                    {
                        core.state = State::Error;
                        return Err(non_finite_step(f, t, m));
                    }
                    core.time = t + h;
                    Ok(fmi2Status::fmi2OK)
                }
                Err(e) => Err(step_refused(&mut core.state, f, t, e)),
            }
        })
    }
}

/// fmi2DoStep's refusal of a step size that is not positive and finite
/// (the messages out of line, as [`illegal_call`]).
#[cold]
#[inline(never)]
fn bad_step_size(f: Function, h: f64) -> (fmi2Status, String) {
    err(format!(
        "{}: communicationStepSize = {h} must be positive and finite",
        f.name()
    ))
}

/// fmi2DoStep's refusal of a communication point off the instance time.
#[cold]
#[inline(never)]
fn off_time(f: Function, t: f64, time: f64) -> (fmi2Status, String) {
    err(format!(
        "{}: currentCommunicationPoint = {t} does not match the instance time {time}",
        f.name()
    ))
}

/// fmi2DoStep's error after a step that gave an output that is not finite
/// (`m`, from [`non_finite_output`]).
#[cold]
#[inline(never)]
fn non_finite_step(f: Function, t: f64, m: String) -> (fmi2Status, String) {
    err(format!(
        "{}: step from t = {t} gave {m}; the instance is now in the error state",
        f.name()
    ))
}

/// fmi2DoStep's answer to a step the model refused: fmi2Discard (the
/// instance in `StepFailed`) or fmi2Error (in `Error`).
#[cold]
#[inline(never)]
fn step_refused(state: &mut State, f: Function, t: f64, e: ModelError) -> (fmi2Status, String) {
    if e.discard {
        *state = State::StepFailed;
        (
            fmi2Status::fmi2Discard,
            format!("{}: step from t = {t} rejected: {}", f.name(), e.message),
        )
    } else {
        *state = State::Error;
        err(format!(
            "{}: step from t = {t} failed: {}",
            f.name(),
            e.message
        ))
    }
}

/// Shared body of the fmi2Get*Status functions: `answer` gives the value
/// for a status kind this synchronous slave can report, or `None`
/// (fmi2Discard: the kind is not available).
///
/// # Safety
/// `value` NULL or writable.
unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    f: Function,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>) -> Option<T>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guard::<M>(c, f, |inst| {
            if value.is_null() {
                return Err(err(format!("{}: argument value is NULL", f.name())));
            }
            match answer(inst) {
                Some(v) => {
                    *value = v;
                    Ok(fmi2Status::fmi2OK)
                }
                None => Err((
                    fmi2Status::fmi2Discard,
                    format!(
                        "{}: status kind {kind} is not available (fmi2DoStep is synchronous)",
                        f.name()
                    ),
                )),
            }
        })
    }
}

/// # Safety
/// `value` NULL or writable.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query::<M, _>(c, Function::GetStatus, kind, value, |_| None) }
}

/// # Safety
/// `value` NULL or writable.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query::<M, _>(c, Function::GetRealStatus, kind, value, |inst| {
            (kind == fmi2LastSuccessfulTime).then_some(inst.core.time)
        })
    }
}

/// # Safety
/// `value` NULL or writable.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query::<M, _>(c, Function::GetIntegerStatus, kind, value, |_| None) }
}

/// # Safety
/// `value` NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        // The slave never asks to end the simulation early.
        status_query::<M, _>(c, Function::GetBooleanStatus, kind, value, |_| {
            (kind == fmi2Terminated).then_some(fmi2False)
        })
    }
}

/// # Safety
/// `value` NULL or writable.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { status_query::<M, _>(c, Function::GetStringStatus, kind, value, |_| None) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The non-finite check over the Real outputs in runs of consecutive
    /// value references: each output's ±∞ or NaN found and named, in every
    /// position of every run; the other variables' values not looked at.
    #[test]
    fn every_non_finite_output_is_found() {
        let table = [
            Variable::output("a"),
            Variable::output("b"),
            Variable::input("u", 0.0),
            Variable::output("c"),
            Variable::output("d"),
            Variable::output("e"),
            Variable::parameter("p", 1.0),
            Variable::output("f"),
            Variable::integer_parameter("n", 1),
            Variable::output("g"),
        ];
        let t = Table::new(&table);
        assert_eq!(t.real_outputs.as_ref(), [0..2, 3..6, 7..8, 9..10]);
        let mut values = Values::from_table(&table);
        assert_eq!(non_finite_output(&t, &table, &values), None);
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            for (vr, var) in table.iter().enumerate() {
                let mut v = values.clone();
                v.set_real(vr, bad);
                let found = non_finite_output(&t, &table, &v);
                if var.causality == Causality::Output {
                    let m = found.unwrap_or_else(|| panic!("{} = {bad} not found", var.name));
                    assert!(m.starts_with(&format!("output '{}' = ", var.name)), "{m}");
                } else {
                    assert_eq!(found, None, "{} is not an output", var.name);
                }
            }
        }
        values.set_real(1usize, f64::MAX);
        assert_eq!(non_finite_output(&t, &table, &values), None);
    }

    /// The table's range test is `check_real`'s, on the edges of every
    /// kind of range.
    #[test]
    fn slot_admits_exactly_what_check_real_accepts() {
        let (vars, values) = crate::variables::range_edge_cases();
        for var in &vars {
            let slot = Slot::new(var);
            let range = (slot.lo, slot.hi);
            for &x in &values {
                assert_eq!(
                    RealType::admits(range, x),
                    var.check_real(x).is_ok(),
                    "{} = {x}",
                    var.name
                );
            }
            for i in [i32::MIN, -2, -1, 0, 1, 2, i32::MAX] {
                assert_eq!(
                    IntegerType::admits(range, i),
                    var.check_integer(i).is_ok(),
                    "{} = {i}",
                    var.name
                );
            }
        }
    }

    /// The table's settability is FMI 2.0's, for every causality and
    /// variability in every state.
    #[test]
    fn settable_follows_causality_variability_and_state() {
        use Causality as C;
        use Variability as V;
        let states = State::ALL;
        for (causality, variability, expected) in [
            (
                C::Parameter,
                V::Fixed,
                [true, true, false, false, false, false],
            ),
            (C::Parameter, V::Tunable, [true; 6]),
            (C::Parameter, V::Constant, [false; 6]),
            (C::Input, V::Continuous, [true; 6]),
            (C::Input, V::Discrete, [true; 6]),
            (C::Output, V::Continuous, [false; 6]),
            (C::CalculatedParameter, V::Fixed, [false; 6]),
            (C::Local, V::Continuous, [false; 6]),
        ] {
            let mut var = Variable::input("x", 0.0);
            var.causality = causality;
            var.variability = variability;
            let s = Settable::of(&var);
            for (state, want) in states.iter().zip(expected) {
                assert_eq!(
                    s.allows(*state),
                    want,
                    "{causality:?} {variability:?} {state:?}"
                );
            }
        }
    }
}
