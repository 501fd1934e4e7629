//! ABI conformance of the packaged binaries of every FMU of the registry
//! (`skytop::registry::FMUS`): illegal call sequences, NULL pointers, wrong
//! GUID, sets on outputs, bad parameter values: each is fmi2Error with a
//! logged message naming the function and the variable, never a crash; FMU
//! state round trips continue bit-identically, also across instances and
//! threads. The variables each check uses are taken from the FMU's variable
//! table.

mod raw_log;

use std::ffi::CString;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi2::abi::*;
use fmi2::{Causality, Start, VarType, Variability, Variable};
use skytop::fmu::{Fmu, Instance};
use skytop::registry::{FmuEntry, FMUS};

struct Packaged {
    _dir: tempfile::TempDir,
    paths: Vec<PathBuf>,
}

fn packaged() -> Packaged {
    let dir = tempfile::tempdir().unwrap();
    let paths = skytop::package::package_all(dir.path())
        .expect("package the FMUs (cargo build --workspace first)");
    Packaged { _dir: dir, paths }
}

fn path_of<'a>(p: &'a Packaged, fmu: &FmuEntry) -> &'a Path {
    p.paths
        .iter()
        .find(|f| f.file_name().is_some_and(|s| *s == *fmu.fmu_file_name()))
        .expect("FMU packaged")
}

fn messages(inst: &Instance) -> String {
    inst.log()
        .iter()
        .map(|r| format!("[{:?}] {}", r.status, r.message))
        .collect::<Vec<_>>()
        .join("\n")
}

