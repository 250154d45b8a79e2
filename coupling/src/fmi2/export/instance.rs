//! The trait of an exported unit, one FMU instance (what an fmi2Component
//! points to), and the `catch_unwind` wrapper every entry point runs under.

use super::error::CallError;
use super::logger::Logger;
use crate::fmi2::types::{Fmi2Component, Fmi2Status};
use crate::unit::{Unit, UnitError};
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
pub(super) const MAGIC: u64 = u64::from_be_bytes(*b"gritfmi2");

/// first, where each entry point reads it before trusting the rest.
#[repr(C)]
pub struct Instance<U> {
    pub(super) magic: u64,
    pub(super) logger: Logger,
    pub(super) guid: String,
    pub(super) resources: PathBuf,
    /// Why the instance is unusable (a panic), if it is.
    pub(super) dead: Option<String>,
    /// The unit's time: the start time after fmi2SetupExperiment, the end of
    /// the last successful communication step after fmi2DoStep.
    pub(super) time: Option<f64>,
    pub(super) pool: rayon::ThreadPool,
    pub(super) unit: U,
}

/// An instance is Send when its unit is (checked at compile time).
#[allow(dead_code)]
fn instance_is_send<U: ExportedUnit>() {
    fn send<T: Send>() {}
    send::<Instance<U>>();
}

impl<U: ExportedUnit> Instance<U> {
    /// Runs `f` on the unit inside the instance's pool.
    pub(super) fn run<T: Send>(
        &mut self,
        f: impl FnOnce(&mut U) -> Result<T, UnitError> + Send,
    ) -> Result<T, CallError> {
        let unit = &mut self.unit;
        self.pool.install(|| f(unit)).map_err(CallError::Unit)
    }
}

/// The text of a panic payload.
pub(super) fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// `message` prefixed with the function name, unless it starts with it.
pub(super) fn prefixed(function: &str, message: String) -> String {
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
pub(super) unsafe fn instance<'a, U>(c: Fmi2Component) -> Option<&'a mut Instance<U>> {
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
pub(super) unsafe fn with_instance<U: ExportedUnit>(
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
pub(super) unsafe fn with_instance_status<U: ExportedUnit>(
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
