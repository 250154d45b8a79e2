//! Hertz–Mindlin contact of two elastic spheres (3D only), as LIGGGHTS's
//! `hertz/history` (Di Renzo & Di Maio 2004; Tsuji, Tanaka & Ishida 1992):
//!
//! ```text
//! a = √(R* δ),   F_n = (4/3) E* a δ + 2√(5/6) β √(S_n m*) δ̇,   S_n = 2 E* a
//! ```
//!
//! (the elastic part is (4/3) E* √R* δ^{3/2}, Hertz 1882), not clipped; the
//! tangential spring is Mindlin's S_t = 8 G* a with the Cundall–Strack history
//! and the Coulomb limit μ F_n ([`super::coulomb_spring`]), without a tangential
//! dashpot. Stored energy (8/15) E* a δ² = (2/5) F_el δ; dissipation F_d δ̇ Δt.
//!
//! Damping: β = −ln e / √(ln²e + π²) gives the requested restitution e exactly
//! for this dashpot (∝ δ^{1/4}) when the force is not clipped: the dimensionless
//! impact ξ'' = −ξ^{3/2} − √5 β ξ^{1/4} ξ' (ξ(0) = 0, ξ'(0) = 1) depends on β
//! only and rebounds with e = exp(−πβ/√(1 − β²)) (Antypov & Elliott, EPL 94
//! (2011) 50004; grit checks it by solving that impact numerically, to 10⁻⁵:
//! `mechanical/tests/hertz.rs`). Clipping the force at zero would raise e by
//! 2–30 % for e = 0.73–0.31 (docs/mechanics.md).
//!
//! The pair constant is 2√(5/6) β √(2 E* m*); R* comes from the current radii.
//!
//! Mixing (per pair of materials): 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j,
//! 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j, e and μ the smaller of the
//! two (the lossier and the smoother material set the pair); an interaction
//! may give the pair's e and μ.

use super::{ContactKinematics, ContactModel, ContactSpec, InteractionContact, NormalForce};
use crate::domain::Dimension;
use crate::error::SetupError;
use crate::models::param::{self, Fallback, Limit, Param};
use crate::models::spring::{SceneScales, Spring, SpringKind};
use std::f64::consts::PI;

/// Parameters of a material of the Hertz–Mindlin model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HertzMindlinParams {
    /// E (force / length²).
    pub young_modulus: f64,
    /// ν, in (−1, 0.5].
    pub poisson_ratio: f64,
    /// Coefficient of restitution e of a head-on impact, in (0, 1].
    pub restitution: f64,
    /// Coulomb coefficient μ; 0 turns friction off.
    pub friction: f64,
}

/// What an `[[interaction]]` of two Hertz–Mindlin materials may set; the
/// moduli always come from the materials.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HertzMindlinOverride {
    pub restitution: Option<f64>,
    pub friction: Option<f64>,
}

/// Parameters of a pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzPair {
    /// E*
    pub effective_modulus: f64,
    /// G*
    pub shear_modulus: f64,
    pub restitution: f64,
    /// β(e) ≥ 0 (see [`damping_ratio`]).
    pub damping: f64,
    pub friction: f64,
}

/// The Hertz–Mindlin model (see the module).
#[derive(Debug, Clone, Copy, Default)]
pub struct HertzMindlin;

const MATERIAL: &[Param] = &[
    Param::new("young_modulus", Limit::Positive, Fallback::Required),
    Param::new("poisson_ratio", Limit::PoissonRatio, Fallback::Required),
    Param::new("restitution", Limit::Restitution, Fallback::Value(1.0)),
    Param::new("friction", Limit::NonNegative, Fallback::Value(0.0)),
];

const INTERACTION: &[Param] = &[
    Param::new(
        "restitution",
        Limit::Restitution,
        Fallback::Unset("the smaller of the two materials'"),
    ),
    Param::new(
        "friction",
        Limit::NonNegative,
        Fallback::Unset("the smaller of the two materials'"),
    ),
];

