//! The figure trait: what `grit plot` draws, from which variables.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;
use crate::output::trajectory::Trajectory;

/// The series of a coupled run.
const COUPLED_SERIES: &[&str] = &["temperature_profile", "heat_into"];

/// The drawing area a figure draws on (the whole image, white).
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// One PNG figure.
pub trait Figure: Sync {
    /// File name suffix: the figure is written to `<stem>_<name>.png`.
    fn name(&self) -> &'static str;
    /// Variables the figure needs; it is skipped when one is missing.
    fn requires(&self) -> &'static [&'static str];
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }
    /// Draws the figure on `area` (already filled white).
    fn draw(&self, traj: &Trajectory, area: &Area<'_>) -> Result<(), PlotError>;
    /// Whether the figure is of the file's kind at all (else it is left out
    /// without a note): by default, a coupled run's.
    fn applies(&self, traj: &Trajectory) -> bool {
        COUPLED_SERIES.iter().any(|name| traj.has(name))
    }
}
