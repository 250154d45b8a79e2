//! Thermal continuation (docs/coupling.md, "Bridging the time scales"):
//! once the mechanics is statistically steady, the heat sources and the
//! conductances averaged over a window give the thermal steady state in one
//! sparse solve, instead of the thermal time the run could never reach.
//!
//! The criterion: over consecutive windows of W of mechanical time, the mean
//! dissipated power P̄ (and the mean friction coefficient μ̄ when the scene
//! records one) of a window and of the one before agree within ε:
//! |P̄_k − P̄_{k−1}| ≤ ε |P̄_k| (and the same for μ̄). The last window's means
//! are then the steady problem: per particle the heat rate Q̄_i (the
//! mechanics' heat over the window / W, plus any imposed flux), per pair the
//! time-weighted conductance H̄_ij (a pair present part of the window counts
//! for that part).

use std::collections::BTreeMap;

use grit_thermal::steady::{Steady, steady_state};
use serde_json::{Value, json};

use crate::scene::ContinuationSettings;

/// The means of one closed window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowMeans {
    /// Mean dissipated power (W; W/m in 2D).
    pub power: f64,
    /// Mean friction coefficient, when the scene records one.
    pub friction: Option<f64>,
}

/// The running state of the continuation (checkpointed with the run).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Continuation {
    window: f64,
    tolerance: f64,
    elapsed: f64,
    heat: Vec<f64>,
    /// Σ H h per pair, keyed i << 32 | j.
    conductance: BTreeMap<u64, f64>,
    friction: f64,
    closed: Vec<WindowMeans>,
    /// Relative change of P̄ (and μ̄) between the last two windows.
    pub drift: Option<(f64, Option<f64>)>,
    /// The last window's means, kept once the criterion holds.
    steady: Option<Averages>,
}

/// The steady problem's data: Q̄_i and the pairs' H̄.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Averages {
    heat_rate: Vec<f64>,
    pairs: Vec<[u32; 2]>,
    conductance: Vec<f64>,
}

/// The solved steady state and the flows it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadySolution {
    pub state: Steady,
    /// Heat rate into each monitored set across its boundary (W).
    pub heat_into: Vec<f64>,
    /// Heat rate into each imposed group (W).
    pub reservoir: Vec<f64>,
    /// Σ Q̄ over the particles with a path to an imposed one (W).
    pub power: f64,
}

impl Continuation {
    pub fn new(settings: ContinuationSettings, particles: usize) -> Self {
        Continuation {
            window: settings.window,
            tolerance: settings.tolerance,
            elapsed: 0.0,
            heat: vec![0.0; particles],
            conductance: BTreeMap::new(),
            friction: 0.0,
            closed: Vec::new(),
            drift: None,
            steady: None,
        }
    }

    /// Whether the criterion holds (the steady problem is ready).
    pub fn is_steady(&self) -> bool {
        self.steady.is_some()
    }

    /// Adds one communication step of length `h`: the heat the mechanics
    /// handed over (`heat[i]`, energy), the graph the thermal unit used, the
    /// imposed flux powers, and μ of the step if recorded.
    pub fn record(
        &mut self,
        h: f64,
        heat: &[f64],
        flux: &[f64],
        pairs: &[[u32; 2]],
        conductance: &[f64],
        friction: Option<f64>,
    ) {
        if self.steady.is_some() {
            return;
        }
        for ((a, &q), &p) in self.heat.iter_mut().zip(heat).zip(flux) {
            *a += q + p * h;
        }
        for (&[i, j], &c) in pairs.iter().zip(conductance) {
            *self
                .conductance
                .entry((i as u64) << 32 | j as u64)
                .or_insert(0.0) += c * h;
        }
        self.friction += friction.unwrap_or(0.0) * h;
        self.elapsed += h;
        if self.elapsed < self.window * (1.0 - 1e-9) {
            return;
        }
        let w = self.elapsed;
        let flux_power: f64 = flux.iter().sum();
        let means = WindowMeans {
            power: self.heat.iter().sum::<f64>() / w - flux_power,
            friction: friction.map(|_| self.friction / w),
        };
        if let Some(last) = self.closed.last() {
            let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(f64::MIN_POSITIVE);
            let dp = rel(means.power, last.power);
            let dmu = means.friction.zip(last.friction).map(|(a, b)| rel(a, b));
            self.drift = Some((dp, dmu));
            if dp <= self.tolerance && dmu.is_none_or(|d| d <= self.tolerance) {
                let (pairs, conductance) = self
                    .conductance
                    .iter()
                    .map(|(&k, &c)| ([(k >> 32) as u32, k as u32], c / w))
                    .unzip();
                self.steady = Some(Averages {
                    heat_rate: self.heat.iter().map(|q| q / w).collect(),
                    pairs,
                    conductance,
                });
            }
        }
        self.closed.push(means);
        self.elapsed = 0.0;
        self.heat.iter_mut().for_each(|q| *q = 0.0);
        self.conductance.clear();
        self.friction = 0.0;
    }

