use thiserror::Error;

/// A scene the mechanical solver refuses. `key` names the offending entry in the
/// setup's terms (e.g. `material[1].stiffness`, `particle[12].radius`, `time.step`)
/// so that a scene loader can point at its own file and line.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetupError {
    #[error("{key}: {message}")]
    Invalid { key: String, message: String },
    #[error(
        "time.step: Δt = {step:e} is above the critical step Δt_c = {critical:e} ({reason}); use a step_fraction below 1"
    )]
    StepAboveCritical {
        step: f64,
        critical: f64,
        reason: String,
    },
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
            SetupError::StepAboveCritical { .. } => "time.step",
        }
    }
}

/// A saved state that does not fit the solver it is restored into
/// ([`crate::MechanicalSolver::restore`]); the solver is left unchanged.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum RestoreError {
    #[error("the state is of another scene: its particle arrays are not all {0} long")]
    ParticleCount(usize),
    #[error("the state's particle ids are not 0..N once each")]
    ParticleIds,
    #[error("the state is of another scene (orientations, groups or materials)")]
    Particles,
    #[error("the state's neighbour list does not fit this scene")]
    Neighbours,
    #[error("the state's solid joints do not fit this scene")]
    Joints,
    #[error("the state's groups do not fit this scene")]
    Groups,
    #[error("the state's thermal coupling does not fit this scene")]
    Thermal,
    #[error("the state's loads do not fit this scene")]
    Loads,
    #[error("the state's walls do not fit this scene")]
    Walls,
}

/// A step size [`crate::MechanicalSolver::set_time_step`] refuses; the
/// solver keeps its step.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TimeStepError {
    #[error("the time step Δt = {0:e} must be finite and > 0")]
    NotPositive(f64),
    #[error("the time step Δt = {step:e} is above the critical step Δt_c = {critical:e}")]
    AboveCritical { step: f64, critical: f64 },
}
