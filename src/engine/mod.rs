//! What advances a run: the mechanical solver alone (a scene without
//! `[thermal]`: no thermal state, no master), or the coupled units under the
//! coupling master ([`coupled`]); the run loop that steps it and writes the
//! trajectory ([`run`]), its checkpoints ([`checkpoint`]), the run through
//! the units' shared libraries ([`shared`]) and their packaging as FMUs
//! ([`fmu`]).
//!
//! Imports run one way: `run` → `shared` → `fmu` → `units`; `run` →
//! `checkpoint` → `coupled` → `units`; all of them → this module's [`Engine`].

pub mod checkpoint;
pub mod coupled;
pub mod fmu;
pub mod run;
pub mod shared;
pub mod signals;
pub mod units;

use std::path::{Path, PathBuf};

use grit_coupling::{MasterError, UnitError};
use grit_mechanical::MechanicalSolver;

use crate::scene::{self, Scene, SceneError};
use coupled::Coupled;

/// Why an engine could not be built, stepped, saved or restored.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Master(#[from] MasterError),
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A coupled engine asked of a scene without `[thermal]` or `[coupling]`.
    #[error("the scene has no {section}")]
    NotCoupled { section: &'static str },
    #[error("{file}: [[thermal.imposed]] group \"{group}\" has no particles")]
    EmptyImposedGroup { file: String, group: String },
    /// The thermal unit refused its description (its message).
    #[error("{file}: [thermal]: {message}")]
    ThermalUnit { file: String, message: String },
    #[error("the {unit} unit has no variable {name}")]
    NoVariable { unit: &'static str, name: String },
    #[error(
        "the {unit} unit's {name} is not at value reference {reference} (the block of {first} is not contiguous)"
    )]
    NotContiguous {
        unit: &'static str,
        name: String,
        reference: u32,
        first: String,
    },
    #[error("the state is of another coupled scene (monitored sets or imposed groups)")]
    OtherCoupledScene,
    #[error("{unit} unit")]
    Restore {
        unit: &'static str,
        #[source]
        source: UnitError,
    },
    /// The mechanical solver refused a state (its message).
    #[error("{0}")]
    MechanicsRestore(String),
    #[error("the checkpoint is of a run with another engine (mechanics only / coupled)")]
    OtherEngine,
}

/// What advances a run: the mechanical solver alone (a scene without
/// `[thermal]`: no thermal state, no master), or the coupled units.
pub enum Engine {
    Mechanics(Box<MechanicalSolver>),
    Coupled(Box<Coupled>),
}

impl Engine {
    pub fn solver(&self) -> &MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver(),
        }
    }

    pub fn solver_mut(&mut self) -> &mut MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver_mut(),
        }
    }

    pub fn coupled(&self) -> Option<&Coupled> {
        match self {
            Engine::Mechanics(_) => None,
            Engine::Coupled(c) => Some(c),
        }
    }

    /// Mechanical steps per advance: 1, or the communication step n.
    pub fn stride(&self) -> u64 {
        self.coupled().map_or(1, Coupled::ratio)
    }

    /// One mechanical step, or one communication step of the coupled units.
    pub fn advance(&mut self) -> Result<(), EngineError> {
        match self {
            Engine::Mechanics(m) => {
                m.step();
                Ok(())
            }
            Engine::Coupled(c) => c.advance(),
        }
    }

    /// The warnings the units raised since the last call (none for the
    /// mechanics alone).
    pub fn take_warnings(&mut self) -> Vec<String> {
        match self {
            Engine::Mechanics(_) => Vec::new(),
            Engine::Coupled(c) => c.take_warnings(),
        }
    }
}

/// Loads a scene and builds its solver(s), with every refusal located in the file.
pub fn prepare(path: &Path) -> Result<(Scene, Engine), EngineError> {
    let scene = scene::load(path)?;
    let solver = MechanicalSolver::new(&scene.setup).map_err(|e| scene.source.locate(&e))?;
    let engine = if scene.thermal.is_some() {
        Engine::Coupled(Box::new(Coupled::new(&scene, solver)?))
    } else {
        Engine::Mechanics(Box::new(solver))
    };
    Ok((scene, engine))
}

/// What a run tells its caller while it goes: the command line draws a
/// progress bar and prints the units' warnings on stderr.
pub trait Monitor: Send {
    /// The run starts at step `first` of `expected` (when the stop
    /// conditions fix it).
    fn start(&mut self, _expected: Option<u64>, _first: u64) {}
    /// About every 100 steps: the step, the simulated time (in `time_unit`)
    /// and the particle-steps per second so far.
    fn progress(&mut self, _step: u64, _time: f64, _time_unit: &str, _rate: f64) {}
    /// A unit's warning (the thermal unit's first oscillating step, …).
    fn warning(&mut self, _text: &str) {}
    /// A line about a longer task's progress (a study's runs).
    fn note(&mut self, _text: &str) {}
    /// The steps are over (done, failed or interrupted).
    fn finish(&mut self) {}
}

/// A [`Monitor`] that shows nothing.
pub struct Silent;

impl Monitor for Silent {}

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
