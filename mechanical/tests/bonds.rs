//! DESIGN.md §6 case 3: a bonded chain against the analytic series-spring
//! values (stiffness, lowest axial mode), rupture at the yield force of paper
//! eq. 6 (traction only), and the tangential joint force F₂ = k l of eq. 5.

mod common;
use common::*;
use grit_mechanical::setup::{Dimension, MechanicalSetup, Motion, RuptureSpec};
use grit_mechanical::{MechanicalSolver, Vec3};

const R: f64 = 1.0;
const RHO: f64 = 1.0;
/// Joint normal stiffness K (the contact spring has the same value).
const K: f64 = 1.0e4;
/// Centre spacing 2R(1 + 0.02): surface gap 0.04 R, below the solid tolerance
/// 0.05 R, so joints exist but contacts stay open in traction.
const SPACING: f64 = 2.0 * R * 1.02;
const TOLERANCE: f64 = 0.05;
/// Step fraction. Δt_c is the two-body limit; a chain's shortest mode is
/// faster (2√(K/m) against √(2K/m)) and, with α = 0.5, more damped (ζ = √2 α):
/// it turns unstable above ≈ 0.59 Δt_c in traction, and, with
/// `contact_while_bonded`, above ≈ 0.33 Δt_c in compression, where the
/// contacts close and act in parallel with the joints.
const FRACTION: f64 = 0.2;

/// A straight chain of `n` particles along x (id = position along the chain),
/// all in solid 0. Groups: 0 free, 1 fixed, 2 = `end` (the last particle).
/// Particle 0 is fixed; the last one is in group 2 unless `end` is None.
fn chain(
    dim: Dimension,
    n: usize,
    alpha: f64,
    rupture: RuptureSpec,
    end: Option<Motion>,
    fraction: f64,
) -> MechanicalSetup {
    let particles = (0..n)
        .map(|k| {
            let mut p = particle(Vec3::new(k as f64 * SPACING, 0.0, 0.0), Vec3::zeros(), R);
            p.solid = Some(0);
            p.group = match k {
                0 => 1,
                _ if k == n - 1 && end.is_some() => 2,
                _ => 0,
            };
            p
        })
        .collect();
    let mut s = setup(
        dim,
        vec![material(RHO, contact(K, alpha))],
        particles,
        fraction,
    );
    s.groups.push(group("anchor", Motion::Fixed));
    s.groups
        .push(group("end", end.unwrap_or(Motion::Velocity(Vec3::zeros()))));
    s.solids.push(solid(bond_law(K, alpha, rupture), TOLERANCE));
    s
}

const DIMS: [Dimension; 2] = [Dimension::Three, Dimension::Two];

#[test]
fn chain_stretches_as_springs_in_series() {
    serial(|| {
        let n = 10;
        let force = 0.01 * K * R; // 0.01 R per joint
        for dim in DIMS {
            let s = chain(
                dim,
                n,
                0.5,
                RuptureSpec::Unbreakable,
                Some(Motion::Force {
                    axis: 0,
                    force,
                    velocity: Vec3::zeros(),
                }),
                FRACTION,
            );
            let mut m = MechanicalSolver::new(&s).unwrap();
            assert_eq!(m.bond_count(), n - 1, "one joint between neighbours only");
            // slowest mode decays as exp(−ζ₁ω₁t), ζ₁ω₁ ≈ 0.01 ω₀: 10⁴ steps of 0.17/ω₀ settle it
            for _ in 0..10_000 {
                m.step();
            }
            let (first, last) = (index(&m, 0), index(&m, n - 1));
            let p = m.particles();
            let elongation = p.position[last].x - p.position[first].x - (n - 1) as f64 * SPACING;
            let expected = force * (n - 1) as f64 / K; // n − 1 springs in series
            let err = (elongation - expected).abs() / expected;
            let reaction = m.group_force(2).x;
            let err_force = (reaction + force).abs() / force;
            eprintln!(
                "{dim:?}: elongation {elongation:.9e} vs {expected:.9e} (rel. error {err:.2e}), \
                 end force {reaction:.9e} vs {:.9e} (rel. error {err_force:.2e})",
                -force
            );
            // tolerance 0.1 % (DESIGN §6 case 3)
            assert!(
                err < 1e-3,
                "{dim:?}: elongation {elongation}, expected {expected}"
            );
            assert!(
                err_force < 1e-3,
                "{dim:?}: end force {reaction}, expected {}",
                -force
            );
            assert!(p.position[last].y == 0.0 && p.position[last].z == 0.0);
        }
    })
}

