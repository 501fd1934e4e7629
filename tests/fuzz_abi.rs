//! A bounded fuzzer of the C ABI of every FMU of the registry
//! (`skytop::registry::FMUS`): seeded random sequences of FMI 2.0 calls
//! (proptest, which shrinks a failing sequence to a minimal one) over all
//! 34 co-simulation functions of the packaged binaries, with valid and
//! invalid instances, value references, values (NaN, ±inf, out of range),
//! communication points and steps, NULL pointers, FMU states made by the
//! FMU, serialized, truncated, bit-flipped or foreign. Each call is checked
//! against a model of the FMI 2.0 co-simulation state machine written here
//! from the standard's table (section 4.2.4):
//!
//! * the host survives and every call returns a valid fmi2Status, never
//!   fmi2Fatal or fmi2Pending;
//! * a call not allowed in the instance's state returns fmi2Error, logs
//!   "illegal call sequence" and changes nothing (every variable and the
//!   time read before and after are bit-identical);
//! * an allowed call gives the outcome the standard and the variable
//!   table predict (a bad argument is fmi2Error and changes nothing), and
//!   the state it moves to; every fmi2Error and fmi2Discard is logged
//!   naming the function;
//! * an instance in any state, the error state included, can be freed;
//! * after a successful step every Real output is finite, and the time is
//!   the sum of the steps.
//!
//! CI runs `SKYTOP_FUZZ_CASES` sequences per FMU (default 256) of up to
//! `SKYTOP_FUZZ_CALLS` calls (default 200) from the seed `SKYTOP_FUZZ_SEED`
//! (default 1), so every CI run runs the same sequences, then the seed
//! corpus: the sequences of `corpus()` and the seeds proptest recorded in
//! `tests/fuzz_abi.proptest-regressions` for failures found before. A long
//! run: `SKYTOP_FUZZ_CASES=100000 SKYTOP_FUZZ_SEED=$RANDOM cargo test
//! --release --test fuzz_abi -- --nocapture` (a failure's seed is appended
//! to the regressions file: commit it).

mod raw_log;

use std::ffi::{c_char, c_int, CStr, CString};
use std::path::PathBuf;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi2::abi::{
    fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2String, fmi2ValueReference,
};
use fmi2::{Causality, Start, VarType, Variability, Variable};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, TestRng, TestRunner};
use skytop::registry::{FmuEntry, FMUS};

// ---------------------------------------------------------------------------
// The binary: the 34 functions, each returning the raw status integer.
// ---------------------------------------------------------------------------

type C = fmi2Component;
type Vr = fmi2ValueReference;
type Status = c_int;

#[allow(clippy::type_complexity)]
struct Api {
    types_platform: unsafe extern "C" fn() -> fmi2String,
    version: unsafe extern "C" fn() -> fmi2String,
    set_debug_logging: unsafe extern "C" fn(C, c_int, usize, *const fmi2String) -> Status,
    instantiate: unsafe extern "C" fn(
        fmi2String,
        c_int,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        c_int,
        c_int,
    ) -> C,
    free_instance: unsafe extern "C" fn(C),
    setup: unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> Status,
    enter: unsafe extern "C" fn(C) -> Status,
    exit: unsafe extern "C" fn(C) -> Status,
    terminate: unsafe extern "C" fn(C) -> Status,
    reset: unsafe extern "C" fn(C) -> Status,
    get_real: unsafe extern "C" fn(C, *const Vr, usize, *mut f64) -> Status,
    get_integer: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> Status,
    get_boolean: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> Status,
    get_string: unsafe extern "C" fn(C, *const Vr, usize, *mut fmi2String) -> Status,
    set_real: unsafe extern "C" fn(C, *const Vr, usize, *const f64) -> Status,
    set_integer: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> Status,
    set_boolean: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> Status,
    set_string: unsafe extern "C" fn(C, *const Vr, usize, *const fmi2String) -> Status,
    get_state: unsafe extern "C" fn(C, *mut fmi2FMUstate) -> Status,
    set_state: unsafe extern "C" fn(C, fmi2FMUstate) -> Status,
    free_state: unsafe extern "C" fn(C, *mut fmi2FMUstate) -> Status,
    state_size: unsafe extern "C" fn(C, fmi2FMUstate, *mut usize) -> Status,
    serialize: unsafe extern "C" fn(C, fmi2FMUstate, *mut c_char, usize) -> Status,
    deserialize: unsafe extern "C" fn(C, *const c_char, usize, *mut fmi2FMUstate) -> Status,
    directional:
        unsafe extern "C" fn(C, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> Status,
    input_derivatives:
        unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *const f64) -> Status,
    output_derivatives: unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *mut f64) -> Status,
    do_step: unsafe extern "C" fn(C, f64, f64, c_int) -> Status,
    cancel_step: unsafe extern "C" fn(C) -> Status,
    get_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> Status,
    get_real_status: unsafe extern "C" fn(C, c_int, *mut f64) -> Status,
    get_integer_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> Status,
    get_boolean_status: unsafe extern "C" fn(C, c_int, *mut c_int) -> Status,
    get_string_status: unsafe extern "C" fn(C, c_int, *mut fmi2String) -> Status,
}

/// One packaged FMU's binary, loaded, with a logger collecting messages.
struct Binary {
    entry: &'static FmuEntry,
    api: Api,
    log: Box<Mutex<Vec<String>>>,
    _env: Box<raw_log::SinkEnv>,
    callbacks: Box<fmi2CallbackFunctions>,
    guid: CString,
    _lib: libloading::Library,
    _dir: tempfile::TempDir,
}

impl Binary {
    fn load(fmu: &std::path::Path, entry: &'static FmuEntry) -> Self {
        let model = skytop::fmu::Fmu::load(fmu).unwrap();
        let id = entry.model_identifier();
        let dir = tempfile::tempdir().unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        zip.extract(dir.path()).unwrap();
        let so = dir.path().join(format!("binaries/linux64/{id}.so"));
        // SAFETY: our own FMU binary; it runs no code at load time beyond Rust's std set-up.
        let lib = unsafe { libloading::Library::new(&so) }.unwrap();
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the FMI 2.0 function of this name has the field's signature.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }.unwrap()
            };
        }
        let api = Api {
            types_platform: sym!("fmi2GetTypesPlatform"),
            version: sym!("fmi2GetVersion"),
            set_debug_logging: sym!("fmi2SetDebugLogging"),
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            setup: sym!("fmi2SetupExperiment"),
            enter: sym!("fmi2EnterInitializationMode"),
            exit: sym!("fmi2ExitInitializationMode"),
            terminate: sym!("fmi2Terminate"),
            reset: sym!("fmi2Reset"),
            get_real: sym!("fmi2GetReal"),
            get_integer: sym!("fmi2GetInteger"),
            get_boolean: sym!("fmi2GetBoolean"),
            get_string: sym!("fmi2GetString"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            set_boolean: sym!("fmi2SetBoolean"),
            set_string: sym!("fmi2SetString"),
            get_state: sym!("fmi2GetFMUstate"),
            set_state: sym!("fmi2SetFMUstate"),
            free_state: sym!("fmi2FreeFMUstate"),
            state_size: sym!("fmi2SerializedFMUstateSize"),
            serialize: sym!("fmi2SerializeFMUstate"),
            deserialize: sym!("fmi2DeSerializeFMUstate"),
            directional: sym!("fmi2GetDirectionalDerivative"),
            input_derivatives: sym!("fmi2SetRealInputDerivatives"),
            output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
            do_step: sym!("fmi2DoStep"),
            cancel_step: sym!("fmi2CancelStep"),
            get_status: sym!("fmi2GetStatus"),
            get_real_status: sym!("fmi2GetRealStatus"),
            get_integer_status: sym!("fmi2GetIntegerStatus"),
            get_boolean_status: sym!("fmi2GetBooleanStatus"),
            get_string_status: sym!("fmi2GetStringStatus"),
        };
        let (log, env, callbacks) = raw_log::collector();
        let guid = CString::new(model.model_description().guid.clone()).unwrap();
        Binary {
            entry,
            api,
            log,
            _env: env,
            callbacks,
            guid,
            _lib: lib,
            _dir: dir,
        }
    }

    fn vars(&self) -> &'static [Variable] {
        self.entry.info.variables
    }

    fn log_len(&self) -> usize {
        self.log.lock().unwrap().len()
    }

    fn log_since(&self, n: usize) -> Vec<String> {
        self.log.lock().unwrap()[n..].to_vec()
    }
}

// ---------------------------------------------------------------------------
// The calls a sequence is made of.
// ---------------------------------------------------------------------------

/// A Real value, resolved against the variable it is set on.
#[derive(Clone, Debug)]
enum RealV {
    Start,
    /// In the declared range (or around the start value), at this fraction.
    InRange(f64),
    Nan,
    Inf(bool),
    Huge(bool),
    Any(f64),
}

#[derive(Clone, Debug)]
enum IntV {
    Start,
    InRange(f64),
    Small(i32),
    Extreme(bool),
}

/// Which of the array arguments is NULL (with a non-zero length).
#[derive(Clone, Copy, Debug)]
enum Ptrs {
    Valid,
    NullVr,
    NullValue,
}

