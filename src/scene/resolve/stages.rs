//! `[[stage]]`: each stage's stop conditions (`[stage.stop]`, with its
//! `when` entries), and what it changes while it lasts: rigid groups'
//! motions (`[[stage.group]]`), loads besides the scene's (`[[stage.load]]`),
//! the background damping, the values of imposed temperatures and fluxes
//! (`[[stage.imposed]]`, `[[stage.flux]]`).

use grit_mechanical::Vec3;
use grit_mechanical::setup::{GroupSpec, Motion, Rotation};
use grit_mechanical::stage::{StageDriver, StageSpec};

use super::bodies::{group_motion, group_ramp, loads_in, v3};
use super::names::{Names, resolve, unique};
use super::settings::{refuse_endless, stop_conditions};
use super::stop_when::when_at;
use crate::scene::error::SceneError;
use crate::scene::parse::file::StageValue;
use crate::scene::parse::{Loc, Parsed, Section, field};
use crate::scene::thermal::ThermalScene;
use crate::scene::types::{Stage, StopConditions};

/// What the stages are read against: the scene's names, groups, walls,
/// dimension, thermal part, its `[stop]` (if it has one: it bounds the whole
/// run) and `output.every`.
pub(crate) struct Against<'a> {
    pub names: &'a Names,
    pub groups: &'a [GroupSpec],
    pub walls: &'a [grit_mechanical::wall::WallSpec],
    pub two_d: bool,
    pub thermal: Option<&'a ThermalScene>,
    pub run_stop: Option<&'a StopConditions>,
    pub every: u64,
}

/// The stages in file order: the scene's part (stop conditions, thermal
/// values, communication step) and the mechanical part, index for index.
pub(crate) fn stages(p: &Parsed, a: &Against) -> Result<(Vec<Stage>, Vec<StageSpec>), SceneError> {
    let Against {
        names,
        groups,
        walls,
        thermal,
        every,
        ..
    } = *a;
    let secs = Section::entries(&p.cx, &p.index, "stage");
    let count = secs.len();
    if let (Some(first), Some(t)) = (secs.first(), thermal)
        && t.continuation.is_some()
    {
        return Err(first.err_at(
            "[[stage]]",
            first.line(),
            "a scene of stages has no thermal continuation (the steady solve ends a run): drop [thermal] continuation_window, or the stages",
        ));
    }
    let mut scene_part = Vec::with_capacity(count);
    let mut mechanical = Vec::with_capacity(count);
    let mut named = Vec::with_capacity(count);
    for (k, (sec, st)) in secs.iter().zip(&p.file.stage.0).enumerate() {
        let path = format!("stage[{k}]");
        let name = match sec.get(field!(st, name)) {
            Some(n) if n.v.is_empty() => {
                return Err(sec.err_at(&n.key, n.line, "must not be empty"));
            }
            Some(n) => n,
            None => Loc {
                v: format!("stage {}", k + 1),
                line: sec.line(),
                key: "name".into(),
            },
        };
        named.push(name.clone());
        let stop = stage_stop(p, sec, &path, st, a, k + 1 == count)?;
        let background_damping = match sec.get(field!(st, background_damping)) {
            Some(c) => {
                sec.check(&c, c.v >= 0.0, "must be ≥ 0 and finite")?;
                Some(c.v)
            }
            None => None,
        };
        let entries = |what: &str| Section::entries(&p.cx, &p.index, &format!("{path}.{what}"));
        let group_names = names.groups();
        let drivers = motions(
            &entries("group"),
            &st.group.0,
            "group",
            &group_names,
            |sec, n, group, motion| {
                if groups[group].motion == Motion::Free {
                    return Err(sec.err_at(
                    &n.key,
                    n.line,
                    format!(
                        "group \"{}\" is free for the whole run: a stage changes the motion of a rigid group only (free particles are not made rigid)",
                        n.v
                    ),
                ));
                }
                if *motion == Motion::Free {
                    return Err(sec.err(
                    "motion",
                    format!(
                        "group \"{}\" is rigid for the whole run: a stage gives it \"fixed\", \"velocity\", \"force\" or \"servo\"",
                        n.v
                    ),
                ));
                }
                Ok(())
            },
            |sec, g, k| group_turning(sec, g, &groups[k]),
        )?;
        let wall_names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
        let wall_drivers = motions(
            &entries("wall"),
            &st.wall.0,
            "wall",
            &wall_names,
            |sec, n, wall, motion| {
                if *motion == Motion::Free {
                    return Err(sec.err("motion", "a wall is never free"));
                }
                if matches!(motion, Motion::Force { .. }) && walls[wall].mass <= 0.0 {
                    return Err(sec.err(
                    "motion",
                    format!(
                        "wall \"{}\" has no mass: a stage gives motion = \"force\" only to a wall whose [[wall]] motion is \"force\" (with its mass)",
                        n.v
                    ),
                ));
                }
                Ok(())
            },
            |sec, g, k| wall_turning(sec, g, &walls[k], a.two_d),
        )?;
        let loads = loads_in(&entries("load"), &st.load.0, &group_names, groups)?;
        scene_part.push(Stage {
            name: name.v.clone(),
            stop,
            imposed: values(p, &path, "imposed", &st.imposed.0, names, walls, thermal)?,
            flux: values(p, &path, "flux", &st.flux.0, names, walls, thermal)?,
            ratio: stage_ratio(p, &path, st, thermal.is_some(), every)?,
        });
        mechanical.push(StageSpec {
            name: name.v,
            drivers,
            walls: wall_drivers,
            loads,
            background_damping,
        });
    }
    unique("stage", &secs.iter().zip(&named).collect::<Vec<_>>())?;
    Ok((scene_part, mechanical))
}

