//! `[[group]]` and `[[solid]]` (with its `[[solid.law]]` entries): how
//! particles move together, and the joints that hold them.

use grit_mechanical::Vec3;
use grit_mechanical::joint_laws::PairLawSpec;
use grit_mechanical::setup::{BondLawSpec, GroupSpec, Motion, RuptureSpec};

use super::materials::{damping, non_negative, positive};
use super::names::{material_pair, name, resolve_pair, unique};
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::MotionKind;
use crate::scene::parse::file::BondKeys;
use crate::scene::parse::{Parsed, Section, field};

/// Default bond tolerance, as a fraction of the smaller radius.
pub(crate) const DEFAULT_TOLERANCE: f64 = 0.05;

pub(crate) fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The groups, "free" (group 0) first; with the sections of the others.
pub(crate) fn groups(p: &Parsed) -> Result<(Vec<GroupSpec>, Vec<Section<'_>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "group");
    let mut specs = vec![GroupSpec {
        name: "free".into(),
        motion: Motion::Free,
    }];
    let mut names = Vec::with_capacity(secs.len());
    for (sec, g) in secs.iter().zip(&p.file.group.0) {
        let n = name(sec, sec.get(field!(g, name)))?;
        if n.v == "free" {
            return Err(sec.err(
                "name",
                "\"free\" is the implicit group of free particles (group 0); leave `group` out of a block to use it",
            ));
        }
        let motion = group_motion(sec, g)?;
        specs.push(GroupSpec {
            name: n.v.clone(),
            motion,
        });
        names.push(n);
    }
    unique("group", &secs.iter().zip(&names).collect::<Vec<_>>())?;
    Ok((specs, secs))
}

/// `motion` and the keys it takes: `velocity` (velocity, force), `axis` and
/// `force` (force).
fn group_motion(sec: &Section, g: &crate::scene::parse::file::Group) -> Result<Motion, SceneError> {
    let motion = sec.need(field!(g, motion))?;
    let velocity = sec.get(field!(g, velocity));
    let axis = sec.get(field!(g, axis));
    let force = sec.get(field!(g, force));
    let not_for = |key: &str, used: &str| -> SceneError {
        sec.err(
            key,
            format!(
                "is only used with {used}, not with motion = \"{}\"",
                motion.v.name
            ),
        )
    };
    Ok(match motion.v.value {
        MotionKind::Free | MotionKind::Fixed => {
            if velocity.is_some() {
                return Err(not_for("velocity", "motion = \"velocity\" or \"force\""));
            }
            if axis.is_some() {
                return Err(not_for("axis", "motion = \"force\""));
            }
            if force.is_some() {
                return Err(not_for("force", "motion = \"force\""));
            }
            if motion.v.value == MotionKind::Free {
                Motion::Free
            } else {
                Motion::Fixed
            }
        }
        MotionKind::Velocity => {
            if axis.is_some() {
                return Err(not_for("axis", "motion = \"force\""));
            }
            if force.is_some() {
                return Err(not_for("force", "motion = \"force\""));
            }
            Motion::Velocity(v3(sec.req("velocity", velocity)?.v))
        }
        MotionKind::Force => {
            let a = sec.req("axis", axis)?;
            let f = sec.req("force", force)?;
            let ax = a.v.value.index();
            if let Some(l) = &velocity
                && l.v[ax] != 0.0
            {
                return Err(sec.err_at(
                    &format!("velocity[{ax}]"),
                    l.line,
                    format!(
                        "the velocity along axis {} is free under motion = \"force\": give 0, got {}",
                        a.v.name,
                        num(l.v[ax])
                    ),
                ));
            }
            Motion::Force {
                axis: ax,
                force: f.v,
                velocity: v3(velocity.map_or([0.0; 3], |l| l.v)),
            }
        }
    })
}

/// A solid: its name, bonding tolerance and own joint law.
pub(crate) struct SolidPlan {
    pub name: String,
    pub tolerance: f64,
    pub bond: BondLawSpec,
}

/// The solids, names unique; with their sections.
pub(crate) fn solids(p: &Parsed) -> Result<(Vec<SolidPlan>, Vec<Section<'_>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "solid");
    let mut plans = Vec::with_capacity(secs.len());
    let mut names = Vec::with_capacity(secs.len());
    for (sec, s) in secs.iter().zip(&p.file.solid.0) {
        let n = name(sec, sec.get(field!(s, name)))?;
        let tolerance =
            non_negative(sec, sec.get(field!(s, tolerance)))?.map_or(DEFAULT_TOLERANCE, |l| l.v);
        let bond = bond_law(sec, s.bond())?;
        plans.push(SolidPlan {
            name: n.v.clone(),
            tolerance,
            bond,
        });
        names.push(n);
    }
    unique("solid", &secs.iter().zip(&names).collect::<Vec<_>>())?;
    Ok((plans, secs))
}

