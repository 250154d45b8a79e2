//! The solid-joint law of the paper (eq. 5–6). With δ = L₀ − L the joint's
//! shortening along the line of centres (negative in traction) and l the
//! tangential offset of its grip points:
//!
//! ```text
//! F₁ = s K δ − 2α√(K M_ij) L̇,   F₂ = s k l   (eq. 5)
//! ```
//!
//! s the thermal softening factor (1 without it). In traction (δ < 0), with
//! t = max(−F₁, 0), a joint breaks by eq. 6, √(t² + 3F₂²) ≥ s F_y, or by
//! separate forces, t ≥ s F_n,r or |F₂| ≥ s F_t,r; or never. In compression
//! (δ > 0), with c = max(F₁, 0), it breaks (is crushed) only when given a
//! compressive strength F_c: √(c² + 3F₂²) ≥ s F_c. Stored energy
//! s K δ²/2 + s k |l|²/2; damping 2α√(K M_ij) L̇² Δt. The joint constant is the
//! damping coefficient 2α√(K M_ij), at the set-up stiffness.

use super::{BondLaw, BondSpec, JointForce, JointKinematics};
use crate::error::SetupError;
use crate::models::param::{self, Fallback, Limit, Param, RuleError};
use crate::models::spring::{Spring, SpringKind};

/// When a solid joint breaks in traction.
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
    /// √(t² + 3F₂²) / F_y, or max(t / F_n,r, |F₂| / F_t,r), or 0: the
    /// fraction of the criterion a stretched joint has reached.
    pub fn load(&self, tension: f64, f2: f64) -> f64 {
        match *self {
            RuptureSpec::Unbreakable => 0.0,
            RuptureSpec::Equivalent { yield_force } => {
                (tension * tension + 3.0 * f2 * f2).sqrt() / yield_force
            }
            RuptureSpec::Separate { normal, tangential } => (tension / normal).max(f2 / tangential),
        }
    }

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
    /// F_c: a compressed joint breaks when √(c² + 3F₂²) ≥ s F_c, with
    /// c = max(F₁, 0); `None`: never in compression.
    #[serde(default)]
    pub compressive_rupture: Option<f64>,
}

impl BondLawSpec {
    /// Whether a compressed joint is crushed, given the compressive part of
    /// its normal force, `compression` = max(F₁, 0), |F₂| and the softening s:
    /// √(c² + 3F₂²) ≥ s F_c; never without F_c.
    #[inline]
    pub fn crushes(&self, compression: f64, f2: f64, s: f64) -> bool {
        self.compressive_rupture.is_some_and(|f_c| {
            RuptureSpec::Equivalent { yield_force: f_c }.breaks_softened(compression, f2, s)
        })
    }
}

/// The joint law of the paper (see the module).
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearJoint;

/// The three rupture choices, as the refusals state them.
const CHOICES: &str =
    "give exactly one of yield_force, normal_rupture + tangential_rupture, or unbreakable = true";

/// Positions in [`LinearJoint::PARAMS`].
const STIFFNESS: usize = 0;
const TANGENTIAL_STIFFNESS: usize = 1;
const DAMPING: usize = 2;
const YIELD_FORCE: usize = 3;
const NORMAL_RUPTURE: usize = 4;
const TANGENTIAL_RUPTURE: usize = 5;
const UNBREAKABLE: usize = 6;
const COMPRESSIVE_RUPTURE: usize = 7;

/// The refusal of a compressive strength on an unbreakable joint.
const UNBREAKABLE_AND_CRUSHED: &str =
    "compressive_rupture and unbreakable = true are both given: an unbreakable joint never breaks";

const RUPTURE: Fallback = Fallback::Unset("exactly one rupture law");

impl BondLaw for LinearJoint {
    type Params = BondLawSpec;

