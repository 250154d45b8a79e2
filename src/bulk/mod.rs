//! Bulk properties in, micro parameters out (issue 13; docs/calibration.md).
//!
//! A `[[solid]]` may ask for `bulk = { young_modulus, poisson_ratio,
//! tensile_strength, conductivity }`; [`derive`] turns them into the joint
//! stiffnesses, the yield force and the particles' conductivity through the
//! micro–macro relations measured on four reference packings
//! ([`Relations::shipped`], written by `grit calibrate --relations`).

mod derive;
mod error;
mod relations;

pub use derive::{Derived, Given, Targets, derive};
pub use error::{BulkError, short};
pub use relations::{ConductionPoint, PackingKind, PackingRelation, RelationPoint, Relations};
