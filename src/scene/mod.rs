//! Scene files: TOML in, a checked [`grit_mechanical::MechanicalSetup`] out.
//!
//! [`load`] / [`parse`] read a scene (schema in `docs/scenes.md`), refuse
//! anything wrong with a [`SceneError`] that names the file, the line, the key
//! and the limit broken, generate the particles of `[[lattice]]` and
//! `[[packing]]` blocks, and keep a [`SceneSource`] so that errors the solver
//! finds later (a [`grit_mechanical::SetupError`]) can be located in the file
//! too ([`SceneSource::locate`]).

mod clusters;
mod cutting;
mod damage;
mod dense;
mod error;
mod generate;
mod laminate;
mod locate;
mod reader;
mod schema;
mod study;
mod thermal;
mod validate;

#[cfg(test)]
mod abrasion_tests;
#[cfg(test)]
mod cutting_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod thermal_tests;

use std::path::{Path, PathBuf};

pub use cutting::CuttingSettings;
pub use damage::{DamageSettings, Surface};
pub use error::SceneError;
#[allow(unused_imports)]
pub use locate::{ParticleOrigin, SceneSource};
pub use study::StudyResult;
#[allow(unused_imports)]
pub use thermal::{
    CommunicationStep, CouplingSettings, GroupValue, Monitor, ParticleSelection, ThermalScene,
};

/// Labels of the scene's consistent unit set. Nothing is converted: the
/// numbers of the file are used as they are, and these labels go to the output.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    pub length: String,
    pub mass: String,
    pub time: String,
    /// Given, or derived: `{mass}*{length}/{time}^2`.
    pub force: String,
    /// Given, or derived: `{mass}*{length}^2/{time}^2`.
    pub energy: String,
    /// Given, or derived: `{length}/{time}`.
    pub velocity: String,
}

impl Default for Units {
    fn default() -> Self {
        Units::derived("m", "kg", "s")
    }
}

impl Units {
    /// The labels derived from a length, a mass and a time label.
    pub fn derived(length: &str, mass: &str, time: &str) -> Self {
        Units {
            length: length.to_string(),
            mass: mass.to_string(),
            time: time.to_string(),
            force: format!("{mass}*{length}/{time}^2"),
            energy: format!("{mass}*{length}^2/{time}^2"),
            velocity: format!("{length}/{time}"),
        }
    }
}

/// When a run stops: at the first condition met. At least one is set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StopConditions {
    /// Simulated time.
    pub end_time: Option<f64>,
    /// Number of steps.
    pub steps: Option<u64>,
    /// Number of broken bonds, all solids together.
    pub broken_bonds: Option<u64>,
    /// (solid index in `MechanicalSetup::solids`, count): stop once that many of
    /// the solid's particles have lost all their bonds.
    pub detached: Option<(usize, u64)>,
}

/// What the run writes.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Steps between frames; frame 0 and the final state are always written.
    pub every: u64,
    /// Default output file, resolved against the scene file's folder.
    pub file: Option<PathBuf>,
    /// The friction coefficient to record, if asked.
    pub friction: Option<Friction>,
}

/// μ = |F_sliding| / |F_normal| of the contact and joint force on a group.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    pub group: usize,
    pub normal_axis: usize,
    pub sliding_axis: usize,
}

/// A loaded, checked scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub setup: grit_mechanical::MechanicalSetup,
    pub units: Units,
    pub stop: StopConditions,
    pub output: OutputSettings,
    pub title: String,
    pub source: SceneSource,
    /// `[thermal]`: None runs the mechanics alone.
    pub thermal: Option<ThermalScene>,
    /// `[coupling]`, present (with defaults) whenever `thermal` is.
    pub coupling: Option<CouplingSettings>,
    /// `[damage]`: the broken-joint profile to record, if asked.
    pub damage: Option<DamageSettings>,
    /// `[cutting]`: the cutting outputs (src/cutting.rs), if asked.
    pub cutting: Option<CuttingSettings>,
    /// `[study]`: the results `grit study` compares (the defaults without it).
    pub study: Vec<StudyResult>,
}

/// Reads and checks the scene file at `path`; messages name the file as `path`
/// is written.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        SceneError::new(&file, 0, "", "", format!("cannot read the scene file: {e}"))
    })?;
    parse(&text, &file)
}

/// Parses and checks a scene given as text; `file_name` is used in messages,
/// for the default title and to resolve `output.file`.
pub fn parse(source: &str, file_name: &str) -> Result<Scene, SceneError> {
    validate::build(source, file_name)
}
