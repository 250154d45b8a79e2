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

/// Mutable state that can be cut in two at a chunk, a particle and a pair index.
pub trait Split: Sized + Send {
    fn split(self, chunk: usize, particle: usize, pair: usize) -> (Self, Self);
}

/// Runs `f(chunk, state)` for every chunk `c` of particles
/// `particle_bounds[c]..particle_bounds[c + 1]` whose pairs are
/// `pair_bounds[c]..pair_bounds[c + 1]`, with `state` cut to that chunk,
/// in parallel by recursive halving (no allocation).
pub fn for_each_chunk<S, F>(particle_bounds: &[usize], pair_bounds: &[usize], state: S, f: &F)
where
    S: Split,
    F: Fn(usize, S) + Sync,
{
    fn recurse<S: Split, F: Fn(usize, S) + Sync>(
        c0: usize,
        c1: usize,
        pb: &[usize],
        qb: &[usize],
        state: S,
        f: &F,
    ) {
        if c1 - c0 == 1 {
            f(c0, state);
            return;
        }
        let mid = (c0 + c1) / 2;
        let (left, right) = state.split(mid - c0, pb[mid] - pb[c0], qb[mid] - qb[c0]);
        rayon::join(
            || recurse(c0, mid, pb, qb, left, f),
            || recurse(mid, c1, pb, qb, right, f),
        );
    }
    let chunks = particle_bounds.len().saturating_sub(1);
    if chunks > 0 {
        recurse(0, chunks, particle_bounds, pair_bounds, state, f);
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
        fn split(self, _: usize, p: usize, q: usize) -> (Self, Self) {
            let (a, b) = self.0.split_at_mut(p);
            let (c, d) = self.1.split_at_mut(q);
            (Pieces(a, c), Pieces(b, d))
        }
    }

    #[test]
    fn chunks_see_their_own_ranges() {
        let pb = [0, 2, 5, 6];
        let qb = [0, 1, 1, 4];
        let mut particles = vec![0; 6];
        let mut pairs = vec![0; 4];
        for_each_chunk(
            &pb,
            &qb,
            Pieces(&mut particles, &mut pairs),
            &|c, s: Pieces| {
                s.0.iter_mut().for_each(|x| *x = c + 1);
                s.1.iter_mut().for_each(|x| *x = 10 * (c + 1));
            },
        );
        assert_eq!(particles, [1, 1, 2, 2, 2, 3]);
        assert_eq!(pairs, [10, 30, 30, 30]);
    }
}
