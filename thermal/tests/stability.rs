//! DESIGN.md §6 case 7 and issue 7: backward Euler stays bounded and monotone
//! at a step a million times the explicit limit and on a 10⁴ K jump; implicit
//! steps are the exact discrete solution over six decades of conductivity;
//! explicit Euler above its limit is refused by the solver and sub-stepped by
//! the unit; Crank–Nicolson's oscillations at large steps are detected and
//! reported (per step and over a run).

mod common;
use common::*;
use grit_coupling::Unit;
use grit_thermal::conductance::contact_conductance;
use grit_thermal::unit::Block;
use grit_thermal::{
    ConductanceGraph, IntegratorKind, LinearSolverKind, ThermalError, ThermalSetup, ThermalSolver,
    ThermalUnit,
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

/// An explicit Euler solver of `setup`, and its limit on `graph` with the particle that sets it.
fn explicit(mut setup: ThermalSetup, graph: &ConductanceGraph) -> (ThermalSolver, f64, usize) {
    setup.integrator = IntegratorKind::ExplicitEuler;
    let mut solver = ThermalSolver::new(setup).unwrap();
    let (limit, particle) = solver.explicit_limit(graph).unwrap();
    (solver, limit, particle)
}

#[test]
fn explicit_euler_above_its_limit_is_refused() {
    let (setup, graph) = cold_chain(10);
    let (mut solver, limit, particle) = explicit(setup, &graph);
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

const HOT: f64 = 10_300.0;
const COLD: f64 = 300.0;

/// A chain of `n` free particles (random C in [0.5, 2], random links in
/// [0.5, 1.5]) between a 10 300 K and a 300 K reservoir, its left half at
/// 10 300 K and its right half at 300 K: a jump of 10⁴ K between neighbours.
fn jump_chain(n: usize) -> (ThermalSetup, ConductanceGraph) {
    let mut rng = Rng::new(77);
    let c: Vec<f64> = (0..n).map(|_| rng.range(0.5, 2.0)).collect();
    let h: Vec<f64> = (0..=n).map(|_| rng.range(0.5, 1.5)).collect();
    let initial: Vec<f64> = (0..n).map(|i| if i < n / 2 { HOT } else { COLD }).collect();
    chain(&c, &h, HOT, COLD, &initial)
}

/// Largest excursion (K) of `t` outside [COLD, HOT], and largest rise along
/// the chain t[i + 1] − t[i] (the profile starts non-increasing; a rise is a
/// new extremum: an oscillation).
fn excursion_and_rise(t: &[f64]) -> (f64, f64) {
    let out = t
        .iter()
        .map(|&x| (x - HOT).max(COLD - x))
        .fold(f64::NEG_INFINITY, f64::max);
    let rise = t
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::NEG_INFINITY, f64::max);
    (out, rise)
}

#[test]
fn backward_euler_on_a_ten_thousand_kelvin_jump_keeps_the_maximum_principle_at_any_step() {
    // Δt from 10⁻³ to 10⁶ × the explicit limit, 10 steps each.
    // Tolerance: 10⁻¹⁰ of the jump (10⁻⁶ K) on the bounds and on the rise.
    let tol = 1e-10 * (HOT - COLD);
    let n = 40;
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let (mut worst_out, mut worst_rise) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for e in -3..=6 {
            let (setup, graph) = jump_chain(n);
            let mut setup = with_scheme(setup, IntegratorKind::BackwardEuler, linear);
            setup.solver.tolerance = 1e-12;
            let mut solver = ThermalSolver::new(setup).unwrap();
            let dt = 10f64.powi(e) * solver.explicit_limit(&graph).unwrap().0;
            for _ in 0..10 {
                let r = solver.step(dt, &graph, &[0.0; 42]).unwrap();
                assert!(
                    !r.oscillating && r.max_principle_violations == 0 && r.reversals == 0,
                    "{linear:?} at 1e{e} × the limit: {r:?}"
                );
                let (out, rise) = excursion_and_rise(solver.temperatures());
                worst_out = worst_out.max(out);
                worst_rise = worst_rise.max(rise);
            }
        }
        println!(
            "backward Euler {linear:?} on the 10⁴ K jump, Δt = 1e-3 … 1e6 × the limit: \
             largest excursion beyond [300, 10300] K {worst_out:.2e} K (≤ 0: inside), \
             largest rise along the chain {worst_rise:.2e} K (tolerance {tol:.0e} K)"
        );
        assert!(
            worst_out <= tol,
            "{linear:?}: left the bounds by {worst_out:e} K"
        );
        assert!(
            worst_rise <= tol,
            "{linear:?}: oscillates by {worst_rise:e} K"
        );
    }
}

