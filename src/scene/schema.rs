//! The scene schema: which keys each table takes, read into located raw
//! values with the limits that concern one key at a time. Cross-references
//! (names), dimension rules and particle generation are in `validate`.

use grit_mechanical::Vec3;
use grit_mechanical::models::contact::{ContactModelEntry, DEFAULT_CONTACT_MODEL};
use grit_mechanical::models::param::{Fallback, Param};
use grit_mechanical::setup::{BondLawSpec, ContactSpec, InteractionContact, Motion, RuptureSpec};
use std::sync::LazyLock;
use toml_edit::{Item, Table, Value};

use super::error::{SceneError, num};
use super::generate::{LatticeKind, MAX_PARTICLES, PackingMethod, RadiusLaw, Target};
use super::locate::BlockKind;
use super::reader::{Cx, Loc, LocList, Section, type_name};

pub(crate) const TOP_KEYS: &[&str] = &[
    "title",
    "units",
    "domain",
    "time",
    "neighbour",
    "stop",
    "output",
    "material",
    "interaction",
    "group",
    "solid",
    "particles",
    "lattice",
    "packing",
    "clusters",
    "damage",
    "thermal",
    "coupling",
    "laminate",
    "polygon",
    "cutting",
    "study",
];
pub(crate) const UNITS_KEYS: &[&str] = &["length", "mass", "time", "force", "energy", "velocity"];
pub(crate) const DOMAIN_KEYS: &[&str] = &["dimension", "periodic", "lower", "upper", "gravity"];
pub(crate) const TIME_KEYS: &[&str] = &["step_fraction", "step", "impact_speed"];
pub(crate) const NEIGHBOUR_KEYS: &[&str] = &["skin"];
pub(crate) const STOP_KEYS: &[&str] = &["end_time", "steps", "broken_bonds", "detached"];
pub(crate) const DETACHED_KEYS: &[&str] = &["solid", "count"];
pub(crate) const OUTPUT_KEYS: &[&str] = &[
    "every",
    "file",
    "friction_group",
    "normal_axis",
    "sliding_axis",
];
/// `name`, `density`, `contact_model` and the keys of every contact model
/// (`grit_mechanical::models::contact::CONTACT_MODELS`; each material takes its
/// own model's, see [`read_contact`]).
pub(crate) static MATERIAL_KEYS: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
    let mut keys = vec!["name", "density", "contact_model"];
    keys.extend(grit_mechanical::models::contact::material_keys());
    keys
});
/// `materials` and the interaction keys of every contact model.
pub(crate) static INTERACTION_KEYS: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
    let mut keys = vec!["materials"];
    keys.extend(grit_mechanical::models::contact::interaction_keys());
    keys
});
pub(crate) const GROUP_KEYS: &[&str] = &["name", "motion", "velocity", "axis", "force"];
pub(crate) const SOLID_KEYS: &[&str] = &[
    "name",
    "tolerance",
    "stiffness",
    "tangential_stiffness",
    "damping",
    "yield_force",
    "normal_rupture",
    "tangential_rupture",
    "unbreakable",
    "law",
];
pub(crate) const PARTICLES_KEYS: &[&str] = &[
    "material",
    "group",
    "solid",
    "positions",
    "radius",
    "radii",
    "velocity",
    "velocities",
    "angular_velocity",
    "angular_velocities",
];
pub(crate) const LATTICE_KEYS: &[&str] = &[
    "material",
    "group",
    "solid",
    "kind",
    "origin",
    "count",
    "radius",
    "spacing",
    "velocity",
    "angular_velocity",
];
pub(crate) const PACKING_KEYS: &[&str] = &[
    "material",
    "group",
    "solid",
    "lower",
    "upper",
    "radius",
    "radius_min",
    "radius_max",
    "count",
    "volume_fraction",
    "seed",
    "method",
    "max_attempts",
    "max_iterations",
    "velocity",
    "angular_velocity",
];

/// Default bond tolerance, as a fraction of the smaller radius.
pub(crate) const DEFAULT_TOLERANCE: f64 = 0.05;
/// Default Verlet skin, as a fraction of the mean radius.
pub(crate) const DEFAULT_SKIN: f64 = 0.2;
/// Default steps between frames.
pub(crate) const DEFAULT_EVERY: u64 = 1000;

