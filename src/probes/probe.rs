//! The probe trait and what a probe sees of a run.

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
    /// Heat capacities C_i (J/K; J/(K·m) in 2D) in id order, as the thermal
    /// unit uses them (÷ m with `[thermal] acceleration`).
    pub capacities: &'a [f64],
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
    /// Samples the temperatures (K, id order) after every communication step
    /// of a coupled run (only when [`Probe::every_step`]).
    fn sample_temperatures(&mut self, _solver: &MechanicalSolver, _temperatures: &[f64]) {}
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

/// The column labels `name.x`, `name.y`, `name.z` per name, for each of
/// `series` (series of three columns per group or wall).
pub fn xyz_labels(series: &[&str], names: &[String]) -> Vec<(String, Vec<String>)> {
    series
        .iter()
        .map(|s| {
            let labels = names
                .iter()
                .flat_map(|n| ["x", "y", "z"].map(|a| format!("{n}.{a}")))
                .collect();
            (s.to_string(), labels)
        })
        .collect()
}

/// One series spec.
pub fn spec(name: &str, units: &str, long_name: &str, width: usize) -> SeriesSpec {
    SeriesSpec::new(name, units, long_name, width)
}