fn initialized(fmu: &Fmu, name: &str) -> Instance {
    let mut inst = fmu.instantiate(name, false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// The variables of `fmu` (value reference, variable) that `keep` selects.
fn variables(
    fmu: &FmuEntry,
    keep: impl Fn(&Variable) -> bool,
) -> impl Iterator<Item = (u32, &'static Variable)> {
    let table: &'static [Variable] = fmu.info.variables;
    (0u32..).zip(table).filter(move |(_, v)| keep(v))
}

/// The value references of the Real outputs: what the state round trips
/// compare, all of them at every step.
fn real_outputs(fmu: &FmuEntry) -> Vec<u32> {
    let vrs: Vec<u32> = variables(fmu, |v| {
        v.causality == Causality::Output && v.var_type() == VarType::Real
    })
    .map(|(vr, _)| vr)
    .collect();
    assert!(
        !vrs.is_empty(),
        "{} has no Real output",
        fmu.model_identifier()
    );
    vrs
}

/// A fixed Real parameter: the first one with a lower bound if `bounded`.
fn fixed_real_parameter(fmu: &FmuEntry, bounded: bool) -> Option<&'static Variable> {
    variables(fmu, |v| {
        v.causality == Causality::Parameter
            && v.variability == Variability::Fixed
            && v.var_type() == VarType::Real
            && (!bounded || v.min.is_some_and(f64::is_finite))
    })
    .map(|(_, v)| v)
    .next()
}

/// Moves every continuous Real input off its start value (by 1e-4, where
/// its range allows), so that the model's state depends on its inputs.
fn move_inputs(fmu: &FmuEntry, inst: &mut Instance) {
    for (vr, v) in variables(fmu, |v| {
        v.causality == Causality::Input && v.var_type() == VarType::Real
    }) {
        if let Start::Real(x) = v.start {
            if v.check_real(x + 1e-4).is_ok() {
                inst.set_real(vr, x + 1e-4).unwrap();
            }
        }
    }
}

#[test]
fn illegal_calls_and_bad_values_are_logged_errors() {
    let p = packaged();
    for entry in FMUS {
        let id = entry.model_identifier();
        let fmu = Fmu::load(path_of(&p, entry)).unwrap();
        let mut inst = fmu.instantiate("abi", false).unwrap();
        assert!(
            inst.do_step(0.0, 1e-3).is_err(),
            "{id}: DoStep before initialization"
        );
        assert!(
            messages(&inst).contains("fmi2DoStep: illegal call sequence"),
            "{id}: {}",
            messages(&inst)
        );

        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        let vr = real_outputs(entry)[0];
        let output = (vr, entry.info.variables[vr as usize].name);
        assert!(
            inst.set_real(output.0, 1.0).is_err(),
            "{id}: set on an output"
        );
        assert!(
            messages(&inst).contains(&format!("'{}'", output.1))
                && messages(&inst).contains("output"),
            "{id}: {}",
            messages(&inst)
        );
        let fixed = fixed_real_parameter(entry, false).expect("a fixed Real parameter");
        match fixed_real_parameter(entry, true) {
            Some(bounded) => {
                let min = bounded.min.expect("bounded");
                let bad = min - 1.0 - min.abs();
                assert!(
                    inst.set_real_by_name(bounded.name, bad).is_err(),
                    "{id}: {} below its minimum",
                    bounded.name
                );
                assert!(
                    messages(&inst).contains(&format!("{} = {bad}", bounded.name))
                        && messages(&inst).contains("allowed range"),
                    "{id}: {}",
                    messages(&inst)
                );
            }
            None => println!("{id}: no fixed Real parameter with a lower bound to violate"),
        }
        assert!(
            inst.set_real_by_name(fixed.name, f64::NAN).is_err(),
            "{id}: NaN {}",
            fixed.name
        );
        assert!(messages(&inst).contains("NaN"), "{id}: {}", messages(&inst));
        // The rejected values changed nothing: initialization succeeds and
        // the parameter keeps its start value.
        inst.exit_initialization_mode().unwrap();
        let Start::Real(start) = fixed.start else {
            unreachable!("a Real parameter")
        };
        assert_eq!(inst.get_real_by_name(fixed.name).unwrap(), start);
        assert!(
            inst.set_real_by_name(fixed.name, start).is_err(),
            "{id}: fixed parameter after initialization"
        );
        assert!(
            messages(&inst).contains("fixed parameter"),
            "{id}: {}",
            messages(&inst)
        );
        assert!(
            inst.do_step(0.5, 1e-3).is_err(),
            "{id}: wrong communication point"
        );
        assert!(
            messages(&inst).contains("does not match the instance time"),
            "{id}: {}",
            messages(&inst)
        );
        inst.do_step(0.0, 1e-3)
            .expect("the instance is still usable");
    }
}

#[test]
fn a_wrong_guid_is_rejected_with_a_message() {
    let p = packaged();
    for entry in FMUS {
        let src = path_of(&p, entry);
        let dir = tempfile::tempdir().unwrap();
        let dst = dir.path().join(entry.fmu_file_name());
        // Copy the FMU with a modelDescription.xml whose GUID was changed.
        let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
        let mut zout = zip::ZipWriter::new(std::fs::File::create(&dst).unwrap());
        for i in 0..zin.len() {
            let mut entry = zin.by_index(i).unwrap();
            let name = entry.name().to_string();
            let mut data = Vec::new();
            entry.read_to_end(&mut data).unwrap();
            if name == "modelDescription.xml" {
                let text = String::from_utf8(data).unwrap();
                let start = text.find("guid=\"{").unwrap() + 7;
                data = format!("{}00000000{}", &text[..start], &text[start + 8..]).into_bytes();
            }
            zout.start_file(name, zip::write::SimpleFileOptions::default())
                .unwrap();
            zout.write_all(&data).unwrap();
        }
        zout.finish().unwrap();
        let fmu = Fmu::load(&dst).unwrap();
        let err = fmu
            .instantiate("wrong-guid", false)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("does not match this binary"),
            "{}: {err}",
            entry.model_identifier()
        );
    }
}

/// `steps` steps of `h` from `t0`; the bits of the Real outputs `vrs` after
/// each.
fn run(inst: &mut Instance, t0: f64, steps: usize, h: f64, vrs: &[u32]) -> Vec<u64> {
    let mut values = vec![0.0; vrs.len()];
    let mut bits = Vec::with_capacity(steps * vrs.len());
    for k in 0..steps {
        inst.do_step(t0 + k as f64 * h, h).unwrap();
        inst.get_reals(vrs, &mut values).unwrap();
        bits.extend(values.iter().map(|v| v.to_bits()));
    }
    bits
}