pub(crate) fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// A top-level `[name]` table, if present.
pub(crate) fn section<'a>(
    cx: &'a Cx,
    root: &'a Table,
    name: &str,
    allowed: &[&str],
) -> Result<Option<Section<'a>>, SceneError> {
    let Some(item) = root.get(name) else {
        return Ok(None);
    };
    let key_line = root
        .get_key_value(name)
        .map(|(k, _)| cx.line_of(k.span(), 1))
        .unwrap_or(1);
    let Some(t) = item.as_table_like() else {
        return Err(cx.err(
            key_line,
            "",
            name,
            format!("expected a table [{name}], got {}", type_name(item)),
        ));
    };
    let line = cx.line_of(item.span(), key_line);
    Section::new(cx, t, format!("[{name}]"), line, allowed).map(Some)
}

/// The entries of a top-level `[[name]]` array (or an inline array of inline
/// tables), with the byte offset of each for file order. `label(table, i)`
/// names entry `i` in messages.
pub(crate) fn array_sections<'a>(
    cx: &'a Cx,
    root: &'a dyn toml_edit::TableLike,
    name: &str,
    allowed: &[&str],
    label: impl Fn(&dyn toml_edit::TableLike, usize) -> String,
) -> Result<Vec<(usize, Section<'a>)>, SceneError> {
    let Some(item) = root.get(name) else {
        return Ok(Vec::new());
    };
    let key_line = root
        .get_key_value(name)
        .map(|(k, _)| cx.line_of(k.span(), 1))
        .unwrap_or(1);
    let mut out = Vec::new();
    match item {
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                let offset = t.span().map(|s| s.start).unwrap_or(0);
                let line = cx.line_of(t.span(), key_line);
                out.push((offset, Section::new(cx, t, label(t, i), line, allowed)?));
            }
        }
        Item::Value(Value::Array(a)) => {
            for (i, v) in a.iter().enumerate() {
                let line = cx.line_of(v.span(), key_line);
                let Value::InlineTable(t) = v else {
                    return Err(cx.err(
                        line,
                        "",
                        format!("{name}[{i}]"),
                        format!(
                            "expected a table, got {}",
                            super::reader::value_type_name(v)
                        ),
                    ));
                };
                let offset = v.span().map(|s| s.start).unwrap_or(0);
                out.push((offset, Section::new(cx, t, label(t, i), line, allowed)?));
            }
        }
        other => {
            return Err(cx.err(
                key_line,
                "",
                name,
                format!(
                    "expected an array of tables [[{name}]], got {}",
                    type_name(other)
                ),
            ));
        }
    }
    Ok(out)
}

/// `name = "..."` of a table, for labels, without validation.
pub(crate) fn peek_str(t: &dyn toml_edit::TableLike, key: &str) -> Option<String> {
    t.get(key)?.as_str().map(str::to_string)
}

pub(crate) fn positive(sec: &Section, key: &str) -> Result<Option<Loc<f64>>, SceneError> {
    let v = sec.f64(key)?;
    if let Some(l) = &v {
        sec.check(l, l.v > 0.0, "must be > 0")?;
    }
    Ok(v)
}

fn non_negative(sec: &Section, key: &str) -> Result<Option<Loc<f64>>, SceneError> {
    let v = sec.f64(key)?;
    if let Some(l) = &v {
        sec.check(l, l.v >= 0.0, "must be ≥ 0")?;
    }
    Ok(v)
}

fn damping(sec: &Section, key: &str) -> Result<f64, SceneError> {
    match sec.f64(key)? {
        Some(l) => {
            sec.check(&l, (0.0..1.0).contains(&l.v), "α must be in [0, 1)")?;
            Ok(l.v)
        }
        None => Ok(0.0),
    }
}

