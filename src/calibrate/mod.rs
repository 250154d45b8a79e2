//! `grit calibrate`: virtual tests on a solid as its scene builds it — the
//! bulk properties its micro parameters give (docs/calibration.md).
//!
//! Per packing: uniaxial tension and compression at a small strain (E, ν;
//! and the shear modulus in the material's axes when it has them, [`elastic`]),
//! tension to failure (tensile strength) and, when asked, compression to
//! failure (compressive strength; [`strength`]), and steady conduction
//! between two faces (conductivity; [`conduction`]), on a sample of the
//! solid ([`sample`]). A solid made by a random generator is
//! calibrated on three packings (its seed, seed + 1, seed + 2) and the spread
//! is reported; a lattice or laminate has one packing.
//!
//! 2D samples are discs of unit thickness in the x–z plane, free out of
//! plane: E and ν are the in-plane moduli of a plate in plane stress, and
//! forces, sections and heat flows are per unit thickness.

pub mod conduction;
pub mod elastic;
pub mod error;
pub mod relations;
pub mod relax;
mod report;
pub mod sample;
pub mod strength;

use std::path::Path;

use toml_edit::DocumentMut;

pub use error::CalibrateError;
pub use report::mean_spread;

use crate::scene;

/// What one packing gave.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PackingResult {
    /// The generator's seed (None: a deterministic packing).
    pub seed: Option<i64>,
    pub particles: usize,
    pub joints: usize,
    pub tension: elastic::Elastic,
    pub compression: elastic::Elastic,
    pub strength: Option<strength::Strength>,
    /// Compression to failure (`Options::compressive_strength`).
    pub compressive: Option<strength::Strength>,
    pub conduction: Option<conduction::Conduction>,
    /// Section (m², m in 2D), length between the grips (m), volume fraction,
    /// density (kg/m³) of the sample.
    pub area: f64,
    pub free_length: f64,
    pub volume_fraction: f64,
    pub density: f64,
    /// Number-mean diameter of the sample's particles.
    pub mean_diameter: f64,
}

impl PackingResult {
    /// E: the mean of tension and compression.
    pub fn young_modulus(&self) -> f64 {
        0.5 * (self.tension.young_modulus + self.compression.young_modulus)
    }
    pub fn poisson_ratio(&self) -> f64 {
        0.5 * (self.tension.poisson_ratio + self.compression.poisson_ratio)
    }
    /// G₁₂ in the material's axes: the mean of tension and compression.
    pub fn shear_modulus(&self) -> Option<f64> {
        Some(0.5 * (self.tension.shear_modulus? + self.compression.shear_modulus?))
    }
}

/// What to measure, and on what.
#[derive(Debug, Clone)]
pub struct Options {
    /// Loading axis (None: the solid's longest extent).
    pub axis: Option<usize>,
    /// Packings (seeds) of a random solid.
    pub packings: usize,
    /// Run the compression-to-failure test too (it runs to several times
    /// the first joint's rupture strain: slower than the tension one).
    pub compressive_strength: bool,
    /// The material's first axis, in degrees from +x toward +z (None: a
    /// laminate's fibre angle, or no shear modulus).
    pub material_angle: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            axis: None,
            packings: 3,
            compressive_strength: false,
            material_angle: None,
        }
    }
}

/// A measure's key, unit, and (mean, relative spread) over the packings.
pub type Measure = (&'static str, String, Option<(f64, f64)>);

/// The whole calibration of one solid.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub scene: String,
    pub solid: String,
    pub dimension: usize,
    pub axis: usize,
    /// The material's first axis of the shear modulus (degrees from +x
    /// toward +z), if any.
    pub material_angle: Option<f64>,
    pub packings: Vec<PackingResult>,
    /// Why some measure is absent (unbreakable joints, no `[thermal]`).
    pub notes: Vec<String>,
    /// The units of stress, conductivity, section and length: the scene's
    /// (`Pa`, `W/(m K)`, … in an SI scene).
    pub units: MeasureUnits,
}

/// The units the measures are in, from the scene's `[units]`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MeasureUnits {
    pub stress: String,
    pub conductivity: String,
    pub area: String,
    pub length: String,
    pub density: String,
}