#[test]
fn fmu_state_round_trips_are_bit_identical_within_and_across_instances() {
    let p = packaged();
    for entry in FMUS {
        let id = entry.model_identifier();
        let fmu = Fmu::load(path_of(&p, entry)).unwrap();
        let outputs = real_outputs(entry);
        let h = 1e-3;
        let mut a = initialized(&fmu, "a");
        move_inputs(entry, &mut a);
        let before = run(&mut a, 0.0, 500, h, &outputs);
        let t1 = 500.0 * h;
        let state = a.get_state().unwrap();
        let first = run(&mut a, t1, 300, h, &outputs);
        assert_ne!(
            before[before.len() - outputs.len()..],
            first[first.len() - outputs.len()..],
            "{id}: the outputs do not move, the round trip would test nothing"
        );
        a.set_state(&state).unwrap();
        let again = run(&mut a, t1, 300, h, &outputs);
        assert_eq!(
            first, again,
            "{id}: get/set state does not continue bit-identically"
        );

        let bytes = a.serialize(&state).unwrap();
        let mut b = initialized(&fmu, "b");
        let restored = b.deserialize(&bytes).unwrap();
        b.set_state(&restored).unwrap();
        let other = run(&mut b, t1, 300, h, &outputs);
        assert_eq!(
            first, other,
            "{id}: serialized state does not continue bit-identically in another instance"
        );
        assert!(
            b.deserialize(&bytes[..bytes.len() / 2]).is_err(),
            "{id}: a truncated state is rejected"
        );
    }
}

#[test]
fn instances_run_independently_on_several_threads() {
    let p = packaged();
    for entry in FMUS {
        let outputs = real_outputs(entry);
        let path = path_of(&p, entry).to_path_buf();
        let fmu = std::sync::Arc::new(Fmu::load(&path).unwrap());
        let reference = {
            let mut inst = initialized(&fmu, "reference");
            run(&mut inst, 0.0, 2000, 1e-3, &outputs)
        };
        let handles: Vec<_> = (0..4)
            .map(|k| {
                let (fmu, outputs) = (fmu.clone(), outputs.clone());
                std::thread::spawn(move || {
                    let mut inst = initialized(&fmu, &format!("thread{k}"));
                    run(&mut inst, 0.0, 2000, 1e-3, &outputs)
                })
            })
            .collect();
        for h in handles {
            assert_eq!(
                h.join().unwrap(),
                reference,
                "{}: a thread's run differs",
                entry.model_identifier()
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Raw calls: NULL pointers and arguments the safe importer never passes.
// ---------------------------------------------------------------------------

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Simple = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type Setup = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
type GetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;
type SetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
type GetInt = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Integer,
) -> fmi2Status;
type SetInt = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
) -> fmi2Status;
type GetState = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
type SetState = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
type RealStatus = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
type Free = unsafe extern "C" fn(fmi2Component);

/// A packaged FMU's binary loaded directly, with the importer's logger
/// shim collecting the messages. The log, the shim's environment and the
/// callbacks are boxed so the pointers the FMU keeps stay valid.
struct RawBinary {
    lib: libloading::Library,
    log: Box<Mutex<Vec<String>>>,
    _env: Box<raw_log::SinkEnv>,
    callbacks: Box<fmi2CallbackFunctions>,
    guid: CString,
    _dir: tempfile::TempDir,
}

impl RawBinary {
    fn open(fmu: &Fmu) -> Self {
        let id = &fmu.model_description().co_simulation.model_identifier;
        let dir = tempfile::tempdir().unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu.path()).unwrap()).unwrap();
        zip.extract(dir.path()).unwrap();
        let so = dir.path().join(format!("binaries/linux64/{id}.so"));
        // SAFETY: our own FMU binary; it runs no code at load time beyond Rust's std set-up.
        let lib = unsafe { libloading::Library::new(&so) }.unwrap();
        let (log, env, callbacks) = raw_log::collector();
        let guid = CString::new(fmu.model_description().guid.clone()).unwrap();
        RawBinary {
            lib,
            log,
            _env: env,
            callbacks,
            guid,
            _dir: dir,
        }
    }
}

#[test]
fn null_pointers_never_crash_and_are_logged() {
    let p = packaged();
    for entry in FMUS {
        null_pointers_never_crash(&p, entry);
    }
}

