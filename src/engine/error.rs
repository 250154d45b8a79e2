//! Why an engine could not be built, stepped, saved or restored.

use grit_coupling::{MasterError, UnitError};

use crate::scene::SceneError;

/// Why an engine could not be built, stepped, saved or restored.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Master(#[from] MasterError),
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A coupled engine asked of a scene without `[thermal]` or `[coupling]`.
    #[error("the scene has no {section}")]
    NotCoupled { section: &'static str },
    #[error(
        "{file}: [[thermal.imposed]] group \"{group}\" has no particles (inside its lower–upper box, when it gives one)"
    )]
    EmptyImposedGroup { file: String, group: String },
    /// The thermal unit refused its description (its message).
    #[error("{file}: [thermal]: {message}")]
    ThermalUnit { file: String, message: String },
    #[error("the {unit} unit has no variable {name}")]
    NoVariable { unit: &'static str, name: String },
    #[error(
        "the {unit} unit's {name} is not at value reference {reference} (the block of {first} is not contiguous)"
    )]
    NotContiguous {
        unit: &'static str,
        name: String,
        reference: u32,
        first: String,
    },
    #[error("the state is of another coupled scene (monitored sets or imposed groups)")]
    OtherCoupledScene,
    #[error("{unit} unit")]
    Restore {
        unit: &'static str,
        #[source]
        source: UnitError,
    },
    /// The mechanical solver refused a state.
    #[error(transparent)]
    MechanicsRestore(#[from] grit_mechanical::solver::RestoreError),
    #[error("the checkpoint is of a run with another engine (mechanics only / coupled)")]
    OtherEngine,
    /// The mechanics refused a stage's changes.
    #[error("cannot enter the stage")]
    StageMechanics(#[source] grit_mechanical::SetupError),
    /// The thermal unit refused a stage's imposed values.
    #[error("cannot enter the stage")]
    StageThermal(#[source] grit_thermal::ThermalError),
}
