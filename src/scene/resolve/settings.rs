//! The scene-wide tables: title, `[units]`, `[domain]`, `[time]`,
//! `[neighbour]`, `[stop]` and `[output]`.

use std::path::Path;

use grit_mechanical::setup::TimeStep;

use crate::build::Periodicity;
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::Axis;
use crate::scene::parse::{Loc, Parsed, Section, field};
use crate::scene::types::{OutputSettings, StopConditions, Units};

const AXES: [&str; 3] = ["x", "y", "z"];

/// Default Verlet skin, as a fraction of the mean radius.
pub(crate) const DEFAULT_SKIN: f64 = 0.2;
/// Default steps between frames.
pub(crate) const DEFAULT_EVERY: u64 = 1000;

/// The refusal of a missing required section.
pub(crate) fn missing_section(p: &Parsed, name: &str, what: &str) -> SceneError {
    p.cx.err(
        1,
        "",
        name,
        format!("required section [{name}] is missing ({what})"),
    )
}

/// `title`, or the file name without its extension.
pub(crate) fn title(p: &Parsed, file_name: &str) -> String {
    match &p.file.title {
        Some(t) => t.get_ref().0.clone(),
        None => Path::new(file_name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    }
}

/// `[units]`; `two_d`: the extensive labels per unit of thickness.
pub(crate) fn units(p: &Parsed, two_d: bool) -> Result<Units, SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "units"), &p.file.units) else {
        return Ok(Units::derived("m", "kg", "s", two_d));
    };
    let t = &t.0;
    let label = |l: Option<Loc<String>>| -> Result<Option<String>, SceneError> {
        match l {
            Some(l) if l.v.trim().is_empty() => {
                Err(sec.err_at(&l.key, l.line, "must not be empty"))
            }
            other => Ok(other.map(|l| l.v)),
        }
    };
    let length = label(sec.get(field!(t, length)))?.unwrap_or_else(|| "m".into());
    let mass = label(sec.get(field!(t, mass)))?.unwrap_or_else(|| "kg".into());
    let time = label(sec.get(field!(t, time)))?.unwrap_or_else(|| "s".into());
    let mut u = Units::derived(&length, &mass, &time, two_d);
    if let Some(f) = label(sec.get(field!(t, force)))? {
        u.set_force(f);
    }
    if let Some(e) = label(sec.get(field!(t, energy)))? {
        u.energy = e;
    }
    if let Some(v) = label(sec.get(field!(t, velocity)))? {
        u.velocity = v;
    }
    Ok(u)
}

/// The box of the scene.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DomainPlan {
    pub two_d: bool,
    pub dimension: u64,
    pub periodic: [bool; 3],
    pub box_lower: [f64; 3],
    pub box_upper: [f64; 3],
    pub gravity: [f64; 3],
    /// The periodic box of the generators (none without a periodic axis).
    pub per: Periodicity,
}

pub(crate) fn domain(p: &Parsed) -> Result<DomainPlan, SceneError> {
    let (Some(dom), Some(t)) = (Section::at(&p.cx, &p.index, "domain"), &p.file.domain) else {
        return Err(missing_section(p, "domain", "dimension = 2 or 3"));
    };
    let t = &t.0;
    let dimension = dom.need(field!(t, dimension))?;
    let two_d = match dimension.v {
        2 => true,
        3 => false,
        d => return Err(dom.err("dimension", format!("must be 2 or 3, got {d}"))),
    };
    let mut periodic = [false; 3];
    if let Some(list) = dom.list(field!(t, periodic)) {
        for (i, axis) in list.v.iter().enumerate() {
            let a = axis.value.index();
            if periodic[a] {
                return Err(dom.err_at(
                    &list.elem_key(i),
                    list.elem_line(i),
                    format!("axis \"{}\" is listed twice", axis.name),
                ));
            }
            periodic[a] = true;
        }
    }
    let lower = dom.get(field!(t, lower));
    let upper = dom.get(field!(t, upper));
    let any_periodic = periodic.iter().any(|&p| p);
    if any_periodic {
        let lo = dom.req("lower", lower.clone())?;
        let hi = dom.req("upper", upper.clone())?;
        for a in 0..3 {
            if periodic[a] && hi.v[a] <= lo.v[a] {
                return Err(dom.err_at(
                    &format!("upper[{a}]"),
                    hi.line,
                    format!(
                        "must be > lower[{a}] = {} on periodic axis {}, got {}",
                        num(lo.v[a]),
                        AXES[a],
                        num(hi.v[a])
                    ),
                ));
            }
        }
    }
    let box_lower = lower.as_ref().map_or([0.0; 3], |l| l.v);
    let box_upper = upper.as_ref().map_or([0.0; 3], |l| l.v);
    let gravity = dom.get(field!(t, gravity)).map_or([0.0; 3], |g| g.v);
    let per = if any_periodic {
        Periodicity {
            periodic,
            lower: box_lower,
            upper: box_upper,
        }
    } else {
        Periodicity::none()
    };
    Ok(DomainPlan {
        two_d,
        dimension: dimension.v,
        periodic,
        box_lower,
        box_upper,
        gravity,
        per,
    })
}

