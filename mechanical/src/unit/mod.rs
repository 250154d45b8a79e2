//! The mechanical solver as a co-simulation unit (DESIGN.md §4,
//! docs/coupling.md "Mechanical unit").
//!
//! Value references, contiguous per block, per-particle blocks in id order
//! (N particles, pair capacity P):
//!
//! | references         | name                | causality | unit         |
//! |--------------------|---------------------|-----------|--------------|
//! | 0                  | `time`              | output    | s            |
//! | 1 + 0N .. 1N       | `x[1..N]`           | output    | length label |
//! | 1 + 1N .. 2N       | `y[1..N]`           | output    | length label |
//! | 1 + 2N .. 3N       | `z[1..N]`           | output    | length label |
//! | 1 + 3N .. 4N       | `heat[1..N]`        | output    | energy label |
//! | 1 + 4N .. 5N       | `T[1..N]`           | input     | K            |
//! | 1 + 5N .. 6N       | `radius[1..N]`      | output    | length label |
//! | 1 + 6N             | `pair_count`        | output    | 1            |
//! | 2 + 6N + 0P ..     | `pair_i[1..P]`      | output    | 1            |
//! | 2 + 6N + 1P ..     | `pair_j[1..P]`      | output    | 1            |
//! | 2 + 6N + 2P ..     | `pair_radius[1..P]` | output    | length label |
//! | 2 + 6N + 3P .. +4P | `pair_length[1..P]` | output    | length label |
//! | 2 + 6N + 4P + 0N ..| `vx[1..N]`          | output    | length label/s |
//! | 2 + 6N + 4P + 1N ..| `vy[1..N]`          | output    | length label/s |
//! | 2 + 6N + 4P + 2N ..| `vz[1..N]`          | output    | length label/s |
//! | 2 + 6N + 4P + 3N ..| `fx[1..N]`          | output    | energy/length  |
//! | 2 + 6N + 4P + 4N ..| `fy[1..N]`          | output    | energy/length  |
//! | 2 + 6N + 4P + 5N ..| `fz[1..N]`          | output    | energy/length  |
//!
//! `heat[i]` is the mechanical energy dissipated into particle i over the last
//! communication step (the sum of the per-step `ParticleSet::dissipated` over
//! its sub-steps, joint softening included), as energy, not a rate. `T[i]` acts
//! on the mechanics ([`MechanicalSolver::set_temperatures`], applied at the
//! start of every `do_step`) when the scene has thermal coupling; it is only
//! stored otherwise. The pair blocks hold the conduction pair list
//! ([`MechanicalSolver::conduction_pairs`]) of the end of the last step, ids
//! 1-based, slots past `pair_count` 0; a list longer than P fails the step.
//!
//! A communication step h is n steps of the scene's Δt when h = n Δt (to
//! 1e-9 relative), else ⌈h / Δt⌉ steps of h / ⌈h / Δt⌉ with the unit's time
//! put on t + h ([`SubSteps`], `sub_steps.rs`; docs/fmi.md, "Communication
//! steps").

use crate::setup::Dimension;
use crate::solver::{ConductionPairs, MechanicalSolver, MechanicalState};
use grit_coupling::Variables;
use grit_coupling::unit::{
    Call, LifeCycle, PairView, ReferenceBlock, ReferenceTable, Unit, UnitError, check_interval,
    check_lengths, check_step,
};

mod interface;
mod sub_steps;
#[cfg(test)]
mod tests;
mod variables;

pub use sub_steps::{MAX_SUB_STEPS, SubSteps};

use variables::variables;

/// Temperature every `T[i]` holds until it is set (K), in a scene without
/// thermal coupling; with it, `T[i]` starts at T_ref (radii as given).
pub const DEFAULT_TEMPERATURE: f64 = 293.15;

/// Scene key of the pair capacity P, named when the pair list overflows.
pub const PAIR_CAPACITY_KEY: &str = "coupling.pair_capacity";

/// A per-particle block of variables of [`MechanicalUnit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    X,
    Y,
    Z,
    Heat,
    Temperature,
    Radius,
}

impl Block {
    const ALL: [Block; 6] = [
        Block::X,
        Block::Y,
        Block::Z,
        Block::Heat,
        Block::Temperature,
        Block::Radius,
    ];

    fn index(self) -> u32 {
        self as u32
    }
}

/// A per-pair block of variables of [`MechanicalUnit`] (P slots each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairBlock {
    I,
    J,
    Radius,
    Length,
}

