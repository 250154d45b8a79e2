//! The files of a run besides the trajectory: where it and the checkpoints
//! go, and the summary file.

use std::fs::File;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::error::{RunError, io};
use crate::engine::checkpoint::{self, Checkpoint};
use crate::engine::options::RunOptions;
use crate::scene::Scene;

/// The trajectory file: `--out`, else the scene's `output.file`, else
/// `<scene stem>.nc` in the current folder.
pub fn output_path(scene: &Scene, scene_path: &Path, options: &RunOptions) -> PathBuf {
    options
        .out
        .clone()
        .or_else(|| scene.output.file.clone())
        .unwrap_or_else(|| {
            PathBuf::from(format!(
                "{}.nc",
                scene_path
                    .file_stem()
                    .map_or("grit".into(), |s| s.to_string_lossy())
            ))
        })
}

/// Where the run writes: the trajectory and its checkpoints.
pub struct Files {
    pub out: PathBuf,
    pub out_absolute: PathBuf,
    pub scene_absolute: PathBuf,
    /// Mechanical steps between checkpoints.
    pub checkpoint_every: Option<u64>,
    /// `--checkpoint` as given (kept for a restart), and the file it names.
    pub checkpoint_option: Option<PathBuf>,
    pub checkpoint_path: PathBuf,
}

impl Files {
    /// The output is the checkpoint's when restarting (refusing another
    /// `--out`), and the checkpoint settings carry over.
    pub fn new(
        scene: &Scene,
        scene_path: &Path,
        options: &RunOptions,
        restart: Option<&Checkpoint>,
    ) -> Result<Files, RunError> {
        let out = match restart {
            Some(c) => {
                if let Some(o) = options
                    .out
                    .as_ref()
                    .filter(|o| checkpoint::absolute(o) != c.output_absolute && **o != c.output)
                {
                    return Err(RunError::OtherOutput {
                        given: o.clone(),
                        continues: c.output.clone(),
                    });
                }
                checkpoint::resolve(&c.output, &c.output_absolute)
            }
            None => output_path(scene, scene_path, options),
        };
        let checkpoint_every = options.checkpoint_every.or(restart.and_then(|c| c.every));
        let checkpoint_option = options
            .checkpoint
            .clone()
            .or(restart.and_then(|c| c.path.clone()));
        let checkpoint_path = checkpoint_option
            .clone()
            .unwrap_or_else(|| checkpoint::default_path(&out));
        Ok(Files {
            out_absolute: checkpoint::absolute(&out),
            scene_absolute: checkpoint::absolute(scene_path),
            out,
            checkpoint_every,
            checkpoint_option,
            checkpoint_path,
        })
    }
}

/// The summary file, opened before the run so that a path that cannot be
/// written is refused before any work; it holds nothing until the run ends.
pub struct SummaryFile(Option<(PathBuf, File)>);

impl SummaryFile {
    pub fn open(path: Option<&Path>) -> Result<SummaryFile, RunError> {
        let Some(path) = path else {
            return Ok(SummaryFile(None));
        };
        let file = File::create(path).map_err(io("write the summary", path))?;
        Ok(SummaryFile(Some((path.to_path_buf(), file))))
    }

    /// A run without a summary leaves no (empty) summary file.
    pub fn remove(&self) {
        if let Some((path, _)) = &self.0 {
            let _ = std::fs::remove_file(path);
        }
    }

    pub fn write(self, value: &Value) -> Result<(), RunError> {
        use std::io::Write;
        if let Some((path, mut file)) = self.0 {
            let text = serde_json::to_string_pretty(value)?;
            writeln!(file, "{text}").map_err(io("write the summary", &path))?;
        }
        Ok(())
    }
}
