//! The units of a coupled scene as plain data: the particle selections, the
//! communication step, the two units' descriptions (the same for the
//! in-process units, the exported FMUs and `--units shared`) and the wiring
//! between them, found by variable name.

use std::collections::HashMap;

use grit_coupling::{Connection, Master, Variable};
use grit_mechanical::description::MechanicalDescription;
use grit_mechanical::unit::MechanicalUnit;
use grit_mechanical::{MechanicalSolver, setup::Dimension};
use grit_thermal::description::ThermalDescription;
use grit_thermal::{Capacity, ImposedFlux, ImposedTemperature, ThermalSetup, ThermalWall};

use super::error::EngineError;
use crate::scene::{CommunicationStep, ParticleSelection, Scene, SceneError};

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
pub fn ratio(scene: &Scene, time_step: f64) -> Result<u64, SceneError> {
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
) -> Result<(MechanicalDescription, ThermalDescription), EngineError> {
    let t = scene.thermal.as_ref().ok_or(EngineError::NotCoupled {
        section: "[thermal] section",
    })?;
    let c = scene.coupling.as_ref().ok_or(EngineError::NotCoupled {
        section: "[coupling] settings",
    })?;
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
                particles: group_ids(g.group)
                    .into_iter()
                    .filter(|&i| g.contains(particles[i].position.into()))
                    .collect(),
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
        walls: scene
            .setup
            .walls
            .iter()
            .filter_map(|w| {
                w.temperature.map(|temperature| ThermalWall {
                    name: w.name.clone(),
                    temperature,
                })
            })
            .collect(),
        integrator: t.integrator,
        solver: t.solver.clone(),
        conductance: t.conductance,
        acceleration: t.acceleration,
        conduction_acceleration: t.conduction_acceleration,
    };
    for (g, group) in t.imposed.iter().zip(&setup.imposed_temperature) {
        if group.particles.is_empty() {
            return Err(EngineError::EmptyImposedGroup {
                file: scene.source.file_name.clone(),
                group: g.name.clone(),
            });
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

/// The texts of the warnings the units raised in the master's last steps
/// (the thermal unit's one warning at its first oscillating step,
/// [`grit_thermal::OscillationTally::warning`]): the same for in-process and
/// loaded units.
pub fn take_warnings(master: &mut Master) -> Vec<String> {
    master
        .take_warnings()
        .into_iter()
        .map(|w| w.message)
        .collect()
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
) -> Result<Vec<Connection>, EngineError> {
    let index = |vars: &[Variable]| -> HashMap<String, u32> {
        vars.iter()
            .map(|v| (v.name.clone(), v.value_reference))
            .collect()
    };
    let (mi, ti) = (index(mechanics), index(thermal));
    // the reference of `first` and a check that `len` names follow it contiguously
    let block = |map: &HashMap<String, u32>,
                 names: &[String],
                 unit: &'static str|
     -> Result<u32, EngineError> {
        let first = *map.get(&names[0]).ok_or_else(|| EngineError::NoVariable {
            unit,
            name: names[0].clone(),
        })?;
        for (k, name) in names.iter().enumerate() {
            if map.get(name) != Some(&(first + k as u32)) {
                return Err(EngineError::NotContiguous {
                    unit,
                    name: name.clone(),
                    reference: first + k as u32,
                    first: names[0].clone(),
                });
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
    let link = |from: usize, to: usize, names: &[String]| -> Result<Connection, EngineError> {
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
