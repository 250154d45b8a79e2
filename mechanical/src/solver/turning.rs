//! Rigid groups that turn about their centre (`[[group]] angular_velocity`,
//! `rotation = "free"`): at an imposed ω f(t), or freely, L about the centre
//! kicked by the torque of the contacts, joints and gravity, ω = I⁻¹ L with I
//! the members' inertia about the centre now. The first half kick gives
//! each member the chord velocity v + (R(ω Δt) r − r)/Δt, R the rotation of
//! angle |ω| Δt (Rodrigues), so that the drift turns the group exactly,
//! rigid to rounding; the second gives v + ω × r. The members' work (the
//! impulse each gets beyond its force, and the spin it gets beyond its
//! torque) is booked as the driver's. Cost O(members) per half kick.

use nalgebra::Matrix3;

use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::group::Group;
use crate::particles::ParticleSet;
use crate::setup::Rotation;

/// `r` turned by the rotation vector `theta` (angle |θ| about θ/|θ|).
pub(crate) fn rotated(r: Vec3, theta: Vec3) -> Vec3 {
    let angle = theta.norm();
    if angle == 0.0 {
        return r;
    }
    let k = theta / angle;
    let (s, c) = angle.sin_cos();
    r * c + k.cross(&r) * s + k * (k.dot(&r) * (1.0 - c))
}

/// The members' inertia about the group's centre: Σ m (|r|² 1 − r rᵀ) + Σ I_i 1.
pub(crate) fn inertia(p: &ParticleSet, g: &Group) -> Matrix3<f64> {
    let mut i = Matrix3::zeros();
    for &m in &g.members {
        let k = m as usize;
        let r = p.position[k] - g.centre;
        let own = 1.0 / p.inv_inertia[k];
        i += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * p.mass[k]
            + Matrix3::identity() * own;
    }
    i
}

/// Σ m x / Σ m of (position, mass) pairs.
pub(crate) fn centre_of_mass(points: impl Iterator<Item = (Vec3, f64)>) -> Vec3 {
    let (moment, mass) = points.fold((Vec3::zeros(), 0.0), |(a, m), (x, mi)| (a + x * mi, m + mi));
    moment / mass
}

/// Whether gravity acts on the group's members in the ledger and in its
/// torque: its driver feels it, or it turns freely.
pub(crate) fn feels_gravity(g: &Group) -> bool {
    g.driver.as_ref().is_none_or(|d| d.feels_gravity()) || matches!(g.rotation, Rotation::Free(_))
}

impl MechanicalSolver {
    /// Half kick of the turning group `k` (`first`: before the drift).
    pub(super) fn kick_turning(&mut self, k: usize, first: bool) {
        let (dt, half_dt, t, gravity) = (self.dt, 0.5 * self.dt, self.time, self.gravity);
        let p = &mut self.particles;
        let g = &mut self.groups[k];
        let ramp = g.ramp_at(t, half_dt, first);
        // the translation: the members' work below books it
        g.drive(&gravity, half_dt, t, first);
        match g.rotation {
            Rotation::None => return,
            Rotation::Imposed(w) => g.angular_velocity = w * ramp.drift,
            Rotation::Free(_) => {
                g.angular_momentum += g.torque * half_dt;
                if let Some(inv) = inertia(p, g).try_inverse() {
                    g.angular_velocity = inv * g.angular_momentum;
                }
            }
        }
        let gravity_on = feels_gravity(g);
        let w = g.angular_velocity;
        let mut work = 0.0;
        for &m in &g.members {
            let i = m as usize;
            let r = p.position[i] - g.centre;
            let v = if first {
                g.velocity + (rotated(r, w * dt) - r) / dt
            } else {
                g.velocity + w.cross(&r)
            };
            let mut f = p.force[i];
            if gravity_on {
                f += gravity * p.mass[i];
            }
            let (v0, w0) = (p.velocity[i], p.angular_velocity[i]);
            work += ((v - v0) * p.mass[i] - f * half_dt).dot(&(0.5 * (v0 + v)));
            work += ((w - w0) / p.inv_inertia[i] - p.torque[i] * half_dt).dot(&(0.5 * (w0 + w)));
            p.velocity[i] = v;
            p.angular_velocity[i] = w;
        }
        g.driver_work += work;
    }

    /// The torque about its centre on each turning group (contacts, joints,
    /// the members' own torques; gravity under free rotation).
    pub(super) fn turning_torques(&mut self) {
        let (p, gravity) = (&self.particles, self.gravity);
        for g in self.groups.iter_mut().filter(|g| g.turns()) {
            let gravity_on = matches!(g.rotation, Rotation::Free(_));
            let mut torque = Vec3::zeros();
            for &m in &g.members {
                let i = m as usize;
                let mut f = p.force[i];
                if gravity_on {
                    f += gravity * p.mass[i];
                }
                torque += (p.position[i] - g.centre).cross(&f) + p.torque[i];
            }
            g.torque = torque;
        }
    }

    /// At set-up: each turning group's centre (given, else its centre of
    /// mass), ω, L, and its members' velocities v + ω × r.
    pub(super) fn start_turning(&mut self, centres: &[Option<Vec3>]) {
        let p = &mut self.particles;
        for (g, centre) in self.groups.iter_mut().zip(centres) {
            if !g.turns() {
                continue;
            }
            g.centre = centre.unwrap_or_else(|| {
                centre_of_mass(
                    g.members
                        .iter()
                        .map(|&m| (p.position[m as usize], p.mass[m as usize])),
                )
            });
            g.angular_velocity = match g.rotation {
                Rotation::Imposed(w) => w * g.ramp.at(0.0),
                Rotation::Free(w) => w,
                Rotation::None => Vec3::zeros(),
            };
            g.angular_momentum = inertia(p, g) * g.angular_velocity;
            for &m in &g.members {
                let i = m as usize;
                p.velocity[i] = g.velocity + g.angular_velocity.cross(&(p.position[i] - g.centre));
                p.angular_velocity[i] = g.angular_velocity;
            }
        }
    }
}
