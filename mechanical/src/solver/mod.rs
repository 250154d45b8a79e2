//! The mechanical pipeline: per step, half kick → drift → (rebuild the
//! neighbour list if needed) → contact and bond forces → gather → half kick.
//!
//! Between steps, [`MechanicalSolver::set_temperatures`] lets temperatures act
//! on a scene with thermal coupling, and [`MechanicalSolver::conduction_pairs`]
//! hands out the conduction geometry (docs/coupling.md).
//!
//! Files, by responsibility: `pipeline.rs` (the solver, its step and what it
//! reports), `build.rs` (set-up from a [`crate::MechanicalSetup`]: particles,
//! critical step, joints), `state.rs` (save and restore), `conduction.rs` (the
//! conduction pair list), `temperatures.rs` (what temperatures do), `relax.rs` (dynamic
//! relaxation for quasi-static tests), `parts.rs`
//! (the solver's own bookkeeping types).

mod build;
mod conduction;
mod derived;
mod parts;
mod pipeline;
mod relax;
mod stages;
mod state;
mod temperatures;
#[cfg(test)]
mod tests;
mod turning;
mod walls;

pub use conduction::ConductionPairs;
pub use parts::ContactRecord;
pub(crate) use parts::PAIR_KEY_BYTES;
pub use pipeline::MechanicalSolver;
pub use state::{MechanicalState, RestoreError};
pub use walls::Wall;
