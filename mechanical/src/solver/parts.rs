//! The solver's own bookkeeping: touching pairs as reported, the sorted order
//! of the conduction pairs, and what a scene with thermal coupling keeps.

use crate::setup::ThermalCoupling;
use crate::softening::Normalised;

/// One touching pair, as [`super::MechanicalSolver::contacts`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    pub i: usize,
    pub j: usize,
    pub overlap: f64,
}

/// Bytes of one [`PairKey`] (for `crate::footprint`).
pub(crate) const PAIR_KEY_BYTES: usize = std::mem::size_of::<PairKey>();

/// One pair of the conduction list: particle indices, image shift, kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct PairKey {
    /// (id_i, id_j) with id_i < id_j, then 0 for a joint and 1 for a contact,
    /// so that a joint sorts before the contact of the same pair.
    pub(super) ids: (u32, u32),
    pub(super) kind: u8,
    pub(super) i: u32,
    pub(super) j: u32,
    pub(super) shift: u8,
    /// A joint's law (0 for a contact).
    pub(super) law: u16,
}

/// Sorted order of the conduction pairs, valid until the neighbour list is
/// rebuilt or a joint breaks.
#[derive(Debug, Default)]
pub(super) struct PairOrder {
    /// (neighbour builds, broken joints) when `keys` was sorted.
    pub(super) built: Option<(u64, u64)>,
    pub(super) keys: Vec<PairKey>,
    /// Rigid links: pairs of one solid within its joint tolerance whose two
    /// particles move with the same rigid group, so that no joint is made
    /// (it would carry no force). They conduct as joints would: a rigid tool
    /// conducts the heat of its edge into its body.
    pub(super) rigid_links: Vec<RigidLink>,
    /// `index[id]`, refilled at each sort.
    pub(super) index: Vec<u32>,
}

/// A [`PairOrder::rigid_links`] entry: the ids (smaller first) and the law
/// the joint would have had.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct RigidLink {
    pub(super) ids: (u32, u32),
    pub(super) law: u16,
}

/// What a scene with thermal coupling keeps (per-particle arrays by id).
#[derive(Debug)]
pub(super) struct ThermalState {
    pub(super) spec: ThermalCoupling,
    /// `spec.softening`, each law normalised at T_ref once.
    pub(super) softening: Vec<Option<Normalised>>,
    /// R⁰ by id: radii at T_ref.
    pub(super) base_radius: Vec<f64>,
    /// Radii at the last neighbour build, by id.
    pub(super) built_radius: Vec<f64>,
    /// max over particles of (R − R at the last build)⁺.
    pub(super) growth: f64,
    /// Temperatures last set, by id (T_ref at set-up).
    pub(super) temperature: Vec<f64>,
    /// Energy released by softening, by particle index, added to `dissipated`
    /// at the next step.
    pub(super) pending: Vec<f64>,
    pub(super) pending_any: bool,
}
