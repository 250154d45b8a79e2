//! Rigid-looking clusters of touching particles (the abrasive plates of the
//! paper's abrasion study: 4 discs in a straight line), placed at random
//! without overlap in a box.
//!
//! Each cluster is a straight line of `size` touching particles of one radius.
//! Clusters are drawn one after the other, like random sequential addition: a
//! centre uniformly in the box, a direction (random, or along an axis), and the
//! cluster is kept if every particle lies inside the box (on the axes it does
//! not wrap) and keeps a clearance from every particle placed so far.
//!
//! Joints: the particles of a block all belong to its solid, whose set-up rule
//! (a joint between particles of the solid whose gap is below `tolerance` × the
//! smaller radius) then joins the touching neighbours inside each cluster. The
//! clearance is exactly what keeps clusters apart: every particle of a cluster
//! keeps a gap of at least (tolerance + 10⁻⁶) × the smaller radius from every
//! particle of the scene outside its cluster, so no joint can link two clusters
//! (nor a cluster and anything else of its solid). Joints are made at set-up only:
//! clusters that come to touch later are never joined.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cells::LinkedCells;
use super::common::{AXIS_NAMES, axes, closest_packing, num, particle_volume};
use super::packing::spec::{BoxError, wraps};
use super::periodic::Periodicity;

/// Default particles per cluster (the paper's plates).
pub const DEFAULT_SIZE: u64 = 4;
/// Most particles per cluster.
pub const MAX_SIZE: u64 = 1000;
/// Most clusters per block.
pub const MAX_COUNT: u64 = 1_000_000;
/// Extra clearance between clusters beyond the bonding distance, × the smaller radius.
pub const CLEARANCE_MARGIN: f64 = 1e-6;

/// Direction of the clusters' lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// Uniform: in the x–z plane in 2D, on the sphere in 3D.
    Random,
    /// Along axis 0, 1 or 2.
    Axis(usize),
}

/// A block of clusters.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterSpec {
    pub two_d: bool,
    pub lower: [f64; 3],
    pub upper: [f64; 3],
    pub radius: f64,
    /// Particles per cluster.
    pub size: u64,
    /// Clusters.
    pub count: u64,
    pub seed: u64,
    pub orientation: Orientation,
    /// Cap on trials; default 1000 × `count` + 100 000.
    pub max_attempts: Option<u64>,
    /// Bonding tolerance of the clusters' solid (× the smaller radius).
    pub tolerance: f64,
}

impl ClusterSpec {
    pub fn particles(&self) -> u64 {
        self.count.saturating_mul(self.size)
    }

    /// Volume (area in 2D) of the block's box.
    fn box_volume(&self) -> f64 {
        axes(self.two_d)
            .iter()
            .map(|&a| self.upper[a] - self.lower[a])
            .product()
    }
}

/// Why a block of clusters cannot be placed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClusterError {
    #[error(transparent)]
    Box(#[from] BoxError),
    #[error(
        "a cluster of {size} particles is {} long along the periodic axis {}, longer than the period {}",
        num(*length), AXIS_NAMES[*axis], num(*period)
    )]
    LongerThanPeriod {
        size: u64,
        length: f64,
        axis: usize,
        period: f64,
    },
    #[error(
        "the box is {} wide along {}, narrower than a cluster ({} {}: {size} particles of radius {})",
        num(*width), AXIS_NAMES[*axis],
        if *along { "its length" } else { "a particle diameter" },
        num(*need), num(*radius)
    )]
    Narrow {
        axis: usize,
        width: f64,
        along: bool,
        need: f64,
        size: u64,
        radius: f64,
    },
    #[error(
        "{count} clusters of {size} particles fill {fraction:.3} of the box, above even the closest packing ({closest})"
    )]
    TooDense {
        count: u64,
        size: u64,
        fraction: f64,
        closest: f64,
    },
    #[error(
        "count = {count} cannot be reached: {placed} clusters placed (particle volume fraction {fraction:.3} of the box) in {attempts} attempts; enlarge the box, lower the count, or give orientation = \"x\" or \"z\" in a thin box"
    )]
    Unreached {
        count: u64,
        placed: usize,
        fraction: f64,
        attempts: u64,
    },
}

/// Checks the block against the domain and places its clusters around
/// `existing` (every particle placed before it: centre, radius); returns the
/// particles' centres, cluster after cluster.
pub fn place_clusters(
    c: &ClusterSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
) -> Result<Vec<[f64; 3]>, ClusterError> {
    let r = c.radius;
    let length = 2.0 * r * c.size as f64;
    let mut wrap = [false; 3];
    for &a in axes(c.two_d) {
        wrap[a] = wraps(a, c.lower[a], c.upper[a], per)?;
        let along = c.orientation == Orientation::Axis(a);
        let period = per.upper[a] - per.lower[a];
        if wrap[a] && along && length > period {
            return Err(ClusterError::LongerThanPeriod {
                size: c.size,
                length,
                axis: a,
                period,
            });
        }
        let need = if along { length } else { 2.0 * r };
        let width = c.upper[a] - c.lower[a];
        if !wrap[a] && width < need {
            return Err(ClusterError::Narrow {
                axis: a,
                width,
                along,
                need,
                size: c.size,
                radius: r,
            });
        }
    }
    let fraction = c.particles() as f64 * particle_volume(c.two_d, r) / c.box_volume();
    let closest = closest_packing(c.two_d);
    if fraction > closest {
        return Err(ClusterError::TooDense {
            count: c.count,
            size: c.size,
            fraction,
            closest,
        });
    }
    let attempts = c
        .max_attempts
        .unwrap_or_else(|| 1000u64.saturating_mul(c.count).saturating_add(100_000));
    let placed = random_clusters(c, per, existing, wrap, attempts);
    if placed.clusters < c.count as usize {
        return Err(ClusterError::Unreached {
            count: c.count,
            placed: placed.clusters,
            fraction: placed.fraction,
            attempts: placed.attempts,
        });
    }
    Ok(placed.positions)
}

