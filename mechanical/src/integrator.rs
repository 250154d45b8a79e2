//! Velocity Verlet (Swope et al. 1982) for translation and rotation:
//! v ← v + Δt/2 a, x ← x + Δt v, forces at the new positions (velocity-
//! dependent forces see the half-step velocity), v ← v + Δt/2 a.
//! Spheres and discs have isotropic inertia, so rotation needs no gyroscopic term.

use crate::Vec3;
use crate::group::Group;
use crate::parallel::CHUNK;
use crate::particles::ParticleSet;
use rayon::prelude::*;

/// Half kick of the free particles: v += Δt/2 (F/m + g), ω += Δt/2 T/I.
pub fn kick_free(particles: &mut ParticleSet, gravity: &Vec3, half_dt: f64) {
    kick_pass::<false>(particles, gravity, half_dt, (0.0, &[], 0.0));
}

/// First half kick of the free particles fused with the drift of every
/// particle: v += Δt/2 (F/m + g), ω += Δt/2 T/I (free only), then x += Δt v.
/// Returns whether a particle is now further than √`limit2` from its
/// `reference` position (the neighbour-list check, in the same pass), and
/// whether a position went non-finite.
pub fn kick_and_drift(
    particles: &mut ParticleSet,
    gravity: &Vec3,
    dt: f64,
    reference: &[Vec3],
    limit2: f64,
) -> DriftCheck {
    kick_pass::<true>(particles, gravity, 0.5 * dt, (dt, reference, limit2))
}

/// What the drift found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DriftCheck {
    /// Some particle moved more than the rebuild limit.
    pub beyond: bool,
    /// Some position is NaN or infinite.
    pub non_finite: bool,
}

/// One pass over the particles: a half kick, and with `DRIFT` the drift with
/// the displacement check, `drift` = (Δt, reference positions, limit²). A
/// const parameter, so that each pass is compiled without the other's branch.
fn kick_pass<const DRIFT: bool>(
    particles: &mut ParticleSet,
    gravity: &Vec3,
    half_dt: f64,
    drift: (f64, &[Vec3], f64),
) -> DriftCheck {
    let ParticleSet {
        position,
        velocity,
        angular_velocity,
        force,
        torque,
        inv_mass,
        inv_inertia,
        free,
        ..
    } = particles;
    let (dt, reference, limit2) = drift;
    let fresh = DRIFT && reference.len() != position.len();
    let (force, torque, inv_mass, inv_inertia, free) =
        (&*force, &*torque, &*inv_mass, &*inv_inertia, &*free);
    // fixed chunks with a plain loop inside: the same arithmetic per particle
    // as a zipped parallel iterator, but a loop the compiler keeps tight
    position
        .par_chunks_mut(CHUNK)
        .zip(velocity.par_chunks_mut(CHUNK))
        .zip(angular_velocity.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((x, v), w))| {
            let r = c * CHUNK..c * CHUNK + x.len();
            let mut check = DriftCheck::default();
            let each = x
                .iter_mut()
                .zip(v)
                .zip(w)
                .zip(&force[r.clone()])
                .zip(&torque[r.clone()])
                .zip(&inv_mass[r.clone()])
                .zip(&inv_inertia[r.clone()])
                .zip(&free[r.clone()]);
            for (k, (((((((x, v), w), f), t), im), ii), free)) in each.enumerate() {
                if *free {
                    *v += (f * *im + gravity) * half_dt;
                    *w += t * (*ii * half_dt);
                }
                if DRIFT {
                    *x += *v * dt;
                    let finite = x.iter().all(|c| c.is_finite());
                    check.beyond |=
                        finite && (fresh || (*x - reference[r.start + k]).norm_squared() > limit2);
                    check.non_finite |= !finite;
                }
            }
            check
        })
        .reduce(DriftCheck::default, |a, b| DriftCheck {
            beyond: a.beyond || b.beyond,
            non_finite: a.non_finite || b.non_finite,
        })
}

/// Gives every member of a rigid group the group's velocity and no spin.
pub fn impose_group_velocity(particles: &mut ParticleSet, group: &Group) {
    for &m in &group.members {
        particles.velocity[m as usize] = group.velocity;
        particles.angular_velocity[m as usize] = Vec3::zeros();
    }
}
