//! A coupled run: the mechanical and the thermal unit under the coupling
//! master (docs/coupling.md), built from a scene with a `[thermal]` section.
//!
//! Unit 0 is the mechanics, unit 1 the thermal solver. The wiring:
//! mechanics `heat`, `radius` and the pair list → thermal; thermal `T` →
//! mechanics (only when temperatures act on the mechanics: expansion or
//! softening). Everything crosses by value reference, as it would through the
//! C ABI.

use grit_coupling::{Master, SendUnit, Unit};
use grit_mechanical::MechanicalSolver;
use grit_mechanical::energy::Energies;
use grit_mechanical::unit::MechanicalUnit;
use grit_thermal::unit::ThermalUnit;
use serde_json::json;

pub use super::continuation::SteadyOutcome;
use super::continuation::{Continuation, SteadySolution};
use super::error::EngineError;
use super::units::{descriptions, ratio, selection_ids, take_warnings, wiring};
use crate::probes::Thermal;
use crate::scene::{Keyword, Scene};

/// The two units, the master, and the running totals the output reports.
pub struct Coupled {
    pub mechanics: MechanicalUnit,
    pub thermal: ThermalUnit,
    master: Master,
    ratio: u64,
    /// The scene's communication step n (a stage may set another).
    scene_ratio: u64,
    /// Communication steps before the master's last change of step (a
    /// stage's coupling).
    steps_before: u64,
    /// Σ C_i T_i at the start (J).
    initial_heat_content: f64,
    /// Heat conducted into each monitored set since the start.
    pub heat_into: Vec<f64>,
    /// Heat absorbed by each imposed group since the start.
    pub reservoir_heat: Vec<f64>,
    /// Heat handed from the mechanics to the thermal unit since the start.
    pub heat_handed_over: f64,
    /// Imposed flux power (W, all groups) and its energy since the start.
    flux_power: f64,
    pub flux_heat: f64,
    pub monitor_names: Vec<String>,
    /// The thermal unit's imposed groups: `[[thermal.imposed]]`, then the
    /// walls held at a temperature ("wall <name>").
    pub imposed_names: Vec<String>,
    /// Their scene temperatures (K), which a stage may change while it lasts.
    imposed_values: Vec<f64>,
    /// Largest |balance residual| of a thermal step (J).
    pub worst_residual: f64,
    /// The thermal continuation, when the scene asks for one.
    continuation: Option<Continuation>,
    /// The friction coefficient the continuation's criterion follows.
    friction: Option<crate::scene::Friction>,
    /// The steady state, once solved.
    steady: Option<SteadySolution>,
}

/// What a coupled run carries between communication steps: both units'
/// states ([`Unit::save_state`]), the master's progress and the running
/// totals (the heat in transit of the parallel scheme is the mechanical
/// unit's `heat` output, inside its state).
#[derive(serde::Serialize, serde::Deserialize)]
pub struct CoupledState {
    mechanics: Vec<u8>,
    thermal: Vec<u8>,
    master: (f64, u64),
    /// Communication steps before the master's last change of step.
    #[serde(default)]
    steps_before: u64,
    initial_heat_content: f64,
    heat_into: Vec<f64>,
    reservoir_heat: Vec<f64>,
    heat_handed_over: f64,
    flux_heat: f64,
    worst_residual: f64,
    #[serde(default)]
    continuation: Option<Continuation>,
}

