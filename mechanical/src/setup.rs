//! Plain description of a mechanical scene, as the scene loader hands it to
//! [`crate::MechanicalSolver::new`]. Indices refer into the vectors of the setup.

use crate::Vec3;

/// Spatial dimension: 3D spheres, or 2D discs in the x–z plane (y = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Dimension {
    Two,
    Three,
}

/// Parameters of the contact law (paper eq. 1–4) and of optional Coulomb friction.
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

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MaterialSpec {
    pub name: String,
    /// Mass density: per volume in 3D, per area (unit thickness) in 2D.
    pub density: f64,
    pub contact: ContactParams,
}

/// Contact parameters for one pair of materials, overriding the mixing rule.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InteractionSpec {
    pub materials: (usize, usize),
    pub contact: ContactParams,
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
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupSpec {
    pub name: String,
    pub motion: Motion,
}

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

/// Solid-joint law of one solid (paper eq. 5–6).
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

/// A solid: the particles tagged with it are bonded to each neighbour of the
/// same solid whose surface gap is below `tolerance` × the smaller radius at set-up.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolidSpec {
    pub name: String,
    pub bond: BondLawSpec,
    pub tolerance: f64,
    /// Laws of joints between given pairs of materials, instead of `bond`
    /// (see [`crate::joint_laws`]).
    #[serde(default)]
    pub pair_laws: Vec<crate::joint_laws::PairLawSpec>,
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
}

/// What temperatures do to the mechanics (docs/coupling.md "Mechanical unit"),
/// applied by [`crate::MechanicalSolver::set_temperatures`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThermalCoupling {
    /// T_ref (K): radii and joints are as given at this temperature.
    pub reference_temperature: f64,
    /// β per material (1/K), R = R⁰(1 + β(T − T_ref)); 0 = no expansion.
    pub expansion: Vec<f64>,
    /// Per solid: T_soft (K) where the joints' stiffness and rupture forces reach zero
    /// (linear from T_ref), or None.
    pub softening: Vec<Option<f64>>,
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
            contact,
        }],
        interactions: vec![],
        groups: vec![GroupSpec {
            name: "free".into(),
            motion: Motion::Free,
        }],
        solids: vec![],
        particles: (0..n).map(particle).collect(),
        time_step: TimeStep::Fraction(0.1),
        skin: 0.1,
        thermal: None,
    }
}