/// Bytes handed to fmi2DeSerializeFMUstate.
#[derive(Clone, Debug)]
enum Blob {
    /// A state this sequence serialized (any instance of the same FMU).
    Valid(u8),
    Truncated(u8, f64),
    Flipped(u8, usize, u8),
    /// A valid state with bytes appended.
    Extended(u8, Vec<u8>),
    /// A valid state whose GUID is changed.
    Foreign(u8),
    Garbage(Vec<u8>),
    NullWithLength,
}

#[derive(Clone, Copy, Debug)]
enum At {
    Now,
    /// Off by this fraction of the layer's tolerance (1e-9 relative).
    Rounded(f64),
    Off(f64),
    Nan,
}

#[derive(Clone, Copy, Debug)]
enum Step {
    Good(f64),
    Zero,
    Negative,
    Nan,
    Inf,
}

/// The instance a call goes to: `live[i % live.len()]`, or NULL for
/// `NULL_TARGET` (and when none is live).
type Target = u8;
const NULL_TARGET: Target = 9;

#[derive(Clone, Debug)]
enum Call {
    Inquiry,
    Instantiate {
        name: u8,
        guid: u8,
        kind: c_int,
        null_callbacks: bool,
        logging: bool,
    },
    Free(Target),
    DebugLogging(Target, bool, u8),
    Setup(Target, u8, f64, Option<f64>),
    Enter(Target),
    Exit(Target),
    Terminate(Target),
    Reset(Target),
    GetReal(Target, Vec<u32>, Ptrs),
    GetInteger(Target, Vec<u32>, Ptrs),
    GetBoolean(Target, Vec<u32>, Ptrs),
    GetString(Target, Vec<u32>, Ptrs),
    SetReal(Target, Vec<(u32, RealV)>, Ptrs),
    SetInteger(Target, Vec<(u32, IntV)>, Ptrs),
    SetBoolean(Target, Vec<(u32, c_int)>, Ptrs),
    SetString(Target, Vec<(u32, u8)>, Ptrs),
    /// Into a new state, or over state `i` (handed back for reuse).
    GetState(Target, Option<u8>),
    /// State `i`, or NULL.
    SetState(Target, Option<u8>),
    /// State `i`, or a NULL argument.
    FreeState(Target, Option<u8>),
    StateSize(Target, Option<u8>, bool),
    /// State `i` (or NULL) into a buffer of the size it needs plus `delta`
    /// (NULL buffer for `i8::MIN`).
    Serialize(Target, Option<u8>, i8),
    /// Into a new state, or over state `i`.
    Deserialize(Target, Blob, Option<u8>),
    Unsupported(Target, u8),
    DoStep(Target, At, Step),
    CancelStep(Target),
    Status(Target, u8, c_int, bool),
}

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![20 => 0u8..2, 1 => Just(NULL_TARGET)]
}

fn ptrs() -> impl Strategy<Value = Ptrs> {
    prop_oneof![20 => Just(Ptrs::Valid), 1 => Just(Ptrs::NullVr), 1 => Just(Ptrs::NullValue)]
}

fn real_v() -> impl Strategy<Value = RealV> {
    prop_oneof![
        4 => Just(RealV::Start),
        8 => (0.0..=1.0f64).prop_map(RealV::InRange),
        1 => Just(RealV::Nan),
        1 => any::<bool>().prop_map(RealV::Inf),
        1 => any::<bool>().prop_map(RealV::Huge),
        1 => any::<f64>().prop_map(RealV::Any),
    ]
}

fn int_v() -> impl Strategy<Value = IntV> {
    prop_oneof![
        3 => Just(IntV::Start),
        6 => (0.0..=1.0f64).prop_map(IntV::InRange),
        2 => (-3..6).prop_map(IntV::Small),
        1 => any::<bool>().prop_map(IntV::Extreme),
    ]
}

fn blob() -> impl Strategy<Value = Blob> {
    prop_oneof![
        6 => any::<u8>().prop_map(Blob::Valid),
        2 => (any::<u8>(), 0.0..1.0f64).prop_map(|(i, f)| Blob::Truncated(i, f)),
        4 => (any::<u8>(), any::<usize>(), 0u8..8).prop_map(|(i, p, b)| Blob::Flipped(i, p, b)),
        1 => (any::<u8>(), vec(any::<u8>(), 1..16)).prop_map(|(i, v)| Blob::Extended(i, v)),
        1 => any::<u8>().prop_map(Blob::Foreign),
        1 => vec(any::<u8>(), 0..64).prop_map(Blob::Garbage),
        1 => Just(Blob::NullWithLength),
    ]
}

/// Calls on an FMU with `n_vars` variables, of which `inputs` are the
/// inputs' value references (half the value references drawn, so that
/// sequences step with inputs changed more often than with parameter sets
/// the model refuses to initialize with).
fn call(n_vars: u32, inputs: Vec<u32>) -> impl Strategy<Value = Call> {
    let vr = move || prop_oneof![0..n_vars + 3, proptest::sample::select(inputs.clone())];
    let vrs = {
        let vr = vr.clone();
        move || vec(vr(), 0..4)
    };
    let index = || proptest::option::weighted(0.9, any::<u8>());
    prop_oneof![
        2 => Just(Call::Inquiry),
        6 => (
            prop_oneof![12 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8)],
            prop_oneof![12 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8)],
            prop_oneof![12 => Just(1), 1 => Just(0), 1 => Just(7)],
            proptest::bool::weighted(0.05),
            any::<bool>(),
        )
            .prop_map(|(name, guid, kind, null_callbacks, logging)| Call::Instantiate {
                name,
                guid,
                kind,
                null_callbacks,
                logging,
            }),
        1 => target().prop_map(Call::Free),
        2 => (target(), any::<bool>(), 0u8..5).prop_map(|(t, on, c)| Call::DebugLogging(t, on, c)),
        9 => (
            target(),
            0u8..4,
            prop_oneof![Just(0.0), -10.0..10.0f64, Just(f64::NAN), Just(f64::INFINITY)],
            proptest::option::of(prop_oneof![Just(100.0), -10.0..1e3f64, Just(f64::NAN)]),
        )
            .prop_map(|(t, tol, start, stop)| Call::Setup(t, tol, start, stop)),
        15 => target().prop_map(Call::Enter),
        15 => target().prop_map(Call::Exit),
        1 => target().prop_map(Call::Terminate),
        1 => target().prop_map(Call::Reset),
        12 => (target(), vrs(), ptrs()).prop_map(|(t, v, p)| Call::GetReal(t, v, p)),
        6 => (target(), vrs(), ptrs()).prop_map(|(t, v, p)| Call::GetInteger(t, v, p)),
        6 => (target(), vrs(), ptrs()).prop_map(|(t, v, p)| Call::GetBoolean(t, v, p)),
        3 => (target(), vrs(), ptrs()).prop_map(|(t, v, p)| Call::GetString(t, v, p)),
        24 => (target(), vec((vr(), real_v()), 0..4), ptrs())
            .prop_map(|(t, v, p)| Call::SetReal(t, v, p)),
        9 => (target(), vec((vr(), int_v()), 0..3), ptrs())
            .prop_map(|(t, v, p)| Call::SetInteger(t, v, p)),
        6 => (target(), vec((vr(), prop_oneof![Just(0), Just(1), Just(2), Just(-1)]), 0..3), ptrs())
            .prop_map(|(t, v, p)| Call::SetBoolean(t, v, p)),
        3 => (target(), vec((vr(), 0u8..4), 0..3), ptrs())
            .prop_map(|(t, v, p)| Call::SetString(t, v, p)),
        9 => (target(), proptest::option::weighted(0.2, any::<u8>()))
            .prop_map(|(t, i)| Call::GetState(t, i)),
        9 => (target(), index()).prop_map(|(t, i)| Call::SetState(t, i)),
        6 => (target(), index()).prop_map(|(t, i)| Call::FreeState(t, i)),
        3 => (target(), index(), proptest::bool::weighted(0.1))
            .prop_map(|(t, i, n)| Call::StateSize(t, i, n)),
        9 => (target(), index(), prop_oneof![8 => Just(0i8), 1 => Just(-1i8), 1 => Just(5i8), 1 => Just(i8::MIN)])
            .prop_map(|(t, i, d)| Call::Serialize(t, i, d)),
        12 => (target(), blob(), proptest::option::weighted(0.2, any::<u8>()))
            .prop_map(|(t, b, i)| Call::Deserialize(t, b, i)),
        3 => (target(), 0u8..3).prop_map(|(t, w)| Call::Unsupported(t, w)),
        60 => (
            target(),
            prop_oneof![
                20 => Just(At::Now),
                2 => (-0.9..0.9f64).prop_map(At::Rounded),
                1 => (-1.0..1.0f64).prop_map(At::Off),
                1 => Just(At::Nan),
            ],
            prop_oneof![
                20 => (1e-4..5e-3f64).prop_map(Step::Good),
                1 => Just(Step::Zero),
                1 => Just(Step::Negative),
                1 => Just(Step::Nan),
                1 => Just(Step::Inf),
            ],
        )
            .prop_map(|(t, a, s)| Call::DoStep(t, a, s)),
        2 => target().prop_map(Call::CancelStep),
        6 => (target(), 0u8..5, prop_oneof![4 => 0..4, 1 => Just(-1), 1 => Just(17)], proptest::bool::weighted(0.1))
            .prop_map(|(t, w, k, n)| Call::Status(t, w, k, n)),
    ]
}

