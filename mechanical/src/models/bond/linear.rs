//! The solid-joint law of the paper (eq. 5–6). With δ = L₀ − L the joint's
//! shortening along the line of centres (negative in traction) and l the
//! tangential offset of its grip points:
//!
//! ```text
//! F₁ = s K δ − 2α√(K M_ij) L̇,   F₂ = s k l   (eq. 5)
//! ```
//!
//! s the thermal softening factor (1 without it). A joint breaks only in
//! traction (δ < 0), with t = max(−F₁, 0): by eq. 6, √(t² + 3F₂²) ≥ s F_y, or by
//! separate forces, t ≥ s F_n,r or |F₂| ≥ s F_t,r; or never. Stored energy
//! s K δ²/2 + s k |l|²/2; damping 2α√(K M_ij) L̇² Δt. The joint constant is the
//! damping coefficient 2α√(K M_ij), at the set-up stiffness.

use super::{BondLaw, BondSpec, JointForce, JointKinematics};
use crate::error::SetupError;
use crate::models::param::Limit;
use crate::models::spring::{Spring, SpringKind};

/// When a solid joint breaks (only ever in traction).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RuptureSpec {
    Unbreakable,
    /// F_eq = √(F₁² + 3F₂²) ≥ F_y (paper eq. 6).
    Equivalent {
        yield_force: f64,
    },
    /// F₁ ≥ normal or |F₂| ≥ tangential.
    Separate {
        normal: f64,
        tangential: f64,
    },
}

impl RuptureSpec {
    /// Whether a stretched joint breaks, given the tensile part of its normal
    /// force, `tension` = max(−F₁, 0), and |F₂|: √(t² + 3F₂²) ≥ F_y (eq. 6), or
    /// t ≥ F_n,r or |F₂| ≥ F_t,r.
    #[inline]
    pub fn breaks(&self, tension: f64, f2: f64) -> bool {
        self.breaks_softened(tension, f2, 1.0)
    }

    /// [`Self::breaks`] with every rupture force multiplied by the softening
    /// factor s: √(t² + 3F₂²) ≥ s F_y, or t ≥ s F_n,r or |F₂| ≥ s F_t,r.
    #[inline]
    pub fn breaks_softened(&self, tension: f64, f2: f64, s: f64) -> bool {
        match *self {
            RuptureSpec::Unbreakable => false,
            RuptureSpec::Equivalent { yield_force } => {
                (tension * tension + 3.0 * f2 * f2).sqrt() >= s * yield_force
            }
            RuptureSpec::Separate { normal, tangential } => {
                tension >= s * normal || f2 >= s * tangential
            }
        }
    }
}

/// Parameters of the joint law of eq. 5–6.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BondLawSpec {
    /// Normal stiffness of F₁ (force / length).
    pub stiffness: f64,
    /// Tangential stiffness k of F₂ = k l u (force / length).
    pub tangential_stiffness: f64,
    /// Damping ratio α of F₁.
    pub damping: f64,
    pub rupture: RuptureSpec,
}

/// The joint law of the paper (see the module).
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearJoint;

fn check(prefix: &str, key: &str, limit: Limit, v: f64) -> Result<(), SetupError> {
    if limit.holds(v) {
        Ok(())
    } else {
        Err(SetupError::invalid(
            format!("{prefix}.{key}"),
            limit.message(v),
        ))
    }
}

impl BondLaw for LinearJoint {
    type Params = BondLawSpec;

    fn validate(b: &BondLawSpec, prefix: &str) -> Result<(), SetupError> {
        check(prefix, "stiffness", Limit::Positive, b.stiffness)?;
        check(
            prefix,
            "tangential_stiffness",
            Limit::Positive,
            b.tangential_stiffness,
        )?;
        check(prefix, "damping", Limit::DampingRatio, b.damping)?;
        match b.rupture {
            RuptureSpec::Unbreakable => Ok(()),
            RuptureSpec::Equivalent { yield_force } => {
                check(prefix, "yield_force", Limit::Positive, yield_force)
            }
            RuptureSpec::Separate { normal, tangential } => {
                check(prefix, "normal_rupture", Limit::Positive, normal)?;
                check(prefix, "tangential_rupture", Limit::Positive, tangential)
            }
        }
    }

    /// 2 α √(K M_ij).
    fn joint_constant(p: &BondLawSpec, m_eq: f64) -> f64 {
        2.0 * p.damping * (p.stiffness * m_eq).sqrt()
    }

