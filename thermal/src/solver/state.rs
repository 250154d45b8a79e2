//! The dynamic state of a [`ThermalSolver`] ([`ThermalState`]): what a unit saves and restores,
//! and the checkpoint a unit's failed explicit sub-step returns to.

use super::{Checkpoint, LastMeta, ThermalSolver, ThermalState};
use crate::error::RestoreError;

impl ThermalSolver {
    /// Copies the state (temperatures, capacities, progress) into `c`; no
    /// allocation once `c` has the size.
    pub(crate) fn checkpoint(&self, c: &mut Checkpoint) {
        c.temperature.clone_from(&self.temperature);
        c.capacity.clone_from(&self.capacity);
        c.steps = self.steps;
        c.time = self.time;
    }

    /// Returns to the state of `c` (valid for integrators that keep no state
    /// across steps, e.g. explicit Euler); forgets the last step.
    pub(crate) fn rollback(&mut self, c: &Checkpoint) {
        self.temperature.copy_from_slice(&c.temperature);
        self.capacity.copy_from_slice(&c.capacity);
        self.steps = c.steps;
        self.time = c.time;
        self.last = None;
    }

    /// A copy of the dynamic state (see [`ThermalState`]).
    pub fn state(&self) -> ThermalState {
        ThermalState {
            capacity: self.capacity.clone(),
            temperature: self.temperature.clone(),
            imposed: self.imposed.iter().map(|g| g.value).collect(),
            fluxes: self.fluxes.iter().map(|g| g.value).collect(),
            k_factor: self.k_factor.clone(),
            last_old: self.last_old.clone(),
            last_conductance: self.last_conductance.clone(),
            last: self.last.map(|m| (m.dt, m.theta)),
            steps: self.steps,
            time: self.time,
            integrator: self.integrator.save_state(),
        }
    }

    /// Returns to `state`, taken from a solver built from the same setup;
    /// `pattern_id` is the id the caller's graph now gives the pattern of the
    /// last step. Refuses a state whose sizes do not fit.
    pub fn restore(&mut self, state: ThermalState, pattern_id: u64) -> Result<(), RestoreError> {
        let n = self.node_count();
        if [
            state.capacity.len(),
            state.temperature.len(),
            state.k_factor.len(),
            state.last_old.len(),
        ] != [n; 4]
            || state.imposed.len() != self.imposed.len()
            || state.fluxes.len() != self.fluxes.len()
        {
            return Err(RestoreError::OtherScene { particles: n });
        }
        self.integrator
            .restore_state(&state.integrator, pattern_id)?;
        self.capacity = state.capacity;
        self.temperature = state.temperature;
        for (g, v) in self.imposed.iter_mut().zip(state.imposed) {
            g.value = v;
        }
        for (g, v) in self.fluxes.iter_mut().zip(state.fluxes) {
            g.value = v;
        }
        self.update_flux_power();
        self.k_factor = state.k_factor;
        self.last_old = state.last_old;
        self.last_conductance = state.last_conductance;
        self.last = state.last.map(|(dt, theta)| LastMeta {
            dt,
            theta,
            pattern_id,
        });
        self.steps = state.steps;
        self.time = state.time;
        Ok(())
    }
}
