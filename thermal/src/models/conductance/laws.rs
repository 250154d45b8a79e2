//! Conductances of contacts and bonds, and the contact radius from the overlap.
//!
//! * 3D contact (spheres): H = 2 k a, Batchelor & O'Brien, Proc. R. Soc. A 355
//!   (1977) 313, eq. 4.7 — each sphere's constriction resistance is that of an
//!   isothermal circular spot of radius a on a half-space, 1/(4ka) (Holm), and
//!   the two are in series. Used by Vargas & McCarthy, AIChE J. 47 (2001) 1052,
//!   and Richard et al., J. Tribol. 130 (2008) 031404.
//! * Two materials: the two constriction resistances in series,
//!   1/(4k_i a) + 1/(4k_j a), which is 2 k̄ a with k̄ = 2k_i k_j/(k_i + k_j),
//!   the harmonic mean ([`mixed_conductivity`]).
//! * Contact radius for the linear (Hooke) contact law: a = √(R* δ), the
//!   Hertzian relation (Johnson, *Contact Mechanics*, 1985, eq. 4.22), with
//!   R* = R_i R_j/(R_i + R_j) ([`hertz_contact_radius`]). The geometric radius
//!   of the lens of two interpenetrating spheres, a² ≈ 2R*δ
//!   ([`lens_contact_radius`]), is √2 larger; see docs/thermal.md for the choice.
//! * 2D discs (unit thickness): the constriction resistance of a disc of
//!   radius R through a contact strip of half-width a, per unit thickness,
//!   R_c = (ln(R/a) + 3/2)/(π k) ([`disc_constriction_resistance`]), the
//!   small-a/R limit of the exact Fourier-series solution
//!   ([`disc_constriction_resistance_series`]) derived in docs/thermal.md;
//!   a contact is two of them in series ([`disc_contact_conductance`]).
//! * Bond: H = k A_b / L_b, a straight conductor of cross-section A_b (in 2D a
//!   width per unit thickness) and length L_b ([`bond_conductance`]).

/// Harmonic mean 2 k_i k_j / (k_i + k_j) of two conductivities (0 if either is 0).
pub fn mixed_conductivity(k_i: f64, k_j: f64) -> f64 {
    let s = k_i + k_j;
    if s > 0.0 { 2.0 * k_i * k_j / s } else { 0.0 }
}

/// H = 2 k a (W/K) for a contact of radius a (m) between spheres of
/// conductivity k (W/(m·K)).
pub fn contact_conductance(k: f64, contact_radius: f64) -> f64 {
    2.0 * k * contact_radius
}

/// H = k A_b / L_b for a bond of cross-section A_b and length L_b (0 if L_b ≤ 0).
pub fn bond_conductance(k: f64, area: f64, length: f64) -> f64 {
    if length > 0.0 { k * area / length } else { 0.0 }
}

/// R* = R_i R_j / (R_i + R_j).
pub fn effective_radius(r_i: f64, r_j: f64) -> f64 {
    let s = r_i + r_j;
    if s > 0.0 { r_i * r_j / s } else { 0.0 }
}

/// Hertzian contact radius a = √(R* δ) for an overlap δ (0 when δ ≤ 0).
/// grit's choice for the linear contact law, 2D and 3D (the one LAMMPS's
/// granular models use, `contact_radius = sqrt(dR)`, dR = δ R*).
pub fn hertz_contact_radius(r_i: f64, r_j: f64, overlap: f64) -> f64 {
    if overlap > 0.0 {
        (effective_radius(r_i, r_j) * overlap).sqrt()
    } else {
        0.0
    }
}

/// Radius of the intersection circle of two spheres (or half-chord of two
/// discs) of radii R_i, R_j overlapping by δ, exactly: with d = R_i + R_j − δ,
/// x = (d² + R_i² − R_j²)/(2d), a² = R_i² − x². For small δ, a² ≈ 2R*δ.
/// 0 when δ ≤ 0; the smaller radius when one particle swallows the other.
pub fn lens_contact_radius(r_i: f64, r_j: f64, overlap: f64) -> f64 {
    if overlap <= 0.0 {
        return 0.0;
    }
    let d = r_i + r_j - overlap;
    if d <= (r_i - r_j).abs() {
        return r_i.min(r_j);
    }
    let x = (d * d + r_i * r_i - r_j * r_j) / (2.0 * d);
    (r_i * r_i - x * x).max(0.0).sqrt()
}

/// Constriction resistance (K·m/W, per unit thickness) of a disc of radius R
/// and conductivity k through a contact strip of half-width a:
/// R_c = (ln(R/a) + 3/2)/(π k). Within 0.2 % of the exact series
/// ([`disc_constriction_resistance_series`]) for a/R ≤ 0.3, 0.7 % at 0.5.
/// Infinite for a ≤ 0. Cost O(1).
pub fn disc_constriction_resistance(k: f64, radius: f64, half_width: f64) -> f64 {
    if half_width <= 0.0 || k <= 0.0 {
        return f64::INFINITY;
    }
    let alpha = (half_width / radius).min(1.0);
    ((1.0 / alpha).ln() + 1.5) / (std::f64::consts::PI * k)
}

