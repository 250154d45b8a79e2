//! The steady state of a conductance graph: Σ_j H_ij (T_j − T_i) + P_i = 0
//! for every particle not held at an imposed temperature, in one sparse
//! solve (faer's supernodal Cholesky with an AMD ordering; exact, nothing to
//! converge). Cost: one symbolic and one numeric factorisation of the
//! graph's Laplacian restricted to the free particles.
//!
//! A free particle with no path of conductances H > 0 to an imposed one
//! (a rattler, a cluster joined only to itself) has no steady temperature:
//! with a net source it would heat for ever, without one its temperature is
//! fixed only up to a constant. Such particles are left out of the system
//! and reported as floating; their entry is NaN.

use crate::error::ThermalError;
use crate::linear::direct::DirectSolver;
use crate::linear::{LinearSolver, SparseSystem};
use crate::ordering::adjacency;
use crate::setup::FillOrdering;

/// The solved state.
#[derive(Debug, Clone, PartialEq)]
pub struct Steady {
    /// T_i (K): the imposed value, the steady one, or NaN for a floating particle.
    pub temperature: Vec<f64>,
    /// Particles with no path to an imposed temperature.
    pub floating: Vec<bool>,
}

impl Steady {
    pub fn floating_count(&self) -> usize {
        self.floating.iter().filter(|f| **f).count()
    }
}

/// Solves the steady state of the graph (`pairs[k]` conducting
/// `conductance[k]`, W/K) with `imposed[i]` the held temperatures and
/// `source[i]` the power into particle i (W). Refused when nothing is held:
/// the problem is then singular.
pub fn steady_state(
    pairs: &[[u32; 2]],
    conductance: &[f64],
    imposed: &[Option<f64>],
    source: &[f64],
    dimension: usize,
) -> Result<Steady, ThermalError> {
    let n = imposed.len();
    if pairs.len() != conductance.len() || source.len() != n {
        return Err(ThermalError::invalid(
            "steady_state",
            format!(
                "{} pairs with {} conductances, {} particles with {} sources",
                pairs.len(),
                conductance.len(),
                n,
                source.len()
            ),
        ));
    }
    if imposed.iter().all(Option::is_none) {
        return Err(ThermalError::invalid(
            "steady_state",
            "no particle is held at an imposed temperature: the steady problem is singular",
        ));
    }
    let floating = floating(n, pairs, conductance, imposed);
    let mut unknown = vec![u32::MAX; n];
    let mut count = 0u32;
    for i in 0..n {
        if imposed[i].is_none() && !floating[i] {
            unknown[i] = count;
            count += 1;
        }
    }
    let mut diag = vec![0.0; count as usize];
    let mut b = vec![0.0; count as usize];
    for i in 0..n {
        if unknown[i] != u32::MAX {
            b[unknown[i] as usize] = source[i];
        }
    }
    let (mut links, mut off) = (Vec::new(), Vec::new());
    for (&[i, j], &h) in pairs.iter().zip(conductance) {
        let (i, j) = (i as usize, j as usize);
        if floating[i] || floating[j] {
            continue;
        }
        match (imposed[i], imposed[j]) {
            (None, None) => {
                diag[unknown[i] as usize] += h;
                diag[unknown[j] as usize] += h;
                links.push([unknown[i], unknown[j]]);
                off.push(-h);
            }
            (None, Some(t)) | (Some(t), None) => {
                let u = unknown[if imposed[i].is_none() { i } else { j }] as usize;
                diag[u] += h;
                b[u] += h * t;
            }
            (Some(_), Some(_)) => {}
        }
    }
    let system = SparseSystem {
        pattern_id: 1,
        pairs: &links,
        diag: &diag,
        off: &off,
        dimension,
        positions: None,
        dominance: 0.0,
    };
    let mut t = vec![0.0; count as usize];
    if count > 0 {
        DirectSolver::new(FillOrdering::Amd, u64::MAX).solve(&system, &b, &mut t)?;
    }
    let temperature = (0..n)
        .map(|i| match imposed[i] {
            Some(v) => v,
            None if floating[i] => f64::NAN,
            None => t[unknown[i] as usize],
        })
        .collect();
    Ok(Steady {
        temperature,
        floating,
    })
}

/// The free particles with no path of conductances H > 0 to an imposed one.
fn floating(n: usize, pairs: &[[u32; 2]], h: &[f64], imposed: &[Option<f64>]) -> Vec<bool> {
    let conducting: Vec<[u32; 2]> = pairs
        .iter()
        .zip(h)
        .filter(|&(_, &hq)| hq > 0.0)
        .map(|(&p, _)| p)
        .collect();
    let (start, neighbours) = adjacency(n, &conducting);
    let mut reached: Vec<bool> = imposed.iter().map(Option::is_some).collect();
    let mut queue: Vec<usize> = (0..n).filter(|&i| reached[i]).collect();
    while let Some(i) = queue.pop() {
        for &j in &neighbours[start[i]..start[i + 1]] {
            if !reached[j as usize] {
                reached[j as usize] = true;
                queue.push(j as usize);
            }
        }
    }
    reached.iter().map(|r| !r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain 0–1–2–3 held at 1 K and 0 K at its ends, H = 1, 2, 4: the
    /// series rule; a source on particle 1; particle 4 joined to nothing.
    #[test]
    fn a_chain_gives_the_series_rule_and_a_lone_particle_floats() {
        let pairs = [[0, 1], [1, 2], [2, 3]];
        let h = [1.0, 2.0, 4.0];
        let imposed = [Some(1.0), None, None, Some(0.0), None];
        let s = steady_state(&pairs, &h, &imposed, &[0.0; 5], 2).unwrap();
        // Q = ΔT / Σ 1/H = 1 / 1.75
        let q = 1.0 / 1.75;
        assert!((s.temperature[1] - (1.0 - q)).abs() < 1e-14);
        assert!((s.temperature[2] - q / 4.0).abs() < 1e-14);
        assert!(s.temperature[4].is_nan() && s.floating[4] && s.floating_count() == 1);
        // 1 W into particle 1 raises it by 1/(H₀₁ + H_{1→3}) = 1/(1 + 1/(1/2 + 1/4))
        let p = [0.0, 1.0, 0.0, 0.0, 0.0];
        let heated = steady_state(&pairs, &h, &imposed, &p, 2).unwrap();
        let rise = heated.temperature[1] - s.temperature[1];
        assert!((rise - 1.0 / (1.0 + 1.0 / 0.75)).abs() < 1e-14);
        let none = [None; 5];
        let e = steady_state(&pairs, &h, &none, &[0.0; 5], 2).unwrap_err();
        assert!(e.to_string().contains("singular"), "{e}");
    }
}
