//! The thermal solver as a co-simulation unit (docs/coupling.md, "Thermal
//! unit"). N particles, pair capacity P, M monitored sets, G imposed groups:
//!
//! | references            | name                   | causality | unit   |
//! |-----------------------|------------------------|-----------|--------|
//! | 0                     | `time`                 | output    | s      |
//! | 1 + 0N .. 1N          | `T[1..N]`              | output    | K      |
//! | 1 + 1N .. 2N          | `heat[1..N]`           | input     | energy |
//! | 1 + 2N .. 3N          | `radius[1..N]`         | input     | length |
//! | 1 + 3N                | `pair_count`           | input     | 1      |
//! | 2 + 3N + 0P ..        | `pair_i[1..P]`         | input     | 1      |
//! | 2 + 3N + 1P ..        | `pair_j[1..P]`         | input     | 1      |
//! | 2 + 3N + 2P ..        | `pair_radius[1..P]`    | input     | length |
//! | 2 + 3N + 3P .. +4P    | `pair_length[1..P]`    | input     | length |
//! | 2 + 3N + 4P           | `heat_content`         | output    | energy |
//! | 3 + 3N + 4P           | `balance_residual`     | output    | energy |
//! | 4 + 3N + 4P .. +M     | `set_heat_in[1..M]`    | output    | energy |
//! | 4 + 3N + 4P + M .. +G | `reservoir_heat[1..G]` | output    | energy |
//! | 4 + 3N + 4P + M + G .. +7 | `maximum_principle.steps`, `.oscillating_steps`, `.first_oscillating_step`, `.worst_violations`, `.worst_excess`, `.worst_reversals`, `.worst_reversal` | output | 1 or K |
//!
//! The last seven are [`OscillationTally`] since the start
//! ([`OscillationTally::OUTPUTS`]). The step that first oscillates raises one
//! warning ([`OscillationTally::warning`], through [`Unit::take_warnings`]);
//! later oscillating steps are only counted.
//!
//! Each step turns the pair list into the conductance graph (contact,
//! `pair_length` = 0: 3D H = 2 k̄ a, 2D the disc law; bond: H = k̄ A_b / L_b,
//! A_b = π r_b² in 3D, 2 r_b in 2D) and advances the solver over the
//! communication step h: one step of an implicit integrator, or
//! k = ⌈h / Δt_max⌉ explicit Euler sub-steps of h/k with heat/k each
//! ([`explicit_sub_steps`]). A refused step leaves the state as it was (a
//! refused later explicit sub-step rolls the earlier ones back).

use crate::conductance::{
    bond_conductance, contact_conductance, disc_contact_conductance, mixed_conductivity,
};
use crate::error::SetupError;
use crate::graph::ConductanceGraph;
use crate::report::{LastStep, OscillationTally, StepReport};
use crate::setup::{IntegratorKind, ThermalSetup};
use crate::solver::{Checkpoint, ThermalSolver, ThermalState};
use grit_coupling::unit::{
    Call, LifeCycle, ReferenceTable, Unit, UnitError, check_interval, check_lengths, check_step,
};
use grit_coupling::{Causality, Variable};

/// The most explicit sub-steps one communication step may take.
pub const MAX_SUB_STEPS: u64 = 1_000_000;

/// Value reference of the `time` output.
pub const TIME_REFERENCE: u32 = 0;

/// A block of variables of [`ThermalUnit`] (per particle, per pair, per set or per group).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    Temperature,
    Heat,
    Radius,
    PairI,
    PairJ,
    PairRadius,
    PairLength,
    SetHeatIn,
    ReservoirHeat,
    /// The seven `maximum_principle.*` outputs, in the order of
    /// [`OscillationTally::OUTPUTS`].
    MaximumPrinciple,
}

/// A single variable of [`ThermalUnit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    Time,
    PairCount,
    HeatContent,
    BalanceResidual,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Scalar(Scalar),
    Block(Block, usize),
}

