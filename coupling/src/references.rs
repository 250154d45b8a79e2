//! Value references checked by table: the causality of every reference of a
//! unit ([`ReferenceTable`]), contiguous blocks of them ([`ReferenceBlock`],
//! the master's connections) and their checks before a get or a set.

use crate::unit::{Call, LifeCycle, State, UnitError, check_lengths};
use crate::variable::{Causality, Variables};

/// The causality of every value reference of a unit whose references are
/// 0, 1, …, len − 1 in the order of its variables, as the maximal runs of
/// references of one causality (a few per unit, not one entry per reference):
/// checks a list of references with a binary search over the runs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReferenceTable {
    /// The number of references.
    len: u32,
    /// The maximal runs of references of one causality: (first, causality),
    /// a run ending where the next begins.
    runs: Vec<(u32, Causality)>,
}

impl ReferenceTable {
    /// The table of `variables`; `None` unless their blocks hold the
    /// references 0, 1, … in declaration order.
    pub fn new(variables: &Variables) -> Option<Self> {
        let mut len = 0u32;
        let mut runs: Vec<(u32, Causality)> = Vec::new();
        for b in variables.blocks() {
            if b.first_reference != len {
                return None;
            }
            if runs.last().is_none_or(|&(_, c)| c != b.causality) {
                runs.push((len, b.causality));
            }
            len = len.checked_add(b.count)?;
        }
        Some(ReferenceTable { len, runs })
    }

    /// The causality of reference `r`, O(log runs); `None` when unknown.
    fn causality(&self, r: u32) -> Option<Causality> {
        if r >= self.len {
            return None;
        }
        let run = self.runs.partition_point(|&(first, _)| first <= r) - 1;
        Some(self.runs[run].1)
    }

    /// Refuses the first reference that is not one of the unit's.
    pub fn check_known(&self, refs: &[u32]) -> Result<(), UnitError> {
        match refs.iter().find(|&&r| r >= self.len) {
            Some(&r) => Err(UnitError::UnknownReference(r)),
            None => Ok(()),
        }
    }

    /// [`Self::check_known`] of the `count` references from `first`, in O(1).
    pub fn check_range(&self, first: u32, count: usize) -> Result<(), UnitError> {
        let len = self.len as u64;
        if count > 0 && first as u64 + count as u64 > len {
            return Err(UnitError::UnknownReference(first.max(self.len)));
        }
        Ok(())
    }

    /// Everything a get of `block` into `len` values checks before reading:
    /// the call allowed now, the lengths, the block known (O(1)).
    pub fn check_get_block(
        &self,
        life: &LifeCycle,
        block: ReferenceBlock<'_>,
        len: usize,
    ) -> Result<(), UnitError> {
        life.check(Call::GetReal)?;
        check_lengths(Call::GetReal, block.len(), len)?;
        self.check_range(block.first, block.len())
    }

    /// Everything a set of `block` from `len` values checks before writing
    /// any: the call allowed now, the lengths, every reference settable.
    pub fn check_set_block(
        &self,
        life: &LifeCycle,
        variables: &Variables,
        block: ReferenceBlock<'_>,
        len: usize,
    ) -> Result<(), UnitError> {
        life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, block.len(), len)?;
        self.check_settable_block(life, variables, block)
    }

    /// [`Self::check_settable`] of a block: O(log runs) when the block lies
    /// in one run of settable references (the master's connections), the
    /// list's check otherwise.
    pub fn check_settable_block(
        &self,
        life: &LifeCycle,
        variables: &Variables,
        block: ReferenceBlock<'_>,
    ) -> Result<(), UnitError> {
        if block.is_empty() {
            return Ok(());
        }
        if self.check_range(block.first, block.len()).is_err() {
            // the first reference refused in order, as the list's check
            return self.check_settable(life, variables, block.refs);
        }
        let run = self
            .runs
            .partition_point(|&(first, _)| first <= block.first)
            - 1;
        let end = self
            .runs
            .get(run + 1)
            .map_or(self.len as u64, |&(first, _)| first as u64);
        if settable(life, self.runs[run].1) && block.first as u64 + block.len() as u64 <= end {
            Ok(())
        } else {
            self.check_settable(life, variables, block.refs)
        }
    }

    /// Refuses the first reference that is unknown or may not be set now
    /// (as [`LifeCycle::check_settable`], whose message it gives): O(log runs)
    /// per reference.
    pub fn check_settable(
        &self,
        life: &LifeCycle,
        variables: &Variables,
        refs: &[u32],
    ) -> Result<(), UnitError> {
        for &r in refs {
            match self.causality(r) {
                None => return Err(UnitError::UnknownReference(r)),
                Some(c) if settable(life, c) => {}
                Some(_) => {
                    let variable = variables.get(r).ok_or(UnitError::UnknownReference(r))?;
                    life.check_settable(variable)?;
                }
            }
        }
        Ok(())
    }
}

