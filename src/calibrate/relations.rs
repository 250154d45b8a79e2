//! `grit calibrate --relations`: the micro–macro table of `src/bulk/`
//! measured again on the four reference packings of `scenarios/calibration/`
//! (their text is in the binary), each at every stiffness ratio of
//! [`RATIOS`]; a dense packing on three seeds, a lattice on one.

use toml_edit::DocumentMut;

use super::{CalibrateError, Calibration, Progress, calibrate_text, mean_spread};
use crate::bulk::{ConductionPoint, PackingKind, PackingRelation, RelationPoint, Relations};

/// The joint tolerances the conductivity factor of a dense packing is
/// measured at (f_k against coordination).
pub const TOLERANCES: [f64; 6] = [0.05, 0.1, 0.25, 0.5, 1.0, 1.5];

/// The ratios k_s/k_n the table is measured at.
pub const RATIOS: [f64; 9] = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0];

/// The reference scene of a packing: (file name, text).
pub fn reference(kind: PackingKind) -> (&'static str, &'static str) {
    match kind {
        PackingKind::Hexagonal2d => (
            "scenarios/calibration/hexagonal_2d.toml",
            include_str!("../../scenarios/calibration/hexagonal_2d.toml"),
        ),
        PackingKind::Dense2d => (
            "scenarios/calibration/dense_2d.toml",
            include_str!("../../scenarios/calibration/dense_2d.toml"),
        ),
        PackingKind::Fcc3d => (
            "scenarios/calibration/fcc_3d.toml",
            include_str!("../../scenarios/calibration/fcc_3d.toml"),
        ),
        PackingKind::Dense3d => (
            "scenarios/calibration/dense_3d.toml",
            include_str!("../../scenarios/calibration/dense_3d.toml"),
        ),
    }
}

fn bad(what: impl ToString) -> CalibrateError {
    CalibrateError::Failed {
        test: "relations",
        what: what.to_string(),
    }
}

/// The number at `key` of `table`.
fn number(table: &toml_edit::Table, key: &str) -> Option<f64> {
    let item = table.get(key)?;
    item.as_float()
        .or_else(|| item.as_integer().map(|i| i as f64))
}

/// Measures one reference packing at every ratio of `ratios`.
pub fn measure(
    kind: PackingKind,
    ratios: &[f64],
    mut progress: impl FnMut(PackingKind, f64, Progress),
) -> Result<PackingRelation, CalibrateError> {
    let (file, text) = reference(kind);
    let doc: DocumentMut = text.parse().map_err(bad)?;
    let solid = doc
        .get("solid")
        .and_then(|s| s.as_array_of_tables())
        .and_then(|a| a.get(0))
        .ok_or_else(|| bad(format!("{file} has no [[solid]]")))?;
    let name = solid
        .get("name")
        .and_then(|n| n.as_str())
        .unwrap_or("block");
    let stiffness = number(solid, "stiffness").ok_or_else(|| bad("no stiffness"))?;
    let yield_force = number(solid, "yield_force").ok_or_else(|| bad("no yield_force"))?;
    let tolerance = number(solid, "tolerance").unwrap_or(0.05);
    let block = doc
        .get("packing")
        .or_else(|| doc.get("lattice"))
        .and_then(|b| b.as_array_of_tables())
        .and_then(|a| a.get(0))
        .ok_or_else(|| bad(format!("{file} has no block")))?;
    let radius_ratio = match (number(block, "radius_min"), number(block, "radius_max")) {
        (Some(a), Some(b)) => b / a,
        _ => 1.0,
    };
    let volume_fraction_asked = number(block, "volume_fraction").unwrap_or(0.0);
    let seeds = if kind.is_random() { 3 } else { 1 };
    let mut points = Vec::new();
    let mut last: Option<Calibration> = None;
    for &r in ratios {
        let mut d = doc.clone();
        let s = d["solid"]
            .as_array_of_tables_mut()
            .and_then(|a| a.get_mut(0))
            .ok_or_else(|| bad("no [[solid]]"))?;
        s.insert("tangential_stiffness", toml_edit::value(r * stiffness));
        let options = super::Options {
            packings: seeds,
            ..super::Options::default()
        };
        let c = calibrate_text(&d.to_string(), file, name, &options, |p| {
            progress(kind, r, p)
        })?;
        let factor = |f: &dyn Fn(&super::PackingResult) -> Option<f64>| -> (f64, f64) {
            let v: Vec<f64> = c.packings.iter().filter_map(f).collect();
            if v.len() == c.packings.len() {
                mean_spread(&v)
            } else {
                (f64::NAN, f64::NAN)
            }
        };
        let dim = kind.dimension() as i32;
        let (modulus_factor, modulus_spread) =
            factor(&|p| Some(p.young_modulus() * p.mean_diameter.powi(dim - 2) / stiffness));
        let (poisson_ratio, poisson_spread) = factor(&|p| Some(p.poisson_ratio()));
        let (strength_factor, strength_spread) = factor(&|p| {
            p.strength
                .map(|s| s.peak_stress * p.mean_diameter.powi(dim - 1) / yield_force)
        });
        points.push(RelationPoint {
            stiffness_ratio: r,
            modulus_factor,
            poisson_ratio,
            strength_factor,
            modulus_spread,
            poisson_spread,
            strength_spread,
        });
        last = Some(c);
    }
    let c = last.ok_or_else(|| bad("no ratio"))?;
    let n = c.packings.len() as f64;
    let mean = |f: &dyn Fn(&super::PackingResult) -> f64| c.packings.iter().map(f).sum::<f64>() / n;
    // the conductance graph does not depend on the stiffnesses: the last
    // ratio's seeds give f_k and its spread
    let factors: Vec<f64> = c
        .packings
        .iter()
        .filter_map(|p| p.conduction.map(|k| k.factor))
        .collect();
    let (conductivity_factor, conductivity_spread) = if factors.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        mean_spread(&factors)
    };
    let tolerances: &[f64] = if kind.is_random() {
        &TOLERANCES
    } else {
        &[tolerance]
    };
    let conduction = tolerances
        .iter()
        .map(|&t| conduction_at(&doc, file, name, t, seeds))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(PackingRelation {
        conduction,
        packing: kind,
        scene: file.to_string(),
        tolerance,
        radius_ratio,
        volume_fraction_asked,
        particles: mean(&|p| p.particles as f64).round() as usize,
        coordination: mean(&|p| 2.0 * p.joints as f64 / p.particles as f64),
        volume_fraction: mean(&|p| p.volume_fraction),
        seeds,
        conductivity_factor,
        conductivity_spread,
        point: points,
    })
}

