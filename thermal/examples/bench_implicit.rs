//! One implicit (backward Euler) step on packing-like graphs, both linear
//! solvers, steps of 1, 100 and 10⁴ × the explicit limit.
//!
//! Graphs: 3D simple cubic (6 neighbours, the contact coordination of a dense
//! random packing), 2D triangular (6 neighbours, hexagonal disc packing);
//! positions jittered by ±0.1 spacing, conductances uniform in [0.5, 1.5] with
//! 10 % of the pairs at 0 (neighbours not touching), heat capacities uniform
//! in [0.5, 2], temperatures uniform in [250, 350] K (a rough field: the hard
//! case for CG). CG tolerance 1e-8 (relative to the increment's right-hand side).
//!
//! cargo run --release -p grit-thermal --example bench_implicit [-- MODE]
//!
//! MODE: none (the main table, ~1 min; `--cg-only` skips the direct rows),
//! `--quick` (10⁴ only), `--precond` (3D 10⁶, CG with each preconditioner;
//! options in [`precond`]), `--crossover`
//! (direct vs CG over sizes and steps, for the automatic rule, ~1 min),
//! `--ordering` (AMD vs nested dissection), `--fields [--large]` (CG
//! iterations for three temperature fields), `--sequence [--large]` (ten
//! steps, both warm starts), `--first` (the first factorisations of 2D 10⁶),
//! `--multigrid` (three consecutive steps with the multigrid preconditioner;
//! options in [`multigrid`]).

use grit_thermal::{
    AutoRule, ConductanceGraph, FillOrdering, IntegratorKind, LinearSolverKind, Preconditioner,
    SolverUsed, SparseSystem, ThermalSetup, ThermalSolver, WarmStart,
};
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Problem {
    dimension: usize,
    positions: Vec<[f64; 3]>,
    pairs: Vec<(usize, usize)>,
    capacity: Vec<f64>,
    temperature: Vec<f64>,
    conductance: Vec<f64>,
}

fn problem(dimension: usize, side: usize, seed: u64) -> Problem {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut positions = Vec::new();
    let mut pairs = Vec::new();
    if dimension == 3 {
        let id = |i: usize, j: usize, k: usize| (i * side + j) * side + k;
        for i in 0..side {
            for j in 0..side {
                for k in 0..side {
                    positions.push([i as f64, j as f64, k as f64]);
                    if i + 1 < side {
                        pairs.push((id(i, j, k), id(i + 1, j, k)));
                    }
                    if j + 1 < side {
                        pairs.push((id(i, j, k), id(i, j + 1, k)));
                    }
                    if k + 1 < side {
                        pairs.push((id(i, j, k), id(i, j, k + 1)));
                    }
                }
            }
        }
    } else {
        let id = |i: usize, j: usize| i * side + j;
        for i in 0..side {
            for j in 0..side {
                positions.push([j as f64 + 0.5 * (i % 2) as f64, 0.0, i as f64 * 0.866]);
                if j + 1 < side {
                    pairs.push((id(i, j), id(i, j + 1)));
                }
                if i + 1 < side {
                    pairs.push((id(i, j), id(i + 1, j)));
                    let jj = if i % 2 == 0 { j.wrapping_sub(1) } else { j + 1 };
                    if jj < side {
                        pairs.push((id(i, j), id(i + 1, jj)));
                    }
                }
            }
        }
    }
    for x in &mut positions {
        for c in x.iter_mut().take(if dimension == 3 { 3 } else { 1 }) {
            *c += 0.2 * (rng.next() - 0.5);
        }
        if dimension == 2 {
            x[2] += 0.2 * (rng.next() - 0.5);
        }
    }
    let n = positions.len();
    let capacity = (0..n).map(|_| 0.5 + 1.5 * rng.next()).collect();
    let temperature = (0..n).map(|_| 250.0 + 100.0 * rng.next()).collect();
    let conductance = pairs
        .iter()
        .map(|_| {
            if rng.next() < 0.1 {
                0.0
            } else {
                0.5 + rng.next()
            }
        })
        .collect();
    Problem {
        dimension,
        positions,
        pairs,
        capacity,
        temperature,
        conductance,
    }
}

