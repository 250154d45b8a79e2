//! The mechanical solver as a co-simulation unit (DESIGN.md §4).
//!
//! Value references, contiguous per block, per-particle blocks in id order
//! (N particles):
//!
//! | references        | name            | causality | unit                        |
//! |-------------------|-----------------|-----------|-----------------------------|
//! | 0                 | `time`          | output    | s                           |
//! | 1 .. N            | `x[1]`..`x[N]`  | output    | length label                |
//! | N+1 .. 2N         | `y[1]`..`y[N]`  | output    | length label                |
//! | 2N+1 .. 3N        | `z[1]`..`z[N]`  | output    | length label                |
//! | 3N+1 .. 4N        | `heat[1]`..     | output    | energy label                |
//! | 4N+1 .. 5N        | `T[1]`..`T[N]`  | input     | K                           |
//!
//! `heat[i]` is the mechanical energy dissipated into particle i over the last
//! communication step (the sum of the per-step `ParticleSet::dissipated` over
//! its sub-steps), as energy, not a rate. `T[i]` is stored by the unit for the
//! thermal expansion and temperature-dependent bonds of issue 4; it does not act
//! on the mechanics yet.

use crate::solver::MechanicalSolver;
use grit_coupling::unit::{Call, LifeCycle, Unit, UnitError, check_lengths, lookup};
use grit_coupling::{Causality, Variable};

/// Temperature every `T[i]` holds until it is set (K).
pub const DEFAULT_TEMPERATURE: f64 = 293.15;

/// Relative tolerance on a communication step being a whole number of Δt and on
/// the master's time matching the unit's.
const STEP_TOLERANCE: f64 = 1e-9;

/// A per-particle block of variables of [`MechanicalUnit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    X,
    Y,
    Z,
    Heat,
    Temperature,
}

impl Block {
    fn index(self) -> u32 {
        match self {
            Block::X => 0,
            Block::Y => 1,
            Block::Z => 2,
            Block::Heat => 3,
            Block::Temperature => 4,
        }
    }
}

/// Value reference of the `time` output.
pub const TIME_REFERENCE: u32 = 0;

/// A [`MechanicalSolver`] behind the [`Unit`] interface.
#[derive(Debug)]
pub struct MechanicalUnit {
    solver: MechanicalSolver,
    life: LifeCycle,
    variables: Vec<Variable>,
    /// Unit time minus solver time, set by `setup_experiment`.
    offset: f64,
    stop_time: Option<f64>,
    /// Energy dissipated into each particle over the last communication step, id order.
    heat: Vec<f64>,
    /// Temperatures set by the master, id order (not used yet).
    temperature: Vec<f64>,
}

