//! Particle generators (regular lattices, random sequential addition) and the
//! cell grid that checks a set of particles for overlaps.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Most particles one scene may hold (a guard against typos like `count = [1e6, 1e6, 1]`).
pub(crate) const MAX_PARTICLES: u64 = 50_000_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LatticeKind {
    /// 2D, x–z plane: nodes at origin + (i, 0, k)·s.
    Square,
    /// 2D, x–z plane: rows along x at spacing s, rows s·√3/2 apart in z, odd rows shifted by s/2.
    Hexagonal,
    /// 3D simple cubic: origin + (i, j, k)·s.
    Cubic,
    /// 3D face-centred cubic: `count` unit cells of edge a = s·√2, 4 nodes each.
    Fcc,
}

impl LatticeKind {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "square" => Some(Self::Square),
            "hexagonal" => Some(Self::Hexagonal),
            "cubic" => Some(Self::Cubic),
            "fcc" => Some(Self::Fcc),
            _ => None,
        }
    }

    pub fn is_2d(self) -> bool {
        matches!(self, Self::Square | Self::Hexagonal)
    }

    /// Nodes a lattice of `count` makes, or `None` on overflow.
    pub fn node_count(self, count: [u64; 3]) -> Option<u64> {
        let cells = count[0].checked_mul(count[1])?.checked_mul(count[2])?;
        match self {
            Self::Fcc => cells.checked_mul(4),
            _ => Some(cells),
        }
    }
}

/// Node centres of a lattice; `spacing` is the nearest-neighbour distance.
pub(crate) fn lattice(
    kind: LatticeKind,
    origin: [f64; 3],
    count: [u64; 3],
    spacing: f64,
) -> Vec<[f64; 3]> {
    let n = kind.node_count(count).unwrap_or(0) as usize;
    let mut out = Vec::with_capacity(n);
    let s = spacing;
    match kind {
        LatticeKind::Square | LatticeKind::Cubic => {
            for k in 0..count[2] {
                for j in 0..count[1] {
                    for i in 0..count[0] {
                        out.push([
                            origin[0] + i as f64 * s,
                            origin[1] + j as f64 * s,
                            origin[2] + k as f64 * s,
                        ]);
                    }
                }
            }
        }
        LatticeKind::Hexagonal => {
            let dz = s * 3f64.sqrt() / 2.0;
            for k in 0..count[2] {
                let shift = if k % 2 == 1 { s / 2.0 } else { 0.0 };
                for i in 0..count[0] {
                    out.push([
                        origin[0] + i as f64 * s + shift,
                        origin[1],
                        origin[2] + k as f64 * dz,
                    ]);
                }
            }
        }
        LatticeKind::Fcc => {
            let a = s * 2f64.sqrt();
            let basis = [
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ];
            for k in 0..count[2] {
                for j in 0..count[1] {
                    for i in 0..count[0] {
                        for b in basis {
                            out.push([
                                origin[0] + (i as f64 + b[0]) * a,
                                origin[1] + (j as f64 + b[1]) * a,
                                origin[2] + (k as f64 + b[2]) * a,
                            ]);
                        }
                    }
                }
            }
        }
    }
    out
}

/// Periodic box for distances: on a periodic axis, distances use the minimum image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Periodicity {
    pub periodic: [bool; 3],
    pub lower: [f64; 3],
    pub upper: [f64; 3],
}

impl Periodicity {
    pub fn none() -> Self {
        Periodicity {
            periodic: [false; 3],
            lower: [0.0; 3],
            upper: [0.0; 3],
        }
    }

    fn delta(&self, a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        for (ax, dx) in d.iter_mut().enumerate() {
            if self.periodic[ax] {
                let l = self.upper[ax] - self.lower[ax];
                if l > 0.0 {
                    *dx -= l * (*dx / l).round();
                }
            }
        }
        d
    }

    pub fn distance(&self, a: &[f64; 3], b: &[f64; 3]) -> f64 {
        let d = self.delta(a, b);
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}

/// Linked-cell grid over a box; periodic axes wrap over the periodic box.
pub(crate) struct Grid {
    lower: [f64; 3],
    cell: [f64; 3],
    n: [usize; 3],
    wrap: [bool; 3],
    head: Vec<u32>,
    next: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

impl Grid {
    /// A grid over [lower, upper] with cells no smaller than `min_cell` and at
    /// most about `max_cells` cells.
    pub(crate) fn new(
        lower: [f64; 3],
        upper: [f64; 3],
        wrap: [bool; 3],
        min_cell: f64,
        max_cells: usize,
    ) -> Self {
        let extent = [0, 1, 2].map(|a| (upper[a] - lower[a]).max(0.0));
        // A cell size that is not a finite positive number (radii near f64::MAX)
        // gives a single cell: slow but right.
        let mut c = if min_cell > 0.0 && min_cell.is_finite() {
            min_cell
        } else {
            f64::INFINITY
        };
        let counts = |c: f64| -> [usize; 3] {
            [0, 1, 2].map(|a| {
                let k = (extent[a] / c).floor();
                if k.is_finite() && k >= 1.0 {
                    (k as usize).min(1 << 20)
                } else {
                    1
                }
            })
        };
        let mut n = counts(c);
        while n[0].saturating_mul(n[1]).saturating_mul(n[2]) > max_cells.max(27) {
            c *= 1.25;
            n = counts(c);
        }
        // Non-periodic axes keep the cell size c (the last cell takes the rest);
        // periodic ones divide their period evenly.
        let cell = [0, 1, 2].map(|a| {
            let c = if wrap[a] {
                (extent[a] / n[a] as f64).max(c)
            } else {
                c
            };
            if c.is_finite() { c } else { f64::MAX }
        });
        Grid {
            lower,
            cell,
            n,
            wrap,
            head: vec![EMPTY; n[0] * n[1] * n[2]],
            next: Vec::new(),
        }
    }