impl MeasureUnits {
    pub fn of(u: &scene::Units, dimension: usize) -> Self {
        let si = u.si;
        let (l, m, t) = (&u.length, &u.base_mass, &u.time);
        let area = match (dimension, si) {
            (2, true) => "m (per m of thickness)".to_string(),
            (2, false) => format!("{l} (per {l} of thickness)"),
            (_, true) => "m2".to_string(),
            _ => format!("{l}^2"),
        };
        MeasureUnits {
            stress: if si {
                "Pa".into()
            } else {
                format!("{m}/({l}*{t}^2)")
            },
            conductivity: if si {
                "W/(m K)".into()
            } else {
                format!("{m}*{l}/({t}^3 K)")
            },
            area,
            length: l.clone(),
            density: if si {
                "kg/m3".into()
            } else {
                format!("{m}/{l}^{dimension}")
            },
        }
    }
}

/// One step of the work, for a progress display.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    pub packing: usize,
    pub packings: usize,
    pub test: &'a str,
    pub steps: u64,
}

/// Particle blocks of a scene file.
const BLOCKS: [&str; 6] = [
    "particles",
    "lattice",
    "packing",
    "clusters",
    "laminate",
    "polygon",
];
/// The blocks drawn from a seed.
const RANDOM_BLOCKS: [&str; 2] = ["packing", "clusters"];

/// A representative sample of a solid too small or too thin to be its own:
/// the scene with only the solid's largest `[[lattice]]`, enlarged to 60 × 30
/// nodes (2D) or 12 × 6 × 6 cells (fcc; 24 × 12 × 12 nodes for a cubic
/// lattice), and no periodic axis. None when the solid has no lattice block.
fn enlarged_lattice(doc: &DocumentMut, solid: &str, dimension: usize) -> Option<String> {
    let lattices = doc.get("lattice")?.as_array_of_tables()?;
    let count = |t: &toml_edit::Table| -> i64 {
        t.get("count")
            .and_then(|c| c.as_array())
            .map_or(0, |a| a.iter().filter_map(|v| v.as_integer()).product())
    };
    let block = lattices
        .iter()
        .filter(|t| t.get("solid").and_then(|s| s.as_str()) == Some(solid))
        .max_by_key(|t| count(t))?;
    let mut block = block.clone();
    let size: [i64; 3] = match (dimension, block.get("kind").and_then(|k| k.as_str())) {
        (2, _) => [60, 1, 30],
        (_, Some("fcc")) => [12, 6, 6],
        _ => [24, 12, 12],
    };
    let mut counts = toml_edit::Array::new();
    size.iter().for_each(|&n| counts.push(n));
    block.insert("count", toml_edit::value(counts));
    let mut d = doc.clone();
    for b in BLOCKS {
        d.remove(b);
    }
    if let Some(domain) = d.get_mut("domain").and_then(|t| t.as_table_like_mut()) {
        domain.remove("periodic");
    }
    let material = block
        .get("material")
        .and_then(|m| m.as_str())
        .map(str::to_string);
    let mut only = toml_edit::ArrayOfTables::new();
    only.push(block);
    d.insert("lattice", toml_edit::Item::ArrayOfTables(only));
    without_other_targets(&mut d, solid, material.as_deref());
    Some(d.to_string())
}

/// The other solids of an enlarged sample have no particles: their `bulk`
/// targets, which derive from particles, become placeholder keys, and the
/// materials no particle uses any more get a placeholder conductivity.
fn without_other_targets(d: &mut DocumentMut, solid: &str, material: Option<&str>) {
    if let Some(solids) = d.get_mut("solid").and_then(|v| v.as_array_of_tables_mut()) {
        for t in solids.iter_mut() {
            if t.get("name").and_then(|n| n.as_str()) == Some(solid) || t.remove("bulk").is_none() {
                continue;
            }
            for key in ["stiffness", "tangential_stiffness"] {
                if !t.contains_key(key) {
                    t.insert(key, toml_edit::value(1.0));
                }
            }
            let rupture = ["yield_force", "normal_rupture", "unbreakable"];
            if !rupture.iter().any(|k| t.contains_key(k)) {
                t.insert("unbreakable", toml_edit::value(true));
                t.remove("compressive_rupture");
            }
        }
    }
    let thermal = d
        .get_mut("thermal")
        .and_then(|t| t.get_mut("material"))
        .and_then(|m| m.as_array_of_tables_mut());
    if let Some(materials) = thermal {
        for t in materials.iter_mut() {
            let used = t.get("material").and_then(|m| m.as_str()) == material;
            if !used && !t.contains_key("conductivity") {
                t.insert("conductivity", toml_edit::value(1.0));
            }
        }
    }
}

