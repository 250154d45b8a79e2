//! Probes: everything a run records besides the particle frames.
//!
//! A probe is one [`Probe`]: its per-frame series (names, units, widths) and
//! their column labels, its per-particle integer fields, its sampling (at
//! every frame, and after every step when it asks for it), its part of the
//! summary JSON, and its state for a checkpoint. The run loop
//! (`engine::run`) knows only this trait and [`Probes`].
//!
//! Adding a probe is one new file with a type implementing [`Probe`]
//! (`probe.rs`) and a `make` function, and one line in [`PROBES`]. The
//! table's order is the order of the series in the trajectory (and of their
//! label variables).

pub mod cutting;
pub mod cutting_heat;
pub mod damage;
pub mod energies;
pub mod friction;
pub mod heat;
pub mod probe;
pub mod profile;
pub mod walls;

use grit_mechanical::MechanicalSolver;
use serde_json::Value;

pub use probe::{Probe, ProbeError, Record, Thermal, View};

use crate::output::trajectory::{FieldSpec, SeriesSpec};
use crate::scene::Units;

/// Builds a probe from the set-up state, if the scene asks for it.
pub type Make = fn(&View) -> Option<Box<dyn Probe>>;

/// Every probe, by name, in the order its series are written.
pub const PROBES: &[(&str, Make)] = &[
    ("energies", energies::make),
    ("friction", friction::make),
    ("temperature_profile", profile::make),
    ("heat", heat::make),
    ("damage", damage::make),
    ("cutting", cutting::make),
    ("cutting_heat", cutting_heat::make),
    ("walls", walls::make),
];

/// The probes of one run.
pub struct Probes {
    probes: Vec<(&'static str, Box<dyn Probe>)>,
    /// Indices of the probes sampled after every step.
    every_step: Vec<usize>,
}

impl Probes {
    /// The probes the scene asks for, built from the set-up state (before a
    /// checkpoint is restored).
    pub fn new(view: &View) -> Self {
        let probes: Vec<(&'static str, Box<dyn Probe>)> = PROBES
            .iter()
            .filter_map(|(name, make)| make(view).map(|p| (*name, p)))
            .collect();
        let every_step = (0..probes.len())
            .filter(|&k| probes[k].1.every_step())
            .collect();
        Probes { probes, every_step }
    }

    fn each(&self) -> impl Iterator<Item = &dyn Probe> {
        self.probes.iter().map(|(_, p)| p.as_ref())
    }

    pub fn series(&self, units: &Units) -> Vec<SeriesSpec> {
        self.each().flat_map(|p| p.series(units)).collect()
    }

    pub fn labels(&self) -> Vec<(String, Vec<String>)> {
        self.each().flat_map(|p| p.labels()).collect()
    }

    pub fn int_fields(&self) -> Vec<FieldSpec> {
        self.each().flat_map(|p| p.int_fields()).collect()
    }

    /// After a step (a communication step of a coupled run, whose
    /// temperatures are given): the probes that sample every step (none for
    /// most scenes).
    pub fn sample(&mut self, solver: &MechanicalSolver, temperatures: Option<&[f64]>) {
        for &k in &self.every_step {
            let p = &mut self.probes[k].1;
            p.sample(solver);
            if let Some(t) = temperatures {
                p.sample_temperatures(solver, t);
            }
        }
    }

    /// One frame's series and per-particle fields, in table order.
    pub fn record(&mut self, view: &View) -> Record {
        let mut record = Record::default();
        for (_, p) in &mut self.probes {
            p.record(view, &mut record);
        }
        record
    }

    pub fn summary(&self, view: &View, summary: &mut Value) {
        for p in self.each() {
            p.summary(view, summary);
        }
    }

    /// Every probe's state, by name.
    pub fn save(&self) -> Result<Vec<(String, Vec<u8>)>, ProbeError> {
        self.probes
            .iter()
            .map(|(name, p)| Ok((name.to_string(), p.save()?)))
            .collect()
    }

    /// Returns every probe to its state in `saved` (from [`Probes::save`] of
    /// a run of the same scene).
    pub fn restore(&mut self, saved: &[(String, Vec<u8>)]) -> Result<(), ProbeError> {
        let names: Vec<&'static str> = self.probes.iter().map(|(n, _)| *n).collect();
        if saved.len() != names.len() || saved.iter().zip(&names).any(|((s, _), n)| s != n) {
            return Err(ProbeError::Mismatch {
                saved: saved.iter().map(|(s, _)| s.clone()).collect(),
                expected: names,
            });
        }
        for ((_, p), (_, state)) in self.probes.iter_mut().zip(saved) {
            p.restore(state)?;
        }
        Ok(())
    }
}
