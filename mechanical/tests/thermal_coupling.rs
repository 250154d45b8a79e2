//! Temperatures acting on the mechanics (docs/coupling.md "Mechanical unit"):
//! thermal expansion of the radii and of the joints, linear softening of the
//! joints, and the conduction pair list handed to the thermal unit
//! (docs/coupling.md "The pair list"), through the solver and through the unit.

mod common;
use common::*;
use grit_coupling::{Causality, Unit, UnitError};
use grit_mechanical::setup::{
    ContactParams, Dimension, GroupSpec, MechanicalSetup, Motion, ParticleSpec, RuptureSpec,
    ThermalCoupling,
};
use grit_mechanical::softening::SofteningLaw;
use grit_mechanical::solver::ConductionPairs;
use grit_mechanical::unit::{Block, MechanicalUnit, PAIR_CAPACITY_KEY, PairBlock};
use grit_mechanical::{MechanicalSolver, Vec3};

const R: f64 = 1.0;
const K: f64 = 1.0e4;
const T_REF: f64 = 300.0;
const T_SOFT: f64 = 500.0;
/// Centre spacing of the bonded chains: surface gap 0.04 R, below the solid
/// tolerance 0.05 R, so joints exist and contacts stay open.
const SPACING: f64 = 2.0 * R * 1.02;
const DIMS: [Dimension; 2] = [Dimension::Three, Dimension::Two];

/// Linear softening to T_s per law (None: none).
fn coupling(expansion: Vec<f64>, softening: Vec<Option<f64>>) -> ThermalCoupling {
    ThermalCoupling {
        reference_temperature: T_REF,
        expansion,
        softening: softening
            .into_iter()
            .map(|t| t.map(|temperature| SofteningLaw::Linear { temperature }))
            .collect(),
        conduction_radius_factor: Vec::new(),
    }
}

fn uniform(m: &MechanicalSolver, t: f64) -> Vec<f64> {
    vec![t; m.particles().len()]
}

#[test]
fn a_free_particle_heated_by_dt_grows_by_beta_dt_r0() {
    serial(|| {
        for dim in DIMS {
            let (r0, beta, dt) = (0.7, 1.3e-4, 85.0);
            let mut s = setup(
                dim,
                vec![
                    material(1.0, contact(K, 0.1)),
                    material(1.0, contact(K, 0.1)),
                ],
                vec![
                    particle(Vec3::zeros(), Vec3::zeros(), r0),
                    particle(Vec3::new(10.0, 0.0, 0.0), Vec3::zeros(), r0),
                ],
                0.2,
            );
            s.particles[1].material = 1;
            s.thermal = Some(coupling(vec![beta, 0.0], vec![]));
            let mut m = MechanicalSolver::new(&s).unwrap();
            let mass = m.particles().mass.clone();
            m.set_temperatures(&uniform(&m, T_REF + dt)).unwrap();
            m.step();
            let (a, b) = (index(&m, 0), index(&m, 1));
            let r = m.particles().radius[a];
            let growth = r - r0;
            eprintln!(
                "{dim:?}: R = {r:.17} for R⁰ = {r0}, ΔR = {growth:.6e} vs β ΔT R⁰ = {:.6e}",
                beta * dt * r0
            );
            // tolerance: round-off, 1e-14 relative to R⁰
            assert!((r - r0 * (1.0 + beta * dt)).abs() <= 1e-14 * r0);
            assert!((growth - beta * dt * r0).abs() <= 1e-14 * r0);
            // β = 0: unchanged; masses unchanged
            assert_eq!(m.particles().radius[b], r0);
            assert_eq!(m.particles().mass, mass);
            assert_eq!(m.reference_radii().unwrap(), [r0, r0]);
            // back at T_ref: R⁰ exactly
            m.set_temperatures(&uniform(&m, T_REF)).unwrap();
            assert_eq!(m.particles().radius[index(&m, 0)], r0);
        }
    })
}

#[test]
fn temperatures_are_refused_without_changing_anything() {
    let mut s = setup(
        Dimension::Three,
        vec![material(1.0, contact(K, 0.1))],
        vec![
            particle(Vec3::zeros(), Vec3::zeros(), R),
            particle(Vec3::new(5.0, 0.0, 0.0), Vec3::zeros(), R),
        ],
        0.2,
    );
    let mut plain = MechanicalSolver::new(&s).unwrap();
    let e = plain.set_temperatures(&[400.0, 400.0]).unwrap_err();
    assert_eq!(e.key(), "thermal");
    s.thermal = Some(coupling(vec![1e-3], vec![]));
    let mut m = MechanicalSolver::new(&s).unwrap();
    assert_eq!(
        m.set_temperatures(&[400.0]).unwrap_err().key(),
        "temperature"
    );
    assert_eq!(
        m.set_temperatures(&[400.0, f64::NAN]).unwrap_err().key(),
        "temperature[1]"
    );
    // 1 + β (T − T_ref) ≤ 0
    let e = m.set_temperatures(&[400.0, T_REF - 1e3]).unwrap_err();
    assert_eq!(e.key(), "temperature[1]");
    assert!(e.to_string().contains("radius ≤ 0"), "{e}");
    assert_eq!(m.particles().radius, [R, R]);
    assert_eq!(m.temperatures().unwrap(), [T_REF, T_REF]);
    // a periodic box too short for the grown radii: 3 (2 R_max + skin) > L
    let mut s = s.clone();
    s.periodic = [true, false, false];
    s.box_lower = Vec3::new(0.0, -10.0, -10.0);
    s.box_upper = Vec3::new(6.5, 10.0, 10.0);
    s.particles[1].position.x = 3.5;
    let mut m = MechanicalSolver::new(&s).unwrap();
    let e = m.set_temperatures(&[T_REF + 100.0; 2]).unwrap_err();
    assert_eq!(e.key(), "domain.periodic");
    assert_eq!(m.particles().radius, [R, R]);
}

/// A straight chain of `n` bonded particles along x (id = place in the chain),
/// all free unless changed, no gravity.
fn chain(dim: Dimension, n: usize, alpha: f64, rupture: RuptureSpec) -> MechanicalSetup {
    let particles = (0..n)
        .map(|k| {
            let mut p = particle(Vec3::new(k as f64 * SPACING, 0.0, 0.0), Vec3::zeros(), R);
            p.solid = Some(0);
            p
        })
        .collect();
    let mut s = setup(dim, vec![material(1.0, contact(K, alpha))], particles, 0.2);
    s.solids.push(solid(bond_law(K, alpha, rupture), 0.05));
    s
}

