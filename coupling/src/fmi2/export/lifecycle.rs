//! The life-cycle entry points: fmi2GetTypesPlatform, fmi2GetVersion,
//! fmi2SetDebugLogging, fmi2Instantiate, fmi2FreeInstance,
//! fmi2SetupExperiment, fmi2Enter/ExitInitializationMode, fmi2Terminate,
//! fmi2Reset.

use super::error::CallError;
use super::instance::{
    ExportedUnit, Instance, MAGIC, instance, panic_message, prefixed, with_instance,
};
use super::logger::Logger;
use super::pointers::{c_string, slice_in};
use super::uri::file_uri_to_path;
use crate::fmi2::description::LOG_CATEGORIES;
use crate::fmi2::types::{
    FMI2_FALSE, FMI2_TYPES_PLATFORM, FMI2_VERSION, Fmi2Boolean, Fmi2CallbackFunctions,
    Fmi2Component, Fmi2Real, Fmi2Status, Fmi2String,
};
use crate::unit::UnitError;
use std::ffi::{CStr, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

fn build_pool(threads: usize) -> Result<rayon::ThreadPool, CallError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("grit-fmi2-{i}"))
        // a panicking rayon::spawn task would abort the host by default
        .panic_handler(|_| {})
        .build()
        .map_err(|source| CallError::Pool { threads, source })
}

/// fmi2GetTypesPlatform: `"default"` (static, NUL-terminated).
pub fn get_types_platform() -> *const c_char {
    FMI2_TYPES_PLATFORM.as_ptr()
}

/// fmi2GetVersion: `"2.0"` (static, NUL-terminated).
pub fn get_version() -> *const c_char {
    FMI2_VERSION.as_ptr()
}

/// fmi2SetDebugLogging: stores loggingOn and the enabled categories (none
/// given: all); an unknown category is refused.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn set_debug_logging<U: ExportedUnit>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: the module contract covers `c` and the `categories` array.
    unsafe {
        with_instance::<U>(c, "fmi2SetDebugLogging", |instance| {
            let names = slice_in(categories, n_categories, "categories")?;
            let mut enabled = Vec::with_capacity(names.len());
            for (k, &name) in names.iter().enumerate() {
                let name = c_string(name, &format!("categories[{k}]"))?.to_string_lossy();
                if !LOG_CATEGORIES.iter().any(|(known, _)| *known == name) {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(CallError::UnknownCategory {
                        name: name.into_owned(),
                        known: known.join(", "),
                    });
                }
                enabled.push(name.into_owned());
            }
            instance.logger.on = logging_on != FMI2_FALSE;
            instance.logger.categories = (!enabled.is_empty()).then_some(enabled);
            instance.logger.trace(|| {
                format!(
                    "fmi2SetDebugLogging(loggingOn = {logging_on}, nCategories = {n_categories})"
                )
            });
            Ok(())
        })
    }
}

/// fmi2Instantiate: a co-simulation instance of `U` built by
/// [`ExportedUnit::instantiate`] from the resources folder, or NULL (with a
/// message through the logger, if any) for a null instanceName, fmuGUID or
/// fmuResourceLocation, fmuType ModelExchange, a bad URI, a unit that refuses
/// or panics. A null `functions` gives NULL at once, with no message (there
/// is no logger to give it to): FMI 2.0 gives the callbacks as a required
/// argument. Null members of the callbacks (no logger) are allowed.
///
/// `fmu_type` is the fmi2Type enum as its C `int`, so that any value is safe.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
/// `functions` is null (refused) or points to an fmi2CallbackFunctions,
/// copied here.
pub unsafe fn instantiate<U: ExportedUnit>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `functions` is not null, so it points to a valid
        // fmi2CallbackFunctions (module contract); it is copied out.
        let callbacks = Some(unsafe { *functions });
        // SAFETY: the strings are null or NUL-terminated (module contract).
        let name = unsafe { c_string(instance_name, "instanceName") };
        let mut logger = Logger::new(
            name.as_ref().map(|n| (*n).to_owned()).unwrap_or_default(),
            callbacks,
            logging_on != FMI2_FALSE,
        );
        // SAFETY: as above.
        match unsafe { new_instance::<U>(&mut logger, name, fmu_type, guid, resource_location) } {
            Ok(instance) => Box::into_raw(Box::new(instance)).cast(),
            Err(refusal) => {
                logger.error(&prefixed("fmi2Instantiate", refusal.to_string()));
                std::ptr::null_mut()
            }
        }
    }));
    outcome.unwrap_or(std::ptr::null_mut())
}

