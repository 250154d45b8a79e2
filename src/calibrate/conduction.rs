//! Steady conduction between two faces at imposed temperatures: the
//! effective conductivity.
//!
//! The conductance graph is the one a coupled run hands the thermal unit at
//! the start: every joint and touching contact of the sample
//! (`MechanicalSolver::conduction_pairs`), each with the scene's conductance
//! model and the particles' conductivities. The lower grip is held at 1 K, the
//! upper at 0 K, and the steady state Σ_j H_ij (T_j − T_i) = 0 of the others
//! is solved directly (faer sparse Cholesky; exact, so nothing to converge).
//! With Q the heat leaving the hot grip and g the slope of T against the
//! axial position over the measuring region, k = Q / (A |g|).

use grit_mechanical::MechanicalSolver;
use grit_mechanical::solver::ConductionPairs;
use grit_thermal::setup::FillOrdering;
use grit_thermal::{ConductanceKind, DirectSolver, LinearSolver, SparseSystem};

use super::error::CalibrateError;
use super::sample::{Sample, slope};

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Conduction {
    /// Of the interior: its flux density over the gradient (the bulk).
    pub conductivity: f64,
    /// Q / (A |g|): the sample's with its surface layer.
    pub sample_conductivity: f64,
    /// k over the particles' own (volume-weighted mean) conductivity.
    pub factor: f64,
    /// Heat flow (W; W per m of thickness in 2D) for 1 K across.
    pub heat_flow: f64,
}

