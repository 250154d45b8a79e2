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
    /// Σ H h per pair over the window's earlier patterns, keyed i << 32 | j.
    conductance: BTreeMap<u64, f64>,
    /// The graph pattern now (its id and pairs) and the running Σ H h of its
    /// pairs, loaded from `conductance` when the pattern starts and written
    /// back when it changes: a step costs one addition per pair, not a map
    /// update (patterns last tens of communication steps).
    #[serde(default)]
    pattern: (u64, Vec<[u32; 2]>),
    #[serde(default)]
    pattern_sum: Vec<f64>,
    friction: f64,
    closed: Vec<WindowMeans>,
    /// Relative change of P̄ (and μ̄) between the last two windows.
    pub drift: Option<(f64, Option<f64>)>,
    /// The last window's means, kept once the criterion holds.
    steady: Option<Averages>,
    /// Each steady solve so far: the mechanical time, the largest change of
    /// a monitored set's mean temperature since the solve before (K) and the
    /// largest rise of one above the initial temperature (K). More than one
    /// on a two-way scene only.
    #[serde(default)]
    pub solves: Vec<SolveRecord>,
    /// The monitored sets' mean temperatures of the last solve (a two-way
    /// scene's fixed point compares the next one with them).
    #[serde(default)]
    last_solution: Vec<f64>,
    /// Windows closed before the last solve (the criterion compares only
    /// windows after it).
    #[serde(default)]
    after_solve: usize,
}

/// One steady solve of the fixed-point iteration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveRecord {
    pub time: f64,
    pub change: Option<f64>,
    pub rise: f64,
}

/// What a steady solve of the continuation leaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SteadyOutcome {
    /// The steady state (of a one-way scene, or the fixed point of a two-way
    /// one after `solves` solves) is in the thermal unit: the run stops.
    Done { floating: usize, solves: usize },
    /// A two-way scene: the mechanics runs on with the new temperatures.
    Again,
    /// A two-way scene that has not reached its fixed point in the most solves.
    NotConverged { solves: usize, change: f64 },
}

