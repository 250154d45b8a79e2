//! `grit plot`: PNG figures from a coupled run's trajectory (docs/plot.md).
//!
//! The trajectory is read with [`Trajectory`] (series layout of
//! `output::trajectory`: `double <name>(frame)` or `(frame, <name>_dim)`, column
//! names in `char <name>_labels(<name>_dim, series_label)`, a `units` attribute on
//! each). Every figure is one [`Figure`]: the variables it needs, its pixel size
//! and a draw function. A new figure is one more type implementing [`Figure`] and
//! one more entry in [`FIGURES`]; the chart helpers ([`draw_lines`], [`Line`])
//! keep each draw function short.
//!
//! Text is drawn with the DejaVu Sans font bundled in `assets/fonts/` (plotters'
//! `ab_glyph` feature), so no system font library is needed. Each figure is
//! rendered in memory, encoded as PNG, written under a temporary name in the
//! output folder and renamed: an error never leaves a half-written PNG.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor;

/// The bundled font (DejaVu Sans 2.37, unmodified; license beside it).
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
/// The family name every text style here (and plotters' defaults) asks for.
pub(crate) const FONT_FAMILY: &str = "sans-serif";

/// A file that has none of these variables is neither a coupled run nor a
/// cutting run: nothing to plot.
const PLOTTABLE: &[&str] = &["temperature_profile", "heat_into", "state"];
/// The series of a coupled run.
const COUPLED_SERIES: &[&str] = &["temperature_profile", "heat_into"];

mod cutting;

/// Line colours, in order (Tableau 10 without its grey).
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];

/// Number of frames drawn in the temperature-profile figure.
const PROFILE_FRAMES: usize = 5;

/// The drawing area a figure draws on (the whole image, white).
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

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
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), String>;
    /// Whether the figure is of the file's kind at all (else it is left out
    /// without a note): by default, a coupled run's.
    fn applies(&self, traj: &Trajectory) -> bool {
        COUPLED_SERIES.iter().any(|name| traj.has(name))
    }
}

/// Every figure `grit plot` knows, in the order they are written.
pub const FIGURES: &[&dyn Figure] = &[
    &TemperatureProfile,
    &HeatPartition,
    &Friction,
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
    /// Figures that failed to draw or to be written (nothing left on disk).
    pub errors: Vec<String>,
}

/// `grit plot FILE… [--out DIR]`: the figures of each file; with
/// `--side-by-side OUT.png`, the last frames of all the files on one figure.
pub fn run_files(files: &[PathBuf], out: Option<&Path>, side: Option<&Path>) -> Result<(), String> {
    match side {
        Some(png) => {
            if out.is_some() {
                return Err(
                    "give --out (a folder) or --side-by-side (a PNG file), not both".into(),
                );
            }
            let files: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
            cutting::side_by_side(&files, png)
        }
        None => files.iter().try_for_each(|f| run(f, out)),
    }
}

/// `grit plot FILE [--out DIR]`: writes the figures and prints their paths.
pub fn run(file: &Path, out: Option<&Path>) -> Result<(), String> {
    let report = plot(file, out)?;
    for note in &report.skipped {
        eprintln!("grit plot: {note}");
    }
    for path in &report.written {
        println!("{}", path.display());
    }
    if report.errors.is_empty() {
        Ok(())
    } else {
        Err(report.errors.join("\n"))
    }
}

/// Writes every figure whose variables `file` has into `out` (default: the folder
/// of `file`). Refuses a file that is not a coupled-run trajectory. A figure that
/// fails to draw does not stop the others: its error goes into
/// [`Report::errors`].
pub fn plot(file: &Path, out: Option<&Path>) -> Result<Report, String> {
    let traj = Trajectory::open(file)?;
    if !PLOTTABLE.iter().any(|name| traj.has(name)) {
        return Err(format!(
            "{}: nothing to plot: the file has neither `temperature_profile` nor `heat_into` \
             (coupled runs) nor `state` (cutting runs). The figures of `grit plot` come from \
             coupled (thermo-mechanical) runs and from scenes with [cutting]; \
             a mechanics-only run without [cutting] writes none of these",
            file.display()
        ));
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
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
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
        match render(*fig, &traj, &path) {
            Ok(()) => report.written.push(path),
            Err(e) => report.errors.push(format!("{}: {e}", path.display())),
        }
    }
    Ok(report)
}

/// Registers the bundled font with plotters once per process.
pub(crate) fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("the bundled font (assets/fonts/DejaVuSans.ttf) cannot be read".into())
    }
}

