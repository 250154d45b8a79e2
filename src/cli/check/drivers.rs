//! `grit check`'s lines of what moves a scene besides its particles: the
//! background damping, the loads, the turning groups, the walls, the stages.

use grit_mechanical::MechanicalSolver;
use grit_mechanical::setup::{Motion, Rotation};
use grit_mechanical::stage::StageSpec;
use grit_mechanical::wall::WallShape;

use crate::scene::Scene;

/// Prints one line per damping, load, turning group, wall and stage.
pub fn print(scene: &Scene, m: &MechanicalSolver) -> anyhow::Result<()> {
    if m.background_damping() > 0.0 {
        let c = m.background_damping();
        outln!(
            "damping      background c = {c:e} 1/{}: the free particles' velocities × {:.6} per step, the energy taken booked as background_damping (lost, not heat)",
            scene.units.time,
            (-c * m.time_step()).exp()
        );
    }
    for l in &scene.setup.loads {
        let g = &scene.setup.groups[l.group];
        let members = scene
            .setup
            .particles
            .iter()
            .filter(|p| p.group == l.group)
            .count();
        outln!(
            "load         [{:e}, {:e}, {:e}] {} on group '{}' ({members} particles){}",
            l.force.x,
            l.force.y,
            l.force.z,
            scene.units.force,
            g.name,
            if l.ramp.is_none() { "" } else { ", ramped" }
        );
    }
    for g in scene
        .setup
        .groups
        .iter()
        .filter(|g| g.rotation != Rotation::None)
    {
        let (how, w) = match g.rotation {
            Rotation::Imposed(w) => ("at", w),
            Rotation::Free(w) => ("freely from", w),
            Rotation::None => continue,
        };
        outln!(
            "turning      group '{}' {how} ω = [{:e}, {:e}, {:e}] rad/{} about {}",
            g.name,
            w.x,
            w.y,
            w.z,
            scene.units.time,
            g.centre
                .map_or("its centre of mass".to_string(), |c| format!(
                    "[{:e}, {:e}, {:e}]",
                    c.x, c.y, c.z
                ))
        );
    }
    for w in &scene.setup.walls {
        let shape = match &w.shape {
            WallShape::Plane { normal, .. } => {
                format!(
                    "plane, normal [{:.3}, {:.3}, {:.3}]",
                    normal.x, normal.y, normal.z
                )
            }
            WallShape::Cylinder { radius, inside, .. } => format!(
                "cylinder of radius {radius:e} {}, particles {}",
                scene.units.length,
                if *inside { "inside" } else { "outside" }
            ),
        };
        outln!(
            "wall         '{}': {shape}, material '{}', {}{}",
            w.name,
            scene.setup.materials[w.material].name,
            motion(&w.motion),
            if w.spin != 0.0 {
                format!(", spinning at {:e} rad/{}", w.spin, scene.units.time)
            } else {
                String::new()
            }
        );
        if let Some(t) = w.temperature {
            outln!("             its surface held at {t} K (its contacts conduct)");
        }
    }
    for (k, (st, spec)) in scene.stages.iter().zip(&scene.setup.stages).enumerate() {
        outln!(
            "stage        #{} '{}': {}",
            k + 1,
            st.name,
            stage_line(scene, st, spec)
        );
    }
    Ok(())
}

/// The name of imposed group `i` of the thermal unit: a
/// `[[thermal.imposed]]` entry's group, or past them a wall held at a
/// temperature.
fn imposed_name<'a>(scene: &'a Scene, t: &'a crate::scene::ThermalScene, i: usize) -> &'a str {
    match t.imposed.get(i) {
        Some(g) => &g.name,
        None => scene
            .setup
            .walls
            .iter()
            .filter(|w| w.temperature.is_some())
            .nth(i - t.imposed.len())
            .map_or("?", |w| w.name.as_str()),
    }
}

/// What a stage changes and when it ends, in one line.
fn stage_line(scene: &Scene, st: &crate::scene::Stage, spec: &StageSpec) -> String {
    let s = &st.stop;
    let mut ends = Vec::new();
    if let Some(d) = s.duration {
        ends.push(format!("after {d:e} {}", scene.units.time));
    }
    if let Some(t) = s.end_time {
        ends.push(format!("at t = {t:e} {}", scene.units.time));
    }
    if let Some(n) = s.steps {
        ends.push(format!("after {n} steps"));
    }
    if let Some(n) = s.broken_bonds {
        ends.push(format!("at {n} broken bonds"));
    }
    if s.detached.is_some() {
        ends.push("at its detached count".into());
    }
    if !s.when.is_empty() {
        let kinds: Vec<&str> = s.when.iter().map(|w| w.kind).collect();
        ends.push(format!("when {}", kinds.join(", ")));
    }
    let mut changes: Vec<String> = spec
        .drivers
        .iter()
        .map(|d| {
            format!(
                "group '{}' {}{}",
                scene.setup.groups[d.group].name,
                motion(&d.motion),
                if d.ramp.is_none() { "" } else { ", ramped" }
            )
        })
        .collect();
    changes.extend(spec.walls.iter().map(|d| {
        format!(
            "wall '{}' {}{}",
            scene.setup.walls[d.group].name,
            motion(&d.motion),
            if d.ramp.is_none() { "" } else { ", ramped" }
        )
    }));
    changes.extend(
        spec.loads
            .iter()
            .map(|l| format!("a load on '{}'", scene.setup.groups[l.group].name)),
    );
    if let Some(c) = spec.background_damping {
        changes.push(format!("background damping {c:e}"));
    }
    if let Some(t) = &scene.thermal {
        changes.extend(
            st.imposed
                .iter()
                .map(|&(i, v)| format!("'{}' held at {v} K", imposed_name(scene, t, i))),
        );
        changes.extend(
            st.flux.iter().map(|&(i, v)| {
                format!("'{}' heated by {v:e} {}", t.flux[i].name, scene.units.power)
            }),
        );
    }
    let ends = if ends.is_empty() {
        "ends with the run ([stop])".to_string()
    } else {
        format!("ends {}", ends.join(" or "))
    };
    if changes.is_empty() {
        format!("{ends}; changes nothing")
    } else {
        format!("{ends}; {}", changes.join(", "))
    }
}

/// A rigid group's motion in words.
fn motion(m: &Motion) -> String {
    let axis = |a: usize| ["x", "y", "z"].get(a).copied().unwrap_or("?");
    match *m {
        Motion::Free => "free".into(),
        Motion::Fixed => "fixed".into(),
        Motion::Velocity(v) => format!("at velocity [{:e}, {:e}, {:e}]", v.x, v.y, v.z),
        Motion::Force { axis: a, force, .. } => format!("under force {force:e} along {}", axis(a)),
        Motion::Servo { axis: a, force, .. } => {
            format!("servo to force {force:e} along {}", axis(a))
        }
    }
}
