//! The linear contact law of the paper (eq. 1–4), with optional Coulomb friction
//! through a tangential spring (Cundall & Strack 1979):
//!
//! ```text
//! F_n = K δ + 2α√(K M_ij) δ̇ − γ
//! ```
//!
//! not clipped: damping may pull at the end of an impact. Dissipation
//! 2α√(K M_ij) δ̇² Δt; stored energy K δ²/2 − γ δ. The pair constant is the
//! damping coefficient 2α√(K M_ij).
//!
//! Mixing: stiffnesses by the harmonic mean 2K₁K₂/(K₁+K₂) (two springs in
//! series, each of twice the material's stiffness), damping ratio, friction and
//! adhesion by the smaller value; an interaction replaces all five.

use super::{ContactKinematics, ContactModel, ContactSpec, InteractionContact, NormalForce};
use crate::error::SetupError;
use crate::models::param::{self, Fallback, Limit, Param};
use crate::models::spring::{SceneScales, Spring, SpringKind};

/// Parameters of the linear contact law (paper eq. 1–4) and of optional Coulomb
/// friction, for a material, an interaction or a pair.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactParams {
    /// Repulsive stiffness K (force / length).
    pub stiffness: f64,
    /// Damping ratio α, 0 ≤ α < 1.
    pub damping: f64,
    /// Constant adhesion γ (force), acting while the overlap is ≥ 0.
    pub adhesion: f64,
    /// Coulomb coefficient μ; 0 turns friction off.
    pub friction: f64,
    /// Tangential spring stiffness k_t (force / length), used when μ > 0.
    pub tangential_stiffness: f64,
}

/// The linear spring–dashpot of the paper (see the module).
#[derive(Debug, Clone, Copy, Default)]
pub struct Linear;

const PARAMS: &[Param] = &[
    Param::new("stiffness", Limit::Positive, Fallback::Required),
    Param::new("damping", Limit::DampingRatio, Fallback::Value(0.0)),
    Param::new("adhesion", Limit::NonNegative, Fallback::Value(0.0)),
    Param::new("friction", Limit::NonNegative, Fallback::Value(0.0)),
    Param::new(
        "tangential_stiffness",
        Limit::Positive,
        Fallback::Derived("2/7 · stiffness"),
    ),
];

fn harmonic(a: f64, b: f64) -> f64 {
    2.0 * a * b / (a + b)
}

fn params(values: &[Option<f64>]) -> ContactParams {
    let v = |k| param::value(PARAMS, values, k).unwrap_or(f64::NAN);
    let stiffness = v(0);
    ContactParams {
        stiffness,
        damping: v(1),
        adhesion: v(2),
        friction: v(3),
        tangential_stiffness: param::value(PARAMS, values, 4).unwrap_or(2.0 / 7.0 * stiffness),
    }
}

fn values(p: &ContactParams) -> Vec<Option<f64>> {
    [
        p.stiffness,
        p.damping,
        p.adhesion,
        p.friction,
        p.tangential_stiffness,
    ]
    .map(Some)
    .to_vec()
}

impl ContactModel for Linear {
    type Material = ContactParams;
    type Interaction = ContactParams;
    type Pair = ContactParams;
    const MATERIAL_PARAMS: &'static [Param] = PARAMS;
    const INTERACTION_PARAMS: &'static [Param] = PARAMS;

    fn material(values: &[Option<f64>]) -> ContactParams {
        params(values)
    }

    fn material_values(m: &ContactParams) -> Vec<Option<f64>> {
        values(m)
    }

    fn interaction(values: &[Option<f64>]) -> ContactParams {
        params(values)
    }

    fn interaction_values(i: &ContactParams) -> Vec<Option<f64>> {
        values(i)
    }

    fn mix(p: &ContactParams, q: &ContactParams) -> ContactParams {
        ContactParams {
            stiffness: harmonic(p.stiffness, q.stiffness),
            damping: p.damping.min(q.damping),
            adhesion: p.adhesion.min(q.adhesion),
            friction: p.friction.min(q.friction),
            tangential_stiffness: harmonic(p.tangential_stiffness, q.tangential_stiffness),
        }
    }

    fn overridden(_: ContactParams, interaction: &ContactParams) -> ContactParams {
        *interaction
    }

    #[inline(always)]
    fn friction(p: &ContactParams) -> f64 {
        p.friction
    }

    /// 2 α √(K M_ij).
    fn pair_constant(p: &ContactParams, m_eq: f64) -> f64 {
        2.0 * p.damping * (p.stiffness * m_eq).sqrt()
    }

    #[inline(always)]
    fn normal_force(p: &ContactParams, constant: f64, c: &ContactKinematics) -> NormalForce {
        let damping = constant * c.approach_rate;
        NormalForce {
            magnitude: p.stiffness * c.overlap + damping - p.adhesion,
            dissipated: damping * c.approach_rate * c.dt,
            elastic_energy: 0.5 * p.stiffness * c.overlap * c.overlap - p.adhesion * c.overlap,
            tangential_stiffness: p.tangential_stiffness,
        }
    }

    /// K with α, and k_t with α when μ > 0.
    fn springs(p: &ContactParams, _: &SceneScales) -> Result<Vec<Spring>, SetupError> {
        let mut springs = vec![Spring::new(SpringKind::Normal, p.stiffness, p.damping)];
        if p.friction > 0.0 {
            springs.push(Spring::new(
                SpringKind::Tangential,
                p.tangential_stiffness,
                p.damping,
            ));
        }
        Ok(springs)
    }
}

