//! `[[stop.when]]` and `[stop] combine`: each condition's kind looked up in
//! `crate::stops::KINDS`, its keys checked against the kind's, their values
//! against their limits, group and solid names resolved.

use super::names::{Names, resolve};
use crate::scene::error::SceneError;
use crate::scene::parse::file::{Stop, When};
use crate::scene::parse::hints::closest;
use crate::scene::parse::{Loc, Parsed, Section, field};
use crate::stops::{self, Combine, WhenSpec};

/// The conditions of `[[stop.when]]`, and how they combine.
pub(crate) fn when(
    p: &Parsed,
    names: &Names,
    two_d: bool,
) -> Result<(Vec<WhenSpec>, Combine), SceneError> {
    when_at(p, "stop", p.file.stop.as_ref().map(|t| &t.0), names, two_d)
}

/// The `when` entries and `combine` of the stop table at `path` (`stop`,
/// `stage[k].stop`).
pub(crate) fn when_at(
    p: &Parsed,
    path: &str,
    stop: Option<&Stop>,
    names: &Names,
    two_d: bool,
) -> Result<(Vec<WhenSpec>, Combine), SceneError> {
    let Some(stop) = stop else {
        return Ok((Vec::new(), Combine::Any));
    };
    let secs = Section::entries(&p.cx, &p.index, &format!("{path}.when"));
    let mut specs = Vec::new();
    for (sec, w) in secs.iter().zip(&stop.when.0) {
        specs.push(one(sec, w, names, two_d)?);
    }
    let combine = match Section::at(&p.cx, &p.index, path)
        .and_then(|sec| sec.get(field!(stop, combine)).map(|c| (sec, c)))
    {
        None => Combine::Any,
        Some((_, c)) if c.v == "any" => Combine::Any,
        Some((_, c)) if c.v == "all" => Combine::All,
        Some((sec, c)) => {
            return Err(sec.err_at(
                &c.key,
                c.line,
                format!("\"{}\" is not a way to combine: \"any\" or \"all\"", c.v),
            ));
        }
    };
    if combine == Combine::All
        && specs.is_empty()
        && let Some(sec) = Section::at(&p.cx, &p.index, path)
    {
        return Err(sec.err(
            "combine",
            "combines the [[stop.when]] conditions, and there is none",
        ));
    }
    Ok((specs, combine))
}

