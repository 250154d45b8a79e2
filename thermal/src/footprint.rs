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

/// Bytes per node of a multigrid hierarchy, 2D and 3D: the fine level's Â
/// (f32) and D^{-½}, the levels' work vectors and strong flags, the
/// transfers (P, R, A P) and the coarse matrices. `MultigridStats::bytes`
/// measured 249 and 395 MB at 2D and 3D 10⁶ nodes of six neighbours, 10⁴ ×
/// the explicit limit (the deepest hierarchies; thinner at small steps), and
/// Â adds 32 B per node; rounded up (`thermal/tests/multigrid.rs` holds a
/// built hierarchy below it).
pub const MULTIGRID_NODE_BYTES: [f64; 2] = [300.0, 450.0];

/// The hierarchy's bytes per node in `dimension` D.
pub fn multigrid_node_bytes(dimension: usize) -> f64 {
    MULTIGRID_NODE_BYTES[usize::from(dimension == 3)]
}

/// The size from which the automatic rule considers multigrid.
pub fn automatic_multigrid_min_nodes() -> usize {
    AutoRule::default().multigrid_min_unknowns
}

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
