//! The particle blocks: `[[particles]]`, `[[lattice]]` and `[[packing]]`
//! here, `[[clusters]]`, `[[laminate]]` and `[[polygon]]` in
//! `generated.rs`; each read into a [`BlockPlan`] (names resolved, the
//! generator's spec made), in file order.

use crate::build::clusters::ClusterSpec;
use crate::build::lattice::LatticeKind;
use crate::build::packing::{PackingMethod, PackingPlan, RadiusLaw, Target};
use crate::build::{MAX_PARTICLES, laminate::LaminateSpec};
use crate::scene::error::{SceneError, num};
use crate::scene::parse::choices::{LatticeName, MethodName};
use crate::scene::parse::file;
use crate::scene::parse::values::Choice;
use crate::scene::parse::{Loc, LocList, Section, field};
use crate::scene::source::BlockKind;

use super::materials::positive;
use super::names::{Names, resolve};

/// Half the limit of the overlap check, so that rounding can never make the
/// dense packing and the check disagree.
pub(crate) const DENSE_TOLERANCE: f64 = 0.5 * crate::build::overlap::OVERLAP_TOLERANCE;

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
    /// How many values are given.
    pub fn len(&self) -> usize {
        match self {
            PerParticle::None => 0,
            PerParticle::One(_) => 1,
            PerParticle::Each(l) => l.v.len(),
        }
    }
}

/// The value given for all particles, if any.
impl<T> From<Option<Loc<T>>> for PerParticle<T> {
    fn from(one: Option<Loc<T>>) -> Self {
        one.map_or(PerParticle::None, PerParticle::One)
    }
}

/// Material, group and solid of the particles of a block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ids {
    pub material: usize,
    pub group: usize,
    pub solid: Option<usize>,
}

/// What a block makes, with the keys its refusals are located at.
pub(crate) enum Body {
    Explicit {
        positions: LocList<[f64; 3]>,
        radii: PerParticle<f64>,
    },
    Lattice {
        kind: Loc<Choice<LatticeName>>,
        lattice: LatticeKind,
        origin: Loc<[f64; 3]>,
        count: Loc<[u64; 3]>,
        radius: f64,
        spacing: f64,
    },
    Packing {
        plan: PackingPlan,
        lower: Loc<[f64; 3]>,
        upper: Loc<[f64; 3]>,
        /// `count` or `volume_fraction`.
        target: (String, usize),
    },
    Clusters {
        spec: ClusterSpec,
        lower: Loc<[f64; 3]>,
        upper: Loc<[f64; 3]>,
        radius: Loc<f64>,
        count: Loc<u64>,
        orientation: Option<Loc<String>>,
    },
    Laminate {
        spec: LaminateSpec,
        lower: Loc<[f64; 3]>,
        upper: Loc<[f64; 3]>,
        radius: Loc<f64>,
        base: [f64; 3],
        /// Of the fibre, matrix, base fibre and base matrix particles.
        parts: [Ids; 4],
    },
    Polygon {
        vertices: LocList<[f64; 3]>,
        radius: Loc<f64>,
        kind: LatticeKind,
    },
}

/// One entry of an array of blocks: its section, its typed table, and its
/// byte offset in the file.
pub(crate) type Entry<'p, T> = (Section<'p>, &'p T, usize);

/// A particle block, read and resolved.
pub(crate) struct BlockPlan<'p> {
    pub kind: BlockKind,
    /// Byte offset of the block in the file: blocks make particles in file order.
    pub offset: usize,
    pub sec: Section<'p>,
    pub ids: Ids,
    pub velocities: PerParticle<[f64; 3]>,
    pub angular_velocities: PerParticle<[f64; 3]>,
    pub body: Body,
}

impl BlockPlan<'_> {
    /// Particles the block makes, as known before it is built (an estimate
    /// for the generated ones).
    pub fn expected(&self) -> f64 {
        match &self.body {
            Body::Explicit { positions, .. } => positions.v.len() as f64,
            Body::Lattice { lattice, count, .. } => {
                lattice.node_count(count.v).unwrap_or(u64::MAX) as f64
            }
            Body::Clusters { spec, .. } => spec.particles() as f64,
            Body::Laminate { spec, .. } => spec.expected_count(),
            Body::Packing { .. } | Body::Polygon { .. } => 0.0,
        }
    }

    /// Particles the block makes, about, the packings and polygons included
    /// (for the memory estimate).
    pub fn estimated(&self) -> f64 {
        match &self.body {
            Body::Packing { plan, .. } => plan.expected_count(),
            Body::Polygon {
                vertices,
                radius,
                kind,
            } => {
                let xz: Vec<[f64; 2]> = vertices.v.iter().map(|p| [p[0], p[2]]).collect();
                crate::build::polygon::expected_count(&xz, radius.v, *kind)
            }
            _ => self.expected(),
        }
    }

    /// The key (and its line) that sets how many particles the block makes.
    pub fn size_key(&self) -> (String, usize) {
        match &self.body {
            Body::Explicit { positions, .. } => (positions.key.clone(), positions.line),
            Body::Lattice { count, .. } => (count.key.clone(), count.line),
            Body::Packing { target, .. } => target.clone(),
            Body::Clusters { count, .. } => (count.key.clone(), count.line),
            Body::Laminate { upper, .. } => (upper.key.clone(), upper.line),
            Body::Polygon { vertices, .. } => (vertices.key.clone(), vertices.line),
        }
    }
}