/// Draws `fig` in memory, encodes it and writes it to `path` through a temporary
/// file in the same folder.
fn render(fig: &dyn Figure, traj: &Trajectory, path: &Path) -> Result<(), String> {
    render_with(fig.size(), path, |area| fig.draw(traj, area))
}

/// Draws with `draw` on a white image of `(w, h)` pixels in memory, encodes
/// it and writes it to `path` through a temporary file in the same folder.
pub(crate) fn render_with(
    (w, h): (u32, u32),
    path: &Path,
    draw: impl FnOnce(&Area<'_>) -> Result<(), String>,
) -> Result<(), String> {
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        area.fill(&WHITE).map_err(drawing)?;
        draw(&area)?;
        area.present().map_err(drawing)?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut png,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(&pixels, w, h, image::ColorType::Rgb8)
    .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    write_atomically(path, &png)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it to `path`.
/// On failure the temporary file is removed and `path` is left as it was.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write the file: {e}")
    })
}

pub(crate) fn drawing<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

// ---------------------------------------------------------------------------
// Reading the trajectory
// ---------------------------------------------------------------------------

/// An open grit trajectory.
pub struct Trajectory {
    path: PathBuf,
    file: netcdf::File,
    frames: usize,
}

/// A per-frame series read whole: `rows[frame][column]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    /// The `units` attribute (empty when there is none).
    pub units: String,
    /// One name per column: the `<name>_labels` variable, else `name` (width 1)
    /// or `name[k]`.
    pub labels: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Series {
    pub fn width(&self) -> usize {
        self.labels.len()
    }

    /// Values of column `k`, one per frame.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
}

impl Trajectory {
    /// Opens `path`; refuses anything that is not a readable NetCDF file with a
    /// `frame` dimension, a `time` variable and at least one frame.
    pub fn open(path: &Path) -> Result<Self, String> {
        let p = path.display();
        match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(format!("{p}: no such file"));
            }
            Err(e) => return Err(format!("{p}: cannot read the file: {e}")),
            Ok(m) if m.is_dir() => return Err(format!("{p}: is a folder, not a trajectory")),
            Ok(_) => {}
        }
        let file = netcdf::open(path)
            .map_err(|e| format!("{p}: cannot read it as a NetCDF trajectory: {e}"))?;
        let frames = file
            .dimension_len("frame")
            .ok_or_else(|| format!("{p}: not a grit trajectory (no `frame` dimension)"))?;
        if file.variable("time").is_none() {
            return Err(format!("{p}: not a grit trajectory (no `time` variable)"));
        }
        if frames == 0 {
            return Err(format!("{p}: the trajectory has no frames yet"));
        }
        Ok(Self {
            path: path.to_path_buf(),
            file,
            frames,
        })
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The global attribute `title`, if the file has one.
    pub fn title(&self) -> Option<String> {
        match self.file.attribute("title")?.value().ok()? {
            netcdf::AttributeValue::Str(s) => Some(s.trim().to_string()),
            _ => None,
        }
    }

    /// Whether the file has a variable `name`.
    pub fn has(&self, name: &str) -> bool {
        self.file.variable(name).is_some()
    }

    /// The `time` variable as a series of width 1.
    pub fn time(&self) -> Result<Series, String> {
        self.series("time")
    }

    /// Reads the per-frame series `name`: `(frame)` or `(frame, <name>_dim)`.
    pub fn series(&self, name: &str) -> Result<Series, String> {
        let p = self.path.display();
        let var = self
            .file
            .variable(name)
            .ok_or_else(|| format!("{p}: no variable `{name}`"))?;
        let dims: Vec<(String, usize)> = var
            .dimensions()
            .iter()
            .map(|d| (d.name(), d.len()))
            .collect();
        let width = match dims.as_slice() {
            [(f, _)] if f == "frame" => 1,
            [(f, _), (_, w)] if f == "frame" && *w > 0 => *w,
            _ => {
                let shape: Vec<&str> = dims.iter().map(|(n, _)| n.as_str()).collect();
                return Err(format!(
                    "{p}: `{name}` has dimensions ({}), expected (frame) or (frame, {name}_dim)",
                    shape.join(", ")
                ));
            }
        };
        let flat: Vec<f64> = var
            .get_values(..)
            .map_err(|e| format!("{p}: cannot read `{name}`: {e}"))?;
        if flat.len() != self.frames * width {
            return Err(format!(
                "{p}: `{name}` has {} values, expected {} frames × {width}",
                flat.len(),
                self.frames
            ));
        }
        let units = match var.attribute_value("units") {
            Some(Ok(netcdf::AttributeValue::Str(s))) => s.trim().to_string(),
            _ => String::new(),
        };
        let labels = self
            .labels(name, width)
            .unwrap_or_else(|| default_labels(name, width));
        Ok(Series {
            name: name.to_string(),
            units,
            labels,
            rows: flat.chunks(width).map(<[f64]>::to_vec).collect(),
        })
    }

    /// The per-particle variable `name` of `frame` (`(frame, atom)` or
    /// `(frame, atom, spatial)`), in file order, with the particle ids
    /// (`id`) beside it: `(ids, values)`, `values` holding one or three per id.
    pub fn atom_values(&self, name: &str, frame: usize) -> Result<(Vec<i32>, Vec<f64>), String> {
        let p = self.path.display();
        let get = |name: &str| {
            self.file
                .variable(name)
                .ok_or_else(|| format!("{p}: no variable `{name}`"))
        };
        let var = get(name)?;
        let values: Vec<f64> = match var.dimensions().len() {
            2 => var.get_values((frame, ..)),
            3 => var.get_values((frame, .., ..)),
            _ => return Err(format!("{p}: `{name}` is not a per-particle variable")),
        }
        .map_err(|e| format!("{p}: cannot read `{name}`: {e}"))?;
        let ids: Vec<i32> = get("id")?
            .get_values((frame, ..))
            .map_err(|e| format!("{p}: cannot read `id`: {e}"))?;
        if ids.is_empty() || !values.len().is_multiple_of(ids.len()) {
            return Err(format!(
                "{p}: `{name}` has {} values for {} particles",
                values.len(),
                ids.len()
            ));
        }
        Ok((ids, values))
    }

    /// Column names from `char <name>_labels(<name>_dim, series_label)`, if the
    /// variable is there and holds `width` names.
    fn labels(&self, name: &str, width: usize) -> Option<Vec<String>> {
        let var = self.file.variable(&format!("{name}_labels"))?;
        let [rows, len] = var.dimensions() else {
            return None;
        };
        let (rows, len) = (rows.len(), len.len());
        if rows != width || len == 0 {
            return None;
        }
        let raw = var.get_raw_values(..).ok()?;
        if raw.len() != rows * len {
            return None;
        }
        let labels: Vec<String> = raw
            .chunks(len)
            .map(|c| {
                String::from_utf8_lossy(c)
                    .trim_end_matches(['\0', ' '])
                    .to_string()
            })
            .collect();
        (!labels.iter().any(String::is_empty)).then_some(labels)
    }
}

