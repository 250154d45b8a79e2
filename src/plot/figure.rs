//! The figure trait: what `grit plot` draws, from which variables.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;
use crate::output::trajectory::Trajectory;

/// The series of a coupled run.
const COUPLED_SERIES: &[&str] = &["temperature_profile", "heat_into"];

/// What `grit plot` is asked beyond the files.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// `--color-by`: the field the particle frames are coloured by (None:
    /// [`super::particles::ColorBy::default_for`] the file).
    pub color_by: Option<super::particles::ColorBy>,
}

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
    /// Draws the figure as `options` ask; most figures have no option.
    fn draw_with(
        &self,
        traj: &Trajectory,
        _options: &Options,
        area: &Area<'_>,
    ) -> Result<(), PlotError> {
        self.draw(traj, area)
    }
    /// Why the figure is not drawn for this file although it has the
    /// variables of [`Figure::requires`] (a note, not an error); None: it is.
    fn skip(&self, _traj: &Trajectory) -> Option<String> {
        None
    }
    /// Whether the figure is of the file's kind at all (else it is left out
    /// without a note): by default, a coupled run's.
    fn applies(&self, traj: &Trajectory) -> bool {
        COUPLED_SERIES.iter().any(|name| traj.has(name))
    }
}
