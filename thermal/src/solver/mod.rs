//! The thermal solver: the state (temperatures, heat capacities), the
//! boundaries, and one integrator, advanced one step at a time on the
//! conductance graph handed in.
//!
//! C_i dT_i/dt = Σ_j H_ij (T_j − T_i) + Q_i/Δt + P_i  (DESIGN.md §3), with Q_i
//! the heat released into particle i over the step (energy, spread evenly
//! over the step) and P_i its share of an imposed flux.
//!
//! **Temperature-dependent properties** are evaluated at the start-of-step
//! temperatures T⁽ⁿ⁾ (a linearly implicit, "lagged" treatment): C_i = C_i(T_i⁽ⁿ⁾)
//! and H_ij scaled by k̄(T_i⁽ⁿ⁾, T_j⁽ⁿ⁾)/k̄₀, k̄ the harmonic mean. Each step is
//! then linear and SPD, the balance uses these C_i, and the scheme stays
//! unconditionally stable; the lag makes the time error first order in the
//! property variation (Crank–Nicolson stays second order only for constant
//! properties).
//!
//! Files: `state.rs` (the dynamic state, checkpoints and restore),
//! `step.rs` (one step: the properties at T⁽ⁿ⁾, the integrator, the
//! balance), this file (construction, boundaries, accessors).

mod state;
mod step;

use crate::error::{SetupError, ThermalError};
use crate::integrator::{ExplicitEuler, Integrator, IntegratorState, ThetaMethod};
use crate::linear::auto::AutoSolver;
use crate::linear::direct::DirectSolver;
use crate::linear::iterative::IterativeSolver;
use crate::linear::{LinearSolver, LinearTimings, SolverCounters};
use crate::material::ThermalMaterial;
use crate::report::LastStep;
use crate::setup::{
    Capacity, ImposedTemperature, IntegratorKind, LinearSolverKind, LinearSolverSettings,
    Preconditioner, ThermalSetup,
};
use crate::system::Unknowns;

struct Group {
    particles: Vec<u32>,
    value: f64,
}

/// Δt, θ and pattern of the last successful step (its temperatures and
/// conductances are kept in `last_old` and `last_conductance`).
#[derive(Clone, Copy)]
struct LastMeta {
    dt: f64,
    theta: f64,
    pattern_id: u64,
}

/// A copy of the solver's state to return to (a unit's failed sub-step).
#[derive(Default)]
pub(crate) struct Checkpoint {
    temperature: Vec<f64>,
    capacity: Vec<f64>,
    steps: usize,
    time: f64,
}

/// The dynamic state of a [`ThermalSolver`]: temperatures, heat capacities,
/// the imposed values, the last step (for the flows and the balance), the
/// counters and the integrator's state. The conductance graph belongs to the
/// caller (the unit saves it).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ThermalState {
    capacity: Vec<f64>,
    temperature: Vec<f64>,
    imposed: Vec<f64>,
    fluxes: Vec<f64>,
    k_factor: Vec<f64>,
    last_old: Vec<f64>,
    last_conductance: Vec<f64>,
    /// (Δt, θ) of the last step.
    last: Option<(f64, f64)>,
    steps: usize,
    time: f64,
    integrator: IntegratorState,
}

/// The particle-level heat solver.
pub struct ThermalSolver {
    dimension: usize,
    /// N: nodes 0..N are the particles, N.. the walls.
    particles: usize,
    materials: Vec<ThermalMaterial>,
    material: Vec<u32>,
    temperature_dependent: bool,
    base_capacity: Vec<f64>,
    capacity: Vec<f64>,
    temperature: Vec<f64>,
    imposed: Vec<Group>,
    fluxes: Vec<Group>,
    flux_power: Vec<f64>,
    unknowns: Unknowns,
    positions: Option<Vec<[f64; 3]>>,
    integrator: Box<dyn Integrator>,
    // Reused buffers.
    next: Vec<f64>,
    target: Vec<f64>,
    energy: Vec<f64>,
    conductance: Vec<f64>,
    k_factor: Vec<f64>,
    limit_buffer: Vec<f64>,
    balance_buffer: Vec<f64>,
    // The last successful step: T⁽ⁿ⁾ and the conductances it used.
    last_old: Vec<f64>,
    last_conductance: Vec<f64>,
    last: Option<LastMeta>,
    steps: usize,
    time: f64,
}

