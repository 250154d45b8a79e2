//! What a model hands to the critical step: its springs as linear
//! spring–dashpots (stiffness, damping ratio), and what the set-up knows
//! about the scene to linearise a law whose stiffness grows with the overlap.

/// Normal or tangential: a tangential spring's frequency is raised by rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringKind {
    Normal,
    Tangential,
}

/// A spring–dashpot of a contact or joint law, for Δt_c = (2/ω)(√(1+α²) − α).
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    pub kind: SpringKind,
    /// K (force / length): the largest tangent stiffness the law reaches.
    pub stiffness: f64,
    /// α, the damping ratio of the dashpot beside it.
    pub damping: f64,
    /// How the stiffness was obtained, for the reason of the critical step
    /// (e.g. the impact speed of a Hertz contact); `None` for a constant spring.
    pub note: Option<String>,
}

impl Spring {
    pub fn new(kind: SpringKind, stiffness: f64, damping: f64) -> Spring {
        Spring {
            kind,
            stiffness,
            damping,
            note: None,
        }
    }
}

/// The largest relative speed of two particles the set-up foresees, and where
/// it comes from (for the reason string of the critical step).
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactSpeed {
    pub value: f64,
    pub source: String,
}

/// What the set-up knows about the scene when it asks a model for its springs.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneScales {
    /// M = m_min / 2: the lightest pair of free particles.
    pub pair_mass: f64,
    /// R_max / 2 over the free particles: the largest R* = R_i R_j/(R_i + R_j)
    /// of two free particles.
    pub pair_radius: f64,
    pub speed: ImpactSpeed,
}