#[test]
fn lowest_axial_mode_has_the_discrete_chain_frequency() {
    serial(|| {
        // Fixed–free chain: particle 0 fixed, 1..=N free, N joints. Its modes are
        // u_n = sin((2k−1) n π/(2N+1)), ω_k = 2√(K/m) sin((2k−1)π/(2(2N+1))); for
        // long waves the chain is a bar with wave speed c = d √(K/m) (d the spacing),
        // and ω₁ ≈ c (π/2) / ((N + ½) d).
        //
        // Joints take their rest length from the set-up positions, so the chain cannot
        // start displaced in the mode shape at rest; it starts undeformed with the
        // mode shape as its velocity field, v_n = V sin(nθ): u_N(t) ∝ sin(ω₁ t), whose
        // zero crossings are half a period apart.
        let n_free = 10;
        let theta = std::f64::consts::PI / (2 * n_free + 1) as f64;
        for dim in DIMS {
            let mass = mass_of(dim, RHO, R);
            let omega0 = (K / mass).sqrt();
            let omega1 = 2.0 * omega0 * (0.5 * theta).sin();
            let amplitude = 1e-3 * R; // ≪ the 0.04 R gap
            let mut s = chain(dim, n_free + 1, 0.0, RuptureSpec::Unbreakable, None, 0.1);
            for (k, p) in s.particles.iter_mut().enumerate().skip(1) {
                p.velocity = Vec3::new(amplitude * omega1 * (k as f64 * theta).sin(), 0.0, 0.0);
            }
            let mut m = MechanicalSolver::new(&s).unwrap();
            let x_end = s.particles[n_free].position.x;
            let u = |m: &MechanicalSolver| m.particles().position[index(m, n_free)].x - x_end;
            let mut crossings = Vec::new();
            // the displacement starts at 0: skip t = 0, collect 10 later crossings
            m.step();
            let mut previous = (m.time(), u(&m));
            while crossings.len() < 10 {
                m.step();
                let now = (m.time(), u(&m));
                if now.1 == 0.0 || (now.1 > 0.0) != (previous.1 > 0.0) {
                    crossings.push(
                        previous.0 + (now.0 - previous.0) * previous.1 / (previous.1 - now.1),
                    );
                }
                previous = now;
                assert!(m.time() < 1e3 / omega1, "no oscillation");
            }
            let half_period = (crossings[9] - crossings[0]) / 9.0;
            let measured = std::f64::consts::PI / half_period;
            let err = (measured - omega1).abs() / omega1;
            eprintln!(
                "{dim:?}: ω₁ = {measured:.7} vs 2√(K/m) sin(π/(2(2N+1))) = {omega1:.7} (rel. error {err:.2e}); \
                 c = d√(K/m) = {:.4}",
                SPACING * omega0
            );
            // tolerance 0.5 % (Verlet's own phase error here is (ω₁Δt)²/24 ≈ 2e-5)
            assert!(err < 5e-3, "{dim:?}: ω₁ = {measured}, expected {omega1}");
        }
    })
}

/// Result of a slow pull of a chain of `n` particles.
struct Pull {
    /// Largest |F| on the pulled group over the steps before the first break.
    max_force: f64,
    /// Joints broken at the step of the first break (0 if none broke).
    first_broken: u64,
    /// Elongation v t at the first break (or at the end).
    elongation: f64,
    /// Expected elongation at which the end joint reaches `limit`.
    expected_elongation: f64,
    /// Whether the broken joint is the one at the pulled end.
    end_joint_broke: bool,
    detached_at_break: u64,
    broken_total: u64,
    /// |F| on the pulled group at the end and its quasi-static value.
    final_force: f64,
    expected_final_force: f64,
}

