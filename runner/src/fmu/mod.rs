//! FMI 2.0 co-simulation importer.
//!
//! Call flow: [`Fmu::load`] (unzip safely, parse `modelDescription.xml`,
//! load `binaries/linux64/<modelIdentifier>.so`, resolve the 34 functions)
//! → [`Fmu::instantiate`] → [`Instance::setup_experiment`] →
//! [`Instance::enter_initialization_mode`] / [`Instance::exit_initialization_mode`]
//! → [`Instance::do_step`]… → [`Instance::terminate`]; the instance is freed
//! on drop. [`FmuState`] frees its FMU state on drop.
//!
//! Statuses map to `Result`: OK and Warning are success; Discard, Error and
//! Fatal become [`FmuError::Status`] carrying the last logged message.

pub mod archive;
mod ffi;
pub mod model_description;

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub use archive::Limits;
pub use ffi::SYMBOLS;
pub use model_description::{
    variability_name, Causality, ModelDescription, ScalarVariable, VarType, Variability,
};

use fmi2::abi::{fmi2Boolean, fmi2FMUstate, fmi2False, fmi2Status};

use ffi::{Binary, Exclusive, InstantiateArgs, LogTarget, RawInstance, RawStatus};

/// `fmi2Status` on the importer's side: every code a binary may return,
/// mapped safely (see [`Status::from_raw`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
}

impl Status {
    /// The status a binary returned (`fmi2::abi::fmi2Status` codes).
    pub fn from_raw(s: RawStatus) -> Self {
        const OK: RawStatus = fmi2Status::fmi2OK as RawStatus;
        const WARNING: RawStatus = fmi2Status::fmi2Warning as RawStatus;
        const DISCARD: RawStatus = fmi2Status::fmi2Discard as RawStatus;
        const ERROR: RawStatus = fmi2Status::fmi2Error as RawStatus;
        const FATAL: RawStatus = fmi2Status::fmi2Fatal as RawStatus;
        const PENDING: RawStatus = fmi2Status::fmi2Pending as RawStatus;
        match s {
            OK => Status::Ok,
            WARNING => Status::Warning,
            DISCARD => Status::Discard,
            ERROR => Status::Error,
            FATAL => Status::Fatal,
            PENDING => Status::Pending,
            // Unknown codes are treated as the worst.
            _ => Status::Fatal,
        }
    }
}

/// One message the FMU logged.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// Everything that can go wrong importing or running an FMU.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    #[error("{}{}: {message}", path.display(), entry.as_ref().map(|e| format!(": entry '{e}'")).unwrap_or_default())]
    Archive {
        path: PathBuf,
        entry: Option<String>,
        message: String,
    },
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(": line {l}")).unwrap_or_default())]
    Xml {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    #[error("{}: binary not found (the FMU has no binary for this platform)", path.display())]
    MissingBinary { path: PathBuf },
    #[error("{}: cannot load the binary: {message}", path.display())]
    Load { path: PathBuf, message: String },
    #[error("{}: missing FMI function {symbol}", path.display())]
    MissingSymbol { path: PathBuf, symbol: String },
    #[error("instance '{instance}': {message}")]
    Instantiate { instance: String, message: String },
    #[error("instance '{instance}': {function} returned {status:?}{}", if message.is_empty() { String::new() } else { format!(": {message}") })]
    Status {
        instance: String,
        function: &'static str,
        status: Status,
        message: String,
    },
    #[error("instance '{instance}': unknown variable '{name}' (not in {model})")]
    UnknownVariable {
        instance: String,
        model: String,
        name: String,
    },
    #[error("instance '{instance}': variable '{name}' is {actual}, not {expected}")]
    TypeMismatch {
        instance: String,
        name: String,
        expected: &'static str,
        actual: &'static str,
    },
    #[error("instance '{instance}': {what}: the FMU does not declare {flag}")]
    Unsupported {
        instance: String,
        what: &'static str,
        flag: &'static str,
    },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

/// The outcome of a successful `fmi2DoStep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    Ok,
    /// fmi2Warning: the step was taken; a message was logged.
    Warning,
}

