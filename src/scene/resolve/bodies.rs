//! `[[group]]` and `[[solid]]` (with its `[[solid.law]]` entries): how
//! particles move together, and the joints that hold them, each joint law
//! read by its bond law's parameter table (`joint_model`, the registry of
//! `grit_mechanical::models::bond`).

use grit_mechanical::Vec3;
use grit_mechanical::joint_laws::PairLawSpec;
use grit_mechanical::models::bond::{BOND_LAWS, DEFAULT_BOND_LAW};
use grit_mechanical::ramp::Ramp;
use grit_mechanical::setup::{BondSpec, GroupSpec, LoadSpec, Motion, Rotation};

use super::materials::non_negative;
use super::models::{Kind, rule_error};
use super::names::{material_pair, name, resolve_pair, unique};
use crate::scene::bulk::{self, BulkPlan};
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::MotionKind;
use crate::scene::parse::file::{SolidKeys, SolidLawKeys};
use crate::scene::parse::model::{ModelKeys, ModelTable};
use crate::scene::parse::{Loc, LocList, Parsed, Section, field};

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
        ramp: Default::default(),
        rotation: Rotation::None,
        centre: None,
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
        if let Some(w) = sec.get(field!(g, spin)) {
            return Err(sec.err_at(
                &w.key,
                w.line,
                "is a key of [[wall]] and [[stage.wall]]: a group turns by angular_velocity",
            ));
        }
        let motion = group_motion(sec, g)?;
        let ramp = group_ramp(sec, g, &motion)?;
        let (rotation, centre) = group_rotation(sec, g, &motion)?;
        specs.push(GroupSpec {
            name: n.v.clone(),
            motion,
            ramp,
            rotation,
            centre,
        });
        names.push(n);
    }
    unique("group", &secs.iter().zip(&names).collect::<Vec<_>>())?;
    Ok((specs, secs))
}

/// The `[[load]]` entries: each on a `[[group]]` of free particles, its
/// force, its ramp (the 2D rule is `check::dimension`'s).
pub(crate) fn loads(
    p: &Parsed,
    names: &[&str],
    groups: &[GroupSpec],
) -> Result<Vec<LoadSpec>, SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "load");
    loads_in(&secs, &p.file.load.0, names, groups)
}

/// The loads of the tables `loads` (`[[load]]`, `[[stage.load]]`), each
/// located by its section of `secs`.
pub(crate) fn loads_in(
    secs: &[Section],
    loads: &[crate::scene::parse::file::Load],
    names: &[&str],
    groups: &[GroupSpec],
) -> Result<Vec<LoadSpec>, SceneError> {
    let mut out = Vec::new();
    for (sec, l) in secs.iter().zip(loads) {
        let name = sec.need(field!(l, group))?;
        let group = super::names::resolve(sec, &name, "group", names)?;
        if groups[group].motion != Motion::Free {
            return Err(sec.err_at(
                &name.key,
                name.line,
                format!(
                    "group \"{}\" is rigid: a load acts on free particles (a rigid group takes a force through motion = \"force\")",
                    name.v
                ),
            ));
        }
        let force = sec.need(field!(l, force))?;
        let ramp = ramp(
            sec,
            sec.get(field!(l, ramp_time)),
            sec.list(field!(l, ramp_times)),
            sec.list(field!(l, ramp_factors)),
        )?;
        out.push(LoadSpec {
            group,
            force: v3(force.v),
            ramp,
        });
    }
    Ok(out)
}

