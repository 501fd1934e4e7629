//! The FMI 2.0 C ABI as seen by an importer: types, the table of the 34
//! co-simulation functions resolved from the shared library, and the logger
//! glue (`csrc/logger.c`). All `unsafe` of the runner lives in this file.

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::Path;
use std::ptr;
use std::sync::{Arc, Mutex};

use libloading::Library;

use crate::fmu::{FmuError, LogRecord, Status};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = c_uint;
pub type Fmi2Status = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;
pub const FMI2_COSIMULATION: c_int = 1;

pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...);
pub type CallbackAllocate = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type CallbackFree = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, Fmi2Status);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: CallbackLogger,
    pub allocate_memory: CallbackAllocate,
    pub free_memory: CallbackFree,
    pub step_finished: Option<StepFinished>,
    pub component_environment: ComponentEnvironment,
}

type LogSink =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `skytop_logger_env` in `csrc/logger.c`.
#[repr(C)]
pub struct LoggerEnv {
    sink: LogSink,
    user: *mut c_void,
}

extern "C" {
    fn skytop_logger(
        env: ComponentEnvironment,
        instance: Fmi2String,
        status: Fmi2Status,
        category: Fmi2String,
        message: Fmi2String,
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

        /// Names of all co-simulation functions, for validation.
        pub const SYMBOLS: &[&str] = &[$($sym),*];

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
    set_debug_logging: "fmi2SetDebugLogging" => fn(Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    instantiate: "fmi2Instantiate" => fn(Fmi2String, c_int, Fmi2String, Fmi2String, *const CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> Fmi2Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Fmi2Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Fmi2Status;
    terminate: "fmi2Terminate" => fn(Component) -> Fmi2Status;
    reset: "fmi2Reset" => fn(Component) -> Fmi2Status;
    get_real: "fmi2GetReal" => fn(Component, *const ValueReference, usize, *mut f64) -> Fmi2Status;
    get_integer: "fmi2GetInteger" => fn(Component, *const ValueReference, usize, *mut c_int) -> Fmi2Status;
    get_boolean: "fmi2GetBoolean" => fn(Component, *const ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
    get_string: "fmi2GetString" => fn(Component, *const ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
    set_real: "fmi2SetReal" => fn(Component, *const ValueReference, usize, *const f64) -> Fmi2Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const ValueReference, usize, *const c_int) -> Fmi2Status;
    set_boolean: "fmi2SetBoolean" => fn(Component, *const ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
    set_string: "fmi2SetString" => fn(Component, *const ValueReference, usize, *const Fmi2String) -> Fmi2Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut FmuStatePtr) -> Fmi2Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, FmuStatePtr) -> Fmi2Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut FmuStatePtr) -> Fmi2Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Component, FmuStatePtr, *mut usize) -> Fmi2Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Component, FmuStatePtr, *mut c_char, usize) -> Fmi2Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Component, *const c_char, usize, *mut FmuStatePtr) -> Fmi2Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Component, *const ValueReference, usize, *const ValueReference, usize, *const f64, *mut f64) -> Fmi2Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const ValueReference, usize, *const c_int, *const f64) -> Fmi2Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Component, *const ValueReference, usize, *const c_int, *mut f64) -> Fmi2Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, Fmi2Boolean) -> Fmi2Status;
    cancel_step: "fmi2CancelStep" => fn(Component) -> Fmi2Status;
    get_status: "fmi2GetStatus" => fn(Component, c_int, *mut Fmi2Status) -> Fmi2Status;
    get_real_status: "fmi2GetRealStatus" => fn(Component, c_int, *mut f64) -> Fmi2Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Component, c_int, *mut c_int) -> Fmi2Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Component, c_int, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status: "fmi2GetStringStatus" => fn(Component, c_int, *mut Fmi2String) -> Fmi2Status;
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
/// pointers to (callbacks, logger environment, log target). Calls are
/// serialised by `lock`, so the component is never entered from two threads
/// at once (FMI 2.0 allows one call at a time per instance).
pub struct RawInstance {
    binary: Arc<Binary>,
    component: Component,
    lock: Mutex<()>,
    // The FMU may keep these pointers until fmi2FreeInstance: boxed so they
    // do not move, dropped after the component is freed (see Drop).
    _callbacks: Box<CallbackFunctions>,
    _env: Box<LoggerEnv>,
    _target: Box<LogTarget>,
}

