//! Random packings in a box: the box and its target ([`PackingSpec`]), the
//! checks before packing ([`place_packing`]), and random sequential addition
//! ([`pack`]); the dense method is in [`super::dense`].

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cells::LinkedCells;
use super::dense::{self, DenseUnreached, Relaxation};
use super::periodic::Periodicity;
use super::{AXIS_NAMES, MAX_PARTICLES, axes, closest_packing, num};

/// Radii of a packing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RadiusLaw {
    Fixed(f64),
    /// Uniform in [min, max].
    Uniform(f64, f64),
}

impl RadiusLaw {
    pub fn max(&self) -> f64 {
        match *self {
            RadiusLaw::Fixed(r) => r,
            RadiusLaw::Uniform(_, b) => b,
        }
    }
    pub fn mean(&self) -> f64 {
        match *self {
            RadiusLaw::Fixed(r) => r,
            RadiusLaw::Uniform(a, b) => 0.5 * (a + b),
        }
    }
    /// The next radius: r, or min + (max − min) u with u uniform in [0, 1).
    pub(crate) fn draw(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            RadiusLaw::Fixed(r) => r,
            RadiusLaw::Uniform(a, b) => a + (b - a) * rng.random::<f64>(),
        }
    }
}

/// How a packing places its particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PackingMethod {
    /// Random sequential addition ([`pack`]): loose.
    Rsa,
    /// Collective rearrangement ([`dense::pack_dense`]): dense.
    Dense,
}

impl PackingMethod {
    /// What the method can reach, for messages.
    pub fn reach(self, two_d: bool) -> &'static str {
        match (self, two_d) {
            (PackingMethod::Rsa, true) => "random sequential addition jams near 0.55 in 2D",
            (PackingMethod::Rsa, false) => "random sequential addition jams near 0.38 in 3D",
            (PackingMethod::Dense, true) => {
                "the dense method reaches about 0.80 in 2D (random close packing ≈ 0.84)"
            }
            (PackingMethod::Dense, false) => {
                "the dense method reaches about 0.60 in 3D (random close packing ≈ 0.64)"
            }
        }
    }
}

/// When a packing is complete.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    Count(u64),
    /// Solid volume (area in 2D) over the box volume.
    Fraction(f64),
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Target::Count(n) => write!(f, "count = {n}"),
            Target::Fraction(phi) => write!(f, "volume_fraction = {}", num(phi)),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct PackingSpec {
    pub two_d: bool,
    pub lower: [f64; 3],
    pub upper: [f64; 3],
    /// Axes along which the packing fills a whole period: centres anywhere in
    /// [lower, upper), distances by minimum image, surfaces may cross the boundary.
    pub wrap: [bool; 3],
    pub radius: RadiusLaw,
    pub target: Target,
    pub seed: u64,
    /// Cap on random trials in all.
    pub max_attempts: u64,
}

/// The packing gives up after this many trials in a row without placing a particle.
pub const MAX_FAILURES_IN_A_ROW: u64 = 1_000_000;

#[derive(Debug, Clone, PartialEq)]
pub struct Packed {
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    pub attempts: u64,
}

/// Random sequential addition gave up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{target} cannot be reached: random sequential addition placed {placed} particles (volume fraction {fraction:.3}) in {attempts} attempts and gave up; {}. Lower the target or enlarge the box, and let the loose packing settle under gravity, or use method = \"dense\"",
    PackingMethod::Rsa.reach(*two_d)
)]
pub struct Unreached {
    pub placed: usize,
    pub fraction: f64,
    pub attempts: u64,
    pub target: Target,
    pub two_d: bool,
}

/// A box the generators cannot fill, along one axis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoxError {
    #[error("the box is wider than the range of numbers")]
    Infinite,
    #[error("must be > lower[{axis}] = {}, got {}", num(*lower), num(*upper))]
    Empty { axis: usize, lower: f64, upper: f64 },
    #[error(
        "along the periodic axis {} the box must lie inside the domain box [{}, {}] or be exactly it, got [{}, {}]",
        AXIS_NAMES[*axis], num(domain.0), num(domain.1), num(*lower), num(*upper)
    )]
    Straddles {
        axis: usize,
        domain: (f64, f64),
        lower: f64,
        upper: f64,
    },
}

