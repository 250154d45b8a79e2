//! FMI 2.0 co-simulation through the C ABI: the C types (`types`), the export
//! of a [`crate::Unit`] as a shared library with the standard function names
//! (`export`, the [`crate::export_fmi2`] macro), the modelDescription.xml
//! generated from a unit's variables (`description`), and the loader that
//! drives such a library as a [`crate::Unit`] (`import`).

pub mod description;
pub mod export;
pub mod import;
pub mod resources;
pub mod types;
