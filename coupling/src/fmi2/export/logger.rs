//! The importer's logger (fmi2CallbackLogger) and the instance's logging
//! settings: every message formatted in Rust and passed with each `%`
//! doubled and no format arguments.

use crate::fmi2::types::{Fmi2CallbackFunctions, Fmi2Status};
use std::ffi::{CStr, CString};

const LOG_WARNING: &CStr = c"logStatusWarning";
const LOG_ERROR: &CStr = c"logStatusError";
const LOG_FATAL: &CStr = c"logStatusFatal";
pub(super) const LOG_ALL: &CStr = c"logAll";

/// The importer's logger and the instance's logging settings.
#[derive(Clone)]
pub(super) struct Logger {
    /// instanceName, passed back with every message.
    name: CString,
    callbacks: Option<Fmi2CallbackFunctions>,
    /// fmi2SetDebugLogging's loggingOn (errors are logged anyway).
    pub(super) on: bool,
    /// The categories fmi2SetDebugLogging enabled; `None`: all of them.
    pub(super) categories: Option<Vec<String>>,
}

// SAFETY: the only part of Logger that is not Send is the componentEnvironment
// pointer inside the callbacks, which grit never dereferences: it only hands it
// back to the importer's logger, and FMI 2.0 makes the importer responsible for
// its callbacks, with calls on one instance never concurrent.
unsafe impl Send for Logger {}

impl Logger {
    pub(super) fn new(name: CString, callbacks: Option<Fmi2CallbackFunctions>, on: bool) -> Self {
        Logger {
            name,
            callbacks,
            on,
            categories: None,
        }
    }

    fn emit(&self, status: Fmi2Status, category: &CStr, message: &str) {
        let Some(callbacks) = &self.callbacks else {
            return;
        };
        let Some(logger) = callbacks.logger else {
            return;
        };
        let text = CString::new(escape_percent(message)).unwrap_or_default();
        // SAFETY: `logger` is the importer's fmi2CallbackLogger (callable for the
        // life of the instance, contract of fmi2Instantiate); the three strings
        // are NUL-terminated and outlive the call; the message has no conversion
        // specification (every `%` doubled), so the logger reads no variadic
        // argument and passing none is correct.
        unsafe {
            logger(
                callbacks.component_environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                text.as_ptr(),
            )
        }
    }

    /// A warning of the unit ([`Unit::take_warnings`]): always logged, as it is.
    pub(super) fn warning(&self, message: &str) {
        self.emit(Fmi2Status::Warning, LOG_WARNING, message);
    }

    /// An error: always logged.
    pub(super) fn error(&self, message: &str) {
        self.emit(Fmi2Status::Error, LOG_ERROR, message);
    }

    /// A fatal error: always logged.
    pub(super) fn fatal(&self, message: &str) {
        self.emit(Fmi2Status::Fatal, LOG_FATAL, message);
    }

    /// A debug trace line, formatted only when logging is on for `logAll`.
    pub(super) fn trace(&self, message: impl FnOnce() -> String) {
        let enabled = self.on
            && self
                .categories
                .as_ref()
                .is_none_or(|c| c.iter().any(|c| c.as_bytes() == LOG_ALL.to_bytes()));
        if enabled {
            self.emit(Fmi2Status::Ok, LOG_ALL, &message());
        }
    }
}

/// `message` with every `%` doubled (it is a printf format without arguments)
/// and NUL bytes removed.
pub fn escape_percent(message: &str) -> String {
    let mut out = String::with_capacity(message.len() + 8);
    for c in message.chars() {
        match c {
            '%' => out.push_str("%%"),
            '\0' => {}
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_signs_are_doubled() {
        assert_eq!(escape_percent("100% of %d\0"), "100%% of %%d");
    }
}
