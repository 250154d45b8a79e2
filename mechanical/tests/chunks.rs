//! The force loop's chunks (`NeighbourList::chunks`): pairs that reach into
//! the next chunk are added in two phases, pairs through a periodic image
//! that reach further go through slots. A fully periodic lattice of 13,824
//! compressed spheres has both kinds; every force must equal the sum over its
//! contacts computed here, pair by pair, and the run must not depend on the
//! thread count.

mod common;
use common::*;
use grit_mechanical::setup::{Dimension, MechanicalSetup};
use grit_mechanical::{MechanicalSolver, Vec3};

const SIDE: usize = 24;
const SPACING: f64 = 1.9;
const STIFFNESS: f64 = 1.0e4;

fn site(a: usize, b: usize, c: usize) -> usize {
    a + SIDE * (b + SIDE * c)
}

fn jitter(k: usize) -> Vec3 {
    let k = k as u64;
    Vec3::new(hash01(k, 1), hash01(k, 2), hash01(k, 3)).map(|u| 0.1 * (u - 0.5))
}

/// Unit spheres on a cubic lattice 1.9 apart, jittered by ±0.05: every
/// lattice neighbour overlaps by 0.1 ± 0.1, no diagonal one touches.
fn lattice(friction: f64, moving: bool) -> MechanicalSetup {
    let mut c = contact(STIFFNESS, 0.2);
    c.friction = friction;
    let mut particles = Vec::new();
    for k in 0..SIDE.pow(3) {
        let (a, b, z) = (k % SIDE, (k / SIDE) % SIDE, k / SIDE / SIDE);
        let x = Vec3::new(a as f64, b as f64, z as f64) * SPACING
            + Vec3::repeat(0.5 * SPACING)
            + jitter(k);
        let mut p = particle(x, Vec3::zeros(), 1.0);
        if moving {
            p.velocity = jitter(k + 7_000_000) * 10.0;
            p.angular_velocity = jitter(k + 9_000_000) * 10.0;
        }
        particles.push(p);
    }
    let mut s = setup(Dimension::Three, vec![material(1.0, c)], particles, 0.1);
    s.periodic = [true; 3];
    s.box_upper = Vec3::repeat(SIDE as f64 * SPACING);
    s
}

#[test]
fn every_force_is_the_sum_over_its_contacts_through_chunks_phases_and_slots() {
    let s = lattice(0.0, false);
    let m = MechanicalSolver::new(&s).unwrap();
    let nl = m.neighbours();
    assert!(nl.chunks.len() >= 3, "{} chunks", nl.chunks.len());
    assert!(!nl.far_pairs.is_empty(), "no pair through slots");
    let length = SIDE as f64 * SPACING;
    let minimum_image = |d: Vec3| d.map(|x| x - length * (x / length).round());
    let p = m.particles();
    let mut worst: f64 = 0.0;
    let mut touching = 0;
    for i in 0..p.len() {
        let id = p.id[i] as usize;
        let (a, b, c) = (id % SIDE, (id / SIDE) % SIDE, id / SIDE / SIDE);
        let mut expected = Vec3::zeros();
        for (da, db, dc) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
            for sign in [1, SIDE - 1] {
                let other = site(
                    (a + da * sign) % SIDE,
                    (b + db * sign) % SIDE,
                    (c + dc * sign) % SIDE,
                );
                let d = minimum_image(s.particles[other].position - s.particles[id].position);
                let overlap = 2.0 - d.norm();
                if overlap > 0.0 {
                    expected -= d.normalize() * (STIFFNESS * overlap);
                    touching += 1;
                }
            }
        }
        worst = worst.max((p.force[i] - expected).norm());
        assert_eq!(p.torque[i], Vec3::zeros(), "no friction, no torque");
    }
    assert!(touching > 3 * p.len(), "{touching} contacts");
    // forces are ~10³; the pair sums differ only by their order of addition
    assert!(worst < 1e-9, "largest error {worst:e}");
}

#[test]
fn a_moving_periodic_lattice_keeps_total_force_zero_and_the_same_bits_on_any_thread_count() {
    let s = lattice(0.5, true);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = MechanicalSolver::new(&s).unwrap();
            for _ in 0..40 {
                m.step();
            }
            let p = m.particles();
            let total = p.force.iter().fold(Vec3::zeros(), |a, f| a + f);
            let scale: f64 = p.force.iter().map(|f| f.norm()).sum();
            let idx = m.index_of_id();
            let bits: Vec<u64> = idx
                .iter()
                .flat_map(|&i| {
                    let i = i as usize;
                    [
                        p.position[i],
                        p.velocity[i],
                        p.angular_velocity[i],
                        p.force[i],
                    ]
                })
                .flat_map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                .chain(p.dissipated_total.iter().map(|d| d.to_bits()))
                .collect();
            (total.norm() / scale, bits, m.neighbours().far_pairs.len())
        })
    };
    let (imbalance, one, far) = run(1);
    assert!(far > 0, "no pair through slots");
    assert!(imbalance < 1e-14, "Σ F / Σ |F| = {imbalance:e}");
    let (_, three, _) = run(3);
    assert!(one == three, "1 and 3 threads differ");
}