impl Coupled {
    /// Builds both units and the master, and runs the initialisation.
    pub fn new(scene: &Scene, solver: MechanicalSolver) -> Result<Self, EngineError> {
        let t = scene.thermal.as_ref().ok_or(EngineError::NotCoupled {
            section: "[thermal] section",
        })?;
        let c = scene.coupling.as_ref().ok_or(EngineError::NotCoupled {
            section: "[coupling] settings",
        })?;
        let n = ratio(scene, solver.time_step())?;
        let (mech, therm) = descriptions(scene, &solver, 1)?;
        // the in-process unit wraps the solver already built; the exported
        // one builds the same solver from `mech.setup`
        let mechanics = MechanicalUnit::with_pair_capacity(
            solver,
            &mech.length,
            &mech.energy,
            mech.pair_capacity,
        );
        if let (Some(pairs), Some(given)) = (mechanics.pair_overflow(), c.pair_capacity) {
            return Err(scene
                .source
                .coupling_error(
                    "pair_capacity",
                    &format!(
                        "the conduction pair list holds {pairs} pairs at the start, more than pair_capacity = {given}: raise it (or leave it out: the default makes room)"
                    ),
                )
                .into());
        }
        let thermal = therm.unit().map_err(|e| scene.source.locate_thermal(&e))?;
        let connections = wiring(
            mechanics.variables(),
            thermal.variables(),
            scene.setup.particles.len(),
            mech.pair_capacity,
            t.two_way(),
        )?;
        let h = n as f64 * mechanics.solver().time_step();
        let master = Master::new(
            vec!["mechanical".into(), "thermal".into()],
            c.scheme,
            h,
            connections,
        )?;
        let flux_power = t.flux.iter().map(|f| f.value).sum();
        let imposed_values = (0..thermal.reservoir_heat().len())
            .filter_map(|k| thermal.solver().imposed_group(k).map(|g| g.1))
            .collect();
        let mut run = Coupled {
            imposed_values,
            initial_heat_content: thermal.heat_content(),
            heat_into: vec![0.0; t.monitor.len()],
            reservoir_heat: vec![0.0; thermal.reservoir_heat().len()],
            heat_handed_over: 0.0,
            flux_power,
            flux_heat: 0.0,
            monitor_names: t.monitor.iter().map(|m| m.name.clone()).collect(),
            imposed_names: t
                .imposed
                .iter()
                .map(|g| g.name.clone())
                .chain(thermal.wall_names().iter().map(|w| format!("wall {w}")))
                .collect(),
            worst_residual: 0.0,
            continuation: t
                .continuation
                .map(|s| Continuation::new(s, scene.setup.particles.len())),
            friction: scene.output.friction.clone(),
            steady: None,
            mechanics,
            thermal,
            master,
            ratio: n,
            scene_ratio: n,
            steps_before: 0,
        };
        let start = run.mechanics.time();
        let mut units: [&mut dyn SendUnit; 2] = [&mut run.mechanics, &mut run.thermal];
        run.master.initialise(&mut units, start, None)?;
        Ok(run)
    }

    /// A copy of the run's dynamic state (see [`CoupledState`]).
    pub fn state(&self) -> Result<CoupledState, EngineError> {
        Ok(CoupledState {
            mechanics: self.mechanics.save_state()?,
            thermal: self.thermal.save_state()?,
            master: self.master.progress(),
            steps_before: self.steps_before,
            initial_heat_content: self.initial_heat_content,
            heat_into: self.heat_into.clone(),
            reservoir_heat: self.reservoir_heat.clone(),
            heat_handed_over: self.heat_handed_over,
            flux_heat: self.flux_heat,
            worst_residual: self.worst_residual,
            continuation: self.continuation.clone(),
        })
    }

    /// Returns to `state`, taken from a run of the same scene.
    pub fn restore(&mut self, state: CoupledState) -> Result<(), EngineError> {
        if state.heat_into.len() != self.heat_into.len()
            || state.reservoir_heat.len() != self.reservoir_heat.len()
        {
            return Err(EngineError::OtherCoupledScene);
        }
        let before = self.mechanics.save_state()?;
        self.mechanics
            .restore_state(&state.mechanics)
            .map_err(|source| EngineError::Restore {
                unit: "mechanical",
                source,
            })?;
        if let Err(source) = self.thermal.restore_state(&state.thermal) {
            // nothing changed on a refusal
            let _ = self.mechanics.restore_state(&before);
            return Err(EngineError::Restore {
                unit: "thermal",
                source,
            });
        }
        self.master.restore_progress(state.master);
        self.steps_before = state.steps_before;
        self.initial_heat_content = state.initial_heat_content;
        self.heat_into = state.heat_into;
        self.reservoir_heat = state.reservoir_heat;
        self.heat_handed_over = state.heat_handed_over;
        self.flux_heat = state.flux_heat;
        self.worst_residual = state.worst_residual;
        if self.continuation.is_some() {
            self.continuation = state.continuation;
        }
        Ok(())
    }

