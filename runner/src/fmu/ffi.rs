//! The FMI 2.0 C ABI as seen by an importer: types, the table of the 34
//! co-simulation functions resolved from the shared library, and the logger
//! glue (`csrc/logger.c`). All `unsafe` of the runner lives in this file.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::ptr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use fmi2::abi::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component,
    fmi2ComponentEnvironment, fmi2FMUstate, fmi2False, fmi2Integer, fmi2Real, fmi2Status,
    fmi2StatusKind, fmi2String, fmi2True, fmi2Type, fmi2ValueReference,
};
use libloading::Library;

use crate::fmu::{FmuError, LogRecord, Status};

/// An `fmi2Status` as a foreign binary returns it: read as the C enum's
/// `int`, because an out-of-range code stored in [`fmi2Status`] (a Rust
/// enum) would be undefined behaviour. [`Status::from_raw`] maps it (the
/// codes are `fmi2Status`'s discriminants).
pub type RawStatus = c_int;

/// The 34 co-simulation function names (`fmi2::abi`'s list, shared with the
/// export layer's conformance tests).
pub const SYMBOLS: &[&str] = &fmi2::abi::COSIMULATION_FUNCTIONS;

type LogSink =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `skytop_logger_env` in `csrc/logger.c`.
#[repr(C)]
pub struct LoggerEnv {
    sink: LogSink,
    user: *mut c_void,
}

// `csrc/logger.c`. The logger is declared with the `fmi2CallbackLogger`
// prototype of `fmi2::abi` (the C side reads the status as the enum's int).
extern "C" {
    fn skytop_logger(
        env: fmi2ComponentEnvironment,
        instance: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn skytop_calloc(nobj: usize, size: usize) -> *mut c_void;
    fn skytop_free(obj: *mut c_void);
}

/// Where an instance's log messages go.
pub struct LogTarget {
    pub instance: String,
    pub records: Arc<Mutex<Vec<LogRecord>>>,
    /// Echo every message (else only warnings and worse) to stderr.
    pub echo_all: bool,
}

fn cstr_lossy(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings (FMI 2.0 §2.1.5); the
    // pointer was checked for NULL above and is only read during the call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The fixed-arity sink called by the C shim.
///
/// # Safety
/// `user` must be the `LogTarget` pointer stored in the `LoggerEnv` of a
/// live instance; the strings must be NULL or NUL-terminated.
unsafe extern "C" fn log_sink(
    user: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if user.is_null() {
        return;
    }
    // No panic may cross the C ABI.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: `user` points to the boxed `LogTarget` owned by the
        // instance, which outlives every call the FMU makes (it is dropped
        // after fmi2FreeInstance).
        let target = unsafe { &*(user as *const LogTarget) };
        let record = LogRecord {
            instance: {
                let s = cstr_lossy(instance);
                if s.is_empty() {
                    target.instance.clone()
                } else {
                    s
                }
            },
            status: Status::from_raw(status),
            category: cstr_lossy(category),
            message: cstr_lossy(message),
        };
        if target.echo_all || record.status >= Status::Warning {
            eprintln!(
                "[{}] {:?} {}: {}",
                record.instance, record.status, record.category, record.message
            );
        }
        if let Ok(mut v) = target.records.lock() {
            v.push(record);
        }
    }));
}

macro_rules! fmi_functions {
    ($( $field:ident : $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        /// The 34 FMI 2.0 co-simulation functions, resolved once per FMU.
        #[allow(non_snake_case, dead_code)]
        pub struct Functions {
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl Functions {
            /// The symbols of the table, in order (checked against [`SYMBOLS`]).
            #[cfg(test)]
            const TABLE_SYMBOLS: &'static [&'static str] = &[$($sym),*];
        }

        impl Functions {
            fn resolve(lib: &Library, path: &Path) -> Result<Self, FmuError> {
                Ok(Functions {
                    $( $field: {
                        // SAFETY: the symbol type is the FMI 2.0 prototype of
                        // `$sym` (fmi2FunctionTypes.h); the function pointer is
                        // copied out and only used while `lib` is kept loaded
                        // (the `Library` lives in the same `Arc` as this table).
                        let s = unsafe {
                            lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($sym, "\0").as_bytes())
                        }
                        .map_err(|_| FmuError::MissingSymbol { path: path.to_path_buf(), symbol: $sym.to_owned() })?;
                        *s
                    }, )*
                })
            }
        }
    };
}