/// The linear solver the settings ask for.
pub fn linear_solver(settings: &LinearSolverSettings) -> Box<dyn LinearSolver> {
    match settings.kind {
        LinearSolverKind::Direct => Box::new(DirectSolver::new(
            settings.ordering,
            settings.max_factor_bytes,
        )),
        LinearSolverKind::Iterative if settings.preconditioner == Preconditioner::Auto => {
            Box::new(AutoSolver::iterative_only(settings))
        }
        LinearSolverKind::Iterative => Box::new(
            IterativeSolver::new(settings.tolerance, settings.max_iterations)
                .with_preconditioner(settings.preconditioner),
        ),
        LinearSolverKind::Auto => Box::new(AutoSolver::new(settings)),
    }
}

/// The integrator the setup asks for.
pub fn integrator(setup: &ThermalSetup) -> Box<dyn Integrator> {
    match setup.integrator {
        IntegratorKind::ExplicitEuler => Box::new(ExplicitEuler::new()),
        IntegratorKind::BackwardEuler => Box::new(
            ThetaMethod::backward_euler(linear_solver(&setup.solver))
                .with_warm_start(setup.solver.warm_start),
        ),
        IntegratorKind::CrankNicolson => Box::new(
            ThetaMethod::crank_nicolson(linear_solver(&setup.solver))
                .with_warm_start(setup.solver.warm_start),
        ),
    }
}

impl ThermalSolver {
    /// Validates `setup` and builds the solver with the integrator it names.
    pub fn new(setup: ThermalSetup) -> Result<Self, SetupError> {
        let integrator = integrator(&setup);
        ThermalSolver::with_integrator(setup, integrator)
    }

    /// As [`ThermalSolver::new`], with a caller's integrator (any type
    /// implementing [`Integrator`]); `setup.integrator` is then ignored.
    pub fn with_integrator(
        setup: ThermalSetup,
        integrator: Box<dyn Integrator>,
    ) -> Result<Self, SetupError> {
        setup.validate()?;
        let particles = setup.particle_count();
        // the graph's nodes: the particles, then the walls (held, no capacity)
        let n = setup.node_count();
        let mut material: Vec<u32> = if setup.material.is_empty() {
            vec![0; particles]
        } else {
            setup.material.iter().map(|&m| m as u32).collect()
        };
        material.resize(n, 0);
        let m = setup.acceleration;
        let mut base_capacity: Vec<f64> = match &setup.capacity {
            Capacity::HeatCapacity(c) => c.iter().map(|c| c / m).collect(),
            Capacity::Mass(mass) => mass
                .iter()
                .zip(&material)
                .map(|(x, &k)| x * setup.materials[k as usize].specific_heat.unwrap_or(0.0) / m)
                .collect(),
        };
        base_capacity.resize(n, 0.0);
        let mut temperature = setup.temperature.clone();
        temperature.extend(setup.walls.iter().map(|w| w.temperature));
        let mut imposed_flag = vec![false; n];
        let walls = setup
            .walls
            .iter()
            .enumerate()
            .map(|(w, wall)| ImposedTemperature {
                particles: vec![particles + w],
                temperature: wall.temperature,
            });
        let imposed: Vec<Group> = setup
            .imposed_temperature
            .iter()
            .cloned()
            .chain(walls)
            .map(|g| {
                for &i in &g.particles {
                    temperature[i] = g.temperature;
                    imposed_flag[i] = true;
                }
                Group {
                    particles: g.particles.iter().map(|&i| i as u32).collect(),
                    value: g.temperature,
                }
            })
            .collect();
        let fluxes: Vec<Group> = setup
            .imposed_flux
            .iter()
            .map(|g| Group {
                particles: g.particles.iter().map(|&i| i as u32).collect(),
                value: g.power,
            })
            .collect();
        let temperature_dependent = setup
            .materials
            .iter()
            .any(|m| m.temperature_dependence.is_some());
        let capacity = base_capacity
            .iter()
            .zip(&material)
            .zip(&temperature)
            .map(|((c, &m), &t)| c * setup.materials[m as usize].capacity_factor(t))
            .collect();
        let mut solver = ThermalSolver {
            dimension: setup.dimension,
            particles,
            materials: setup.materials,
            material,
            temperature_dependent,
            base_capacity,
            capacity,
            temperature,
            imposed,
            fluxes,
            flux_power: vec![0.0; n],
            unknowns: Unknowns::new(&imposed_flag),
            positions: setup.positions,
            integrator,
            next: vec![0.0; n],
            target: vec![0.0; n],
            energy: vec![0.0; n],
            conductance: Vec::new(),
            k_factor: vec![1.0; n],
            limit_buffer: Vec::new(),
            balance_buffer: Vec::new(),
            last_old: vec![0.0; n],
            last_conductance: Vec::new(),
            last: None,
            steps: 0,
            time: 0.0,
        };
        solver.update_flux_power();
        Ok(solver)
    }

