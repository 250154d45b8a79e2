//! DESIGN.md §6 case 7: backward Euler stays bounded and monotone at a step a
//! million times the explicit limit; explicit Euler above its limit is
//! refused with the limit in the message; Crank–Nicolson's oscillations at
//! large steps are detected and reported.

mod common;
use common::*;
use grit_thermal::{
    ConductanceGraph, IntegratorKind, LinearSolverKind, ThermalError, ThermalSetup, ThermalSolver,
};

/// A cold chain (300 K) heated from its left end (500 K), right end 300 K.
fn cold_chain(n: usize) -> (ThermalSetup, ConductanceGraph) {
    let mut rng = Rng::new(21);
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h: Vec<f64> = (0..=n).map(|_| rng.range(0.5, 1.5)).collect();
    chain(&c, &h, 500.0, 300.0, &vec![300.0; n])
}

#[test]
fn backward_euler_is_bounded_and_monotone_at_a_million_times_the_limit() {
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let (setup, graph) = cold_chain(40);
        let mut solver =
            ThermalSolver::new(with_scheme(setup, IntegratorKind::BackwardEuler, linear)).unwrap();
        let limit = solver.explicit_limit(&graph).unwrap().0;
        let dt = 1e6 * limit;
        let heat = vec![0.0; 42];
        let mut previous = solver.temperatures().to_vec();
        let (mut worst_bound, mut worst_monotone) = (0.0f64, 0.0f64);
        for _ in 0..20 {
            let r = solver.step(dt, &graph, &heat).unwrap();
            assert!(!r.oscillating);
            let t = solver.temperatures();
            for i in 1..=40 {
                worst_bound = worst_bound.max(t[i] - 500.0).max(300.0 - t[i]);
                worst_monotone = worst_monotone.max(previous[i] - t[i]);
            }
            previous = t.to_vec();
        }
        println!(
            "backward Euler {linear:?} at Δt = 1e6 × {limit:.3} s: worst excursion outside [300, 500] K: {worst_bound:.1e} K; \
             worst decrease of a heating particle: {worst_monotone:.1e} K"
        );
        assert!(
            worst_bound <= 1e-9,
            "{linear:?}: left the bounds by {worst_bound:e} K"
        );
        assert!(
            worst_monotone <= 1e-9,
            "{linear:?}: not monotone, by {worst_monotone:e} K"
        );
    }
}

#[test]
fn backward_euler_bounded_on_a_3d_packing_graph() {
    let mut rng = Rng::new(4);
    let (pairs, pos) = lattice3d(10);
    let n = pos.len();
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let setup = with_scheme(
            random_setup(&mut rng, &pos, 3),
            IntegratorKind::BackwardEuler,
            linear,
        );
        let mut solver = ThermalSolver::new(setup).unwrap();
        let graph = random_graph(&mut rng, n, &pairs);
        let dt = 1e6 * solver.explicit_limit(&graph).unwrap().0;
        let (lo, hi) = solver
            .temperatures()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                (a.min(t), b.max(t))
            });
        let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
        let excess = solver
            .temperatures()
            .iter()
            .map(|&t| (t - hi).max(lo - t))
            .fold(0.0, f64::max);
        println!(
            "3D 10³ backward Euler {linear:?} at 1e6 × the limit: excursion {excess:.1e} K, CG iterations {}",
            r.cg_iterations
        );
        assert!(excess <= 1e-9 && !r.oscillating);
    }
}

#[test]
fn explicit_euler_above_its_limit_is_refused() {
    let (setup, graph) = cold_chain(10);
    let mut setup = setup;
    setup.integrator = IntegratorKind::ExplicitEuler;
    let mut solver = ThermalSolver::new(setup).unwrap();
    let (limit, particle) = solver.explicit_limit(&graph).unwrap();
    let before = solver.temperatures().to_vec();
    let err = solver.step(1.001 * limit, &graph, &[0.0; 12]).unwrap_err();
    let message = err.to_string();
    println!("refusal: {message}");
    match err {
        ThermalError::ExplicitStepAboveLimit {
            limit: l,
            particle: p,
            ..
        } => {
            assert_eq!(l, limit);
            assert_eq!(p, particle);
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(
        message.contains(&format!("{limit:e}")),
        "message lacks the limit: {message}"
    );
    assert!(message.contains("explicit Euler limit"));
    assert_eq!(err_key(&message), "step");
    assert_eq!(
        solver.temperatures(),
        &before[..],
        "a refused step changed the state"
    );
    // At the limit itself the step is taken, and stays within bounds.
    let r = solver.step(limit, &graph, &[0.0; 12]).unwrap();
    assert!(!r.oscillating);
}

fn err_key(message: &str) -> &str {
    message.split(':').next().unwrap_or("")
}

#[test]
fn crank_nicolson_oscillation_is_detected_and_reported() {
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let (setup, graph) = cold_chain(40);
        let mut solver =
            ThermalSolver::new(with_scheme(setup, IntegratorKind::CrankNicolson, linear)).unwrap();
        let limit = solver.explicit_limit(&graph).unwrap().0;
        // Below 2 × the explicit limit CN is monotone: nothing reported.
        let r = solver.step(1.5 * limit, &graph, &[0.0; 42]).unwrap();
        assert!(!r.oscillating && r.max_principle_excess <= 0.0, "{r:?}");
        // At 1000 × the limit the stiff modes flip sign each step.
        let r = solver.step(1000.0 * limit, &graph, &[0.0; 42]).unwrap();
        println!(
            "Crank–Nicolson {linear:?} at 1000 × the explicit limit: a temperature left the maximum-principle range by {:.2} K (oscillating = {})",
            r.max_principle_excess, r.oscillating
        );
        assert!(r.oscillating);
        assert!(r.max_principle_excess > 1.0);
    }
}