#[test]
fn a_bonded_bar_heated_uniformly_lengthens_by_beta_dt() {
    serial(|| {
        let n = 10;
        let (beta, dt) = (1e-3, 10.0);
        for dim in DIMS {
            let mut s = chain(dim, n, 0.5, RuptureSpec::Unbreakable);
            s.thermal = Some(coupling(vec![beta], vec![None]));
            let mut m = MechanicalSolver::new(&s).unwrap();
            assert_eq!(m.bond_count(), n - 1);
            let length = |m: &MechanicalSolver| {
                let p = m.particles();
                (p.position[index(m, n - 1)] - p.position[index(m, 0)]).norm()
            };
            let l0 = length(&m);
            m.set_temperatures(&uniform(&m, T_REF + dt)).unwrap();
            let expected = l0 * (1.0 + beta * dt);
            let mut steps = 0;
            let mut previous = f64::INFINITY;
            // settle: the slowest axial mode decays as exp(−ζ₁ω₁t)
            while steps < 40_000 {
                for _ in 0..1000 {
                    m.step();
                }
                steps += 1000;
                let err = (length(&m) - expected).abs() / l0;
                if err < 1e-9 && previous < 1e-9 {
                    break;
                }
                previous = err;
            }
            let l = length(&m);
            let err = (l - expected).abs() / l0;
            let kinetic = m.energies().kinetic;
            eprintln!(
                "{dim:?}: L = {l:.12} vs L₀(1 + βΔT) = {expected:.12} (rel. error {err:.2e}) \
                 after {steps} steps, E_kin {kinetic:.2e}, contacts {}",
                m.contact_count()
            );
            // tolerance 1e-6 relative after settling
            assert!(err < 1e-6, "{dim:?}: L = {l}, expected {expected}");
            assert_eq!(m.contact_count(), 0, "the gaps grow with the bar");
            assert_eq!(m.broken_bonds(), 0);
        }
    })
}

/// Two bonded particles SPACING apart: 0 fixed, 1 in a rigid group moving at
/// `velocity`, α = 0; joint softening with T_soft.
fn driven_pair(dim: Dimension, rupture: RuptureSpec, velocity: Vec3) -> MechanicalSetup {
    let mut s = chain(dim, 2, 0.0, rupture);
    s.particles[0].group = 1;
    s.particles[1].group = 2;
    s.groups.push(group("fixed", Motion::Fixed));
    s.groups.push(group("slider", Motion::Velocity(velocity)));
    s.thermal = Some(coupling(vec![0.0], vec![Some(T_SOFT)]));
    s
}

#[test]
fn halfway_to_t_soft_a_joint_carries_half_the_force_and_breaks_at_half_the_yield_force() {
    serial(|| {
        let fy = 0.005 * K * R;
        for dim in DIMS {
            // stretch and shear: the slider moves along x and z
            let v = Vec3::new(1e-3, 0.0, 5e-4);
            let s = driven_pair(dim, RuptureSpec::Equivalent { yield_force: fy }, v);
            let mut stiff = MechanicalSolver::new(&s).unwrap();
            let mut soft = MechanicalSolver::new(&s).unwrap();
            // T̄ = 400 K, halfway from T_ref = 300 K to T_soft = 500 K: s = ½
            soft.set_temperatures(&[400.0, 400.0]).unwrap();
            assert_eq!(
                soft.bonds().unwrap().thermal.as_ref().unwrap().softening,
                [0.5]
            );
            for _ in 0..200 {
                stiff.step();
                soft.step();
            }
            let (a, b) = (
                stiff.bonds().unwrap().slots[0],
                soft.bonds().unwrap().slots[0],
            );
            let ratio_n = b.normal_force / a.normal_force;
            let ratio_t = b.tangential_force / a.tangential_force;
            let (fa, fb) = (stiff.particles().force[0], soft.particles().force[0]);
            eprintln!(
                "{dim:?}: F₁ {:.6e} → {:.6e} (× {ratio_n}), |F₂| {:.6e} → {:.6e} (× {ratio_t})",
                a.normal_force, b.normal_force, a.tangential_force, b.tangential_force
            );
            // tolerance 1e-12 relative (the kinematics are imposed, the same in both)
            assert!(a.normal_force < 0.0 && a.tangential_force > 0.0);
            assert!((ratio_n - 0.5).abs() < 1e-12 && (ratio_t - 0.5).abs() < 1e-12);
            assert!((fb - 0.5 * fa).norm() < 1e-12 * fa.norm());
            assert!((b.elastic_energy - 0.5 * a.elastic_energy).abs() < 1e-12 * a.elastic_energy);
            // rupture: the softened joint breaks when F_eq reaches s F_y, i.e. at the
            // same stretch as the stiff one, with half the force
            let feq = |m: &MechanicalSolver| {
                let s = m.bonds().unwrap().slots[0];
                (s.normal_force.powi(2) + 3.0 * s.tangential_force.powi(2)).sqrt()
            };
            let mut last = [0.0; 2];
            while stiff.broken_bonds() == 0 {
                last = [feq(&stiff), feq(&soft)];
                stiff.step();
                soft.step();
                assert!(stiff.time() < 1e3, "no rupture");
            }
            let (at_a, at_b) = (feq(&stiff), feq(&soft));
            eprintln!(
                "{dim:?}: broke at F_eq = {at_a:.6} (F_y = {fy}) and {at_b:.6} (s F_y = {}), \
                 last intact F_eq {:.6} and {:.6}",
                0.5 * fy,
                last[0],
                last[1]
            );
            assert_eq!(soft.broken_bonds(), 1, "same step");
            assert!(last[0] < fy && at_a >= fy);
            assert!(last[1] < 0.5 * fy && at_b >= 0.5 * fy);
            // tolerance 1e-12 relative: half the force at the same stretch
            assert!((at_b - 0.5 * at_a).abs() < 1e-12 * at_a);
            // tolerance 1 % on the yield force s F_y (the pull advances F_eq by
            // ~1e-3 F_y per step)
            assert!((at_b - 0.5 * fy).abs() < 1e-2 * 0.5 * fy);
        }
    })
}

