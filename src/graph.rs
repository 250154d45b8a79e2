//! Graphs on particles: the connected components of a joint graph (the
//! cutting probe's chips and fragments, the `fragments` stop condition).

/// Connected components of a graph on `n` nodes: for every node, the
/// smallest node of its component. Deterministic (union by index).
pub fn components(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut a: u32) -> u32 {
        while parent[a as usize] != a {
            let up = parent[parent[a as usize] as usize];
            parent[a as usize] = up;
            a = up;
        }
        a
    }
    for (a, b) in edges {
        let (ra, rb) = (find(&mut parent, a as u32), find(&mut parent, b as u32));
        // the smaller root wins: every root is its component's smallest node
        match ra.cmp(&rb) {
            std::cmp::Ordering::Less => parent[rb as usize] = ra,
            std::cmp::Ordering::Greater => parent[ra as usize] = rb,
            std::cmp::Ordering::Equal => {}
        }
    }
    (0..n as u32).map(|a| find(&mut parent, a)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_take_the_smallest_node_as_label() {
        // 0-1-2, 3, 4-5 (edges in any order and direction)
        let l = components(6, [(2, 1), (5, 4), (0, 1)]);
        assert_eq!(l, [0, 0, 0, 3, 4, 4]);
        assert_eq!(components(3, []), [0, 1, 2]);
        // a long chain joined from its far end
        let n = 1000;
        let l = components(n, (1..n).rev().map(|k| (k, k - 1)));
        assert!(l.iter().all(|&x| x == 0));
    }
}
