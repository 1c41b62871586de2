//! The export macro.

/// Emits every `fmi2*` symbol of the FMI 2.0 common and Co-Simulation C API for a
/// [`Model`](crate::Model), each a thin call into [`crate::abi`]. Invoke it exactly once, at
/// the top level of a `cdylib` crate:
///
/// ```ignore
/// fmi2_cs::export_fmi2!(MyModel);
/// ```
///
/// The layer itself defines no `#[no_mangle]` symbol, so several FMU crates can depend on it.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = $crate::abi::assert_model::<$model>();

        /// FMI 2.0 `fmi2GetTypesPlatform`: `"default"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::core::ffi::c_char {
            $crate::abi::get_types_platform()
        }

        /// FMI 2.0 `fmi2GetVersion`: `"2.0"`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const ::core::ffi::c_char {
            $crate::abi::get_version()
        }

        /// FMI 2.0 `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::types::fmi2Component,
            logging_on: $crate::types::fmi2Boolean,
            n_categories: usize,
            categories: *const $crate::types::fmi2String,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_debug_logging::<$model>(c, logging_on, n_categories, categories) }
        }

        /// FMI 2.0 `fmi2Instantiate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::types::fmi2String,
            fmu_type: $crate::types::fmi2Type,
            fmu_guid: $crate::types::fmi2String,
            fmu_resource_location: $crate::types::fmi2String,
            functions: *const $crate::types::fmi2CallbackFunctions,
            visible: $crate::types::fmi2Boolean,
            logging_on: $crate::types::fmi2Boolean,
        ) -> $crate::types::fmi2Component {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe {
                $crate::abi::instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        /// FMI 2.0 `fmi2FreeInstance`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::types::fmi2Component) {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::free_instance::<$model>(c) }
        }

        /// FMI 2.0 `fmi2SetupExperiment`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::types::fmi2Component,
            tolerance_defined: $crate::types::fmi2Boolean,
            tolerance: $crate::types::fmi2Real,
            start_time: $crate::types::fmi2Real,
            stop_time_defined: $crate::types::fmi2Boolean,
            stop_time: $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe {
                $crate::abi::setup_experiment::<$model>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        /// FMI 2.0 `fmi2EnterInitializationMode`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::types::fmi2Component,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::enter_initialization_mode::<$model>(c) }
        }

        /// FMI 2.0 `fmi2ExitInitializationMode`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::types::fmi2Component,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::exit_initialization_mode::<$model>(c) }
        }

        /// FMI 2.0 `fmi2Terminate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Terminate(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::terminate::<$model>(c) }
        }

        /// FMI 2.0 `fmi2Reset`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Reset(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::reset::<$model>(c) }
        }

        /// FMI 2.0 `fmi2GetReal`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_real::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2GetInteger`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::types::fmi2Integer,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_integer::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2GetBoolean`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::types::fmi2Boolean,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_boolean::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2GetString`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetString(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::types::fmi2String,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_string::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2SetReal`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_real::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2SetInteger`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::types::fmi2Integer,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_integer::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2SetBoolean`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::types::fmi2Boolean,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_boolean::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2SetString`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetString(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::types::fmi2String,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_string::<$model>(c, vr, nvr, value) }
        }

        /// FMI 2.0 `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::types::fmi2Component,
            state: *mut $crate::types::fmi2FMUstate,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_fmu_state::<$model>(c, state) }
        }

        /// FMI 2.0 `fmi2SetFMUstate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::types::fmi2Component,
            state: $crate::types::fmi2FMUstate,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_fmu_state::<$model>(c, state) }
        }

        /// FMI 2.0 `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::types::fmi2Component,
            state: *mut $crate::types::fmi2FMUstate,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::free_fmu_state::<$model>(c, state) }
        }

        /// FMI 2.0 `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::types::fmi2Component,
            state: $crate::types::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::serialized_fmu_state_size::<$model>(c, state, size) }
        }

        /// FMI 2.0 `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::types::fmi2Component,
            state: $crate::types::fmi2FMUstate,
            serialized_state: *mut $crate::types::fmi2Byte,
            size: usize,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::serialize_fmu_state::<$model>(c, state, serialized_state, size) }
        }

        /// FMI 2.0 `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::types::fmi2Component,
            serialized_state: *const $crate::types::fmi2Byte,
            size: usize,
            state: *mut $crate::types::fmi2FMUstate,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::deserialize_fmu_state::<$model>(c, serialized_state, size, state) }
        }

        /// FMI 2.0 `fmi2GetDirectionalDerivative`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::types::fmi2Component,
            v_unknown_ref: *const $crate::types::fmi2ValueReference,
            n_unknown: usize,
            v_known_ref: *const $crate::types::fmi2ValueReference,
            n_known: usize,
            dv_known: *const $crate::types::fmi2Real,
            dv_unknown: *mut $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe {
                $crate::abi::get_directional_derivative::<$model>(
                    c,
                    v_unknown_ref,
                    n_unknown,
                    v_known_ref,
                    n_known,
                    dv_known,
                    dv_unknown,
                )
            }
        }

        /// FMI 2.0 `fmi2SetRealInputDerivatives` (fmi2Error unless `canInterpolateInputs`).
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::types::fmi2Integer,
            value: *const $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::set_real_input_derivatives::<$model>(c, vr, nvr, order, value) }
        }

        /// FMI 2.0 `fmi2GetRealOutputDerivatives` (fmi2Error unless `maxOutputDerivativeOrder` > 0).
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::types::fmi2Integer,
            value: *mut $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_real_output_derivatives::<$model>(c, vr, nvr, order, value) }
        }

        /// FMI 2.0 `fmi2DoStep`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::types::fmi2Component,
            current_communication_point: $crate::types::fmi2Real,
            communication_step_size: $crate::types::fmi2Real,
            no_set_fmu_state_prior_to_current_point: $crate::types::fmi2Boolean,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe {
                $crate::abi::do_step::<$model>(
                    c,
                    current_communication_point,
                    communication_step_size,
                    no_set_fmu_state_prior_to_current_point,
                )
            }
        }

        /// FMI 2.0 `fmi2CancelStep` (steps are synchronous: always fmi2Error).
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2CancelStep(c: $crate::types::fmi2Component) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::cancel_step::<$model>(c) }
        }

        /// FMI 2.0 `fmi2GetStatus`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: $crate::types::fmi2Component,
            kind: $crate::types::fmi2StatusKind,
            value: *mut $crate::types::fmi2Status,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_status::<$model>(c, kind, value) }
        }

        /// FMI 2.0 `fmi2GetRealStatus`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: $crate::types::fmi2Component,
            kind: $crate::types::fmi2StatusKind,
            value: *mut $crate::types::fmi2Real,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_real_status::<$model>(c, kind, value) }
        }

        /// FMI 2.0 `fmi2GetIntegerStatus`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: $crate::types::fmi2Component,
            kind: $crate::types::fmi2StatusKind,
            value: *mut $crate::types::fmi2Integer,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_integer_status::<$model>(c, kind, value) }
        }

        /// FMI 2.0 `fmi2GetBooleanStatus`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: $crate::types::fmi2Component,
            kind: $crate::types::fmi2StatusKind,
            value: *mut $crate::types::fmi2Boolean,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_boolean_status::<$model>(c, kind, value) }
        }

        /// FMI 2.0 `fmi2GetStringStatus`.
        ///
        /// # Safety
        /// The FMI 2.0 contract for the arguments.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: $crate::types::fmi2Component,
            kind: $crate::types::fmi2StatusKind,
            value: *mut $crate::types::fmi2String,
        ) -> $crate::types::fmi2Status {
            // SAFETY: forwarded unchanged; the importer upholds the FMI 2.0 contract.
            unsafe { $crate::abi::get_string_status::<$model>(c, kind, value) }
        }
    };
}