fn solver_for(
    p: &Problem,
    linear: LinearSolverKind,
    ordering: FillOrdering,
) -> (ThermalSolver, ConductanceGraph) {
    let mut setup = ThermalSetup::new(p.capacity.clone(), p.temperature.clone());
    setup.dimension = p.dimension;
    setup.positions = Some(p.positions.clone());
    setup.integrator = IntegratorKind::BackwardEuler;
    setup.solver.kind = linear;
    setup.solver.ordering = ordering;
    setup.solver.tolerance = 1e-8;
    setup.solver.max_factor_bytes = 12 << 30;
    // The tables of these modes are Chebyshev 8's (the default `Auto` would
    // switch to multigrid at large steps; `--multigrid` measures that).
    setup.solver.preconditioner = Preconditioner::POLYNOMIAL;
    let solver = ThermalSolver::new(setup).expect("setup");
    let mut graph =
        ConductanceGraph::with_pairs(p.capacity.len(), p.pairs.iter().copied()).expect("graph");
    graph.conductances_mut().copy_from_slice(&p.conductance);
    (solver, graph)
}

/// max_i Δt Σ_j H_ij / C_i for a step `dt` (the dominance the auto rule sees, θ = 1).
fn dominance(p: &Problem, dt: f64) -> f64 {
    let mut sum = vec![0.0; p.capacity.len()];
    for (&(i, j), &h) in p.pairs.iter().zip(&p.conductance) {
        sum[i] += h;
        sum[j] += h;
    }
    sum.iter()
        .zip(&p.capacity)
        .map(|(s, c)| dt * s / c)
        .fold(0.0, f64::max)
}

fn auto_choice(p: &Problem, dt: f64) -> SolverUsed {
    // Only the counts, the dimension and the dominance enter the rule.
    let diag = vec![1.0; p.capacity.len()];
    let pairs = vec![[0u32, 1u32]; p.pairs.len()];
    let off = vec![0.0; p.pairs.len()];
    AutoRule::default().choose(
        &SparseSystem {
            pattern_id: 0,
            pairs: &pairs,
            diag: &diag,
            off: &off,
            dimension: p.dimension,
            positions: None,
            dominance: dominance(p, dt),
        },
        false,
    )
}

fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// CPU time of the process (all threads, user + system) in ms, from
/// /proc/self/stat (clock ticks of 10 ms): on a shared machine it moves less
/// than the wall clock with the other jobs' load.
fn cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = after.split_whitespace().collect();
    let tick = |k: usize| {
        fields
            .get(k)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // fields 14 and 15 of stat (utime, stime) are 11 and 12 after the name
    (tick(11) + tick(12)) * 10.0
}