// ---------------------------------------------------------------------------
// The model of the standard's state machine.
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// FMI 2.0 section 4.2.4, co-simulation: the states each function may be
/// called in (fmi2DoStep is synchronous, so "step in progress" and "step
/// canceled" never occur and fmi2CancelStep is never allowed).
fn allowed(f: &str, s: St) -> bool {
    use St::*;
    let init_on = matches!(
        s,
        InitializationMode | StepComplete | StepFailed | Terminated | Error
    );
    match f {
        "fmi2SetDebugLogging" | "fmi2FreeInstance" | "fmi2Reset" => true,
        "fmi2GetFMUstate" | "fmi2SetFMUstate" | "fmi2FreeFMUstate" => true,
        "fmi2SerializedFMUstateSize" | "fmi2SerializeFMUstate" | "fmi2DeSerializeFMUstate" => true,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => s == Instantiated,
        "fmi2ExitInitializationMode" => s == InitializationMode,
        "fmi2Terminate" => matches!(s, StepComplete | StepFailed),
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => init_on,
        "fmi2GetDirectionalDerivative" => init_on,
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        "fmi2SetRealInputDerivatives" => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        "fmi2GetRealOutputDerivatives" => {
            matches!(s, StepComplete | StepFailed | Terminated | Error)
        }
        "fmi2DoStep" => s == StepComplete,
        "fmi2CancelStep" => false,
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => matches!(s, StepComplete | StepFailed | Terminated),
        other => panic!("no rule for {other}"),
    }
}

/// What the model knows of an instance, or holds for a state: its FMI
/// state, time and start time.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Known {
    st: St,
    time: f64,
    start: f64,
}

struct Handle {
    ptr: fmi2FMUstate,
    known: Known,
}

struct Live {
    c: C,
    known: Known,
    states: Vec<Handle>,
}

struct Saved {
    bytes: Vec<u8>,
    known: Known,
}

/// One sequence's run on one binary.
struct Run<'a> {
    bin: &'a Binary,
    live: Vec<Live>,
    saved: Vec<Saved>,
    counts: Counts,
}

/// Calls per function and status (OK, Warning, Discard, Error, Fatal,
/// Pending).
type Counts = std::collections::BTreeMap<&'static str, [usize; 6]>;

fn status_of(f: &str, raw: Status) -> Status {
    assert!(
        (0..=3).contains(&raw) || raw == 4 || raw == 5,
        "{f} returned {raw}, not an fmi2Status"
    );
    assert!(
        raw != 4 && raw != 5,
        "{f} returned fmi2Fatal or fmi2Pending ({raw})"
    );
    raw
}

const OK: Status = 0;
const WARNING: Status = 1;
const DISCARD: Status = 2;
const ERROR: Status = 3;

/// The value `v` resolves to for variable `var`.
fn real_value(v: &RealV, var: Option<&Variable>) -> f64 {
    let start = match var.map(|v| v.start) {
        Some(Start::Real(x)) => x,
        _ => 0.0,
    };
    match *v {
        RealV::Start => start,
        RealV::InRange(f) => {
            let (lo, hi) = match var {
                Some(v) => (
                    v.min.unwrap_or(start - 1.0 - start.abs()),
                    v.max.unwrap_or(start + 1.0 + start.abs()),
                ),
                None => (-1.0, 1.0),
            };
            lo + f * (hi - lo)
        }
        RealV::Nan => f64::NAN,
        RealV::Inf(neg) => {
            if neg {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            }
        }
        RealV::Huge(neg) => {
            if neg {
                -1e300
            } else {
                1e300
            }
        }
        RealV::Any(x) => x,
    }
}

fn int_value(v: &IntV, var: Option<&Variable>) -> c_int {
    let start = match var.map(|v| v.start) {
        Some(Start::Integer(x)) => x,
        _ => 0,
    };
    match *v {
        IntV::Start => start,
        IntV::InRange(f) => {
            let lo = var.and_then(|v| v.min).unwrap_or(f64::from(start) - 3.0);
            let hi = var.and_then(|v| v.max).unwrap_or(f64::from(start) + 3.0);
            (lo + f * (hi - lo)).round() as c_int
        }
        IntV::Small(x) => x,
        IntV::Extreme(neg) => {
            if neg {
                c_int::MIN
            } else {
                c_int::MAX
            }
        }
    }
}

fn in_range(var: &Variable, x: f64) -> bool {
    x.is_finite() && var.min.is_none_or(|m| x >= m) && var.max.is_none_or(|m| x <= m)
}

/// Whether `var` may be set in state `s` (FMI 2.0 table 4.2.4 and the
/// causality/variability rules of section 2.2.7).
fn settable(var: &Variable, s: St) -> bool {
    let before_init_done = matches!(s, St::Instantiated | St::InitializationMode);
    match (var.causality, var.variability) {
        (_, Variability::Constant) => false,
        (Causality::Parameter, Variability::Tunable) => true,
        (Causality::Parameter, _) => before_init_done,
        (Causality::Input, _) => true,
        _ => false,
    }
}

/// Bits of every variable (`u64::MAX` where get is refused) and of the
/// last successful time, read with the FMU's own getters, one call per type.
fn snapshot(bin: &Binary, c: C) -> Vec<u64> {
    let vars = bin.vars();
    let mut out = vec![u64::MAX; vars.len()];
    let of = |ty: VarType| -> Vec<u32> {
        (0u32..)
            .zip(vars)
            .filter(|(_, v)| v.var_type() == ty)
            .map(|(r, _)| r)
            .collect()
    };
    let api = &bin.api;
    let reals = of(VarType::Real);
    let mut x = vec![0.0; reals.len()];
    // SAFETY: `reals.len()` elements at each pointer.
    if unsafe { (api.get_real)(c, reals.as_ptr(), reals.len(), x.as_mut_ptr()) } == OK {
        for (r, v) in reals.iter().zip(&x) {
            out[*r as usize] = v.to_bits();
        }
    }
    for (ty, get) in [
        (VarType::Integer, api.get_integer),
        (VarType::Boolean, api.get_boolean),
    ] {
        let vrs = of(ty);
        let mut x: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: as above.
        if unsafe { get(c, vrs.as_ptr(), vrs.len(), x.as_mut_ptr()) } == OK {
            for (r, v) in vrs.iter().zip(&x) {
                out[*r as usize] = *v as u64;
            }
        }
    }
    let mut t = 0.0;
    // SAFETY: a writable value.
    if unsafe { (api.get_real_status)(c, fmi2::abi::fmi2LastSuccessfulTime, &mut t) } == OK {
        out.push(t.to_bits());
    }
    out
}

impl<'a> Run<'a> {
    fn new(bin: &'a Binary) -> Self {
        Run {
            bin,
            live: Vec::new(),
            saved: Vec::new(),
            counts: Counts::new(),
        }
    }

    fn pick(&self, t: Target) -> Option<usize> {
        (t != NULL_TARGET && !self.live.is_empty()).then(|| t as usize % self.live.len())
    }

    /// Runs `body` (the call, returning its status) on the target with
    /// the checks every instance function shares. `predict` gives, from the
    /// known state, `Some(status)` where the outcome is determined by the
    /// arguments (`None`: OK or a model's own failure). Returns the status
    /// and whether the call was allowed in the known state.
    fn checked(
        &mut self,
        f: &'static str,
        t: Target,
        predict: impl FnOnce(&Self, Option<usize>, Option<Known>) -> Option<Status>,
        body: impl FnOnce(&mut Self, C) -> Status,
    ) -> (Status, Option<usize>, bool) {
        let idx = self.pick(t);
        let c = idx.map_or(null_mut(), |i| self.live[i].c);
        let known = idx.map(|i| self.live[i].known);
        let allowed_now = known.is_some_and(|k| allowed(f, k.st));
        let before =
            (idx.is_some() && known.is_some() && !allowed_now).then(|| snapshot(self.bin, c));
        let logged = self.bin.log_len();
        let expected = predict(self, idx, known);
        let s = status_of(f, body(self, c));
        self.counts.entry(f).or_default()[s as usize] += 1;
        let new_log = self.bin.log_since(logged);
        if idx.is_none() {
            assert_eq!(s, ERROR, "{f} on a NULL instance");
            return (s, idx, false);
        }
        if s == ERROR || s == DISCARD || s == WARNING {
            assert!(
                new_log.iter().any(|m| m.contains(f)),
                "{f} returned {s} without a message naming it: {new_log:?}"
            );
        }
        if let Some(before) = before {
            assert_eq!(
                s,
                ERROR,
                "{f} in state {:?} must be refused",
                known.unwrap().st
            );
            assert!(
                new_log.iter().any(|m| m.contains("illegal call sequence")),
                "{f}: {new_log:?}"
            );
            let i = idx.unwrap();
            assert_eq!(
                snapshot(self.bin, self.live[i].c),
                before,
                "{f}: a refused call changed the instance"
            );
            return (s, idx, false);
        }
        if known.is_some() {
            if let Some(e) = expected {
                assert_eq!(s, e, "{f}: expected status {e}, got {s}; log {new_log:?}");
            }
        }
        (s, idx, known.is_some())
    }

    fn set_known(&mut self, i: usize, k: Known) {
        self.live[i].known = k;
    }

    fn free_instance(&mut self, i: usize) {
        let l = self.live.remove(i);
        for mut h in l.states {
            // SAFETY: a state this instance made, not yet freed.
            let s = unsafe { (self.bin.api.free_state)(l.c, &mut h.ptr) };
            assert_eq!(s, OK, "fmi2FreeFMUstate of a live state");
            assert!(h.ptr.is_null(), "fmi2FreeFMUstate sets the state to NULL");
        }
        // SAFETY: a live instance; it is not used after this.
        unsafe { (self.bin.api.free_instance)(l.c) };
    }