/// `ramp_time` (f from 0 to 1 over it) or `ramp_times` with
/// `ramp_factors` (f through the points, times increasing), on a group whose
/// motion imposes a velocity or a force.
pub(crate) fn group_ramp(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
    motion: &Motion,
) -> Result<Ramp, SceneError> {
    let time = sec.get(field!(g, ramp_time));
    let times = sec.list(field!(g, ramp_times));
    let factors = sec.list(field!(g, ramp_factors));
    let first = [
        time.as_ref().map(|l| ("ramp_time", l.line)),
        times.as_ref().map(|l| ("ramp_times", l.line)),
        factors.as_ref().map(|l| ("ramp_factors", l.line)),
    ]
    .into_iter()
    .flatten()
    .next();
    let turns = g.angular_velocity.is_some()
        && g.rotation.as_ref().is_none_or(|r| {
            r.get_ref().value == crate::scene::parse::choices::RotationKind::Imposed
        });
    if let Some((key, line)) = first
        && (*motion == Motion::Free || (*motion == Motion::Fixed && !turns))
    {
        return Err(sec.err_at(
            &sec.full_key(key),
            line,
            "ramps an imposed velocity, force or angular velocity: only with motion = \"velocity\" or \"force\", or an imposed angular_velocity",
        ));
    }
    ramp(sec, time, times, factors)
}

/// A ramp from `ramp_time` (f from 0 to 1 over it), or from `ramp_times`
/// with `ramp_factors` (f through the points, times increasing); none
/// without them.
pub(crate) fn ramp(
    sec: &Section,
    time: Option<Loc<f64>>,
    times: Option<LocList<f64>>,
    factors: Option<LocList<f64>>,
) -> Result<Ramp, SceneError> {
    match (time, times, factors) {
        (Some(t), None, None) => {
            sec.check(&t, t.v > 0.0 && t.v.is_finite(), "must be > 0 and finite")?;
            Ok(Ramp::linear(t.v))
        }
        (Some(_), Some(l), _) | (Some(_), None, Some(l)) => Err(sec.err_at(
            &l.key,
            l.line,
            "ramp_time and a ramp table (ramp_times, ramp_factors) are both given: give one",
        )),
        (None, Some(times), Some(factors)) => {
            if times.v.len() != factors.v.len() || times.v.len() < 2 {
                return Err(sec.err_at(
                    &factors.key,
                    factors.line,
                    format!(
                        "needs as many factors as ramp_times, at least two: {} times, {} factors",
                        times.v.len(),
                        factors.v.len()
                    ),
                ));
            }
            // every number is finite already (`parse::values::Num`)
            for i in 0..times.v.len() {
                let t = times.v[i];
                if t < 0.0 {
                    let at = times.elem(i);
                    return Err(sec.err_at(
                        &at.key,
                        at.line,
                        format!("must be ≥ 0 and finite, got {}", num(t)),
                    ));
                }
                if i > 0 && t <= times.v[i - 1] {
                    let at = times.elem(i);
                    return Err(sec.err_at(
                        &at.key,
                        at.line,
                        format!(
                            "the times must increase: {} after {}",
                            num(t),
                            num(times.v[i - 1])
                        ),
                    ));
                }
            }
            Ok(Ramp {
                points: times.v.into_iter().zip(factors.v).collect(),
            })
        }
        (None, Some(_), None) => Err(sec.missing("ramp_factors")),
        (None, None, Some(_)) => Err(sec.missing("ramp_times")),
        (None, None, None) => Ok(Ramp::default()),
    }
}

/// `angular_velocity`, `rotation` and `centre` of a rigid group: how it
/// turns about its centre.
pub(crate) fn group_rotation(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
    motion: &Motion,
) -> Result<(Rotation, Option<grit_mechanical::Vec3>), SceneError> {
    use crate::scene::parse::choices::RotationKind;
    let omega = sec.get(field!(g, angular_velocity));
    let kind = sec.get(field!(g, rotation));
    let centre = sec.get(field!(g, centre));
    let first = [
        omega.as_ref().map(|l| (&l.key, l.line)),
        kind.as_ref().map(|l| (&l.key, l.line)),
        centre.as_ref().map(|l| (&l.key, l.line)),
    ]
    .into_iter()
    .flatten()
    .next();
    let Some((key, line)) = first else {
        return Ok((Rotation::None, None));
    };
    if *motion == Motion::Free {
        return Err(sec.err_at(
            key,
            line,
            "turns a rigid group: not with motion = \"free\" (free particles turn on their own)",
        ));
    }
    let w = v3(omega.as_ref().map_or([0.0; 3], |l| l.v));
    let rotation = match kind.map(|k| k.v.value) {
        Some(RotationKind::Free) => Rotation::Free(w),
        Some(RotationKind::Imposed) | None => match &omega {
            Some(_) => Rotation::Imposed(w),
            None => return Err(sec.missing("angular_velocity")),
        },
    };
    Ok((rotation, centre.map(|c| v3(c.v))))
}