/// Pulls the chain's right end at constant speed `speed` (in units of the
/// long-wave speed c) until the first joint breaks or the elongation v t
/// reaches `max_elongation`. `limit` is the traction |F₁| at which a joint breaks.
///
/// A small gravity along −x (a tension gradient of m g per joint, 0.2 % of
/// the limit) makes the joint at the pulled end the most loaded one: without it
/// every joint of a uniform chain pulled quasi-statically carries the same
/// tension, and all would reach the limit in the same step.
fn pull(dim: Dimension, rupture: RuptureSpec, limit: f64, speed: f64, max_elongation: f64) -> Pull {
    let n = 10;
    let alpha = 0.5;
    let mass = mass_of(dim, RHO, R);
    let c = SPACING * (K / mass).sqrt();
    let v = speed * c;
    let mut s = chain(
        dim,
        n,
        alpha,
        rupture,
        Some(Motion::Velocity(Vec3::new(v, 0.0, 0.0))),
        FRACTION,
    );
    let mg = 2e-3 * limit;
    s.gravity = Vec3::new(-mg / mass, 0.0, 0.0);
    let mut m = MechanicalSolver::new(&s).unwrap();
    let joints = (n - 1) as f64;
    // quasi-static: every joint opens at v/(n−1); the damping force c_b v/(n−1)
    // uses M = m for the joints at the two ends (a fixed or rigid partner), m/2 inside
    let c_end = 2.0 * alpha * (K * mass).sqrt();
    let c_in = 2.0 * alpha * (K * 0.5 * mass).sqrt();
    let damping_sum = (2.0 * c_end + (n - 3) as f64 * c_in) * v / joints;
    let gravity_sum = mg * (joints - 1.0) * joints / 2.0;
    // Σ_joints (T_b − c_b v/(n−1)) / K = v t, with T_b = T_end − (n−2−b) m g
    let elongation_at = |tension: f64| (joints * tension - gravity_sum - damping_sum) / K;
    let tension_at = |elongation: f64| (K * elongation + gravity_sum + damping_sum) / joints;
    let mut max_force: f64 = 0.0;
    let mut result = None;
    while v * m.time() < max_elongation {
        m.step();
        if m.broken_bonds() > 0 {
            let bonds = m.bonds().unwrap();
            let end = index(&m, n - 1) as u32;
            let broke: Vec<usize> = (0..bonds.len()).filter(|&b| !bonds.intact[b]).collect();
            let end_joint_broke =
                broke.len() == 1 && (bonds.i[broke[0]] == end || bonds.j[broke[0]] == end);
            result = Some((
                m.broken_bonds(),
                v * m.time(),
                end_joint_broke,
                m.detached(0),
            ));
            break;
        }
        max_force = max_force.max(m.group_force(2).norm());
    }
    let (first_broken, elongation, end_joint_broke, detached_at_break) =
        result.unwrap_or((0, v * m.time(), false, 0));
    Pull {
        max_force,
        first_broken,
        elongation,
        expected_elongation: elongation_at(limit),
        end_joint_broke,
        detached_at_break,
        broken_total: m.broken_bonds(),
        final_force: m.group_force(2).norm(),
        expected_final_force: tension_at(v * m.time()),
    }
}

fn check_first_rupture(what: &str, dim: Dimension, p: &Pull, limit: f64) {
    let err_force = (p.max_force - limit).abs() / limit;
    let err_elong = (p.elongation - p.expected_elongation).abs() / p.expected_elongation;
    eprintln!(
        "{what} {dim:?}: largest pull before the first break {:.6} vs limit {limit} (rel. error \
         {err_force:.2e}); elongation at break {:.6e} vs {:.6e} (rel. error {err_elong:.2e}); \
         {} joint(s) broke first",
        p.max_force, p.elongation, p.expected_elongation, p.first_broken
    );
    assert_eq!(
        p.first_broken, 1,
        "{what} {dim:?}: exactly one joint breaks first"
    );
    assert_eq!(p.broken_total, 1, "broken_bonds() counts it");
    assert!(
        p.end_joint_broke,
        "the most loaded joint (at the pulled end) breaks"
    );
    assert_eq!(
        p.detached_at_break, 1,
        "the pulled particle lost its only joint"
    );
    // tolerance 1 % on the force; 0.5 % on the elongation at break (the pull
    // advances the tension by 2e-4 of the limit per step)
    assert!(
        err_force < 1e-2,
        "{what} {dim:?}: broke at {} vs {limit}",
        p.max_force
    );
    assert!(
        err_elong < 5e-3,
        "{what} {dim:?}: elongation {} vs {}",
        p.elongation,
        p.expected_elongation
    );
    // the measured force never exceeded the limit while the joint held
    assert!(p.max_force < limit);
}

