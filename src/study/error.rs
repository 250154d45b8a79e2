//! Why a study stops.

use std::path::PathBuf;

use super::knob::KnobError;
use super::measure::MeasureError;
use crate::engine::EngineError;
use crate::engine::run::RunError;
use crate::plot::PlotError;
use crate::scene::SceneError;

/// Why a study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("give at least one --vary KNOB=V1,V2,...")]
    NoKnob,
    #[error(transparent)]
    Threads(#[from] crate::engine::run::ThreadCountError),
    #[error("--repeat must be at least 1")]
    ZeroRepeat,
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Knob(#[from] KnobError),
    #[error(transparent)]
    Measure(#[from] MeasureError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{}: cannot read the scene file", path.display())]
    ReadScene {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}", path.display())]
    Toml {
        path: PathBuf,
        #[source]
        source: toml_edit::TomlError,
    },
    #[error("--vary {arg}: {path} is already varied by --vary {other}")]
    VariedTwice {
        arg: String,
        path: String,
        other: String,
    },
    #[error(transparent)]
    Folder(#[from] crate::paths::PathError),
    #[error("{}: cannot write the scene", path.display())]
    WriteScene {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A setting the loader or the solver refuses, naming the `--vary`
    /// argument(s) responsible (`who`).
    #[error("{who}")]
    Refused {
        who: String,
        #[source]
        source: Box<EngineError>,
    },
    #[error("the reference run (setting {label}: {setting}) failed")]
    ReferenceFailed {
        label: String,
        setting: String,
        #[source]
        source: Box<StudyError>,
    },
    #[error(
        "run {run} of setting {label} gave another summary than run 1; grit runs are deterministic, so this is a bug to report"
    )]
    NotDeterministic { run: usize, label: String },
    /// A file of the study's outputs.
    #[error("{}", path.display())]
    Output {
        path: PathBuf,
        #[source]
        source: PlotError,
    },
}
