//! Bond laws: the force of a solid joint between two grip points, and when it
//! breaks.
//!
//! A law is a type implementing [`BondLaw`]: its parameters (scene keys,
//! limits, defaults: [`Param`]) with the rule across them that its own
//! parameter type needs (the linear law's "exactly one rupture law"), the one constant it keeps per joint (set at set-up from the
//! joint's equivalent mass), its normal and tangential forces from the joint's
//! elongation (given by `bond::BondSet::compute`, which owns the grip
//! geometry), its damping and stored energy for the ledger, its rupture
//! criterion, and its springs for the critical step. The thermal softening
//! factor s multiplies the law's stiffnesses and rupture forces.
//!
//! Laws are registered by keyword in the one table at the end of this file; a
//! scene picks one with `joint_model = "keyword"` in its `[[solid]]` (default
//! [`DEFAULT_BOND_LAW`]) and reads the law's keys by its [`BondLaw::PARAMS`]. A
//! scene has one bond law for all its solids and pair laws; the joint loop is
//! generic over it ([`BondLaws::visit`] dispatches once per loop).

#[macro_use]
mod registry;
pub mod linear;

use crate::Vec3;
use crate::error::SetupError;
use crate::models::param::{self, Limit, Param, RuleError};
use crate::models::spring::Spring;
pub use linear::RuptureSpec;

/// A joint's deformation and motion over the step, along the current line of
/// centres n: δ = L₀ − L (> 0 in compression) with L the surface gap on the
/// line of centres, the tangential grip offset l, and the opening rate
/// L̇ = (v_j − v_i)·n.
#[derive(Debug, Clone, Copy)]
pub struct JointKinematics {
    pub overlap: f64,
    pub tangential: Vec3,
    pub opening_rate: f64,
    /// s ∈ [0, 1] of the thermal softening (1 without it).
    pub softening: f64,
    pub dt: f64,
}

/// What a joint does over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointForce {
    /// Signed normal force F₁ (negative in traction): −F₁ n acts on i.
    pub normal: f64,
    /// Tangential force F₂ on i.
    pub tangential: Vec3,
    /// |F₂|
    pub tangential_magnitude: f64,
    pub elastic_energy: f64,
    /// Damping over the step.
    pub damped: f64,
    /// Whether the joint breaks this step (its force is then not applied).
    pub breaks: bool,
    /// Whether it breaks in compression (δ > 0; then `breaks` too).
    pub crushed: bool,
}

/// A solid-joint law.
pub trait BondLaw: 'static {
    /// Parameters of a joint law, in the order of [`Self::PARAMS`].
    type Params: Copy + std::fmt::Debug + PartialEq + Send + Sync;

    /// The scene keys of a `[[solid]]` or `[[solid.law]]` of this law (besides
    /// `name`, `tolerance`, `materials`, `joint_model`).
    const PARAMS: &'static [Param];

    /// From values read by [`Self::PARAMS`] (`None`: not given), each within
    /// its limit and every required one given (see [`param::complete`]);
    /// refuses values that break a rule across the keys.
    fn params(values: &[Option<f64>]) -> Result<Self::Params, RuleError>;

    /// The values of `p`, in the order of [`Self::PARAMS`].
    fn values(p: &Self::Params) -> Vec<Option<f64>>;

    /// Checks the parameters against their limits; keys `{prefix}.{key}`
    /// (e.g. `solid[0].bond.stiffness`).
    fn validate(p: &Self::Params, prefix: &str) -> Result<(), SetupError> {
        param::validate(prefix, Self::PARAMS, &Self::values(p))
    }

    /// The one constant kept per joint, from its equivalent mass M_ij.
    fn joint_constant(p: &Self::Params, m_eq: f64) -> f64;

    fn force(p: &Self::Params, constant: f64, j: &JointKinematics) -> JointForce;

    /// When a joint of this law breaks (its criterion is applied by [`Self::force`]).
    fn rupture(p: &Self::Params) -> RuptureSpec;

    /// How near a joint of normal force F₁ (> 0 in compression) and
    /// tangential force |F₂| is to its rupture criterion: the factor by which
    /// both forces would have to grow for it to break (1 on the criterion; 0
    /// when it cannot break under this sign of load). The virtual tests
    /// scale their loading rate with it.
    fn rupture_load(p: &Self::Params, normal: f64, tangential: f64) -> f64;

    /// The normal and the tangential spring, for the critical step.
    fn springs(p: &Self::Params) -> [Spring; 2];
}