const FY: f64 = 0.005 * K * R;

#[test]
fn chain_breaks_at_the_yield_force_of_eq6() {
    serial(|| {
        for dim in DIMS {
            let p = pull(
                dim,
                RuptureSpec::Equivalent { yield_force: FY },
                FY,
                2.5e-5,
                1.0,
            );
            check_first_rupture("eq. 6", dim, &p, FY);
        }
    })
}

#[test]
fn chain_breaks_at_the_separate_normal_limit() {
    serial(|| {
        let normal = 0.5 * FY;
        for dim in DIMS {
            // tangential limit far away: a straight chain carries no F₂
            let rupture = RuptureSpec::Separate {
                normal,
                tangential: 1e3 * FY,
            };
            let p = pull(dim, rupture, normal, 2.5e-5, 1.0);
            check_first_rupture("separate", dim, &p, normal);
        }
    })
}

#[test]
fn unbreakable_chain_holds_at_ten_times_the_yield_elongation() {
    serial(|| {
        for dim in DIMS {
            let yield_elongation = 9.0 * FY / K;
            // ten times faster than the rupture tests: same number of steps
            let p = pull(
                dim,
                RuptureSpec::Unbreakable,
                FY,
                2.5e-4,
                10.0 * yield_elongation,
            );
            let err = (p.final_force - p.expected_final_force).abs() / p.expected_final_force;
            eprintln!(
                "unbreakable {dim:?}: elongation {:.4e} (10 × {yield_elongation:.4e}), end force {:.4} vs \
                 quasi-static {:.4} (rel. error {err:.2e}), broken {}",
                p.elongation, p.final_force, p.expected_final_force, p.broken_total
            );
            assert_eq!(p.broken_total, 0);
            assert!(p.elongation >= 10.0 * yield_elongation);
            assert!(p.final_force > 9.0 * FY, "the chain carries ~10 F_y");
            // tolerance 1 % (quasi-static pull at c/4000)
            assert!(
                err < 1e-2,
                "{dim:?}: end force {} vs {}",
                p.final_force,
                p.expected_final_force
            );
        }
    })
}

#[test]
fn compressed_joints_do_not_break() {
    serial(|| {
        let n = 10;
        let push = 10.0 * FY;
        for dim in DIMS {
            for parallel in [false, true] {
                let mut s = chain(
                    dim,
                    n,
                    0.5,
                    RuptureSpec::Equivalent { yield_force: FY },
                    Some(Motion::Force {
                        axis: 0,
                        force: -push,
                        velocity: Vec3::zeros(),
                    }),
                    FRACTION,
                );
                s.solids[0].contact_while_bonded = parallel;
                let mut m = MechanicalSolver::new(&s).unwrap();
                let mut max_compression: f64 = 0.0;
                for _ in 0..10_000 {
                    m.step();
                    let b = m.bonds().unwrap();
                    for slot in &b.slots {
                        max_compression = max_compression.max(slot.normal_force);
                    }
                }
                let reaction = m.group_force(2).x;
                let err = (reaction - push).abs() / push;
                let gap0 = SPACING - 2.0 * R;
                let per_link = if parallel {
                    // past the 0.04 R gap each contact (K) acts in parallel with its
                    // joint (K): K δ + K (δ − g₀) = F per link
                    (push + K * gap0) / (2.0 * K)
                } else {
                    // the joint alone (DESIGN.md §2), though the discs overlap
                    push / K
                };
                assert!(per_link > gap0, "the discs overlap at equilibrium");
                let shortening = (n - 1) as f64 * SPACING
                    - (m.particles().position[index(&m, n - 1)].x
                        - m.particles().position[index(&m, 0)].x);
                let expected = (n - 1) as f64 * per_link;
                let err_x = (shortening - expected).abs() / expected;
                eprintln!(
                    "compression {dim:?}, contact_while_bonded = {parallel}: largest F₁ \
                     {max_compression:.2} = {:.2} F_y, broken {}, end force {reaction:.6} vs {push} \
                     (rel. error {err:.2e}), contacts {}, shortening {shortening:.6e} vs \
                     {expected:.6e} (rel. error {err_x:.2e})",
                    max_compression / FY,
                    m.broken_bonds(),
                    m.contact_count()
                );
                assert_eq!(m.contact_count(), if parallel { n - 1 } else { 0 });
                // tolerance 0.1 %
                assert!(
                    err_x < 1e-3,
                    "{dim:?}: shortening {shortening}, expected {expected}"
                );
                assert!(
                    max_compression > 5.0 * FY,
                    "joints were loaded well past F_y in compression"
                );
                assert_eq!(m.broken_bonds(), 0, "eq. 6 applies in traction only");
                assert_eq!(m.bond_count(), n - 1);
                // equilibrium, tolerance 0.1 %
                assert!(err < 1e-3, "{dim:?}: end force {reaction}, expected {push}");
            }
        }
    })
}

