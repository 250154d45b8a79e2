//! Bulk targets → the linear joint law's micro parameters, through the
//! relations of [`super::relations`]:
//!
//! ```text
//! r = f_ν⁻¹(ν)     K = E d̄^(D−2) / f_E(r)     k_s = r K
//! F_y = σ_t d̄^(D−1) / f_σ(r)     k_p = k / f_k
//! ```
//!
//! Without ν, r comes from the given stiffnesses (E with k_s given: K solves
//! K f_E(k_s/K) = E d̄^(D−2), one root since K f_E(k_s/K) rises with K).

use super::error::{BulkError, short};
use super::relations::{PackingRelation, RelationPoint};

/// The bulk properties a `[[solid]]` asks for (`bulk = { … }`); any subset.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Targets {
    pub young_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub tensile_strength: Option<f64>,
    pub conductivity: Option<f64>,
}

/// The joint stiffnesses the scene gives itself (None: derived or absent).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Given {
    pub stiffness: Option<f64>,
    pub tangential_stiffness: Option<f64>,
}

/// The micro parameters derived for one solid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Derived {
    /// Joint normal and tangential stiffness K, k_s (force/length).
    pub stiffness: f64,
    pub tangential_stiffness: f64,
    pub stiffness_ratio: f64,
    /// F_y of eq. 6, when `tensile_strength` is a target.
    pub yield_force: Option<f64>,
    /// The particles' conductivity k_p, when `conductivity` is a target.
    pub particle_conductivity: Option<f64>,
    /// What the table predicts for the solid: E and ν (also when they are
    /// not targets).
    pub young_modulus: f64,
    pub poisson_ratio: f64,
    /// The mean diameter d̄ the factors were scaled with.
    pub mean_diameter: f64,
}

impl Targets {
    pub fn is_empty(&self) -> bool {
        *self == Targets::default()
    }

    /// Refuses values no material has: E, σ_t, k ≤ 0; ν outside (−1, 0.5).
    pub fn check(&self) -> Result<(), BulkError> {
        let positive = [
            ("young_modulus", self.young_modulus),
            ("tensile_strength", self.tensile_strength),
            ("conductivity", self.conductivity),
        ];
        for (key, v) in positive {
            if let Some(value) = v
                && !(value > 0.0 && value.is_finite())
            {
                return Err(BulkError::NotPhysical {
                    key,
                    value,
                    limit: "> 0",
                });
            }
        }
        if let Some(value) = self.poisson_ratio
            && !(value > -1.0 && value < 0.5)
        {
            return Err(BulkError::NotPhysical {
                key: "poisson_ratio",
                value,
                limit: "in (−1, 0.5) (an isotropic solid's range)",
            });
        }
        Ok(())
    }
}

fn modulus(p: &RelationPoint) -> f64 {
    p.modulus_factor
}
fn poisson(p: &RelationPoint) -> f64 {
    p.poisson_ratio
}
fn strength(p: &RelationPoint) -> f64 {
    p.strength_factor
}

