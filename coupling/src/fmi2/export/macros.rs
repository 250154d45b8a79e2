//! [`crate::export_fmi2!`]: the 34 FMI 2.0 co-simulation functions of a unit
//! type, each a thin call into [`crate::fmi2::export`].

/// Defines the 34 FMI 2.0 co-simulation functions for the unit type `$unit`
/// (an [`ExportedUnit`](crate::fmi2::export::ExportedUnit)), each
/// `#[unsafe(no_mangle)] pub unsafe extern "C"` with the standard C signature
/// and a thin call into [`crate::fmi2::export`]. Invoke it once, at the top
/// level of a `cdylib` crate (`crate-type = ["cdylib"]`, `panic = "unwind"`):
///
/// ```ignore
/// grit_coupling::export_fmi2!(my_crate::MyUnit);
/// ```
///
/// The enum arguments fmuType and fmi2StatusKind are taken as their C `int`
/// (the same ABI), so that an out-of-range value is refused instead of being
/// undefined behaviour.
#[macro_export]
macro_rules! export_fmi2 {
    ($unit:ty) => {
        /// fmi2GetTypesPlatform.
        ///
        /// # Safety
        /// None needed: no arguments, returns a static string.
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::fmi2::export::get_types_platform()
        }

        /// fmi2GetVersion.
        ///
        /// # Safety
        /// None needed: no arguments, returns a static string.
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::fmi2::export::get_version()
        }

        /// fmi2SetDebugLogging.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::fmi2::types::Fmi2Component,
            loggingOn: $crate::fmi2::types::Fmi2Boolean,
            nCategories: usize,
            categories: *const $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::set_debug_logging::<$unit>(
                    c,
                    loggingOn,
                    nCategories,
                    categories,
                )
            }
        }

        /// fmi2Instantiate.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: $crate::fmi2::types::Fmi2String,
            fmuType: ::std::ffi::c_int,
            fmuGUID: $crate::fmi2::types::Fmi2String,
            fmuResourceLocation: $crate::fmi2::types::Fmi2String,
            functions: *const $crate::fmi2::types::Fmi2CallbackFunctions,
            visible: $crate::fmi2::types::Fmi2Boolean,
            loggingOn: $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Component {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::instantiate::<$unit>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    visible,
                    loggingOn,
                )
            }
        }

        /// fmi2FreeInstance.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::fmi2::types::Fmi2Component) {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::free_instance::<$unit>(c) }
        }

        /// fmi2SetupExperiment.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::fmi2::types::Fmi2Component,
            toleranceDefined: $crate::fmi2::types::Fmi2Boolean,
            tolerance: $crate::fmi2::types::Fmi2Real,
            startTime: $crate::fmi2::types::Fmi2Real,
            stopTimeDefined: $crate::fmi2::types::Fmi2Boolean,
            stopTime: $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::setup_experiment::<$unit>(
                    c,
                    toleranceDefined,
                    tolerance,
                    startTime,
                    stopTimeDefined,
                    stopTime,
                )
            }
        }

        /// fmi2EnterInitializationMode.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::enter_initialization_mode::<$unit>(c) }
        }

        /// fmi2ExitInitializationMode.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::exit_initialization_mode::<$unit>(c) }
        }

        /// fmi2Terminate.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Terminate(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::terminate::<$unit>(c) }
        }

        /// fmi2Reset.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Reset(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::reset::<$unit>(c) }
        }

        /// fmi2GetReal.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_real::<$unit>(c, vr, nvr, value) }
        }

        /// fmi2GetInteger.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetInteger", vr, nvr) }
        }

        /// fmi2GetBoolean.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetBoolean", vr, nvr) }
        }

        /// fmi2GetString.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetString(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetString", vr, nvr) }
        }

        /// fmi2SetReal.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            value: *const $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::set_real::<$unit>(c, vr, nvr, value) }
        }

        /// fmi2SetInteger.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetInteger", vr, nvr) }
        }

        /// fmi2SetBoolean.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetBoolean", vr, nvr) }
        }

        /// fmi2SetString.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetString(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetString", vr, nvr) }
        }

        /// fmi2GetFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2SetFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::set_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2FreeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::free_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2SerializedFMUstateSize (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
            size: *mut usize,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::serialized_fmu_state_size::<$unit>(c, FMUstate, size) }
        }

        /// fmi2SerializeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
            serializedState: *mut $crate::fmi2::types::Fmi2Byte,
            size: usize,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::serialize_fmu_state::<$unit>(
                    c,
                    FMUstate,
                    serializedState,
                    size,
                )
            }
        }

        /// fmi2DeSerializeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            serializedState: *const $crate::fmi2::types::Fmi2Byte,
            size: usize,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::de_serialize_fmu_state::<$unit>(
                    c,
                    serializedState,
                    size,
                    FMUstate,
                )
            }
        }

        /// fmi2GetDirectionalDerivative: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::fmi2::types::Fmi2Component,
            _vUnknown_ref: *const $crate::fmi2::types::Fmi2ValueReference,
            _nUnknown: usize,
            _vKnown_ref: *const $crate::fmi2::types::Fmi2ValueReference,
            _nKnown: usize,
            _dvKnown: *const $crate::fmi2::types::Fmi2Real,
            _dvUnknown: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetDirectionalDerivative") }
        }

        /// fmi2SetRealInputDerivatives: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::fmi2::types::Fmi2Component,
            _vr: *const $crate::fmi2::types::Fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::fmi2::types::Fmi2Integer,
            _value: *const $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2SetRealInputDerivatives") }
        }

        /// fmi2GetRealOutputDerivatives: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::fmi2::types::Fmi2Component,
            _vr: *const $crate::fmi2::types::Fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::fmi2::types::Fmi2Integer,
            _value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetRealOutputDerivatives") }
        }

        /// fmi2DoStep.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::fmi2::types::Fmi2Component,
            currentCommunicationPoint: $crate::fmi2::types::Fmi2Real,
            communicationStepSize: $crate::fmi2::types::Fmi2Real,
            noSetFMUStatePriorToCurrentPoint: $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::do_step::<$unit>(
                    c,
                    currentCommunicationPoint,
                    communicationStepSize,
                    noSetFMUStatePriorToCurrentPoint,
                )
            }
        }

        /// fmi2CancelStep: not supported (steps are synchronous).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CancelStep(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2CancelStep") }
        }

        /// fmi2GetStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2Status,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetStatus") }
        }

        /// fmi2GetRealStatus.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: $crate::fmi2::types::Fmi2Component,
            s: ::std::ffi::c_int,
            value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_real_status::<$unit>(c, s, value) }
        }

        /// fmi2GetIntegerStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetIntegerStatus") }
        }

        /// fmi2GetBooleanStatus.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: $crate::fmi2::types::Fmi2Component,
            s: ::std::ffi::c_int,
            value: *mut $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_boolean_status::<$unit>(c, s, value) }
        }

        /// fmi2GetStringStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetStringStatus") }
        }
    };
}
