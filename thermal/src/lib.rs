//! grit-thermal: the particle-level heat solver (DESIGN.md §3). For now it
//! holds the conductance laws; the solver itself comes with its own issue.

pub mod conductance;
