//! `grit plot`: PNG figures from a run's trajectory (docs/plot.md).
//!
//! The trajectory is read with [`Trajectory`] (`output::trajectory::reader`).
//! Every figure is one [`Figure`] (`figure.rs`) in its own file: the
//! variables it needs, its pixel size and a draw function. A new figure is
//! one more file with a type implementing [`Figure`] and one more entry in
//! [`FIGURES`]; the chart
//! helpers of [`chart`] ([`chart::draw_lines`], [`chart::Line`]) keep each
//! draw function short. [`damage`] is the figure of several runs
//! (`grit plot --compare`), [`cutting::side_by_side`] the last frames of
//! several cutting runs, [`cutting_heat::side_by_side_temperature`] the
//! temperature maps of several coupled cuts.
//!
//! Text is drawn with the DejaVu Sans font bundled in `assets/fonts/` (plotters'
//! `ab_glyph` feature), so no system font library is needed. Each figure is
//! rendered in memory, encoded as PNG, written under a temporary name in the
//! output folder and renamed: an error never leaves a half-written PNG.

pub mod chart;
pub mod cutting;
pub mod cutting_heat;
pub mod damage;
pub mod error;
pub mod figure;
pub mod friction;
pub mod groups;
pub mod heat_partition;
pub mod particles;
pub mod relations;
pub mod render;
pub mod temperature_profile;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use crate::output::trajectory::Trajectory;

pub use error::PlotError;
pub use figure::{Area, Figure, Options};
pub use particles::ColorBy;
pub use render::{register_font, render_with, write_atomically};

/// Every figure `grit plot` knows, in the order they are written.
pub const FIGURES: &[&dyn Figure] = &[
    &temperature_profile::TemperatureProfile,
    &heat_partition::HeatPartition,
    &friction::Friction,
    &cutting::CuttingFrames,
    &cutting::CuttingForces,
    &cutting_heat::CuttingTemperature,
    &cutting_heat::CuttingHeat,
    &particles::ParticleFrames,
    &groups::GroupForces,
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
/// of `file`), as `options` ask. Refuses a `--color-by` field the file lacks,
/// and a file none of whose figures can be drawn (nothing is written then).
/// A figure that fails to draw does not stop the others: its error goes into
/// [`Report::errors`].
pub fn plot(file: &Path, out: Option<&Path>, options: &Options) -> Result<Report, PlotError> {
    let traj = Trajectory::open(file)?;
    if let Some(by) = options.color_by {
        check_field(&traj, by)?;
    }
    let drawable: Vec<&dyn Figure> = FIGURES
        .iter()
        .copied()
        .filter(|f| f.applies(&traj))
        .collect();
    let mut report = Report::default();
    let mut figures = Vec::new();
    for fig in drawable {
        let name = format!("{}_{}.png", stem(file), fig.name());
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
        } else if let Some(why) = fig.skip(&traj) {
            report.skipped.push(format!("no {name}: {why}"));
        } else {
            figures.push((fig, name));
        }
    }
    if figures.is_empty() {
        return Err(PlotError::NothingToPlot {
            path: file.to_path_buf(),
            why: report.skipped.join("; "),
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
        crate::paths::create_dir(&dir)?;
    }
    for (fig, name) in figures {
        let path = dir.join(&name);
        match render_with(fig.size(), &path, |area| {
            fig.draw_with(&traj, options, area)
        }) {
            Ok(()) => report.written.push(path),
            Err(e) => report.errors.push(e.at(&path)),
        }
    }
    Ok(report)
}

/// The figures' file names start with the trajectory's stem.
fn stem(file: &Path) -> String {
    file.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trajectory".into())
}

/// Refuses `--color-by` a field whose variable the file lacks, naming the
/// per-particle variables it has.
pub fn check_field(traj: &Trajectory, by: ColorBy) -> Result<(), PlotError> {
    if traj.has(by.variable()) {
        return Ok(());
    }
    Err(PlotError::NoField {
        path: traj.path().to_path_buf(),
        field: by.name(),
        variable: by.variable(),
        available: traj
            .atom_variables()
            .into_iter()
            .map(|v| v.name)
            .collect::<Vec<_>>()
            .join(", "),
    })
}