fmi_functions! {
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> RawStatus;
    instantiate: "fmi2Instantiate" => fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    free_instance: "fmi2FreeInstance" => fn(fmi2Component);
    setup_experiment: "fmi2SetupExperiment" => fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> RawStatus;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(fmi2Component) -> RawStatus;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(fmi2Component) -> RawStatus;
    terminate: "fmi2Terminate" => fn(fmi2Component) -> RawStatus;
    reset: "fmi2Reset" => fn(fmi2Component) -> RawStatus;
    get_real: "fmi2GetReal" => fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> RawStatus;
    get_integer: "fmi2GetInteger" => fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> RawStatus;
    get_boolean: "fmi2GetBoolean" => fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> RawStatus;
    get_string: "fmi2GetString" => fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> RawStatus;
    set_real: "fmi2SetReal" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> RawStatus;
    set_integer: "fmi2SetInteger" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> RawStatus;
    set_boolean: "fmi2SetBoolean" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> RawStatus;
    set_string: "fmi2SetString" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> RawStatus;
    get_fmu_state: "fmi2GetFMUstate" => fn(fmi2Component, *mut fmi2FMUstate) -> RawStatus;
    set_fmu_state: "fmi2SetFMUstate" => fn(fmi2Component, fmi2FMUstate) -> RawStatus;
    free_fmu_state: "fmi2FreeFMUstate" => fn(fmi2Component, *mut fmi2FMUstate) -> RawStatus;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(fmi2Component, fmi2FMUstate, *mut usize) -> RawStatus;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> RawStatus;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> RawStatus;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const fmi2Real, *mut fmi2Real) -> RawStatus;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real) -> RawStatus;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real) -> RawStatus;
    do_step: "fmi2DoStep" => fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> RawStatus;
    cancel_step: "fmi2CancelStep" => fn(fmi2Component) -> RawStatus;
    // The status queries' out-parameter is an fmi2Status from the FMU: read
    // as its int, like the return values.
    get_status: "fmi2GetStatus" => fn(fmi2Component, fmi2StatusKind, *mut RawStatus) -> RawStatus;
    get_real_status: "fmi2GetRealStatus" => fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> RawStatus;
    get_integer_status: "fmi2GetIntegerStatus" => fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> RawStatus;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> RawStatus;
    get_string_status: "fmi2GetStringStatus" => fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> RawStatus;
}

/// What a binary's first bytes say it was built for: `None` when the header
/// is not one of the executable formats FMUs ship (ELF, PE, Mach-O).
fn binary_target(header: &[u8]) -> Option<String> {
    match header {
        [0x7f, b'E', b'L', b'F', class, data, ..] if header.len() >= 20 => {
            let machine = if *data == 2 {
                u16::from_be_bytes([header[18], header[19]])
            } else {
                u16::from_le_bytes([header[18], header[19]])
            };
            let arch = match machine {
                0x03 => "x86",
                0x28 => "arm",
                0x3e => "x86_64",
                0xb7 => "aarch64",
                0xf3 => "riscv",
                0x14 | 0x15 => "powerpc",
                other => return Some(format!("ELF, machine 0x{other:x}")),
            };
            let bits = if *class == 1 { "32-bit" } else { "64-bit" };
            Some(format!("ELF {bits} {arch}"))
        }
        [b'M', b'Z', ..] => Some("Windows (PE)".to_owned()),
        [0xcf, 0xfa, 0xed, 0xfe, ..]
        | [0xce, 0xfa, 0xed, 0xfe, ..]
        | [0xca, 0xfe, 0xba, 0xbe, ..] => Some("macOS (Mach-O)".to_owned()),
        _ => None,
    }
}

