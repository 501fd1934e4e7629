//! [`export_fmu!`]: the 34 exported symbols of one FMU binary.

/// Exports the FMI 2.0 co-simulation functions for one [`crate::Model`].
///
/// Use it once, in a `cdylib` crate of its own (two FMU crates that both
/// exported these unmangled names could not be linked into one test
/// binary):
///
/// ```ignore
/// fmi2::export_fmu!(fmu_stand::ThrustStand);
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        /// The FMI 2.0 co-simulation functions of this binary.
        ///
        /// Each is a thin `extern "C"` wrapper around the checked, panic-safe
        /// body in `fmi2::export`.
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_functions {
            use $crate::abi::*;
            use $crate::export as x;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
                x::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String {
                x::get_version()
            }
            /// # Safety
            /// FMI 2.0 contract: `categories` NULL or `n` C strings.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { x::set_debug_logging::<M>(c, on, n, categories) }
            }
            /// # Safety
            /// FMI 2.0 contract: C strings NUL-terminated or NULL.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    x::instantiate::<M>(
                        name, fmu_type, guid, resources, functions, visible, logging_on,
                    )
                }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { x::free_instance::<M>(c) }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    x::setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start,
                        stop_defined,
                        stop,
                    )
                }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { x::enter_initialization_mode::<M>(c) }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { x::exit_initialization_mode::<M>(c) }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { x::terminate::<M>(c) }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { x::reset::<M>(c) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { x::get_real::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { x::get_integer::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { x::get_boolean::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { x::get_string::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { x::set_real::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { x::set_integer::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { x::set_boolean::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract: arrays NULL or of length `n`.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { x::set_string::<M>(c, vr, n, v) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { x::get_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { x::set_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { x::free_fmu_state::<M>(c, s) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { x::serialized_fmu_state_size::<M>(c, s, size) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { x::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            /// # Safety
            /// FMI 2.0 contract for FMU states.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { x::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            /// # Safety
            /// Never dereferences its array arguments (not supported).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknown: *const fmi2ValueReference,
                _n_unknown: usize,
                _known: *const fmi2ValueReference,
                _n_known: usize,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                x::get_directional_derivative::<M>(c)
            }
            /// # Safety
            /// Never dereferences its array arguments (not supported).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                x::set_real_input_derivatives::<M>(c)
            }
            /// # Safety
            /// Never dereferences its array arguments (not supported).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                x::get_real_output_derivatives::<M>(c)
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { x::do_step::<M>(c, t, h, no_prior) }
            }
            /// # Safety
            /// `c` NULL or a live instance of this FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                x::cancel_step::<M>(c)
            }
            /// # Safety
            /// `v` NULL or writable.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { x::get_status::<M>(c, k, v) }
            }
            /// # Safety
            /// `v` NULL or writable.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { x::get_real_status::<M>(c, k, v) }
            }
            /// # Safety
            /// `v` NULL or writable.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { x::get_integer_status::<M>(c, k, v) }
            }
            /// # Safety
            /// `v` NULL or writable.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { x::get_boolean_status::<M>(c, k, v) }
            }
            /// # Safety
            /// `v` NULL or writable.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { x::get_string_status::<M>(c, k, v) }
            }
        }
    };
}