const MULTIPLES: [f64; 3] = [1.0, 100.0, 1e4];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let cg_only = args.iter().any(|a| a == "--cg-only");
    if args.iter().any(|a| a == "--crossover") {
        crossover();
        return;
    }
    if args.iter().any(|a| a == "--ordering") {
        ordering();
        return;
    }
    if args.iter().any(|a| a == "--sequence") {
        sequence(args.iter().any(|a| a == "--large"));
        return;
    }
    if args.iter().any(|a| a == "--first") {
        let p = problem(2, 1000, 42);
        let n = p.capacity.len();
        let (mut solver, graph) = solver_for(&p, LinearSolverKind::Direct, FillOrdering::Auto);
        for k in 0..3 {
            solver
                .step(1.0 + k as f64, &graph, &vec![0.0; n])
                .expect("step");
            let t = solver.timings();
            println!(
                "step {k}: symbolic {:.0} ms numeric {:.0} ms solve {:.0} ms",
                ms(t.symbolic),
                ms(t.numeric),
                ms(t.solve)
            );
        }
        return;
    }
    if args.iter().any(|a| a == "--precond") {
        precond(&args);
        return;
    }
    if args.iter().any(|a| a == "--multigrid") {
        multigrid(&args);
        return;
    }
    if args.iter().any(|a| a == "--fields") {
        fields(args.iter().any(|a| a == "--large"));
        return;
    }
    println!(
        "| dim | N | pairs | solver | Δt/Δt_e | symbolic ms | numeric ms | solve ms | step ms | CG iter | memory MB | auto |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let sizes: Vec<(usize, usize)> = if quick {
        vec![(3, 22), (2, 100)]
    } else {
        vec![(3, 22), (3, 46), (3, 100), (2, 100), (2, 316), (2, 1000)]
    };
    for (dim, side) in sizes {
        let p = problem(dim, side, 42);
        let n = p.capacity.len();
        let (probe, graph) = solver_for(&p, LinearSolverKind::Iterative, FillOrdering::Auto);
        let mut probe = probe;
        let limit = probe.explicit_limit(&graph).expect("limit").0;
        drop(probe);
        // Direct: one solver, so the symbolic factorisation is done once and reused.
        if cg_only {
            // Only the CG rows.
        } else if dim == 3 && n > 500_000 {
            println!(
                "| {dim}D | {n} | {} | direct | – | skipped: the factor needs ~10 GB and ~150 s (NOTES.md trial) | | | | | | |",
                p.pairs.len()
            );
        } else {
            let (mut solver, graph) = solver_for(&p, LinearSolverKind::Direct, FillOrdering::Auto);
            for m in MULTIPLES {
                let start = Instant::now();
                let r = solver
                    .step(m * limit, &graph, &vec![0.0; n])
                    .expect("direct step");
                let total = start.elapsed();
                let t = solver.timings();
                let mb = solver.factor_len() as f64 * 8.0 / 1e6;
                println!(
                    "| {dim}D | {n} | {} | direct | {m:e} | {} | {:.0} | {:.1} | {:.0} | – | {mb:.0} | {} |",
                    p.pairs.len(),
                    if r.symbolic_factorised {
                        format!("{:.0}", ms(t.symbolic))
                    } else {
                        "(kept)".into()
                    },
                    ms(t.numeric),
                    ms(t.solve),
                    ms(total),
                    if auto_choice(&p, m * limit) == SolverUsed::Direct {
                        "✓"
                    } else {
                        ""
                    },
                );
            }
        }
        for m in MULTIPLES {
            let (mut solver, graph) =
                solver_for(&p, LinearSolverKind::Iterative, FillOrdering::Auto);
            let start = Instant::now();
            let r = solver
                .step(m * limit, &graph, &vec![0.0; n])
                .expect("CG step");
            let total = start.elapsed();
            let t = solver.timings();
            // CSR values + columns, diagonal, and faer's CG vectors (≈ 5 N);
            // the Chebyshev preconditioner adds f32 values, a_ii^{-½} and
            // three work vectors.
            let mb = (p.pairs.len() as f64 * 2.0 * 16.0 + n as f64 * 8.0 * 11.0) / 1e6;
            println!(
                "| {dim}D | {n} | {} | CG | {m:e} | {:.0} | – | {:.0} | {:.0} | {} | {mb:.0} | {} |",
                p.pairs.len(),
                ms(t.symbolic),
                ms(t.solve),
                ms(total),
                r.cg_iterations,
                if auto_choice(&p, m * limit) == SolverUsed::Iterative {
                    "✓"
                } else {
                    ""
                },
            );
        }
    }
}