/// What this importer can load, in [`binary_target`]'s words.
fn host_target() -> Option<&'static str> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    match std::env::consts::ARCH {
        "x86_64" => Some("ELF 64-bit x86_64"),
        "aarch64" => Some("ELF 64-bit aarch64"),
        _ => None,
    }
}

/// Refuses a binary built for another platform with a message naming both
/// (the dynamic loader's own text, e.g. "wrong ELF class", names neither).
/// Headers it cannot classify are left to the loader.
fn check_architecture(path: &Path) -> Result<(), FmuError> {
    let Some(host) = host_target() else {
        return Ok(());
    };
    let mut header = [0u8; 20];
    let n = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| FmuError::Load {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut n = 0;
        while n < header.len() {
            match f.read(&mut header[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) => {
                    return Err(FmuError::Load {
                        path: path.to_path_buf(),
                        message: e.to_string(),
                    })
                }
            }
        }
        n
    };
    match binary_target(&header[..n]) {
        Some(target) if target != host => Err(FmuError::Load {
            path: path.to_path_buf(),
            message: format!(
                "the binary is built for {target}, this importer runs on {host} \
                 (the FMU needs a binary for this platform)"
            ),
        }),
        _ => Ok(()),
    }
}

/// A loaded shared library and its function table.
pub struct Binary {
    pub functions: Functions,
    // Kept last so it is dropped after nothing can call into it.
    _lib: Library,
}