    /// The thermal side of `stage`: its imposed temperatures, flux powers
    /// and communication step where it sets them, else the scene's (`t`);
    /// `resumed`: the units were restored from a state taken in it.
    pub fn enter_stage(
        &mut self,
        t: &crate::scene::ThermalScene,
        stage: &crate::scene::Stage,
        resumed: bool,
    ) -> Result<(), EngineError> {
        self.set_thermal_values(t, stage)?;
        self.set_ratio(stage.ratio.unwrap_or(self.scene_ratio), resumed)
    }

    /// The imposed temperatures and flux powers during `stage`.
    fn set_thermal_values(
        &mut self,
        t: &crate::scene::ThermalScene,
        stage: &crate::scene::Stage,
    ) -> Result<(), EngineError> {
        let unit = EngineError::StageThermal;
        // the stage's value of entry k, else the scene's
        let value = |set: &[(usize, f64)], k: usize, scene: f64| {
            set.iter().find(|(i, _)| *i == k).map_or(scene, |&(_, v)| v)
        };
        // the imposed groups, then the walls held at a temperature
        for k in 0..self.imposed_values.len() {
            let v = value(&stage.imposed, k, self.imposed_values[k]);
            // the held particles' own heat C_i (T − T_i) comes from their
            // reservoir: booked as heat it gave (a stage that changes nothing
            // books nothing, nor does the re-entry of a restored run)
            let solver = self.thermal.solver();
            if let Some((particles, old)) = solver.imposed_group(k)
                && old != v
            {
                let (c, t) = (solver.heat_capacities(), solver.temperatures());
                let given: f64 = particles
                    .iter()
                    .map(|&i| c[i as usize] * (v - t[i as usize]))
                    .sum();
                self.reservoir_heat[k] -= given;
            }
            self.thermal.set_imposed_temperature(k, v).map_err(unit)?;
        }
        let mut total = 0.0;
        for (k, g) in t.flux.iter().enumerate() {
            let v = value(&stage.flux, k, g.value);
            self.thermal.set_flux_power(k, v).map_err(unit)?;
            total += v;
        }
        self.flux_power = total;
        Ok(())
    }

    /// n mechanical steps per communication step from now on (a stage's
    /// coupling); `resumed`: the master's progress was restored under it.
    fn set_ratio(&mut self, n: u64, resumed: bool) -> Result<(), EngineError> {
        let h = n as f64 * self.mechanics.solver().time_step();
        if h != self.master.step() && !resumed {
            self.steps_before += self.master.steps();
        }
        self.master.set_step(h, resumed)?;
        self.ratio = n;
        Ok(())
    }

    /// Mechanical steps per communication step.
    pub fn ratio(&self) -> u64 {
        self.ratio
    }

    /// One communication step; the running totals are updated.
    pub fn advance(&mut self) -> Result<(), EngineError> {
        // In the parallel scheme the thermal unit takes the heat of the step
        // before; what it takes now is the mechanics' last output.
        let handed_now: f64 = match self.master.scheme() {
            grit_coupling::Scheme::Parallel => self.mechanics.heat().iter().sum(),
            grit_coupling::Scheme::Sequential => 0.0,
        };
        let mut units: [&mut dyn SendUnit; 2] = [&mut self.mechanics, &mut self.thermal];
        self.master.do_step(&mut units)?;
        self.heat_handed_over += match self.master.scheme() {
            grit_coupling::Scheme::Parallel => handed_now,
            grit_coupling::Scheme::Sequential => self.mechanics.heat().iter().sum(),
        };
        for (total, &q) in self.heat_into.iter_mut().zip(self.thermal.set_heat_in()) {
            *total += q;
        }
        for (total, &q) in self
            .reservoir_heat
            .iter_mut()
            .zip(self.thermal.reservoir_heat())
        {
            *total += q;
        }
        self.flux_heat += self.flux_power * self.master.step();
        self.worst_residual = self
            .worst_residual
            .max(self.thermal.balance_residual().abs());
        if let Some(c) = &mut self.continuation {
            let mu = self
                .friction
                .as_ref()
                .map(|f| crate::probes::friction::coefficient(self.mechanics.solver(), f));
            let g = self.thermal.graph();
            c.record(
                self.master.step(),
                self.mechanics.heat(),
                (g.pattern_id(), g.pairs(), g.conductances()),
                mu,
            );
        }
        Ok(())
    }

