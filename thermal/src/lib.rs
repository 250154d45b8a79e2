//! grit-thermal: the particle-level heat solver (DESIGN.md §3).
//!
//! Every particle carries a temperature; heat flows through the conductances
//! of a graph handed in each step (contacts and bonds, from the mechanical
//! solver through the coupling layer) and is released by mechanical
//! dissipation:
//!
//! C_i dT_i/dt = Σ_j H_ij (T_j − T_i) + Q_i + boundary terms.
//!
//! Data and stages are apart: [`ThermalSetup`] (plain data),
//! [`ConductanceGraph`] (pattern + conductances), the solver state inside
//! [`ThermalSolver`]; the stages are an [`Integrator`] (explicit Euler,
//! θ-scheme) and a [`LinearSolver`] (faer Cholesky, faer CG, automatic).
//! The conductance models (one trait, one file each, picked by keyword)
//! are in [`models::conductance`], their formulas in [`conductance`]. The crate depends on
//! `grit-coupling` for the unit interface only, never on `grit-mechanical`;
//! [`ThermalUnit`] is the solver behind that interface (docs/coupling.md).

pub mod description;
pub mod error;
pub mod footprint;
pub mod graph;
pub mod integrator;
pub mod linear;
pub mod material;
pub mod models;
pub mod ordering;
pub mod report;
pub mod setup;
pub mod solver;
pub mod steady;
pub mod system;
pub mod unit;

/// The conductance formulas (contacts, bonds, contact radii).
pub use models::conductance::laws as conductance;

pub use error::{RestoreError, SetupError, ThermalError};
pub use graph::ConductanceGraph;
pub use integrator::{ExplicitEuler, Integrator, ThetaMethod};
pub use linear::auto::{AutoRule, AutoSolver};
pub use linear::direct::DirectSolver;
pub use linear::iterative::{IterativeSolver, MultigridStats};
pub use linear::{
    LinearSolver, LinearTimings, SolveInfo, SolverCounters, SolverUsed, SparseSystem,
};
pub use material::{TemperatureDependence, ThermalMaterial};
pub use models::conductance::{ConductanceKind, ConductanceModel, ModelError};
pub use report::{LastStep, OscillationTally, StepReport};
pub use setup::{
    Capacity, FillOrdering, ImposedFlux, ImposedTemperature, IntegratorKind, LinearSolverKind,
    LinearSolverSettings, MAX_CHEBYSHEV_DEGREE, Preconditioner, ThermalSetup, ThermalWall,
    WarmStart,
};
pub use solver::ThermalSolver;
pub use unit::ThermalUnit;
