//! DESIGN.md §6 case 5: a chain of particles between two imposed
//! temperatures. Steady state (linear for equal links), the transient against
//! the exact solution of the semi-discrete system, and the order of
//! convergence of backward Euler (1) and Crank–Nicolson (2).
//!
//! Exact semi-discrete solution: C dT/dt = −L T + b. With T* = L⁻¹b and
//! S = C^{-1/2} L C^{-1/2} = U Λ Uᵀ (faer's dense self-adjoint eigensolver),
//! T(t) = T* + C^{-1/2} U e^{−Λt} Uᵀ C^{1/2} (T(0) − T*).

#![allow(clippy::needless_range_loop)] // dense index arithmetic of the exact solution

mod common;
use common::*;
use faer::{Mat, Side};
use grit_thermal::{IntegratorKind, LinearSolverKind, ThermalSolver};

/// Exact temperatures of the free particles at time t.
fn exact(c: &[f64], h: &[f64], tl: f64, tr: f64, t0: &[f64], t: f64) -> Vec<f64> {
    let n = c.len();
    let mut l = Mat::<f64>::zeros(n, n);
    let mut b = vec![0.0; n];
    for k in 0..=n {
        // link k joins particle k and k+1 (0 and n+1 imposed); free index = particle − 1.
        let (a, bb) = (k as isize - 1, k as isize);
        if a >= 0 {
            l[(a as usize, a as usize)] += h[k];
        }
        if (bb as usize) < n {
            l[(bb as usize, bb as usize)] += h[k];
        }
        if a >= 0 && (bb as usize) < n {
            l[(a as usize, bb as usize)] -= h[k];
            l[(bb as usize, a as usize)] -= h[k];
        }
    }
    b[0] += h[0] * tl;
    b[n - 1] += h[n] * tr;
    // Steady state by the eigen-decomposition as well (L = C^{1/2} S C^{1/2}).
    let mut s = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            s[(i, j)] = l[(i, j)] / (c[i] * c[j]).sqrt();
        }
    }
    let eig = s.self_adjoint_eigen(Side::Lower).unwrap();
    let (u, lam) = (eig.U(), eig.S().column_vector());
    // T* = C^{-1/2} S⁻¹ C^{-1/2} b
    let bs: Vec<f64> = (0..n).map(|i| b[i] / c[i].sqrt()).collect();
    let mut steady = vec![0.0; n];
    let mut out = vec![0.0; n];
    let dev0: Vec<f64> = {
        let mut tmp = vec![0.0; n];
        for k in 0..n {
            let proj: f64 = (0..n).map(|i| u[(i, k)] * bs[i]).sum::<f64>() / lam[k];
            for i in 0..n {
                tmp[i] += u[(i, k)] * proj;
            }
        }
        for i in 0..n {
            steady[i] = tmp[i] / c[i].sqrt();
        }
        (0..n).map(|i| (t0[i] - steady[i]) * c[i].sqrt()).collect()
    };
    for k in 0..n {
        let proj: f64 = (0..n).map(|i| u[(i, k)] * dev0[i]).sum::<f64>() * (-lam[k] * t).exp();
        for i in 0..n {
            out[i] += u[(i, k)] * proj;
        }
    }
    (0..n).map(|i| steady[i] + out[i] / c[i].sqrt()).collect()
}

fn run(
    c: &[f64],
    h: &[f64],
    t0: &[f64],
    kind: IntegratorKind,
    linear: LinearSolverKind,
    dt: f64,
    steps: usize,
) -> Vec<f64> {
    let (setup, graph) = chain(c, h, 400.0, 300.0, t0);
    let mut setup = with_scheme(setup, kind, linear);
    setup.solver.tolerance = 1e-13;
    let mut solver = ThermalSolver::new(setup).unwrap();
    let heat = vec![0.0; c.len() + 2];
    for _ in 0..steps {
        let r = solver.step(dt, &graph, &heat).unwrap();
        assert!(
            r.residual.abs() <= 1e-14 * r.balance_scale,
            "balance residual {} against a scale of {}",
            r.residual,
            r.balance_scale
        );
    }
    solver.temperatures()[1..=c.len()].to_vec()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn steady_state_is_linear() {
    // Equal links, unequal capacities, a rough start; backward Euler at a huge step.
    let n = 30;
    let mut rng = Rng::new(5);
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h = vec![0.7; n + 1];
    let t0: Vec<f64> = (0..n).map(|_| rng.range(250.0, 450.0)).collect();
    let linear_profile: Vec<f64> = (1..=n)
        .map(|i| 400.0 + (300.0 - 400.0) * i as f64 / (n + 1) as f64)
        .collect();
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let t = run(&c, &h, &t0, IntegratorKind::BackwardEuler, linear, 1e9, 6);
        let err = max_diff(&t, &linear_profile);
        println!(
            "steady state, backward Euler Δt = 1e9 s ×6, {linear:?}: max |T − linear| = {err:.2e} K"
        );
        assert!(err < 1e-10, "{linear:?}: {err:e}");
    }
}