impl Binary {
    /// Loads the shared library and resolves all 34 co-simulation functions.
    pub fn load(path: &Path) -> Result<Self, FmuError> {
        if !path.is_file() {
            return Err(FmuError::MissingBinary {
                path: path.to_path_buf(),
            });
        }
        check_architecture(path)?;
        // SAFETY: loading a shared library runs its initialisers. The library
        // is an FMU binary the user asked to run; this is the point of an
        // importer. The handle is kept for as long as any function is used.
        let lib = unsafe { Library::new(path) }.map_err(|e| FmuError::Load {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let functions = Functions::resolve(&lib, path)?;
        Ok(Binary {
            functions,
            _lib: lib,
        })
    }

    /// Which of [`SYMBOLS`] the library lacks (for validation).
    pub fn missing_symbols(path: &Path) -> Result<Vec<String>, FmuError> {
        check_architecture(path)?;
        // SAFETY: as in `load`.
        let lib = unsafe { Library::new(path) }.map_err(|e| FmuError::Load {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut missing = Vec::new();
        for s in SYMBOLS {
            let name = format!("{s}\0");
            // SAFETY: only the presence of the symbol is checked; it is not
            // called and the pointer is not kept.
            let found = unsafe { lib.get::<*const c_void>(name.as_bytes()) }.is_ok();
            if !found {
                missing.push((*s).to_owned());
            }
        }
        Ok(missing)
    }

    /// `fmi2GetVersion()`.
    pub fn version(&self) -> String {
        // SAFETY: fmi2GetVersion takes no arguments and returns a static
        // NUL-terminated string (or NULL, handled by `cstr_lossy`).
        let p = unsafe { (self.functions.get_version)() };
        cstr_lossy(p)
    }

    /// `fmi2GetTypesPlatform()`.
    pub fn types_platform(&self) -> String {
        // SAFETY: as for fmi2GetVersion.
        let p = unsafe { (self.functions.get_types_platform)() };
        cstr_lossy(p)
    }
}

/// One raw instance: the component pointer and everything the FMU may keep
/// pointers to (callbacks, logger environment, log target).
///
/// The component is never entered from two threads at once (FMI 2.0 allows
/// one call at a time per instance), without a lock: every call goes
/// through an [`Exclusive`] handle, which only the owning `Instance` makes,
/// through `&mut self`, and the drop. The saved FMU states, which share
/// this instance, never enter the component: a state dropped while the
/// instance lives is queued in `pending` ([`RawInstance::defer_free`]) and
/// freed after the next call, or at the drop.
pub struct RawInstance {
    binary: Arc<Binary>,
    component: fmi2Component,
    /// FMU states dropped, to be freed after the next call.
    pending: Mutex<Vec<SendState>>,
    /// Whether `pending` is non-empty (read on every call without the lock).
    has_pending: AtomicBool,
    // The FMU may keep these pointers until fmi2FreeInstance: boxed so they
    // do not move, dropped after the component is freed (see Drop).
    _callbacks: Box<fmi2CallbackFunctions>,
    _env: Box<LoggerEnv>,
    _target: Box<LogTarget>,
}

// SAFETY: the component pointer is only dereferenced by the FMU, and every
// call into it goes through an `Exclusive` handle, of which one exists at a
// time (see `RawInstance`); FMI 2.0 allows an instance to be used from any
// thread as long as calls do not overlap. The boxed callback data is
// immutable after instantiation (the log records sit behind a Mutex).
unsafe impl Send for RawInstance {}
// SAFETY: shared access (the FMU states' `defer_free`) touches only
// `pending` and `has_pending`, behind a Mutex and an atomic.
unsafe impl Sync for RawInstance {}

/// An FMU state queued for freeing.
struct SendState(fmi2FMUstate);

// SAFETY: the pointer is only handed back to the FMU, by the one caller of
// the component (an `Exclusive` handle).
unsafe impl Send for SendState {}

/// The right to call into a [`RawInstance`]'s component: no other call into
/// it runs while a handle is used.
pub struct Exclusive<'a>(&'a RawInstance);

pub struct InstantiateArgs<'a> {
    pub name: &'a str,
    pub guid: &'a str,
    pub resource_uri: &'a str,
    pub logging_on: bool,
    pub target: LogTarget,
}

impl RawInstance {
    pub fn instantiate(binary: Arc<Binary>, args: InstantiateArgs<'_>) -> Result<Self, FmuError> {
        let bad = |what: &str| FmuError::Instantiate {
            instance: args.name.to_owned(),
            message: format!("{what} contains a NUL byte"),
        };
        let name = CString::new(args.name).map_err(|_| bad("instance name"))?;
        let guid = CString::new(args.guid).map_err(|_| bad("guid"))?;
        let uri = CString::new(args.resource_uri).map_err(|_| bad("resource URI"))?;
        let records = args.target.records.clone();
        let mut target = Box::new(args.target);
        let mut env = Box::new(LoggerEnv {
            sink: log_sink,
            user: (&mut *target) as *mut LogTarget as *mut c_void,
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(skytop_logger),
            allocateMemory: Some(skytop_calloc),
            freeMemory: Some(skytop_free),
            stepFinished: None,
            componentEnvironment: (&mut *env) as *mut LoggerEnv as fmi2ComponentEnvironment,
        });
        // SAFETY: all strings are NUL-terminated and live across the call;
        // `callbacks` (and the environment and target it points to) are boxed
        // and owned by the returned instance, so they outlive the component.
        let component = unsafe {
            (binary.functions.instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                fmi2False, // visible
                if args.logging_on { fmi2True } else { fmi2False },
            )
        };
        if component.is_null() {
            let last = records
                .lock()
                .ok()
                .and_then(|v| v.last().map(|r| r.message.clone()))
                .unwrap_or_else(|| "no message logged".to_owned());
            return Err(FmuError::Instantiate {
                instance: args.name.to_owned(),
                message: format!("fmi2Instantiate returned NULL: {last}"),
            });
        }
        Ok(RawInstance {
            binary,
            component,
            pending: Mutex::new(Vec::new()),
            has_pending: AtomicBool::new(false),
            _callbacks: callbacks,
            _env: env,
            _target: target,
        })
    }

    /// The handle through which the component is called.
    ///
    /// # Safety
    /// No other call into the component may run while the handle is used:
    /// the caller is the owning `Instance`, through `&mut self`, or the drop.
    pub unsafe fn exclusive(&self) -> Exclusive<'_> {
        Exclusive(self)
    }

    /// Frees `state` (a state of this component) after the next call into
    /// the component, or at the drop: a state may be dropped on any thread,
    /// while the component is in a call.
    pub fn defer_free(&self, state: fmi2FMUstate) {
        let mut pending = self.pending.lock().unwrap_or_else(|p| p.into_inner());
        pending.push(SendState(state));
        self.has_pending.store(true, Ordering::Release);
    }
}

impl Exclusive<'_> {
    /// Calls into the component, then frees the states queued meanwhile
    /// (after the call: its arguments stay in their registers).
    #[inline]
    fn call<R>(&self, f: impl FnOnce(&Functions, fmi2Component) -> R) -> R {
        let r = f(&self.0.binary.functions, self.0.component);
        if self.0.has_pending.load(Ordering::Acquire) {
            self.free_pending();
        }
        r
    }