/// A loaded FMU: its extracted files, model description and binary.
pub struct Fmu {
    path: PathBuf,
    // Kept alive for the resource URI and the binary; removed on drop.
    dir: tempfile::TempDir,
    md: Arc<ModelDescription>,
    binary: Arc<Binary>,
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.path)
            .field("model", &self.md.model_name)
            .finish()
    }
}

/// The platform folder inside `binaries/`.
pub const PLATFORM: &str = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    "linux64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(target_os = "windows") {
    "win64"
} else {
    "linux32"
};

/// Which of the 34 co-simulation functions ([`SYMBOLS`]) the shared
/// library at `path` lacks.
pub fn missing_symbols(path: &Path) -> Result<Vec<String>, FmuError> {
    Binary::missing_symbols(path)
}

/// The shared-library suffix.
pub const LIB_SUFFIX: &str = std::env::consts::DLL_SUFFIX;

/// Unzips an FMU into a fresh temp dir and parses its model description.
pub fn unpack(
    path: &Path,
    limits: Limits,
) -> Result<(tempfile::TempDir, ModelDescription), FmuError> {
    if !path.is_file() {
        return Err(FmuError::Io {
            path: path.to_path_buf(),
            message: "no such FMU file".into(),
        });
    }
    let dir = tempfile::Builder::new()
        .prefix("skytop-fmu-")
        .tempdir()
        .map_err(|e| FmuError::Io {
            path: path.to_path_buf(),
            message: format!("cannot create a temporary directory: {e}"),
        })?;
    archive::extract(path, dir.path(), limits)?;
    let md_path = dir.path().join("modelDescription.xml");
    if !md_path.is_file() {
        return Err(FmuError::Archive {
            path: path.to_path_buf(),
            entry: None,
            message: "no modelDescription.xml at the top level".into(),
        });
    }
    let text = std::fs::read_to_string(&md_path).map_err(|e| FmuError::Xml {
        path: path.join("modelDescription.xml"),
        line: None,
        message: format!("cannot read: {e}"),
    })?;
    // Name the XML inside the archive in errors: "X.fmu/modelDescription.xml".
    let md = ModelDescription::parse(&text, &path.join("modelDescription.xml"))?;
    Ok((dir, md))
}

/// `binaries/<platform>/<modelIdentifier><suffix>` inside an extracted FMU.
pub fn binary_path(dir: &Path, model_identifier: &str) -> PathBuf {
    dir.join("binaries")
        .join(PLATFORM)
        .join(format!("{model_identifier}{LIB_SUFFIX}"))
}

fn file_uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                out.push(b as char)
            }
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

