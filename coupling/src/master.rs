//! The coupling master (DESIGN.md §4): advances units by communication steps
//! and moves values between them along [`Connection`]s.
//!
//! The master holds no unit: the caller keeps them (and reads their own state
//! for output) and lends them to each call, in a fixed order. Everything is
//! exchanged through [`Unit::get_real`] / [`Unit::set_real`] (as blocks when
//! contiguous), so the same master drives units in-process or behind a C ABI;
//! two units that both hold a pair list hand it over as such
//! ([`Unit::get_pair_block`]), with the same values.
//!
//! * [`Scheme::Sequential`] (Gauss–Seidel): unit k receives its inputs from the
//!   current outputs of the others just before it steps, so a unit later in
//!   the order sees the outputs of this very step from the earlier ones.
//! * [`Scheme::Parallel`] (Jacobi): every input is set from the outputs at the
//!   start of the step, then all units step at the same time (rayon tasks of
//!   the current pool).
//!
//! Cost per communication step: the units' steps plus O(Σ connection widths)
//! copies; no allocation.

use crate::unit::{ReferenceBlock, Unit, UnitError, contiguous};
use rayon::prelude::*;
use thiserror::Error;

/// A unit the master can step on any thread.
pub trait SendUnit: Unit + Send {}
impl<T: Unit + Send> SendUnit for T {}

/// How the units are advanced within a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Gauss–Seidel: in order, each unit with the latest outputs of the others.
    #[default]
    Sequential,
    /// Jacobi: all units from the outputs at the start of the step, concurrently.
    Parallel,
}

impl Scheme {
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Sequential => "sequential",
            Scheme::Parallel => "parallel",
        }
    }
}

/// Outputs `outputs` of unit `from` feed inputs `inputs` of unit `to`
/// (`outputs[k]` → `inputs[k]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub from: usize,
    pub outputs: Vec<u32>,
    pub to: usize,
    pub inputs: Vec<u32>,
}

impl Connection {
    /// `count` contiguous references from `first_output` of `from` to
    /// `count` contiguous references from `first_input` of `to`.
    pub fn block(
        from: usize,
        first_output: u32,
        to: usize,
        first_input: u32,
        count: usize,
    ) -> Self {
        Connection {
            from,
            outputs: (0..count as u32).map(|k| first_output + k).collect(),
            to,
            inputs: (0..count as u32).map(|k| first_input + k).collect(),
        }
    }
}

/// A warning a unit raised in a communication step ([`Unit::take_warnings`]).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitWarning {
    /// The unit's name, as given to [`Master::new`].
    pub unit: String,
    /// Communication steps done when it was raised (1 for the first step).
    pub step: u64,
    pub message: String,
}

/// Why the master stopped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MasterError {
    #[error("{0}")]
    Invalid(String),
    #[error("unit '{unit}': {error}")]
    Unit { unit: String, error: UnitError },
}

/// The master's settings and exchange buffers.
#[derive(Debug, Clone)]
pub struct Master {
    names: Vec<String>,
    scheme: Scheme,
    step: f64,
    start: f64,
    steps: u64,
    connections: Vec<Connection>,
    /// Per connection, the first output and input when both are contiguous
    /// blocks (the usual case): exchanged by [`Unit::get_real_block`].
    blocks: Vec<Option<(u32, u32)>>,
    /// Per connection, whether its two units may exchange it as a pair list
    /// ([`Unit::get_pair_block`]); false from the first refusal on.
    pair_lists: Vec<bool>,
    buffers: Vec<Vec<f64>>,
    /// Warnings of the units not yet taken, in step and unit order.
    warnings: Vec<UnitWarning>,
}