/// `[time]`: the step, and the impact speed (> 0) of the critical step, if given.
/// `[time]`: the step, `impact_speed` and `background_damping` (0 when not given).
pub(crate) fn time_step(p: &Parsed) -> Result<(TimeStep, Option<f64>, f64), SceneError> {
    let (Some(time), Some(t)) = (Section::at(&p.cx, &p.index, "time"), &p.file.time) else {
        return Err(missing_section(p, "time", "step_fraction or step"));
    };
    let t = &t.0;
    let impact_speed = time.get(field!(t, impact_speed));
    if let Some(v) = &impact_speed {
        time.check(v, v.v > 0.0, "must be > 0")?;
    }
    let background = time.get(field!(t, background_damping));
    if let Some(c) = &background {
        time.check(
            c,
            c.v >= 0.0 && c.v.is_finite(),
            "must be ≥ 0 and finite (1/time)",
        )?;
    }
    let step = match (
        time.get(field!(t, step_fraction)),
        time.get(field!(t, step)),
    ) {
        (Some(_), Some(s)) => {
            Err(time.err_at(&s.key, s.line, "give step_fraction or step, not both"))
        }
        (None, None) => Err(time.err_at(
            "step_fraction",
            time.line(),
            "required key is missing: give step_fraction (a fraction of the critical step) or step",
        )),
        (Some(f), None) => {
            time.check(&f, f.v > 0.0 && f.v <= 1.0, "must be in (0, 1]")?;
            Ok(TimeStep::Fraction(f.v))
        }
        (None, Some(s)) => {
            time.check(&s, s.v > 0.0, "must be > 0")?;
            Ok(TimeStep::Absolute(s.v))
        }
    }?;
    Ok((
        step,
        impact_speed.map(|v| v.v),
        background.map_or(0.0, |c| c.v),
    ))
}

/// The Verlet skin as a fraction of the mean radius.
pub(crate) fn skin_fraction(p: &Parsed) -> Result<f64, SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "neighbour"), &p.file.neighbour)
    else {
        return Ok(DEFAULT_SKIN);
    };
    match sec.get(field!(t.0, skin)) {
        Some(s) => {
            sec.check(&s, s.v > 0.0, "must be > 0")?;
            Ok(s.v)
        }
        None => Ok(DEFAULT_SKIN),
    }
}

/// `detached = { solid, count }` of `[stop]` (its section, the solid's name
/// unresolved, the count).
pub(crate) type Detached<'p> = Option<(Section<'p>, Loc<String>, u64)>;

/// `[stop]`; `detached` names a solid: resolved with the solids. Optional
/// in a scene of stages (`staged`), where it bounds the whole run.
pub(crate) fn stop(p: &Parsed, staged: bool) -> Result<(StopConditions, Detached<'_>), SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "stop"), &p.file.stop) else {
        if staged {
            return Ok((StopConditions::default(), None));
        }
        return Err(missing_section(
            p,
            "stop",
            "end_time, steps, broken_bonds or detached",
        ));
    };
    if let Some(d) = sec.get(field!(t.0, duration)) {
        return Err(sec.err_at(
            &d.key,
            d.line,
            "counts from the start of a stage ([stage.stop]): [stop] takes end_time, the run's clock",
        ));
    }
    stop_conditions(p, &sec, "stop", &t.0)
}

/// The conditions of a stop table at `path` (`stop`, `stage[k].stop`), each
/// within its limits; whether they can end a run is [`refuse_endless`]'s.
pub(crate) fn stop_conditions<'p>(
    p: &'p Parsed,
    sec: &Section<'p>,
    path: &str,
    t: &crate::scene::parse::file::Stop,
) -> Result<(StopConditions, Detached<'p>), SceneError> {
    let end_time = sec.get(field!(t, end_time));
    let duration = sec.get(field!(t, duration));
    for e in [&end_time, &duration].into_iter().flatten() {
        sec.check(e, e.v > 0.0, "must be > 0")?;
    }
    let steps = sec.get(field!(t, steps));
    let broken_bonds = sec.get(field!(t, broken_bonds));
    for l in [&steps, &broken_bonds].into_iter().flatten() {
        if l.v == 0 {
            return Err(sec.err_at(&l.key, l.line, "must be ≥ 1, got 0"));
        }
    }
    let detached = match (Section::sub(&p.cx, &p.index, path, "detached"), &t.detached) {
        (Some(d), Some(dt)) => {
            let solid = d.need(field!(dt.0, solid))?;
            let count = d.need(field!(dt.0, count))?;
            if count.v == 0 {
                return Err(d.err_at(&count.key, count.line, "must be ≥ 1, got 0"));
            }
            Some((d, solid, count.v))
        }
        _ => None,
    };
    let stop = StopConditions {
        end_time: end_time.map(|l| l.v),
        duration: duration.map(|l| l.v),
        steps: steps.map(|l| l.v),
        broken_bonds: broken_bonds.map(|l| l.v),
        detached: None,
        ..StopConditions::default()
    };
    Ok((stop, detached))
}