// SAFETY: the component pointer is only dereferenced by the FMU, and every
// call into it goes through `call`, which holds `lock`; FMI 2.0 allows an
// instance to be used from any thread as long as calls do not overlap. The
// boxed callback data is immutable after instantiation (the log records sit
// behind a Mutex).
unsafe impl Send for RawInstance {}
// SAFETY: see `Send`: shared access is serialised by `lock`.
unsafe impl Sync for RawInstance {}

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
        let callbacks = Box::new(CallbackFunctions {
            logger: skytop_logger,
            allocate_memory: skytop_calloc,
            free_memory: skytop_free,
            step_finished: None,
            component_environment: (&mut *env) as *mut LoggerEnv as *mut c_void,
        });
        // SAFETY: all strings are NUL-terminated and live across the call;
        // `callbacks` (and the environment and target it points to) are boxed
        // and owned by the returned instance, so they outlive the component.
        let component = unsafe {
            (binary.functions.instantiate)(
                name.as_ptr(),
                FMI2_COSIMULATION,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                FMI2_FALSE, // visible
                if args.logging_on {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                },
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
            lock: Mutex::new(()),
            _callbacks: callbacks,
            _env: env,
            _target: target,
        })
    }

    fn call<R>(&self, f: impl FnOnce(&Functions, Component) -> R) -> R {
        let _guard = self.lock.lock().unwrap_or_else(|p| p.into_inner());
        f(&self.binary.functions, self.component)
    }

    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe {
            (f.setup_experiment)(
                c,
                tolerance.is_some() as Fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as Fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.enter_initialization_mode)(c) })
    }

    pub fn exit_initialization_mode(&self) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.exit_initialization_mode)(c) })
    }

    pub fn terminate(&self) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.terminate)(c) })
    }

    pub fn reset(&self) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.reset)(c) })
    }

    pub fn do_step(&self, t: f64, h: f64) -> Fmi2Status {
        // SAFETY: `component` is a live instance of this binary.
        self.call(|f, c| unsafe { (f.do_step)(c, t, h, FMI2_TRUE) })
    }

    pub fn get_real(&self, vr: &[ValueReference], out: &mut [f64]) -> Fmi2Status {
        debug_assert_eq!(vr.len(), out.len());
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_real)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_integer(&self, vr: &[ValueReference], out: &mut [c_int]) -> Fmi2Status {
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_integer)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_boolean(&self, vr: &[ValueReference], out: &mut [Fmi2Boolean]) -> Fmi2Status {
        let n = vr.len().min(out.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.get_boolean)(c, vr.as_ptr(), n, out.as_mut_ptr()) })
    }

    pub fn get_string(&self, vr: ValueReference) -> (Fmi2Status, String) {
        let mut p: Fmi2String = ptr::null();
        // SAFETY: one value reference, one output slot. The returned string is
        // owned by the FMU and valid until the next call: it is copied while
        // the lock is still held.
        self.call(|f, c| {
            let s = unsafe { (f.get_string)(c, &vr, 1, &mut p) };
            (s, cstr_lossy(p))
        })
    }

    pub fn set_real(&self, vr: &[ValueReference], v: &[f64]) -> Fmi2Status {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_real)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_integer(&self, vr: &[ValueReference], v: &[c_int]) -> Fmi2Status {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_integer)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_boolean(&self, vr: &[ValueReference], v: &[Fmi2Boolean]) -> Fmi2Status {
        let n = vr.len().min(v.len());
        // SAFETY: both buffers hold at least `n` elements.
        self.call(|f, c| unsafe { (f.set_boolean)(c, vr.as_ptr(), n, v.as_ptr()) })
    }

    pub fn set_string(&self, vr: ValueReference, v: &str) -> Result<Fmi2Status, FmuError> {
        let s = CString::new(v).map_err(|_| FmuError::Instantiate {
            instance: String::new(),
            message: "string value contains a NUL byte".into(),
        })?;
        let p = s.as_ptr();
        // SAFETY: one value reference and one NUL-terminated string, alive
        // during the call (the FMU copies it).
        Ok(self.call(|f, c| unsafe { (f.set_string)(c, &vr, 1, &p) }))
    }

    pub fn get_fmu_state(&self, state: &mut FmuStatePtr) -> Fmi2Status {
        // SAFETY: `state` is a valid out-pointer; a NULL input asks the FMU
        // for a new state, a non-NULL one is a state of this component.
        self.call(|f, c| unsafe { (f.get_fmu_state)(c, state) })
    }

    pub fn set_fmu_state(&self, state: FmuStatePtr) -> Fmi2Status {
        // SAFETY: `state` was returned by fmi2GetFMUstate/DeSerializeFMUstate
        // of this component and has not been freed (owned by an `FmuState`).
        self.call(|f, c| unsafe { (f.set_fmu_state)(c, state) })
    }

    pub fn free_fmu_state(&self, state: &mut FmuStatePtr) -> Fmi2Status {
        // SAFETY: as for `set_fmu_state`; the FMU sets `*state` to NULL.
        self.call(|f, c| unsafe { (f.free_fmu_state)(c, state) })
    }

    pub fn serialize_fmu_state(&self, state: FmuStatePtr) -> (Fmi2Status, Vec<u8>) {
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
            let s =
                unsafe { (f.serialize_fmu_state)(c, state, buf.as_mut_ptr() as *mut c_char, size) };
            (s, buf)
        })
    }

    pub fn deserialize_fmu_state(&self, bytes: &[u8], state: &mut FmuStatePtr) -> Fmi2Status {
        // SAFETY: `bytes` is a valid buffer of `bytes.len()` bytes; `state`
        // is a valid out-pointer.
        self.call(|f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr() as *const c_char, bytes.len(), state)
        })
    }
}

impl Drop for RawInstance {
    fn drop(&mut self) {
        // SAFETY: the component is live and freed exactly once, here; every
        // `FmuState` holds an `Arc` to the owner of this instance, so none
        // outlives it. The callback boxes are dropped after this call.
        self.call(|f, c| unsafe { (f.free_instance)(c) });
    }
}