/// The contact keys of a `[[material]]` (`interaction` false) or an
/// `[[interaction]]` (true), by the table of the contact model: the
/// material's `contact_model` (default `"linear"`), an interaction's `model`
/// (the scene's, i.e. its first material's). Each key is checked against its
/// limit ("must be > 0", "α must be in [0, 1)", ...), a required key must be
/// there, and a key of another model is refused.
fn read_model_params(
    sec: &Section,
    model: &ContactModelEntry,
    interaction: bool,
) -> Result<Vec<Option<f64>>, SceneError> {
    let (params, every): (&[Param], &[&str]) = if interaction {
        (model.interaction, &INTERACTION_KEYS)
    } else {
        (model.material, &MATERIAL_KEYS)
    };
    let own = ["name", "density", "contact_model", "materials"];
    for key in every.iter().filter(|k| !own.contains(k)) {
        if !params.iter().any(|p| p.key == *key) && sec.f64(key)?.is_some() {
            let owners: Vec<String> = grit_mechanical::models::contact::CONTACT_MODELS
                .iter()
                .filter(|m| {
                    let ps = if interaction {
                        m.interaction
                    } else {
                        m.material
                    };
                    ps.iter().any(|p| p.key == *key)
                })
                .map(|m| format!("\"{}\"", m.keyword))
                .collect();
            return Err(sec.err(
                key,
                format!(
                    "not a key of contact_model \"{}\" (it belongs to {})",
                    model.keyword,
                    owners.join(", ")
                ),
            ));
        }
    }
    let mut values = Vec::with_capacity(params.len());
    for p in params {
        let v = sec.f64(p.key)?;
        if let Some(l) = &v {
            sec.check(l, p.limit.holds(l.v), p.limit.scene_message())?;
        } else if p.fallback == Fallback::Required {
            return Err(sec.missing(p.key));
        }
        values.push(v.map(|l| l.v));
    }
    Ok(values)
}

/// The contact model of a material: its `contact_model` key, or `"linear"`.
fn contact_model(sec: &Section) -> Result<&'static ContactModelEntry, SceneError> {
    match sec.string("contact_model")? {
        None => Ok(ContactModelEntry::find(DEFAULT_CONTACT_MODEL).expect("registered")),
        Some(m) => ContactModelEntry::find(&m.v).ok_or_else(|| {
            sec.err_at(
                &m.key,
                m.line,
                format!(
                    "unknown contact model \"{}\" (known: {})",
                    m.v,
                    ContactModelEntry::known()
                ),
            )
        }),
    }
}

/// The contact keys of a material (see [`read_model_params`]).
pub(crate) fn read_contact(sec: &Section) -> Result<ContactSpec, SceneError> {
    let model = contact_model(sec)?;
    let values = read_model_params(sec, model, false)?;
    Ok(ContactSpec::from_values(model.keyword, &values).expect("registered"))
}

pub(crate) struct RawMaterial<'a> {
    pub sec: Section<'a>,
    pub name: Loc<String>,
    pub density: f64,
    pub contact: ContactSpec,
}

pub(crate) fn read_material<'a>(sec: Section<'a>) -> Result<RawMaterial<'a>, SceneError> {
    let name = sec.req("name", sec.string("name")?)?;
    if name.v.is_empty() {
        return Err(sec.err("name", "must not be empty"));
    }
    let density = sec.req("density", positive(&sec, "density")?)?.v;
    let contact = read_contact(&sec)?;
    Ok(RawMaterial {
        sec,
        name,
        density,
        contact,
    })
}

pub(crate) struct RawInteraction<'a> {
    pub sec: Section<'a>,
    pub materials: LocList<String>,
    pub contact: InteractionContact,
}

/// The `materials` key of an `[[interaction]]` or a `[[solid.law]]`: two names.
pub(crate) fn read_material_pair(sec: &Section) -> Result<LocList<String>, SceneError> {
    let materials = sec.req("materials", sec.string_list("materials")?)?;
    if materials.v.len() != 2 {
        return Err(sec.err_at(
            &materials.key,
            materials.line,
            format!("expected two material names, got {}", materials.v.len()),
        ));
    }
    Ok(materials)
}

/// An `[[interaction]]` of the scene's contact model `model` (a keyword).
pub(crate) fn read_interaction<'a>(
    sec: Section<'a>,
    model: &str,
) -> Result<RawInteraction<'a>, SceneError> {
    let materials = read_material_pair(&sec)?;
    let entry = ContactModelEntry::find(model).expect("a material's model");
    let values = read_model_params(&sec, entry, true)?;
    let contact = InteractionContact::from_values(model, &values).expect("registered");
    Ok(RawInteraction {
        sec,
        materials,
        contact,
    })
}