#[test]
fn backward_euler_keeps_the_maximum_principle_on_3d_lattices() {
    // Random C and H, one step each: a 10³ lattice with a random field
    // (250–350 K) at 10⁶ × the limit, and an 8³ lattice with a 10⁴ K jump (the
    // half x < 4 at 10 300 K, the rest at 300 K) at 10⁻³, 1, 10³, 10⁶ × the
    // limit. Excursion beyond the initial [min, max]: tolerance 10⁻⁹ K and
    // 10⁻¹⁰ of the jump (10⁻⁶ K); nothing reported.
    let mut rng = Rng::new(4);
    for (side, jump, exponents) in [(10, false, &[6][..]), (8, true, &[-3, 0, 3, 6][..])] {
        let (pairs, pos) = lattice3d(side);
        let n = pos.len();
        for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
            let mut worst = f64::NEG_INFINITY;
            for &e in exponents {
                let mut setup = with_scheme(
                    random_setup(&mut rng, &pos, 3),
                    IntegratorKind::BackwardEuler,
                    linear,
                );
                if jump {
                    setup.temperature = pos
                        .iter()
                        .map(|x| if x[0] < 4.0 { HOT } else { COLD })
                        .collect();
                    setup.solver.tolerance = 1e-12;
                }
                let (lo, hi) = setup
                    .temperature
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                        (a.min(t), b.max(t))
                    });
                let mut solver = ThermalSolver::new(setup).unwrap();
                let graph = random_graph(&mut rng, n, &pairs);
                let dt = 10f64.powi(e) * solver.explicit_limit(&graph).unwrap().0;
                let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
                assert!(
                    !r.oscillating && r.max_principle_violations == 0 && r.reversals == 0,
                    "{r:?}"
                );
                let excess = solver
                    .temperatures()
                    .iter()
                    .map(|&t| (t - hi).max(lo - t))
                    .fold(f64::NEG_INFINITY, f64::max);
                worst = worst.max(excess);
            }
            let tol = if jump { 1e-10 * (HOT - COLD) } else { 1e-9 };
            println!(
                "3D {side}³ backward Euler {linear:?}, {}: largest excursion beyond the initial range {worst:.2e} K (tolerance {tol:.0e})",
                if jump {
                    "10⁴ K jump at 1e-3 … 1e6 × the limit"
                } else {
                    "random field at 1e6 × the limit"
                }
            );
            assert!(worst <= tol, "{linear:?}: {worst:e} K");
        }
    }
}

#[test]
fn sources_do_not_trigger_the_checks_of_a_monotone_scheme() {
    // The jump chain with random sources Q_i (−200 … 2000 J per step, C_i =
    // 0.5 … 2 J/K) and a temperature-dependent conductivity: backward Euler
    // at 10⁻³ … 10⁶ × the limit and Crank–Nicolson at 0.5 × are monotone, so
    // no particle may be reported outside its (source-widened) bound or
    // reversed across its neighbours' mean; without the q_i term of the
    // reversal check a source would be counted as a flip.
    let mut rng = Rng::new(31);
    for (kind, exponents) in [
        (
            IntegratorKind::BackwardEuler,
            &[-3.0, -1.0, 0.0, 1.0, 3.0, 6.0][..],
        ),
        (
            IntegratorKind::CrankNicolson,
            &[-std::f64::consts::LOG10_2][..],
        ),
    ] {
        for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
            let (setup, graph) = jump_chain(40);
            let mut setup = with_scheme(setup, kind, linear);
            setup.materials[0].temperature_dependence = Some(grit_thermal::TemperatureDependence {
                reference_temperature: 300.0,
                conductivity_slope: 1e-4,
                heat_capacity_slope: 0.0,
            });
            setup.solver.tolerance = 1e-12;
            let mut solver = ThermalSolver::new(setup).unwrap();
            let limit = solver.explicit_limit(&graph).unwrap().0;
            let mut flagged = 0;
            for &e in exponents {
                for _ in 0..3 {
                    let heat: Vec<f64> = (0..42).map(|_| rng.range(-200.0, 2000.0)).collect();
                    let r = solver.step(10f64.powf(e) * limit, &graph, &heat).unwrap();
                    flagged += (r.oscillating || r.reversals > 0 || r.max_principle_violations > 0)
                        as usize;
                }
            }
            println!("{kind:?} {linear:?} with sources: {flagged} steps flagged");
            assert_eq!(flagged, 0, "{kind:?} {linear:?}");
        }
    }
}