impl PairBlock {
    const ALL: [PairBlock; 4] = [
        PairBlock::I,
        PairBlock::J,
        PairBlock::Radius,
        PairBlock::Length,
    ];

    fn index(self) -> u32 {
        self as u32
    }
}

/// A per-particle block of velocities and contact/joint forces, after the pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionBlock {
    Vx,
    Vy,
    Vz,
    Fx,
    Fy,
    Fz,
}

impl MotionBlock {
    const ALL: [MotionBlock; 6] = [
        MotionBlock::Vx,
        MotionBlock::Vy,
        MotionBlock::Vz,
        MotionBlock::Fx,
        MotionBlock::Fy,
        MotionBlock::Fz,
    ];

    fn index(self) -> u32 {
        self as u32
    }
}

/// Value reference of the `time` output.
pub const TIME_REFERENCE: u32 = 0;

/// What a value reference designates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Time,
    Particle(Block, usize),
    PairCount,
    Pair(PairBlock, usize),
    Motion(MotionBlock, usize),
}

/// What [`Unit::save_state`] of a [`MechanicalUnit`] holds.
#[derive(serde::Serialize, serde::Deserialize)]
struct UnitState {
    life: LifeCycle,
    offset: f64,
    stop_time: Option<f64>,
    solver: MechanicalState,
    heat: Vec<f64>,
    temperature: Vec<f64>,
    pairs: ConductionPairs,
    overflow: Option<usize>,
}

/// A [`MechanicalSolver`] behind the [`Unit`] interface.
#[derive(Debug)]
pub struct MechanicalUnit {
    solver: MechanicalSolver,
    /// Causality per value reference, for the checks of get/set.
    references: ReferenceTable,
    /// Storage index of each particle id, refreshed after every step.
    index: Vec<u32>,
    life: LifeCycle,
    /// Threads of the pool an exported instance runs in (1 unless set).
    threads: usize,
    variables: Variables,
    /// Unit time minus solver time, set by `setup_experiment`.
    offset: f64,
    stop_time: Option<f64>,
    /// Energy dissipated into each particle over the last communication step, id order.
    heat: Vec<f64>,
    /// Temperatures set by the master, id order.
    temperature: Vec<f64>,
    /// Pair capacity P.
    capacity: usize,
    /// The conduction pair list of the end of the last step (ids from 0);
    /// empty after an overflow.
    pairs: ConductionPairs,
    /// Length of a pair list that did not fit in P.
    overflow: Option<usize>,
    /// The heat of the communication step so far in storage order, and the
    /// ids of that order (`sub_steps.rs`).
    sums: Vec<f64>,
    sum_ids: Vec<u32>,
}

impl MechanicalUnit {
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

    /// Wraps `solver` with the default pair capacity (see
    /// [`Self::default_pair_capacity`]); `length` and `energy` are the unit
    /// labels of the lengths and of the heat (e.g. "m" and "J").
    pub fn new(solver: MechanicalSolver, length: &str, energy: &str) -> Self {
        let capacity = Self::default_pair_capacity(&solver);
        Self::with_pair_capacity(solver, length, energy, capacity)
    }

    /// P = joints + 8 N in 3D, joints + 4 N in 2D (N particles): room for a
    /// neighbour list of 16 (3D) or 8 (2D) partners per particle; + N more
    /// with walls held at a temperature (their pairs). A start whose
    /// neighbour list already holds more (small particles crowding large
    /// ones) gets twice its joints, neighbour pairs and rigid links.
    pub fn default_pair_capacity(solver: &MechanicalSolver) -> usize {
        let n = solver.particles().len();
        let per_particle = match solver.domain().dimension {
            Dimension::Three => 8,
            Dimension::Two => 4,
        };
        let walls = if solver.walls().iter().any(|w| w.spec.temperature.is_some()) {
            n
        } else {
            0
        };
        let room = solver.bond_count() + per_particle * n + walls;
        let at_start = solver.bond_count()
            + solver.neighbours().pairs.len()
            + solver.rigid_links().count()
            + walls;
        if at_start > room { 2 * at_start } else { room }
    }

    /// The length of the conduction pair list when it exceeds the capacity
    /// P (the list is then empty and the next step refused).
    pub fn pair_overflow(&self) -> Option<usize> {
        self.overflow
    }

