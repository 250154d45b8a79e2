//! The friction coefficient of a sliding scene (`[output] friction`):
//! μ = |F_s| / |F_n| of the contact and joint force on one group, F_s along
//! the sliding axis and F_n along the normal one (0 while F_n = 0); in the
//! summary, the last value and the mean over the frames of the second half
//! of the run (past the running-in transient).

use serde_json::{Value, json};

use super::probe::{Probe, ProbeError, Record, View, decode, encode, spec};
use crate::output::trajectory::SeriesSpec;
use crate::scene::{Friction, Units};

const NAME: &str = "friction";

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    let f = view.scene.output.friction.as_ref()?;
    Some(Box::new(FrictionProbe {
        settings: f.clone(),
        group_name: view.scene.setup.groups[f.group].name.clone(),
        history: Vec::new(),
    }))
}

/// μ at every frame.
pub struct FrictionProbe {
    settings: Friction,
    group_name: String,
    /// μ of every frame written.
    history: Vec<f64>,
}

impl Probe for FrictionProbe {
    fn series(&self, _units: &Units) -> Vec<SeriesSpec> {
        let f = &self.settings;
        vec![spec(
            "friction_coefficient",
            "1",
            &format!(
                "|F_{}| / |F_{}| of the contact and joint force on group {}",
                ["x", "y", "z"][f.sliding_axis],
                ["x", "y", "z"][f.normal_axis],
                self.group_name
            ),
            1,
        )]
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let mu = coefficient(view.solver, &self.settings);
        self.history.push(mu);
        record.series.push(vec![mu]);
    }

    fn summary(&self, _view: &View, summary: &mut Value) {
        if self.history.is_empty() {
            return;
        }
        let half = &self.history[self.history.len() / 2..];
        summary["friction_coefficient"] = json!({
            "last": self.history.last(),
            "mean_second_half": half.iter().sum::<f64>() / half.len() as f64,
            "frames_averaged": half.len(),
        });
    }

    fn save(&self) -> Result<Vec<u8>, ProbeError> {
        encode(NAME, &self.history)
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), ProbeError> {
        self.history = decode(NAME, state)?;
        Ok(())
    }
}

/// μ = |F_sliding| / |F_normal| of the contact and joint force on the
/// group now (0 without a normal force).
pub fn coefficient(solver: &grit_mechanical::MechanicalSolver, f: &Friction) -> f64 {
    let force = solver.group_force(f.group);
    let normal = force[f.normal_axis].abs();
    if normal > 0.0 {
        force[f.sliding_axis].abs() / normal
    } else {
        0.0
    }
}