fn default_labels(name: &str, width: usize) -> Vec<String> {
    if width == 1 {
        vec![name.to_string()]
    } else {
        (0..width).map(|k| format!("{name}[{k}]")).collect()
    }
}

// ---------------------------------------------------------------------------
// Computations (unit-tested)
// ---------------------------------------------------------------------------

/// About `k` frame indices evenly spaced over `0..n`, the first and the last
/// included, without repeats.
pub fn pick_frames(n: usize, k: usize) -> Vec<usize> {
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let k = k.min(n);
    if k == 1 {
        return vec![n - 1];
    }
    let mut picked: Vec<usize> = (0..k)
        .map(|i| (i * (n - 1) + (k - 1) / 2) / (k - 1))
        .collect();
    picked.dedup();
    picked
}

/// Heat partition: for every frame whose total `Σ_m heat[f][m]` is finite and
/// non-zero, `(time[f], heat[f][m] / total)`. Frames with a zero total (the start
/// of the run, before any heat was conducted) are left out.
pub fn heat_fractions(time: &[f64], heat: &[Vec<f64>]) -> Vec<(f64, Vec<f64>)> {
    time.iter()
        .zip(heat)
        .filter_map(|(&t, row)| {
            let total: f64 = row.iter().sum();
            (total != 0.0 && total.is_finite())
                .then(|| (t, row.iter().map(|h| h / total).collect()))
        })
        .collect()
}

/// Heat flux into each set between consecutive frames,
/// `(heat[f] − heat[f−1]) / (time[f] − time[f−1])`, placed at the middle of the
/// interval. Intervals that do not move forward in time are left out.
pub fn heat_fluxes(time: &[f64], heat: &[Vec<f64>]) -> Vec<(f64, Vec<f64>)> {
    let n = time.len().min(heat.len());
    (1..n)
        .filter_map(|f| {
            let dt = time[f] - time[f - 1];
            (dt > 0.0).then(|| {
                let rate = heat[f]
                    .iter()
                    .zip(&heat[f - 1])
                    .map(|(a, b)| (a - b) / dt)
                    .collect();
                (0.5 * (time[f] + time[f - 1]), rate)
            })
        })
        .collect()
}