/// The checks and the construction of fmi2Instantiate.
///
/// # Safety
/// `guid` and `resource_location` are null or NUL-terminated.
unsafe fn new_instance<U: ExportedUnit>(
    logger: &mut Logger,
    name: Result<&CStr, CallError>,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
) -> Result<Instance<U>, CallError> {
    name?;
    match fmu_type {
        1 => {}
        0 => {
            return Err(CallError::ModelExchange);
        }
        t => return Err(CallError::UnknownFmuType(t)),
    }
    // SAFETY: null or NUL-terminated (contract above).
    let guid = unsafe { c_string(guid, "fmuGUID") }?
        .to_str()
        .map_err(|_| CallError::NotUtf8("fmuGUID"))?
        .to_string();
    // SAFETY: as above.
    let location = unsafe { c_string(resource_location, "fmuResourceLocation") }?;
    let location = location
        .to_str()
        .map_err(|_| CallError::NotUtf8("fmuResourceLocation"))?;
    let resources = file_uri_to_path(location)?;

    let pool = build_pool(1)?;
    let built = catch_unwind(AssertUnwindSafe(|| {
        pool.install(|| U::instantiate(&resources, &guid).map_err(|e| e.to_string()))
    }));
    let unit = match built {
        Ok(result) => result.map_err(CallError::Refused)?,
        Err(payload) => {
            return Err(CallError::BuildPanicked {
                unit: std::any::type_name::<U>(),
                message: panic_message(&*payload),
            });
        }
    };
    let threads = unit.threads().max(1);
    let pool = if threads == 1 {
        pool
    } else {
        build_pool(threads)?
    };
    logger.trace(|| {
        format!(
            "fmi2Instantiate: {} from {} with {threads} thread(s)",
            std::any::type_name::<U>(),
            resources.display()
        )
    });
    Ok(Instance {
        magic: MAGIC,
        logger: logger.clone(),
        guid,
        resources,
        dead: None,
        time: None,
        pool,
        unit,
    })
}

/// fmi2FreeInstance: drops the instance (its unit and its pool); null is a
/// no-op. Allowed on a dead instance.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points); `c` is
/// not used again.
pub unsafe fn free_instance<U: ExportedUnit>(c: Fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: module contract.
        let Some(instance) = (unsafe { instance::<U>(c) }) else {
            return;
        };
        instance.magic = 0;
        let logger = instance.logger.clone();
        // SAFETY: `c` came from Box::into_raw in `instantiate` (its tag was
        // intact) and the caller gives it up.
        let boxed = unsafe { Box::from_raw(c.cast::<Instance<U>>()) };
        if let Err(payload) = catch_unwind(AssertUnwindSafe(move || drop(boxed))) {
            logger.error(&format!(
                "fmi2FreeInstance: dropping the unit panicked: {}",
                panic_message(&*payload)
            ));
        }
    }));
}

/// fmi2SetupExperiment → [`Unit::setup_experiment`](crate::Unit::setup_experiment) (the tolerance is not used).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn setup_experiment<U: ExportedUnit>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2SetupExperiment", |instance| {
            let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
            instance.logger.trace(|| {
                format!(
                    "fmi2SetupExperiment(toleranceDefined = {tolerance_defined}, tolerance = {tolerance:e}, \
                     startTime = {start_time:e}, stopTimeDefined = {stop_time_defined}, stopTime = {stop_time:e})"
                )
            });
            instance.run(|u| u.setup_experiment(start_time, stop))?;
            instance.time = Some(start_time);
            Ok(())
        })
    }
}

/// One life-cycle call without arguments.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
unsafe fn simple_call<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    call: fn(&mut U) -> Result<(), UnitError>,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, function, |instance| {
            instance.logger.trace(|| format!("{function}()"));
            instance.run(call)
        })
    }
}

/// fmi2EnterInitializationMode → [`Unit::enter_initialization_mode`](crate::Unit::enter_initialization_mode).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn enter_initialization_mode<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        simple_call::<U>(
            c,
            "fmi2EnterInitializationMode",
            U::enter_initialization_mode,
        )
    }
}

/// fmi2ExitInitializationMode → [`Unit::exit_initialization_mode`](crate::Unit::exit_initialization_mode).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn exit_initialization_mode<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe { simple_call::<U>(c, "fmi2ExitInitializationMode", U::exit_initialization_mode) }
}

/// fmi2Terminate → [`Unit::terminate`](crate::Unit::terminate).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn terminate<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe { simple_call::<U>(c, "fmi2Terminate", U::terminate) }
}

/// fmi2Reset: the unit rebuilt by [`ExportedUnit::instantiate`] from the same
/// resources and GUID (back to the instantiated state; the pool is kept). If
/// the rebuild fails, the old unit stays as it was.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn reset<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2Reset", |instance| {
            instance.logger.trace(|| "fmi2Reset()".into());
            let Instance {
                pool,
                resources,
                guid,
                ..
            } = &*instance;
            let unit = pool
                .install(|| U::instantiate(resources, guid).map_err(|e| e.to_string()))
                .map_err(CallError::Refused)?;
            instance.unit = unit;
            instance.time = None;
            Ok(())
        })
    }
}
