//! The settings of `grit run`.

use std::path::PathBuf;

/// How `grit run` runs a scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: Option<PathBuf>,
    pub summary: Option<PathBuf>,
    pub threads: Option<usize>,
    pub units: UnitsMode,
    /// Write a checkpoint every this many mechanical steps (at the first
    /// communication step that reaches a multiple, in a coupled run).
    pub checkpoint_every: Option<u64>,
    /// The checkpoint file (default: the output's path with extension `.checkpoint`).
    pub checkpoint: Option<PathBuf>,
    /// Continue the run of this checkpoint.
    pub restart: Option<PathBuf>,
    /// Catch SIGINT and SIGTERM: write a checkpoint and stop (the command line does).
    pub catch_signals: bool,
}

/// Where the units of a run live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnitsMode {
    /// The solvers in this process (no master at all for mechanics only).
    #[default]
    InProcess,
    /// The units' FMI 2.0 shared libraries, loaded with libloading.
    Shared,
}
