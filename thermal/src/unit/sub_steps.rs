//! How many explicit Euler sub-steps a communication step takes.

/// The most explicit sub-steps one communication step may take.
pub const MAX_SUB_STEPS: u64 = 1_000_000;

/// Number of explicit sub-steps of a communication step `step` under the
/// explicit limit `limit`: k = ⌈h / limit⌉, corrected for round-off to the
/// least k with h/k ≤ limit in floating point (1 when h ≤ limit or the limit
/// is infinite; `u64::MAX` when h / limit ≥ 2⁵²).
pub fn explicit_sub_steps(step: f64, limit: f64) -> u64 {
    let ratio = step / limit;
    if ratio.is_nan() || ratio <= 1.0 {
        return 1;
    }
    if ratio >= (1u64 << 52) as f64 {
        return u64::MAX;
    }
    let mut k = ratio.ceil() as u64;
    while k > 1 && step / (k - 1) as f64 <= limit {
        k -= 1;
    }
    while step / k as f64 > limit {
        k += 1;
    }
    k
}
