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

use crate::coupled::{self, print_warnings, wiring};
use crate::fmu;
use crate::output::trajectory::{
    FieldSpec, Frame, SeriesSpec, TrajectoryHeader, TrajectoryWriter, Units as OutUnits,
};
use crate::run::RunOptions;
use grit_coupling::fmi2::import::SharedUnit;
use grit_coupling::{Master, Scheme, SendUnit, Unit};
use grit_thermal::OscillationTally;
use serde_json::{Value, json};
use std::path::Path;
use std::time::Instant;

/// Value references of `name[1..=count]`, found by name.
fn block(unit: &SharedUnit, name: &str, count: usize) -> Result<Vec<u32>, String> {
    let first = format!("{name}[1]");
    let vars = unit.variables();
    let start = vars
        .iter()
        .position(|v| v.name == first)
        .ok_or_else(|| format!("the unit has no variable {first}"))?;
    let refs: Vec<u32> = vars[start..]
        .iter()
        .take(count)
        .map(|v| v.value_reference)
        .collect();
    if refs.len() != count {
        return Err(format!(
            "the unit has fewer than {count} variables {name}[k]"
        ));
    }
    Ok(refs)
}

fn scalar(unit: &SharedUnit, name: &str) -> Result<u32, String> {
    unit.variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.value_reference)
        .ok_or_else(|| format!("the unit has no variable {name}"))
}

