//! What an exported unit reads from its FMU's resources folder: its
//! description as JSON, checked against the GUID the importer gives.

use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A unit description that cannot be read, or belongs to another FMU.
#[derive(Debug, Error)]
pub enum ResourceError {
    #[error("{}: cannot read the unit description: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}: the unit description does not parse: {source}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        source: serde_json::Error,
    },
    #[error(
        "fmuGUID {given} is not this unit's ({own}): the modelDescription.xml and the resources come from different FMUs"
    )]
    Guid { given: String, own: String },
}

/// Why an exported unit refused fmi2Instantiate: its resources, or `E`, the
/// unit's own refusal of the setup they hold.
#[derive(Debug, Error)]
pub enum InstantiateError<E> {
    #[error(transparent)]
    Resources(#[from] ResourceError),
    #[error("{0}")]
    Unit(E),
}

/// Reads `file` (JSON) from `resources`; the message names the file and the line.
pub fn read_description<T: DeserializeOwned>(
    resources: &Path,
    file: &str,
) -> Result<T, ResourceError> {
    let path = resources.join(file);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(source) => return Err(ResourceError::Read { path, source }),
    };
    serde_json::from_str(&text).map_err(|source| ResourceError::Parse {
        line: source.line(),
        path,
        source,
    })
}

/// Refuses an importer's fmuGUID that is not the description's.
pub fn check_guid(given: &str, own: &str) -> Result<(), ResourceError> {
    if given == own {
        Ok(())
    } else {
        Err(ResourceError::Guid {
            given: given.to_string(),
            own: own.to_string(),
        })
    }
}
