//! The temperature profile of a coupled run (`[thermal] profile`): B bins
//! evenly over the particles' initial extent along an axis; each holds the
//! mean temperature of the particles whose centre lies in it (NaN for an
//! empty bin), particles outside go to the end bins. Beside it, the
//! dissipation profile: the mechanical energy dissipated since the start
//! into the particles now in each bin (J; J/m in 2D), binned by where the
//! particles are now, not where the energy was dissipated (the same while
//! the third body's discs keep their height in the gap). In the summary, the
//! last frame's profiles (`thermal.profile`), the dissipation also as a mean
//! power over the run.

use grit_mechanical::MechanicalSolver;
use serde_json::{Value, json};

use super::probe::{Probe, ProbeError, Record, View, decode, encode, spec};
use crate::output::trajectory::SeriesSpec;
use crate::scene::Units;

const NAME: &str = "temperature_profile";

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    view.thermal.as_ref()?;
    let (axis, bins) = view.scene.thermal.as_ref()?.profile?;
    Some(Box::new(Profile::new(view.solver, axis, bins)))
}

/// The bins of the profile, fixed at set-up.
pub struct Profile {
    axis: usize,
    bins: usize,
    lower: f64,
    width: f64,
    /// (profile, bin centres) of the last frame.
    last: Option<Vec<Vec<f64>>>,
}

impl Profile {
    pub fn new(m: &MechanicalSolver, axis: usize, bins: usize) -> Self {
        let (lo, hi) = m
            .particles()
            .position
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x[axis]), b.max(x[axis]))
            });
        let width = if hi > lo {
            (hi - lo) / bins as f64
        } else {
            1.0
        };
        Profile {
            axis,
            bins,
            lower: lo,
            width,
            last: None,
        }
    }

    /// (temperature profile, bin centres, dissipation profile);
    /// `temperature` in id order.
    pub fn values(&self, m: &MechanicalSolver, temperature: &[f64]) -> Vec<Vec<f64>> {
        let mut sum = vec![0.0; self.bins];
        let mut count = vec![0usize; self.bins];
        let mut dissipated = vec![0.0; self.bins];
        let p = m.particles();
        for (i, (x, &id)) in p.position.iter().zip(&p.id).enumerate() {
            let k = ((x[self.axis] - self.lower) / self.width).floor();
            let k = (k.max(0.0) as usize).min(self.bins - 1);
            sum[k] += temperature[id as usize];
            count[k] += 1;
            dissipated[k] += p.dissipated_total[i];
        }
        let mean = sum
            .iter()
            .zip(&count)
            .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
            .collect();
        let centres = (0..self.bins)
            .map(|k| self.lower + (k as f64 + 0.5) * self.width)
            .collect();
        vec![mean, centres, dissipated]
    }
}

impl Probe for Profile {
    fn series(&self, u: &Units) -> Vec<SeriesSpec> {
        let axis = ["x", "y", "z"][self.axis];
        vec![
            spec(
                "temperature_profile",
                "K",
                &format!("mean particle temperature per bin along {axis}"),
                self.bins,
            ),
            spec(
                "profile_position",
                &u.length,
                &format!("bin centres of temperature_profile along {axis}"),
                self.bins,
            ),
            spec(
                "dissipation_profile",
                &u.energy,
                &format!(
                    "mechanical energy dissipated since the start into the particles now in each bin along {axis}"
                ),
                self.bins,
            ),
        ]
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let Some(t) = &view.thermal else {
            return;
        };
        let values = self.values(view.solver, t.temperatures);
        self.last = Some(values.clone());
        record.series.extend(values);
    }

    fn summary(&self, view: &View, summary: &mut Value) {
        let Some(p) = &self.last else {
            return;
        };
        let time = view.solver.time();
        let power: Vec<f64> = p[2]
            .iter()
            .map(|q| if time > 0.0 { q / time } else { 0.0 })
            .collect();
        let temperature: Vec<Value> = p[0]
            .iter()
            .map(|t| if t.is_finite() { json!(t) } else { Value::Null })
            .collect();
        summary["thermal"]["profile"] = json!({
            "position": p[1],
            "temperature": temperature,
            "dissipated": p[2],
            "mean_dissipated_power": power,
        });
    }

    fn save(&self) -> Result<Vec<u8>, ProbeError> {
        encode(NAME, &self.last)
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), ProbeError> {
        self.last = decode(NAME, state)?;
        Ok(())
    }
}
