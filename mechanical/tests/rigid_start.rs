//! A rigid group at an imposed velocity moves from the start: its particles
//! carry the velocity at t = 0, so the kinetic energy of a moving tool is in
//! the energy balance from the first frame (it once appeared at the first
//! kick, unbooked: +½ M v² in the balance of every cutting run).

mod common;
use common::*;
use grit_mechanical::setup::{Dimension, Motion};
use grit_mechanical::{MechanicalSolver, Vec3};

#[test]
fn a_moving_rigid_group_has_its_velocity_and_energy_at_the_start() {
    serial(|| {
        // a rigid "tool" of two discs moving along +x toward a free disc
        let v = Vec3::new(0.05, 0.0, 0.0);
        let mut tool = vec![
            particle(Vec3::new(0.0, 0.0, 0.0), Vec3::zeros(), 0.5),
            particle(Vec3::new(0.0, 0.0, 1.0), Vec3::zeros(), 0.5),
        ];
        for p in &mut tool {
            p.group = 1;
        }
        let target = particle(Vec3::new(3.0, 0.0, 0.5), Vec3::zeros(), 0.5);
        let mut s = setup(
            Dimension::Two,
            vec![material(1.0, contact(1.0, 0.0))],
            tool.into_iter().chain([target]).collect(),
            0.1,
        );
        s.groups.push(group("tool", Motion::Velocity(v)));
        let mut m = MechanicalSolver::new(&s).unwrap();
        for id in 0..2 {
            assert_eq!(m.particles().velocity[index(&m, id)], v);
        }
        let mass = 2.0 * mass_of(Dimension::Two, 1.0, 0.5);
        let start = m.energies();
        assert!((start.kinetic - 0.5 * mass * v.norm_squared()).abs() < 1e-15);
        // the tool hits the disc and pushes it away; the balance holds
        while m.time() < 100.0 {
            m.step();
        }
        let end = m.energies();
        let target_v = m.particles().velocity[index(&m, 2)].x;
        assert!(target_v > 0.05, "the disc was pushed: {target_v}");
        assert!(end.driver_work > 1e-4, "{}", end.driver_work);
        let drift = (end.balance() - start.balance()).abs();
        assert!(drift < 1e-3 * end.driver_work, "balance moved by {drift}");
    })
}