/// Number of explicit sub-steps of a communication step `step` under the
/// explicit limit `limit`: k = ⌈h / limit⌉, corrected for round-off to the
/// least k with h/k ≤ limit in floating point (1 when h ≤ limit or the limit
/// is infinite; `u64::MAX` when h / limit ≥ 2⁵²).
pub fn explicit_sub_steps(step: f64, limit: f64) -> u64 {
    let ratio = step / limit;
    if ratio.is_nan() || ratio <= 1.0 {
        return 1;
    }
    if ratio >= (1u64 << 52) as f64 {
        return u64::MAX;
    }
    let mut k = ratio.ceil() as u64;
    while k > 1 && step / (k - 1) as f64 <= limit {
        k -= 1;
    }
    while step / k as f64 > limit {
        k += 1;
    }
    k
}

/// Number of the `maximum_principle.*` outputs.
const MAXIMUM_PRINCIPLE_OUTPUTS: u32 = OscillationTally::OUTPUTS.len() as u32;

/// Sizes of the layout.
#[derive(Debug, Clone, Copy)]
struct Layout {
    n: u32,
    p: u32,
    m: u32,
    g: u32,
}

impl Layout {
    fn first(&self, block: Block) -> (u32, u32) {
        let Layout { n, p, m, g } = *self;
        let pairs = 2 + 3 * n;
        let outputs = 4 + 3 * n + 4 * p;
        match block {
            Block::Temperature => (1, n),
            Block::Heat => (1 + n, n),
            Block::Radius => (1 + 2 * n, n),
            Block::PairI => (pairs, p),
            Block::PairJ => (pairs + p, p),
            Block::PairRadius => (pairs + 2 * p, p),
            Block::PairLength => (pairs + 3 * p, p),
            Block::SetHeatIn => (outputs, m),
            Block::ReservoirHeat => (outputs + m, g),
            Block::MaximumPrinciple => (outputs + m + g, MAXIMUM_PRINCIPLE_OUTPUTS),
        }
    }

    fn scalar(&self, s: Scalar) -> u32 {
        let Layout { n, p, .. } = *self;
        match s {
            Scalar::Time => TIME_REFERENCE,
            Scalar::PairCount => 1 + 3 * n,
            Scalar::HeatContent => 2 + 3 * n + 4 * p,
            Scalar::BalanceResidual => 3 + 3 * n + 4 * p,
        }
    }

    fn len(&self) -> u32 {
        4 + 3 * self.n + 4 * self.p + self.m + self.g + MAXIMUM_PRINCIPLE_OUTPUTS
    }

    const BLOCKS: [Block; 10] = [
        Block::Temperature,
        Block::Heat,
        Block::Radius,
        Block::PairI,
        Block::PairJ,
        Block::PairRadius,
        Block::PairLength,
        Block::SetHeatIn,
        Block::ReservoirHeat,
        Block::MaximumPrinciple,
    ];
    const SCALARS: [Scalar; 4] = [
        Scalar::Time,
        Scalar::PairCount,
        Scalar::HeatContent,
        Scalar::BalanceResidual,
    ];

    fn locate(&self, r: u32) -> Option<Slot> {
        if let Some(&s) = Self::SCALARS.iter().find(|&&s| self.scalar(s) == r) {
            return Some(Slot::Scalar(s));
        }
        Self::BLOCKS.iter().find_map(|&b| {
            let (first, count) = self.first(b);
            (r >= first && r - first < count).then(|| Slot::Block(b, (r - first) as usize))
        })
    }
}