/// Direct (numeric + solve, symbolic kept) against CG per step, over sizes and
/// steps, to place the automatic rule's thresholds.
fn crossover() {
    println!(
        "| dim | N | Δt/Δt_e | dominance | direct numeric+solve ms | CG ms | CG iter | faster |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (dim, sides) in [
        (3usize, vec![12usize, 17, 22, 27, 34, 46]),
        (2, vec![100, 316, 1000]),
    ] {
        for side in sides {
            let p = problem(dim, side, 7);
            let n = p.capacity.len();
            let (mut direct, graph) = solver_for(&p, LinearSolverKind::Direct, FillOrdering::Auto);
            let limit = direct.explicit_limit(&graph).expect("limit").0;
            for m in [1.0, 10.0, 30.0, 100.0, 1e3, 1e4] {
                direct
                    .step(m * limit, &graph, &vec![0.0; n])
                    .expect("direct");
                let t = direct.timings();
                let d = ms(t.numeric) + ms(t.solve);
                let (mut cg, graph2) =
                    solver_for(&p, LinearSolverKind::Iterative, FillOrdering::Auto);
                let r = cg.step(m * limit, &graph2, &vec![0.0; n]).expect("cg");
                let c = ms(cg.timings().solve);
                println!(
                    "| {dim}D | {n} | {m:e} | {:.1} | {d:.1} | {c:.1} | {} | {} |",
                    dominance(&p, m * limit),
                    r.cg_iterations,
                    if d < c { "direct" } else { "CG" }
                );
            }
        }
    }
}

/// AMD against geometric nested dissection for the direct solver.
fn ordering() {
    println!("| dim | N | ordering | symbolic ms | numeric ms | solve ms | factor MB |");
    println!("|---|---|---|---|---|---|---|");
    for (dim, side) in [(3usize, 22usize), (3, 46), (2, 316), (2, 1000)] {
        let p = problem(dim, side, 3);
        let n = p.capacity.len();
        for ordering in [FillOrdering::Amd, FillOrdering::NestedDissection] {
            let (mut solver, graph) = solver_for(&p, LinearSolverKind::Direct, ordering);
            solver.step(1.0, &graph, &vec![0.0; n]).expect("step");
            let t = solver.timings();
            println!(
                "| {dim}D | {n} | {ordering:?} | {:.0} | {:.0} | {:.1} | {:.0} |",
                ms(t.symbolic),
                ms(t.numeric),
                ms(t.solve),
                solver.factor_len() as f64 * 8.0 / 1e6
            );
        }
    }
}

/// CG iterations and time for three temperature fields: rough (uniform
/// random), smooth (one long-wave sine across the box) and a hot spot
/// (uniform 300 K with 1 % of the particles at 400 K).
fn fields(large: bool) {
    println!("| dim | N | field | Δt/Δt_e | CG iter | CG ms |");
    println!("|---|---|---|---|---|---|");
    let sizes: &[(usize, usize)] = if large {
        &[(3, 100)]
    } else {
        &[(3, 46), (2, 316)]
    };
    for &(dim, side) in sizes {
        let mut p = problem(dim, side, 5);
        let n = p.capacity.len();
        let rough = p.temperature.clone();
        let mut rng = Rng(99);
        let smooth: Vec<f64> = p
            .positions
            .iter()
            .map(|x| 300.0 + 50.0 * (std::f64::consts::PI * x[0] / side as f64).sin())
            .collect();
        let spot: Vec<f64> = (0..n)
            .map(|_| if rng.next() < 0.01 { 400.0 } else { 300.0 })
            .collect();
        for (name, field) in [("rough", rough), ("smooth", smooth), ("hot spots", spot)] {
            p.temperature = field;
            for m in [1.0, 100.0, 1e4] {
                let (mut cg, graph) =
                    solver_for(&p, LinearSolverKind::Iterative, FillOrdering::Auto);
                let limit = cg.explicit_limit(&graph).expect("limit").0;
                let r = cg.step(m * limit, &graph, &vec![0.0; n]).expect("cg");
                println!(
                    "| {dim}D | {n} | {name} | {m:e} | {} | {:.0} |",
                    r.cg_iterations,
                    ms(cg.timings().solve)
                );
            }
        }
    }
}