#[test]
fn crank_nicolson_oscillation_on_the_jump_is_detected_and_counted() {
    for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
        let (setup, graph) = jump_chain(40);
        let mut solver = ThermalSolver::new(with_scheme(
            setup.clone(),
            IntegratorKind::CrankNicolson,
            linear,
        ))
        .unwrap();
        let limit = solver.explicit_limit(&graph).unwrap().0;
        // Up to 2 × the explicit limit CN is monotone: nothing reported.
        for multiple in [0.5, 1.0, 1.9] {
            let r = solver.step(multiple * limit, &graph, &[0.0; 42]).unwrap();
            assert!(
                !r.oscillating
                    && r.max_principle_violations == 0
                    && r.max_principle_excess <= 1e-10 * (HOT - COLD)
                    && r.reversals == 0,
                "{multiple} × the limit: {r:?}"
            );
        }
        // At 100 × the limit the stiff modes flip sign each step: the field
        // stays within [300, 10300] K (the global bound sees nothing) but the
        // particles near the jump are flipped across their neighbours' mean,
        // which leaves a new extremum (a rise along the chain).
        let mut solver =
            ThermalSolver::new(with_scheme(setup, IntegratorKind::CrankNicolson, linear)).unwrap();
        let r = solver.step(100.0 * limit, &graph, &[0.0; 42]).unwrap();
        let (out, rise) = excursion_and_rise(solver.temperatures());
        println!(
            "Crank–Nicolson {linear:?} at 100 × the limit on the 10⁴ K jump: {} of 40 particles \
             reversed, by up to {:.1} K; outside [300, 10300] K: {} particles, by {:.2e} K \
             (field: {out:.2e} K); largest rise along the chain {rise:.1} K; oscillating = {}",
            r.reversals,
            r.reversal_excess,
            r.max_principle_violations,
            r.max_principle_excess,
            r.oscillating
        );
        assert!(r.oscillating);
        assert!(r.reversals > 0 && r.reversals <= 40);
        assert!(r.reversal_excess > 1.0);
        assert!(rise > 1.0, "no new extremum: {rise} K");
    }
}

/// The jump chain behind the unit (3D contacts, k = 1: pair radius a = H/2
/// gives H = 2ka), initialised, its pairs set.
fn jump_unit(integrator: IntegratorKind) -> (ThermalUnit, f64) {
    let (setup, graph) = jump_chain(40);
    let mut setup = with_scheme(setup, integrator, LinearSolverKind::Direct);
    setup.dimension = 3;
    let limit = ThermalSolver::new(setup.clone())
        .unwrap()
        .explicit_limit(&graph)
        .unwrap()
        .0;
    let pairs: Vec<Pair> = graph
        .pairs()
        .iter()
        .zip(graph.conductances())
        .map(|(&[i, j], &h)| (i as usize + 1, j as usize + 1, 0.5 * h, 0.0))
        .collect();
    let mut u = initialised(ThermalUnit::new(setup, pairs.len(), vec![], "m", "J").unwrap());
    set_pairs(&mut u, &pairs);
    (u, limit)
}

