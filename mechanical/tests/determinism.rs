//! DESIGN.md §2 "Determinism": results do not depend on the thread count. A
//! scene with every force path switched on (contacts with friction and
//! adhesion, a fixed floor, periodic x and y, gravity, solid joints that break)
//! runs on 1, 4 and 3 threads; every state variable must agree bit for bit.

mod common;
use common::*;
use grit_mechanical::setup::{
    ContactParams, Dimension, MechanicalSetup, Motion, ParticleSpec, RuptureSpec,
};
use grit_mechanical::{MechanicalSolver, Vec3};

const SIDE: usize = 16;
const BOX: f64 = 2.0 * SIDE as f64;

fn scene() -> MechanicalSetup {
    let k = 1.0e4;
    let params = ContactParams {
        stiffness: k,
        damping: 0.3,
        adhesion: 1.0,
        friction: 0.5,
        tangential_stiffness: k * 2.0 / 7.0,
    };
    let mut particles: Vec<ParticleSpec> = Vec::new();
    let mut next = 0u64;
    // fixed floor: 16 × 16 touching spheres at z = 0
    for i in 0..SIDE {
        for j in 0..SIDE {
            let mut p = particle(
                Vec3::new(2.0 * i as f64 + 1.0, 2.0 * j as f64 + 1.0, 0.0),
                Vec3::zeros(),
                1.0,
            );
            p.group = 1;
            particles.push(p);
        }
    }
    // 7 layers of free, polydisperse spheres with random velocities
    for layer in 0..7 {
        for i in 0..SIDE {
            for j in 0..SIDE {
                next += 1;
                let r = 0.8 + 0.2 * hash01(next, 1);
                let x = Vec3::new(
                    2.0 * i as f64 + 1.0 + 0.1 * (hash01(next, 2) - 0.5),
                    2.0 * j as f64 + 1.0 + 0.1 * (hash01(next, 3) - 0.5),
                    2.5 + 2.2 * layer as f64,
                );
                let v = Vec3::new(
                    hash01(next, 4) - 0.5,
                    hash01(next, 5) - 0.5,
                    hash01(next, 6) - 0.5,
                ) * 2.0;
                let mut p = particle(x, v, r);
                p.angular_velocity = Vec3::new(
                    hash01(next, 7) - 0.5,
                    hash01(next, 8) - 0.5,
                    hash01(next, 9) - 0.5,
                );
                particles.push(p);
            }
        }
    }
    // a bonded 4 × 4 × 3 block above them, thrown down onto them
    let (rc, d) = (0.9, 2.0 * 0.9 * 1.02);
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..3 {
                next += 1;
                let x = Vec3::new(
                    12.0 + d * a as f64,
                    12.0 + d * b as f64,
                    19.0 + d * c as f64,
                );
                let v = Vec3::new(
                    hash01(next, 4) - 0.5,
                    hash01(next, 5) - 0.5,
                    hash01(next, 6) - 0.5,
                ) * 0.3
                    - Vec3::new(0.0, 0.0, 3.0);
                let mut p = particle(x, v, rc);
                p.solid = Some(0);
                particles.push(p);
            }
        }
    }
    let mut s = setup(
        Dimension::Three,
        vec![material(1.0, params)],
        particles,
        0.2,
    );
    s.periodic = [true, true, false];
    s.box_lower = Vec3::zeros();
    s.box_upper = Vec3::new(BOX, BOX, 100.0);
    s.gravity = Vec3::new(0.0, 0.0, -9.81);
    s.groups.push(group("floor", Motion::Fixed));
    s.solids.push(solid(
        bond_law(k, 0.3, RuptureSpec::Equivalent { yield_force: 20.0 }),
        0.05,
    ));
    s
}

/// Everything a run produces, as bits, in id order.
#[derive(Debug, PartialEq, Eq)]
struct Bits {
    order: Vec<u32>,
    state: Vec<[u64; 10]>,
    energies: Vec<u64>,
    broken: u64,
    /// joints broken over the first 10 steps
    broken_early: u64,
    builds: u64,
    bonds: usize,
}

fn run(threads: usize, setup: &MechanicalSetup) -> Bits {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut m = MechanicalSolver::new(setup).unwrap();
        let mut broken_early = 0;
        for k in 0..300 {
            m.step();
            if k == 9 {
                broken_early = m.broken_bonds();
            }
        }
        let e = m.energies();
        let idx = m.index_of_id();
        let p = m.particles();
        let state = idx
            .iter()
            .map(|&i| {
                let i = i as usize;
                let (x, v, w) = (p.position[i], p.velocity[i], p.angular_velocity[i]);
                [
                    x.x.to_bits(),
                    x.y.to_bits(),
                    x.z.to_bits(),
                    v.x.to_bits(),
                    v.y.to_bits(),
                    v.z.to_bits(),
                    w.x.to_bits(),
                    w.y.to_bits(),
                    w.z.to_bits(),
                    p.dissipated_total[i].to_bits(),
                ]
            })
            .collect();
        Bits {
            order: p.id.clone(),
            state,
            energies: energy_terms(&e).iter().map(|x| x.to_bits()).collect(),
            broken: m.broken_bonds(),
            broken_early,
            builds: m.neighbours().builds,
            bonds: m.bond_count(),
        }
    })
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = scene();
    let one = run(1, &s);
    let four = run(4, &s);
    let three = run(3, &s);
    eprintln!(
        "{} particles, {} joints ({} broken after 10 steps, {} after 300), {} neighbour builds, \
         E_kin bits {:x}",
        s.particles.len(),
        one.bonds,
        one.broken_early,
        one.broken,
        one.builds,
        one.energies[0]
    );
    // the run exercises what it claims: rebuilds (re-sorting) and ruptures
    assert!(one.builds > 1, "neighbour list rebuilt");
    assert!(one.broken > one.broken_early, "joints broke during the run");
    assert!(one.bonds > 50, "the block is bonded: {} joints", one.bonds);
    assert_eq!(one.order, four.order, "same spatial order");
    for (id, (a, b)) in one.state.iter().zip(&four.state).enumerate() {
        assert_eq!(a, b, "particle {id} differs between 1 and 4 threads");
    }
    assert_eq!(one.energies, four.energies, "energies differ");
    assert_eq!(one, four);
    assert_eq!(one, three, "an odd thread count too");
}
