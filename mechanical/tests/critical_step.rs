//! The step refusal (DESIGN.md §2): a step above the critical step
//! Δt_c = (2/ω)(√(1+α²) − α), ω = √(K / (m_min/2)), is refused with a message
//! that says the limit; below it a two-body contact is stable.

mod common;
use common::*;
use grit_mechanical::setup::{Dimension, MechanicalSetup, RuptureSpec, TimeStep};
use grit_mechanical::{MechanicalSolver, SetupError, Vec3};

const R: f64 = 1.0;
const K: f64 = 1.0e4;
const DIMS: [Dimension; 2] = [Dimension::Three, Dimension::Two];

/// Two free particles approaching head-on at ±v0, surface gap `gap`.
fn pair(dim: Dimension, alpha: f64, gap: f64, step: TimeStep) -> MechanicalSetup {
    let v0 = 0.5;
    let x = R + 0.5 * gap;
    let mut s = setup(
        dim,
        vec![material(1.0, contact(K, alpha))],
        vec![
            particle(Vec3::new(-x, 0.0, 0.0), Vec3::new(v0, 0.0, 0.0), R),
            particle(Vec3::new(x, 0.0, 0.0), Vec3::new(-v0, 0.0, 0.0), R),
        ],
        1.0,
    );
    s.time_step = step;
    s
}

#[test]
fn critical_step_is_the_two_body_limit() {
    serial(|| {
        for dim in DIMS {
            for alpha in [0.0, 0.3] {
                let m =
                    MechanicalSolver::new(&pair(dim, alpha, 0.1, TimeStep::Fraction(1.0))).unwrap();
                let mass = mass_of(dim, 1.0, R);
                let omega = (K / (0.5 * mass)).sqrt();
                let expected = 2.0 / omega * ((1.0 + alpha * alpha).sqrt() - alpha);
                let c = m.critical_step();
                eprintln!(
                    "{dim:?} α = {alpha}: Δt_c = {:e} ({}), expected {expected:e}",
                    c.step, c.reason
                );
                // tolerance: round-off
                assert!((c.step - expected).abs() < 1e-12 * expected);
                assert_eq!(m.time_step(), c.step);
            }
        }
    })
}

#[test]
fn absolute_step_above_critical_is_refused() {
    serial(|| {
        for dim in DIMS {
            let critical = MechanicalSolver::new(&pair(dim, 0.2, 0.1, TimeStep::Fraction(0.5)))
                .unwrap()
                .critical_step()
                .step;
            let err =
                MechanicalSolver::new(&pair(dim, 0.2, 0.1, TimeStep::Absolute(1.01 * critical)))
                    .unwrap_err();
            let message = err.to_string();
            eprintln!("{dim:?}: {message}");
            match &err {
                SetupError::StepAboveCritical {
                    step, critical: c, ..
                } => {
                    assert_eq!(*step, 1.01 * critical);
                    assert_eq!(*c, critical);
                }
                other => panic!("wrong error {other:?}"),
            }
            assert_eq!(err.key(), "time.step");
            assert!(
                message.contains(&format!("{critical:e}")),
                "the limit: {message}"
            );
            assert!(
                message.contains(&format!("{:e}", 1.01 * critical)),
                "{message}"
            );
            // at and just below the limit the step is taken as given
            for ok in [critical, 0.99 * critical] {
                let m =
                    MechanicalSolver::new(&pair(dim, 0.2, 0.1, TimeStep::Absolute(ok))).unwrap();
                assert_eq!(m.time_step(), ok);
            }
        }
    })
}

#[test]
fn step_fraction_above_one_is_refused() {
    serial(|| {
        for f in [1.5, 0.0, -0.1, f64::NAN] {
            let err =
                MechanicalSolver::new(&pair(Dimension::Three, 0.0, 0.1, TimeStep::Fraction(f)))
                    .unwrap_err();
            let message = err.to_string();
            eprintln!("fraction {f}: {message}");
            assert_eq!(err.key(), "time.step_fraction");
            assert!(message.starts_with("time.step_fraction"), "{message}");
        }
        assert!(
            MechanicalSolver::new(&pair(Dimension::Three, 0.0, 0.1, TimeStep::Fraction(1.0)))
                .is_ok()
        );
    })
}

