mod common;
use common::*;
use grit_mechanical::setup::{Dimension, Motion, RuptureSpec};
use grit_mechanical::{MechanicalSolver, Vec3};

#[test]
fn debug_pull_without_gravity() {
    serial(|| {
        let (r, k, n) = (1.0, 1e4, 10);
        let fy = 50.0;
        let mass = mass_of(Dimension::Three, 1.0, r);
        let v = 2.5e-5 * 2.04 * (k / mass).sqrt();
        let particles = (0..n)
            .map(|i| {
                let mut p = particle(Vec3::new(i as f64 * 2.04, 0.0, 0.0), Vec3::zeros(), r);
                p.solid = Some(0);
                p.group = if i == 0 {
                    1
                } else if i == n - 1 {
                    2
                } else {
                    0
                };
                p
            })
            .collect();
        let mut s = setup(
            Dimension::Three,
            vec![material(1.0, contact(k, 0.5))],
            particles,
            0.2,
        );
        s.groups.push(group("a", Motion::Fixed));
        s.groups
            .push(group("e", Motion::Velocity(Vec3::new(v, 0.0, 0.0))));
        s.solids.push(solid(
            bond_law(k, 0.5, RuptureSpec::Equivalent { yield_force: fy }),
            0.05,
        ));
        let mut m = MechanicalSolver::new(&s).unwrap();
        while m.broken_bonds() == 0 {
            m.step();
        }
        let b = m.bonds().unwrap();
        let f: Vec<f64> = b.slots.iter().map(|s| s.normal_force).collect();
        eprintln!(
            "first break at step {}: {} broken; F1 {:?}",
            m.steps(),
            m.broken_bonds(),
            f
        );
    })
}