/// The joint-law keys of a `[[solid]]` (or a `[[solid.law]]`): stiffnesses,
/// damping and exactly one rupture law (paper eq. 5–6).
pub(crate) fn bond_law(sec: &Section, b: BondKeys) -> Result<BondLawSpec, SceneError> {
    let stiffness = sec
        .req("stiffness", positive(sec, sec.get(field!(b, stiffness)))?)?
        .v;
    let tangential_stiffness = sec
        .req(
            "tangential_stiffness",
            positive(sec, sec.get(field!(b, tangential_stiffness)))?,
        )?
        .v;
    let damping = damping(sec, sec.get(field!(b, damping)))?;
    let yield_force = positive(sec, sec.get(field!(b, yield_force)))?;
    let normal = positive(sec, sec.get(field!(b, normal_rupture)))?;
    let tangential = positive(sec, sec.get(field!(b, tangential_rupture)))?;
    let unbreakable = sec.get(field!(b, unbreakable));
    // Which of the three rupture choices are given, with their lines.
    let mut given: Vec<(&str, usize)> = Vec::new();
    if let Some(l) = &yield_force {
        given.push(("yield_force", l.line));
    }
    if let Some(l) = normal.as_ref().or(tangential.as_ref()) {
        given.push((
            if normal.is_some() {
                "normal_rupture"
            } else {
                "tangential_rupture"
            },
            l.line,
        ));
    }
    if let Some(l) = unbreakable.as_ref().filter(|l| l.v) {
        given.push(("unbreakable", l.line));
    }
    const CHOICES: &str = "give exactly one of yield_force, normal_rupture + tangential_rupture, or unbreakable = true";
    let rupture = match given.as_slice() {
        [] => {
            return Err(sec.err_at(
                "yield_force",
                sec.line(),
                format!("no rupture law: {CHOICES}"),
            ));
        }
        [_] => {
            if let Some(y) = yield_force {
                RuptureSpec::Equivalent { yield_force: y.v }
            } else if unbreakable.is_some_and(|l| l.v) {
                RuptureSpec::Unbreakable
            } else {
                let n = sec.req("normal_rupture", normal)?;
                let t = sec.req("tangential_rupture", tangential)?;
                RuptureSpec::Separate {
                    normal: n.v,
                    tangential: t.v,
                }
            }
        }
        [(first, _), (second, line), ..] => {
            return Err(sec.err_at(
                second,
                *line,
                format!("{second} and {first} are both given: {CHOICES}"),
            ));
        }
    };
    Ok(BondLawSpec {
        stiffness,
        tangential_stiffness,
        damping,
        rupture,
    })
}

/// The `[[solid.law]]` entries of each solid, in solid order, with names
/// unique across the scene (the solids' own laws are named after them).
pub(crate) fn solid_laws(
    p: &Parsed,
    solids: &[SolidPlan],
    solid_secs: &[Section],
    materials: &[&str],
) -> Result<Vec<Vec<PairLawSpec>>, SceneError> {
    let mut out = Vec::with_capacity(solids.len());
    // (name, line) of every law so far: the solids' own first
    let mut names: Vec<(String, usize)> = solids
        .iter()
        .zip(solid_secs)
        .map(|(s, sec)| (s.name.clone(), sec.line()))
        .collect();
    for (k, solid) in solids.iter().enumerate() {
        let mut laws: Vec<(PairLawSpec, usize)> = Vec::new();
        let secs = Section::entries(&p.cx, &p.index, &format!("solid[{k}].law"));
        for (sec, law) in secs.into_iter().zip(&p.file.solid.0[k].law.0) {
            let n = name(&sec, sec.get(field!(law, name)))?;
            if let Some((_, line)) = names.iter().find(|(m, _)| *m == n.v) {
                return Err(sec.err_at(
                    &n.key,
                    n.line,
                    format!(
                        "a joint law \"{}\" is already defined at line {line} (a solid's own law takes the solid's name)",
                        n.v
                    ),
                ));
            }
            names.push((n.v.clone(), n.line));
            let list = sec.list(field!(law, materials));
            let materials_key = material_pair(&sec, list)?;
            let pair = resolve_pair(&sec, &materials_key, materials)?;
            if let Some((_, line)) = laws.iter().find(|(l, _)| l.materials == pair) {
                return Err(sec.err_at(
                    &materials_key.key,
                    materials_key.line,
                    format!(
                        "the pair \"{}\"–\"{}\" already has a law in solid \"{}\" at line {line}",
                        materials_key.v[0], materials_key.v[1], solid.name
                    ),
                ));
            }
            let bond = bond_law(&sec, law.bond())?;
            laws.push((
                PairLawSpec {
                    name: n.v,
                    materials: pair,
                    bond: bond.into(),
                },
                sec.line(),
            ));
        }
        out.push(laws.into_iter().map(|(l, _)| l).collect());
    }
    Ok(out)
}