    #[inline(always)]
    fn force(p: &BondLawSpec, constant: f64, j: &JointKinematics) -> JointForce {
        let s = j.softening;
        let (k_n, k_t) = (s * p.stiffness, s * p.tangential_stiffness);
        let (delta, l, rate) = (j.overlap, j.tangential, j.opening_rate);
        let f1 = k_n * delta - constant * rate;
        let f2 = l * k_t;
        let f2_len = f2.norm();
        JointForce {
            normal: f1,
            tangential: f2,
            tangential_magnitude: f2_len,
            elastic_energy: 0.5 * k_n * delta * delta + 0.5 * k_t * l.norm_squared(),
            damped: constant * rate * rate * j.dt,
            breaks: delta < 0.0 && p.rupture.breaks_softened((-f1).max(0.0), f2_len, s),
        }
    }

    fn rupture(p: &BondLawSpec) -> RuptureSpec {
        p.rupture
    }

    fn springs(p: &BondLawSpec) -> [Spring; 2] {
        [
            Spring::new(SpringKind::Normal, p.stiffness, p.damping),
            Spring::new(SpringKind::Tangential, p.tangential_stiffness, p.damping),
        ]
    }
}

impl BondSpec {
    /// The parameters of a joint of the paper's law.
    pub fn linear(&self) -> Option<&BondLawSpec> {
        match self {
            BondSpec::Linear(p) => Some(p),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }

    pub fn linear_mut(&mut self) -> Option<&mut BondLawSpec> {
        match self {
            BondSpec::Linear(p) => Some(p),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;

    #[test]
    fn rupture_criteria() {
        let eq = RuptureSpec::Equivalent { yield_force: 2.0 };
        assert!(!eq.breaks(1.9, 0.0));
        assert!(eq.breaks(2.0, 0.0));
        assert!(eq.breaks(1.0, 1.0)); // √(1 + 3) = 2
        assert!(!eq.breaks(1.0, 0.99));
        let sep = RuptureSpec::Separate {
            normal: 1.0,
            tangential: 0.1,
        };
        assert!(sep.breaks(1.0, 0.0));
        assert!(sep.breaks(0.1, 0.1));
        assert!(!sep.breaks(0.9, 0.09));
        assert!(!RuptureSpec::Unbreakable.breaks(1e300, 1e300));
        // softened: every rupture force × s
        assert!(!eq.breaks_softened(0.99, 0.0, 0.5) && eq.breaks_softened(1.0, 0.0, 0.5));
        assert!(!sep.breaks_softened(0.49, 0.049, 0.5));
        assert!(sep.breaks_softened(0.5, 0.0, 0.5) && sep.breaks_softened(0.0, 0.05, 0.5));
    }

    #[test]
    fn joint_force_is_paper_eq5_and_breaks_only_in_traction() {
        let p = BondLawSpec {
            stiffness: 100.0,
            tangential_stiffness: 40.0,
            damping: 0.1,
            rupture: RuptureSpec::Equivalent { yield_force: 1.0 },
        };
        let j = |overlap: f64, s: f64| JointKinematics {
            overlap,
            tangential: Vec3::y() * 0.01,
            opening_rate: 2.0,
            softening: s,
            dt: 0.1,
        };
        // F₁ = K δ − c L̇ = 100·0.001 − 0.5·2 = −0.9; F₂ = 40·0.01 = 0.4
        let f = LinearJoint::force(&p, 0.5, &j(0.001, 1.0));
        assert!((f.normal + 0.9).abs() < 1e-14);
        assert!((f.tangential_magnitude - 0.4).abs() < 1e-14);
        assert!((f.damped - 0.5 * 4.0 * 0.1).abs() < 1e-14);
        // F_eq = √(0.81 + 0.48) = 1.136 ≥ 1, but in compression: intact
        assert!(!f.breaks);
        let f = LinearJoint::force(&p, 0.5, &j(-0.001, 1.0));
        assert!(f.breaks, "traction: t = 1.1, F_eq > F_y");
        // softened by s = 0.5: stiffnesses and the energy halve
        let f = LinearJoint::force(&p, 0.0, &j(0.01, 0.5));
        assert!((f.elastic_energy - (0.25 * 100.0 * 1e-4 + 0.25 * 40.0 * 1e-4)).abs() < 1e-15);
        let e = BondSpec::Linear(BondLawSpec { damping: 1.0, ..p })
            .validate("solid[1].law[0].bond")
            .unwrap_err();
        assert_eq!(e.key(), "solid[1].law[0].bond.damping");
    }
}