    /// Frees the states queued by [`RawInstance::defer_free`].
    #[cold]
    fn free_pending(&self) {
        let states = {
            let mut pending = self.0.pending.lock().unwrap_or_else(|p| p.into_inner());
            self.0.has_pending.store(false, Ordering::Release);
            std::mem::take(&mut *pending)
        };
        for SendState(mut state) in states {
            // SAFETY: a live state of this component (made by its
            // fmi2GetFMUstate or fmi2DeSerializeFMUstate, freed once: its
            // owner was dropped); the FMU sets `state` to NULL.
            unsafe { (self.0.binary.functions.free_fmu_state)(self.0.component, &mut state) };
        }
    }

    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe {
            (f.setup_experiment)(
                c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.enter_initialization_mode)(c) })
    }

    pub fn exit_initialization_mode(&self) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.exit_initialization_mode)(c) })
    }

    pub fn terminate(&self) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.terminate)(c) })
    }

    pub fn reset(&self) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.reset)(c) })
    }

    pub fn do_step(&self, t: f64, h: f64) -> RawStatus {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.do_step)(c, t, h, fmi2True) })
    }

    pub fn get_real(&self, vr: &[fmi2ValueReference], out: &mut [f64]) -> RawStatus {
        debug_assert_eq!(vr.len(), out.len());
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_real)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_integer(&self, vr: &[fmi2ValueReference], out: &mut [fmi2Integer]) -> RawStatus {
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_integer)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_boolean(&self, vr: &[fmi2ValueReference], out: &mut [fmi2Boolean]) -> RawStatus {
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_boolean)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_string(&self, vr: fmi2ValueReference) -> (RawStatus, String) {
        let mut p: fmi2String = ptr::null();
        // SAFETY: one value reference, one output slot. The returned string is
        // owned by the FMU and valid until the next call: it is copied
        // before this handle can make another.
        self.call(|f, c| {
            let s = unsafe { (f.get_string)(c, &vr, 1, &mut p) };
            (s, cstr_lossy(p))
        })
    }

    pub fn set_real(&self, vr: &[fmi2ValueReference], v: &[f64]) -> RawStatus {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_real)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_integer(&self, vr: &[fmi2ValueReference], v: &[fmi2Integer]) -> RawStatus {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_integer)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_boolean(&self, vr: &[fmi2ValueReference], v: &[fmi2Boolean]) -> RawStatus {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_boolean)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_string(&self, vr: fmi2ValueReference, v: &str) -> Result<RawStatus, FmuError> {
        let s = CString::new(v).map_err(|_| FmuError::Instantiate {
            instance: String::new(),
            message: "string value contains a NUL byte".into(),
        })?;
        let p = s.as_ptr();
        // SAFETY: one value reference and one NUL-terminated string, alive
        // during the call (the FMU copies it).
        Ok(self.call(|f, c| unsafe { (f.set_string)(c, &vr, 1, &p) }))
    }

    pub fn get_fmu_state(&self, state: &mut fmi2FMUstate) -> RawStatus {
        // SAFETY: `state` is a valid out-pointer; a NULL input asks the FMU
        // for a new state, a non-NULL one is a state of this component.
        self.call(|f, c| unsafe { (f.get_fmu_state)(c, state) })
    }

    pub fn set_fmu_state(&self, state: fmi2FMUstate) -> RawStatus {
        // SAFETY: `state` was returned by fmi2GetFMUstate/DeSerializeFMUstate
        // of this component and has not been freed (owned by an `FmuState`).
        self.call(|f, c| unsafe { (f.set_fmu_state)(c, state) })
    }

    pub fn serialize_fmu_state(&self, state: fmi2FMUstate) -> (RawStatus, Vec<u8>) {
        self.call(|f, c| {
            let mut size = 0usize;
            // SAFETY: `state` is a live state of this component; `size` is a
            // valid out-pointer.
            let s = unsafe { (f.serialized_fmu_state_size)(c, state, &mut size) };
            if s > 1 {
                return (s, Vec::new());
            }
            let mut buf = vec![0u8; size];
            // SAFETY: `buf` holds exactly `size` bytes, the size the FMU asked for.
            let s = unsafe {
                (f.serialize_fmu_state)(c, state, buf.as_mut_ptr() as *mut fmi2Byte, size)
            };
            (s, buf)
        })
    }

    pub fn deserialize_fmu_state(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> RawStatus {
        // SAFETY: `bytes` is a valid buffer of `bytes.len()` bytes; `state`
        // is a valid out-pointer.
        self.call(|f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), state)
        })
    }
}

