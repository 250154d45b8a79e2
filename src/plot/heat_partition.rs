//! `<stem>_heat_partition.png`: the share of the conducted heat that went
//! into each monitored set, and the heat flow rate into each.

use super::chart::{Line, axis_label, color, draw_lines};
use super::error::PlotError;
use super::figure::{Area, Figure};
use crate::output::trajectory::Trajectory;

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

/// `<stem>_heat_partition.png`: top, the fraction of the conducted heat that went
/// into each monitored set; bottom, the heat flow rate into each set.
pub struct HeatPartition;

/// The unit of an energy per time: W (W/m in 2D) for SI's J (J/m).
pub(super) fn power_units(energy: &str, time: &str) -> String {
    match (energy, time) {
        ("", _) | (_, "") => String::new(),
        ("J", "s") => "W".into(),
        (e, "s") if e.starts_with("J/") => format!("W/{}", &e[2..]),
        (e, t) => format!("({e})/{t}"),
    }
}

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
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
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
        draw_lines(
            &panels[1],
            "Heat flow rate into each set",
            &time_label,
            &axis_label("heat flow rate", &power_units(&heat.units, &time.units)),
            &lines(&heat_fluxes(&t, &heat.rows)),
            &[0.0],
        )
    }
}
