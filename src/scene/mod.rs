//! Scene files: TOML in, a checked [`grit_mechanical::MechanicalSetup`] out.
//!
//! [`load`] / `parse` read a scene (schema in `docs/scenes.md`), refuse
//! anything wrong with a [`SceneError`] that names the file, the line, the key
//! and the limit broken, generate the particles of the blocks, and keep a
//! [`SceneSource`] so that errors the solver finds later (a
//! [`grit_mechanical::SetupError`]) can be located in the file too
//! ([`SceneSource::locate`]).
//!
//! Module map — four stages, each using only the ones before it and the
//! shared types:
//! 1. `parse`: serde types of the file's shape with spans, and an index of
//!    where each table and key is (TOML syntax, unknown keys, wrong types);
//! 2. `resolve`: required keys, one-key limits, defaults, names → indices
//!    (a material's contact keys by its contact model's parameter table, in
//!    `grit_mechanical::models::contact`); particle blocks become plans
//!    holding their generator's spec;
//! 3. `build`: the particles, made by the generators of `crate::build`, and
//!    the solver's set-up; then `bulk`: the micro parameters a solid's
//!    `bulk` targets derive, from the made particles (`crate::bulk`'s table);
//! 4. `check`: 2D rules, the periodic box, overlaps, rules across tables.
//!
//! Build and check run in two steps: the blocks whose positions depend on no
//! other are made and checked (2D rules, the periodic box) before the
//! packings and clusters are placed around them, then the whole scene is
//! checked.
//!
//! Shared: `error` (the one error type), `source` (where things came
//! from), `types`, `thermal`, `damage`, `cutting`, `study` (the
//! settings of a loaded scene).

mod build;
mod bulk;
mod check;
mod cutting;
mod damage;
mod error;
mod memory;
mod parse;
mod resolve;
mod source;
mod study;
mod thermal;
mod types;

#[cfg(test)]
mod abrasion_tests;
#[cfg(test)]
mod bulk_tests;
#[cfg(test)]
mod cutting_tests;
#[cfg(test)]
mod dense_tests;
#[cfg(test)]
mod generator_tests;
#[cfg(test)]
mod joint_tests;
#[cfg(test)]
mod layout_refusal_tests;
#[cfg(test)]
mod parse_tests;
#[cfg(test)]
mod refusal_tests;
#[cfg(test)]
mod stop_when_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod thermal_tests;

use std::path::Path;

pub use bulk::DerivedSolid;
pub use cutting::CuttingSettings;
pub use damage::{DamageSettings, Surface};
pub use error::SceneError;
pub use memory::{Budget, MemoryPlan, breakdown};
pub use parse::choices::{Keyword, axis_keyword};
#[allow(unused_imports)]
pub use source::{ParticleOrigin, SceneSource};
pub use study::StudyResult;
#[allow(unused_imports)]
pub use thermal::{
    CommunicationStep, ContinuationSettings, CouplingSettings, GroupValue, Monitor,
    ParticleSelection, ThermalScene,
};
#[allow(unused_imports)]
pub use types::{Friction, OutputSettings, Stage, StopConditions, Units};

/// A loaded, checked scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub setup: grit_mechanical::MechanicalSetup,
    pub units: Units,
    pub stop: StopConditions,
    /// `[[stage]]` in order (empty: the run is one stage, the scene as it is).
    pub stages: Vec<Stage>,
    pub output: OutputSettings,
    pub title: String,
    pub source: SceneSource,
    /// `[thermal]`: None runs the mechanics alone.
    pub thermal: Option<ThermalScene>,
    /// `[coupling]`, present (with defaults) whenever `thermal` is.
    pub coupling: Option<CouplingSettings>,
    /// `[damage]`: the broken-joint profile to record, if asked.
    pub damage: Option<DamageSettings>,
    /// `[cutting]`: the cutting outputs (src/probes/cutting.rs), if asked.
    pub cutting: Option<CuttingSettings>,
    /// `[study]`: the results `grit study` compares (the defaults without it).
    pub study: Vec<StudyResult>,
    /// The micro parameters derived from `bulk` targets, per solid that has them.
    pub derived: Vec<DerivedSolid>,
    /// What the run needs in memory, and what it was checked against.
    pub memory: MemoryPlan,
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
    parse_within(source, file_name, Budget::Machine)
}

/// [`parse`], the scene's memory estimate checked against `budget` before
/// its particles are made and again before the solvers are.
pub fn parse_within(source: &str, file_name: &str, budget: Budget) -> Result<Scene, SceneError> {
    let parsed = parse::parse(source, file_name)?;
    let mut resolved = resolve::resolve(&parsed, file_name)?;
    memory::before_build(&parsed, &resolved, budget)?;
    let fixed = build::fixed(&resolved)?;
    check::placed(&parsed, &resolved, &fixed)?;
    let mut built = build::random(&parsed, source, &resolved, fixed)?;
    let memory = memory::after_build(&parsed, &resolved, &built.setup, budget)?;
    let (derived, conductivity) =
        bulk::apply(&parsed, &resolved.bulk, &resolved.blocks, &mut built.setup)?;
    let checked = check::built(&resolved, &built)?;
    resolve::walls::placement(&parsed, &built.setup)?;
    let build::Built {
        blocks,
        setup,
        source,
    } = built;
    drop(blocks);
    if let Some(t) = resolved.thermal.as_mut() {
        for (m, k) in t.materials.iter_mut().zip(conductivity) {
            if let Some(k) = k {
                m.conductivity = k;
            }
        }
    }
    Ok(Scene {
        setup,
        units: resolved.units,
        stop: resolved.stop,
        stages: resolved.stages,
        output: resolved.output,
        title: resolved.title,
        source,
        thermal: resolved.thermal,
        coupling: resolved.coupling,
        damage: checked.damage,
        cutting: checked.cutting,
        study: checked.study,
        derived,
        memory,
    })
}