/// Code generic over the scene's bond law, run by [`BondLaws::visit`].
pub trait BondVisitor {
    type Output;
    fn visit<B: BondLaw>(self, laws: &[B::Params]) -> Self::Output;
}

/// A bond law's keyword and scene keys, as the registry lists them.
#[derive(Debug, Clone, Copy)]
pub struct BondLawEntry {
    pub keyword: &'static str,
    pub params: &'static [Param],
}

impl BondLawEntry {
    /// The entry of `keyword`.
    pub fn find(keyword: &str) -> Option<&'static BondLawEntry> {
        BOND_LAWS.iter().find(|m| m.keyword == keyword)
    }

    /// The known keywords, quoted, for a message: `"linear"`.
    pub fn known() -> String {
        BOND_LAWS
            .iter()
            .map(|m| format!("\"{}\"", m.keyword))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The keyword of a scene that does not name its bond law.
pub const DEFAULT_BOND_LAW: &str = "linear";

/// Every scene key of a joint law, over all laws, in registry order, once
/// each (a loader's unknown-key check).
pub fn law_keys() -> Vec<&'static str> {
    let mut keys: Vec<&'static str> = Vec::new();
    for p in BOND_LAWS.iter().flat_map(|m| m.params) {
        if !keys.contains(&p.key) {
            keys.push(p.key);
        }
    }
    keys
}

/// The keys of [`law_keys`] that are flags ([`Limit::Flag`]): a loader reads
/// them as booleans. A key is a flag in every law that has it, or in none.
pub fn flag_keys() -> Vec<&'static str> {
    let flag = |key: &str| {
        BOND_LAWS
            .iter()
            .flat_map(|m| m.params)
            .any(|p| p.key == key && p.limit == Limit::Flag)
    };
    law_keys().into_iter().filter(|k| flag(k)).collect()
}

bond_laws! {
    /// Paper eq. 5–6: linear normal and tangential springs between grip points,
    /// normal damping, brittle rupture in traction and, with a compressive
    /// strength, in compression ([`linear::LinearJoint`]).
    "linear" => Linear(linear::LinearJoint),
}

impl BondLaws {
    /// [`BondLaw::rupture_load`] of a joint of law `law`.
    pub fn rupture_load(&self, law: usize, normal: f64, tangential: f64) -> f64 {
        struct Load(usize, f64, f64);
        impl BondVisitor for Load {
            type Output = f64;
            fn visit<B: BondLaw>(self, laws: &[B::Params]) -> f64 {
                B::rupture_load(&laws[self.0], self.1, self.2)
            }
        }
        self.visit(Load(law, normal, tangential))
    }

    /// The springs of every law, in law order.
    pub fn springs(&self) -> Vec<[Spring; 2]> {
        struct Springs;
        impl BondVisitor for Springs {
            type Output = Vec<[Spring; 2]>;
            fn visit<B: BondLaw>(self, laws: &[B::Params]) -> Self::Output {
                laws.iter().map(B::springs).collect()
            }
        }
        self.visit(Springs)
    }

    /// The constant of a joint of law `law` with equivalent mass `m_eq`.
    pub fn joint_constant(&self, law: usize, m_eq: f64) -> f64 {
        struct Constant(usize, f64);
        impl BondVisitor for Constant {
            type Output = f64;
            fn visit<B: BondLaw>(self, laws: &[B::Params]) -> f64 {
                B::joint_constant(&laws[self.0], self.1)
            }
        }
        self.visit(Constant(law, m_eq))
    }
}

impl From<linear::BondLawSpec> for BondSpec {
    fn from(p: linear::BondLawSpec) -> Self {
        BondSpec::Linear(p)
    }
}