    /// Whether the continuation's criterion holds: its steady state is to
    /// be solved.
    pub fn continuation_ready(&self) -> bool {
        self.continuation
            .as_ref()
            .is_some_and(Continuation::is_steady)
    }

    /// Solves the steady state of the continuation and sets the thermal
    /// unit's temperatures to it (particles with no path to an imposed
    /// temperature keep theirs). On a two-way scene (expansion, softening)
    /// the mechanics then runs on with those temperatures until it is steady
    /// again, and the solves repeat until two in a row differ by at most
    /// ε × the largest rise: a fixed point of mechanics ↔ thermal.
    pub fn solve_steady(&mut self, scene: &Scene) -> Result<SteadyOutcome, EngineError> {
        let unit_error = |e: grit_thermal::ThermalError| EngineError::ThermalUnit {
            file: scene.source.file_name.clone(),
            message: format!("thermal continuation: {e}"),
        };
        let (Some(c), Some(t)) = (&self.continuation, scene.thermal.as_ref()) else {
            return Ok(SteadyOutcome::Done {
                floating: 0,
                solves: 0,
            });
        };
        let solver = self.thermal.solver();
        let n = solver.node_count();
        let temps = solver.temperatures();
        let imposed: Vec<Option<f64>> = (0..n)
            .map(|i| solver.is_imposed(i).then(|| temps[i]))
            .collect();
        let monitored: Vec<Vec<usize>> = t
            .monitor
            .iter()
            .map(|m| selection_ids(scene, &m.selection))
            .collect();
        let groups: Vec<Vec<usize>> = t
            .imposed
            .iter()
            .map(|g| selection_ids(scene, &crate::scene::ParticleSelection::Group(g.group)))
            .chain((solver.particle_count()..n).map(|w| vec![w]))
            .collect();
        let flux = solver.flux_powers();
        let Some(solved) = c.solve(&imposed, flux, &monitored, &groups, solver.dimension()) else {
            return Ok(SteadyOutcome::Done {
                floating: 0,
                solves: 0,
            });
        };
        let s = solved.map_err(unit_error)?;
        let merged: Vec<f64> = s
            .state
            .temperature
            .iter()
            .zip(temps)
            .map(|(&steady, &now)| if steady.is_nan() { now } else { steady })
            .collect();
        self.thermal.set_temperatures(&merged).map_err(unit_error)?;
        let floating = s.state.floating_count();
        self.steady = Some(s);
        // the fixed point follows the sets' means: single third-body discs
        // follow their window's sources, which fluctuate window to window
        let sets = if monitored.is_empty() {
            vec![(0..n).filter(|&i| imposed[i].is_none()).collect()]
        } else {
            monitored
        };
        let means: Vec<f64> = sets
            .iter()
            .map(|s: &Vec<usize>| s.iter().map(|&i| merged[i]).sum::<f64>() / s.len().max(1) as f64)
            .collect();
        let time = self.mechanics.time();
        let Some(c) = self.continuation.as_mut() else {
            return Ok(SteadyOutcome::Done {
                floating,
                solves: 0,
            });
        };
        let record = c.record_solve(time, &means, t.initial_temperature);
        Ok(c.outcome(record, t.two_way(), floating))
    }

    /// The continuation's state: its windows and drift (None without one).
    pub fn continuation(&self) -> Option<&Continuation> {
        self.continuation.as_ref()
    }

    /// The texts of the warnings the units raised since the last call.
    pub fn take_warnings(&mut self) -> Vec<String> {
        take_warnings(&mut self.master)
    }

    /// Σ C_i T_i − its initial value: the heat stored since the start (J).
    pub fn thermal_energy(&self) -> f64 {
        self.thermal.heat_content() - self.initial_heat_content
    }

    /// Heat dissipated by the mechanics and not yet taken by the thermal unit
    /// (the last step's, in the parallel scheme; 0 in the sequential one).
    pub fn heat_in_transit(&self) -> f64 {
        match self.master.scheme() {
            grit_coupling::Scheme::Parallel => self.mechanics.heat().iter().sum(),
            grit_coupling::Scheme::Sequential => 0.0,
        }
    }

    /// The particles' temperatures in id order (K; the walls' nodes left out).
    pub fn temperatures(&self) -> &[f64] {
        let s = self.thermal.solver();
        &s.temperatures()[..s.particle_count()]
    }
}

