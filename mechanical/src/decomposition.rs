//! Spatial decomposition of the domain over ranks: the grid of sub-boxes and
//! the cuts between them (the first stage of running one scene on several
//! processes; the exchange of ghosts and the migration of particles build on
//! it).
//!
//! **Grid.** Among the factorisations p_x p_y p_z = P (p = 1 along an axis
//! that carries no motion, y in 2D), the one whose sub-box has the least
//! surface, (L_x L_y)/(p_x p_y) + (L_y L_z)/(p_y p_z) + (L_x L_z)/(p_x p_z) in
//! 3D and its perimeter L_x/p_x + L_z/p_z in 2D, as LAMMPS's `procs2box`: the
//! ghost layer, and so the halo exchanged every step, is proportional to it.
//! A sub-box must be at least one interaction width w (cut-off plus skin)
//! wide along each cut axis, so that ghosts come only from face neighbours:
//! p_a ≤ ⌊L_a / w⌋. Ties go to the first factorisation in (p_x, p_y, p_z)
//! order, so every rank computes the same grid. Cost O(P^{2/3}) candidates.
//!
//! **Cuts.** Along each axis the cuts start uniform; [`balanced_cuts`] moves
//! them to the quantiles of the particles' coordinates (LAMMPS's
//! `balance … shift` in one pass), each slab kept at least w wide.
//!
//! **Ranks.** Sub-box (i_x, i_y, i_z) is rank i_x + p_x (i_y + p_y i_z).
//!
//! **Ghosts.** [`Decomposition::ghost_destinations`] lists the ranks (with
//! the periodic image shift) whose sub-box grown by w on every side holds a
//! particle: every pair closer than w then has both particles on the rank
//! that owns either of them (tested over random packings, corners and
//! periodic images included).

use thiserror::Error;

/// A rank count the box cannot be cut into.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DecompositionError {
    #[error("the scene cannot run on 0 ranks")]
    NoRanks,
    #[error(
        "{ranks} ranks do not fit the box: it is {} × {} × {} interaction widths of {width:e} (cut-off plus skin) \
         along x, y, z, and each rank's sub-box must be at least one width wide along every cut axis; \
         at most {largest} ranks fit",
        .cells[0], .cells[1], .cells[2]
    )]
    TooManyRanks {
        ranks: usize,
        cells: [usize; 3],
        width: f64,
        largest: usize,
    },
    #[error("the box length along axis {axis} is {length:e}: it must be finite and positive")]
    Length { axis: usize, length: f64 },
    #[error("the interaction width {0:e} must be finite and positive")]
    Width(f64),
}

/// The grid of sub-boxes: ranks per axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RankGrid {
    pub counts: [usize; 3],
}

impl RankGrid {
    /// The grid of `ranks` sub-boxes for a box of `lengths` whose moving
    /// axes are `axes` (x, z in 2D; x, y, z in 3D), each sub-box at least
    /// `width` wide along a cut axis (module docs).
    pub fn choose(
        ranks: usize,
        lengths: [f64; 3],
        axes: &[usize],
        width: f64,
    ) -> Result<Self, DecompositionError> {
        if ranks == 0 {
            return Err(DecompositionError::NoRanks);
        }
        if !(width.is_finite() && width > 0.0) {
            return Err(DecompositionError::Width(width));
        }
        for &axis in axes {
            let length = lengths[axis];
            if !(length.is_finite() && length > 0.0) {
                return Err(DecompositionError::Length { axis, length });
            }
        }
        let cells: [usize; 3] = std::array::from_fn(|a| {
            if axes.contains(&a) {
                ((lengths[a] / width).floor() as usize).max(1)
            } else {
                1
            }
        });
        let mut best: Option<([usize; 3], f64)> = None;
        for px in divisors(ranks) {
            for py in divisors(ranks / px) {
                let counts = [px, py, ranks / (px * py)];
                if (0..3).any(|a| counts[a] > cells[a]) {
                    continue;
                }
                let surface = surface(counts, lengths, axes);
                if best.is_none_or(|(_, s)| surface < s) {
                    best = Some((counts, surface));
                }
            }
        }
        match best {
            Some((counts, _)) => Ok(RankGrid { counts }),
            None => Err(DecompositionError::TooManyRanks {
                ranks,
                cells,
                width,
                largest: largest_fitting(cells),
            }),
        }
    }

    pub fn ranks(&self) -> usize {
        self.counts.iter().product()
    }

