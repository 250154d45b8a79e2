//! Dynamic relaxation (Underwood 1983, "Dynamic relaxation", in Belytschko &
//! Hughes, Computational Methods for Transient Analysis, ch. 5): the
//! velocities scaled between steps, so that the motion dies out and the state
//! settles to its static equilibrium whatever damping the laws have.
//! Scaling by e^{−c Δt} each step is mass-proportional viscous damping of
//! rate c (every mode decays as e^{−c t / 2}, fastest at c = 2 ω_min);
//! scaling by 0 at each peak of kinetic energy is kinetic damping (Cundall
//! 1976: at a peak the dominant mode passes its equilibrium position).
//! `grit calibrate` relaxes its virtual tests so. What a scaling takes out is
//! not booked in the energy ledger.

use super::pipeline::MechanicalSolver;
use crate::integrator::impose_group_velocity;

impl MechanicalSolver {
    /// Σ ½ m v² + ½ I ω² over the free particles plus Σ ½ M v² over the
    /// rigid groups, in particle and group order. Cost O(N).
    pub fn kinetic_energy(&self) -> f64 {
        let p = self.particles();
        let free: f64 = (0..p.len())
            .filter(|&i| p.free[i])
            .map(|i| p.kinetic_energy(i))
            .sum();
        let rigid: f64 = self
            .groups()
            .iter()
            .filter(|g| g.is_rigid())
            .map(|g| 0.5 * g.mass * g.velocity.norm_squared())
            .sum();
        free + rigid
    }

    /// Scales v and ω of every free particle by `factor`, and the velocity of
    /// every rigid group along the directions its driver leaves free
    /// ([`crate::group::Driver::scale_free`]); imposed velocities stay.
    /// Positions, joints and contacts are untouched. Cost O(N).
    pub fn scale_velocities(&mut self, factor: f64) {
        let MechanicalSolver {
            particles, groups, ..
        } = self;
        for i in 0..particles.len() {
            if particles.free[i] {
                particles.velocity[i] *= factor;
                particles.angular_velocity[i] *= factor;
            }
        }
        for g in groups.iter_mut() {
            if let Some(d) = &g.driver {
                d.scale_free(&mut g.velocity, factor);
                impose_group_velocity(particles, g);
            }
        }
    }

    /// Stops every free particle and every rigid group along its free
    /// directions: [`Self::scale_velocities`] by 0 (kinetic damping).
    pub fn arrest(&mut self) {
        self.scale_velocities(0.0);
    }
}
