use super::*;
use crate::PairView;
use crate::unit::{Call, LifeCycle, check_lengths, lookup};
use crate::variable::{Causality, VariableBlock, Variables};
use std::cell::Cell;

/// The slots P of a Toy's pair list, whose block (pair_count and four
/// columns, [`PairView`]) is an output from `PAIRS_OUT` and an input from
/// `PAIRS_IN`.
const P: usize = 3;
const PAIRS_OUT: u32 = 10;
const PAIRS_IN: u32 = 30;
const PAIR_BLOCK: usize = 1 + 4 * P;

/// The pair list a Toy emits after `n` steps: 2, 3, 1, 0, 3, 2, … pairs (it
/// grows, shrinks, empties and fills up), ids and values changing each step.
struct Pairs {
    i: Vec<u32>,
    j: Vec<u32>,
    radius: Vec<f64>,
    length: Vec<f64>,
}

impl Pairs {
    fn after(n: usize) -> Self {
        let m = [2, 3, 1, 0, 3, 2][n % 6];
        Pairs {
            i: (0..m).map(|k| ((n + k) % 5) as u32).collect(),
            j: (0..m).map(|k| ((n + 2 * k + 1) % 7) as u32).collect(),
            radius: (0..m).map(|k| (k + 1) as f64 / (n + 3) as f64).collect(),
            length: (0..m).map(|k| ((n + k) as f64 + 0.5).sqrt()).collect(),
        }
    }

    fn view(&self) -> PairView<'_> {
        PairView {
            capacity: P,
            i: &self.i,
            j: &self.j,
            radius: &self.radius,
            length: &self.length,
        }
    }
}

/// A unit with one input u and one output y: each step adds u · h to a
/// store s (y = s), or with `rate` it emits y = rate · h (a source). It also
/// emits a pair list ([`Pairs::after`] its steps) and takes one, offering the
/// pair block ([`Unit::get_pair_block`], [`Unit::set_pair_block`]) for its
/// first `offers` calls of them.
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
    block_calls: Cell<u32>,
    pairs: Pairs,
    /// The values of the pair inputs.
    pairs_in: Vec<f64>,
    /// The pair inputs at the end of initialisation and at each step.
    pairs_seen: Vec<Vec<f64>>,
    offers: usize,
    /// get/set_pair_block calls, accepted or not.
    pair_calls: Cell<usize>,
}

impl Toy {
    fn new(rate: Option<f64>) -> Self {
        let var = |name: &str, r, causality| VariableBlock::scalar(name, r, causality, "J", "");
        Toy {
            life: LifeCycle::new(),
            variables: [
                var("y", 0, Causality::Output),
                var("u", 1, Causality::Input),
                VariableBlock::array("pairs", PAIRS_OUT, PAIR_BLOCK, Causality::Output, "", ""),
                VariableBlock::array("pairs_in", PAIRS_IN, PAIR_BLOCK, Causality::Input, "", ""),
            ]
            .into_iter()
            .collect(),
            input: 0.0,
            store: 0.0,
            rate,
            steps: Vec::new(),
            warnings: Vec::new(),
            block_calls: Default::default(),
            pairs: Pairs::after(0),
            pairs_in: vec![0.0; PAIR_BLOCK],
            pairs_seen: Vec::new(),
            offers: 0,
            pair_calls: Default::default(),
        }
    }

