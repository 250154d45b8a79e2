//! The thermal solver as a co-simulation unit (docs/coupling.md, "Thermal
//! unit"). N particles, pair capacity P, M monitored sets, G imposed groups
//! (the setup's imposed temperatures, then one per wall held at a
//! temperature, [`crate::setup::ThermalWall`]):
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
//! warning ([`OscillationTally::warning`], through [`grit_coupling::Unit::take_warnings`]);
//! later oscillating steps are only counted.
//!
//! A pair may name a wall: its `pair_j` is N + w + 1 for wall w (1-based
//! as the particles), a contact (`pair_length` 0) conducting through the
//! particle's constriction alone ([`crate::ConductanceModel::wall_contact`]).
//!
//! Each step turns the pair list into the conductance graph by the setup's
//! conductance model ([`crate::models::conductance`]; contact, `pair_length`
//! = 0: by default 3D H = 2 k̄ a, 2D the disc law; bond: H = k̄ A_b / L_b,
//! A_b = π r_b² in 3D, 2 r_b in 2D) and advances the solver over the
//! communication step h: one step of an implicit integrator, or
//! k = ⌈h / Δt_max⌉ explicit Euler sub-steps of h/k with heat/k each
//! ([`explicit_sub_steps`]). A refused step leaves the state as it was (a
//! refused later explicit sub-step rolls the earlier ones back).
//!
//! Files: `layout.rs` (value references), `variables.rs` (their
//! descriptions), `conductances.rs` (the graph's H), `step.rs` (a
//! communication step), `sub_steps.rs` (how many explicit ones), `state.rs`
//! (save and restore), `interface.rs` (the [`grit_coupling::Unit`] trait).

mod conductances;
mod interface;
mod layout;
mod state;
mod step;
mod sub_steps;
mod variables;

pub use layout::{Block, Scalar, TIME_REFERENCE};
pub use sub_steps::{MAX_SUB_STEPS, explicit_sub_steps};

use crate::error::SetupError;
use crate::graph::ConductanceGraph;
use crate::models::conductance::ConductanceKind;
use crate::report::OscillationTally;
use crate::setup::{IntegratorKind, ThermalSetup};
use crate::solver::{Checkpoint, ThermalSolver};
use grit_coupling::Variables;
use grit_coupling::unit::{LifeCycle, PairView, ReferenceTable};
use layout::{Layout, MAXIMUM_PRINCIPLE_OUTPUTS, Slot};