/// The fibre angle (degrees) of the solid's `[[laminate]]` block, if it is
/// one (0 when the block does not give it).
fn laminate_angle(doc: &DocumentMut, solid: &str) -> Option<f64> {
    let block = doc
        .get("laminate")?
        .as_array_of_tables()?
        .iter()
        .find(|t| t.get("solid").and_then(|s| s.as_str()) == Some(solid))?;
    block.get("angle").map_or(Some(0.0), |a| {
        a.as_float().or_else(|| a.as_integer().map(|i| i as f64))
    })
}

/// The seeds to calibrate on: the random blocks of the solid with their seed.
fn seeds(doc: &DocumentMut, solid: &str) -> Option<i64> {
    RANDOM_BLOCKS
        .iter()
        .filter_map(|t| doc.get(t).and_then(|v| v.as_array_of_tables()))
        .flat_map(|a| a.iter())
        .find(|t| t.get("solid").and_then(|s| s.as_str()) == Some(solid))
        .map(|t| t.get("seed").and_then(|s| s.as_integer()).unwrap_or(0))
}

/// The scene text with the solid's random blocks seeded `base + k`.
fn reseeded(doc: &DocumentMut, solid: &str, seed: i64) -> String {
    let mut d = doc.clone();
    for t in RANDOM_BLOCKS {
        if let Some(a) = d.get_mut(t).and_then(|v| v.as_array_of_tables_mut()) {
            for table in a.iter_mut() {
                if table.get("solid").and_then(|s| s.as_str()) == Some(solid) {
                    let own = table.get("seed").and_then(|s| s.as_integer()).unwrap_or(0);
                    table.insert("seed", toml_edit::value(own + seed));
                }
            }
        }
    }
    d.to_string()
}

/// Calibrates solid `name` of the scene at `path` as `options` say.
pub fn calibrate(
    path: &Path,
    name: &str,
    options: &Options,
    progress: impl FnMut(Progress),
) -> Result<Calibration, CalibrateError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| CalibrateError::ReadScene {
        path: path.to_path_buf(),
        source,
    })?;
    calibrate_text(&text, &file, name, options, progress)
}

