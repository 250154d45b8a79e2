//! The geometry of a cut, without the solver: connected components of the
//! joint graph, the attached and detached workpiece, the deepest broken
//! joint below the machined surface, the top of a stack of particles and the
//! statistics of a surface profile.

pub use crate::graph::components;

/// Which workpiece particles are attached to an anchor, and the sizes of the
/// components of the others (largest first): all of them, and the chips,
/// those whose mean height is above the machined surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Connectivity {
    pub attached: Vec<bool>,
    pub fragments: Vec<usize>,
    pub chips: Vec<usize>,
}

/// `member[i]`: particle i is of the workpiece; `anchor[i]`: it is held (the
/// base); `edges`: the intact joints between members; `z[i]` its height and
/// `surface` the height of the machined surface.
pub fn connectivity(
    member: &[bool],
    anchor: &[bool],
    edges: impl IntoIterator<Item = (usize, usize)>,
    z: &[f64],
    surface: f64,
) -> Connectivity {
    let n = member.len();
    let label = components(n, edges);
    let mut anchored = vec![false; n];
    for i in (0..n).filter(|&i| member[i] && anchor[i]) {
        anchored[label[i] as usize] = true;
    }
    let attached: Vec<bool> = (0..n)
        .map(|i| member[i] && anchored[label[i] as usize])
        .collect();
    let mut size = vec![0usize; n];
    let mut height = vec![0.0f64; n];
    for i in (0..n).filter(|&i| member[i] && !attached[i]) {
        size[label[i] as usize] += 1;
        height[label[i] as usize] += z[i];
    }
    let mut fragments: Vec<usize> = size.iter().copied().filter(|&s| s > 0).collect();
    fragments.sort_unstable_by(|a, b| b.cmp(a));
    let mut chips: Vec<usize> = (0..n)
        .filter(|&l| size[l] > 0 && height[l] / size[l] as f64 > surface)
        .map(|l| size[l])
        .collect();
    chips.sort_unstable_by(|a, b| b.cmp(a));
    Connectivity {
        attached,
        fragments,
        chips,
    }
}

/// Depth below `surface` of the deepest of `points` (z), in units of
/// `scale`; 0 when none lies below.
pub fn deepest_below(surface: f64, points: impl IntoIterator<Item = f64>, scale: f64) -> f64 {
    points
        .into_iter()
        .map(|z| (surface - z) / scale)
        .fold(0.0, f64::max)
}

/// The top of the stack of intervals (bottom, top) that begins with the
/// lowest one, where each next interval starts at most `gap` above the top so
/// far; None for no interval. Sorts `intervals`.
pub fn stack_top(intervals: &mut [(f64, f64)], gap: f64) -> Option<f64> {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (first, rest) = intervals.split_first()?;
    let mut top = first.1;
    for &(bottom, t) in rest {
        if bottom > top + gap {
            break;
        }
        top = top.max(t);
    }
    Some(top)
}

/// Statistics of a surface profile h (one height per bin, NaN for an empty
/// bin): mean, root-mean-square deviation from the mean, lowest, highest.
pub fn profile_stats(h: &[f64]) -> Option<(f64, f64, f64, f64)> {
    let v: Vec<f64> = h.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let rms = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((mean, rms, lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detached_components_are_the_fragments() {
        // 0 (anchor) - 1 - 2 attached; 3 - 4 - 5 a chip; 6 alone; 7 not a
        // member (the tool), joined to 6 by an edge that must not count
        let member = [true, true, true, true, true, true, true, false];
        let anchor = [true, false, false, false, false, false, false, false];
        let edges = [(0, 1), (1, 2), (3, 4), (4, 5)];
        // the chip 3-4-5 above the surface at z = 1, particle 6 below it
        let z = [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 0.5, 5.0];
        let c = connectivity(&member, &anchor, edges, &z, 1.0);
        assert_eq!(
            c.attached,
            [true, true, true, false, false, false, false, false]
        );
        assert_eq!(c.fragments, [3, 1]);
        assert_eq!(c.chips, [3]);
        // the sizes sum to the detached members
        let detached = (0..8).filter(|&i| member[i] && !c.attached[i]).count();
        assert_eq!(c.fragments.iter().sum::<usize>(), detached);
        // a second anchor in the chip attaches it
        let mut anchor2 = anchor;
        anchor2[5] = true;
        let c = connectivity(&member, &anchor2, edges, &z, 1.0);
        assert_eq!(c.fragments, [1]);
        assert!(c.chips.is_empty());
        // an anchor that is not a member anchors nothing
        let mut tool_only = [false; 8];
        tool_only[7] = true;
        let c = connectivity(&member, &tool_only, edges, &z, 1.0);
        assert_eq!(c.fragments, [3, 3, 1]);
        assert_eq!(c.chips, [3]);
    }

    #[test]
    fn the_surface_is_the_top_of_the_stack_from_below() {
        // a column of touching discs up to 3, a chip from 6 to 7 above
        let mut s = vec![(6.0, 7.0), (0.0, 1.0), (2.0, 3.0), (0.9, 2.1)];
        assert_eq!(stack_top(&mut s, 1.0), Some(3.0));
        // a gap of 3 is closed by a tolerance of 3
        assert_eq!(stack_top(&mut s, 3.0), Some(7.0));
        assert_eq!(stack_top(&mut [], 1.0), None);
    }

    #[test]
    fn depth_and_profile_statistics() {
        assert_eq!(deepest_below(10.0, [11.0, 9.0, 7.0], 0.5), 6.0);
        assert_eq!(deepest_below(10.0, [11.0, 12.0], 0.5), 0.0);
        assert_eq!(deepest_below(10.0, std::iter::empty(), 0.5), 0.0);
        let (mean, rms, lo, hi) = profile_stats(&[1.0, f64::NAN, -1.0, 1.0, -1.0]).unwrap();
        assert_eq!((mean, rms, lo, hi), (0.0, 1.0, -1.0, 1.0));
        assert!(profile_stats(&[f64::NAN]).is_none());
    }
}
