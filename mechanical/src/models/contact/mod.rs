//! Contact models: the force between two touching particles.
//!
//! A model is a type implementing [`ContactModel`]: its parameters per material
//! (scene keys, limits, defaults: [`Param`]), its mixing rule for two materials
//! and an `[[interaction]]` override, the one constant it keeps per neighbour
//! pair (set at each neighbour build from the pair's masses), its normal force
//! with damping and adhesion, its tangential stiffness and friction limit (the
//! Cundall–Strack history of [`coulomb_spring`] by default), its energies for
//! the ledger, the springs it adds to the critical step and the contact radius
//! handed to conduction.
//!
//! The models are registered by keyword in the one table at the end of this
//! file. A scene has one contact model for all its materials. The force loop
//! (`forces::contact_forces`) is generic over the model and over the
//! friction switch ([`Friction`]): [`ContactTable::visit`] dispatches once per
//! loop, never per pair, and [`Frictionless`] costs nothing.

#[macro_use]
mod registry;
pub mod hertz_mindlin;
pub mod linear;
pub mod table;

use crate::Vec3;
use crate::domain::Dimension;
use crate::error::SetupError;
use crate::models::param::{self, Param};
use crate::models::spring::{SceneScales, Spring};
pub use table::PairTable;

/// Geometry and relative motion of a touching pair, seen from particle i.
#[derive(Debug, Clone, Copy)]
pub struct ContactKinematics {
    /// Unit normal from i to j.
    pub normal: Vec3,
    /// δ = R_i + R_j − |x_j − x_i| ≥ 0.
    pub overlap: f64,
    /// δ̇ = −(v_j − v_i)·n, positive while the particles approach.
    pub approach_rate: f64,
    /// Tangential velocity of j relative to i at the contact point (rotation
    /// included); zero when friction is off.
    pub tangential_velocity: Vec3,
    pub radius_i: f64,
    pub radius_j: f64,
    pub dt: f64,
}

/// Normal force magnitude, positive when it pushes i away from j.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NormalForce {
    pub magnitude: f64,
    /// Energy dissipated over the step.
    pub dissipated: f64,
    /// Potential energy stored in the contact.
    pub elastic_energy: f64,
    /// Stiffness of the tangential spring at this overlap (force / length).
    pub tangential_stiffness: f64,
}

/// Tangential force on i, and what the step dissipated.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TangentialForce {
    pub force: Vec3,
    pub dissipated: f64,
    pub elastic_energy: f64,
}

