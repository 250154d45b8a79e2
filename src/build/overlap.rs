//! The overlap check of a whole scene: the first pair that overlaps by more
//! than a tolerance, found with a cell grid.

use super::cells::LinkedCells;
use super::periodic::Periodicity;

/// Relative overlap (of the smaller radius) above which a scene's particles
/// are refused.
pub const OVERLAP_TOLERANCE: f64 = 1e-6;

/// An overlap found by [`find_overlap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlap {
    pub i: usize,
    pub j: usize,
    /// R_i + R_j − distance (length).
    pub depth: f64,
}

/// What [`find_overlap`] looked at.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OverlapStats {
    pub particles: usize,
    /// Candidate pairs whose distance was computed.
    pub pairs: u64,
}

/// The first pair (lowest i, then lowest j > i) overlapping by more than
/// `rel_tol` of the smaller radius, found with a cell grid (O(N) for
/// particles of similar sizes).
pub fn find_overlap(
    positions: &[[f64; 3]],
    radii: &[f64],
    per: &Periodicity,
    rel_tol: f64,
) -> (OverlapStats, Option<Overlap>) {
    let n = positions.len().min(radii.len());
    let mut stats = OverlapStats {
        particles: n,
        pairs: 0,
    };
    if n < 2 {
        return (stats, None);
    }
    let r_max = radii[..n].iter().cloned().fold(0.0, f64::max);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &positions[..n] {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    for a in 0..3 {
        if per.periodic[a] {
            lo[a] = per.lower[a];
            hi[a] = per.upper[a];
        }
    }
    let mut grid = LinkedCells::new(lo, hi, per.periodic, 2.0 * r_max, 2 * n + 64);
    for (i, p) in positions[..n].iter().enumerate() {
        grid.insert(i as u32, p);
    }
    let mut cells = Vec::with_capacity(27);
    let mut found: Option<Overlap> = None;
    for i in 0..n {
        grid.neighbour_cells(&positions[i], &mut cells);
        let mut best: Option<Overlap> = None;
        for &c in &cells {
            grid.for_each_in(c, |j| {
                let j = j as usize;
                if j <= i {
                    return;
                }
                stats.pairs += 1;
                let d = per.distance(&positions[i], &positions[j]);
                let depth = radii[i] + radii[j] - d;
                if depth > rel_tol * radii[i].min(radii[j]) && best.is_none_or(|b| j < b.j) {
                    best = Some(Overlap { i, j, depth });
                }
            });
        }
        if best.is_some() {
            found = best;
            break;
        }
    }
    (stats, found)
}
