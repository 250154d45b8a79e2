//! A coupled run: the mechanical and the thermal unit under the coupling
//! master (docs/coupling.md), built from a scene with a `[thermal]` section.
//!
//! Unit 0 is the mechanics, unit 1 the thermal solver. The wiring:
//! mechanics `heat`, `radius` and the pair list → thermal; thermal `T` →
//! mechanics (only when temperatures act on the mechanics: expansion or
//! softening). Everything crosses by value reference, as it would through the
//! C ABI.

use crate::output::trajectory::SeriesSpec;
use crate::scene::{CommunicationStep, ParticleSelection, Scene, SceneError};
use grit_coupling::{Connection, Master, SendUnit};
use grit_coupling::{Unit, Variable};
use grit_mechanical::description::MechanicalDescription;
use grit_mechanical::unit::MechanicalUnit;
use grit_mechanical::{MechanicalSolver, setup::Dimension};
use grit_thermal::description::ThermalDescription;
use grit_thermal::unit::ThermalUnit;
use grit_thermal::{Capacity, ImposedFlux, ImposedTemperature, ThermalSetup};
use serde_json::json;
use std::collections::HashMap;

/// The two units, the master, and the running totals the output reports.
pub struct Coupled {
    pub mechanics: MechanicalUnit,
    pub thermal: ThermalUnit,
    master: Master,
    ratio: u64,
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
    pub imposed_names: Vec<String>,
    /// Largest |balance residual| of a thermal step (J).
    pub worst_residual: f64,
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
    initial_heat_content: f64,
    heat_into: Vec<f64>,
    reservoir_heat: Vec<f64>,
    heat_handed_over: f64,
    flux_heat: f64,
    worst_residual: f64,
}

/// Particle ids (0-based, scene order) of a selection.
pub fn selection_ids(scene: &Scene, selection: &ParticleSelection) -> Vec<usize> {
    scene
        .setup
        .particles
        .iter()
        .enumerate()
        .filter(|(_, p)| match *selection {
            ParticleSelection::Solid(s) => p.solid == Some(s),
            ParticleSelection::Group(g) => p.group == g,
        })
        .map(|(i, _)| i)
        .collect()
}

/// The communication step in mechanical steps, n = h / Δt.
pub fn ratio(scene: &Scene, time_step: f64) -> Result<u64, String> {
    let Some(c) = &scene.coupling else {
        return Ok(1);
    };
    let n = match c.step {
        CommunicationStep::Ratio(n) => n,
        CommunicationStep::Step(h, line) => {
            let r = h / time_step;
            let n = r.round();
            let err = |message: String| {
                SceneError::new(&scene.source.file_name, line, "[coupling]", "step", message)
                    .to_string()
            };
            if !(n >= 1.0 && (r - n).abs() <= 1e-9 * n) {
                return Err(err(format!(
                    "h = {h:e} is not a whole multiple of the mechanical step Δt = {time_step:e} (h / Δt = {r})"
                )));
            }
            let n = n as u64;
            if !scene.output.every.is_multiple_of(n) {
                return Err(err(format!(
                    "h / Δt = {n} mechanical steps, but output.every = {} is not a multiple of it (frames are written between communication steps)",
                    scene.output.every
                )));
            }
            n
        }
    };
    Ok(n)
}

