//! What a calibration reports: the measures' means and spreads over the
//! packings, and the JSON of `grit calibrate --json`.

use super::{Calibration, Measure, PackingResult};

/// Mean and relative spread (max − min) / |mean| of a measure over packings.
pub fn mean_spread(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    (
        mean,
        if values.len() > 1 {
            (hi - lo) / mean.abs()
        } else {
            0.0
        },
    )
}

impl Calibration {
    /// (mean, spread) of E, ν, tensile strength, conductivity, compressive
    /// strength and shear modulus; None when absent.
    pub fn summary(&self) -> [Measure; 6] {
        let of = |f: &dyn Fn(&PackingResult) -> Option<f64>| -> Option<(f64, f64)> {
            let v: Option<Vec<f64>> = self.packings.iter().map(f).collect();
            v.filter(|v| !v.is_empty()).map(|v| mean_spread(&v))
        };
        let u = &self.units;
        [
            (
                "young_modulus",
                u.stress.clone(),
                of(&|p| Some(p.young_modulus())),
            ),
            (
                "poisson_ratio",
                "1".into(),
                of(&|p| Some(p.poisson_ratio())),
            ),
            (
                "tensile_strength",
                u.stress.clone(),
                of(&|p| p.strength.map(|s| s.peak_stress)),
            ),
            (
                "conductivity",
                u.conductivity.clone(),
                of(&|p| p.conduction.map(|c| c.conductivity)),
            ),
            (
                "compressive_strength",
                u.stress.clone(),
                of(&|p| p.compressive.map(|s| s.peak_stress)),
            ),
            (
                "shear_modulus",
                u.stress.clone(),
                of(&|p| p.shear_modulus()),
            ),
        ]
    }

    /// The JSON of `--json`: the four measures (SI; null when absent), the
    /// sample and the spread over the packings, and every packing's figures.
    pub fn to_json(&self) -> serde_json::Value {
        let summary = self.summary();
        let mut out = serde_json::Map::new();
        out.insert("scene".into(), self.scene.clone().into());
        out.insert("solid".into(), self.solid.clone().into());
        out.insert("dimension".into(), self.dimension.into());
        out.insert("axis".into(), ["x", "y", "z"][self.axis].into());
        out.insert("material_angle".into(), self.material_angle.into());
        if self.dimension == 2 {
            out.insert(
                "plane".into(),
                "plane stress, per unit thickness (discs of unit thickness, free out of plane)"
                    .into(),
            );
        }
        let mut spread = serde_json::Map::new();
        for (key, unit, v) in summary {
            out.insert(key.into(), v.map(|(m, _)| m).into());
            spread.insert(key.into(), v.map(|(_, s)| s).into());
            let _ = unit;
        }
        let p0 = &self.packings[0];
        out.insert(
            "sample".into(),
            serde_json::json!({
                "particles": p0.particles,
                "joints": p0.joints,
                "area": p0.area,
                "free_length": p0.free_length,
                "volume_fraction": p0.volume_fraction,
                "density": p0.density,
                "packings": self.packings.len(),
            }),
        );
        out.insert("spread".into(), spread.into());
        let u = &self.units;
        out.insert(
            "units".into(),
            serde_json::json!({
                "young_modulus": u.stress, "tensile_strength": u.stress,
                "compressive_strength": u.stress, "shear_modulus": u.stress,
                "material_angle": "degree",
                "conductivity": u.conductivity, "poisson_ratio": "1",
                "area": u.area, "free_length": u.length, "density": u.density,
            }),
        );

        out.insert(
            "packings".into(),
            serde_json::to_value(&self.packings).unwrap_or_default(),
        );
        out.insert("notes".into(), self.notes.clone().into());
        serde_json::Value::Object(out)
    }
}
