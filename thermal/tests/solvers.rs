//! The linear solvers: direct and iterative agree to the CG tolerance; the
//! symbolic factorisation is kept while the pattern holds and redone when it
//! changes; the numeric one is skipped when the matrix is unchanged; the
//! orderings give the same solution; the automatic rule picks as documented.

mod common;
use common::*;
use grit_thermal::{
    AutoRule, FillOrdering, IntegratorKind, LinearSolverKind, Preconditioner, SolverUsed,
    SparseSystem, ThermalSolver,
};

fn one_step(
    linear: LinearSolverKind,
    ordering: FillOrdering,
    tolerance: f64,
    multiple: f64,
) -> (Vec<f64>, Vec<f64>, usize) {
    let mut rng = Rng::new(13);
    let (pairs, pos) = lattice3d(12);
    let n = pos.len();
    let mut setup = with_scheme(
        random_setup(&mut rng, &pos, 3),
        IntegratorKind::BackwardEuler,
        linear,
    );
    setup.solver.tolerance = tolerance;
    setup.solver.ordering = ordering;
    let t0 = setup.temperature.clone();
    let mut solver = ThermalSolver::new(setup).unwrap();
    let graph = random_graph(&mut rng, n, &pairs);
    let dt = multiple * solver.explicit_limit(&graph).unwrap().0;
    let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
    (t0, solver.temperatures().to_vec(), r.cg_iterations)
}

#[test]
fn direct_and_iterative_agree_to_the_cg_tolerance() {
    for tol in [1e-6, 1e-10] {
        for multiple in [1.0, 100.0, 1e4] {
            let (t0, direct, _) =
                one_step(LinearSolverKind::Direct, FillOrdering::Amd, tol, multiple);
            let (_, cg, iterations) = one_step(
                LinearSolverKind::Iterative,
                FillOrdering::Amd,
                tol,
                multiple,
            );
            assert_cg_within_bound(
                "12³ backward Euler",
                &t0,
                &direct,
                &cg,
                tol,
                multiple,
                iterations,
            );
        }
    }
}

#[test]
fn orderings_give_the_same_solution() {
    let (t0, amd, _) = one_step(LinearSolverKind::Direct, FillOrdering::Amd, 1e-10, 100.0);
    let (_, nd, _) = one_step(
        LinearSolverKind::Direct,
        FillOrdering::NestedDissection,
        1e-10,
        100.0,
    );
    let change: f64 = amd
        .iter()
        .zip(&t0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let diff: f64 = amd
        .iter()
        .zip(&nd)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "AMD vs nested dissection: max difference {diff:.1e} K for changes up to {change:.1} K"
    );
    assert!(diff < 1e-12 * change.max(1.0) * 1e3);
}

#[test]
fn symbolic_factorisation_is_kept_while_the_pattern_holds() {
    let mut rng = Rng::new(17);
    let (pairs, pos) = lattice3d(6);
    let n = pos.len();
    let setup = with_scheme(
        random_setup(&mut rng, &pos, 3),
        IntegratorKind::CrankNicolson,
        LinearSolverKind::Direct,
    );
    let mut solver = ThermalSolver::new(setup).unwrap();
    let mut graph = random_graph(&mut rng, n, &pairs);
    let heat = vec![0.0; n];
    let dt = 10.0 * solver.explicit_limit(&graph).unwrap().0;
    // New conductances every step: one symbolic, one numeric per step.
    for k in 0..5 {
        for h in graph.conductances_mut() {
            // Some pairs open (H = 0), as contacts do between rebuilds.
            *h = if rng.next() < 0.2 {
                0.0
            } else {
                rng.range(0.5, 1.5)
            };
        }
        let r = solver.step(dt, &graph, &heat).unwrap();
        assert_eq!(r.symbolic_factorised, k == 0);
        assert!(r.refactorised);
    }
    let c = solver.counters();
    assert_eq!(
        (c.symbolic_factorisations, c.numeric_factorisations),
        (1, 5)
    );
    // Same conductances and step: the factor is reused as it is.
    let r = solver.step(dt, &graph, &heat).unwrap();
    assert!(!r.symbolic_factorised && !r.refactorised);
    // A rebuild that finds the same neighbour list keeps the pattern.
    let id = graph.pattern_id();
    assert!(!graph.set_pattern(pairs.iter().copied()).unwrap());
    assert_eq!(graph.pattern_id(), id);
    solver.step(dt, &graph, &heat).unwrap();
    assert_eq!(solver.counters().symbolic_factorisations, 1);
    // A changed neighbour list: a new symbolic factorisation.
    let mut fewer = pairs.clone();
    fewer.truncate(pairs.len() - 7);
    assert!(graph.set_pattern(fewer.iter().copied()).unwrap());
    for h in graph.conductances_mut() {
        *h = 1.0;
    }
    let r = solver.step(dt, &graph, &heat).unwrap();
    assert!(r.symbolic_factorised && r.refactorised);
    let c = solver.counters();
    println!("counters after 8 steps and one pattern change: {c:?}");
    assert_eq!(
        (c.symbolic_factorisations, c.numeric_factorisations),
        (2, 6)
    );
}

