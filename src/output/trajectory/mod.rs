//! AMBER-convention NetCDF trajectory: writer and reader (DESIGN §5).
//!
//! The file is classic netCDF with 64-bit offsets (CDF-2), the encoding the AMBER
//! trajectory convention asks for and the one every reader tried accepts (netCDF4,
//! scipy, OVITO). Layout, as `ncdump -h` would show it:
//!
//! ```text
//! dimensions:
//!     frame = UNLIMITED ; atom = N ; spatial = 3 ; cell_spatial = 3 ;
//!     cell_angular = 3 ; label = 5 ;
//!     <series>_dim = W ;           // one per per-frame series of width W > 1
//!     series_label = L ;           // only when some series has column labels
//! variables:
//!     char spatial(spatial) ;                      // "xyz"
//!     char cell_spatial(cell_spatial) ;            // "abc"
//!     char cell_angular(cell_angular, label) ;     // "alpha", "beta ", "gamma"
//!     double time(frame) ;                         // units = time unit
//!     double cell_origin(frame, cell_spatial) ;    // units = length unit
//!     double cell_lengths(frame, cell_spatial) ;   // 0 on a non-periodic axis
//!     double cell_angles(frame, cell_angular) ;    // 90, units = "degree"
//!     double coordinates(frame, atom, spatial) ;   // also velocities, forces
//!     double <scalar>(frame, atom) ;               // radius first, then the others
//!     int <int field>(frame, atom) ;               // e.g. id, group, type
//!     double <series>(frame) or (frame, <series>_dim) ;  // width 1: attribute `label` if named
//!     char <series>_labels(<series>_dim, series_label) ;  // NUL-padded column names
//! global attributes:
//!     Conventions = "AMBER" ; ConventionVersion = "1.0" ; program = "grit" ;
//!     programVersion ; title ; grit_status = "running " | "complete" ;
//! ```
//!
//! Every per-frame variable has a `units` (`"1"` when dimensionless) and a
//! `long_name` attribute. 2D scenes still use `spatial` = 3 (z written as given,
//! normally 0).
//!
//! Completeness: `grit_status` reads [`STATUS_RUNNING`] from creation on and is
//! rewritten in place to [`STATUS_COMPLETE`] by [`TrajectoryWriter::finish`]. Both
//! strings are 8 bytes, so the rewrite happens in data mode without growing the
//! header (netCDF-3 allows changing an existing attribute in data mode when the new
//! value is no longer than the old one). A run that dies leaves "running ".
//!
//! Every frame is followed by `sync()`, which also writes the record count into the
//! header: a reader (or a crash) sees every frame that was completely written. If
//! the process is killed in the middle of a frame, the header still holds the count
//! of the last synced frame, so the half-written frame is not visible.
//!
//! libnetcdf serialises all calls behind one lock: write from one thread.
//!
//! Files: [`header`] (what a file holds, checked before anything is
//! created), [`writer`] (frame by frame) and its [`error`], `define`
//! (dimensions, variables and attributes), `nc` (netCDF char type and
//! writes), [`reader`] (series and per-particle variables, for `grit plot`
//! and `grit study`).

mod define;
pub mod error;
pub mod header;
pub mod integrity;
mod nc;
pub mod reader;
pub mod writer;

#[cfg(test)]
mod tests;

pub use error::OutputError;
pub use header::{
    FieldSpec, Frame, STATUS_ATTRIBUTE, STATUS_COMPLETE, STATUS_FAILED, STATUS_RUNNING, SeriesSpec,
    TrajectoryHeader, Units,
};
pub use reader::{AtomVariable, Particles, ReadError, Series, Trajectory};
pub use writer::TrajectoryWriter;