/// The micro parameters of a solid of mean diameter `mean_diameter` packed
/// as `rel` that give `targets`; `given` are the stiffnesses the scene sets
/// itself (refused where a target derives them).
pub fn derive(
    rel: &PackingRelation,
    targets: &Targets,
    given: Given,
    mean_diameter: f64,
) -> Result<Derived, BulkError> {
    targets.check()?;
    let d = rel.packing.dimension() as i32;
    let scale_e = mean_diameter.powi(2 - d);
    let scale_s = mean_diameter.powi(1 - d);
    let packing = rel.packing.describe();
    let (lo, hi) = rel.ratio_range();
    let ratios = format!("k_s/k_n in {}–{} (the table's range)", short(lo), short(hi));
    let keys = |key, message: &str| BulkError::Keys {
        key,
        message: message.to_string(),
    };
    let ratio_of_nu = |nu: f64| {
        rel.ratio_where(nu, poisson).ok_or_else(|| {
            let (a, b) = rel.range_of(poisson);
            BulkError::Unreachable {
                key: "poisson_ratio",
                value: nu,
                packing,
                reachable: format!("ν in {}–{} with joints of {ratios}", short(a), short(b)),
            }
        })
    };
    let f_e = |r: f64| rel.at(r, modulus).expect("r within the table");
    let (k_n, r) = match (
        targets.young_modulus,
        targets.poisson_ratio,
        given.stiffness,
        given.tangential_stiffness,
    ) {
        (Some(_), _, Some(_), _) => {
            return Err(keys(
                "stiffness",
                "is derived from bulk.young_modulus: give one of the two",
            ));
        }
        (_, Some(_), _, Some(_)) => {
            return Err(keys(
                "tangential_stiffness",
                "is derived from bulk.poisson_ratio: give one of the two",
            ));
        }
        (Some(e), Some(nu), None, None) => {
            let r = ratio_of_nu(nu)?;
            (e / (f_e(r) * scale_e), r)
        }
        (Some(e), None, None, Some(ks)) => {
            // E(r) = (k_s/r) f_E(r) d̄^(2−D) falls with r
            let e_of = |r: f64| ks / r * f_e(r) * scale_e;
            let (e_lo, e_hi) = (e_of(hi), e_of(lo));
            if !(e_lo..=e_hi).contains(&e) {
                return Err(BulkError::Unreachable {
                    key: "young_modulus",
                    value: e,
                    packing,
                    reachable: format!(
                        "E in {}–{} with tangential_stiffness = {} and {ratios}",
                        short(e_lo),
                        short(e_hi),
                        short(ks)
                    ),
                });
            }
            let (mut a, mut b) = (lo, hi);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if e_of(m) > e {
                    a = m;
                } else {
                    b = m;
                }
            }
            let r = 0.5 * (a + b);
            (ks / r, r)
        }
        (Some(_), None, None, None) => {
            return Err(keys(
                "young_modulus",
                "needs bulk.poisson_ratio or tangential_stiffness too: E depends on k_s/k_n",
            ));
        }
        (None, Some(nu), Some(k), None) => (k, ratio_of_nu(nu)?),
        (None, Some(_), None, _) => {
            return Err(keys(
                "stiffness",
                "required key is missing (bulk.poisson_ratio sets k_s/k_n, not the stiffness: give stiffness or bulk.young_modulus)",
            ));
        }
        (None, None, Some(k), Some(ks)) => (k, ks / k),
        (None, None, None, _) => return Err(keys("stiffness", "required key is missing")),
        (None, None, Some(_), None) => {
            return Err(keys("tangential_stiffness", "required key is missing"));
        }
    };
    let in_table = (lo..=hi).contains(&r);
    let out_of_table = |key| BulkError::Unreachable {
        key,
        value: r,
        packing,
        reachable: format!(
            "the stiffnesses give k_s/k_n = {}; the table has {ratios}",
            short(r)
        ),
    };
    let yield_force = match targets.tensile_strength {
        Some(s) => {
            let f = rel
                .at(r, strength)
                .ok_or_else(|| out_of_table("tensile_strength"))?;
            Some(s / (f * scale_s))
        }
        None => None,
    };
    let (young_modulus, poisson_ratio) = if in_table {
        (
            k_n * f_e(r) * scale_e,
            rel.at(r, poisson).unwrap_or(f64::NAN),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    Ok(Derived {
        stiffness: k_n,
        tangential_stiffness: r * k_n,
        stiffness_ratio: r,
        yield_force,
        particle_conductivity: targets.conductivity.map(|k| k / rel.conductivity_factor),
        young_modulus,
        poisson_ratio,
        mean_diameter,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bulk::{BulkError, PackingKind};

    /// The affine 2D hexagonal lattice: f_E = 2√3 (1 + r)/(3 + r),
    /// ν = (1 − r)/(3 + r), f_σ = 1 (a stand-in), f_k = √3.
    fn hexagonal() -> PackingRelation {
        let point = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0]
            .iter()
            .map(|&r| RelationPoint {
                stiffness_ratio: r,
                modulus_factor: 2.0 * 3f64.sqrt() * (1.0 + r) / (3.0 + r),
                poisson_ratio: (1.0 - r) / (3.0 + r),
                strength_factor: 1.0,
                modulus_spread: 0.0,
                poisson_spread: 0.0,
                strength_spread: 0.0,
            })
            .collect();
        PackingRelation {
            packing: PackingKind::Hexagonal2d,
            scene: String::new(),
            tolerance: 0.05,
            radius_ratio: 1.0,
            volume_fraction_asked: 0.0,
            particles: 0,
            coordination: 6.0,
            volume_fraction: 0.9069,
            seeds: 1,
            conductivity_factor: 3f64.sqrt(),
            conductivity_spread: 0.0,
            point,
            conduction: Vec::new(),
        }
    }

    #[test]
    fn the_hexagonal_lattice_is_inverted_within_the_interpolation() {
        let t = Targets {
            young_modulus: Some(72e9),
            poisson_ratio: Some(0.17),
            tensile_strength: Some(5e7),
            conductivity: Some(1.4),
        };
        let d = derive(&hexagonal(), &t, Given::default(), 0.002).unwrap();
        // ν = (1 − r)/(3 + r) ⇒ r = (1 − 3ν)/(1 + ν) = 0.4188
        let r = (1.0 - 3.0 * 0.17) / 1.17;
        assert!(
            (d.stiffness_ratio - r).abs() < 2e-3,
            "{}",
            d.stiffness_ratio
        );
        let exact = 72e9 / (2.0 * 3f64.sqrt() * (1.0 + r) / (3.0 + r));
        assert!((d.stiffness / exact - 1.0).abs() < 1e-3, "{}", d.stiffness);
        assert!(
            (d.tangential_stiffness - d.stiffness_ratio * d.stiffness).abs() < 1e-6 * d.stiffness
        );
        // 2D: σ = F_y/d̄ with f_σ = 1
        assert!((d.yield_force.unwrap() - 5e7 * 0.002).abs() < 1e-6);
        assert!((d.particle_conductivity.unwrap() - 1.4 / 3f64.sqrt()).abs() < 1e-12);
        assert!((d.young_modulus / 72e9 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_modulus_with_a_given_tangential_stiffness_solves_for_the_normal_one() {
        let t = Targets {
            young_modulus: Some(1.4e6),
            ..Targets::default()
        };
        let given = Given {
            stiffness: None,
            tangential_stiffness: Some(3e5),
        };
        let d = derive(&hexagonal(), &t, given, 0.002).unwrap();
        assert!((d.tangential_stiffness - 3e5).abs() < 1e-3);
        assert!((d.young_modulus / 1.4e6 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn unreachable_and_non_physical_targets_are_refused_with_the_range() {
        let rel = hexagonal();
        let nu = |v| Targets {
            young_modulus: Some(1e9),
            poisson_ratio: Some(v),
            ..Targets::default()
        };
        let e = derive(&rel, &nu(0.4), Given::default(), 0.002).unwrap_err();
        assert_eq!(e.key(), "poisson_ratio");
        assert!(
            e.to_string()
                .contains("out of reach of a 2D hexagonal lattice: ν in 0–0.3115"),
            "{e}"
        );
        let e = derive(&rel, &nu(0.5), Given::default(), 0.002).unwrap_err();
        assert!(matches!(e, BulkError::NotPhysical { .. }), "{e}");
        let e = derive(
            &rel,
            &Targets {
                young_modulus: Some(-1.0),
                ..Targets::default()
            },
            Given::default(),
            0.002,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "must be > 0, got -1");
        let e = derive(
            &rel,
            &nu(0.2),
            Given {
                stiffness: Some(1e6),
                tangential_stiffness: None,
            },
            0.002,
        )
        .unwrap_err();
        assert_eq!(e.key(), "stiffness");
    }
}