#[test]
fn the_automatic_rule() {
    // Against the faster solver measured by `bench_implicit --crossover`
    // (docs/thermal.md), on 6-neighbour graphs (≈ 3N pairs). This table was
    // measured with the Jacobi preconditioner (the Chebyshev default's is in
    // `preconditioners::the_automatic_rule_with_chebyshev`).
    let rule = AutoRule {
        preconditioner: Preconditioner::Jacobi,
        ..AutoRule::default()
    };
    let pick = |n: usize, dimension: usize, dominance: f64, factored: bool| {
        let diag = vec![1.0; n];
        let pairs = vec![[0u32, 1u32]; 3 * n];
        let off = vec![0.0; 3 * n];
        let s = SparseSystem {
            pattern_id: 1,
            pairs: &pairs,
            diag: &diag,
            off: &off,
            dimension,
            positions: None,
            dominance,
        };
        rule.choose(&s, factored)
    };
    use SolverUsed::{Direct, Iterative};
    let cases = [
        // (N, dim, dominance, factored, measured faster)
        (10_648, 3, 10.0, false, Iterative),
        (10_648, 3, 100.0, false, Iterative),
        (10_648, 3, 1e4, false, Direct),
        (97_336, 3, 100.0, false, Iterative),
        (97_336, 3, 1e4, false, Iterative),
        (1_000_000, 3, 1e6, false, Iterative), // the factor would need ~10 GB
        (99_856, 2, 10.0, false, Iterative),
        (99_856, 2, 1e3, false, Direct),
        (1_000_000, 2, 10.0, false, Iterative),
        (1_000_000, 2, 1e3, false, Direct),
        (1_000_000, 2, 1e4, false, Direct),
        (99_856, 2, 30.0, true, Direct), // factor held: two triangular solves
    ];
    for (n, dim, d, factored, expected) in cases {
        assert_eq!(
            pick(n, dim, d, factored),
            expected,
            "N = {n}, {dim}D, d = {d}, factored = {factored}"
        );
    }
    // And through the solver: a small 2D system at a large step goes direct,
    // at a step below the explicit limit it goes to CG.
    let mut rng = Rng::new(2);
    let (pairs2, pos) = lattice2d(15);
    let n = pos.len();
    let mut solver = ThermalSolver::new(with_scheme(
        random_setup(&mut rng, &pos, 2),
        IntegratorKind::BackwardEuler,
        LinearSolverKind::Auto,
    ))
    .unwrap();
    let mut graph = random_graph(&mut rng, n, &pairs2);
    let limit = solver.explicit_limit(&graph).unwrap().0;
    let r = solver.step(1e4 * limit, &graph, &vec![0.0; n]).unwrap();
    assert_eq!(r.solver, SolverUsed::Direct);
    for h in graph.conductances_mut() {
        *h *= 1.01;
    }
    let r = solver.step(0.5 * limit, &graph, &vec![0.0; n]).unwrap();
    assert_eq!(r.solver, SolverUsed::Iterative);
}
