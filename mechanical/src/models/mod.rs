//! Physical models, each a small type behind one trait, registered by keyword
//! in one table per kind (as LAMMPS's pair styles are):
//!
//! - [`contact`]: the contact law of two touching particles ([`contact::ContactModel`];
//!   `"linear"`, paper eq. 1–4, and `"hertz_mindlin"`);
//! - [`bond`]: the law of a solid joint with its rupture criterion
//!   ([`bond::BondLaw`]; `"linear"`, paper eq. 5–6).
//!
//! A model owns its parameters ([`param::Param`]: the scene keys, their limits and
//! defaults, and their validation), its per-pair constants, its forces and energies,
//! and the springs it adds to the critical step ([`spring::Spring`]). The force loops
//! are generic over the model and dispatched once per loop by the registry's `match`.

pub mod bond;
pub mod contact;
pub mod param;
pub mod spring;
