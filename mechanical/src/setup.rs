//! Plain description of a mechanical scene, as the scene loader hands it to
//! [`crate::MechanicalSolver::new`]. Indices refer into the vectors of the setup.
//! The parameters of the contact and bond models are the registries' enums
//! ([`ContactSpec`], [`BondSpec`]); each model's own parameter type converts
//! into them with `From` (e.g. `ContactParams::into()` for the linear law).

use crate::Vec3;
pub use crate::domain::Dimension;
pub use crate::models::bond::BondSpec;
pub use crate::models::bond::linear::{BondLawSpec, RuptureSpec};
pub use crate::models::contact::hertz_mindlin::{HertzMindlinOverride, HertzMindlinParams};
pub use crate::models::contact::linear::ContactParams;
pub use crate::models::contact::{ContactSpec, InteractionContact};
use crate::softening::SofteningLaw;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MaterialSpec {
    pub name: String,
    /// Mass density: per volume in 3D, per area (unit thickness) in 2D.
    pub density: f64,
    /// The material's contact model and its parameters (one model per scene).
    pub contact: ContactSpec,
}

/// Contact parameters for one pair of materials, overriding the mixing rule.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InteractionSpec {
    pub materials: (usize, usize),
    pub contact: InteractionContact,
}

/// How a group of particles moves.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// Each particle integrated on its own.
    Free,
    /// Held in place.
    Fixed,
    /// Rigid body translating at an imposed velocity.
    Velocity(Vec3),
    /// Rigid body under an imposed force along `axis` (0 = x, 1 = y, 2 = z),
    /// free along it, with the other velocity components imposed.
    Force {
        axis: usize,
        force: f64,
        velocity: Vec3,
    },
    /// Rigid body whose velocity along `axis` a servo sets so that the
    /// contact and joint force on it comes to −`force` (a wall pressing with
    /// `force`): v = clamp(gain (F + force), ±max_speed); the other
    /// velocity components imposed.
    Servo {
        axis: usize,
        force: f64,
        gain: f64,
        max_speed: f64,
        velocity: Vec3,
    },
}

/// How a rigid group turns about its centre (`solver/turning.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Rotation {
    /// It translates only.
    #[default]
    None,
    /// At an imposed angular velocity ω f(t) (f the group's ramp).
    Imposed(Vec3),
    /// Freely under the torque about its centre of the contacts, joints and
    /// gravity on it, from an initial angular velocity.
    Free(Vec3),
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupSpec {
    pub name: String,
    pub motion: Motion,
    /// f(t) multiplying an imposed velocity or force (none: 1).
    #[serde(default)]
    pub ramp: crate::ramp::Ramp,
    #[serde(default)]
    pub rotation: Rotation,
    /// The point it turns about (moving with it); None: its centre of mass
    /// at set-up.
    #[serde(default)]
    pub centre: Option<Vec3>,
}

/// A solid: the particles tagged with it are bonded to each neighbour of the
/// same solid whose surface gap is below `tolerance` × the smaller radius at set-up.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolidSpec {
    pub name: String,
    pub bond: BondSpec,
    pub tolerance: f64,
    /// Laws of joints between given pairs of materials, instead of `bond`
    /// (numbered as `joint_laws::LawTable` says).
    #[serde(default)]
    pub pair_laws: Vec<PairLawSpec>,
    /// false (the rule, DESIGN.md §2): a pair held by an intact joint feels
    /// the joint alone, the contact law from the step after it breaks. true:
    /// touching joined pairs feel the contact law too, in parallel with the
    /// joint (grit's behaviour before issue 13; stiffer in compression).
    #[serde(default)]
    pub contact_while_bonded: bool,
}

