//! The errors of the trajectory writer.

use std::path::PathBuf;

/// Errors of the trajectory writer; every message starts with the file path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The header cannot describe a valid file (nothing was created).
    #[error("{}: invalid trajectory header: {reason}", path.display())]
    InvalidHeader { path: PathBuf, reason: String },
    /// A frame array has the wrong length (nothing of this frame was written).
    #[error(
        "{}: frame {frame}: `{field}` has {actual} values, expected {expected}",
        path.display()
    )]
    FrameLength {
        path: PathBuf,
        frame: usize,
        field: String,
        expected: usize,
        actual: usize,
    },
    /// A frame value that cannot be written (e.g. a non-finite time).
    #[error("{}: frame {frame}: {reason}", path.display())]
    InvalidFrame {
        path: PathBuf,
        frame: usize,
        reason: String,
    },
    /// A file to continue does not fit the run.
    #[error("{}: cannot continue the run in this file: {action}", path.display())]
    Reopen { path: PathBuf, action: String },
    /// The netCDF library failed while doing `action`.
    #[error("{}: {action}", path.display())]
    Netcdf {
        path: PathBuf,
        action: String,
        #[source]
        source: netcdf::Error,
    },
}
