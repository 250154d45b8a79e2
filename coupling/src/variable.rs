//! Variable descriptions of a co-simulation unit (FMI 2.0 §2.2.7), stored as
//! blocks.
//!
//! A unit's per-particle fields are arrays of scalars `T[1]`, `T[2]`, … with
//! contiguous value references and one causality, unit and description. The
//! table [`Variables`] stores one [`VariableBlock`] per array (and one per
//! scalar such as `time`), never one entry per scalar: its size is O(blocks),
//! independent of the number of particles. [`Variable`] is a view of one
//! scalar of a block, its name formatted when asked for.

use std::borrow::Cow;

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

impl Causality {
    /// The attribute value in a modelDescription.xml.
    pub fn as_fmi(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// `count` scalars sharing a name, causality, unit and description, with the
/// value references `first_reference`, `first_reference + 1`, …
///
/// With `first_index` = `Some(i)` the scalars are the array elements
/// `name[i]`, `name[i + 1]`, … (grit's arrays start at 1); with `None` the
/// block is the one scalar `name` (count 1, no brackets).
#[derive(Debug, Clone, PartialEq)]
pub struct VariableBlock {
    pub name: String,
    pub first_index: Option<u32>,
    pub first_reference: u32,
    pub count: u32,
    pub causality: Causality,
    pub unit: String,
    pub description: String,
}

impl VariableBlock {
    /// The one scalar `name` with value reference `reference`.
    pub fn scalar(
        name: &str,
        reference: u32,
        causality: Causality,
        unit: &str,
        description: &str,
    ) -> Self {
        VariableBlock {
            name: name.into(),
            first_index: None,
            first_reference: reference,
            count: 1,
            causality,
            unit: unit.into(),
            description: description.into(),
        }
    }

    /// The array `name[1]`…`name[count]` from `first_reference`.
    pub fn array(
        name: &str,
        first_reference: u32,
        count: usize,
        causality: Causality,
        unit: &str,
        description: &str,
    ) -> Self {
        let count = u32::try_from(count).expect("a block of at most 2³² − 1 variables");
        VariableBlock {
            name: name.into(),
            first_index: Some(1),
            first_reference,
            count,
            causality,
            unit: unit.into(),
            description: description.into(),
        }
    }

    /// The same block starting at array index `index` instead of 1 (a single
    /// element `name[index]` with a description of its own).
    pub fn from_index(self, index: u32) -> Self {
        VariableBlock {
            first_index: Some(index),
            ..self
        }
    }

    /// The name of the scalar `offset` of the block: `name`, or `name[k]`
    /// with k = first index + offset.
    pub fn scalar_name(&self, offset: u32) -> Cow<'_, str> {
        match self.first_index {
            None => Cow::Borrowed(&self.name),
            Some(i) => Cow::Owned(format!("{}[{}]", self.name, i + offset)),
        }
    }

    /// One past the last value reference (as u64: no overflow).
    fn end_reference(&self) -> u64 {
        self.first_reference as u64 + self.count as u64
    }

    /// The heap bytes the block holds (its strings).
    fn heap_bytes(&self) -> usize {
        self.name.capacity() + self.unit.capacity() + self.description.capacity()
    }
}

/// One scalar of a [`Variables`] table: a view into its block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable<'a> {
    block: &'a VariableBlock,
    offset: u32,
}

impl<'a> Variable<'a> {
    /// The structured name: the block's name, or `name[k]` for an array element.
    pub fn name(&self) -> Cow<'a, str> {
        self.block.scalar_name(self.offset)
    }

    /// The array index k of `name[k]`; `None` for a scalar.
    pub fn index(&self) -> Option<u32> {
        self.block.first_index.map(|i| i + self.offset)
    }

    pub fn value_reference(&self) -> u32 {
        self.block.first_reference + self.offset
    }

    pub fn causality(&self) -> Causality {
        self.block.causality
    }

    pub fn unit(&self) -> &'a str {
        &self.block.unit
    }

    pub fn description(&self) -> &'a str {
        &self.block.description
    }

    /// The block the scalar belongs to.
    pub fn block(&self) -> &'a VariableBlock {
        self.block
    }
}

