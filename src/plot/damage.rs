//! `grit plot --compare A.nc B.nc ... --out FILE.png`: the broken-joint
//! profiles of several runs on one figure (paper Fig. 3), each with its
//! exponential fit as a dashed line and λ in the legend.
//!
//! Each trajectory must hold the `[damage]` series `broken_bonds_by_depth` and
//! `damage_depth` (src/probes/damage.rs); the last frame of each is drawn. The y axis
//! is logarithmic (an exponential decay is a straight line), so empty bins are
//! not drawn.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::chart::{color, draw_legend, draw_mesh};
use super::error::PlotError;
use super::figure::Area;
use super::render::{FONT_FAMILY, drawing, register_font, render_with};
use crate::output::trajectory::Trajectory;
use crate::probes::damage::fit_exponential;

/// Pixel size of the figure.
pub const SIZE: (u32, u32) = (1000, 700);

/// One run's profile, as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub label: String,
    /// Bin centres (mean radii) and broken joints per bin, last frame.
    pub depth: Vec<f64>,
    pub count: Vec<f64>,
}

/// Reads the last frame's profile of `path`; the label is the file's title
/// (its stem when it has none).
pub fn read_profile(path: &Path) -> Result<Profile, PlotError> {
    let traj = Trajectory::open(path)?;
    for name in ["broken_bonds_by_depth", "damage_depth"] {
        if !traj.has(name) {
            return Err(PlotError::NoDamage {
                path: path.to_path_buf(),
                variable: name,
            });
        }
    }
    let count = traj.series("broken_bonds_by_depth")?;
    let depth = traj.series("damage_depth")?;
    if count.width() != depth.width() {
        return Err(PlotError::Bins {
            first: "broken_bonds_by_depth",
            first_bins: count.width(),
            second: "damage_depth",
            second_bins: depth.width(),
        }
        .at(path));
    }
    let last = traj.frames() - 1;
    let label = traj.title().filter(|t| !t.is_empty()).unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    Ok(Profile {
        label,
        depth: depth.rows[last].clone(),
        count: count.rows[last].clone(),
    })
}

