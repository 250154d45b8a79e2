//! [`PairView`]: a pair list handed over as such between in-process units.

/// A pair list as grit's units hold it (docs/coupling.md "The pair list"):
/// the block `pair_count`, `pair_i[1..P]`, `pair_j[1..P]`, `pair_radius[1..P]`,
/// `pair_length[1..P]` whose values are pair_count = m (the columns' length),
/// `pair_i[k] = i[k] + 1`, `pair_j[k] = j[k] + 1`, the radius and length, and 0 in
/// the slots m..P. In-process units exchange it so
/// ([`crate::Unit::get_pair_block`], [`crate::Unit::set_pair_block`]): no id
/// goes through an f64 and no empty slot is copied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairView<'a> {
    /// P, the slots of each column.
    pub capacity: usize,
    /// Ids from 0.
    pub i: &'a [u32],
    pub j: &'a [u32],
    pub radius: &'a [f64],
    pub length: &'a [f64],
}

impl PairView<'_> {
    /// The number of values of the block: 1 + 4P.
    pub fn block_len(&self) -> usize {
        1 + 4 * self.capacity
    }

    /// The values of the block, as a unit without the view gets them.
    pub fn values(&self) -> Vec<f64> {
        let p = self.capacity;
        let mut v = vec![0.0; self.block_len()];
        v[0] = self.i.len() as f64;
        for (k, (&i, &j)) in self.i.iter().zip(self.j).enumerate() {
            v[1 + k] = (i + 1) as f64;
            v[1 + p + k] = (j + 1) as f64;
        }
        v[1 + 2 * p..1 + 2 * p + self.radius.len()].copy_from_slice(self.radius);
        v[1 + 3 * p..1 + 3 * p + self.length.len()].copy_from_slice(self.length);
        v
    }
}
