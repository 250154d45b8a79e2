//! Dynamic relaxation by kinetic damping (Cundall 1976; Topping & Khan 1994,
//! "Parallel finite element computations", §6): step freely, and each time
//! the kinetic energy has passed a peak, stop every particle. At a peak of
//! kinetic energy the dominant mode passes its equilibrium position, so the
//! arrest leaves it there; repeated, this converges to the static equilibrium
//! without any damping in the laws. `grit calibrate` relaxes its virtual
//! tests so. The energy an arrest takes out is not booked in the ledger.

use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::integrator::impose_group_velocity;

impl MechanicalSolver {
    /// Σ ½ m v² + ½ I ω² over the free particles plus Σ ½ M v² over the
    /// rigid groups, in particle and group order. Cost O(N).
    pub fn kinetic_energy(&self) -> f64 {
        let p = self.particles();
        let free: f64 = (0..p.len())
            .filter(|&i| p.free[i])
            .map(|i| {
                let w = p.angular_velocity[i];
                0.5 * p.mass[i] * p.velocity[i].norm_squared()
                    + 0.5 * w.norm_squared() / p.inv_inertia[i]
            })
            .sum();
        let rigid: f64 = self
            .groups()
            .iter()
            .filter(|g| g.is_rigid())
            .map(|g| 0.5 * g.mass * g.velocity.norm_squared())
            .sum();
        free + rigid
    }

    /// Stops every free particle (v = ω = 0) and every rigid group along the
    /// directions its driver leaves free ([`crate::group::Driver::arrest`]);
    /// imposed velocities stay. Positions, joints and contacts are untouched,
    /// so the next step's forces are those of the state the arrest found.
    pub fn arrest(&mut self) {
        let MechanicalSolver {
            particles, groups, ..
        } = self;
        for i in 0..particles.len() {
            if particles.free[i] {
                particles.velocity[i] = Vec3::zeros();
                particles.angular_velocity[i] = Vec3::zeros();
            }
        }
        for g in groups.iter_mut() {
            if let Some(d) = &g.driver {
                d.arrest(&mut g.velocity);
                impose_group_velocity(particles, g);
            }
        }
    }
}
