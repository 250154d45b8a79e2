//! `<stem>_friction.png`: the friction coefficient against time.

use super::chart::{Line, axis_label, color, draw_lines};
use super::error::PlotError;
use super::figure::{Area, Figure};
use crate::output::trajectory::Trajectory;

/// `<stem>_friction.png`: the friction coefficient against time.
pub struct Friction;

impl Figure for Friction {
    fn name(&self) -> &'static str {
        "friction"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["friction_coefficient"]
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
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
