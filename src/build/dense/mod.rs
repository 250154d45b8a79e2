//! Dense random packings by collective rearrangement (Jodrey & Tory 1985; the
//! "force-biased" or overlap-removal algorithm): all particles are placed at
//! once at uniformly random centres, then every overlapping pair is pushed
//! apart along its line of centres, Jacobi style, until no overlap is left.
//!
//! The result depends on the order in which pairs are listed and their
//! pushes summed (cell by cell, each cell's particles against its own cell,
//! then its neighbour cells of higher index): keep it.

mod lists;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::{axes, num};
use super::packing::spec::{PackingMethod, PackingSpec, Target};
use super::periodic::Periodicity;
use lists::{Cells, Lists, cells_upper};

/// Over-relaxation factor: each particle of an overlapping pair moves by this
/// × half the overlap (by this × the whole against a fixed particle). Plain
/// overlap removal is 1; 1.8 takes about ten times fewer sweeps (70 against
/// 760 for 30 000 spheres at φ = 0.55), and 1.9 already diverges near 0.62.
pub const OVER_RELAXATION: f64 = 1.8;
/// Pairs are pushed apart to (R_i + R_j)(1 + margin), a hair beyond contact,
/// so that the last overlaps close in a finite number of sweeps.
pub const MARGIN: f64 = 1e-3;
/// Verlet skin of the pair list, × the largest radius.
pub const SKIN: f64 = 0.3;
/// Default cap on sweeps.
pub const DEFAULT_MAX_ITERATIONS: u64 = 10_000;

/// Tuning of the relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxation {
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
pub struct DensePacked {
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    /// Sweeps made (0: the random centres overlapped nothing).
    pub iterations: u64,
    /// Pair-list builds.
    pub rebuilds: u64,
}

/// The relaxation gave up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{target} cannot be reached: the dense packing of {particles} particles at volume fraction {fraction:.3} still overlaps by {} = {} of the smaller radius after {iterations} iterations ({}); {}, less in a small box with walls. Lower the volume fraction",
    num(three_digits(*overlap)),
    num(three_digits(*relative)),
    self.why(),
    PackingMethod::Dense.reach(*two_d)
)]
pub struct DenseUnreached {
    pub particles: usize,
    /// Volume fraction of the particles drawn.
    pub fraction: f64,
    /// Largest overlap left, as a length and as a fraction of the smaller radius.
    pub overlap: f64,
    pub relative: f64,
    pub iterations: u64,
    /// Stopped before the cap because the overlaps had stopped shrinking.
    pub stalled: bool,
    /// The sweeps without halving that count as a stall.
    pub stall: u64,
    pub target: Target,
    pub two_d: bool,
}

impl DenseUnreached {
    fn why(&self) -> String {
        if self.stalled {
            format!(
                "the overlaps stopped shrinking: the largest did not halve in {} iterations",
                self.stall
            )
        } else {
            "max_iterations reached".to_string()
        }
    }
}

