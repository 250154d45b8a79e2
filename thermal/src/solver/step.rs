//! One step of [`ThermalSolver`]: the temperature-dependent properties at
//! T⁽ⁿ⁾, the explicit limit, the integrator's advance and the step's balance.

use super::{LastMeta, ThermalSolver};
use crate::error::ThermalError;
use crate::graph::ConductanceGraph;
use crate::integrator::{StepProblem, explicit_limit};
use crate::report::{BalanceInput, StepReport, fill_balance};
use crate::system::StepData;

impl ThermalSolver {
    /// The explicit limit min_i C_i / Σ_j H_ij for `graph` at the current
    /// temperatures, and the particle that sets it.
    pub fn explicit_limit(
        &mut self,
        graph: &ConductanceGraph,
    ) -> Result<(f64, usize), ThermalError> {
        self.check_graph(graph)?;
        self.evaluate_properties(graph)?;
        let h = if self.temperature_dependent {
            &self.conductance[..]
        } else {
            graph.conductances()
        };
        Ok(explicit_limit(
            graph.pairs(),
            h,
            &self.capacity,
            &self.unknowns,
            &mut self.limit_buffer,
        ))
    }

    /// "N particles", or "N + W nodes (N particles, W walls)".
    fn nodes_in_words(&self) -> String {
        let (n, w) = (self.particles, self.node_count() - self.particles);
        if w == 0 {
            format!("{n} particles")
        } else {
            format!("{} nodes ({n} particles, {w} walls)", n + w)
        }
    }

    fn check_graph(&self, graph: &ConductanceGraph) -> Result<(), ThermalError> {
        if graph.particle_count() != self.node_count() {
            let over = if self.node_count() == self.particles {
                "particles"
            } else {
                "nodes"
            };
            return Err(ThermalError::invalid(
                "graph",
                format!(
                    "is over {} {over}, the solver has {}",
                    graph.particle_count(),
                    self.nodes_in_words()
                ),
            ));
        }
        graph.check_conductances()
    }

    /// C_i and the effective conductances at T⁽ⁿ⁾ (only with T-dependence).
    fn evaluate_properties(&mut self, graph: &ConductanceGraph) -> Result<(), ThermalError> {
        if !self.temperature_dependent {
            return Ok(());
        }
        // a wall has no capacity and conducts as an isothermal body
        for i in 0..self.particles {
            let m = self.material[i] as usize;
            let mat = &self.materials[m];
            let t = self.temperature[i];
            let fc = mat.capacity_factor(t);
            let fk = mat.conductivity_factor(t);
            if fc.is_nan() || fc <= 0.0 {
                return Err(ThermalError::invalid(
                    format!("material[{m}].temperature_dependence.heat_capacity_slope"),
                    format!("gives c ≤ 0 at particle {i}'s temperature {t} K"),
                ));
            }
            if fk.is_nan() || fk <= 0.0 {
                return Err(ThermalError::invalid(
                    format!("material[{m}].temperature_dependence.conductivity_slope"),
                    format!("gives k ≤ 0 at particle {i}'s temperature {t} K"),
                ));
            }
            self.capacity[i] = self.base_capacity[i] * fc;
            self.k_factor[i] = fk;
        }
        self.conductance.resize(graph.len(), 0.0);
        for ((h, &[i, j]), &h0) in self
            .conductance
            .iter_mut()
            .zip(graph.pairs())
            .zip(graph.conductances())
        {
            let (i, j) = (i as usize, j as usize);
            let walls = (i >= self.particles, j >= self.particles);
            if walls.0 || walls.1 {
                // H = the particle's own constriction: k_i(T)/k_i
                *h = h0 * self.k_factor[if walls.0 { j } else { i }];
                continue;
            }
            let ki = self.materials[self.material[i] as usize].conductivity;
            let kj = self.materials[self.material[j] as usize].conductivity;
            let (fi, fj) = (self.k_factor[i], self.k_factor[j]);
            // k̄(T)/k̄₀ = f_i f_j (k_i + k_j)/(k_i f_i + k_j f_j).
            *h = h0 * fi * fj * (ki + kj) / (ki * fi + kj * fj);
        }
        Ok(())
    }