#[test]
fn at_t_soft_the_joint_breaks_and_its_energy_is_dissipated() {
    serial(|| {
        for dim in DIMS {
            let s = driven_pair(dim, RuptureSpec::Unbreakable, Vec3::new(1e-3, 0.0, 0.0));
            let mut m = MechanicalSolver::new(&s).unwrap();
            for _ in 0..500 {
                m.step();
            }
            let before = m.energies();
            let stored = m.bonds().unwrap().slots[0].elastic_energy;
            let totals: Vec<f64> = m.particles().dissipated_total.clone();
            assert!(stored > 0.0);
            // T̄ = T_soft: s = 0
            m.set_temperatures(&[T_SOFT - 20.0, T_SOFT + 20.0]).unwrap();
            assert_eq!(m.broken_bonds(), 1);
            assert!(!m.bonds().unwrap().intact[0]);
            assert_eq!(
                m.bond_count(),
                1,
                "bond_count counts every joint made at set-up"
            );
            let after = m.energies();
            let released = after.dissipated.rupture - before.dissipated.rupture;
            // tolerance: round-off; the balance is unchanged by the release
            assert!(
                (released - stored).abs() <= 1e-15 * stored,
                "{released} vs {stored}"
            );
            assert!((after.elastic - (before.elastic - stored)).abs() <= 1e-15 * stored);
            assert!((after.balance() - before.balance()).abs() <= 1e-12 * stored);
            for (i, t) in totals.iter().enumerate() {
                let d = m.particles().dissipated_total[i] - t;
                assert!((d - 0.5 * stored).abs() <= 1e-15 * stored);
            }
            // the next step reports the release in its per-particle dissipation
            m.step();
            let p = m.particles();
            eprintln!(
                "{dim:?}: joint broke at T̄ = T_soft releasing {stored:.6e}; next-step dissipation {:?}",
                p.dissipated
            );
            for &d in &p.dissipated {
                assert!((d - 0.5 * stored).abs() <= 1e-15 * stored, "{d}");
            }
            assert_eq!(p.force[0], Vec3::zeros(), "a broken joint carries nothing");
            // cooling does not mend it
            m.set_temperatures(&[T_REF, T_REF]).unwrap();
            m.step();
            assert_eq!(m.broken_bonds(), 1);
            assert_eq!(m.particles().force[0], Vec3::zeros());
        }
    })
}

/// A bonded 3 × 3 × 3 block (3 × 3 in 2D) of free particles vibrating, α = 0.
fn block(dim: Dimension) -> MechanicalSetup {
    let mut particles = Vec::new();
    let layers = if dim == Dimension::Two { 1 } else { 3 };
    let mut k = 0u64;
    for a in 0..3 {
        for b in 0..layers {
            for c in 0..3 {
                k += 1;
                let x = Vec3::new(a as f64, b as f64, c as f64) * SPACING;
                let mut v = Vec3::new(hash01(k, 1), hash01(k, 2), hash01(k, 3)) - Vec3::repeat(0.5);
                if dim == Dimension::Two {
                    v.y = 0.0;
                }
                let mut p = particle(x, v * 0.2, R);
                p.solid = Some(0);
                particles.push(p);
            }
        }
    }
    let mut s = setup(dim, vec![material(1.0, contact(K, 0.0))], particles, 0.1);
    s.solids
        .push(solid(bond_law(K, 0.0, RuptureSpec::Unbreakable), 0.05));
    s.thermal = Some(coupling(vec![0.0], vec![Some(T_SOFT)]));
    s
}

/// Runs the block 41 × 100 steps; with `heat`, T rises from T_ref to 520 K in
/// 40 stages with a spread of 10 K between particles, so that every joint
/// softens, then breaks. Returns (largest |E_total − E_total,0| / E_kin,0,
/// energy released by softening / E_kin,0, the solver).
fn heated_block(dim: Dimension, heat: bool) -> (f64, f64, MechanicalSolver) {
    let s = block(dim);
    let mut m = MechanicalSolver::new(&s).unwrap();
    let n = s.particles.len();
    let start = m.energies();
    let (e0, scale) = (start.balance(), start.kinetic);
    let mut worst: f64 = 0.0;
    let mut released: f64 = 0.0;
    for stage in 0..=40 {
        if heat {
            let base = T_REF + 220.0 * stage as f64 / 40.0;
            let t: Vec<f64> = (0..n).map(|k| base + 10.0 * hash01(k as u64, 7)).collect();
            let rupture = m.energies().dissipated.rupture;
            m.set_temperatures(&t).unwrap();
            released += m.energies().dissipated.rupture - rupture;
        }
        for _ in 0..100 {
            m.step();
            worst = worst.max((m.energies().balance() - e0).abs() / scale);
        }
    }
    (worst, released / scale, m)
}

#[test]
fn softening_keeps_the_energy_balance() {
    serial(|| {
        for dim in DIMS {
            let (baseline, _, _) = heated_block(dim, false);
            let (worst, released, mut m) = heated_block(dim, true);
            let elastic = m.energies().elastic;
            eprintln!(
                "{dim:?}: {} joints, {} broken; softening released {:.1} % of E_kin,0; largest \
                 |ΔE_total| / E_kin,0 = {worst:.3e} (at constant T: {baseline:.3e}); elastic left {:.1e}",
                m.bond_count(),
                m.broken_bonds(),
                100.0 * released,
                elastic
            );
            assert_eq!(
                m.broken_bonds() as usize,
                m.bond_count(),
                "every joint broke"
            );
            // the test means something: without booking, the balance would be off
            // by the released energy
            assert!(released > 0.05);
            // tolerance 2e-2 of E_kin,0, the Verlet fluctuation bound of the
            // energy tests (tests/energy.rs)
            assert!(worst < 2e-2, "{dim:?}: {worst}");
        }
    })
}