/// `grit plot --compare FILES [--out PNG]`: draws the figure; returns its
/// path (default: `damage_compare.png` beside the first file).
pub fn run(files: &[PathBuf], out: Option<&Path>) -> Result<PathBuf, PlotError> {
    let out = match out {
        Some(p) => p.to_path_buf(),
        None => files
            .first()
            .and_then(|f| f.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .join("damage_compare.png"),
    };
    write(files, &out)?;
    Ok(out)
}

/// Reads every file (refusing the first that lacks the profile), then writes
/// the figure to `out` (a temporary file renamed: nothing is left on error).
pub fn write(files: &[PathBuf], out: &Path) -> Result<(), PlotError> {
    if files.is_empty() {
        return Err(PlotError::NoTrajectory {
            option: "--compare",
        });
    }
    if out.extension().and_then(|e| e.to_str()) != Some("png") {
        return Err(PlotError::NotPng {
            path: out.to_path_buf(),
        });
    }
    let profiles = files
        .iter()
        .map(|f| read_profile(f))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(dir) = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
    {
        crate::paths::create_dir(dir)?;
    }
    register_font()?;
    render_with(SIZE, out, |area| draw(&profiles, area)).map_err(|e| e.at(out))
}

/// The legend text of one profile: its label and the fitted λ, or why there is none.
pub fn legend(p: &Profile) -> String {
    match fit_exponential(&p.depth, &p.count) {
        Ok(f) => format!(
            "{}: λ = {:.2} mean radii (R² = {:.2})",
            p.label, f.decay_length, f.r_squared
        ),
        Err(_) => format!("{}: no fit", p.label),
    }
}

/// The (depth, count) points of the non-empty bins: those a log axis can show.
fn nonzero(p: &Profile) -> Vec<(f64, f64)> {
    p.depth
        .iter()
        .zip(&p.count)
        .filter(|(d, n)| d.is_finite() && n.is_finite() && **n > 0.0)
        .map(|(&d, &n)| (d, n))
        .collect()
}

/// Draws the profiles (solid lines with dots) and their fits (dashed).
pub fn draw(profiles: &[Profile], area: &Area<'_>) -> Result<(), PlotError> {
    let x_max = profiles
        .iter()
        .flat_map(|p| p.depth.iter().copied())
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    let bin = profiles
        .iter()
        .filter_map(|p| match p.depth.as_slice() {
            [a, b, ..] => Some(b - a),
            _ => None,
        })
        .fold(0.0, f64::max);
    let x_max = x_max + 0.5 * bin;
    let y_max = profiles
        .iter()
        .flat_map(|p| nonzero(p).into_iter().map(|q| q.1))
        .fold(0.0, f64::max);
    let title = "Broken joints through the thickness";
    if y_max <= 0.0 || x_max <= 0.0 {
        area.titled(title, (FONT_FAMILY, 24)).map_err(drawing)?;
        let (w, h) = area.dim_in_pixel();
        area.draw_text(
            "no broken joint to show",
            &TextStyle::from((FONT_FAMILY, 18).into_font()).color(&BLACK),
            (w as i32 / 2 - 100, h as i32 / 2),
        )
        .map_err(drawing)?;
        return Ok(());
    }
    // Room for the legend above the highest point: a decade and a half.
    let (y_lo, y_hi) = (0.5, y_max * 30.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT_FAMILY, 24))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..x_max, (y_lo..y_hi).log_scale())
        .map_err(drawing)?;
    draw_mesh(
        &mut chart,
        "depth below the surface / mean radius",
        "broken joints per bin",
    )?;
    for (k, p) in profiles.iter().enumerate() {
        let c = color(k);
        let points = nonzero(p);
        chart
            .draw_series(LineSeries::new(points.clone(), c.stroke_width(2)))
            .map_err(drawing)?
            .label(legend(p))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        chart
            .draw_series(points.iter().map(|&q| Circle::new(q, 3, c.filled())))
            .map_err(drawing)?;
        if let Ok(f) = fit_exponential(&p.depth, &p.count) {
            // over the bins the fit used: the fullest to the deepest non-empty
            let start = p.depth[f.first_bin];
            let end = points.last().map_or(start, |q| q.0);
            let line: Vec<(f64, f64)> = (0..=50)
                .map(|i| start + (end - start) * i as f64 / 50.0)
                .map(|d| (d, f.amplitude * (-d / f.decay_length).exp()))
                .filter(|&(_, n)| n >= y_lo && n <= y_hi)
                .collect();
            chart
                .draw_series(DashedLineSeries::new(line, 8, 6, c.stroke_width(2)))
                .map_err(drawing)?;
        }
    }
    draw_legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(label: &str, lambda: f64) -> Profile {
        let depth: Vec<f64> = (0..12).map(|k| k as f64 + 0.5).collect();
        let count = depth
            .iter()
            .map(|d| (200.0 * (-d / lambda).exp()).round())
            .collect();
        Profile {
            label: label.into(),
            depth,
            count,
        }
    }

    #[test]
    fn the_legend_gives_each_decay_length_or_says_there_is_none() {
        let p = profile("DiscreteBig", 2.0);
        let lambda = fit_exponential(&p.depth, &p.count).unwrap().decay_length;
        assert!((lambda - 2.0).abs() < 0.1, "{lambda}");
        assert_eq!(
            legend(&p),
            format!("DiscreteBig: λ = {lambda:.2} mean radii (R² = 1.00)")
        );
        let flat = Profile {
            count: vec![0.0; 12],
            ..profile("empty", 1.0)
        };
        assert_eq!(legend(&flat), "empty: no fit");
    }

    #[test]
    fn draws_one_colour_per_profile_and_the_axes() {
        register_font().unwrap();
        let dir = std::env::temp_dir().join(format!("grit-damage-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("fig.png");
        let profiles = [profile("a", 1.5), profile("b", 3.0), profile("c", 6.0)];
        render_with(SIZE, &path, |area| draw(&profiles, area)).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), SIZE);
        for k in 0..3 {
            let c = color(k);
            let n = img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count();
            assert!(n > 300, "{n} pixels of colour {k}");
        }
        let c = color(3);
        assert_eq!(img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count(), 0);
        // nothing to show: a note instead of axes, still a figure
        render_with(SIZE, &path, |area| {
            draw(
                &[Profile {
                    count: vec![0.0; 12],
                    ..profile("e", 1.0)
                }],
                area,
            )
        })
        .unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
        assert!(dark > 100, "{dark}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
