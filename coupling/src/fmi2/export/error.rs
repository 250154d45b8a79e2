//! Why an entry point refused a call: the text logged with fmi2Error
//! (prefixed with the function's name), and the refusal of a resource URI.

use crate::state::StateError;
use crate::unit::UnitError;
use std::ffi::c_int;
use thiserror::Error;

/// fmuResourceLocation that is not a local `file:` URI with an absolute path.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum UriError {
    #[error("'{0}' is not a file:// URI")]
    NotFile(String),
    #[error("'{uri}' names the host '{host}': only local files are supported")]
    RemoteHost { uri: String, host: String },
    #[error("'{0}' has no absolute path")]
    NotAbsolute(String),
    #[error("'{uri}' has a bad percent-escape at byte {at}")]
    BadEscape { uri: String, at: usize },
    #[error("'{0}' contains an encoded NUL byte")]
    Nul(String),
    /// Not on Unix, where a path is any bytes.
    #[error("'{0}' is not UTF-8 once decoded")]
    NotUtf8(String),
}

/// A call refused by an entry point (fmi2Error, logged).
#[derive(Debug, Error)]
pub(super) enum CallError {
    #[error("the array {name} is NULL but has {n} elements")]
    NullArray { name: String, n: usize },
    #[error("the array {name} is not aligned")]
    MisalignedArray { name: String },
    #[error("the array {name} has an impossible length {n}")]
    ArrayLength { name: String, n: usize },
    #[error("{name} is NULL")]
    NullString { name: String },
    #[error("{0} is not UTF-8")]
    NotUtf8(&'static str),
    #[error("unknown log category '{name}' (this unit has {known})")]
    UnknownCategory { name: String, known: String },
    #[error("fmuType fmi2ModelExchange is not supported: this is a co-simulation unit")]
    ModelExchange,
    #[error("unknown fmuType {0}")]
    UnknownFmuType(c_int),
    #[error("fmuResourceLocation {0}")]
    ResourceLocation(#[from] UriError),
    #[error("cannot start a pool of {threads} threads: {source}")]
    Pool {
        threads: usize,
        source: rayon::ThreadPoolBuildError,
    },
    /// The unit's own refusal to be built ([`super::ExportedUnit::instantiate`]), as its text.
    #[error("{0}")]
    Refused(String),
    #[error("building {unit} panicked: {message}")]
    BuildPanicked { unit: &'static str, message: String },
    /// A refusal of the unit ([`crate::Unit`]).
    #[error("{0}")]
    Unit(#[from] UnitError),
    #[error("unknown value reference {reference} (this unit has no {kind} variables)")]
    NoVariables { reference: u32, kind: String },
    /// A function (or a status kind of one) the unit does not support.
    #[error("{0} is not supported by this unit")]
    Unsupported(String),
    #[error("fmi2LastSuccessfulTime is not known before fmi2SetupExperiment")]
    TimeUnknown,
    #[error("{name} is NULL (or not an FMU state of this unit)")]
    NullState { name: &'static str },
    #[error("{name} is not an FMU state of this unit")]
    ForeignState { name: &'static str },
    #[error("FMUstate is NULL")]
    NullSlot,
    #[error("size = {size}, but the state takes {len} bytes (fmi2SerializedFMUstateSize)")]
    StateSize { size: usize, len: usize },
    #[error("{0}")]
    State(#[from] StateError),
}
