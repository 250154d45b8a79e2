//! Checkpoints of `grit run` (docs/checkpoint.md): the scene (path and
//! text), the output file and its frame count, the engine's dynamic state
//! and the run loop's, in grit's state format (`grit_coupling::state`:
//! postcard behind a format tag and the grit version). Written to a
//! temporary file beside the checkpoint, synced, then renamed over it: a
//! checkpoint file is always whole.

use std::io::Write;
use std::path::{Path, PathBuf};

use grit_mechanical::solver::MechanicalState;

use super::core::Engine;
use super::coupled::CoupledState;
use super::error::EngineError;

/// A checkpoint that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The state format refused to encode.
    #[error(transparent)]
    Encode(grit_coupling::state::StateError),
    #[error("{}: cannot write the checkpoint", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: cannot read the checkpoint", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The state format refused the file (its message).
    #[error("{}: not a checkpoint grit can continue: {reason}", path.display())]
    NotACheckpoint { path: PathBuf, reason: String },
}

/// The engine's state: the bare mechanics, or the coupled units.
#[derive(serde::Serialize, serde::Deserialize)]
pub enum EngineState {
    Mechanics(Box<MechanicalState>),
    Coupled(Box<CoupledState>),
}

/// What the run loop (`engine::run`) keeps besides the engine.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoopState {
    /// Step of the last frame written.
    pub last_written: u64,
    /// Each probe's state, by name (`probes::Probes::save`).
    pub probes: Vec<(String, Vec<u8>)>,
    /// Each `[[stop.when]]` condition's state (`stops::Watch::save`).
    pub stops: Vec<Vec<u8>>,
    /// The stage the run is in and those that ended (`[[stage]]`).
    pub stages: Option<super::run::StageProgress>,
}

/// One checkpoint of a run.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// The scene file as the run was given it and as an absolute path (used
    /// when the path as given does not lead to it from where the restart
    /// runs), and its whole text.
    pub scene_path: PathBuf,
    pub scene_absolute: PathBuf,
    pub scene_text: String,
    /// The trajectory file (as given, absolute) and the frames it held when
    /// the checkpoint was written.
    pub output: PathBuf,
    pub output_absolute: PathBuf,
    pub frames: usize,
    /// `--checkpoint-every` of the run (mechanical steps), kept for the restart.
    pub every: Option<u64>,
    /// `--checkpoint` of the run, kept for the restart.
    pub path: Option<PathBuf>,
    pub engine: EngineState,
    pub run: LoopState,
}

impl Engine {
    /// The dynamic state, for a checkpoint.
    pub fn state(&self) -> Result<EngineState, EngineError> {
        Ok(match self {
            Engine::Mechanics(m) => EngineState::Mechanics(Box::new(m.state())),
            Engine::Coupled(c) => EngineState::Coupled(Box::new(c.state()?)),
        })
    }

    /// Returns to a checkpoint's state (the engine is built from the same scene).
    pub fn restore(&mut self, state: EngineState) -> Result<(), EngineError> {
        match (self, state) {
            (Engine::Mechanics(m), EngineState::Mechanics(s)) => {
                m.restore(*s).map_err(EngineError::MechanicsRestore)
            }
            (Engine::Coupled(c), EngineState::Coupled(s)) => c.restore(*s),
            _ => Err(EngineError::OtherEngine),
        }
    }
}

/// `<output without extension>.checkpoint`, next to the output.
pub fn default_path(output: &Path) -> PathBuf {
    output.with_extension("checkpoint")
}

/// `given` when it names an existing file from the current folder, else `absolute`.
pub fn resolve(given: &Path, absolute: &Path) -> PathBuf {
    if given.exists() {
        given.to_path_buf()
    } else {
        absolute.to_path_buf()
    }
}

/// `path` made absolute against the current folder (unchanged if that fails).
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// `path` with `{step}` in its file name replaced by `step` (a series of
/// checkpoints), else `path`.
pub fn numbered(path: &Path, step: u64) -> PathBuf {
    let text = path.to_string_lossy();
    if text.contains("{step}") {
        PathBuf::from(text.replace("{step}", &step.to_string()))
    } else {
        path.to_path_buf()
    }
}

/// Writes `c` to `path` atomically (temporary file, sync, rename); returns
/// the bytes written.
pub fn write(path: &Path, c: &Checkpoint) -> Result<usize, CheckpointError> {
    let bytes = grit_coupling::state::encode(c).map_err(CheckpointError::Encode)?;
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    let partial = PathBuf::from(name);
    let fail = |source: std::io::Error| {
        let _ = std::fs::remove_file(&partial);
        CheckpointError::Write {
            path: path.to_path_buf(),
            source,
        }
    };
    let mut f = std::fs::File::create(&partial).map_err(fail)?;
    f.write_all(&bytes).map_err(fail)?;
    f.sync_all().map_err(fail)?;
    drop(f);
    std::fs::rename(&partial, path).map_err(fail)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && let Ok(d) = std::fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(bytes.len())
}

/// Reads a checkpoint, with a message naming the file on any refusal.
pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    grit_coupling::state::decode(&bytes).map_err(|reason| CheckpointError::NotACheckpoint {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    })
}