/// [`calibrate`] of a scene given as text (`file`: its name in messages).
pub fn calibrate_text(
    text: &str,
    file: &str,
    name: &str,
    options: &Options,
    mut progress: impl FnMut(Progress),
) -> Result<Calibration, CalibrateError> {
    let (axis, packings) = (options.axis, options.packings);
    let file = file.to_string();
    let first = scene::parse(text, &file)?;
    let doc: DocumentMut =
        text.parse()
            .map_err(|e: toml_edit::TomlError| CalibrateError::Failed {
                test: "scene",
                what: e.to_string(),
            })?;
    let base = seeds(&doc, name);
    let material_angle = options
        .material_angle
        .or_else(|| laminate_angle(&doc, name));
    let dimension = match first.setup.dimension {
        grit_mechanical::setup::Dimension::Two => 2,
        grit_mechanical::setup::Dimension::Three => 3,
    };
    let count = if base.is_some() { packings.max(1) } else { 1 };
    let mut results = Vec::new();
    let mut notes = Vec::new();
    let mut the_axis = 0;
    for k in 0..count {
        let scene = if k == 0 {
            first.clone()
        } else {
            scene::parse(&reseeded(&doc, name, k as i64), &file)?
        };
        let s = match sample::sample(&scene.setup, &file, name, axis) {
            Err(small @ CalibrateError::TooSmall { .. }) => {
                let Some(text) = enlarged_lattice(&doc, name, dimension) else {
                    return Err(small);
                };
                if k == 0 {
                    notes.push(format!(
                        "sample: the solid is too small or too thin ({small}); calibrated on a larger block of its lattice instead"
                    ));
                }
                let big = scene::parse(&text, &file)?;
                sample::sample(&big.setup, &file, name, axis)?
            }
            other => other?,
        };
        the_axis = s.axis;
        let mut s = s;
        s.material_angle = material_angle.map(f64::to_radians);
        let mut tell = |test: &'static str, steps: u64| {
            progress(Progress {
                packing: k,
                packings: count,
                test,
                steps,
            })
        };
        let tension = elastic::elastic(&s, 1.0, |n| tell("tension", n))?;
        let compression = elastic::elastic(&s, -1.0, |n| tell("compression", n))?;
        let e = 0.5 * (tension.young_modulus + compression.young_modulus);
        let strength = match (
            tension.first_rupture_strain,
            tension.last_law_rupture_strain,
        ) {
            (Some(e1), Some(e2)) => Some(strength::tensile_strength(&s, e, e1, e2, |n, _| {
                tell("strength", n)
            })?),
            _ => {
                if k == 0 {
                    notes.push("tensile strength: the joints are unbreakable".to_string());
                }
                None
            }
        };
        let compressive = match (
            options.compressive_strength,
            compression.first_rupture_strain,
            compression.last_law_rupture_strain,
        ) {
            (false, ..) => None,
            (true, Some(e1), Some(e2)) => {
                Some(strength::compressive_strength(&s, e, e1, e2, |n, _| {
                    tell("compressive strength", n)
                })?)
            }
            (true, ..) => {
                if k == 0 {
                    notes.push(
                        "compressive strength: no joint is loaded toward its rupture in compression \
                         (every joint is compressed and the law has no compressive_rupture): \
                         the solid does not fail in uniaxial compression"
                            .to_string(),
                    );
                }
                None
            }
        };
        if k == 0 && s.material_angle.is_some() && tension.shear_modulus.is_none() {
            notes.push(format!(
                "shear modulus: the material's axes ({:.1}°) are within {}° of the load's; \
                 the test loads no shear in them (test a sample at an angle)",
                material_angle.unwrap_or(0.0),
                elastic::SHEAR_ANGLE_MARGIN
            ));
        }
        let conduction = match &scene.thermal {
            Some(t) => {
                tell("conduction", 0);
                let k_of: Vec<f64> = t.materials.iter().map(|m| m.conductivity).collect();
                let model = t
                    .conductance
                    .unwrap_or_else(|| grit_thermal::ConductanceKind::default_for(s.dimension));
                Some(conduction::conduction(&s, &k_of, model)?)
            }
            None => {
                if k == 0 {
                    notes.push("conductivity: the scene has no [thermal] section".to_string());
                }
                None
            }
        };
        results.push(PackingResult {
            seed: base.map(|b| b + k as i64),
            particles: s.setup.particles.len(),
            joints: s.joints,
            tension,
            compression,
            strength,
            compressive,
            conduction,
            area: s.area,
            free_length: s.free_length,
            volume_fraction: s.volume_fraction,
            density: s.density,
            mean_diameter: s.mean_diameter,
        });
    }
    Ok(Calibration {
        scene: file,
        solid: name.to_string(),
        dimension,
        axis: the_axis,
        material_angle,
        packings: results,
        notes,
        units: MeasureUnits::of(&first.units, dimension),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_laminate_gives_its_fibre_angle_and_other_blocks_none() {
        let doc = |t: &str| t.parse::<DocumentMut>().unwrap();
        let two =
            "[[laminate]]\nsolid = \"a\"\nangle = 30\n[[laminate]]\nsolid = \"b\"\nangle = -22.5\n";
        assert_eq!(laminate_angle(&doc(two), "a"), Some(30.0));
        assert_eq!(laminate_angle(&doc(two), "b"), Some(-22.5));
        assert_eq!(laminate_angle(&doc(two), "c"), None);
        let no_angle = "[[laminate]]\nsolid = \"a\"\n";
        assert_eq!(laminate_angle(&doc(no_angle), "a"), Some(0.0));
        let lattice = "[[lattice]]\nsolid = \"a\"\n";
        assert_eq!(laminate_angle(&doc(lattice), "a"), None);
    }
}