/// `x` rounded to 3 significant digits.
fn three_digits(x: f64) -> f64 {
    format!("{x:.2e}").parse().unwrap_or(x)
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
pub fn pack_dense(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
    relax: &Relaxation,
) -> Result<DensePacked, DenseUnreached> {
    let axes = spec.axes();
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let box_volume = spec.box_volume();
    let reserve = (spec.expected_count().max(1.0) as usize).min(1 << 24);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(reserve);
    let mut rad: Vec<f64> = Vec::with_capacity(reserve);
    let mut volume = 0.0;
    while !match spec.target {
        Target::Count(n) => pos.len() as u64 >= n,
        Target::Fraction(phi) => volume >= phi * box_volume,
    } {
        let r = spec.radius.draw(&mut rng);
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

/// One sweep's pushes into `disp`: each overlapping pair (closer than contact
/// × `grow`) moves both its particles apart along the unit normal by `half` ×
/// the gap (the whole against a fixed particle). Returns the largest overlap
/// over the smaller radius, and as a length.
fn pushes(
    lists: &Lists,
    per: &Periodicity,
    fixed: &[([f64; 3], f64)],
    axes: &[usize],
    (grow, half): (f64, f64),
    disp: &mut [[f64; 3]],
) -> (f64, f64) {
    let (p, r) = (&lists.p, &lists.r);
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
    for &(k, l) in &lists.pairs {
        let (k, l) = (k as usize, l as usize);
        let d = per.delta_near(&p[k], &p[l]);
        if let Some((gap, u)) = resolve(d, r[k] + r[l], r[k].min(r[l]), k + l) {
            let push = half * gap;
            for a in 0..3 {
                disp[k][a] -= push * u[a];
                disp[l][a] += push * u[a];
            }
        }
    }
    for &(k, f) in &lists.fixed_pairs {
        let k = k as usize;
        let (pf, rf) = fixed[f as usize];
        let d = per.delta_near(&p[k], &pf);
        if let Some((gap, u)) = resolve(d, r[k] + rf, r[k].min(rf), k) {
            // the fixed particle does not move: this one takes the whole push
            let push = 2.0 * half * gap;
            for a in 0..3 {
                disp[k][a] -= push * u[a];
            }
        }
    }
    (worst, worst_len)
}

/// Applies one sweep's pushes: walls over-relaxed like fixed particles,
/// centres put back in range. Returns whether a particle has travelled more
/// than half the skin since the last build (`travel`).
#[allow(clippy::too_many_arguments)]
fn step(
    spec: &PackingSpec,
    per: &Periodicity,
    relax: &Relaxation,
    skin: f64,
    lists: &mut Lists,
    disp: &[[f64; 3]],
    travel: &mut [[f64; 3]],
) -> bool {
    let axes = spec.axes();
    let limit = 0.25 * skin * skin;
    let wall = relax.factor - 1.0;
    let mut rebuild = false;
    for k in 0..lists.p.len() {
        let old = lists.p[k];
        let q = &mut lists.p[k];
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
                let (lo, hi) = centre_range(spec, per, a, lists.r[k]);
                if q[a] < lo {
                    q[a] = lo + wall * (lo - q[a]);
                } else if q[a] > hi {
                    q[a] = hi - wall * (q[a] - hi);
                }
                q[a] = q[a].clamp(lo, hi);
            }
            t[a] += q[a] - old[a];
        }
        confine(spec, per, axes, q, lists.r[k]);
        if t[0] * t[0] + t[1] * t[1] + t[2] * t[2] > limit {
            rebuild = true;
        }
    }
    rebuild
}

/// The relaxation of [`pack_dense`], from the centres `pos` (in range: see
/// `confine`); the result keeps the order of `pos`.
pub fn relax_packing(
    spec: &PackingSpec,
    per: &Periodicity,
    existing: &[([f64; 3], f64)],
    relax: &Relaxation,
    pos: Vec<[f64; 3]>,
    rad: Vec<f64>,
) -> Result<DensePacked, DenseUnreached> {
    let axes = axes(spec.two_d);
    assert_eq!(pos.len(), rad.len(), "one radius per centre");
    let n = pos.len();
    let fraction = rad.iter().map(|&r| spec.particle_volume(r)).sum::<f64>() / spec.box_volume();
    let r_max = rad.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_max * (1.0 + relax.margin) + relax.skin * r_max;
    let mut cells = Cells::new(spec, per, reach, n);
    // Fixed particles that can reach the box.
    let (lower, upper) = (cells.grid.origin, cells_upper(spec, per));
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
    cells.list_fixed(spec, per, &fixed, r_max, (relax.margin, relax.skin));

    // ---- relaxation, on copies sorted by cell (rebuilt with the pair list)
    let tol = relax.tolerance;
    let half = 0.5 * relax.factor;
    let grow = 1.0 + relax.margin;
    let skin = relax.skin * r_max;
    let total = cells.grid.cells();
    let mut lists = Lists {
        p: pos,
        r: rad,
        id: (0..n as u32).collect(),
        start: vec![0u32; total + 1],
        cell_of: vec![0u32; n],
        order: vec![0u32; n],
        pairs: Vec::new(),
        fixed_pairs: Vec::new(),
    };
    let mut travel = vec![[0.0f64; 3]; n];
    let mut disp = vec![[0.0f64; 3]; n];
    let mut rebuild = true;
    let mut best_at_mark = f64::INFINITY;
    let mut mark = 0u64;
    let mut iterations = 0u64;
    let mut rebuilds = 0u64;
    loop {
        if rebuild {
            rebuilds += 1;
            lists.rebuild(&cells, per, &fixed, grow, skin);
            travel.iter_mut().for_each(|t| *t = [0.0; 3]);
        }
        let (worst, worst_len) = pushes(&lists, per, &fixed, axes, (grow, half), &mut disp);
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
                stall: relax.stall,
                target: spec.target,
                two_d: spec.two_d,
            });
        }
        iterations += 1;
        rebuild = step(spec, per, relax, skin, &mut lists, &disp, &mut travel);
    }
    let mut pos = vec![[0.0; 3]; n];
    let mut rad = vec![0.0; n];
    for k in 0..n {
        pos[lists.id[k] as usize] = lists.p[k];
        rad[lists.id[k] as usize] = lists.r[k];
    }
    Ok(DensePacked {
        positions: pos,
        radii: rad,
        iterations,
        rebuilds,
    })
}
