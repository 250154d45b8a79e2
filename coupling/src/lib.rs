//! grit-coupling: the co-simulation unit interface shared by grit's solvers.
//!
//! A unit follows the FMI 2.0 co-simulation life cycle (instantiate, set up
//! the experiment, enter/exit initialisation, set inputs, do step, get
//! outputs, terminate) and describes its variables so that a
//! modelDescription.xml can be generated from it.

pub mod fmi2;
pub mod master;
mod pair_view;
pub mod references;
pub mod state;
pub mod unit;
pub mod variable;

pub use master::{Connection, Master, MasterError, Scheme, SendUnit, UnitWarning};
pub use unit::{Call, LifeCycle, PairView, State, Unit, UnitError};
pub use variable::{Causality, Variable, VariableBlock, Variables};
