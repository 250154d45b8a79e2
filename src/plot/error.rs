//! Why a figure could not be made.

use std::path::{Path, PathBuf};

use crate::output::trajectory::ReadError;

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(
        "{}: nothing to plot: the file has neither `temperature_profile` nor `heat_into` \
         (coupled runs) nor `state` (cutting runs). The figures of `grit plot` come from \
         coupled (thermo-mechanical) runs and from scenes with [cutting]; \
         a mechanics-only run without [cutting] writes none of these",
        path.display()
    )]
    NothingToPlot { path: PathBuf },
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