#[test]
fn explicit_euler_beyond_its_limit_is_refused_by_the_solver_and_sub_stepped_by_the_unit() {
    let (setup, graph) = jump_chain(40);
    let (mut solver, limit, _) = explicit(setup, &graph);
    let err = solver.step(100.5 * limit, &graph, &[0.0; 42]).unwrap_err();
    assert!(
        matches!(err, ThermalError::ExplicitStepAboveLimit { .. }),
        "{err:?}"
    );
    // The unit takes h = 100.5 × the limit as ⌈100.5⌉ = 101 sub-steps, each
    // within the limit: bounded and monotone, nothing reported.
    let (mut u, unit_limit) = jump_unit(IntegratorKind::ExplicitEuler);
    assert!((unit_limit - limit).abs() <= 1e-15 * limit);
    let h = 100.5 * limit;
    let mut worst = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for _ in 0..5 {
        step(&mut u, h);
        assert_eq!(u.last_sub_steps(), 101);
        let (out, rise) = excursion_and_rise(&temperatures(&u));
        worst = (worst.0.max(out), worst.1.max(rise));
    }
    let o = *u.oscillation();
    println!(
        "explicit Euler through the unit at h = 100.5 × the limit: {} sub-steps in 5 steps, \
         excursion {:.2e} K, rise {:.2e} K, oscillating steps {}",
        o.steps, worst.0, worst.1, o.oscillating_steps
    );
    assert_eq!(o.steps, 505);
    assert_eq!(o.oscillating_steps, 0);
    // tolerance: round-off, 10⁻¹² of the jump
    assert!(worst.0 <= 1e-12 * (HOT - COLD) && worst.1 <= 1e-12 * (HOT - COLD));
    // Beyond 10⁶ sub-steps the unit refuses, naming the count and the limit.
    let before = temperatures(&u);
    let t = u.time();
    let message = u.do_step(t, 2e6 * limit).unwrap_err().to_string();
    println!("refusal: {message}");
    assert!(
        message.contains("needs more than 1000000 explicit Euler sub-steps")
            && message.contains(&format!("(limit {limit:e} s)")),
        "{message}"
    );
    assert_eq!(temperatures(&u), before, "a refused step changed the state");
}

#[test]
fn the_unit_reports_crank_nicolson_oscillation_over_the_run() {
    // CN: three steps at 0.5 × the limit (monotone), then three at 100 ×.
    // The first oscillating step raises one warning (the tally's text), handed
    // over once; the later ones are only counted.
    let (mut u, limit) = jump_unit(IntegratorKind::CrankNicolson);
    for _ in 0..3 {
        step(&mut u, 0.5 * limit);
        assert_eq!(u.take_warnings(), Vec::<String>::new());
    }
    assert_eq!(u.oscillation().oscillating_steps, 0);
    let before = u.save_state().unwrap();
    let mut warnings = Vec::new();
    for _ in 0..3 {
        step(&mut u, 100.0 * limit);
        warnings.push(u.take_warnings());
        if warnings.len() == 1 {
            let w = u.oscillation().warning().expect("the step oscillated");
            assert!(w.starts_with("thermal step 4 oscillates: "), "{w}");
            assert_eq!(warnings[0], [w]);
            assert!(u.take_warnings().is_empty(), "handed over once");
        }
    }
    assert!(
        warnings[1].is_empty() && warnings[2].is_empty(),
        "{warnings:?}"
    );
    let o = *u.oscillation();
    println!("unit, Crank–Nicolson 3 × 0.5 then 3 × 100 × the limit: {o:?}");
    assert_eq!(o.steps, 6);
    assert_eq!(o.first_oscillating_step, Some(3));
    assert!(o.oscillating_steps >= 2 && o.worst_reversals > 0 && o.worst_reversal > 1.0);
    // The tally is the unit's maximum_principle.* outputs, and comes back from them.
    let outputs: Vec<f64> = (0..7)
        .map(|k| get(&u, u.reference(Block::MaximumPrinciple, k)))
        .collect();
    assert_eq!(outputs, o.outputs());
    assert_eq!(outputs[..3], [6.0, o.oscillating_steps as f64, 3.0]);
    assert_eq!(grit_thermal::OscillationTally::from_outputs(o.outputs()), o);
    let names: Vec<String> = (0..7)
        .map(|k| {
            u.variables()
                .get(u.reference(Block::MaximumPrinciple, k))
                .unwrap()
                .name()
                .into_owned()
        })
        .collect();
    assert_eq!(names[1], "maximum_principle.oscillating_steps");
    // A unit set back before the first oscillation warns again; one past it does not.
    let after = u.save_state().unwrap();
    u.restore_state(&before).unwrap();
    step(&mut u, 100.0 * limit);
    assert_eq!(u.take_warnings(), warnings[0]);
    u.restore_state(&after).unwrap();
    step(&mut u, 100.0 * limit);
    assert!(u.take_warnings().is_empty());
    // Backward Euler at the same steps: nothing.
    let (mut u, _) = jump_unit(IntegratorKind::BackwardEuler);
    for m in [0.5, 100.0, 1e6] {
        step(&mut u, m * limit);
        assert!(u.take_warnings().is_empty());
    }
    assert_eq!(
        get(&u, u.reference(Block::MaximumPrinciple, 2)),
        -1.0,
        "no first oscillating step"
    );
    assert_eq!(
        *u.oscillation(),
        grit_thermal::OscillationTally {
            steps: 3,
            ..Default::default()
        }
    );
}

