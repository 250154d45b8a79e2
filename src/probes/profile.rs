//! The temperature profile of a coupled run (`[thermal] profile`): B bins
//! evenly over the particles' extent along an axis at each frame (the bins
//! follow the particles: a bed that settles or a body that moves is binned
//! where it is now), the particles held at a temperature
//! (`[[thermal.imposed]]`, within their box) left out: their temperature is
//! imposed, not a result. Each bin holds the mean temperature of the
//! particles whose centre lies in it (NaN for an empty bin). Beside it, the
//! dissipation profile: the mechanical energy dissipated since the start
//! into the particles now in each bin (J; J/m in 2D), binned by where the
//! particles are now, not where the energy was dissipated (the same while
//! the third body's discs keep their height in the gap). In the summary, the
//! last frame's profiles (`thermal.profile`), the dissipation also as a mean
//! power over the run.

use grit_mechanical::{MechanicalSolver, Vec3};
use serde_json::{Value, json};

use super::probe::{Probe, ProbeError, Record, View, decode, encode, spec};
use crate::output::trajectory::SeriesSpec;
use crate::scene::Units;

const NAME: &str = "temperature_profile";

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    view.thermal.as_ref()?;
    let thermal = view.scene.thermal.as_ref()?;
    let (axis, bins) = thermal.profile?;
    // by id (scene order): the particles of the groups held at a temperature
    let excluded = view
        .scene
        .setup
        .particles
        .iter()
        .map(|p| {
            thermal
                .imposed
                .iter()
                .any(|g| g.group == p.group && g.contains(p.position.into()))
        })
        .collect();
    Some(Box::new(Profile::new(axis, bins, excluded)))
}

/// The profile's axis and bin count; the bins are laid out again at every
/// frame over the particles binned.
pub struct Profile {
    axis: usize,
    bins: usize,
    /// By id: left out of the profile (held at a temperature).
    excluded: Vec<bool>,
    /// (profile, bin centres) of the last frame.
    last: Option<Vec<Vec<f64>>>,
}

/// One particle as the profile bins it: its coordinate along the axis, its
/// temperature and the energy dissipated into it since the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Binned {
    pub at: f64,
    pub temperature: f64,
    pub dissipated: f64,
}

/// (mean temperature per bin, bin centres, dissipated energy per bin) of
/// `particles`, in `bins` bins evenly over their extent along the axis now
/// (the last bin holds its upper edge). Without particles every bin is
/// empty (NaN) and the centres are NaN too; particles all at one coordinate
/// fill the first bin of a unit width.
pub fn binned(bins: usize, particles: &[Binned]) -> Vec<Vec<f64>> {
    let (lo, hi) = particles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.at), b.max(p.at))
        });
    let mut sum = vec![0.0; bins];
    let mut count = vec![0usize; bins];
    let mut dissipated = vec![0.0; bins];
    if !(lo.is_finite() && hi.is_finite()) {
        return vec![vec![f64::NAN; bins], vec![f64::NAN; bins], dissipated];
    }
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1.0
    };
    for p in particles {
        let k = ((p.at - lo) / width).floor();
        let k = (k.max(0.0) as usize).min(bins - 1);
        sum[k] += p.temperature;
        count[k] += 1;
        dissipated[k] += p.dissipated;
    }
    let mean = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
        .collect();
    let centres = (0..bins).map(|k| lo + (k as f64 + 0.5) * width).collect();
    vec![mean, centres, dissipated]
}

impl Profile {
    /// `excluded`, by id: the particles left out (held at a temperature).
    pub fn new(axis: usize, bins: usize, excluded: Vec<bool>) -> Self {
        Profile {
            axis,
            bins,
            excluded,
            last: None,
        }
    }

