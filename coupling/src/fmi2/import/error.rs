//! Why an unpacked FMU cannot be loaded or instantiated.

use super::model::ReadError;
use std::path::PathBuf;
use thiserror::Error;

/// An unpacked FMU that cannot be loaded or instantiated.
#[derive(Debug, Error)]
pub enum LoadError {
    #[error("{}: {source}", path.display())]
    ReadDescription {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Description { path: PathBuf, source: ReadError },
    #[error("{}: cannot load: {source}", path.display())]
    Library {
        path: PathBuf,
        source: libloading::Error,
    },
    #[error("{}: the FMI 2.0 function {function} is missing", path.display())]
    MissingFunction {
        path: PathBuf,
        function: &'static str,
    },
    #[error("{}: {function}: {source}", path.display())]
    Symbol {
        path: PathBuf,
        function: &'static str,
        source: libloading::Error,
    },
    /// `what` names the string: "the instance name", "the GUID", "the resource path".
    #[error("{what} has a NUL byte")]
    Nul { what: &'static str },
    #[error("{}/resources: {source}", fmu_dir.display())]
    Resources {
        fmu_dir: PathBuf,
        source: std::io::Error,
    },
    /// `messages`: what the library logged, joined by "; ".
    #[error("{}: fmi2Instantiate failed: {messages}", path.display())]
    Instantiate { path: PathBuf, messages: String },
}