impl Master {
    /// A master for units named `names` (in the order they are lent to each
    /// call), communication step `step`, and the connections between them.
    pub fn new(
        names: Vec<String>,
        scheme: Scheme,
        step: f64,
        connections: Vec<Connection>,
    ) -> Result<Self, MasterError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(MasterError::Invalid(format!(
                "the communication step must be finite and > 0, got {step}"
            )));
        }
        for (k, c) in connections.iter().enumerate() {
            if c.from >= names.len() || c.to >= names.len() {
                return Err(MasterError::Invalid(format!(
                    "connection {k} joins unit {} to unit {}, but there are {} units",
                    c.from,
                    c.to,
                    names.len()
                )));
            }
            if c.from == c.to {
                return Err(MasterError::Invalid(format!(
                    "connection {k} joins unit '{}' to itself",
                    names[c.from]
                )));
            }
            if c.outputs.len() != c.inputs.len() {
                return Err(MasterError::Invalid(format!(
                    "connection {k} has {} outputs but {} inputs",
                    c.outputs.len(),
                    c.inputs.len()
                )));
            }
        }
        let buffers = connections
            .iter()
            .map(|c| vec![0.0; c.outputs.len()])
            .collect();
        let blocks: Vec<Option<(u32, u32)>> = connections
            .iter()
            .map(|c| Some((contiguous(&c.outputs)?, contiguous(&c.inputs)?)))
            .collect();
        Ok(Master {
            pair_lists: blocks.iter().map(Option::is_some).collect(),
            names,
            scheme,
            step,
            start: 0.0,
            steps: 0,
            connections,
            blocks,
            buffers,
            warnings: Vec::new(),
        })
    }

    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The communication step h.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Communication steps done.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// What changes between communication steps: (start time, steps done).
    /// The exchange buffers are refilled at every transfer and hold nothing
    /// across steps.
    pub fn progress(&self) -> (f64, u64) {
        (self.start, self.steps)
    }

    /// Returns to a [`Self::progress`] of a master with the same settings.
    pub fn restore_progress(&mut self, (start, steps): (f64, u64)) {
        self.start = start;
        self.steps = steps;
    }

    /// A new communication step h from now on (a stage's): the steps count
    /// again from the time reached. `resumed`: the progress was restored
    /// from a state taken under this step, and is kept.
    pub fn set_step(&mut self, step: f64, resumed: bool) -> Result<(), MasterError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(MasterError::Invalid(format!(
                "the communication step must be finite and > 0, got {step}"
            )));
        }
        if step != self.step && !resumed {
            self.start = self.time();
            self.steps = 0;
        }
        self.step = step;
        Ok(())
    }

    /// Time at the end of the last communication step: start + steps · h.
    pub fn time(&self) -> f64 {
        self.start + self.steps as f64 * self.step
    }

    fn check_units(&self, units: &[&mut dyn SendUnit]) -> Result<(), MasterError> {
        if units.len() != self.names.len() {
            return Err(MasterError::Invalid(format!(
                "{} units lent to a master of {}",
                units.len(),
                self.names.len()
            )));
        }
        Ok(())
    }

    fn unit_error(&self, unit: usize) -> impl Fn(UnitError) -> MasterError + '_ {
        move |error| MasterError::Unit {
            unit: self.names[unit].clone(),
            error,
        }
    }

    /// Hands connection `k` over as a pair list when both units hold it so
    /// ([`Unit::get_pair_block`], [`Unit::set_pair_block`]); false: not done,
    /// and not tried again.
    fn transfer_pairs(
        &mut self,
        units: &mut [&mut dyn SendUnit],
        k: usize,
    ) -> Result<bool, MasterError> {
        let (Some((output, input)), true) = (self.blocks[k], self.pair_lists[k]) else {
            return Ok(false);
        };
        let c = &self.connections[k];
        let (from, to) = (c.from, c.to);
        // from ≠ to (checked by `new`): two distinct units
        let (source, target) = if from < to {
            let (a, b) = units.split_at_mut(to);
            (&*a[from], &mut *b[0])
        } else {
            let (a, b) = units.split_at_mut(from);
            (&*b[0], &mut *a[to])
        };
        let view = source
            .get_pair_block(ReferenceBlock::known(output, &c.outputs))
            .map_err(self.unit_error(from))?;
        let taken = match view {
            Some(view) if view.block_len() == c.inputs.len() => target
                .set_pair_block(ReferenceBlock::known(input, &c.inputs), view)
                .map_err(self.unit_error(to))?,
            _ => false,
        };
        self.pair_lists[k] = taken;
        Ok(taken)
    }

    /// Copies connection `k`: get from its source, set on its target (as a
    /// pair list or as blocks when both ends are contiguous).
    fn transfer(&mut self, units: &mut [&mut dyn SendUnit], k: usize) -> Result<(), MasterError> {
        if self.transfer_pairs(units, k)? {
            return Ok(());
        }
        let c = &self.connections[k];
        let (from, to) = (c.from, c.to);
        let mut buffer = std::mem::take(&mut self.buffers[k]);
        let get = match self.blocks[k] {
            Some((output, _)) => {
                units[from].get_real_block(ReferenceBlock::known(output, &c.outputs), &mut buffer)
            }
            None => units[from].get_real(&c.outputs, &mut buffer),
        };
        let result = get.map_err(self.unit_error(from)).and_then(|()| {
            match self.blocks[k] {
                Some((_, input)) => {
                    units[to].set_real_block(ReferenceBlock::known(input, &c.inputs), &buffer)
                }
                None => units[to].set_real(&c.inputs, &buffer),
            }
            .map_err(self.unit_error(to))
        });
        self.buffers[k] = buffer;
        result
    }

    fn transfer_into(
        &mut self,
        units: &mut [&mut dyn SendUnit],
        to: usize,
    ) -> Result<(), MasterError> {
        for k in 0..self.connections.len() {
            if self.connections[k].to == to {
                self.transfer(units, k)?;
            }
        }
        Ok(())
    }

    /// Sets up the experiment from `start` (to `stop`, if given), runs the
    /// initialisation mode with one exchange of every connection, in order,
    /// and leaves every unit in step mode.
    pub fn initialise(
        &mut self,
        units: &mut [&mut dyn SendUnit],
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), MasterError> {
        self.check_units(units)?;
        for (u, unit) in units.iter_mut().enumerate() {
            unit.setup_experiment(start, stop)
                .and_then(|()| unit.enter_initialization_mode())
                .map_err(self.unit_error(u))?;
        }
        for k in 0..self.connections.len() {
            self.transfer(units, k)?;
        }
        for (u, unit) in units.iter_mut().enumerate() {
            unit.exit_initialization_mode()
                .map_err(self.unit_error(u))?;
        }
        self.start = start;
        self.steps = 0;
        Ok(())
    }

    /// One communication step [t, t + h] of every unit, by the scheme.
    pub fn do_step(&mut self, units: &mut [&mut dyn SendUnit]) -> Result<(), MasterError> {
        self.check_units(units)?;
        let (t, h) = (self.time(), self.step);
        match self.scheme {
            Scheme::Sequential => {
                for u in 0..units.len() {
                    self.transfer_into(units, u)?;
                    units[u].do_step(t, h).map_err(self.unit_error(u))?;
                    self.collect_warnings(u, &mut *units[u]);
                }
            }
            Scheme::Parallel => {
                for k in 0..self.connections.len() {
                    self.transfer(units, k)?;
                }
                let results: Vec<Result<(), UnitError>> = units
                    .par_iter_mut()
                    .map(|unit| unit.do_step(t, h))
                    .collect();
                for (u, r) in results.into_iter().enumerate() {
                    r.map_err(self.unit_error(u))?;
                }
                for (u, unit) in units.iter_mut().enumerate() {
                    self.collect_warnings(u, &mut **unit);
                }
            }
        }
        self.steps += 1;
        Ok(())
    }

    /// The warnings the units raised since the last call, in step and unit
    /// order; a warning does not stop the run (fmi2Warning: the step
    /// succeeded).
    pub fn take_warnings(&mut self) -> Vec<UnitWarning> {
        std::mem::take(&mut self.warnings)
    }

    /// Moves the warnings of unit `u`'s last step into the master's list.
    fn collect_warnings(&mut self, u: usize, unit: &mut dyn SendUnit) {
        for message in unit.take_warnings() {
            self.warnings.push(UnitWarning {
                unit: self.names[u].clone(),
                step: self.steps + 1,
                message,
            });
        }
    }

    /// Terminates every unit.
    pub fn terminate(&mut self, units: &mut [&mut dyn SendUnit]) -> Result<(), MasterError> {
        self.check_units(units)?;
        for (u, unit) in units.iter_mut().enumerate() {
            unit.terminate().map_err(self.unit_error(u))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