/// Head-on impact at `fraction` Δt_c, α = 0, surface gap `gap` at the start
/// (which sets the phase of the steps against the contact); returns
/// (restitution, largest total energy over the run / initial energy).
fn impact(dim: Dimension, fraction: f64, gap: f64) -> (f64, f64) {
    let mut m = MechanicalSolver::new(&pair(dim, 0.0, gap, TimeStep::Fraction(fraction))).unwrap();
    let e0 = m.energies().balance();
    let mut worst: f64 = 1.0;
    let mut touched = false;
    loop {
        m.step();
        worst = worst.max(m.energies().balance() / e0);
        let p = m.particles();
        let (a, b) = (index(&m, 0), index(&m, 1));
        let d = (p.position[b] - p.position[a]).norm() - 2.0 * R;
        touched |= d < 0.0;
        if touched && d > 0.2 * R {
            // approach speed 2 v0 = 1
            return ((p.velocity[b] - p.velocity[a]).x, worst);
        }
        assert!(m.steps() < 100_000, "no rebound");
    }
}

/// Verlet on a harmonic spring conserves ½mv² + ½Kδ²(1 − (ωΔt/2)²) on the
/// steps, and ½mv_{n+½}² + ½K δ_n δ_{n+1} at the half steps. An impact leaves
/// the spring between two steps with the half-step velocity, so its
/// restitution lies in [√(1 − (ωΔt/2)²), 1/√(1 − (ωΔt/2)²)] depending on the
/// phase, and the energy on the steps stays below 1/(1 − (ωΔt/2)²) E₀.
fn verlet_factor(fraction: f64) -> f64 {
    // ω Δt_c = 2 for α = 0
    1.0 - fraction * fraction
}

#[test]
fn impact_at_nine_tenths_of_the_critical_step_is_stable() {
    serial(|| {
        for dim in DIMS {
            for (fraction, tolerance) in [(0.9, None), (0.7, Some(0.05)), (0.2, Some(0.02))] {
                let q = verlet_factor(fraction);
                let (lo, hi) = (q.sqrt(), 1.0 / q.sqrt());
                let (mut e_min, mut e_max, mut energy_max) = (f64::INFINITY, 0.0f64, 0.0f64);
                // 16 phases of the steps against the contact
                for k in 0..16 {
                    let gap = 0.1 * R * (1.0 + k as f64 / 16.0);
                    let (e, energy) = impact(dim, fraction, gap);
                    e_min = e_min.min(e);
                    e_max = e_max.max(e);
                    energy_max = energy_max.max(energy);
                }
                eprintln!(
                    "{dim:?} at {fraction} Δt_c: restitution in [{e_min:.4}, {e_max:.4}] (Verlet's \
                     bounds [{lo:.4}, {hi:.4}]), largest E/E₀ {energy_max:.3} (bound {:.3})",
                    1.0 / q
                );
                // tolerance: the bounds are exact for the harmonic map; 1e-9 for round-off
                assert!(e_min > lo - 1e-9 && e_max < hi + 1e-9, "{dim:?} {fraction}");
                assert!(
                    energy_max < (1.0 + 1e-9) / q,
                    "{dim:?} {fraction}: E/E₀ = {energy_max}"
                );
                if let Some(t) = tolerance {
                    // restitution within `t` of 1 (5 % at 0.7 Δt_c, 2 % at 0.2 Δt_c)
                    assert!((e_min - 1.0).abs() < t && (e_max - 1.0).abs() < t);
                }
            }
        }
    })
}

