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
