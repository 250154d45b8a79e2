//! `<stem>_particles.png`: the particles of any run (mechanics-only, coupled,
//! cutting; 2D or 3D) at four frames, coloured by a field chosen with
//! `grit plot --color-by` (docs/plot.md). 3D runs are projected onto the
//! x–z plane (seen from −y: the particles nearest the viewer drawn last).

use plotters::prelude::*;

use super::chart::{ColorBar, color, draw_color_bar, number, pick_frames, tick_number};
use super::cutting::{FRAMES, draw_discs_with};
use super::error::PlotError;
use super::figure::{Area, Figure, Options};
use super::render::{FONT_FAMILY, drawing};
use crate::output::trajectory::{Particles, ReadError, Trajectory};
use crate::probes::cutting::{DETACHED, FIBRE_BROKEN, INTACT, NOT_WORKPIECE};

/// What the discs are coloured by (`--color-by`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorBy {
    /// The group (`group`; names from `group_force_labels`).
    Group,
    /// The material (`type`).
    Type,
    /// The state of a cut or a damaged solid (`state`).
    State,
    /// The speed |v| (`velocities`).
    Velocity,
    /// The temperature (`temperature`, coupled runs).
    Temperature,
    /// Joints broken since the start per particle: `bonds` at the first frame
    /// minus `bonds` now (scenes with solids).
    Broken,
}

impl ColorBy {
    /// The option's value, as typed.
    pub fn name(self) -> &'static str {
        match self {
            ColorBy::Group => "group",
            ColorBy::Type => "type",
            ColorBy::State => "state",
            ColorBy::Velocity => "velocity",
            ColorBy::Temperature => "temperature",
            ColorBy::Broken => "broken",
        }
    }

    /// The per-particle variable of the file it is read from.
    pub fn variable(self) -> &'static str {
        match self {
            ColorBy::Group => "group",
            ColorBy::Type => "type",
            ColorBy::State => "state",
            ColorBy::Velocity => "velocities",
            ColorBy::Temperature => "temperature",
            ColorBy::Broken => "bonds",
        }
    }

    /// Whether its values are classes (a legend) rather than a scale (a
    /// colour bar).
    pub fn discrete(self) -> bool {
        matches!(self, ColorBy::Group | ColorBy::Type | ColorBy::State)
    }

    /// The field drawn without `--color-by`: the temperature of a coupled
    /// run, else the group (None: the file has neither, one colour).
    pub fn default_for(traj: &Trajectory) -> Option<ColorBy> {
        [ColorBy::Temperature, ColorBy::Group]
            .into_iter()
            .find(|c| traj.has(c.variable()))
    }
}

/// The colour of class `value` among the `classes` drawn (sorted, distinct):
/// the palette's colour of its rank, so that the classes of a figure get
/// distinct colours whatever their values; grey for a value not among them.
pub fn class_color(value: i32, classes: &[i32]) -> RGBColor {
    match classes.iter().position(|&c| c == value) {
        Some(k) => color(k),
        None => RGBColor(160, 160, 160),
    }
}

/// The colour of `value` on the viridis scale over `range` (values outside
/// it get the end colours); grey for a non-finite value.
pub fn scale_color(value: f64, range: (f64, f64)) -> RGBColor {
    if !value.is_finite() {
        return RGBColor(160, 160, 160);
    }
    let v = value.clamp(range.0, range.1);
    ViridisRGB.get_color_normalized(v, range.0, range.1)
}

/// The range of the finite `values` for a colour bar; a single value (or
/// none) gets a span of 1 above it.
pub fn scale_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    match (lo.is_finite(), hi > lo) {
        (true, true) => (lo, hi),
        (true, false) => (lo, lo + 1.0),
        _ => (0.0, 1.0),
    }
}

/// A tick of a colour bar spanning `span` (five ticks): [`tick_number`]
/// with their step, span/4 (293.125 … 293.175 K).
pub fn scale_tick(v: f64, span: f64) -> String {
    tick_number(v, span / 4.0)
}

/// One frame as this figure draws it: the discs (x, z, radius), their depth
/// along y, and the value of the field per particle (file order).
struct Frame {
    discs: Particles,
    y: Vec<f64>,
    values: Vec<f64>,
}

