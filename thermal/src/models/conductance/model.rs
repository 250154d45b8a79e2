//! The trait every conductance model implements.

use super::laws::{bond_conductance, mixed_conductivity};

/// A conductance law for contacts and bonds (DESIGN.md §3). Implemented by a
/// unit struct; the thermal unit fills every pair's H through one
/// monomorphised loop per model, never a dispatch per pair.
pub trait ConductanceModel: Copy + Send + Sync + 'static {
    /// The keyword of `[thermal] conductance` (also its name in `thermal.json`).
    const KEYWORD: &'static str;
    /// The dimensions the law holds in (2: discs of unit thickness, H in
    /// W/(m·K); 3: spheres, H in W/K).
    const DIMENSIONS: &'static [usize];
    /// Why the law holds only in [`Self::DIMENSIONS`]: the reason a scene of
    /// another dimension is refused.
    const SCOPE: &'static str;
    /// Whether [`Self::contact`] reads the particle radii R_i, R_j (the unit
    /// then refuses a contact between particles of radius 0, naming
    /// [`Self::NAME`]). When false the unit passes 0 for both.
    const USES_PARTICLE_RADII: bool;
    /// The law in words, for messages ("the 2D contact law").
    const NAME: &'static str;

    /// H of a contact of radius (2D: half-width) a > 0 between particles of
    /// radii R_i, R_j and conductivities k_i, k_j.
    fn contact(&self, a: f64, r_i: f64, r_j: f64, k_i: f64, k_j: f64) -> f64;

    /// H of a contact of radius (2D: half-width) a between a particle of
    /// radius R_i and conductivity k_i and an isothermal wall
    /// ([`crate::setup::ThermalWall`]): the particle's own constriction
    /// resistance alone, the wall's side being at its imposed temperature
    /// (the limit k_j → ∞ of [`Self::contact`]). 0 for a ≤ 0.
    fn wall_contact(&self, a: f64, r_i: f64, k_i: f64) -> f64;

    /// Cross-section A_b of a bond of radius r_b (2D: a width per unit thickness).
    fn bond_area(&self, r_b: f64) -> f64;

    /// H = k̄ A_b / L_b of a bond of radius r_b and length L_b > 0, k̄ the
    /// harmonic mean of k_i and k_j (a straight conductor).
    fn bond(&self, r_b: f64, l_b: f64, k_i: f64, k_j: f64) -> f64 {
        bond_conductance(mixed_conductivity(k_i, k_j), self.bond_area(r_b), l_b)
    }
}
