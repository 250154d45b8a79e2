//! The rules of a 2D scene (discs in the x–z plane: every y coordinate, y
//! velocity and y gravity 0, rotation about y only, no axis "y"), and the
//! periodic box every fixed particle centre lies in.

use crate::scene::build::Made;
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::Axis;
use crate::scene::parse::{Loc, Parsed, Section, field};
use crate::scene::resolve::{BlockPlan, Body, PerParticle, Resolved};
use crate::scene::source::BlockKind;

const AXES: [&str; 3] = ["x", "y", "z"];
const Y_ZERO: &str = "a 2D scene lies in the x–z plane: y must be 0, got";
const NOT_Y: &str = "a 2D scene lies in the x–z plane: axis must be \"x\" or \"z\"";

/// Refuses a point off the x–z plane, at `key`.
fn y_zero(sec: &Section, key: &str, line: usize, v: &[f64; 3]) -> Result<(), SceneError> {
    if v[1] != 0.0 {
        return Err(sec.err_at(key, line, format!("{Y_ZERO} {}", num(v[1]))));
    }
    Ok(())
}

/// Refuses the axis "y".
fn not_y(sec: &Section, a: &Loc<Axis>) -> Result<(), SceneError> {
    if a.v == Axis::Y {
        return Err(sec.err_at(&a.key, a.line, NOT_Y));
    }
    Ok(())
}

/// The 2D rules of the domain, the groups, the friction output and the
/// temperature profile.
pub(crate) fn scene_rules(p: &Parsed, r: &Resolved) -> Result<(), SceneError> {
    if !r.domain.two_d {
        return Ok(());
    }
    if let (Some(dom), Some(t)) = (Section::at(&p.cx, &p.index, "domain"), &p.file.domain) {
        if let Some(list) = dom.list(field!(t.0, periodic))
            && let Some(i) = list.v.iter().position(|a| a.value == Axis::Y)
        {
            return Err(dom.err_at(
                &list.elem_key(i),
                list.elem_line(i),
                "a 2D scene (x–z plane) cannot be periodic along y",
            ));
        }
        if let Some(g) = dom.get(field!(t.0, gravity)) {
            y_zero(&dom, "gravity[1]", g.line, &g.v)?;
        }
    }
    for (sec, g) in Section::entries(&p.cx, &p.index, "group")
        .iter()
        .zip(&p.file.group.0)
    {
        drive_rules(sec, g)?;
    }
    for (sec, l) in Section::entries(&p.cx, &p.index, "load")
        .iter()
        .zip(&p.file.load.0)
    {
        load_rules(sec, l)?;
    }
    for (sec, w) in Section::entries(&p.cx, &p.index, "wall")
        .iter()
        .zip(&p.file.wall.0)
    {
        for (key, v) in [
            ("point", &w.point),
            ("normal", &w.normal),
            ("velocity", &w.velocity),
        ] {
            if let Some(v) = v {
                y_zero(sec, &format!("{key}[1]"), sec.cx.line_of(v), &v.get_ref().0)?;
            }
        }
        if let Some(a) = sec.get(field!(w, axis)) {
            not_y(sec, &a.choice())?;
        }
    }
    for (k, st) in p.file.stage.0.iter().enumerate() {
        let entries = |what: &str| Section::entries(&p.cx, &p.index, &format!("stage[{k}].{what}"));
        for (sec, g) in entries("group").iter().zip(&st.group.0) {
            drive_rules(sec, g)?;
        }
        for (sec, g) in entries("wall").iter().zip(&st.wall.0) {
            drive_rules(sec, g)?;
        }
        for (sec, l) in entries("load").iter().zip(&st.load.0) {
            load_rules(sec, l)?;
        }
    }
    if let (Some(sec), Some((normal, sliding))) =
        (Section::at(&p.cx, &p.index, "output"), &r.friction_axes)
    {
        not_y(&sec, normal)?;
        not_y(&sec, sliding)?;
    }
    if let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "thermal"), &p.file.thermal)
        && let Some(a) = sec.get(field!(t.0, profile_axis))
    {
        not_y(&sec, &a.choice())?;
    }
    Ok(())
}

/// 2D: a motion's velocity and centre keep y = 0, its axis is not y, its
/// angular velocity is about y.
fn drive_rules(sec: &Section, g: &crate::scene::parse::file::Group) -> Result<(), SceneError> {
    for (key, v) in [("velocity", &g.velocity), ("centre", &g.centre)] {
        if let Some(v) = v {
            y_zero(sec, &format!("{key}[1]"), sec.cx.line_of(v), &v.get_ref().0)?;
        }
    }
    if let Some(a) = sec.get(field!(g, axis)) {
        not_y(sec, &a.choice())?;
    }
    if let Some(w) = sec.get(field!(g, angular_velocity)) {
        about_y(sec, &w.key, w.line, &w.v)?;
    }
    Ok(())
}

/// 2D: a load's force keeps y = 0.
fn load_rules(sec: &Section, l: &crate::scene::parse::file::Load) -> Result<(), SceneError> {
    if let Some(f) = sec.get(field!(l, force)) {
        y_zero(sec, &format!("{}[1]", f.key), f.line, &f.v)?;
    }
    Ok(())
}