/// `[stage.stop]` of stage `path`: its conditions, `when` and `detached`
/// resolved; without one, the last stage's end is the run's `[stop]`.
fn stage_stop(
    p: &Parsed,
    sec: &Section,
    path: &str,
    st: &crate::scene::parse::file::Stage,
    a: &Against,
    last: bool,
) -> Result<StopConditions, SceneError> {
    let stop_path = format!("{path}.stop");
    match (Section::sub(&p.cx, &p.index, path, "stop"), &st.stop) {
        (Some(stop_sec), Some(t)) => {
            let (mut stop, detached) = stop_conditions(p, &stop_sec, &stop_path, &t.0)?;
            (stop.when, stop.combine) = when_at(p, &stop_path, Some(&t.0), a.names, a.two_d)?;
            if let Some((dsec, solid, n)) = &detached {
                stop.detached = Some((resolve(dsec, solid, "solid", &a.names.solids())?, *n));
            }
            refuse_endless(
                &stop_sec,
                &stop,
                detached.is_some(),
                Some(a.run_stop.filter(|_| last)),
            )?;
            Ok(stop)
        }
        _ if last && a.run_stop.is_some() => Ok(StopConditions::default()),
        _ => Err(sec.err_at(
            "stop",
            sec.line(),
            "a stage needs [stage.stop]: duration, end_time, steps, broken_bonds, detached or [[stage.stop.when]] (only the last stage may leave its end to [stop])",
        )),
    }
}

/// The `[[stage.group]]` or `[[stage.wall]]` entries (`what`): each names
/// one of `defined`, once, with a `[[group]]`'s motion keys, and
/// `turning(sec, table, index)` reads what it may change of the turning:
/// (ω of a group turning at an imposed one, a wall's spin); `check` adds the
/// rules of the kind (index, motion).
fn motions(
    secs: &[Section],
    tables: &[crate::scene::parse::file::Group],
    what: &str,
    defined: &[&str],
    check: impl Fn(&Section, &Loc<String>, usize, &Motion) -> Result<(), SceneError>,
    turning: impl Fn(
        &Section,
        &crate::scene::parse::file::Group,
        usize,
    ) -> Result<(Option<Vec3>, Option<f64>), SceneError>,
) -> Result<Vec<StageDriver>, SceneError> {
    let mut out: Vec<(StageDriver, usize)> = Vec::new();
    for (sec, g) in secs.iter().zip(tables) {
        let n = sec.need(field!(g, name))?;
        let k = resolve(sec, &n, what, defined)?;
        if let Some((_, line)) = out.iter().find(|(d, _)| d.group == k) {
            return Err(sec.err_at(
                &n.key,
                n.line,
                format!(
                    "{what} \"{}\" is already set in this stage at line {line}",
                    n.v
                ),
            ));
        }
        let motion = group_motion(sec, g)?;
        check(sec, &n, k, &motion)?;
        let (angular_velocity, spin) = turning(sec, g, k)?;
        let ramp = group_ramp(sec, g, &motion)?;
        out.push((
            StageDriver {
                group: k,
                motion,
                ramp,
                angular_velocity,
                spin,
            },
            n.line,
        ));
    }
    Ok(out.into_iter().map(|(d, _)| d).collect())
}

