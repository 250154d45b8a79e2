//! The refusals and failures of `grit run`.

use std::path::{Path, PathBuf};

use crate::engine::checkpoint::CheckpointError;
use crate::engine::error::EngineError;
use crate::engine::shared::SharedError;
use crate::engine::signals::{self, CatchError};
use crate::output::trajectory::OutputError;
use crate::probes::ProbeError;
use crate::scene::SceneError;

/// Why `grit run` stopped without a finished run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Shared(#[from] SharedError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Probe(#[from] ProbeError),
    #[error(transparent)]
    Signals(#[from] CatchError),
    #[error(transparent)]
    Threads(#[from] super::threads::ThreadCountError),
    #[error("cannot start the thread pool")]
    ThreadPool(#[source] rayon::ThreadPoolBuildError),
    #[error("grit run needs a scene file (or --restart CHECKPOINT)")]
    NoScene,
    #[error("--restart and --checkpoint-every need --units inprocess (the default)")]
    SharedCheckpoint,
    #[error(
        "the checkpoint's [[stop.when]] states do not fit the scene's conditions (a scene changed since?)"
    )]
    StopState,
    #[error("{}: {what}", path.display())]
    StopSeries {
        path: PathBuf,
        what: crate::stops::UnknownSeries,
    },
    #[error("stage '{stage}': {what}")]
    StageSeries {
        stage: String,
        what: crate::stops::UnknownSeries,
    },
    #[error("--checkpoint-every must be at least 1 step")]
    ZeroCheckpointEvery,
    #[error(transparent)]
    Path(#[from] crate::paths::PathError),
    #[error(
        "{}: the scene changed since the checkpoint {} was written; a run continues only on the scene it started from",
        scene.display(),
        checkpoint.display()
    )]
    SceneChanged { scene: PathBuf, checkpoint: PathBuf },
    #[error(
        "--out {}: the checkpoint continues {}; leave --out out or give that file",
        given.display(),
        continues.display()
    )]
    OtherOutput { given: PathBuf, continues: PathBuf },
    #[error("cannot write the summary")]
    SummaryJson(#[from] serde_json::Error),
    #[error(
        "the run went non-finite at step {step} (t = {time:e}): particle {particle} has {what}; the output holds the frames before"
    )]
    NonFinite {
        step: u64,
        time: f64,
        /// 1-based id.
        particle: usize,
        /// The quantity and its value.
        what: String,
    },
    #[error("the run went non-finite at step {step}")]
    NonFiniteSomewhere { step: u64 },
    /// An advance failed (`cause`: the engine's whole message).
    #[error(
        "the run failed in the step from step {step} (t = {time:e}): {cause}; the output holds the frames before"
    )]
    StepFailed { step: u64, time: f64, cause: String },
    /// SIGINT or SIGTERM: the checkpoint was written, the output can be continued.
    #[error(
        "stopped by {} at step {step} (t = {time:e}): checkpoint written to {}; continue with `grit run --restart {}`",
        signals::name(*signal),
        checkpoint.display(),
        checkpoint.display()
    )]
    Interrupted {
        signal: i32,
        step: u64,
        time: f64,
        checkpoint: PathBuf,
    },
    /// The steps failed and the output could not be marked failed either.
    #[error("{message} ({marking})")]
    NotMarkedFailed { message: String, marking: String },
}

impl RunError {
    /// The signal of an interrupted run: grit then exits with 128 + its number.
    pub fn signal(&self) -> Option<i32> {
        match self {
            RunError::Interrupted { signal, .. } => Some(*signal),
            _ => None,
        }
    }
}

/// An I/O error about the file at `path`.
pub fn io<'a>(doing: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> RunError + 'a {
    move |e| RunError::Path(crate::paths::PathError::new(doing, path, &e))
}
