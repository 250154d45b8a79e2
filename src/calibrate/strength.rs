//! Uniaxial tension to failure: the tensile strength.
//!
//! The lower grip is held and the upper one pulled at a constant speed v
//! (`Motion::Velocity`), slow enough for the sample to stay in equilibrium:
//! the strain at which the first joint would break, ε₁ (from the elastic
//! test), is reached after [`TRANSITS`] transits of a longitudinal wave,
//! t = L / c with c = √(E / ρ). The particles are relaxed on the way by
//! kinetic damping. σ = −F_grip / A is followed; the strength is its peak,
//! and the test ends (converged) once σ has fallen below half the peak after
//! joints broke. A sample that still carries half its peak at 5 ε₁, or at
//! twice the strain at which the first joint of its last law would break (a
//! composite's fibres after its matrix), is reported as such.

use grit_mechanical::setup::Motion;
use grit_mechanical::{MechanicalSolver, Vec3};

use super::error::CalibrateError;
use super::relax::{Damping, Relaxer};
use super::sample::Sample;

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Strength {
    pub tensile_strength: f64,
    /// Grip strain at the peak.
    pub peak_strain: f64,
    pub broken_joints: u64,
    pub steps: u64,
    /// Strain rate × wave transit time.
    pub rate: f64,
}

pub const TRANSITS: f64 = 40.0;

pub fn strength(
    sample: &Sample,
    young_modulus: f64,
    first_rupture_strain: f64,
    last_law_rupture_strain: f64,
    mut tick: impl FnMut(u64, f64),
) -> Result<Strength, CalibrateError> {
    let a = sample.axis;
    let length = sample.free_length;
    let transit = length / (young_modulus / sample.density).sqrt();
    let rate = first_rupture_strain / (TRANSITS * transit);
    let mut v = Vec3::zeros();
    v[a] = rate * length;
    let mut m = MechanicalSolver::new(&sample.with_upper_grip(Motion::Velocity(v)))?;
    let across = (length / sample.mean_diameter).max(5.0) as u64;
    let (mut peak, mut peak_strain) = (0.0_f64, 0.0);
    let limit = (5.0 * first_rupture_strain).max(2.0 * last_law_rupture_strain);
    let mut relaxer = Relaxer::new(Damping::Kinetic, &m);
    loop {
        relaxer.step(&mut m);
        if m.steps() % across != 0 {
            continue;
        }
        let strain = rate * m.time();
        let sigma = -m.group_force(2)[a] / sample.area;
        tick(m.steps(), strain / first_rupture_strain);
        if sigma > peak {
            (peak, peak_strain) = (sigma, strain);
        }
        if m.broken_bonds() > 0 && sigma < 0.5 * peak {
            return Ok(Strength {
                tensile_strength: peak,
                peak_strain,
                broken_joints: m.broken_bonds(),
                steps: m.steps(),
                rate: rate * transit,
            });
        }
        if strain > limit {
            return Err(CalibrateError::NotConverged {
                test: "strength",
                steps: m.steps(),
                what: format!(
                    "the sample still carries a stress of {sigma:e} (its peak: {peak:e}) at a strain of {limit:e} (5 × the first joint's rupture strain, or 2 × that of the law whose first joint breaks last) \
                     ({} joints broken)",
                    m.broken_bonds()
                ),
            });
        }
    }
}