/// Every variable of a unit, as blocks in declaration order (the order of
/// `ModelVariables` in a modelDescription.xml).
///
/// Stores one [`VariableBlock`] per array or scalar: O(blocks) memory.
/// [`Variables::get`] by value reference is a binary search, O(log blocks),
/// when the references increase along the declaration order (every grit unit)
/// and a scan of the blocks otherwise; [`Variables::find`] by name is a scan of
/// the blocks, O(blocks); [`Variables::iter`] yields the scalars in
/// declaration order, O(1) each.
#[derive(Debug, Clone, PartialEq)]
pub struct Variables {
    blocks: Vec<VariableBlock>,
    /// The number of scalars.
    len: usize,
    /// Whether each block's references follow the previous block's (the
    /// binary search of `get`).
    increasing: bool,
}

impl Variables {
    /// An empty table.
    pub fn new() -> Self {
        Variables {
            blocks: Vec::new(),
            len: 0,
            increasing: true,
        }
    }

    /// Appends `block` (nothing when it is empty).
    ///
    /// # Panics
    /// When a scalar block (no `first_index`) has a count other than 1, or the
    /// references or indices of the block pass 2³² − 1.
    pub fn push(&mut self, block: VariableBlock) {
        if block.count == 0 {
            return;
        }
        assert!(
            block.first_index.is_some() || block.count == 1,
            "the scalar {} is a block of one",
            block.name
        );
        assert!(
            block.end_reference() <= 1 << 32
                && block
                    .first_index
                    .is_none_or(|i| i as u64 + block.count as u64 <= 1 << 32),
            "the block {} passes 2³² − 1",
            block.name
        );
        if let Some(last) = self.blocks.last() {
            self.increasing &= last.end_reference() <= block.first_reference as u64;
        }
        self.len += block.count as usize;
        self.blocks.push(block);
    }

    /// Appends the scalar `name` (a modelDescription.xml's `ScalarVariable`):
    /// an array element `base[k]` that continues the last block (same base,
    /// index k and reference next, same causality, unit and description)
    /// extends it, any other name starts a block.
    pub fn push_scalar(
        &mut self,
        name: &str,
        reference: u32,
        causality: Causality,
        unit: &str,
        description: &str,
    ) {
        let parsed = split_index(name);
        if let (Some((base, k)), Some(last)) = (parsed, self.blocks.last_mut())
            && last.name == base
            && last.first_index.map(|i| i as u64 + last.count as u64) == Some(k as u64)
            && last.end_reference() == reference as u64
            && last.causality == causality
            && last.unit == unit
            && last.description == description
        {
            last.count += 1;
            self.len += 1;
            return;
        }
        let block = match parsed {
            Some((base, k)) => {
                VariableBlock::array(base, reference, 1, causality, unit, description).from_index(k)
            }
            None => VariableBlock::scalar(name, reference, causality, unit, description),
        };
        self.push(block);
    }

    /// The number of scalars.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The blocks, in declaration order.
    pub fn blocks(&self) -> &[VariableBlock] {
        &self.blocks
    }