    /// The rank of sub-box (i_x, i_y, i_z).
    pub fn rank_of(&self, index: [usize; 3]) -> usize {
        index[0] + self.counts[0] * (index[1] + self.counts[1] * index[2])
    }

    /// The sub-box of `rank`.
    pub fn index_of(&self, rank: usize) -> [usize; 3] {
        let [px, py, _] = self.counts;
        [rank % px, (rank / px) % py, rank / (px * py)]
    }
}

/// A rank grid with its cuts over a box: which rank owns a point, and where
/// a particle is needed as a ghost.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    pub grid: RankGrid,
    /// Per axis, the p_a − 1 increasing cuts between the box's ends.
    pub cuts: [Vec<f64>; 3],
    pub lower: [f64; 3],
    pub upper: [f64; 3],
    pub periodic: [bool; 3],
    /// The interaction width w (cut-off plus skin).
    pub width: f64,
}

impl Decomposition {
    /// The rank whose sub-box holds `x` (a point outside the box on a
    /// non-periodic axis goes to the end slab).
    pub fn owner(&self, x: [f64; 3]) -> usize {
        self.grid
            .rank_of(std::array::from_fn(|a| slab_of(x[a], &self.cuts[a])))
    }

    /// Lower and upper corners of `rank`'s sub-box (the box's ends on the
    /// outer faces).
    pub fn sub_box(&self, rank: usize) -> ([f64; 3], [f64; 3]) {
        let index = self.grid.index_of(rank);
        let lo = std::array::from_fn(|a| {
            let k = index[a];
            if k == 0 {
                self.lower[a]
            } else {
                self.cuts[a][k - 1]
            }
        });
        let hi = std::array::from_fn(|a| {
            let k = index[a];
            self.cuts[a].get(k).copied().unwrap_or(self.upper[a])
        });
        (lo, hi)
    }

    /// The periodic image x + s L of `x` for the image shift `s` of
    /// [`Self::ghost_destinations`] (x itself, bit for bit, along an axis
    /// where s is 0).
    pub fn image(&self, mut x: [f64; 3], shift: [i8; 3]) -> [f64; 3] {
        for a in 0..3 {
            if shift[a] != 0 {
                x[a] += f64::from(shift[a]) * (self.upper[a] - self.lower[a]);
            }
        }
        x
    }

    /// Into `out` (cleared), sorted: every (rank, image shift s ∈ {−1, 0, 1}³)
    /// whose sub-box grown by w holds x + s L, except the owner's own
    /// (owner, 0). A shift is non-zero only on periodic axes.
    pub fn ghost_destinations(&self, x: [f64; 3], out: &mut Vec<(usize, [i8; 3])>) {
        out.clear();
        // per axis, the (slab, shift) pairs whose grown slab holds the image
        let per_axis: [Found; 3] = std::array::from_fn(|a| {
            let length = self.upper[a] - self.lower[a];
            let shifts: &[i8] = if self.periodic[a] { &[-1, 0, 1] } else { &[0] };
            let slabs = self.cuts[a].len() + 1;
            let mut found = Found::default();
            for &t in shifts {
                let y = x[a] + f64::from(t) * length;
                for k in 0..slabs {
                    let lo = if k == 0 {
                        self.lower[a]
                    } else {
                        self.cuts[a][k - 1]
                    };
                    let hi = self.cuts[a].get(k).copied().unwrap_or(self.upper[a]);
                    let inside = if self.periodic[a] || (k > 0 && k + 1 < slabs) {
                        y >= lo - self.width && y < hi + self.width
                    } else {
                        // an outer face of a non-periodic axis takes all beyond it
                        (k == 0 || y >= lo - self.width) && (k + 1 == slabs || y < hi + self.width)
                    };
                    if inside {
                        found.push((k, t));
                    }
                }
            }
            found
        });
        let owner = self.owner(x);
        for &(kx, tx) in per_axis[0].iter() {
            for &(ky, ty) in per_axis[1].iter() {
                for &(kz, tz) in per_axis[2].iter() {
                    let rank = self.grid.rank_of([kx, ky, kz]);
                    let shift = [tx, ty, tz];
                    if rank != owner || shift != [0, 0, 0] {
                        out.push((rank, shift));
                    }
                }
            }
        }
        out.sort_unstable();
    }
}