struct Clusters {
    positions: Vec<[f64; 3]>,
    clusters: usize,
    fraction: f64,
    attempts: u64,
}

/// The direction of the next cluster's line.
fn direction(c: &ClusterSpec, rng: &mut ChaCha8Rng) -> [f64; 3] {
    match c.orientation {
        Orientation::Axis(a) => {
            let mut u = [0.0; 3];
            u[a] = 1.0;
            u
        }
        Orientation::Random if c.two_d => {
            let t = std::f64::consts::PI * rng.random::<f64>();
            [t.cos(), 0.0, t.sin()]
        }
        Orientation::Random => {
            let z = 2.0 * rng.random::<f64>() - 1.0;
            let phi = 2.0 * std::f64::consts::PI * rng.random::<f64>();
            let s = (1.0 - z * z).max(0.0).sqrt();
            [s * phi.cos(), s * phi.sin(), z]
        }
    }
}

/// The centre of the next cluster along `u`, so that the whole line lies
/// inside the box on the axes that do not wrap; None when it cannot.
fn centre(c: &ClusterSpec, wrap: [bool; 3], u: [f64; 3], rng: &mut ChaCha8Rng) -> Option<[f64; 3]> {
    let (lo, hi, r) = (c.lower, c.upper, c.radius);
    let half = (c.size as f64 - 1.0) * r;
    let mut centre = [0.0; 3];
    let mut fits = true;
    for &a in axes(c.two_d) {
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
    if c.two_d {
        centre[1] = lo[1];
    }
    fits.then_some(centre)
}

/// The particles of a cluster of centre `centre` along `u`, wrapped into the box on `wrap` axes.
fn line(c: &ClusterSpec, wrap: [bool; 3], centre: [f64; 3], u: [f64; 3], out: &mut [[f64; 3]]) {
    let (lo, hi, r) = (c.lower, c.upper, c.radius);
    let n = out.len();
    for (k, p) in out.iter_mut().enumerate() {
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
        if c.two_d {
            p[1] = lo[1];
        }
    }
}

/// Random sequential addition of whole clusters (ChaCha8 seeded with `seed`).
fn random_clusters(
    c: &ClusterSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
    wrap: [bool; 3],
    max_attempts: u64,
) -> Clusters {
    let r = c.radius;
    let q = c.tolerance.max(0.0) + CLEARANCE_MARGIN;
    let (lo, hi) = (c.lower, c.upper);
    // Existing particles that can come within reach of the box.
    let r_exist = existing.iter().map(|e| e.1).fold(0.0, f64::max);
    let reach = r + r_exist * (1.0 + q) + r * q;
    let near: Vec<([f64; 3], f64)> = existing
        .iter()
        .filter(|(p, _)| {
            (0..3).all(|a| {
                wrap[a] || per.periodic[a] || (p[a] >= lo[a] - reach && p[a] <= hi[a] + reach)
            })
        })
        .copied()
        .collect();
    // The grid wraps on every periodic axis of the domain (distances are by
    // minimum image there), and covers the box and its reach on the others.
    let mut glo = lo;
    let mut ghi = hi;
    for a in 0..3 {
        if per.periodic[a] {
            glo[a] = per.lower[a];
            ghi[a] = per.upper[a];
        } else {
            glo[a] -= reach;
            ghi[a] += reach;
        }
    }
    let total = near.len() + c.particles() as usize;
    let cell = (r + r_exist.max(r)) * (1.0 + q);
    let mut grid = LinkedCells::new(glo, ghi, per.periodic, cell, 2 * total + 64);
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
    let mut candidate = vec![[0.0; 3]; c.size as usize];
    let mut clusters = 0usize;
    while clusters < c.count as usize && attempts < max_attempts {
        attempts += 1;
        let u = direction(c, &mut rng);
        let Some(centre) = centre(c, wrap, u, &mut rng) else {
            continue;
        };
        line(c, wrap, centre, u, &mut candidate);
        let free = candidate.iter().all(|p| {
            grid.neighbour_cells(p, &mut cells);
            cells.iter().all(|&cell| {
                grid.visit(cell, |j| {
                    let j = j as usize;
                    let gap = per.distance(p, &pos[j]) - r - rad[j];
                    // "not too close": a NaN gap counts as clear, as it always has
                    #[allow(clippy::neg_cmp_op_on_partial_ord)]
                    let clear = !(gap < q * r.min(rad[j]));
                    clear
                })
            })
        });
        if free {
            for p in &candidate {
                grid.insert(pos.len() as u32, p);
                pos.push(*p);
                rad.push(r);
            }
            clusters += 1;
        }
    }
    let placed = pos.split_off(first);
    Clusters {
        fraction: placed.len() as f64 * particle_volume(c.two_d, r) / c.box_volume(),
        positions: placed,
        clusters,
        attempts,
    }
}
