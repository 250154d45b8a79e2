//! A stage of a run (`[[stage]]`, docs/scenes.md): what it changes of the
//! mechanics while it lasts: the driver of a rigid group or a wall (and
//! the imposed angular velocity of a turning group, the spin of a wall),
//! loads besides the scene's own, the background damping. The times of its ramps count from
//! the stage's start. Everything else (particles, laws, joints, Δt) is the
//! scene's for the whole run.

use crate::ramp::Ramp;
use crate::setup::{LoadSpec, Motion};

/// The mechanical part of one stage.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct StageSpec {
    pub name: String,
    /// Rigid groups whose motion the stage sets.
    pub drivers: Vec<StageDriver>,
    /// Walls whose motion the stage sets (`StageDriver::group`: the wall's index).
    #[serde(default)]
    pub walls: Vec<StageDriver>,
    /// Loads acting during the stage, besides the scene's `loads`.
    pub loads: Vec<LoadSpec>,
    /// The background damping rate during the stage; None: the scene's.
    pub background_damping: Option<f64>,
}

/// A rigid group's motion during a stage (it stays rigid: a free group
/// cannot become rigid, the pairs inside a rigid group are not computed).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageDriver {
    pub group: usize,
    pub motion: Motion,
    /// f(t − t_stage) multiplying the imposed value.
    pub ramp: Ramp,
    /// A group turning at an imposed angular velocity: ω during the stage
    /// (times the ramp); None: the scene's.
    #[serde(default)]
    pub angular_velocity: Option<crate::Vec3>,
    /// A wall: its spin during the stage (rad/time); None: the scene's.
    #[serde(default)]
    pub spin: Option<f64>,
}
