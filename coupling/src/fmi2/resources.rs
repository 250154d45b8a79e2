//! What an exported unit reads from its FMU's resources folder: its
//! description as JSON, checked against the GUID the importer gives.

use serde::de::DeserializeOwned;
use std::path::Path;

/// Reads `file` (JSON) from `resources`; the message names the file and the line.
pub fn read_description<T: DeserializeOwned>(resources: &Path, file: &str) -> Result<T, String> {
    let path = resources.join(file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("{}: cannot read the unit description: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}:{}: the unit description does not parse: {e}",
            path.display(),
            e.line()
        )
    })
}

/// Refuses an importer's fmuGUID that is not the description's.
pub fn check_guid(given: &str, own: &str) -> Result<(), String> {
    if given == own {
        Ok(())
    } else {
        Err(format!(
            "fmuGUID {given} is not this unit's ({own}): the modelDescription.xml and the resources come from different FMUs"
        ))
    }
}
