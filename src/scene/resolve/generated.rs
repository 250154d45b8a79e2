//! The blocks made by the other generators: `[[clusters]]`, and the 2D
//! `[[laminate]]` and `[[polygon]]` of the composite-machining scenes.

use crate::build::clusters::{ClusterSpec, DEFAULT_SIZE, MAX_COUNT, MAX_SIZE, Orientation};
use crate::build::laminate::{LaminateSpec, parse_pattern};
use crate::build::lattice::LatticeKind;
use crate::scene::error::SceneError;
use crate::scene::parse::choices::{OrientationName, PlaneLattice};
use crate::scene::parse::file;
use crate::scene::parse::values::Choice;
use crate::scene::parse::{Loc, Section, field};
use crate::scene::source::BlockKind;

use super::blocks::{BlockPlan, Body, Entry, Ids, PerParticle, block_ids, ids};
use super::materials::positive;
use super::names::{Names, resolve};

pub(crate) fn clusters<'p>(
    (sec, t, offset): Entry<'p, file::Clusters>,
    names: &Names,
    two_d: bool,
    tolerances: &[f64],
) -> Result<BlockPlan<'p>, SceneError> {
    let material = sec.need(field!(t, material))?;
    let solid = sec.get(field!(t, solid));
    if solid.is_none() {
        return Err(sec.err_at(
            "solid",
            sec.line(),
            "required key is missing: the particles of a cluster are joined by the joints of their solid (give an unbreakable [[solid]] for the paper's plates)",
        ));
    }
    let ids = ids(
        &sec,
        Some(material),
        sec.get(field!(t, group)),
        solid,
        names,
    )?;
    let lower = sec.need(field!(t, lower))?;
    let upper = sec.need(field!(t, upper))?;
    let radius = sec.need(field!(t, radius))?;
    sec.check(&radius, radius.v > 0.0, "must be > 0")?;
    let size = match sec.get(field!(t, size)) {
        Some(s) if s.v == 0 || s.v > MAX_SIZE => {
            return Err(sec.err_at(
                &s.key,
                s.line,
                format!("must be in 1..={MAX_SIZE}, got {}", s.v),
            ));
        }
        Some(s) => s.v,
        None => DEFAULT_SIZE,
    };
    let count = sec.need(field!(t, count))?;
    if count.v == 0 || count.v > MAX_COUNT {
        return Err(sec.err_at(
            &count.key,
            count.line,
            format!("must be in 1..={MAX_COUNT}, got {}", count.v),
        ));
    }
    let seed = sec.get(field!(t, seed)).map_or(0, |l| l.v);
    let orientation = sec.get(field!(t, orientation));
    let max_attempts = match sec.get(field!(t, max_attempts)) {
        Some(l) if l.v == 0 => return Err(sec.err_at(&l.key, l.line, "must be ≥ 1, got 0")),
        other => other.map(|l| l.v),
    };
    let spec = ClusterSpec {
        two_d,
        lower: lower.v,
        upper: upper.v,
        radius: radius.v,
        size,
        count: count.v,
        seed,
        orientation: match orientation.as_ref().map(|o| o.v.value) {
            Some(OrientationName::X) => Orientation::Axis(0),
            Some(OrientationName::Y) => Orientation::Axis(1),
            Some(OrientationName::Z) => Orientation::Axis(2),
            Some(OrientationName::Random) | None => Orientation::Random,
        },
        max_attempts,
        tolerance: ids.solid.map_or(0.0, |s| tolerances[s]),
    };
    Ok(BlockPlan {
        kind: BlockKind::Clusters,
        offset,
        ids,
        velocities: sec.get(field!(t, velocity)).into(),
        angular_velocities: PerParticle::None,
        body: Body::Clusters {
            spec,
            lower,
            upper,
            radius,
            count,
            orientation: orientation.map(|o| Loc {
                v: o.v.name,
                line: o.line,
                key: o.key,
            }),
        },
        sec,
    })
}

fn plane_lattice(kind: Option<Loc<Choice<PlaneLattice>>>) -> LatticeKind {
    match kind.map(|k| k.v.value) {
        Some(PlaneLattice::Square) => LatticeKind::Square,
        _ => LatticeKind::Hexagonal,
    }
}

