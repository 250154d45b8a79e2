//! Steady conduction between two faces at imposed temperatures: the
//! effective conductivity.
//!
//! The conductance graph is the one a coupled run hands the thermal unit at
//! the start: every joint and touching contact of the sample
//! (`MechanicalSolver::conduction_pairs`), each with the scene's conductance
//! model and the particles' conductivities. The lower grip is held at 1 K, the
//! upper at 0 K, and the steady state Σ_j H_ij (T_j − T_i) = 0 of the others
//! is solved directly (`grit_thermal::steady`: faer sparse Cholesky; exact,
//! so nothing to converge).
//! With Q the heat leaving the hot grip and g the slope of T against the
//! axial position over the measuring region, k = Q / (A |g|).

use grit_mechanical::MechanicalSolver;
use grit_mechanical::solver::ConductionPairs;
use grit_thermal::ConductanceKind;
use grit_thermal::steady::steady_state;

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
    let n = p.len();
    let mut fixed = vec![None; n];
    sample.lower_grip.iter().for_each(|&i| fixed[i] = Some(1.0));
    sample.upper_grip.iter().for_each(|&i| fixed[i] = Some(0.0));
    let links: Vec<[u32; 2]> = (0..pairs.len()).map(|q| [pairs.i[q], pairs.j[q]]).collect();
    let steady = steady_state(&links, &h, &fixed, &vec![0.0; n], sample.dimension)?;
    // a particle with no path to a grip is left out of the fit (and reads 0 K)
    let temperature = |i: usize| {
        if steady.floating[i] {
            0.0
        } else {
            steady.temperature[i]
        }
    };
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
    let interior = |i: &usize| !steady.floating[*i];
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