/// The two units of a coupled scene as plain data, built from the scene and
/// its mechanical solver (masses and positions); the same descriptions make
/// the in-process units and the exported ones (`grit fmu`). The GUIDs are
/// left empty; `grit fmu` sets them.
pub fn descriptions(
    scene: &Scene,
    solver: &MechanicalSolver,
    threads: usize,
) -> Result<(MechanicalDescription, ThermalDescription), String> {
    let t = scene
        .thermal
        .as_ref()
        .ok_or("the scene has no [thermal] section")?;
    let c = scene
        .coupling
        .as_ref()
        .ok_or("the scene has no [coupling] settings")?;
    let particles = &scene.setup.particles;
    let order = solver.index_of_id();
    let p = solver.particles();
    let mass: Vec<f64> = order.iter().map(|&i| p.mass[i as usize]).collect();
    let positions: Vec<[f64; 3]> = order
        .iter()
        .map(|&i| p.position[i as usize].into())
        .collect();
    let group_ids = |g: usize| selection_ids(scene, &ParticleSelection::Group(g));
    let setup = ThermalSetup {
        dimension: match scene.setup.dimension {
            Dimension::Two => 2,
            Dimension::Three => 3,
        },
        capacity: Capacity::Mass(mass),
        temperature: vec![t.initial_temperature; particles.len()],
        material: particles.iter().map(|p| p.material).collect(),
        materials: t.materials.clone(),
        positions: Some(positions),
        imposed_temperature: t
            .imposed
            .iter()
            .map(|g| ImposedTemperature {
                particles: group_ids(g.group),
                temperature: g.value,
            })
            .collect(),
        imposed_flux: t
            .flux
            .iter()
            .map(|g| ImposedFlux {
                particles: group_ids(g.group),
                power: g.value,
            })
            .collect(),
        integrator: t.integrator,
        solver: t.solver.clone(),
        conductance: t.conductance,
    };
    for (g, group) in t.imposed.iter().zip(&setup.imposed_temperature) {
        if group.particles.is_empty() {
            return Err(format!(
                "{}: [[thermal.imposed]] group \"{}\" has no particles",
                scene.source.file_name, g.name
            ));
        }
    }
    let capacity = c
        .pair_capacity
        .unwrap_or_else(|| MechanicalUnit::default_pair_capacity(solver));
    let u = &scene.units;
    let monitored: Vec<(String, Vec<usize>)> = t
        .monitor
        .iter()
        .map(|m| (m.name.clone(), selection_ids(scene, &m.selection)))
        .collect();
    Ok((
        MechanicalDescription {
            guid: String::new(),
            setup: scene.setup.clone(),
            pair_capacity: capacity,
            length: u.length.clone(),
            energy: u.energy.clone(),
            threads,
        },
        ThermalDescription {
            guid: String::new(),
            setup,
            pair_capacity: capacity,
            monitored,
            length: u.length.clone(),
            energy: u.energy.clone(),
            threads,
        },
    ))
}

/// Prints the warnings the units raised in the master's last steps on stderr,
/// one line each, `warning: ` + the unit's text (the thermal unit's one
/// warning at its first oscillating step, [`grit_thermal::OscillationTally::warning`]):
/// the same lines for in-process and loaded units.
pub fn print_warnings(master: &mut Master) {
    for w in master.take_warnings() {
        eprintln!("warning: {}", w.message);
    }
}

/// The connections of a coupled run, found by variable name in the two units'
/// variable lists (so they hold for in-process and loaded units alike):
/// mechanics `heat`, `radius`, `pair_count` + the pair blocks → thermal;
/// thermal `T` → mechanics when `two_way`.
pub fn wiring(
    mechanics: &[Variable],
    thermal: &[Variable],
    count: usize,
    capacity: usize,
    two_way: bool,
) -> Result<Vec<Connection>, String> {
    let index = |vars: &[Variable]| -> HashMap<String, u32> {
        vars.iter()
            .map(|v| (v.name.clone(), v.value_reference))
            .collect()
    };
    let (mi, ti) = (index(mechanics), index(thermal));
    // the reference of `first` and a check that `len` names follow it contiguously
    let block = |map: &HashMap<String, u32>, names: &[String], unit: &str| -> Result<u32, String> {
        let first = *map
            .get(&names[0])
            .ok_or_else(|| format!("the {unit} unit has no variable {}", names[0]))?;
        for (k, name) in names.iter().enumerate() {
            if map.get(name) != Some(&(first + k as u32)) {
                return Err(format!(
                    "the {unit} unit's {name} is not at value reference {} (the block of {} is not contiguous)",
                    first + k as u32,
                    names[0]
                ));
            }
        }
        Ok(first)
    };
    let per_particle =
        |name: &str| -> Vec<String> { (1..=count).map(|k| format!("{name}[{k}]")).collect() };
    let pairs: Vec<String> = std::iter::once("pair_count".to_string())
        .chain(
            ["pair_i", "pair_j", "pair_radius", "pair_length"]
                .iter()
                .flat_map(|b| (1..=capacity).map(move |k| format!("{b}[{k}]"))),
        )
        .collect();
    let link = |from: usize, to: usize, names: &[String]| -> Result<Connection, String> {
        let (fm, tm, fu, tu) = if from == 0 {
            (&mi, &ti, "mechanical", "thermal")
        } else {
            (&ti, &mi, "thermal", "mechanical")
        };
        Ok(Connection::block(
            from,
            block(fm, names, fu)?,
            to,
            block(tm, names, tu)?,
            names.len(),
        ))
    };
    let mut connections = vec![
        link(0, 1, &per_particle("heat"))?,
        link(0, 1, &per_particle("radius"))?,
        link(0, 1, &pairs)?,
    ];
    if two_way {
        connections.push(link(1, 0, &per_particle("T"))?);
    }
    Ok(connections)
}