impl MechanicalUnit {
    /// Wraps `solver`; `length` and `energy` are the unit labels of the
    /// positions and of the heat (e.g. "m" and "J").
    pub fn new(solver: MechanicalSolver, length: &str, energy: &str) -> Self {
        let n = solver.particles().len();
        let first = |b: Block| 1 + b.index() * n as u32;
        let mut variables = vec![Variable {
            name: "time".into(),
            value_reference: TIME_REFERENCE,
            causality: Causality::Output,
            unit: "s".into(),
            description: "time of the mechanical unit".into(),
        }];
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
                "particle temperature (stored, not used yet)",
            ),
        ] {
            let mut vars = Variable::block(name, first(block), n, causality, unit);
            for v in &mut vars {
                v.description = description.into();
            }
            variables.extend(vars);
        }
        MechanicalUnit {
            solver,
            life: LifeCycle::new(),
            variables,
            offset: 0.0,
            stop_time: None,
            heat: vec![0.0; n],
            temperature: vec![DEFAULT_TEMPERATURE; n],
        }
    }

    pub fn solver(&self) -> &MechanicalSolver {
        &self.solver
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

    /// Value reference of `block[id + 1]` (id from 0, the input order).
    pub fn reference(&self, block: Block, id: usize) -> u32 {
        assert!(id < self.particle_count(), "particle id {id} out of range");
        1 + block.index() * self.particle_count() as u32 + id as u32
    }

    /// The temperatures set by the master, in id order (K).
    pub fn temperatures(&self) -> &[f64] {
        &self.temperature
    }

    /// The heat of the last communication step, in id order.
    pub fn heat(&self) -> &[f64] {
        &self.heat
    }

    /// (block, id) of a per-particle value reference, `None` for `time`.
    fn locate(&self, reference: u32) -> Option<(Block, usize)> {
        let n = self.particle_count();
        let k = (reference as usize).checked_sub(1)?;
        let block = match k / n.max(1) {
            0 => Block::X,
            1 => Block::Y,
            2 => Block::Z,
            3 => Block::Heat,
            _ => Block::Temperature,
        };
        Some((block, k % n.max(1)))
    }

    fn value(&self, reference: u32, index: &[u32]) -> f64 {
        match self.locate(reference) {
            None => self.time(),
            Some((block, id)) => {
                let p = || &self.solver.particles().position[index[id] as usize];
                match block {
                    Block::X => p().x,
                    Block::Y => p().y,
                    Block::Z => p().z,
                    Block::Heat => self.heat[id],
                    Block::Temperature => self.temperature[id],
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
        if !start_time.is_finite() || stop_time.is_some_and(|s| s.is_nan() || s < start_time) {
            return Err(UnitError::StepFailed(format!(
                "setup experiment: start time {start_time} and stop time {stop_time:?} are not an interval"
            )));
        }
        self.offset = start_time - self.solver.time();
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
        for &r in refs {
            lookup(&self.variables, r)?;
        }
        let index = self.solver.index_of_id();
        for (o, &r) in out.iter_mut().zip(refs) {
            *o = self.value(r, &index);
        }
        Ok(())
    }

    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, refs.len(), values.len())?;
        // every reference is checked before any value is written
        for &r in refs {
            self.life.check_settable(lookup(&self.variables, r)?)?;
        }
        for (&r, &v) in refs.iter().zip(values) {
            // only the T block is settable
            if let Some((Block::Temperature, id)) = self.locate(r) {
                self.temperature[id] = v;
            }
        }
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.life.check(Call::DoStep)?;
        let time = self.time();
        let dt = self.solver.time_step();
        let offset = (current_time - time).abs();
        if offset.is_nan() || offset > STEP_TOLERANCE * time.abs().max(step.abs()) {
            return Err(UnitError::StepFailed(format!(
                "the step starts at t = {current_time:e} but the unit is at t = {time:e}"
            )));
        }
        let ratio = step / dt;
        let sub_steps = ratio.round();
        if !(sub_steps >= 1.0 && (ratio - sub_steps).abs() <= STEP_TOLERANCE * sub_steps) {
            return Err(UnitError::StepFailed(format!(
                "the communication step h = {step:e} is not a whole multiple of the mechanical step Δt = {dt:e} (h / Δt = {ratio})"
            )));
        }
        if let Some(stop) = self.stop_time
            && current_time + step > stop + STEP_TOLERANCE * stop.abs().max(step)
        {
            return Err(UnitError::StepFailed(format!(
                "the step to t = {:e} goes past the stop time {stop:e}",
                current_time + step
            )));
        }
        self.heat.iter_mut().for_each(|h| *h = 0.0);
        for _ in 0..sub_steps as u64 {
            self.solver.step();
            let p = self.solver.particles();
            for (&id, &d) in p.id.iter().zip(&p.dissipated) {
                self.heat[id as usize] += d;
            }
            if self.solver.went_non_finite() {
                return Err(UnitError::StepFailed(format!(
                    "a particle position went non-finite at t = {:e}",
                    self.time()
                )));
            }
        }
        self.life.advance(Call::DoStep)
    }

    fn terminate(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::Terminate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::spaced_spheres;
    use grit_coupling::State;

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
        let u = unit(n);
        let vars = u.variables();
        assert_eq!(vars.len(), 1 + 5 * n);
        for (k, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference, k as u32, "{}", v.name);
        }
        assert_eq!(vars[0].name, "time");
        assert_eq!(vars[0].unit, "s");
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "time", "x[1]", "x[2]", "x[3]", "y[1]", "y[2]", "y[3]", "z[1]", "z[2]", "z[3]",
                "heat[1]", "heat[2]", "heat[3]", "T[1]", "T[2]", "T[3]"
            ]
        );
        for v in &vars[..1 + 4 * n] {
            assert_eq!(v.causality, Causality::Output, "{}", v.name);
        }
        for v in &vars[1 + 4 * n..] {
            assert_eq!(v.causality, Causality::Input, "{}", v.name);
            assert_eq!(v.unit, "K");
        }
        assert!(vars[1..1 + 3 * n].iter().all(|v| v.unit == "m"));
        assert!(vars[1 + 3 * n..1 + 4 * n].iter().all(|v| v.unit == "J"));
        assert_eq!(u.reference(Block::Y, 1), 5);
        assert_eq!(u.reference(Block::Temperature, 2), 15);
        assert_eq!(vars[u.reference(Block::Heat, 0) as usize].name, "heat[1]");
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