    /// (temperature profile, bin centres, dissipation profile) of the
    /// particles not left out, where they are now; `temperature` in id order.
    pub fn values(&self, m: &MechanicalSolver, temperature: &[f64]) -> Vec<Vec<f64>> {
        let p = m.particles();
        self.values_of(&p.position, &p.id, &p.dissipated_total, temperature)
    }

    /// [`Profile::values`] of particles at `position` (solver order) with
    /// their `id` and dissipated energy; `temperature` in id order.
    pub fn values_of(
        &self,
        position: &[Vec3],
        id: &[u32],
        dissipated: &[f64],
        temperature: &[f64],
    ) -> Vec<Vec<f64>> {
        let particles: Vec<Binned> = position
            .iter()
            .zip(id)
            .zip(dissipated)
            .filter(|&((_, &id), _)| !self.excluded.get(id as usize).copied().unwrap_or(false))
            .map(|((x, &id), &q)| Binned {
                at: x[self.axis],
                temperature: temperature[id as usize],
                dissipated: q,
            })
            .collect();
        binned(self.bins, &particles)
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
        let particles = view.solver.particles();
        let outside: f64 = particles
            .id
            .iter()
            .zip(&particles.dissipated_total)
            .filter(|&(&id, _)| self.excluded.get(id as usize).copied().unwrap_or(false))
            .map(|(_, q)| q)
            .sum();
        summary["thermal"]["profile"] = json!({
            "position": p[1],
            "temperature": temperature,
            "dissipated": p[2],
            "dissipated_outside": outside,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Four particles along z at `z`, ids 0..4, temperatures 300 + id.
    fn profile_of(p: &Profile, z: [f64; 4]) -> Vec<Vec<f64>> {
        let position: Vec<Vec3> = z.iter().map(|&z| Vec3::new(0.0, 0.0, z)).collect();
        let temperature = [300.0, 301.0, 302.0, 303.0];
        p.values_of(
            &position,
            &[0, 1, 2, 3],
            &[1.0, 2.0, 4.0, 8.0],
            &temperature,
        )
    }

    #[test]
    fn the_bins_follow_the_particles() {
        let p = Profile::new(2, 2, vec![false; 4]);
        let start = profile_of(&p, [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(start[1], [0.75, 2.25]);
        assert_eq!(start[0], [300.5, 302.5]);
        // all moved 10 up, past where they started: still binned, bins
        // moved with them (an initial extent would put all in the last bin)
        let moved = profile_of(&p, [10.0, 11.0, 12.0, 13.0]);
        assert_eq!(moved[1], [10.75, 12.25]);
        assert_eq!(moved[0], [300.5, 302.5]);
        assert_eq!(moved[2], [3.0, 12.0]);
        // and spread out: the bins widen
        let spread = profile_of(&p, [0.0, 1.0, 2.0, 7.0]);
        assert_eq!(spread[1], [1.75, 5.25]);
        assert_eq!(spread[0], [301.0, 303.0]);
    }

    #[test]
    fn particles_held_at_a_temperature_are_left_out() {
        // ids 0 and 3: the walls at both ends, held at a temperature
        let p = Profile::new(2, 2, vec![true, false, false, true]);
        let v = profile_of(&p, [0.0, 1.0, 2.0, 3.0]);
        // the bins span the two free particles only
        assert_eq!(v[1], [1.25, 1.75]);
        assert_eq!(v[0], [301.0, 302.0]);
        assert_eq!(v[2], [2.0, 4.0]);
    }

    #[test]
    fn no_particle_gives_empty_bins() {
        let v = binned(3, &[]);
        assert!(v[0].iter().chain(&v[1]).all(|x| x.is_nan()));
        assert_eq!(v[2], [0.0; 3]);
        let one = binned(
            2,
            &[Binned {
                at: 5.0,
                temperature: 310.0,
                dissipated: 0.5,
            }],
        );
        assert_eq!(one[0][0], 310.0);
        assert!(one[0][1].is_nan());
        assert_eq!(one[1], [5.5, 6.5]);
    }
}
