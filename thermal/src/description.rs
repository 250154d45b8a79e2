//! The thermal unit as plain, serialisable data: what `grit fmu` writes into
//! an FMU's resources (`thermal.json`) and what the exported unit reads back
//! at instantiation.

use crate::error::SetupError;
use crate::setup::ThermalSetup;
use crate::unit::ThermalUnit;
use grit_coupling::fmi2::resources::{InstantiateError, ResourceError};
use serde::{Deserialize, Serialize};

/// Everything [`ThermalUnit`] is built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThermalDescription {
    /// The FMU's GUID; an importer giving another one is refused.
    pub guid: String,
    pub setup: ThermalSetup,
    /// P of the pair list.
    pub pair_capacity: usize,
    /// Named particle sets (0-based indices) whose heat intake is reported.
    pub monitored: Vec<(String, Vec<usize>)>,
    /// Unit labels of lengths and energies.
    pub length: String,
    pub energy: String,
    /// Threads of the instance's own pool.
    pub threads: usize,
}

impl ThermalDescription {
    /// File name inside the FMU's resources folder.
    pub const FILE: &'static str = "thermal.json";

    /// The unit, in its instantiated state.
    pub fn unit(&self) -> Result<ThermalUnit, SetupError> {
        ThermalUnit::new(
            self.setup.clone(),
            self.pair_capacity,
            self.monitored.clone(),
            &self.length,
            &self.energy,
        )
    }

    /// Reads `FILE` from a resources folder; the message names the file.
    pub fn read(resources: &std::path::Path) -> Result<Self, ResourceError> {
        grit_coupling::fmi2::resources::read_description(resources, Self::FILE)
    }
}

/// The exported unit (`thermal/fmu`) reads its description from the FMU's
/// resources and refuses an importer's GUID that is not the description's.
impl grit_coupling::fmi2::export::ExportedUnit for ThermalUnit {
    type Error = InstantiateError<SetupError>;

    fn instantiate(resources: &std::path::Path, guid: &str) -> Result<Self, Self::Error> {
        let d = ThermalDescription::read(resources)?;
        grit_coupling::fmi2::resources::check_guid(guid, &d.guid)?;
        let unit = d.unit().map_err(InstantiateError::Unit)?;
        Ok(unit.with_threads(d.threads))
    }

    fn threads(&self) -> usize {
        self.threads()
    }
}
