//! Output files (DESIGN §5).
//!
//! - [`trajectory`]: the AMBER-convention NetCDF trajectory (classic 64-bit
//!   offset, CDF-2) that particle viewers such as OVITO open as it is: its
//!   writer and its reader.
//! - [`summary`]: the run's part of the summary JSON.
//! - [`vtk`]: a trajectory as VTK files for ParaView (`grit export vtk`).

pub mod summary;
pub mod trajectory;
pub mod vtk;
