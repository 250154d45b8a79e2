//! `grit run SCENE --units shared`: the scene's units exported as FMI 2.0
//! shared libraries (unpacked FMUs written next to the output), loaded with
//! libloading and driven by the same master, through the C ABI only.
//!
//! Everything the run writes crosses the FMI boundary as `fmi2Real` values:
//! positions, velocities, forces and radii from the mechanical unit,
//! temperatures and the heat content from the thermal one. The trajectory
//! holds those (and no energies, group forces or joint counts, which the
//! units do not export); a test checks that they are bit-identical to an
//! in-process run of the same scene.

use std::path::{Path, PathBuf};
use std::time::Instant;

use grit_coupling::fmi2::import::SharedUnit;
use grit_coupling::{Master, MasterError, Scheme, SendUnit, Unit, UnitError};
use grit_thermal::OscillationTally;
use serde_json::{Value, json};

use super::error::EngineError;
use super::fmu::{self, FmuError};
use super::monitor::Monitor;
use super::units::{self, take_warnings, wiring};
use crate::output::trajectory::{
    FieldSpec, Frame, OutputError, SeriesSpec, TrajectoryHeader, TrajectoryWriter,
    Units as OutUnits,
};
use crate::scene::{Scene, SceneError};

/// Why a run through the shared libraries stopped.
#[derive(Debug, thiserror::Error)]
pub enum SharedError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Fmu(#[from] FmuError),
    #[error(transparent)]
    Master(#[from] MasterError),
    #[error(transparent)]
    Unit(#[from] UnitError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(
        "{}: --units shared stops by end_time or steps only: broken_bonds, detached and [[stop.when]] need the in-process solver",
        path.display()
    )]
    StopCondition { path: PathBuf },
    #[error(
        "{}: --units shared runs one stage: [[stage]] needs the in-process solver (it changes drivers and imposed values between steps)",
        path.display()
    )]
    Stages { path: PathBuf },
    #[error(
        "{}: --units shared has no thermal continuation (the steady solve runs in process): drop continuation_window, or run without --units shared",
        path.display()
    )]
    Continuation { path: PathBuf },
    #[error(transparent)]
    Path(#[from] crate::paths::PathError),
    /// A unit's library could not be loaded.
    #[error(transparent)]
    Load(grit_coupling::fmi2::import::LoadError),
    #[error("the unit has no variable {name}")]
    NoVariable { name: String },
    #[error("the unit has fewer than {count} variables {name}[k]")]
    ShortBlock { count: usize, name: String },
    #[error("the maximum_principle outputs")]
    MaximumPrinciple,
    #[error("the mechanical unit has no pair list")]
    NoPairList,
    #[error("{}: cannot write the summary", path.display())]
    Summary {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write the summary")]
    SummaryJson(#[from] serde_json::Error),
}

fn io<'a>(doing: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> SharedError + 'a {
    move |e| SharedError::Path(crate::paths::PathError::new(doing, path, &e))
}

/// Value references of `name[1..=count]`, found by name.
fn block(unit: &SharedUnit, name: &str, count: usize) -> Result<Vec<u32>, SharedError> {
    let refs: Vec<u32> = unit
        .variables()
        .array(name)
        .take(count)
        .map(|v| v.value_reference())
        .collect();
    if refs.is_empty() && count > 0 {
        return Err(SharedError::NoVariable {
            name: format!("{name}[1]"),
        });
    }
    if refs.len() != count {
        return Err(SharedError::ShortBlock {
            count,
            name: name.to_string(),
        });
    }
    Ok(refs)
}

fn scalar(unit: &SharedUnit, name: &str) -> Result<u32, SharedError> {
    unit.variables()
        .find(name)
        .map(|v| v.value_reference())
        .ok_or_else(|| SharedError::NoVariable {
            name: name.to_string(),
        })
}

fn get(unit: &SharedUnit, refs: &[u32]) -> Result<Vec<f64>, SharedError> {
    let mut v = vec![0.0; refs.len()];
    unit.get_real(refs, &mut v)?;
    Ok(v)
}

/// The three blocks `refs` (x, y, z) as vectors.
fn vectors(unit: &SharedUnit, refs: &[Vec<u32>]) -> Result<Vec<[f64; 3]>, SharedError> {
    let (a, b, c) = (
        get(unit, &refs[0])?,
        get(unit, &refs[1])?,
        get(unit, &refs[2])?,
    );
    Ok((0..a.len()).map(|i| [a[i], b[i], c[i]]).collect())
}

fn lend(units: &mut [SharedUnit]) -> Vec<&mut dyn SendUnit> {
    units.iter_mut().map(|u| u as &mut dyn SendUnit).collect()
}

/// P of the mechanical unit: the length of its `pair_i` block.
fn packages_capacity(mech: &SharedUnit) -> Result<usize, SharedError> {
    let count = mech.variables().array("pair_i").count();
    if count == 0 {
        return Err(SharedError::NoPairList);
    }
    Ok(count)
}

/// What the run knows of the scene once the units are exported.
struct Plan {
    dt: f64,
    ratio: u64,
    n_particles: usize,
    periodic: [bool; 3],
    cell_origin: [f64; 3],
    cell_lengths: [f64; 3],
}

/// The loaded units (mechanics first), wired and initialised, and their folder.
struct Loaded {
    units: Vec<SharedUnit>,
    master: Master,
    folder: PathBuf,
}

/// Exports the units into `<out>.units/` and loads them.
fn load(
    scene_path: &Path,
    out: &Path,
    threads: usize,
) -> Result<(Scene, Plan, Loaded), SharedError> {
    let (scene, engine) = super::core::prepare(scene_path)?;
    if scene.stop.broken_bonds.is_some()
        || scene.stop.detached.is_some()
        || !scene.stop.when.is_empty()
    {
        return Err(SharedError::StopCondition {
            path: scene_path.to_path_buf(),
        });
    }
    if !scene.stages.is_empty() {
        return Err(SharedError::Stages {
            path: scene_path.to_path_buf(),
        });
    }
    if scene
        .thermal
        .as_ref()
        .is_some_and(|t| t.continuation.is_some())
    {
        return Err(SharedError::Continuation {
            path: scene_path.to_path_buf(),
        });
    }
    let text = std::fs::read_to_string(scene_path).map_err(io("read the scene", scene_path))?;
    let solver = engine.solver();
    let dt = solver.time_step();
    let plan = Plan {
        dt,
        ratio: units::ratio(&scene, dt)?,
        n_particles: solver.particles().len(),
        periodic: solver.domain().periodic,
        cell_origin: solver.domain().lower.into(),
        cell_lengths: solver.domain().cell_lengths(),
    };
    let packages = fmu::packages(&scene, solver, threads)?;
    drop(engine);
    let libraries = fmu::library_dir(None)?;
    let folder = out.with_extension("units");
    let mut units = Vec::new();
    for p in &packages {
        let dir = folder.join(p.name);
        fmu::write_folder(&dir, p, &text, &libraries)?;
        units.push(SharedUnit::load(&dir, p.name).map_err(SharedError::Load)?);
    }
    let connections = if units.len() == 2 {
        let two_way = scene.thermal.as_ref().is_some_and(|t| t.two_way());
        let capacity = packages_capacity(&units[0])?;
        wiring(
            units[0].variables(),
            units[1].variables(),
            plan.n_particles,
            capacity,
            two_way,
        )?
    } else {
        Vec::new()
    };
    let scheme = scene
        .coupling
        .as_ref()
        .map_or(Scheme::Sequential, |c| c.scheme);
    let names = packages.iter().map(|p| p.name.to_string()).collect();
    let h = plan.ratio as f64 * dt;
    let mut master = Master::new(names, scheme, h, connections)?;
    master.initialise(&mut lend(&mut units), 0.0, None)?;
    Ok((
        scene,
        plan,
        Loaded {
            units,
            master,
            folder,
        },
    ))
}

/// The value references the frames read: the mechanical unit's particle
/// blocks, and the thermal unit's temperatures and heat content.
struct Refs {
    position: Vec<Vec<u32>>,
    velocity: Vec<Vec<u32>>,
    force: Vec<Vec<u32>>,
    radius: Vec<u32>,
    temperature: Option<Vec<u32>>,
    heat_content: Option<u32>,
}

impl Refs {
    fn find(units: &[SharedUnit], n: usize) -> Result<Refs, SharedError> {
        let mech = &units[0];
        let blocks = |names: [&str; 3]| -> Result<Vec<Vec<u32>>, SharedError> {
            names.iter().map(|a| block(mech, a, n)).collect()
        };
        let thermal = units.get(1);
        Ok(Refs {
            position: blocks(["x", "y", "z"])?,
            velocity: blocks(["vx", "vy", "vz"])?,
            force: blocks(["fx", "fy", "fz"])?,
            radius: block(mech, "radius", n)?,
            temperature: thermal.map(|t| block(t, "T", n)).transpose()?,
            heat_content: thermal.map(|t| scalar(t, "heat_content")).transpose()?,
        })
    }
}

/// The header of what crosses the ABI: radii (and temperatures), ids, the
/// heat stored.
fn header(scene: &Scene, plan: &Plan, refs: &Refs) -> TrajectoryHeader {
    let u = &scene.units;
    let field = |name: &str, units: &str, long: &str| FieldSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
    };
    let mut scalar_fields = vec![field("radius", &u.length, "particle radius")];
    if refs.temperature.is_some() {
        scalar_fields.push(field("temperature", "K", "particle temperature"));
    }
    let series = if refs.heat_content.is_some() {
        vec![SeriesSpec {
            name: "thermal_energy".into(),
            units: u.energy.clone(),
            long_name: "heat stored since the start, sum of C_i (T_i - T_i0)".into(),
            width: 1,
        }]
    } else {
        Vec::new()
    };
    TrajectoryHeader {
        n_atoms: plan.n_particles,
        title: format!("{} (units through the C ABI)", scene.title),
        program_version: env!("CARGO_PKG_VERSION").into(),
        units: OutUnits {
            length: u.length.clone(),
            time: u.time.clone(),
            mass: u.mass.clone(),
            velocity: u.velocity.clone(),
            force: u.force.clone(),
            energy: u.energy.clone(),
        },
        periodic: plan.periodic,
        cell_origin: plan.cell_origin,
        cell_lengths: plan.cell_lengths,
        scalar_fields,
        int_fields: vec![field(
            "id",
            "1",
            "particle identifier, 1-based, in scene order",
        )],
        series,
        series_labels: Vec::new(),
    }
}

/// Writes the frames of what the units export.
struct Frames {
    writer: TrajectoryWriter,
    refs: Refs,
    ids: Vec<i32>,
    initial_heat: Option<f64>,
}

impl Frames {
    fn write(&mut self, units: &[SharedUnit]) -> Result<(), SharedError> {
        let mech = &units[0];
        let time = clock(units)?;
        let coordinates = vectors(mech, &self.refs.position)?;
        let velocities = vectors(mech, &self.refs.velocity)?;
        let forces = vectors(mech, &self.refs.force)?;
        let mut scalars = vec![get(mech, &self.refs.radius)?];
        if let Some(t) = &self.refs.temperature {
            scalars.push(get(&units[1], t)?);
        }
        let mut series = Vec::new();
        if let Some(r) = self.refs.heat_content {
            let q = get(&units[1], &[r])?[0];
            let q0 = *self.initial_heat.get_or_insert(q);
            series.push(vec![q - q0]);
        }
        let scalars: Vec<&[f64]> = scalars.iter().map(Vec::as_slice).collect();
        let series: Vec<&[f64]> = series.iter().map(Vec::as_slice).collect();
        self.writer.write_frame(&Frame {
            time,
            coordinates: &coordinates,
            velocities: &velocities,
            forces: &forces,
            scalars: &scalars,
            ints: &[&self.ids],
            series: &series,
        })?;
        Ok(())
    }
}

/// The mechanical unit's own time (value reference 0).
fn clock(units: &[SharedUnit]) -> Result<f64, SharedError> {
    Ok(get(&units[0], &[0])?[0])
}

/// The thermal unit's maximum-principle tally, read through its outputs.
fn maximum_principle(thermal: &SharedUnit) -> Result<OscillationTally, SharedError> {
    let refs = OscillationTally::OUTPUTS
        .iter()
        .map(|(name, ..)| scalar(thermal, &format!("maximum_principle.{name}")))
        .collect::<Result<Vec<u32>, SharedError>>()?;
    let values: [f64; 7] = get(thermal, &refs)?
        .try_into()
        .map_err(|_| SharedError::MaximumPrinciple)?;
    Ok(OscillationTally::from_outputs(values))
}

/// Runs `scene_path` through the units' shared libraries into `out`; writes
/// the summary to `summary` when given, and returns it.
pub fn run(
    scene_path: &Path,
    summary: Option<&Path>,
    out: &Path,
    threads: usize,
    monitor: &mut dyn Monitor,
) -> Result<Value, SharedError> {
    let (scene, plan, loaded) = load(scene_path, out, threads)?;
    let Loaded {
        mut units,
        mut master,
        folder,
    } = loaded;
    let refs = Refs::find(&units, plan.n_particles)?;
    let header = header(&scene, &plan, &refs);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::paths::create_dir(dir)?;
    }
    let mut frames = Frames {
        writer: TrajectoryWriter::create(out, header)?,
        refs,
        ids: (1..=plan.n_particles as i32).collect(),
        initial_heat: None,
    };
    let started = Instant::now();
    let every = scene.output.every.max(1);
    let h = plan.ratio as f64 * plan.dt;
    frames.write(&units)?;
    let mut steps = 0u64;
    let mut last_written = 0;
    // the same stop rule as the in-process run (engine::run), on the unit's own time
    loop {
        let t = clock(&units)?;
        if scene.stop.end_time.is_some_and(|end| t + 0.5 * h >= end)
            || scene.stop.steps.is_some_and(|n| steps >= n)
        {
            break;
        }
        master.do_step(&mut lend(&mut units))?;
        for w in take_warnings(&mut master) {
            monitor.warning(&w);
        }
        steps += plan.ratio;
        if steps.is_multiple_of(every) {
            frames.write(&units)?;
            last_written = steps;
        }
    }
    if last_written != steps {
        frames.write(&units)?;
    }
    let written = frames.writer.frames_written();
    frames.writer.finish()?;
    let tally = units.get(1).map(maximum_principle).transpose()?;
    master.terminate(&mut lend(&mut units))?;
    drop(units);
    let _ = std::fs::remove_dir_all(&folder);
    let wall = started.elapsed().as_secs_f64();
    let n = plan.n_particles;
    let mut value = json!({
        "scene": scene_path.display().to_string(),
        "title": scene.title,
        "output": out.display().to_string(),
        "units_mode": "shared",
        "units": crate::output::summary::units(&scene.units),
        "particles": n,
        "steps": steps,
        "time": steps as f64 * plan.dt,
        "time_step": plan.dt,
        "communication_step": h,
        "frames": written,
        "threads": threads,
        "wall_seconds": wall,
        "particle_steps_per_second": n as f64 * steps as f64 / wall,
    });
    crate::output::summary::memory(&mut value, &scene);
    if let Some(tally) = tally {
        // what crosses the ABI of the in-process summary's thermal section
        value["thermal"] = json!({ "maximum_principle": tally });
    }
    if let Some(path) = summary {
        let text = serde_json::to_string_pretty(&value)?;
        std::fs::write(path, text + "\n").map_err(|source| SharedError::Summary {
            path: path.to_path_buf(),
            source,
        })?;
    }
    Ok(value)
}