#[test]
fn growth_beyond_half_the_skin_rebuilds_the_neighbour_list() {
    serial(|| {
        for dim in DIMS {
            // surface gap 0.15 > skin 0.1: not neighbours; +0.1 each: overlap 0.05
            let mut s = setup(
                dim,
                vec![material(1.0, contact(K, 0.1))],
                vec![
                    particle(Vec3::zeros(), Vec3::zeros(), R),
                    particle(Vec3::new(2.0 * R + 0.15, 0.0, 0.0), Vec3::zeros(), R),
                ],
                0.2,
            );
            s.thermal = Some(coupling(vec![1e-3], vec![]));
            let mut m = MechanicalSolver::new(&s).unwrap();
            let mut pairs = ConductionPairs::default();
            m.conduction_pairs(&mut pairs);
            assert!(pairs.is_empty());
            let builds = m.neighbours().builds;
            m.set_temperatures(&[T_REF + 100.0; 2]).unwrap();
            m.step();
            assert_eq!(m.neighbours().builds, builds + 1);
            assert_eq!(m.contact_count(), 1);
            m.conduction_pairs(&mut pairs);
            let d = {
                let p = m.particles();
                (p.position[1] - p.position[0]).norm()
            };
            let (r, delta) = (1.1 * R, 2.2 * R - d);
            let a = (0.5 * r * delta).sqrt();
            eprintln!(
                "{dim:?}: overlap {delta:.6e} after the growth, a = {:.6e}",
                pairs.radius[0]
            );
            assert_eq!((pairs.i[0], pairs.j[0], pairs.length[0]), (0, 1, 0.0));
            assert!((pairs.radius[0] - a).abs() < 1e-12 * a);
            // small growth (below skin/2, nothing moves): no rebuild
            let builds = m.neighbours().builds;
            m.set_temperatures(&[T_REF + 101.0; 2]).unwrap();
            m.step();
            assert_eq!(m.neighbours().builds, builds);
        }
    })
}

/// Two spheres (R 1 and 0.5) overlapping by δ = 0.01 along an oblique line,
/// a third within the skin of the first but not touching, and a bonded pair
/// (ids 3 and 4, surface gap 0.03) far away.
fn pair_scene() -> MechanicalSetup {
    let n = Vec3::new(1.0, 0.3, -0.2).normalize();
    let mut particles = vec![
        particle(Vec3::new(0.5, 0.5, 0.5), Vec3::zeros(), 1.0),
        particle(
            Vec3::new(0.5, 0.5, 0.5) + n * (1.5 - 0.01),
            Vec3::zeros(),
            0.5,
        ),
        particle(Vec3::new(0.5, 0.5, 0.5) - n * 2.05, Vec3::zeros(), 1.0),
        particle(Vec3::new(10.0, 0.0, 0.0), Vec3::zeros(), 0.8),
        particle(Vec3::new(10.0, 0.0, 1.63), Vec3::zeros(), 0.8),
    ];
    particles[3].solid = Some(0);
    particles[4].solid = Some(0);
    let mut s = setup(
        Dimension::Three,
        vec![material(1.0, contact(K, 0.1))],
        particles,
        0.2,
    );
    s.solids
        .push(solid(bond_law(K, 0.1, RuptureSpec::Unbreakable), 0.05));
    s
}

#[test]
fn the_pair_list_gives_contact_radii_and_joint_lengths() {
    let s = pair_scene();
    let mut m = MechanicalSolver::new(&s).unwrap();
    let mut pairs = ConductionPairs::default();
    m.conduction_pairs(&mut pairs);
    eprintln!("{pairs:?}");
    assert_eq!(pairs.i, [0, 0, 3]);
    assert_eq!(pairs.j, [1, 2, 4]);
    // a = √(R* δ), R* = 1 × 0.5 / 1.5; tolerance 1e-14 relative
    let a = (1.0 * 0.5 / 1.5 * 0.01f64).sqrt();
    assert!(
        (pairs.radius[0] - a).abs() < 1e-14 * a,
        "{}",
        pairs.radius[0]
    );
    assert_eq!(pairs.length[0], 0.0);
    // within the skin, apart: listed with a = 0
    assert_eq!((pairs.radius[1], pairs.length[1]), (0.0, 0.0));
    // the joint: r_b = min(R_i, R_j), L_b = the centre distance
    assert_eq!(pairs.radius[2], 0.8);
    assert!((pairs.length[2] - 1.63).abs() < 1e-14);
    assert!(pairs.is_bond(2) && !pairs.is_bond(0));
}

/// Brute-force check of the pair list: sorted, unique, ids ascending, every
/// intact joint as a joint, every neighbour-list pair, every touching pair,
/// and the geometry from the minimum-image separation.
fn check_pairs(m: &MechanicalSolver, pairs: &ConductionPairs, within: Option<f64>) {
    let p = m.particles();
    let index = m.index_of_id();
    let n = p.len();
    for k in 1..pairs.len() {
        assert!(
            (pairs.i[k - 1], pairs.j[k - 1]) < (pairs.i[k], pairs.j[k]),
            "sorted, unique"
        );
    }
    let mut bonded = std::collections::BTreeSet::new();
    if let Some(b) = m.bonds() {
        for k in (0..b.len()).filter(|&k| b.intact[k]) {
            let (x, y) = (p.id[b.i[k] as usize], p.id[b.j[k] as usize]);
            bonded.insert((x.min(y), x.max(y)));
        }
    }
    let mut listed = std::collections::BTreeSet::new();
    let nl = m.neighbours();
    for i in 0..n {
        for e in &nl.pairs[nl.start[i] as usize..nl.start[i + 1] as usize] {
            let (x, y) = (p.id[i], p.id[e.j as usize]);
            listed.insert((x.min(y), x.max(y)));
        }
    }
    bonded.extend(m.rigid_links());
    let expected: Vec<(u32, u32)> = listed.union(&bonded).cloned().collect();
    let got: Vec<(u32, u32)> = pairs
        .i
        .iter()
        .cloned()
        .zip(pairs.j.iter().cloned())
        .collect();
    assert_eq!(got, expected);
    for (k, &(a, b)) in got.iter().enumerate() {
        assert!(a < b);
        let (ia, ib) = (index[a as usize] as usize, index[b as usize] as usize);
        let d = m
            .domain()
            .minimum_image(p.position[ib] - p.position[ia])
            .norm();
        let (ra, rb) = (p.radius[ia], p.radius[ib]);
        if bonded.contains(&(a, b)) {
            assert_eq!(pairs.radius[k], ra.min(rb));
            assert!((pairs.length[k] - d).abs() < 1e-12 * d);
        } else {
            let delta = ra + rb - d;
            let r = if delta > 0.0 {
                (ra * rb / (ra + rb) * delta).sqrt()
            } else {
                0.0
            };
            assert!(
                (pairs.radius[k] - r).abs() < 1e-6 * ra.min(rb),
                "{} vs {r}",
                pairs.radius[k]
            );
            assert_eq!(pairs.length[k], 0.0);
        }
    }
    // brute force over all pairs: every touching pair is listed; at a build,
    // every pair within R_i + R_j + skin (`within`) is
    let got: std::collections::BTreeSet<(u32, u32)> = got.into_iter().collect();
    for i in 0..n {
        for j in i + 1..n {
            if !p.free[i] && !p.free[j] && p.group[i] == p.group[j] {
                continue;
            }
            let d = m
                .domain()
                .minimum_image(p.position[j] - p.position[i])
                .norm();
            let reach = p.radius[i] + p.radius[j] + within.unwrap_or(0.0);
            let key = (p.id[i].min(p.id[j]), p.id[i].max(p.id[j]));
            if d < reach * (1.0 - 1e-12) {
                assert!(got.contains(&key), "pair {key:?} at {d} < {reach} missing");
            }
        }
    }
}