pub fn run(
    scene_path: &Path,
    options: &RunOptions,
    out: &Path,
    threads: usize,
) -> Result<Value, String> {
    let (scene, engine) = crate::run::prepare(scene_path)?;
    if scene.stop.broken_bonds.is_some() || scene.stop.detached.is_some() {
        return Err(format!(
            "{}: --units shared stops by end_time or steps only: broken_bonds and detached need the in-process solver",
            scene_path.display()
        ));
    }
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("{}: {e}", scene_path.display()))?;
    let solver = engine.solver();
    let dt = solver.time_step();
    let n_particles = solver.particles().len();
    let ratio = coupled::ratio(&scene, dt)?;
    let h = ratio as f64 * dt;
    let periodic = solver.domain().periodic;
    let cell_origin: [f64; 3] = solver.domain().lower.into();
    let cell_lengths = solver.domain().cell_lengths();
    let packages = fmu::packages(&scene, solver, threads)?;
    drop(engine);
    let libraries = fmu::library_dir(None)?;
    let folder = out.with_extension("units");
    let mut units = Vec::new();
    for p in &packages {
        let dir = folder.join(p.name);
        fmu::write_folder(&dir, p, &text, &libraries)?;
        units.push(SharedUnit::load(&dir, p.name)?);
    }
    let coupled_run = units.len() == 2;
    let two_way = scene.thermal.as_ref().is_some_and(|t| t.two_way());
    let connections = if coupled_run {
        let capacity = packages_capacity(&units[0])?;
        wiring(
            units[0].variables(),
            units[1].variables(),
            n_particles,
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
    let mut master = Master::new(names, scheme, h, connections).map_err(|e| e.to_string())?;
    {
        let mut lent: Vec<&mut dyn SendUnit> =
            units.iter_mut().map(|u| u as &mut dyn SendUnit).collect();
        master
            .initialise(&mut lent, 0.0, None)
            .map_err(|e| e.to_string())?;
    }
    let mech = &units[0];
    let position: Vec<Vec<u32>> = ["x", "y", "z"]
        .iter()
        .map(|a| block(mech, a, n_particles))
        .collect::<Result<_, _>>()?;
    let velocity: Vec<Vec<u32>> = ["vx", "vy", "vz"]
        .iter()
        .map(|a| block(mech, a, n_particles))
        .collect::<Result<_, _>>()?;
    let force: Vec<Vec<u32>> = ["fx", "fy", "fz"]
        .iter()
        .map(|a| block(mech, a, n_particles))
        .collect::<Result<_, _>>()?;
    let radius = block(mech, "radius", n_particles)?;
    let (temperature, heat_content) = if coupled_run {
        (
            Some(block(&units[1], "T", n_particles)?),
            Some(scalar(&units[1], "heat_content")?),
        )
    } else {
        (None, None)
    };
    let u = &scene.units;
    let field = |name: &str, units: &str, long: &str| FieldSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
    };
    let mut scalar_fields = vec![field("radius", &u.length, "particle radius")];
    if temperature.is_some() {
        scalar_fields.push(field("temperature", "K", "particle temperature"));
    }
    let series = if heat_content.is_some() {
        vec![SeriesSpec {
            name: "thermal_energy".into(),
            units: u.energy.clone(),
            long_name: "heat stored since the start, sum of C_i (T_i - T_i0)".into(),
            width: 1,
        }]
    } else {
        Vec::new()
    };
    let header = TrajectoryHeader {
        n_atoms: n_particles,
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
        periodic,
        cell_origin,
        cell_lengths,
        scalar_fields,
        int_fields: vec![field(
            "id",
            "1",
            "particle identifier, 1-based, in scene order",
        )],
        series,
        series_labels: Vec::new(),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut writer = TrajectoryWriter::create(out, header).map_err(|e| crate::error_message(&e))?;
    let ids: Vec<i32> = (1..=n_particles as i32).collect();
    let get = |unit: &SharedUnit, refs: &[u32]| -> Result<Vec<f64>, String> {
        let mut v = vec![0.0; refs.len()];
        unit.get_real(refs, &mut v).map_err(|e| e.to_string())?;
        Ok(v)
    };
    let vectors = |unit: &SharedUnit, refs: &[Vec<u32>]| -> Result<Vec<[f64; 3]>, String> {
        let (a, b, c) = (
            get(unit, &refs[0])?,
            get(unit, &refs[1])?,
            get(unit, &refs[2])?,
        );
        Ok((0..a.len()).map(|i| [a[i], b[i], c[i]]).collect())
    };
    let mut initial_heat = None;
    let mut write = |units: &[SharedUnit], time: f64| -> Result<(), String> {
        let mech = &units[0];
        let coordinates = vectors(mech, &position)?;
        let velocities = vectors(mech, &velocity)?;
        let forces = vectors(mech, &force)?;
        let mut scalars = vec![get(mech, &radius)?];
        if let Some(t) = &temperature {
            scalars.push(get(&units[1], t)?);
        }
        let mut series = Vec::new();
        if let Some(r) = heat_content {
            let q = get(&units[1], &[r])?[0];
            let q0 = *initial_heat.get_or_insert(q);
            series.push(vec![q - q0]);
        }
        let scalars: Vec<&[f64]> = scalars.iter().map(Vec::as_slice).collect();
        let series: Vec<&[f64]> = series.iter().map(Vec::as_slice).collect();
        writer
            .write_frame(&Frame {
                time,
                coordinates: &coordinates,
                velocities: &velocities,
                forces: &forces,
                scalars: &scalars,
                ints: &[&ids],
                series: &series,
            })
            .map_err(|e| crate::error_message(&e))
    };
    let started = Instant::now();
    let every = scene.output.every.max(1);
    // the same stop rule as the in-process run (run.rs), on the unit's own time
    let clock = |units: &[SharedUnit]| -> Result<f64, String> { Ok(get(&units[0], &[0])?[0]) };
    write(&units, clock(&units)?)?;
    let mut steps = 0u64;
    let mut last_written = 0;
    loop {
        let t = clock(&units)?;
        if scene.stop.end_time.is_some_and(|end| t + 0.5 * h >= end)
            || scene.stop.steps.is_some_and(|n| steps >= n)
        {
            break;
        }
        {
            let mut lent: Vec<&mut dyn SendUnit> =
                units.iter_mut().map(|u| u as &mut dyn SendUnit).collect();
            master.do_step(&mut lent).map_err(|e| e.to_string())?;
        }
        print_warnings(&mut master);
        steps += ratio;
        if steps.is_multiple_of(every) {
            write(&units, clock(&units)?)?;
            last_written = steps;
        }
    }
    if last_written != steps {
        write(&units, clock(&units)?)?;
    }
    let frames = writer.frames_written();
    writer.finish().map_err(|e| crate::error_message(&e))?;
    let maximum_principle = if coupled_run {
        let refs = OscillationTally::OUTPUTS
            .iter()
            .map(|(name, ..)| scalar(&units[1], &format!("maximum_principle.{name}")))
            .collect::<Result<Vec<u32>, String>>()?;
        let values: [f64; 7] = get(&units[1], &refs)?
            .try_into()
            .map_err(|_| "the maximum_principle outputs")?;
        Some(OscillationTally::from_outputs(values))
    } else {
        None
    };
    {
        let mut lent: Vec<&mut dyn SendUnit> =
            units.iter_mut().map(|u| u as &mut dyn SendUnit).collect();
        master.terminate(&mut lent).map_err(|e| e.to_string())?;
    }
    drop(units);
    let _ = std::fs::remove_dir_all(&folder);
    let wall = started.elapsed().as_secs_f64();
    let mut summary = json!({
        "scene": scene_path.display().to_string(),
        "title": scene.title,
        "output": out.display().to_string(),
        "units": "shared",
        "particles": n_particles,
        "steps": steps,
        "time": steps as f64 * dt,
        "time_step": dt,
        "communication_step": h,
        "frames": frames,
        "threads": threads,
        "wall_seconds": wall,
        "particle_steps_per_second": n_particles as f64 * steps as f64 / wall,
    });
    if let Some(tally) = maximum_principle {
        // what crosses the ABI of the in-process summary's thermal section
        summary["thermal"] = json!({ "maximum_principle": tally });
    }
    if let Some(path) = &options.summary {
        let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        std::fs::write(path, text + "\n")
            .map_err(|e| format!("{}: cannot write the summary: {e}", path.display()))?;
    }
    Ok(summary)
}

/// P of the mechanical unit: the length of its `pair_i` block.
fn packages_capacity(mech: &SharedUnit) -> Result<usize, String> {
    let count = mech
        .variables()
        .iter()
        .filter(|v| v.name.starts_with("pair_i["))
        .count();
    if count == 0 {
        return Err("the mechanical unit has no pair list".into());
    }
    Ok(count)
}