    /// The scalar with value reference `reference` (the first declared, for
    /// an alias): O(log blocks) when the references increase along the
    /// blocks, O(blocks) otherwise.
    pub fn get(&self, reference: u32) -> Option<Variable<'_>> {
        let within = |b: &VariableBlock| {
            b.first_reference <= reference && (reference as u64) < b.end_reference()
        };
        let block = if self.increasing {
            let k = self
                .blocks
                .partition_point(|b| b.first_reference <= reference);
            self.blocks[..k].last().filter(|b| within(b))?
        } else {
            self.blocks.iter().find(|b| within(b))?
        };
        Some(Variable {
            block,
            offset: reference - block.first_reference,
        })
    }

    /// The scalar named `name` (`time`, or `x[3]` an element of an array):
    /// O(blocks).
    pub fn find(&self, name: &str) -> Option<Variable<'_>> {
        let parsed = split_index(name);
        self.blocks.iter().find_map(|block| {
            let offset = match (block.first_index, parsed) {
                (None, _) => (block.name == name).then_some(0)?,
                // k − first only for k ≥ first (`T[0]` of an array from 1)
                (Some(first), Some((base, k))) => (k.checked_sub(first))
                    .filter(|&offset| block.name == base && offset < block.count)?,
                (Some(_), None) => None?,
            };
            Some(Variable { block, offset })
        })
    }

    /// The elements `name[1]`, `name[2]`, … in index order, up to the first
    /// index missing: O(blocks) per block of the array, O(1) per element.
    pub fn array<'a>(&'a self, name: &'a str) -> impl Iterator<Item = Variable<'a>> + 'a {
        let mut next = 1u32;
        let mut current: Option<(&VariableBlock, u32)> = None;
        std::iter::from_fn(move || {
            if let Some((block, offset)) = current
                && offset < block.count
            {
                current = Some((block, offset + 1));
                next = next.checked_add(1)?;
                return Some(Variable { block, offset });
            }
            let k = next;
            let block = self.blocks.iter().find(|b| {
                b.name == name && b.first_index.is_some_and(|i| i <= k && k - i < b.count)
            })?;
            let offset = k - block.first_index.unwrap_or(0);
            current = Some((block, offset + 1));
            next = next.checked_add(1)?;
            Some(Variable { block, offset })
        })
    }

    /// Every scalar, in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = Variable<'_>> + '_ {
        self.blocks
            .iter()
            .flat_map(|block| (0..block.count).map(move |offset| Variable { block, offset }))
    }

    /// The heap bytes the table holds: the blocks and their strings, O(blocks).
    pub fn heap_bytes(&self) -> usize {
        self.blocks.capacity() * std::mem::size_of::<VariableBlock>()
            + self
                .blocks
                .iter()
                .map(VariableBlock::heap_bytes)
                .sum::<usize>()
    }
}

impl Default for Variables {
    fn default() -> Self {
        Variables::new()
    }
}

impl FromIterator<VariableBlock> for Variables {
    fn from_iter<I: IntoIterator<Item = VariableBlock>>(blocks: I) -> Self {
        let mut v = Variables::new();
        for b in blocks {
            v.push(b);
        }
        v
    }
}

