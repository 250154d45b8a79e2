//! Strength of connection and aggregation (Vaněk, Mandel & Brezina,
//! Computing 56 (1996) 179, §3; the three passes as in PyAMG's
//! `standard_aggregation`).

use super::super::operator::{Operator, ROW_CHUNK};
use rayon::prelude::*;

/// The node belongs to no aggregate (it has no strong connection; the
/// smoother alone treats it).
pub(super) const NONE: u32 = u32::MAX;

/// `strong[e]` for every off-diagonal entry e of `op`: j is strongly
/// connected to i when |a_ij| ≥ ε √(a_ii a_jj) and a_ij ≠ 0. With the
/// capacity on the diagonal, a_ii = C_i/Δt + θ Σ_j H_ij, the ratio is
/// θH_ij / a_ii ≈ 1/(n_i + 1/d_i) for n_i equal neighbours at dominance d_i:
/// at small steps nothing is strong and the hierarchy stops at the fine
/// level (the smoother suffices there), at large steps the conducting
/// contacts are. Rows in parallel over fixed chunks, each flag on its own:
/// the same whatever the thread count. Cost O(nnz).
pub(super) fn strength(op: Operator<'_>, epsilon: f64, strong: &mut Vec<bool>) {
    let off = op.off;
    strong.resize(off.col.len(), false);
    let n = op.diag.len();
    let mut chunks = Vec::with_capacity(n.div_ceil(ROW_CHUNK));
    let mut rest: &mut [bool] = strong;
    let mut start = 0;
    while start < n {
        let end = (start + ROW_CHUNK).min(n);
        let (head, tail) = rest.split_at_mut(off.row_ptr[end] - off.row_ptr[start]);
        chunks.push((start, end, head));
        rest = tail;
        start = end;
    }
    chunks.into_par_iter().for_each(|(first, last, flags)| {
        let base = off.row_ptr[first];
        for i in first..last {
            let di = op.diag[i];
            for e in off.row_ptr[i]..off.row_ptr[i + 1] {
                let j = off.col[e] as usize;
                let a = off.val[e].abs();
                flags[e - base] = a != 0.0 && a * a >= epsilon * epsilon * (di * op.diag[j]).abs();
            }
        }
    });
}

/// Aggregates of the strong graph, in node order (deterministic):
/// 1. a node whose strong neighbours are all free starts an aggregate with
///    them;
/// 2. a free node with a strong neighbour placed by pass 1 joins that
///    neighbour's aggregate (the first such neighbour in storage order);
/// 3. a node still free starts an aggregate with its free strong neighbours.
///
/// Nodes without a strong neighbour get [`NONE`]. Returns the number of
/// aggregates. Sequential, O(nnz).
pub(super) fn aggregate(op: Operator<'_>, strong: &[bool], agg: &mut Vec<u32>) -> usize {
    let off = op.off;
    let n = op.diag.len();
    agg.clear();
    agg.resize(n, NONE);
    // Pass-1 placement, so that pass 2 joins only pass-1 nodes.
    let mut root = vec![false; n];
    let strong_of = |i: usize| {
        (off.row_ptr[i]..off.row_ptr[i + 1])
            .filter(|&e| strong[e])
            .map(|e| off.col[e] as usize)
    };
    let mut count = 0u32;
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let mut any = false;
        let mut free = true;
        for j in strong_of(i) {
            any = true;
            if agg[j] != NONE {
                free = false;
                break;
            }
        }
        if any && free {
            agg[i] = count;
            root[i] = true;
            for j in strong_of(i) {
                agg[j] = count;
                root[j] = true;
            }
            count += 1;
        }
    }
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        if let Some(j) = strong_of(i).find(|&j| root[j]) {
            agg[i] = agg[j];
        }
    }
    for i in 0..n {
        if agg[i] != NONE || strong_of(i).next().is_none() {
            continue;
        }
        agg[i] = count;
        for j in strong_of(i) {
            if agg[j] == NONE {
                agg[j] = count;
            }
        }
        count += 1;
    }
    count as usize
}