    /// After a successful initialization or step: every Real output finite.
    fn outputs_finite(&self, c: C) {
        for (vr, v) in (0u32..).zip(self.bin.vars()) {
            if v.causality == Causality::Output && v.var_type() == VarType::Real {
                let mut x = 0.0;
                // SAFETY: one value reference, one writable value.
                let s = unsafe { (self.bin.api.get_real)(c, &vr, 1, &mut x) };
                assert_eq!(s, OK, "fmi2GetReal of output {}", v.name);
                assert!(
                    x.is_finite(),
                    "output {} = {x} after a successful step",
                    v.name
                );
            }
        }
    }

    fn var(&self, vr: u32) -> Option<&'static Variable> {
        self.bin.vars().get(vr as usize)
    }

    /// Whether every value reference exists and is of type `ty`.
    fn all_of(&self, vrs: &[u32], ty: VarType) -> bool {
        vrs.iter()
            .all(|&r| self.var(r).is_some_and(|v| v.var_type() == ty))
    }

    fn exec(&mut self, call: &Call) {
        let bin = self.bin;
        let api = &bin.api;
        match call {
            Call::Inquiry => {
                // SAFETY: no arguments; static strings.
                let (p, v) = unsafe {
                    (
                        CStr::from_ptr((api.types_platform)()),
                        CStr::from_ptr((api.version)()),
                    )
                };
                assert_eq!(p.to_str().unwrap(), "default");
                assert_eq!(v.to_str().unwrap(), "2.0");
            }
            Call::Instantiate {
                name,
                guid,
                kind,
                null_callbacks,
                logging,
            } => {
                let good_name = CString::new(format!("fuzz{}", self.live.len())).unwrap();
                let empty = CString::new("").unwrap();
                let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
                let n = match name {
                    0 => good_name.as_ptr(),
                    1 => empty.as_ptr(),
                    _ => null(),
                };
                let g = match guid {
                    0 => bin.guid.as_ptr(),
                    1 => wrong.as_ptr(),
                    _ => null(),
                };
                let cb: *const fmi2CallbackFunctions = if *null_callbacks {
                    null()
                } else {
                    &*bin.callbacks
                };
                let logged = bin.log_len();
                // SAFETY: strings NUL-terminated or NULL, callbacks valid or NULL.
                let c =
                    unsafe { (api.instantiate)(n, *kind, g, null(), cb, 0, c_int::from(*logging)) };
                let ok = *name == 0 && *guid == 0 && *kind == 1 && !*null_callbacks;
                assert_eq!(
                    !c.is_null(),
                    ok,
                    "fmi2Instantiate({name}, {guid}, kind {kind}, null callbacks {null_callbacks})"
                );
                if c.is_null() {
                    if !*null_callbacks {
                        let log = bin.log_since(logged);
                        assert!(log.iter().any(|m| m.contains("fmi2Instantiate")), "{log:?}");
                    }
                } else {
                    self.live.push(Live {
                        c,
                        known: Known {
                            st: St::Instantiated,
                            time: 0.0,
                            start: 0.0,
                        },
                        states: Vec::new(),
                    });
                }
            }
            Call::Free(t) => match self.pick(*t) {
                Some(i) => self.free_instance(i),
                // SAFETY: NULL is ignored.
                None => unsafe { (api.free_instance)(null_mut()) },
            },
            Call::DebugLogging(t, on, cats) => {
                let valid = CString::new("logStatusError").unwrap();
                let unknown = CString::new("logNothing").unwrap();
                let list: Vec<fmi2String> = match cats {
                    1 => vec![valid.as_ptr()],
                    2 => vec![valid.as_ptr(), unknown.as_ptr()],
                    3 => vec![null()],
                    _ => vec![],
                };
                let (ptr, n) = if *cats == 4 {
                    (null(), 2)
                } else {
                    (list.as_ptr(), list.len())
                };
                let ok = matches!(cats, 0 | 1);
                self.checked(
                    "fmi2SetDebugLogging",
                    *t,
                    |_, _, _| Some(if ok { OK } else { ERROR }),
                    // SAFETY: `n` category pointers at `ptr`, or NULL.
                    |_, c| unsafe { (api.set_debug_logging)(c, c_int::from(*on), n, ptr) },
                );
            }
            Call::Setup(t, tol, start, stop) => {
                let ok = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= *start);
                let (s, i, known) = self.checked(
                    "fmi2SetupExperiment",
                    *t,
                    |_, _, _| Some(if ok { OK } else { ERROR }),
                    // SAFETY: plain values.
                    |_, c| unsafe {
                        (api.setup)(
                            c,
                            c_int::from(*tol % 2 == 1),
                            1e-6 * f64::from(*tol),
                            *start,
                            c_int::from(stop.is_some()),
                            stop.unwrap_or(0.0),
                        )
                    },
                );
                if known && s == OK {
                    let i = i.unwrap();
                    self.set_known(
                        i,
                        Known {
                            st: St::Instantiated,
                            time: *start,
                            start: *start,
                        },
                    );
                }
            }
            Call::Enter(t) => {
                let (s, i, known) = self.checked(
                    "fmi2EnterInitializationMode",
                    *t,
                    |_, _, _| Some(OK),
                    |_, c| unsafe {
                        // SAFETY: a live instance or NULL.
                        (api.enter)(c)
                    },
                );
                if known && s == OK {
                    let i = i.unwrap();
                    let k = self.live[i].known;
                    self.set_known(
                        i,
                        Known {
                            st: St::InitializationMode,
                            ..k
                        },
                    );
                }
            }
            Call::Exit(t) => {
                // OK; Warning for a configuration the model initializes
                // but warns about (e.g. a LunarSimulator facility unstable
                // on its own); or fmi2Error for a parameter set the model
                // refuses (the instance then stays in initialization mode).
                let (s, i, known) = self.checked(
                    "fmi2ExitInitializationMode",
                    *t,
                    |_, _, _| None,
                    |_, c| unsafe {
                        // SAFETY: as above.
                        (api.exit)(c)
                    },
                );
                if known {
                    let i = i.unwrap();
                    let k = self.live[i].known;
                    assert!(
                        s == OK || s == WARNING || s == ERROR,
                        "fmi2ExitInitializationMode: {s}"
                    );
                    if s == OK || s == WARNING {
                        self.set_known(
                            i,
                            Known {
                                st: St::StepComplete,
                                time: k.start,
                                ..k
                            },
                        );
                        self.outputs_finite(self.live[i].c);
                    }
                }
            }
            Call::Terminate(t) => {
                let (s, i, known) = self.checked(
                    "fmi2Terminate",
                    *t,
                    |_, _, _| Some(OK),
                    |_, c| unsafe {
                        // SAFETY: as above.
                        (api.terminate)(c)
                    },
                );
                if known && s == OK {
                    let i = i.unwrap();
                    let k = self.live[i].known;
                    self.set_known(
                        i,
                        Known {
                            st: St::Terminated,
                            ..k
                        },
                    );
                }
            }
            Call::Reset(t) => {
                let (s, i, _) = self.checked(
                    "fmi2Reset",
                    *t,
                    |_, _, _| Some(OK),
                    |_, c| unsafe {
                        // SAFETY: as above.
                        (api.reset)(c)
                    },
                );
                // Reset is allowed in every state.
                if let Some(i) = i {
                    assert_eq!(s, OK, "fmi2Reset");
                    self.set_known(
                        i,
                        Known {
                            st: St::Instantiated,
                            time: 0.0,
                            start: 0.0,
                        },
                    );
                }
            }
            Call::GetReal(t, vrs, p) => self.get(t, vrs, *p, "fmi2GetReal", VarType::Real),
            Call::GetInteger(t, vrs, p) => self.get(t, vrs, *p, "fmi2GetInteger", VarType::Integer),
            Call::GetBoolean(t, vrs, p) => self.get(t, vrs, *p, "fmi2GetBoolean", VarType::Boolean),
            Call::GetString(t, vrs, p) => {
                let mut out: Vec<fmi2String> = vec![null(); vrs.len()];
                let (vp, op) = arrays(*p, vrs, &mut out);
                // No String variables: only an empty request succeeds.
                let ok = vrs.is_empty();
                self.checked(
                    "fmi2GetString",
                    *t,
                    |_, _, _| Some(if ok { OK } else { ERROR }),
                    |_, c| unsafe {
                        // SAFETY: `vrs.len()` elements at each pointer, or NULL.
                        (api.get_string)(c, vp, vrs.len(), op)
                    },
                );
            }
            Call::SetReal(t, items, p) => {
                let vrs: Vec<u32> = items.iter().map(|(r, _)| *r).collect();
                let vals: Vec<f64> = items
                    .iter()
                    .map(|(r, v)| real_value(v, self.var(*r)))
                    .collect();
                let bits: Vec<u64> = vals.iter().map(|v| v.to_bits()).collect();
                self.set(
                    t,
                    &vrs,
                    *p,
                    "fmi2SetReal",
                    VarType::Real,
                    |var, k| in_range(var, vals[k]),
                    &bits,
                    |c, vp, n, p| unsafe {
                        // SAFETY: `n` elements at each pointer, or NULL.
                        (api.set_real)(c, vp, n, if p { vals.as_ptr() } else { null() })
                    },
                );
            }
            Call::SetInteger(t, items, p) => {
                let vrs: Vec<u32> = items.iter().map(|(r, _)| *r).collect();
                let vals: Vec<c_int> = items
                    .iter()
                    .map(|(r, v)| int_value(v, self.var(*r)))
                    .collect();
                let bits: Vec<u64> = vals.iter().map(|v| *v as u64).collect();
                self.set(
                    t,
                    &vrs,
                    *p,
                    "fmi2SetInteger",
                    VarType::Integer,
                    |var, k| in_range(var, f64::from(vals[k])),
                    &bits,
                    |c, vp, n, p| unsafe {
                        // SAFETY: as above.
                        (api.set_integer)(c, vp, n, if p { vals.as_ptr() } else { null() })
                    },
                );
            }
            Call::SetBoolean(t, items, p) => {
                let vrs: Vec<u32> = items.iter().map(|(r, _)| *r).collect();
                let vals: Vec<c_int> = items.iter().map(|(_, v)| *v).collect();
                let bits: Vec<u64> = vals.iter().map(|v| u64::from(*v != 0)).collect();
                self.set(
                    t,
                    &vrs,
                    *p,
                    "fmi2SetBoolean",
                    VarType::Boolean,
                    |_, _| true,
                    &bits,
                    |c, vp, n, p| unsafe {
                        // SAFETY: as above.
                        (api.set_boolean)(c, vp, n, if p { vals.as_ptr() } else { null() })
                    },
                );
            }
            Call::SetString(t, items, p) => {
                let owned = [CString::new("abc").unwrap(), CString::new("").unwrap()];
                let bad: [c_char; 3] = [0xC3u8 as c_char, 0x28, 0];
                let vrs: Vec<u32> = items.iter().map(|(r, _)| *r).collect();
                let vals: Vec<fmi2String> = items
                    .iter()
                    .map(|(_, k)| match k {
                        0 => owned[0].as_ptr(),
                        1 => owned[1].as_ptr(),
                        2 => bad.as_ptr(),
                        _ => null(),
                    })
                    .collect();
                let (vp, vals_p) = match p {
                    Ptrs::Valid => (vrs.as_ptr(), vals.as_ptr()),
                    Ptrs::NullVr => (null(), vals.as_ptr()),
                    Ptrs::NullValue => (vrs.as_ptr(), null()),
                };
                let ok = vrs.is_empty();
                self.checked(
                    "fmi2SetString",
                    *t,
                    |_, _, _| Some(if ok { OK } else { ERROR }),
                    |_, c| unsafe {
                        // SAFETY: as above.
                        (api.set_string)(c, vp, vrs.len(), vals_p)
                    },
                );
            }
            Call::GetState(t, over) => {
                let reuse = self.pick(*t).and_then(|i| {
                    let n = self.live[i].states.len();
                    over.filter(|_| n > 0).map(|j| j as usize % n)
                });
                let mut ptr: fmi2FMUstate = match (self.pick(*t), reuse) {
                    (Some(i), Some(j)) => self.live[i].states[j].ptr,
                    _ => null_mut(),
                };
                let (s, i, known) = self.checked(
                    "fmi2GetFMUstate",
                    *t,
                    |_, _, _| Some(OK),
                    |_, c| unsafe {
                        // SAFETY: a writable state pointer, NULL or a state this instance made.
                        (api.get_state)(c, &mut ptr)
                    },
                );
                if let (Some(i), OK) = (i, s) {
                    assert!(!ptr.is_null(), "fmi2GetFMUstate gave no state");
                    let _ = known;
                    let k = self.live[i].known;
                    match reuse {
                        Some(j) => {
                            assert_eq!(ptr, self.live[i].states[j].ptr, "a reused state moved");
                            self.live[i].states[j].known = k;
                        }
                        None => self.live[i].states.push(Handle { ptr, known: k }),
                    }
                }
            }
            Call::SetState(t, which) => {
                let h = self.handle(*t, *which);
                let ptr = h.map_or(null_mut(), |(i, j)| self.live[i].states[j].ptr);
                let (s, i, _) = self.checked(
                    "fmi2SetFMUstate",
                    *t,
                    |_, _, _| Some(if ptr.is_null() { ERROR } else { OK }),
                    // SAFETY: a state this instance made, or NULL.
                    |_, c| unsafe { (api.set_state)(c, ptr) },
                );
                if let (Some(i), Some((_, j)), OK) = (i, h, s) {
                    let k = self.live[i].states[j].known;
                    self.set_known(i, k);
                }
            }
            Call::FreeState(t, which) => {
                let h = self.handle(*t, *which);
                let (s, i, _) = match h {
                    Some((i, j)) => {
                        let mut ptr = self.live[i].states[j].ptr;
                        let r = self.checked(
                            "fmi2FreeFMUstate",
                            *t,
                            |_, _, _| Some(OK),
                            |_, c| unsafe {
                                // SAFETY: a state this instance made.
                                (api.free_state)(c, &mut ptr)
                            },
                        );
                        if r.0 == OK {
                            assert!(ptr.is_null(), "fmi2FreeFMUstate sets the state to NULL");
                            self.live[i].states.remove(j);
                        }
                        r
                    }
                    None => self.checked(
                        "fmi2FreeFMUstate",
                        *t,
                        |_, _, _| Some(ERROR),
                        |_, c| unsafe {
                            // SAFETY: a NULL argument, which the FMU must refuse.
                            (api.free_state)(c, null_mut())
                        },
                    ),
                };
                let _ = (s, i);
            }
            Call::StateSize(t, which, null_size) => {
                let h = self.handle(*t, *which);
                let ptr = h.map_or(null_mut(), |(i, j)| self.live[i].states[j].ptr);
                let mut size = 0usize;
                let sp: *mut usize = if *null_size { null_mut() } else { &mut size };
                let ok = !ptr.is_null() && !*null_size;
                let (s, _, _) = self.checked(
                    "fmi2SerializedFMUstateSize",
                    *t,
                    |_, _, _| Some(if ok { OK } else { ERROR }),
                    // SAFETY: a state this instance made or NULL; a writable size or NULL.
                    |_, c| unsafe { (api.state_size)(c, ptr, sp) },
                );
                if s == OK {
                    assert!(size > 0);
                }
            }
            Call::Serialize(t, which, delta) => self.serialize(*t, *which, *delta),
            Call::Deserialize(t, b, over) => self.deserialize(*t, b, *over),
            Call::Unsupported(t, which) => {
                let vr: Vr = 0;
                let order: c_int = 1;
                let mut out = 0.0;
                let x = 1.0;
                let f = [
                    "fmi2GetDirectionalDerivative",
                    "fmi2SetRealInputDerivatives",
                    "fmi2GetRealOutputDerivatives",
                ][*which as usize];
                self.checked(
                    f,
                    *t,
                    |_, _, _| Some(ERROR),
                    |_, c| unsafe {
                        // SAFETY: one element at each pointer.
                        match which {
                            0 => (api.directional)(c, &vr, 1, &vr, 1, &x, &mut out),
                            1 => (api.input_derivatives)(c, &vr, 1, &order, &x),
                            _ => (api.output_derivatives)(c, &vr, 1, &order, &mut out),
                        }
                    },
                );
            }
            Call::DoStep(t, at, h) => self.do_step(*t, *at, *h),
            Call::CancelStep(t) => {
                self.checked(
                    "fmi2CancelStep",
                    *t,
                    |_, _, _| Some(ERROR),
                    |_, c| unsafe {
                        // SAFETY: a live instance or NULL.
                        (api.cancel_step)(c)
                    },
                );
            }
            Call::Status(t, which, kind, null_value) => self.status(*t, *which, *kind, *null_value),
        }
    }

    /// The instance and state index `which` selects, if both exist.
    fn handle(&self, t: Target, which: Option<u8>) -> Option<(usize, usize)> {
        let i = self.pick(t)?;
        let n = self.live[i].states.len();
        let j = which? as usize;
        (n > 0).then(|| (i, j % n))
    }

    fn get(&mut self, t: &Target, vrs: &[u32], p: Ptrs, f: &'static str, ty: VarType) {
        let api = &self.bin.api;
        let n = vrs.len();
        let ok = n == 0 || (matches!(p, Ptrs::Valid) && self.all_of(vrs, ty));
        let predict =
            move |_: &Self, _: Option<usize>, _: Option<Known>| Some(if ok { OK } else { ERROR });
        let (s, i, known) = match ty {
            VarType::Real => {
                let mut out = vec![0.0; n];
                let (vp, op) = arrays(p, vrs, &mut out);
                // SAFETY: `n` elements at each pointer, or NULL.
                self.checked(f, *t, predict, |_, c| unsafe {
                    (api.get_real)(c, vp, n, op)
                })
            }
            VarType::Integer => {
                let mut out = vec![0; n];
                let (vp, op) = arrays(p, vrs, &mut out);
                // SAFETY: as above.
                self.checked(f, *t, predict, |_, c| unsafe {
                    (api.get_integer)(c, vp, n, op)
                })
            }
            VarType::Boolean => {
                let mut out = vec![0; n];
                let (vp, op) = arrays(p, vrs, &mut out);
                // SAFETY: as above.
                let r = self.checked(f, *t, predict, |_, c| unsafe {
                    (api.get_boolean)(c, vp, n, op)
                });
                if r.0 == OK && matches!(p, Ptrs::Valid) {
                    assert!(
                        out.iter().all(|&b| b == 0 || b == 1),
                        "{f}: {out:?} is not fmi2True/fmi2False"
                    );
                }
                r
            }
        };
        let _ = (s, i, known);
    }

    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        t: &Target,
        vrs: &[u32],
        p: Ptrs,
        f: &'static str,
        ty: VarType,
        value_ok: impl Fn(&Variable, usize) -> bool,
        bits: &[u64],
        call: impl FnOnce(C, *const Vr, usize, bool) -> Status,
    ) {
        let n = vrs.len();
        let vp = if matches!(p, Ptrs::NullVr) {
            null()
        } else {
            vrs.as_ptr()
        };
        let values = !matches!(p, Ptrs::NullValue);
        let before: Option<(usize, Vec<u64>)> = self
            .pick(*t)
            .map(|i| (i, snapshot(self.bin, self.live[i].c)));
        let (s, i, known) = self.checked(
            f,
            *t,
            |run, _, k| {
                let k = k?;
                let ok = n == 0
                    || (matches!(p, Ptrs::Valid)
                        && vrs.iter().enumerate().all(|(j, &r)| {
                            run.var(r).is_some_and(|v| {
                                v.var_type() == ty && settable(v, k.st) && value_ok(v, j)
                            })
                        }));
                Some(if ok { OK } else { ERROR })
            },
            |_, c| call(c, vp, n, values),
        );
        if let (Some(i), true) = (i, known) {
            let (_, before) = before.unwrap();
            let after = snapshot(self.bin, self.live[i].c);
            if s != OK {
                // A refused set changes nothing (every value is checked
                // before any is stored).
                assert_eq!(after, before, "{f}: a refused set changed the instance");
            } else if self.live[i].known.st == St::StepComplete {
                // Each value reads back as set (the last one for a
                // variable set twice).
                for (j, &r) in vrs.iter().enumerate() {
                    if vrs[j + 1..].contains(&r) {
                        continue;
                    }
                    let name = self.bin.vars()[r as usize].name;
                    assert_eq!(
                        after[r as usize], bits[j],
                        "{f}: {name} does not read back as set"
                    );
                }
            }
        }
    }

    fn serialize(&mut self, t: Target, which: Option<u8>, delta: i8) {
        let api = &self.bin.api;
        let h = self.handle(t, which);
        let ptr = h.map_or(null_mut(), |(i, j)| self.live[i].states[j].ptr);
        let c = self.pick(t).map_or(null_mut(), |i| self.live[i].c);
        let mut need = 0usize;
        if !ptr.is_null() {
            // SAFETY: a state this instance made; a writable size.
            let s = unsafe { (api.state_size)(c, ptr, &mut need) };
            assert_eq!(s, OK, "fmi2SerializedFMUstateSize of a live state");
        }
        let size = if delta == i8::MIN {
            need.max(1)
        } else {
            (need as isize + delta as isize).max(0) as usize
        };
        let mut buf = vec![0u8; size];
        let bp: *mut c_char = if delta == i8::MIN {
            null_mut()
        } else {
            buf.as_mut_ptr() as *mut c_char
        };
        let ok = !ptr.is_null() && size >= need && !bp.is_null();
        let (s, i, known) = self.checked(
            "fmi2SerializeFMUstate",
            t,
            |_, _, _| Some(if ok { OK } else { ERROR }),
            // SAFETY: `size` writable bytes at `bp` or NULL; a state or NULL.
            |_, c| unsafe { (api.serialize)(c, ptr, bp, size) },
        );
        if let (Some(i), Some((_, j)), OK) = (i, h, s) {
            buf.truncate(need);
            let _ = known;
            let k = self.live[i].states[j].known;
            self.saved.push(Saved {
                bytes: buf,
                known: k,
            });
        }
    }

    fn deserialize(&mut self, t: Target, b: &Blob, over: Option<u8>) {
        let api = &self.bin.api;
        let saved =
            |k: u8| (!self.saved.is_empty()).then(|| &self.saved[k as usize % self.saved.len()]);
        // The bytes, whether they must be accepted (unaltered) or refused
        // (anything else: the state's checksum), and what the state holds.
        let (bytes, accept, known): (Option<Vec<u8>>, bool, Option<Known>) = match b {
            Blob::Valid(k) => match saved(*k) {
                Some(s) => (Some(s.bytes.clone()), true, Some(s.known)),
                None => (Some(Vec::new()), false, None),
            },
            Blob::Truncated(k, f) => match saved(*k) {
                Some(s) => {
                    let n = ((s.bytes.len() as f64) * f) as usize;
                    (
                        Some(s.bytes[..n.min(s.bytes.len() - 1)].to_vec()),
                        false,
                        None,
                    )
                }
                None => (Some(vec![0u8; 3]), false, None),
            },
            Blob::Flipped(k, pos, bit) => match saved(*k) {
                Some(s) => {
                    let mut v = s.bytes.clone();
                    let p = pos % v.len();
                    v[p] ^= 1 << bit;
                    // Anywhere: refused (the state's checksum).
                    (Some(v), false, None)
                }
                None => (Some(vec![1u8; 9]), false, None),
            },
            Blob::Extended(k, extra) => match saved(*k) {
                Some(s) => {
                    let mut v = s.bytes.clone();
                    v.extend_from_slice(extra);
                    (Some(v), false, None)
                }
                None => (Some(extra.clone()), false, None),
            },
            Blob::Foreign(k) => match saved(*k) {
                Some(s) => {
                    let mut v = s.bytes.clone();
                    v[8] = if v[8] == b'0' { b'1' } else { b'0' };
                    (Some(v), false, None)
                }
                None => (Some(b"SKYTOPS2{0}".to_vec()), false, None),
            },
            Blob::Garbage(v) => (Some(v.clone()), false, None),
            Blob::NullWithLength => (None, false, None),
        };
        let reuse = self.pick(t).and_then(|i| {
            let n = self.live[i].states.len();
            over.filter(|_| n > 0).map(|j| j as usize % n)
        });
        let mut ptr: fmi2FMUstate = match (self.pick(t), reuse) {
            (Some(i), Some(j)) => self.live[i].states[j].ptr,
            _ => null_mut(),
        };
        let (bp, n) = match &bytes {
            Some(v) => (v.as_ptr() as *const c_char, v.len()),
            None => (null(), 16),
        };
        let (s, i, _) = self.checked(
            "fmi2DeSerializeFMUstate",
            t,
            |_, _, _| Some(if accept { OK } else { ERROR }),
            // SAFETY: `n` readable bytes at `bp` (or NULL); a writable state pointer.
            |_, c| unsafe { (api.deserialize)(c, bp, n, &mut ptr) },
        );
        if let (Some(i), OK) = (i, s) {
            assert!(!ptr.is_null());
            let k = known.expect("only an unaltered state is accepted");
            match reuse {
                Some(j) => {
                    assert_eq!(ptr, self.live[i].states[j].ptr, "a reused state moved");
                    self.live[i].states[j].known = k;
                }
                None => self.live[i].states.push(Handle { ptr, known: k }),
            }
        }
    }

    fn do_step(&mut self, t: Target, at: At, h: Step) {
        let api = &self.bin.api;
        let idx = self.pick(t);
        let known = idx.map(|i| self.live[i].known);
        let now = known.map_or(0.0, |k| k.time);
        let tol = 1e-9 * now.abs().max(1.0);
        let point = match at {
            At::Now => now,
            At::Rounded(f) => now + f * tol,
            At::Off(d) => now + d.signum() * (2.0 * tol + d.abs()),
            At::Nan => f64::NAN,
        };
        let step = match h {
            Step::Good(x) => x,
            Step::Zero => 0.0,
            Step::Negative => -1e-3,
            Step::Nan => f64::NAN,
            Step::Inf => f64::INFINITY,
        };
        let args_ok =
            step > 0.0 && step.is_finite() && point.is_finite() && (point - now).abs() <= tol;
        let (s, i, known) = self.checked(
            "fmi2DoStep",
            t,
            |_, _, _| if args_ok { None } else { Some(ERROR) },
            // SAFETY: plain values.
            |_, c| unsafe { (api.do_step)(c, point, step, 0) },
        );
        if let (Some(i), true) = (i, known) {
            let k = self.live[i].known;
            if !args_ok {
                return;
            }
            match s {
                OK => {
                    self.set_known(
                        i,
                        Known {
                            time: point + step,
                            ..k
                        },
                    );
                    self.outputs_finite(self.live[i].c);
                    let mut now = 0.0;
                    // SAFETY: a writable value.
                    let st = unsafe {
                        (api.get_real_status)(
                            self.live[i].c,
                            fmi2::abi::fmi2LastSuccessfulTime,
                            &mut now,
                        )
                    };
                    assert_eq!(st, OK);
                    assert_eq!(
                        now.to_bits(),
                        (point + step).to_bits(),
                        "the instance time after a step"
                    );
                }
                DISCARD => self.set_known(
                    i,
                    Known {
                        st: St::StepFailed,
                        ..k
                    },
                ),
                ERROR => self.set_known(i, Known { st: St::Error, ..k }),
                other => panic!("fmi2DoStep returned {other}"),
            }
        }
    }

    fn status(&mut self, t: Target, which: u8, kind: c_int, null_value: bool) {
        let api = &self.bin.api;
        let f = [
            "fmi2GetStatus",
            "fmi2GetRealStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetBooleanStatus",
            "fmi2GetStringStatus",
        ][which as usize];
        // The answers of a synchronous slave: the last successful time and
        // "not terminated"; every other kind is not available.
        let answers = (which == 1 && kind == fmi2::abi::fmi2LastSuccessfulTime)
            || (which == 3 && kind == fmi2::abi::fmi2Terminated);
        let expected = if null_value {
            ERROR
        } else if answers {
            OK
        } else {
            DISCARD
        };
        let (mut real, mut int, mut s_out) = (f64::NAN, -7 as c_int, null::<c_char>());
        let (s, i, known) = self.checked(
            f,
            t,
            |_, _, _| Some(expected),
            |_, c| unsafe {
                // SAFETY: a writable value, or NULL.
                match which {
                    0 => (api.get_status)(c, kind, if null_value { null_mut() } else { &mut int }),
                    1 => (api.get_real_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut real },
                    ),
                    2 => (api.get_integer_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut int },
                    ),
                    3 => (api.get_boolean_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut int },
                    ),
                    _ => (api.get_string_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut s_out },
                    ),
                }
            },
        );
        if let (Some(i), true, OK) = (i, known, s) {
            let k = self.live[i].known;
            match which {
                1 => assert_eq!(real.to_bits(), k.time.to_bits(), "fmi2LastSuccessfulTime"),
                3 => assert_eq!(int, 0, "fmi2Terminated"),
                _ => {}
            }
        }
    }

    /// Frees every state and instance: each can be freed in any state.
    fn finish(mut self) -> Counts {
        while !self.live.is_empty() {
            self.free_instance(0);
        }
        self.counts
    }
}