impl Fmu {
    /// Opens an FMU with the default archive limits.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, FmuError> {
        Self::load_with_limits(path.as_ref(), Limits::default())
    }

    pub fn load_with_limits(path: &Path, limits: Limits) -> Result<Self, FmuError> {
        let (dir, md) = unpack(path, limits)?;
        let bin = binary_path(dir.path(), &md.co_simulation.model_identifier);
        if !bin.is_file() {
            return Err(FmuError::MissingBinary {
                path: path.join(
                    bin.strip_prefix(dir.path())
                        .map(Path::to_path_buf)
                        .unwrap_or_else(|_| bin.clone()),
                ),
            });
        }
        let binary = Binary::load(&bin).map_err(|e| match e {
            FmuError::MissingSymbol { symbol, .. } => FmuError::MissingSymbol {
                path: path.to_path_buf(),
                symbol,
            },
            other => other,
        })?;
        Ok(Fmu {
            path: path.to_path_buf(),
            dir,
            md: Arc::new(md),
            binary: Arc::new(binary),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// `fmi2GetVersion()` of the binary.
    pub fn version(&self) -> String {
        self.binary.version()
    }

    /// `fmi2GetTypesPlatform()` of the binary.
    pub fn types_platform(&self) -> String {
        self.binary.types_platform()
    }

    /// `fmi2Instantiate` as co-simulation; `logging` turns on the FMU's
    /// debug logging and echoes all its messages to stderr (warnings and
    /// worse are always echoed). All messages are kept in [`Instance::log`].
    pub fn instantiate(&self, name: &str, logging: bool) -> Result<Instance, FmuError> {
        if name.is_empty() {
            return Err(FmuError::Instantiate {
                instance: String::new(),
                message: "empty instance name".into(),
            });
        }
        let records = Arc::new(Mutex::new(Vec::new()));
        let uri = file_uri(&self.dir.path().join("resources"));
        let raw = RawInstance::instantiate(
            self.binary.clone(),
            InstantiateArgs {
                name,
                guid: &self.md.guid,
                resource_uri: &uri,
                logging_on: logging,
                target: LogTarget {
                    instance: name.to_owned(),
                    records: records.clone(),
                    echo_all: logging,
                },
            },
        )?;
        Ok(Instance {
            raw: Arc::new(raw),
            name: name.to_owned(),
            md: self.md.clone(),
            log: records,
            booleans: Vec::new(),
        })
    }
}

/// One co-simulation instance. `Send`: it may be moved to another thread.
pub struct Instance {
    raw: Arc<RawInstance>,
    name: String,
    md: Arc<ModelDescription>,
    log: Arc<Mutex<Vec<LogRecord>>>,
    /// fmi2Boolean values in transit, more than a few (see
    /// [`Instance::get_booleans`]).
    booleans: Vec<fmi2Boolean>,
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("model", &self.md.model_name)
            .finish()
    }
}

/// A saved FMU state; freed (`fmi2FreeFMUstate`) after its drop: after the
/// instance's next call, or at the instance's drop.
pub struct FmuState {
    raw: Arc<RawInstance>,
    ptr: fmi2FMUstate,
}

// SAFETY: the state pointer is only handed to the FMU by its instance's one
// caller (an `Exclusive` handle; the drop only queues it); the state itself
// is owned data of the FMU.
unsafe impl Send for FmuState {}

impl fmt::Debug for FmuState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FmuState").field("ptr", &self.ptr).finish()
    }
}

impl Drop for FmuState {
    fn drop(&mut self) {
        if !self.ptr.is_null() {
            self.raw.defer_free(self.ptr);
        }
    }
}

impl Instance {
    /// The handle for a call into the component.
    fn raw(&mut self) -> Exclusive<'_> {
        // SAFETY: `&mut self`: this instance is the component's only caller
        // (its FMU states only queue their frees), and this borrow the only
        // one of it.
        unsafe { self.raw.exclusive() }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// The messages logged so far.
    pub fn log(&self) -> Vec<LogRecord> {
        self.log.lock().map(|v| v.clone()).unwrap_or_default()
    }

    /// A handle on the log records (shared with the logger callback).
    pub fn log_handle(&self) -> Arc<Mutex<Vec<LogRecord>>> {
        self.log.clone()
    }

    fn last_message(&self) -> String {
        self.log
            .lock()
            .ok()
            .and_then(|v| v.last().map(|r| r.message.clone()))
            .unwrap_or_default()
    }

    /// OK inline (every get, set and step of a run); the rest out of line.
    #[inline]
    fn check(&self, function: &'static str, raw: RawStatus) -> Result<StepOutcome, FmuError> {
        if raw == fmi2Status::fmi2OK as RawStatus {
            return Ok(StepOutcome::Ok);
        }
        self.check_not_ok(function, raw)
    }

    #[cold]
    #[inline(never)]
    fn check_not_ok(
        &self,
        function: &'static str,
        raw: RawStatus,
    ) -> Result<StepOutcome, FmuError> {
        match Status::from_raw(raw) {
            Status::Ok => Ok(StepOutcome::Ok),
            Status::Warning => Ok(StepOutcome::Warning),
            status => Err(FmuError::Status {
                instance: self.name.clone(),
                function,
                status,
                message: self.last_message(),
            }),
        }
    }