    /// Advances the temperatures by `dt` (s) on `graph`, with `heat[i]` the
    /// energy (J) released into node i over the step (one entry per node). On error the state
    /// is unchanged. Cost: O(pairs + N) plus the linear solve of an implicit
    /// integrator; no allocation unless the graph's pattern changed.
    pub fn step(
        &mut self,
        dt: f64,
        graph: &ConductanceGraph,
        heat: &[f64],
    ) -> Result<StepReport, ThermalError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ThermalError::invalid(
                "step",
                format!("Δt must be finite and > 0, got {dt}"),
            ));
        }
        let n = self.node_count();
        if heat.len() != n {
            return Err(ThermalError::invalid(
                "heat",
                format!("has {} entries for {}", heat.len(), self.nodes_in_words()),
            ));
        }
        if let Some(i) = heat.iter().position(|q| !q.is_finite()) {
            return Err(ThermalError::invalid(
                format!("heat[{i}]"),
                format!("must be finite, got {}", heat[i]),
            ));
        }
        self.check_graph(graph)?;
        // C_i and H_ij at T⁽ⁿ⁾ (C_i already is: it is refreshed after each step,
        // so a refusal here leaves it as it was).
        self.evaluate_properties(graph)?;
        for ((e, q), p) in self.energy.iter_mut().zip(heat).zip(&self.flux_power) {
            *e = q + p * dt;
        }
        self.next.copy_from_slice(&self.temperature);
        for g in &self.imposed {
            for &i in &g.particles {
                self.target[i as usize] = g.value;
                self.next[i as usize] = g.value;
            }
        }
        let conductance = if self.temperature_dependent {
            &self.conductance[..]
        } else {
            graph.conductances()
        };
        let theta = self.integrator.theta();
        let problem = StepProblem {
            data: StepData {
                dt,
                theta,
                conductance,
                capacity: &self.capacity,
                energy: &self.energy,
                temperature: &self.temperature,
                next: &self.target,
            },
            graph,
            unknowns: &self.unknowns,
            dimension: self.dimension,
            positions: self.positions.as_deref(),
        };
        let advance = self.integrator.advance(&problem, &mut self.next)?;
        let mut report = StepReport {
            dt,
            solver: advance.solve.used,
            cg_iterations: advance.solve.iterations,
            cg_relative_residual: advance.solve.relative_residual,
            symbolic_factorised: advance.solve.symbolic,
            refactorised: advance.solve.numeric,
            energy_correction: advance.energy_correction,
            ..Default::default()
        };
        fill_balance(
            &mut report,
            &BalanceInput {
                dt,
                theta,
                pairs: graph.pairs(),
                conductance,
                capacity: &self.capacity,
                heat,
                flux_power: &self.flux_power,
                old: &self.temperature,
                new: &self.next,
                unknowns: &self.unknowns,
            },
            &mut self.balance_buffer,
        );
        self.last_conductance.clear();
        self.last_conductance.extend_from_slice(conductance);
        std::mem::swap(&mut self.temperature, &mut self.next);
        // T⁽ⁿ⁾ kept for `last_step` (the buffers swap, no allocation).
        std::mem::swap(&mut self.next, &mut self.last_old);
        self.last = Some(LastMeta {
            dt,
            theta,
            pattern_id: graph.pattern_id(),
        });
        if self.temperature_dependent {
            // Heat capacities at the new temperatures (a value ≤ 0 is refused
            // by the next step).
            for ((c, (&c0, &m)), &t) in self
                .capacity
                .iter_mut()
                .zip(self.base_capacity.iter().zip(&self.material))
                .zip(&self.temperature)
            {
                *c = c0 * self.materials[m as usize].capacity_factor(t);
            }
        }
        self.steps += 1;
        self.time += dt;
        Ok(report)
    }
}