/// The (vr, value) array pointers for `p`.
fn arrays<T>(p: Ptrs, vrs: &[u32], out: &mut [T]) -> (*const Vr, *mut T) {
    match p {
        Ptrs::Valid => (vrs.as_ptr(), out.as_mut_ptr()),
        Ptrs::NullVr => (null(), out.as_mut_ptr()),
        Ptrs::NullValue => (vrs.as_ptr(), null_mut()),
    }
}

// ---------------------------------------------------------------------------
// The runs.
// ---------------------------------------------------------------------------

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name)
        .ok()
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name}={v} is not a number"))
        })
        .unwrap_or(default)
}

const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fuzz_abi.proptest-regressions"
);

/// The input value the fuzzer found PilotModel's NaN output with.
const HUGE: f64 = 1.464_518_956_809_22e308;

/// One set of `v` per input (a set is refused whole if one value is out of
/// its range).
fn each_input(inputs: &[u32], v: RealV) -> Vec<Call> {
    inputs
        .iter()
        .map(|&r| Call::SetReal(0, vec![(r, v.clone())], Ptrs::Valid))
        .collect()
}

/// Sequences every run replays first: the life cycles an importer goes
/// through and the corners the random search reaches rarely.
fn corpus(inputs: &[u32]) -> Vec<(&'static str, Vec<Call>)> {
    let inst = || Call::Instantiate {
        name: 0,
        guid: 0,
        kind: 1,
        null_callbacks: false,
        logging: true,
    };
    let init = || {
        vec![
            inst(),
            Call::Setup(0, 0, 0.0, Some(10.0)),
            Call::Enter(0),
            Call::Exit(0),
        ]
    };
    let steps = |n: usize| {
        (0..n)
            .map(|_| Call::DoStep(0, At::Now, Step::Good(1e-3)))
            .collect::<Vec<_>>()
    };
    let with = |mut a: Vec<Call>, b: Vec<Call>| {
        a.extend(b);
        a
    };
    vec![
        (
            "life cycle",
            with(
                with(init(), steps(50)),
                vec![
                    Call::Terminate(0),
                    Call::GetReal(0, vec![0, 1], Ptrs::Valid),
                    Call::Reset(0),
                    Call::Free(0),
                ],
            ),
        ),
        (
            "rollback through serialized states",
            with(
                with(init(), steps(20)),
                vec![
                    Call::GetState(0, None),
                    Call::Serialize(0, Some(0), 0),
                    Call::FreeState(0, Some(0)),
                    Call::DoStep(0, At::Now, Step::Good(2e-3)),
                    Call::Deserialize(0, Blob::Valid(0), None),
                    Call::SetState(0, Some(0)),
                    Call::DoStep(0, At::Now, Step::Good(1e-3)),
                    Call::Status(0, 1, fmi2::abi::fmi2LastSuccessfulTime, false),
                ],
            ),
        ),
        (
            "corrupt states",
            with(
                with(init(), steps(5)),
                vec![
                    Call::GetState(0, None),
                    Call::Serialize(0, Some(0), 0),
                    Call::Serialize(0, Some(0), -1),
                    Call::Serialize(0, Some(0), i8::MIN),
                    Call::Deserialize(0, Blob::Truncated(0, 0.5), None),
                    Call::Deserialize(0, Blob::Foreign(0), None),
                    Call::Deserialize(0, Blob::Garbage(b"SKYTOPS2".to_vec()), None),
                    Call::Deserialize(0, Blob::NullWithLength, None),
                    Call::Deserialize(0, Blob::Extended(0, vec![0xff; 4]), Some(0)),
                    Call::SetState(0, Some(0)),
                    Call::DoStep(0, At::Now, Step::Good(1e-3)),
                ],
            ),
        ),
        (
            "illegal calls in every state",
            vec![
                Call::DoStep(0, At::Now, Step::Good(1e-3)),
                inst(),
                Call::Exit(0),
                Call::DoStep(0, At::Now, Step::Good(1e-3)),
                Call::GetReal(0, vec![0], Ptrs::Valid),
                Call::Status(0, 1, 2, false),
                Call::Enter(0),
                Call::Setup(0, 0, 0.0, None),
                Call::Terminate(0),
                Call::Exit(0),
                Call::Exit(0),
                Call::Enter(0),
                Call::Terminate(0),
                Call::DoStep(0, At::Now, Step::Good(1e-3)),
                Call::SetReal(0, vec![(0, RealV::Start)], Ptrs::Valid),
                Call::CancelStep(0),
                Call::Free(0),
            ],
        ),
        (
            "bad values and steps",
            with(
                vec![
                    inst(),
                    Call::SetReal(
                        0,
                        vec![
                            (0, RealV::Nan),
                            (1, RealV::Inf(true)),
                            (2, RealV::Huge(false)),
                        ],
                        Ptrs::Valid,
                    ),
                ],
                with(
                    init(),
                    vec![
                        Call::DoStep(0, At::Nan, Step::Good(1e-3)),
                        Call::DoStep(0, At::Off(0.5), Step::Good(1e-3)),
                        Call::DoStep(0, At::Now, Step::Zero),
                        Call::DoStep(0, At::Now, Step::Negative),
                        Call::DoStep(0, At::Now, Step::Inf),
                        Call::DoStep(0, At::Rounded(0.5), Step::Good(1e-3)),
                        Call::GetReal(0, vec![0, 1], Ptrs::NullVr),
                        Call::GetInteger(0, vec![0], Ptrs::NullValue),
                        Call::SetString(0, vec![(0, 2), (1, 3)], Ptrs::Valid),
                        Call::DebugLogging(0, true, 2),
                        Call::DebugLogging(0, true, 4),
                        Call::Unsupported(0, 0),
                        Call::Free(NULL_TARGET),
                        Call::Inquiry,
                    ],
                ),
            ),
        ),
        (
            // Found by the fuzzer: PilotModel (x = 1.46e308) and
            // LunarSimulator (bridge_acceleration_command = 1e300) reported
            // fmi2OK with NaN outputs.
            "inputs beyond what the model can compute with",
            [
                init(),
                each_input(inputs, RealV::Huge(false)),
                steps(2),
                vec![
                    Call::Reset(0),
                    Call::Setup(0, 0, 0.0, None),
                    Call::Enter(0),
                    Call::Exit(0),
                ],
                each_input(inputs, RealV::Any(HUGE)),
                steps(20),
            ]
            .concat(),
        ),
        (
            "two instances",
            with(
                with(
                    init(),
                    vec![
                        inst(),
                        Call::Setup(1, 0, 0.0, None),
                        Call::Enter(1),
                        Call::Exit(1),
                        Call::GetState(0, None),
                    ],
                ),
                with(
                    steps(10),
                    vec![
                        Call::DoStep(1, At::Now, Step::Good(1e-3)),
                        Call::Free(0),
                        Call::DoStep(0, At::Now, Step::Good(1e-3)),
                    ],
                ),
            ),
        ),
    ]
}

