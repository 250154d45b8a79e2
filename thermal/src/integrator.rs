//! Time integrators: a type per scheme, each implementing [`Integrator`].
//!
//! * [`ExplicitEuler`]: T⁽ⁿ⁺¹⁾ = T⁽ⁿ⁾ + (Δt (−L T⁽ⁿ⁾)_i + Q_i)/C_i. First order;
//!   refused above Δt_max = min_i C_i / Σ_j H_ij (the limit under which every
//!   new temperature is a convex combination of old ones — the discrete
//!   maximum principle — and which implies stability, since by Gershgorin
//!   Δt λ_max(C⁻¹L) ≤ 2 there). Cost O(pairs + N) per step.
//! * [`ThetaMethod`] with θ = 1 (backward Euler, first order, monotone at any
//!   step) or θ = ½ (Crank–Nicolson, second order, monotone only below
//!   min_i 2C_i/Σ_j H_ij): one SPD solve per step ([`crate::system`]) by a
//!   [`LinearSolver`]. After the solve, the energy defect of the linear solve
//!   (Σ_i C_i δ_i minus the heat in, which CG leaves at the level of its
//!   tolerance) is removed by one uniform shift of the free increments, and
//!   reported; the shift is of the order of the solver error.

use crate::error::{RestoreError, ThermalError};
use crate::graph::ConductanceGraph;
use crate::linear::{LinearSolver, LinearTimings, SolveInfo, SolverCounters, SparseSystem};
use crate::setup::WarmStart;
use crate::system::{ReducedPattern, StepData, SystemValues, Unknowns};

/// What one step of a time integrator needs.
pub struct StepProblem<'a> {
    pub data: StepData<'a>,
    pub graph: &'a ConductanceGraph,
    pub unknowns: &'a Unknowns,
    pub dimension: usize,
    /// Positions of all particles, for a geometric ordering.
    pub positions: Option<&'a [[f64; 3]]>,
}

/// What a step of an integrator did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Advance {
    pub solve: SolveInfo,
    /// Energy (J) of the defect removed after the linear solve.
    pub energy_correction: f64,
}

/// A time integrator of C dT/dt = −L T + Q.
pub trait Integrator: Send {
    /// Weight of the end-of-step temperatures in the conduction term
    /// (0 explicit, ½ Crank–Nicolson, 1 backward Euler).
    fn theta(&self) -> f64;

    /// Advances the free particles: on entry `next` holds T⁽ⁿ⁾ for the free
    /// particles and T⁽ⁿ⁺¹⁾ for the imposed ones; on exit, T⁽ⁿ⁺¹⁾ everywhere.
    fn advance(
        &mut self,
        problem: &StepProblem<'_>,
        next: &mut [f64],
    ) -> Result<Advance, ThermalError>;

    /// Linear-solver counters (zero for explicit schemes).
    fn counters(&self) -> SolverCounters {
        SolverCounters::default()
    }

    /// Linear-solver timings of the last step.
    fn timings(&self) -> LinearTimings {
        LinearTimings::default()
    }

    /// Entries of the Cholesky factor held, if any.
    fn factor_len(&self) -> usize {
        0
    }

    /// The multigrid hierarchy of the last solve, if any.
    fn multigrid_stats(&self) -> crate::MultigridStats {
        crate::MultigridStats::default()
    }

    /// What the integrator carries from one step to the next
    /// ([`IntegratorState`]); nothing for explicit Euler.
    fn save_state(&self) -> IntegratorState {
        IntegratorState::default()
    }

    /// Returns to a [`Self::save_state`] of the same kind of integrator;
    /// `pattern_id` names the pattern of the last step (renamed on restore).
    fn restore_state(
        &mut self,
        state: &IntegratorState,
        pattern_id: u64,
    ) -> Result<(), RestoreError> {
        let _ = pattern_id;
        if *state == IntegratorState::default() {
            Ok(())
        } else {
            Err(RestoreError::IntegratorCannotRestore)
        }
    }
}

/// An integrator's state across steps: the θ-method's last increment (the
/// warm start of the next solve) and its linear solver's state.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorState {
    pub previous: Vec<f64>,
    pub linear: Option<crate::linear::LinearState>,
}

