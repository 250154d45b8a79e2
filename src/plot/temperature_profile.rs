//! `<stem>_temperature_profile.png`: the temperature profile along the
//! scene's profile axis at about five frames, titled from the file.

use super::chart::{Line, axis_label, color, draw_lines, number, pick_frames};
use super::error::PlotError;
use super::figure::{Area, Figure};
use crate::output::trajectory::Trajectory;

/// Number of frames drawn in the temperature-profile figure.
pub const PROFILE_FRAMES: usize = 5;

/// The title of the profile panel, from what the file says: the axis of the
/// profile (the end of the `long_name` of `temperature_profile`, "… along
/// z") and the run's `title` (the scene's). "Temperature along z: a bed
/// settled, then heated from below"; "Temperature profile" when the file
/// names no axis.
pub fn profile_title(long_name: Option<&str>, title: Option<&str>) -> String {
    let axis = long_name
        .and_then(|l| l.rsplit_once(" along "))
        .map(|(_, a)| a.trim())
        .filter(|a| ["x", "y", "z"].contains(a));
    let what = match axis {
        Some(a) => format!("Temperature along {a}"),
        None => "Temperature profile".to_string(),
    };
    match title.map(str::trim) {
        Some(t) if !t.is_empty() => {
            // a caption of 24 px fits about 70 characters in 1000 px
            let room = TITLE_CHARS.saturating_sub(what.chars().count() + 2);
            let t: String = if t.chars().count() > room {
                let cut: String = t.chars().take(room.saturating_sub(1)).collect();
                format!("{}…", cut.trim_end())
            } else {
                t.to_string()
            };
            format!("{what}: {t}")
        }
        _ => what,
    }
}

/// Characters of the longest profile title.
const TITLE_CHARS: usize = 70;

/// `<stem>_temperature_profile.png`: mean particle temperature in the bins
/// along the profile axis against the bins' position, at about five frames; below
/// it (when the file has it) the mean dissipated power per bin since the start.
pub struct TemperatureProfile;

impl Figure for TemperatureProfile {
    fn name(&self) -> &'static str {
        "temperature_profile"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["temperature_profile", "profile_position"]
    }
    fn size(&self) -> (u32, u32) {
        (1000, 1100)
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
        let frames = pick_frames(traj.frames(), PROFILE_FRAMES);
        // one line per picked frame (at t > 0 when `after_start`) of the
        // bin values `value(frame, bin)` against the bin centres
        let lines = |after_start: bool, value: &dyn Fn(usize, usize) -> f64| -> Vec<Line> {
            frames
                .iter()
                .enumerate()
                .filter(|&(_, &f)| !after_start || time.rows[f][0] > 0.0)
                .map(|(k, &f)| Line {
                    label: format!("t = {} {}", number(time.rows[f][0]), time.units),
                    color: color(k),
                    points: pos.rows[f]
                        .iter()
                        .enumerate()
                        .map(|(b, &x)| (x, value(f, b)))
                        .collect(),
                })
                .collect()
        };
        let position = axis_label("position", &pos.units);
        // files since 2026-12-21 also hold where the heat is released
        let heat = if traj.has("dissipation_profile") {
            Some(traj.series("dissipation_profile")?)
        } else {
            None
        };
        let panels = area.split_evenly((if heat.is_some() { 2 } else { 1 }, 1));
        let title = profile_title(
            traj.long_name("temperature_profile").as_deref(),
            traj.title().as_deref(),
        );
        draw_lines(
            &panels[0],
            &title,
            &position,
            &axis_label("temperature", &temp.units),
            &lines(false, &|f, b| temp.rows[f][b]),
            &[],
        )?;
        let Some(heat) = heat else {
            return Ok(());
        };
        draw_lines(
            &panels[1],
            "Where the heat is released: mean dissipated power since the start, per bin",
            &position,
            &axis_label(
                "dissipated power per bin",
                &super::heat_partition::power_units(&heat.units, &time.units),
            ),
            &lines(true, &|f, b| heat.rows[f][b] / time.rows[f][0]),
            &[0.0],
        )
    }
}