/// A name, resolved among `defined` if given.
fn optional(
    sec: &Section,
    name: Option<Loc<String>>,
    what: &str,
    defined: &[&str],
) -> Result<Option<usize>, SceneError> {
    name.map(|n| resolve(sec, &n, what, defined)).transpose()
}

pub(crate) fn laminate<'p>(
    (sec, t, offset): Entry<'p, file::Laminate>,
    names: &Names,
) -> Result<BlockPlan<'p>, SceneError> {
    let lower = sec.need(field!(t, lower))?;
    let upper = sec.need(field!(t, upper))?;
    let radius = sec.req("radius", positive(&sec, sec.get(field!(t, radius)))?)?;
    let angle = sec.need(field!(t, angle))?;
    sec.check(
        &angle,
        angle.v.abs() <= 360.0,
        "must be an angle in degrees within [-360, 360]",
    )?;
    let pattern = sec.need(field!(t, pattern))?;
    let rows = parse_pattern(&pattern.v)
        .map_err(|e| sec.err_at(&pattern.key, pattern.line, e.to_string()))?;
    let spec = LaminateSpec {
        lower: [lower.v[0], lower.v[2]],
        upper: [upper.v[0], upper.v[2]],
        radius: radius.v,
        kind: plane_lattice(sec.get(field!(t, kind))),
        angle: angle.v.to_radians(),
        pattern: rows,
    };
    let fibre = sec.need(field!(t, fibre_material))?;
    let matrix = sec.need(field!(t, matrix_material))?;
    let (materials, groups, solids) = (names.materials(), names.groups(), names.solids());
    let solid = optional(&sec, sec.get(field!(t, solid)), "solid", &solids)?;
    let group = optional(&sec, sec.get(field!(t, group)), "group", &groups)?.unwrap_or(0);
    let base_group_name = sec.get(field!(t, base_group));
    // thickness of the held layers along the bottom, the left and the right side
    let mut base = [0.0f64; 3];
    let layers = [
        sec.get(field!(t, base_bottom)),
        sec.get(field!(t, base_left)),
        sec.get(field!(t, base_right)),
    ];
    for (k, l) in layers.into_iter().enumerate() {
        let Some(l) = l else { continue };
        sec.check(&l, l.v >= 0.0, "must be ≥ 0")?;
        if base_group_name.is_none() {
            return Err(sec.err_at(
                &l.key,
                l.line,
                "is only used with base_group (the group of the particles within these distances of the box's sides)",
            ));
        }
        base[k] = l.v;
    }
    if base_group_name.is_some() && base.iter().all(|t| *t == 0.0) {
        return Err(sec.err_at(
            "base_bottom",
            sec.key_line("base_group"),
            "base_group needs a held layer: give base_bottom, base_left or base_right > 0",
        ));
    }
    let base_group = optional(&sec, base_group_name, "group", &groups)?.unwrap_or(0);
    let fibre = resolve(&sec, &fibre, "material", &materials)?;
    let matrix = resolve(&sec, &matrix, "material", &materials)?;
    let part = |material, group| Ids {
        material,
        group,
        solid,
    };
    let parts = [
        part(fibre, group),
        part(matrix, group),
        part(fibre, base_group),
        part(matrix, base_group),
    ];
    Ok(BlockPlan {
        kind: BlockKind::Generated,
        offset,
        ids: parts[0],
        velocities: PerParticle::None,
        angular_velocities: PerParticle::None,
        body: Body::Laminate {
            spec,
            lower,
            upper,
            radius,
            base,
            parts,
        },
        sec,
    })
}

pub(crate) fn polygon<'p>(
    (mut sec, t, offset): Entry<'p, file::Polygon>,
    names: &Names,
) -> Result<BlockPlan<'p>, SceneError> {
    let ids = block_ids!(sec, t, names)?;
    let radius = sec.req("radius", positive(&sec, sec.get(field!(t, radius)))?)?;
    let kind = plane_lattice(sec.get(field!(t, kind)));
    let vertices = sec.req("vertices", sec.list(field!(t, vertices)))?;
    sec.record(&vertices);
    Ok(BlockPlan {
        kind: BlockKind::Generated,
        offset,
        ids,
        velocities: PerParticle::None,
        angular_velocities: PerParticle::None,
        body: Body::Polygon {
            vertices,
            radius,
            kind,
        },
        sec,
    })
}