/// Ten consecutive CG steps at 100 × the explicit limit on a heated packing
/// (smooth initial field, 1 % of the particles receiving heat every step, the
/// conductances changing by up to ±5 % per step as contacts evolve), for both
/// warm starts.
fn sequence(large: bool) {
    let side = if large { 100 } else { 46 };
    let mut p = problem(3, side, 8);
    let n = p.capacity.len();
    p.temperature = p
        .positions
        .iter()
        .map(|x| 300.0 + 50.0 * (std::f64::consts::PI * x[0] / side as f64).sin())
        .collect();
    let mut rng = Rng(5);
    let heated: Vec<bool> = (0..n).map(|_| rng.next() < 0.01).collect();
    println!("| warm start | N | CG iterations per step (10 steps at 100 × Δt_e) | total CG ms |");
    println!("|---|---|---|---|");
    for warm in [
        WarmStart::PreviousTemperatures,
        WarmStart::PreviousIncrement,
    ] {
        let mut setup = ThermalSetup::new(p.capacity.clone(), p.temperature.clone());
        setup.dimension = 3;
        setup.integrator = IntegratorKind::BackwardEuler;
        setup.solver.kind = LinearSolverKind::Iterative;
        setup.solver.tolerance = 1e-8;
        setup.solver.warm_start = warm;
        setup.solver.preconditioner = Preconditioner::POLYNOMIAL;
        let mut solver = ThermalSolver::new(setup).expect("setup");
        let mut graph = ConductanceGraph::with_pairs(n, p.pairs.iter().copied()).expect("graph");
        graph.conductances_mut().copy_from_slice(&p.conductance);
        let dt = 100.0 * solver.explicit_limit(&graph).expect("limit").0;
        let heat: Vec<f64> = heated.iter().map(|&h| if h { 20.0 } else { 0.0 }).collect();
        let mut its = Vec::new();
        let mut total = 0.0;
        let mut jitter = Rng(11);
        for _ in 0..10 {
            for (h, h0) in graph.conductances_mut().iter_mut().zip(&p.conductance) {
                *h = h0 * (1.0 + 0.05 * (2.0 * jitter.next() - 1.0));
            }
            let r = solver.step(dt, &graph, &heat).expect("step");
            its.push(r.cg_iterations);
            total += ms(solver.timings().solve);
        }
        println!("| {warm:?} | {n} | {its:?} | {total:.0} |");
    }
}

fn flag<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == name)
        .and_then(|k| args.get(k + 1))
        .map(String::as_str)
}

fn parse_precond(name: &str) -> Preconditioner {
    match name {
        "jacobi" => Preconditioner::Jacobi,
        "multigrid" | "amg" => Preconditioner::Multigrid,
        "auto" => Preconditioner::Auto,
        _ => Preconditioner::Chebyshev {
            degree: name
                .strip_prefix("cheb")
                .and_then(|d| d.parse().ok())
                .expect("--pre: jacobi, chebM or multigrid"),
        },
    }
}