/// Refuses an angular velocity not about y.
fn about_y(sec: &Section, key: &str, line: usize, v: &[f64; 3]) -> Result<(), SceneError> {
    if v[0] != 0.0 || v[2] != 0.0 {
        return Err(sec.err_at(
            key,
            line,
            format!(
                "2D discs rotate about y only: x and z must be 0, got [{}, {}, {}]",
                num(v[0]),
                num(v[1]),
                num(v[2])
            ),
        ));
    }
    Ok(())
}

/// The dimension rules of one block.
pub(crate) fn block_rules(b: &BlockPlan, two_d: bool, dimension: u64) -> Result<(), SceneError> {
    let sec = &b.sec;
    let only_2d = |what: &str| {
        sec.err_at(
            "",
            sec.line(),
            format!("{what} is a 2D block (x–z plane): give [domain] dimension = 2"),
        )
    };
    match &b.body {
        Body::Laminate { .. } if !two_d => return Err(only_2d("[[laminate]]")),
        Body::Polygon { .. } if !two_d => return Err(only_2d("[[polygon]]")),
        Body::Lattice { kind, lattice, .. } if lattice.is_2d() != two_d => {
            let allowed = if two_d {
                "\"square\" or \"hexagonal\""
            } else {
                "\"cubic\" or \"fcc\""
            };
            return Err(sec.err_at(
                &kind.key,
                kind.line,
                format!(
                    "a {dimension}D scene takes kind = {allowed}, got \"{}\"",
                    kind.v.name
                ),
            ));
        }
        _ => {}
    }
    if !two_d {
        return Ok(());
    }
    match &b.body {
        Body::Explicit { positions, .. } => {
            for (i, q) in positions.v.iter().enumerate() {
                y_zero(sec, &positions.elem_key(i), positions.elem_line(i), q)?;
            }
        }
        Body::Lattice { origin, count, .. } => {
            y_zero(sec, &origin.key, origin.line, &origin.v)?;
            if count.v[1] != 1 {
                return Err(sec.err_at(
                    "count[1]",
                    count.line,
                    format!(
                        "a 2D lattice has one node along y: must be 1, got {}",
                        count.v[1]
                    ),
                ));
            }
        }
        Body::Packing { lower, upper, .. } => {
            y_zero(sec, &lower.key, lower.line, &lower.v)?;
            y_zero(sec, &upper.key, upper.line, &upper.v)?;
        }
        Body::Clusters {
            lower,
            upper,
            orientation,
            ..
        } => {
            for l in [lower, upper] {
                y_zero(sec, &format!("{}[1]", l.key), l.line, &l.v)?;
            }
            if let Some(o) = orientation.as_ref().filter(|o| o.v == "y") {
                return Err(sec.err_at(
                    &o.key,
                    o.line,
                    "a 2D scene lies in the x–z plane: orientation must be \"random\", \"x\" or \"z\"",
                ));
            }
        }
        Body::Laminate { lower, upper, .. } => {
            for l in [lower, upper] {
                y_zero(sec, &format!("{}[1]", l.key), l.line, &l.v)?;
            }
        }
        Body::Polygon { vertices, .. } => {
            for i in 0..vertices.v.len() {
                let v = vertices.elem(i);
                y_zero(sec, &format!("{}[1]", v.key), v.line, &v.v)?;
            }
        }
    }
    motions(sec, &b.velocities, &b.angular_velocities)
}

/// 2D: velocities keep y = 0; angular velocities are about y only.
fn motions(
    sec: &Section,
    velocities: &PerParticle<[f64; 3]>,
    angular: &PerParticle<[f64; 3]>,
) -> Result<(), SceneError> {
    for i in 0..velocities.len() {
        let (key, line) = velocities.at(i).unwrap_or_default();
        y_zero(sec, &key, line, &velocities.get(i, [0.0; 3]))?;
    }
    for i in 0..angular.len() {
        let v = angular.get(i, [0.0; 3]);
        if v[0] != 0.0 || v[2] != 0.0 {
            let (key, line) = angular.at(i).unwrap_or_default();
            about_y(sec, &key, line, &v)?;
        }
    }
    Ok(())
}

/// On periodic axes, every centre of an explicit list, a lattice, a
/// laminate or a polygon lies within [lower, upper] of `[domain]`.
pub(crate) fn inside_periodic_box<'m>(
    r: &Resolved,
    blocks: impl Iterator<Item = &'m Made<'m, 'm>>,
) -> Result<(), SceneError> {
    let d = &r.domain;
    if !d.periodic.iter().any(|&p| p) {
        return Ok(());
    }
    for m in blocks {
        let b = m.plan;
        if matches!(b.body, Body::Packing { .. } | Body::Clusters { .. }) {
            continue;
        }
        for (i, q) in m.positions.iter().enumerate() {
            for a in 0..3 {
                if d.periodic[a] && (q[a] < d.box_lower[a] || q[a] > d.box_upper[a]) {
                    let (line, key) = match &b.body {
                        Body::Explicit { positions, .. } => {
                            (positions.elem_line(i), positions.elem_key(i))
                        }
                        Body::Lattice { origin, .. } => (origin.line, origin.key.clone()),
                        _ => (b.sec.line(), format!("particle[{i}]")),
                    };
                    let what = if b.kind == BlockKind::Lattice {
                        format!("node {i} at ")
                    } else {
                        String::new()
                    };
                    return Err(b.sec.err_at(
                        &key,
                        line,
                        format!(
                            "{what}{} = {} is outside the periodic box [{}, {}] of [domain]",
                            AXES[a],
                            num(q[a]),
                            num(d.box_lower[a]),
                            num(d.box_upper[a])
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