/// Whether a box [lower, upper] fills the period along axis `a` (it is the
/// domain's box there), or refuses it.
pub fn wraps(a: usize, lower: f64, upper: f64, per: &Periodicity) -> Result<bool, BoxError> {
    if !(upper - lower).is_finite() {
        return Err(BoxError::Infinite);
    }
    if upper <= lower {
        return Err(BoxError::Empty {
            axis: a,
            lower,
            upper,
        });
    }
    if !per.periodic[a] {
        return Ok(false);
    }
    let (box_lower, box_upper) = (per.lower[a], per.upper[a]);
    let l = box_upper - box_lower;
    let same = (lower - box_lower).abs() <= 1e-9 * l && (upper - box_upper).abs() <= 1e-9 * l;
    if !same && (lower < box_lower || upper > box_upper) {
        return Err(BoxError::Straddles {
            axis: a,
            domain: (box_lower, box_upper),
            lower,
            upper,
        });
    }
    Ok(same)
}

/// Why a packing cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PackingError {
    #[error(transparent)]
    Box(#[from] BoxError),
    #[error(
        "the box is {} wide along {}, narrower than a particle diameter {}",
        num(*width), AXIS_NAMES[*axis], num(*diameter)
    )]
    Narrow {
        axis: usize,
        width: f64,
        diameter: f64,
    },
    #[error("would make about {} particles, more than {MAX_PARTICLES}", num(expected.round()))]
    TooMany { expected: f64 },
    #[error(
        "cannot be reached: it asks for a volume fraction of about {asked:.3}, above even the closest packing ({closest}); {reach}"
    )]
    TooDense {
        asked: f64,
        closest: f64,
        reach: &'static str,
    },
    #[error(transparent)]
    Rsa(#[from] Unreached),
    #[error(transparent)]
    Dense(#[from] DenseUnreached),
}

/// A packing block: the box, the radii, the target and the method.
#[derive(Debug, Clone, PartialEq)]
pub struct PackingPlan {
    pub two_d: bool,
    pub lower: [f64; 3],
    pub upper: [f64; 3],
    pub radius: RadiusLaw,
    pub target: Target,
    pub seed: u64,
    pub method: PackingMethod,
    /// RSA: cap on trials; default 1000 × the expected count + 100 000.
    pub max_attempts: Option<u64>,
    /// Dense: cap on sweeps; default [`dense::DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: Option<u64>,
    /// Dense: overlap left at the end, × the smaller radius.
    pub tolerance: f64,
}

/// Checks a packing against the domain and makes it around `existing`
/// (centre, radius: fixed); returns the new centres and radii.
pub fn place_packing(
    plan: &PackingPlan,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
) -> Result<(Vec<[f64; 3]>, Vec<f64>), PackingError> {
    let (lower, upper) = (plan.lower, plan.upper);
    let mut wrap = [false; 3];
    for &a in axes(plan.two_d) {
        wrap[a] = wraps(a, lower[a], upper[a], per)?;
        let diameter = 2.0 * plan.radius.max();
        if !wrap[a] && upper[a] - lower[a] < diameter {
            return Err(PackingError::Narrow {
                axis: a,
                width: upper[a] - lower[a],
                diameter,
            });
        }
    }
    let mut spec = PackingSpec {
        two_d: plan.two_d,
        lower,
        upper,
        wrap,
        radius: plan.radius,
        target: plan.target,
        seed: plan.seed,
        max_attempts: 0,
    };
    let expected = spec.expected_count();
    if expected > MAX_PARTICLES as f64 {
        return Err(PackingError::TooMany { expected });
    }
    let closest = closest_packing(plan.two_d);
    let asked = expected * spec.particle_volume(plan.radius.mean()) / spec.box_volume();
    if asked > closest {
        return Err(PackingError::TooDense {
            asked,
            closest,
            reach: plan.method.reach(plan.two_d),
        });
    }
    Ok(match plan.method {
        PackingMethod::Rsa => {
            spec.max_attempts = plan
                .max_attempts
                .unwrap_or_else(|| (1000.0 * expected.max(1.0)) as u64 + 100_000);
            let p = pack(&spec, per, existing)?;
            (p.positions, p.radii)
        }
        PackingMethod::Dense => {
            let relax = Relaxation::standard(
                plan.max_iterations.unwrap_or(dense::DEFAULT_MAX_ITERATIONS),
                plan.tolerance,
            );
            let p = dense::pack_dense(&spec, per, existing, &relax)?;
            (p.positions, p.radii)
        }
    })
}

impl PackingSpec {
    pub(crate) fn axes(&self) -> &'static [usize] {
        axes(self.two_d)
    }

    /// Volume (area in 2D) of the box.
    pub fn box_volume(&self) -> f64 {
        self.axes()
            .iter()
            .map(|&a| self.upper[a] - self.lower[a])
            .product()
    }

    pub fn particle_volume(&self, r: f64) -> f64 {
        super::particle_volume(self.two_d, r)
    }

    /// How many particles the target asks for, about.
    pub fn expected_count(&self) -> f64 {
        match self.target {
            Target::Count(n) => n as f64,
            Target::Fraction(phi) => {
                let m = self.radius.mean();
                phi * self.box_volume() / self.particle_volume(m).max(f64::MIN_POSITIVE)
            }
        }
    }
}

