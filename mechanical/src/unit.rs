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

use crate::setup::Dimension;
use crate::solver::{ConductionPairs, MechanicalSolver, MechanicalState};
use grit_coupling::unit::{
    Call, LifeCycle, ReferenceTable, STEP_TOLERANCE, Unit, UnitError, check_interval,
    check_lengths, check_step,
};
use grit_coupling::{Causality, Variable};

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
    variables: Vec<Variable>,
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
    /// neighbour list of 16 (3D) or 8 (2D) partners per particle.
    pub fn default_pair_capacity(solver: &MechanicalSolver) -> usize {
        let n = solver.particles().len();
        let per_particle = match solver.domain().dimension {
            Dimension::Three => 8,
            Dimension::Two => 4,
        };
        solver.bond_count() + per_particle * n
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
        let first = |b: Block| 1 + b.index() * n as u32;
        let pair_first = |b: PairBlock| 2 + 6 * n as u32 + b.index() * capacity as u32;
        let mut variables = vec![Variable {
            name: "time".into(),
            value_reference: TIME_REFERENCE,
            causality: Causality::Output,
            unit: "s".into(),
            description: "time of the mechanical unit".into(),
        }];
        fn push_block(
            variables: &mut Vec<Variable>,
            (name, first, count): (&str, u32, usize),
            causality: Causality,
            unit: &str,
            description: &str,
        ) {
            let mut vars = Variable::block(name, first, count, causality, unit);
            for v in &mut vars {
                v.description = description.into();
            }
            variables.extend(vars);
        }
        for (name, block, causality, unit, description) in [
            ("x", Block::X, Causality::Output, length, "position x"),
            ("y", Block::Y, Causality::Output, length, "position y"),
            ("z", Block::Z, Causality::Output, length, "position z"),
            (
                "heat",
                Block::Heat,
                Causality::Output,
                energy,
                "mechanical energy dissipated into the particle over the last communication step",
            ),
            (
                "T",
                Block::Temperature,
                Causality::Input,
                "K",
                "particle temperature; acts on radii and joints when the scene has thermal coupling",
            ),
            (
                "radius",
                Block::Radius,
                Causality::Output,
                length,
                "particle radius R = R⁰ (1 + β (T − T_ref))",
            ),
        ] {
            push_block(
                &mut variables,
                (name, first(block), n),
                causality,
                unit,
                description,
            );
        }
        variables.push(Variable {
            name: "pair_count".into(),
            value_reference: 1 + 6 * n as u32,
            causality: Causality::Output,
            unit: "1".into(),
            description: "number of conduction pairs (≤ P)".into(),
        });
        for (name, block, unit, description) in [
            (
                "pair_i",
                PairBlock::I,
                "1",
                "first particle id of the pair (1-based)",
            ),
            (
                "pair_j",
                PairBlock::J,
                "1",
                "second particle id of the pair (1-based), > pair_i",
            ),
            (
                "pair_radius",
                PairBlock::Radius,
                length,
                "contact radius √(R* δ) (0 when apart), or joint radius min(R_i, R_j)",
            ),
            (
                "pair_length",
                PairBlock::Length,
                length,
                "0 for a contact, centre distance for a joint",
            ),
        ] {
            push_block(
                &mut variables,
                (name, pair_first(block), capacity),
                Causality::Output,
                unit,
                description,
            );
        }
        let motion_first =
            |b: MotionBlock| 2 + 6 * n as u32 + 4 * capacity as u32 + b.index() * n as u32;
        let velocity = format!("{length}/s");
        let force = format!("{energy}/{length}");
        for (name, block, unit, description) in [
            ("vx", MotionBlock::Vx, &velocity, "velocity x"),
            ("vy", MotionBlock::Vy, &velocity, "velocity y"),
            ("vz", MotionBlock::Vz, &velocity, "velocity z"),
            ("fx", MotionBlock::Fx, &force, "contact and joint force x"),
            ("fy", MotionBlock::Fy, &force, "contact and joint force y"),
            ("fz", MotionBlock::Fz, &force, "contact and joint force z"),
        ] {
            push_block(
                &mut variables,
                (name, motion_first(block), n),
                Causality::Output,
                unit,
                description,
            );
        }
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

impl Unit for MechanicalUnit {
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
        self.offset = start_time - self.solver.time();
        self.stop_time = stop_time;
        self.life.advance(Call::SetupExperiment)
    }

    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::EnterInitializationMode)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.life.check(Call::ExitInitializationMode)?;
        if let Some(m) = self.overflow {
            return Err(self.overflow_error(m));
        }
        self.life.advance(Call::ExitInitializationMode)
    }

    fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError> {
        self.life.check(Call::GetReal)?;
        check_lengths(Call::GetReal, refs.len(), out.len())?;
        self.references.check_known(refs)?;
        for (o, &r) in out.iter_mut().zip(refs) {
            *o = self.value(self.locate(r), &self.index);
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
            // only the T block is settable
            if let Slot::Particle(Block::Temperature, id) = self.locate(r) {
                self.temperature[id] = v;
            }
        }
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.life.check(Call::DoStep)?;
        let dt = self.solver.time_step();
        check_step(current_time, step, self.time(), self.stop_time)?;
        let ratio = step / dt;
        let sub_steps = ratio.round();
        if !(sub_steps >= 1.0 && (ratio - sub_steps).abs() <= STEP_TOLERANCE * sub_steps) {
            return Err(UnitError::StepFailed(format!(
                "the communication step h = {step:e} is not a whole multiple of the mechanical step Δt = {dt:e} (h / Δt = {ratio})"
            )));
        }
        if self.solver.thermal().is_some() {
            // temperatures set before the step act over the whole step
            self.solver
                .set_temperatures(&self.temperature)
                .map_err(|e| UnitError::StepFailed(format!("temperatures refused: {e}")))?;
        }
        self.heat.iter_mut().for_each(|h| *h = 0.0);
        for _ in 0..sub_steps as u64 {
            self.solver.step();
            let p = self.solver.particles();
            for (&id, &d) in p.id.iter().zip(&p.dissipated) {
                self.heat[id as usize] += d;
            }
            if self.solver.went_non_finite() {
                self.refresh_index();
                return Err(UnitError::StepFailed(format!(
                    "a particle position went non-finite at t = {:e}",
                    self.time()
                )));
            }
        }
        self.refresh_index();
        self.solver.conduction_pairs(&mut self.pairs);
        self.check_capacity();
        if let Some(m) = self.overflow {
            return Err(self.overflow_error(m));
        }
        self.life.advance(Call::DoStep)
    }

    fn terminate(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::Terminate)
    }

    fn save_state(&self) -> Result<Vec<u8>, UnitError> {
        grit_coupling::state::encode(&UnitState {
            life: self.life,
            offset: self.offset,
            stop_time: self.stop_time,
            solver: self.solver.state(),
            heat: self.heat.clone(),
            temperature: self.temperature.clone(),
            pairs: self.pairs.clone(),
            overflow: self.overflow,
        })
        .map_err(UnitError::from)
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), UnitError> {
        let s: UnitState = grit_coupling::state::decode(state)?;
        let n = self.particle_count();
        let q = &s.pairs;
        if s.heat.len() != n
            || s.temperature.len() != n
            || [q.j.len(), q.radius.len(), q.length.len()] != [q.i.len(); 3]
            || q.i.len() > self.capacity
        {
            return Err(UnitError::State(
                "the state is of another mechanical unit (particle or pair counts)".into(),
            ));
        }
        self.solver
            .restore(s.solver)
            .map_err(|e| UnitError::State(e.to_string()))?;
        self.life = s.life;
        self.offset = s.offset;
        self.stop_time = s.stop_time;
        self.heat = s.heat;
        self.temperature = s.temperature;
        self.pairs = s.pairs;
        self.overflow = s.overflow;
        self.refresh_index();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::spaced_spheres;
    use grit_coupling::State;

    impl MechanicalUnit {
        /// Inverse of `locate`, for the layout test.
        fn value_reference_of_slot(&self, slot: Slot) -> u32 {
            match slot {
                Slot::Time => TIME_REFERENCE,
                Slot::Particle(b, id) => self.reference(b, id),
                Slot::PairCount => self.pair_count_reference(),
                Slot::Pair(b, k) => self.pair_reference(b, k),
                Slot::Motion(b, id) => self.motion_reference(b, id),
            }
        }
    }

    fn unit(n: usize) -> MechanicalUnit {
        MechanicalUnit::new(MechanicalSolver::new(&spaced_spheres(n)).unwrap(), "m", "J")
    }

    fn initialised(n: usize) -> MechanicalUnit {
        let mut u = unit(n);
        u.setup_experiment(0.0, None).unwrap();
        u.enter_initialization_mode().unwrap();
        u.exit_initialization_mode().unwrap();
        u
    }

    #[test]
    fn variables_are_contiguous_blocks_in_id_order() {
        let n = 3;
        let solver = MechanicalSolver::new(&spaced_spheres(n)).unwrap();
        let u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 2);
        let vars = u.variables();
        assert_eq!(vars.len(), 2 + 12 * n + 4 * 2);
        for (k, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference, k as u32, "{}", v.name);
        }
        assert_eq!(vars[0].name, "time");
        assert_eq!(vars[0].unit, "s");
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "time",
                "x[1]",
                "x[2]",
                "x[3]",
                "y[1]",
                "y[2]",
                "y[3]",
                "z[1]",
                "z[2]",
                "z[3]",
                "heat[1]",
                "heat[2]",
                "heat[3]",
                "T[1]",
                "T[2]",
                "T[3]",
                "radius[1]",
                "radius[2]",
                "radius[3]",
                "pair_count",
                "pair_i[1]",
                "pair_i[2]",
                "pair_j[1]",
                "pair_j[2]",
                "pair_radius[1]",
                "pair_radius[2]",
                "pair_length[1]",
                "pair_length[2]",
                "vx[1]",
                "vx[2]",
                "vx[3]",
                "vy[1]",
                "vy[2]",
                "vy[3]",
                "vz[1]",
                "vz[2]",
                "vz[3]",
                "fx[1]",
                "fx[2]",
                "fx[3]",
                "fy[1]",
                "fy[2]",
                "fy[3]",
                "fz[1]",
                "fz[2]",
                "fz[3]"
            ]
        );
        for (k, v) in vars.iter().enumerate() {
            let input = (1 + 4 * n..1 + 5 * n).contains(&k);
            let expected = if input {
                Causality::Input
            } else {
                Causality::Output
            };
            assert_eq!(v.causality, expected, "{}", v.name);
        }
        assert!(vars[1 + 4 * n..1 + 5 * n].iter().all(|v| v.unit == "K"));
        assert!(vars[1..1 + 3 * n].iter().all(|v| v.unit == "m"));
        assert!(vars[1 + 3 * n..1 + 4 * n].iter().all(|v| v.unit == "J"));
        assert!(vars[1 + 5 * n..1 + 6 * n].iter().all(|v| v.unit == "m"));
        assert!(vars[1 + 6 * n..2 + 6 * n + 4].iter().all(|v| v.unit == "1"));
        assert!(
            vars[2 + 6 * n + 4..2 + 6 * n + 8]
                .iter()
                .all(|v| v.unit == "m")
        );
        assert!(
            vars[2 + 6 * n + 8..2 + 9 * n + 8]
                .iter()
                .all(|v| v.unit == "m/s")
        );
        assert!(vars[2 + 9 * n + 8..].iter().all(|v| v.unit == "J/m"));
        assert_eq!(u.motion_reference(MotionBlock::Vx, 0), 2 + 6 * 3 + 8);
        assert_eq!(u.motion_reference(MotionBlock::Fz, 2), 2 + 12 * 3 + 8 - 1);
        assert_eq!(u.reference(Block::Y, 1), 5);
        assert_eq!(u.reference(Block::Temperature, 2), 15);
        assert_eq!(u.reference(Block::Radius, 0), 16);
        assert_eq!(u.pair_count_reference(), 19);
        assert_eq!(u.pair_reference(PairBlock::I, 1), 21);
        assert_eq!(u.pair_reference(PairBlock::Length, 1), 27);
        assert_eq!(vars[u.reference(Block::Heat, 0) as usize].name, "heat[1]");
        for (k, v) in vars.iter().enumerate() {
            assert_eq!(
                u.value_reference_of_slot(u.locate(k as u32)),
                k as u32,
                "{}",
                v.name
            );
        }
    }

    #[test]
    fn default_pair_capacity_is_joints_plus_8n_in_3d_and_4n_in_2d() {
        let u = unit(5);
        assert_eq!(u.pair_capacity(), 8 * 5);
        let mut s = spaced_spheres(5);
        s.dimension = Dimension::Two;
        for p in &mut s.particles {
            p.position.y = 0.0;
        }
        let u = MechanicalUnit::new(MechanicalSolver::new(&s).unwrap(), "m", "J");
        assert_eq!(u.pair_capacity(), 4 * 5);
        // two touching spheres of one solid: one joint
        let mut s = spaced_spheres(2);
        s.particles[1].position = s.particles[0].position + crate::Vec3::new(2.0, 0.0, 0.0);
        s.solids.push(crate::setup::SolidSpec {
            name: "s".into(),
            bond: crate::setup::BondLawSpec {
                stiffness: 1.0e3,
                tangential_stiffness: 1.0e2,
                damping: 0.1,
                rupture: crate::setup::RuptureSpec::Unbreakable,
            }
            .into(),
            tolerance: 0.01,
            pair_laws: Vec::new(),
        });
        for p in &mut s.particles {
            p.solid = Some(0);
        }
        let u = MechanicalUnit::new(MechanicalSolver::new(&s).unwrap(), "m", "J");
        assert_eq!(u.solver().bond_count(), 1);
        assert_eq!(u.pair_capacity(), 1 + 8 * 2);
    }

    /// Three unit spheres: ids 0 and 2 overlap by 0.02, id 1 is far away.
    fn overlapping() -> crate::setup::MechanicalSetup {
        let mut s = spaced_spheres(3);
        s.particles[2].position = crate::Vec3::zeros();
        s.particles[0].position = crate::Vec3::new(1.98, 0.0, 0.0);
        s.particles[1].position = crate::Vec3::new(10.0, 0.0, 0.0);
        s
    }

    #[test]
    fn pair_outputs_hold_the_pair_list_with_ids_from_1() {
        let solver = MechanicalSolver::new(&overlapping()).unwrap();
        let mut u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 2);
        u.enter_initialization_mode().unwrap();
        let refs = [
            u.pair_count_reference(),
            u.pair_reference(PairBlock::I, 0),
            u.pair_reference(PairBlock::J, 0),
            u.pair_reference(PairBlock::Radius, 0),
            u.pair_reference(PairBlock::Length, 0),
            u.pair_reference(PairBlock::I, 1),
            u.pair_reference(PairBlock::Radius, 1),
            u.reference(Block::Radius, 1),
        ];
        let mut out = [f64::NAN; 8];
        u.get_real(&refs, &mut out).unwrap();
        // a = √(R* δ) with R* = ½, δ = 0.02: 0.1; tolerance: round-off
        let a = (0.5f64 * (2.0 - 1.98)).sqrt();
        assert_eq!(out[..3], [1.0, 1.0, 3.0]);
        assert!((out[3] - a).abs() < 1e-15, "{}", out[3]);
        assert_eq!(out[4..], [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_pair_list_longer_than_the_capacity_is_refused_naming_the_key() {
        let solver = MechanicalSolver::new(&overlapping()).unwrap();
        let mut u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 0);
        u.enter_initialization_mode().unwrap();
        let e = u.exit_initialization_mode().unwrap_err().to_string();
        assert!(
            e.contains("is 1 long") && e.contains("P = 0") && e.contains(PAIR_CAPACITY_KEY),
            "{e}"
        );
        assert_eq!(
            u.life_cycle().state(),
            grit_coupling::State::InitializationMode
        );
    }

    #[test]
    fn temperatures_are_stored_and_set_checks_everything_first() {
        let mut u = unit(2);
        let (t1, t2) = (
            u.reference(Block::Temperature, 0),
            u.reference(Block::Temperature, 1),
        );
        // inputs can be set before initialisation
        u.set_real(&[t2], &[400.0]).unwrap();
        assert_eq!(u.temperatures(), [DEFAULT_TEMPERATURE, 400.0]);
        // one bad reference and nothing is written
        let x1 = u.reference(Block::X, 0);
        let e = u.set_real(&[t1, x1], &[500.0, 1.0]).unwrap_err();
        assert!(matches!(e, UnitError::NotSettable { reference, .. } if reference == x1));
        assert_eq!(
            e.to_string(),
            "x[1] (value reference 1) is output and cannot be set"
        );
        assert_eq!(
            u.set_real(&[t1, 99], &[1.0, 2.0]),
            Err(UnitError::UnknownReference(99))
        );
        assert_eq!(u.temperatures(), [DEFAULT_TEMPERATURE, 400.0]);
        assert!(matches!(
            u.set_real(&[t1], &[1.0, 2.0]),
            Err(UnitError::LengthMismatch { .. })
        ));
        assert!(matches!(
            u.set_real(&[TIME_REFERENCE], &[1.0]),
            Err(UnitError::NotSettable { .. })
        ));
    }

    #[test]
    fn setup_experiment_shifts_the_time_and_sets_the_stop_time() {
        let mut u = unit(2);
        u.setup_experiment(5.0, Some(5.0 + 3.0 * u.solver().time_step()))
            .unwrap();
        u.enter_initialization_mode().unwrap();
        u.exit_initialization_mode().unwrap();
        let dt = u.solver().time_step();
        let mut t = [0.0];
        u.get_real(&[TIME_REFERENCE], &mut t).unwrap();
        assert_eq!(t[0], 5.0);
        u.do_step(5.0, 2.0 * dt).unwrap();
        u.get_real(&[TIME_REFERENCE], &mut t).unwrap();
        assert!((t[0] - (5.0 + 2.0 * dt)).abs() < 1e-12);
        let e = u.do_step(t[0], 2.0 * dt).unwrap_err();
        assert!(e.to_string().contains("past the stop time"), "{e}");
        u.do_step(t[0], dt).unwrap();
        assert_eq!(u.life_cycle().state(), State::StepMode);
    }

    #[test]
    fn bad_steps_are_refused_and_leave_the_unit_unchanged() {
        let mut u = initialised(2);
        let dt = u.solver().time_step();
        let e = u.do_step(0.0, 2.5 * dt).unwrap_err();
        assert!(e.to_string().contains("not a whole multiple"), "{e}");
        for h in [0.0, -dt, 0.4 * dt, f64::NAN] {
            assert!(u.do_step(0.0, h).is_err(), "h = {h}");
        }
        let e = u.do_step(dt, dt).unwrap_err();
        assert!(e.to_string().contains("but the unit is at"), "{e}");
        assert_eq!(u.solver().steps(), 0);
        // within 1e-9 relative is a whole multiple
        u.do_step(0.0, 4.0 * dt * (1.0 + 1e-12)).unwrap();
        assert_eq!(u.solver().steps(), 4);
    }

    #[test]
    fn out_of_order_calls_are_refused() {
        let mut u = unit(2);
        let mut out = [0.0];
        assert_eq!(
            u.get_real(&[0], &mut out),
            Err(UnitError::OutOfOrder {
                call: Call::GetReal,
                state: State::Instantiated
            })
        );
        assert!(u.do_step(0.0, u.solver().time_step()).is_err());
        assert!(u.exit_initialization_mode().is_err());
        assert!(u.terminate().is_err());
        u.enter_initialization_mode().unwrap();
        assert_eq!(
            u.setup_experiment(0.0, None).unwrap_err().to_string(),
            "fmi2SetupExperiment is not allowed in state InitializationMode"
        );
        assert!(u.do_step(0.0, u.solver().time_step()).is_err());
        u.exit_initialization_mode().unwrap();
        assert!(u.enter_initialization_mode().is_err());
        u.terminate().unwrap();
        let dt = u.solver().time_step();
        assert_eq!(
            u.do_step(0.0, dt).unwrap_err().to_string(),
            "fmi2DoStep is not allowed in state Terminated"
        );
        assert!(
            u.set_real(&[u.reference(Block::Temperature, 0)], &[1.0])
                .is_err()
        );
        // outputs stay readable after terminate
        u.get_real(&[0], &mut out).unwrap();
        assert_eq!(u.solver().steps(), 0);
    }
}
