//! A [`Unit`] exported as an FMI 2.0 co-simulation shared library.
//!
//! [`crate::export_fmi2!`]`(MyUnit)` in a `cdylib` crate defines the 34 FMI 2.0
//! co-simulation functions (`fmi2Instantiate`, `fmi2DoStep`, …, see
//! [`FMI2_CO_SIMULATION_FUNCTIONS`](super::types::FMI2_CO_SIMULATION_FUNCTIONS))
//! with the standard C signatures; each one is a thin call into the generic
//! function of this module with the same name in snake case, so the logic is
//! written once, here.
//!
//! * The component (fmi2Component) is a `Box<Instance<U>>` turned into a raw
//!   pointer. Each instance owns its unit, its own rayon pool (built at
//!   instantiation with [`ExportedUnit::threads`] threads; every unit call runs
//!   in `pool.install`) and its logger: there is no global state, instances are
//!   independent, and an instance may be called from any thread (one call at a
//!   time, as FMI 2.0 requires).
//! * No panic crosses the C boundary: every entry point runs under
//!   `catch_unwind`. A panic gives fmi2Fatal and leaves the instance dead: every
//!   later call except fmi2FreeInstance gives fmi2Error with a log line. (The
//!   library must be built with `panic = "unwind"`, the default.)
//! * Every refusal (null component or array, unknown value reference, call out
//!   of life-cycle order, a unit error) gives fmi2Error and, where an instance
//!   or callbacks are known, a message through the importer's logger: status
//!   fmi2Error, category `logStatusError`, formatted in Rust and passed as the
//!   `message` argument with every `%` doubled and no format arguments. Errors
//!   are always logged; with debug logging on, each call is also logged with
//!   its arguments (status fmi2OK, category `logAll`).
//! * A step that succeeds with warnings ([`Unit::take_warnings`]) logs each
//!   one (status fmi2Warning, category `logStatusWarning`, always logged) and
//!   returns fmi2Warning.
//!
//! # Safety contract of the entry points
//!
//! The `unsafe fn`s of this module take the raw arguments of their FMI 2.0
//! function and rely on the caller keeping the FMI 2.0 contract:
//! * `c` is null or a component that [`instantiate`] (for the same `U`)
//!   returned and [`free_instance`] has not freed yet, used by one thread at a
//!   time (a null component is refused; a pointer to anything else is detected
//!   only on a best-effort basis, by a tag);
//! * an array argument with its length `n` is null (refused unless `n == 0`) or
//!   points to `n` valid elements, writable for output arrays;
//! * a string argument is null (refused) or a NUL-terminated string;
//! * the callback functions given to fmi2Instantiate are null or callable with
//!   their C signatures for the life of the instance.

//!
//! # Files
//!
//! `logger.rs` (the importer's logger), `pointers.rs` (raw arrays and
//! strings checked into slices), `uri.rs` (fmuResourceLocation), `error.rs`
//! (the refusals), the entry points by FMI function group — `lifecycle.rs`
//! (instantiate, set-up, initialisation, terminate, reset, free), `values.rs`
//! (get/set, do step, status), `state.rs` (FMU states) — and `macros.rs`
//! ([`crate::export_fmi2!`]).

mod error;
mod lifecycle;
mod logger;
mod macros;
mod pointers;
mod state;
mod uri;
mod values;

pub use error::UriError;
pub use lifecycle::{
    enter_initialization_mode, exit_initialization_mode, free_instance, get_types_platform,
    get_version, instantiate, reset, set_debug_logging, setup_experiment, terminate,
};
pub use logger::escape_percent;
pub use state::{
    de_serialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use uri::file_uri_to_path;
pub use values::{
    do_step, get_boolean_status, get_real, get_real_status, no_variables, set_real, unsupported,
};

use super::types::{Fmi2Component, Fmi2Status};
use crate::unit::{Unit, UnitError};
use error::CallError;
use logger::Logger;
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// A unit a shared library can export.
pub trait ExportedUnit: Unit + Send + Sized + 'static {
    /// Builds the unit from the FMU's resources folder (fmuResourceLocation, a
    /// file:// URI already turned into a path); `guid` is the fmuGUID the
    /// importer gave — refuse a mismatch with the unit's own. The refusal's
    /// text is logged (fmi2Error, `logStatusError`).
    fn instantiate(resources: &Path, guid: &str) -> Result<Self, Self::Error>;

    /// Why [`Self::instantiate`] refused (its text is what the importer sees).
    type Error: std::fmt::Display;

    /// Threads of the instance's own rayon pool (default 1; 0 counts as 1).
    fn threads(&self) -> usize {
        1
    }
}

