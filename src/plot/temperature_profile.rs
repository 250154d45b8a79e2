//! `<stem>_temperature_profile.png`: the temperature across the contact at
//! about five frames.

use super::chart::{Line, axis_label, color, draw_lines, number, pick_frames};
use super::error::PlotError;
use super::figure::{Area, Figure};
use crate::output::trajectory::Trajectory;

/// Number of frames drawn in the temperature-profile figure.
pub const PROFILE_FRAMES: usize = 5;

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
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
        let time = traj.time()?;
        let temp = traj.series("temperature_profile")?;
        let pos = traj.series("profile_position")?;
        if temp.width() != pos.width() {
            return Err(PlotError::Bins {
                first: "temperature_profile",
                first_bins: temp.width(),
                second: "profile_position",
                second_bins: pos.width(),
            });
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