impl Drop for RawInstance {
    fn drop(&mut self) {
        // SAFETY: the last owner (every `FmuState` holds an `Arc` to this
        // instance, so none outlives it): nothing else can call in.
        let this = unsafe { self.exclusive() };
        this.free_pending();
        // SAFETY: the component is live and freed exactly once, here, after
        // the queued states (freed just above; no state is left to queue
        // one). The callback boxes are dropped after this call.
        unsafe { (self.binary.functions.free_instance)(self.component) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_function_table_resolves_every_cosimulation_function() {
        assert_eq!(Functions::TABLE_SYMBOLS, SYMBOLS);
    }

    #[test]
    fn binary_headers_name_their_platform() {
        let mut elf = [0u8; 20];
        elf[..6].copy_from_slice(&[0x7f, b'E', b'L', b'F', 2, 1]);
        elf[18] = 0x3e;
        assert_eq!(binary_target(&elf).as_deref(), Some("ELF 64-bit x86_64"));
        elf[18] = 0xb7;
        assert_eq!(binary_target(&elf).as_deref(), Some("ELF 64-bit aarch64"));
        elf[4] = 1;
        elf[18] = 0x03;
        assert_eq!(binary_target(&elf).as_deref(), Some("ELF 32-bit x86"));
        assert_eq!(binary_target(b"MZ\x90\0").as_deref(), Some("Windows (PE)"));
        assert_eq!(
            binary_target(&[0xcf, 0xfa, 0xed, 0xfe, 7, 0, 0, 1]).as_deref(),
            Some("macOS (Mach-O)")
        );
        // Too short for an ELF header, or not an executable at all: the
        // loader's own error applies.
        assert_eq!(binary_target(&elf[..10]), None);
        assert_eq!(binary_target(b"#!/bin/sh\n"), None);
    }
}
