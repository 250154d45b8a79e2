//! Why a calibration stops.

use std::path::PathBuf;

use crate::scene::SceneError;

#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("{}: cannot read the scene file", path.display())]
    ReadScene {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: the scene has no solid named '{name}' (its solids: {known})")]
    NoSolid {
        file: String,
        name: String,
        known: String,
    },
    #[error(
        "solid '{name}': its sample has {count} particles and is {across:.1} mean diameters \
         across; a representative sample needs at least {min_count} particles and \
         {min_across} diameters across ({dimension}D)"
    )]
    TooSmall {
        name: String,
        count: usize,
        across: f64,
        min_count: usize,
        min_across: f64,
        dimension: usize,
    },
    #[error(
        "solid '{name}': the {dimension}D axis {axis} is not a loading axis (give x or z in 2D)"
    )]
    Axis {
        name: String,
        axis: char,
        dimension: usize,
    },
    #[error("the virtual test's set-up was refused: {0}")]
    Setup(#[from] grit_mechanical::SetupError),
    #[error("{test}: not converged after {steps} steps ({what})")]
    NotConverged {
        test: &'static str,
        steps: u64,
        what: String,
    },
    #[error("{test}: {what}")]
    Failed { test: &'static str, what: String },
    #[error("the conduction test's linear solve failed: {0}")]
    Thermal(#[from] grit_thermal::ThermalError),
    #[error("{}: cannot write", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}
