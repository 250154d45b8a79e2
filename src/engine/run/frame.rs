//! The particle frames of a run: the trajectory's header (the particle
//! fields, and the probes' series and fields) and each frame's particle
//! arrays, gathered in id order.

use grit_mechanical::MechanicalSolver;

use crate::engine::core::Engine;
use crate::output::trajectory::{FieldSpec, TrajectoryHeader, Units as OutUnits};
use crate::probes::Probes;
use crate::scene::Scene;

fn field(name: &str, units: &str, long: &str) -> FieldSpec {
    FieldSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
    }
}

/// The header of the run's trajectory.
pub fn header(scene: &Scene, engine: &Engine, probes: &Probes) -> TrajectoryHeader {
    let m = engine.solver();
    let u = &scene.units;
    let mut int_fields = vec![
        field("id", "1", "particle identifier, 1-based, in scene order"),
        field("group", "1", "group index (0: free particles)"),
        field("type", "1", "material index, 1-based"),
    ];
    if m.bonds().is_some() {
        int_fields.push(field("bonds", "1", "intact solid joints of the particle"));
    }
    int_fields.extend(probes.int_fields());
    let mut scalar_fields = vec![
        field("radius", &u.length, "particle radius"),
        field("mass", &u.mass, "particle mass"),
        field(
            "dissipated",
            &u.energy,
            "mechanical energy dissipated into the particle since the start",
        ),
        field("spin", &format!("1/{}", u.time), "angular speed"),
    ];
    if engine.coupled().is_some() {
        scalar_fields.push(field("temperature", "K", "particle temperature"));
    }
    TrajectoryHeader {
        n_atoms: m.particles().len(),
        title: scene.title.clone(),
        program_version: env!("CARGO_PKG_VERSION").into(),
        units: OutUnits {
            length: u.length.clone(),
            time: u.time.clone(),
            mass: u.mass.clone(),
            velocity: u.velocity.clone(),
            force: u.force.clone(),
            energy: u.energy.clone(),
        },
        periodic: m.domain().periodic,
        cell_origin: m.domain().lower.into(),
        cell_lengths: m.domain().cell_lengths(),
        scalar_fields,
        int_fields,
        series: probes.series(u),
        series_labels: probes.labels(),
    }
}

/// One frame's particle arrays, in id order, in the order of the header's
/// fields (the probes' fields and the temperatures are appended after).
pub struct FrameData {
    pub coordinates: Vec<[f64; 3]>,
    pub velocities: Vec<[f64; 3]>,
    pub forces: Vec<[f64; 3]>,
    pub scalars: Vec<Vec<f64>>,
    pub ints: Vec<Vec<i32>>,
}

/// Gathers the particle arrays in id order (`order`: reused between frames).
pub fn frame_data(m: &MechanicalSolver, order: &mut Vec<u32>) -> FrameData {
    let p = m.particles();
    order.resize(p.len(), 0);
    p.fill_index_of_id(order);
    let v3 = |a: &[grit_mechanical::Vec3]| {
        order
            .iter()
            .map(|&i| a[i as usize].into())
            .collect::<Vec<[f64; 3]>>()
    };
    let f64s = |a: &[f64]| order.iter().map(|&i| a[i as usize]).collect::<Vec<f64>>();
    let mut ints = vec![
        order.iter().map(|&i| p.id[i as usize] as i32 + 1).collect(),
        order.iter().map(|&i| p.group[i as usize] as i32).collect(),
        order
            .iter()
            .map(|&i| p.material[i as usize] as i32 + 1)
            .collect(),
    ];
    if let Some(b) = m.bonds() {
        ints.push(order.iter().map(|&i| b.count[i as usize] as i32).collect());
    }
    FrameData {
        coordinates: v3(&p.position),
        velocities: v3(&p.velocity),
        forces: v3(&p.force),
        scalars: vec![
            f64s(&p.radius),
            f64s(&p.mass),
            f64s(&p.dissipated_total),
            order
                .iter()
                .map(|&i| p.angular_velocity[i as usize].norm())
                .collect(),
        ],
        ints,
    }
}