#[test]
fn transient_matches_the_exact_discrete_solution() {
    let n = 25;
    let mut rng = Rng::new(11);
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h: Vec<f64> = (0..=n).map(|_| rng.range(0.5, 1.5)).collect();
    let t0: Vec<f64> = (0..n).map(|_| rng.range(250.0, 450.0)).collect();
    // Explicit limit min C_i/ΣH ≈ 0.17 s; λ_min ~ 2·10⁻³/s. Run to t = 40 s.
    let t_end = 40.0;
    let reference = exact(&c, &h, 400.0, 300.0, &t0, t_end);
    let initial_dev = max_diff(&t0, &reference);
    // (integrator, steps, tolerance in K): 2.5 × the error measured at
    // Δt = 0.01 s (first order: 2.2e-3 K, Crank–Nicolson: 2.7e-7 K); the
    // order test below checks how these errors scale with Δt.
    let cases = [
        (
            IntegratorKind::ExplicitEuler,
            LinearSolverKind::Auto,
            4000,
            5.6e-3,
        ),
        (
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Direct,
            4000,
            5.6e-3,
        ),
        (
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Iterative,
            4000,
            5.6e-3,
        ),
        (
            IntegratorKind::CrankNicolson,
            LinearSolverKind::Direct,
            4000,
            6.7e-7,
        ),
        (
            IntegratorKind::CrankNicolson,
            LinearSolverKind::Iterative,
            4000,
            6.7e-7,
        ),
    ];
    for (kind, linear, steps, tol) in cases {
        let t = run(&c, &h, &t0, kind, linear, t_end / steps as f64, steps);
        let err = max_diff(&t, &reference);
        println!(
            "chain transient {kind:?}/{linear:?}, Δt = {:.0e} s: max error at t = {t_end} s: {err:.2e} K (initial deviation {initial_dev:.1} K, tolerance {tol:.1e})",
            t_end / steps as f64
        );
        assert!(err < tol, "{kind:?}/{linear:?}: {err:e} ≥ {tol:e}");
    }
}

#[test]
fn order_of_convergence() {
    // Equal links and capacities: the sine modes are exact eigenvectors, so a
    // start on the two lowest modes excites nothing else.
    let n = 20;
    let c = vec![1.0; n];
    let h = vec![1.0; n + 1];
    let steady: Vec<f64> = (1..=n)
        .map(|i| 400.0 + (300.0 - 400.0) * i as f64 / (n + 1) as f64)
        .collect();
    let t0: Vec<f64> = (1..=n)
        .map(|i| {
            let x = std::f64::consts::PI * i as f64 / (n + 1) as f64;
            steady[i - 1] + 50.0 * x.sin() + 20.0 * (2.0 * x).sin()
        })
        .collect();
    let lambda1 = 2.0 * (1.0 - (std::f64::consts::PI / (n + 1) as f64).cos());
    let t_end = 1.0 / lambda1;
    let reference = exact(&c, &h, 400.0, 300.0, &t0, t_end);
    for (kind, expected) in [
        (IntegratorKind::BackwardEuler, 1.0),
        (IntegratorKind::CrankNicolson, 2.0),
    ] {
        for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
            let errors: Vec<f64> = [10usize, 20, 40, 80]
                .iter()
                .map(|&m| {
                    max_diff(
                        &run(&c, &h, &t0, kind, linear, t_end / m as f64, m),
                        &reference,
                    )
                })
                .collect();
            let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            println!(
                "order {kind:?}/{linear:?}: errors {:?} K for 10, 20, 40, 80 steps; orders {orders:.4?}",
                errors
                    .iter()
                    .map(|e| format!("{e:.3e}"))
                    .collect::<Vec<_>>()
            );
            let last = orders[orders.len() - 1];
            assert!(
                (last - expected).abs() < 0.1 * expected,
                "{kind:?}/{linear:?}: order {last} not within 10 % of {expected}"
            );
        }
    }
}