fn null_pointers_never_crash(p: &Packaged, entry: &FmuEntry) {
    let fmu = Fmu::load(path_of(p, entry)).unwrap();
    let raw = RawBinary::open(&fmu);
    let (lib, callbacks, log, guid) = (&raw.lib, &*raw.callbacks, &*raw.log, &raw.guid);
    let name = CString::new("raw").unwrap();
    // SAFETY: the symbols are FMI 2.0 functions with these signatures; every
    // pointer passed is either valid for the call or deliberately NULL.
    unsafe {
        let instantiate: libloading::Symbol<Instantiate> = lib.get(b"fmi2Instantiate").unwrap();
        let get_real: libloading::Symbol<GetReal> = lib.get(b"fmi2GetReal").unwrap();
        let do_step: libloading::Symbol<DoStep> = lib.get(b"fmi2DoStep").unwrap();
        let enter: libloading::Symbol<Simple> = lib.get(b"fmi2EnterInitializationMode").unwrap();
        let exit: libloading::Symbol<Simple> = lib.get(b"fmi2ExitInitializationMode").unwrap();
        let get_state: libloading::Symbol<GetState> = lib.get(b"fmi2GetFMUstate").unwrap();
        let free: libloading::Symbol<Free> = lib.get(b"fmi2FreeInstance").unwrap();

        assert!(instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            null(),
            0,
            0
        )
        .is_null());
        assert!(instantiate(
            name.as_ptr(),
            fmi2ModelExchange,
            guid.as_ptr(),
            null(),
            callbacks,
            0,
            0
        )
        .is_null());
        assert!(
            log.lock().unwrap().last().unwrap().contains("CoSimulation"),
            "{:?}",
            log.lock().unwrap()
        );
        assert!(instantiate(
            null(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            callbacks,
            0,
            0
        )
        .is_null());
        assert!(log
            .lock()
            .unwrap()
            .last()
            .unwrap()
            .contains("instanceName is NULL"));

        let c = instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(enter(c), fmi2Status::fmi2OK);
        assert_eq!(exit(c), fmi2Status::fmi2OK);
        let vr: fmi2ValueReference = real_outputs(entry)[0];
        let mut v = 0.0;
        assert_eq!(get_real(c, null(), 1, &mut v), fmi2Status::fmi2Error);
        assert!(log
            .lock()
            .unwrap()
            .last()
            .unwrap()
            .contains("fmi2GetReal: argument vr[] is NULL"));
        assert_eq!(get_real(c, &vr, 1, null_mut()), fmi2Status::fmi2Error);
        assert!(log
            .lock()
            .unwrap()
            .last()
            .unwrap()
            .contains("fmi2GetReal: argument value[] is NULL"));
        assert_eq!(get_state(c, null_mut()), fmi2Status::fmi2Error);
        assert!(log
            .lock()
            .unwrap()
            .last()
            .unwrap()
            .contains("fmi2GetFMUstate: argument FMUstate is NULL"));
        assert_eq!(do_step(null_mut(), 0.0, 1e-3, 0), fmi2Status::fmi2Error);
        assert_eq!(get_real(null_mut(), &vr, 1, &mut v), fmi2Status::fmi2Error);
        assert_eq!(
            do_step(c, 0.0, 1e-3, 0),
            fmi2Status::fmi2OK,
            "the instance survived all of it"
        );
        free(c);
        free(null_mut());
    }
}

/// A small deterministic generator for the random call sequences.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// A value an importer might pass: ordinary, extreme or not a number.
    fn real(&mut self) -> f64 {
        match self.below(8) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1.0e300,
            3 => 0.0,
            4 => -(self.below(1000) as f64),
            _ => (self.below(1_000_000) as f64) * 1e-3,
        }
    }
}

