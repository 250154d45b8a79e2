//! 3D spheres: H = 2 k̄ a (Batchelor & O'Brien, Proc. R. Soc. A 355 (1977)
//! 313, eq. 4.7), the two constriction resistances 1/(4 k a) of an isothermal
//! circular spot on a half-space in series, which is 2 k̄ a with k̄ the
//! harmonic mean; bonds k̄ π r_b² / L_b.

use super::laws::{contact_conductance, mixed_conductivity};
use super::model::ConductanceModel;

/// Keyword `"batchelor_obrien"`, the 3D default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchelorOBrien;

impl ConductanceModel for BatchelorOBrien {
    const KEYWORD: &'static str = "batchelor_obrien";
    const DIMENSIONS: &'static [usize] = &[3];
    const SCOPE: &'static str = "H = 2 k a is the conductance (W/K) of a circular contact spot between \
        two spheres; a 2D scene of discs needs a conductance per unit thickness (W/(m·K)), \
        as \"disc_constriction\" gives";
    const USES_PARTICLE_RADII: bool = false;
    const NAME: &'static str = "3D contact law";

    #[inline]
    fn contact(&self, a: f64, _: f64, _: f64, k_i: f64, k_j: f64) -> f64 {
        contact_conductance(mixed_conductivity(k_i, k_j), a)
    }

    /// H = 4 k_i a: the sphere's constriction 1/(4 k_i a) alone (Holm).
    #[inline]
    fn wall_contact(&self, a: f64, _: f64, k_i: f64) -> f64 {
        if a > 0.0 { 4.0 * k_i * a } else { 0.0 }
    }

    /// A_b = π r_b².
    #[inline]
    fn bond_area(&self, r_b: f64) -> f64 {
        std::f64::consts::PI * r_b * r_b
    }
}