const SIDE: usize = 8;

/// A periodic bed (x, y) on a fixed floor with a bonded block thrown onto it,
/// with thermal expansion and softening: every path of the pair list.
fn bed() -> MechanicalSetup {
    let box_side = 2.0 * SIDE as f64;
    let params = ContactParams {
        stiffness: K,
        damping: 0.3,
        adhesion: 1.0,
        friction: 0.5,
        tangential_stiffness: K * 2.0 / 7.0,
    };
    let mut particles: Vec<ParticleSpec> = Vec::new();
    let mut next = 0u64;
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
    for layer in 0..3 {
        for i in 0..SIDE {
            for j in 0..SIDE {
                next += 1;
                let r = 0.8 + 0.15 * hash01(next, 1);
                let x = Vec3::new(
                    2.0 * i as f64 + 1.0 + 0.1 * (hash01(next, 2) - 0.5),
                    2.0 * j as f64 + 1.0 + 0.1 * (hash01(next, 3) - 0.5),
                    2.2 + 2.1 * layer as f64,
                );
                let v = Vec3::new(hash01(next, 4), hash01(next, 5), hash01(next, 6));
                particles.push(particle(x, (v - Vec3::repeat(0.5)) * 2.0, r));
            }
        }
    }
    let (rc, d) = (0.9, 2.0 * 0.9 * 1.02);
    for a in 0..3 {
        for b in 0..3 {
            for c in 0..3 {
                let x = Vec3::new(4.0 + d * a as f64, 4.0 + d * b as f64, 9.0 + d * c as f64);
                let mut p = particle(x, Vec3::new(0.0, 0.0, -3.0), rc);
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
    s.box_upper = Vec3::new(box_side, box_side, 100.0);
    s.gravity = Vec3::new(0.0, 0.0, -9.81);
    s.groups.push(group("floor", Motion::Fixed));
    s.solids.push(solid(
        bond_law(K, 0.3, RuptureSpec::Equivalent { yield_force: 20.0 }),
        0.05,
    ));
    s.thermal = Some(coupling(vec![5e-4], vec![Some(T_SOFT)]));
    s
}

/// Temperatures of stage `k` of the bed runs: a spread that grows with k.
fn bed_temperatures(n: usize, k: usize) -> Vec<f64> {
    (0..n)
        .map(|id| T_REF + 25.0 * k as f64 * hash01(id as u64, 11 + k as u64))
        .collect()
}

#[test]
fn the_pair_list_holds_every_neighbour_and_joint_once_sorted() {
    serial(|| {
        let s = bed();
        let mut m = MechanicalSolver::new(&s).unwrap();
        let mut pairs = ConductionPairs::default();
        m.conduction_pairs(&mut pairs);
        check_pairs(&m, &pairs, Some(s.skin));
        let n = s.particles.len();
        let (mut joints, mut touching, mut cached) = (0, 0, 0);
        for k in 0..8 {
            m.set_temperatures(&bed_temperatures(n, k)).unwrap();
            for _ in 0..25 {
                let builds = m.neighbours().builds;
                m.step();
                m.conduction_pairs(&mut pairs);
                cached += (m.neighbours().builds == builds) as usize;
                check_pairs(&m, &pairs, None);
            }
            let bonds = (0..pairs.len()).filter(|&k| pairs.is_bond(k)).count();
            assert_eq!(bonds as u64 + m.broken_bonds(), m.bond_count() as u64);
            joints = joints.max(bonds);
            touching =
                touching.max((0..pairs.len()).filter(|&k| pairs.radius[k] > 0.0).count() - bonds);
        }
        eprintln!(
            "{} pairs at the end; up to {joints} joints and {touching} touching; {} builds, {cached} \
             of 200 lists from the cached order; {} joints broken",
            pairs.len(),
            m.neighbours().builds,
            m.broken_bonds()
        );
        assert!(joints > 0 && touching > 0 && cached > 100 && m.neighbours().builds > 2);
    })
}

#[test]
fn the_pair_list_does_not_depend_on_the_thread_count() {
    let s = bed();
    let n = s.particles.len();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = MechanicalSolver::new(&s).unwrap();
            let mut pairs = ConductionPairs::default();
            let mut record = Vec::new();
            for k in 0..6 {
                m.set_temperatures(&bed_temperatures(n, k)).unwrap();
                for _ in 0..40 {
                    m.step();
                }
                m.conduction_pairs(&mut pairs);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                record.push((
                    pairs.i.clone(),
                    pairs.j.clone(),
                    bits(&pairs.radius),
                    bits(&pairs.length),
                    bits(&m.particles().radius),
                    m.energies().balance().to_bits(),
                ));
            }
            (record, m.broken_bonds(), m.neighbours().builds)
        })
    };
    let one = run(1);
    let three = run(3);
    eprintln!(
        "{} pairs at the end, {} joints broken, {} builds",
        one.0.last().unwrap().0.len(),
        one.1,
        one.2
    );
    assert!(one.2 > 1, "rebuilds exercised");
    assert_eq!(one, three, "1 and 3 threads agree bit for bit");
}

