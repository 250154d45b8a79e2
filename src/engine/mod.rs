//! What advances a run: the mechanical solver alone (a scene without
//! `[thermal]`: no thermal state, no master), or the coupled units under the
//! coupling master ([`coupled`]); the run loop that steps it and writes the
//! trajectory ([`run`]), its checkpoints ([`checkpoint`]), the run through
//! the units' shared libraries ([`shared`]) and their packaging as FMUs
//! ([`fmu`]).
//!
//! Imports run one way: `run` → `shared` → `fmu` → `units`; `run` →
//! `checkpoint` → `core` → `coupled` → `units`; `time_scales` → `coupled`; the others → `error`,
//! `monitor`, `options`. This file only declares and re-exports.

pub mod checkpoint;
mod conductance_check;
pub mod continuation;
pub mod core;
pub mod coupled;
pub mod error;
pub mod fmu;
pub mod monitor;
pub mod options;
pub mod run;
pub mod shared;
pub mod signals;
pub mod time_scales;
pub mod units;

pub use core::{Engine, prepare, prepare_scene};
pub use error::EngineError;
pub use monitor::{Monitor, Silent};
pub use options::{RunOptions, UnitsMode};
