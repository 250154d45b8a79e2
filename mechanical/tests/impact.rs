//! DESIGN.md §6 case 1: two-particle normal impact with the linear
//! spring–dashpot (force not clipped, contact ends when δ returns to 0).

mod common;
use common::*;
use grit_mechanical::setup::Dimension;
use grit_mechanical::{MechanicalSolver, Vec3};

/// Runs a head-on impact; returns (restitution, ω t_c).
fn impact(alpha: f64, dimension: Dimension) -> (f64, f64) {
    let (r, k, rho, v0) = (1.0, 1.0e4, 1.0, 0.5);
    let a = Vec3::new(-1.2, 0.0, 0.0);
    let b = Vec3::new(1.2, 0.0, 0.0);
    let s = setup(
        dimension,
        vec![material(rho, contact(k, alpha))],
        vec![
            particle(a, Vec3::new(v0, 0.0, 0.0), r),
            particle(b, Vec3::new(-v0, 0.0, 0.0), r),
        ],
        0.002,
    );
    let mut m = MechanicalSolver::new(&s).unwrap();
    let mass = m.particles().mass[0];
    let omega = (k / (0.5 * mass)).sqrt();
    let gap = |m: &MechanicalSolver| {
        let p = m.particles();
        (p.position[1] - p.position[0]).norm() - 2.0 * r
    };
    let mut start = None;
    let mut contact_losses = 0.0;
    let mut end = None;
    let mut previous = (0.0, gap(&m));
    while end.is_none() {
        m.step();
        contact_losses += m.particles().dissipated.iter().sum::<f64>();
        let g = gap(&m);
        // contact begins and ends where the gap crosses 0, interpolated in time
        let crossing = previous.0 + (m.time() - previous.0) * previous.1 / (previous.1 - g);
        if start.is_none() && g < 0.0 {
            start = Some(crossing);
        } else if start.is_some() && g >= 0.0 {
            end = Some(crossing);
        }
        previous = (m.time(), g);
        assert!(m.time() < 10.0, "no rebound");
    }
    // the per-contact dissipation adds up to the ledger's total, to round-off
    let booked = m.energies().dissipated.total();
    assert!(
        (contact_losses - booked).abs() <= 1e-12 * booked.max(1e-300),
        "{contact_losses} vs {booked}"
    );
    let p = m.particles();
    let id = m.index_of_id();
    let v_rel = (p.velocity[id[1] as usize] - p.velocity[id[0] as usize]).x;
    (v_rel / (2.0 * v0), omega * (end.unwrap() - start.unwrap()))
}

#[test]
fn restitution_and_contact_duration_match_the_linear_spring_dashpot() {
    // α, e = exp(−απ/√(1−α²)), ω t_c = π/√(1−α²) (DESIGN.md §6 case 1)
    let cases = [
        (0.0, 1.0, std::f64::consts::PI),
        (0.05, 0.8545, 3.1455),
        (0.1, 0.7292, 3.1574),
        (0.2, 0.5266, 3.2064),
        (0.3, 0.3723, 3.2933),
        (0.5, 0.1630, 3.6276),
        (
            0.9,
            (-0.9 * std::f64::consts::PI / (1.0f64 - 0.81).sqrt()).exp(),
            std::f64::consts::PI / (1.0f64 - 0.81).sqrt(),
        ),
    ];
    for (alpha, e, wtc) in cases {
        for dim in [Dimension::Three, Dimension::Two] {
            let (e_sim, wtc_sim) = impact(alpha, dim);
            eprintln!(
                "α = {alpha} {dim:?}: e = {e_sim:.5} ({e:.5}), ω t_c = {wtc_sim:.5} ({wtc:.5})"
            );
            // tolerance: 0.5 % of e (and 1e-4 absolute for the tiny α = 0.9 value), 0.5 % of ω t_c
            assert!(
                (e_sim - e).abs() < 0.005 * e + 1e-4,
                "α = {alpha} ({dim:?}): e = {e_sim}, expected {e}"
            );
            assert!(
                (wtc_sim - wtc).abs() < 0.005 * wtc,
                "α = {alpha}: ω t_c = {wtc_sim}, expected {wtc}"
            );
        }
    }
}