    fn coord(&self, p: &[f64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|a| {
            let n = self.n[a];
            let k = ((p[a] - self.lower[a]) / self.cell[a]).floor();
            if self.wrap[a] {
                let k = if k.is_finite() { k as i64 } else { 0 };
                k.rem_euclid(n as i64) as usize
            } else if k.is_finite() && k > 0.0 {
                (k as usize).min(n - 1)
            } else {
                0
            }
        })
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    pub(crate) fn insert(&mut self, id: u32, p: &[f64; 3]) {
        let cell = self.index(self.coord(p));
        if self.next.len() <= id as usize {
            self.next.resize(id as usize + 1, EMPTY);
        }
        self.next[id as usize] = self.head[cell];
        self.head[cell] = id;
    }

    /// The distinct cells around the cell of `p` (3 per axis, fewer where the grid is thin).
    pub(crate) fn neighbour_cells(&self, p: &[f64; 3], out: &mut Vec<usize>) {
        out.clear();
        let c = self.coord(p);
        let range = |a: usize| -> Vec<usize> {
            let n = self.n[a];
            let mut v: Vec<usize> = Vec::with_capacity(3);
            for d in [-1i64, 0, 1] {
                let k = c[a] as i64 + d;
                let k = if self.wrap[a] {
                    k.rem_euclid(n as i64)
                } else if k < 0 || k >= n as i64 {
                    continue;
                } else {
                    k
                } as usize;
                if !v.contains(&k) {
                    v.push(k);
                }
            }
            v
        };
        let (rx, ry, rz) = (range(0), range(1), range(2));
        for &z in &rz {
            for &y in &ry {
                for &x in &rx {
                    out.push(self.index([x, y, z]));
                }
            }
        }
    }

    pub(crate) fn for_each_in(&self, cell: usize, mut f: impl FnMut(u32)) {
        let mut id = self.head[cell];
        while id != EMPTY {
            f(id);
            id = self.next[id as usize];
        }
    }
}

/// An overlap found by [`find_overlap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Overlap {
    pub i: usize,
    pub j: usize,
    /// R_i + R_j − distance (length).
    pub depth: f64,
}

/// What [`find_overlap`] looked at.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct OverlapStats {
    pub particles: usize,
    /// Candidate pairs whose distance was computed.
    pub pairs: u64,
}

/// The first pair (lowest i, then lowest j > i) overlapping by more than
/// `rel_tol` of the smaller radius, found with a cell grid (O(N) for
/// particles of similar sizes).
pub(crate) fn find_overlap(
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
    let mut grid = Grid::new(lo, hi, per.periodic, 2.0 * r_max, 2 * n + 64);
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

/// Radii of a packing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RadiusLaw {
    Fixed(f64),
    /// Uniform in [min, max].
    Uniform(f64, f64),
}

impl RadiusLaw {
    pub fn max(&self) -> f64 {
        match *self {
            RadiusLaw::Fixed(r) => r,
            RadiusLaw::Uniform(_, b) => b,
        }
    }
    pub fn mean(&self) -> f64 {
        match *self {
            RadiusLaw::Fixed(r) => r,
            RadiusLaw::Uniform(a, b) => 0.5 * (a + b),
        }
    }
}

/// How a `[[packing]]` places its particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PackingMethod {
    /// Random sequential addition ([`pack`]): loose.
    Rsa,
    /// Collective rearrangement ([`super::dense::pack_dense`]): dense.
    Dense,
}

