//! Dense random packings by collective rearrangement (Jodrey & Tory 1985; the
//! "force-biased" or overlap-removal algorithm): all particles are placed at
//! once at uniformly random centres, then every overlapping pair is pushed
//! apart along its line of centres, Jacobi style, until no overlap is left.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::generate::{PackingSpec, Periodicity, RadiusLaw, Target};

/// Over-relaxation factor: each particle of an overlapping pair moves by this
/// × half the overlap (by this × the whole against a fixed particle). Plain
/// overlap removal is 1; 1.8 takes about ten times fewer sweeps (70 against
/// 760 for 30 000 spheres at φ = 0.55), and 1.9 already diverges near 0.62.
pub(crate) const OVER_RELAXATION: f64 = 1.8;
/// Pairs are pushed apart to (R_i + R_j)(1 + margin), a hair beyond contact,
/// so that the last overlaps close in a finite number of sweeps.
pub(crate) const MARGIN: f64 = 1e-3;
/// Verlet skin of the pair list, × the largest radius.
pub(crate) const SKIN: f64 = 0.3;
/// Default cap on sweeps.
pub(crate) const DEFAULT_MAX_ITERATIONS: u64 = 10_000;

/// Tuning of the relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Relaxation {
    /// See [`OVER_RELAXATION`].
    pub factor: f64,
    /// See [`MARGIN`].
    pub margin: f64,
    /// See [`SKIN`].
    pub skin: f64,
    /// Cap on sweeps.
    pub max_iterations: u64,
    /// Give up when the largest overlap has not halved in this many sweeps.
    pub stall: u64,
    /// Done when no pair overlaps by more than this fraction of its smaller radius.
    pub tolerance: f64,
}

