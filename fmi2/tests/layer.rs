//! The export layer against a small test model, through the same generic
//! bodies the exported symbols call. (The message texts are checked against
//! the real binaries through an importer in the workspace tests.)

use std::ffi::CString;
use std::ptr::{null, null_mut};

use fmi2::abi::*;
use fmi2::export as x;
use fmi2::{variables, DefaultExperiment, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

variables! {
    /// A first-order lag dy/dt = (u - y)/tau.
    pub enum V {
        Tau = Variable::parameter("tau", 0.5).unit("s").min(1e-6).describe("time constant"),
        Gain = Variable::tunable("gain", 1.0).range(-10.0, 10.0),
        Mode = Variable::integer_parameter("mode", 1).range(1.0, 2.0),
        U = Variable::input("u", 1.0),
        Y = Variable::output("y"),
        PanicAt = Variable::tunable("panic_at", -1.0).describe("test hook: panic when t >= panic_at >= 0"),
        Flag = Variable::boolean_input("flag", false),
        TwoTau = Variable::calculated_parameter("two_tau").unit("s"),
    }
}

#[derive(Clone, Serialize, Deserialize)]
struct Lag {
    y: f64,
    tau: f64,
}

impl Model for Lag {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "Lag",
        description: "first-order lag for the export-layer tests",
        variables: V::VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
        },
    };

    fn new(values: &Values) -> Self {
        Lag {
            y: 0.0,
            tau: values.real(V::Tau),
        }
    }

    fn initialize(&mut self, values: &mut Values, _t: f64) -> Result<(), ModelError> {
        self.tau = values.real(V::Tau);
        if values.integer(V::Mode) == 2 && self.tau > 1.0 {
            return Err(ModelError::error("tau must be <= 1 s in mode 2"));
        }
        self.y = 0.0;
        values.set_real(V::Y, self.y);
        values.set_real(V::TwoTau, 2.0 * self.tau);
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<(), ModelError> {
        let p = values.real(V::PanicAt);
        if p >= 0.0 && t >= p {
            panic!("test panic at t = {t}");
        }
        let u = values.real(V::Gain) * values.real(V::U);
        // Exact solution of the lag for a constant input over the step.
        self.y = u + (self.y - u) * (-h / self.tau).exp();
        values.set_real(V::Y, self.y);
        Ok(())
    }

    fn warnings(&self) -> Vec<String> {
        if self.tau > 2.0 {
            vec![format!(
                "tau = {} s is longer than the default experiment",
                self.tau
            )]
        } else {
            Vec::new()
        }
    }
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

fn guid() -> CString {
    CString::new(fmi2::xml::guid(&Lag::INFO)).expect("GUID without NUL")
}

fn instance() -> fmi2Component {
    let cb = callbacks();
    let name = CString::new("lag").expect("name without NUL");
    let c = unsafe {
        x::instantiate::<Lag>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid().as_ptr(),
            null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

fn initialized() -> fmi2Component {
    let c = instance();
    unsafe {
        assert_eq!(
            x::setup_experiment::<Lag>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
    }
    c
}

fn get(c: fmi2Component, v: V) -> f64 {
    let vr = v.vr();
    let mut out = f64::NAN;
    assert_eq!(
        unsafe { x::get_real::<Lag>(c, &vr, 1, &mut out) },
        fmi2Status::fmi2OK
    );
    out
}

fn set(c: fmi2Component, v: V, value: f64) -> fmi2Status {
    let vr = v.vr();
    unsafe { x::set_real::<Lag>(c, &vr, 1, &value) }
}

fn step(c: fmi2Component, t: f64, h: f64) -> fmi2Status {
    unsafe { x::do_step::<Lag>(c, t, h, 0) }
}

#[test]
fn instantiate_rejects_wrong_guid_model_exchange_and_bad_names() {
    let cb = callbacks();
    let name = CString::new("lag").unwrap();
    let empty = CString::new("").unwrap();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    unsafe {
        assert!(x::instantiate::<Lag>(
            name.as_ptr(),
            fmi2CoSimulation,
            wrong.as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(
            x::instantiate::<Lag>(name.as_ptr(), fmi2CoSimulation, null(), null(), &cb, 0, 0)
                .is_null()
        );
        assert!(x::instantiate::<Lag>(
            name.as_ptr(),
            fmi2ModelExchange,
            guid().as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(x::instantiate::<Lag>(
            empty.as_ptr(),
            fmi2CoSimulation,
            guid().as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(x::instantiate::<Lag>(
            null(),
            fmi2CoSimulation,
            guid().as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(x::instantiate::<Lag>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid().as_ptr(),
            null(),
            null(),
            0,
            0
        )
        .is_null());
    }
}

#[test]
fn illegal_call_sequences_are_errors_and_change_nothing() {
    let c = instance();
    unsafe {
        assert_eq!(
            step(c, 0.0, 0.1),
            fmi2Status::fmi2Error,
            "DoStep before initialization"
        );
        assert_eq!(
            x::exit_initialization_mode::<Lag>(c),
            fmi2Status::fmi2Error,
            "exit before enter"
        );
        assert_eq!(x::terminate::<Lag>(c), fmi2Status::fmi2Error);
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(
            x::setup_experiment::<Lag>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2Error,
            "setup in init mode"
        );
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(x::cancel_step::<Lag>(c), fmi2Status::fmi2Error);
        assert_eq!(step(c, 0.0, 0.1), fmi2Status::fmi2OK);
        assert_eq!(x::terminate::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(
            step(c, 0.1, 0.1),
            fmi2Status::fmi2Error,
            "DoStep after terminate"
        );
        assert_eq!(
            set(c, V::U, 2.0),
            fmi2Status::fmi2Error,
            "set after terminate"
        );
        // Get is still allowed after terminate.
        assert!(get(c, V::Y) > 0.0);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn null_pointers_and_null_components_are_errors() {
    let c = initialized();
    let vr = V::Y.vr();
    let mut v = 0.0;
    unsafe {
        assert_eq!(
            x::get_real::<Lag>(c, null(), 1, &mut v),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::get_real::<Lag>(c, &vr, 1, null_mut()),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::get_real::<Lag>(c, null(), 0, null_mut()),
            fmi2Status::fmi2OK,
            "empty request"
        );
        assert_eq!(
            x::get_real::<Lag>(null_mut(), &vr, 1, &mut v),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::do_step::<Lag>(null_mut(), 0.0, 0.1, 0),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::get_fmu_state::<Lag>(c, null_mut()),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::set_fmu_state::<Lag>(c, null_mut()),
            fmi2Status::fmi2Error
        );
        let mut size = 0usize;
        assert_eq!(
            x::serialized_fmu_state_size::<Lag>(c, null_mut(), &mut size),
            fmi2Status::fmi2Error
        );
        x::free_instance::<Lag>(null_mut());
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn sets_are_checked_by_causality_type_and_range_and_lose_nothing() {
    let c = instance();
    unsafe {
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(
            set(c, V::Tau, -1.0),
            fmi2Status::fmi2Error,
            "negative time constant"
        );
        assert_eq!(set(c, V::Tau, f64::NAN), fmi2Status::fmi2Error, "NaN");
        assert_eq!(
            set(c, V::Tau, f64::INFINITY),
            fmi2Status::fmi2Error,
            "infinite"
        );
        assert_eq!(set(c, V::Y, 3.0), fmi2Status::fmi2Error, "set on an output");
        assert_eq!(get(c, V::Tau), 0.5, "rejected sets keep the old value");
        // A mixed request with one bad value stores none of them.
        let vrs = [V::U.vr(), V::Tau.vr()];
        let vals = [7.0, -2.0];
        assert_eq!(
            x::set_real::<Lag>(c, vrs.as_ptr(), 2, vals.as_ptr()),
            fmi2Status::fmi2Error
        );
        assert_eq!(get(c, V::U), 1.0);
        // Type mismatch and unknown value reference.
        let mode = V::Mode.vr();
        assert_eq!(x::set_real::<Lag>(c, &mode, 1, &1.0), fmi2Status::fmi2Error);
        let bad = 999;
        let mut v = 0.0;
        assert_eq!(
            x::get_real::<Lag>(c, &bad, 1, &mut v),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::set_integer::<Lag>(c, &mode, 1, &3),
            fmi2Status::fmi2Error,
            "mode out of range"
        );
        assert_eq!(set(c, V::Tau, 0.25), fmi2Status::fmi2OK);
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(
            set(c, V::Tau, 0.3),
            fmi2Status::fmi2Error,
            "fixed parameter after initialization"
        );
        assert_eq!(
            set(c, V::Gain, 2.0),
            fmi2Status::fmi2OK,
            "tunable parameter after initialization"
        );
        assert_eq!(get(c, V::Tau), 0.25);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn a_rejected_initialization_keeps_the_instance_in_initialization_mode() {
    let c = instance();
    let mode = V::Mode.vr();
    unsafe {
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(x::set_integer::<Lag>(c, &mode, 1, &2), fmi2Status::fmi2OK);
        assert_eq!(set(c, V::Tau, 2.0), fmi2Status::fmi2OK);
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2Error);
        // Fix the parameter and try again: nothing was lost.
        assert_eq!(set(c, V::Tau, 0.5), fmi2Status::fmi2OK);
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(step(c, 0.0, 0.5), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn a_model_warning_makes_initialization_return_warning_and_the_run_goes_on() {
    let c = instance();
    unsafe {
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(set(c, V::Tau, 3.0), fmi2Status::fmi2OK);
        assert_eq!(
            x::exit_initialization_mode::<Lag>(c),
            fmi2Status::fmi2Warning
        );
        assert_eq!(step(c, 0.0, 0.5), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn do_step_checks_the_communication_point_and_step_size() {
    let c = initialized();
    assert_eq!(
        step(c, 0.1, 0.1),
        fmi2Status::fmi2Error,
        "point ahead of the instance"
    );
    assert_eq!(step(c, 0.0, 0.0), fmi2Status::fmi2Error, "zero step");
    assert_eq!(step(c, 0.0, -0.1), fmi2Status::fmi2Error, "negative step");
    assert_eq!(step(c, 0.0, f64::NAN), fmi2Status::fmi2Error, "NaN step");
    assert_eq!(
        step(c, 0.0, f64::INFINITY),
        fmi2Status::fmi2Error,
        "infinite step"
    );
    assert_eq!(step(c, f64::NAN, 0.1), fmi2Status::fmi2Error, "NaN point");
    assert_eq!(
        step(c, f64::INFINITY, 0.1),
        fmi2Status::fmi2Error,
        "infinite point"
    );
    assert_eq!(
        step(c, 0.0, 0.1),
        fmi2Status::fmi2OK,
        "a bad request leaves the instance usable"
    );
    let expected = 1.0 - (-0.1f64 / 0.5).exp();
    assert!((get(c, V::Y) - expected).abs() < 1e-15);
    unsafe { x::free_instance::<Lag>(c) };
}

#[test]
fn a_step_to_a_non_finite_output_is_an_error_not_a_result() {
    // An input the table accepts (u has no range) that the model cannot
    // compute with: gain * u overflows to inf and y becomes NaN.
    let c = initialized();
    assert_eq!(set(c, V::U, 1e308), fmi2Status::fmi2OK);
    assert_eq!(set(c, V::Gain, 10.0), fmi2Status::fmi2OK);
    assert_eq!(step(c, 0.0, 0.1), fmi2Status::fmi2Error);
    assert_eq!(
        step(c, 0.0, 0.1),
        fmi2Status::fmi2Error,
        "error state: no more steps"
    );
    unsafe {
        assert_eq!(x::reset::<Lag>(c), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn a_panic_becomes_an_error_and_the_error_state() {
    let c = initialized();
    assert_eq!(set(c, V::PanicAt, 0.2), fmi2Status::fmi2OK);
    assert_eq!(step(c, 0.0, 0.1), fmi2Status::fmi2OK);
    assert_eq!(step(c, 0.1, 0.1), fmi2Status::fmi2OK);
    assert_eq!(step(c, 0.2, 0.1), fmi2Status::fmi2Error);
    assert_eq!(
        step(c, 0.2, 0.1),
        fmi2Status::fmi2Error,
        "error state: no more steps"
    );
    assert!(get(c, V::Y).is_finite(), "values can still be read");
    unsafe {
        assert_eq!(
            x::reset::<Lag>(c),
            fmi2Status::fmi2OK,
            "reset leaves the error state"
        );
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn fmu_state_round_trip_gives_bit_identical_continuation() {
    let c = initialized();
    for k in 0..5 {
        assert_eq!(step(c, k as f64 * 0.1, 0.1), fmi2Status::fmi2OK);
    }
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(x::get_fmu_state::<Lag>(c, &mut s), fmi2Status::fmi2OK) };
    assert_eq!(set(c, V::U, 3.0), fmi2Status::fmi2OK);
    let mut first = Vec::new();
    for k in 5..10 {
        assert_eq!(step(c, k as f64 * 0.1, 0.1), fmi2Status::fmi2OK);
        first.push(get(c, V::Y).to_bits());
    }
    unsafe { assert_eq!(x::set_fmu_state::<Lag>(c, s), fmi2Status::fmi2OK) };
    assert_eq!(get(c, V::U), 1.0, "the input is part of the state");
    assert_eq!(set(c, V::U, 3.0), fmi2Status::fmi2OK);
    let mut second = Vec::new();
    for k in 5..10 {
        assert_eq!(step(c, k as f64 * 0.1, 0.1), fmi2Status::fmi2OK);
        second.push(get(c, V::Y).to_bits());
    }
    assert_eq!(first, second);
    // Serialize in one instance, deserialize into another.
    let mut size = 0usize;
    unsafe {
        assert_eq!(
            x::serialized_fmu_state_size::<Lag>(c, s, &mut size),
            fmi2Status::fmi2OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            x::serialize_fmu_state::<Lag>(c, s, bytes.as_mut_ptr(), size - 1),
            fmi2Status::fmi2Error,
            "short buffer"
        );
        assert_eq!(
            x::serialize_fmu_state::<Lag>(c, s, bytes.as_mut_ptr(), size),
            fmi2Status::fmi2OK
        );
        let other = initialized();
        let mut s2: fmi2FMUstate = null_mut();
        let garbage = vec![1 as fmi2Byte; size];
        assert_eq!(
            x::deserialize_fmu_state::<Lag>(other, garbage.as_ptr(), size, &mut s2),
            fmi2Status::fmi2Error
        );
        assert!(s2.is_null());
        assert_eq!(
            x::deserialize_fmu_state::<Lag>(other, bytes.as_ptr(), size, &mut s2),
            fmi2Status::fmi2OK
        );
        assert_eq!(x::set_fmu_state::<Lag>(other, s2), fmi2Status::fmi2OK);
        assert_eq!(set(other, V::U, 3.0), fmi2Status::fmi2OK);
        let mut third = Vec::new();
        for k in 5..10 {
            assert_eq!(step(other, k as f64 * 0.1, 0.1), fmi2Status::fmi2OK);
            third.push(get(other, V::Y).to_bits());
        }
        assert_eq!(first, third);
        assert_eq!(x::free_fmu_state::<Lag>(other, &mut s2), fmi2Status::fmi2OK);
        assert!(s2.is_null());
        assert_eq!(x::free_fmu_state::<Lag>(c, &mut s), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(other);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn instances_are_independent_across_threads() {
    let handles: Vec<_> = (1..=4)
        .map(|k| {
            std::thread::spawn(move || {
                let c = initialized() as usize;
                let c = c as fmi2Component;
                assert_eq!(set(c, V::U, k as f64), fmi2Status::fmi2OK);
                for n in 0..100 {
                    assert_eq!(step(c, n as f64 * 0.01, 0.01), fmi2Status::fmi2OK);
                }
                let y = get(c, V::Y);
                unsafe { x::free_instance::<Lag>(c) };
                y
            })
        })
        .collect();
    let ys: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let unit = 1.0 - (-1.0f64 / 0.5).exp();
    for (k, y) in ys.iter().enumerate() {
        // Exact-lag steps: the only difference from the closed form is
        // floating-point rounding over 100 steps.
        assert!(
            (y - (k + 1) as f64 * unit).abs() < 1e-12,
            "instance {k}: {y}"
        );
    }
}

#[test]
fn model_description_is_complete_and_guid_stable() {
    let xml = fmi2::xml::model_description(&Lag::INFO).unwrap();
    assert!(xml.contains("fmiVersion=\"2.0\""));
    assert!(xml.contains(&format!("guid=\"{}\"", fmi2::xml::guid(&Lag::INFO))));
    assert!(xml.contains("<Unit name=\"s\">"));
    assert!(xml.contains("name=\"y\" valueReference=\"4\""));
    assert!(
        xml.contains("<Outputs>\n      <Unknown index=\"5\"/>"),
        "{xml}"
    );
    assert!(xml.contains("<InitialUnknowns>"));
    assert!(
        !xml.contains("Real start=\"0.0\"/>\n    </ScalarVariable>\n    <!-- index 6"),
        "calculated outputs carry no start"
    );
    assert_eq!(fmi2::xml::guid(&Lag::INFO), fmi2::xml::guid(&Lag::INFO));
}

#[test]
fn status_queries_report_what_a_synchronous_slave_knows() {
    let c = initialized();
    assert_eq!(step(c, 0.0, 0.25), fmi2Status::fmi2OK);
    let mut t = 0.0;
    let mut b: fmi2Boolean = 7;
    let mut s = fmi2Status::fmi2OK;
    let mut i: fmi2Integer = 0;
    unsafe {
        assert_eq!(
            x::get_real_status::<Lag>(c, fmi2LastSuccessfulTime, &mut t),
            fmi2Status::fmi2OK
        );
        assert_eq!(t, 0.25);
        assert_eq!(
            x::get_boolean_status::<Lag>(c, fmi2Terminated, &mut b),
            fmi2Status::fmi2OK
        );
        assert_eq!(b, fmi2False);
        assert_eq!(
            x::get_status::<Lag>(c, fmi2DoStepStatus, &mut s),
            fmi2Status::fmi2Discard
        );
        assert_eq!(
            x::get_integer_status::<Lag>(c, fmi2DoStepStatus, &mut i),
            fmi2Status::fmi2Discard
        );
        assert_eq!(
            x::get_real_status::<Lag>(c, fmi2DoStepStatus, &mut t),
            fmi2Status::fmi2Discard
        );
        assert_eq!(
            x::get_real_status::<Lag>(c, fmi2LastSuccessfulTime, null_mut()),
            fmi2Status::fmi2Error
        );
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn calculated_values_read_in_initialization_mode_follow_the_parameters() {
    let c = instance();
    let vr = V::TwoTau.vr();
    let mut v = f64::NAN;
    unsafe {
        assert_eq!(x::enter_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(set(c, V::Tau, 0.25), fmi2Status::fmi2OK);
        assert_eq!(x::get_real::<Lag>(c, &vr, 1, &mut v), fmi2Status::fmi2OK);
        assert_eq!(
            v, 0.5,
            "computed from the parameter set in initialization mode"
        );
        assert_eq!(set(c, V::Tau, 0.3), fmi2Status::fmi2OK);
        assert_eq!(x::get_real::<Lag>(c, &vr, 1, &mut v), fmi2Status::fmi2OK);
        assert_eq!(v, 0.6);
        assert_eq!(x::exit_initialization_mode::<Lag>(c), fmi2Status::fmi2OK);
        assert_eq!(x::get_real::<Lag>(c, &vr, 1, &mut v), fmi2Status::fmi2OK);
        assert_eq!(v, 0.6);
        x::free_instance::<Lag>(c);
    }
}

#[test]
fn string_requests_are_errors_except_empty_ones() {
    let c = initialized();
    let vr = 0;
    let mut s: fmi2String = null();
    unsafe {
        assert_eq!(
            x::get_string::<Lag>(c, &vr, 1, &mut s),
            fmi2Status::fmi2Error
        );
        assert_eq!(
            x::get_string::<Lag>(c, null(), 0, null_mut()),
            fmi2Status::fmi2OK
        );
        let text = CString::new("x").unwrap();
        let p = text.as_ptr();
        assert_eq!(x::set_string::<Lag>(c, &vr, 1, &p), fmi2Status::fmi2Error);
        assert_eq!(
            x::set_string::<Lag>(c, &vr, 1, null()),
            fmi2Status::fmi2Error
        );
        x::free_instance::<Lag>(c);
    }
}

/// The state of `c` (an instance from [`initialized`]), taken and
/// serialized: the state (to free) and its bytes.
fn serialized_state(c: fmi2Component) -> (fmi2FMUstate, Vec<fmi2Byte>) {
    let mut s: fmi2FMUstate = null_mut();
    let mut size = 0usize;
    // SAFETY: `c` is a live instance; the pointers are to locals and to a
    // buffer of the size the layer reported.
    unsafe {
        assert_eq!(x::get_fmu_state::<Lag>(c, &mut s), fmi2Status::fmi2OK);
        assert_eq!(
            x::serialized_fmu_state_size::<Lag>(c, s, &mut size),
            fmi2Status::fmi2OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            x::serialize_fmu_state::<Lag>(c, s, bytes.as_mut_ptr(), size),
            fmi2Status::fmi2OK
        );
        (s, bytes)
    }
}

#[test]
fn an_altered_serialized_state_is_refused() {
    let c = initialized();
    assert_eq!(step(c, 0.0, 0.1), fmi2Status::fmi2OK);
    unsafe {
        let (mut s, bytes) = serialized_state(c);
        let size = bytes.len();
        let refused = |data: &[fmi2Byte], what: &str| {
            let mut s2: fmi2FMUstate = null_mut();
            let status = x::deserialize_fmu_state::<Lag>(c, data.as_ptr(), data.len(), &mut s2);
            assert_eq!(status, fmi2Status::fmi2Error, "{what}");
            assert!(s2.is_null(), "{what}");
        };
        // Every single-bit change, anywhere: the ones in the body would
        // otherwise decode to another state (a flipped bit of a number).
        for k in 0..size {
            for bit in 0..8 {
                let mut v = bytes.clone();
                v[k] ^= 1 << bit;
                refused(&v, &format!("bit {bit} of byte {k} flipped"));
            }
        }
        refused(&bytes[..size - 1], "truncated by one byte");
        let mut longer = bytes.clone();
        longer.push(0);
        refused(&longer, "extended by one byte");
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            x::deserialize_fmu_state::<Lag>(c, bytes.as_ptr(), size, &mut s2),
            fmi2Status::fmi2OK,
            "the unaltered bytes"
        );
        assert_eq!(x::free_fmu_state::<Lag>(c, &mut s2), fmi2Status::fmi2OK);
        assert_eq!(x::free_fmu_state::<Lag>(c, &mut s), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}

/// FNV-1a, 64 bit, as the serialized state's checksum.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A serialized state whose checksum matches but whose tunable is out of
/// its declared range (the bytes of its value replaced) is refused at
/// fmi2DeSerializeFMUstate, naming it; the same bytes with an admissible
/// value are accepted.
#[test]
fn a_deserialized_state_out_of_the_declared_ranges_is_refused() {
    let c = initialized();
    assert_eq!(set(c, V::Gain, 7.25), fmi2Status::fmi2OK);
    unsafe {
        let (mut s, bytes) = serialized_state(c);
        let raw: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
        let gain = 7.25f64.to_le_bytes();
        let at = raw
            .windows(8)
            .position(|w| w == gain)
            .expect("the gain's bytes in the state");
        let with_gain = |g: f64| -> Vec<fmi2Byte> {
            let mut v = raw.clone();
            v[at..at + 8].copy_from_slice(&g.to_le_bytes());
            let body = v.len() - 8;
            let hash = fnv1a(&v[..body]).to_le_bytes();
            v[body..].copy_from_slice(&hash);
            v.into_iter().map(|b| b as fmi2Byte).collect()
        };
        for (g, accepted) in [(9.5, true), (50.0, false), (f64::NAN, false)] {
            let data = with_gain(g);
            let mut s2: fmi2FMUstate = null_mut();
            let status = x::deserialize_fmu_state::<Lag>(c, data.as_ptr(), data.len(), &mut s2);
            if accepted {
                assert_eq!(status, fmi2Status::fmi2OK, "gain {g}");
                assert_eq!(x::set_fmu_state::<Lag>(c, s2), fmi2Status::fmi2OK);
                assert_eq!(get(c, V::Gain), g);
                assert_eq!(x::free_fmu_state::<Lag>(c, &mut s2), fmi2Status::fmi2OK);
            } else {
                assert_eq!(status, fmi2Status::fmi2Error, "gain {g}");
                assert!(s2.is_null(), "gain {g}");
            }
        }
        assert_eq!(x::free_fmu_state::<Lag>(c, &mut s), fmi2Status::fmi2OK);
        x::free_instance::<Lag>(c);
    }
}
