//! The outputs of a study: the table on stdout, the CSV and the Pareto plot
//! (error against wall time, both axes logarithmic).

use std::path::Path;

use plotters::prelude::*;

use super::knob::{Knob, Setting};
use crate::plot::chart::{color, draw_empty, draw_legend, draw_mesh};
use crate::plot::render::{FONT_FAMILY, drawing, register_font, render_with};
use crate::plot::{Area, PlotError};
use crate::scene::StudyResult;

/// One line of the study's outputs.
pub struct Row {
    /// The setting's number (from 1), or `ref` for a reference run apart.
    pub label: String,
    pub setting: Setting,
    pub is_reference: bool,
    pub outcome: Outcome,
}

/// How a run went.
pub enum Outcome {
    Done(RunRecord),
    /// The run stopped with this message (a setting that blows up is a result too).
    Failed(String),
}

/// What a study keeps of one run.
pub struct RunRecord {
    pub steps: u64,
    /// Simulated time at the end.
    pub time: f64,
    pub wall: f64,
    /// Particle-steps per second.
    pub rate: f64,
    /// The value of each result, and its error against the reference.
    pub values: Vec<f64>,
    pub errors: Vec<f64>,
}

/// Pixel size of the Pareto plot.
pub const SIZE: (u32, u32) = (1000, 700);

/// An error for the table: 3 significant digits, `n/a` when not comparable.
fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        "n/a".into()
    }
}

/// The setting's number, `*` marking the reference.
fn label(row: &Row) -> String {
    format!("{}{}", row.label, if row.is_reference { "*" } else { "" })
}