/// Steady solves a two-way scene iterates at most.
pub const MAX_SOLVES: usize = 10;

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
            pattern: (0, Vec::new()),
            pattern_sum: Vec::new(),
            friction: 0.0,
            closed: Vec::new(),
            drift: None,
            steady: None,
            solves: Vec::new(),
            last_solution: Vec::new(),
            after_solve: 0,
        }
    }

    /// The relative tolerance ε of the windows (and of the fixed point).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Records the solve at `time` whose monitored sets have the mean
    /// temperatures `means` (initial temperature `t0`); returns it. Then, for
    /// the next iteration of a two-way scene, the windows start again.
    pub fn record_solve(&mut self, time: f64, means: &[f64], t0: f64) -> SolveRecord {
        let change = (self.last_solution.len() == means.len()).then(|| {
            means
                .iter()
                .zip(&self.last_solution)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        let rise = means.iter().map(|x| x - t0).fold(0.0, f64::max);
        let r = SolveRecord { time, change, rise };
        self.solves.push(r);
        self.last_solution = means.to_vec();
        self.steady = None;
        self.after_solve = self.closed.len();
        self.drift = None;
        r
    }

    /// Whether the criterion holds (the steady problem is ready).
    pub fn is_steady(&self) -> bool {
        self.steady.is_some()
    }

    /// Whether a steady state was solved (at least once).
    pub fn solved(&self) -> bool {
        !self.solves.is_empty()
    }

    /// Adds one communication step of length `h`: the heat the mechanics
    /// handed over (`heat[i]`, energy), the graph the thermal unit used (its
    /// pattern id, pairs and conductances), and μ of the step if recorded.
    pub fn record(
        &mut self,
        h: f64,
        heat: &[f64],
        graph: (u64, &[[u32; 2]], &[f64]),
        friction: Option<f64>,
    ) {
        if self.steady.is_some() {
            return;
        }
        for (a, &q) in self.heat.iter_mut().zip(heat) {
            *a += q;
        }
        let (id, pairs, conductance) = graph;
        if self.pattern.0 != id || self.pattern.1.len() != pairs.len() {
            self.flush_pattern();
            self.pattern = (id, pairs.to_vec());
            let key = |&[i, j]: &[u32; 2]| (i as u64) << 32 | j as u64;
            self.pattern_sum = pairs
                .iter()
                .map(|p| self.conductance.get(&key(p)).copied().unwrap_or(0.0))
                .collect();
        }
        for (s, &c) in self.pattern_sum.iter_mut().zip(conductance) {
            *s += c * h;
        }
        self.friction += friction.unwrap_or(0.0) * h;
        self.elapsed += h;
        if self.elapsed < self.window * (1.0 - 1e-9) {
            return;
        }
        self.flush_pattern();
        let w = self.elapsed;
        let means = WindowMeans {
            power: self.heat.iter().sum::<f64>() / w,
            friction: friction.map(|_| self.friction / w),
        };
        if let Some(last) = self.closed[self.after_solve..].last() {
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
        self.pattern_sum.iter_mut().for_each(|s| *s = 0.0);
        self.friction = 0.0;
    }

    /// Writes the current pattern's running sums back into the window's
    /// per-pair sums (they started from them: the same additions, in the
    /// same order, as a map update per step).
    fn flush_pattern(&mut self) {
        for (&[i, j], &s) in self.pattern.1.iter().zip(&self.pattern_sum) {
            self.conductance.insert((i as u64) << 32 | j as u64, s);
        }
    }

    /// What the run does after the solve `r` (`two_way`: temperatures act
    /// on the mechanics; `floating`: particles the solve left out): stop on
    /// a one-way scene or at the fixed point, else run on, up to
    /// [`MAX_SOLVES`].
    pub fn outcome(&self, r: SolveRecord, two_way: bool, floating: usize) -> SteadyOutcome {
        let solves = self.solves.len();
        if !two_way {
            return SteadyOutcome::Done { floating, solves };
        }
        let converged = r
            .change
            .is_some_and(|d| d <= self.tolerance * r.rise.max(f64::MIN_POSITIVE));
        match (converged, solves >= MAX_SOLVES) {
            (true, _) => SteadyOutcome::Done { floating, solves },
            (false, true) => SteadyOutcome::NotConverged {
                solves,
                change: r.change.unwrap_or(f64::NAN),
            },
            (false, false) => SteadyOutcome::Again,
        }
    }

    /// The warning of a run that stopped (`reason`) before the continuation
    /// finished: never steady, or (`two_way`) short of its fixed point.
    pub fn unfinished(&self, reason: &str, two_way: bool) -> Option<String> {
        if reason.starts_with("thermal continuation") {
            return None;
        }
        if self.solved() {
            return two_way.then(|| format!(
                "thermal continuation: the run stopped ({reason}) before the fixed point of mechanics and heat, after {} steady solves; the temperatures are the mechanics' since the last one",
                self.solves.len()
            ));
        }
        let drift = self
            .drift
            .map_or("fewer than two windows closed".to_string(), |(p, mu)| {
                let mu = mu.map_or(String::new(), |d| {
                    format!(", of the friction coefficient {d:.3e}")
                });
                format!("the mean dissipated power of the last two windows differs by {p:.3e}{mu}")
            });
        Some(format!(
            "thermal continuation: the mechanics did not become steady before the run stopped ({reason}): {drift}; the output written so far is kept, with the temperatures the run reached"
        ))
    }

    /// Solves the steady problem: `imposed[i]` the held temperatures,
    /// `flux[i]` the imposed flux powers (W), `monitored` and `groups` the
    /// particle ids of the monitored sets and of the imposed groups. None
    /// before the criterion holds.
    pub fn solve(
        &self,
        imposed: &[Option<f64>],
        flux: &[f64],
        monitored: &[Vec<usize>],
        groups: &[Vec<usize>],
        dimension: usize,
    ) -> Option<Result<SteadySolution, grit_thermal::ThermalError>> {
        let a = self.steady.as_ref()?;
        // per node: the walls' nodes after the particles have no source
        let mut source: Vec<f64> = a.heat_rate.iter().zip(flux).map(|(q, p)| q + p).collect();
        source.resize(imposed.len(), 0.0);
        Some(
            steady_state(&a.pairs, &a.conductance, imposed, &source, dimension).map(|state| {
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
                    .map(|g| into(g) + g.iter().map(|&i| source[i]).sum::<f64>())
                    .collect();
                let power = (0..n)
                    .filter(|&i| !state.floating[i])
                    .map(|i| source[i])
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
        let solves: Vec<Value> = self
            .solves
            .iter()
            .map(|s| json!({ "time": s.time, "largest_change": s.change, "largest_rise": s.rise }))
            .collect();
        let mut v = json!({
            "window": self.window,
            "tolerance": self.tolerance,
            "steady": self.solved(),
            "solves": solves,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Two windows that agree make the problem ready; a solve starts the
    /// windows again and the next solve reports its change of the sets'
    /// means against the one before.
    #[test]
    fn windows_then_solves_then_windows_again() {
        let settings = ContinuationSettings {
            window: 1.0,
            tolerance: 0.1,
        };
        let mut c = Continuation::new(settings, 2);
        let pairs = [[0u32, 1u32]];
        for q in [10.0, 10.5] {
            assert!(!c.is_steady());
            c.record(1.0, &[q, 0.0], (1, &pairs, &[2.0]), None);
        }
        assert!(c.is_steady(), "10 and 10.5 agree within 10 %");
        let first = c.record_solve(2.0, &[300.0], 293.0);
        assert_eq!((first.change, first.rise), (None, 7.0));
        assert!(!c.is_steady());
        // one window after the solve is not enough, whatever came before
        c.record(1.0, &[10.4, 0.0], (1, &pairs, &[2.0]), None);
        assert!(!c.is_steady());
        c.record(1.0, &[10.2, 0.0], (1, &pairs, &[2.0]), None);
        assert!(c.is_steady());
        let second = c.record_solve(4.0, &[299.5], 293.0);
        assert_eq!((second.change, second.rise), (Some(0.5), 6.5));
        assert_eq!(c.solves.len(), 2);
    }
}