/// `material`, `group` and `solid` of a block, resolved.
pub(crate) fn ids(
    sec: &Section,
    material: Option<Loc<String>>,
    group: Option<Loc<String>>,
    solid: Option<Loc<String>>,
    names: &Names,
) -> Result<Ids, SceneError> {
    let material = sec.req("material", material)?;
    Ok(Ids {
        material: resolve(sec, &material, "material", &names.materials())?,
        group: match &group {
            Some(g) => resolve(sec, g, "group", &names.groups())?,
            None => 0,
        },
        solid: match &solid {
            Some(s) => Some(resolve(sec, s, "solid", &names.solids())?),
            None => None,
        },
    })
}

/// [`ids`] of the keys `material`, `group` and `solid` of the block table
/// `$t` (the tables of `[[particles]]`, `[[lattice]]`, `[[packing]]` and
/// `[[polygon]]` share these keys but no type).
macro_rules! block_ids {
    ($sec:expr, $t:expr, $names:expr) => {
        $crate::scene::resolve::blocks::ids(
            &$sec,
            $sec.get(field!($t, material)),
            $sec.get(field!($t, group)),
            $sec.get(field!($t, solid)),
            $names,
        )
    };
}
pub(crate) use block_ids;

/// `single` xor `list` (both → refused at the list's line).
fn one_or_each<T>(
    sec: &Section,
    single: Option<Loc<T>>,
    list: Option<LocList<T>>,
    (single_key, list_key): (&str, &str),
) -> Result<PerParticle<T>, SceneError> {
    match (single, list) {
        (Some(_), Some(e)) => Err(sec.err_at(
            &e.key,
            e.line,
            format!("give {single_key} or {list_key}, not both"),
        )),
        (Some(o), None) => Ok(PerParticle::One(o)),
        (None, Some(e)) => Ok(PerParticle::Each(e)),
        (None, None) => Ok(PerParticle::None),
    }
}

pub(crate) fn particles<'p>(
    (mut sec, t, offset): Entry<'p, file::Particles>,
    names: &Names,
) -> Result<BlockPlan<'p>, SceneError> {
    let ids = block_ids!(sec, t, names)?;
    let positions = sec.req("positions", sec.list(field!(t, positions)))?;
    sec.record(&positions);
    let n = positions.v.len();
    if n == 0 {
        return Err(sec.err_at(
            &positions.key,
            positions.line,
            "must list at least one position",
        ));
    }
    let radii_list = sec.list(field!(t, radii));
    let radii = one_or_each(
        &sec,
        sec.get(field!(t, radius)),
        radii_list,
        ("radius", "radii"),
    )?;
    match &radii {
        PerParticle::None => return Err(sec.missing("radius")),
        PerParticle::One(r) => sec.check(r, r.v > 0.0, "must be > 0")?,
        PerParticle::Each(list) => {
            sec.record(list);
            for i in 0..list.v.len() {
                let r = list.elem(i);
                sec.check(&r, r.v > 0.0, "must be > 0")?;
            }
        }
    }
    let velocities = sec.list(field!(t, velocities));
    let velocities = one_or_each(
        &sec,
        sec.get(field!(t, velocity)),
        velocities,
        ("velocity", "velocities"),
    )?;
    let angular = sec.list(field!(t, angular_velocities));
    let angular_velocities = one_or_each(
        &sec,
        sec.get(field!(t, angular_velocity)),
        angular,
        ("angular_velocity", "angular_velocities"),
    )?;
    for list in [&velocities, &angular_velocities] {
        if let PerParticle::Each(l) = list {
            sec.record(l);
        }
    }
    let check_len = |key: &str, line: usize, len: usize| -> Result<(), SceneError> {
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
        check_len(&l.key, l.line, l.v.len())?;
    }
    for list in [&velocities, &angular_velocities] {
        if let PerParticle::Each(l) = list {
            check_len(&l.key, l.line, l.v.len())?;
        }
    }
    Ok(BlockPlan {
        kind: BlockKind::Particles,
        offset,
        sec,
        ids,
        velocities,
        angular_velocities,
        body: Body::Explicit { positions, radii },
    })
}

