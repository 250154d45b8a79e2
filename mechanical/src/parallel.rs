//! Deterministic parallel helpers: work is split into chunks fixed by the data,
//! never by the thread count, and partial results are combined in chunk order,
//! so results are bit-identical whatever the number of threads.

use crate::Vec3;
use rayon::prelude::*;

/// Particles per chunk of the force loops and reductions. Large enough that
/// most pairs of a cell-sorted packing fall inside one chunk.
pub const CHUNK: usize = 2048;

/// Σ f(k) for k in 0..n, summed per fixed chunk, then over chunks in order.
/// `scratch` is reused between calls.
pub fn sum<F>(n: usize, scratch: &mut Vec<f64>, f: F) -> f64
where
    F: Fn(usize) -> f64 + Sync,
{
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum::<f64>())
        .collect_into_vec(scratch);
    scratch.iter().sum()
}

/// Vector version of [`sum`].
pub fn sum_vec<F>(n: usize, scratch: &mut Vec<Vec3>, f: F) -> Vec3
where
    F: Fn(usize) -> Vec3 + Sync,
{
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            (c * CHUNK..((c + 1) * CHUNK).min(n))
                .map(&f)
                .fold(Vec3::zeros(), |a, b| a + b)
        })
        .collect_into_vec(scratch);
    scratch.iter().fold(Vec3::zeros(), |a, b| a + b)
}

/// Where a piece of work is cut, as offsets into each of its arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cut {
    /// Per-chunk entries (one per chunk of the force loop).
    pub chunk: usize,
    pub particle: usize,
    pub pair: usize,
    /// Slots of the pairs that reach beyond the next chunk.
    pub far: usize,
}

/// Mutable state that can be cut in two at a [`Cut`].
pub trait Split: Sized + Send {
    fn split(self, at: Cut) -> (Self, Self);
}

/// Bounds of a sequence of pieces of work: piece k spans
/// `chunk[k]..chunk[k + 1]`, `particle[k]..particle[k + 1]`, and so on.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Bounds {
    pub chunk: Vec<usize>,
    pub particle: Vec<usize>,
    pub pair: Vec<usize>,
    pub far: Vec<usize>,
}

impl Bounds {
    /// Number of pieces.
    pub fn len(&self) -> usize {
        self.particle.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The pieces made of the pieces `at[0]..at[1]`, `at[1]..at[2]`, … of
    /// `self` (`at` ascending, from 0 to `self.len()`).
    pub fn merged(&self, at: &[usize]) -> Bounds {
        let pick = |v: &[usize]| at.iter().map(|&k| v[k]).collect();
        Bounds {
            chunk: pick(&self.chunk),
            particle: pick(&self.particle),
            pair: pick(&self.pair),
            far: pick(&self.far),
        }
    }

    /// The piece k0 < mid < k1 (k1 − k0 ≥ 2) that splits the pairs of
    /// pieces k0..k1 most evenly; the middle piece when they have none.
    fn balanced_mid(&self, k0: usize, k1: usize) -> usize {
        let (lo, hi) = (self.pair[k0], self.pair[k1]);
        if hi == lo {
            return (k0 + k1) / 2;
        }
        let target = lo + (hi - lo) / 2;
        // the first piece starting at or after the target, then the nearer of it and the one before
        let k = k0 + 1 + self.pair[k0 + 1..k1].partition_point(|&p| p < target);
        let k = if k > k0 + 1 && target - self.pair[k - 1] < self.pair[k] - target {
            k - 1
        } else {
            k
        };
        k.clamp(k0 + 1, k1 - 1)
    }

    fn cut(&self, k0: usize, k: usize) -> Cut {
        Cut {
            chunk: self.chunk[k] - self.chunk[k0],
            particle: self.particle[k] - self.particle[k0],
            pair: self.pair[k] - self.pair[k0],
            far: self.far[k] - self.far[k0],
        }
    }
}

/// Runs `f(k, state)` for every piece `k` of `bounds` with `state` cut to
/// that piece, in parallel by recursive halving (no allocation): each half
/// holds about half the pairs (the pieces' work), not half the pieces.
/// Which thread runs a piece does not change what the piece computes.
pub fn for_each_chunk<S, F>(bounds: &Bounds, state: S, f: &F)
where
    S: Split,
    F: Fn(usize, S) + Sync,
{
    fn recurse<S: Split, F: Fn(usize, S) + Sync>(
        k0: usize,
        k1: usize,
        bounds: &Bounds,
        state: S,
        f: &F,
    ) {
        if k1 - k0 == 1 {
            f(k0, state);
            return;
        }
        let mid = bounds.balanced_mid(k0, k1);
        let (left, right) = state.split(bounds.cut(k0, mid));
        rayon::join(
            || recurse(k0, mid, bounds, left, f),
            || recurse(mid, k1, bounds, right, f),
        );
    }
    if !bounds.is_empty() {
        recurse(0, bounds.len(), bounds, state, f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_do_not_depend_on_thread_count() {
        let values: Vec<f64> = (0..100_000).map(|k| 1.0 / (1.0 + k as f64)).collect();
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| sum(values.len(), &mut Vec::new(), |k| values[k]))
        };
        let one = run(1);
        assert_eq!(one.to_bits(), run(3).to_bits());
        assert!((one - 12.090146129863).abs() < 1e-9);
    }

    struct Pieces<'a>(&'a mut [usize], &'a mut [usize]);
    impl Split for Pieces<'_> {
        fn split(self, at: Cut) -> (Self, Self) {
            let (a, b) = self.0.split_at_mut(at.particle);
            let (c, d) = self.1.split_at_mut(at.pair);
            (Pieces(a, c), Pieces(b, d))
        }
    }

    #[test]
    fn chunks_see_their_own_ranges() {
        let bounds = Bounds {
            chunk: vec![0, 1, 2, 3],
            particle: vec![0, 2, 5, 6],
            pair: vec![0, 1, 1, 4],
            far: vec![0; 4],
        };
        let mut particles = vec![0; 6];
        let mut pairs = vec![0; 4];
        for_each_chunk(
            &bounds,
            Pieces(&mut particles, &mut pairs),
            &|c, s: Pieces| {
                s.0.iter_mut().for_each(|x| *x = c + 1);
                s.1.iter_mut().for_each(|x| *x = 10 * (c + 1));
            },
        );
        assert_eq!(particles, [1, 1, 2, 2, 2, 3]);
        assert_eq!(pairs, [10, 30, 30, 30]);
    }

    #[test]
    fn halves_split_the_pairs_as_evenly_as_the_pieces_allow() {
        let bounds = |pair: Vec<usize>| Bounds {
            chunk: (0..pair.len()).collect(),
            particle: (0..pair.len()).collect(),
            far: vec![0; pair.len()],
            pair,
        };
        // 100 | 10 10 10 ; 10 10 10 | 70 ; no pairs: the middle piece
        assert_eq!(bounds(vec![0, 100, 110, 120, 130]).balanced_mid(0, 4), 1);
        assert_eq!(bounds(vec![0, 10, 20, 30, 100]).balanced_mid(0, 4), 3);
        assert_eq!(bounds(vec![0, 0, 0, 0]).balanced_mid(0, 3), 1);
        // equal pieces: the middle; a sub-range: inside it
        assert_eq!(bounds(vec![0, 5, 10, 15, 20]).balanced_mid(0, 4), 2);
        assert_eq!(bounds(vec![0, 5, 10, 15, 20]).balanced_mid(1, 3), 2);
        assert_eq!(bounds(vec![0, 1, 2, 90, 91]).balanced_mid(2, 4), 3);
    }
}
