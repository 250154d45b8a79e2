//! The smoothed aggregation multigrid preconditioner
//! (`Preconditioner::Multigrid`): CG with it agrees with the direct solver to
//! the bound of `solvers::direct_and_iterative_agree…` in 2D and 3D; Σ C T
//! is conserved to round-off; the V-cycle is symmetric and positive
//! definite; its iteration counts stay far below Chebyshev's at large steps
//! and nearly flat in N; results are bit-identical whatever the thread count
//! and after a restore.

mod common;
use common::*;
use grit_thermal::{
    AutoRule, FillOrdering, IntegratorKind, IterativeSolver, LinearSolverKind, Preconditioner,
    SolverUsed, SparseSystem, ThermalSetup, ThermalSolver,
};

const MG: Preconditioner = Preconditioner::Multigrid;

/// One backward Euler step on a `side`-lattice (3D or 2D) with random C and
/// H: (T⁰, T¹, CG iterations).
fn one_step(
    dimension: usize,
    side: usize,
    setup_for: impl Fn(&mut ThermalSetup),
    multiple: f64,
) -> (Vec<f64>, Vec<f64>, usize) {
    let mut rng = Rng::new(13);
    let (pairs, pos) = if dimension == 3 {
        lattice3d(side)
    } else {
        lattice2d(side)
    };
    let n = pos.len();
    let mut setup = with_scheme(
        random_setup(&mut rng, &pos, dimension),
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
fn multigrid_cg_agrees_with_the_direct_solver_in_2d_and_3d() {
    // 12³ = 1728 and 40² = 1600 unknowns: above the dense coarsest size, so
    // the hierarchy has at least two levels at the large steps.
    for (dimension, side) in [(3, 12), (2, 40)] {
        for tol in [1e-6, 1e-10] {
            for multiple in [1.0, 100.0, 1e4] {
                let (t0, direct, _) = one_step(
                    dimension,
                    side,
                    |s| s.solver.kind = LinearSolverKind::Direct,
                    multiple,
                );
                let (_, cg, iterations) = one_step(
                    dimension,
                    side,
                    |s| {
                        s.solver.tolerance = tol;
                        s.solver.preconditioner = MG;
                    },
                    multiple,
                );
                assert_cg_within_bound(
                    &format!("{dimension}D side {side}, multigrid"),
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
fn a_system_below_the_coarsest_size_is_solved_in_one_iteration() {
    // 6³ = 216 unknowns: the whole matrix is the coarsest level (dense
    // Cholesky), so B = A⁻¹ and CG stops after one iteration.
    let (t0, direct, _) = one_step(3, 6, |s| s.solver.kind = LinearSolverKind::Direct, 1e4);
    let (_, cg, iterations) = one_step(
        3,
        6,
        |s| {
            s.solver.tolerance = 1e-10;
            s.solver.preconditioner = MG;
        },
        1e4,
    );
    assert_cg_within_bound("6³, multigrid", &t0, &direct, &cg, 1e-10, 1e4, iterations);
    assert_eq!(iterations, 1);
}

#[test]
fn heat_content_is_conserved_with_multigrid() {
    for (dimension, (pairs, pos)) in [(3, lattice3d(10)), (2, lattice2d(24))] {
        for integrator in [IntegratorKind::BackwardEuler, IntegratorKind::CrankNicolson] {
            let mut rng = Rng::new(7);
            let n = pos.len();
            let mut setup = with_scheme(
                random_setup(&mut rng, &pos, dimension),
                integrator,
                LinearSolverKind::Iterative,
            );
            setup.solver.preconditioner = MG;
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
                let dt = 500.0 * solver.explicit_limit(&graph).unwrap().0;
                solver.step(dt, &graph, &vec![0.0; n]).unwrap();
            }
            let e1 = heat_content(&c, solver.temperatures());
            let scale: f64 = c
                .iter()
                .zip(solver.temperatures())
                .map(|(c, t)| c * t.abs())
                .sum();
            let drift = (e1 - e0).abs() / scale;
            let heat: Vec<f64> = (0..n).map(|_| rng.range(-0.5, 2.0)).collect();
            let dt = 500.0 * solver.explicit_limit(&graph).unwrap().0;
            let r = solver.step(dt, &graph, &heat).unwrap();
            let e2 = heat_content(&c, solver.temperatures());
            let source_error = ((e2 - e1) - heat.iter().sum::<f64>()).abs() / scale;
            println!(
                "{dimension}D {integrator:?}: drift of ΣCT over 10 steps {drift:.1e}, source error {source_error:.1e}, {} levels",
                solver.multigrid_stats().sizes.len()
            );
            assert!(solver.multigrid_stats().sizes.len() >= 2);
            assert!(drift < 1e-14, "drift {drift:e}");
            assert!(source_error < 1e-14, "source error {source_error:e}");
            assert!(r.residual.abs() <= 1e-14 * r.balance_scale);
        }
    }
}

/// C/Δt + L of a `side`³ lattice with random C and H (10 % of them 0, as
/// neighbours not touching) at `multiple` × the explicit limit:
/// (pairs, diag, off, dominance).
fn lattice_system(side: usize, multiple: f64) -> (Vec<[u32; 2]>, Vec<f64>, Vec<f64>, f64) {
    let mut rng = Rng::new(31);
    let (pairs, pos) = lattice3d(side);
    let n = pos.len();
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h: Vec<f64> = pairs
        .iter()
        .map(|_| {
            if rng.next() < 0.1 {
                0.0
            } else {
                rng.range(0.5, 1.5)
            }
        })
        .collect();
    let mut sum = vec![0.0; n];
    for (&(a, b), &h) in pairs.iter().zip(&h) {
        sum[a] += h;
        sum[b] += h;
    }
    let limit = c
        .iter()
        .zip(&sum)
        .filter(|(_, s)| **s > 0.0)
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

#[test]
fn multigrid_preconditioner_is_symmetric_and_positive_definite() {
    for multiple in [1.0, 100.0, 1e4, 1e8] {
        let (pairs, diag, off, dominance) = lattice_system(16, multiple);
        let n = diag.len();
        let system = SparseSystem {
            pattern_id: 1,
            pairs: &pairs,
            diag: &diag,
            off: &off,
            dimension: 3,
            positions: None,
            dominance,
        };
        let mut solver = IterativeSolver::new(1e-10, 100).with_preconditioner(MG);
        let mut rng = Rng::new(5);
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
            // xᵀBx against xᵀD⁻¹x: positive.
            let xdx: f64 = x.iter().zip(&diag).map(|(x, d)| x * x / d).sum();
            least_ratio = least_ratio.min(dot(&x, &px) / xdx);
        }
        let stats = solver.multigrid_stats();
        println!(
            "{multiple:e} × limit (d = {dominance:.3e}): levels {:?}, |xᵀBy − yᵀBx|/|xᵀBy| ≤ {worst_asymmetry:.1e}, min xᵀBx / xᵀD⁻¹x = {least_ratio:.3}",
            stats.sizes
        );
        if multiple >= 100.0 {
            assert!(stats.sizes.len() >= 2, "{:?}", stats.sizes);
        }
        assert!(worst_asymmetry <= 1e-12, "{worst_asymmetry:e}");
        assert!(least_ratio > 0.0, "{least_ratio:e}");
    }
}

#[test]
fn multigrid_needs_few_iterations_nearly_independent_of_n() {
    // Tolerance 1e-8, 10⁴ × the explicit limit (100 × for the last check).
    let mut counts = Vec::new();
    for side in [20, 30, 40] {
        let tol = |s: &mut ThermalSetup| s.solver.tolerance = 1e-8;
        let (_, _, mg) = one_step(
            3,
            side,
            |s| {
                tol(s);
                s.solver.preconditioner = MG;
            },
            1e4,
        );
        let (_, _, cheb) = one_step(
            3,
            side,
            |s| {
                tol(s);
                s.solver.preconditioner = Preconditioner::Chebyshev { degree: 8 };
            },
            1e4,
        );
        println!("{side}³ at 10⁴ ×: multigrid {mg}, Chebyshev 8 {cheb} iterations");
        assert!(mg <= 14, "{side}³: {mg}");
        assert!(2 * mg <= cheb, "{side}³: multigrid {mg}, Chebyshev {cheb}");
        counts.push(mg);
    }
    // From 8000 to 64000 unknowns: at most 1.5 × the iterations.
    assert!(2 * counts[2] <= 3 * counts[0], "{counts:?}");
    let (_, _, at_1) = one_step(3, 30, |s| s.solver.preconditioner = MG, 1.0);
    println!("30³ at 1 ×: multigrid {at_1} iterations");
    assert!(at_1 <= 4, "{at_1}");
}

#[test]
fn multigrid_results_do_not_depend_on_the_thread_count() {
    // 22³ = 10648 particles, steps at 1, 100, 100 (other H: the strong
    // connections and aggregates are rebuilt) and 10⁴ × the limit.
    let (pairs, pos) = lattice3d(22);
    let n = pos.len();
    let run = |threads: usize| {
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
            setup.solver.preconditioner = MG;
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
            (
                solver.temperatures().to_vec(),
                iterations,
                solver.multigrid_stats(),
            )
        })
    };
    let (one, it1, s1) = run(1);
    for threads in [2, 3] {
        let (other, it, s) = run(threads);
        let differing = one
            .iter()
            .zip(&other)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        println!(
            "iterations {it1:?} (1 thread) {it:?} ({threads} threads), levels {:?}, {differing} temperatures differ",
            s.sizes
        );
        assert_eq!(it1, it);
        assert_eq!(s1, s);
        assert_eq!(differing, 0);
    }
}

#[test]
fn a_restored_multigrid_solver_steps_on_bit_for_bit() {
    // At 10³ × the limit, new H each step: the hierarchy built at the first
    // step serves the next five (the rule's 10-solve limit not reached), so
    // the restored solver must rebuild it from the saved first matrix.
    let (pairs, pos) = lattice3d(14);
    let n = pos.len();
    let mut rng = Rng::new(21);
    let mut setup = with_scheme(
        random_setup(&mut rng, &pos, 3),
        IntegratorKind::BackwardEuler,
        LinearSolverKind::Iterative,
    );
    setup.solver.preconditioner = MG;
    let mut graph = random_graph(&mut rng, n, &pairs);
    let conductances: Vec<Vec<f64>> = (0..6)
        .map(|_| (0..pairs.len()).map(|_| rng.range(0.5, 1.5)).collect())
        .collect();
    let mut a = ThermalSolver::new(setup.clone()).unwrap();
    let step = |s: &mut ThermalSolver, g: &mut grit_thermal::ConductanceGraph, k: usize| {
        g.conductances_mut().copy_from_slice(&conductances[k]);
        let dt = 1e3 * s.explicit_limit(g).unwrap().0;
        s.step(dt, g, &vec![0.1; n]).unwrap().cg_iterations
    };
    for k in 0..3 {
        step(&mut a, &mut graph, k);
    }
    let saved = a.state();
    let later: Vec<usize> = (3..6).map(|k| step(&mut a, &mut graph, k)).collect();
    // Restored, saved again before any step, restored once more: the
    // hierarchy's origin passes through.
    let mut graph_b = random_graph(&mut Rng::new(99), n, &pairs);
    let mut relay = ThermalSolver::new(setup.clone()).unwrap();
    relay.restore(saved, graph_b.pattern_id()).unwrap();
    let resaved = relay.state();
    let mut b = ThermalSolver::new(setup).unwrap();
    b.restore(resaved, graph_b.pattern_id()).unwrap();
    let again: Vec<usize> = (3..6).map(|k| step(&mut b, &mut graph_b, k)).collect();
    let differing = a
        .temperatures()
        .iter()
        .zip(b.temperatures())
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    println!("iterations after the state: {later:?}, restored: {again:?}; {differing} differ");
    assert_eq!(later, again);
    assert_eq!(a.counters(), b.counters());
    assert_eq!(differing, 0);
}

#[test]
fn the_automatic_rule_picks_multigrid_only_where_it_was_measured_faster() {
    // Against `bench_implicit --multigrid` (docs/thermal.md, following steps,
    // ms): 6-neighbour graphs, ≈ 3N pairs; the default preconditioner `Auto`.
    let rule = AutoRule::default();
    assert_eq!(rule.preconditioner, Preconditioner::default());
    assert_eq!(Preconditioner::default(), Preconditioner::Auto);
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
        match rule.choose(&s, false) {
            SolverUsed::Direct => "direct",
            _ if rule.choose_preconditioner(&s) == MG => "multigrid",
            _ => "chebyshev",
        }
    };
    let cases = [
        // (N, dim, dominance, expected: measured multigrid / Chebyshev 8 / direct)
        (1_000_000, 3, 1e4, "multigrid"), // 1.7–2.2 s / 4.2–5.7 s / –
        (1_000_000, 3, 100.0, "chebyshev"), // 1.04–1.06 s / 0.59–0.69 s / –
        (97_336, 3, 1e4, "multigrid"),    // 91–134 / 450–697 / 1562
        (97_336, 3, 100.0, "chebyshev"),  // 106–118 / 71–105 / 1492
        (10_648, 3, 100.0, "chebyshev"),  // 16–17 / 8–9 / 30
        (1_000_000, 2, 1e4, "multigrid"), // 0.72–0.78 s / 7.5–9.9 s / 1.5 s
        (10_000, 2, 1e4, "direct"),       // 14–20 / 42–45 / 13
    ];
    for (n, dim, d, expected) in cases {
        assert_eq!(pick(n, dim, d), expected, "N = {n}, {dim}D, d = {d}");
    }
    // Through the solver with the default settings: 40³ at 10⁴ × the limit
    // goes to multigrid, at 100 × to Chebyshev.
    let (pairs, pos) = lattice3d(40);
    let n = pos.len();
    for (multiple, multigrid) in [(1e4, true), (100.0, false)] {
        let mut rng = Rng::new(4);
        let mut solver = ThermalSolver::new(with_scheme(
            random_setup(&mut rng, &pos, 3),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Auto,
        ))
        .unwrap();
        let graph = random_graph(&mut rng, n, &pairs);
        let dt = multiple * solver.explicit_limit(&graph).unwrap().0;
        let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
        let levels = solver.multigrid_stats().sizes.len();
        println!(
            "40³ at {multiple:e} ×: {:?}, {} CG iterations, {levels} multigrid levels",
            r.solver, r.cg_iterations
        );
        assert_eq!(r.solver, SolverUsed::Iterative);
        assert_eq!(levels > 0, multigrid, "{multiple:e} ×");
    }
}

/// The memory estimate's bytes per node of a hierarchy
/// (`footprint::MULTIGRID_NODE_BYTES`) hold a built one at 10⁴ × the limit,
/// where hierarchies are deepest, with the fine Â and D^{-½} it adds to the
/// solver; and they are not more than twice what it holds.
#[test]
fn a_hierarchy_stays_within_the_estimates_bytes_per_node() {
    for (dimension, side) in [(3, 40), (2, 200)] {
        let (pairs, pos) = if dimension == 3 {
            lattice3d(side)
        } else {
            lattice2d(side)
        };
        let n = pos.len();
        let mut rng = Rng::new(5);
        let mut setup = with_scheme(
            random_setup(&mut rng, &pos, dimension),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Iterative,
        );
        setup.solver.preconditioner = MG;
        let mut solver = ThermalSolver::new(setup).unwrap();
        let graph = random_graph(&mut rng, n, &pairs);
        let dt = 1e4 * solver.explicit_limit(&graph).unwrap().0;
        solver.step(dt, &graph, &vec![0.0; n]).unwrap();
        let stats = solver.multigrid_stats();
        let bytes = stats.bytes as f64 + 4.0 * 2.0 * pairs.len() as f64 + 8.0 * n as f64;
        let per_node = bytes / n as f64;
        let bound = grit_thermal::footprint::multigrid_node_bytes(dimension);
        println!(
            "{dimension}D {n} nodes at 10⁴ ×: levels {:?}, {per_node:.0} B per node (estimate {bound})",
            stats.sizes
        );
        assert!(stats.sizes.len() >= 3, "{:?}", stats.sizes);
        assert!(
            (0.5 * bound..=bound).contains(&per_node),
            "{dimension}D: {per_node:.0} B per node against the estimate's {bound}"
        );
    }
}
