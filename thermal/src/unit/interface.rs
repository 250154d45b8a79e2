//! [`ThermalUnit`] behind the [`Unit`] trait: the life cycle and the
//! get/set of values here, the step in `step.rs`, the state in `state.rs`.

use super::ThermalUnit;
use super::layout::{Scalar, Slot};
use grit_coupling::Variables;
use grit_coupling::unit::{
    Call, PairView, ReferenceBlock, Unit, UnitError, check_interval, check_lengths,
};

impl Unit for ThermalUnit {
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
        if let Some(block) = ReferenceBlock::new(refs) {
            return self.get_real_block(block, out);
        }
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
        if let Some(block) = ReferenceBlock::new(refs) {
            return self.set_real_block(block, values);
        }
        self.life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, refs.len(), values.len())?;
        // every reference is checked before any value is written
        self.references
            .check_settable(&self.life, &self.variables, refs)?;
        for (&r, &v) in refs.iter().zip(values) {
            match self.layout.locate(r) {
                Some(Slot::Scalar(Scalar::PairCount)) => {
                    self.pair_count = v;
                    self.pairs_set_by_value();
                }
                Some(Slot::Block(b, k)) => {
                    if Self::is_pair_block(b) {
                        self.pairs_set_by_value();
                    }
                    if let Some(t) = self.input_block(b) {
                        t[k] = v;
                    }
                }
                Some(Slot::Scalar(_)) | None => {}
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

    /// Checked once (every reference before any value is written), copied a
    /// segment at a time.
    fn set_real_block(
        &mut self,
        block: ReferenceBlock<'_>,
        values: &[f64],
    ) -> Result<(), UnitError> {
        self.references
            .check_set_block(&self.life, &self.variables, block, values.len())?;
        self.set_range(block.first(), values);
        Ok(())
    }

    /// The pair inputs (`pair_count` and the four columns, exactly) of a
    /// list of at most P pairs; checked as `set_real_block`.
    fn set_pair_block(
        &mut self,
        block: ReferenceBlock<'_>,
        pairs: PairView<'_>,
    ) -> Result<bool, UnitError> {
        self.references
            .check_set_block(&self.life, &self.variables, block, pairs.block_len())?;
        let p = self.pair_capacity();
        let m = pairs.i.len();
        let whole = block.first() == self.layout.scalar(Scalar::PairCount)
            && pairs.capacity == p
            && m <= p
            && [pairs.j.len(), pairs.radius.len(), pairs.length.len()] == [m; 3];
        if whole {
            self.take_pairs(pairs);
        }
        Ok(whole)
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        self.advance(current_time, step)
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
        self.save()
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), UnitError> {
        self.restore(state)
    }
}