/// β(e) = −ln e / √(ln²e + π²): the damping of the Tsuji dashpot
/// 2√(5/6) β √(S_n m*) δ̇ that rebounds a head-on Hertz impact with
/// restitution e (exact for the force not clipped; see the module).
pub fn damping_ratio(restitution: f64) -> f64 {
    let l = restitution.ln();
    -l / (l * l + PI * PI).sqrt()
}

fn pair(e_star: f64, g_star: f64, restitution: f64, friction: f64) -> HertzPair {
    HertzPair {
        effective_modulus: e_star,
        shear_modulus: g_star,
        restitution,
        damping: damping_ratio(restitution),
        friction,
    }
}

impl ContactModel for HertzMindlin {
    type Material = HertzMindlinParams;
    type Interaction = HertzMindlinOverride;
    type Pair = HertzPair;
    const MATERIAL_PARAMS: &'static [Param] = MATERIAL;
    const INTERACTION_PARAMS: &'static [Param] = INTERACTION;

    fn material(values: &[Option<f64>]) -> HertzMindlinParams {
        let v = |k| param::value(MATERIAL, values, k).unwrap_or(f64::NAN);
        HertzMindlinParams {
            young_modulus: v(0),
            poisson_ratio: v(1),
            restitution: v(2),
            friction: v(3),
        }
    }

    fn material_values(m: &HertzMindlinParams) -> Vec<Option<f64>> {
        [m.young_modulus, m.poisson_ratio, m.restitution, m.friction]
            .map(Some)
            .to_vec()
    }

    fn interaction(values: &[Option<f64>]) -> HertzMindlinOverride {
        HertzMindlinOverride {
            restitution: param::value(INTERACTION, values, 0),
            friction: param::value(INTERACTION, values, 1),
        }
    }

    fn interaction_values(i: &HertzMindlinOverride) -> Vec<Option<f64>> {
        vec![i.restitution, i.friction]
    }

    fn refuses(dimension: Dimension) -> Option<&'static str> {
        (dimension == Dimension::Two).then_some(
            "is a law of 3D spheres: the discs of a 2D scene (cylinders of unit \
             thickness) have no Hertz force (4/3) E* √R* δ^{3/2}; use contact_model = \"linear\"",
        )
    }

    fn mix(a: &HertzMindlinParams, b: &HertzMindlinParams) -> HertzPair {
        let compliance = |m: &HertzMindlinParams| (1.0 - m.poisson_ratio.powi(2)) / m.young_modulus;
        let shear = |m: &HertzMindlinParams| {
            2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.young_modulus
        };
        pair(
            1.0 / (compliance(a) + compliance(b)),
            1.0 / (shear(a) + shear(b)),
            a.restitution.min(b.restitution),
            a.friction.min(b.friction),
        )
    }

    fn overridden(mixed: HertzPair, i: &HertzMindlinOverride) -> HertzPair {
        pair(
            mixed.effective_modulus,
            mixed.shear_modulus,
            i.restitution.unwrap_or(mixed.restitution),
            i.friction.unwrap_or(mixed.friction),
        )
    }

    #[inline(always)]
    fn friction(p: &HertzPair) -> f64 {
        p.friction
    }

    /// 2√(5/6) β √(2 E* m*), so that F_d = constant × √a × δ̇.
    fn pair_constant(p: &HertzPair, m_eq: f64) -> f64 {
        2.0 * (5.0f64 / 6.0).sqrt() * p.damping * (2.0 * p.effective_modulus * m_eq).sqrt()
    }

    #[inline(always)]
    fn normal_force(p: &HertzPair, constant: f64, c: &ContactKinematics) -> NormalForce {
        let r_eff = c.radius_i * c.radius_j / (c.radius_i + c.radius_j);
        let a = (r_eff * c.overlap).sqrt();
        let elastic = 4.0 / 3.0 * p.effective_modulus * a * c.overlap;
        let damping = constant * a.sqrt() * c.approach_rate;
        NormalForce {
            magnitude: elastic + damping,
            dissipated: damping * c.approach_rate * c.dt,
            elastic_energy: 0.4 * elastic * c.overlap,
            tangential_stiffness: 8.0 * p.shear_modulus * a,
        }
    }

    /// The tangent stiffnesses S_n = 2E* a and S_t = 8G* a at the largest
    /// overlap δ_max = (15 m* v²/(16 E* √R*))^{2/5} of a head-on impact at the
    /// scene's impact speed v, for m* = m_min/2 and R* = R_max/2 (each bounds
    /// its pair's frequency from above), with α = √(5/6) β.
    fn springs(p: &HertzPair, scales: &SceneScales) -> Result<Vec<Spring>, SetupError> {
        let v = scales.speed.value;
        if !(v > 0.0 && v.is_finite()) {
            return Err(SetupError::invalid(
                "time.impact_speed",
                format!(
                    "the critical step of a Hertz contact needs the largest impact speed, \
                     and {} gives v = {v}: give [time] impact_speed",
                    scales.speed.source
                ),
            ));
        }
        let (m, r) = (scales.pair_mass, scales.pair_radius);
        let overlap = (15.0 * m * v * v / (16.0 * p.effective_modulus * r.sqrt())).powf(0.4);
        let a = (r * overlap).sqrt();
        let alpha = (5.0f64 / 6.0).sqrt() * p.damping;
        let note = format!(
            "Hertz tangent stiffness at δ_max = {overlap:e} of an impact at v = {v:e} ({}), R* = {r:e}",
            scales.speed.source
        );
        let mut springs = vec![Spring {
            note: Some(note.clone()),
            ..Spring::new(SpringKind::Normal, 2.0 * p.effective_modulus * a, alpha)
        }];
        if p.friction > 0.0 {
            springs.push(Spring {
                note: Some(note),
                ..Spring::new(SpringKind::Tangential, 8.0 * p.shear_modulus * a, alpha)
            });
        }
        Ok(springs)
    }
}