impl Coupled {
    /// Builds both units and the master, and runs the initialisation.
    pub fn new(scene: &Scene, solver: MechanicalSolver) -> Result<Self, String> {
        let t = scene
            .thermal
            .as_ref()
            .ok_or("the scene has no [thermal] section")?;
        let c = scene
            .coupling
            .as_ref()
            .ok_or("the scene has no [coupling] settings")?;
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
        let thermal = therm
            .unit()
            .map_err(|e| format!("{}: [thermal]: {e}", scene.source.file_name))?;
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
        )
        .map_err(|e| e.to_string())?;
        let flux_power = t.flux.iter().map(|f| f.value).sum();
        let mut run = Coupled {
            initial_heat_content: thermal.heat_content(),
            heat_into: vec![0.0; t.monitor.len()],
            reservoir_heat: vec![0.0; t.imposed.len()],
            heat_handed_over: 0.0,
            flux_power,
            flux_heat: 0.0,
            monitor_names: t.monitor.iter().map(|m| m.name.clone()).collect(),
            imposed_names: t.imposed.iter().map(|g| g.name.clone()).collect(),
            worst_residual: 0.0,
            mechanics,
            thermal,
            master,
            ratio: n,
        };
        let start = run.mechanics.time();
        let mut units: [&mut dyn SendUnit; 2] = [&mut run.mechanics, &mut run.thermal];
        run.master
            .initialise(&mut units, start, None)
            .map_err(|e| e.to_string())?;
        Ok(run)
    }

    /// A copy of the run's dynamic state (see [`CoupledState`]).
    pub fn state(&self) -> Result<CoupledState, String> {
        Ok(CoupledState {
            mechanics: self.mechanics.save_state().map_err(|e| e.to_string())?,
            thermal: self.thermal.save_state().map_err(|e| e.to_string())?,
            master: self.master.progress(),
            initial_heat_content: self.initial_heat_content,
            heat_into: self.heat_into.clone(),
            reservoir_heat: self.reservoir_heat.clone(),
            heat_handed_over: self.heat_handed_over,
            flux_heat: self.flux_heat,
            worst_residual: self.worst_residual,
        })
    }

    /// Returns to `state`, taken from a run of the same scene.
    pub fn restore(&mut self, state: CoupledState) -> Result<(), String> {
        if state.heat_into.len() != self.heat_into.len()
            || state.reservoir_heat.len() != self.reservoir_heat.len()
        {
            return Err(
                "the state is of another coupled scene (monitored sets or imposed groups)".into(),
            );
        }
        let before = self.mechanics.save_state().map_err(|e| e.to_string())?;
        self.mechanics
            .restore_state(&state.mechanics)
            .map_err(|e| format!("mechanical unit: {e}"))?;
        if let Err(e) = self.thermal.restore_state(&state.thermal) {
            // nothing changed on a refusal
            let _ = self.mechanics.restore_state(&before);
            return Err(format!("thermal unit: {e}"));
        }
        self.master.restore_progress(state.master);
        self.initial_heat_content = state.initial_heat_content;
        self.heat_into = state.heat_into;
        self.reservoir_heat = state.reservoir_heat;
        self.heat_handed_over = state.heat_handed_over;
        self.flux_heat = state.flux_heat;
        self.worst_residual = state.worst_residual;
        Ok(())
    }

    /// Mechanical steps per communication step.
    pub fn ratio(&self) -> u64 {
        self.ratio
    }

    /// One communication step; the running totals are updated.
    pub fn advance(&mut self) -> Result<(), String> {
        // In the parallel scheme the thermal unit takes the heat of the step
        // before; what it takes now is the mechanics' last output.
        let handed_now: f64 = match self.master.scheme() {
            grit_coupling::Scheme::Parallel => self.mechanics.heat().iter().sum(),
            grit_coupling::Scheme::Sequential => 0.0,
        };
        let mut units: [&mut dyn SendUnit; 2] = [&mut self.mechanics, &mut self.thermal];
        self.master.do_step(&mut units).map_err(|e| e.to_string())?;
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
        print_warnings(&mut self.master);
        Ok(())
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

    /// Temperatures in id order (K).
    pub fn temperatures(&self) -> &[f64] {
        self.thermal.solver().temperatures()
    }
}

