//! The bytes the heat solver holds per node and per conductance, for the
//! memory estimate a scene is checked against before anything is made
//! (`grit`'s `memory` module). Calibrated against the peak resident memory
//! of coupled 3D and 2D lattices, rounded up (docs/memory.md; `grit`'s
//! `tests/memory.rs` holds the estimate within 1× and 2× of the peak).

use crate::linear::auto::AutoRule;

/// Bytes per node (particle): temperatures, capacities, sources, the
/// system's diagonal, CG's vectors and the hand-over blocks of the unit.
pub const NODE_BYTES: f64 = 320.0;

/// Bytes per conductance (a contact or a joint that conducts): the graph's
/// edge, its two entries in L and in the system matrix (value and index),
/// the pair blocks of the hand-over.
pub const EDGE_BYTES: f64 = 240.0;

/// Bytes per solid joint beyond its conductance.
pub const JOINT_BYTES: f64 = 0.0;

/// The Cholesky factor of `n` nodes in `dimension` D, bytes, by the
/// automatic rule's measured law ([`AutoRule::factor_bytes_2d`], `_3d`).
pub fn factor_bytes(dimension: usize, n: usize) -> f64 {
    let rule = AutoRule::default();
    if dimension == 2 {
        rule.factor_bytes_2d.at(n)
    } else {
        rule.factor_bytes_3d.at(n)
    }
}

/// The cap above which the automatic rule never factors.
pub fn automatic_factor_cap() -> f64 {
    AutoRule::default().max_factor_bytes
}