pub(crate) struct RawGroup<'a> {
    pub sec: Section<'a>,
    pub name: Loc<String>,
    pub motion: Motion,
    pub velocity: Option<Loc<[f64; 3]>>,
    pub axis: Option<Loc<String>>,
}

pub(crate) fn axis_index(s: &str) -> usize {
    match s {
        "x" => 0,
        "y" => 1,
        _ => 2,
    }
}

pub(crate) fn read_group<'a>(sec: Section<'a>) -> Result<RawGroup<'a>, SceneError> {
    let name = sec.req("name", sec.string("name")?)?;
    if name.v.is_empty() {
        return Err(sec.err("name", "must not be empty"));
    }
    if name.v == "free" {
        return Err(sec.err(
            "name",
            "\"free\" is the implicit group of free particles (group 0); leave `group` out of a block to use it",
        ));
    }
    let motion = sec.req(
        "motion",
        sec.choice("motion", &["free", "fixed", "velocity", "force"])?,
    )?;
    let velocity = sec.vec3("velocity")?;
    let axis = sec.choice("axis", &["x", "y", "z"])?;
    let force = sec.f64("force")?;
    let not_for = |key: &str, used: &str| -> SceneError {
        sec.err(
            key,
            format!(
                "is only used with {used}, not with motion = \"{}\"",
                motion.v
            ),
        )
    };
    let motion_value = match motion.v.as_str() {
        "free" | "fixed" => {
            if velocity.is_some() {
                return Err(not_for("velocity", "motion = \"velocity\" or \"force\""));
            }
            if axis.is_some() {
                return Err(not_for("axis", "motion = \"force\""));
            }
            if force.is_some() {
                return Err(not_for("force", "motion = \"force\""));
            }
            if motion.v == "free" {
                Motion::Free
            } else {
                Motion::Fixed
            }
        }
        "velocity" => {
            if axis.is_some() {
                return Err(not_for("axis", "motion = \"force\""));
            }
            if force.is_some() {
                return Err(not_for("force", "motion = \"force\""));
            }
            let v = sec.req("velocity", velocity.clone())?;
            Motion::Velocity(v3(v.v))
        }
        _ => {
            let a = sec.req("axis", axis.clone())?;
            let f = sec.req("force", force)?;
            let ax = axis_index(&a.v);
            let v = velocity.as_ref().map_or([0.0; 3], |l| l.v);
            if let Some(l) = &velocity
                && l.v[ax] != 0.0
            {
                return Err(sec.err_at(
                    &format!("velocity[{ax}]"),
                    l.line,
                    format!(
                        "the velocity along axis {} is free under motion = \"force\": give 0, got {}",
                        a.v,
                        num(l.v[ax])
                    ),
                ));
            }
            Motion::Force {
                axis: ax,
                force: f.v,
                velocity: v3(v),
            }
        }
    };
    Ok(RawGroup {
        sec,
        name,
        motion: motion_value,
        velocity,
        axis,
    })
}

pub(crate) struct RawSolid<'a> {
    pub sec: Section<'a>,
    pub name: Loc<String>,
    /// Fraction of the smaller radius (as `SolidSpec::tolerance`).
    pub tolerance: f64,
    pub bond: BondLawSpec,
}

pub(crate) fn read_solid<'a>(sec: Section<'a>) -> Result<RawSolid<'a>, SceneError> {
    let name = sec.req("name", sec.string("name")?)?;
    if name.v.is_empty() {
        return Err(sec.err("name", "must not be empty"));
    }
    let tolerance = non_negative(&sec, "tolerance")?.map_or(DEFAULT_TOLERANCE, |l| l.v);
    let bond = read_bond_law(&sec)?;
    Ok(RawSolid {
        sec,
        name,
        tolerance,
        bond,
    })
}

