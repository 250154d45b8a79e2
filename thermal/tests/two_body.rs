//! DESIGN.md §6 case 4: two particles through one conductance H. The
//! difference T₁ − T₂ decays as exp(−λt), λ = H (1/C₁ + 1/C₂), and
//! C₁T₁ + C₂T₂ is conserved.
//!
//! Per step the schemes multiply the difference by g(λΔt): explicit 1 − x,
//! backward Euler 1/(1 + x), Crank–Nicolson (1 − x/2)/(1 + x/2), against
//! e^{−x}. Over n = λt/x steps the relative error is ≈ λt·x/2 for the first-
//! order schemes and ≈ λt·x²/12 for Crank–Nicolson; the tolerances are twice
//! these leading terms.

mod common;
use common::*;
use grit_thermal::{ConductanceGraph, IntegratorKind, ThermalSetup, ThermalSolver};

fn run(kind: IntegratorKind, linear: grit_thermal::LinearSolverKind) -> (f64, f64, f64) {
    let (c1, c2, h) = (2.0, 3.0, 0.5);
    let lambda = h * (1.0 / c1 + 1.0 / c2);
    let x = 0.05; // λΔt
    let dt = x / lambda;
    let steps = 40; // λt = 2
    let setup = with_scheme(
        ThermalSetup::new(vec![c1, c2], vec![400.0, 300.0]),
        kind,
        linear,
    );
    let mut solver = ThermalSolver::new(setup).unwrap();
    let mut graph = ConductanceGraph::with_pairs(2, [(0, 1)]).unwrap();
    graph.conductances_mut()[0] = h;
    let e0 = solver.heat_content();
    for _ in 0..steps {
        solver.step(dt, &graph, &[0.0, 0.0]).unwrap();
    }
    let t = solver.temperatures();
    let exact = 100.0 * (-lambda * dt * steps as f64).exp();
    let rel = ((t[0] - t[1]) / exact - 1.0).abs();
    let drift = (solver.heat_content() - e0).abs() / e0;
    let lt = lambda * dt * steps as f64;
    let tol = match kind {
        IntegratorKind::CrankNicolson => 2.0 * lt * x * x / 12.0,
        _ => 2.0 * lt * x / 2.0,
    };
    (rel, tol, drift)
}

#[test]
fn two_body_equilibration_every_integrator() {
    for (kind, linear) in all_schemes() {
        let (rel, tol, drift) = run(kind, linear);
        println!(
            "two-body {kind:?}/{linear:?}: relative error of T1−T2 at λt = 2: {rel:.3e} (tolerance {tol:.3e}); energy drift {drift:.1e}"
        );
        assert!(rel < tol, "{kind:?}/{linear:?}: {rel:e} ≥ {tol:e}");
        // Lower bound too: the error is the scheme's, not zero by accident.
        assert!(
            rel > tol / 8.0,
            "{kind:?}/{linear:?}: error {rel:e} far below its order's {tol:e}"
        );
        assert!(
            drift < 1e-14,
            "{kind:?}/{linear:?}: Σ C T drifted by {drift:e}"
        );
    }
}