    /// Wraps `solver` with pair capacity P = `capacity`.
    pub fn with_pair_capacity(
        mut solver: MechanicalSolver,
        length: &str,
        energy: &str,
        capacity: usize,
    ) -> Self {
        let n = solver.particles().len();
        let references = 2 + 12 * n as u64 + 4 * capacity as u64;
        assert!(
            references <= u32::MAX as u64,
            "{n} particles and pair capacity {capacity} need {references} value references, more than 2³²"
        );
        let variables = variables(n, capacity, length, energy);
        let mut pairs = ConductionPairs::default();
        solver.conduction_pairs(&mut pairs);
        let temperature = solver
            .temperatures()
            .map_or_else(|| vec![DEFAULT_TEMPERATURE; n], <[f64]>::to_vec);
        let mut unit = MechanicalUnit {
            threads: 1,
            references: ReferenceTable::new(&variables).expect("references 0..len in order"),
            index: solver.index_of_id(),
            solver,
            life: LifeCycle::new(),
            variables,
            offset: 0.0,
            stop_time: None,
            heat: vec![0.0; n],
            temperature,
            capacity,
            pairs,
            overflow: None,
            sums: Vec::with_capacity(n),
            sum_ids: Vec::with_capacity(n),
        };
        unit.check_capacity();
        unit
    }

    pub fn solver(&self) -> &MechanicalSolver {
        &self.solver
    }

    /// The solver, for reads that need `&mut` (`energies`); stepping it
    /// directly bypasses the unit's time and heat bookkeeping.
    pub fn solver_mut(&mut self) -> &mut MechanicalSolver {
        &mut self.solver
    }

    pub fn life_cycle(&self) -> &LifeCycle {
        &self.life
    }

    /// The unit's time: the solver's time shifted to the experiment's start time.
    pub fn time(&self) -> f64 {
        self.offset + self.solver.time()
    }

    /// Number of particles N.
    pub fn particle_count(&self) -> usize {
        self.heat.len()
    }

    /// Pair capacity P.
    pub fn pair_capacity(&self) -> usize {
        self.capacity
    }

    /// Value reference of `block[id + 1]` (id from 0, the input order).
    pub fn reference(&self, block: Block, id: usize) -> u32 {
        assert!(id < self.particle_count(), "particle id {id} out of range");
        1 + block.index() * self.particle_count() as u32 + id as u32
    }

    /// Value reference of `pair_count`: 1 + 6N.
    pub fn pair_count_reference(&self) -> u32 {
        1 + 6 * self.particle_count() as u32
    }

    /// Value reference of `block[k + 1]` (slot k from 0): 2 + 6N + b P + k.
    pub fn pair_reference(&self, block: PairBlock, k: usize) -> u32 {
        assert!(k < self.capacity, "pair slot {k} out of range");
        self.pair_count_reference() + 1 + block.index() * self.capacity as u32 + k as u32
    }

    /// Value reference of `block[id + 1]` of the velocities and forces (id from 0).
    pub fn motion_reference(&self, block: MotionBlock, id: usize) -> u32 {
        let n = self.particle_count();
        assert!(id < n, "particle id {id} out of range");
        (2 + 6 * n + 4 * self.capacity) as u32 + block.index() * n as u32 + id as u32
    }

    /// The temperatures set by the master, in id order (K).
    pub fn temperatures(&self) -> &[f64] {
        &self.temperature
    }

    /// The heat of the last communication step, in id order.
    pub fn heat(&self) -> &[f64] {
        &self.heat
    }

    /// The conduction pair list behind the pair outputs (ids from 0).
    pub fn pairs(&self) -> &ConductionPairs {
        &self.pairs
    }

    /// The storage index of each id, after a step that may have reordered the particles.
    fn refresh_index(&mut self) {
        self.solver.particles().fill_index_of_id(&mut self.index);
    }

    /// Records an overflow of P (and empties the list) or clears the record.
    fn check_capacity(&mut self) {
        let m = self.pairs.len();
        self.overflow = (m > self.capacity).then_some(m);
        if self.overflow.is_some() {
            self.pairs.i.clear();
            self.pairs.j.clear();
            self.pairs.radius.clear();
            self.pairs.length.clear();
        }
    }

    fn overflow_error(&self, pairs: usize) -> UnitError {
        UnitError::StepFailed(format!(
            "the conduction pair list is {pairs} long at t = {:e}, more than the pair capacity P = {}; raise {PAIR_CAPACITY_KEY}",
            self.time(),
            self.capacity
        ))
    }

