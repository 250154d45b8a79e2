//! The mechanical unit as plain, serialisable data: what `grit fmu` writes
//! into an FMU's resources (`mechanical.json`) and what the exported unit
//! reads back at instantiation. The scene's generation (lattices, packings,
//! names) is done by grit before; the description holds every particle.

use crate::error::SetupError;
use crate::setup::MechanicalSetup;
use crate::solver::MechanicalSolver;
use crate::unit::MechanicalUnit;
use grit_coupling::fmi2::resources::{InstantiateError, ResourceError};
use serde::{Deserialize, Serialize};

/// Everything [`MechanicalUnit`] is built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MechanicalDescription {
    /// The FMU's GUID; an importer giving another one is refused.
    pub guid: String,
    pub setup: MechanicalSetup,
    /// P of the pair list.
    pub pair_capacity: usize,
    /// Unit labels of lengths and energies.
    pub length: String,
    pub energy: String,
    /// Threads of the instance's own pool.
    pub threads: usize,
}

impl MechanicalDescription {
    /// File name inside the FMU's resources folder.
    pub const FILE: &'static str = "mechanical.json";

    /// The unit, in its instantiated state.
    pub fn unit(&self) -> Result<MechanicalUnit, SetupError> {
        let solver = MechanicalSolver::new(&self.setup)?;
        Ok(MechanicalUnit::with_pair_capacity(
            solver,
            &self.length,
            &self.energy,
            self.pair_capacity,
        ))
    }

    /// Reads `FILE` from a resources folder; the message names the file.
    pub fn read(resources: &std::path::Path) -> Result<Self, ResourceError> {
        grit_coupling::fmi2::resources::read_description(resources, Self::FILE)
    }
}

/// The exported unit (`mechanical/fmu`) reads its description from the FMU's
/// resources and refuses an importer's GUID that is not the description's.
impl grit_coupling::fmi2::export::ExportedUnit for MechanicalUnit {
    type Error = InstantiateError<SetupError>;

    fn instantiate(resources: &std::path::Path, guid: &str) -> Result<Self, Self::Error> {
        let d = MechanicalDescription::read(resources)?;
        grit_coupling::fmi2::resources::check_guid(guid, &d.guid)?;
        let unit = d.unit().map_err(InstantiateError::Unit)?;
        Ok(unit.with_threads(d.threads))
    }

    fn threads(&self) -> usize {
        self.threads()
    }
}
