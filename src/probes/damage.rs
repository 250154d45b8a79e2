//! Sub-surface damage: the joints of one solid broken since the start, counted
//! by the depth of their set-up midpoint below the solid's set-up surface
//! (paper Fig. 3), and the exponential fit N(d) = A exp(−d/λ) of that profile.
//!
//! Depths are in mean radii R̄ of the solid's particles (every particle tagged
//! with the solid, those of rigid groups included). With the surface `min`,
//! the surface is s = min over the solid's particles of (x_a − R) at set-up and
//! a joint's depth is (m_a − s)/R̄, m the midpoint of its two centres at set-up;
//! with `max`, s = max (x_a + R) and the depth is (s − m_a)/R̄. The bins are
//! [k w, (k + 1) w), w = max_depth / bins; joints deeper than max_depth are
//! counted apart (`beyond_max_depth`).

use grit_mechanical::MechanicalSolver;
use grit_mechanical::setup::MechanicalSetup;
use serde_json::{Value, json};

use super::probe::{Probe, Record, View};
use crate::output::trajectory::SeriesSpec;
use crate::scene::{DamageSettings, Keyword, Surface, Units, axis_keyword};

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    let d = view.scene.damage.as_ref()?;
    Some(Box::new(DamageProfile::new(
        d,
        &view.scene.setup,
        view.solver,
    )))
}

/// Marks a joint of another solid.
const OTHER: u32 = u32::MAX;

/// Why a profile has no fit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("no broken joint: every bin is empty")]
    Empty,
    #[error("one non-empty bin only (depth {depth}): a fit needs two")]
    OneBin { depth: f64 },
    #[error("the non-empty bins are all at one depth: a fit needs two")]
    OneDepth,
    #[error(
        "the counts do not decrease with depth (slope of ln N: {slope:e} per mean radius ≥ 0): no positive decay length"
    )]
    NoDecay { slope: f64 },
}

/// The fit of N(d) = A exp(−d/λ) to a depth profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialFit {
    /// A, in joints per bin.
    pub amplitude: f64,
    /// λ, in the unit of the depths (mean radii).
    pub decay_length: f64,
    /// Weighted R² of the straight-line fit of ln N against d.
    pub r_squared: f64,
    /// Non-empty bins the fit used.
    pub bins_used: usize,
    /// Index of the first bin of the fit: the fullest bin.
    pub first_bin: usize,
}

/// How [`fit_exponential`] fits, for the summary and the docs.
pub const FIT_METHOD: &str = "weighted least squares of ln N against depth over the non-empty bins from the fullest bin down, weights N (the inverse variance of ln N for Poisson counts)";