/// `conductivity[m]`: k of material m (W/(m·K)).
pub fn conduction(
    sample: &Sample,
    conductivity: &[f64],
    model: ConductanceKind,
) -> Result<Conduction, CalibrateError> {
    let setup = sample.all_free();
    let mut m = MechanicalSolver::new(&setup)?;
    let mut pairs = ConductionPairs::default();
    m.conduction_pairs(&mut pairs);
    let p = &setup.particles;
    let k = |id: u32| conductivity[p[id as usize].material];
    let h: Vec<f64> = (0..pairs.len())
        .map(|q| {
            let (i, j) = (pairs.i[q], pairs.j[q]);
            if pairs.is_bond(q) {
                model.bond(pairs.radius[q], pairs.length[q], k(i), k(j))
            } else if pairs.radius[q] > 0.0 {
                model.contact(
                    pairs.radius[q],
                    p[i as usize].radius,
                    p[j as usize].radius,
                    k(i),
                    k(j),
                )
            } else {
                0.0
            }
        })
        .collect();
    // unknowns: the particles of neither grip, numbered in id order
    let n = p.len();
    let mut fixed = vec![None; n];
    sample.lower_grip.iter().for_each(|&i| fixed[i] = Some(1.0));
    sample.upper_grip.iter().for_each(|&i| fixed[i] = Some(0.0));
    let mut unknown = vec![u32::MAX; n];
    let mut count = 0u32;
    for i in 0..n {
        if fixed[i].is_none() {
            unknown[i] = count;
            count += 1;
        }
    }
    let floating = floating(n, &pairs, &h, &fixed);
    let mut diag = vec![0.0; count as usize];
    let mut b = vec![0.0; count as usize];
    let (mut links, mut off) = (Vec::new(), Vec::new());
    for (q, &hq) in h.iter().enumerate() {
        let (i, j) = (pairs.i[q] as usize, pairs.j[q] as usize);
        if floating[i] || floating[j] {
            continue;
        }
        match (fixed[i], fixed[j]) {
            (None, None) => {
                diag[unknown[i] as usize] += hq;
                diag[unknown[j] as usize] += hq;
                links.push([unknown[i], unknown[j]]);
                off.push(-hq);
            }
            (None, Some(t)) | (Some(t), None) => {
                let u = unknown[if fixed[i].is_none() { i } else { j }] as usize;
                diag[u] += hq;
                b[u] += hq * t;
            }
            (Some(_), Some(_)) => {}
        }
    }
    // a particle with no path to a grip keeps T = 0 and is left out of the fit
    let isolated: Vec<bool> = diag.iter().map(|&d| d == 0.0).collect();
    diag.iter_mut()
        .filter(|d| **d == 0.0)
        .for_each(|d| *d = 1.0);
    let system = SparseSystem {
        pattern_id: 1,
        pairs: &links,
        diag: &diag,
        off: &off,
        dimension: sample.dimension,
        positions: None,
        dominance: 0.0,
    };
    let mut t = vec![0.0; count as usize];
    DirectSolver::new(FillOrdering::Amd, u64::MAX).solve(&system, &b, &mut t)?;
    let temperature = |i: usize| fixed[i].unwrap_or_else(|| t[unknown[i] as usize]);
    // the heat leaving the hot grip, through every pair with one end in it
    let hot = |k: usize| fixed[k] == Some(1.0);
    let heat_flow: f64 = h
        .iter()
        .enumerate()
        .filter(|&(q, _)| hot(pairs.i[q] as usize) != hot(pairs.j[q] as usize))
        .map(|(q, &hq)| {
            hq * (temperature(pairs.i[q] as usize) - temperature(pairs.j[q] as usize)).abs()
        })
        .sum();
    let x = |i: usize| p[i].position;
    let interior = |i: &usize| fixed[*i].is_some() || !isolated[unknown[*i] as usize];
    let g = slope(
        sample
            .region
            .iter()
            .filter(|&&i| interior(&i) && sample.interior.contains(&x(i)))
            .map(|&i| (x(i)[sample.axis], temperature(i))),
    );
    // the flux density of the interior: (1/V) Σ Q_ij l_a, Q_ij = H (T_i − T_j)
    let flux = sample.interior.density((0..pairs.len()).map(|q| {
        let (i, j) = (pairs.i[q] as usize, pairs.j[q] as usize);
        let l = x(j) - x(i);
        (
            0.5 * (x(i) + x(j)),
            h[q] * (temperature(i) - temperature(j)) * l[sample.axis],
        )
    }));
    let conductivity_value = flux / g.abs();
    let sample_conductivity = heat_flow / (sample.area * g.abs());
    let mean_k = {
        let w: Vec<(f64, f64)> = p
            .iter()
            .map(|x| {
                (
                    x.radius.powi(sample.dimension as i32),
                    conductivity[x.material],
                )
            })
            .collect();
        w.iter().map(|(v, k)| v * k).sum::<f64>() / w.iter().map(|(v, _)| v).sum::<f64>()
    };
    Ok(Conduction {
        conductivity: conductivity_value,
        factor: conductivity_value / mean_k,
        sample_conductivity,
        heat_flow,
    })
}

/// The particles with no path of conductances H > 0 to a grip (rattlers and
/// clusters joined only among themselves): their steady temperature is not
/// defined, and they would make the system singular.
fn floating(n: usize, pairs: &ConductionPairs, h: &[f64], fixed: &[Option<f64>]) -> Vec<bool> {
    let mut start = vec![0usize; n + 1];
    for (q, &hq) in h.iter().enumerate() {
        if hq > 0.0 {
            start[pairs.i[q] as usize + 1] += 1;
            start[pairs.j[q] as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut neighbours = vec![0usize; start[n]];
    for (q, &hq) in h.iter().enumerate() {
        if hq > 0.0 {
            let (i, j) = (pairs.i[q] as usize, pairs.j[q] as usize);
            neighbours[next[i]] = j;
            next[i] += 1;
            neighbours[next[j]] = i;
            next[j] += 1;
        }
    }
    let mut reached: Vec<bool> = fixed.iter().map(Option::is_some).collect();
    let mut queue: Vec<usize> = (0..n).filter(|&i| reached[i]).collect();
    while let Some(i) = queue.pop() {
        for &j in &neighbours[start[i]..start[i + 1]] {
            if !reached[j] {
                reached[j] = true;
                queue.push(j);
            }
        }
    }
    reached.iter().map(|r| !r).collect()
}