/// The line of the first of `centre`, `rotation` (and `angular_velocity`
/// when `omega`) given in a stage's table of motion keys.
fn rotation_line(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
    omega: bool,
) -> Option<usize> {
    let omega = g.angular_velocity.as_ref().filter(|_| omega);
    [omega, g.centre.as_ref()]
        .into_iter()
        .flatten()
        .map(|v| sec.cx.line_of(v))
        .chain(g.rotation.as_ref().map(|v| sec.cx.line_of(v)))
        .next()
}

/// A `[[stage.group]]`'s turning: `angular_velocity` for a group that turns
/// at an imposed one; `rotation`, `centre` and `spin` refused.
fn group_turning(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
    group: &GroupSpec,
) -> Result<(Option<Vec3>, Option<f64>), SceneError> {
    if let Some(line) = rotation_line(sec, g, false) {
        return Err(sec.err_at(
            "rotation",
            line,
            "a stage changes the angular velocity of a group turning at an imposed one, not how it turns (rotation, centre are the [[group]]'s for the whole run)",
        ));
    }
    if let Some(w) = sec.get(field!(g, spin)) {
        return Err(sec.err_at(
            &w.key,
            w.line,
            "is a key of [[stage.wall]]: a group turns by angular_velocity",
        ));
    }
    let Some(w) = sec.get(field!(g, angular_velocity)) else {
        return Ok((None, None));
    };
    if !matches!(group.rotation, Rotation::Imposed(_)) {
        return Err(sec.err_at(
            &w.key,
            w.line,
            format!(
                "group \"{}\" does not turn at an imposed angular velocity: a stage changes the ω of a [[group]] that has angular_velocity (not rotation = \"free\")",
                group.name
            ),
        ));
    }
    Ok((Some(v3(w.v)), None))
}

/// A `[[stage.wall]]`'s turning: its `spin` (not a plane's in 2D); the
/// rotation keys of a group refused.
fn wall_turning(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
    wall: &grit_mechanical::wall::WallSpec,
    two_d: bool,
) -> Result<(Option<Vec3>, Option<f64>), SceneError> {
    if let Some(line) = rotation_line(sec, g, true) {
        return Err(sec.err_at(
            "rotation",
            line,
            "a wall turns by its spin: [[stage.wall]] spin",
        ));
    }
    let Some(w) = sec.get(field!(g, spin)) else {
        return Ok((None, None));
    };
    if two_d && matches!(wall.shape, grit_mechanical::wall::WallShape::Plane { .. }) && w.v != 0.0 {
        return Err(sec.err_at(&w.key, w.line, super::walls::PLANE_SPIN_2D));
    }
    Ok((None, Some(w.v)))
}

/// `[stage.coupling] ratio`: the communication step n of the stage, a
/// divisor of `output.every`, with `[thermal]` only.
fn stage_ratio(
    p: &Parsed,
    path: &str,
    st: &crate::scene::parse::file::Stage,
    thermal: bool,
    every: u64,
) -> Result<Option<u64>, SceneError> {
    let (Some(csec), Some(c)) = (
        Section::sub(&p.cx, &p.index, path, "coupling"),
        &st.coupling,
    ) else {
        return Ok(None);
    };
    if !thermal {
        return Err(csec.err_at(
            "coupling",
            csec.line(),
            "[stage.coupling] needs a [thermal] section: a mechanics-only scene has no coupling",
        ));
    }
    let n = csec.need(field!(c.0, ratio))?;
    if n.v == 0 {
        return Err(csec.err_at(&n.key, n.line, "must be ≥ 1, got 0"));
    }
    if !every.is_multiple_of(n.v) {
        return Err(csec.err_at(
            &n.key,
            n.line,
            format!(
                "{} mechanical steps, but output.every = {every} is not a multiple of it (frames are written between communication steps)",
                n.v
            ),
        ));
    }
    Ok(Some(n.v))
}

