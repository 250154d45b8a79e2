//! Particle generators: plain specifications in, centres (and radii) or a
//! typed error out. They know nothing of scene files; `scene::build` calls
//! them and locates their errors in the file.
//!
//! Module map (no import circles: each uses only the ones above it, but for
//! `dense`, which uses `packing::spec`, and `packing`, which places a block
//! by random sequential addition or by `dense`):
//! - [`common`]: what every generator shares (the particle cap, volumes, how
//!   numbers are shown in messages);
//! - [`periodic`]: the periodic box of a scene, separations by the mechanics'
//!   minimum image (`grit_mechanical::domain::minimum_image_along`);
//! - [`cells`]: a linked-cell list over the mechanics' `CellGrid`;
//! - [`overlap`]: the first overlapping pair of a set of particles;
//! - [`lattice`](mod@lattice): square, hexagonal, cubic and fcc lattices;
//! - [`packing`]: the packing box and target, random sequential addition;
//! - [`dense`]: dense packings by collective rearrangement;
//! - [`clusters`]: random straight clusters of touching particles;
//! - [`laminate`]: a fibre/matrix laminate on a rotated lattice (2D);
//! - [`polygon`]: a polygon filled with discs (2D).

pub mod cells;
pub mod clusters;
pub mod common;
pub mod dense;
pub mod laminate;
pub mod lattice;
pub mod overlap;
pub mod packing;
pub mod periodic;
pub mod polygon;

pub use common::{MAX_PARTICLES, num};
pub use overlap::find_overlap;
pub use periodic::Periodicity;
#[allow(unused_imports)]
pub use {
    lattice::{LatticeKind, lattice},
    packing::{PackingSpec, RadiusLaw, Target, pack},
};