    /// Looks a variable up by name.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable, FmuError> {
        self.md
            .variable(name)
            .ok_or_else(|| FmuError::UnknownVariable {
                instance: self.name.clone(),
                model: self.md.model_name.clone(),
                name: name.to_owned(),
            })
    }

    fn typed(&self, name: &str, expected: VarType) -> Result<u32, FmuError> {
        let v = self.variable(name)?;
        if v.var_type != expected {
            return Err(FmuError::TypeMismatch {
                instance: self.name.clone(),
                name: name.to_owned(),
                expected: expected.as_str(),
                actual: v.var_type.as_str(),
            });
        }
        Ok(v.value_reference)
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuError> {
        let s = self.raw().setup_experiment(tolerance, start, stop);
        self.check("fmi2SetupExperiment", s).map(drop)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        let s = self.raw().enter_initialization_mode();
        self.check("fmi2EnterInitializationMode", s).map(drop)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        let s = self.raw().exit_initialization_mode();
        self.check("fmi2ExitInitializationMode", s).map(drop)
    }

    pub fn terminate(&mut self) -> Result<(), FmuError> {
        let s = self.raw().terminate();
        self.check("fmi2Terminate", s).map(drop)
    }

    pub fn reset(&mut self) -> Result<(), FmuError> {
        let s = self.raw().reset();
        self.check("fmi2Reset", s).map(drop)
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmuError> {
        let s = self.raw().do_step(t, h);
        self.check("fmi2DoStep", s)
    }

    pub fn get_real(&mut self, vr: u32) -> Result<f64, FmuError> {
        let mut v = [0.0];
        self.get_reals(&[vr], &mut v).map(|_| v[0])
    }

    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        let s = self.raw().get_real(vrs, out);
        self.check("fmi2GetReal", s).map(drop)
    }

    pub fn get_integer(&mut self, vr: u32) -> Result<i32, FmuError> {
        let mut v = [0];
        let s = self.raw().get_integer(&[vr], &mut v);
        self.check("fmi2GetInteger", s).map(|_| v[0])
    }

    pub fn get_boolean(&mut self, vr: u32) -> Result<bool, FmuError> {
        let mut v = [false];
        self.get_booleans(&[vr], &mut v).map(|_| v[0])
    }

    /// The Boolean variables `vrs` in one `fmi2GetBoolean`, as `bool` or
    /// as a type made from one (`f64`: 0/1).
    pub fn get_booleans<T: From<bool>>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
    ) -> Result<(), FmuError> {
        // A few (what a recording watches) in transit on the stack.
        const FEW: usize = 8;
        if vrs.len() <= FEW {
            let mut values = [fmi2False; FEW];
            let values = &mut values[..vrs.len()];
            let s = self.raw().get_boolean(vrs, values);
            for (o, &b) in out.iter_mut().zip(&*values) {
                *o = T::from(b != fmi2False);
            }
            return self.check("fmi2GetBoolean", s).map(drop);
        }
        let mut values = std::mem::take(&mut self.booleans);
        values.resize(vrs.len(), fmi2False);
        let s = self.raw().get_boolean(vrs, &mut values);
        for (o, &b) in out.iter_mut().zip(&values) {
            *o = T::from(b != fmi2False);
        }
        self.booleans = values;
        self.check("fmi2GetBoolean", s).map(drop)
    }

    pub fn get_string(&mut self, vr: u32) -> Result<String, FmuError> {
        let (s, v) = self.raw().get_string(vr);
        self.check("fmi2GetString", s).map(|_| v)
    }

    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        let s = self.raw().set_real(vrs, values);
        self.check("fmi2SetReal", s).map(drop)
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), FmuError> {
        self.set_reals(&[vr], &[value])
    }

    pub fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), FmuError> {
        let s = self.raw().set_integer(&[vr], &[value]);
        self.check("fmi2SetInteger", s).map(drop)
    }

    pub fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), FmuError> {
        let s = self.raw().set_boolean(&[vr], &[value as fmi2Boolean]);
        self.check("fmi2SetBoolean", s).map(drop)
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmuError> {
        let s = self.raw().set_string(vr, value)?;
        self.check("fmi2SetString", s).map(drop)
    }

    pub fn get_real_by_name(&mut self, name: &str) -> Result<f64, FmuError> {
        self.get_real(self.typed(name, VarType::Real)?)
    }

    pub fn get_integer_by_name(&mut self, name: &str) -> Result<i32, FmuError> {
        self.get_integer(self.typed(name, VarType::Integer)?)
    }

    pub fn get_boolean_by_name(&mut self, name: &str) -> Result<bool, FmuError> {
        self.get_boolean(self.typed(name, VarType::Boolean)?)
    }

    pub fn set_real_by_name(&mut self, name: &str, value: f64) -> Result<(), FmuError> {
        let vr = self.typed(name, VarType::Real)?;
        self.set_real(vr, value)
    }

    pub fn set_integer_by_name(&mut self, name: &str, value: i32) -> Result<(), FmuError> {
        let vr = self.typed(name, VarType::Integer)?;
        self.set_integer(vr, value)
    }

    pub fn set_boolean_by_name(&mut self, name: &str, value: bool) -> Result<(), FmuError> {
        let vr = self.typed(name, VarType::Boolean)?;
        self.set_boolean(vr, value)
    }

    fn require_state_support(&self, what: &'static str) -> Result<(), FmuError> {
        if self.md.co_simulation.can_get_and_set_fmu_state {
            Ok(())
        } else {
            Err(FmuError::Unsupported {
                instance: self.name.clone(),
                what,
                flag: "canGetAndSetFMUstate",
            })
        }
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&mut self) -> Result<FmuState, FmuError> {
        self.require_state_support("fmi2GetFMUstate")?;
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        let s = self.raw().get_fmu_state(&mut ptr);
        let state = FmuState {
            raw: self.raw.clone(),
            ptr,
        };
        self.check("fmi2GetFMUstate", s)?;
        Ok(state)
    }

    /// `fmi2GetFMUstate` into an existing state (reuses its memory).
    pub fn update_state(&mut self, state: &mut FmuState) -> Result<(), FmuError> {
        self.check_owner(state)?;
        let s = self.raw().get_fmu_state(&mut state.ptr);
        self.check("fmi2GetFMUstate", s).map(drop)
    }

    fn check_owner(&self, state: &FmuState) -> Result<(), FmuError> {
        if Arc::ptr_eq(&state.raw, &self.raw) {
            Ok(())
        } else {
            Err(FmuError::Instantiate {
                instance: self.name.clone(),
                message: "FMU state belongs to another instance".into(),
            })
        }
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&mut self, state: &FmuState) -> Result<(), FmuError> {
        self.check_owner(state)?;
        let s = self.raw().set_fmu_state(state.ptr);
        self.check("fmi2SetFMUstate", s).map(drop)
    }

    /// `fmi2SerializeFMUstate`.
    pub fn serialize(&mut self, state: &FmuState) -> Result<Vec<u8>, FmuError> {
        if !self.md.co_simulation.can_serialize_fmu_state {
            return Err(FmuError::Unsupported {
                instance: self.name.clone(),
                what: "fmi2SerializeFMUstate",
                flag: "canSerializeFMUstate",
            });
        }
        self.check_owner(state)?;
        let (s, bytes) = self.raw().serialize_fmu_state(state.ptr);
        self.check("fmi2SerializeFMUstate", s).map(|_| bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<FmuState, FmuError> {
        if !self.md.co_simulation.can_serialize_fmu_state {
            return Err(FmuError::Unsupported {
                instance: self.name.clone(),
                what: "fmi2DeSerializeFMUstate",
                flag: "canSerializeFMUstate",
            });
        }
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        let s = self.raw().deserialize_fmu_state(bytes, &mut ptr);
        let state = FmuState {
            raw: self.raw.clone(),
            ptr,
        };
        self.check("fmi2DeSerializeFMUstate", s)?;
        Ok(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send<T: Send>() {}

    #[test]
    fn instances_and_states_are_send() {
        assert_send::<Instance>();
        assert_send::<FmuState>();
    }

    #[test]
    fn status_mapping() {
        assert_eq!(Status::from_raw(0), Status::Ok);
        assert_eq!(Status::from_raw(2), Status::Discard);
        assert_eq!(Status::from_raw(99), Status::Fatal);
        assert!(Status::Warning < Status::Error);
    }

    #[test]
    fn resource_uri_is_escaped() {
        assert_eq!(file_uri(Path::new("/tmp/a b/res")), "file:///tmp/a%20b/res");
    }
}