/// `[[stage.imposed]]` (temperature) or `[[stage.flux]]` (power): the
/// index of the `[[thermal.imposed]]` / `[[thermal.flux]]` entry of each
/// group (an imposed temperature's: then the walls held at a temperature,
/// `[[stage.imposed]] wall`), and its value during the stage.
fn values(
    p: &Parsed,
    path: &str,
    what: &str,
    tables: &[StageValue],
    names: &Names,
    walls: &[grit_mechanical::wall::WallSpec],
    thermal: Option<&ThermalScene>,
) -> Result<Vec<(usize, f64)>, SceneError> {
    let secs = Section::entries(&p.cx, &p.index, &format!("{path}.{what}"));
    let own = if what == "imposed" {
        "temperature"
    } else {
        "power"
    };
    let mut out: Vec<(usize, f64)> = Vec::new();
    for (sec, v) in secs.iter().zip(tables) {
        let Some(t) = thermal else {
            return Err(sec.err_at(
                &format!("[[stage.{what}]]"),
                sec.line(),
                "needs a [thermal] section: a mechanics-only scene has no temperatures",
            ));
        };
        let wrong = if what == "imposed" {
            sec.get(field!(v, power))
        } else {
            sec.get(field!(v, temperature))
        };
        if let Some(w) = wrong {
            return Err(sec.err_at(
                &w.key,
                w.line,
                format!(
                    "is a key of [[stage.{}]]; [[stage.{what}]] takes {own}",
                    if what == "imposed" { "flux" } else { "imposed" }
                ),
            ));
        }
        let index = match (sec.get(field!(v, wall)), sec.get(field!(v, group))) {
            (Some(w), None) if what == "imposed" => held_wall(sec, &w, walls, t.imposed.len())?,
            (Some(w), None) => {
                return Err(sec.err_at(
                    &w.key,
                    w.line,
                    "is a key of [[stage.imposed]]: a wall has a temperature, not a flux",
                ));
            }
            (Some(w), Some(_)) => {
                return Err(sec.err_at(&w.key, w.line, "give group or wall, not both"));
            }
            (None, _) => group_entry(sec, v, what, names, t)?,
        };
        if out.iter().any(|(i, _)| *i == index) {
            let (what, n) = match sec.get(field!(v, wall)) {
                Some(w) => ("wall", w),
                None => ("group", sec.need(field!(v, group))?),
            };
            return Err(sec.err_at(
                &n.key,
                n.line,
                format!("{what} \"{}\" is already set in this stage", n.v),
            ));
        }
        let value = if what == "imposed" {
            let t = sec.need(field!(v, temperature))?;
            sec.check(&t, t.v > 0.0 && t.v.is_finite(), "must be > 0 K and finite")?;
            t.v
        } else {
            let w = sec.need(field!(v, power))?;
            sec.check(&w, w.v.is_finite(), "must be finite")?;
            w.v
        };
        out.push((index, value));
    }
    Ok(out)
}

/// The imposed group of `[[stage.imposed]] wall`: after the `imposed`
/// `[[thermal.imposed]]` entries, the walls held at a temperature in order.
fn held_wall(
    sec: &Section,
    w: &Loc<String>,
    walls: &[grit_mechanical::wall::WallSpec],
    imposed: usize,
) -> Result<usize, SceneError> {
    let defined: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
    let k = resolve(sec, w, "wall", &defined)?;
    if walls[k].temperature.is_none() {
        return Err(sec.err_at(
            &w.key,
            w.line,
            format!(
                "wall \"{}\" is adiabatic: a stage changes the temperature of a wall held at one (give the [[wall]] a temperature)",
                w.v
            ),
        ));
    }
    Ok(imposed
        + walls[..k]
            .iter()
            .filter(|x| x.temperature.is_some())
            .count())
}

/// The index of the `[[thermal.imposed]]` / `[[thermal.flux]]` entry of the
/// group a `[[stage.imposed]]` / `[[stage.flux]]` names.
fn group_entry(
    sec: &Section,
    v: &StageValue,
    what: &str,
    names: &Names,
    t: &ThermalScene,
) -> Result<usize, SceneError> {
    let n = sec.need(field!(v, group))?;
    let group = resolve(sec, &n, "group", &names.groups())?;
    let list = if what == "imposed" {
        &t.imposed
    } else {
        &t.flux
    };
    let Some(index) = list.iter().position(|g| g.group == group) else {
        return Err(sec.err_at(
            &n.key,
            n.line,
            format!(
                "group \"{}\" has no [[thermal.{what}]] entry: a stage changes the value of an imposed {} (give the group one in [thermal])",
                n.v,
                if what == "imposed" { "temperature" } else { "flux" }
            ),
        ));
    };
    Ok(index)
}