impl ContactSpec {
    /// The parameters of a material of the linear model.
    pub fn linear(&self) -> Option<&ContactParams> {
        match self {
            ContactSpec::Linear(p) => Some(p),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }

    pub fn linear_mut(&mut self) -> Option<&mut ContactParams> {
        match self {
            ContactSpec::Linear(p) => Some(p),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }
}

impl InteractionContact {
    /// The parameters of an interaction of the linear model.
    pub fn linear(&self) -> Option<&ContactParams> {
        match self {
            InteractionContact::Linear(p) => Some(p),
            #[allow(unreachable_patterns)]
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::models::contact::{PairTable, coulomb_spring};

    fn kin(overlap: f64, rate: f64, vt: Vec3) -> ContactKinematics {
        ContactKinematics {
            normal: Vec3::x(),
            overlap,
            approach_rate: rate,
            tangential_velocity: vt,
            radius_i: 1.0,
            radius_j: 1.0,
            dt: 0.1,
        }
    }

    /// K = 100, 2α√(K M) = 2 (the pair constant), γ = 0.5, μ = 0.5, k_t = 40.
    const P: ContactParams = ContactParams {
        stiffness: 100.0,
        damping: 0.1,
        adhesion: 0.5,
        friction: 0.5,
        tangential_stiffness: 40.0,
    };
    const DAMPING_COEFFICIENT: f64 = 2.0;

    #[test]
    fn linear_normal_is_paper_eq4() {
        let f = Linear::normal_force(&P, DAMPING_COEFFICIENT, &kin(0.01, 3.0, Vec3::zeros()));
        assert!((f.magnitude - (1.0 + 6.0 - 0.5)).abs() < 1e-14);
        assert!((f.dissipated - 2.0 * 9.0 * 0.1).abs() < 1e-14);
        assert!((f.elastic_energy - (0.5 * 100.0 * 1e-4 - 0.5 * 0.01)).abs() < 1e-14);
        // 2 α √(K M): α = 0.1, K = 100, M = 1
        assert!((Linear::pair_constant(&P, 1.0) - DAMPING_COEFFICIENT).abs() < 1e-14);
    }

    #[test]
    fn coulomb_spring_sticks_then_slips() {
        let (kt, mu) = (P.tangential_stiffness, P.friction);
        let mut h = Vec3::zeros();
        let stick = coulomb_spring(&kin(0.0, 0.0, Vec3::y() * 0.1), kt, mu, 10.0, &mut h);
        assert!((stick.force - Vec3::y() * 0.4).norm() < 1e-14);
        assert_eq!(stick.dissipated, 0.0);
        let slip = coulomb_spring(&kin(0.0, 0.0, Vec3::y() * 10.0), kt, mu, 10.0, &mut h);
        // trial 0.4 + 40 = 40.4, cap 5
        assert!((slip.force.norm() - 5.0).abs() < 1e-12);
        assert!((slip.dissipated - 5.0 * (40.4 - 5.0) / 40.0).abs() < 1e-12);
        assert!((h.norm() - 5.0 / 40.0).abs() < 1e-14);
        // elongation is projected onto the new tangent plane
        let mut h2 = Vec3::new(0.1, 0.1, 0.0);
        coulomb_spring(&kin(0.0, 0.0, Vec3::zeros()), kt, mu, 1e9, &mut h2);
        assert_eq!(h2, Vec3::new(0.0, 0.1, 0.0));
        // zero limit (no normal force): no tangential force
        let mut h3 = Vec3::new(0.0, 0.1, 0.0);
        let none = coulomb_spring(&kin(0.0, 0.0, Vec3::zeros()), kt, mu, -1.0, &mut h3);
        assert_eq!(none.force, Vec3::zeros());
    }

    fn mat(k: f64, alpha: f64) -> ContactParams {
        ContactParams {
            stiffness: k,
            damping: alpha,
            adhesion: 0.0,
            friction: 0.5,
            tangential_stiffness: k / 2.0,
        }
    }

    #[test]
    fn mixing_rule_and_override() {
        let mats = [mat(1.0, 0.1), mat(3.0, 0.3)];
        let refs = [&mats[0], &mats[1]];
        let t = PairTable::new::<Linear>(&refs, &[]);
        assert_eq!(t.pair(0, 0).stiffness, 1.0);
        assert_eq!(t.pair(0, 1).stiffness, 1.5);
        assert_eq!(t.pair(1, 0).damping, 0.1);
        let over = ContactParams {
            stiffness: 7.0,
            ..mats[0]
        };
        let t = PairTable::new::<Linear>(&refs, &[((1, 0), &over)]);
        assert_eq!(t.pair(0, 1).stiffness, 7.0);
        assert_eq!(t.get(t.index(1, 0)).stiffness, 7.0);
        assert_eq!(t.pair(1, 1).stiffness, 3.0);
    }

    #[test]
    fn scene_defaults_and_limits() {
        // damping, adhesion, friction default to 0; k_t to 2/7 K
        let p = Linear::material(&[Some(7.0), None, None, None, None]);
        assert_eq!((p.damping, p.adhesion, p.friction), (0.0, 0.0, 0.0));
        assert_eq!(p.tangential_stiffness, 2.0 / 7.0 * 7.0);
        let e = ContactSpec::Linear(mat(1.0, 1.0))
            .validate("material[2]")
            .unwrap_err();
        assert_eq!(e.key(), "material[2].damping");
        assert!(e.to_string().contains("α must be in [0, 1), got 1"), "{e}");
    }
}
