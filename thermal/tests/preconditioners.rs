//! The CG preconditioners (Jacobi, Chebyshev): CG with each agrees with the
//! direct solver to the bound of `solvers::direct_and_iterative_agree…`;
//! Σ C T is conserved to round-off with them; the Chebyshev preconditioner is
//! symmetric and positive definite; results are bit-identical whatever the
//! thread count; a bad degree is refused; the automatic rule with the
//! default (Chebyshev) preconditioner picks the solver measured faster.

mod common;
use common::*;
use grit_thermal::{
    AutoRule, FillOrdering, IntegratorKind, IterativeSolver, LinearSolverKind,
    MAX_CHEBYSHEV_DEGREE, Preconditioner, SolverUsed, SparseSystem, ThermalSetup, ThermalSolver,
};

const PRECONDITIONERS: [Preconditioner; 4] = [
    Preconditioner::Jacobi,
    Preconditioner::Chebyshev { degree: 1 },
    Preconditioner::Chebyshev { degree: 3 },
    Preconditioner::Chebyshev { degree: 8 },
];

/// One backward Euler step on the 12³ lattice of `solvers.rs` (same seed).
fn one_step(setup_for: impl Fn(&mut ThermalSetup), multiple: f64) -> (Vec<f64>, Vec<f64>, usize) {
    let mut rng = Rng::new(13);
    let (pairs, pos) = lattice3d(12);
    let n = pos.len();
    let mut setup = with_scheme(
        random_setup(&mut rng, &pos, 3),
        IntegratorKind::BackwardEuler,
        LinearSolverKind::Iterative,
    );
    setup.solver.ordering = FillOrdering::Amd;
    setup_for(&mut setup);
    let t0 = setup.temperature.clone();
    let mut solver = ThermalSolver::new(setup).unwrap();
    let graph = random_graph(&mut rng, n, &pairs);
    let dt = multiple * solver.explicit_limit(&graph).unwrap().0;
    let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
    (t0, solver.temperatures().to_vec(), r.cg_iterations)
}