pub(crate) fn lattice<'p>(
    (sec, t, offset): Entry<'p, file::Lattice>,
    names: &Names,
) -> Result<BlockPlan<'p>, SceneError> {
    let ids = block_ids!(sec, t, names)?;
    let kind = sec.need(field!(t, kind))?;
    let lattice = match kind.v.value {
        LatticeName::Square => LatticeKind::Square,
        LatticeName::Hexagonal => LatticeKind::Hexagonal,
        LatticeName::Cubic => LatticeKind::Cubic,
        LatticeName::Fcc => LatticeKind::Fcc,
    };
    let origin = sec.need(field!(t, origin))?;
    let count = sec.need(field!(t, count))?;
    for (a, &c) in count.v.iter().enumerate() {
        if c == 0 {
            return Err(sec.err_at(&format!("count[{a}]"), count.line, "must be ≥ 1, got 0"));
        }
    }
    if lattice
        .node_count(count.v)
        .is_none_or(|n| n > MAX_PARTICLES)
    {
        return Err(sec.err_at(
            &count.key,
            count.line,
            format!("would make more than {MAX_PARTICLES} particles"),
        ));
    }
    let radius = sec.req("radius", positive(&sec, sec.get(field!(t, radius)))?)?;
    let spacing = match sec.get(field!(t, spacing)) {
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
    Ok(BlockPlan {
        kind: BlockKind::Lattice,
        offset,
        ids,
        velocities: sec.get(field!(t, velocity)).into(),
        angular_velocities: sec.get(field!(t, angular_velocity)).into(),
        body: Body::Lattice {
            kind,
            lattice,
            origin,
            count,
            radius: radius.v,
            spacing,
        },
        sec,
    })
}

/// The radii of a packing: `radius`, or `radius_min` and `radius_max`.
fn radius_law(sec: &Section, t: &file::Packing) -> Result<RadiusLaw, SceneError> {
    let single = positive(sec, sec.get(field!(t, radius)))?;
    let rmin = positive(sec, sec.get(field!(t, radius_min)))?;
    let rmax = positive(sec, sec.get(field!(t, radius_max)))?;
    Ok(match (single, rmin, rmax) {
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
    })
}

/// The target of a packing: `count` or `volume_fraction`, and its key and line.
fn target(sec: &Section, t: &file::Packing) -> Result<(Target, (String, usize)), SceneError> {
    match (
        sec.get(field!(t, count)),
        sec.get(field!(t, volume_fraction)),
    ) {
        (Some(_), Some(f)) => {
            Err(sec.err_at(&f.key, f.line, "give count or volume_fraction, not both"))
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
            Ok((Target::Count(c.v), (c.key, c.line)))
        }
        (None, Some(f)) => {
            sec.check(&f, f.v > 0.0 && f.v < 1.0, "must be in (0, 1)")?;
            Ok((Target::Fraction(f.v), (f.key, f.line)))
        }
        (None, None) => Err(sec.missing("count")),
    }
}

pub(crate) fn packing<'p>(
    (sec, t, offset): Entry<'p, file::Packing>,
    names: &Names,
    two_d: bool,
) -> Result<BlockPlan<'p>, SceneError> {
    let ids = block_ids!(sec, t, names)?;
    let lower = sec.need(field!(t, lower))?;
    let upper = sec.need(field!(t, upper))?;
    let radius = radius_law(&sec, t)?;
    let (target, target_key) = target(&sec, t)?;
    let seed = sec.get(field!(t, seed)).map_or(0, |l| l.v);
    let method = match sec.get(field!(t, method)).map(|m| m.v.value) {
        Some(MethodName::Dense) => PackingMethod::Dense,
        _ => PackingMethod::Rsa,
    };
    let at_least_one = |l: Option<Loc<u64>>,
                        only: PackingMethod|
     -> Result<Option<u64>, SceneError> {
        match l {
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
    let max_attempts = at_least_one(sec.get(field!(t, max_attempts)), PackingMethod::Rsa)?;
    let max_iterations = at_least_one(sec.get(field!(t, max_iterations)), PackingMethod::Dense)?;
    let plan = PackingPlan {
        two_d,
        lower: lower.v,
        upper: upper.v,
        radius,
        target,
        seed,
        method,
        max_attempts,
        max_iterations,
        tolerance: DENSE_TOLERANCE,
    };
    Ok(BlockPlan {
        kind: BlockKind::Packing,
        offset,
        ids,
        velocities: sec.get(field!(t, velocity)).into(),
        angular_velocities: sec.get(field!(t, angular_velocity)).into(),
        body: Body::Packing {
            plan,
            lower,
            upper,
            target: target_key,
        },
        sec,
    })
}
