//! Chart helpers every figure uses: line charts with a legend, axis labels,
//! tick numbers and the colour palette.

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor;

use super::error::PlotError;
use super::figure::Area;
use super::render::{FONT_FAMILY, drawing};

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

/// A tick of an axis whose ticks are `step` apart: [`number`] when its four
/// significant digits tell the ticks apart, else with the decimals that do
/// (300.0015, 300.002, … over a span of 0.003).
pub fn tick_number(v: f64, step: f64) -> String {
    if !(step > 0.0 && step.is_finite()) || step >= 1e-2 * v.abs() {
        return number(v);
    }
    let decimals = ((-step.log10()).ceil().max(0.0) as usize + 1).min(15);
    format!("{v:.decimals$}")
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
) -> Result<(), PlotError> {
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
            // a single point would draw nothing as a line: a dot
            let drawn = if let [point] = run[..] {
                chart
                    .draw_series(std::iter::once(Circle::new(point, 6, line.color.filled())))
                    .map_err(drawing)?
            } else {
                chart
                    .draw_series(LineSeries::new(run, style))
                    .map_err(drawing)?
            };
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
pub fn draw_empty(area: &Area<'_>, title: &str, message: &str) -> Result<(), PlotError> {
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

/// Ticks per axis of [`draw_mesh`] (plotters' own default).
const MESH_LABELS: usize = 10;

/// The axes of every chart here: labels, tick format, fonts and grid.
pub fn draw_mesh<X, Y>(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<X, Y>>,
    x_label: &str,
    y_label: &str,
) -> Result<(), PlotError>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    // plotters puts up to MESH_LABELS ticks on an axis: their step is at
    // least span / MESH_LABELS.
    let step = |r: std::ops::Range<f64>| (r.end - r.start) / MESH_LABELS as f64;
    let (x_step, y_step) = (step(chart.x_range()), step(chart.y_range()));
    let x_tick = |v: &f64| tick_number(*v, x_step);
    let y_tick = |v: &f64| tick_number(*v, y_step);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(MESH_LABELS)
        .y_labels(MESH_LABELS)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .label_style((FONT_FAMILY, 15))
        .axis_desc_style((FONT_FAMILY, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(drawing)
}

/// The legend of every chart here, upper right on a light box.
pub fn draw_legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
) -> Result<(), PlotError>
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

/// Where a horizontal colour bar goes: the bar from `x0` to the area's width
/// less 120 px between `y0` and `y1`; its `label` at (`label_x`, `y0` + 2)
/// in `label_size` points.
pub struct ColorBar<'a> {
    pub x0: i32,
    pub y0: i32,
    pub y1: i32,
    pub label: &'a str,
    pub label_x: i32,
    pub label_size: u32,
}

/// Draws `bar` on the viridis scale with five ticks below it, tick `k` of
/// value v (over `range`) reading `tick(k, v)`.
pub fn draw_color_bar(
    area: &Area<'_>,
    bar: &ColorBar<'_>,
    range: (f64, f64),
    tick: impl Fn(usize, f64) -> String,
) -> Result<(), PlotError> {
    let (w, _) = area.dim_in_pixel();
    let (x0, x1) = (bar.x0, w as i32 - 120);
    let span = (x1 - x0).max(1);
    for x in x0..x1 {
        let c = ViridisRGB.get_color_normalized(f64::from(x - x0), 0.0, f64::from(span));
        area.draw(&Rectangle::new([(x, bar.y0), (x + 1, bar.y1)], c.filled()))
            .map_err(drawing)?;
    }
    let style = TextStyle::from((FONT_FAMILY, 16).into_font())
        .color(&BLACK)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Top,
        ));
    for k in 0..5 {
        let s = k as f64 / 4.0;
        let x = x0 + (s * f64::from(span)).round() as i32;
        let v = range.0 + s * (range.1 - range.0);
        area.draw_text(&tick(k, v), &style, (x, bar.y1 + 4))
            .map_err(drawing)?;
    }
    let text = TextStyle::from((FONT_FAMILY, bar.label_size).into_font()).color(&BLACK);
    area.draw_text(bar.label, &text, (bar.label_x, bar.y0 + 2))
        .map_err(drawing)?;
    Ok(())
}