fn started(u: &mut MechanicalUnit) {
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
}

#[test]
fn a_pair_list_longer_than_the_capacity_fails_the_step() {
    serial(|| {
        // two spheres approaching: no neighbour pair at first, one after a few steps
        let s = setup(
            Dimension::Three,
            vec![material(1.0, contact(K, 0.3))],
            vec![
                particle(Vec3::new(1.06, 0.0, 0.0), Vec3::new(-0.5, 0.0, 0.0), R),
                particle(Vec3::new(-1.06, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), R),
            ],
            0.05,
        );
        let m = MechanicalSolver::new(&s).unwrap();
        let mut u = MechanicalUnit::with_pair_capacity(m, "m", "J", 0);
        started(&mut u);
        let dt = u.solver().time_step();
        let mut t = 0.0;
        let err = loop {
            match u.do_step(t, 10.0 * dt) {
                Ok(()) => t += 10.0 * dt,
                Err(e) => break e,
            }
            assert!(t < 1.0, "the spheres never came within the skin");
        };
        eprintln!("{err}");
        assert!(matches!(err, UnitError::StepFailed(_)));
        let text = err.to_string();
        assert!(
            text.contains("P = 0") && text.contains(PAIR_CAPACITY_KEY),
            "{text}"
        );
        assert_eq!(PAIR_CAPACITY_KEY, "coupling.pair_capacity");
    })
}

/// One row of the docs' value-reference table.
#[derive(Debug)]
struct DocRow {
    /// First reference a + bN + cP as (a, b, c).
    first: (i64, i64, i64),
    /// Name without the index range.
    name: String,
    /// Block length: 'N', 'P', or None for a scalar.
    block: Option<char>,
    causality: String,
    unit: String,
}

fn doc_rows() -> Vec<DocRow> {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/coupling.md"))
        .unwrap();
    let section = doc.split("## Mechanical unit").nth(1).unwrap();
    let section = section.split("\n## ").next().unwrap();
    let mut rows = Vec::new();
    for line in section.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells[0] == "references" || cells[0].starts_with('-') {
            continue;
        }
        // "2 + 6N + 3P .. +4P": the first reference is the part before ".."
        let mut first = (0, 0, 0);
        for term in cells[0].split("..").next().unwrap().split('+') {
            let term = term.trim();
            let (digits, what) =
                term.split_at(term.find(|c: char| c.is_alphabetic()).unwrap_or(term.len()));
            let k: i64 = if digits.is_empty() {
                1
            } else {
                digits.parse().unwrap()
            };
            match what {
                "" => first.0 += k,
                "N" => first.1 += k,
                "P" => first.2 += k,
                other => panic!("term {other}"),
            }
        }
        let name = cells[1].trim_matches('`');
        let (base, block) = match name.split_once('[') {
            Some((b, range)) => (b, Some(if range.contains('N') { 'N' } else { 'P' })),
            None => (name, None),
        };
        rows.push(DocRow {
            first,
            name: base.to_string(),
            block,
            causality: cells[2].to_string(),
            unit: cells[3].to_string(),
        });
    }
    rows
}

#[test]
fn the_unit_layout_is_the_one_of_docs_coupling() {
    let s = pair_scene();
    let (n, p) = (s.particles.len(), 7usize);
    let u = MechanicalUnit::with_pair_capacity(MechanicalSolver::new(&s).unwrap(), "m", "J", p);
    let rows = doc_rows();
    assert_eq!(rows.len(), 18, "{rows:?}");
    let vars: Vec<grit_coupling::Variable> = u.variables().iter().collect();
    let mut k = 0;
    for DocRow {
        first: (a, b, c),
        name,
        block,
        causality,
        unit,
    } in &rows
    {
        let first = (a + b * n as i64 + c * p as i64) as usize;
        assert_eq!(first, k, "{name} starts at {first}");
        let count = match block {
            Some('N') => n,
            Some(_) => p,
            None => 1,
        };
        let unit = match unit.as_str() {
            "length" => "m",
            "energy" => "J",
            "velocity" => "m/s",
            "force" => "J/m",
            other => other,
        };
        let causality = match causality.as_str() {
            "input" => Causality::Input,
            "output" => Causality::Output,
            other => panic!("causality {other}"),
        };
        for slot in 0..count {
            let v = vars[k];
            let expected = match block {
                Some(_) => format!("{name}[{}]", slot + 1),
                None => name.clone(),
            };
            assert_eq!(v.name(), expected);
            assert_eq!(v.value_reference(), k as u32, "{expected}");
            assert_eq!(v.causality(), causality, "{expected}");
            assert_eq!(v.unit(), unit, "{expected}");
            k += 1;
        }
    }
    assert_eq!(k, vars.len(), "no variable beyond the documented ones");
    assert_eq!(k, 2 + 12 * n + 4 * p);
}