/// Every instance function once in every state the FMU can be brought to
/// (fmi2DoStep never returns fmi2Discard here, so "step failed" is not
/// reachable): a fresh instance per pair, the prefix that reaches the
/// state, the call. The random sequences reach some pairs rarely (a
/// terminate in the error state); the model's table is checked on all.
fn state_matrix(bin: &Binary, inputs: &[u32]) -> usize {
    let inst = || Call::Instantiate {
        name: 0,
        guid: 0,
        kind: 1,
        null_callbacks: false,
        logging: false,
    };
    let init = vec![
        inst(),
        Call::Setup(0, 0, 0.0, None),
        Call::Enter(0),
        Call::Exit(0),
    ];
    // The error state: inputs of 1.46e308 carry the outputs beyond f64
    // (the step that does is fmi2Error) where the model's arithmetic
    // overflows (not ThrustStand's: see below); MassController's outputs stay
    // finite (it measures phase and frequency), and mode 4 with its
    // inputs unconnected is its error after 2 s.
    let to_error = match bin
        .vars()
        .iter()
        .position(|v| v.name == "mode")
        .filter(|_| bin.entry.model_identifier() == "MassController")
    {
        Some(mode) => vec![
            inst(),
            Call::SetInteger(0, vec![(mode as u32, IntV::Small(4))], Ptrs::Valid),
            Call::Setup(0, 0, 0.0, None),
            Call::Enter(0),
            Call::Exit(0),
        ],
        None => [init.clone(), each_input(inputs, RealV::Any(HUGE))].concat(),
    };
    let step = || Call::DoStep(0, At::Now, Step::Good(1e-3));
    let prefixes: Vec<(St, Vec<Call>)> = vec![
        (St::Instantiated, vec![inst()]),
        (St::InitializationMode, vec![inst(), Call::Enter(0)]),
        (St::StepComplete, init.clone()),
        (
            St::Terminated,
            [init.clone(), vec![Call::Terminate(0)]].concat(),
        ),
        // Stepped until it is reached, below.
        (St::Error, to_error),
    ];
    let input = inputs[0];
    let calls = vec![
        Call::DebugLogging(0, true, 1),
        Call::Setup(0, 0, 0.0, None),
        Call::Enter(0),
        Call::Exit(0),
        Call::Terminate(0),
        Call::Reset(0),
        Call::GetReal(0, vec![input], Ptrs::Valid),
        Call::GetInteger(0, vec![input], Ptrs::Valid),
        Call::GetBoolean(0, vec![input], Ptrs::Valid),
        Call::GetString(0, vec![], Ptrs::Valid),
        Call::SetReal(0, vec![(input, RealV::Start)], Ptrs::Valid),
        Call::SetInteger(0, vec![], Ptrs::Valid),
        Call::SetBoolean(0, vec![], Ptrs::Valid),
        Call::SetString(0, vec![], Ptrs::Valid),
        Call::GetState(0, None),
        Call::SetState(0, Some(0)),
        Call::FreeState(0, Some(0)),
        Call::StateSize(0, Some(0), false),
        Call::Serialize(0, Some(0), 0),
        Call::Deserialize(0, Blob::Valid(0), None),
        Call::Unsupported(0, 0),
        Call::Unsupported(0, 1),
        Call::Unsupported(0, 2),
        step(),
        Call::CancelStep(0),
        Call::Status(0, 0, 0, false),
        Call::Status(0, 1, fmi2::abi::fmi2LastSuccessfulTime, false),
        Call::Status(0, 2, 0, false),
        Call::Status(0, 3, fmi2::abi::fmi2Terminated, false),
        Call::Status(0, 4, 0, false),
    ];
    let mut pairs = 0;
    'prefixes: for (st, prefix) in &prefixes {
        for c in &calls {
            let mut run = Run::new(bin);
            // A state made (and serialized) in this state, for the state
            // functions.
            for p in prefix {
                run.exec(p);
            }
            for _ in 0..1000 {
                if run.live[0].known.st != St::StepComplete || *st != St::Error {
                    break;
                }
                run.exec(&Call::DoStep(0, At::Now, Step::Good(5e-3)));
            }
            if *st == St::Error && run.live[0].known.st == St::StepComplete {
                // A model whose outputs stay finite for the largest inputs
                // it accepts (the stand's exact transition does not
                // overflow where an explicit scheme's stages did) has no
                // error state to reach from legal calls.
                println!(
                    "{}: still stepping after 1000 steps at the largest inputs: no error state to test",
                    bin.entry.model_identifier()
                );
                continue 'prefixes;
            }
            assert_eq!(run.live[0].known.st, *st, "the prefix for {st:?}");
            run.exec(&Call::GetState(0, None));
            run.exec(&Call::Serialize(0, Some(0), 0));
            run.exec(c);
            run.finish();
            pairs += 1;
        }
    }
    pairs
}

