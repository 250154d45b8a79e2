//! Bond laws: the force of a solid joint between two grip points, and when it
//! breaks.
//!
//! A law is a type implementing [`BondLaw`]: its parameters with their
//! validation, the one constant it keeps per joint (set at set-up from the
//! joint's equivalent mass), its normal and tangential forces from the joint's
//! elongation (given by `bond::BondSet::compute`, which owns the grip
//! geometry), its damping and stored energy for the ledger, its rupture
//! criterion, and its springs for the critical step. The thermal softening
//! factor s multiplies the law's stiffnesses and rupture forces.
//!
//! Laws are registered by keyword in the one table at the end of this file. A
//! scene has one bond law for all its solids and pair laws; the joint loop is
//! generic over it ([`BondLaws::visit`] dispatches once per loop).

#[macro_use]
mod registry;
pub mod linear;

use crate::Vec3;
use crate::error::SetupError;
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
}

/// A solid-joint law.
pub trait BondLaw: 'static {
    type Params: Copy + std::fmt::Debug + PartialEq + Send + Sync;

    /// Checks the parameters; keys `{prefix}.{key}` (e.g. `solid[0].bond.stiffness`).
    fn validate(p: &Self::Params, prefix: &str) -> Result<(), SetupError>;

    /// The one constant kept per joint, from its equivalent mass M_ij.
    fn joint_constant(p: &Self::Params, m_eq: f64) -> f64;

    fn force(p: &Self::Params, constant: f64, j: &JointKinematics) -> JointForce;

    /// When a joint of this law breaks (its criterion is applied by [`Self::force`]).
    fn rupture(p: &Self::Params) -> RuptureSpec;

    /// The normal and the tangential spring, for the critical step.
    fn springs(p: &Self::Params) -> [Spring; 2];
}

/// Code generic over the scene's bond law, run by [`BondLaws::visit`].
pub trait BondVisitor {
    type Output;
    fn visit<B: BondLaw>(self, laws: &[B::Params]) -> Self::Output;
}

bond_laws! {
    /// Paper eq. 5–6: linear normal and tangential springs between grip points,
    /// normal damping, brittle rupture in traction ([`linear::LinearJoint`]).
    "linear" => Linear(linear::LinearJoint),
}

impl BondLaws {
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