/// Mode m of a uniform adiabatic chain of n particles: cos(π m (i + ½)/n),
/// eigenvector of its Laplacian with eigenvalue (2H)(1 − cos(π m/n)).
fn mode(n: usize, m: usize, i: usize) -> f64 {
    (std::f64::consts::PI * m as f64 * (i as f64 + 0.5) / n as f64).cos()
}

#[test]
fn implicit_steps_are_the_exact_discrete_solution_over_six_decades_of_conductivity() {
    // n equal particles (C = 1 J/K) in an adiabatic chain, contacts of radius
    // a = 0.05 with H = 2ka, k = 1 … 10⁶ W/(m K), Δt = 1 s: Δt from 0.1 to 10⁵
    // × the explicit limit C/(2H). Started on modes (amplitudes A_m) about
    // 300 K, the discrete solution multiplies mode m by g(λ_m Δt) each step,
    // λ_m = (2H/C)(1 − cos(π m/n)), g = 1/(1 + x) (backward Euler),
    // (1 − x/2)/(1 + x/2) (Crank–Nicolson). Tolerance on max |T − exact| /
    // Σ A_m over 10 steps: 10⁻¹² (direct), 10⁻⁹ (CG at tolerance 10⁻¹³).
    let (c, a, dt, steps) = (1.0, 0.05, 1.0, 10);
    for n in [2, 16] {
        let modes: Vec<(usize, f64)> = if n == 2 {
            vec![(1, 100.0)]
        } else {
            vec![(1, 100.0), (n / 2, 30.0), (n - 1, 50.0)]
        };
        let scale: f64 = modes.iter().map(|m| m.1).sum();
        let field = |amplitude: &dyn Fn(usize, f64) -> f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    300.0
                        + modes
                            .iter()
                            .map(|&(m, am)| amplitude(m, am) * mode(n, m, i))
                            .sum::<f64>()
                })
                .collect()
        };
        for kind in [IntegratorKind::BackwardEuler, IntegratorKind::CrankNicolson] {
            for linear in [LinearSolverKind::Direct, LinearSolverKind::Iterative] {
                let mut line = Vec::new();
                for e in 0..=6 {
                    let k = 10f64.powi(e);
                    let h = contact_conductance(k, a);
                    let g = |m: usize| {
                        let x = 2.0 * h / c
                            * (1.0 - (std::f64::consts::PI * m as f64 / n as f64).cos())
                            * dt;
                        match kind {
                            IntegratorKind::CrankNicolson => (1.0 - 0.5 * x) / (1.0 + 0.5 * x),
                            _ => 1.0 / (1.0 + x),
                        }
                    };
                    let mut setup = with_scheme(
                        ThermalSetup::new(vec![c; n], field(&|_, am| am)),
                        kind,
                        linear,
                    );
                    setup.solver.tolerance = 1e-13;
                    let mut solver = ThermalSolver::new(setup).unwrap();
                    let mut graph =
                        ConductanceGraph::with_pairs(n, (0..n - 1).map(|i| (i, i + 1))).unwrap();
                    graph.conductances_mut().fill(h);
                    let mut worst: f64 = 0.0;
                    for s in 1..=steps {
                        solver.step(dt, &graph, &vec![0.0; n]).unwrap();
                        let exact = field(&|m, am| am * g(m).powi(s));
                        worst = worst.max(
                            solver
                                .temperatures()
                                .iter()
                                .zip(&exact)
                                .map(|(t, x)| (t - x).abs())
                                .fold(0.0, f64::max)
                                / scale,
                        );
                    }
                    line.push(format!("k=1e{e}: {worst:.1e}"));
                    let tol = match linear {
                        LinearSolverKind::Direct => 1e-12,
                        _ => 1e-9,
                    };
                    assert!(
                        worst <= tol,
                        "n = {n} {kind:?} {linear:?} k = {k:e}: {worst:e}"
                    );
                }
                println!(
                    "n = {n} {kind:?} {linear:?}: max |T − exact| / ΣA: {}",
                    line.join(", ")
                );
            }
        }
    }
}
