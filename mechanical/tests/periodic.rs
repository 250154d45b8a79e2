//! Periodic boundaries: particles interact with the images of their partners
//! across the box faces (contacts and solid joints), and a periodic axis too
//! short for three cells is refused.

mod common;
use common::*;
use grit_mechanical::setup::{Dimension, MechanicalSetup, RuptureSpec};
use grit_mechanical::{MechanicalSolver, SetupError, Vec3};

const R: f64 = 1.0;
const K: f64 = 1.0e4;
const L: f64 = 10.0;
const DIMS: [Dimension; 2] = [Dimension::Three, Dimension::Two];

/// Box [0, L) periodic along x only.
fn periodic_x(mut s: MechanicalSetup) -> MechanicalSetup {
    s.periodic = [true, false, false];
    s.box_lower = Vec3::new(0.0, -L, -L);
    s.box_upper = Vec3::new(L, L, L);
    s
}

#[test]
fn spheres_bounce_across_the_periodic_boundary() {
    serial(|| {
        for dim in DIMS {
            // A just left of x = L moving +x, B just right of x = 0 moving −x: their
            // minimum-image gap is R, their direct distance L − 3R
            let (va, vb) = (1.0, -0.5);
            let s = periodic_x(setup(
                dim,
                vec![material(1.0, contact(K, 0.0))],
                vec![
                    particle(Vec3::new(L - 1.5 * R, 0.0, 0.0), Vec3::new(va, 0.0, 0.0), R),
                    particle(Vec3::new(1.5 * R, 0.0, 0.0), Vec3::new(vb, 0.0, 0.0), R),
                ],
                // Verlet's restitution error comes from the two steps that straddle
                // the kink of the force at δ = 0 (a phase-dependent local velocity
                // error of order (ωΔt)² there): 8e-6 at 0.01 Δt_c, 1.6e-6 at
                // 0.002 Δt_c, 2e-7 at 0.000625 Δt_c, the same with or without the boundary
                0.0005,
            ));
            let mut m = MechanicalSolver::new(&s).unwrap();
            let (mut direct, mut image) = (f64::INFINITY, f64::INFINITY);
            let mut touched = false;
            // run until they are apart again by more than R
            loop {
                m.step();
                let p = m.particles();
                let (a, b) = (index(&m, 0), index(&m, 1));
                let d = p.position[b] - p.position[a];
                direct = direct.min(d.norm());
                let through = m.domain().minimum_image(d).norm();
                image = image.min(through);
                touched |= through < 2.0 * R;
                if touched && through > 3.0 * R {
                    break;
                }
                assert!(m.time() < 10.0, "no collision");
            }
            let p = m.particles();
            let (a, b) = (index(&m, 0), index(&m, 1));
            let (va2, vb2) = (p.velocity[a].x, p.velocity[b].x);
            let err = ((va2 - vb) / vb).abs().max(((vb2 - va) / va).abs());
            eprintln!(
                "{dim:?}: after the bounce v_A = {va2:.10} (was v_B = {vb}), v_B = {vb2:.10} (was v_A \
                 = {va}), rel. error {err:.2e}; closest image distance {image:.6}, closest direct \
                 distance {direct:.6}"
            );
            assert!(image < 2.0 * R, "they touched through the boundary");
            assert!(
                direct > L - 4.0 * R,
                "they never approached directly: {direct}"
            );
            // equal masses, α = 0: velocities exchanged, tolerance 1e-6 relative
            assert!(err < 1e-6, "{dim:?}: v_A = {va2}, v_B = {vb2}");
            assert!(p.velocity[a].y == 0.0 && p.velocity[a].z == 0.0);
        }
    })
}

#[test]
fn short_periodic_axis_is_refused() {
    serial(|| {
        for dim in DIMS {
            let make = |length: f64| {
                let mut s = periodic_x(setup(
                    dim,
                    vec![material(1.0, contact(K, 0.0))],
                    vec![particle(Vec3::new(1.0, 0.0, 0.0), Vec3::zeros(), R)],
                    0.1,
                ));
                s.box_upper.x = length;
                s
            };
            let skin = make(L).skin;
            let limit = 3.0 * (2.0 * R + skin);
            let err = MechanicalSolver::new(&make(0.99 * limit)).unwrap_err();
            let message = err.to_string();
            eprintln!("{dim:?}: {message}");
            assert!(matches!(err, SetupError::Invalid { .. }));
            assert_eq!(err.key(), "domain.periodic");
            assert!(message.starts_with("domain.periodic"), "{message}");
            assert!(message.contains(&format!("{limit:e}")), "{message}");
            // just above the limit is accepted
            assert!(MechanicalSolver::new(&make(1.01 * limit)).is_ok());
        }
    })
}

