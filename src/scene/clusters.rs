//! `[[clusters]]`: rigid-looking clusters of touching particles (the abrasive
//! plates of the paper's abrasion study: 4 discs in a straight line), placed at
//! random without overlap in a box.
//!
//! Each cluster is a straight line of `size` touching particles of one radius.
//! Clusters are drawn one after the other, like random sequential addition: a
//! centre uniformly in the box, a direction (random, or along an axis), and the
//! cluster is kept if every particle lies inside the box (on the axes it does
//! not wrap) and keeps a clearance from every particle placed so far.
//!
//! Joints: the particles of a block all belong to its `solid`, whose set-up rule
//! (a joint between particles of the solid whose gap is below `tolerance` × the
//! smaller radius) then joins the touching neighbours inside each cluster. The
//! clearance is exactly what keeps clusters apart: every particle of a cluster
//! keeps a gap of at least (tolerance + 10⁻⁶) × the smaller radius from every
//! particle of the scene outside its cluster, so no joint can link two clusters
//! (nor a cluster and anything else of its solid). Joints are made at set-up only:
//! clusters that come to touch later are never joined.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::{SceneError, num};
use super::generate::{Grid, Periodicity};
use super::locate::BlockKind;
use super::reader::{Loc, Section};
use super::schema::{BlockBody, PerParticle, RawBlock};

pub(crate) const CLUSTERS_KEYS: &[&str] = &[
    "material",
    "group",
    "solid",
    "lower",
    "upper",
    "radius",
    "size",
    "count",
    "seed",
    "orientation",
    "max_attempts",
    "velocity",
];

/// Default particles per cluster (the paper's plates).
pub(crate) const DEFAULT_SIZE: u64 = 4;
/// Most particles per cluster.
pub(crate) const MAX_SIZE: u64 = 1000;
/// Most clusters per block.
pub(crate) const MAX_COUNT: u64 = 1_000_000;
/// Extra clearance between clusters beyond the bonding distance, × the smaller radius.
pub(crate) const CLEARANCE_MARGIN: f64 = 1e-6;

/// Direction of the clusters' lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Orientation {
    /// Uniform: in the x–z plane in 2D, on the sphere in 3D.
    Random,
    /// Along axis 0, 1 or 2.
    Axis(usize),
}

#[derive(Debug, Clone)]
pub(crate) struct ClusterBody {
    pub lower: Loc<[f64; 3]>,
    pub upper: Loc<[f64; 3]>,
    pub radius: Loc<f64>,
    pub size: u64,
    pub count: Loc<u64>,
    pub seed: u64,
    pub orientation: Loc<String>,
    pub max_attempts: Option<u64>,
}

impl ClusterBody {
    pub fn particles(&self) -> u64 {
        self.count.v.saturating_mul(self.size)
    }

    fn direction(&self) -> Orientation {
        match self.orientation.v.as_str() {
            "x" => Orientation::Axis(0),
            "y" => Orientation::Axis(1),
            "z" => Orientation::Axis(2),
            _ => Orientation::Random,
        }
    }
}

