//! `[damage]`: which joints to count by depth below a solid's surface (the
//! broken-joint profile of the paper's Fig. 3; the counting is in `src/probes/damage.rs`).

/// Default number of depth bins.
pub(crate) const DEFAULT_BINS: usize = 40;
/// Most depth bins.
pub(crate) const MAX_BINS: u64 = 10_000;

/// Which side of the solid along the axis is the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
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
