//! The bytes the solver's arrays hold, from their lengths: the one account
//! behind [`MechanicalSolver::memory_bytes`](crate::MechanicalSolver::memory_bytes)
//! (the arrays as held) and behind the estimate a scene is checked against
//! before anything is made (`grit`'s `memory` module).

use std::mem::size_of;

use crate::Vec3;
use crate::bond::BondSlot;
use crate::neighbour::{PairEntry, PairSlot};

/// Lengths of the solver's arrays.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Lengths {
    pub particles: usize,
    /// Neighbour pairs (the Verlet list).
    pub pairs: usize,
    /// Whether each pair carries a tangential elongation (friction).
    pub pair_history: bool,
    /// Slots of the pairs that cross a chunk.
    pub slots: usize,
    /// Solid joints (0: no joint arrays at all).
    pub joints: usize,
    /// Pairs ordered for the conduction hand-over (coupled runs).
    pub pair_keys: usize,
    /// Geometric walls (each keeps a tangential history per particle).
    pub walls: usize,
    /// Whether the mechanics carries temperatures (a coupled run).
    pub thermal: bool,
}

/// Bytes per particle of the particle set (structure of arrays).
pub const PARTICLE_BYTES: usize = 7 * size_of::<Vec3>() + 6 * size_of::<f64>() + 5;

/// Bytes of one neighbour pair.
pub fn pair_bytes(history: bool) -> usize {
    size_of::<PairEntry>() + if history { size_of::<Vec3>() } else { 0 }
}

/// Bytes of one solid joint: its two particles, law, two grip points, the
/// rest lengths, its slot and its damage.
pub const JOINT_BYTES: usize =
    2 * 4 + 2 + 2 * size_of::<Vec3>() + 2 * 8 + 2 + size_of::<BondSlot>() + 8;

/// Bytes the arrays of these lengths hold.
pub fn array_bytes(l: &Lengths) -> usize {
    let n = l.particles;
    let joints = if l.joints == 0 {
        0
    } else {
        l.joints * JOINT_BYTES + n * 10
    };
    let thermal = if l.thermal {
        4 * n * size_of::<f64>() + l.joints * (2 * size_of::<Vec3>() + 3 * size_of::<f64>())
    } else {
        0
    };
    n * PARTICLE_BYTES
        + l.pairs * pair_bytes(l.pair_history)
        + l.slots * (size_of::<PairSlot>() + 2 * size_of::<u32>())
        + (n + 1) * size_of::<u32>()
        + joints
        + thermal
        + l.pair_keys * crate::solver::PAIR_KEY_BYTES
        + l.walls * n * size_of::<Vec3>()
}