/// Reads one `[[clusters]]` entry (limits of one key at a time).
pub(crate) fn read_clusters<'a>(
    offset: usize,
    sec: Section<'a>,
) -> Result<RawBlock<'a>, SceneError> {
    let material = sec.req("material", sec.string("material")?)?;
    let group = sec.string("group")?;
    let solid = sec.string("solid")?;
    if solid.is_none() {
        return Err(sec.err_at(
            "solid",
            sec.line(),
            "required key is missing: the particles of a cluster are joined by the joints of their solid (give an unbreakable [[solid]] for the paper's plates)",
        ));
    }
    let lower = sec.req("lower", sec.vec3("lower")?)?;
    let upper = sec.req("upper", sec.vec3("upper")?)?;
    let radius = sec.req("radius", sec.f64("radius")?)?;
    sec.check(&radius, radius.v > 0.0, "must be > 0")?;
    let size = match sec.int("size")? {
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
    let count = sec.req("count", sec.int("count")?)?;
    if count.v == 0 || count.v > MAX_COUNT {
        return Err(sec.err_at(
            &count.key,
            count.line,
            format!("must be in 1..={MAX_COUNT}, got {}", count.v),
        ));
    }
    let seed = sec.int("seed")?.map_or(0, |l| l.v);
    let orientation = sec
        .choice("orientation", &["random", "x", "y", "z"])?
        .unwrap_or(Loc {
            v: "random".into(),
            line: sec.line(),
            key: "orientation".into(),
        });
    let max_attempts = match sec.int("max_attempts")? {
        Some(l) if l.v == 0 => return Err(sec.err_at(&l.key, l.line, "must be ≥ 1, got 0")),
        other => other.map(|l| l.v),
    };
    let velocities = sec
        .vec3("velocity")?
        .map_or(PerParticle::None, PerParticle::One);
    Ok(RawBlock {
        kind: BlockKind::Clusters,
        offset,
        sec,
        material,
        group,
        solid,
        velocities,
        angular_velocities: PerParticle::None,
        body: BlockBody::Clusters(ClusterBody {
            lower,
            upper,
            radius,
            size,
            count,
            seed,
            orientation,
            max_attempts,
        }),
    })
}

/// What the placement needs of the rest of the scene.
pub(crate) struct Context<'s> {
    pub two_d: bool,
    pub periodic: [bool; 3],
    pub box_lower: [f64; 3],
    pub box_upper: [f64; 3],
    pub per: &'s Periodicity,
    /// Bonding tolerance of the block's solid (× the smaller radius).
    pub tolerance: f64,
    /// Every particle placed before this block: (centre, radius).
    pub existing: &'s [([f64; 3], f64)],
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Checks the block against the domain and places its clusters; returns the
/// particles' centres and radii, cluster after cluster.
pub(crate) fn place(sec: &Section, c: &ClusterBody, cx: &Context) -> Result<Placed, SceneError> {
    let (lower, upper, r) = (&c.lower, &c.upper, c.radius.v);
    let axes: &[usize] = if cx.two_d { &[0, 2] } else { &[0, 1, 2] };
    if cx.two_d {
        for l in [lower, upper] {
            super::cutting::y_zero(sec, l)?;
        }
        if c.orientation.v == "y" {
            return Err(sec.err_at(
                &c.orientation.key,
                c.orientation.line,
                "a 2D scene lies in the x–z plane: orientation must be \"random\", \"x\" or \"z\"",
            ));
        }
    }
    let direction = c.direction();
    let length = 2.0 * r * c.size as f64;
    let mut wrap = [false; 3];
    for &a in axes {
        let width = upper.v[a] - lower.v[a];
        if !width.is_finite() {
            return Err(sec.err_at(
                &upper.key,
                upper.line,
                "the box is wider than the range of numbers",
            ));
        }
        if width <= 0.0 {
            return Err(sec.err_at(
                &format!("upper[{a}]"),
                upper.line,
                format!(
                    "must be > lower[{a}] = {}, got {}",
                    num(lower.v[a]),
                    num(upper.v[a])
                ),
            ));
        }
        if cx.periodic[a] {
            let l = cx.box_upper[a] - cx.box_lower[a];
            let same = (lower.v[a] - cx.box_lower[a]).abs() <= 1e-9 * l
                && (upper.v[a] - cx.box_upper[a]).abs() <= 1e-9 * l;
            if same {
                wrap[a] = true;
            } else if lower.v[a] < cx.box_lower[a] || upper.v[a] > cx.box_upper[a] {
                return Err(sec.err_at(
                    &upper.key,
                    upper.line,
                    format!(
                        "along the periodic axis {} the box must lie inside the domain box [{}, {}] or be exactly it, got [{}, {}]",
                        AXES[a],
                        num(cx.box_lower[a]),
                        num(cx.box_upper[a]),
                        num(lower.v[a]),
                        num(upper.v[a])
                    ),
                ));
            }
            if wrap[a] && direction == Orientation::Axis(a) && length > l {
                return Err(sec.err_at(
                    &c.radius.key,
                    c.radius.line,
                    format!(
                        "a cluster of {} particles is {} long along the periodic axis {}, longer than the period {}",
                        c.size,
                        num(length),
                        AXES[a],
                        num(l)
                    ),
                ));
            }
        }
        let need = if direction == Orientation::Axis(a) {
            length
        } else {
            2.0 * r
        };
        if !wrap[a] && width < need {
            return Err(sec.err_at(
                &upper.key,
                upper.line,
                format!(
                    "the box is {} wide along {}, narrower than a cluster ({} {}: {} particles of radius {})",
                    num(width),
                    AXES[a],
                    if direction == Orientation::Axis(a) {
                        "its length"
                    } else {
                        "a particle diameter"
                    },
                    num(need),
                    c.size,
                    num(r)
                ),
            ));
        }
    }
    let fraction = c.particles() as f64 * particle_volume(cx.two_d, r) / box_volume(c, axes);
    let closest = if cx.two_d { 0.9069 } else { 0.7405 };
    if fraction > closest {
        return Err(sec.err_at(
            &c.count.key,
            c.count.line,
            format!(
                "{} clusters of {} particles fill {fraction:.3} of the box, above even the closest packing ({closest})",
                c.count.v, c.size
            ),
        ));
    }
    let attempts = c
        .max_attempts
        .unwrap_or_else(|| 1000u64.saturating_mul(c.count.v).saturating_add(100_000));
    let placed = random_clusters(c, cx, wrap, attempts);
    if placed.clusters < c.count.v as usize {
        return Err(sec.err_at(
            &c.count.key,
            c.count.line,
            format!(
                "count = {} cannot be reached: {} clusters placed (particle volume fraction {:.3} of the box) in {} attempts; enlarge the box, lower the count, or give orientation = \"x\" or \"z\" in a thin box",
                c.count.v, placed.clusters, placed.fraction, placed.attempts
            ),
        ));
    }
    let radii = vec![r; placed.positions.len()];
    Ok((placed.positions, radii))
}