/// The joint-law keys of a `[[solid]]` (or a `[[solid.law]]`): stiffnesses,
/// damping and exactly one rupture law.
pub(crate) fn read_bond_law(sec: &Section) -> Result<BondLawSpec, SceneError> {
    let stiffness = sec.req("stiffness", positive(sec, "stiffness")?)?.v;
    let tangential_stiffness = sec
        .req(
            "tangential_stiffness",
            positive(sec, "tangential_stiffness")?,
        )?
        .v;
    let damping = damping(sec, "damping")?;
    let yield_force = positive(sec, "yield_force")?;
    let normal = positive(sec, "normal_rupture")?;
    let tangential = positive(sec, "tangential_rupture")?;
    let unbreakable = sec.boolean("unbreakable")?;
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

/// One value for all particles of a block, or one per particle.
#[derive(Debug, Clone)]
pub(crate) enum PerParticle<T> {
    None,
    One(Loc<T>),
    Each(LocList<T>),
}

impl<T: Copy> PerParticle<T> {
    pub fn get(&self, i: usize, default: T) -> T {
        match self {
            PerParticle::None => default,
            PerParticle::One(l) => l.v,
            PerParticle::Each(l) => l.v.get(i).copied().unwrap_or(default),
        }
    }
    /// Key and line of particle i's value.
    pub fn at(&self, i: usize) -> Option<(String, usize)> {
        match self {
            PerParticle::None => None,
            PerParticle::One(l) => Some((l.key.clone(), l.line)),
            PerParticle::Each(l) => Some((l.elem_key(i), l.elem_line(i))),
        }
    }
}

pub(crate) enum BlockBody {
    Explicit {
        positions: LocList<[f64; 3]>,
        radii: PerParticle<f64>,
    },
    Lattice {
        kind: Loc<String>,
        lattice: LatticeKind,
        origin: Loc<[f64; 3]>,
        count: Loc<[u64; 3]>,
        radius: Loc<f64>,
        spacing: f64,
    },
    Packing {
        lower: Loc<[f64; 3]>,
        upper: Loc<[f64; 3]>,
        radius: RadiusLaw,
        target: Target,
        target_key: Loc<f64>,
        seed: u64,
        method: PackingMethod,
        max_attempts: Option<u64>,
        max_iterations: Option<u64>,
    },
    /// `[[clusters]]` (src/scene/clusters.rs).
    Clusters(super::clusters::ClusterBody),
}

pub(crate) struct RawBlock<'a> {
    pub kind: BlockKind,
    pub offset: usize,
    pub sec: Section<'a>,
    pub material: Loc<String>,
    pub group: Option<Loc<String>>,
    pub solid: Option<Loc<String>>,
    pub velocities: PerParticle<[f64; 3]>,
    pub angular_velocities: PerParticle<[f64; 3]>,
    pub body: BlockBody,
}

/// `single` xor `list` (both → refused at the second one's line).
fn one_or_each_f64(
    sec: &mut Section,
    single: &str,
    list: &str,
) -> Result<PerParticle<f64>, SceneError> {
    let one = sec.f64(single)?;
    let each = sec.f64_list(list)?;
    match (one, each) {
        (Some(_), Some(e)) => {
            Err(sec.err_at(&e.key, e.line, format!("give {single} or {list}, not both")))
        }
        (Some(o), None) => Ok(PerParticle::One(o)),
        (None, Some(e)) => Ok(PerParticle::Each(e)),
        (None, None) => Ok(PerParticle::None),
    }
}

fn one_or_each_vec3(
    sec: &mut Section,
    single: &str,
    list: &str,
) -> Result<PerParticle<[f64; 3]>, SceneError> {
    let one = sec.vec3(single)?;
    let each = sec.vec3_list(list)?;
    match (one, each) {
        (Some(_), Some(e)) => {
            Err(sec.err_at(&e.key, e.line, format!("give {single} or {list}, not both")))
        }
        (Some(o), None) => Ok(PerParticle::One(o)),
        (None, Some(e)) => Ok(PerParticle::Each(e)),
        (None, None) => Ok(PerParticle::None),
    }
}

/// `material`, `group` and `solid` of a block.
type BlockNames = (Loc<String>, Option<Loc<String>>, Option<Loc<String>>);

fn names(sec: &Section) -> Result<BlockNames, SceneError> {
    let material = sec.req("material", sec.string("material")?)?;
    Ok((material, sec.string("group")?, sec.string("solid")?))
}

