//! A packing's box, radii and target, and the checks of its box against the
//! domain.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::build::common::{AXIS_NAMES, axes, num};
use crate::build::periodic::Periodicity;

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
    /// Random sequential addition ([`crate::build::pack`]): loose.
    Rsa,
    /// Collective rearrangement ([`crate::build::dense::pack_dense`]): dense.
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
        crate::build::common::particle_volume(self.two_d, r)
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