/// `motion` and the keys it takes: `velocity` (velocity, force), `axis` and
/// `force` (force).
pub(crate) fn group_motion(
    sec: &Section,
    g: &crate::scene::parse::file::Group,
) -> Result<Motion, SceneError> {
    let motion = sec.need(field!(g, motion))?;
    let velocity = sec.get(field!(g, velocity));
    let axis = sec.get(field!(g, axis));
    let force = sec.get(field!(g, force));
    let gain = sec.get(field!(g, servo_gain));
    let max_speed = sec.get(field!(g, max_speed));
    if motion.v.value != MotionKind::Servo
        && let Some(l) = gain.as_ref().or(max_speed.as_ref())
    {
        return Err(sec.err_at(
            &l.key,
            l.line,
            format!(
                "is only used with motion = \"servo\", not with motion = \"{}\"",
                motion.v.name
            ),
        ));
    }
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
        MotionKind::Force | MotionKind::Servo => {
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
                        "the velocity along axis {} is free under motion = \"{}\": give 0, got {}",
                        a.v.name,
                        motion.v.name,
                        num(l.v[ax])
                    ),
                ));
            }
            let velocity = v3(velocity.map_or([0.0; 3], |l| l.v));
            if motion.v.value == MotionKind::Force {
                Motion::Force {
                    axis: ax,
                    force: f.v,
                    velocity,
                }
            } else {
                let gain = sec.req("servo_gain", gain)?;
                sec.check(
                    &gain,
                    gain.v > 0.0 && gain.v.is_finite(),
                    "must be > 0 and finite (velocity per force)",
                )?;
                let max_speed = sec.req("max_speed", max_speed)?;
                sec.check(
                    &max_speed,
                    max_speed.v > 0.0 && max_speed.v.is_finite(),
                    "must be > 0 and finite",
                )?;
                Motion::Servo {
                    axis: ax,
                    force: f.v,
                    gain: gain.v,
                    max_speed: max_speed.v,
                    velocity,
                }
            }
        }
    })
}

/// A solid: its name, bonding tolerance and own joint law.
pub(crate) struct SolidPlan {
    pub name: String,
    pub tolerance: f64,
    /// Where the scene gives `tolerance` (None: the default).
    pub tolerance_at: Option<(String, usize)>,
    pub bond: BondSpec,
    /// Its `joint_model`, and where the scene gives it.
    pub model: JointModelOf,
    /// `bulk = { … }`, if given.
    pub bulk: Option<BulkPlan>,
}

/// A table's joint model: the table as a message names it (`solid "a"`,
/// `joint law "f"`), its keyword, and the line of its `joint_model` (the
/// table's line when it takes the default).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointModelOf {
    pub what: String,
    pub keyword: &'static str,
    pub line: usize,
}

/// The refusal of a table whose joint model is not the scene's (`first`,
/// the first solid's): a scene has one bond law, as `BondLaws` holds one.
pub(crate) fn mixed_joint_models(first: &JointModelOf, this: &JointModelOf) -> Option<String> {
    (this.keyword != first.keyword).then(|| {
        format!(
            "{} has joint_model \"{}\" and {} has \"{}\": \
             a scene has one joint model for all its solids and joint laws",
            this.what, this.keyword, first.what, first.keyword
        )
    })
}

/// The bond laws, with their tables for a `[[solid]]` or a `[[solid.law]]`.
fn joint_models() -> Kind {
    Kind {
        key: "joint_model",
        noun: "joint model",
        models: BOND_LAWS.iter().map(|m| (m.keyword, m.params)).collect(),
    }
}