/// 20,000 random FMI calls per binary, in any order, with random value
/// references, values (NaN, ±inf, negative), step sizes and communication
/// points: every call returns a valid status and the host survives. FMU
/// states are only ever passed as the FMU made them (the standard leaves
/// anything else undefined).
#[test]
fn random_call_sequences_never_crash_the_host() {
    let p = packaged();
    for entry in FMUS {
        let id = entry.model_identifier();
        let fmu = Fmu::load(path_of(&p, entry)).unwrap();
        let n_vars = fmu.model_description().variables.len() as u64;
        let raw = RawBinary::open(&fmu);
        let (lib, callbacks, log, guid) = (&raw.lib, &*raw.callbacks, &*raw.log, &raw.guid);
        let name = CString::new("random").unwrap();
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15 ^ n_vars);
        let mut counts = [0usize; 6];
        // SAFETY: FMI 2.0 signatures; pointers valid for each call or NULL
        // where the call checks for it; states only as the FMU made them.
        unsafe {
            let instantiate: libloading::Symbol<Instantiate> = lib.get(b"fmi2Instantiate").unwrap();
            let setup: libloading::Symbol<Setup> = lib.get(b"fmi2SetupExperiment").unwrap();
            let enter: libloading::Symbol<Simple> =
                lib.get(b"fmi2EnterInitializationMode").unwrap();
            let exit: libloading::Symbol<Simple> = lib.get(b"fmi2ExitInitializationMode").unwrap();
            let terminate: libloading::Symbol<Simple> = lib.get(b"fmi2Terminate").unwrap();
            let reset: libloading::Symbol<Simple> = lib.get(b"fmi2Reset").unwrap();
            let cancel: libloading::Symbol<Simple> = lib.get(b"fmi2CancelStep").unwrap();
            let do_step: libloading::Symbol<DoStep> = lib.get(b"fmi2DoStep").unwrap();
            let get_real: libloading::Symbol<GetReal> = lib.get(b"fmi2GetReal").unwrap();
            let set_real: libloading::Symbol<SetReal> = lib.get(b"fmi2SetReal").unwrap();
            let get_int: libloading::Symbol<GetInt> = lib.get(b"fmi2GetInteger").unwrap();
            let set_int: libloading::Symbol<SetInt> = lib.get(b"fmi2SetInteger").unwrap();
            let get_state: libloading::Symbol<GetState> = lib.get(b"fmi2GetFMUstate").unwrap();
            let set_state: libloading::Symbol<SetState> = lib.get(b"fmi2SetFMUstate").unwrap();
            let free_state: libloading::Symbol<GetState> = lib.get(b"fmi2FreeFMUstate").unwrap();
            let real_status: libloading::Symbol<RealStatus> =
                lib.get(b"fmi2GetRealStatus").unwrap();
            let free: libloading::Symbol<Free> = lib.get(b"fmi2FreeInstance").unwrap();

            let c = instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                null(),
                callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            let mut states: Vec<fmi2FMUstate> = Vec::new();
            let mut t = 0.0;
            for _ in 0..20_000 {
                let vr = rng.below(n_vars + 3) as fmi2ValueReference;
                let status = match rng.below(15) {
                    0 => setup(c, 0, 0.0, 0.0, 0, 0.0),
                    1 => enter(c),
                    2 => exit(c),
                    3..=5 => {
                        // Mostly the right point and a sane step, sometimes a
                        // step that must be refused (a long valid step would
                        // only cost time).
                        let bad = [f64::NAN, f64::INFINITY, -1e-3, 0.0];
                        let h = if rng.below(10) == 0 {
                            bad[rng.below(4) as usize]
                        } else {
                            1e-3 * (1 + rng.below(5)) as f64
                        };
                        let at = if rng.below(10) == 0 { rng.real() } else { t };
                        let s = do_step(c, at, h, 0);
                        if s == fmi2Status::fmi2OK {
                            t = at + h;
                        }
                        s
                    }
                    6 => {
                        let mut v = 0.0;
                        get_real(c, &vr, 1, &mut v)
                    }
                    7 | 8 => set_real(c, &vr, 1, &rng.real()),
                    9 => {
                        let mut v = 0;
                        get_int(c, &vr, 1, &mut v)
                    }
                    10 => set_int(c, &vr, 1, &(rng.below(7) as i32 - 3)),
                    11 => {
                        let mut s: fmi2FMUstate = null_mut();
                        let st = get_state(c, &mut s);
                        if !s.is_null() {
                            states.push(s);
                        }
                        st
                    }
                    12 => match states.len() {
                        0 => set_state(c, null_mut()),
                        n => {
                            let s = set_state(c, states[rng.below(n as u64) as usize]);
                            if s == fmi2Status::fmi2OK {
                                let mut now = 0.0;
                                real_status(c, fmi2LastSuccessfulTime, &mut now);
                                t = now;
                            }
                            s
                        }
                    },
                    13 => match rng.below(4) {
                        0 => terminate(c),
                        1 => {
                            let s = reset(c);
                            t = 0.0;
                            s
                        }
                        2 => cancel(c),
                        _ => {
                            let mut now = 0.0;
                            real_status(c, fmi2LastSuccessfulTime, &mut now)
                        }
                    },
                    _ => match states.pop() {
                        Some(mut s) => free_state(c, &mut s),
                        None => free_state(c, null_mut()),
                    },
                };
                counts[status as usize] += 1;
            }
            for mut s in states {
                assert_eq!(free_state(c, &mut s), fmi2Status::fmi2OK);
            }
            free(c);
        }
        let logged = log.lock().unwrap().len();
        println!("{id}: 20000 random calls: OK {}, Warning {}, Discard {}, Error {}, Fatal {}; {logged} messages logged", counts[0], counts[1], counts[2], counts[3], counts[4]);
        assert_eq!(
            counts[4] + counts[5],
            0,
            "{id}: fmi2Fatal or fmi2Pending returned"
        );
        assert!(
            counts[0] > 1000 && counts[3] > 1000,
            "{id}: the sequence did not exercise both outcomes"
        );
        assert!(
            logged >= counts[3],
            "{id}: {} errors but only {logged} messages",
            counts[3]
        );
    }
}
