//! Memory: what a scene needs ([`Estimate`], from counts known before the
//! particles are made) and what the machine leaves a run ([`available`]).
//! A scene whose estimate does not fit is refused before anything large is
//! allocated (`scene::parse`), so an allocation failure never aborts grit;
//! `grit check` prints the whole estimate (docs/memory.md).

pub mod available;
pub mod estimate;
pub mod peak;

pub use available::{Available, LimitError, Source, available, human, parse_size};
pub use estimate::{Counts, Estimate, Factor, Heat, Part};
pub use peak::peak_resident;