/// The joint law of a `[[solid]]` or a `[[solid.law]]` (`keys`: the bond-law
/// keys its table takes): its `joint_model` (or `default`) and that law's
/// keys, read by the law's table and its rule (for the paper's law, eq. 5–6:
/// stiffnesses, damping and exactly one rupture law).
fn joint_law(
    sec: &Section,
    what: String,
    (picked, given): (Option<Loc<String>>, &ModelKeys),
    keys: &[&str],
    default: &str,
    bulk: Option<&mut (BulkPlan, Vec<&'static str>)>,
) -> Result<(BondSpec, JointModelOf), SceneError> {
    let kind = joint_models();
    let line = picked.as_ref().map_or(sec.line(), |l| l.line);
    let model = kind.pick(sec, picked, default)?;
    let derived: &[&str] = bulk.as_ref().map_or(&[], |(_, replaced)| replaced);
    let mut values = kind.values(sec, given, keys, model, derived)?;
    if let Some((plan, replaced)) = bulk {
        plan.take_law(sec, given, model, replaced, &mut values)?;
    }
    let bond = BondSpec::from_values(model.0, &values)
        .expect("a registered law with its required values")
        .map_err(|e| rule_error(sec, given, e))?;
    let keyword = model.0;
    Ok((
        bond,
        JointModelOf {
            what,
            keyword,
            line,
        },
    ))
}

/// The solids, names unique, of one joint model; with their sections.
pub(crate) fn solids(p: &Parsed) -> Result<(Vec<SolidPlan>, Vec<Section<'_>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "solid");
    let mut plans: Vec<SolidPlan> = Vec::with_capacity(secs.len());
    let mut names = Vec::with_capacity(secs.len());
    for (k, (sec, s)) in secs.iter().zip(&p.file.solid.0).enumerate() {
        let n = name(sec, sec.get(field!(s.keys, name)))?;
        let tolerance = non_negative(sec, sec.get(field!(s.keys, tolerance)))?;
        let tolerance_at = tolerance.as_ref().map(|l| (l.key.clone(), l.line));
        let tolerance = tolerance.map_or(DEFAULT_TOLERANCE, |l| l.v);
        let mut bulk = bulk::read(p, sec, k, s.keys.bulk.as_ref())?;
        if let Some((plan, _)) = &bulk
            && !s.keys.law.0.is_empty()
        {
            return Err(bulk::refuse(
                p,
                plan,
                "needs one joint law: a solid with [[solid.law]] entries (a composite) keeps its micro parameters",
            ));
        }
        let (bond, model) = joint_law(
            sec,
            format!("solid \"{}\"", n.v),
            (sec.get(field!(s.keys, joint_model)), &s.model),
            SolidKeys::model_keys(),
            DEFAULT_BOND_LAW,
            bulk.as_mut(),
        )?;
        if let Some(first) = plans.first()
            && let Some(message) = mixed_joint_models(&first.model, &model)
        {
            return Err(sec.err_at("joint_model", model.line, message));
        }
        plans.push(SolidPlan {
            name: n.v.clone(),
            tolerance,
            tolerance_at,
            bond,
            model,
            bulk: bulk.map(|(plan, _)| plan),
        });
        names.push(n);
    }
    unique("solid", &secs.iter().zip(&names).collect::<Vec<_>>())?;
    Ok((plans, secs))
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
        for (sec, law) in secs.into_iter().zip(&p.file.solid.0[k].keys.law.0) {
            let n = name(&sec, sec.get(field!(law.keys, name)))?;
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
            let list = sec.list(field!(law.keys, materials));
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
            let (bond, model) = joint_law(
                &sec,
                format!("joint law \"{}\"", n.v),
                (sec.get(field!(law.keys, joint_model)), &law.model),
                SolidLawKeys::model_keys(),
                solid.model.keyword,
                None,
            )?;
            if let Some(message) = mixed_joint_models(&solids[0].model, &model) {
                return Err(sec.err_at("joint_model", model.line, message));
            }
            laws.push((
                PairLawSpec {
                    name: n.v,
                    materials: pair,
                    bond,
                },
                sec.line(),
            ));
        }
        out.push(laws.into_iter().map(|(l, _)| l).collect());
    }
    Ok(out)
}