impl ContactSpec {
    /// The parameters of a material of the Hertz–Mindlin model.
    pub fn hertz_mindlin(&self) -> Option<&HertzMindlinParams> {
        match self {
            ContactSpec::HertzMindlin(p) => Some(p),
            _ => None,
        }
    }
}

impl InteractionContact {
    /// The values of an interaction of the Hertz–Mindlin model.
    pub fn hertz_mindlin(&self) -> Option<&HertzMindlinOverride> {
        match self {
            InteractionContact::HertzMindlin(p) => Some(p),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::models::spring::ImpactSpeed;

    fn steel() -> HertzMindlinParams {
        HertzMindlinParams {
            young_modulus: 2.0e11,
            poisson_ratio: 0.3,
            restitution: 0.9,
            friction: 0.4,
        }
    }

    #[test]
    fn mixing_gives_the_effective_moduli() {
        let glass = HertzMindlinParams {
            young_modulus: 7.0e10,
            poisson_ratio: 0.2,
            restitution: 0.7,
            friction: 0.6,
        };
        let p = HertzMindlin::mix(&steel(), &glass);
        let e_star = 1.0 / ((1.0 - 0.09) / 2.0e11 + (1.0 - 0.04) / 7.0e10);
        let g_star = 1.0 / (2.0 * 1.7 * 1.3 / 2.0e11 + 2.0 * 1.8 * 1.2 / 7.0e10);
        // tolerance: round-off
        assert!((p.effective_modulus - e_star).abs() < 1e-12 * e_star);
        assert!((p.shear_modulus - g_star).abs() < 1e-12 * g_star);
        assert_eq!((p.restitution, p.friction), (0.7, 0.4));
        // one material with itself: E* = E/(2(1−ν²)), G* = G/(2(2−ν)), G = E/(2(1+ν))
        let s = HertzMindlin::mix(&steel(), &steel());
        assert!((s.effective_modulus - 2.0e11 / (2.0 * 0.91)).abs() < 1e-3);
        assert!((s.shear_modulus - 2.0e11 / 2.6 / 3.4).abs() < 1e-3);
        let over = HertzMindlinOverride {
            restitution: Some(0.5),
            friction: None,
        };
        let o = HertzMindlin::overridden(p, &over);
        assert_eq!((o.restitution, o.friction), (0.5, 0.4));
        assert_eq!(o.damping, damping_ratio(0.5));
        assert_eq!(o.effective_modulus, p.effective_modulus);
    }

    #[test]
    fn normal_force_is_hertz_with_tsuji_damping() {
        let p = HertzMindlin::mix(&steel(), &steel());
        let (r, m, delta, rate) = (1.0e-3, 1.0e-5, 1.0e-6, 0.3);
        let c = ContactKinematics {
            normal: Vec3::x(),
            overlap: delta,
            approach_rate: rate,
            tangential_velocity: Vec3::zeros(),
            radius_i: r,
            radius_j: r,
            dt: 1.0e-8,
        };
        let k = HertzMindlin::pair_constant(&p, m);
        let f = HertzMindlin::normal_force(&p, k, &c);
        let r_eff: f64 = 0.5 * r;
        let e = p.effective_modulus;
        let elastic = 4.0 / 3.0 * e * r_eff.sqrt() * delta.powf(1.5);
        let s_n = 2.0 * e * (r_eff * delta).sqrt();
        let damping = 2.0 * (5.0f64 / 6.0).sqrt() * p.damping * (s_n * m).sqrt() * rate;
        // tolerance: round-off of the two orders of operations
        assert!((f.magnitude - (elastic + damping)).abs() < 1e-12 * f.magnitude);
        let energy = 8.0 / 15.0 * e * r_eff.sqrt() * delta.powf(2.5);
        assert!((f.elastic_energy - energy).abs() < 1e-12 * energy);
        let s_t = 8.0 * p.shear_modulus * (r_eff * delta).sqrt();
        assert!((f.tangential_stiffness - s_t).abs() < 1e-12 * s_t);
        assert!((f.dissipated - damping * rate * 1.0e-8).abs() < 1e-12 * f.dissipated);
    }

    #[test]
    fn damping_ratio_of_the_restitution() {
        assert_eq!(damping_ratio(1.0), 0.0);
        // e = exp(−πβ/√(1−β²)) inverted: β = 0.3 ↔ e = 0.3723 (DESIGN.md §6 case 1)
        let e = (-0.3 * PI / (1.0f64 - 0.09).sqrt()).exp();
        assert!((damping_ratio(e) - 0.3).abs() < 1e-14);
    }

    #[test]
    fn springs_at_the_impact_speed_and_without_one() {
        let p = HertzMindlin::mix(&steel(), &steel());
        let scales = |v: f64| SceneScales {
            pair_mass: 1.0e-5,
            pair_radius: 5.0e-4,
            speed: ImpactSpeed {
                value: v,
                source: "test".into(),
            },
        };
        let s = HertzMindlin::springs(&p, &scales(2.0)).unwrap();
        let e = p.effective_modulus;
        let delta = (15.0 * 1.0e-5 * 4.0 / (16.0 * e * 5.0e-4f64.sqrt())).powf(0.4);
        let s_n = 2.0 * e * (5.0e-4 * delta).sqrt();
        assert!((s[0].stiffness - s_n).abs() < 1e-12 * s_n);
        assert_eq!(s[0].kind, SpringKind::Normal);
        assert_eq!(s[1].kind, SpringKind::Tangential);
        assert!((s[1].stiffness / s[0].stiffness - 4.0 * p.shear_modulus / e).abs() < 1e-12);
        assert!(s[0].note.as_ref().unwrap().contains("v = 2e0 (test)"));
        let err = HertzMindlin::springs(&p, &scales(0.0)).unwrap_err();
        assert_eq!(err.key(), "time.impact_speed");
        assert!(
            err.to_string().contains("give [time] impact_speed"),
            "{err}"
        );
    }
}