/// Volume (area in 2D) of a particle of radius `r`.
fn particle_volume(two_d: bool, r: f64) -> f64 {
    if two_d {
        std::f64::consts::PI * r * r
    } else {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
}

/// Volume (area in 2D) of the block's box.
fn box_volume(c: &ClusterBody, axes: &[usize]) -> f64 {
    axes.iter().map(|&a| c.upper.v[a] - c.lower.v[a]).product()
}

struct Clusters {
    positions: Vec<[f64; 3]>,
    clusters: usize,
    fraction: f64,
    attempts: u64,
}

/// Random sequential addition of whole clusters (ChaCha8 seeded with `seed`).
fn random_clusters(c: &ClusterBody, cx: &Context, wrap: [bool; 3], max_attempts: u64) -> Clusters {
    let r = c.radius.v;
    let n = c.size as usize;
    let q = cx.tolerance.max(0.0) + CLEARANCE_MARGIN;
    let axes: &[usize] = if cx.two_d { &[0, 2] } else { &[0, 1, 2] };
    let (lo, hi) = (c.lower.v, c.upper.v);
    // Existing particles that can come within reach of the box.
    let r_exist = cx.existing.iter().map(|e| e.1).fold(0.0, f64::max);
    let reach = r + r_exist * (1.0 + q) + r * q;
    let near: Vec<([f64; 3], f64)> = cx
        .existing
        .iter()
        .filter(|(p, _)| {
            (0..3).all(|a| {
                wrap[a] || cx.periodic[a] || (p[a] >= lo[a] - reach && p[a] <= hi[a] + reach)
            })
        })
        .copied()
        .collect();
    // The grid wraps on every periodic axis of the domain (distances are by
    // minimum image there), and covers the box and its reach on the others.
    let mut glo = lo;
    let mut ghi = hi;
    for a in 0..3 {
        if cx.periodic[a] {
            glo[a] = cx.box_lower[a];
            ghi[a] = cx.box_upper[a];
        } else {
            glo[a] -= reach;
            ghi[a] += reach;
        }
    }
    let total = near.len() + c.particles() as usize;
    let cell = (r + r_exist.max(r)) * (1.0 + q);
    let mut grid = Grid::new(glo, ghi, cx.periodic, cell, 2 * total + 64);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(total);
    let mut rad: Vec<f64> = Vec::with_capacity(total);
    for (p, rp) in &near {
        grid.insert(pos.len() as u32, p);
        pos.push(*p);
        rad.push(*rp);
    }
    let first = pos.len();
    let mut rng = ChaCha8Rng::seed_from_u64(c.seed);
    let mut attempts = 0u64;
    let mut cells = Vec::with_capacity(27);
    let mut candidate = vec![[0.0; 3]; n];
    let mut clusters = 0usize;
    'clusters: while clusters < c.count.v as usize {
        loop {
            if attempts >= max_attempts {
                break 'clusters;
            }
            attempts += 1;
            let u = match c.direction() {
                Orientation::Axis(a) => {
                    let mut u = [0.0; 3];
                    u[a] = 1.0;
                    u
                }
                Orientation::Random if cx.two_d => {
                    let t = std::f64::consts::PI * rng.random::<f64>();
                    [t.cos(), 0.0, t.sin()]
                }
                Orientation::Random => {
                    let z = 2.0 * rng.random::<f64>() - 1.0;
                    let phi = 2.0 * std::f64::consts::PI * rng.random::<f64>();
                    let s = (1.0 - z * z).max(0.0).sqrt();
                    [s * phi.cos(), s * phi.sin(), z]
                }
            };
            // The centre, so that the whole line lies inside the box on the
            // axes that do not wrap.
            let half = (n as f64 - 1.0) * r;
            let mut centre = [0.0; 3];
            let mut fits = true;
            for &a in axes {
                if wrap[a] {
                    centre[a] = lo[a] + (hi[a] - lo[a]) * rng.random::<f64>();
                } else {
                    let ext = half * u[a].abs() + r;
                    let (a0, a1) = (lo[a] + ext, hi[a] - ext);
                    let x = rng.random::<f64>();
                    if a1 < a0 {
                        fits = false;
                    }
                    centre[a] = a0 + (a1 - a0) * x;
                }
            }
            if cx.two_d {
                centre[1] = lo[1];
            }
            if !fits {
                continue;
            }
            for (k, p) in candidate.iter_mut().enumerate() {
                let s = 2.0 * r * (k as f64 - 0.5 * (n as f64 - 1.0));
                for a in 0..3 {
                    p[a] = centre[a] + s * u[a];
                    if wrap[a] {
                        let l = hi[a] - lo[a];
                        p[a] = lo[a] + (p[a] - lo[a]).rem_euclid(l);
                        if p[a] >= hi[a] {
                            p[a] = lo[a];
                        }
                    }
                }
                if cx.two_d {
                    p[1] = lo[1];
                }
            }
            let free = candidate.iter().all(|p| {
                grid.neighbour_cells(p, &mut cells);
                cells.iter().all(|&cell| {
                    let mut ok = true;
                    grid.for_each_in(cell, |j| {
                        let j = j as usize;
                        let gap = cx.per.distance(p, &pos[j]) - r - rad[j];
                        if gap < q * r.min(rad[j]) {
                            ok = false;
                        }
                    });
                    ok
                })
            });
            if free {
                for p in &candidate {
                    grid.insert(pos.len() as u32, p);
                    pos.push(*p);
                    rad.push(r);
                }
                clusters += 1;
                continue 'clusters;
            }
        }
    }
    let placed = pos.split_off(first);
    Clusters {
        fraction: placed.len() as f64 * particle_volume(cx.two_d, r) / box_volume(c, axes),
        positions: placed,
        clusters,
        attempts,
    }
}

/// Centres and radii of the particles of one block.
pub(crate) type Placed = (Vec<[f64; 3]>, Vec<f64>);

/// Centres and radii of the particles of the blocks placed so far.
pub(crate) fn placed_so_far(made: &[Option<Placed>]) -> Vec<([f64; 3], f64)> {
    made.iter()
        .flatten()
        .flat_map(|(p, r)| p.iter().copied().zip(r.iter().copied()))
        .collect()
}