/// One CG step (backward Euler) per preconditioner and step multiple, on the
/// 3D packing graph (default 100³ = 10⁶ unknowns).
///
/// --precond [--side S] [--multiples 1,100,1e4] [--pre jacobi,cheb2,cheb3]
///           [--tol 1e-8,1e-6] [--repeat R] [--error]
///
/// `--error` also solves each case at tolerance 1e-13 (Jacobi) and reports
/// ‖T − T_ref‖₂/‖T_ref − T⁽⁰⁾‖₂ and max |T − T_ref| (K).
fn precond(args: &[String]) {
    let side: usize = flag(args, "--side").map_or(100, |s| s.parse().expect("--side"));
    let multiples: Vec<f64> = flag(args, "--multiples")
        .unwrap_or("1,100,1e4")
        .split(',')
        .map(|m| m.parse().expect("--multiples"))
        .collect();
    let pres: Vec<Preconditioner> = flag(args, "--pre")
        .unwrap_or("jacobi,cheb2,cheb3,cheb4")
        .split(',')
        .map(parse_precond)
        .collect();
    let tols: Vec<f64> = flag(args, "--tol")
        .unwrap_or("1e-8")
        .split(',')
        .map(|t| t.parse().expect("--tol"))
        .collect();
    let with_error = args.iter().any(|a| a == "--error");
    let repeat: usize = flag(args, "--repeat").map_or(1, |r| r.parse().expect("--repeat"));
    let p = problem(3, side, 42);
    let n = p.capacity.len();
    let make = |pre: Preconditioner, tol: f64| {
        let mut setup = ThermalSetup::new(p.capacity.clone(), p.temperature.clone());
        setup.dimension = 3;
        setup.positions = Some(p.positions.clone());
        setup.solver.kind = LinearSolverKind::Iterative;
        setup.solver.tolerance = tol;
        setup.solver.preconditioner = pre;
        let solver = ThermalSolver::new(setup).expect("setup");
        let mut graph = ConductanceGraph::with_pairs(n, p.pairs.iter().copied()).expect("graph");
        graph.conductances_mut().copy_from_slice(&p.conductance);
        (solver, graph)
    };
    let limit = {
        let (mut s, g) = make(Preconditioner::Jacobi, 1e-8);
        s.explicit_limit(&g).expect("limit").0
    };
    println!(
        "3D N = {n}, pairs = {}, CG tolerances {tols:?}, {} rayon threads",
        p.pairs.len(),
        rayon::current_num_threads()
    );
    println!(
        "| Δt/Δt_e | tolerance | preconditioner | CG iter | CSR build ms | solve ms | step ms | ms/iter |{}",
        if with_error {
            " ‖T − T_ref‖/‖ΔT‖ | max \\|T − T_ref\\| K |"
        } else {
            ""
        }
    );
    println!(
        "|---|---|---|---|---|---|---|---|{}",
        if with_error { "---|---|" } else { "" }
    );
    for &m in &multiples {
        let reference = with_error.then(|| {
            let (mut s, g) = make(Preconditioner::Jacobi, 1e-13);
            s.step(m * limit, &g, &vec![0.0; n]).expect("reference");
            s.temperatures().to_vec()
        });
        for (&tol, &pre) in tols.iter().flat_map(|t| pres.iter().map(move |p| (t, p))) {
            // The fastest of `repeat` runs (the machine is shared).
            let mut best: Option<(ThermalSolver, grit_thermal::StepReport, f64, f64, f64)> = None;
            for _ in 0..repeat {
                let (mut solver, graph) = make(pre, tol);
                let start = Instant::now();
                let r = solver
                    .step(m * limit, &graph, &vec![0.0; n])
                    .expect("CG step");
                let total = ms(start.elapsed());
                let solve = ms(solver.timings().solve);
                let build = ms(solver.timings().symbolic);
                if best.as_ref().is_none_or(|b| total < b.2) {
                    best = Some((solver, r, total, solve, build));
                }
            }
            let Some((solver, r, total, solve, build)) = best else {
                return;
            };
            let mut line = format!(
                "| {m:e} | {tol:e} | {pre:?} | {} | {build:.0} | {solve:.0} | {total:.0} | {:.1} |",
                r.cg_iterations,
                solve / r.cg_iterations.max(1) as f64
            );
            if let Some(t_ref) = &reference {
                let t = solver.temperatures();
                let (mut err, mut change, mut worst) = (0.0f64, 0.0f64, 0.0f64);
                for ((a, b), t0) in t.iter().zip(t_ref).zip(&p.temperature) {
                    err += (a - b) * (a - b);
                    change += (b - t0) * (b - t0);
                    worst = worst.max((a - b).abs());
                }
                line += &format!(" {:.1e} | {worst:.1e} |", (err / change).sqrt());
            }
            println!("{line}");
        }
    }
}

