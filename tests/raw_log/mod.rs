//! The importer's C logger shim (runner/csrc/logger.c, linked into the
//! `skytop` library) set up for tests that call an FMU binary's functions
//! directly: every message the FMU logs is collected as a string.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use fmi2::abi::{fmi2CallbackFunctions, fmi2Status, fmi2String};

type Sink = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `skytop_logger_env` of the importer's C logger shim.
#[repr(C)]
pub struct SinkEnv {
    sink: Sink,
    user: *mut c_void,
}

extern "C" {
    /// The importer's variadic logger (runner/csrc/logger.c).
    fn skytop_logger(
        env: *mut c_void,
        instance: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

unsafe extern "C" fn collect(
    user: *mut c_void,
    _instance: *const c_char,
    _status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `user` is the boxed Mutex<Vec<String>> of `collector`, which
    // its caller keeps alive as long as the instances that log into it.
    let log = unsafe { &*(user as *const Mutex<Vec<String>>) };
    // SAFETY: the shim passes a NUL-terminated message.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push(text);
}

/// The log, the shim's environment and the callbacks, each boxed so that
/// the pointers the FMU keeps stay valid while the caller holds all three.
pub fn collector() -> (
    Box<Mutex<Vec<String>>>,
    Box<SinkEnv>,
    Box<fmi2CallbackFunctions>,
) {
    let log = Box::new(Mutex::new(Vec::new()));
    let mut env = Box::new(SinkEnv {
        sink: collect,
        user: &*log as *const Mutex<Vec<String>> as *mut c_void,
    });
    let callbacks = Box::new(fmi2CallbackFunctions {
        logger: Some(skytop_logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &mut *env as *mut SinkEnv as *mut c_void,
    });
    (log, env, callbacks)
}
