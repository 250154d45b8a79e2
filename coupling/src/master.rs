//! The coupling master (DESIGN.md §4): advances units by communication steps
//! and moves values between them along [`Connection`]s.
//!
//! The master holds no unit: the caller keeps them (and reads their own state
//! for output) and lends them to each call, in a fixed order. Everything is
//! exchanged through [`Unit::get_real`] / [`Unit::set_real`], so the same master
//! drives units in-process or behind a C ABI.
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
        let blocks = connections
            .iter()
            .map(|c| Some((contiguous(&c.outputs)?, contiguous(&c.inputs)?)))
            .collect();
        Ok(Master {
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

    /// Copies connection `k`: get from its source, set on its target (as
    /// blocks when both ends are contiguous).
    fn transfer(&mut self, units: &mut [&mut dyn SendUnit], k: usize) -> Result<(), MasterError> {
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
mod tests {
    use super::*;
    use crate::unit::{Call, LifeCycle, check_lengths, lookup};
    use crate::variable::{Causality, VariableBlock, Variables};

    /// A unit with one input u and one output y: each step adds u · h to a
    /// store s (y = s), or with `rate` it emits y = rate · h (a source).
    struct Toy {
        life: LifeCycle,
        variables: Variables,
        input: f64,
        store: f64,
        rate: Option<f64>,
        steps: Vec<(f64, f64, f64)>,
        /// Raised by a step whose input is above 3.5.
        warnings: Vec<String>,
        /// get/set calls that came as blocks.
        block_calls: std::cell::Cell<u32>,
    }

    impl Toy {
        fn new(rate: Option<f64>) -> Self {
            let var = |name: &str, r, causality| VariableBlock::scalar(name, r, causality, "J", "");
            Toy {
                life: LifeCycle::new(),
                variables: [
                    var("y", 0, Causality::Output),
                    var("u", 1, Causality::Input),
                ]
                .into_iter()
                .collect(),
                input: 0.0,
                store: 0.0,
                rate,
                steps: Vec::new(),
                warnings: Vec::new(),
                block_calls: Default::default(),
            }
        }
    }

    impl Unit for Toy {
        fn variables(&self) -> &Variables {
            &self.variables
        }
        fn setup_experiment(&mut self, _: f64, _: Option<f64>) -> Result<(), UnitError> {
            self.life.advance(Call::SetupExperiment)
        }
        fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
            self.life.advance(Call::EnterInitializationMode)
        }
        fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
            self.life.advance(Call::ExitInitializationMode)
        }
        fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError> {
            self.life.check(Call::GetReal)?;
            check_lengths(Call::GetReal, refs.len(), out.len())?;
            for (o, &r) in out.iter_mut().zip(refs) {
                lookup(&self.variables, r)?;
                *o = if r == 0 { self.store } else { self.input };
            }
            Ok(())
        }
        fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
            self.life.check(Call::SetReal)?;
            check_lengths(Call::SetReal, refs.len(), values.len())?;
            for (&r, &v) in refs.iter().zip(values) {
                self.life.check_settable(lookup(&self.variables, r)?)?;
                self.input = v;
            }
            Ok(())
        }
        fn get_real_block(
            &self,
            block: ReferenceBlock<'_>,
            out: &mut [f64],
        ) -> Result<(), UnitError> {
            self.block_calls.set(self.block_calls.get() + 1);
            self.get_real(block.refs(), out)
        }
        fn set_real_block(
            &mut self,
            block: ReferenceBlock<'_>,
            values: &[f64],
        ) -> Result<(), UnitError> {
            self.block_calls.set(self.block_calls.get() + 1);
            self.set_real(block.refs(), values)
        }
        fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
            self.life.advance(Call::DoStep)?;
            self.steps.push((t, h, self.input));
            if self.input > 3.5 {
                self.warnings
                    .push(format!("input {} at t = {t}", self.input));
            }
            match self.rate {
                Some(rate) => self.store = rate * (t + h),
                None => self.store += self.input,
            }
            Ok(())
        }
        fn terminate(&mut self) -> Result<(), UnitError> {
            self.life.advance(Call::Terminate)
        }
        fn take_warnings(&mut self) -> Vec<String> {
            std::mem::take(&mut self.warnings)
        }
    }

    fn run(scheme: Scheme, steps: usize) -> (Toy, Toy, Master) {
        let (mut source, mut sink) = (Toy::new(Some(2.0)), Toy::new(None));
        let mut m = Master::new(
            vec!["source".into(), "sink".into()],
            scheme,
            0.5,
            vec![Connection::block(0, 0, 1, 1, 1)],
        )
        .unwrap();
        m.initialise(&mut [&mut source, &mut sink], 1.0, None)
            .unwrap();
        for _ in 0..steps {
            m.do_step(&mut [&mut source, &mut sink]).unwrap();
        }
        (source, sink, m)
    }

    #[test]
    fn sequential_hands_over_this_steps_outputs() {
        let (source, sink, m) = run(Scheme::Sequential, 3);
        assert_eq!(m.steps(), 3);
        assert_eq!(m.time(), 2.5);
        let times: Vec<f64> = source.steps.iter().map(|s| s.0).collect();
        assert_eq!(times, [1.0, 1.5, 2.0]);
        // the sink sees y(t + h) of the same step: 2·1.5, 2·2, 2·2.5
        let inputs: Vec<f64> = sink.steps.iter().map(|s| s.2).collect();
        assert_eq!(inputs, [3.0, 4.0, 5.0]);
        assert_eq!(sink.store, 12.0);
    }

    #[test]
    fn contiguous_connections_go_as_blocks_and_others_as_lists() {
        let (source, sink, _) = run(Scheme::Sequential, 3);
        // initialisation and 3 steps: a get and a set each
        assert_eq!((source.block_calls.get(), sink.block_calls.get()), (4, 4));
        // y twice into u twice: not contiguous, the same values
        let (mut a, mut b) = (Toy::new(Some(2.0)), Toy::new(None));
        let twice = Connection {
            from: 0,
            outputs: vec![0, 0],
            to: 1,
            inputs: vec![1, 1],
        };
        let mut m = Master::new(
            vec!["source".into(), "sink".into()],
            Scheme::Sequential,
            0.5,
            vec![twice],
        )
        .unwrap();
        m.initialise(&mut [&mut a, &mut b], 1.0, None).unwrap();
        for _ in 0..3 {
            m.do_step(&mut [&mut a, &mut b]).unwrap();
        }
        assert_eq!((a.block_calls.get(), b.block_calls.get()), (0, 0));
        assert_eq!(b.steps, sink.steps);
    }

    #[test]
    fn parallel_hands_over_the_outputs_of_the_step_before() {
        let (_, sink, _) = run(Scheme::Parallel, 3);
        // y at the start of each step: 0 (initial), 2·1.5, 2·2
        let inputs: Vec<f64> = sink.steps.iter().map(|s| s.2).collect();
        assert_eq!(inputs, [0.0, 3.0, 4.0]);
        assert_eq!(sink.store, 7.0);
    }

    #[test]
    fn warnings_are_collected_in_step_order_and_taken_once() {
        // sequential: the sink's inputs 3, 4, 5 warn at steps 2 and 3
        let (_, mut sink, mut m) = run(Scheme::Sequential, 3);
        let warning = |step, message: &str| UnitWarning {
            unit: "sink".into(),
            step,
            message: message.into(),
        };
        assert_eq!(
            m.take_warnings(),
            [
                warning(2, "input 4 at t = 1.5"),
                warning(3, "input 5 at t = 2")
            ]
        );
        assert_eq!(m.take_warnings(), []);
        // the units' own lists were emptied by the master
        assert!(sink.take_warnings().is_empty());
        // parallel: inputs 0, 3, 4: only the third step warns
        let (_, _, mut m) = run(Scheme::Parallel, 3);
        assert_eq!(m.take_warnings(), [warning(3, "input 4 at t = 2")]);
    }

    #[test]
    fn bad_settings_and_unit_errors_are_named() {
        let names = || vec!["a".to_string(), "b".to_string()];
        let e = Master::new(names(), Scheme::Sequential, 0.0, vec![]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the communication step must be finite and > 0, got 0"
        );
        let e = Master::new(
            names(),
            Scheme::Sequential,
            1.0,
            vec![Connection::block(0, 0, 2, 0, 1)],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "connection 0 joins unit 0 to unit 2, but there are 2 units"
        );
        let mut c = Connection::block(0, 0, 1, 1, 2);
        c.inputs.pop();
        let e = Master::new(names(), Scheme::Sequential, 1.0, vec![c]).unwrap_err();
        assert_eq!(e.to_string(), "connection 0 has 2 outputs but 1 inputs");
        // an output wired to an output: refused by the unit, named by the master
        let mut m = Master::new(
            names(),
            Scheme::Sequential,
            1.0,
            vec![Connection::block(0, 0, 1, 0, 1)],
        )
        .unwrap();
        let (mut a, mut b) = (Toy::new(Some(1.0)), Toy::new(None));
        let e = m.initialise(&mut [&mut a, &mut b], 0.0, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unit 'b': y (value reference 0) is output and cannot be set"
        );
        let e = m.do_step(&mut [&mut a]).unwrap_err();
        assert_eq!(e.to_string(), "1 units lent to a master of 2");
        // stepping before initialisation is refused by the unit's life cycle
        let mut m = Master::new(names(), Scheme::Parallel, 1.0, vec![]).unwrap();
        let e = m.do_step(&mut [&mut a, &mut b]).unwrap_err();
        assert!(
            e.to_string().contains("fmi2DoStep is not allowed in state"),
            "{e}"
        );
    }
}
