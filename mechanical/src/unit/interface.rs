//! [`MechanicalUnit`] behind the co-simulation [`Unit`] interface (FMI 2.0 life cycle).

use super::*;
use sub_steps::SubSteps;

impl Unit for MechanicalUnit {
    fn variables(&self) -> &Variables {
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
        if let Some(block) = ReferenceBlock::new(refs) {
            return self.get_real_block(block, out);
        }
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

    /// Checked at its ends, copied a segment at a time.
    fn get_real_block(&self, block: ReferenceBlock<'_>, out: &mut [f64]) -> Result<(), UnitError> {
        self.references
            .check_get_block(&self.life, block, out.len())?;
        self.fill_range(block.first(), out);
        Ok(())
    }

    /// The pair outputs (`pair_count` and the four columns, exactly) as the
    /// list held; any other block by values.
    fn get_pair_block(&self, block: ReferenceBlock<'_>) -> Result<Option<PairView<'_>>, UnitError> {
        self.references
            .check_get_block(&self.life, block, block.len())?;
        let q = &self.pairs;
        let whole =
            block.first() == self.pair_count_reference() && block.len() == 1 + 4 * self.capacity;
        Ok(whole.then_some(PairView {
            capacity: self.capacity,
            i: &q.i,
            j: &q.j,
            radius: &q.radius,
            length: &q.length,
        }))
    }

    /// Checked once; only the T block is settable, and is copied whole.
    fn set_real_block(
        &mut self,
        block: ReferenceBlock<'_>,
        values: &[f64],
    ) -> Result<(), UnitError> {
        self.references
            .check_set_block(&self.life, &self.variables, block, values.len())?;
        if !values.is_empty()
            && let Slot::Particle(Block::Temperature, id) = self.locate(block.first())
        {
            let m = values.len().min(self.temperature.len() - id);
            self.temperature[id..id + m].copy_from_slice(&values[..m]);
        }
        Ok(())
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.life.check(Call::DoStep)?;
        check_step(current_time, step, self.time(), self.stop_time)?;
        let plan = SubSteps::plan(step, self.solver.time_step())?;
        if self.solver.thermal().is_some() {
            // temperatures set before the step act over the whole step
            self.solver
                .set_temperatures(&self.temperature)
                .map_err(|e| UnitError::StepFailed(format!("temperatures refused: {e}")))?;
        }
        self.heat.iter_mut().for_each(|h| *h = 0.0);
        let taken = match plan {
            SubSteps::Whole(n) => self.sub_steps(n),
            SubSteps::Reduced {
                count,
                step: reduced,
            } => {
                let dt = self.solver.time_step();
                self.solver
                    .set_time_step(reduced)
                    .map_err(|e| UnitError::StepFailed(format!("sub-step refused: {e}")))?;
                let taken = self.sub_steps(count);
                // the scene's step, accepted when the solver was built
                self.solver
                    .set_time_step(dt)
                    .map_err(|e| UnitError::StepFailed(format!("the scene's step refused: {e}")))?;
                if taken.is_ok() {
                    // k sub-steps of h/k add up to h only to rounding: the
                    // unit's clock is put on the communication point
                    self.offset = current_time + step - self.solver.time();
                }
                taken
            }
        };
        self.refresh_index();
        taken?;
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