/// What a coupled run shows: the probes' view and the summary's `thermal` section.
impl Coupled {
    /// The thermal side of the run as the probes read it (`e`: the
    /// mechanics' energies now).
    pub fn thermal_view(&self, e: &Energies) -> Thermal<'_> {
        Thermal {
            temperatures: self.temperatures(),
            capacities: &self.thermal.solver().heat_capacities()[..self.temperatures().len()],
            thermal_energy: self.thermal_energy(),
            heat_handed_over: self.heat_handed_over,
            energy_balance: self.energy_balance(e),
            heat_into: &self.heat_into,
            monitor_names: &self.monitor_names,
            reservoir_heat: &self.reservoir_heat,
            imposed_names: &self.imposed_names,
        }
    }

    /// Kinetic + rotational + elastic + gravitational − driver work + heat
    /// stored + heat in transit + heat absorbed by imposed groups − flux heat,
    /// plus the background damping (lost, not heat): constant up to the
    /// integration error of the mechanics.
    pub fn energy_balance(&self, e: &grit_mechanical::energy::Energies) -> f64 {
        e.kinetic + e.rotational + e.elastic + e.gravitational - e.driver_work
            + self.thermal_energy()
            + self.heat_in_transit()
            + self.reservoir_heat.iter().sum::<f64>()
            - self.flux_heat
            + e.dissipated.background
    }

    /// The summary's `thermal` section (`e`: the mechanics' energies now).
    pub fn summary(&self, scene: &Scene, e: &Energies) -> serde_json::Value {
        let t = scene.thermal.as_ref();
        let temps = self.temperatures();
        let (lo, hi) = temps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let into_total: f64 = self.heat_into.iter().map(|q| q.max(0.0)).sum();
        let partition: serde_json::Map<String, serde_json::Value> = self
            .monitor_names
            .iter()
            .zip(&self.heat_into)
            .map(|(name, &q)| {
                let share = if into_total > 0.0 {
                    q / into_total
                } else {
                    0.0
                };
                (name.clone(), json!({ "heat_in": q, "share": share }))
            })
            .collect();
        let reservoirs: serde_json::Map<String, serde_json::Value> = self
            .imposed_names
            .iter()
            .zip(&self.reservoir_heat)
            .map(|(name, &q)| (name.clone(), json!(q)))
            .collect();
        let counters = self.thermal.solver().counters();
        let balance = self.energy_balance(e);
        let m = t.map_or(1.0, |t| t.acceleration);
        let r = t.map_or(1.0, |t| t.conduction_acceleration);
        let time = self.mechanics.time();
        json!({
            "acceleration": m,
            "conduction_acceleration": r,
            "mechanical_time": time,
            "thermal_time": m * time,
            "process_time": m * r * time,
            "scheme": self.master.scheme().keyword(),
            "ratio": self.ratio,
            "communication_step": self.master.step(),
            "communication_steps": self.steps_before + self.master.steps(),
            "integrator": t.map(|t| t.integrator.keyword()),
            "linear_solver": t.map(|t| t.solver.kind.keyword()),
            "pair_capacity": self.thermal.pair_capacity(),
            "pattern_changes": self.thermal.pattern_changes(),
            "solver_counters": counters,
            "temperature": { "min": lo, "max": hi },
            "heat_handed_over": self.heat_handed_over,
            "heat_in_transit": self.heat_in_transit(),
            "dissipated": e.dissipated.total(),
            "thermal_energy": self.thermal_energy(),
            "flux_heat": self.flux_heat,
            "heat_into": partition,
            "reservoir_heat": reservoirs,
            "largest_step_residual": self.worst_residual,
            "maximum_principle": json!(self.thermal.oscillation()),
            "energy_balance": balance,
            "continuation": self.continuation.as_ref().map(|c| c.summary(
                self.steady.as_ref(),
                &self.monitor_names,
                &self.imposed_names,
            )),
            "units": {
                "temperature": "K",
                "energy": scene.units.energy,
                "power": scene.units.power,
                "time": scene.units.time,
                "note": "temperatures are at thermal_time; energies and heat flows are over mechanical_time (over thermal_time they are acceleration × these)",
            },
        })
    }
}