/// A contact law. Every function is called with the pair parameters of the
/// two materials ([`ContactModel::Pair`], from the [`PairTable`]) and, in the
/// force loop, with the pair's constant ([`ContactModel::pair_constant`]).
pub trait ContactModel: 'static {
    /// Parameters of a material, in the order of [`Self::MATERIAL_PARAMS`].
    type Material: Copy + std::fmt::Debug + PartialEq + Send + Sync;
    /// Parameters of an `[[interaction]]`, in the order of [`Self::INTERACTION_PARAMS`].
    type Interaction: Copy + std::fmt::Debug + PartialEq + Send + Sync;
    /// Parameters of a pair of materials, after mixing and override.
    type Pair: Copy + std::fmt::Debug + PartialEq + Send + Sync;

    /// The scene keys of a material (besides `name`, `density`, `contact_model`).
    const MATERIAL_PARAMS: &'static [Param];
    /// The scene keys of an interaction (besides `materials`).
    const INTERACTION_PARAMS: &'static [Param];

    /// From values read by [`Self::MATERIAL_PARAMS`] (`None`: not given; the
    /// required ones are given, see [`param::complete`]).
    fn material(values: &[Option<f64>]) -> Self::Material;
    /// The values of `m`, in the order of [`Self::MATERIAL_PARAMS`].
    fn material_values(m: &Self::Material) -> Vec<Option<f64>>;
    fn interaction(values: &[Option<f64>]) -> Self::Interaction;
    fn interaction_values(i: &Self::Interaction) -> Vec<Option<f64>>;

    /// Why the model cannot run in `dimension`, if it cannot.
    fn refuses(_dimension: Dimension) -> Option<&'static str> {
        None
    }

    /// The mixing rule: the pair of materials `a` and `b` (symmetric).
    fn mix(a: &Self::Material, b: &Self::Material) -> Self::Pair;
    /// The pair `mixed` with an interaction's values in place of the rule's.
    fn overridden(mixed: Self::Pair, interaction: &Self::Interaction) -> Self::Pair;

    /// Coulomb coefficient μ of the pair; 0: no friction.
    fn friction(p: &Self::Pair) -> f64;

    /// The one constant kept per neighbour pair, from its equivalent mass
    /// M_ij (the free particle's mass against a rigid one).
    fn pair_constant(p: &Self::Pair, m_eq: f64) -> f64;

    /// Normal force, its dissipation over the step and stored energy, and the
    /// tangential stiffness at this overlap.
    fn normal_force(p: &Self::Pair, constant: f64, c: &ContactKinematics) -> NormalForce;

    /// Tangential force; `history` is the tangential spring elongation of j
    /// relative to i. Called only when friction is on.
    #[inline(always)]
    fn tangential_force(
        p: &Self::Pair,
        c: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Vec3,
    ) -> TangentialForce {
        coulomb_spring(
            c,
            normal.tangential_stiffness,
            Self::friction(p),
            normal.magnitude,
            history,
        )
    }

    /// The springs of the pair for the critical step: the normal one, then the
    /// tangential one if the pair has friction.
    fn springs(p: &Self::Pair, scales: &SceneScales) -> Result<Vec<Spring>, SetupError>;

    /// Contact radius handed to conduction: the Hertzian a = √(R* δ),
    /// R* = R_i R_j/(R_i + R_j), for δ > 0.
    #[inline]
    fn contact_radius(radius_i: f64, radius_j: f64, overlap: f64) -> f64 {
        (radius_i * radius_j / (radius_i + radius_j) * overlap).sqrt()
    }
}

/// Friction on or off, a compile-time choice of the force loop.
pub trait Friction: Sync {
    /// Whether the loop computes the tangential velocity and force and keeps
    /// a per-contact history.
    const ACTIVE: bool;
}

/// No tangential force, no history.
#[derive(Debug, Clone, Copy, Default)]
pub struct Frictionless;

impl Friction for Frictionless {
    const ACTIVE: bool = false;
}

/// Friction on: the model's tangential force ([`ContactModel::tangential_force`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct WithFriction;

impl Friction for WithFriction {
    const ACTIVE: bool = true;
}

/// Cundall–Strack (1979): the spring elongation ξ is projected onto the current
/// tangent plane (as LAMMPS's `gran/hooke/history` and LIGGGHTS's
/// `tangential_history` do), grows by v_t Δt, and F_t = k_t ξ is capped at
/// μ max(F_n, 0); on slip ξ is reset to F_t / k_t and the work
/// μ F_n × (slip length) is dissipated.
#[inline(always)]
pub fn coulomb_spring(
    c: &ContactKinematics,
    kt: f64,
    friction: f64,
    normal_force: f64,
    history: &mut Vec3,
) -> TangentialForce {
    let n = c.normal;
    let xi = *history - n * n.dot(history) + c.tangential_velocity * c.dt;
    let trial = xi * kt;
    let limit = friction * normal_force.max(0.0);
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

/// A contact model's keyword and scene keys, as the registry lists them.
#[derive(Debug, Clone, Copy)]
pub struct ContactModelEntry {
    pub keyword: &'static str,
    pub material: &'static [Param],
    pub interaction: &'static [Param],
}

impl ContactModelEntry {
    /// The entry of `keyword`.
    pub fn find(keyword: &str) -> Option<&'static ContactModelEntry> {
        CONTACT_MODELS.iter().find(|m| m.keyword == keyword)
    }

    /// The known keywords, quoted, for a message: `"linear", "hertz_mindlin"`.
    pub fn known() -> String {
        CONTACT_MODELS
            .iter()
            .map(|m| format!("\"{}\"", m.keyword))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Every scene key of a material's contact parameters, over all models, in
/// registry order, once each (a loader's unknown-key check).
pub fn material_keys() -> Vec<&'static str> {
    union(CONTACT_MODELS.iter().flat_map(|m| m.material))
}

/// Every scene key of an interaction's contact parameters, over all models.
pub fn interaction_keys() -> Vec<&'static str> {
    union(CONTACT_MODELS.iter().flat_map(|m| m.interaction))
}

