//! Contact laws: the normal law of the paper (eq. 1–4) and optional Coulomb
//! friction with a tangential spring (Cundall & Strack 1979).
//!
//! A contact law is a type implementing [`NormalLaw`] or [`TangentialLaw`];
//! the force loop in [`crate::forces`] is generic over both, so a law that is
//! off (e.g. [`Frictionless`]) costs nothing.

use crate::Vec3;

/// Geometry and relative motion of a touching pair, seen from particle i.
#[derive(Debug, Clone, Copy)]
pub struct ContactKinematics {
    /// Unit normal from i to j.
    pub normal: Vec3,
    /// δ = R_i + R_j − |x_j − x_i| ≥ 0.
    pub overlap: f64,
    /// δ̇ = −(v_j − v_i)·n, positive while the particles approach.
    pub approach_rate: f64,
    /// Tangential velocity of j relative to i at the contact point (rotation included).
    pub tangential_velocity: Vec3,
    pub dt: f64,
}

/// Constants of one pair, fixed between neighbour rebuilds.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairConstants {
    /// K
    pub stiffness: f64,
    /// 2 α √(K M_ij)
    pub damping_coefficient: f64,
    /// γ
    pub adhesion: f64,
    /// μ
    pub friction: f64,
    /// k_t
    pub tangential_stiffness: f64,
}

/// Normal force magnitude, positive when it pushes i away from j.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NormalForce {
    pub magnitude: f64,
    /// Energy dissipated over the step.
    pub dissipated: f64,
    /// Potential energy stored in the contact.
    pub elastic_energy: f64,
}

pub trait NormalLaw: Sync {
    fn normal_force(&self, c: &ContactKinematics, p: &PairConstants) -> NormalForce;
}

/// F_n = K δ + 2α√(K M_ij) δ̇ − γ (paper eq. 4), not clipped: damping may pull
/// at the end of an impact. Dissipation 2α√(K M_ij) δ̇² Δt; stored energy
/// K δ²/2 − γ δ.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearNormal;

impl NormalLaw for LinearNormal {
    #[inline(always)]
    fn normal_force(&self, c: &ContactKinematics, p: &PairConstants) -> NormalForce {
        let damping = p.damping_coefficient * c.approach_rate;
        NormalForce {
            magnitude: p.stiffness * c.overlap + damping - p.adhesion,
            dissipated: damping * c.approach_rate * c.dt,
            elastic_energy: 0.5 * p.stiffness * c.overlap * c.overlap - p.adhesion * c.overlap,
        }
    }
}

/// Tangential force on i, and what the step dissipated.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TangentialForce {
    pub force: Vec3,
    pub dissipated: f64,
    pub elastic_energy: f64,
}

pub trait TangentialLaw: Sync {
    /// Whether the law needs the tangential velocity and a per-contact history.
    const ACTIVE: bool;
    /// `history` is the tangential spring elongation of j relative to i.
    fn tangential_force(
        &self,
        c: &ContactKinematics,
        p: &PairConstants,
        normal_force: f64,
        history: &mut Vec3,
    ) -> TangentialForce;
}

/// No tangential force.
#[derive(Debug, Clone, Copy, Default)]
pub struct Frictionless;

impl TangentialLaw for Frictionless {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn tangential_force(
        &self,
        _: &ContactKinematics,
        _: &PairConstants,
        _: f64,
        _: &mut Vec3,
    ) -> TangentialForce {
        TangentialForce::default()
    }
}

/// Cundall–Strack: the spring elongation ξ is projected onto the current
/// tangent plane (as LAMMPS's `gran/hooke/history` does), grows by v_t Δt, and
/// F_t = k_t ξ is capped at μ max(F_n, 0); on slip ξ is reset to F_t / k_t and
/// the work μ F_n × (slip length) is dissipated.
#[derive(Debug, Clone, Copy, Default)]
pub struct CoulombSpring;

impl TangentialLaw for CoulombSpring {
    const ACTIVE: bool = true;
    #[inline(always)]
    fn tangential_force(
        &self,
        c: &ContactKinematics,
        p: &PairConstants,
        normal_force: f64,
        history: &mut Vec3,
    ) -> TangentialForce {
        let n = c.normal;
        let xi = *history - n * n.dot(history) + c.tangential_velocity * c.dt;
        let kt = p.tangential_stiffness;
        let trial = xi * kt;
        let limit = p.friction * normal_force.max(0.0);
        let trial2 = trial.norm_squared();
        if trial2 > limit * limit {
            let trial_len = trial2.sqrt();
            let force = trial * (limit / trial_len);
            *history = force * (1.0 / kt);
            TangentialForce {
                force,
                dissipated: limit * (trial_len - limit) / kt,
                elastic_energy: 0.5 * limit * limit / kt,
            }
        } else {
            *history = xi;
            TangentialForce {
                force: trial,
                dissipated: 0.0,
                elastic_energy: 0.5 * trial.dot(&xi),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin(overlap: f64, rate: f64, vt: Vec3) -> ContactKinematics {
        ContactKinematics {
            normal: Vec3::x(),
            overlap,
            approach_rate: rate,
            tangential_velocity: vt,
            dt: 0.1,
        }
    }

    const P: PairConstants = PairConstants {
        stiffness: 100.0,
        damping_coefficient: 2.0,
        adhesion: 0.5,
        friction: 0.5,
        tangential_stiffness: 40.0,
    };

    #[test]
    fn linear_normal_is_paper_eq4() {
        let f = LinearNormal.normal_force(&kin(0.01, 3.0, Vec3::zeros()), &P);
        assert!((f.magnitude - (1.0 + 6.0 - 0.5)).abs() < 1e-14);
        assert!((f.dissipated - 2.0 * 9.0 * 0.1).abs() < 1e-14);
        assert!((f.elastic_energy - (0.5 * 100.0 * 1e-4 - 0.5 * 0.01)).abs() < 1e-14);
    }

    #[test]
    fn coulomb_spring_sticks_then_slips() {
        let mut h = Vec3::zeros();
        let stick =
            CoulombSpring.tangential_force(&kin(0.0, 0.0, Vec3::y() * 0.1), &P, 10.0, &mut h);
        assert!((stick.force - Vec3::y() * 0.4).norm() < 1e-14);
        assert_eq!(stick.dissipated, 0.0);
        let slip =
            CoulombSpring.tangential_force(&kin(0.0, 0.0, Vec3::y() * 10.0), &P, 10.0, &mut h);
        // trial 0.4 + 40 = 40.4, cap 5
        assert!((slip.force.norm() - 5.0).abs() < 1e-12);
        assert!((slip.dissipated - 5.0 * (40.4 - 5.0) / 40.0).abs() < 1e-12);
        assert!((h.norm() - 5.0 / 40.0).abs() < 1e-14);
        // elongation is projected onto the new tangent plane
        let mut h2 = Vec3::new(0.1, 0.1, 0.0);
        CoulombSpring.tangential_force(&kin(0.0, 0.0, Vec3::zeros()), &P, 1e9, &mut h2);
        assert_eq!(h2, Vec3::new(0.0, 0.1, 0.0));
        // zero limit (no normal force): no tangential force
        let mut h3 = Vec3::new(0.0, 0.1, 0.0);
        let none = CoulombSpring.tangential_force(&kin(0.0, 0.0, Vec3::zeros()), &P, -1.0, &mut h3);
        assert_eq!(none.force, Vec3::zeros());
    }
}
