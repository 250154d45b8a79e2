//! The units of a coupled scene as plain data: the particle selections, the
//! communication step, the two units' descriptions (the same for the
//! in-process units, the exported FMUs and `--units shared`) and the wiring
//! between them, found by variable name.

use grit_coupling::{Connection, Master, Variables};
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
/// variable tables (so they hold for in-process and loaded units alike):
/// mechanics `heat`, `radius`, `pair_count` + the pair blocks → thermal;
/// thermal `T` → mechanics when `two_way`.
pub fn wiring(
    mechanics: &Variables,
    thermal: &Variables,
    count: usize,
    capacity: usize,
    two_way: bool,
) -> Result<Vec<Connection>, EngineError> {
    let pairs: [(&str, Option<usize>); 5] = [
        ("pair_count", None),
        ("pair_i", Some(capacity)),
        ("pair_j", Some(capacity)),
        ("pair_radius", Some(capacity)),
        ("pair_length", Some(capacity)),
    ];
    let link = |from: usize,
                to: usize,
                segments: &[(&str, Option<usize>)]|
     -> Result<Connection, EngineError> {
        let (fv, tv, fu, tu) = if from == 0 {
            (mechanics, thermal, "mechanical", "thermal")
        } else {
            (thermal, mechanics, "thermal", "mechanical")
        };
        let len = segments.iter().map(|&(_, c)| c.unwrap_or(1)).sum();
        Ok(Connection::block(
            from,
            contiguous_block(fv, segments, fu)?,
            to,
            contiguous_block(tv, segments, tu)?,
            len,
        ))
    };
    let per_particle = |name| [(name, Some(count))];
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

/// The value reference of the first variable of `segments` (each the scalar
/// `name` for `(name, None)`, or `name[1]`…`name[c]` for `(name, Some(c))`),
/// after checking that they follow it contiguously: O(blocks) per block
/// met, O(1) per variable.
fn contiguous_block(
    vars: &Variables,
    segments: &[(&str, Option<usize>)],
    unit: &'static str,
) -> Result<u32, EngineError> {
    let name_of = |name: &str, count: Option<usize>, k: usize| match count {
        None => name.to_string(),
        Some(_) => format!("{name}[{k}]"),
    };
    let (first_name, first_count) = segments.first().copied().unwrap_or(("", None));
    let no_variable = || EngineError::NoVariable {
        unit,
        name: name_of(first_name, first_count, 1),
    };
    let mut first: Option<u32> = None;
    let mut offset = 0u32;
    for &(name, count) in segments {
        let found: Box<dyn Iterator<Item = Option<u32>>> = match count {
            None => Box::new(std::iter::once(
                vars.find(name).map(|v| v.value_reference()),
            )),
            Some(c) => Box::new(
                vars.array(name)
                    .map(|v| Some(v.value_reference()))
                    .chain(std::iter::repeat(None))
                    .take(c),
            ),
        };
        for (k, reference) in found.enumerate() {
            match first {
                None => first = Some(reference.ok_or_else(no_variable)?),
                Some(f) => {
                    let expected = f.saturating_add(offset);
                    if reference != Some(expected) {
                        return Err(EngineError::NotContiguous {
                            unit,
                            name: name_of(name, count, k + 1),
                            reference: expected,
                            first: name_of(first_name, first_count, 1),
                        });
                    }
                }
            }
            offset += 1;
        }
    }
    first.ok_or_else(no_variable)
}