/// Fits N(d) = A exp(−d/λ) to the counts `n` at depths `d`: a straight line
/// ln N = ln A − d/λ by least squares over the bins with N > 0 from the
/// fullest bin on (the first of them if several are equal), each weighted by
/// N (for Poisson counts, var(ln N) ≈ 1/N). The bins nearer the surface than
/// the fullest one are left out: within about a radius of the surface there
/// are fewer joints to break, so their counts rise with depth before the
/// decay. Refuses, with the reason, fewer than two non-empty bins at distinct
/// depths and a profile that does not decrease (slope ≥ 0: no finite positive λ).
pub fn fit_exponential(d: &[f64], n: &[f64]) -> Result<ExponentialFit, FitError> {
    let valid = |(x, y): (&f64, &f64)| x.is_finite() && y.is_finite() && *y > 0.0;
    let first_bin = d
        .iter()
        .zip(n)
        .enumerate()
        .filter(|(_, p)| valid(*p))
        .fold(
            None,
            |best: Option<(usize, f64)>, (k, (_, &y))| match best {
                Some((_, b)) if b >= y => best,
                _ => Some((k, y)),
            },
        )
        .map_or(0, |(k, _)| k);
    let points: Vec<(f64, f64, f64)> = d
        .iter()
        .zip(n)
        .skip(first_bin)
        .filter(|p| valid(*p))
        .map(|(&x, &y)| (x, y.ln(), y))
        .collect();
    if points.is_empty() {
        return Err(FitError::Empty);
    }
    if points.len() < 2 {
        return Err(FitError::OneBin { depth: points[0].0 });
    }
    let sw: f64 = points.iter().map(|p| p.2).sum();
    let mx = points.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = points.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = points.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.iter().map(|p| p.2 * (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 {
        return Err(FitError::OneDepth);
    }
    let slope = sxy / sxx;
    if slope >= 0.0 || !slope.is_finite() {
        return Err(FitError::NoDecay { slope });
    }
    let residual: f64 = points
        .iter()
        .map(|p| p.2 * (p.1 - (my + slope * (p.0 - mx))).powi(2))
        .sum();
    Ok(ExponentialFit {
        amplitude: (my - slope * mx).exp(),
        decay_length: -1.0 / slope,
        r_squared: if syy > 0.0 { 1.0 - residual / syy } else { 1.0 },
        bins_used: points.len(),
        first_bin,
    })
}

/// The fit as JSON: the figures, or null and the reason.
pub fn fit_json(d: &[f64], n: &[f64]) -> (Value, Value) {
    match fit_exponential(d, n) {
        Ok(f) => (
            json!({
                "model": "N(d) = A exp(-d/lambda)",
                "method": FIT_METHOD,
                "amplitude": f.amplitude,
                "decay_length": f.decay_length,
                "r_squared": f.r_squared,
                "bins_used": f.bins_used,
                "first_bin": f.first_bin,
            }),
            Value::Null,
        ),
        Err(reason) => (Value::Null, json!(reason.to_string())),
    }
}

/// Counts the broken joints of one solid by depth, frame after frame.
#[derive(Debug, Clone)]
pub struct DamageProfile {
    solid: usize,
    solid_name: String,
    axis: usize,
    surface: Surface,
    /// s, a coordinate along the axis (length).
    surface_position: f64,
    mean_radius: f64,
    bins: usize,
    /// max_depth / bins (mean radii).
    bin_width: f64,
    /// Per joint of the solver's bond set: its bin, `bins` beyond max_depth,
    /// OTHER for a joint of another solid.
    bin_of: Vec<u32>,
    /// Joints of the solid at set-up per bin (and beyond, last).
    joints_by_depth: Vec<u64>,
}

impl DamageProfile {
    /// The profile of `settings.solid`, from the set-up positions of `setup`
    /// and the joints `m` made (call before the first step).
    pub fn new(settings: &DamageSettings, setup: &MechanicalSetup, m: &MechanicalSolver) -> Self {
        let a = settings.axis;
        let members: Vec<_> = setup
            .particles
            .iter()
            .filter(|p| p.solid == Some(settings.solid))
            .collect();
        let count = members.len().max(1) as f64;
        let mean_radius = members.iter().map(|p| p.radius).sum::<f64>() / count;
        let (low, high) = crate::build::common::span(members.iter().copied(), a);
        let surface_position = match settings.surface {
            Surface::Min => low,
            Surface::Max => high,
        };
        let max_depth = settings
            .max_depth
            .unwrap_or((high - low) / mean_radius)
            .max(f64::MIN_POSITIVE);
        let bins = settings.bins.max(1);
        let bin_width = max_depth / bins as f64;
        let ids = &m.particles().id;
        let bin_of: Vec<u32> = m.bonds().map_or(Vec::new(), |b| {
            (0..b.len())
                .map(|k| {
                    if b.law[k] as usize != settings.solid {
                        return OTHER;
                    }
                    let pi = &setup.particles[ids[b.i[k] as usize] as usize];
                    let pj = &setup.particles[ids[b.j[k] as usize] as usize];
                    let mid = 0.5 * (pi.position[a] + pj.position[a]);
                    let depth = match settings.surface {
                        Surface::Min => mid - surface_position,
                        Surface::Max => surface_position - mid,
                    } / mean_radius;
                    let bin = (depth / bin_width).floor();
                    if bin >= 0.0 && bin < bins as f64 {
                        bin as u32
                    } else {
                        bins as u32
                    }
                })
                .collect()
        });
        let mut joints_by_depth = vec![0u64; bins + 1];
        for &bin in bin_of.iter().filter(|&&b| b != OTHER) {
            joints_by_depth[bin as usize] += 1;
        }
        DamageProfile {
            solid: settings.solid,
            solid_name: setup
                .solids
                .get(settings.solid)
                .map_or(String::new(), |s| s.name.clone()),
            axis: a,
            surface: settings.surface,
            surface_position,
            mean_radius,
            bins,
            bin_width,
            bin_of,
            joints_by_depth,
        }
    }

    /// Bin centres, in mean radii.
    pub fn depths(&self) -> Vec<f64> {
        (0..self.bins)
            .map(|k| (k as f64 + 0.5) * self.bin_width)
            .collect()
    }

    /// Broken joints of the solid per bin, and those beyond max_depth.
    pub fn histogram(&self, m: &MechanicalSolver) -> (Vec<f64>, u64) {
        let mut counts = vec![0u64; self.bins + 1];
        if let Some(b) = m.bonds() {
            for (k, &bin) in self.bin_of.iter().enumerate() {
                if bin != OTHER && !b.intact[k] {
                    counts[bin as usize] += 1;
                }
            }
        }
        let beyond = counts.pop().unwrap_or(0);
        (counts.into_iter().map(|c| c as f64).collect(), beyond)
    }
}

impl Probe for DamageProfile {
    /// The two per-frame series: the histogram and the bin centres.
    fn series(&self, _units: &Units) -> Vec<SeriesSpec> {
        let axis = ["x", "y", "z"][self.axis];
        vec![
            SeriesSpec {
                name: "broken_bonds_by_depth".into(),
                units: "1".into(),
                long_name: format!(
                    "joints of solid {} broken since the start, per bin of set-up depth below its surface along {axis}",
                    self.solid_name
                ),
                width: self.bins,
            },
            SeriesSpec {
                name: "damage_depth".into(),
                units: "mean radius".into(),
                long_name: format!(
                    "bin centres of broken_bonds_by_depth, depth below the surface in mean radii of solid {} ({:e})",
                    self.solid_name, self.mean_radius
                ),
                width: self.bins,
            },
        ]
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        record
            .series
            .extend([self.histogram(view.solver).0, self.depths()]);
    }

    /// The `damage` entry of the run summary.
    fn summary(&self, view: &View, summary: &mut Value) {
        let m = view.solver;
        let (counts, beyond) = self.histogram(m);
        let depths = self.depths();
        let (fit, failure) = fit_json(&depths, &counts);
        summary["damage"] = json!({
            "solid": self.solid_name,
            "axis": axis_keyword(self.axis),
            "surface": self.surface.keyword(),
            "surface_position": self.surface_position,
            "mean_radius": self.mean_radius,
            "bin_width": self.bin_width,
            "max_depth": self.bin_width * self.bins as f64,
            "joints": self.joints_by_depth.iter().sum::<u64>(),
            "joints_by_depth": &self.joints_by_depth[..self.bins],
            "broken_bonds": counts.iter().sum::<f64>() as u64 + beyond,
            "beyond_max_depth": beyond,
            "detached": m.detached(self.solid),
            "depth": depths,
            "broken_bonds_by_depth": counts,
            "fit": fit,
            "fit_failure": failure,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_synthetic_exponential_gives_back_its_decay_length() {
        let d: Vec<f64> = (0..30).map(|k| 0.25 + 0.5 * k as f64).collect();
        for lambda in [0.7, 3.0, 12.5] {
            let n: Vec<f64> = d.iter().map(|x| 250.0 * (-x / lambda).exp()).collect();
            let f = fit_exponential(&d, &n).unwrap();
            assert!(
                (f.decay_length - lambda).abs() < 1e-12 * lambda,
                "{} vs {lambda}",
                f.decay_length
            );
            assert!((f.amplitude - 250.0).abs() < 1e-9);
            assert!((f.r_squared - 1.0).abs() < 1e-12);
            assert_eq!(f.bins_used, 30);
        }
    }

    #[test]
    fn the_fit_starts_at_the_fullest_bin() {
        // A depleted first bin (fewer joints near the surface) is left out.
        let d = [0.5, 1.5, 2.5, 3.5];
        let n = [3.0, 80.0, 40.0, 20.0];
        let f = fit_exponential(&d, &n).unwrap();
        assert_eq!((f.first_bin, f.bins_used), (1, 3));
        assert!((f.decay_length - 1.0 / 2f64.ln()).abs() < 1e-12);
        assert!((f.amplitude - 80.0 * (1.5 / f.decay_length).exp()).abs() < 1e-9);
    }

    #[test]
    fn empty_bins_are_left_out_and_weights_favour_the_full_bins() {
        // 100, 0, 25, 0: the two non-empty bins fix the line exactly.
        let d = [0.5, 1.5, 2.5, 3.5];
        let f = fit_exponential(&d, &[100.0, 0.0, 25.0, 0.0]).unwrap();
        assert_eq!(f.bins_used, 2);
        assert!((f.decay_length - 2.0 / 4f64.ln()).abs() < 1e-12);
        // A stray count in a deep bin moves the weighted fit little: λ goes
        // from 1.443 to 1.302 (the unweighted fit of ln N would give 0.707).
        let g = fit_exponential(&d, &[100.0, 0.0, 25.0, 1.0]).unwrap();
        assert_eq!(g.bins_used, 3);
        assert!(
            (g.decay_length - 1.301603243495909).abs() < 1e-12,
            "{}",
            g.decay_length
        );
        assert!(g.r_squared < 1.0 && g.r_squared > 0.85, "{}", g.r_squared);
    }

    #[test]
    fn no_fit_without_two_bins_or_without_decay() {
        let d = [0.5, 1.5, 2.5];
        let e = fit_exponential(&d, &[0.0, 0.0, 0.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("every bin is empty"), "{e}");
        let e = fit_exponential(&d, &[0.0, 7.0, 0.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("one non-empty bin"), "{e}");
        // rising counts: the fullest bin is the last, nothing after it
        let e = fit_exponential(&d, &[1.0, 2.0, 4.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("one non-empty bin"), "{e}");
        let e = fit_exponential(&d, &[4.0, 1.0, 4.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("do not decrease"), "{e}");
        let e = fit_exponential(&d, &[3.0, 3.0, 3.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("do not decrease"), "{e}");
        let (fit, failure) = fit_json(&d, &[0.0; 3]);
        assert!(fit.is_null());
        assert!(failure.as_str().unwrap().contains("empty"));
    }
}