pub(crate) fn read_particles<'a>(
    offset: usize,
    mut sec: Section<'a>,
) -> Result<RawBlock<'a>, SceneError> {
    let (material, group, solid) = names(&sec)?;
    let positions = sec.vec3_list("positions")?;
    let positions = sec.req("positions", positions)?;
    let n = positions.v.len();
    if n == 0 {
        return Err(sec.err_at(
            &positions.key,
            positions.line,
            "must list at least one position",
        ));
    }
    let radii = one_or_each_f64(&mut sec, "radius", "radii")?;
    match &radii {
        PerParticle::None => return Err(sec.missing("radius")),
        PerParticle::One(r) => sec.check(r, r.v > 0.0, "must be > 0")?,
        PerParticle::Each(list) => {
            for (i, &r) in list.v.iter().enumerate() {
                let loc = Loc {
                    v: r,
                    line: list.elem_line(i),
                    key: list.elem_key(i),
                };
                sec.check(&loc, r > 0.0, "must be > 0")?;
            }
        }
    }
    let velocities = one_or_each_vec3(&mut sec, "velocity", "velocities")?;
    let angular_velocities = one_or_each_vec3(&mut sec, "angular_velocity", "angular_velocities")?;
    let check_len = |sec: &Section, key: &str, line: usize, len: usize| -> Result<(), SceneError> {
        if len != n {
            Err(sec.err_at(
                key,
                line,
                format!("has {len} entries but positions has {n}"),
            ))
        } else {
            Ok(())
        }
    };
    if let PerParticle::Each(l) = &radii {
        check_len(&sec, &l.key, l.line, l.v.len())?;
    }
    if let PerParticle::Each(l) = &velocities {
        check_len(&sec, &l.key, l.line, l.v.len())?;
    }
    if let PerParticle::Each(l) = &angular_velocities {
        check_len(&sec, &l.key, l.line, l.v.len())?;
    }
    Ok(RawBlock {
        kind: BlockKind::Particles,
        offset,
        sec,
        material,
        group,
        solid,
        velocities,
        angular_velocities,
        body: BlockBody::Explicit { positions, radii },
    })
}

pub(crate) fn read_lattice<'a>(
    offset: usize,
    sec: Section<'a>,
) -> Result<RawBlock<'a>, SceneError> {
    let (material, group, solid) = names(&sec)?;
    let kind = sec.req(
        "kind",
        sec.choice("kind", &["square", "hexagonal", "cubic", "fcc"])?,
    )?;
    let lattice = LatticeKind::parse(&kind.v).unwrap_or(LatticeKind::Cubic);
    let origin = sec.req("origin", sec.vec3("origin")?)?;
    let count = sec.req("count", sec.count3("count")?)?;
    for (a, &c) in count.v.iter().enumerate() {
        if c == 0 {
            return Err(sec.err_at(&format!("count[{a}]"), count.line, "must be ≥ 1, got 0"));
        }
    }
    let nodes = lattice.node_count(count.v);
    if nodes.is_none_or(|n| n > MAX_PARTICLES) {
        return Err(sec.err_at(
            &count.key,
            count.line,
            format!("would make more than {MAX_PARTICLES} particles"),
        ));
    }
    let radius = sec.req("radius", positive(&sec, "radius")?)?;
    let spacing = match sec.f64("spacing")? {
        Some(s) => {
            let min = 2.0 * radius.v;
            if s.v < min * (1.0 - 1e-6) {
                return Err(sec.err_at(
                    &s.key,
                    s.line,
                    format!(
                        "must be ≥ 2 × radius = {} (closer nodes overlap), got {}",
                        num(min),
                        num(s.v)
                    ),
                ));
            }
            s.v
        }
        None => 2.0 * radius.v,
    };
    let velocities = sec
        .vec3("velocity")?
        .map_or(PerParticle::None, PerParticle::One);
    let angular_velocities = sec
        .vec3("angular_velocity")?
        .map_or(PerParticle::None, PerParticle::One);
    Ok(RawBlock {
        kind: BlockKind::Lattice,
        offset,
        sec,
        material,
        group,
        solid,
        velocities,
        angular_velocities,
        body: BlockBody::Lattice {
            kind,
            lattice,
            origin,
            count,
            radius,
            spacing,
        },
    })
}