    fn update_flux_power(&mut self) {
        self.flux_power.fill(0.0);
        for g in &self.fluxes {
            let share = g.value / g.particles.len() as f64;
            for &i in &g.particles {
                self.flux_power[i as usize] += share;
            }
        }
    }

    /// Number of particles N.
    pub fn particle_count(&self) -> usize {
        self.particles
    }

    /// Number of nodes of the graph: the N particles, then the walls
    /// ([`crate::setup::ThermalWall`]). The per-node slices (temperatures,
    /// capacities, flux powers) and the graph are over the nodes.
    pub fn node_count(&self) -> usize {
        self.temperature.len()
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Temperatures T_i (K) of every node (the particles' first).
    pub fn temperatures(&self) -> &[f64] {
        &self.temperature
    }

    /// Heat capacities C_i (J/K) at the current temperatures (the ones the
    /// next step uses).
    pub fn heat_capacities(&self) -> &[f64] {
        &self.capacity
    }

    /// Σ_i C_i T_i over every particle (J), with the current C_i.
    pub fn heat_content(&self) -> f64 {
        self.capacity
            .iter()
            .zip(&self.temperature)
            .map(|(c, t)| c * t)
            .sum()
    }

    /// Imposed flux power P_i of each particle (W).
    pub fn flux_powers(&self) -> &[f64] {
        &self.flux_power
    }

    /// What the last successful step used (`None` before the first step).
    pub fn last_step(&self) -> Option<LastStep<'_>> {
        self.last.map(|m| LastStep {
            dt: m.dt,
            theta: m.theta,
            pattern_id: m.pattern_id,
            conductance: &self.last_conductance,
            old: &self.last_old,
            new: &self.temperature,
        })
    }

    /// Sets the temperatures of the particles not held at an imposed one
    /// (`t` over every node; the imposed entries are ignored), and the
    /// heat capacities at them. For a state solved outside the integrator
    /// (the steady state of a thermal continuation); the next step starts
    /// from it. Refused, with nothing changed, for a wrong length or a
    /// temperature that is not finite and > 0.
    pub fn set_temperatures(&mut self, t: &[f64]) -> Result<(), ThermalError> {
        if t.len() != self.temperature.len() {
            return Err(ThermalError::invalid(
                "temperatures",
                format!(
                    "has {} entries for {} particles",
                    t.len(),
                    self.temperature.len()
                ),
            ));
        }
        let valid = |i: usize, v: f64| self.is_imposed(i) || (v.is_finite() && v > 0.0);
        if let Some((i, v)) = t.iter().enumerate().find(|&(i, &v)| !valid(i, v)) {
            return Err(ThermalError::invalid(
                format!("temperatures[{i}]"),
                format!("must be finite and > 0 K, got {v}"),
            ));
        }
        for (i, &v) in t.iter().enumerate() {
            if !self.is_imposed(i) {
                self.temperature[i] = v;
            }
            let m = &self.materials[self.material[i] as usize];
            self.capacity[i] = self.base_capacity[i] * m.capacity_factor(self.temperature[i]);
        }
        self.last = None;
        Ok(())
    }

    /// Whether particle `i` is held at an imposed temperature.
    pub fn is_imposed(&self, i: usize) -> bool {
        self.unknowns
            .free_index
            .get(i)
            .is_some_and(|&r| r == crate::system::NONE)
    }

    /// Steps taken and simulated time (s).
    pub fn progress(&self) -> (usize, f64) {
        (self.steps, self.time)
    }

    /// Imposed group `group`: its particles and its temperature now.
    pub fn imposed_group(&self, group: usize) -> Option<(&[u32], f64)> {
        self.imposed
            .get(group)
            .map(|g| (g.particles.as_slice(), g.value))
    }

    /// Changes the temperature of imposed group `group` (applies at the end of
    /// the next step; the step interpolates from the old value).
    pub fn set_imposed_temperature(
        &mut self,
        group: usize,
        value: f64,
    ) -> Result<(), ThermalError> {
        let count = self.imposed.len();
        let g = self.imposed.get_mut(group).ok_or_else(|| {
            ThermalError::invalid(
                format!("imposed_temperature[{group}]"),
                format!("no such group: there are {count}"),
            )
        })?;
        if !value.is_finite() {
            return Err(ThermalError::invalid(
                format!("imposed_temperature[{group}].temperature"),
                format!("must be finite, got {value}"),
            ));
        }
        g.value = value;
        Ok(())
    }

    /// Changes the power (W) of flux group `group`.
    pub fn set_flux_power(&mut self, group: usize, power: f64) -> Result<(), ThermalError> {
        let count = self.fluxes.len();
        let g = self.fluxes.get_mut(group).ok_or_else(|| {
            ThermalError::invalid(
                format!("imposed_flux[{group}]"),
                format!("no such group: there are {count}"),
            )
        })?;
        if !power.is_finite() {
            return Err(ThermalError::invalid(
                format!("imposed_flux[{group}].power"),
                format!("must be finite, got {power}"),
            ));
        }
        g.value = power;
        self.update_flux_power();
        Ok(())
    }

    /// Replaces the positions used by the geometric ordering at the next
    /// pattern change.
    pub fn set_positions(&mut self, positions: &[[f64; 3]]) -> Result<(), ThermalError> {
        if positions.len() != self.particles {
            return Err(ThermalError::invalid(
                "positions",
                format!(
                    "has {} entries for {} particles",
                    positions.len(),
                    self.particles
                ),
            ));
        }
        if let Some(i) = positions
            .iter()
            .position(|x| x.iter().any(|c| !c.is_finite()))
        {
            return Err(ThermalError::invalid(
                format!("positions[{i}]"),
                "must be finite",
            ));
        }
        self.positions = Some(positions.to_vec());
        Ok(())
    }

    /// Linear-solver counters (symbolic and numeric factorisations, CG iterations).
    pub fn counters(&self) -> SolverCounters {
        self.integrator.counters()
    }

    /// Linear-solver durations of the last step.
    pub fn timings(&self) -> LinearTimings {
        self.integrator.timings()
    }

    /// Entries of the Cholesky factor held (8 bytes each), 0 if none.
    pub fn factor_len(&self) -> usize {
        self.integrator.factor_len()
    }

    /// The multigrid hierarchy of the last step's solve (empty if none).
    pub fn multigrid_stats(&self) -> crate::MultigridStats {
        self.integrator.multigrid_stats()
    }
}
