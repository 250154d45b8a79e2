//! DESIGN.md §6 case 2: with α = 0 and no friction, velocity Verlet conserves
//! energy without secular drift, and its fluctuation shrinks as Δt².

mod common;
use common::*;
use grit_mechanical::setup::Dimension;
use grit_mechanical::{MechanicalSolver, Vec3};

/// A periodic fcc crystal (3×3×3 cells, 108 spheres) pressed together
/// (overlap 0.1 R) and vibrating, so that contacts never open: the force is smooth and the
/// scheme's order shows cleanly. Returns (max |E − E₀| / E_kin,0 over the run,
/// |mean E over the last tenth − mean over the first tenth| / E_kin,0, steps).
fn crystal(fraction: f64, steps: u64) -> (f64, f64) {
    let mut particles = Vec::new();
    let spacing = 1.9;
    let cell = spacing * 2f64.sqrt();
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    for k in 0..108u32 {
        let (c, b) = (k / 4, basis[(k % 4) as usize]);
        let x = Vec3::new(
            (c % 3) as f64 + b[0],
            ((c / 3) % 3) as f64 + b[1],
            (c / 9) as f64 + b[2],
        ) * cell;
        let h = |s: u32| {
            ((k.wrapping_mul(2654435761).wrapping_add(s) >> 7) % 1000) as f64 / 1000.0 - 0.5
        };
        particles.push(particle(x, Vec3::new(h(1), h(2), h(3)) * 0.2, 1.0));
    }
    let mut s = setup(
        Dimension::Three,
        vec![material(1.0, contact(1.0e3, 0.0))],
        particles,
        fraction,
    );
    s.periodic = [true; 3];
    s.box_lower = Vec3::repeat(-0.25 * cell);
    s.box_upper = Vec3::repeat(2.75 * cell);
    s.skin = 0.05;
    let mut m = MechanicalSolver::new(&s).unwrap();
    let start = m.energies();
    let (e0, k0) = (start.balance(), start.kinetic);
    let mut worst: f64 = 0.0;
    let (mut first, mut last) = (0.0, 0.0);
    let tenth = steps / 10;
    for k in 0..steps {
        m.step();
        let e = m.energies().balance();
        worst = worst.max((e - e0).abs() / k0);
        if k < tenth {
            first += e / tenth as f64;
        } else if k >= steps - tenth {
            last += e / tenth as f64;
        }
    }
    eprintln!(
        "contacts {} builds {} worst {worst}",
        m.contact_count(),
        m.neighbours().builds
    );
    assert_eq!(m.contact_count(), 648, "contacts must stay closed");
    (worst, (last - first).abs() / k0)
}

#[test]
fn energy_has_no_drift_and_second_order_fluctuation() {
    let (_, drift) = crystal(0.1, 100_000);
    let (coarse, _) = crystal(0.1, 20_000);
    let (fine, _) = crystal(0.05, 40_000);
    let ratio = coarse / fine;
    eprintln!("fluctuation {coarse:e} → {fine:e}, ratio {ratio}, drift {drift:e}");
    // Verlet's energy error for ω Δt = 0.2·(√(1+α²)−α)·√(K_eff ratio) is a few 10⁻³ of E_kin
    assert!(coarse < 2e-2, "fluctuation {coarse}");
    // no secular drift over 10⁵ steps: the mean moves far less than it fluctuates
    assert!(
        drift < 0.02 * coarse,
        "drift {drift} vs fluctuation {coarse}"
    );
    // halving Δt divides the fluctuation by 4 within 10 %
    assert!((ratio - 4.0).abs() < 0.4, "ratio {ratio}");
}