/// `base[k]` as (base, k), for a single index k in canonical decimal (no sign,
/// no leading zero, at most 2³² − 1); `None` for any other name.
pub fn split_index(name: &str) -> Option<(&str, u32)> {
    let (base, rest) = name.strip_suffix(']')?.rsplit_once('[')?;
    if base.is_empty()
        || rest.is_empty()
        || !rest.bytes().all(|b| b.is_ascii_digit())
        || (rest.len() > 1 && rest.starts_with('0'))
    {
        return None;
    }
    Some((base, rest.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// time (0), T[1..=3] (1..=3), q[2] (4, its own description), k (10).
    fn table() -> Variables {
        [
            VariableBlock::scalar("time", 0, Causality::Output, "s", "time"),
            VariableBlock::array("T", 1, 3, Causality::Output, "K", "temperature"),
            VariableBlock::array("q", 4, 1, Causality::Input, "W", "second").from_index(2),
            VariableBlock::array("empty", 5, 0, Causality::Input, "W", ""),
            VariableBlock::scalar("k", 10, Causality::Parameter, "", ""),
        ]
        .into_iter()
        .collect()
    }

    #[test]
    fn get_and_iter_on_block_boundaries() {
        let v = table();
        assert_eq!(v.len(), 6);
        assert_eq!(v.blocks().len(), 4, "the empty block is left out");
        let time = v.get(0).unwrap();
        assert_eq!(
            (time.name(), time.index(), time.unit(), time.description()),
            ("time".into(), None, "s", "time")
        );
        // first and last of a block, one past its end
        assert_eq!(v.get(1).unwrap().name(), "T[1]");
        assert_eq!(v.get(3).unwrap().name(), "T[3]");
        assert_eq!(v.get(3).unwrap().index(), Some(3));
        let q = v.get(4).unwrap();
        assert_eq!((q.name(), q.causality()), ("q[2]".into(), Causality::Input));
        assert_eq!(q.description(), "second");
        // a gap in the references, the last, one past the end
        assert!(v.get(5).is_none() && v.get(9).is_none());
        assert_eq!(v.get(10).unwrap().name(), "k");
        assert!(v.get(11).is_none() && v.get(u32::MAX).is_none());
        let names: Vec<(String, u32)> = v
            .iter()
            .map(|x| (x.name().into_owned(), x.value_reference()))
            .collect();
        assert_eq!(
            names,
            [
                ("time".into(), 0),
                ("T[1]".into(), 1),
                ("T[2]".into(), 2),
                ("T[3]".into(), 3),
                ("q[2]".into(), 4),
                ("k".into(), 10)
            ]
        );
        for x in v.iter() {
            assert_eq!(v.get(x.value_reference()), Some(x));
            assert_eq!(v.find(&x.name()), Some(x));
        }
    }

    #[test]
    fn find_parses_the_index() {
        let v = table();
        assert_eq!(v.find("T[2]").unwrap().value_reference(), 2);
        for missing in ["T", "T[0]", "T[4]", "T[02]", "q[1]", "time[1]", "k[1]", "x"] {
            assert!(v.find(missing).is_none(), "{missing}");
        }
        assert_eq!(split_index("a.b[12]"), Some(("a.b", 12)));
        assert_eq!(split_index("a[1,2]"), None);
        assert_eq!(split_index("[1]"), None);
        assert_eq!(split_index("a[4294967296]"), None);
    }

    #[test]
    fn arrays_follow_their_indices_across_blocks() {
        let mut v = table();
        assert_eq!(v.array("T").count(), 3);
        assert_eq!(v.array("q").count(), 0, "q starts at 2");
        v.push(VariableBlock::array(
            "q",
            20,
            1,
            Causality::Input,
            "W",
            "first",
        ));
        let refs: Vec<u32> = v.array("q").map(|x| x.value_reference()).collect();
        assert_eq!(refs, [20, 4]);
        // out of order now: get scans
        assert_eq!(v.get(20).unwrap().description(), "first");
        assert_eq!(v.get(4).unwrap().description(), "second");
        assert!(v.get(21).is_none());
    }

    #[test]
    fn scalars_read_in_order_merge_into_blocks() {
        let mut v = Variables::new();
        v.push_scalar("time", 0, Causality::Output, "s", "");
        for k in 1..=1000 {
            v.push_scalar(&format!("x[{k}]"), k, Causality::Output, "m", "x");
        }
        // a new description, a gap in the references, an index not next
        v.push_scalar("x[1001]", 1001, Causality::Output, "m", "other");
        v.push_scalar("x[1002]", 1005, Causality::Output, "m", "other");
        v.push_scalar("x[1004]", 1006, Causality::Output, "m", "other");
        v.push_scalar("a[1,2]", 1007, Causality::Local, "", "");
        assert_eq!(v.len(), 1005);
        assert_eq!(v.blocks().len(), 6);
        assert_eq!(v.blocks()[1].count, 1000);
        assert_eq!(v.find("x[1004]").unwrap().value_reference(), 1006);
        assert_eq!(v.find("a[1,2]").unwrap().value_reference(), 1007);
        assert_eq!(v.get(1000).unwrap().name(), "x[1000]");
    }

    #[test]
    fn the_table_of_a_million_scalars_is_a_few_blocks() {
        let build = |n: usize| -> Variables {
            [
                VariableBlock::scalar("time", 0, Causality::Output, "s", "time"),
                VariableBlock::array("x", 1, n, Causality::Output, "m", "position x"),
                VariableBlock::array("T", 1 + n as u32, n, Causality::Input, "K", "T"),
            ]
            .into_iter()
            .collect()
        };
        let (small, large) = (build(10), build(1_000_000));
        assert_eq!(Variables::default(), Variables::new());
        assert_eq!(large.len(), 2_000_001);
        assert_eq!(large.blocks().len(), 3);
        assert_eq!(small.heap_bytes(), large.heap_bytes());
        assert!(large.heap_bytes() < 1024, "{}", large.heap_bytes());
        assert_eq!(large.get(2_000_000).unwrap().name(), "T[1000000]");
    }
}