pub(crate) fn read_packing<'a>(
    offset: usize,
    sec: Section<'a>,
) -> Result<RawBlock<'a>, SceneError> {
    let (material, group, solid) = names(&sec)?;
    let lower = sec.req("lower", sec.vec3("lower")?)?;
    let upper = sec.req("upper", sec.vec3("upper")?)?;
    let single = positive(&sec, "radius")?;
    let rmin = positive(&sec, "radius_min")?;
    let rmax = positive(&sec, "radius_max")?;
    let radius = match (single, rmin, rmax) {
        (Some(r), None, None) => RadiusLaw::Fixed(r.v),
        (Some(_), Some(o), _) | (Some(_), None, Some(o)) => {
            return Err(sec.err_at(
                &o.key,
                o.line,
                "give radius, or radius_min and radius_max, not both",
            ));
        }
        (None, Some(a), Some(b)) => {
            if b.v < a.v {
                return Err(sec.err_at(
                    &b.key,
                    b.line,
                    format!("must be ≥ radius_min = {}, got {}", num(a.v), num(b.v)),
                ));
            }
            RadiusLaw::Uniform(a.v, b.v)
        }
        (None, Some(_), None) => return Err(sec.missing("radius_max")),
        (None, None, Some(_)) => return Err(sec.missing("radius_min")),
        (None, None, None) => return Err(sec.missing("radius")),
    };
    let count = sec.int("count")?;
    let fraction = sec.f64("volume_fraction")?;
    let (target, target_key) = match (count, fraction) {
        (Some(_), Some(f)) => {
            return Err(sec.err_at(&f.key, f.line, "give count or volume_fraction, not both"));
        }
        (Some(c), None) => {
            if c.v == 0 {
                return Err(sec.err_at(&c.key, c.line, "must be ≥ 1, got 0"));
            }
            if c.v > MAX_PARTICLES {
                return Err(sec.err_at(
                    &c.key,
                    c.line,
                    format!("must be ≤ {MAX_PARTICLES}, got {}", c.v),
                ));
            }
            (
                Target::Count(c.v),
                Loc {
                    v: c.v as f64,
                    line: c.line,
                    key: c.key,
                },
            )
        }
        (None, Some(f)) => {
            sec.check(&f, f.v > 0.0 && f.v < 1.0, "must be in (0, 1)")?;
            (Target::Fraction(f.v), f)
        }
        (None, None) => return Err(sec.missing("count")),
    };
    let seed = sec.int("seed")?.map_or(0, |l| l.v);
    let method = match sec.choice("method", &["rsa", "dense"])? {
        Some(m) if m.v == "dense" => PackingMethod::Dense,
        _ => PackingMethod::Rsa,
    };
    let at_least_one = |key: &str, only: PackingMethod| -> Result<Option<u64>, SceneError> {
        match sec.int(key)? {
            Some(l) if method != only => Err(sec.err_at(
                &l.key,
                l.line,
                match only {
                    PackingMethod::Rsa => "is only used with method = \"rsa\" (the default), not with method = \"dense\"",
                    PackingMethod::Dense => "is only used with method = \"dense\", not with method = \"rsa\"",
                },
            )),
            Some(l) if l.v == 0 => Err(sec.err_at(&l.key, l.line, "must be ≥ 1, got 0")),
            other => Ok(other.map(|l| l.v)),
        }
    };
    let max_attempts = at_least_one("max_attempts", PackingMethod::Rsa)?;
    let max_iterations = at_least_one("max_iterations", PackingMethod::Dense)?;
    let velocities = sec
        .vec3("velocity")?
        .map_or(PerParticle::None, PerParticle::One);
    let angular_velocities = sec
        .vec3("angular_velocity")?
        .map_or(PerParticle::None, PerParticle::One);
    Ok(RawBlock {
        kind: BlockKind::Packing,
        offset,
        sec,
        material,
        group,
        solid,
        velocities,
        angular_velocities,
        body: BlockBody::Packing {
            lower,
            upper,
            radius,
            target,
            target_key,
            seed,
            method,
            max_attempts,
            max_iterations,
        },
    })
}