/// When a packing is complete.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Target {
    Count(u64),
    /// Solid volume (area in 2D) over the box volume.
    Fraction(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PackingSpec {
    pub two_d: bool,
    pub lower: [f64; 3],
    pub upper: [f64; 3],
    /// Axes along which the packing fills a whole period: centres anywhere in
    /// [lower, upper), distances by minimum image, surfaces may cross the boundary.
    pub wrap: [bool; 3],
    pub radius: RadiusLaw,
    pub target: Target,
    pub seed: u64,
    /// Cap on random trials in all.
    pub max_attempts: u64,
}

/// The packing gives up after this many trials in a row without placing a particle.
pub(crate) const MAX_FAILURES_IN_A_ROW: u64 = 1_000_000;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Packed {
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    pub attempts: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Unreached {
    pub placed: usize,
    pub fraction: f64,
    pub attempts: u64,
}

impl PackingSpec {
    fn axes(&self) -> &'static [usize] {
        if self.two_d { &[0, 2] } else { &[0, 1, 2] }
    }

    /// Volume (area in 2D) of the box.
    pub fn box_volume(&self) -> f64 {
        self.axes()
            .iter()
            .map(|&a| self.upper[a] - self.lower[a])
            .product()
    }

    pub fn particle_volume(&self, r: f64) -> f64 {
        if self.two_d {
            std::f64::consts::PI * r * r
        } else {
            4.0 / 3.0 * std::f64::consts::PI * r * r * r
        }
    }

    /// How many particles the target asks for, about.
    pub fn expected_count(&self) -> f64 {
        match self.target {
            Target::Count(n) => n as f64,
            Target::Fraction(phi) => {
                let m = self.radius.mean();
                phi * self.box_volume() / self.particle_volume(m).max(f64::MIN_POSITIVE)
            }
        }
    }
}

/// Random sequential addition: draws a radius, then centres uniformly in the
/// box until one overlaps neither a placed particle nor one of `existing`
/// (position, radius), up to `max_attempts` trials in all.
pub(crate) fn pack(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
) -> Result<Packed, Unreached> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let r_new = spec.radius.max();
    // Existing particles that can reach into the box.
    let r_exist = existing.iter().map(|e| e.1).fold(0.0, f64::max);
    let margin = r_new + r_exist;
    let mut glo = spec.lower;
    let mut ghi = spec.upper;
    for a in 0..3 {
        if spec.wrap[a] {
            glo[a] = per.lower[a];
            ghi[a] = per.upper[a];
        } else {
            glo[a] -= margin;
            ghi[a] += margin;
        }
    }
    let near: Vec<&([f64; 3], f64)> = existing
        .iter()
        .filter(|(p, _)| {
            (0..3).all(|a| spec.wrap[a] || per.periodic[a] || (p[a] >= glo[a] && p[a] <= ghi[a]))
        })
        .collect();
    let r_near = near.iter().map(|e| e.1).fold(0.0, f64::max);
    let expected = spec.expected_count().clamp(1.0, MAX_PARTICLES as f64) as usize;
    let mut grid = Grid::new(
        glo,
        ghi,
        spec.wrap,
        (2.0 * r_new).max(r_new + r_near),
        2 * (expected + near.len()) + 64,
    );
    let reserve = near.len() + expected.min(1 << 20);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(reserve);
    let mut rad: Vec<f64> = Vec::with_capacity(reserve);
    for (p, r) in &near {
        grid.insert(pos.len() as u32, p);
        pos.push(*p);
        rad.push(*r);
    }
    let n_existing = pos.len();
    let box_volume = spec.box_volume();
    let draw_radius = |rng: &mut ChaCha8Rng| match spec.radius {
        RadiusLaw::Fixed(r) => r,
        RadiusLaw::Uniform(a, b) => a + (b - a) * rng.random::<f64>(),
    };
    let done = |placed: usize, volume: f64| match spec.target {
        Target::Count(n) => placed as u64 >= n,
        Target::Fraction(phi) => volume >= phi * box_volume,
    };
    let mut volume = 0.0;
    let mut attempts = 0u64;
    let mut failures = 0u64;
    let mut cells = Vec::with_capacity(27);
    let mut r = draw_radius(&mut rng);
    while !done(pos.len() - n_existing, volume) {
        if attempts >= spec.max_attempts || failures >= MAX_FAILURES_IN_A_ROW {
            return Err(Unreached {
                placed: pos.len() - n_existing,
                fraction: volume / box_volume,
                attempts,
            });
        }
        attempts += 1;
        let mut p = [0.0; 3];
        for &a in spec.axes() {
            let (lo, hi) = if spec.wrap[a] {
                (spec.lower[a], spec.upper[a])
            } else {
                (spec.lower[a] + r, spec.upper[a] - r)
            };
            p[a] = lo + (hi - lo) * rng.random::<f64>();
            if spec.wrap[a] && p[a] >= hi {
                p[a] = lo;
            }
        }
        if spec.two_d {
            p[1] = spec.lower[1];
        }
        grid.neighbour_cells(&p, &mut cells);
        let mut free = true;
        'cells: for &c in &cells {
            let mut id = grid.head[c];
            while id != EMPTY {
                let j = id as usize;
                if per.distance(&p, &pos[j]) < r + rad[j] {
                    free = false;
                    break 'cells;
                }
                id = grid.next[j];
            }
        }
        if free {
            grid.insert(pos.len() as u32, &p);
            pos.push(p);
            rad.push(r);
            volume += spec.particle_volume(r);
            r = draw_radius(&mut rng);
            failures = 0;
        } else {
            failures += 1;
        }
    }
    Ok(Packed {
        positions: pos.split_off(n_existing),
        radii: rad.split_off(n_existing),
        attempts,
    })
}