/// Two bonded particles: 0 fixed at the origin, 1 at (d, 0, 0) in a rigid group
/// translating along z at `vz`. Neither rotates, so the grip points stay at
/// ±R x̂ from the centres and, with s the tangential offset, the grip-to-grip
/// vector is (L₀, 0, s) with L₀ = d − 2R.
fn shear_pair(dim: Dimension, rupture: RuptureSpec, vz: f64) -> MechanicalSolver {
    let mut a = particle(Vec3::zeros(), Vec3::zeros(), R);
    a.group = 1;
    a.solid = Some(0);
    let mut b = particle(Vec3::new(SPACING, 0.0, 0.0), Vec3::zeros(), R);
    b.group = 2;
    b.solid = Some(0);
    let mut s = setup(
        dim,
        vec![material(RHO, contact(K, 0.0))],
        vec![a, b],
        FRACTION,
    );
    s.groups.push(group("fixed", Motion::Fixed));
    s.groups
        .push(group("slider", Motion::Velocity(Vec3::new(0.0, 0.0, vz))));
    s.solids.push(solid(bond_law(K, 0.0, rupture), TOLERANCE));
    MechanicalSolver::new(&s).unwrap()
}

/// Exact joint force on particle 0 for the tangential offset `s` (α = 0):
/// (F₁, tangential grip displacement |l|, force vector on 0, its tangential
/// part k l). F₁ = K (L₀ − L) with L the surface gap on the line of centres,
/// √(d² + s²) − 2R; l the tangential part of the grip-to-grip vector.
fn shear_expected(s: f64, k_t: f64) -> (f64, f64, Vec3, Vec3) {
    let d = SPACING;
    let l0 = d - 2.0 * R;
    let n = Vec3::new(d, 0.0, s).normalize();
    let grip = Vec3::new(l0, 0.0, s);
    let l = grip - n * grip.dot(&n);
    let f1 = K * (l0 - ((d * d + s * s).sqrt() - 2.0 * R));
    // the centres carry F₂ (1 − d·n/|r|): n turns with them
    let centre = 1.0 - grip.dot(&n) / (d * d + s * s).sqrt();
    (f1, l.norm(), -n * f1 + l * (k_t * centre), l * k_t)
}