    /// Solves the steady problem: `imposed[i]` the held temperatures,
    /// `monitored` and `groups` the particle ids of the monitored sets and of
    /// the imposed groups. None before the criterion holds.
    pub fn solve(
        &self,
        imposed: &[Option<f64>],
        monitored: &[Vec<usize>],
        groups: &[Vec<usize>],
        dimension: usize,
    ) -> Option<Result<SteadySolution, grit_thermal::ThermalError>> {
        let a = self.steady.as_ref()?;
        Some(
            steady_state(&a.pairs, &a.conductance, imposed, &a.heat_rate, dimension).map(|state| {
                let n = imposed.len();
                let into = |set: &[usize]| {
                    let mut inside = vec![false; n];
                    set.iter().for_each(|&i| inside[i] = true);
                    a.pairs
                        .iter()
                        .zip(&a.conductance)
                        .filter(|&(&[i, j], _)| inside[i as usize] != inside[j as usize])
                        .filter(|&(&[i, j], _)| {
                            !state.floating[i as usize] && !state.floating[j as usize]
                        })
                        .map(|(&[i, j], &h)| {
                            let (i, j) = (i as usize, j as usize);
                            let (t_in, t_out) = if inside[i] {
                                (state.temperature[i], state.temperature[j])
                            } else {
                                (state.temperature[j], state.temperature[i])
                            };
                            h * (t_out - t_in)
                        })
                        .sum::<f64>()
                };
                let heat_into = monitored.iter().map(|s| into(s)).collect();
                let reservoir = groups
                    .iter()
                    .map(|g| into(g) + g.iter().map(|&i| a.heat_rate[i]).sum::<f64>())
                    .collect();
                let power = (0..n)
                    .filter(|&i| !state.floating[i])
                    .map(|i| a.heat_rate[i])
                    .sum();
                SteadySolution {
                    state,
                    heat_into,
                    reservoir,
                    power,
                }
            }),
        )
    }

    /// The summary's `continuation` section (`solution`: once solved).
    pub fn summary(
        &self,
        solution: Option<&SteadySolution>,
        monitors: &[String],
        groups: &[String],
    ) -> Value {
        let windows: Vec<Value> = self
            .closed
            .iter()
            .map(|w| json!({ "mean_power": w.power, "mean_friction": w.friction }))
            .collect();
        let mut v = json!({
            "window": self.window,
            "tolerance": self.tolerance,
            "steady": self.steady.is_some(),
            "windows": windows,
            "drift": self.drift.map(|(p, mu)| json!({ "power": p, "friction": mu })),
        });
        if let Some(s) = solution {
            let total: f64 = s.heat_into.iter().map(|q| q.max(0.0)).sum();
            let into: serde_json::Map<String, Value> = monitors
                .iter()
                .zip(&s.heat_into)
                .map(|(n, &q)| {
                    let share = if total > 0.0 { q / total } else { 0.0 };
                    (n.clone(), json!({ "heat_rate": q, "share": share }))
                })
                .collect();
            let reservoir: serde_json::Map<String, Value> = groups
                .iter()
                .zip(&s.reservoir)
                .map(|(n, &q)| (n.clone(), json!(q)))
                .collect();
            v["solution"] = json!({
                "heat_into": into,
                "reservoir_heat_rate": reservoir,
                "power": s.power,
                "balance": s.reservoir.iter().sum::<f64>() - s.power,
                "floating_particles": s.state.floating_count(),
                "method": "one sparse solve of Σ_j H̄_ij (T_j − T_i) + Q̄_i = 0 (faer Cholesky, AMD)",
            });
        }
        v
    }
}