fn union<'a>(params: impl Iterator<Item = &'a Param>) -> Vec<&'static str> {
    let mut keys: Vec<&'static str> = Vec::new();
    for p in params {
        if !keys.contains(&p.key) {
            keys.push(p.key);
        }
    }
    keys
}

/// The keyword of a scene that does not name its contact model.
pub const DEFAULT_CONTACT_MODEL: &str = "linear";

/// Code generic over the scene's contact model, run by [`ContactTable::visit`].
pub trait ContactVisitor {
    type Output;
    fn visit<M: ContactModel>(self, table: &PairTable<M::Pair>) -> Self::Output;
}

contact_models! {
    /// Paper eq. 1–4: linear spring–dashpot with constant adhesion and
    /// Cundall–Strack friction ([`linear::Linear`]).
    "linear" => Linear(linear::Linear),
    /// Hertz normal force with Tsuji damping, Mindlin tangential stiffness,
    /// Coulomb limit; 3D only ([`hertz_mindlin::HertzMindlin`]).
    "hertz_mindlin" => HertzMindlin(hertz_mindlin::HertzMindlin),
}

fn mixed_models(k: usize, name: &str, model: &str, first: (&str, &ContactSpec)) -> SetupError {
    SetupError::invalid(
        format!("material[{k}].contact_model"),
        format!(
            "material \"{name}\" has contact_model \"{model}\" and material \"{}\" has \"{}\": \
             a scene has one contact model for all its materials",
            first.0,
            first.1.keyword()
        ),
    )
}

impl ContactTable {
    /// Number of materials.
    pub fn materials(&self) -> usize {
        struct Count;
        impl ContactVisitor for Count {
            type Output = usize;
            fn visit<M: ContactModel>(self, t: &PairTable<M::Pair>) -> usize {
                t.materials()
            }
        }
        self.visit(Count)
    }

    /// Whether some pair of materials has friction (μ > 0).
    pub fn any_friction(&self) -> bool {
        struct AnyFriction;
        impl ContactVisitor for AnyFriction {
            type Output = bool;
            fn visit<M: ContactModel>(self, t: &PairTable<M::Pair>) -> bool {
                t.iter().any(|p| M::friction(p) > 0.0)
            }
        }
        self.visit(AnyFriction)
    }

    /// The springs of every pair of materials for the critical step, in table order.
    pub fn springs(&self, scales: &SceneScales) -> Result<Vec<Vec<Spring>>, SetupError> {
        struct Springs<'a>(&'a SceneScales);
        impl ContactVisitor for Springs<'_> {
            type Output = Result<Vec<Vec<Spring>>, SetupError>;
            fn visit<M: ContactModel>(self, t: &PairTable<M::Pair>) -> Self::Output {
                t.iter().map(|p| M::springs(p, self.0)).collect()
            }
        }
        self.visit(Springs(scales))
    }
}

impl From<linear::ContactParams> for ContactSpec {
    fn from(p: linear::ContactParams) -> Self {
        ContactSpec::Linear(p)
    }
}

impl From<linear::ContactParams> for InteractionContact {
    fn from(p: linear::ContactParams) -> Self {
        InteractionContact::Linear(p)
    }
}

impl From<hertz_mindlin::HertzMindlinParams> for ContactSpec {
    fn from(p: hertz_mindlin::HertzMindlinParams) -> Self {
        ContactSpec::HertzMindlin(p)
    }
}