#[test]
fn sustained_contact_at_nine_tenths_of_the_critical_step_is_bounded() {
    // Two free particles held in contact by adhesion, oscillating about δ = γ/K
    // with amplitude γ/(2K): a two-body harmonic oscillator that never opens. Over
    // 10⁴ steps at 0.9 Δt_c its oscillation energy E − E_min stays in
    // [1 − (ωΔt/2)², 1] × its initial value (no growth: stable).
    serial(|| {
        for dim in DIMS {
            let gamma = 0.01 * K * R;
            let x = R - 0.5 * 1.5 * gamma / K;
            let params = grit_mechanical::setup::ContactParams {
                adhesion: gamma,
                ..contact(K, 0.0)
            };
            let s = setup(
                dim,
                vec![material(1.0, params)],
                vec![
                    particle(Vec3::new(-x, 0.0, 0.0), Vec3::zeros(), R),
                    particle(Vec3::new(x, 0.0, 0.0), Vec3::zeros(), R),
                ],
                0.9,
            );
            let mut m = MechanicalSolver::new(&s).unwrap();
            let floor = -gamma * gamma / (2.0 * K); // ½Kδ² − γδ at δ = γ/K
            let e0 = m.energies().balance() - floor;
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for _ in 0..10_000 {
                m.step();
                let e = (m.energies().balance() - floor) / e0;
                lo = lo.min(e);
                hi = hi.max(e);
            }
            let q = verlet_factor(0.9);
            eprintln!(
                "{dim:?}: oscillation energy / initial in [{lo:.6}, {hi:.6}] over 10⁴ steps (bounds \
                 [{q:.3}, 1]), contacts {}",
                m.contact_count()
            );
            assert_eq!(m.contact_count(), 1, "the contact never opened");
            // tolerance: 1e-6 relative (round-off on the energy offset)
            assert!(hi < 1.0 + 1e-6 && lo > q - 1e-6, "{dim:?}: [{lo}, {hi}]");
        }
    })
}

#[test]
fn bonded_pair_in_contact_is_stable_below_the_critical_step() {
    // Two free particles bonded while overlapping by 0.02 R: the contact spring
    // (K) and the joint's normal spring (K) act in parallel (docs/mechanics.md),
    // a two-body oscillator of stiffness 2K. At 0.9 Δt_c it must stay stable,
    // which requires Δt_c to count K_contact + K_joint for bonded pairs.
    serial(|| {
        for dim in DIMS {
            let x = R - 0.01 * R;
            let mut a = particle(Vec3::new(-x, 0.0, 0.0), Vec3::zeros(), R);
            let mut b = particle(Vec3::new(x, 0.0, 0.0), Vec3::zeros(), R);
            a.solid = Some(0);
            b.solid = Some(0);
            let mut s = setup(dim, vec![material(1.0, contact(K, 0.0))], vec![a, b], 0.9);
            s.solids
                .push(solid(bond_law(K, 0.0, RuptureSpec::Unbreakable), 0.05));
            let mut m = MechanicalSolver::new(&s).unwrap();
            assert_eq!(m.bond_count(), 1);
            let e0 = m.energies().balance();
            let mut worst: f64 = 1.0;
            for _ in 0..1_000 {
                m.step();
                worst = worst.max(m.energies().balance() / e0);
            }
            let mass = mass_of(dim, 1.0, R);
            let omega_dt = (2.0 * K / (0.5 * mass)).sqrt() * m.time_step();
            eprintln!(
                "{dim:?}: ω Δt with both springs = {omega_dt:.3}; largest E/E₀ over 1000 steps {worst:.3e}"
            );
            // a stable Verlet oscillator stays within 1/(1 − (ωΔt/2)²) of E₀ (+5 %)
            assert!(
                omega_dt < 2.0 && worst < 1.05 / (1.0 - 0.25 * omega_dt * omega_dt),
                "{dim:?}: unstable at 0.9 Δt_c: ω Δt = {omega_dt:.3}, E grew by {worst:.3e}"
            );
        }
    })
}