#[test]
fn preconditioned_cg_agrees_with_the_direct_solver() {
    for tol in [1e-6, 1e-10] {
        for multiple in [1.0, 100.0, 1e4] {
            let (t0, direct, _) = one_step(|s| s.solver.kind = LinearSolverKind::Direct, multiple);
            for pre in PRECONDITIONERS {
                let (_, cg, iterations) = one_step(
                    |s| {
                        s.solver.tolerance = tol;
                        s.solver.preconditioner = pre;
                    },
                    multiple,
                );
                assert_cg_within_bound(
                    &format!("12³, {pre:?}"),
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
}

#[test]
fn heat_content_is_conserved_with_each_preconditioner() {
    for (dimension, (pairs, pos)) in [(3, lattice3d(8)), (2, lattice2d(20))] {
        for integrator in [IntegratorKind::BackwardEuler, IntegratorKind::CrankNicolson] {
            for pre in PRECONDITIONERS {
                let mut rng = Rng::new(7);
                let n = pos.len();
                let mut setup = with_scheme(
                    random_setup(&mut rng, &pos, dimension),
                    integrator,
                    LinearSolverKind::Iterative,
                );
                setup.solver.preconditioner = pre;
                let c = match &setup.capacity {
                    grit_thermal::Capacity::HeatCapacity(c) => c.clone(),
                    _ => unreachable!(),
                };
                let mut solver = ThermalSolver::new(setup).unwrap();
                let mut graph = random_graph(&mut rng, n, &pairs);
                let e0 = heat_content(&c, solver.temperatures());
                for _ in 0..10 {
                    for h in graph.conductances_mut() {
                        *h = rng.range(0.5, 1.5);
                    }
                    let dt = 50.0 * solver.explicit_limit(&graph).unwrap().0;
                    solver.step(dt, &graph, &vec![0.0; n]).unwrap();
                }
                let e1 = heat_content(&c, solver.temperatures());
                let scale: f64 = c
                    .iter()
                    .zip(solver.temperatures())
                    .map(|(c, t)| c * t.abs())
                    .sum();
                let drift = (e1 - e0).abs() / scale;
                // Then with sources: ΣCT rises by ΣQ.
                let heat: Vec<f64> = (0..n).map(|_| rng.range(-0.5, 2.0)).collect();
                let dt = 50.0 * solver.explicit_limit(&graph).unwrap().0;
                let r = solver.step(dt, &graph, &heat).unwrap();
                let e2 = heat_content(&c, solver.temperatures());
                let source_error = ((e2 - e1) - heat.iter().sum::<f64>()).abs() / scale;
                println!(
                    "{dimension}D {integrator:?} {pre:?}: drift of ΣCT over 10 steps {drift:.1e}, \
                     source error {source_error:.1e}, report residual {:.1e} of its scale",
                    r.residual.abs() / r.balance_scale
                );
                assert!(drift < 1e-14, "{pre:?}: drift {drift:e}");
                assert!(
                    source_error < 1e-14,
                    "{pre:?}: source error {source_error:e}"
                );
                assert!(r.residual.abs() <= 1e-14 * r.balance_scale);
            }
        }
    }
}

/// C/Δt + L of the 10³ lattice with random C and H, at `multiple` × the
/// explicit limit: (pairs, diag, off, dominance).
fn lattice_system(multiple: f64) -> (Vec<[u32; 2]>, Vec<f64>, Vec<f64>, f64) {
    let mut rng = Rng::new(31);
    let (pairs, pos) = lattice3d(10);
    let n = pos.len();
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h: Vec<f64> = pairs.iter().map(|_| rng.range(0.5, 1.5)).collect();
    let mut sum = vec![0.0; n];
    for (&(a, b), &h) in pairs.iter().zip(&h) {
        sum[a] += h;
        sum[b] += h;
    }
    let limit = c
        .iter()
        .zip(&sum)
        .map(|(c, s)| c / s)
        .fold(f64::INFINITY, f64::min);
    let dt = multiple * limit;
    let diag: Vec<f64> = c.iter().zip(&sum).map(|(c, s)| c / dt + s).collect();
    let off: Vec<f64> = h.iter().map(|h| -h).collect();
    let dominance = c
        .iter()
        .zip(&sum)
        .map(|(c, s)| s * dt / c)
        .fold(0.0, f64::max);
    let pairs = pairs.iter().map(|&(a, b)| [a as u32, b as u32]).collect();
    (pairs, diag, off, dominance)
}

/// The [`SparseSystem`] of [`lattice_system`]'s parts.
fn lattice_sparse<'a>(
    pairs: &'a [[u32; 2]],
    diag: &'a [f64],
    off: &'a [f64],
    dominance: f64,
) -> SparseSystem<'a> {
    SparseSystem {
        pattern_id: 1,
        pairs,
        diag,
        off,
        dimension: 3,
        positions: None,
        dominance,
    }
}

#[test]
fn chebyshev_preconditioner_is_symmetric_and_positive_definite() {
    for multiple in [1.0, 100.0, 1e4, 1e8] {
        let (pairs, diag, off, dominance) = lattice_system(multiple);
        let n = diag.len();
        let system = lattice_sparse(&pairs, &diag, &off, dominance);
        for degree in [1, 2, 3, 4, 6, 8, MAX_CHEBYSHEV_DEGREE] {
            let mut solver = IterativeSolver::new(1e-10, 100)
                .with_preconditioner(Preconditioner::Chebyshev { degree });
            let mut rng = Rng::new(degree as u64 + 5);
            let mut worst_asymmetry = 0.0f64;
            let mut least_ratio = f64::INFINITY;
            for _ in 0..5 {
                let x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                let y: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                let mut px = vec![0.0; n];
                let mut py = vec![0.0; n];
                solver.apply_preconditioner(&system, &x, &mut px).unwrap();
                solver.apply_preconditioner(&system, &y, &mut py).unwrap();
                let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
                let (xpy, ypx) = (dot(&x, &py), dot(&y, &px));
                worst_asymmetry = worst_asymmetry.max((xpy - ypx).abs() / xpy.abs());
                // xᵀPx against xᵀD⁻¹x: positive (the polynomial is positive
                // on the spectrum).
                let xdx: f64 = x.iter().zip(&diag).map(|(x, d)| x * x / d).sum();
                least_ratio = least_ratio.min(dot(&x, &px) / xdx);
            }
            println!(
                "{multiple:e} × limit (ρ = {:.6}), degree {degree}: |xᵀPy − yᵀPx|/|xᵀPy| ≤ {worst_asymmetry:.1e}, min xᵀPx / xᵀD⁻¹x = {least_ratio:.3}",
                solver.gershgorin_radius()
            );
            assert!(
                worst_asymmetry <= 1e-12,
                "degree {degree}: {worst_asymmetry:e}"
            );
            assert!(least_ratio > 0.0, "degree {degree}: {least_ratio:e}");
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    // 22³ = 10648 particles, several steps (the warm start from the
    // previous increment included), each preconditioner.
    let (pairs, pos) = lattice3d(22);
    let n = pos.len();
    let run = |threads: usize, pre: Preconditioner| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut rng = Rng::new(3);
            let mut setup = with_scheme(
                random_setup(&mut rng, &pos, 3),
                IntegratorKind::BackwardEuler,
                LinearSolverKind::Iterative,
            );
            setup.solver.preconditioner = pre;
            let mut solver = ThermalSolver::new(setup).unwrap();
            let mut graph = random_graph(&mut rng, n, &pairs);
            let heat: Vec<f64> = (0..n).map(|_| rng.range(0.0, 1.0)).collect();
            let mut iterations = Vec::new();
            for k in 0..4 {
                for h in graph.conductances_mut() {
                    *h = rng.range(0.5, 1.5);
                }
                let dt = [1.0, 100.0, 100.0, 1e4][k] * solver.explicit_limit(&graph).unwrap().0;
                iterations.push(solver.step(dt, &graph, &heat).unwrap().cg_iterations);
            }
            (solver.temperatures().to_vec(), iterations)
        })
    };
    for pre in PRECONDITIONERS {
        let (one, it1) = run(1, pre);
        let (four, it4) = run(4, pre);
        let differing = one
            .iter()
            .zip(&four)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        println!(
            "{pre:?}: iterations {it1:?} (1 thread) {it4:?} (4 threads), {differing} temperatures differ"
        );
        assert_eq!(it1, it4);
        assert_eq!(differing, 0, "{pre:?}");
    }
}

#[test]
fn a_bad_degree_is_refused() {
    for degree in [0, MAX_CHEBYSHEV_DEGREE + 1] {
        let mut setup = ThermalSetup::new(vec![1.0; 2], vec![300.0; 2]);
        setup.solver.preconditioner = Preconditioner::Chebyshev { degree };
        let e = ThermalSolver::new(setup)
            .err()
            .expect("refused")
            .to_string();
        println!("degree {degree}: {e}");
        assert!(
            e.contains("solver.preconditioner.degree") && e.contains(&degree.to_string()),
            "{e}"
        );
    }
}

#[test]
fn the_automatic_rule_with_chebyshev() {
    // Against the faster solver measured by `bench_implicit --crossover` with
    // the default preconditioner (Chebyshev, degree 8; docs/thermal.md), on
    // 6-neighbour graphs (≈ 3N pairs); near-ties left out.
    // The default is now `Auto` (Chebyshev 8 or multigrid); this table is
    // Chebyshev 8's (the `Auto` rule's: `multigrid::the_automatic_rule_…`).
    let rule = AutoRule {
        preconditioner: Preconditioner::Chebyshev { degree: 8 },
        ..AutoRule::default()
    };
    let pick = |n: usize, dimension: usize, dominance: f64| {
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
        rule.choose(&s, false)
    };
    use SolverUsed::{Direct, Iterative};
    let cases = [
        // (N, dim, dominance, measured faster: CG ms / direct ms)
        (1_728, 3, 1e4, Direct),          // 2.6 / 2.0
        (1_728, 3, 100.0, Iterative),     // 1.3 / 2.2
        (10_648, 3, 1e4, Iterative),      // 20.3 / 36.4 (direct with Jacobi)
        (97_336, 3, 1e4, Iterative),      // 274 / 1626
        (1_000_000, 3, 1e4, Iterative),   // the factor would need ~10 GB
        (10_000, 2, 100.0, Iterative),    // 10.7 / 14.0 (direct with Jacobi)
        (10_000, 2, 1e4, Direct),         // 57.8 / 12.3
        (99_856, 2, 100.0, Iterative),    // 55.9 / 111 (direct with Jacobi)
        (99_856, 2, 1e3, Direct),         // 138 / 114
        (1_000_000, 2, 100.0, Iterative), // 1016 / 1774
        (1_000_000, 2, 1e3, Direct),      // 2305 / 1647
        (1_000_000, 2, 1e4, Direct),      // 6941 / 1527
    ];
    for (n, dim, d, expected) in cases {
        assert_eq!(pick(n, dim, d), expected, "N = {n}, {dim}D, d = {d}");
    }
}

/// `Auto` fits the Chebyshev degree to the step (`fitted_degree`): at small
/// steps a low degree reaches the tolerance in one or two iterations, with
/// the answer of Chebyshev 8 to the tolerance; wide spectra keep degree 8.
#[test]
fn auto_fits_the_chebyshev_degree_to_the_step() {
    use grit_thermal::LinearSolver;
    let tol = 1e-10;
    for (multiple, degrees, max_iterations) in [
        (1e-6, 1..=1, 1),
        (1e-4, 1..=2, 1),
        (1e-2, 2..=4, 2),
        (1e4, 8..=8, 60),
    ] {
        let (pairs, diag, off, dominance) = lattice_system(multiple);
        let n = diag.len();
        let system = lattice_sparse(&pairs, &diag, &off, dominance);
        let mut rng = Rng::new(7);
        let b: Vec<f64> = (0..n).map(|_| rng.range(0.5, 1.5)).collect();
        let solve = |pre: Preconditioner| {
            let mut solver = IterativeSolver::new(tol, 200).with_preconditioner(pre);
            let mut x = vec![0.0; n];
            let info = solver.solve(&system, &b, &mut x).unwrap();
            (x, info.iterations, solver.chebyshev_degree())
        };
        let (fitted, iterations, degree) = solve(Preconditioner::Auto);
        let (eight, _, _) = solve(Preconditioner::POLYNOMIAL);
        println!("{multiple:e} × limit: degree {degree}, {iterations} iterations");
        assert!(degrees.contains(&degree), "{multiple:e}: degree {degree}");
        assert!(iterations <= max_iterations, "{multiple:e}: {iterations}");
        let worst = fitted
            .iter()
            .zip(&eight)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 10.0 * tol, "{multiple:e}: {worst:e}");
    }
}