#[test]
fn the_unit_applies_temperatures_and_hands_out_radii_pairs_and_softening_heat() {
    serial(|| {
        let mut s = pair_scene();
        // the joint vibrates: it holds elastic energy
        s.particles[4].velocity = Vec3::new(0.0, 0.0, 0.05);
        let beta = 1e-4;
        s.thermal = Some(coupling(vec![beta], vec![Some(T_SOFT)]));
        let n = s.particles.len();
        let mut u = MechanicalUnit::new(MechanicalSolver::new(&s).unwrap(), "m", "J");
        started(&mut u);
        let dt = u.solver().time_step();
        let t_refs: Vec<u32> = (0..n)
            .map(|id| u.reference(Block::Temperature, id))
            .collect();
        let r_refs: Vec<u32> = (0..n).map(|id| u.reference(Block::Radius, id)).collect();
        let h_refs: Vec<u32> = (0..n).map(|id| u.reference(Block::Heat, id)).collect();
        // with thermal coupling T starts at T_ref: radii as given
        assert_eq!(u.temperatures(), vec![T_REF; n]);
        // setting T does nothing until the next step
        let temps = [350.0, 320.0, 300.0, 400.0, 400.0];
        u.set_real(&t_refs, &temps).unwrap();
        let mut radii = vec![0.0; n];
        u.get_real(&r_refs, &mut radii).unwrap();
        assert_eq!(
            radii,
            s.particles.iter().map(|p| p.radius).collect::<Vec<_>>()
        );
        u.do_step(0.0, 3.0 * dt).unwrap();
        u.get_real(&r_refs, &mut radii).unwrap();
        for id in 0..n {
            let r0 = s.particles[id].radius;
            let expected = r0 * (1.0 + beta * (temps[id] - T_REF));
            assert!(
                (radii[id] - expected).abs() <= 1e-14 * r0,
                "radius[{}]",
                id + 1
            );
        }
        assert_eq!(
            u.solver()
                .bonds()
                .unwrap()
                .thermal
                .as_ref()
                .unwrap()
                .softening,
            [0.5],
            "T̄ = 400 K"
        );
        // pair outputs: the solver's list, ids from 1, 0 past pair_count
        let mut pairs = ConductionPairs::default();
        let mut m = MechanicalSolver::new(&s).unwrap();
        m.set_temperatures(&temps).unwrap();
        for _ in 0..3 {
            m.step();
        }
        m.conduction_pairs(&mut pairs);
        let mut count = [0.0];
        u.get_real(&[u.pair_count_reference()], &mut count).unwrap();
        assert_eq!(count[0], pairs.len() as f64);
        for (b, values) in [
            (
                PairBlock::I,
                pairs.i.iter().map(|&i| (i + 1) as f64).collect::<Vec<_>>(),
            ),
            (
                PairBlock::J,
                pairs.j.iter().map(|&j| (j + 1) as f64).collect(),
            ),
            (PairBlock::Radius, pairs.radius.clone()),
            (PairBlock::Length, pairs.length.clone()),
        ] {
            let refs: Vec<u32> = (0..u.pair_capacity())
                .map(|k| u.pair_reference(b, k))
                .collect();
            let mut out = vec![f64::NAN; refs.len()];
            u.get_real(&refs, &mut out).unwrap();
            assert_eq!(out[..values.len()], values[..], "{b:?}");
            assert!(out[values.len()..].iter().all(|&x| x == 0.0));
        }
        // heated to T̄ = T_soft, the joint breaks and its energy goes to heat
        let mut heat = vec![0.0; n];
        u.get_real(&h_refs, &mut heat).unwrap();
        let before = u.solver().particles().dissipated_total.clone();
        let e_joint = u.solver().bonds().unwrap().slots[0].elastic_energy;
        assert!(e_joint > 0.0);
        let mut hot = temps;
        hot[3] = T_SOFT;
        hot[4] = T_SOFT;
        u.set_real(&t_refs, &hot).unwrap();
        u.do_step(3.0 * dt, dt).unwrap();
        assert_eq!(u.solver().broken_bonds(), 1);
        u.get_real(&h_refs, &mut heat).unwrap();
        let index = u.solver().index_of_id();
        let p = u.solver().particles();
        for id in [3, 4] {
            let i = index[id] as usize;
            let total = p.dissipated_total[i] - before[i];
            eprintln!(
                "heat[{}] = {:.6e} (joint energy {e_joint:.6e}, ½ = {:.6e})",
                id + 1,
                heat[id],
                0.5 * e_joint
            );
            // the step's heat is the release plus the step's own damping
            assert!((heat[id] - total).abs() <= 1e-14 * total.abs().max(1e-300));
            assert!(heat[id] >= 0.5 * e_joint * (1.0 - 1e-12));
        }
    })
}

/// A matrix joint softened by the tanh law of the coupled cuts (Gibson et al.
/// 2006: midpoint 453.15 K, width 20 K, residual 0.02) at T̄ = 460 K: its
/// s = P(460)/P(T_ref), and pulled apart it breaks when its tension reaches
/// s F_n,r, within one step's force increment.
#[test]
fn a_softened_matrix_joint_breaks_at_the_softened_strength() {
    serial(|| {
        let (normal, tangential) = (0.002 * K * R, 0.001 * K * R);
        let law = SofteningLaw::Tanh {
            temperature: 453.15,
            width: 20.0,
            residual: 0.02,
        };
        let s_expected = law.factor(460.0, T_REF);
        assert!(s_expected > 0.3 && s_expected < 0.5, "{s_expected}");
        for dim in DIMS {
            let mut s = driven_pair(
                dim,
                RuptureSpec::Separate { normal, tangential },
                Vec3::new(1e-3, 0.0, 0.0),
            );
            s.thermal.as_mut().unwrap().softening = vec![Some(law.clone())];
            let mut m = MechanicalSolver::new(&s).unwrap();
            m.set_temperatures(&[460.0, 460.0]).unwrap();
            let got = m.bonds().unwrap().thermal.as_ref().unwrap().softening[0];
            assert!((got - s_expected).abs() < 1e-15, "{got} {s_expected}");
            let tension = |m: &MechanicalSolver| -m.bonds().unwrap().slots[0].normal_force;
            let (mut last, mut before) = (0.0, 0.0);
            while m.broken_bonds() == 0 {
                before = last;
                last = tension(&m);
                m.step();
                assert!(m.time() < 1e4, "no rupture");
            }
            let limit = s_expected * normal;
            let increment = last - before;
            eprintln!(
                "{dim:?}: s = {s_expected:.6}, last intact tension {last:.6e}, s F_n = {limit:.6e}, step increment {increment:.3e}"
            );
            assert!(last < limit && last + 1.01 * increment >= limit);
        }
    })
}

/// A measured softening curve extrapolated below zero: the temperatures that
/// would give a joint s < 0 are refused, naming its particles and T̄, and
/// nothing changes.
#[test]
fn a_softening_table_below_zero_refuses_the_temperatures() {
    serial(|| {
        let mut s = driven_pair(
            Dimension::Two,
            RuptureSpec::Unbreakable,
            Vec3::new(1e-3, 0.0, 0.0),
        );
        // P = 1 at 300 K, 0.5 at 400 K: zero at 500 K, −0.1 at 520 K
        s.thermal.as_mut().unwrap().softening = vec![Some(SofteningLaw::Table {
            points: vec![(300.0, 1.0), (400.0, 0.5)],
        })];
        let mut m = MechanicalSolver::new(&s).unwrap();
        m.set_temperatures(&[450.0, 450.0]).unwrap();
        let s_of = |m: &MechanicalSolver| m.bonds().unwrap().thermal.as_ref().unwrap().softening[0];
        assert!((s_of(&m) - 0.25).abs() < 1e-15);
        let e = m.set_temperatures(&[500.0, 540.0]).unwrap_err().to_string();
        eprintln!("{e}");
        assert!(
            e.contains("particles 0 and 1") && e.contains("T̄ = 520 K") && e.contains("< 0"),
            "{e}"
        );
        assert!((s_of(&m) - 0.25).abs() < 1e-15, "unchanged");
        assert_eq!(m.broken_bonds(), 0);
    })
}

