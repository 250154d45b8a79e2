//! The conductance graph handed to the solver each step: a sparsity pattern
//! (candidate pairs) and the conductance H_ij of each pair for this step.
//!
//! **How the pattern is chosen so that it changes rarely.** The pattern should
//! be the mechanical *neighbour list* (every pair within the cut-off plus the
//! Verlet skin), not the contact list: contacts open and close every few steps,
//! while the neighbour list changes only at a rebuild. Pairs that do not touch
//! in a step simply get H_ij = 0. The implicit solver keeps its symbolic
//! factorisation (ordering, elimination tree, supernodes) for as long as the
//! pattern is unchanged and redoes only the numeric factorisation; a pair with
//! H = 0 costs one structural zero in the factor.
//!
//! Each pattern carries an identifier; [`ConductanceGraph::set_pattern`] keeps it
//! when the new pairs are the same as the old ones (in the same order), so a
//! neighbour rebuild that finds the same list costs no new analysis.

use crate::error::ThermalError;
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_PATTERN: AtomicU64 = AtomicU64::new(1);

fn fresh_pattern_id() -> u64 {
    NEXT_PATTERN.fetch_add(1, Ordering::Relaxed)
}

/// Pairs (i, j) and their conductances H_ij in W/K (per unit thickness in 2D,
/// W/(m·K)), given at the materials' reference conductivities.
#[derive(Debug, Clone)]
pub struct ConductanceGraph {
    particle_count: usize,
    pairs: Vec<[u32; 2]>,
    conductance: Vec<f64>,
    pattern_id: u64,
}

impl ConductanceGraph {
    /// An empty graph (no pairs) over `particle_count` particles.
    pub fn new(particle_count: usize) -> Self {
        ConductanceGraph {
            particle_count,
            pairs: Vec::new(),
            conductance: Vec::new(),
            pattern_id: fresh_pattern_id(),
        }
    }

    /// A graph with the given pattern, every conductance 0.
    pub fn with_pairs(
        particle_count: usize,
        pairs: impl IntoIterator<Item = (usize, usize)>,
    ) -> Result<Self, ThermalError> {
        let mut g = ConductanceGraph::new(particle_count);
        g.set_pattern(pairs)?;
        Ok(g)
    }

    /// Replaces the pattern (e.g. at a neighbour rebuild). Pairs must join two
    /// distinct particles below the particle count; a pair may appear twice
    /// (its conductances then add). Returns whether the pattern changed; if it
    /// did, every conductance is reset to 0, else they are kept. Cost O(pairs).
    pub fn set_pattern(
        &mut self,
        pairs: impl IntoIterator<Item = (usize, usize)>,
    ) -> Result<bool, ThermalError> {
        let n = self.particle_count;
        let mut new_pairs = Vec::with_capacity(self.pairs.len());
        for (k, (i, j)) in pairs.into_iter().enumerate() {
            if i >= n || j >= n {
                return Err(ThermalError::invalid(
                    format!("graph.pair[{k}]"),
                    format!(
                        "({i}, {j}) names a particle above the last one, {}",
                        n.saturating_sub(1)
                    ),
                ));
            }
            if i == j {
                return Err(ThermalError::invalid(
                    format!("graph.pair[{k}]"),
                    format!("({i}, {j}) joins a particle to itself"),
                ));
            }
            new_pairs.push([i as u32, j as u32]);
        }
        if new_pairs == self.pairs {
            return Ok(false);
        }
        self.conductance.clear();
        self.conductance.resize(new_pairs.len(), 0.0);
        self.pairs = new_pairs;
        self.pattern_id = fresh_pattern_id();
        Ok(true)
    }

    /// The number of particles the graph is over.
    pub fn particle_count(&self) -> usize {
        self.particle_count
    }

    /// The number of pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The pairs, in the order of the conductances.
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }

    /// H_ij per pair, W/K.
    pub fn conductances(&self) -> &[f64] {
        &self.conductance
    }

    /// H_ij per pair, to be filled each step (0 for pairs not touching).
    pub fn conductances_mut(&mut self) -> &mut [f64] {
        &mut self.conductance
    }

    /// Identifier of the current pattern: equal identifiers mean equal patterns.
    pub fn pattern_id(&self) -> u64 {
        self.pattern_id
    }

    /// Checks the conductances: finite and ≥ 0. Cost O(pairs): one max of
    /// the bits per pair ([`all_finite_nonnegative`]), then, if that fails,
    /// the pass that names the value refused.
    pub fn check_conductances(&self) -> Result<(), ThermalError> {
        if all_finite_nonnegative(&self.conductance) {
            return Ok(());
        }
        for (k, h) in self.conductance.iter().enumerate() {
            if !(h.is_finite() && *h >= 0.0) {
                return Err(ThermalError::invalid(
                    format!("graph.conductance[{k}]"),
                    format!("must be finite and ≥ 0, got {h}"),
                ));
            }
        }
        Ok(())
    }
}

/// Whether every value is finite and ≥ 0, by one max of the bits per value:
/// as u64, exactly the values in [+0, +∞) lie below the bits of +∞ (a −0.0,
/// ≥ 0 but with the sign bit, gives false: the caller's value-by-value pass
/// then decides). No float classification in the loop.
pub(crate) fn all_finite_nonnegative(values: &[f64]) -> bool {
    values.iter().fold(0, |m: u64, v| m.max(v.to_bits())) < f64::INFINITY.to_bits()
}