/// A [`ThermalSolver`] behind the [`Unit`] interface, fed by the pair list of
/// docs/coupling.md. `Send`: the master may step it on another thread.
pub struct ThermalUnit {
    solver: ThermalSolver,
    /// Causality per value reference, for the checks of get/set.
    references: ReferenceTable,
    graph: ConductanceGraph,
    /// Threads of the pool an exported instance runs in (1 unless set).
    threads: usize,
    life: LifeCycle,
    variables: Vec<Variable>,
    layout: Layout,
    dimension: usize,
    /// Explicit Euler: sub-steps under the limit.
    explicit: bool,
    /// Reference conductivity k of each particle's material (W/(m·K)).
    conductivity: Vec<f64>,
    /// Sets each particle belongs to, CSR: monitored sets 0..M, then groups M..M+G.
    member_start: Vec<u32>,
    member_of: Vec<u32>,
    /// Particles of each imposed group.
    groups: Vec<Vec<u32>>,
    names: Vec<String>,
    time: f64,
    stop_time: Option<f64>,
    // Inputs.
    heat: Vec<f64>,
    radius: Vec<f64>,
    pair_count: f64,
    pair_i: Vec<f64>,
    pair_j: Vec<f64>,
    pair_radius: Vec<f64>,
    pair_length: Vec<f64>,
    // Outputs besides T.
    heat_content: f64,
    balance_residual: f64,
    set_heat_in: Vec<f64>,
    reservoir_heat: Vec<f64>,
    // Reused buffers and counters.
    pairs: Vec<[u32; 2]>,
    sub_heat: Vec<f64>,
    flows: Vec<f64>,
    checkpoint: Checkpoint,
    pattern_changes: usize,
    sub_steps: u64,
    /// Maximum-principle violations of the solver steps since the start.
    oscillation: OscillationTally,
    /// Warnings of the last step, until taken ([`Unit::take_warnings`]).
    warnings: Vec<String>,
}

/// What [`Unit::save_state`] of a [`ThermalUnit`] holds.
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

fn step_failed(message: impl Into<String>) -> UnitError {
    UnitError::StepFailed(message.into())
}

