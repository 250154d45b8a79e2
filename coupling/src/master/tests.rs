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
    fn get_real_block(&self, block: ReferenceBlock<'_>, out: &mut [f64]) -> Result<(), UnitError> {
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