/// Two bonded particles at rest, centre spacing 2.04 R, solid tolerance 0.05.
fn bonded_pair(dim: Dimension, xa: f64, velocity: Vec3, rupture: RuptureSpec) -> MechanicalSetup {
    let d = 2.04 * R;
    let mut a = particle(Vec3::new(xa, 0.0, 0.0), velocity, R);
    let mut b = particle(Vec3::new(xa + d, 0.0, 0.0), velocity, R);
    if b.position.x >= L {
        b.position.x -= L;
    }
    a.solid = Some(0);
    b.solid = Some(0);
    let mut s = periodic_x(setup(
        dim,
        vec![material(1.0, contact(K, 0.0))],
        vec![a, b],
        0.1,
    ));
    s.solids.push(solid(bond_law(K, 0.0, rupture), 0.05));
    s
}

#[test]
fn joint_across_the_boundary_is_at_rest_at_set_up() {
    // A joint created between a particle near x = L and one near x = 0 must use
    // the minimum image from the first force evaluation on.
    serial(|| {
        for dim in DIMS {
            for rupture in [
                RuptureSpec::Unbreakable,
                RuptureSpec::Equivalent { yield_force: 50.0 },
            ] {
                let s = bonded_pair(dim, L - 1.02 * R, Vec3::zeros(), rupture);
                let mut m = MechanicalSolver::new(&s).unwrap();
                assert_eq!(m.bond_count(), 1, "the joint is found through the boundary");
                let f0 = m.particles().force[index(&m, 0)];
                let elastic0 = m.energies().elastic;
                for _ in 0..100 {
                    m.step();
                }
                let p = m.particles();
                let moved = (p.position[index(&m, 0)] - s.particles[0].position).norm();
                eprintln!(
                    "{dim:?} {rupture:?}: force at set-up {:.3e}, elastic energy {elastic0:.3e}, \
                     broken {}, displacement after 100 steps {moved:.3e}",
                    f0.norm(),
                    m.broken_bonds()
                );
                // a joint at its rest length carries no force (tolerance: round-off)
                assert!(f0.norm() < 1e-9 * K * R, "{dim:?}: force {f0} at rest");
                assert!(elastic0.abs() < 1e-12 * K * R * R);
                assert_eq!(
                    m.broken_bonds(),
                    0,
                    "{dim:?}: a joint at rest does not break"
                );
                assert!(moved < 1e-12, "{dim:?}: moved by {moved}");
            }
        }
    })
}

#[test]
fn bonded_pair_drifts_through_the_boundary_intact() {
    // A bonded pair translating along x crosses x = L several times: positions are
    // wrapped and particles re-sorted at rebuilds, the joint keeps its length.
    serial(|| {
        for dim in DIMS {
            let s = bonded_pair(
                dim,
                2.0,
                Vec3::new(5.0, 0.0, 0.0),
                RuptureSpec::Equivalent { yield_force: 50.0 },
            );
            let mut m = MechanicalSolver::new(&s).unwrap();
            let mut worst: f64 = 0.0;
            while m.time() * 5.0 < 3.0 * L {
                m.step();
                let p = m.particles();
                let d = m
                    .domain()
                    .minimum_image(p.position[index(&m, 1)] - p.position[index(&m, 0)]);
                worst = worst.max((d.norm() - 2.04 * R).abs());
            }
            let bond = m.bonds().unwrap().slots[0];
            eprintln!(
                "{dim:?}: after {} rebuilds, spacing error {worst:.3e}, F₁ {:.3e}, broken {}",
                m.neighbours().builds,
                bond.normal_force,
                m.broken_bonds()
            );
            assert!(m.neighbours().builds > 10);
            assert_eq!(m.broken_bonds(), 0);
            // rigid translation: tolerance round-off
            assert!(worst < 1e-9, "spacing changed by {worst}");
        }
    })
}