    /// What `reference` designates (it is known to exist).
    fn locate(&self, reference: u32) -> Slot {
        let n = self.particle_count();
        let r = reference as usize;
        if r == 0 {
            Slot::Time
        } else if r <= 6 * n {
            let k = r - 1;
            Slot::Particle(Block::ALL[(k / n).min(5)], k % n)
        } else if r == 1 + 6 * n {
            Slot::PairCount
        } else if r < 2 + 6 * n + 4 * self.capacity {
            let k = r - 2 - 6 * n;
            let p = self.capacity.max(1);
            Slot::Pair(PairBlock::ALL[(k / p).min(3)], k % p)
        } else {
            let k = r - 2 - 6 * n - 4 * self.capacity;
            Slot::Motion(MotionBlock::ALL[(k / n.max(1)).min(5)], k % n.max(1))
        }
    }

    /// `out` = the values of the known, contiguous references from `first`,
    /// the pair blocks and the heat a segment at a time (no dispatch per
    /// value); the same values as [`Self::value`] of each.
    fn fill_range(&self, first: u32, out: &mut [f64]) {
        let (n, p) = (self.particle_count(), self.capacity);
        let (mut r, mut o) = (first, 0);
        while o < out.len() {
            let rest = out.len() - o;
            let taken = match self.locate(r) {
                Slot::Pair(block, k) => {
                    let m = (p - k).min(rest);
                    let q = &self.pairs;
                    let live = q.len().saturating_sub(k).min(m);
                    // slots past the list's end read 0
                    let k = k.min(q.len());
                    let dst = &mut out[o..o + m];
                    let ids = |d: &mut [f64], ids: &[u32]| {
                        d.iter_mut()
                            .zip(ids)
                            .for_each(|(d, &id)| *d = (id + 1) as f64)
                    };
                    match block {
                        PairBlock::I => ids(&mut dst[..live], &q.i[k..k + live]),
                        PairBlock::J => ids(&mut dst[..live], &q.j[k..k + live]),
                        PairBlock::Radius => dst[..live].copy_from_slice(&q.radius[k..k + live]),
                        PairBlock::Length => dst[..live].copy_from_slice(&q.length[k..k + live]),
                    }
                    dst[live..].fill(0.0);
                    m
                }
                Slot::Particle(block, id) => {
                    let m = (n - id).min(rest);
                    let (dst, p) = (&mut out[o..o + m], self.solver.particles());
                    // the unit's own arrays are in id order; the solver's through the index
                    let by_id = dst.iter_mut().zip(&self.index[id..id + m]);
                    match block {
                        Block::Heat => dst.copy_from_slice(&self.heat[id..id + m]),
                        Block::Temperature => dst.copy_from_slice(&self.temperature[id..id + m]),
                        Block::X => by_id.for_each(|(d, &i)| *d = p.position[i as usize].x),
                        Block::Y => by_id.for_each(|(d, &i)| *d = p.position[i as usize].y),
                        Block::Z => by_id.for_each(|(d, &i)| *d = p.position[i as usize].z),
                        Block::Radius => by_id.for_each(|(d, &i)| *d = p.radius[i as usize]),
                    }
                    m
                }
                slot => {
                    out[o] = self.value(slot, &self.index);
                    1
                }
            };
            o += taken;
            r += taken as u32;
        }
    }

    fn value(&self, slot: Slot, index: &[u32]) -> f64 {
        match slot {
            Slot::Time => self.time(),
            Slot::Particle(block, id) => {
                let i = index[id] as usize;
                let p = self.solver.particles();
                match block {
                    Block::X => p.position[i].x,
                    Block::Y => p.position[i].y,
                    Block::Z => p.position[i].z,
                    Block::Heat => self.heat[id],
                    Block::Temperature => self.temperature[id],
                    Block::Radius => p.radius[i],
                }
            }
            Slot::Motion(block, id) => {
                let i = index[id] as usize;
                let p = self.solver.particles();
                match block {
                    MotionBlock::Vx => p.velocity[i].x,
                    MotionBlock::Vy => p.velocity[i].y,
                    MotionBlock::Vz => p.velocity[i].z,
                    MotionBlock::Fx => p.force[i].x,
                    MotionBlock::Fy => p.force[i].y,
                    MotionBlock::Fz => p.force[i].z,
                }
            }
            Slot::PairCount => self.pairs.len() as f64,
            Slot::Pair(block, k) => {
                let q = &self.pairs;
                if k >= q.len() {
                    return 0.0;
                }
                match block {
                    PairBlock::I => (q.i[k] + 1) as f64,
                    PairBlock::J => (q.j[k] + 1) as f64,
                    PairBlock::Radius => q.radius[k],
                    PairBlock::Length => q.length[k],
                }
            }
        }
    }
}