/// Whether a variable of `causality` may be set now (as
/// [`LifeCycle::check_settable`]).
fn settable(life: &LifeCycle, causality: Causality) -> bool {
    match causality {
        Causality::Input => true,
        Causality::Parameter => life.state() != State::StepMode,
        Causality::Output | Causality::Local => false,
    }
}

/// A block of value references `first, first + 1, …, first + len − 1` (a
/// connection of the master): a unit checks it once and copies whole
/// segments ([`Unit::get_real_block`]); `refs` lists the same references for
/// the units that take them one by one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReferenceBlock<'a> {
    first: u32,
    refs: &'a [u32],
}

impl<'a> ReferenceBlock<'a> {
    /// The block of `refs`, when they are contiguous and increasing and not
    /// empty. Cost O(len).
    pub fn new(refs: &'a [u32]) -> Option<Self> {
        contiguous(refs).map(|first| ReferenceBlock { first, refs })
    }

    /// A block already known to be contiguous from `first` (the master checks
    /// its connections once).
    pub(crate) fn known(first: u32, refs: &'a [u32]) -> Self {
        debug_assert_eq!(contiguous(refs), Some(first));
        ReferenceBlock { first, refs }
    }

    pub fn first(&self) -> u32 {
        self.first
    }

    pub fn len(&self) -> usize {
        self.refs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.refs.is_empty()
    }

    pub fn refs(&self) -> &'a [u32] {
        self.refs
    }
}

/// The first of `refs` when they are contiguous and increasing (a block of
/// variables, as the master's connections are), for a unit's fast path of
/// get/set: one check at the ends and a copy per segment. None otherwise
/// (and for an empty list).
pub fn contiguous(refs: &[u32]) -> Option<u32> {
    let first = *refs.first()?;
    u32::try_from(refs.len() - 1).ok()?.checked_add(first)?;
    refs.windows(2).all(|w| w[1] == w[0] + 1).then_some(first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unit::test_states::*;
    use crate::variable::VariableBlock;

    #[test]
    fn a_block_is_checked_as_its_list_is() {
        // y[1..2] output, u[1..3] input, k parameter, z output
        let vars: Variables = [
            VariableBlock::array("y", 0, 2, Causality::Output, "m", ""),
            VariableBlock::array("u", 2, 3, Causality::Input, "m", ""),
            VariableBlock::array("k", 5, 1, Causality::Parameter, "m", ""),
            VariableBlock::array("z", 6, 1, Causality::Output, "m", ""),
        ]
        .into_iter()
        .collect();
        let table = ReferenceTable::new(&vars).unwrap();
        let list = |first: u32, len: u32| (first..first + len).collect::<Vec<u32>>();
        for state in STATES {
            let life = in_state(state);
            for (first, len) in [
                (2, 3),
                (3, 2),
                (2, 4),
                (5, 1),
                (1, 2),
                (6, 1),
                (4, 3),
                (0, 7),
                (6, 2),
                (7, 1),
            ] {
                let refs = list(first, len);
                let block = ReferenceBlock::new(&refs).unwrap();
                assert_eq!(block.first(), first);
                assert_eq!(
                    table.check_settable_block(&life, &vars, block),
                    table.check_settable(&life, &vars, &refs),
                    "{state:?}: {first}..{}",
                    first + len
                );
            }
        }
        let life = in_state(State::StepMode);
        let refs = list(2, 4);
        assert_eq!(
            table
                .check_settable_block(&life, &vars, ReferenceBlock::new(&refs).unwrap())
                .unwrap_err()
                .to_string(),
            "k[1] (value reference 5) is parameter and cannot be set after initialisation"
        );
        let refs = list(7, 2);
        assert_eq!(
            table.check_settable_block(&life, &vars, ReferenceBlock::new(&refs).unwrap()),
            Err(UnitError::UnknownReference(7))
        );
        assert!(ReferenceBlock::new(&[3, 5]).is_none());
        assert!(ReferenceBlock::new(&[]).is_none());
    }
}