/// The explicit limit min_i C_i / Σ_j H_ij over the free particles, and the
/// particle that sets it (∞ and `usize::MAX` when no free particle conducts).
/// `sum` is a reused buffer. Cost O(pairs + N).
pub fn explicit_limit(
    pairs: &[[u32; 2]],
    conductance: &[f64],
    capacity: &[f64],
    unknowns: &Unknowns,
    sum: &mut Vec<f64>,
) -> (f64, usize) {
    sum.clear();
    sum.resize(capacity.len(), 0.0);
    for (&[i, j], &h) in pairs.iter().zip(conductance) {
        sum[i as usize] += h;
        sum[j as usize] += h;
    }
    let mut limit = f64::INFINITY;
    let mut particle = usize::MAX;
    for &g in &unknowns.free {
        let g = g as usize;
        if sum[g] > 0.0 {
            let l = capacity[g] / sum[g];
            if l < limit {
                limit = l;
                particle = g;
            }
        }
    }
    (limit, particle)
}

/// Forward Euler.
#[derive(Debug, Default)]
pub struct ExplicitEuler {
    flow: Vec<f64>,
}

impl ExplicitEuler {
    pub fn new() -> Self {
        ExplicitEuler::default()
    }
}

impl Integrator for ExplicitEuler {
    fn theta(&self) -> f64 {
        0.0
    }

    fn advance(
        &mut self,
        problem: &StepProblem<'_>,
        next: &mut [f64],
    ) -> Result<Advance, ThermalError> {
        let d = &problem.data;
        let pairs = problem.graph.pairs();
        let (limit, particle) = explicit_limit(
            pairs,
            d.conductance,
            d.capacity,
            problem.unknowns,
            &mut self.flow,
        );
        if d.dt > limit {
            return Err(ThermalError::ExplicitStepAboveLimit {
                step: d.dt,
                limit,
                particle,
            });
        }
        self.flow.fill(0.0);
        for (&[i, j], &h) in pairs.iter().zip(d.conductance) {
            let (i, j) = (i as usize, j as usize);
            let q = h * (d.temperature[j] - d.temperature[i]);
            self.flow[i] += q;
            self.flow[j] -= q;
        }
        for &g in &problem.unknowns.free {
            let g = g as usize;
            next[g] = d.temperature[g] + (d.dt * self.flow[g] + d.energy[g]) / d.capacity[g];
        }
        Ok(Advance::default())
    }
}

/// The θ-scheme (backward Euler θ = 1, Crank–Nicolson θ = ½) with a linear solver.
pub struct ThetaMethod {
    theta: f64,
    pattern: Option<ReducedPattern>,
    positions: Vec<[f64; 3]>,
    values: SystemValues,
    delta: Vec<f64>,
    /// The last step's increment (valid while the pattern holds).
    previous: Vec<f64>,
    product: Vec<f64>,
    warm_start: WarmStart,
    linear: Box<dyn LinearSolver>,
    /// After a restore: the pattern whose last increment `previous` holds.
    resumed: Option<u64>,
}

impl ThetaMethod {
    pub fn new(theta: f64, linear: Box<dyn LinearSolver>) -> Self {
        ThetaMethod {
            theta,
            pattern: None,
            positions: Vec::new(),
            values: SystemValues::default(),
            delta: Vec::new(),
            previous: Vec::new(),
            product: Vec::new(),
            warm_start: WarmStart::PreviousIncrement,
            linear,
            resumed: None,
        }
    }

    /// Sets the initial guess handed to the linear solver.
    pub fn with_warm_start(mut self, warm_start: WarmStart) -> Self {
        self.warm_start = warm_start;
        self
    }

    pub fn backward_euler(linear: Box<dyn LinearSolver>) -> Self {
        ThetaMethod::new(1.0, linear)
    }

    pub fn crank_nicolson(linear: Box<dyn LinearSolver>) -> Self {
        ThetaMethod::new(0.5, linear)
    }
}

impl Integrator for ThetaMethod {
    fn theta(&self) -> f64 {
        self.theta
    }