/// `rows[i].1[k]` against `rows[i].0`, for each column `k`.
fn columns(rows: &[(f64, Vec<f64>)], width: usize) -> Vec<Vec<(f64, f64)>> {
    (0..width)
        .map(|k| {
            rows.iter()
                .filter_map(|(x, r)| r.get(k).map(|y| (*x, *y)))
                .collect()
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Chart helpers
// ---------------------------------------------------------------------------

/// One line of a chart, with its legend entry.
pub struct Line {
    /// Legend text; empty for no legend entry.
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
}

/// Colour `k` of the palette (cycling).
pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// `"<what> (<units>)"`, or `"<what>"` for dimensionless or unit-less values.
pub fn axis_label(what: &str, units: &str) -> String {
    match units.trim() {
        "" | "1" => what.to_string(),
        u => format!("{what} ({u})"),
    }
}

/// A compact number for ticks and legends: four significant digits, exponent
/// notation outside 10^-3 .. 10^5.
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let magnitude = v.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// Range of the finite values, padded by 5 % (a single value gets a small span).
fn padded_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold(None, |acc: Option<(f64, f64)>, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })?;
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else if lo != 0.0 {
        0.05 * lo.abs()
    } else {
        0.5
    };
    Some((lo - pad, hi + pad))
}

/// Splits a line at non-finite points into the runs that can be drawn.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|(x, y)| !(x.is_finite() && y.is_finite()))
        .filter(|run| !run.is_empty())
        .map(<[(f64, f64)]>::to_vec)
        .collect()
}

/// One line chart on `area`: title, axis labels, the lines and their legend.
/// `y_include` widens the y range to hold those values (e.g. 0 and 1 for
/// fractions). With no finite point it says so in the middle of the panel.
pub fn draw_lines(
    area: &Area<'_>,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
    y_include: &[f64],
) -> Result<(), String> {
    let xs = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let has_points = lines
        .iter()
        .any(|l| l.points.iter().any(|(x, y)| x.is_finite() && y.is_finite()));
    let (Some(x_range), Some(y_range), true) = (
        padded_range(xs),
        padded_range(ys.chain(y_include.iter().copied())),
        has_points,
    ) else {
        return draw_empty(area, title, "no data to show");
    };
    // Room at the top for the legend (upper right), so that it hides no line:
    // about 20 px per entry in a plot about (panel height − 150 px) high.
    let entries = lines.iter().filter(|l| !l.label.is_empty()).count();
    let y_range = if entries == 0 {
        y_range
    } else {
        let plot_px = (f64::from(area.dim_in_pixel().1) - 150.0).max(100.0);
        let share = ((28.0 + 20.0 * entries as f64) / plot_px).min(0.6);
        (
            y_range.0,
            y_range.1 + (y_range.1 - y_range.0) * share / (1.0 - share),
        )
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT_FAMILY, 24))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(drawing)?;
    draw_mesh(&mut chart, x_label, y_label)?;
    for line in lines {
        let style = line.color.stroke_width(2);
        for (k, run) in finite_runs(&line.points).into_iter().enumerate() {
            let drawn = chart
                .draw_series(LineSeries::new(run, style))
                .map_err(drawing)?;
            if k == 0 && !line.label.is_empty() {
                let c = line.color;
                drawn.label(line.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
            }
        }
    }
    if entries == 0 {
        return Ok(());
    }
    draw_legend(&mut chart)
}

/// A panel with nothing to plot: its title, and `message` in the middle.
pub(crate) fn draw_empty(area: &Area<'_>, title: &str, message: &str) -> Result<(), String> {
    area.titled(title, (FONT_FAMILY, 24)).map_err(drawing)?;
    let (w, h) = area.dim_in_pixel();
    let style = TextStyle::from((FONT_FAMILY, 18).into_font())
        .color(&BLACK)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Center,
        ));
    area.draw_text(message, &style, (w as i32 / 2, h as i32 / 2))
        .map_err(drawing)?;
    Ok(())
}

