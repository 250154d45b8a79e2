//! Random packings in a box: the box and its target ([`spec`]), random
//! sequential addition ([`rsa`]), and [`place_packing`], which checks a
//! packing block against the domain and makes it by RSA or by the dense
//! method of [`crate::build::dense`].

pub mod rsa;
pub mod spec;

#[allow(unused_imports)]
pub use rsa::{Packed, Unreached, pack};
pub use spec::{BoxError, PackingMethod, PackingSpec, RadiusLaw, Target, wraps};

use crate::build::common::{AXIS_NAMES, MAX_PARTICLES, axes, closest_packing, num};
use crate::build::dense::{self, DenseUnreached, Relaxation};
use crate::build::periodic::Periodicity;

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

impl PackingPlan {
    /// How many particles the target asks for, about (before the box is
    /// checked).
    pub fn expected_count(&self) -> f64 {
        PackingSpec {
            two_d: self.two_d,
            lower: self.lower,
            upper: self.upper,
            wrap: [false; 3],
            radius: self.radius,
            target: self.target,
            seed: self.seed,
            max_attempts: 0,
        }
        .expected_count()
    }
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