impl ThermalUnit {
    /// The same unit, to run in a pool of `threads` threads when exported
    /// (results do not depend on it).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.max(1);
        self
    }

    /// Threads of the pool an exported instance runs in.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Wraps the solver of `setup`. `pair_capacity` is P; `monitored` are named
    /// particle sets (0-based indices) whose boundary heat is reported;
    /// `length` and `energy` are the unit labels (e.g. "m" and "J").
    pub fn new(
        setup: ThermalSetup,
        pair_capacity: usize,
        monitored: Vec<(String, Vec<usize>)>,
        length: &str,
        energy: &str,
    ) -> Result<Self, SetupError> {
        setup.validate()?;
        let n = setup.particle_count();
        let total =
            4 + 3 * n as u128 + 4 * pair_capacity as u128 + MAXIMUM_PRINCIPLE_OUTPUTS as u128;
        let total = total + monitored.len() as u128 + setup.imposed_temperature.len() as u128;
        if total > u32::MAX as u128 {
            return Err(SetupError::invalid(
                "coupling.pair_capacity",
                format!(
                    "{pair_capacity} pairs give {total} value references, above the limit of {}",
                    u32::MAX
                ),
            ));
        }
        let mut names: Vec<String> = Vec::with_capacity(monitored.len());
        let mut sets: Vec<Vec<u32>> = Vec::with_capacity(monitored.len());
        let mut seen = vec![usize::MAX; n];
        for (m, (name, particles)) in monitored.into_iter().enumerate() {
            if name.is_empty() {
                return Err(SetupError::invalid(
                    format!("monitored[{m}].name"),
                    "is empty",
                ));
            }
            if let Some(first) = names.iter().position(|x| *x == name) {
                return Err(SetupError::invalid(
                    format!("monitored[{m}].name"),
                    format!("'{name}' is also the name of monitored[{first}]"),
                ));
            }
            for (k, &i) in particles.iter().enumerate() {
                let key = || format!("monitored[{m}].particles[{k}]");
                if i >= n {
                    return Err(SetupError::invalid(
                        key(),
                        format!(
                            "set '{name}': index {i} is above the last particle {}",
                            n - 1
                        ),
                    ));
                }
                if seen[i] == m {
                    return Err(SetupError::invalid(
                        key(),
                        format!("set '{name}': particle {i} is listed twice"),
                    ));
                }
                seen[i] = m;
            }
            sets.push(particles.iter().map(|&i| i as u32).collect());
            names.push(name);
        }
        let groups: Vec<Vec<u32>> = setup
            .imposed_temperature
            .iter()
            .map(|g| g.particles.iter().map(|&i| i as u32).collect())
            .collect();
        // Memberships of each particle, CSR, sets in increasing order.
        let mut count = vec![0u32; n + 1];
        for &i in sets.iter().chain(&groups).flatten() {
            count[i as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut member_of = vec![0u32; count[n] as usize];
        let mut fill = count.clone();
        for (s, set) in sets.iter().chain(&groups).enumerate() {
            for &i in set {
                member_of[fill[i as usize] as usize] = s as u32;
                fill[i as usize] += 1;
            }
        }
        let conductivity: Vec<f64> = (0..n)
            .map(|i| setup.materials[setup.material.get(i).copied().unwrap_or(0)].conductivity)
            .collect();
        let dimension = setup.dimension;
        let explicit = setup.integrator == IntegratorKind::ExplicitEuler;
        let layout = Layout {
            n: n as u32,
            p: pair_capacity as u32,
            m: sets.len() as u32,
            g: groups.len() as u32,
        };
        let solver = ThermalSolver::new(setup)?;
        let variables = Self::describe(&layout, &names, length, energy);
        let mut unit = ThermalUnit {
            threads: 1,
            references: ReferenceTable::new(&variables).expect("references 0..len in order"),
            graph: ConductanceGraph::new(n),
            life: LifeCycle::new(),
            variables,
            layout,
            dimension,
            explicit,
            conductivity,
            member_start: count,
            member_of,
            names,
            time: 0.0,
            stop_time: None,
            heat: vec![0.0; n],
            radius: vec![0.0; n],
            pair_count: 0.0,
            pair_i: vec![0.0; pair_capacity],
            pair_j: vec![0.0; pair_capacity],
            pair_radius: vec![0.0; pair_capacity],
            pair_length: vec![0.0; pair_capacity],
            heat_content: solver.heat_content(),
            balance_residual: 0.0,
            set_heat_in: vec![0.0; sets.len()],
            reservoir_heat: vec![0.0; groups.len()],
            pairs: Vec::with_capacity(pair_capacity),
            sub_heat: vec![0.0; n],
            flows: vec![0.0; sets.len() + groups.len()],
            checkpoint: Checkpoint::default(),
            pattern_changes: 0,
            sub_steps: 0,
            oscillation: OscillationTally::default(),
            warnings: Vec::new(),
            groups,
            solver,
        };
        unit.solver.checkpoint(&mut unit.checkpoint);
        Ok(unit)
    }

    fn describe(layout: &Layout, names: &[String], length: &str, energy: &str) -> Vec<Variable> {
        let scalar = |s: Scalar, name: &str, causality, unit: &str, description: &str| Variable {
            name: name.into(),
            value_reference: layout.scalar(s),
            causality,
            unit: unit.into(),
            description: description.into(),
        };
        let block = |b: Block, name: &str, causality, unit: &str, description: &str| {
            let (first, count) = layout.first(b);
            let mut vars = Variable::block(name, first, count as usize, causality, unit);
            for v in &mut vars {
                v.description = description.into();
            }
            vars
        };
        use Causality::{Input, Output};
        let mut v = vec![scalar(
            Scalar::Time,
            "time",
            Output,
            "s",
            "time of the thermal unit",
        )];
        v.extend(block(
            Block::Temperature,
            "T",
            Output,
            "K",
            "particle temperature at the end of the last communication step",
        ));
        v.extend(block(
            Block::Heat,
            "heat",
            Input,
            energy,
            "energy released into the particle over the communication step",
        ));
        v.extend(block(
            Block::Radius,
            "radius",
            Input,
            length,
            "particle radius R (the 2D disc contact law)",
        ));
        v.push(scalar(
            Scalar::PairCount,
            "pair_count",
            Input,
            "1",
            "number of pairs in use, at most the pair capacity",
        ));
        v.extend(block(
            Block::PairI,
            "pair_i",
            Input,
            "1",
            "id of the pair's first particle (1-based)",
        ));
        v.extend(block(
            Block::PairJ,
            "pair_j",
            Input,
            "1",
            "id of the pair's second particle (1-based)",
        ));
        v.extend(block(
            Block::PairRadius,
            "pair_radius",
            Input,
            length,
            "contact radius a (0 if not touching), or the joint radius r_b",
        ));
        v.extend(block(
            Block::PairLength,
            "pair_length",
            Input,
            length,
            "0 for a contact, the joint length L_b > 0 for a solid joint",
        ));
        v.push(scalar(
            Scalar::HeatContent,
            "heat_content",
            Output,
            energy,
            "Σ C_i T_i over every particle",
        ));
        v.push(scalar(
            Scalar::BalanceResidual,
            "balance_residual",
            Output,
            energy,
            "Σ C_i ΔT_i − heat in over the free particles, last communication step (round-off)",
        ));
        let mut sets = block(Block::SetHeatIn, "set_heat_in", Output, energy, "");
        for (var, name) in sets.iter_mut().zip(names) {
            var.description = format!(
                "heat conducted into monitored set '{name}' across its boundary over the last communication step"
            );
        }
        v.extend(sets);
        let mut groups = block(Block::ReservoirHeat, "reservoir_heat", Output, energy, "");
        for (g, var) in groups.iter_mut().enumerate() {
            var.description = format!(
                "heat absorbed by imposed_temperature[{g}] over the last communication step (conducted in, plus heat released into it)"
            );
        }
        v.extend(groups);
        let mut tally = block(Block::MaximumPrinciple, "maximum_principle", Output, "", "");
        for (var, (name, unit, description)) in tally.iter_mut().zip(OscillationTally::OUTPUTS) {
            var.name = format!("maximum_principle.{name}");
            var.unit = unit.into();
            var.description = description.into();
        }
        v.extend(tally);
        debug_assert!(
            v.iter()
                .enumerate()
                .all(|(k, x)| x.value_reference == k as u32)
        );
        debug_assert_eq!(v.len() as u32, layout.len());
        v
    }

    pub fn solver(&self) -> &ThermalSolver {
        &self.solver
    }

    /// The conductance graph of the last step (one graph, reused).
    pub fn graph(&self) -> &ConductanceGraph {
        &self.graph
    }

    pub fn life_cycle(&self) -> &LifeCycle {
        &self.life
    }

    /// The unit's time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of particles N.
    pub fn particle_count(&self) -> usize {
        self.layout.n as usize
    }

    /// Pair capacity P.
    pub fn pair_capacity(&self) -> usize {
        self.layout.p as usize
    }

    /// Names of the monitored sets, in the order of `set_heat_in`.
    pub fn monitored_names(&self) -> &[String] {
        &self.names
    }

    /// Value reference of `block[index + 1]` (index from 0).
    pub fn reference(&self, block: Block, index: usize) -> u32 {
        let (first, count) = self.layout.first(block);
        assert!(
            index < count as usize,
            "{block:?} index {index} out of range"
        );
        first + index as u32
    }

    /// Value reference of a single variable.
    pub fn scalar_reference(&self, scalar: Scalar) -> u32 {
        self.layout.scalar(scalar)
    }

    /// Times the graph's pattern changed (a new pair list); the solver keeps
    /// its symbolic analysis while this stays.
    pub fn pattern_changes(&self) -> usize {
        self.pattern_changes
    }

    /// Solver steps the last communication step took (k for explicit Euler, 1 implicit).
    pub fn last_sub_steps(&self) -> u64 {
        self.sub_steps
    }

    /// Σ C_i T_i after the last step (J).
    pub fn heat_content(&self) -> f64 {
        self.heat_content
    }

    /// Σ of the last step's balance residuals (J).
    pub fn balance_residual(&self) -> f64 {
        self.balance_residual
    }

    /// Maximum-principle violations (Crank–Nicolson oscillation) of every
    /// solver step since the start (explicit sub-steps counted one by one).
    pub fn oscillation(&self) -> &OscillationTally {
        &self.oscillation
    }

    /// Heat conducted into each monitored set over the last step (J).
    pub fn set_heat_in(&self) -> &[f64] {
        &self.set_heat_in
    }

    /// Heat absorbed by each imposed group over the last step (J).
    pub fn reservoir_heat(&self) -> &[f64] {
        &self.reservoir_heat
    }

    fn value(&self, slot: Slot) -> f64 {
        match slot {
            Slot::Scalar(Scalar::Time) => self.time,
            Slot::Scalar(Scalar::PairCount) => self.pair_count,
            Slot::Scalar(Scalar::HeatContent) => self.heat_content,
            Slot::Scalar(Scalar::BalanceResidual) => self.balance_residual,
            Slot::Block(b, k) => match b {
                Block::Temperature => self.solver.temperatures()[k],
                Block::Heat => self.heat[k],
                Block::Radius => self.radius[k],
                Block::PairI => self.pair_i[k],
                Block::PairJ => self.pair_j[k],
                Block::PairRadius => self.pair_radius[k],
                Block::PairLength => self.pair_length[k],
                Block::SetHeatIn => self.set_heat_in[k],
                Block::ReservoirHeat => self.reservoir_heat[k],
                Block::MaximumPrinciple => self.oscillation.outputs()[k],
            },
        }
    }

    /// Checks the inputs and turns the pair list into `self.pairs` (0-based).
    fn read_pairs(&mut self) -> Result<(), UnitError> {
        let n = self.particle_count();
        for (i, &q) in self.heat.iter().enumerate() {
            if !q.is_finite() {
                return Err(step_failed(format!("heat[{}] = {q} must be finite", i + 1)));
            }
        }
        for (i, &r) in self.radius.iter().enumerate() {
            if !(r.is_finite() && r >= 0.0) {
                return Err(step_failed(format!(
                    "radius[{}] = {r} must be finite and ≥ 0",
                    i + 1
                )));
            }
        }
        let p = self.pair_capacity();
        let count = self.pair_count;
        if !(count >= 0.0 && count.fract() == 0.0) {
            return Err(step_failed(format!(
                "pair_count = {count} is not a whole number ≥ 0"
            )));
        }
        if count > p as f64 {
            return Err(step_failed(format!(
                "pair_count = {count} is above the pair capacity P = {p}; raise coupling.pair_capacity"
            )));
        }
        self.pairs.clear();
        for k in 0..count as usize {
            let id = |v: f64, what: &str| -> Result<u32, UnitError> {
                if v.fract() == 0.0 && v >= 1.0 && v <= n as f64 {
                    Ok(v as u32 - 1)
                } else {
                    Err(step_failed(format!(
                        "pair {}: {what}[{}] = {v} is not a particle id in 1..={n}",
                        k + 1,
                        k + 1
                    )))
                }
            };
            let i = id(self.pair_i[k], "pair_i")?;
            let j = id(self.pair_j[k], "pair_j")?;
            if i == j {
                return Err(step_failed(format!(
                    "pair {}: joins particle {} to itself",
                    k + 1,
                    i + 1
                )));
            }
            for (what, v) in [
                ("pair_radius", self.pair_radius[k]),
                ("pair_length", self.pair_length[k]),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(step_failed(format!(
                        "pair {}: {what}[{}] = {v} must be finite and ≥ 0",
                        k + 1,
                        k + 1
                    )));
                }
            }
            if self.dimension == 2 && self.pair_length[k] == 0.0 && self.pair_radius[k] > 0.0 {
                for x in [i, j] {
                    if self.radius[x as usize] <= 0.0 {
                        return Err(step_failed(format!(
                            "pair {}: the 2D contact law needs radius[{}] > 0",
                            k + 1,
                            x + 1
                        )));
                    }
                }
            }
            self.pairs.push([i, j]);
        }
        Ok(())
    }

    /// Sets the graph's pattern (only when the list changed) and its conductances.
    fn fill_graph(&mut self) -> Result<(), UnitError> {
        if self.graph.pairs() != &self.pairs[..] {
            self.graph
                .set_pattern(self.pairs.iter().map(|&[i, j]| (i as usize, j as usize)))
                .map_err(|e| step_failed(e.to_string()))?;
            self.pattern_changes += 1;
        }
        let three = self.dimension == 3;
        for (k, (h, &[i, j])) in self
            .graph
            .conductances_mut()
            .iter_mut()
            .zip(&self.pairs)
            .enumerate()
        {
            let (i, j) = (i as usize, j as usize);
            let (ki, kj) = (self.conductivity[i], self.conductivity[j]);
            let (r, l) = (self.pair_radius[k], self.pair_length[k]);
            *h = if l > 0.0 {
                let area = if three {
                    std::f64::consts::PI * r * r
                } else {
                    2.0 * r
                };
                bond_conductance(mixed_conductivity(ki, kj), area, l)
            } else if three {
                contact_conductance(mixed_conductivity(ki, kj), r)
            } else {
                disc_contact_conductance(ki, self.radius[i], kj, self.radius[j], r)
            };
        }
        Ok(())
    }

    /// Adds the last solver step's conduction across each set's boundary to
    /// `flows`. Cost O(pairs × memberships per particle).
    fn add_flows(
        flows: &mut [f64],
        start: &[u32],
        member_of: &[u32],
        pairs: &[[u32; 2]],
        last: &LastStep<'_>,
    ) {
        let sets = |i: usize| &member_of[start[i] as usize..start[i + 1] as usize];
        for (k, &[i, j]) in pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let (si, sj) = (sets(i), sets(j));
            if si.is_empty() && sj.is_empty() {
                continue;
            }
            let q = last.pair_flow(k, i, j);
            for s in si.iter().filter(|s| !sj.contains(s)) {
                flows[*s as usize] += q;
            }
            for s in sj.iter().filter(|s| !si.contains(s)) {
                flows[*s as usize] -= q;
            }
        }
    }

    /// One solver step of `dt` with `heat`; the set flows accumulate.
    fn solver_step(&mut self, dt: f64, sub: bool) -> Result<StepReport, UnitError> {
        let heat = if sub { &self.sub_heat } else { &self.heat };
        let report = self
            .solver
            .step(dt, &self.graph, heat)
            .map_err(|e| step_failed(format!("thermal solver: {e}")))?;
        if let Some(last) = self.solver.last_step() {
            Self::add_flows(
                &mut self.flows,
                &self.member_start,
                &self.member_of,
                self.graph.pairs(),
                &last,
            );
        }
        Ok(report)
    }
}