/// The per-particle variable `name` of `frame` as floating point (an
/// integer one converted), 1 or 3 values per particle in file order.
fn per_particle(traj: &Trajectory, name: &str, frame: usize) -> Result<Vec<f64>, PlotError> {
    let var = traj
        .atom_variables()
        .into_iter()
        .find(|v| v.name == name)
        .ok_or_else(|| ReadError::NotPerParticle {
            path: traj.path().to_path_buf(),
            name: name.to_string(),
        })?;
    Ok(traj.atom_floats(&var, frame)?)
}

/// The per-particle values of `by` at `frame`; `first` the values of
/// `bonds` at frame 0 (for [`ColorBy::Broken`]).
fn field_values(
    traj: &Trajectory,
    by: ColorBy,
    frame: usize,
    first: &[f64],
) -> Result<Vec<f64>, PlotError> {
    let v = per_particle(traj, by.variable(), frame)?;
    Ok(match by {
        ColorBy::Velocity => v
            .chunks(3)
            .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
            .collect(),
        ColorBy::Broken => first.iter().zip(&v).map(|(a, b)| a - b).collect(),
        _ => v,
    })
}

/// The frames drawn: [`FRAMES`] evenly spaced, first and last included.
fn frames(traj: &Trajectory, by: Option<ColorBy>) -> Result<Vec<Frame>, PlotError> {
    let first = match by {
        Some(ColorBy::Broken) => per_particle(traj, "bonds", 0)?,
        _ => Vec::new(),
    };
    let time = traj.time()?;
    pick_frames(traj.frames(), FRAMES)
        .into_iter()
        .map(|f| {
            let x = per_particle(traj, "coordinates", f)?;
            let radius = per_particle(traj, "radius", f)?;
            let n = radius.len();
            let values = match by {
                Some(by) => field_values(traj, by, f, &first)?,
                None => vec![0.0; n],
            };
            Ok(Frame {
                discs: Particles {
                    xz: x.chunks(3).map(|c| (c[0], c[2])).collect(),
                    radius,
                    state: vec![0; n],
                    kind: vec![0; n],
                    temperature: None,
                    time: time.rows[f][0],
                },
                y: x.chunks(3).map(|c| c[1]).collect(),
                values,
            })
        })
        .collect()
}

/// The view holding every disc of `frames`, with a margin of 2 %.
fn view(frames: &[Frame]) -> ((f64, f64), (f64, f64)) {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for f in frames {
        for (&(x, z), &r) in f.discs.xz.iter().zip(&f.discs.radius) {
            if x.is_finite() && z.is_finite() {
                lo = (lo.0.min(x - r), lo.1.min(z - r));
                hi = (hi.0.max(x + r), hi.1.max(z + r));
            }
        }
    }
    let m = 0.02 * (hi.0 - lo.0).max(hi.1 - lo.1);
    ((lo.0 - m, hi.0 + m), (lo.1 - m, hi.1 + m))
}

/// The names of the classes of `by`: the groups' from the file's
/// `group_force_labels` (`<group>.x`), the states', else "<field> k".
fn class_names(traj: &Trajectory, by: ColorBy, classes: &[i32]) -> Vec<String> {
    let groups: Vec<String> = match by {
        ColorBy::Group => traj
            .series("group_force")
            .map(|s| {
                s.labels
                    .iter()
                    .step_by(3)
                    .map(|l| l.strip_suffix(".x").unwrap_or(l).to_string())
                    .collect()
            })
            .unwrap_or_default(),
        _ => Vec::new(),
    };
    classes
        .iter()
        .map(|&c| match by {
            ColorBy::Group => usize::try_from(c)
                .ok()
                .and_then(|g| groups.get(g).cloned())
                .unwrap_or_else(|| format!("group {c}")),
            ColorBy::State => match c {
                NOT_WORKPIECE => "not of the workpiece".into(),
                INTACT => "intact".into(),
                FIBRE_BROKEN => "fibre joint broken".into(),
                DETACHED => "detached".into(),
                _ => format!("state {c}"),
            },
            _ => format!("type {c}"),
        })
        .collect()
}

/// `<stem>_particles.png`: the particles at four frames in one view, coloured
/// by the field of `--color-by` ([`ColorBy::default_for`] without it), with a
/// legend (classes) or a colour bar (a scale) below.
pub struct ParticleFrames;