/// The joint law of one pair of materials within a solid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairLawSpec {
    /// A name for the output (broken joints per law).
    pub name: String,
    /// The two materials (indices into `MechanicalSetup::materials`, either order).
    pub materials: (usize, usize),
    pub bond: BondSpec,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParticleSpec {
    pub position: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    pub radius: f64,
    pub material: usize,
    pub group: usize,
    pub solid: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TimeStep {
    /// Fraction of the critical step Δt_c (see `critical::critical_time_step`).
    Fraction(f64),
    /// Absolute step; refused above Δt_c.
    Absolute(f64),
}

/// Everything the mechanical solver needs to start.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MechanicalSetup {
    pub dimension: Dimension,
    /// Periodic axes (x, y, z); a 2D scene may not be periodic along y.
    pub periodic: [bool; 3],
    /// Box bounds; used on periodic axes only.
    pub box_lower: Vec3,
    pub box_upper: Vec3,
    pub gravity: Vec3,
    pub materials: Vec<MaterialSpec>,
    pub interactions: Vec<InteractionSpec>,
    /// Group 0 is conventionally the free particles.
    pub groups: Vec<GroupSpec>,
    pub solids: Vec<SolidSpec>,
    pub particles: Vec<ParticleSpec>,
    pub time_step: TimeStep,
    /// Verlet skin (length): neighbours are kept within R_i + R_j + skin and the
    /// list is rebuilt once a particle has moved more than skin / 2.
    pub skin: f64,
    /// What temperatures do to the mechanics (docs/coupling.md); None: nothing.
    pub thermal: Option<ThermalCoupling>,
    /// The largest relative speed of two particles the scene expects (length /
    /// time), for a contact model whose stiffness grows with the overlap
    /// (Hertz); None: the set-up foresees it (see `docs/mechanics.md`).
    #[serde(default)]
    pub impact_speed: Option<f64>,
    /// Background viscous damping rate c (1/time), mass-proportional: each
    /// step ends with the free particles' v and ω × e^{−c Δt}, the energy
    /// taken booked as `Dissipation::background`. 0: none.
    #[serde(default)]
    pub background_damping: f64,
    /// External forces on groups of free particles.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// What each stage of the run changes (`[[stage]]`; empty: one stage,
    /// the scene as it is). [`crate::MechanicalSolver::enter_stage`] applies one.
    #[serde(default)]
    pub stages: Vec<crate::stage::StageSpec>,
    /// Geometric walls (`[[wall]]`).
    #[serde(default)]
    pub walls: Vec<crate::wall::WallSpec>,
}

/// An external force F f(t) on a group of free particles, shared equally by
/// its members (a point force: a group of one particle). Its work is booked
/// with the drivers'.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoadSpec {
    pub group: usize,
    pub force: Vec3,
    #[serde(default)]
    pub ramp: crate::ramp::Ramp,
}

/// What temperatures do to the mechanics (docs/coupling.md "Mechanical unit"),
/// applied by [`crate::MechanicalSolver::set_temperatures`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThermalCoupling {
    /// T_ref (K): radii and joints are as given at this temperature.
    pub reference_temperature: f64,
    /// β per material (1/K), R = R⁰(1 + β(T − T_ref)); 0 = no expansion.
    pub expansion: Vec<f64>,
    /// Per joint law (numbered as [`crate::joint_laws::LawTable`]: law s is
    /// solid s's own law, then the pair laws): its softening, or None.
    pub softening: Vec<Option<SofteningLaw>>,
    /// Per joint law: the factor f on the conduction radius r_b = min(R_i,
    /// R_j) it hands to the thermal unit (a joint of conductivity k_b between
    /// materials of harmonic-mean conductivity k̄: f = k_b/k̄ in 2D, √(k_b/k̄)
    /// in 3D, so that H = k_b A_b/L_b); empty: 1 for every law.
    #[serde(default)]
    pub conduction_radius_factor: Vec<f64>,
}

/// n unit spheres 3 apart along a slightly oblique line, frictionless,
/// damped, no gravity: a small scene for the crate's unit tests.
#[cfg(test)]
pub(crate) fn spaced_spheres(n: usize) -> MechanicalSetup {
    let contact = ContactParams {
        stiffness: 1.0e3,
        damping: 0.1,
        adhesion: 0.0,
        friction: 0.0,
        tangential_stiffness: 1.0,
    };
    let particle = |k: usize| ParticleSpec {
        position: Vec3::new(3.0 * k as f64, 0.5 * k as f64, -(k as f64)),
        velocity: Vec3::zeros(),
        angular_velocity: Vec3::zeros(),
        radius: 1.0,
        material: 0,
        group: 0,
        solid: None,
    };
    MechanicalSetup {
        dimension: Dimension::Three,
        periodic: [false; 3],
        box_lower: Vec3::zeros(),
        box_upper: Vec3::zeros(),
        gravity: Vec3::zeros(),
        materials: vec![MaterialSpec {
            name: "m".into(),
            density: 1.0,
            contact: contact.into(),
        }],
        interactions: vec![],
        groups: vec![GroupSpec {
            name: "free".into(),
            motion: Motion::Free,
            ramp: Default::default(),
            rotation: Default::default(),
            centre: None,
        }],
        solids: vec![],
        particles: (0..n).map(particle).collect(),
        time_step: TimeStep::Fraction(0.1),
        skin: 0.1,
        thermal: None,
        impact_speed: None,
        background_damping: 0.0,
        loads: Vec::new(),
        stages: Vec::new(),
        walls: Vec::new(),
    }
}
