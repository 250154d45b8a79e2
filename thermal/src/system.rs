//! The implicit system of the θ-scheme, reduced to the free particles.
//!
//! With L the weighted graph Laplacian ((L T)_i = Σ_j H_ij (T_i − T_j)), the
//! θ-scheme is (Crank & Nicolson 1947; θ = 1 backward Euler, θ = ½ CN)
//!
//! (C/Δt + θL) T⁽ⁿ⁺¹⁾ = (C/Δt − (1−θ)L) T⁽ⁿ⁾ + Q/Δt.
//!
//! It is solved for the increment δ = T⁽ⁿ⁺¹⁾ − T⁽ⁿ⁾ of the free particles f,
//! the imposed-temperature particles b being eliminated (their known values
//! move to the right-hand side, so the matrix stays SPD):
//!
//! A δ = r,  A = C_f/Δt + θ L_ff  (L_ff includes the conductances to b on its
//! diagonal), r_i = Q_i/Δt + Σ_j H_ij (T̃_j − T_i⁽ⁿ⁾),
//!
//! with T̃_j = T_j⁽ⁿ⁾ for a free neighbour and T̃_j = θ T_j⁽ⁿ⁺¹⁾ + (1−θ) T_j⁽ⁿ⁾
//! for an imposed one. The increment form makes δ = 0 the warm start from
//! T⁽ⁿ⁾ and the solver tolerance relative to the step's change.
//! Assembly costs O(pairs + particles) per step, with no allocation.

use crate::graph::ConductanceGraph;

/// Marks "no index" in the u32 index maps.
pub(crate) const NONE: u32 = u32::MAX;

/// The free unknowns: particles not held at an imposed temperature.
#[derive(Debug, Clone)]
pub struct Unknowns {
    /// Reduced index of each particle, or `NONE` when its temperature is imposed.
    pub free_index: Vec<u32>,
    /// Particle of each reduced index.
    pub free: Vec<u32>,
}

impl Unknowns {
    pub fn new(imposed: &[bool]) -> Self {
        let mut free_index = vec![NONE; imposed.len()];
        let mut free = Vec::new();
        for (i, &b) in imposed.iter().enumerate() {
            if !b {
                free_index[i] = free.len() as u32;
                free.push(i as u32);
            }
        }
        Unknowns { free_index, free }
    }

    pub fn len(&self) -> usize {
        self.free.len()
    }

    pub fn is_empty(&self) -> bool {
        self.free.is_empty()
    }
}

/// The pairs of one graph pattern, sorted into free–free and free–imposed.
#[derive(Debug, Clone, Default)]
pub struct ReducedPattern {
    /// The graph pattern this was built from (also the system's pattern id).
    pub pattern_id: u64,
    /// Free–free pairs, in reduced indices.
    pub free_pairs: Vec<[u32; 2]>,
    /// Graph pair index of each free–free pair.
    pub free_pair_source: Vec<u32>,
    /// Free–imposed pairs: [reduced free index, imposed particle, graph pair].
    pub boundary_pairs: Vec<[u32; 3]>,
}

impl ReducedPattern {
    /// Sorts the graph's pairs. Cost O(pairs); called once per pattern.
    pub fn build(graph: &ConductanceGraph, unknowns: &Unknowns) -> Self {
        let mut p = ReducedPattern {
            pattern_id: graph.pattern_id(),
            ..Default::default()
        };
        for (k, &[i, j]) in graph.pairs().iter().enumerate() {
            let (ri, rj) = (
                unknowns.free_index[i as usize],
                unknowns.free_index[j as usize],
            );
            match (ri != NONE, rj != NONE) {
                (true, true) => {
                    p.free_pairs.push([ri, rj]);
                    p.free_pair_source.push(k as u32);
                }
                (true, false) => p.boundary_pairs.push([ri, j, k as u32]),
                (false, true) => p.boundary_pairs.push([rj, i, k as u32]),
                (false, false) => {}
            }
        }
        p
    }
}

/// Inputs of one step, per particle and per graph pair.
pub struct StepData<'a> {
    pub dt: f64,
    /// θ of the scheme.
    pub theta: f64,
    /// Effective conductance of each graph pair this step (W/K).
    pub conductance: &'a [f64],
    /// C_i at T⁽ⁿ⁾ (J/K).
    pub capacity: &'a [f64],
    /// Energy released into each particle over the step (J): sources + flux Δt.
    pub energy: &'a [f64],
    /// T⁽ⁿ⁾ of every particle.
    pub temperature: &'a [f64],
    /// T⁽ⁿ⁺¹⁾ of the imposed particles (entries of free particles unused).
    pub next: &'a [f64],
}

/// Assembled values of the reduced system: A = diag(diag) + Σ_p off_p
/// (e_a e_bᵀ + e_b e_aᵀ) over the free–free pairs, and the right-hand side.
#[derive(Debug, Clone, Default)]
pub struct SystemValues {
    pub diag: Vec<f64>,
    pub off: Vec<f64>,
    pub rhs: Vec<f64>,
    /// max_i θ Σ_j H_ij Δt / C_i: how far A is from its capacity diagonal.
    pub dominance: f64,
}

impl SystemValues {
    /// Fills the values for this step into the reused buffers.
    pub fn assemble(&mut self, pattern: &ReducedPattern, unknowns: &Unknowns, d: &StepData<'_>) {
        let n = unknowns.len();
        let inv_dt = 1.0 / d.dt;
        self.diag.resize(n, 0.0);
        self.rhs.resize(n, 0.0);
        self.off.resize(pattern.free_pairs.len(), 0.0);
        for (r, &g) in unknowns.free.iter().enumerate() {
            let g = g as usize;
            self.diag[r] = d.capacity[g] * inv_dt;
            self.rhs[r] = d.energy[g] * inv_dt;
        }
        let theta = d.theta;
        for (p, (&[a, b], &k)) in pattern
            .free_pairs
            .iter()
            .zip(&pattern.free_pair_source)
            .enumerate()
        {
            let h = d.conductance[k as usize];
            let (a, b) = (a as usize, b as usize);
            let (ga, gb) = (unknowns.free[a] as usize, unknowns.free[b] as usize);
            self.off[p] = -theta * h;
            self.diag[a] += theta * h;
            self.diag[b] += theta * h;
            let flow = h * (d.temperature[gb] - d.temperature[ga]);
            self.rhs[a] += flow;
            self.rhs[b] -= flow;
        }
        for &[r, gb, k] in &pattern.boundary_pairs {
            let h = d.conductance[k as usize];
            let (r, gb) = (r as usize, gb as usize);
            let g = unknowns.free[r] as usize;
            let tb = theta * d.next[gb] + (1.0 - theta) * d.temperature[gb];
            self.diag[r] += theta * h;
            self.rhs[r] += h * (tb - d.temperature[g]);
        }
        let mut dominance: f64 = 0.0;
        for (r, &g) in unknowns.free.iter().enumerate() {
            let cdt = d.capacity[g as usize] * inv_dt;
            dominance = dominance.max((self.diag[r] - cdt) / cdt);
        }
        self.dominance = dominance;
    }
}