/// A [`ThermalSolver`] behind the [`grit_coupling::Unit`] interface, fed by
/// the pair list of docs/coupling.md. `Send`: the master may step it on another thread.
pub struct ThermalUnit {
    solver: ThermalSolver,
    /// Causality per value reference, for the checks of get/set.
    references: ReferenceTable,
    graph: ConductanceGraph,
    /// Threads of the pool an exported instance runs in (1 unless set).
    threads: usize,
    life: LifeCycle,
    variables: Variables,
    layout: Layout,
    /// The conductance model of every pair (dispatched once per fill).
    conductance: ConductanceKind,
    /// r: every conductance × r (`ThermalSetup::conduction_acceleration`).
    conduction_acceleration: f64,
    /// The model's name when its contact law reads the particle radii.
    radii_needed_by: Option<&'static str>,
    /// Explicit Euler: sub-steps under the limit.
    explicit: bool,
    /// Reference conductivity k of each particle's material (W/(m·K)).
    conductivity: Vec<f64>,
    /// Sets each particle belongs to, CSR: monitored sets 0..M, then groups M..M+G.
    member_start: Vec<u32>,
    member_of: Vec<u32>,
    /// Per node, a class shared by the nodes of the same sets: a pair within
    /// one class crosses no set's boundary.
    membership: Vec<u32>,
    /// Nodes of each imposed group, then of each wall.
    groups: Vec<Vec<u32>>,
    names: Vec<String>,
    /// The walls held at a temperature: nodes N.., the last reservoirs.
    wall_names: Vec<String>,
    time: f64,
    stop_time: Option<f64>,
    // Inputs (per node: a wall's entries stay 0).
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
    /// Slots of the four pair columns that may hold a value other than 0:
    /// a pair list taken as such ([`grit_coupling::Unit::set_pair_block`])
    /// zeroes only these past its end.
    pair_extent: usize,
    /// `pairs` holds the ids of the pair columns, taken as a pair list (no
    /// value of them set since): the step checks them as ids, not as f64.
    pairs_taken: bool,
    /// The ids in `pairs` passed the id rules (range, distinct, not two
    /// walls) since they last changed: a list taken again with the same ids
    /// has only its radii and lengths checked.
    ids_checked: bool,
    // Reused buffers and counters.
    pairs: Vec<[u32; 2]>,
    sub_heat: Vec<f64>,
    flows: Vec<f64>,
    checkpoint: Checkpoint,
    pattern_changes: usize,
    sub_steps: u64,
    /// Maximum-principle violations of the solver steps since the start.
    oscillation: OscillationTally,
    /// Warnings of the last step, until taken ([`grit_coupling::Unit::take_warnings`]).
    warnings: Vec<String>,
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
        let nodes = setup.node_count();
        let total =
            4 + 3 * n as u128 + 4 * pair_capacity as u128 + MAXIMUM_PRINCIPLE_OUTPUTS as u128;
        let total = total
            + monitored.len() as u128
            + setup.imposed_temperature.len() as u128
            + setup.walls.len() as u128;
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
        // the imposed groups, then each wall's node
        let groups: Vec<Vec<u32>> = setup
            .imposed_temperature
            .iter()
            .map(|g| g.particles.iter().map(|&i| i as u32).collect())
            .chain((n..nodes).map(|w| vec![w as u32]))
            .collect();
        let wall_names: Vec<String> = setup.walls.iter().map(|w| w.name.clone()).collect();
        // Memberships of each node, CSR, sets in increasing order.
        let mut count = vec![0u32; nodes + 1];
        for &i in sets.iter().chain(&groups).flatten() {
            count[i as usize + 1] += 1;
        }
        for i in 0..nodes {
            count[i + 1] += count[i];
        }
        let mut member_of = vec![0u32; count[nodes] as usize];
        let mut fill = count.clone();
        for (s, set) in sets.iter().chain(&groups).enumerate() {
            for &i in set {
                member_of[fill[i as usize] as usize] = s as u32;
                fill[i as usize] += 1;
            }
        }
        let mut classes: std::collections::HashMap<&[u32], u32> = Default::default();
        let membership: Vec<u32> = (0..nodes)
            .map(|i| {
                let sets = &member_of[count[i] as usize..count[i + 1] as usize];
                let next = classes.len() as u32;
                *classes.entry(sets).or_insert(next)
            })
            .collect();
        drop(classes);
        let conductivity: Vec<f64> = (0..n)
            .map(|i| setup.materials[setup.material.get(i).copied().unwrap_or(0)].conductivity)
            .collect();
        let conductance = setup.conductance_model();
        let conduction_acceleration = setup.conduction_acceleration;
        let explicit = setup.integrator == IntegratorKind::ExplicitEuler;
        let layout = Layout {
            n: n as u32,
            p: pair_capacity as u32,
            m: sets.len() as u32,
            g: groups.len() as u32,
        };
        let solver = ThermalSolver::new(setup)?;
        let variables = variables::describe(&layout, &names, &wall_names, length, energy);
        let mut unit = ThermalUnit {
            threads: 1,
            references: ReferenceTable::new(&variables).expect("references 0..len in order"),
            graph: ConductanceGraph::new(nodes),
            life: LifeCycle::new(),
            variables,
            layout,
            conductance,
            radii_needed_by: conductance.particle_radii(),
            conduction_acceleration,
            explicit,
            conductivity,
            member_start: count,
            member_of,
            membership,
            names,
            wall_names,
            time: 0.0,
            stop_time: None,
            heat: vec![0.0; nodes],
            radius: vec![0.0; nodes],
            pair_count: 0.0,
            pair_i: vec![0.0; pair_capacity],
            pair_j: vec![0.0; pair_capacity],
            pair_radius: vec![0.0; pair_capacity],
            pair_length: vec![0.0; pair_capacity],
            heat_content: solver.heat_content(),
            balance_residual: 0.0,
            set_heat_in: vec![0.0; sets.len()],
            reservoir_heat: vec![0.0; groups.len()],
            pair_extent: 0,
            pairs_taken: false,
            ids_checked: false,
            pairs: Vec::with_capacity(pair_capacity),
            sub_heat: vec![0.0; nodes],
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

    pub fn solver(&self) -> &ThermalSolver {
        &self.solver
    }

    /// Changes the temperature of imposed group `group`
    /// ([`ThermalSolver::set_imposed_temperature`]).
    pub fn set_imposed_temperature(
        &mut self,
        group: usize,
        value: f64,
    ) -> Result<(), crate::ThermalError> {
        self.solver.set_imposed_temperature(group, value)
    }

    /// Changes the power of flux group `group` ([`ThermalSolver::set_flux_power`]).
    pub fn set_flux_power(&mut self, group: usize, power: f64) -> Result<(), crate::ThermalError> {
        self.solver.set_flux_power(group, power)
    }

    /// Sets the free particles' temperatures (a steady state solved outside
    /// the integrator; [`ThermalSolver::set_temperatures`]) and the heat
    /// content output with them.
    pub fn set_temperatures(&mut self, t: &[f64]) -> Result<(), crate::ThermalError> {
        self.solver.set_temperatures(t)?;
        self.heat_content = self.solver.heat_content();
        Ok(())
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

    /// Names of the walls held at a temperature, in the order of their
    /// nodes N.. and of the last entries of `reservoir_heat`.
    pub fn wall_names(&self) -> &[String] {
        &self.wall_names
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

    /// Heat absorbed by each imposed group, then by each wall, over the last step (J).
    pub fn reservoir_heat(&self) -> &[f64] {
        &self.reservoir_heat
    }

    /// The storage of an input block; None for the outputs (refused by the
    /// settable check before any value is written).
    fn input_block(&mut self, block: Block) -> Option<&mut Vec<f64>> {
        match block {
            Block::Heat => Some(&mut self.heat),
            Block::Radius => Some(&mut self.radius),
            Block::PairI => Some(&mut self.pair_i),
            Block::PairJ => Some(&mut self.pair_j),
            Block::PairRadius => Some(&mut self.pair_radius),
            Block::PairLength => Some(&mut self.pair_length),
            Block::Temperature
            | Block::SetHeatIn
            | Block::ReservoirHeat
            | Block::MaximumPrinciple => None,
        }
    }

    /// The storage of a block, for reading; None for the maximum-principle
    /// outputs, which are computed.
    fn block_values(&self, block: Block) -> Option<&[f64]> {
        Some(match block {
            Block::Temperature => self.solver.temperatures(),
            Block::Heat => &self.heat,
            Block::Radius => &self.radius,
            Block::PairI => &self.pair_i,
            Block::PairJ => &self.pair_j,
            Block::PairRadius => &self.pair_radius,
            Block::PairLength => &self.pair_length,
            Block::SetHeatIn => &self.set_heat_in,
            Block::ReservoirHeat => &self.reservoir_heat,
            Block::MaximumPrinciple => return None,
        })
    }

    fn is_pair_block(block: Block) -> bool {
        matches!(
            block,
            Block::PairI | Block::PairJ | Block::PairRadius | Block::PairLength
        )
    }

    /// A value of the pair list set by reference: any slot may now be
    /// nonzero, and the ids are read from the f64 columns.
    fn pairs_set_by_value(&mut self) {
        self.pair_extent = self.pair_capacity();
        self.pairs_taken = false;
    }

    /// Takes `pairs` as the values of the pair inputs: pair_count, the ids
    /// plus 1 and the radii and lengths of its m pairs, 0 in the slots from m
    /// to the last one that may have held a value; `self.pairs` the ids.
    fn take_pairs(&mut self, pairs: PairView<'_>) {
        let m = pairs.i.len();
        let stale = m..self.pair_extent.max(m);
        self.pair_count = m as f64;
        // the ids of the last list taken are in the columns already
        let same_ids = self.pairs_taken
            && self.pairs.len() == m
            && (self.pairs.iter())
                .zip(pairs.i.iter().zip(pairs.j))
                .all(|(&[i, j], (&pi, &pj))| i == pi && j == pj);
        for (column, ids) in [(&mut self.pair_i, pairs.i), (&mut self.pair_j, pairs.j)] {
            if !same_ids {
                for (v, &id) in column[..m].iter_mut().zip(ids) {
                    *v = (id + 1) as f64;
                }
            }
            column[stale.clone()].fill(0.0);
        }
        for (column, values) in [
            (&mut self.pair_radius, pairs.radius),
            (&mut self.pair_length, pairs.length),
        ] {
            column[..m].copy_from_slice(values);
            column[stale.clone()].fill(0.0);
        }
        if !same_ids {
            self.ids_checked = false;
            self.pairs.clear();
            self.pairs
                .extend(pairs.i.iter().zip(pairs.j).map(|(&i, &j)| [i, j]));
        }
        self.pair_extent = m;
        self.pairs_taken = true;
    }

    /// Sets the settable, contiguous references from `first` to `values`,
    /// a block segment at a time (the master's connections): the same as
    /// setting each in turn, with no dispatch per value.
    fn set_range(&mut self, first: u32, values: &[f64]) {
        let (mut r, mut o) = (first, 0);
        while o < values.len() {
            let rest = values.len() - o;
            let taken = match self.layout.locate(r) {
                Some(Slot::Scalar(Scalar::PairCount)) => {
                    self.pair_count = values[o];
                    self.pairs_set_by_value();
                    1
                }
                Some(Slot::Block(b, k)) => {
                    let m = (self.layout.first(b).1 as usize - k).min(rest);
                    if Self::is_pair_block(b) {
                        self.pairs_set_by_value();
                    }
                    if let Some(t) = self.input_block(b) {
                        t[k..k + m].copy_from_slice(&values[o..o + m]);
                    }
                    m
                }
                Some(Slot::Scalar(_)) | None => 1,
            };
            o += taken;
            r += taken as u32;
        }
    }

    /// `out` = the values of the known, contiguous references from `first`,
    /// a block segment at a time; the same values as [`Self::value`] of each.
    fn fill_range(&self, first: u32, out: &mut [f64]) {
        let (mut r, mut o) = (first, 0);
        while o < out.len() {
            let rest = out.len() - o;
            let taken = match self.layout.locate(r) {
                Some(Slot::Block(b, k)) if let Some(values) = self.block_values(b) => {
                    let m = (self.layout.first(b).1 as usize - k).min(rest);
                    out[o..o + m].copy_from_slice(&values[k..k + m]);
                    m
                }
                Some(slot) => {
                    out[o] = self.value(slot);
                    1
                }
                None => 1,
            };
            o += taken;
            r += taken as u32;
        }
    }

    fn value(&self, slot: Slot) -> f64 {
        match slot {
            Slot::Scalar(Scalar::Time) => self.time,
            Slot::Scalar(Scalar::PairCount) => self.pair_count,
            Slot::Scalar(Scalar::HeatContent) => self.heat_content,
            Slot::Scalar(Scalar::BalanceResidual) => self.balance_residual,
            Slot::Block(Block::MaximumPrinciple, k) => self.oscillation.outputs()[k],
            Slot::Block(b, k) => self.block_values(b).map_or(0.0, |v| v[k]),
        }
    }
}