/// Refuses stop conditions that cannot end a run: none at all (unless
/// `bounded`: a run-wide `[stop]` can), or `[[stop.when]]` with no time or
/// step limit beside it (or in `bounded`'s).
pub(crate) fn refuse_endless(
    sec: &Section,
    s: &StopConditions,
    has_detached: bool,
    stage: Option<Option<&StopConditions>>,
) -> Result<(), SceneError> {
    let (staged, bounded) = (stage.is_some(), stage.flatten());
    let limit =
        |s: &StopConditions| s.end_time.is_some() || s.steps.is_some() || s.duration.is_some();
    let any = limit(s) || s.broken_bonds.is_some() || has_detached;
    let when = !s.when.is_empty();
    let outer = bounded.is_some_and(limit);
    let message = if when {
        if staged {
            "[[stage.stop.when]] needs duration, end_time or steps beside it (or a limit in [stop]): the limit of a stage whose conditions never hold"
        } else {
            "[[stop.when]] needs end_time or steps beside it: the limit of a run whose conditions never hold"
        }
    } else if staged {
        "no stop condition: give at least one of duration, end_time, steps, broken_bonds, detached (only the last stage may leave them to [stop])"
    } else {
        "no stop condition: give at least one of end_time, steps, broken_bonds, detached"
    };
    if (!any && !outer_any(bounded)) || (when && !limit(s) && !outer) {
        return Err(sec.err_at(
            if staged { "stop.duration" } else { "end_time" },
            sec.line(),
            message,
        ));
    }
    Ok(())
}

fn outer_any(s: Option<&StopConditions>) -> bool {
    s.is_some_and(|s| {
        s.end_time.is_some()
            || s.steps.is_some()
            || s.broken_bonds.is_some()
            || s.detached.is_some()
    })
}

/// `[output]` `every` and `file` (`file` resolved against the scene file's folder).
pub(crate) fn output(p: &Parsed, file_name: &str) -> Result<OutputSettings, SceneError> {
    let mut output = OutputSettings {
        every: DEFAULT_EVERY,
        file: None,
        friction: None,
    };
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "output"), &p.file.output) else {
        return Ok(output);
    };
    let t = &t.0;
    if let Some(e) = sec.get(field!(t, every)) {
        if e.v == 0 {
            return Err(sec.err_at(&e.key, e.line, "must be ≥ 1, got 0"));
        }
        output.every = e.v;
    }
    if let Some(f) = sec.get(field!(t, file)) {
        if f.v.trim().is_empty() {
            return Err(sec.err_at(&f.key, f.line, "must not be empty"));
        }
        let folder = Path::new(file_name).parent().unwrap_or(Path::new(""));
        output.file = Some(folder.join(&f.v));
    }
    Ok(output)
}

/// The group of the friction coefficient and its normal and sliding axes.
pub(crate) type FrictionKeys = (Loc<String>, Loc<Axis>, Loc<Axis>);

/// `friction_group`, `normal_axis` and `sliding_axis` of `[output]` (with
/// its section): all three, or none.
pub(crate) fn friction_keys(p: &Parsed) -> Result<Option<(Section<'_>, FrictionKeys)>, SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "output"), &p.file.output) else {
        return Ok(None);
    };
    let t = &t.0;
    let group = sec.get(field!(t, friction_group));
    let normal = sec.get(field!(t, normal_axis)).map(Loc::choice);
    let sliding = sec.get(field!(t, sliding_axis)).map(Loc::choice);
    match (group, normal, sliding) {
        (Some(g), Some(n), Some(s)) => Ok(Some((sec, (g, n, s)))),
        (None, None, None) => Ok(None),
        (g, n, s) => {
            let (key, _) = [
                ("friction_group", g.is_some()),
                ("normal_axis", n.is_some()),
                ("sliding_axis", s.is_some()),
            ]
            .into_iter()
            .find(|(_, given)| !given)
            .unwrap_or(("friction_group", false));
            Err(sec.err_at(
                key,
                sec.line(),
                "is missing: the friction coefficient needs friction_group, normal_axis and sliding_axis",
            ))
        }
    }
}
