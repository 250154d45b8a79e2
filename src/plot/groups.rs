//! `<stem>_groups.png`: the contact and joint force on each group and wall,
//! and its displacement, against time (every run writes `group_force` and
//! `group_displacement`; a scene with `[[wall]]` also `wall_force` and
//! `wall_displacement`).

use super::chart::{Line, axis_label, color, draw_lines};
use super::error::PlotError;
use super::figure::{Area, Figure};
use crate::output::trajectory::{Series, Trajectory};

/// The bodies whose series are drawn: `(series, columns from, suffix of the
/// label)`. Group 0 is the free particles, not a body: left out.
fn bodies(traj: &Trajectory, force: &str) -> Vec<(&'static str, usize, &'static str)> {
    let mut out = Vec::new();
    if force == "force" {
        out.push(("group_force", 3, ""));
        if traj.has("wall_force") {
            out.push(("wall_force", 0, " (wall)"));
        }
    } else {
        out.push(("group_displacement", 3, ""));
        if traj.has("wall_displacement") {
            out.push(("wall_displacement", 0, " (wall)"));
        }
    }
    out
}

/// The lines of a panel: every column (from `from`) of each series that is
/// not 0 at every frame, each body and axis in its own colour (the same in
/// both panels); if every column is 0, all of them.
pub fn body_lines(t: &[f64], series: &[(Series, usize, &str)]) -> Vec<Line> {
    let mut lines = Vec::new();
    let mut zero = Vec::new();
    let mut k = 0;
    for (s, from, suffix) in series {
        for c in *from..s.width() {
            let column = s.column(c);
            let line = Line {
                label: format!("{}{suffix}", s.labels[c]),
                color: color(k),
                points: t.iter().copied().zip(column.iter().copied()).collect(),
            };
            k += 1;
            if column.iter().all(|&v| v == 0.0) {
                zero.push(line);
            } else {
                lines.push(line);
            }
        }
    }
    if lines.is_empty() { zero } else { lines }
}

/// `<stem>_groups.png`: top, the force on each group and wall (its
/// non-zero components); bottom, their displacements since the start.
pub struct GroupForces;

impl Figure for GroupForces {
    fn name(&self) -> &'static str {
        "groups"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["group_force", "group_displacement"]
    }
    fn size(&self) -> (u32, u32) {
        (1000, 1100)
    }
    fn applies(&self, _traj: &Trajectory) -> bool {
        true
    }
    fn skip(&self, traj: &Trajectory) -> Option<String> {
        let groups = traj.series("group_force").map_or(0, |s| s.width() / 3);
        (groups <= 1 && !traj.has("wall_force"))
            .then(|| "the run has no group beyond the free particles and no wall".to_string())
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
        let time = traj.time()?;
        let t = time.column(0);
        let read = |which: &str| -> Result<Vec<(Series, usize, &'static str)>, PlotError> {
            bodies(traj, which)
                .into_iter()
                .map(|(name, from, suffix)| Ok((traj.series(name)?, from, suffix)))
                .collect()
        };
        let (force, moved) = (read("force")?, read("displacement")?);
        let units = |s: &[(Series, usize, &str)]| s.first().map(|f| f.0.units.clone());
        let panels = area.split_evenly((2, 1));
        let time_label = axis_label("time", &time.units);
        draw_lines(
            &panels[0],
            "Contact and joint force on each group and wall",
            &time_label,
            &axis_label("force", &units(&force).unwrap_or_default()),
            &body_lines(&t, &force),
            &[0.0],
        )?;
        draw_lines(
            &panels[1],
            "Displacement of each group and wall since the start",
            &time_label,
            &axis_label("displacement", &units(&moved).unwrap_or_default()),
            &body_lines(&t, &moved),
            &[0.0],
        )
    }
}