fn one(sec: &Section, w: &When, names: &Names, two_d: bool) -> Result<WhenSpec, SceneError> {
    let kind_name = sec.need(field!(w, kind))?;
    let kinds: Vec<&str> = stops::KINDS.iter().map(|k| k.keyword).collect();
    let Some(kind) = stops::find(&kind_name.v) else {
        let hint = closest(&kind_name.v, &kinds)
            .map(|c| format!("did you mean \"{c}\"? "))
            .unwrap_or_default();
        return Err(sec.err_at(
            &kind_name.key,
            kind_name.line,
            format!(
                "\"{}\" is not a stop condition; {hint}known: {}",
                kind_name.v,
                stops::known()
            ),
        ));
    };
    // the keys given, by name, with their lines
    let given: Vec<(&str, usize)> = [
        ("below", w.below.as_ref().map(|v| sec.cx.line_of(v))),
        ("window", w.window.as_ref().map(|v| sec.cx.line_of(v))),
        ("group", w.group.as_ref().map(|v| sec.cx.line_of(v))),
        ("axis", w.axis.as_ref().map(|v| sec.cx.line_of(v))),
        ("fraction", w.fraction.as_ref().map(|v| sec.cx.line_of(v))),
        ("solid", w.solid.as_ref().map(|v| sec.cx.line_of(v))),
        ("count", w.count.as_ref().map(|v| sec.cx.line_of(v))),
        (
            "min_particles",
            w.min_particles.as_ref().map(|v| sec.cx.line_of(v)),
        ),
        ("series", w.series.as_ref().map(|v| sec.cx.line_of(v))),
        ("above", w.above.as_ref().map(|v| sec.cx.line_of(v))),
        ("column", w.column.as_ref().map(|v| sec.cx.line_of(v))),
    ]
    .into_iter()
    .filter_map(|(k, l)| l.map(|l| (k, l)))
    .collect();
    let own: Vec<&str> = kind.keys.iter().map(|k| k.name).collect();
    if let Some((key, line)) = given.iter().find(|(k, _)| !own.contains(k)) {
        return Err(sec.err_at(
            &sec.full_key(key),
            *line,
            format!(
                "{key} does not apply to kind \"{}\" (its keys: {}, after)",
                kind.keyword,
                own.join(", ")
            ),
        ));
    }
    if let Some(k) = kind
        .keys
        .iter()
        .find(|k| k.required && !given.iter().any(|(g, _)| *g == k.name))
    {
        return Err(sec.err_at(
            &sec.full_key(k.name),
            sec.line(),
            format!("required key of kind \"{}\" is missing", kind.keyword),
        ));
    }
    let positive = |l: Option<Loc<f64>>| -> Result<Option<f64>, SceneError> {
        if let Some(l) = &l {
            sec.check(l, l.v > 0.0 && l.v.is_finite(), "must be > 0 and finite")?;
        }
        Ok(l.map(|l| l.v))
    };
    let not_negative = |l: Option<Loc<f64>>| -> Result<Option<f64>, SceneError> {
        if let Some(l) = &l {
            sec.check(l, l.v >= 0.0 && l.v.is_finite(), "must be ≥ 0 and finite")?;
        }
        Ok(l.map(|l| l.v))
    };
    let finite = |l: Option<Loc<f64>>| -> Result<Option<f64>, SceneError> {
        if let Some(l) = &l {
            sec.check(l, l.v.is_finite(), "must be finite")?;
        }
        Ok(l.map(|l| l.v))
    };
    // a series crosses a value of either sign; an energy is below a positive one
    let (below, above) = if kind.keyword == "series" {
        let (below, above) = (sec.get(field!(w, below)), sec.get(field!(w, above)));
        match (&below, &above) {
            (Some(_), Some(a)) => {
                return Err(sec.err_at(&a.key, a.line, "above and below are both given: give one"));
            }
            (None, None) => {
                return Err(sec.err_at(
                    &sec.full_key("above"),
                    sec.line(),
                    "required key of kind \"series\" is missing: give above or below",
                ));
            }
            _ => {}
        }
        (finite(below)?, finite(above)?)
    } else {
        (positive(sec.get(field!(w, below)))?, None)
    };
    let column = sec.get(field!(w, column));
    if let Some(c) = &column
        && c.v == 0
    {
        return Err(sec.err_at(&c.key, c.line, "must be ≥ 1 (columns count from 1), got 0"));
    }
    let fraction = sec.get(field!(w, fraction));
    if let Some(f) = &fraction {
        sec.check(f, f.v > 0.0 && f.v < 1.0, "must be in (0, 1)")?;
    }
    let count = sec.get(field!(w, count));
    if let Some(c) = &count
        && c.v < 2
    {
        return Err(sec.err_at(
            &c.key,
            c.line,
            format!("must be ≥ 2 (a whole solid is one fragment), got {}", c.v),
        ));
    }
    let min_particles = sec.get(field!(w, min_particles));
    if let Some(c) = &min_particles
        && c.v == 0
    {
        return Err(sec.err_at(&c.key, c.line, "must be ≥ 1, got 0"));
    }
    let axis = sec.get(field!(w, axis)).map(Loc::choice);
    if two_d
        && let Some(a) = &axis
        && a.v.index() == 1
    {
        return Err(sec.err_at(
            &a.key,
            a.line,
            "y is the axis out of the plane of a 2D scene: give x or z",
        ));
    }
    let axis = axis.map(|a| a.v.index());
    let group = match sec.get(field!(w, group)) {
        Some(g) => Some(resolve(sec, &g, "group", &names.groups())?),
        None => None,
    };
    let solid = match sec.get(field!(w, solid)) {
        Some(s) => Some(resolve(sec, &s, "solid", &names.solids())?),
        None => None,
    };
    Ok(WhenSpec {
        kind: kind.keyword,
        after: not_negative(sec.get(field!(w, after)))?.unwrap_or(0.0),
        below,
        window: not_negative(sec.get(field!(w, window)))?,
        group,
        axis,
        fraction: fraction.map(|f| f.v),
        solid,
        count: count.map(|c| c.v),
        min_particles: min_particles.map(|c| c.v),
        series: sec.get(field!(w, series)).map(|s| s.v),
        above,
        column: column.map(|c| c.v),
    })
}
