//! Probes: everything a run records besides the particle frames.
//!
//! A probe is one [`Probe`]: its per-frame series (names, units, widths) and
//! their column labels, its per-particle integer fields, its sampling (at
//! every frame, and after every step when it asks for it), its part of the
//! summary JSON, and its state for a checkpoint. The run loop
//! (`engine::run`) knows only this trait and [`Probes`].
//!
//! Adding a probe is one new file with a type implementing [`Probe`] and a
//! `make` function, and one line in [`PROBES`]. The table's order is the
//! order of the series in the trajectory (and of their label variables).

pub mod cutting;
pub mod damage;
pub mod energies;
pub mod friction;
pub mod heat;
pub mod profile;

use grit_mechanical::MechanicalSolver;
use grit_mechanical::energy::Energies;
use serde_json::Value;

use crate::output::trajectory::{FieldSpec, SeriesSpec};
use crate::scene::{Scene, Units};

/// A probe's state that cannot be saved or restored.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    #[error("cannot encode the state of probe '{probe}'")]
    Encode {
        probe: &'static str,
        #[source]
        source: postcard::Error,
    },
    #[error("the checkpoint's state of probe '{probe}' is damaged")]
    Decode {
        probe: &'static str,
        #[source]
        source: postcard::Error,
    },
    #[error(
        "the checkpoint records the probes {saved:?}, this run has {expected:?} (another scene)"
    )]
    Mismatch {
        saved: Vec<String>,
        expected: Vec<&'static str>,
    },
}

/// The thermal side of a coupled run, as the probes read it (temperatures in
/// id order, the running heat totals since the start).
pub struct Thermal<'a> {
    pub temperatures: &'a [f64],
    /// Σ C_i (T_i − T_i0).
    pub thermal_energy: f64,
    pub heat_handed_over: f64,
    /// The coupled energy balance (`engine::coupled::Coupled::energy_balance`).
    pub energy_balance: f64,
    /// Heat conducted into each monitored set, and their names.
    pub heat_into: &'a [f64],
    pub monitor_names: &'a [String],
    /// Heat absorbed by each imposed-temperature group, and their names.
    pub reservoir_heat: &'a [f64],
    pub imposed_names: &'a [String],
}

/// What the probes see of a run: at set-up (to build them), at every frame
/// and at the end (the summary). The energies are computed once per view.
pub struct View<'a> {
    pub scene: &'a Scene,
    pub solver: &'a MechanicalSolver,
    pub energies: &'a Energies,
    /// None for a mechanics-only run.
    pub thermal: Option<Thermal<'a>>,
}

/// One frame's values: each probe appends its series (in the order of its
/// [`Probe::series`]) and its per-particle fields (of [`Probe::int_fields`],
/// in id order).
#[derive(Debug, Default)]
pub struct Record {
    pub series: Vec<Vec<f64>>,
    pub ints: Vec<Vec<i32>>,
}

/// One thing a run records.
pub trait Probe: Send {
    /// The per-frame series it writes, in order.
    fn series(&self, units: &Units) -> Vec<SeriesSpec>;
    /// Column names of its series of width > 1: `(series, one per column)`.
    fn labels(&self) -> Vec<(String, Vec<String>)> {
        Vec::new()
    }
    /// Per-particle integer fields it writes at every frame.
    fn int_fields(&self) -> Vec<FieldSpec> {
        Vec::new()
    }
    /// Whether [`Probe::sample`] is called after every step (every
    /// communication step of a coupled run); the others cost nothing there.
    fn every_step(&self) -> bool {
        false
    }
    /// Samples the solver after a step (only when [`Probe::every_step`]).
    fn sample(&mut self, _solver: &MechanicalSolver) {}
    /// Appends this frame's values.
    fn record(&mut self, view: &View, record: &mut Record);
    /// Adds its part to the run's summary.
    fn summary(&self, _view: &View, _summary: &mut Value) {}
    /// What it accumulated, for a checkpoint (empty: nothing).
    fn save(&self) -> Result<Vec<u8>, ProbeError> {
        Ok(Vec::new())
    }
    /// Returns to a [`Probe::save`] of a probe of the same scene.
    fn restore(&mut self, _state: &[u8]) -> Result<(), ProbeError> {
        Ok(())
    }
}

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

    /// After a step: the probes that sample every step (none for most scenes).
    pub fn sample(&mut self, solver: &MechanicalSolver) {
        for &k in &self.every_step {
            self.probes[k].1.sample(solver);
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

/// `value` as a probe's checkpoint state.
pub fn encode<T: serde::Serialize>(probe: &'static str, value: &T) -> Result<Vec<u8>, ProbeError> {
    postcard::to_allocvec(value).map_err(|source| ProbeError::Encode { probe, source })
}

/// A probe's checkpoint state written by [`encode`].
pub fn decode<T: serde::de::DeserializeOwned>(
    probe: &'static str,
    bytes: &[u8],
) -> Result<T, ProbeError> {
    postcard::from_bytes(bytes).map_err(|source| ProbeError::Decode { probe, source })
}

/// One series spec.
pub fn spec(name: &str, units: &str, long_name: &str, width: usize) -> SeriesSpec {
    SeriesSpec::new(name, units, long_name, width)
}
