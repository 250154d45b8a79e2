//! grit-mechanical: the discrete element solver of Iordanoff et al. (NUMIFORM 2010).
//!
//! Data and pipelines are kept apart: [`particles::ParticleSet`], the contact pair
//! lists of [`neighbour::NeighbourList`] and the [`bond::BondSet`] are plain
//! structure-of-arrays data; the stages that transform them per step are
//! the neighbour search (broad phase), the contact and bond force loops (narrow
//! phase, [`forces`]) and velocity Verlet integration ([`integrator`]), composed
//! by [`solver::MechanicalSolver`].
//!
//! Every physical model is a type implementing one trait, in [`models`]: a
//! contact law ([`models::contact::ContactModel`]: `"linear"`, paper eq. 1–4;
//! `"hertz_mindlin"`), a bond law with its rupture criterion
//! ([`models::bond::BondLaw`]: `"linear"`, eq. 5–6), each registered by keyword
//! in one table; a driver of a rigid group ([`group::Driver`]).
//!
//! Module direction (no circles): `error`, `domain` ← `models` ← `setup` ←
//! `joint_laws`, `validate`, `critical`, the data (`particles`, `neighbour`,
//! `bond`) ← `forces`, `integrator` ← `solver` ← `unit`, `description`.

pub mod bond;
pub mod cells;
pub mod critical;
pub mod decomposition;
pub mod description;
pub mod distributed;
pub mod domain;
pub mod energy;
pub mod error;
pub mod footprint;
pub mod forces;
pub mod group;
pub mod integrator;
pub mod joint_laws;
pub mod models;
pub mod neighbour;
pub mod orientation;
pub mod parallel;
pub mod particles;
pub mod ramp;
pub mod setup;
pub mod softening;
pub mod solver;
pub mod stage;
pub mod unit;
pub mod validate;
pub mod wall;

/// Three-component vector of the particle state (2D scenes keep y = 0).
pub type Vec3 = nalgebra::Vector3<f64>;

pub use error::{RestoreError, SetupError, TimeStepError};
pub use setup::MechanicalSetup;
pub use solver::MechanicalSolver;
pub use unit::MechanicalUnit;
