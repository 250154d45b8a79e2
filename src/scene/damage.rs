//! `[damage]`: which joints to count by depth below a solid's surface (the
//! broken-joint profile of the paper's Fig. 3; the counting is in `src/damage.rs`).

use grit_mechanical::setup::ParticleSpec;
use toml_edit::Table;

use super::error::SceneError;
use super::reader::Cx;
use super::schema::{axis_index, section};
use super::validate::resolve;

pub(crate) const DAMAGE_KEYS: &[&str] = &["solid", "axis", "surface", "bins", "max_depth"];

/// Default number of depth bins.
pub(crate) const DEFAULT_BINS: usize = 40;
/// Most depth bins.
pub(crate) const MAX_BINS: u64 = 10_000;

/// Which side of the solid along the axis is the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The lowest point of the solid, min (x_a − R): depth grows along +axis.
    Min,
    /// The highest point, max (x_a + R): depth grows along −axis.
    Max,
}

/// The broken-joint profile asked for by `[damage]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DamageSettings {
    /// Index of the solid in `MechanicalSetup::solids`.
    pub solid: usize,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    pub surface: Surface,
    pub bins: usize,
    /// Depth covered by the bins, in mean radii of the solid's particles; None:
    /// the solid's whole extent along the axis.
    pub max_depth: Option<f64>,
}

/// Reads `[damage]`, if present.
pub(crate) fn damage(
    cx: &Cx,
    root: &Table,
    solids: &[&str],
    two_d: bool,
    periodic: [bool; 3],
    particles: &[ParticleSpec],
) -> Result<Option<DamageSettings>, SceneError> {
    let Some(sec) = section(cx, root, "damage", DAMAGE_KEYS)? else {
        return Ok(None);
    };
    let name = sec.req("solid", sec.string("solid")?)?;
    let solid = resolve(&sec, &name, "solid", solids)?;
    let joined = particles.iter().filter(|p| p.solid == Some(solid)).count();
    if joined < 2 {
        return Err(sec.err_at(
            &name.key,
            name.line,
            format!(
                "solid \"{}\" has {joined} particle(s): no joint to count",
                name.v
            ),
        ));
    }
    let axis = match sec.choice("axis", &["x", "y", "z"])? {
        Some(a) => {
            let index = axis_index(&a.v);
            if two_d && index == 1 {
                return Err(sec.err_at(
                    &a.key,
                    a.line,
                    "a 2D scene lies in the x–z plane: axis must be \"x\" or \"z\"",
                ));
            }
            if periodic[index] {
                return Err(sec.err_at(
                    &a.key,
                    a.line,
                    format!(
                        "the domain is periodic along {}: a depth needs a surface, give a non-periodic axis",
                        a.v
                    ),
                ));
            }
            index
        }
        None if periodic[2] => {
            return Err(sec.err_at(
                "axis",
                sec.line(),
                "the default axis \"z\" is periodic in this domain: give a non-periodic axis",
            ));
        }
        None => 2,
    };
    let surface = match sec.choice("surface", &["min", "max"])? {
        Some(s) if s.v == "max" => Surface::Max,
        _ => Surface::Min,
    };
    let bins = match sec.int("bins")? {
        Some(b) if b.v == 0 || b.v > MAX_BINS => {
            return Err(sec.err_at(
                &b.key,
                b.line,
                format!("must be in 1..={MAX_BINS}, got {}", b.v),
            ));
        }
        Some(b) => b.v as usize,
        None => DEFAULT_BINS,
    };
    let max_depth = match sec.f64("max_depth")? {
        Some(d) => {
            sec.check(&d, d.v > 0.0, "must be > 0 (mean radii)")?;
            Some(d.v)
        }
        None => None,
    };
    Ok(Some(DamageSettings {
        solid,
        axis,
        surface,
        bins,
        max_depth,
    }))
}