    /// Whether this get/set_pair_block call is one of the first `offers`
    /// (counted).
    fn offer(&self) -> bool {
        let n = self.pair_calls.get();
        self.pair_calls.set(n + 1);
        n < self.offers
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
        self.pairs_seen.push(self.pairs_in.clone());
        self.life.advance(Call::ExitInitializationMode)
    }
    fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError> {
        self.life.check(Call::GetReal)?;
        check_lengths(Call::GetReal, refs.len(), out.len())?;
        let pairs = self.pairs.view().values();
        for (o, &r) in out.iter_mut().zip(refs) {
            lookup(&self.variables, r)?;
            *o = match r {
                0 => self.store,
                1 => self.input,
                PAIRS_IN.. => self.pairs_in[(r - PAIRS_IN) as usize],
                _ => pairs[(r - PAIRS_OUT) as usize],
            };
        }
        Ok(())
    }
    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, refs.len(), values.len())?;
        for (&r, &v) in refs.iter().zip(values) {
            self.life.check_settable(lookup(&self.variables, r)?)?;
            match r {
                PAIRS_IN.. => self.pairs_in[(r - PAIRS_IN) as usize] = v,
                _ => self.input = v,
            }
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
    fn get_pair_block(&self, block: ReferenceBlock<'_>) -> Result<Option<PairView<'_>>, UnitError> {
        self.life.check(Call::GetReal)?;
        let whole = block.first() == PAIRS_OUT && block.len() == PAIR_BLOCK;
        Ok((self.offer() && whole).then(|| self.pairs.view()))
    }
    fn set_pair_block(
        &mut self,
        block: ReferenceBlock<'_>,
        pairs: PairView<'_>,
    ) -> Result<bool, UnitError> {
        self.life.check(Call::SetReal)?;
        let whole = block.first() == PAIRS_IN && block.len() == pairs.block_len();
        let taken = self.offer() && whole;
        if taken {
            self.pairs_in = pairs.values();
        }
        Ok(taken)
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
        self.pairs = Pairs::after(self.steps.len());
        self.pairs_seen.push(self.pairs_in.clone());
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

/// Steps in the pair-list runs: the list grows, shrinks, empties and fills.
const PAIR_STEPS: usize = 6;

/// A source and a sink joined by their pair lists only, offering the pair
/// block for their first `offers` calls, after initialisation and
/// `PAIR_STEPS` steps.
fn run_pairs(scheme: Scheme, offers: [usize; 2]) -> (Toy, Toy) {
    let (mut source, mut sink) = (Toy::new(Some(2.0)), Toy::new(None));
    (source.offers, sink.offers) = (offers[0], offers[1]);
    let pairs = Connection::block(0, PAIRS_OUT, 1, PAIRS_IN, PAIR_BLOCK);
    let names = vec!["source".into(), "sink".into()];
    let mut m = Master::new(names, scheme, 0.5, vec![pairs]).unwrap();
    m.initialise(&mut [&mut source, &mut sink], 0.0, None)
        .unwrap();
    for _ in 0..PAIR_STEPS {
        m.do_step(&mut [&mut source, &mut sink]).unwrap();
    }
    (source, sink)
}

fn bits(seen: &[Vec<f64>]) -> Vec<Vec<u64>> {
    seen.iter()
        .map(|v| v.iter().map(|x| x.to_bits()).collect())
        .collect()
}

/// The sink's pair inputs from units that never offer the pair block
/// (bitwise), checked against the lists the source emitted: at
/// initialisation its first; at step s (from 1) its list after s steps
/// (sequential) or s − 1 (parallel).
fn by_values(scheme: Scheme) -> Vec<Vec<u64>> {
    let (_, sink) = run_pairs(scheme, [0, 0]);
    let lag = (scheme == Scheme::Parallel) as usize;
    let emitted: Vec<Vec<f64>> = (0..=PAIR_STEPS)
        .map(|s| Pairs::after(s.saturating_sub(lag)).view().values())
        .collect();
    assert_eq!(bits(&sink.pairs_seen), bits(&emitted), "{scheme:?}");
    bits(&sink.pairs_seen)
}

const SCHEMES: [Scheme; 2] = [Scheme::Sequential, Scheme::Parallel];

#[test]
fn a_target_declining_the_pair_block_gets_the_values_in_the_same_transfer() {
    for scheme in SCHEMES {
        // from the first call (initialisation) and from the third (step 2)
        for sink_offers in [0, 2] {
            let (_, sink) = run_pairs(scheme, [usize::MAX, sink_offers]);
            assert_eq!(
                bits(&sink.pairs_seen),
                by_values(scheme),
                "{scheme:?}, sink offers {sink_offers}"
            );
        }
    }
}

#[test]
fn a_source_declining_the_pair_block_gives_the_values_in_the_same_transfer() {
    for scheme in SCHEMES {
        for source_offers in [0, 2] {
            let (_, sink) = run_pairs(scheme, [source_offers, usize::MAX]);
            assert_eq!(
                bits(&sink.pairs_seen),
                by_values(scheme),
                "{scheme:?}, source offers {source_offers}"
            );
        }
    }
}

#[test]
fn the_pair_block_is_not_tried_again_after_a_refusal() {
    let transfers = 1 + PAIR_STEPS;
    let always = usize::MAX;
    // offers → pair-block calls of (source, sink), and the value-path calls
    // (get / set_real_block) of each: one per transfer not taken as a list
    for (offers, pair_calls) in [
        ([always, 0], (1, 1)),
        ([0, always], (1, 0)),
        ([always, 2], (3, 3)),
        ([2, always], (3, 2)),
    ] {
        for scheme in SCHEMES {
            let (source, sink) = run_pairs(scheme, offers);
            let by_value = (transfers - offers[0].min(offers[1])) as u32;
            assert_eq!(
                (source.pair_calls.get(), sink.pair_calls.get()),
                pair_calls,
                "{scheme:?}, offers {offers:?}"
            );
            assert_eq!(
                (source.block_calls.get(), sink.block_calls.get()),
                (by_value, by_value),
                "{scheme:?}, offers {offers:?}"
            );
        }
    }
}

#[test]
fn accepted_pair_blocks_go_as_pair_blocks_every_step() {
    for scheme in SCHEMES {
        let (source, sink) = run_pairs(scheme, [usize::MAX; 2]);
        let transfers = 1 + PAIR_STEPS;
        assert_eq!(
            (source.pair_calls.get(), sink.pair_calls.get()),
            (transfers, transfers)
        );
        assert_eq!((source.block_calls.get(), sink.block_calls.get()), (0, 0));
        assert_eq!(bits(&sink.pairs_seen), by_values(scheme), "{scheme:?}");
    }
}