impl Relaxation {
    /// The standard tuning; gives up after `max_iterations` sweeps, or after a
    /// fifth of them (at least 200) in which the largest overlap did not halve.
    pub fn standard(max_iterations: u64, tolerance: f64) -> Self {
        Relaxation {
            factor: OVER_RELAXATION,
            margin: MARGIN,
            skin: SKIN,
            max_iterations,
            stall: (max_iterations / 5).max(200),
            tolerance,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DensePacked {
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    /// Sweeps made (0: the random centres overlapped nothing).
    pub iterations: u64,
    /// Pair-list builds.
    pub rebuilds: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DenseUnreached {
    pub particles: usize,
    /// Volume fraction of the particles drawn.
    pub fraction: f64,
    /// Largest overlap left, as a length and as a fraction of the smaller radius.
    pub overlap: f64,
    pub relative: f64,
    pub iterations: u64,
    /// Stopped before the cap because the overlaps had stopped shrinking.
    pub stalled: bool,
}

/// Cells over the packing box, with each cell's distinct neighbour cells and
/// the fixed particles that can reach into it.
struct Cells {
    lower: [f64; 3],
    width: [f64; 3],
    n: [usize; 3],
    wrap: [bool; 3],
    /// CSR: neighbour cells of cell c are `nb[nb_start[c]..nb_start[c + 1]]`.
    nb_start: Vec<u32>,
    nb: Vec<u32>,
    /// CSR: fixed particles that can touch a centre in cell c.
    fx_start: Vec<u32>,
    fx: Vec<u32>,
}

impl Cells {
    fn coord_axis(&self, a: usize, x: f64) -> usize {
        let n = self.n[a];
        let k = ((x - self.lower[a]) / self.width[a]).floor();
        if self.wrap[a] {
            let k = if k.is_finite() { k as i64 } else { 0 };
            k.rem_euclid(n as i64) as usize
        } else if k.is_finite() && k > 0.0 {
            (k as usize).min(n - 1)
        } else {
            0
        }
    }

    fn index(&self, p: &[f64; 3]) -> usize {
        let c = [0, 1, 2].map(|a| self.coord_axis(a, p[a]));
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }
}

/// The centre range of a particle of radius `r` along axis `a`.
fn centre_range(spec: &PackingSpec, per: &Periodicity, a: usize, r: f64) -> (f64, f64) {
    if spec.wrap[a] {
        (per.lower[a], per.upper[a])
    } else {
        (spec.lower[a] + r, spec.upper[a] - r)
    }
}

/// Puts a centre back in range: onto the wall on a bounded axis, into the
/// period on a wrapping one.
fn confine(spec: &PackingSpec, per: &Periodicity, axes: &[usize], p: &mut [f64; 3], r: f64) {
    for &a in axes {
        let (lo, hi) = centre_range(spec, per, a, r);
        if spec.wrap[a] {
            let l = hi - lo;
            if !(p[a] >= lo && p[a] < hi) {
                p[a] = lo + (p[a] - lo).rem_euclid(l);
                if p[a] >= hi {
                    p[a] = lo;
                }
            }
        } else {
            p[a] = p[a].clamp(lo, hi);
        }
    }
}

/// Collective rearrangement: `count` particles (or as many as the volume
/// fraction asks) at uniformly random centres, relaxed until no pair overlaps
/// by more than `relax.tolerance` of its smaller radius, neither one another
/// nor any of `existing` (fixed; position, radius).
pub(crate) fn pack_dense(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
    relax: &Relaxation,
) -> Result<DensePacked, DenseUnreached> {
    let axes = axes(spec);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let draw_radius = |rng: &mut ChaCha8Rng| match spec.radius {
        RadiusLaw::Fixed(r) => r,
        RadiusLaw::Uniform(a, b) => a + (b - a) * rng.random::<f64>(),
    };
    let box_volume = spec.box_volume();
    let reserve = (spec.expected_count().max(1.0) as usize).min(1 << 24);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(reserve);
    let mut rad: Vec<f64> = Vec::with_capacity(reserve);
    let mut volume = 0.0;
    while !match spec.target {
        Target::Count(n) => pos.len() as u64 >= n,
        Target::Fraction(phi) => volume >= phi * box_volume,
    } {
        let r = draw_radius(&mut rng);
        let mut p = spec.lower;
        for &a in axes {
            let (lo, hi) = centre_range(spec, per, a, r);
            p[a] = lo + (hi - lo) * rng.random::<f64>();
        }
        confine(spec, per, axes, &mut p, r);
        pos.push(p);
        rad.push(r);
        volume += spec.particle_volume(r);
    }
    relax_packing(spec, per, existing, relax, pos, rad)
}

fn axes(spec: &PackingSpec) -> &'static [usize] {
    if spec.two_d { &[0, 2] } else { &[0, 1, 2] }
}

/// The relaxation of [`pack_dense`], from the centres `pos` (in range: see
/// [`confine`]); the result keeps the order of `pos`.
pub(crate) fn relax_packing(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
    relax: &Relaxation,
    pos: Vec<[f64; 3]>,
    rad: Vec<f64>,
) -> Result<DensePacked, DenseUnreached> {
    let axes = axes(spec);
    assert_eq!(pos.len(), rad.len(), "one radius per centre");
    let n = pos.len();
    let fraction = rad.iter().map(|&r| spec.particle_volume(r)).sum::<f64>() / spec.box_volume();

    // ---- cells
    let r_max = rad.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max * (1.0 + relax.margin) + relax.skin * r_max;
    let mut lower = spec.lower;
    let mut upper = spec.upper;
    for a in 0..3 {
        if spec.wrap[a] {
            lower[a] = per.lower[a];
            upper[a] = per.upper[a];
        }
    }
    let mut width = [1.0; 3];
    let mut ncell = [1usize; 3];
    let max_cells = (2 * n + 64) as f64;
    let mut c = reach;
    loop {
        for &a in axes {
            let extent = upper[a] - lower[a];
            let k = (extent / c).floor();
            ncell[a] = if k.is_finite() && k >= 1.0 {
                (k as usize).min(1 << 20)
            } else {
                1
            };
            width[a] = extent / ncell[a] as f64;
        }
        if (ncell[0] * ncell[1] * ncell[2]) as f64 <= max_cells {
            break;
        }
        c *= 1.25;
    }
    if spec.two_d {
        ncell[1] = 1;
        width[1] = f64::MAX;
    }
    let total = ncell[0] * ncell[1] * ncell[2];
    let mut cells = Cells {
        lower,
        width,
        n: ncell,
        wrap: spec.wrap,
        nb_start: Vec::with_capacity(total + 1),
        nb: Vec::with_capacity(total * if spec.two_d { 5 } else { 14 }),
        fx_start: Vec::new(),
        fx: Vec::new(),
    };
    let around = |a: usize, k: usize| -> Vec<usize> {
        let m = ncell[a] as i64;
        let mut v = Vec::with_capacity(3);
        for d in [-1i64, 0, 1] {
            let q = k as i64 + d;
            let q = if spec.wrap[a] {
                q.rem_euclid(m)
            } else if q < 0 || q >= m {
                continue;
            } else {
                q
            } as usize;
            if !v.contains(&q) {
                v.push(q);
            }
        }
        v
    };
    for z in 0..ncell[2] {
        let rz = around(2, z);
        for y in 0..ncell[1] {
            let ry = around(1, y);
            for x in 0..ncell[0] {
                let rx = around(0, x);
                // Itself, then its distinct neighbours of higher index: each
                // pair of neighbouring cells is visited once.
                let me = (z * ncell[1] + y) * ncell[0] + x;
                cells.nb_start.push(cells.nb.len() as u32);
                cells.nb.push(me as u32);
                for &cz in &rz {
                    for &cy in &ry {
                        for &cx in &rx {
                            let c2 = (cz * ncell[1] + cy) * ncell[0] + cx;
                            if c2 > me {
                                cells.nb.push(c2 as u32);
                            }
                        }
                    }
                }
            }
        }
    }
    cells.nb_start.push(cells.nb.len() as u32);

    // Fixed particles, listed in every cell whose centres they can reach.
    let fixed: Vec<([f64; 3], f64)> = existing
        .iter()
        .copied()
        .filter(|(p, r)| {
            let reach = (r + r_max) * (1.0 + relax.margin) + relax.skin * r_max;
            axes.iter().all(|&a| {
                spec.wrap[a]
                    || per.periodic[a]
                    || (p[a] + reach >= lower[a] && p[a] - reach <= upper[a])
            })
        })
        .collect();
    let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); if fixed.is_empty() { 0 } else { total }];
    for (f, (p, r)) in fixed.iter().enumerate() {
        let reach = (r + r_max) * (1.0 + relax.margin) + relax.skin * r_max;
        let mut ranges: [Vec<usize>; 3] = [vec![0], vec![0], vec![0]];
        for &a in axes {
            let m = ncell[a];
            let mut v: Vec<usize> = Vec::new();
            let period = per.upper[a] - per.lower[a];
            let shifts: &[f64] = if per.periodic[a] && !spec.wrap[a] {
                &[-1.0, 0.0, 1.0]
            } else {
                &[0.0]
            };
            for &s in shifts {
                let x = p[a] + s * period;
                let (lo, hi) = (x - reach, x + reach);
                if spec.wrap[a] {
                    let span = ((hi - lo) / width[a]).ceil() as i64 + 1;
                    if span >= m as i64 {
                        v.extend(0..m);
                    } else {
                        let k0 = ((lo - lower[a]) / width[a]).floor() as i64;
                        v.extend((k0..=k0 + span).map(|k| k.rem_euclid(m as i64) as usize));
                    }
                } else {
                    if hi < lower[a] || lo > upper[a] {
                        continue;
                    }
                    let k0 = cells.coord_axis(a, lo);
                    let k1 = cells.coord_axis(a, hi);
                    v.extend(k0..=k1);
                }
            }
            v.sort_unstable();
            v.dedup();
            ranges[a] = v;
        }
        for &z in &ranges[2] {
            for &y in &ranges[1] {
                for &x in &ranges[0] {
                    per_cell[(z * ncell[1] + y) * ncell[0] + x].push(f as u32);
                }
            }
        }
    }
    if !fixed.is_empty() {
        for list in &per_cell {
            cells.fx_start.push(cells.fx.len() as u32);
            cells.fx.extend_from_slice(list);
        }
        cells.fx_start.push(cells.fx.len() as u32);
    }
    drop(per_cell);

    // ---- relaxation, on copies sorted by cell (rebuilt with the pair list)
    let tol = relax.tolerance;
    let half = 0.5 * relax.factor;
    let grow = 1.0 + relax.margin;
    let skin = relax.skin * r_max;
    let mut p = pos;
    let mut r = rad;
    let mut id: Vec<u32> = (0..n as u32).collect();
    let mut travel = vec![[0.0f64; 3]; n];
    let mut start = vec![0u32; total + 1];
    let mut cell_of = vec![0u32; n];
    let mut order = vec![0u32; n];
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    let mut fixed_pairs: Vec<(u32, u32)> = Vec::new();
    let mut disp = vec![[0.0f64; 3]; n];
    let mut rebuild = true;
    let mut best_at_mark = f64::INFINITY;
    let mut mark = 0u64;
    let mut iterations = 0u64;
    let mut rebuilds = 0u64;
    loop {
        if rebuild {
            rebuilds += 1;
            rebuild_lists(
                &cells,
                per,
                &fixed,
                grow,
                skin,
                &mut p,
                &mut r,
                &mut id,
                &mut start,
                &mut cell_of,
                &mut order,
                &mut pairs,
                &mut fixed_pairs,
            );
            travel.iter_mut().for_each(|t| *t = [0.0; 3]);
            rebuild = false;
        }
        disp.iter_mut().for_each(|d| *d = [0.0; 3]);
        let mut worst = 0.0f64;
        let mut worst_len = 0.0f64;
        // Overlap of one pair: records the worst overlap and returns the push
        // (to `grow` × contact) along the unit normal, or None if apart enough.
        let mut resolve = |d: [f64; 3], sum: f64, r_min: f64, seed: usize| {
            let target = sum * grow;
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if d2 >= target * target {
                return None;
            }
            let dist = d2.sqrt();
            let over = sum - dist;
            if over > 0.0 && over / r_min > worst {
                worst = over / r_min;
                worst_len = over;
            }
            Some((target - dist, unit(d, dist, axes, seed)))
        };
        for &(k, l) in &pairs {
            let (k, l) = (k as usize, l as usize);
            let d = delta(per, &p[k], &p[l]);
            if let Some((gap, u)) = resolve(d, r[k] + r[l], r[k].min(r[l]), k + l) {
                let push = half * gap;
                for a in 0..3 {
                    disp[k][a] -= push * u[a];
                    disp[l][a] += push * u[a];
                }
            }
        }
        for &(k, f) in &fixed_pairs {
            let k = k as usize;
            let (pf, rf) = fixed[f as usize];
            let d = delta(per, &p[k], &pf);
            if let Some((gap, u)) = resolve(d, r[k] + rf, r[k].min(rf), k) {
                // the fixed particle does not move: this one takes the whole push
                let push = 2.0 * half * gap;
                for a in 0..3 {
                    disp[k][a] -= push * u[a];
                }
            }
        }
        if worst <= tol {
            break;
        }
        if worst < 0.5 * best_at_mark {
            best_at_mark = worst;
            mark = iterations;
        }
        let stalled = iterations - mark >= relax.stall;
        if iterations >= relax.max_iterations || stalled {
            return Err(DenseUnreached {
                particles: n,
                fraction,
                overlap: worst_len,
                relative: worst,
                iterations,
                stalled,
            });
        }
        iterations += 1;
        let limit = 0.25 * skin * skin;
        let wall = relax.factor - 1.0;
        for k in 0..n {
            let old = p[k];
            let q = &mut p[k];
            for a in 0..3 {
                q[a] += disp[k][a];
            }
            if spec.two_d {
                q[1] = spec.lower[1];
            }
            // Clamp, measure the step, then wrap.
            let t = &mut travel[k];
            for &a in axes {
                if !spec.wrap[a] {
                    // A wall is over-relaxed like a fixed particle: a centre
                    // past it comes back in by (factor − 1) × the excess.
                    let (lo, hi) = centre_range(spec, per, a, r[k]);
                    if q[a] < lo {
                        q[a] = lo + wall * (lo - q[a]);
                    } else if q[a] > hi {
                        q[a] = hi - wall * (q[a] - hi);
                    }
                    q[a] = q[a].clamp(lo, hi);
                }
                t[a] += q[a] - old[a];
            }
            confine(spec, per, axes, q, r[k]);
            if t[0] * t[0] + t[1] * t[1] + t[2] * t[2] > limit {
                rebuild = true;
            }
        }
    }
    let mut pos = vec![[0.0; 3]; n];
    let mut rad = vec![0.0; n];
    for k in 0..n {
        pos[id[k] as usize] = p[k];
        rad[id[k] as usize] = r[k];
    }
    Ok(DensePacked {
        positions: pos,
        radii: rad,
        iterations,
        rebuilds,
    })
}

/// `b − a` by minimum image on the periodic axes, as `Periodicity::distance`
/// takes it, but calling `round` (a library function) only for the pairs more
/// than half a period apart.
fn delta(per: &Periodicity, a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    for (ax, dx) in d.iter_mut().enumerate() {
        if per.periodic[ax] {
            let l = per.upper[ax] - per.lower[ax];
            if l > 0.0 {
                let h = 0.5 * l;
                if *dx > h || *dx < -h {
                    *dx -= l * (*dx / l).round();
                }
            }
        }
    }
    d
}

/// The unit vector along `d` (length `dist`); coincident centres are pushed
/// apart along an axis chosen by `salt`.
fn unit(d: [f64; 3], dist: f64, axes: &[usize], salt: usize) -> [f64; 3] {
    if dist > 0.0 {
        d.map(|x| x / dist)
    } else {
        let mut u = [0.0; 3];
        u[axes[salt % axes.len()]] = 1.0;
        u
    }
}

/// Sorts the particles by cell (carrying `id` along) and lists the pairs, and
/// the (particle, fixed particle) pairs, closer than contact × `grow` + `skin`.
#[allow(clippy::too_many_arguments)]
fn rebuild_lists(
    cells: &Cells,
    per: &Periodicity,
    fixed: &[([f64; 3], f64)],
    grow: f64,
    skin: f64,
    p: &mut Vec<[f64; 3]>,
    r: &mut Vec<f64>,
    id: &mut Vec<u32>,
    start: &mut [u32],
    cell_of: &mut [u32],
    order: &mut [u32],
    pairs: &mut Vec<(u32, u32)>,
    fixed_pairs: &mut Vec<(u32, u32)>,
) {
    let n = p.len();
    let total = start.len() - 1;
    start.iter_mut().for_each(|s| *s = 0);
    for (k, q) in p.iter().enumerate() {
        let c = cells.index(q);
        cell_of[k] = c as u32;
        start[c + 1] += 1;
    }
    for c in 0..total {
        start[c + 1] += start[c];
    }
    let mut fill: Vec<u32> = start[..total].to_vec();
    for (k, &c) in cell_of[..n].iter().enumerate() {
        let c = c as usize;
        order[fill[c] as usize] = k as u32;
        fill[c] += 1;
    }
    *p = order.iter().map(|&k| p[k as usize]).collect();
    *r = order.iter().map(|&k| r[k as usize]).collect();
    *id = order.iter().map(|&k| id[k as usize]).collect();
    pairs.clear();
    fixed_pairs.clear();
    for c in 0..total {
        let (k0, k1) = (start[c] as usize, start[c + 1] as usize);
        if k0 == k1 {
            continue;
        }
        let nbs = &cells.nb[cells.nb_start[c] as usize..cells.nb_start[c + 1] as usize];
        for k in k0..k1 {
            let (pk, rk) = (p[k], r[k]);
            for (m, &c2) in nbs.iter().enumerate() {
                let (l0, l1) = (start[c2 as usize] as usize, start[c2 as usize + 1] as usize);
                // The own cell (listed first) from k + 1, the others whole.
                let l0 = if m == 0 { k + 1 } else { l0 };
                for l in l0..l1 {
                    let d = delta(per, &pk, &p[l]);
                    let cut = (rk + r[l]) * grow + skin;
                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                        pairs.push((k as u32, l as u32));
                    }
                }
            }
            if !fixed.is_empty() {
                let fl = &cells.fx[cells.fx_start[c] as usize..cells.fx_start[c + 1] as usize];
                for &f in fl {
                    let (pf, rf) = fixed[f as usize];
                    let d = delta(per, &pk, &pf);
                    let cut = (rk + rf) * grow + skin;
                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                        fixed_pairs.push((k as u32, f));
                    }
                }
            }
        }
    }
}
