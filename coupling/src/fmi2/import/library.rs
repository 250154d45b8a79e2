//! The FMU's shared library: loaded, checked for all 34 co-simulation
//! functions, and the ones the [`crate::Unit`] calls need copied out.

use super::error::LoadError;
use crate::fmi2::types::*;
use libloading::Library;
use std::path::{Path, PathBuf};

type InstantiateFn = unsafe extern "C" fn(
    Fmi2String,
    Fmi2Type,
    Fmi2String,
    Fmi2String,
    *const Fmi2CallbackFunctions,
    Fmi2Boolean,
    Fmi2Boolean,
) -> Fmi2Component;
type FreeFn = unsafe extern "C" fn(Fmi2Component);
type SetupFn = unsafe extern "C" fn(
    Fmi2Component,
    Fmi2Boolean,
    Fmi2Real,
    Fmi2Real,
    Fmi2Boolean,
    Fmi2Real,
) -> Fmi2Status;
type ComponentFn = unsafe extern "C" fn(Fmi2Component) -> Fmi2Status;
type GetRealFn = unsafe extern "C" fn(
    Fmi2Component,
    *const Fmi2ValueReference,
    usize,
    *mut Fmi2Real,
) -> Fmi2Status;
type SetRealFn = unsafe extern "C" fn(
    Fmi2Component,
    *const Fmi2ValueReference,
    usize,
    *const Fmi2Real,
) -> Fmi2Status;
type DoStepFn = unsafe extern "C" fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
type StateOutFn = unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
type StateInFn = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
type StateSizeFn = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
type SerializeFn =
    unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
type DeSerializeFn =
    unsafe extern "C" fn(Fmi2Component, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> Fmi2Status;

/// The function pointers the [`Unit`] calls need, copied out of the library.
#[derive(Clone, Copy)]
pub(super) struct Functions {
    pub(super) instantiate: InstantiateFn,
    pub(super) free_instance: FreeFn,
    pub(super) setup_experiment: SetupFn,
    pub(super) enter_initialization_mode: ComponentFn,
    pub(super) exit_initialization_mode: ComponentFn,
    pub(super) terminate: ComponentFn,
    pub(super) get_real: GetRealFn,
    pub(super) set_real: SetRealFn,
    pub(super) do_step: DoStepFn,
    pub(super) get_fmu_state: StateOutFn,
    pub(super) set_fmu_state: StateInFn,
    pub(super) free_fmu_state: StateOutFn,
    pub(super) serialized_fmu_state_size: StateSizeFn,
    pub(super) serialize_fmu_state: SerializeFn,
    pub(super) de_serialize_fmu_state: DeSerializeFn,
}

/// Loads `binaries/linux64/<identifier>.so` of `fmu_dir`: the library, its
/// path and its function pointers; refused when a function is missing.
pub(super) fn open(
    fmu_dir: &Path,
    identifier: &str,
) -> Result<(Library, PathBuf, Functions), LoadError> {
    let library_path: PathBuf = fmu_dir
        .join("binaries")
        .join("linux64")
        .join(format!("{identifier}.so"));
    // SAFETY: loading runs the library's initialisers; grit's units have
    // none beyond Rust's own runtime set-up.
    let library = unsafe { Library::new(&library_path) }.map_err(|source| LoadError::Library {
        path: library_path.clone(),
        source,
    })?;
    for f in FMI2_CO_SIMULATION_FUNCTIONS {
        let symbol = format!("{f}\0");
        // SAFETY: only the symbol's presence is checked; it is not called.
        if unsafe { library.get::<*const ()>(symbol.as_bytes()) }.is_err() {
            return Err(LoadError::MissingFunction {
                path: library_path,
                function: f,
            });
        }
    }
    macro_rules! function {
        ($name:literal) => {{
            // SAFETY: the symbol exists (checked above) and has the FMI 2.0
            // signature of its name, which the type alias spells out.
            let s = unsafe { library.get(concat!($name, "\0").as_bytes()) }.map_err(|source| {
                LoadError::Symbol {
                    path: library_path.clone(),
                    function: $name,
                    source,
                }
            })?;
            *s
        }};
    }
    let functions = Functions {
        instantiate: function!("fmi2Instantiate"),
        free_instance: function!("fmi2FreeInstance"),
        setup_experiment: function!("fmi2SetupExperiment"),
        enter_initialization_mode: function!("fmi2EnterInitializationMode"),
        exit_initialization_mode: function!("fmi2ExitInitializationMode"),
        terminate: function!("fmi2Terminate"),
        get_real: function!("fmi2GetReal"),
        set_real: function!("fmi2SetReal"),
        do_step: function!("fmi2DoStep"),
        get_fmu_state: function!("fmi2GetFMUstate"),
        set_fmu_state: function!("fmi2SetFMUstate"),
        free_fmu_state: function!("fmi2FreeFMUstate"),
        serialized_fmu_state_size: function!("fmi2SerializedFMUstateSize"),
        serialize_fmu_state: function!("fmi2SerializeFMUstate"),
        de_serialize_fmu_state: function!("fmi2DeSerializeFMUstate"),
    };
    Ok((library, library_path, functions))
}