    fn advance(
        &mut self,
        problem: &StepProblem<'_>,
        next: &mut [f64],
    ) -> Result<Advance, ThermalError> {
        let unknowns = problem.unknowns;
        if unknowns.is_empty() {
            return Ok(Advance::default());
        }
        let graph = problem.graph;
        if self
            .pattern
            .as_ref()
            .is_none_or(|p| p.pattern_id != graph.pattern_id())
        {
            self.pattern = Some(ReducedPattern::build(graph, unknowns));
            // a restored state rebuilds the pattern it had: its increment stays
            if self.resumed.take() != Some(graph.pattern_id()) {
                self.previous.clear();
            }
            self.positions.clear();
            if let Some(x) = problem.positions {
                self.positions
                    .extend(unknowns.free.iter().map(|&g| x[g as usize]));
            }
        }
        let Some(pattern) = self.pattern.as_ref() else {
            return Err(ThermalError::Backend("no reduced pattern".into()));
        };
        let d = &problem.data;
        self.values.assemble(pattern, unknowns, d);
        self.delta.clear();
        self.delta.resize(unknowns.len(), 0.0);
        if self.warm_start == WarmStart::PreviousIncrement && self.previous.len() == unknowns.len()
        {
            // δ₀ = α δ⁽ⁿ⁻¹⁾ with α minimising the A-norm error along δ⁽ⁿ⁻¹⁾.
            let v = &self.values;
            self.product.clear();
            self.product
                .extend(v.diag.iter().zip(&self.previous).map(|(d, x)| d * x));
            for (&[a, b], &o) in pattern.free_pairs.iter().zip(&v.off) {
                let (a, b) = (a as usize, b as usize);
                self.product[a] += o * self.previous[b];
                self.product[b] += o * self.previous[a];
            }
            let num: f64 = self.previous.iter().zip(&v.rhs).map(|(x, b)| x * b).sum();
            let den: f64 = self
                .previous
                .iter()
                .zip(&self.product)
                .map(|(x, y)| x * y)
                .sum();
            if den > 0.0 && num.is_finite() {
                let alpha = num / den;
                for (d, p) in self.delta.iter_mut().zip(&self.previous) {
                    *d = alpha * p;
                }
            }
        }
        let system = SparseSystem {
            pattern_id: pattern.pattern_id,
            pairs: &pattern.free_pairs,
            diag: &self.values.diag,
            off: &self.values.off,
            dimension: problem.dimension,
            positions: (!self.positions.is_empty()).then_some(&self.positions[..]),
            dominance: self.values.dominance,
        };
        let solve = self
            .linear
            .solve(&system, &self.values.rhs, &mut self.delta)?;

        // Energy defect of the solve and its removal by a uniform shift.
        let theta = self.theta;
        let mut stored = 0.0;
        let mut heat_in = 0.0;
        let mut capacity = 0.0;
        for (r, &g) in unknowns.free.iter().enumerate() {
            let g = g as usize;
            stored += d.capacity[g] * self.delta[r];
            heat_in += d.energy[g];
            capacity += d.capacity[g];
        }
        let mut boundary_h = 0.0;
        for &[r, gb, k] in &pattern.boundary_pairs {
            let h = d.conductance[k as usize];
            let (r, gb) = (r as usize, gb as usize);
            let g = unknowns.free[r] as usize;
            let tb = theta * d.next[gb] + (1.0 - theta) * d.temperature[gb];
            let tf = d.temperature[g] + theta * self.delta[r];
            heat_in += d.dt * h * (tb - tf);
            boundary_h += h;
        }
        let defect = stored - heat_in;
        let shift = defect / (capacity + theta * d.dt * boundary_h);
        for (r, &g) in unknowns.free.iter().enumerate() {
            let g = g as usize;
            self.delta[r] -= shift;
            next[g] = d.temperature[g] + self.delta[r];
        }
        // Kept for the next warm start (the buffers swap, no allocation).
        std::mem::swap(&mut self.previous, &mut self.delta);
        Ok(Advance {
            solve,
            energy_correction: defect,
        })
    }

    fn counters(&self) -> SolverCounters {
        self.linear.counters()
    }

    fn timings(&self) -> LinearTimings {
        self.linear.timings()
    }

    fn factor_len(&self) -> usize {
        self.linear.factor_len()
    }

    fn multigrid_stats(&self) -> crate::MultigridStats {
        self.linear.multigrid_stats()
    }

    fn save_state(&self) -> IntegratorState {
        IntegratorState {
            previous: self.previous.clone(),
            linear: Some(self.linear.save_state()),
        }
    }

    fn restore_state(
        &mut self,
        state: &IntegratorState,
        pattern_id: u64,
    ) -> Result<(), RestoreError> {
        let Some(linear) = &state.linear else {
            return Err(RestoreError::NotThetaMethod);
        };
        self.linear.restore_state(linear, pattern_id)?;
        self.pattern = None;
        self.previous.clone_from(&state.previous);
        self.resumed = Some(pattern_id);
        Ok(())
    }
}