impl Unit for ThermalUnit {
    fn variables(&self) -> &[Variable] {
        &self.variables
    }

    fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), UnitError> {
        self.life.check(Call::SetupExperiment)?;
        check_interval(start_time, stop_time)?;
        self.time = start_time;
        self.stop_time = stop_time;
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
        self.references.check_known(refs)?;
        for (o, &r) in out.iter_mut().zip(refs) {
            let slot = self
                .layout
                .locate(r)
                .ok_or(UnitError::UnknownReference(r))?;
            *o = self.value(slot);
        }
        Ok(())
    }

    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, refs.len(), values.len())?;
        // every reference is checked before any value is written
        self.references
            .check_settable(&self.life, &self.variables, refs)?;
        for (&r, &v) in refs.iter().zip(values) {
            match self.layout.locate(r) {
                Some(Slot::Scalar(Scalar::PairCount)) => self.pair_count = v,
                Some(Slot::Block(b, k)) => match b {
                    Block::Heat => self.heat[k] = v,
                    Block::Radius => self.radius[k] = v,
                    Block::PairI => self.pair_i[k] = v,
                    Block::PairJ => self.pair_j[k] = v,
                    Block::PairRadius => self.pair_radius[k] = v,
                    Block::PairLength => self.pair_length[k] = v,
                    // outputs: refused by check_settable
                    Block::Temperature
                    | Block::SetHeatIn
                    | Block::ReservoirHeat
                    | Block::MaximumPrinciple => {}
                },
                Some(Slot::Scalar(_)) | None => {}
            }
        }
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.warnings.clear();
        self.life.check(Call::DoStep)?;
        check_step(current_time, step, self.time, self.stop_time)?;
        self.read_pairs()?;
        self.fill_graph()?;
        self.flows.fill(0.0);
        let mut residual = 0.0;
        let mut tally = OscillationTally::default();
        let sub_steps = if self.explicit {
            let (limit, _) = self
                .solver
                .explicit_limit(&self.graph)
                .map_err(|e| step_failed(format!("thermal solver: {e}")))?;
            let k = explicit_sub_steps(step, limit);
            if k > MAX_SUB_STEPS {
                return Err(step_failed(format!(
                    "h = {step:e} s needs more than {MAX_SUB_STEPS} explicit Euler sub-steps \
                     (limit {limit:e} s); use an implicit integrator"
                )));
            }
            let dt = step / k as f64;
            for (s, q) in self.sub_heat.iter_mut().zip(&self.heat) {
                *s = q / k as f64;
            }
            if k > 1 {
                self.solver.checkpoint(&mut self.checkpoint);
            }
            for s in 0..k {
                match self.solver_step(dt, true) {
                    Ok(r) => {
                        residual += r.residual;
                        tally.add(&r);
                    }
                    Err(e) => {
                        if s > 0 {
                            self.solver.rollback(&self.checkpoint);
                        }
                        return Err(e);
                    }
                }
            }
            k
        } else {
            let r = self.solver_step(step, false)?;
            residual += r.residual;
            tally.add(&r);
            1
        };
        let m = self.set_heat_in.len();
        self.set_heat_in.copy_from_slice(&self.flows[..m]);
        let power = self.solver.flux_powers();
        for ((r, &q), group) in self
            .reservoir_heat
            .iter_mut()
            .zip(&self.flows[m..])
            .zip(&self.groups)
        {
            *r = q + group
                .iter()
                .map(|&i| self.heat[i as usize] + power[i as usize] * step)
                .sum::<f64>();
        }
        self.heat_content = self.solver.heat_content();
        self.balance_residual = residual;
        let oscillated_before = self.oscillation.oscillating_steps > 0;
        self.oscillation.merge(&tally);
        if !oscillated_before && let Some(w) = self.oscillation.warning() {
            self.warnings.push(w);
        }
        self.sub_steps = sub_steps;
        self.time = current_time + step;
        self.life.advance(Call::DoStep)
    }

    fn terminate(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::Terminate)
    }

    /// One warning, from the step that first oscillates (none from a unit
    /// restored to a state after it).
    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    fn save_state(&self) -> Result<Vec<u8>, UnitError> {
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
        .map_err(UnitError::State)
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), UnitError> {
        let s: UnitState = grit_coupling::state::decode(state).map_err(UnitError::State)?;
        let (n, p) = (self.particle_count(), self.pair_capacity());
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
            .map_err(UnitError::State)?;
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