    const PARAMS: &'static [Param] = &[
        Param::new("stiffness", Limit::Positive, Fallback::Required),
        Param::new("tangential_stiffness", Limit::Positive, Fallback::Required),
        Param::new("damping", Limit::DampingRatio, Fallback::Value(0.0)),
        Param::new("yield_force", Limit::Positive, RUPTURE),
        Param::new("normal_rupture", Limit::Positive, RUPTURE),
        Param::new("tangential_rupture", Limit::Positive, RUPTURE),
        Param::new("unbreakable", Limit::Flag, Fallback::Value(0.0)),
        Param::new(
            "compressive_rupture",
            Limit::Positive,
            Fallback::Unset("no rupture in compression"),
        ),
    ];

    /// Stiffnesses, damping and exactly one rupture law: `yield_force` (eq. 6),
    /// or `normal_rupture` + `tangential_rupture`, or `unbreakable = true`;
    /// `compressive_rupture` optionally, but not with `unbreakable = true`.
    fn params(values: &[Option<f64>]) -> Result<BondLawSpec, RuleError> {
        let value = |k| param::value(Self::PARAMS, values, k);
        let given = |k: usize| values.get(k).copied().flatten();
        let (yield_force, normal, tangential) = (
            given(YIELD_FORCE),
            given(NORMAL_RUPTURE),
            given(TANGENTIAL_RUPTURE),
        );
        let unbreakable = value(UNBREAKABLE) == Some(1.0);
        // the rupture choices given, in the order CHOICES lists them
        let mut chosen: Vec<&'static str> = Vec::new();
        if yield_force.is_some() {
            chosen.push("yield_force");
        }
        if normal.is_some() {
            chosen.push("normal_rupture");
        } else if tangential.is_some() {
            chosen.push("tangential_rupture");
        }
        if unbreakable {
            chosen.push("unbreakable");
        }
        let rupture = match (chosen.as_slice(), yield_force, normal, tangential) {
            ([], ..) => {
                return Err(RuleError::Table {
                    key: "yield_force",
                    message: format!("no rupture law: {CHOICES}"),
                });
            }
            ([_], Some(yield_force), ..) => RuptureSpec::Equivalent { yield_force },
            ([_], ..) if unbreakable => RuptureSpec::Unbreakable,
            ([_], _, Some(normal), Some(tangential)) => {
                RuptureSpec::Separate { normal, tangential }
            }
            ([_], _, None, _) => {
                return Err(RuleError::Missing {
                    key: "normal_rupture",
                });
            }
            ([_], ..) => {
                return Err(RuleError::Missing {
                    key: "tangential_rupture",
                });
            }
            ([first, second, ..], ..) => {
                return Err(RuleError::Key {
                    key: second,
                    message: format!("{second} and {first} are both given: {CHOICES}"),
                });
            }
        };
        let compressive_rupture = given(COMPRESSIVE_RUPTURE);
        if rupture == RuptureSpec::Unbreakable && compressive_rupture.is_some() {
            return Err(RuleError::Key {
                key: "compressive_rupture",
                message: UNBREAKABLE_AND_CRUSHED.to_string(),
            });
        }
        let required = |k| value(k).expect("a required value is given");
        Ok(BondLawSpec {
            stiffness: required(STIFFNESS),
            tangential_stiffness: required(TANGENTIAL_STIFFNESS),
            damping: required(DAMPING),
            rupture,
            compressive_rupture,
        })
    }

    fn values(b: &BondLawSpec) -> Vec<Option<f64>> {
        let (yield_force, normal, tangential, unbreakable) = match b.rupture {
            RuptureSpec::Unbreakable => (None, None, None, Some(param::flag(true))),
            RuptureSpec::Equivalent { yield_force } => (Some(yield_force), None, None, None),
            RuptureSpec::Separate { normal, tangential } => {
                (None, Some(normal), Some(tangential), None)
            }
        };
        vec![
            Some(b.stiffness),
            Some(b.tangential_stiffness),
            Some(b.damping),
            yield_force,
            normal,
            tangential,
            unbreakable,
            b.compressive_rupture,
        ]
    }

    /// The limits, and no `compressive_rupture` on an unbreakable joint.
    fn validate(p: &BondLawSpec, prefix: &str) -> Result<(), SetupError> {
        param::validate(prefix, Self::PARAMS, &Self::values(p))?;
        if p.rupture == RuptureSpec::Unbreakable && p.compressive_rupture.is_some() {
            return Err(SetupError::invalid(
                format!("{prefix}.compressive_rupture"),
                UNBREAKABLE_AND_CRUSHED,
            ));
        }
        Ok(())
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
        let crushed = delta > 0.0 && p.crushes(f1.max(0.0), f2_len, s);
        let torn = delta < 0.0 && p.rupture.breaks_softened((-f1).max(0.0), f2_len, s);
        JointForce {
            normal: f1,
            tangential: f2,
            tangential_magnitude: f2_len,
            elastic_energy: 0.5 * k_n * delta * delta + 0.5 * k_t * l.norm_squared(),
            damped: constant * rate * rate * j.dt,
            breaks: torn || crushed,
            crushed,
        }
    }

    fn rupture(p: &BondLawSpec) -> RuptureSpec {
        p.rupture
    }

    /// In traction (F₁ < 0) the fraction of the rupture criterion, in
    /// compression that of the crushing criterion √(c² + 3F₂²) / F_c (0
    /// without F_c).
    fn rupture_load(p: &BondLawSpec, normal: f64, tangential: f64) -> f64 {
        if normal < 0.0 {
            p.rupture.load(-normal, tangential)
        } else {
            p.compressive_rupture.map_or(0.0, |f_c| {
                RuptureSpec::Equivalent { yield_force: f_c }.load(normal, tangential)
            })
        }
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
            compressive_rupture: None,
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

    #[test]
    fn the_scene_keys_give_exactly_one_rupture_law() {
        let v = |y: Option<f64>, n: Option<f64>, t: Option<f64>, u: Option<f64>| {
            vec![Some(100.0), Some(40.0), None, y, n, t, u, None]
        };
        let spec = BondSpec::from_values("linear", &v(Some(2.0), None, None, None))
            .unwrap()
            .unwrap();
        let expected = BondLawSpec {
            stiffness: 100.0,
            tangential_stiffness: 40.0,
            damping: 0.0,
            rupture: RuptureSpec::Equivalent { yield_force: 2.0 },
            compressive_rupture: None,
        };
        assert_eq!(spec, BondSpec::Linear(expected));
        // the values of a spec read back to the same spec
        let back = LinearJoint::params(&LinearJoint::values(&expected)).unwrap();
        assert_eq!(back, expected);
        let law = |vals: Vec<Option<f64>>| LinearJoint::params(&vals);
        assert_eq!(
            law(v(None, None, None, Some(1.0))).unwrap().rupture,
            RuptureSpec::Unbreakable
        );
        assert_eq!(
            law(v(None, Some(1.0), Some(0.5), None)).unwrap().rupture,
            RuptureSpec::Separate {
                normal: 1.0,
                tangential: 0.5
            }
        );
        // unbreakable = false is no rupture law
        let e = law(v(None, None, None, Some(0.0))).unwrap_err();
        assert!(
            matches!(&e, RuleError::Table { key: "yield_force", message } if message.starts_with("no rupture law: give exactly one of")),
            "{e}"
        );
        assert_eq!(
            law(v(None, Some(1.0), None, None)).unwrap_err(),
            RuleError::Missing {
                key: "tangential_rupture"
            }
        );
        assert_eq!(
            law(v(None, None, Some(1.0), None)).unwrap_err(),
            RuleError::Missing {
                key: "normal_rupture"
            }
        );
        let e = law(v(Some(1.0), None, Some(1.0), Some(1.0))).unwrap_err();
        assert!(
            matches!(&e, RuleError::Key { key: "tangential_rupture", message } if message.starts_with("tangential_rupture and yield_force are both given")),
            "{e}"
        );
        // a required value missing, an unknown keyword
        assert!(BondSpec::from_values("linear", &[None; 8]).is_none());
        assert!(BondSpec::from_values("plastic", &v(Some(2.0), None, None, None)).is_none());
        assert_eq!(super::super::flag_keys(), ["unbreakable"]);
    }

    /// An undamped joint of K = 100, k = 40, F_y = 1 in traction and F_c = 2
    /// in compression.
    fn crushable() -> BondLawSpec {
        BondLawSpec {
            stiffness: 100.0,
            tangential_stiffness: 40.0,
            damping: 0.0,
            rupture: RuptureSpec::Equivalent { yield_force: 1.0 },
            compressive_rupture: Some(2.0),
        }
    }

    /// Kinematics of shortening δ, tangential offset l along y, opening rate L̇
    /// and softening s.
    fn kin(overlap: f64, l: f64, opening_rate: f64, softening: f64) -> JointKinematics {
        JointKinematics {
            overlap,
            tangential: Vec3::y() * l,
            opening_rate,
            softening,
            dt: 0.1,
        }
    }

    /// F_eq = √(F₁² + 3F₂²) of a joint force.
    fn f_eq(f: &JointForce) -> f64 {
        (f.normal * f.normal + 3.0 * f.tangential_magnitude.powi(2)).sqrt()
    }

    #[test]
    fn the_rupture_load_is_one_on_the_criterion_that_breaks_the_joint() {
        let p = crushable();
        // a stretched joint on eq. 6: t = 0.6, F₂ = 0.8/√3: √(0.36 + 0.64) = F_y
        let f2 = 0.8 / 3f64.sqrt();
        assert!((LinearJoint::rupture_load(&p, -0.6, f2) - 1.0).abs() < 1e-12);
        // a compressed one against F_c = 2: √(1.2² + 3 (0.8 × 2/√3)²) = 2
        let load = LinearJoint::rupture_load(&p, 1.2, 2.0 * f2);
        assert!((load - 1.0).abs() < 1e-12, "{load}");
        // and the force law breaks it just past the load the ratio says
        let at =
            |s: f64| LinearJoint::force(&p, 0.0, &kin(0.012 * s, 2.0 * f2 / 40.0 * s, 0.0, 1.0));
        assert!(!at(1.0 - 1e-9).crushed && at(1.0 + 1e-9).crushed);
        // without F_c a compressed joint cannot break: 0, whatever its shear
        let paper = BondLawSpec {
            compressive_rupture: None,
            ..p
        };
        assert_eq!(LinearJoint::rupture_load(&paper, 1.2, 10.0), 0.0);
        // separate forces: the larger of the two fractions
        let separate = BondLawSpec {
            rupture: RuptureSpec::Separate {
                normal: 2.0,
                tangential: 0.5,
            },
            ..paper
        };
        assert_eq!(LinearJoint::rupture_load(&separate, -1.0, 0.4), 0.8);
    }

    #[test]
    fn a_pure_compression_crushes_just_above_the_compressive_strength() {
        let p = crushable();
        // F₁ = K δ = F_c (1 ∓ 1e-9)
        let below = LinearJoint::force(&p, 0.0, &kin(0.02 * (1.0 - 1e-9), 0.0, 0.0, 1.0));
        let above = LinearJoint::force(&p, 0.0, &kin(0.02 * (1.0 + 1e-9), 0.0, 0.0, 1.0));
        assert!(below.normal < 2.0 && above.normal > 2.0);
        assert!(!below.breaks && !below.crushed, "{below:?}");
        assert!(above.breaks && above.crushed, "{above:?}");
        // c counts the damping: K δ = 0.99 F_c, closing at L̇ = −1 with a
        // constant of 0.05 adds 0.05
        let damped = LinearJoint::force(&p, 0.05, &kin(0.0198, 0.0, -1.0, 1.0));
        assert!(damped.crushed && damped.breaks);
        let opening = LinearJoint::force(&p, 0.05, &kin(0.0198, 0.0, 1.0, 1.0));
        assert!(!opening.breaks);
        // in traction F_c plays no part: F₁ = −0.5 < F_y, intact however small F_c
        let weak = BondLawSpec {
            compressive_rupture: Some(1e-30),
            ..p
        };
        let f = LinearJoint::force(&weak, 0.0, &kin(-0.005, 0.0, 0.0, 1.0));
        assert!(!f.breaks && !f.crushed);
        let f = LinearJoint::force(&weak, 0.0, &kin(-0.011, 0.0, 0.0, 1.0));
        assert!(f.breaks && !f.crushed, "torn in traction, not crushed");
    }

    #[test]
    fn a_sheared_compressed_joint_crushes_at_the_equivalent_force() {
        let p = crushable();
        let f_c = 2.0;
        // F₂ = k l = 0.8 ⇒ crushed at K δ = √(F_c² − 3·0.64) = 1.442…
        let l = 0.02;
        let crushed = |delta: f64| LinearJoint::force(&p, 0.0, &kin(delta, l, 0.0, 1.0)).crushed;
        let (mut lo, mut hi) = (0.0_f64, f_c / 100.0);
        assert!(!crushed(lo) && crushed(hi));
        while hi - lo > f64::EPSILON * hi {
            let mid = 0.5 * (lo + hi);
            if crushed(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let at = LinearJoint::force(&p, 0.0, &kin(hi, l, 0.0, 1.0));
        assert!(at.breaks);
        assert!((f_eq(&at) - f_c).abs() <= 1e-12 * f_c, "F_eq {}", f_eq(&at));
        let expected = (f_c * f_c - 3.0 * 0.64_f64).sqrt() / 100.0;
        assert!(
            (hi - expected).abs() <= 1e-12 * expected,
            "δ {hi} vs {expected}"
        );
        // not before: every shortening below intact
        for k in 0..=1000 {
            let delta = lo * k as f64 / 1000.0;
            let f = LinearJoint::force(&p, 0.0, &kin(delta, l, 0.0, 1.0));
            assert!(!f.breaks && f_eq(&f) < f_c, "δ = {delta}");
        }
        // with shear, a compressive force below F_c alone crushes
        assert!(at.normal < 0.75 * f_c);
    }

    #[test]
    fn softening_scales_the_compressive_strength() {
        let p = crushable();
        assert!(!p.crushes(0.99, 0.0, 0.5) && p.crushes(1.0, 0.0, 0.5));
        assert!(!p.crushes(1.99, 0.0, 1.0) && p.crushes(2.0, 0.0, 1.0));
        // s K δ = 0.51 F_c (s = 0.5): crushed, at s F_c = 1; 0.49: not
        let at = |fraction: f64, s: f64| {
            let delta = fraction * 2.0 / (s * 100.0);
            LinearJoint::force(&p, 0.0, &kin(delta, 0.0, 0.0, s))
        };
        assert!(at(0.51, 0.5).crushed && !at(0.49, 0.5).crushed);
        assert!(at(1.01, 1.0).crushed && !at(0.51, 1.0).crushed);
        // with shear: √(c² + 3F₂²) ≥ s F_c
        let f2 = 0.5 / 3f64.sqrt();
        let c = (1.0 - 0.25_f64).sqrt();
        assert!(p.crushes(c * (1.0 + 1e-12), f2, 0.5));
        assert!(!p.crushes(c * (1.0 - 1e-12), f2, 0.5));
    }

    #[test]
    fn without_a_compressive_strength_compression_never_breaks() {
        let strong = crushable();
        let p = BondLawSpec {
            compressive_rupture: None,
            ..strong
        };
        for (delta, l, rate, s) in [
            (1e3, 0.0, -5.0, 1.0),
            (1e12, 1e6, 3.0, 0.3),
            (0.01, 0.002, 0.5, 1.0),
            (1e300, 1e300, -1e300, 1.0),
        ] {
            let j = kin(delta, l, rate, s);
            let f = LinearJoint::force(&p, 0.05, &j);
            assert!(!f.breaks && !f.crushed, "{f:?}");
            // the forces of eq. 5, bit for bit
            let (k_n, k_t) = (s * 100.0, s * 40.0);
            let f2 = j.tangential * k_t;
            assert_eq!(f.normal, k_n * delta - 0.05 * rate);
            assert_eq!(f.tangential, f2);
            assert_eq!(f.tangential_magnitude, f2.norm());
            assert_eq!(
                f.elastic_energy,
                0.5 * k_n * delta * delta + 0.5 * k_t * j.tangential.norm_squared()
            );
            assert_eq!(f.damped, 0.05 * rate * rate * j.dt);
        }
        // a joint given F_c and not crushed has the same force
        let j = kin(0.001, 0.002, -0.3, 0.7);
        let f = LinearJoint::force(&strong, 0.05, &j);
        assert!(!f.breaks);
        assert_eq!(f, LinearJoint::force(&p, 0.05, &j));
    }

    #[test]
    fn the_compressive_strength_is_an_optional_key() {
        let v = |y: Option<f64>, u: Option<f64>, c: Option<f64>| {
            vec![Some(100.0), Some(40.0), None, y, None, None, u, c]
        };
        let law = |vals: Vec<Option<f64>>| LinearJoint::params(&vals);
        let p = law(v(Some(1.0), None, Some(2.0))).unwrap();
        assert_eq!(p.compressive_rupture, Some(2.0));
        assert_eq!(p.rupture, RuptureSpec::Equivalent { yield_force: 1.0 });
        assert_eq!(LinearJoint::params(&LinearJoint::values(&p)).unwrap(), p);
        assert_eq!(
            law(v(Some(1.0), None, None)).unwrap().compressive_rupture,
            None
        );
        let sep = vec![
            Some(100.0),
            Some(40.0),
            None,
            None,
            Some(1.0),
            Some(0.5),
            None,
            Some(3.0),
        ];
        assert_eq!(law(sep).unwrap().compressive_rupture, Some(3.0));
        // an unbreakable joint takes none, and says so at the key
        let e = law(v(None, Some(1.0), Some(2.0))).unwrap_err();
        assert!(
            matches!(&e, RuleError::Key { key: "compressive_rupture", message }
                if message.contains("compressive_rupture") && message.contains("unbreakable")),
            "{e}"
        );
        // two rupture laws: the rule of one, whatever F_c
        let two = vec![
            Some(100.0),
            Some(40.0),
            None,
            Some(1.0),
            None,
            None,
            Some(1.0),
            Some(2.0),
        ];
        assert!(matches!(
            law(two),
            Err(RuleError::Key {
                key: "unbreakable",
                ..
            })
        ));
        // unbreakable = false is still no rupture law
        assert!(matches!(
            law(v(None, Some(0.0), Some(2.0))),
            Err(RuleError::Table { .. })
        ));
        // a setup built in code: the limit and the rule
        let prefix = "solid[0].bond";
        let bad = BondSpec::Linear(BondLawSpec {
            compressive_rupture: Some(0.0),
            ..crushable()
        });
        let e = bad.validate(prefix).unwrap_err();
        assert_eq!(e.key(), "solid[0].bond.compressive_rupture");
        assert!(e.to_string().contains("must be > 0"), "{e}");
        let unbreakable = BondSpec::Linear(BondLawSpec {
            rupture: RuptureSpec::Unbreakable,
            ..crushable()
        });
        let e = unbreakable.validate(prefix).unwrap_err();
        assert_eq!(e.key(), "solid[0].bond.compressive_rupture");
        assert!(e.to_string().contains("unbreakable"), "{e}");
        assert!(BondSpec::Linear(crushable()).validate(prefix).is_ok());
    }
}
