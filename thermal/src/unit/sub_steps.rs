//! How many explicit Euler sub-steps a communication step takes.

/// The most explicit sub-steps one communication step may take.
pub const MAX_SUB_STEPS: u64 = 1_000_000;

/// Number of explicit sub-steps of a communication step `step` under the
/// explicit limit `limit`: k = ⌈h / limit⌉, corrected for round-off to the
/// least k with h/k ≤ limit in floating point (1 when h ≤ limit or the limit
/// is infinite; `u64::MAX` when h / limit ≥ 2⁵²). The same rule as the
/// mechanical unit's sub-steps ([`grit_coupling::unit::least_sub_steps`]).
pub fn explicit_sub_steps(step: f64, limit: f64) -> u64 {
    grit_coupling::unit::least_sub_steps(step, limit)
}
