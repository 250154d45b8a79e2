//! Why a figure could not be made.

use std::path::{Path, PathBuf};

use crate::output::trajectory::ReadError;

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Every figure was skipped: `why` holds their notes.
    #[error("{}: nothing to plot: {why}", path.display())]
    NothingToPlot { path: PathBuf, why: String },
    #[error(
        "{}: cannot colour by {field}: the file has no `{variable}`; its per-particle variables: {available}",
        path.display()
    )]
    NoField {
        path: PathBuf,
        field: &'static str,
        variable: &'static str,
        available: String,
    },
    #[error("the bundled font (assets/fonts/DejaVuSans.ttf) cannot be read")]
    Font,
    #[error(transparent)]
    Folder(#[from] crate::paths::PathError),
    /// plotters failed (its error rendered: its type is generic over the backend).
    #[error("drawing failed: {0}")]
    Drawing(String),
    #[error("cannot encode the PNG")]
    Encode(#[source] image::ImageError),
    #[error("cannot write the file")]
    Write(#[source] std::io::Error),
    #[error("`{first}` has {first_bins} bins but `{second}` {second_bins}")]
    Bins {
        first: &'static str,
        first_bins: usize,
        second: &'static str,
        second_bins: usize,
    },
    #[error("the particles have no extent to draw")]
    NoExtent,
    /// `--side-by-side` or `--compare` without a file.
    #[error("{option} needs at least one trajectory")]
    NoTrajectory { option: &'static str },
    #[error(
        "{}: has no `{variable}`: the side-by-side figure shows cutting runs (scenes with [cutting])",
        path.display()
    )]
    NotCutting {
        path: PathBuf,
        variable: &'static str,
    },
    #[error(
        "{}: no `{variable}`: the broken-joint profile is written by scenes with a [damage] table",
        path.display()
    )]
    NoDamage {
        path: PathBuf,
        variable: &'static str,
    },
    #[error("{}: the compare figure is a PNG: give --out FILE.png", path.display())]
    NotPng { path: PathBuf },
    /// An error about the file at `path`.
    #[error("{}", path.display())]
    At {
        path: PathBuf,
        #[source]
        source: Box<PlotError>,
    },
}

impl PlotError {
    /// This error, about the file at `path`.
    pub fn at(self, path: &Path) -> PlotError {
        PlotError::At {
            path: path.to_path_buf(),
            source: Box::new(self),
        }
    }
}