/// Three consecutive backward Euler steps with the multigrid preconditioner
/// per size and step multiple: the first (CSR and hierarchy built), the
/// second on the same graph (aggregates and patterns kept, values
/// recomputed), the third with every conductance changed by up to ±5 %.
///
/// --multigrid [--dim 3] [--sides 22,46,100] [--multiples 1,100,1e4] [--pre multigrid]
/// [--tolerance 1e-8]
fn multigrid(args: &[String]) {
    let dim: usize = flag(args, "--dim").map_or(3, |d| d.parse().expect("--dim"));
    let default_sides = if dim == 3 {
        "22,46,100"
    } else {
        "100,316,1000"
    };
    let sides: Vec<usize> = flag(args, "--sides")
        .unwrap_or(default_sides)
        .split(',')
        .map(|s| s.parse().expect("--sides"))
        .collect();
    let multiples: Vec<f64> = flag(args, "--multiples")
        .unwrap_or("1,100,1e4")
        .split(',')
        .map(|m| m.parse().expect("--multiples"))
        .collect();
    let pre = parse_precond(flag(args, "--pre").unwrap_or("multigrid"));
    let tolerance: f64 =
        flag(args, "--tolerance").map_or(1e-8, |t| t.parse().expect("--tolerance"));
    println!(
        "{dim}D, {pre:?}, tolerance {tolerance:e}, {} rayon threads",
        rayon::current_num_threads()
    );
    println!(
        "| N | Δt/Δt_e | step | CG iter | CSR build ms | hierarchy ms | solve ms | step ms | CPU ms | levels | entries/level | rebuilds | hierarchy MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &side in &sides {
        let p = problem(dim, side, 42);
        let n = p.capacity.len();
        for &m in &multiples {
            let (mut solver, mut graph) = {
                let mut setup = ThermalSetup::new(p.capacity.clone(), p.temperature.clone());
                setup.dimension = dim;
                setup.positions = Some(p.positions.clone());
                setup.solver.kind = LinearSolverKind::Iterative;
                setup.solver.tolerance = tolerance;
                setup.solver.preconditioner = pre;
                let solver = ThermalSolver::new(setup).expect("setup");
                let mut graph =
                    ConductanceGraph::with_pairs(n, p.pairs.iter().copied()).expect("graph");
                graph.conductances_mut().copy_from_slice(&p.conductance);
                (solver, graph)
            };
            let dt = m * solver.explicit_limit(&graph).expect("limit").0;
            let mut jitter = Rng(17);
            for (k, label) in ["first", "same H", "H ±5 %"].iter().enumerate() {
                if k == 2 {
                    for (h, h0) in graph.conductances_mut().iter_mut().zip(&p.conductance) {
                        *h = h0 * (1.0 + 0.05 * (2.0 * jitter.next() - 1.0));
                    }
                }
                let source = vec![0.0; n];
                let (start, cpu) = (Instant::now(), cpu_ms());
                let r = solver.step(dt, &graph, &source).expect("step");
                let total = ms(start.elapsed());
                let cpu = cpu_ms() - cpu;
                let t = solver.timings();
                let stats = solver.multigrid_stats();
                println!(
                    "| {n} | {m:e} | {label} | {} | {:.0} | {:.0} | {:.0} | {total:.0} | {cpu:.0} | {:?} | {:?} | {} | {:.0} |",
                    r.cg_iterations,
                    if k == 0 { ms(t.symbolic) } else { 0.0 },
                    ms(t.numeric),
                    ms(t.solve),
                    stats.sizes,
                    stats.entries,
                    stats.rebuilds,
                    stats.bytes as f64 / 1e6,
                );
            }
        }
    }
}
