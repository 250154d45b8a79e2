//! Random sequential addition (Feder 1980; Widom 1966): one particle at a
//! time, at a uniformly random centre, kept when it overlaps nothing.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::spec::{PackingMethod, PackingSpec, Target};
use crate::build::cells::LinkedCells;
use crate::build::common::MAX_PARTICLES;
use crate::build::periodic::Periodicity;

/// The packing gives up after this many trials in a row without placing a particle.
pub const MAX_FAILURES_IN_A_ROW: u64 = 1_000_000;

#[derive(Debug, Clone, PartialEq)]
pub struct Packed {
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    pub attempts: u64,
}

/// Random sequential addition gave up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{target} cannot be reached: random sequential addition placed {placed} particles (volume fraction {fraction:.3}) in {attempts} attempts and gave up; {}. Lower the target or enlarge the box, and let the loose packing settle under gravity, or use method = \"dense\"",
    PackingMethod::Rsa.reach(*two_d)
)]
pub struct Unreached {
    pub placed: usize,
    pub fraction: f64,
    pub attempts: u64,
    pub target: Target,
    pub two_d: bool,
}

/// Random sequential addition: draws a radius, then centres uniformly in the
/// box until one overlaps neither a placed particle nor one of `existing`
/// (position, radius), up to `max_attempts` trials in all.
pub fn pack(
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
    let mut grid = LinkedCells::new(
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
    let done = |placed: usize, volume: f64| match spec.target {
        Target::Count(n) => placed as u64 >= n,
        Target::Fraction(phi) => volume >= phi * box_volume,
    };
    let mut volume = 0.0;
    let mut attempts = 0u64;
    let mut failures = 0u64;
    let mut cells = Vec::with_capacity(27);
    let mut r = spec.radius.draw(&mut rng);
    while !done(pos.len() - n_existing, volume) {
        if attempts >= spec.max_attempts || failures >= MAX_FAILURES_IN_A_ROW {
            return Err(Unreached {
                placed: pos.len() - n_existing,
                fraction: volume / box_volume,
                attempts,
                target: spec.target,
                two_d: spec.two_d,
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
        let free = cells.iter().all(|&c| {
            grid.visit(c, |j| {
                let j = j as usize;
                // written as "not overlapping" so that a NaN distance overlaps nothing
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                let apart = !(per.distance(&p, &pos[j]) < r + rad[j]);
                apart
            })
        });
        if free {
            grid.insert(pos.len() as u32, &p);
            pos.push(p);
            rad.push(r);
            volume += spec.particle_volume(r);
            r = spec.radius.draw(&mut rng);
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
