//! `grit plot`: PNG figures from a run's trajectory (docs/plot.md).
//!
//! The trajectory is read with [`Trajectory`] (`output::trajectory::reader`).
//! Every figure is one [`Figure`] in its own file: the variables it needs,
//! its pixel size and a draw function. A new figure is one more file with a
//! type implementing [`Figure`] and one more entry in [`FIGURES`]; the chart
//! helpers of [`chart`] ([`chart::draw_lines`], [`chart::Line`]) keep each
//! draw function short. [`damage`] is the figure of several runs
//! (`grit plot --compare`), [`cutting::side_by_side`] the last frames of
//! several cutting runs.
//!
//! Text is drawn with the DejaVu Sans font bundled in `assets/fonts/` (plotters'
//! `ab_glyph` feature), so no system font library is needed. Each figure is
//! rendered in memory, encoded as PNG, written under a temporary name in the
//! output folder and renamed: an error never leaves a half-written PNG.

pub mod chart;
pub mod cutting;
pub mod damage;
pub mod friction;
pub mod heat_partition;
pub mod render;
pub mod temperature_profile;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::output::trajectory::{ReadError, Trajectory};

pub use render::{register_font, render_with, write_atomically};

/// A file that has none of these variables is neither a coupled run nor a
/// cutting run: nothing to plot.
const PLOTTABLE: &[&str] = &["temperature_profile", "heat_into", "state"];
/// The series of a coupled run.
const COUPLED_SERIES: &[&str] = &["temperature_profile", "heat_into"];

/// The drawing area a figure draws on (the whole image, white).
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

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
    #[error("{}: cannot create the output folder", path.display())]
    Folder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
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

/// One PNG figure.
pub trait Figure: Sync {
    /// File name suffix: the figure is written to `<stem>_<name>.png`.
    fn name(&self) -> &'static str;
    /// Variables the figure needs; it is skipped when one is missing.
    fn requires(&self) -> &'static [&'static str];
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }
    /// Draws the figure on `area` (already filled white).
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError>;
    /// Whether the figure is of the file's kind at all (else it is left out
    /// without a note): by default, a coupled run's.
    fn applies(&self, traj: &Trajectory) -> bool {
        COUPLED_SERIES.iter().any(|name| traj.has(name))
    }
}

/// Every figure `grit plot` knows, in the order they are written.
pub const FIGURES: &[&dyn Figure] = &[
    &temperature_profile::TemperatureProfile,
    &heat_partition::HeatPartition,
    &friction::Friction,
    &cutting::CuttingFrames,
    &cutting::CuttingForces,
];

/// What [`plot`] did.
#[derive(Debug, Default)]
pub struct Report {
    /// PNG files written.
    pub written: Vec<PathBuf>,
    /// Figures not drawn because the file lacks what they need, one line each.
    pub skipped: Vec<String>,
    /// Figures that failed to draw or to be written (nothing left on disk),
    /// each [`PlotError::At`] its PNG file.
    pub errors: Vec<PlotError>,
}

/// Writes every figure whose variables `file` has into `out` (default: the folder
/// of `file`). Refuses a file that is not a coupled-run trajectory. A figure that
/// fails to draw does not stop the others: its error goes into
/// [`Report::errors`].
pub fn plot(file: &Path, out: Option<&Path>) -> Result<Report, PlotError> {
    let traj = Trajectory::open(file)?;
    if !PLOTTABLE.iter().any(|name| traj.has(name)) {
        return Err(PlotError::NothingToPlot {
            path: file.to_path_buf(),
        });
    }
    register_font()?;
    let dir = match out {
        Some(dir) => dir.to_path_buf(),
        None => match file.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        },
    };
    if !dir.is_dir() {
        std::fs::create_dir_all(&dir).map_err(|source| PlotError::Folder {
            path: dir.clone(),
            source,
        })?;
    }
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trajectory".into());

    let mut report = Report::default();
    for fig in FIGURES.iter().filter(|f| f.applies(&traj)) {
        let name = format!("{stem}_{}.png", fig.name());
        let missing: Vec<String> = fig
            .requires()
            .iter()
            .filter(|v| !traj.has(v))
            .map(|v| format!("`{v}`"))
            .collect();
        if !missing.is_empty() {
            report.skipped.push(format!(
                "no {name}: {} has no {}",
                file.display(),
                missing.join(", ")
            ));
            continue;
        }
        let path = dir.join(&name);
        match render_with(fig.size(), &path, |area| fig.draw(&traj, area)) {
            Ok(()) => report.written.push(path),
            Err(e) => report.errors.push(e.at(&path)),
        }
    }
    Ok(report)
}