/// The tag at the start of every live instance ("gritfmi2"), cleared when freed.
const MAGIC: u64 = u64::from_be_bytes(*b"gritfmi2");

/// first, where each entry point reads it before trusting the rest.
#[repr(C)]
pub struct Instance<U> {
    magic: u64,
    logger: Logger,
    guid: String,
    resources: PathBuf,
    /// Why the instance is unusable (a panic), if it is.
    dead: Option<String>,
    /// The unit's time: the start time after fmi2SetupExperiment, the end of
    /// the last successful communication step after fmi2DoStep.
    time: Option<f64>,
    pool: rayon::ThreadPool,
    unit: U,
}

/// An instance is Send when its unit is (checked at compile time).
#[allow(dead_code)]
fn instance_is_send<U: ExportedUnit>() {
    fn send<T: Send>() {}
    send::<Instance<U>>();
}

impl<U: ExportedUnit> Instance<U> {
    /// Runs `f` on the unit inside the instance's pool.
    fn run<T: Send>(
        &mut self,
        f: impl FnOnce(&mut U) -> Result<T, UnitError> + Send,
    ) -> Result<T, CallError> {
        let unit = &mut self.unit;
        self.pool.install(|| f(unit)).map_err(CallError::Unit)
    }
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// `message` prefixed with the function name, unless it starts with it.
fn prefixed(function: &str, message: String) -> String {
    if message.starts_with(function) {
        message
    } else {
        format!("{function}: {message}")
    }
}

/// The live instance behind `c`, or `None` for a null or untagged pointer.
///
/// # Safety
/// `c` is null or a component of [`instantiate`]`::<U>` not yet freed, not in
/// use by another thread.
unsafe fn instance<'a, U>(c: Fmi2Component) -> Option<&'a mut Instance<U>> {
    let p = c.cast::<Instance<U>>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: by the contract above, a non-null `c` points to a live
    // Instance<U> (repr(C): the tag is its first 8 bytes); only the tag is read
    // before it has been checked.
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != MAGIC {
        return None;
    }
    // SAFETY: a tagged, live Instance<U> that no one else is using.
    Some(unsafe { &mut *p })
}

/// Runs `body` on the live instance behind `c`, under `catch_unwind`: Ok →
/// fmi2OK; Err(message) → fmi2Error with the message logged; a panic →
/// fmi2Fatal, logged, and the instance dead; a null component or a dead
/// instance → fmi2Error.
///
/// # Safety
/// As [`instance`].
unsafe fn with_instance<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<U>) -> Result<(), CallError>,
) -> Fmi2Status {
    // SAFETY: forwarded from this function's contract.
    unsafe {
        with_instance_status::<U>(c, function, |instance| {
            body(instance).map(|()| Fmi2Status::Ok)
        })
    }
}

/// As [`with_instance`], with the status of a successful `body` chosen by it
/// (fmi2OK or fmi2Warning).
///
/// # Safety
/// As [`instance`].
unsafe fn with_instance_status<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<U>) -> Result<Fmi2Status, CallError>,
) -> Fmi2Status {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from this function's contract.
        let Some(instance) = (unsafe { instance::<U>(c) }) else {
            // no instance, so no logger to tell
            return Fmi2Status::Error;
        };
        if let Some(reason) = &instance.dead {
            instance.logger.error(&format!(
                "{function}: the instance is unusable after an earlier failure ({reason}); only fmi2FreeInstance is allowed"
            ));
            return Fmi2Status::Error;
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
            Ok(Ok(status)) => status,
            Ok(Err(refusal)) => {
                instance
                    .logger
                    .error(&prefixed(function, refusal.to_string()));
                Fmi2Status::Error
            }
            Err(payload) => {
                let reason = format!("{function} panicked: {}", panic_message(&*payload));
                instance.logger.fatal(&reason);
                instance.dead = Some(reason);
                Fmi2Status::Fatal
            }
        }
    }));
    outcome.unwrap_or(Fmi2Status::Fatal)
}
