//! Small scene builders shared by the verification tests.
#![allow(dead_code)]

use grit_mechanical::Vec3;
use grit_mechanical::setup::*;

pub fn contact(stiffness: f64, damping: f64) -> ContactParams {
    ContactParams {
        stiffness,
        damping,
        adhesion: 0.0,
        friction: 0.0,
        tangential_stiffness: stiffness * 2.0 / 7.0,
    }
}

pub fn material(density: f64, c: ContactParams) -> MaterialSpec {
    MaterialSpec {
        name: "m".into(),
        density,
        contact: c,
    }
}

pub fn particle(x: Vec3, v: Vec3, radius: f64) -> ParticleSpec {
    ParticleSpec {
        position: x,
        velocity: v,
        angular_velocity: Vec3::zeros(),
        radius,
        material: 0,
        group: 0,
        solid: None,
    }
}

pub fn setup(
    dimension: Dimension,
    materials: Vec<MaterialSpec>,
    particles: Vec<ParticleSpec>,
    fraction: f64,
) -> MechanicalSetup {
    MechanicalSetup {
        dimension,
        periodic: [false; 3],
        box_lower: Vec3::zeros(),
        box_upper: Vec3::zeros(),
        gravity: Vec3::zeros(),
        materials,
        interactions: vec![],
        groups: vec![GroupSpec {
            name: "free".into(),
            motion: Motion::Free,
        }],
        solids: vec![],
        particles,
        time_step: TimeStep::Fraction(fraction),
        skin: 0.1 * particles_mean_radius(),
    }
}

fn particles_mean_radius() -> f64 {
    1.0
}
