//! Geometric nested dissection (George 1973, "Nested dissection of a regular
//! finite element mesh", SIAM J. Numer. Anal. 10:345), from particle positions.
//!
//! The node set is cut at the median of its longest bounding-box axis; the
//! nodes of one half that touch the other half form the separator (the
//! smaller of the two one-sided separators is taken); both halves are ordered
//! recursively and the separator is numbered last. Leaves of at most
//! [`LEAF_SIZE`] nodes keep their input order. For packing graphs the
//! separators have O(N^{(d−1)/d}) nodes, which bounds the Cholesky fill at
//! O(N log N) in 2D and O(N^{4/3}) in 3D (Lipton, Rose & Tarjan 1979).
//! Cost O((N + pairs) log N).

use crate::error::ThermalError;

/// Ranges smaller than this are not dissected further.
pub const LEAF_SIZE: usize = 64;

/// The ordering as faer's permutation arrays: `forward[k]` is the node
/// eliminated k-th, `inverse[forward[k]] = k`.
pub fn nested_dissection(
    n: usize,
    pairs: &[[u32; 2]],
    positions: &[[f64; 3]],
) -> Result<(Vec<usize>, Vec<usize>), ThermalError> {
    if positions.len() != n {
        return Err(ThermalError::invalid(
            "positions",
            format!("has {} entries for {n} unknowns", positions.len()),
        ));
    }
    if let Some(k) = pairs
        .iter()
        .position(|&[a, b]| a as usize >= n || b as usize >= n)
    {
        return Err(ThermalError::invalid(
            format!("system.pairs[{k}]"),
            format!(
                "names an unknown above the last one, {}",
                n.saturating_sub(1)
            ),
        ));
    }
    let (start, adjacent) = adjacency(n, pairs);
    let mut d = Dissection {
        start,
        adjacent,
        positions,
        mark: vec![0u32; n],
        next_id: 1,
        scratch: Vec::new(),
    };
    let mut work: Vec<u32> = (0..n as u32).collect();
    d.order(&mut work);
    let forward: Vec<usize> = work.iter().map(|&v| v as usize).collect();
    let mut inverse = vec![0usize; n];
    for (k, &v) in forward.iter().enumerate() {
        inverse[v] = k;
    }
    Ok((forward, inverse))
}

struct Dissection<'a> {
    start: Vec<usize>,
    adjacent: Vec<u32>,
    positions: &'a [[f64; 3]],
    mark: Vec<u32>,
    next_id: u32,
    scratch: Vec<u32>,
}

impl Dissection<'_> {
    /// Reorders `nodes` in place: [first half][second half][separator].
    fn order(&mut self, nodes: &mut [u32]) {
        if nodes.len() <= LEAF_SIZE {
            return;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &v in nodes.iter() {
            let x = self.positions[v as usize];
            for a in 0..3 {
                lo[a] = lo[a].min(x[a]);
                hi[a] = hi[a].max(x[a]);
            }
        }
        let axis = (0..3)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let mid = nodes.len() / 2;
        let positions = self.positions;
        nodes.select_nth_unstable_by(mid, |&u, &v| {
            positions[u as usize][axis]
                .total_cmp(&positions[v as usize][axis])
                .then(u.cmp(&v))
        });
        if self.next_id > u32::MAX / 2 - 2 {
            // Restart the stamps (never reached for u32-sized problems).
            self.mark.fill(0);
            self.next_id = 1;
        }
        let id = self.next_id;
        self.next_id += 1;
        let (left_mark, right_mark) = (2 * id, 2 * id + 1);
        for &v in &nodes[..mid] {
            self.mark[v as usize] = left_mark;
        }
        for &v in &nodes[mid..] {
            self.mark[v as usize] = right_mark;
        }
        let touches = |this: &Self, v: u32, other: u32| {
            this.adjacent[this.start[v as usize]..this.start[v as usize + 1]]
                .iter()
                .any(|&u| this.mark[u as usize] == other)
        };
        let left_sep = nodes[..mid]
            .iter()
            .filter(|&&v| touches(self, v, right_mark))
            .count();
        let right_sep = nodes[mid..]
            .iter()
            .filter(|&&v| touches(self, v, left_mark))
            .count();
        let len = nodes.len();
        if right_sep <= left_sep {
            // [left][right interior][right separator]
            let k = self.partition(&mut nodes[mid..], left_mark);
            let (left, rest) = nodes.split_at_mut(mid);
            self.order(left);
            self.order(&mut rest[..k]);
        } else {
            // [left interior][left separator][right] → [left interior][right][left separator]
            let k = self.partition(&mut nodes[..mid], right_mark);
            nodes[k..].rotate_left(mid - k);
            let interior_right = len - mid;
            let (left, rest) = nodes.split_at_mut(k);
            self.order(left);
            self.order(&mut rest[..interior_right]);
        }
    }

    /// Stable partition: nodes not touching a node marked `other` first, the
    /// others (the separator) last. Returns the count of the first group.
    fn partition(&mut self, nodes: &mut [u32], other: u32) -> usize {
        self.scratch.clear();
        let mut k = 0;
        for idx in 0..nodes.len() {
            let v = nodes[idx];
            let sep = self.adjacent[self.start[v as usize]..self.start[v as usize + 1]]
                .iter()
                .any(|&u| self.mark[u as usize] == other);
            if sep {
                self.scratch.push(v);
            } else {
                nodes[k] = v;
                k += 1;
            }
        }
        nodes[k..].copy_from_slice(&self.scratch);
        k
    }
}

/// The full adjacency (both directions) of `n` vertices joined by `pairs`,
/// in CSR form: the neighbours of v are `adjacent[start[v]..start[v + 1]]`.
pub(crate) fn adjacency(n: usize, pairs: &[[u32; 2]]) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; n + 1];
    for &[a, b] in pairs {
        start[a as usize + 1] += 1;
        start[b as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut cursor = start.clone();
    let mut adjacent = vec![0u32; start[n]];
    for &[a, b] in pairs {
        adjacent[cursor[a as usize]] = b;
        cursor[a as usize] += 1;
        adjacent[cursor[b as usize]] = a;
        cursor[b as usize] += 1;
    }
    (start, adjacent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_a_permutation_with_the_separator_last() {
        // 2D grid 40 × 40.
        let m = 40usize;
        let mut pairs = Vec::new();
        let mut pos = Vec::new();
        for i in 0..m {
            for j in 0..m {
                pos.push([i as f64, 0.0, j as f64]);
                let v = (i * m + j) as u32;
                if i + 1 < m {
                    pairs.push([v, v + m as u32]);
                }
                if j + 1 < m {
                    pairs.push([v, v + 1]);
                }
            }
        }
        let (fwd, inv) = nested_dissection(m * m, &pairs, &pos).unwrap();
        let mut seen = vec![false; m * m];
        for (k, &v) in fwd.iter().enumerate() {
            assert!(!seen[v]);
            seen[v] = true;
            assert_eq!(inv[v], k);
        }
        // The top separator is the last 40 nodes: one grid line.
        let last: Vec<usize> = fwd[m * m - m..].to_vec();
        let line = last.iter().all(|&v| v / m == last[0] / m)
            || last.iter().all(|&v| v % m == last[0] % m);
        assert!(line, "top separator is not a grid line: {last:?}");
    }
}
