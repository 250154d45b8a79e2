//! Conductances of contacts and bonds (Batchelor & O'Brien 1977, as used by
//! Vargas & McCarthy 2001 and Richard et al. 2008).

/// Harmonic mean 2 k_i k_j / (k_i + k_j) of two conductivities.
pub fn mixed_conductivity(k_i: f64, k_j: f64) -> f64 {
    2.0 * k_i * k_j / (k_i + k_j)
}

/// H = 2 k a for a contact of radius a.
pub fn contact_conductance(k: f64, contact_radius: f64) -> f64 {
    2.0 * k * contact_radius
}

/// H = k A_b / L_b for a bond of cross-section A_b and length L_b.
pub fn bond_conductance(k: f64, area: f64, length: f64) -> f64 {
    k * area / length
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conductances() {
        assert_eq!(mixed_conductivity(2.0, 2.0), 2.0);
        assert!((mixed_conductivity(1.0, 3.0) - 1.5).abs() < 1e-15);
        assert_eq!(contact_conductance(3.0, 0.5), 3.0);
        assert_eq!(bond_conductance(2.0, 0.5, 0.25), 4.0);
    }
}
