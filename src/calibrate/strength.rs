//! Uniaxial tension and compression to failure: the tensile and the
//! compressive strength.
//!
//! The lower grip is held and the upper one moved at a constant speed v
//! (`Motion::Velocity`; away from the lower grip in tension, toward it in
//! compression), slow enough for the sample to stay in equilibrium: the
//! strain at which the first joint would break under this sign of load, ε₁
//! (from the elastic test), is reached after [`TRANSITS`] transits of a
//! longitudinal wave, t = L / c with c = √(E / ρ). The particles are relaxed
//! on the way by kinetic damping. The stress carried, σ = ∓F_grip / A (> 0),
//! is followed; the strength is its peak. A test ends (converged) at the
//! first of:
//!
//! - σ has fallen below half the peak after joints broke ([`End::Fell`]);
//! - every joint of the measuring region has broken ([`End::CohesionLost`]):
//!   what is left is a granular assembly held by its contacts, whose
//!   resistance is the contact law's, not the solid's (a compressed sample
//!   whose contacts are as stiff as its joints may carry the load on).
//!
//! A sample that still carries half its peak at 5 ε₁, or at twice the strain
//! at which the first joint of its last law would break (a composite's
//! fibres after its matrix), is reported as such. The compression test is
//! repeated at half the rate until its peak has converged in the rate
//! ([`compressive_strength`]); the tension test runs at [`TRANSITS`], whose
//! rate error docs/calibration.md measures.

use grit_mechanical::setup::Motion;
use grit_mechanical::{MechanicalSolver, Vec3};

use super::error::CalibrateError;
use super::relax::{Damping, Relaxer};
use super::sample::Sample;

/// Why a strength test ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum End {
    /// The stress fell below half its peak.
    Fell,
    /// Every joint of the measuring region broke.
    CohesionLost,
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Strength {
    /// The peak of the stress carried (> 0 in either sign of load).
    pub peak_stress: f64,
    /// |grip strain| at the peak.
    pub peak_strain: f64,
    pub broken_joints: u64,
    /// Of those, broken in compression (`compressive_rupture`).
    pub crushed_joints: u64,
    pub steps: u64,
    /// Strain rate × wave transit time (ε₁ / the transits to it).
    pub rate: f64,
    pub end: End,
}

pub const TRANSITS: f64 = 40.0;
/// The compression test's rate check: the relative change of the peak
/// between two rates (the tolerance of the strength targets; a random
/// packing's peak scatters by ±4 % between rates, docs/calibration.md), and
/// the slowest rate tried (in transits to ε₁).
pub const RATE_TOLERANCE: f64 = 0.10;
pub const MAX_TRANSITS: f64 = 640.0;

/// The tension test, at [`TRANSITS`].
pub fn tensile_strength(
    sample: &Sample,
    young_modulus: f64,
    first_rupture_strain: f64,
    last_law_rupture_strain: f64,
    tick: impl FnMut(u64, f64),
) -> Result<Strength, CalibrateError> {
    strength(
        sample,
        1.0,
        TRANSITS,
        young_modulus,
        first_rupture_strain,
        last_law_rupture_strain,
        tick,
    )
}

/// The compression test, from [`TRANSITS`] at half the rate each time until
/// two successive peaks agree to [`RATE_TOLERANCE`] (a lattice compressed
/// fast buckles before its joints crush), up to [`MAX_TRANSITS`]; the
/// slower one is kept.
pub fn compressive_strength(
    sample: &Sample,
    young_modulus: f64,
    first_rupture_strain: f64,
    last_law_rupture_strain: f64,
    mut tick: impl FnMut(u64, f64),
) -> Result<Strength, CalibrateError> {
    let mut at = |transits: f64| {
        strength(
            sample,
            -1.0,
            transits,
            young_modulus,
            first_rupture_strain,
            last_law_rupture_strain,
            &mut tick,
        )
    };
    let mut transits = TRANSITS;
    let mut last = at(transits)?;
    let mut peaks = vec![last.peak_stress];
    while transits < MAX_TRANSITS {
        transits *= 2.0;
        let next = at(transits)?;
        peaks.push(next.peak_stress);
        let change = (next.peak_stress - last.peak_stress).abs() / next.peak_stress;
        last = next;
        if change <= RATE_TOLERANCE {
            return Ok(last);
        }
    }
    Err(CalibrateError::NotConverged {
        test: "compressive strength",
        steps: last.steps,
        what: format!(
            "the peak still changes by more than {:.0} % when the rate is halved, down to {MAX_TRANSITS} wave transits to the first rupture: peaks {}",
            100.0 * RATE_TOLERANCE,
            peaks
                .iter()
                .map(|p| format!("{p:.4e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

/// One test pulling (`sign` +1) or pushing (−1) the upper grip at the rate
/// that reaches ε₁ after `transits` wave transits.
fn strength(
    sample: &Sample,
    sign: f64,
    transits: f64,
    young_modulus: f64,
    first_rupture_strain: f64,
    last_law_rupture_strain: f64,
    mut tick: impl FnMut(u64, f64),
) -> Result<Strength, CalibrateError> {
    let a = sample.axis;
    let length = sample.free_length;
    let transit = length / (young_modulus / sample.density).sqrt();
    let rate = first_rupture_strain / (transits * transit);
    let mut v = Vec3::zeros();
    v[a] = sign * rate * length;
    let mut m = MechanicalSolver::new(&sample.with_upper_grip(Motion::Velocity(v)))?;
    let region = region_joints(sample, &m);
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
        let sigma = -sign * m.group_force(2)[a] / sample.area;
        tick(m.steps(), strain / first_rupture_strain);
        if sigma > peak {
            (peak, peak_strain) = (sigma, strain);
        }
        let fell = m.broken_bonds() > 0 && sigma < 0.5 * peak;
        let cohesion_lost = !region.is_empty() && region_intact(&region, &m) == 0;
        if fell || cohesion_lost {
            return Ok(Strength {
                peak_stress: peak,
                peak_strain,
                broken_joints: m.broken_bonds(),
                crushed_joints: m.crushed_bonds(),
                steps: m.steps(),
                rate: rate * transit,
                end: if fell { End::Fell } else { End::CohesionLost },
            });
        }
        if strain > limit {
            return Err(CalibrateError::NotConverged {
                test: if sign > 0.0 {
                    "tensile strength"
                } else {
                    "compressive strength"
                },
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

/// The joints (indices in the solver's joint list) whose two particles are
/// in the measuring region.
fn region_joints(sample: &Sample, m: &MechanicalSolver) -> Vec<usize> {
    let Some(bonds) = m.bonds() else {
        return Vec::new();
    };
    let ids = m.particles().id.as_slice();
    let mut inside = vec![false; sample.setup.particles.len()];
    sample.region.iter().for_each(|&id| inside[id] = true);
    (0..bonds.len())
        .filter(|&b| {
            inside[ids[bonds.i[b] as usize] as usize] && inside[ids[bonds.j[b] as usize] as usize]
        })
        .collect()
}

fn region_intact(region: &[usize], m: &MechanicalSolver) -> usize {
    m.bonds()
        .map_or(0, |b| region.iter().filter(|&&k| b.intact[k]).count())
}