/// f_k and z of the reference with joints to `tolerance`, the means over
/// `seeds` seeds (the conduction test alone).
fn conduction_at(
    doc: &DocumentMut,
    file: &str,
    name: &str,
    tolerance: f64,
    seeds: usize,
) -> Result<ConductionPoint, CalibrateError> {
    let mut d = doc.clone();
    if let Some(s) = d["solid"]
        .as_array_of_tables_mut()
        .and_then(|a| a.get_mut(0))
    {
        s.insert("tolerance", toml_edit::value(tolerance));
    }
    let (mut z, mut f) = (0.0, 0.0);
    for k in 0..seeds {
        let text = super::reseeded(&d, name, k as i64);
        let scene = crate::scene::parse(&text, file)?;
        let s = super::sample::sample(&scene.setup, file, name, None)?;
        let t = scene.thermal.as_ref().ok_or_else(|| bad("no [thermal]"))?;
        let k_of: Vec<f64> = t.materials.iter().map(|m| m.conductivity).collect();
        let model = t
            .conductance
            .unwrap_or_else(|| grit_thermal::ConductanceKind::default_for(s.dimension));
        let c = super::conduction::conduction(&s, &k_of, model)?;
        z += 2.0 * s.joints as f64 / s.setup.particles.len() as f64;
        f += c.factor;
    }
    let n = seeds as f64;
    Ok(ConductionPoint {
        tolerance,
        coordination: z / n,
        conductivity_factor: f / n,
    })
}

/// The whole table, every packing of [`PackingKind::ALL`] at [`RATIOS`].
pub fn measure_all(
    mut progress: impl FnMut(PackingKind, f64, Progress),
) -> Result<Relations, CalibrateError> {
    let packing = PackingKind::ALL
        .iter()
        .map(|&k| measure(k, &RATIOS, &mut progress))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Relations {
        written_by: format!("grit {} calibrate --relations", env!("CARGO_PKG_VERSION")),
        packing,
    })
}

/// The table as the TOML file `src/bulk/relations.toml` holds.
pub fn to_toml(relations: &Relations) -> Result<String, CalibrateError> {
    let body = toml::to_string(relations).map_err(bad)?;
    Ok(format!(
        "# The micro–macro relations of the reference packings (src/bulk/relations.rs).\n\
         # Written by `grit calibrate --relations src/bulk/relations.toml`: do not edit.\n{body}"
    ))
}