/// Random sequential addition: draws a radius, then centres uniformly in the
/// box until one overlaps neither a placed particle nor one of `existing`
/// (position, radius), up to `max_attempts` trials in all.
pub fn pack(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
) -> Result<Packed, Unreached> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let r_new = spec.radius.max();
    // Existing particles that can reach into the box.
    let r_exist = existing.iter().map(|e| e.1).fold(0.0, f64::max);
    let margin = r_new + r_exist;
    let mut glo = spec.lower;
    let mut ghi = spec.upper;
    for a in 0..3 {
        if spec.wrap[a] {
            glo[a] = per.lower[a];
            ghi[a] = per.upper[a];
        } else {
            glo[a] -= margin;
            ghi[a] += margin;
        }
    }
    let near: Vec<&([f64; 3], f64)> = existing
        .iter()
        .filter(|(p, _)| {
            (0..3).all(|a| spec.wrap[a] || per.periodic[a] || (p[a] >= glo[a] && p[a] <= ghi[a]))
        })
        .collect();
    let r_near = near.iter().map(|e| e.1).fold(0.0, f64::max);
    let expected = spec.expected_count().clamp(1.0, MAX_PARTICLES as f64) as usize;
    let mut grid = LinkedCells::new(
        glo,
        ghi,
        spec.wrap,
        (2.0 * r_new).max(r_new + r_near),
        2 * (expected + near.len()) + 64,
    );
    let reserve = near.len() + expected.min(1 << 20);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(reserve);
    let mut rad: Vec<f64> = Vec::with_capacity(reserve);
    for (p, r) in &near {
        grid.insert(pos.len() as u32, p);
        pos.push(*p);
        rad.push(*r);
    }
    let n_existing = pos.len();
    let box_volume = spec.box_volume();
    let done = |placed: usize, volume: f64| match spec.target {
        Target::Count(n) => placed as u64 >= n,
        Target::Fraction(phi) => volume >= phi * box_volume,
    };
    let mut volume = 0.0;
    let mut attempts = 0u64;
    let mut failures = 0u64;
    let mut cells = Vec::with_capacity(27);
    let mut r = spec.radius.draw(&mut rng);
    while !done(pos.len() - n_existing, volume) {
        if attempts >= spec.max_attempts || failures >= MAX_FAILURES_IN_A_ROW {
            return Err(Unreached {
                placed: pos.len() - n_existing,
                fraction: volume / box_volume,
                attempts,
                target: spec.target,
                two_d: spec.two_d,
            });
        }
        attempts += 1;
        let mut p = [0.0; 3];
        for &a in spec.axes() {
            let (lo, hi) = if spec.wrap[a] {
                (spec.lower[a], spec.upper[a])
            } else {
                (spec.lower[a] + r, spec.upper[a] - r)
            };
            p[a] = lo + (hi - lo) * rng.random::<f64>();
            if spec.wrap[a] && p[a] >= hi {
                p[a] = lo;
            }
        }
        if spec.two_d {
            p[1] = spec.lower[1];
        }
        grid.neighbour_cells(&p, &mut cells);
        let free = cells.iter().all(|&c| {
            grid.visit(c, |j| {
                let j = j as usize;
                // written as "not overlapping" so that a NaN distance overlaps nothing
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                let apart = !(per.distance(&p, &pos[j]) < r + rad[j]);
                apart
            })
        });
        if free {
            grid.insert(pos.len() as u32, &p);
            pos.push(p);
            rad.push(r);
            volume += spec.particle_volume(r);
            r = spec.radius.draw(&mut rng);
            failures = 0;
        } else {
            failures += 1;
        }
    }
    Ok(Packed {
        positions: pos.split_off(n_existing),
        radii: rad.split_off(n_existing),
        attempts,
    })
}
