//! Figures of a coupled cut (docs/plot.md): the particles coloured by
//! temperature at four frames, the rake-face temperature, the heat split
//! and the heat-affected depth against time, and the temperature maps of
//! several cuts side by side (`grit plot --side-by-side`).

use std::path::Path;

use plotters::prelude::*;

use super::chart::{self, ColorBar, Line, axis_label, color, draw_lines, number};
use super::cutting::{FRAMES, TOOL, draw_discs_with, draw_frames, four_frames, open_runs, view};
use super::error::PlotError;
use super::figure::{Area, Figure};
use super::render::render_with;
use crate::output::trajectory::{Particles, Trajectory};

/// The colour range over `frames` (K): from the lowest particle temperature
/// to the 99th percentile of the heated particles (those above the lowest by
/// more than 1 % of the whole span), so that a few hot debris particles do
/// not wash out the tool and the machined surface; hotter ones get the top
/// colour. The flag says whether some particle is above the range.
fn temperature_range(frames: &[Particles]) -> Result<((f64, f64), bool), PlotError> {
    let all: Vec<f64> = frames
        .iter()
        .filter_map(|p| p.temperature.as_deref())
        .flatten()
        .copied()
        .filter(|t| t.is_finite())
        .collect();
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(PlotError::NoExtent);
    }
    let mut heated: Vec<f64> = all
        .into_iter()
        .filter(|&t| t > lo + 0.01 * (hi - lo))
        .collect();
    heated.sort_by(f64::total_cmp);
    let top = match heated.len() {
        0 => hi,
        n => heated[(0.99 * (n - 1) as f64).round() as usize],
    };
    let top = if top > lo { top } else { lo + 1.0 };
    Ok(((lo, top), hi > top))
}

/// Disc `k` of `p` on the viridis scale over `range`; grey without a temperature.
fn temperature_color(p: &Particles, k: usize, range: (f64, f64)) -> RGBColor {
    match &p.temperature {
        Some(t) if t[k].is_finite() => ViridisRGB.get_color_normalized(t[k], range.0, range.1),
        _ => TOOL,
    }
}

/// A horizontal colour bar of `range` (K) across `area`, with five ticks;
/// the last reads "≥" when some particle is hotter (`clipped`).
fn draw_color_bar(area: &Area<'_>, (range, clipped): ((f64, f64), bool)) -> Result<(), PlotError> {
    let bar = ColorBar {
        x0: 120,
        y0: 8,
        y1: 30,
        label: "temperature",
        label_x: 8,
        label_size: 16,
    };
    chart::draw_color_bar(area, &bar, range, |k, t| {
        let above = if k == 4 && clipped { "≥ " } else { "" };
        format!("{above}{} K", number(t))
    })
}

/// A run's short name in a panel title: its file stem.
fn stem(file: &Path) -> String {
    file.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// `<stem>_cutting_temperature.png`: the particles at four frames, first and
/// last included, coloured by temperature on one scale for all four.
pub struct CuttingTemperature;

impl Figure for CuttingTemperature {
    fn name(&self) -> &'static str {
        "cutting_temperature"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["state", "coordinates", "radius", "temperature"]
    }
    fn size(&self) -> (u32, u32) {
        (1600, 1120)
    }
    fn applies(&self, traj: &Trajectory) -> bool {
        traj.has("state") && traj.has("temperature")
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
        let (_, h) = area.dim_in_pixel();
        let (body, bar) = area.split_vertically(h - 60);
        let frames = four_frames(traj)?;
        let scale = temperature_range(&frames)?;
        draw_frames(traj, &body, &frames, |p, k| {
            temperature_color(p, k, scale.0)
        })?;
        draw_color_bar(&bar, scale)
    }
}

/// `<stem>_cutting_heat.png`: the rake face's highest and mean temperature,
/// the heat in the tool, the chip and the workpiece, and the heat-affected
/// depth, against time.
pub struct CuttingHeat;