/// The axes of every chart here: labels, tick format, fonts and grid.
pub(crate) fn draw_mesh<X, Y>(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<X, Y>>,
    x_label: &str,
    y_label: &str,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let tick = |v: &f64| number(*v);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FONT_FAMILY, 15))
        .axis_desc_style((FONT_FAMILY, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(drawing)
}

/// The legend of every chart here, upper right on a light box.
pub(crate) fn draw_legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT_FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(drawing)
}

// ---------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------

/// `<stem>_temperature_profile.png`: mean particle temperature in the bins
/// across the contact against the bins' position, at about five frames.
pub struct TemperatureProfile;

impl Figure for TemperatureProfile {
    fn name(&self) -> &'static str {
        "temperature_profile"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["temperature_profile", "profile_position"]
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), String> {
        let time = traj.time()?;
        let temp = traj.series("temperature_profile")?;
        let pos = traj.series("profile_position")?;
        if temp.width() != pos.width() {
            return Err(format!(
                "`temperature_profile` has {} bins but `profile_position` {}",
                temp.width(),
                pos.width()
            ));
        }
        let lines: Vec<Line> = pick_frames(traj.frames(), PROFILE_FRAMES)
            .into_iter()
            .enumerate()
            .map(|(k, f)| Line {
                label: format!("t = {} {}", number(time.rows[f][0]), time.units),
                color: color(k),
                points: pos.rows[f]
                    .iter()
                    .copied()
                    .zip(temp.rows[f].iter().copied())
                    .collect(),
            })
            .collect();
        draw_lines(
            area,
            "Temperature across the contact",
            &axis_label("position", &pos.units),
            &axis_label("temperature", &temp.units),
            &lines,
            &[],
        )
    }
}

/// `<stem>_heat_partition.png`: top, the fraction of the conducted heat that went
/// into each monitored set; bottom, the heat flux into each set.
pub struct HeatPartition;

impl Figure for HeatPartition {
    fn name(&self) -> &'static str {
        "heat_partition"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["heat_into"]
    }
    fn size(&self) -> (u32, u32) {
        (1000, 1100)
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), String> {
        let time = traj.time()?;
        let heat = traj.series("heat_into")?;
        let t = time.column(0);
        let width = heat.width();
        let lines = |rows: &[(f64, Vec<f64>)]| -> Vec<Line> {
            columns(rows, width)
                .into_iter()
                .enumerate()
                .map(|(k, points)| Line {
                    label: heat.labels[k].clone(),
                    color: color(k),
                    points,
                })
                .collect()
        };
        let panels = area.split_evenly((2, 1));
        let time_label = axis_label("time", &time.units);
        draw_lines(
            &panels[0],
            "Heat partition: share of the conducted heat into each set",
            &time_label,
            "fraction of Σ heat_into",
            &lines(&heat_fractions(&t, &heat.rows)),
            &[0.0, 1.0],
        )?;
        let flux_units = match (heat.units.as_str(), time.units.as_str()) {
            ("", _) | (_, "") => String::new(),
            (e, t) => format!("{e}/{t}"),
        };
        draw_lines(
            &panels[1],
            "Heat flux into each set",
            &time_label,
            &axis_label("heat flux", &flux_units),
            &lines(&heat_fluxes(&t, &heat.rows)),
            &[0.0],
        )
    }
}

/// `<stem>_friction.png`: the friction coefficient against time.
pub struct Friction;

