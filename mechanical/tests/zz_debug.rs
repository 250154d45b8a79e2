mod common;
use common::*;
use grit_mechanical::setup::{Dimension, Motion, RuptureSpec};
use grit_mechanical::{MechanicalSolver, Vec3};

#[test]
fn debug_compression() {
    let (r, k, n) = (1.0, 1e4, 10);
    let fy = 50.0;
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
        0.5,
    );
    s.groups.push(group("a", Motion::Fixed));
    s.groups.push(group(
        "e",
        Motion::Force {
            axis: 0,
            force: -10.0 * fy,
            velocity: Vec3::zeros(),
        },
    ));
    s.solids.push(solid(
        bond_law(k, 0.5, RuptureSpec::Equivalent { yield_force: fy }),
        0.05,
    ));
    let mut m = MechanicalSolver::new(&s).unwrap();
    for step in 0..400 {
        m.step();
        let b = m.bonds().unwrap();
        let ids: Vec<u32> = m.particles().id.clone();
        let line: Vec<String> = (0..b.len())
            .map(|q| {
                format!(
                    "{}-{}:{:.1}{}",
                    ids[b.i[q] as usize],
                    ids[b.j[q] as usize],
                    b.slots[q].normal_force,
                    if b.intact[q] { "" } else { "X" }
                )
            })
            .collect();
        let xs: Vec<String> = (0..n)
            .map(|id| {
                format!(
                    "{:.4}",
                    m.particles().position[index(&m, id)].x - id as f64 * 2.04
                )
            })
            .collect();
        if step < 60 || m.broken_bonds() > 0 && step < 200 {
            eprintln!(
                "{step} builds {} | {} | {}",
                m.neighbours().builds,
                line.join(" "),
                xs.join(" ")
            );
        }
    }
}
