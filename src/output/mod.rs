//! Output files (DESIGN §5).
//!
//! - [`trajectory`]: the AMBER-convention NetCDF trajectory (classic 64-bit
//!   offset, CDF-2) that particle viewers such as OVITO open as it is.

pub mod trajectory;