impl Figure for Friction {
    fn name(&self) -> &'static str {
        "friction"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["friction_coefficient"]
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), String> {
        let time = traj.time()?;
        let mu = traj.series("friction_coefficient")?;
        let t = time.column(0);
        // One unlabelled column needs no legend.
        let single = mu.width() == 1 && mu.labels[0] == mu.name;
        let lines: Vec<Line> = (0..mu.width())
            .map(|k| Line {
                label: if single {
                    String::new()
                } else {
                    mu.labels[k].clone()
                },
                color: color(k),
                points: t.iter().copied().zip(mu.column(k)).collect(),
            })
            .collect();
        draw_lines(
            area,
            "Friction coefficient",
            &axis_label("time", &time.units),
            &axis_label("friction coefficient", &mu.units),
            &lines,
            &[0.0],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::trajectory::{
        FieldSpec, Frame, SeriesSpec, TrajectoryHeader, TrajectoryWriter, Units,
    };
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh folder in the temp dir, removed on drop.
    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let name = format!("grit-plot-{}-{tag}-{n}", std::process::id());
            let path = std::env::temp_dir().join(name);
            let _ = std::fs::remove_dir_all(&path);
            std::fs::create_dir_all(&path).unwrap();
            Self(path)
        }
        fn files(&self) -> Vec<String> {
            let mut names: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn spec(name: &str, units: &str, width: usize) -> SeriesSpec {
        SeriesSpec {
            name: name.into(),
            units: units.into(),
            long_name: name.replace('_', " "),
            width,
        }
    }

    fn field(name: &str, units: &str) -> FieldSpec {
        FieldSpec {
            name: name.into(),
            units: units.into(),
            long_name: name.into(),
        }
    }

    const BINS: usize = 6;
    const FRAMES: usize = 9;
    const DT: f64 = 0.5;

    /// Heat into the two sets at frame `f`: nothing in the first two frames, then
    /// 1 J + 2 J per frame into the lower body and a third of it into the upper.
    fn heat(f: usize) -> [f64; 2] {
        if f < 2 {
            [0.0, 0.0]
        } else {
            let q = 1.0 + 2.0 * (f - 2) as f64;
            [q, q / 3.0]
        }
    }

    /// Writes a small trajectory with the series named in `with` (among
    /// temperature_profile+profile_position, heat_into, reservoir_heat,
    /// friction_coefficient); always kinetic_energy.
    fn write_file(path: &Path, with: &[&str]) {
        let has = |n: &str| with.contains(&n);
        let mut series = vec![spec("kinetic_energy", "J", 1)];
        let mut labels = Vec::new();
        if has("temperature_profile") {
            series.push(spec("temperature_profile", "K", BINS));
            series.push(spec("profile_position", "mm", BINS));
        }
        if has("heat_into") {
            series.push(spec("heat_into", "J", 2));
            labels.push((
                "heat_into".to_string(),
                vec!["lower_body".to_string(), "upper_body".to_string()],
            ));
        }
        if has("reservoir_heat") {
            series.push(spec("reservoir_heat", "J", 2));
            labels.push((
                "reservoir_heat".to_string(),
                vec!["bottom_plate".to_string(), "top_plate".to_string()],
            ));
        }
        if has("friction_coefficient") {
            series.push(spec("friction_coefficient", "1", 1));
        }
        let mut scalar_fields = vec![field("radius", "mm")];
        if has("temperature_profile") {
            scalar_fields.push(field("temperature", "K"));
        }
        let header = TrajectoryHeader {
            n_atoms: 2,
            title: "plot test".into(),
            program_version: "0.1.0".into(),
            units: Units {
                length: "mm".into(),
                time: "ms".into(),
                mass: "mg".into(),
                velocity: "mm/ms".into(),
                force: "N".into(),
                energy: "J".into(),
            },
            periodic: [false; 3],
            cell_origin: [0.0; 3],
            cell_lengths: [0.0; 3],
            scalar_fields,
            int_fields: vec![],
            series: series.clone(),
            series_labels: labels,
        };
        let mut w = TrajectoryWriter::create(path, header).unwrap();
        let x = [[0.0; 3]; 2];
        for f in 0..FRAMES {
            let s = f as f64;
            let mut columns: Vec<Vec<f64>> = Vec::new();
            for sp in &series {
                columns.push(match sp.name.as_str() {
                    "kinetic_energy" => vec![0.1 * s],
                    "temperature_profile" => (0..BINS)
                        .map(|b| {
                            let z = b as f64 - 2.5;
                            300.0 + 10.0 * s * (-z * z / 4.0).exp()
                        })
                        .collect(),
                    "profile_position" => (0..BINS).map(|b| -2.5 + b as f64).collect(),
                    "heat_into" => heat(f).to_vec(),
                    "reservoir_heat" => vec![-0.5 * s, -0.25 * s],
                    "friction_coefficient" => vec![0.3 + 0.01 * s],
                    other => panic!("{other}"),
                });
            }
            let col_refs: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            let radius = [0.5, 0.5];
            let temperature = [300.0 + s, 300.0];
            let scalars: Vec<&[f64]> = if has("temperature_profile") {
                vec![&radius, &temperature]
            } else {
                vec![&radius]
            };
            w.write_frame(&Frame {
                time: DT * s,
                coordinates: &x,
                velocities: &x,
                forces: &x,
                scalars: &scalars,
                ints: &[],
                series: &col_refs,
            })
            .unwrap();
        }
        w.finish().unwrap();
    }

    const ALL: &[&str] = &[
        "temperature_profile",
        "heat_into",
        "reservoir_heat",
        "friction_coefficient",
    ];

    fn count_color(img: &image::RgbImage, c: RGBColor) -> usize {
        img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count()
    }

    #[test]
    fn writes_the_figures_with_their_size_and_lines() {
        let dir = TempDir::new("all");
        let file = dir.0.join("run.nc");
        write_file(&file, ALL);
        let report = plot(&file, None).unwrap();
        let expected: Vec<PathBuf> = [
            "run_temperature_profile.png",
            "run_heat_partition.png",
            "run_friction.png",
        ]
        .iter()
        .map(|n| dir.0.join(n))
        .collect();
        assert_eq!(report.written, expected);
        assert!(report.skipped.is_empty(), "{:?}", report.skipped);
        assert!(report.errors.is_empty(), "{:?}", report.errors);
        // Nothing else, and no temporary file, left in the folder.
        assert_eq!(
            dir.files(),
            [
                "run.nc",
                "run_friction.png",
                "run_heat_partition.png",
                "run_temperature_profile.png"
            ]
        );

        // (figure, size, colours of its lines)
        let cases = [
            (&expected[0], TemperatureProfile.size(), PROFILE_FRAMES),
            (&expected[1], HeatPartition.size(), 2),
            (&expected[2], Friction.size(), 1),
        ];
        for (path, (w, h), n_lines) in cases {
            let img = image::open(path).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), (w, h), "{}", path.display());
            for k in 0..n_lines {
                let n = count_color(&img, color(k));
                assert!(n > 300, "{}: {n} pixels of line colour {k}", path.display());
            }
            // Not one of the colours of a line that is not there.
            assert_eq!(count_color(&img, color(n_lines)), 0, "{}", path.display());
            // Axes and text: dark pixels.
            let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
            assert!(dark > 2000, "{}: {dark} dark pixels", path.display());
        }
    }

    #[test]
    fn text_is_rendered_with_the_bundled_font() {
        register_font().unwrap();
        let (w, h) = (200u32, 60u32);
        let mut pixels = vec![255u8; (w * h * 3) as usize];
        {
            let area = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            area.draw_text(
                "grit 1.5 K",
                &TextStyle::from((FONT_FAMILY, 30).into_font()).color(&BLACK),
                (10, 10),
            )
            .unwrap();
            area.present().unwrap();
        }
        let inked = pixels.chunks(3).filter(|p| p[0] < 128).count();
        assert!(inked > 100, "{inked} inked pixels");
    }

    #[test]
    fn out_folder_is_created_and_used() {
        let dir = TempDir::new("out");
        let file = dir.0.join("coupled.nc");
        write_file(&file, &["heat_into"]);
        let out = dir.0.join("figures/sub");
        let report = plot(&file, Some(&out)).unwrap();
        assert_eq!(report.written, [out.join("coupled_heat_partition.png")]);
        assert!(report.written[0].is_file());
        // The missing temperature profile and friction are reported as skipped.
        assert_eq!(report.skipped.len(), 2, "{:?}", report.skipped);
        assert!(report.skipped[0].contains("`temperature_profile`"));
        assert!(report.skipped[1].contains("`friction_coefficient`"));
    }

    #[test]
    fn heat_fractions_of_a_synthetic_file() {
        let dir = TempDir::new("fractions");
        let file = dir.0.join("run.nc");
        write_file(&file, ALL);
        let traj = Trajectory::open(&file).unwrap();
        let time = traj.time().unwrap();
        let heat_into = traj.series("heat_into").unwrap();
        assert_eq!(heat_into.labels, ["lower_body", "upper_body"]);
        assert_eq!(heat_into.units, "J");
        assert_eq!(time.units, "ms");

        let fractions = heat_fractions(&time.column(0), &heat_into.rows);
        // The first two frames have no heat yet and are left out.
        assert_eq!(fractions.len(), FRAMES - 2);
        for (k, (t, fr)) in fractions.iter().enumerate() {
            assert_eq!(*t, DT * (k + 2) as f64);
            assert_eq!(fr.len(), 2);
            assert!((fr[0] - 0.75).abs() < 1e-12, "{fr:?}");
            assert!((fr[1] - 0.25).abs() < 1e-12, "{fr:?}");
        }

        let fluxes = heat_fluxes(&time.column(0), &heat_into.rows);
        assert_eq!(fluxes.len(), FRAMES - 1);
        // Frame 1 -> 2: 1 J and 1/3 J in 0.5 ms.
        assert!((fluxes[1].0 - 0.75).abs() < 1e-12);
        assert!((fluxes[1].1[0] - 2.0).abs() < 1e-12);
        assert!((fluxes[1].1[1] - 2.0 / 3.0).abs() < 1e-12);
        // Then 2 J per frame into the lower body: 4 J/ms.
        for (_, rate) in &fluxes[2..] {
            assert!((rate[0] - 4.0).abs() < 1e-12, "{rate:?}");
            assert!((rate[1] - 4.0 / 3.0).abs() < 1e-12, "{rate:?}");
        }
    }

    #[test]
    fn heat_fractions_by_hand() {
        let time = [0.0, 1.0, 2.0, 3.0];
        let heat = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 3.0, -2.0],
            vec![0.1, 0.2, 0.7],
            vec![f64::NAN, 1.0, 1.0],
        ];
        let fr = heat_fractions(&time, &heat);
        assert_eq!(fr.len(), 2);
        assert_eq!(fr[0].0, 1.0);
        for (got, want) in fr[0].1.iter().zip([0.5, 1.5, -1.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        for (got, want) in fr[1].1.iter().zip([0.1, 0.2, 0.7]) {
            assert!((got - want).abs() < 1e-12);
        }
        // A repeated time gives no flux point.
        let fl = heat_fluxes(&[0.0, 1.0, 1.0, 3.0], &heat);
        assert_eq!(fl.len(), 2);
        assert_eq!(fl[0].0, 0.5);
        assert_eq!(fl[1].0, 2.0);
    }

    #[test]
    fn picks_about_five_frames_including_the_last() {
        assert_eq!(pick_frames(10, 5), [0, 2, 5, 7, 9]);
        assert_eq!(pick_frames(101, 5), [0, 25, 50, 75, 100]);
        assert_eq!(pick_frames(3, 5), [0, 1, 2]);
        assert_eq!(pick_frames(1, 5), [0]);
        assert!(pick_frames(0, 5).is_empty());
    }

    #[test]
    fn refuses_a_mechanics_only_file() {
        let dir = TempDir::new("mech");
        let file = dir.0.join("mech.nc");
        write_file(&file, &["friction_coefficient"]);
        let msg = plot(&file, None).unwrap_err();
        assert!(msg.contains(&file.display().to_string()), "{msg}");
        assert!(msg.contains("`temperature_profile`"), "{msg}");
        assert!(msg.contains("`heat_into`"), "{msg}");
        assert!(msg.contains("coupled"), "{msg}");
        assert!(msg.contains("mechanics-only"), "{msg}");
        assert_eq!(dir.files(), ["mech.nc"], "nothing written");
    }

    #[test]
    fn refuses_missing_and_unreadable_files() {
        let dir = TempDir::new("missing");
        let file = dir.0.join("absent.nc");
        let msg = plot(&file, None).unwrap_err();
        assert!(
            msg.contains("absent.nc") && msg.contains("no such file"),
            "{msg}"
        );

        let junk = dir.0.join("junk.nc");
        std::fs::write(&junk, b"not a netcdf file").unwrap();
        let msg = plot(&junk, None).unwrap_err();
        assert!(msg.contains("junk.nc") && msg.contains("NetCDF"), "{msg}");

        let msg = plot(&dir.0, None).unwrap_err();
        assert!(msg.contains("folder"), "{msg}");
        assert_eq!(dir.files(), ["junk.nc"]);
    }

    #[test]
    fn atomic_write_leaves_nothing_on_error() {
        let dir = TempDir::new("atomic");
        // The target is a non-empty folder: the rename fails.
        let target = dir.0.join("fig.png");
        std::fs::create_dir_all(target.join("inner")).unwrap();
        let msg = write_atomically(&target, b"png").unwrap_err();
        assert!(msg.contains("cannot write"), "{msg}");
        assert_eq!(dir.files(), ["fig.png"]);
        assert!(target.is_dir());
    }

    #[test]
    fn formats_numbers_and_labels() {
        assert_eq!(number(0.0), "0");
        assert_eq!(number(300.0), "300");
        assert_eq!(number(0.125), "0.125");
        assert_eq!(number(1.5e-4), "1.5e-4");
        assert_eq!(number(2.0e6), "2e6");
        assert_eq!(number(-12.34567), "-12.35");
        assert_eq!(axis_label("time", "ms"), "time (ms)");
        assert_eq!(
            axis_label("friction coefficient", "1"),
            "friction coefficient"
        );
        assert_eq!(default_labels("mu", 1), ["mu"]);
        assert_eq!(default_labels("q", 2), ["q[0]", "q[1]"]);
    }
}
