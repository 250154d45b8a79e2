//! The summary JSON of a run: what the run did (scene, output, stop reason,
//! steps, time, cost, contacts, broken joints, units). The coupled engine
//! adds its `thermal` section and every probe its part (`probes::Probe::summary`).

use std::path::Path;

use grit_mechanical::MechanicalSolver;
use serde_json::{Value, json};

use crate::scene::{Scene, Units};

/// What the run loop knows of a finished run.
pub struct Facts<'a> {
    pub scene_path: &'a Path,
    pub out: &'a Path,
    pub frames: usize,
    /// Wall time of the run in this process (s).
    pub wall: f64,
    pub threads: usize,
    pub reason: &'a str,
}

/// The run's own part of the summary.
pub fn run(scene: &Scene, m: &MechanicalSolver, f: &Facts) -> Value {
    let detached: serde_json::Map<String, Value> = m
        .solid_names()
        .iter()
        .enumerate()
        .map(|(s, name)| (name.clone(), json!(m.detached(s))))
        .collect();
    let n = m.particles().len();
    let mut value = json!({
        "scene": f.scene_path.display().to_string(),
        "title": scene.title,
        "output": f.out.display().to_string(),
        "stop_reason": f.reason,
        "particles": n,
        "bonds": m.bond_count(),
        "steps": m.steps(),
        "time": m.time(),
        "time_step": m.time_step(),
        "critical_time_step": m.critical_step().step,
        "frames": f.frames,
        "threads": f.threads,
        "wall_seconds": f.wall,
        "particle_steps_per_second": n as f64 * m.steps() as f64 / f.wall,
        "neighbour_rebuilds": m.neighbours().builds,
        "contacts": m.contact_count(),
        "broken_bonds": m.broken_bonds(),
        "crushed_bonds": m.crushed_bonds(),
        "detached": detached,
        "units_mode": "inprocess",
        "units": units(&scene.units),
    });
    memory(&mut value, scene);
    value
}

/// The summary's `memory_estimate_bytes` and, where the kernel says,
/// `peak_memory_bytes` (docs/memory.md).
pub fn memory(value: &mut Value, scene: &Scene) {
    value["memory_estimate_bytes"] = json!(scene.memory.estimate.total().round());
    if let Some(peak) = crate::memory::peak_resident() {
        value["peak_memory_bytes"] = json!(peak);
    }
}

/// The summary's `units`: the label of every kind of quantity the summary
/// holds (docs/output.md, "Summary (JSON)"); in 2D the extensive ones are per
/// unit of thickness (J/m, N/m, W/m).
pub fn units(u: &Units) -> Value {
    json!({
        "length": u.length,
        "mass": u.mass,
        "time": u.time,
        "force": u.force,
        "energy": u.energy,
        "velocity": u.velocity,
        "power": u.power,
        "angular_velocity": u.angular_velocity,
        "torque": u.torque,
        "angular_momentum": u.angular_momentum,
        "temperature": "K",
    })
}
