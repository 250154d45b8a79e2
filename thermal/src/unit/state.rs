//! What [`grit_coupling::Unit::save_state`] of a [`ThermalUnit`] holds, and
//! its restore: the solver's state, the graph, the inputs and the outputs.

use super::ThermalUnit;
use crate::report::OscillationTally;
use crate::solver::ThermalState;
use grit_coupling::unit::{LifeCycle, UnitError};

/// What [`grit_coupling::Unit::save_state`] of a [`ThermalUnit`] holds.
#[derive(serde::Serialize, serde::Deserialize)]
struct UnitState {
    life: LifeCycle,
    time: f64,
    stop_time: Option<f64>,
    solver: ThermalState,
    graph_pairs: Vec<[u32; 2]>,
    graph_conductance: Vec<f64>,
    heat: Vec<f64>,
    radius: Vec<f64>,
    pair_count: f64,
    pair_i: Vec<f64>,
    pair_j: Vec<f64>,
    pair_radius: Vec<f64>,
    pair_length: Vec<f64>,
    heat_content: f64,
    balance_residual: f64,
    set_heat_in: Vec<f64>,
    reservoir_heat: Vec<f64>,
    pattern_changes: usize,
    sub_steps: u64,
    oscillation: OscillationTally,
}

impl ThermalUnit {
    pub(super) fn save(&self) -> Result<Vec<u8>, UnitError> {
        grit_coupling::state::encode(&UnitState {
            life: self.life,
            time: self.time,
            stop_time: self.stop_time,
            solver: self.solver.state(),
            graph_pairs: self.graph.pairs().to_vec(),
            graph_conductance: self.graph.conductances().to_vec(),
            heat: self.heat.clone(),
            radius: self.radius.clone(),
            pair_count: self.pair_count,
            pair_i: self.pair_i.clone(),
            pair_j: self.pair_j.clone(),
            pair_radius: self.pair_radius.clone(),
            pair_length: self.pair_length.clone(),
            heat_content: self.heat_content,
            balance_residual: self.balance_residual,
            set_heat_in: self.set_heat_in.clone(),
            reservoir_heat: self.reservoir_heat.clone(),
            pattern_changes: self.pattern_changes,
            sub_steps: self.sub_steps,
            oscillation: self.oscillation,
        })
        .map_err(UnitError::from)
    }

    pub(super) fn restore(&mut self, state: &[u8]) -> Result<(), UnitError> {
        let s: UnitState = grit_coupling::state::decode(state)?;
        let (n, p) = (self.heat.len(), self.pair_capacity());
        if [s.heat.len(), s.radius.len()] != [n; 2]
            || [
                s.pair_i.len(),
                s.pair_j.len(),
                s.pair_radius.len(),
                s.pair_length.len(),
            ] != [p; 4]
            || s.set_heat_in.len() != self.set_heat_in.len()
            || s.reservoir_heat.len() != self.reservoir_heat.len()
            || s.graph_conductance.len() != s.graph_pairs.len()
        {
            return Err(UnitError::State(
                "the state is of another thermal unit (particle, pair or set counts)".into(),
            ));
        }
        let mut graph = self.graph.clone();
        graph
            .set_pattern(s.graph_pairs.iter().map(|&[i, j]| (i as usize, j as usize)))
            .map_err(|e| UnitError::State(e.to_string()))?;
        graph
            .conductances_mut()
            .copy_from_slice(&s.graph_conductance);
        self.solver
            .restore(s.solver, graph.pattern_id())
            .map_err(|e| UnitError::State(e.to_string()))?;
        self.graph = graph;
        self.life = s.life;
        self.time = s.time;
        self.stop_time = s.stop_time;
        self.heat = s.heat;
        self.radius = s.radius;
        self.pair_count = s.pair_count;
        self.pair_i = s.pair_i;
        self.pair_j = s.pair_j;
        self.pair_radius = s.pair_radius;
        self.pair_length = s.pair_length;
        self.pairs_set_by_value();
        self.heat_content = s.heat_content;
        self.balance_residual = s.balance_residual;
        self.set_heat_in = s.set_heat_in;
        self.reservoir_heat = s.reservoir_heat;
        self.pattern_changes = s.pattern_changes;
        self.sub_steps = s.sub_steps;
        self.oscillation = s.oscillation;
        self.warnings.clear();
        Ok(())
    }
}