/// A law's conduction radius factor widens its joints in the pair list.
#[test]
fn a_joint_conductivity_widens_the_conduction_radius() {
    serial(|| {
        let mut s = chain(Dimension::Two, 3, 0.0, RuptureSpec::Unbreakable);
        s.thermal = Some(coupling(vec![0.0], vec![None]));
        let mut pairs = ConductionPairs::default();
        let mut plain = MechanicalSolver::new(&s).unwrap();
        plain.conduction_pairs(&mut pairs);
        let before = pairs.clone();
        s.thermal.as_mut().unwrap().conduction_radius_factor = vec![3.0];
        let mut wide = MechanicalSolver::new(&s).unwrap();
        wide.conduction_pairs(&mut pairs);
        let joints: Vec<usize> = (0..pairs.len()).filter(|&k| pairs.is_bond(k)).collect();
        assert_eq!(joints.len(), 2);
        for k in joints {
            assert_eq!(pairs.radius[k], 3.0 * before.radius[k]);
            assert_eq!(pairs.length[k], before.length[k]);
        }
        s.thermal.as_mut().unwrap().conduction_radius_factor = vec![0.0];
        let e = MechanicalSolver::new(&s).unwrap_err();
        assert_eq!(e.key(), "thermal.conduction_radius_factor[0]");
    })
}

/// A chain of one solid moving as one rigid group gets no joint (it would
/// carry no force) but its neighbours are rigid links in the pair list, with
/// a joint's geometry, so that a rigid tool conducts; a free chain gets the
/// joints and no link.
#[test]
fn a_rigid_group_of_a_solid_conducts_through_rigid_links() {
    serial(|| {
        let mut s = chain(Dimension::Two, 4, 0.0, RuptureSpec::Unbreakable);
        let mut free = MechanicalSolver::new(&s).unwrap();
        assert_eq!((free.bond_count(), free.rigid_links().count()), (3, 0));
        s.groups.push(GroupSpec {
            name: "tool".into(),
            motion: Motion::Velocity(Vec3::new(1.0, 0.0, 0.0)),
            ramp: Default::default(),
            rotation: Default::default(),
            centre: None,
        });
        s.particles.iter_mut().for_each(|p| p.group = 1);
        let mut rigid = MechanicalSolver::new(&s).unwrap();
        assert_eq!(rigid.bond_count(), 0);
        let links: Vec<(u32, u32)> = rigid.rigid_links().collect();
        assert_eq!(links, [(0, 1), (1, 2), (2, 3)]);
        let (mut a, mut b) = (ConductionPairs::default(), ConductionPairs::default());
        free.conduction_pairs(&mut a);
        rigid.conduction_pairs(&mut b);
        let joints = |p: &ConductionPairs| -> Vec<(u32, u32, f64, f64)> {
            (0..p.len())
                .filter(|&k| p.is_bond(k))
                .map(|k| (p.i[k], p.j[k], p.radius[k], p.length[k]))
                .collect()
        };
        assert_eq!(joints(&b).len(), 3);
        assert_eq!(joints(&a), joints(&b));
        // moved as one, the links keep their geometry
        for _ in 0..20 {
            rigid.step();
        }
        rigid.conduction_pairs(&mut b);
        for (x, y) in joints(&a).iter().zip(joints(&b)) {
            assert_eq!((x.0, x.1, x.2), (y.0, y.1, y.2));
            assert!((x.3 - y.3).abs() < 1e-12 * x.3);
        }
        check_pairs(&rigid, &b, None);
        // a restored state keeps the links (they are of the set-up)
        let mut again = MechanicalSolver::new(&s).unwrap();
        again.restore(rigid.state()).unwrap();
        let mut c = ConductionPairs::default();
        again.conduction_pairs(&mut c);
        assert_eq!(c, b);
    })
}

/// Softening is not undone on cooling: a stretched joint softened at 460 K
/// keeps its s when its particles go back to T_ref, so its stored energy
/// does not grow out of the heat (no negative heat, no particle below the
/// ambient), and heated again it softens further.
#[test]
fn a_cooled_joint_keeps_its_softening() {
    serial(|| {
        let law = SofteningLaw::Tanh {
            temperature: 453.15,
            width: 20.0,
            residual: 0.02,
        };
        let mut s = driven_pair(
            Dimension::Two,
            RuptureSpec::Unbreakable,
            Vec3::new(1e-3, 0.0, 0.0),
        );
        s.thermal.as_mut().unwrap().softening = vec![Some(law.clone())];
        let mut m = MechanicalSolver::new(&s).unwrap();
        for _ in 0..100 {
            m.step();
        }
        let soft = |m: &MechanicalSolver| m.bonds().unwrap().thermal.as_ref().unwrap().softening[0];
        let energy = |m: &MechanicalSolver| m.bonds().unwrap().slots[0].elastic_energy;
        m.set_temperatures(&[460.0, 460.0]).unwrap();
        let (s_hot, e_hot) = (soft(&m), energy(&m));
        assert!((s_hot - law.factor(460.0, T_REF)).abs() < 1e-15);
        let heat_before = m.particles().dissipated_total.iter().sum::<f64>();
        m.set_temperatures(&[T_REF, T_REF]).unwrap();
        assert_eq!(soft(&m), s_hot, "cooling keeps s");
        assert_eq!(energy(&m), e_hot, "and the stored energy");
        assert_eq!(
            m.particles().dissipated_total.iter().sum::<f64>(),
            heat_before,
            "no heat taken back"
        );
        m.set_temperatures(&[470.0, 470.0]).unwrap();
        assert!((soft(&m) - law.factor(470.0, T_REF)).abs() < 1e-15);
        assert!(soft(&m) < s_hot);
    })
}