impl Figure for ParticleFrames {
    fn name(&self) -> &'static str {
        "particles"
    }
    fn requires(&self) -> &'static [&'static str] {
        &["coordinates", "radius"]
    }
    fn size(&self) -> (u32, u32) {
        (1600, 1160)
    }
    fn applies(&self, _traj: &Trajectory) -> bool {
        true
    }
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError> {
        self.draw_with(traj, &Options::default(), area)
    }
    fn draw_with(
        &self,
        traj: &Trajectory,
        options: &Options,
        area: &Area<'_>,
    ) -> Result<(), PlotError> {
        let by = options.color_by.or_else(|| ColorBy::default_for(traj));
        let frames = frames(traj, by)?;
        let (_, h) = area.dim_in_pixel();
        let (body, below) = area.split_vertically(h - 60);
        let all = || frames.iter().flat_map(|f| f.values.iter().copied());
        let (colour, key): (Box<dyn Fn(f64) -> RGBColor>, Key) = match by {
            Some(by) if by.discrete() => {
                let mut classes: Vec<i32> = all().map(|v| v.round() as i32).collect();
                classes.sort_unstable();
                classes.dedup();
                let names = class_names(traj, by, &classes);
                let key = Key::Classes(
                    by.name(),
                    classes
                        .iter()
                        .zip(names)
                        .map(|(&c, n)| (class_color(c, &classes), n))
                        .collect(),
                );
                (
                    Box::new(move |v: f64| class_color(v.round() as i32, &classes)),
                    key,
                )
            }
            Some(by) => {
                let range = scale_range(all());
                let units = match by {
                    ColorBy::Broken => "joints".to_string(),
                    _ => traj
                        .atom_variables()
                        .into_iter()
                        .find(|v| v.name == by.variable())
                        .map(|v| v.units)
                        .unwrap_or_default(),
                };
                let label = match by {
                    ColorBy::Velocity => "speed",
                    ColorBy::Broken => "broken joints",
                    _ => by.name(),
                };
                (
                    Box::new(move |v: f64| scale_color(v, range)),
                    Key::Scale(label, units, range),
                )
            }
            None => (Box::new(|_| color(0)), Key::None),
        };
        let v = view(&frames);
        let units = traj.time()?.units;
        for (panel, f) in body.split_evenly((2, 2)).iter().zip(&frames) {
            // far (large y) first, so that the near discs are drawn over them
            let mut order: Vec<usize> = (0..f.y.len()).collect();
            order.sort_by(|&a, &b| f.y[b].total_cmp(&f.y[a]));
            let discs = Particles {
                xz: order.iter().map(|&k| f.discs.xz[k]).collect(),
                radius: order.iter().map(|&k| f.discs.radius[k]).collect(),
                state: vec![0; order.len()],
                kind: vec![0; order.len()],
                temperature: None,
                time: f.discs.time,
            };
            let title = format!("t = {} {units}", number(f.discs.time));
            draw_discs_with(panel, &title, &discs, v, |k| colour(f.values[order[k]]))?;
        }
        key.draw(&below)
    }
}

/// What is drawn below the panels.
enum Key {
    /// The field's name and (colour, name) per class.
    Classes(&'static str, Vec<(RGBColor, String)>),
    /// The field's name, its units and the range of the scale.
    Scale(&'static str, String, (f64, f64)),
    None,
}

impl Key {
    fn draw(&self, area: &Area<'_>) -> Result<(), PlotError> {
        let (w, _) = area.dim_in_pixel();
        let text = TextStyle::from((FONT_FAMILY, 18).into_font()).color(&BLACK);
        match self {
            Key::None => Ok(()),
            Key::Classes(field, entries) => {
                area.draw_text(&format!("{field}:"), &text, (20, 18))
                    .map_err(drawing)?;
                let room = (w as i32 - 140).max(1);
                let step = (room / entries.len().max(1) as i32).clamp(40, 320);
                for (k, (c, name)) in entries.iter().enumerate() {
                    let x = 130 + k as i32 * step;
                    if x > w as i32 - 30 {
                        break;
                    }
                    area.draw(&Circle::new((x, 28), 8, c.filled()))
                        .map_err(drawing)?;
                    area.draw_text(name, &text, (x + 14, 18)).map_err(drawing)?;
                }
                Ok(())
            }
            Key::Scale(label, units, range) => {
                let name = super::chart::axis_label(label, units);
                let bar = ColorBar {
                    x0: 220,
                    y0: 6,
                    y1: 26,
                    label: &name,
                    label_x: 20,
                    label_size: 18,
                };
                draw_color_bar(area, &bar, *range, |_, v| scale_tick(v, range.1 - range.0))?;
                Ok(())
            }
        }
    }
}