impl Figure for CuttingHeat {
    fn name(&self) -> &'static str {
        "cutting_heat"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["rake_face_temperature", "heat_split", "heat_affected_depth"]
    }
    fn size(&self) -> (u32, u32) {
        (1000, 1400)
    }
    fn applies(&self, traj: &Trajectory) -> bool {
        traj.has("rake_face_temperature")
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
        let time = traj.time()?;
        let t = time.column(0);
        let rake = traj.series("rake_face_temperature")?;
        let split = traj.series("heat_split")?;
        let depth = traj.series("heat_affected_depth")?;
        let line = |label: &str, k: usize, y: Vec<f64>| Line {
            label: label.to_string(),
            color: color(k),
            points: t.iter().copied().zip(y).collect(),
        };
        let panels = area.split_evenly((3, 1));
        let time_label = axis_label("time", &time.units);
        let labelled = |s: &crate::output::trajectory::Series, k: usize| {
            s.labels.get(k).cloned().unwrap_or_default()
        };
        let rake_lines: Vec<Line> = (0..rake.width())
            .map(|k| line(&labelled(&rake, k), k, rake.column(k)))
            .collect();
        draw_lines(
            &panels[0],
            "Temperature of the tool's rake face",
            &time_label,
            &axis_label("temperature", &rake.units),
            &rake_lines,
            &[],
        )?;
        let split_lines: Vec<Line> = (0..split.width())
            .map(|k| line(&labelled(&split, k), k + 2, split.column(k)))
            .collect();
        draw_lines(
            &panels[1],
            "Heat in the tool, the chip and the workpiece",
            &time_label,
            &axis_label("heat", &split.units),
            &split_lines,
            &[0.0],
        )?;
        draw_lines(
            &panels[2],
            "Heat-affected depth (matrix past the glass transition)",
            &time_label,
            "depth / mean radius",
            &[line("", 5, depth.column(0))],
            &[0.0],
        )
    }
}

/// The temperature maps of several coupled cuts: one row per file, its
/// four frames (last included) side by side, each panel titled with the
/// file's stem and the time, on one temperature scale for all, written to
/// `out`. Every file must hold `temperature`.
pub fn side_by_side_temperature(files: &[&Path], out: &Path) -> Result<(), PlotError> {
    let trajs = open_runs(files, &CuttingTemperature)?;
    let mut runs = Vec::with_capacity(trajs.len());
    for t in &trajs {
        runs.push((view(&t.particles(0)?), four_frames(t)?));
    }
    let all: Vec<Particles> = runs.iter().flat_map(|(_, f)| f.iter().cloned()).collect();
    let scale = temperature_range(&all)?;
    let rows = runs.len();
    let (w, h) = (4 * 560, 430 * rows as u32 + 60);
    render_with((w, h), out, |area| {
        let (body, bar) = area.split_vertically(h - 60);
        let panels = body.split_evenly((rows, FRAMES));
        for (row, ((t, f), (v, frames))) in trajs.iter().zip(files).zip(&runs).enumerate() {
            let (name, units) = (stem(f), t.time()?.units);
            for (col, p) in frames.iter().enumerate() {
                draw_discs_with(
                    &panels[row * FRAMES + col],
                    &format!("{name}, t = {} {units}", number(p.time)),
                    p,
                    *v,
                    |k| temperature_color(p, k, scale.0),
                )?;
            }
        }
        draw_color_bar(&bar, scale)
    })
}

/// Whether every file is a coupled cut (has what [`CuttingTemperature`] needs).
pub fn all_coupled(files: &[&Path]) -> bool {
    open_runs(files, &CuttingTemperature).is_ok()
}

/// `<stem>_temperature.png` beside `png`.
pub fn temperature_png(png: &Path) -> std::path::PathBuf {
    let stem = png
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "side_by_side".into());
    png.with_file_name(format!("{stem}_temperature.png"))
}
