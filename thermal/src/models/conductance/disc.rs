//! 2D discs of unit thickness: a contact strip of half-width a between two
//! discs is two disc constriction resistances in series,
//! 1/H = R_c(k_i, R_i, a) + R_c(k_j, R_j, a), R_c = (ln(R/a) + 3/2)/(π k)
//! (derived in docs/thermal.md from the Fourier series of a disc with two
//! opposite flux arcs); bonds k̄ 2 r_b / L_b.

use super::laws::{disc_constriction_resistance, disc_contact_conductance};
use super::model::ConductanceModel;

/// Keyword `"disc_constriction"`, the 2D default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DiscConstriction;

impl ConductanceModel for DiscConstriction {
    const KEYWORD: &'static str = "disc_constriction";
    const DIMENSIONS: &'static [usize] = &[2];
    const SCOPE: &'static str = "the disc constriction resistance is a conductance per unit \
        thickness (W/(m·K)) of discs in a plane; spheres in 3D need a conductance in W/K, \
        as \"batchelor_obrien\" gives";
    const USES_PARTICLE_RADII: bool = true;
    const NAME: &'static str = "2D contact law";

    #[inline]
    fn contact(&self, a: f64, r_i: f64, r_j: f64, k_i: f64, k_j: f64) -> f64 {
        disc_contact_conductance(k_i, r_i, k_j, r_j, a)
    }

    /// 1/H = R_c(k_i, R_i, a): the disc's constriction alone.
    #[inline]
    fn wall_contact(&self, a: f64, r_i: f64, k_i: f64) -> f64 {
        let r = disc_constriction_resistance(k_i, r_i, a);
        if r.is_finite() && r > 0.0 {
            1.0 / r
        } else {
            0.0
        }
    }

    /// A_b = 2 r_b (a width, per unit thickness).
    #[inline]
    fn bond_area(&self, r_b: f64) -> f64 {
        2.0 * r_b
    }
}