/// The exact form behind [`disc_constriction_resistance`]: half the resistance
/// of a disc between two diametrically opposite strips of angular half-width
/// α = a/R with uniform flux, measured between the strips' mean temperatures,
/// R = (2/(π k α²)) Σ_{n odd} sin²(nα)/n³. Cost O(1/α) terms.
pub fn disc_constriction_resistance_series(k: f64, radius: f64, half_width: f64) -> f64 {
    if half_width <= 0.0 || k <= 0.0 {
        return f64::INFINITY;
    }
    let alpha = (half_width / radius).min(1.0);
    let terms = (400.0 / alpha) as usize + 1000;
    let mut sum = 0.0;
    let mut n = 1usize;
    while n <= terms {
        let nf = n as f64;
        sum += (nf * alpha).sin().powi(2) / (nf * nf * nf);
        n += 2;
    }
    2.0 / (std::f64::consts::PI * k * alpha * alpha) * sum
}

/// Conductance (W/(m·K), per unit thickness) of a contact of half-width a
/// between two discs: 1/H = R_c(k_i, R_i, a) + R_c(k_j, R_j, a). 0 for a ≤ 0.
pub fn disc_contact_conductance(k_i: f64, r_i: f64, k_j: f64, r_j: f64, half_width: f64) -> f64 {
    let r = disc_constriction_resistance(k_i, r_i, half_width)
        + disc_constriction_resistance(k_j, r_j, half_width);
    if r.is_finite() && r > 0.0 {
        1.0 / r
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conductances() {
        assert_eq!(mixed_conductivity(2.0, 2.0), 2.0);
        assert!((mixed_conductivity(1.0, 3.0) - 1.5).abs() < 1e-15);
        assert_eq!(mixed_conductivity(0.0, 0.0), 0.0);
        assert_eq!(contact_conductance(3.0, 0.5), 3.0);
        assert_eq!(bond_conductance(2.0, 0.5, 0.25), 4.0);
        assert_eq!(bond_conductance(2.0, 0.5, 0.0), 0.0);
    }

    #[test]
    fn series_resistances_give_the_harmonic_mean() {
        // 1/(4 k_i a) + 1/(4 k_j a) = 1/(2 k̄ a).
        let (ki, kj, a) = (1.3, 40.0, 1e-4);
        let series = 1.0 / (1.0 / (4.0 * ki * a) + 1.0 / (4.0 * kj * a));
        let h = contact_conductance(mixed_conductivity(ki, kj), a);
        assert!((series - h).abs() < 1e-14 * h);
    }

    #[test]
    fn contact_radii() {
        let (ri, rj, d) = (1e-3, 2e-3, 1e-6);
        let rs = effective_radius(ri, rj);
        assert!((hertz_contact_radius(ri, rj, d) - (rs * d).sqrt()).abs() < 1e-18);
        // Lens: a² = 2R*δ to first order in δ/R.
        let lens = lens_contact_radius(ri, rj, d);
        let rel = (lens * lens / (2.0 * rs * d) - 1.0).abs();
        assert!(rel < 1e-3, "lens a² / (2R*δ) − 1 = {rel}");
        assert_eq!(hertz_contact_radius(ri, rj, -1.0), 0.0);
        assert_eq!(lens_contact_radius(ri, rj, 0.0), 0.0);
        assert_eq!(lens_contact_radius(ri, rj, 10.0), ri);
        // Exact for equal spheres: x = d/2, a² = R² − d²/4.
        let lens_eq = lens_contact_radius(1.0, 1.0, 0.2);
        assert!((lens_eq - (1.0f64 - 0.81).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn disc_constriction_matches_its_series() {
        for (alpha, tol) in [
            (0.01, 1e-5),
            (0.05, 1e-4),
            (0.1, 3e-4),
            (0.3, 2e-3),
            (0.5, 7e-3),
        ] {
            let closed = disc_constriction_resistance(2.0, 1.0, alpha);
            let exact = disc_constriction_resistance_series(2.0, 1.0, alpha);
            let rel = (closed / exact - 1.0).abs();
            assert!(
                rel < tol,
                "a/R = {alpha}: relative difference {rel:e} ≥ {tol:e}"
            );
        }
        let h = disc_contact_conductance(2.0, 1.0, 2.0, 1.0, 0.01);
        let expected = std::f64::consts::PI * 2.0 / (2.0 * ((100.0f64).ln() + 1.5));
        assert!((h - expected).abs() < 1e-14);
        assert_eq!(disc_contact_conductance(2.0, 1.0, 2.0, 1.0, 0.0), 0.0);
    }
}