/// 0: nothing; 1: an instance; 2: an initialized instance.
fn prefix(start: u8) -> Vec<Call> {
    let inst = Call::Instantiate {
        name: 0,
        guid: 0,
        kind: 1,
        null_callbacks: false,
        logging: false,
    };
    match start {
        0 => vec![],
        1 => vec![inst],
        _ => vec![
            inst,
            Call::Setup(0, 0, 0.0, None),
            Call::Enter(0),
            Call::Exit(0),
        ],
    }
}

fn run_sequence(bin: &Binary, calls: &[Call]) -> Counts {
    let mut run = Run::new(bin);
    for c in calls {
        run.exec(c);
    }
    run.finish()
}

#[test]
fn random_call_sequences_keep_every_fmi_rule() {
    let cases = env_u32("SKYTOP_FUZZ_CASES", 256);
    let calls = env_u32("SKYTOP_FUZZ_CALLS", 200) as usize;
    let seed = env_u32("SKYTOP_FUZZ_SEED", 1);
    let dir = tempfile::tempdir().unwrap();
    let paths = skytop::package::package_all(dir.path())
        .expect("package the FMUs (cargo build --workspace first)");
    let mut failures = Vec::new();
    for entry in FMUS {
        let id = entry.model_identifier();
        let path: PathBuf = paths
            .iter()
            .find(|p| p.file_name().is_some_and(|f| *f == *entry.fmu_file_name()))
            .expect("packaged")
            .clone();
        let bin = Binary::load(&path, entry);
        let t0 = std::time::Instant::now();
        let totals = std::cell::RefCell::new(Counts::new());
        let inputs: Vec<u32> = (0u32..)
            .zip(entry.info.variables)
            .filter(|(_, v)| v.causality == Causality::Input && v.var_type() == VarType::Real)
            .map(|(r, _)| r)
            .collect();
        assert!(!inputs.is_empty(), "{id} has no Real input to fuzz");
        let pairs = state_matrix(&bin, &inputs);
        println!("{id}: {pairs} (state, function) pairs, each from a fresh instance");
        for (name, seq) in corpus(&inputs) {
            let c = run_sequence(&bin, &seq);
            let sum = |k: usize| c.values().map(|v| v[k]).sum::<usize>();
            println!(
                "{id}: corpus '{name}': OK {}, Discard {}, Error {}",
                sum(0),
                sum(2),
                sum(3)
            );
        }
        let config = Config {
            cases,
            failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
            rng_algorithm: RngAlgorithm::ChaCha,
            max_shrink_iters: 2048,
            ..Config::default()
        };
        let mut key = [0u8; 32];
        key[..4].copy_from_slice(&seed.to_le_bytes());
        key[4..4 + id.len().min(28)].copy_from_slice(&id.as_bytes()[..id.len().min(28)]);
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
        let n_vars = entry.info.variables.len() as u32;
        // Most sequences start from an instance, many from an initialized
        // one, so that the random calls reach every state.
        let start = prop_oneof![1 => Just(0u8), 2 => Just(1u8), 3 => Just(2u8)];
        let all_inputs: Vec<u32> = (0u32..)
            .zip(entry.info.variables)
            .filter(|(_, v)| v.causality == Causality::Input)
            .map(|(r, _)| r)
            .collect();
        let strategy = (start, vec(call(n_vars, all_inputs), 1..=calls));
        let result = runner.run(&strategy, |(start, body)| {
            let mut seq = prefix(start);
            seq.extend(body);
            let c = run_sequence(&bin, &seq);
            let mut t = totals.borrow_mut();
            for (f, n) in c {
                let e = t.entry(f).or_default();
                for k in 0..6 {
                    e[k] += n[k];
                }
            }
            Ok(())
        });
        let totals = totals.into_inner();
        let sum = |k: usize| totals.values().map(|v| v[k]).sum::<usize>();
        println!(
            "{id}: {cases} random sequences of up to {calls} calls (seed {seed}) in {:.1} s: OK {}, Warning {}, Discard {}, Error {}; {} messages logged",
            t0.elapsed().as_secs_f64(),
            sum(0),
            sum(1),
            sum(2),
            sum(3),
            bin.log_len()
        );
        for (f, n) in &totals {
            println!(
                "    {f:<30} OK {:>6}  Discard {:>5}  Error {:>6}",
                n[0], n[2], n[3]
            );
        }
        match result {
            Ok(()) => {
                // Every instance function was called, and each one that
                // can succeed did (CancelStep and the three unsupported
                // functions never do).
                for f in fmi2::abi::COSIMULATION_FUNCTIONS {
                    if matches!(
                        f,
                        "fmi2GetTypesPlatform"
                            | "fmi2GetVersion"
                            | "fmi2Instantiate"
                            | "fmi2FreeInstance"
                    ) {
                        continue;
                    }
                    let n = totals
                        .get(f)
                        .unwrap_or_else(|| panic!("{id}: {f} never called"));
                    let never_ok = matches!(
                        f,
                        "fmi2CancelStep"
                            | "fmi2GetDirectionalDerivative"
                            | "fmi2SetRealInputDerivatives"
                            | "fmi2GetRealOutputDerivatives"
                            | "fmi2GetStatus"
                            | "fmi2GetIntegerStatus"
                            | "fmi2GetStringStatus"
                    );
                    assert!(never_ok || n[0] > 0, "{id}: {f} never succeeded");
                }
            }
            Err(e) => failures.push(format!("{id}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
