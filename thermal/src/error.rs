//! Refusals of the thermal solver. Every variant names the setup key or the
//! input it is about, and the limit it broke, so that a scene loader can point
//! at its own file and line.

use thiserror::Error;

/// A thermal setup the solver refuses. `key` names the offending entry in the
/// setup's terms (e.g. `particle[12].heat_capacity`, `material[1].conductivity`,
/// `imposed_temperature[0].particles[3]`, `solver.tolerance`).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetupError {
    #[error("{key}: {message}")]
    Invalid { key: String, message: String },
}

impl SetupError {
    pub fn invalid(key: impl Into<String>, message: impl Into<String>) -> Self {
        SetupError::Invalid {
            key: key.into(),
            message: message.into(),
        }
    }

    /// The setup key the error is about.
    pub fn key(&self) -> &str {
        match self {
            SetupError::Invalid { key, .. } => key,
        }
    }
}

/// A step (or a run-time call) the solver refuses. The state is left as it was
/// before the call.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ThermalError {
    /// Bad input handed in at run time (a graph, the heat array, a group index).
    #[error("{key}: {message}")]
    Invalid { key: String, message: String },
    /// Explicit Euler above its stability (and positivity) limit.
    #[error(
        "step: Δt = {step:e} s is above the explicit Euler limit min_i C_i / Σ_j H_ij = {limit:e} s \
         (set by particle {particle}); use a step below the limit or an implicit integrator"
    )]
    ExplicitStepAboveLimit {
        step: f64,
        limit: f64,
        particle: usize,
    },
    /// The Cholesky factorisation met a non-positive pivot.
    #[error(
        "solver.direct: C/Δt + θL is not positive definite (pivot {pivot} of {size}); \
         a heat capacity or a conductance is not physical"
    )]
    NotPositiveDefinite { pivot: usize, size: usize },
    /// The Cholesky factor would exceed the memory limit of the setup.
    #[error(
        "solver.max_factor_bytes: the Cholesky factor needs {bytes} bytes, above the limit of {limit} bytes; \
         use the iterative solver or raise the limit"
    )]
    FactorTooLarge { bytes: u64, limit: u64 },
    /// Conjugate gradient did not converge within its iteration cap.
    #[error(
        "solver.max_iterations: conjugate gradient reached a relative residual of {residual:e} after \
         {iterations} iterations, above the tolerance {tolerance:e}"
    )]
    NoConvergence {
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
    /// A failure reported by faer (allocation, index overflow).
    #[error("solver: {0}")]
    Backend(String),
}

impl ThermalError {
    pub fn invalid(key: impl Into<String>, message: impl Into<String>) -> Self {
        ThermalError::Invalid {
            key: key.into(),
            message: message.into(),
        }
    }

    /// The key (setup entry or input) the error is about.
    pub fn key(&self) -> &str {
        match self {
            ThermalError::Invalid { key, .. } => key,
            ThermalError::ExplicitStepAboveLimit { .. } => "step",
            ThermalError::NotPositiveDefinite { .. } => "solver.direct",
            ThermalError::FactorTooLarge { .. } => "solver.max_factor_bytes",
            ThermalError::NoConvergence { .. } => "solver.max_iterations",
            ThermalError::Backend(_) => "solver",
        }
    }
}

/// A saved state the solver refuses to return to (it belongs to another
/// scene, integrator or linear solver); the solver is left as it was.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum RestoreError {
    #[error("the state is of another thermal scene (not {particles} particles, or other groups)")]
    OtherScene { particles: usize },
    #[error("this integrator cannot restore a state")]
    IntegratorCannotRestore,
    #[error("the state is not a θ-method's")]
    NotThetaMethod,
    #[error("this linear solver cannot restore a state")]
    LinearSolverCannotRestore,
    /// `solver` names the solver with its article: "a direct", "an iterative", "an automatic".
    #[error("the state is not {solver} solver's")]
    OtherLinearSolver { solver: &'static str },
}