/// The (slab, shift) pairs of one axis in [`Decomposition::ghost_destinations`]:
/// held in place, without allocating, up to 9 (three slabs per image when
/// every slab is at least one width wide); more only for narrower slabs.
#[derive(Default)]
struct Found {
    inline: [(usize, i8); 9],
    len: usize,
    spill: Vec<(usize, i8)>,
}

impl Found {
    fn push(&mut self, entry: (usize, i8)) {
        if self.len < self.inline.len() {
            self.inline[self.len] = entry;
            self.len += 1;
        } else {
            self.spill.push(entry);
        }
    }

    fn iter(&self) -> impl Iterator<Item = &(usize, i8)> {
        self.inline[..self.len].iter().chain(&self.spill)
    }
}

/// The divisors of n in increasing order.
fn divisors(n: usize) -> impl Iterator<Item = usize> {
    (1..=n).filter(move |&d| n.is_multiple_of(d))
}

/// Surface of one sub-box (perimeter in 2D) of a box of `lengths` cut into
/// `counts` along the moving `axes`.
fn surface(counts: [usize; 3], lengths: [f64; 3], axes: &[usize]) -> f64 {
    let side: Vec<f64> = axes
        .iter()
        .map(|&a| lengths[a] / counts[a] as f64)
        .collect();
    match side[..] {
        [a, b] => a + b,
        [a, b, c] => a * b + b * c + a * c,
        _ => side.iter().sum(),
    }
}

/// The largest rank count whose factorisation fits `cells`: their product,
/// since one rank per cell always fits.
fn largest_fitting(cells: [usize; 3]) -> usize {
    cells.iter().product()
}

/// Cut positions along one axis between `lower` and `upper` for `parts`
/// slabs: cut k at the (k/parts)-quantile of `coordinates` (sorted copy,
/// ties in value order, so the same on every rank), moved where needed so
/// that every slab is at least `width` wide. Returns parts − 1 increasing
/// cuts; uniform cuts when there are no coordinates.
pub fn balanced_cuts(
    coordinates: &[f64],
    lower: f64,
    upper: f64,
    parts: usize,
    width: f64,
) -> Vec<f64> {
    if parts <= 1 {
        return Vec::new();
    }
    let length = upper - lower;
    let mut sorted: Vec<f64> = coordinates
        .iter()
        .copied()
        .filter(|c| c.is_finite())
        .collect();
    sorted.sort_by(f64::total_cmp);
    let mut cuts: Vec<f64> = (1..parts)
        .map(|k| {
            if sorted.is_empty() {
                lower + length * k as f64 / parts as f64
            } else {
                let at = (k * sorted.len()).div_ceil(parts).min(sorted.len() - 1);
                let before = sorted[at.saturating_sub(1)];
                0.5 * (before + sorted[at])
            }
        })
        .collect();
    // Slab k spans [edge_k, edge_{k+1}] (edge_0 = lower, edge_parts = upper,
    // the cuts between): each cut at least one width above the edge below,
    // and low enough to leave one width to each slab above it (possible
    // whenever parts · width ≤ length, which the grid ensures).
    let mut floor = lower;
    for (k, cut) in cuts.iter_mut().enumerate() {
        let ceiling = upper - (parts - 1 - k) as f64 * width;
        *cut = cut.max(floor + width).min(ceiling);
        floor = *cut;
    }
    cuts
}

