//! The value references of [`super::ThermalUnit`]: blocks per particle, per
//! pair, per set and per group, and the single variables (table in the
//! module docs of [`super`]).

use crate::report::OscillationTally;

/// Value reference of the `time` output.
pub const TIME_REFERENCE: u32 = 0;

/// A block of variables of [`ThermalUnit`](super::ThermalUnit) (per particle, per pair, per set or per group).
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

/// A single variable of [`ThermalUnit`](super::ThermalUnit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    Time,
    PairCount,
    HeatContent,
    BalanceResidual,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Slot {
    Scalar(Scalar),
    Block(Block, usize),
}

/// Number of the `maximum_principle.*` outputs.
pub(super) const MAXIMUM_PRINCIPLE_OUTPUTS: u32 = OscillationTally::OUTPUTS.len() as u32;

/// Sizes of the layout.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    pub(super) n: u32,
    pub(super) p: u32,
    pub(super) m: u32,
    pub(super) g: u32,
}

impl Layout {
    pub(super) fn first(&self, block: Block) -> (u32, u32) {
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

    pub(super) fn scalar(&self, s: Scalar) -> u32 {
        let Layout { n, p, .. } = *self;
        match s {
            Scalar::Time => TIME_REFERENCE,
            Scalar::PairCount => 1 + 3 * n,
            Scalar::HeatContent => 2 + 3 * n + 4 * p,
            Scalar::BalanceResidual => 3 + 3 * n + 4 * p,
        }
    }

    pub(super) fn len(&self) -> u32 {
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

    pub(super) fn locate(&self, r: u32) -> Option<Slot> {
        if let Some(&s) = Self::SCALARS.iter().find(|&&s| self.scalar(s) == r) {
            return Some(Slot::Scalar(s));
        }
        Self::BLOCKS.iter().find_map(|&b| {
            let (first, count) = self.first(b);
            (r >= first && r - first < count).then(|| Slot::Block(b, (r - first) as usize))
        })
    }
}