#[test]
fn joint_shear_force_is_k_times_the_grip_displacement() {
    serial(|| {
        let k_t = bond_law(K, 0.0, RuptureSpec::Unbreakable).tangential_stiffness;
        for dim in DIMS {
            let mut m = shear_pair(dim, RuptureSpec::Unbreakable, 1e-3);
            assert_eq!(m.bond_count(), 1);
            let steps = (0.01 * R / (1e-3 * m.time_step())).round() as usize; // s ≈ 0.01 R
            for _ in 0..steps {
                m.step();
            }
            let (ia, ib) = (index(&m, 0), index(&m, 1));
            let p = m.particles();
            let s = p.position[ib].z - p.position[ia].z;
            assert!(
                (s - 1e-3 * m.time()).abs() < 1e-12,
                "imposed displacement v t"
            );
            let force = p.force[ia];
            let n = (p.position[ib] - p.position[ia]).normalize();
            let tangential = force - n * force.dot(&n);
            let (f1, l, expected, shear) = shear_expected(s, k_t);
            // |l| = 2R s / √(d² + s²): the grip points sit at ±R x̂ from the centres
            // (they turn only with their particles), so only 2R of the arm d turns
            assert!((l - 2.0 * R * s / (SPACING * SPACING + s * s).sqrt()).abs() < 1e-15);
            // on the centre F₂ (1 − d·n/|r|), 2 % less than k l at this gap
            let on_centre = (expected - n * expected.dot(&n)).norm();
            let err = (tangential.norm() - on_centre).abs() / on_centre;
            eprintln!(
                "{dim:?}: s = {s:.6e}, |F₂| on the fixed particle {:.9e} vs k l = {:.9e} (rel. error \
                 {err:.2e}); k s = {:.9e}; F₁ = {:.3e} vs {f1:.3e}; torque {:.6e}",
                tangential.norm(),
                k_t * l,
                k_t * s,
                -force.dot(&n),
                p.torque[ia].y
            );
            // tolerance 0.5 % (eq. 5 and the turning n); the force is along +z on the fixed particle,
            // pulled towards its partner
            assert!(
                err < 5e-3,
                "{dim:?}: F₂ = {}, k l = {}",
                tangential.norm(),
                k_t * l
            );
            assert!((force - expected).norm() < 1e-9 * expected.norm());
            assert!(force.z > 0.0);
            // F₁ acts through the centres, F₂ at the grip point R x̂: torque R x̂ × k l
            let arm = Vec3::new(R, 0.0, 0.0);
            assert!((p.torque[ia] - arm.cross(&shear)).norm() < 1e-9 * (R * force.norm()));
            // the joint acts on the slider with the opposite force
            assert!((m.group_force(2) + force).norm() < 1e-9 * force.norm());
            assert_eq!(m.broken_bonds(), 0);
        }
    })
}

#[test]
fn sheared_joint_breaks_at_fy_over_sqrt3() {
    serial(|| {
        // eq. 6 with F₁ ≈ 0 (it is second order in s): the joint breaks when
        // √3 |F₂| = F_y, i.e. at a tangential force F_y/√3.
        for dim in DIMS {
            let mut m = shear_pair(dim, RuptureSpec::Equivalent { yield_force: FY }, 1e-3);
            let mut last = (0.0, 0.0);
            while m.broken_bonds() == 0 {
                let slot = m.bonds().unwrap().slots[0];
                last = (slot.normal_force, slot.tangential_force);
                m.step();
                assert!(m.time() < 100.0, "no rupture");
            }
            let slot = m.bonds().unwrap().slots[0];
            assert!(slot.broke);
            let feq = |(f1, f2): (f64, f64)| (f1 * f1 + 3.0 * f2 * f2).sqrt();
            let err = (last.1 - FY / 3f64.sqrt()).abs() / (FY / 3f64.sqrt());
            eprintln!(
                "{dim:?}: last intact F₂ = {:.6} vs F_y/√3 = {:.6} (rel. error {err:.2e}), F₁ = {:.3e}; \
                 F_eq {:.6} → {:.6} (F_y = {FY})",
                last.1,
                FY / 3f64.sqrt(),
                last.0,
                feq(last),
                feq((slot.normal_force, slot.tangential_force))
            );
            assert!(feq(last) < FY && feq((slot.normal_force, slot.tangential_force)) >= FY);
            assert!(slot.normal_force < 0.0, "breaks in traction");
            // tolerance 1 %
            assert!(err < 1e-2);
            assert_eq!(m.broken_bonds(), 1);
            assert_eq!(m.detached(0), 2);
            // a broken joint carries nothing
            assert_eq!(m.particles().force[index(&m, 0)], Vec3::zeros());
        }
    })
}

#[test]
fn critical_step_of_the_chain_is_set_by_the_joint_law() {
    serial(|| {
        // (2/ω)(√(1+α²) − α), ω = √(K_eff / (m/2)), with the joint (K, α) and a
        // contact (K, α) in parallel as the stiffest case: K_eff = 2K, and the
        // combined damping ratio (α√K + α√K)/√(2K) = √2 α; the tangential
        // spring 3.5 k = 0.875 K is softer
        let s = chain(
            Dimension::Three,
            3,
            0.5,
            RuptureSpec::Unbreakable,
            None,
            1.0,
        );
        let m = MechanicalSolver::new(&s).unwrap();
        let mass = mass_of(Dimension::Three, RHO, R);
        let alpha = 0.5 * 2f64.sqrt();
        let expected =
            2.0 * (0.5 * mass / (2.0 * K)).sqrt() * ((1.0 + alpha * alpha).sqrt() - alpha);
        // tolerance: round-off
        assert!((m.critical_step().step - expected).abs() < 1e-12 * expected);
    })
}