/// The slab of coordinate `x` among `cuts` (slab k: cut_{k−1} ≤ x < cut_k).
pub fn slab_of(x: f64, cuts: &[f64]) -> usize {
    cuts.partition_point(|&c| c <= x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XYZ: &[usize] = &[0, 1, 2];
    const XZ: &[usize] = &[0, 2];

    fn grid(ranks: usize, lengths: [f64; 3], axes: &[usize]) -> [usize; 3] {
        RankGrid::choose(ranks, lengths, axes, 1.3).unwrap().counts
    }

    #[test]
    fn the_grid_has_the_least_surface() {
        assert_eq!(grid(8, [40.0, 40.0, 40.0], XYZ), [2, 2, 2]);
        assert_eq!(grid(1, [40.0, 20.0, 36.0], XYZ), [1, 1, 1]);
        // the reference bed, 40 × 20 × 36: two ranks cut the longest axis
        assert_eq!(grid(2, [40.0, 20.0, 36.08], XYZ), [2, 1, 1]);
        assert_eq!(grid(4, [40.0, 20.0, 36.08], XYZ), [2, 1, 2]);
        // a prime count goes along the longest axis
        assert_eq!(grid(3, [10.0, 10.0, 30.0], XYZ), [1, 1, 3]);
        // a slab: every cut across its length
        assert_eq!(grid(4, [100.0, 5.0, 5.0], XYZ), [4, 1, 1]);
        // 2D (x–z): y is never cut
        assert_eq!(grid(4, [20.0, 1.0, 20.0], XZ), [2, 1, 2]);
        assert_eq!(grid(6, [30.0, 1.0, 20.0], XZ), [3, 1, 2]);
        for ranks in 1..=24 {
            let g = RankGrid::choose(ranks, [40.0, 20.0, 36.0], XYZ, 1.3).unwrap();
            assert_eq!(g.ranks(), ranks);
            for r in 0..ranks {
                assert_eq!(g.rank_of(g.index_of(r)), r);
            }
        }
    }

    #[test]
    fn a_sub_box_narrower_than_the_interaction_width_is_refused() {
        // 3 cells of 1.3 along z and one along x and y: 3 ranks fit, 4 do not
        let lengths = [2.0, 2.0, 4.0];
        assert_eq!(grid(3, lengths, XYZ), [1, 1, 3]);
        let err = RankGrid::choose(4, lengths, XYZ, 1.3).unwrap_err();
        assert_eq!(
            err,
            DecompositionError::TooManyRanks {
                ranks: 4,
                cells: [1, 1, 3],
                width: 1.3,
                largest: 3
            }
        );
        let msg = err.to_string();
        assert!(msg.contains("4 ranks do not fit the box"), "{msg}");
        assert!(msg.contains("at most 3 ranks fit"), "{msg}");
        // the width that fits decides: a long thin box takes ranks along its length only
        assert_eq!(grid(5, [13.0, 1.0, 1.0], XYZ), [5, 1, 1]);
        assert!(RankGrid::choose(11, [13.0, 1.0, 1.0], XYZ, 1.3).is_err());
        assert_eq!(
            RankGrid::choose(0, lengths, XYZ, 1.3),
            Err(DecompositionError::NoRanks)
        );
        assert!(matches!(
            RankGrid::choose(2, [f64::NAN, 1.0, 1.0], XYZ, 1.3),
            Err(DecompositionError::Length { axis: 0, .. })
        ));
        assert_eq!(
            RankGrid::choose(2, lengths, XYZ, 0.0),
            Err(DecompositionError::Width(0.0))
        );
    }

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Every pair closer than w, through the minimum image, has its second
    /// particle on the first's owner: owned there, or as a ghost with the
    /// shift that brings it next to the first.
    fn assert_ghosts_cover_pairs(d: &Decomposition, points: &[[f64; 3]]) {
        let length: [f64; 3] = std::array::from_fn(|a| d.upper[a] - d.lower[a]);
        let mut dest = Vec::new();
        let ghosts: Vec<Vec<(usize, [i8; 3])>> = points
            .iter()
            .map(|&p| {
                d.ghost_destinations(p, &mut dest);
                dest.clone()
            })
            .collect();
        let mut pairs = 0;
        for (i, &p) in points.iter().enumerate() {
            for (j, &q) in points.iter().enumerate() {
                if i == j {
                    continue;
                }
                let mut shift = [0i8; 3];
                let mut r2 = 0.0;
                for a in 0..3 {
                    let mut dx = q[a] - p[a];
                    if d.periodic[a] {
                        let t = -(dx / length[a]).round();
                        dx += t * length[a];
                        shift[a] = t as i8;
                    }
                    r2 += dx * dx;
                }
                if r2 >= d.width * d.width {
                    continue;
                }
                pairs += 1;
                let at = d.owner(p);
                let here =
                    (d.owner(q) == at && shift == [0, 0, 0]) || ghosts[j].contains(&(at, shift));
                assert!(
                    here,
                    "pair {p:?} {q:?}: {q:?} is not on rank {at} (shift {shift:?}); ghosts {:?}",
                    ghosts[j]
                );
            }
        }
        assert!(pairs > 0);
    }

    #[test]
    fn ghosts_put_both_particles_of_every_close_pair_on_one_rank() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for (ranks, periodic) in [
            (4, [true, true, false]),
            (8, [true, true, true]),
            (3, [false, false, false]),
            (2, [true, false, true]),
            (12, [false, true, false]),
        ] {
            let (lower, upper) = ([0.0, 0.0, 0.0], [8.0, 6.0, 7.0]);
            let width = 1.3;
            let grid = RankGrid::choose(
                ranks,
                std::array::from_fn(|a| upper[a] - lower[a]),
                XYZ,
                width,
            )
            .unwrap();
            let points: Vec<[f64; 3]> = (0..600)
                .map(|_| std::array::from_fn(|a| lower[a] + (upper[a] - lower[a]) * rng.next()))
                .collect();
            let cuts = std::array::from_fn(|a| {
                let x: Vec<f64> = points.iter().map(|p| p[a]).collect();
                balanced_cuts(&x, lower[a], upper[a], grid.counts[a], width)
            });
            let d = Decomposition {
                grid,
                cuts,
                lower,
                upper,
                periodic,
                width,
            };
            assert_ghosts_cover_pairs(&d, &points);
            // a point is never its own owner's ghost without a shift
            let mut dest = Vec::new();
            for &p in &points {
                d.ghost_destinations(p, &mut dest);
                assert!(!dest.contains(&(d.owner(p), [0, 0, 0])));
                let (lo, hi) = d.sub_box(d.owner(p));
                assert!(
                    (0..3).all(|a| p[a] >= lo[a] && p[a] < hi[a]),
                    "{p:?} outside {lo:?} {hi:?}"
                );
            }
        }
    }

    #[test]
    fn slabs_narrower_than_the_width_list_every_destination() {
        // 40 slabs of 0.25 along a periodic x of 10, width 1.3: a point
        // near x = 0 is within reach of 12 (slab, image) pairs, past the
        // in-place capacity of one axis
        let d = Decomposition {
            grid: RankGrid { counts: [20, 1, 1] },
            cuts: [(1..40).map(|k| 0.25 * k as f64).collect(), vec![], vec![]],
            lower: [0.0; 3],
            upper: [10.0, 1.0, 1.0],
            periodic: [true, false, false],
            width: 1.3,
        };
        let x = [0.2, 0.5, 0.5];
        let mut expected = Vec::new();
        for t in [-1i8, 0, 1] {
            let y = x[0] + f64::from(t) * 10.0;
            for k in 0..40 {
                let (lo, hi) = (0.25 * k as f64, 0.25 * (k + 1) as f64);
                if y >= lo - 1.3 && y < hi + 1.3 && (k != 0 || t != 0) {
                    expected.push((k, [t, 0, 0]));
                }
            }
        }
        expected.sort_unstable();
        let mut out = Vec::new();
        d.ghost_destinations(x, &mut out);
        assert_eq!(out.len(), 11, "{out:?}");
        assert_eq!(out, expected);
    }

    #[test]
    fn balanced_cuts_share_the_particles_evenly() {
        // 1000 particles crowded into the lower fifth, 250 spread above
        let mut x: Vec<f64> = (0..1000).map(|i| 2.0 * i as f64 / 1000.0).collect();
        x.extend((0..250).map(|i| 2.0 + 8.0 * i as f64 / 250.0));
        let cuts = balanced_cuts(&x, 0.0, 10.0, 5, 0.1);
        assert_eq!(cuts.len(), 4);
        let mut counts = [0usize; 5];
        for &xi in &x {
            counts[slab_of(xi, &cuts)] += 1;
        }
        assert!(counts.iter().all(|&c| c == 250), "{counts:?} at {cuts:?}");
        // the same cuts whatever the order the coordinates come in
        let mut reversed = x.clone();
        reversed.reverse();
        assert_eq!(balanced_cuts(&reversed, 0.0, 10.0, 5, 0.1), cuts);
    }

    #[test]
    fn balanced_cuts_keep_every_slab_one_width_wide() {
        // every particle at one point: the cuts spread from it by the width
        let x = vec![5.0; 100];
        let width = 1.3;
        let cuts = balanced_cuts(&x, 0.0, 10.0, 4, width);
        let mut edges = vec![0.0];
        edges.extend(&cuts);
        edges.push(10.0);
        for w in edges.windows(2) {
            assert!(w[1] - w[0] >= width - 1e-12, "{edges:?}");
        }
        // no particles: uniform cuts
        assert_eq!(balanced_cuts(&[], 0.0, 8.0, 4, 1.0), vec![2.0, 4.0, 6.0]);
        assert_eq!(slab_of(-1.0, &[2.0, 4.0]), 0);
        assert_eq!(slab_of(2.0, &[2.0, 4.0]), 1);
        assert_eq!(slab_of(9.0, &[2.0, 4.0]), 2);
    }
}
