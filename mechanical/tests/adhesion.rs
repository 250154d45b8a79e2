//! Constant adhesion γ (paper eq. 2): F_n = K δ + 2α√(K M) δ̇ − γ acts while the
//! particles touch (δ ≥ 0), so a resting contact sits at δ = γ/K and holds any
//! pull below γ; above γ the particles separate and then feel nothing.

mod common;
use common::*;
use grit_mechanical::setup::{ContactParams, Dimension, MechanicalSetup, Motion};
use grit_mechanical::{MechanicalSolver, Vec3};

const R: f64 = 1.0;
const K: f64 = 1.0e4;
const GAMMA: f64 = 0.01 * K * R; // δ = γ/K = 0.01 R
const DIMS: [Dimension; 2] = [Dimension::Three, Dimension::Two];

fn sticky(alpha: f64) -> ContactParams {
    ContactParams {
        adhesion: GAMMA,
        ..contact(K, alpha)
    }
}

/// Particle 0 fixed at the origin, particle 1 at overlap `overlap` along +x in
/// group `motion` (free when None).
fn pair(dim: Dimension, alpha: f64, overlap: f64, motion: Option<Motion>) -> MechanicalSetup {
    let mut a = particle(Vec3::zeros(), Vec3::zeros(), R);
    a.group = 1;
    let mut b = particle(Vec3::new(2.0 * R - overlap, 0.0, 0.0), Vec3::zeros(), R);
    b.group = if motion.is_some() { 2 } else { 0 };
    let mut s = setup(dim, vec![material(1.0, sticky(alpha))], vec![a, b], 0.2);
    s.groups.push(group("wall", Motion::Fixed));
    s.groups.push(group(
        "puller",
        motion.unwrap_or(Motion::Velocity(Vec3::zeros())),
    ));
    s
}

fn overlap(m: &MechanicalSolver) -> f64 {
    let p = m.particles();
    2.0 * R - (p.position[index(m, 1)] - p.position[index(m, 0)]).norm()
}

#[test]
fn resting_contact_sits_at_gamma_over_k() {
    serial(|| {
        for dim in DIMS {
            // starts at half the equilibrium overlap: adhesion pulls it in
            let mut m = MechanicalSolver::new(&pair(dim, 0.5, 0.5 * GAMMA / K, None)).unwrap();
            let mut smallest = f64::INFINITY;
            for _ in 0..5_000 {
                m.step();
                smallest = smallest.min(overlap(&m));
            }
            let d = overlap(&m);
            let expected = GAMMA / K;
            let err = (d - expected).abs() / expected;
            eprintln!(
                "{dim:?}: resting overlap {d:.9e} vs γ/K = {expected:.9e} (rel. error {err:.2e}); \
                 smallest overlap {smallest:.3e}"
            );
            assert!(smallest > 0.0, "the contact never opened");
            // tolerance 1 %
            assert!(err < 1e-2, "{dim:?}: overlap {d}, expected {expected}");
            let v = m.particles().velocity[index(&m, 1)].norm();
            assert!(v < 1e-9, "at rest: {v}");
        }
    })
}

/// Pulls particle 1 (a rigid group under a constant force `pull` along +x)
/// away from the fixed particle 0, starting at overlap `start`; the pull reaches
/// particle 0 through the contact only. Returns (smallest overlap, final overlap,
/// final velocity, final acceleration estimate).
fn pulled(dim: Dimension, pull: f64, start: f64, steps: usize) -> (f64, f64, f64, f64) {
    let motion = Motion::Force {
        axis: 0,
        force: pull,
        velocity: Vec3::zeros(),
    };
    let mut m = MechanicalSolver::new(&pair(dim, 0.5, start, Some(motion))).unwrap();
    let mut smallest = f64::INFINITY;
    let mut v_prev = 0.0;
    for _ in 0..steps {
        v_prev = m.groups()[2].velocity.x;
        m.step();
        smallest = smallest.min(overlap(&m));
    }
    let v = m.groups()[2].velocity.x;
    let accel = (v - v_prev) / m.time_step();
    (smallest, overlap(&m), v, accel)
}

#[test]
fn pull_below_gamma_holds_above_gamma_separates() {
    serial(|| {
        for dim in DIMS {
            let mass = mass_of(dim, 1.0, R);
            // a step pull of γ/2 from the unloaded rest state (δ = γ/K): the damped
            // overshoot stays inside the contact, which settles at δ = (γ − F)/K
            let (smallest, d, v, _) = pulled(dim, 0.5 * GAMMA, GAMMA / K, 5_000);
            let expected = 0.5 * GAMMA / K;
            let err = (d - expected).abs() / expected;
            eprintln!(
                "{dim:?}: pull γ/2: overlap {d:.9e} vs (γ − F)/K = {expected:.9e} (rel. error \
                 {err:.2e}), smallest {smallest:.3e}"
            );
            assert!(smallest > 0.0, "stays together");
            // tolerance 1 %
            assert!(err < 1e-2);
            assert!(v.abs() < 1e-9);

            // a pull of 1.5 γ: separates, then only the pull acts (no adhesion at a distance)
            let (_, d, v, a) = pulled(dim, 1.5 * GAMMA, GAMMA / K, 2_000);
            let free = 1.5 * GAMMA / mass;
            eprintln!(
                "{dim:?}: pull 1.5 γ: gap {:.4e}, speed {v:.4e}, acceleration {a:.9e} vs F/m {free:.9e}",
                -d
            );
            assert!(d < 0.0 && v > 0.0, "separated and moving away");
            // tolerance: round-off
            assert!((a - free).abs() < 1e-9 * free);

            // the threshold is γ: 0.99 γ, applied near its equilibrium (at twice its
            // overlap, so that the damped overshoot stays inside), is held; 1.01 γ is not
            let (smallest, d, _, _) = pulled(dim, 0.99 * GAMMA, 0.02 * GAMMA / K, 5_000);
            let expected = 0.01 * GAMMA / K;
            eprintln!(
                "{dim:?}: pull 0.99 γ: overlap {d:.6e} vs {expected:.6e}, smallest {smallest:.3e}"
            );
            assert!(smallest > 0.0);
            // tolerance 1 %
            assert!((d - expected).abs() < 1e-2 * expected);
            let (_, d, v, _) = pulled(dim, 1.01 * GAMMA, 0.01 * GAMMA / K, 5_000);
            eprintln!("{dim:?}: pull 1.01 γ: gap {:.4e}, speed {v:.4e}", -d);
            assert!(d < 0.0 && v > 0.0, "1.01 γ separates");
        }
    })
}

#[test]
fn adhesion_acts_only_in_contact() {
    serial(|| {
        for dim in DIMS {
            // a free particle at a gap of 0.01 R (inside the neighbour skin) feels nothing
            let mut m = MechanicalSolver::new(&pair(dim, 0.5, -0.01 * R, None)).unwrap();
            for _ in 0..100 {
                m.step();
            }
            assert_eq!(m.contact_count(), 0);
            assert_eq!(m.particles().velocity[index(&m, 1)], Vec3::zeros());
            assert_eq!(m.particles().force[index(&m, 1)], Vec3::zeros());
        }
    })
}