/// The table printed on stdout: one line per setting, the knobs' values,
/// steps, wall time, particle-steps per second and the error in each result.
pub fn table(knobs: &[Knob], results: &[StudyResult], rows: &[Row]) -> String {
    let mut head: Vec<String> = vec!["#".into()];
    head.extend(knobs.iter().map(|k| k.name.clone()));
    head.extend(["steps", "wall s", "p-steps/s"].map(String::from));
    head.extend(results.iter().map(|r| r.name().to_string()));
    let mut lines: Vec<Vec<String>> = vec![head];
    for row in rows {
        let mut cells = vec![label(row)];
        cells.extend(row.setting.0.iter().map(|v| v.text.clone()));
        match &row.outcome {
            Outcome::Done(r) => {
                cells.push(r.steps.to_string());
                cells.push(format!("{:.2}", r.wall));
                cells.push(format!("{:.3e}", r.rate));
                cells.extend(r.errors.iter().map(|&e| short(e)));
            }
            Outcome::Failed(why) => cells.push(format!("failed: {why}")),
        }
        lines.push(cells);
    }
    let columns = lines.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..columns)
        .map(|c| {
            lines
                .iter()
                .filter(|l| l.len() > c + 1 || (l.len() == columns))
                .filter_map(|l| l.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    lines
        .iter()
        .map(|l| {
            l.iter()
                .enumerate()
                .map(|(c, s)| format!("{s:<w$}", w = width[c]))
                .collect::<Vec<_>>()
                .join("  ")
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A number for the CSV: shortest round-trip form, empty when not finite.
fn value(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// The CSV: `setting, reference, <knobs>, status, steps, time, wall_seconds,
/// particle_steps_per_second`, then `<result>_value, <result>_error` per
/// result; one row per setting (and one for a reference run apart).
pub fn csv(knobs: &[Knob], results: &[StudyResult], rows: &[Row]) -> String {
    let mut head: Vec<String> = vec!["setting".into(), "reference".into()];
    head.extend(knobs.iter().map(|k| k.name.clone()));
    head.extend(
        [
            "status",
            "steps",
            "time",
            "wall_seconds",
            "particle_steps_per_second",
        ]
        .map(String::from),
    );
    for r in results {
        head.push(format!("{}_value", r.name()));
        head.push(format!("{}_error", r.name()));
    }
    let mut text = head.iter().map(|h| field(h)).collect::<Vec<_>>().join(",") + "\n";
    for row in rows {
        let mut cells = vec![row.label.clone(), u8::from(row.is_reference).to_string()];
        cells.extend(row.setting.0.iter().map(|v| v.text.clone()));
        match &row.outcome {
            Outcome::Done(r) => {
                cells.push("ok".into());
                cells.push(r.steps.to_string());
                cells.extend([r.time, r.wall, r.rate].map(value));
                for (v, e) in r.values.iter().zip(&r.errors) {
                    cells.push(value(*v));
                    cells.push(value(*e));
                }
            }
            Outcome::Failed(why) => {
                cells.push(format!("failed: {why}"));
                cells.extend(std::iter::repeat_n(String::new(), 4 + 2 * results.len()));
            }
        }
        text += &(cells.iter().map(|c| field(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    text
}

/// The points of result `k` that a log–log plot can show: (wall time, error,
/// setting label), errors finite and > 0.
fn points(rows: &[Row], k: usize) -> Vec<(f64, f64, String)> {
    rows.iter()
        .filter_map(|row| match &row.outcome {
            Outcome::Done(r) => {
                let e = r.errors[k];
                (e.is_finite() && e > 0.0 && r.wall > 0.0).then(|| (r.wall, e, label(row)))
            }
            Outcome::Failed(_) => None,
        })
        .collect()
}

/// The Pareto front of (cost, error) points: those no cheaper point beats in
/// error, by increasing cost.
pub fn front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut best = f64::INFINITY;
    sorted
        .into_iter()
        .filter(|p| {
            let keep = p.1 < best;
            best = best.min(p.1);
            keep
        })
        .collect()
}

/// Writes the Pareto plot to `path`: per result, every setting's error against
/// its wall time (dots labelled with the setting number) and the front as a
/// line; the reference (error 0) cannot be drawn on a log axis.
pub fn pareto(
    path: &Path,
    title: &str,
    results: &[StudyResult],
    rows: &[Row],
) -> Result<(), PlotError> {
    register_font()?;
    render_with(SIZE, path, |area| draw(area, title, results, rows)).map_err(|e| e.at(path))
}

fn draw(
    area: &Area<'_>,
    title: &str,
    results: &[StudyResult],
    rows: &[Row],
) -> Result<(), PlotError> {
    let all: Vec<Vec<(f64, f64, String)>> = (0..results.len()).map(|k| points(rows, k)).collect();
    let xs = all.iter().flatten().map(|p| p.0);
    let ys = all.iter().flatten().map(|p| p.1);
    let range = |v: Vec<f64>| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(0.0, f64::max);
        (lo.is_finite() && hi > 0.0).then(|| (lo / 1.5, hi * 1.5))
    };
    let title = format!("{title}: error against cost");
    let (Some(x), Some(y)) = (range(xs.collect()), range(ys.collect())) else {
        return draw_empty(area, &title, "no error above 0 to show");
    };
    // a decade above for the legend
    let y = (y.0, y.1 * 10f64.powf(0.4 * (y.1 / y.0).log10().max(1.0)));
    let mut chart = ChartBuilder::on(area)
        .caption(&title, (FONT_FAMILY, 24))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
        .map_err(drawing)?;
    let y_label = if results.contains(&StudyResult::EnergyBalance) {
        "error against the reference (energy_balance: own residual)"
    } else {
        "error against the reference"
    };
    draw_mesh(&mut chart, "wall time (s)", y_label)?;
    let text = TextStyle::from((FONT_FAMILY, 13).into_font()).color(&BLACK);
    for (k, (r, pts)) in results.iter().zip(&all).enumerate() {
        if pts.is_empty() {
            continue;
        }
        let c = color(k);
        let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
        chart
            .draw_series(LineSeries::new(front(&xy), c.stroke_width(2)))
            .map_err(drawing)?
            .label(r.name())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        chart
            .draw_series(pts.iter().map(|p| {
                EmptyElement::at((p.0, p.1))
                    + Circle::new((0, 0), 4, c.filled())
                    + Text::new(p.2.clone(), (6, -16), text.clone())
            }))
            .map_err(drawing)?;
    }
    draw_legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_the_points_no_cheaper_one_beats() {
        let f = front(&[(3.0, 0.1), (1.0, 1.0), (2.0, 2.0), (4.0, 0.1), (5.0, 0.01)]);
        assert_eq!(f, vec![(1.0, 1.0), (3.0, 0.1), (5.0, 0.01)]);
    }

    fn row(label: &str, wall: f64, errors: Vec<f64>) -> Row {
        Row {
            label: label.into(),
            setting: super::super::knob::Setting(vec![super::super::knob::KnobValue::parse("0.1")]),
            is_reference: label == "1",
            outcome: Outcome::Done(super::super::RunRecord {
                steps: 10,
                time: 1.0,
                wall,
                rate: 1.0,
                values: errors.clone(),
                errors,
            }),
        }
    }

    #[test]
    fn table_csv_and_plot_of_a_study() {
        let knobs = vec![Knob::parse("step_fraction=0.1,0.2").unwrap()];
        let results = [StudyResult::Friction];
        let mut rows = vec![row("1", 2.0, vec![0.0]), row("2", 1.0, vec![0.01])];
        rows.push(Row {
            outcome: Outcome::Failed("went non-finite, at step 3".into()),
            ..row("3", 0.0, vec![])
        });
        let t = table(&knobs, &results, &rows);
        assert!(t.lines().nth(1).unwrap().starts_with("1*  0.1"), "{t}");
        assert!(t.contains("failed: went non-finite"), "{t}");
        let c = csv(&knobs, &results, &rows);
        let lines: Vec<&str> = c.lines().collect();
        assert_eq!(
            lines[0],
            "setting,reference,step_fraction,status,steps,time,wall_seconds,particle_steps_per_second,friction_value,friction_error"
        );
        assert_eq!(
            lines[3],
            "3,0,0.1,\"failed: went non-finite, at step 3\",,,,,,"
        );
        let dir = std::env::temp_dir().join(format!("grit-study-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // with one error above 0, and with none (the panel says so)
        for (name, rows) in [("some.png", &rows[..]), ("none.png", &rows[..1])] {
            pareto(&dir.join(name), "t", &results, rows).unwrap();
            let png = std::fs::read(dir.join(name)).unwrap();
            assert!(png.starts_with(b"\x89PNG"), "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_fields_are_quoted() {
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(value(f64::NAN), "");
    }
}