#[test]
fn joint_pushing_while_stretched_does_not_break() {
    // eq. 6 applies to a joint "under traction". A joint stretched a little
    // (L > L₀) whose ends close fast carries a compressive F₁ = K δ + 2α√(KM) δ̇ > 0:
    // it pushes, it is not in traction, and must not break however large F₁ is.
    // Particle 0 fixed, particle 1 free and bonded to it, pre-stretched by a
    // gravity along +x to a tension m g = F_y/2; particle 2 (not bonded) is a
    // rigid hammer moving at −1 along x that knocks particle 1 back towards 0.
    serial(|| {
        for dim in DIMS {
            let mass = mass_of(dim, RHO, R);
            let alpha = 0.9;
            let mut s = chain(
                dim,
                2,
                alpha,
                RuptureSpec::Equivalent { yield_force: FY },
                None,
                FRACTION,
            );
            let mut hammer = particle(
                Vec3::new(SPACING + 2.0 * R + 0.2 * R, 0.0, 0.0),
                Vec3::zeros(),
                R,
            );
            hammer.group = 2;
            s.particles.push(hammer);
            s.groups[2].motion = Motion::Velocity(Vec3::new(-1.0, 0.0, 0.0));
            s.gravity = Vec3::new(0.5 * FY / mass, 0.0, 0.0);
            let mut m = MechanicalSolver::new(&s).unwrap();
            assert_eq!(m.bond_count(), 1);
            let mut tension: f64 = 0.0;
            let mut broke_with = None;
            while m.time() < 0.3 {
                m.step();
                let slot = m.bonds().unwrap().slots[0];
                if slot.broke {
                    broke_with = Some(slot.normal_force);
                    break;
                }
                tension = tension.max(-slot.normal_force);
            }
            eprintln!(
                "{dim:?}: largest tension {tension:.3} (F_y = {FY}), broke with F₁ = {broke_with:?} \
                 (positive: compressive)"
            );
            assert!(tension < FY, "the joint was never pulled to F_y");
            assert_eq!(
                broke_with, None,
                "{dim:?}: a joint carrying a compressive F₁ broke"
            );
        }
    })
}

/// Three particles joined across surface gaps of 1.5 R (tolerance 1.6, as
/// the 2D dense reference packing of docs/calibration.md), thrown and spun,
/// undamped: the joint force is the one conjugate to (δ, l) (the centres
/// carry F₂ (1 − d·n/|r|)), so velocity Verlet keeps the energy to its O(Δt²)
/// fluctuation. With F₂ in full on the centres the same run gained 10⁷
/// times its energy within 2·10⁵ steps.
#[test]
fn joints_across_a_gap_conserve_energy() {
    serial(|| {
        for dim in DIMS {
            let at = [[0.0, 0.0], [3.5, 0.0], [1.75, 3.0]];
            let v = [[0.0, 1e-2], [5e-3, -1e-2], [0.0, 0.0]];
            let w = [1e-2, -5e-3, 3e-3];
            let particles = (0..3)
                .map(|k| {
                    let mut p = particle(
                        Vec3::new(at[k][0] * R, 0.0, at[k][1] * R),
                        Vec3::new(v[k][0], 0.0, v[k][1]),
                        R,
                    );
                    p.angular_velocity = Vec3::new(0.0, w[k], 0.0);
                    p.solid = Some(0);
                    p
                })
                .collect();
            let mut s = setup(dim, vec![material(RHO, contact(K, 0.0))], particles, 0.05);
            s.solids
                .push(solid(bond_law(K, 0.0, RuptureSpec::Unbreakable), 1.6));
            let mut m = MechanicalSolver::new(&s).unwrap();
            assert_eq!(m.bond_count(), 3);
            let e0 = m.energies().balance();
            let mut worst: f64 = 0.0;
            for _ in 0..200_000 {
                m.step();
                worst = worst.max((m.energies().balance() - e0).abs() / e0);
            }
            eprintln!("{dim:?}: worst |E − E₀|/E₀ = {worst:.3e}");
            // measured 3e-5 (2D); 1e-3 leaves room and catches any drift
            assert!(worst < 1e-3, "{dim:?}: energy moved by {worst:e} of itself");
        }
    })
}