/// Output of a coupled run: series specs, values, labels and the summary.
impl Coupled {
    pub fn series_specs(&self, u: &crate::scene::Units) -> Vec<SeriesSpec> {
        let mut out = vec![
            spec(
                "thermal_energy",
                &u.energy,
                "heat stored since the start, sum of C_i (T_i - T_i0)",
                1,
            ),
            spec(
                "heat_handed_over",
                &u.energy,
                "mechanical dissipation handed to the thermal unit since the start",
                1,
            ),
            spec(
                "coupled_energy_balance",
                &u.energy,
                "kinetic + rotational + elastic + gravitational - driver work + heat stored + heat in transit + heat absorbed by imposed groups - imposed flux heat",
                1,
            ),
        ];
        if !self.monitor_names.is_empty() {
            out.push(spec(
                "heat_into",
                &u.energy,
                "heat conducted into each monitored set across its boundary since the start",
                self.monitor_names.len(),
            ));
        }
        if !self.imposed_names.is_empty() {
            out.push(spec(
                "reservoir_heat",
                &u.energy,
                "heat absorbed by each imposed-temperature group since the start",
                self.imposed_names.len(),
            ));
        }
        out
    }

    /// Column labels of the series of width > 1.
    pub fn series_labels(&self) -> Vec<(String, Vec<String>)> {
        let mut out = Vec::new();
        if self.monitor_names.len() > 1 {
            out.push(("heat_into".to_string(), self.monitor_names.clone()));
        }
        if self.imposed_names.len() > 1 {
            out.push(("reservoir_heat".to_string(), self.imposed_names.clone()));
        }
        out
    }

    /// Kinetic + rotational + elastic + gravitational − driver work + heat
    /// stored + heat in transit + heat absorbed by imposed groups − flux heat:
    /// constant up to the integration error of the mechanics.
    pub fn energy_balance(&self, e: &grit_mechanical::energy::Energies) -> f64 {
        e.kinetic + e.rotational + e.elastic + e.gravitational - e.driver_work
            + self.thermal_energy()
            + self.heat_in_transit()
            + self.reservoir_heat.iter().sum::<f64>()
            - self.flux_heat
    }

    pub fn series_values(&mut self) -> Vec<Vec<f64>> {
        let e = self.mechanics.solver_mut().energies();
        let mut out = vec![
            vec![self.thermal_energy()],
            vec![self.heat_handed_over],
            vec![self.energy_balance(&e)],
        ];
        if !self.monitor_names.is_empty() {
            out.push(self.heat_into.clone());
        }
        if !self.imposed_names.is_empty() {
            out.push(self.reservoir_heat.clone());
        }
        out
    }

    pub fn summary(&mut self, scene: &Scene) -> serde_json::Value {
        let e = self.mechanics.solver_mut().energies();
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
        let balance = self.energy_balance(&e);
        json!({
            "scheme": self.master.scheme().name(),
            "ratio": self.ratio,
            "communication_step": self.master.step(),
            "communication_steps": self.master.steps(),
            "integrator": t.map(|t| format!("{:?}", t.integrator)),
            "linear_solver": t.map(|t| format!("{:?}", t.solver.kind)),
            "pair_capacity": self.thermal.pair_capacity(),
            "pattern_changes": self.thermal.pattern_changes(),
            "solver_counters": format!("{counters:?}"),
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
            "units": { "temperature": "K", "energy": scene.units.energy },
        })
    }
}

fn spec(name: &str, units: &str, long: &str, width: usize) -> SeriesSpec {
    SeriesSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
        width,
    }
}

/// The temperature profile along an axis: B bins evenly over the particles'
/// initial extent; each holds the mean temperature of the particles whose
/// centre lies in it (NaN for an empty bin), particles outside go to the
/// end bins.
pub struct Profile {
    axis: usize,
    bins: usize,
    lower: f64,
    width: f64,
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
        }
    }

    pub fn series_specs(&self, u: &crate::scene::Units) -> Vec<SeriesSpec> {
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
        ]
    }

    /// (profile, bin centres); `temperature` in id order.
    pub fn series_values(&self, m: &MechanicalSolver, temperature: &[f64]) -> Vec<Vec<f64>> {
        let mut sum = vec![0.0; self.bins];
        let mut count = vec![0usize; self.bins];
        let p = m.particles();
        for (x, &id) in p.position.iter().zip(&p.id) {
            let k = ((x[self.axis] - self.lower) / self.width).floor();
            let k = (k.max(0.0) as usize).min(self.bins - 1);
            sum[k] += temperature[id as usize];
            count[k] += 1;
        }
        let mean = sum
            .iter()
            .zip(&count)
            .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
            .collect();
        let centres = (0..self.bins)
            .map(|k| self.lower + (k as f64 + 0.5) * self.width)
            .collect();
        vec![mean, centres]
    }
}
