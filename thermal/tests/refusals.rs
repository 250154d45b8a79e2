//! Bad input is refused with the key and the limit, never a panic; a refused
//! step leaves the state unchanged.

mod common;
use common::*;
use grit_thermal::{
    Capacity, ConductanceGraph, FillOrdering, ImposedFlux, ImposedTemperature, LinearSolverKind,
    SetupError, TemperatureDependence, ThermalError, ThermalMaterial, ThermalSetup, ThermalSolver,
};

fn base() -> ThermalSetup {
    ThermalSetup::new(vec![1.0, 2.0, 3.0], vec![300.0, 310.0, 320.0])
}

fn refused(setup: ThermalSetup) -> (String, String) {
    match ThermalSolver::new(setup) {
        Err(e @ SetupError::Invalid { .. }) => (e.key().to_string(), e.to_string()),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn setup_refusals_name_the_key_and_the_limit() {
    let mut cases: Vec<(ThermalSetup, &str, &str)> = Vec::new();
    let mut s = base();
    s.dimension = 4;
    cases.push((s, "dimension", "must be 2 or 3, got 4"));
    let mut s = base();
    s.capacity = Capacity::HeatCapacity(vec![1.0, -2.0, 3.0]);
    cases.push((
        s,
        "particle[1].heat_capacity",
        "must be finite and > 0, got -2",
    ));
    let mut s = base();
    s.capacity = Capacity::HeatCapacity(vec![1.0]);
    cases.push((s, "capacity.heat_capacity", "has 1 entries for 3 particles"));
    let mut s = base();
    s.capacity = Capacity::Mass(vec![1.0, 1.0, 1.0]);
    cases.push((s, "material[0].specific_heat", "is needed"));
    let mut s = base();
    s.temperature[2] = f64::NAN;
    cases.push((s, "particle[2].temperature", "must be finite"));
    let mut s = base();
    s.materials[0].conductivity = 0.0;
    cases.push((
        s,
        "material[0].conductivity",
        "must be finite and > 0, got 0",
    ));
    let mut s = base();
    s.material = vec![0, 1, 0];
    cases.push((
        s,
        "particle[1].material",
        "index 1 is above the last material 0",
    ));
    let mut s = base();
    s.imposed_temperature = vec![ImposedTemperature {
        particles: vec![0, 5],
        temperature: 1.0,
    }];
    cases.push((
        s,
        "imposed_temperature[0].particles[1]",
        "index 5 is above the last particle 2",
    ));
    let mut s = base();
    s.imposed_temperature = vec![
        ImposedTemperature {
            particles: vec![0],
            temperature: 1.0,
        },
        ImposedTemperature {
            particles: vec![0],
            temperature: 2.0,
        },
    ];
    cases.push((
        s,
        "imposed_temperature[1].particles[0]",
        "already held by imposed_temperature[0]",
    ));
    let mut s = base();
    s.imposed_flux = vec![ImposedFlux {
        particles: vec![],
        power: 1.0,
    }];
    cases.push((s, "imposed_flux[0].particles", "is empty"));
    let mut s = base();
    s.solver.tolerance = 2.0;
    cases.push((s, "solver.tolerance", "must lie in (0, 1), got 2"));
    let mut s = base();
    s.solver.max_iterations = 0;
    cases.push((s, "solver.max_iterations", "at least 1"));
    let mut s = base();
    s.solver.ordering = FillOrdering::NestedDissection;
    cases.push((s, "solver.ordering", "needs the particle positions"));
    let mut s = base();
    s.positions = Some(vec![[0.0; 3]; 2]);
    cases.push((s, "positions", "has 2 entries for 3 particles"));
    let mut s = base();
    s.materials[0].temperature_dependence = Some(TemperatureDependence {
        reference_temperature: 300.0,
        conductivity_slope: -0.1,
        heat_capacity_slope: 0.0,
    });
    cases.push((
        s,
        "material[0].temperature_dependence.conductivity_slope",
        "gives k ≤ 0",
    ));
    for (setup, key, text) in cases {
        let (k, message) = refused(setup);
        println!("refused: {message}");
        assert_eq!(k, key);
        assert!(message.contains(text), "{message:?} lacks {text:?}");
    }
}

#[test]
fn step_refusals_leave_the_state_unchanged() {
    let mut solver = ThermalSolver::new(base()).unwrap();
    let mut graph = ConductanceGraph::with_pairs(3, [(0, 1), (1, 2)]).unwrap();
    graph.conductances_mut().copy_from_slice(&[1.0, 1.0]);
    let before = solver.temperatures().to_vec();
    let check = |e: ThermalError, key: &str, text: &str| {
        println!("refused: {e}");
        assert_eq!(e.key(), key);
        assert!(e.to_string().contains(text), "{e} lacks {text:?}");
    };
    check(
        solver.step(-1.0, &graph, &[0.0; 3]).unwrap_err(),
        "step",
        "must be finite and > 0",
    );
    check(
        solver.step(1.0, &graph, &[0.0; 2]).unwrap_err(),
        "heat",
        "has 2 entries for 3 particles",
    );
    check(
        solver
            .step(1.0, &graph, &[0.0, f64::INFINITY, 0.0])
            .unwrap_err(),
        "heat[1]",
        "must be finite",
    );
    graph.conductances_mut()[1] = -1.0;
    check(
        solver.step(1.0, &graph, &[0.0; 3]).unwrap_err(),
        "graph.conductance[1]",
        "must be finite and ≥ 0, got -1",
    );
    let other = ConductanceGraph::new(4);
    check(
        solver.step(1.0, &other, &[0.0; 3]).unwrap_err(),
        "graph",
        "is over 4 particles, the solver has 3",
    );
    check(
        ConductanceGraph::with_pairs(3, [(0, 3)]).unwrap_err(),
        "graph.pair[0]",
        "above the last one, 2",
    );
    check(
        ConductanceGraph::with_pairs(3, [(1, 1)]).unwrap_err(),
        "graph.pair[0]",
        "joins a particle to itself",
    );
    check(
        solver.set_imposed_temperature(0, 1.0).unwrap_err(),
        "imposed_temperature[0]",
        "no such group",
    );
    check(
        solver.set_flux_power(2, 1.0).unwrap_err(),
        "imposed_flux[2]",
        "no such group",
    );
    assert_eq!(solver.temperatures(), &before[..]);
    assert_eq!(solver.progress().0, 0);
}

#[test]
fn conjugate_gradient_over_its_cap_is_refused() {
    let mut rng = Rng::new(1);
    let (pairs, pos) = lattice3d(8);
    let n = pos.len();
    let mut setup = random_setup(&mut rng, &pos, 3);
    setup.solver.kind = LinearSolverKind::Iterative;
    setup.solver.max_iterations = 3;
    let mut solver = ThermalSolver::new(setup).unwrap();
    let graph = random_graph(&mut rng, n, &pairs);
    let dt = 1e4 * solver.explicit_limit(&graph).unwrap().0;
    let before = solver.temperatures().to_vec();
    let e = solver.step(dt, &graph, &vec![0.0; n]).unwrap_err();
    println!("refused: {e}");
    assert!(matches!(
        e,
        ThermalError::NoConvergence { iterations: 3, .. }
    ));
    assert_eq!(e.key(), "solver.max_iterations");
    assert_eq!(solver.temperatures(), &before[..]);
}

#[test]
fn a_factor_above_the_memory_limit_is_refused() {
    let mut rng = Rng::new(1);
    let (pairs, pos) = lattice3d(8);
    let n = pos.len();
    let mut setup = random_setup(&mut rng, &pos, 3);
    setup.solver.kind = LinearSolverKind::Direct;
    setup.solver.max_factor_bytes = 1000;
    let mut solver = ThermalSolver::new(setup).unwrap();
    let graph = random_graph(&mut rng, n, &pairs);
    let e = solver.step(1.0, &graph, &vec![0.0; n]).unwrap_err();
    println!("refused: {e}");
    assert!(matches!(
        e,
        ThermalError::FactorTooLarge { limit: 1000, .. }
    ));
}

#[test]
fn a_material_that_turns_non_physical_during_the_run_is_refused() {
    let mut s = ThermalSetup::new(vec![1.0], vec![300.0]);
    s.materials = vec![ThermalMaterial {
        conductivity: 1.0,
        specific_heat: None,
        temperature_dependence: Some(TemperatureDependence {
            reference_temperature: 300.0,
            conductivity_slope: 0.0,
            heat_capacity_slope: -0.01,
        }),
    }];
    let mut solver = ThermalSolver::new(s).unwrap();
    let graph = ConductanceGraph::new(1);
    // Heat it to 400 K: c(400) = c₀(1 − 1) = 0 → the next step is refused.
    let r = solver.step(1.0, &graph, &[100.0]).unwrap();
    assert!((solver.temperatures()[0] - 400.0).abs() < 1e-12, "{r:?}");
    let e = solver.step(1.0, &graph, &[0.0]).unwrap_err();
    println!("refused: {e}");
    assert_eq!(
        e.key(),
        "material[0].temperature_dependence.heat_capacity_slope"
    );
}

#[test]
fn a_linear_solver_refuses_a_malformed_system() {
    use grit_thermal::{DirectSolver, FillOrdering, IterativeSolver, LinearSolver, SparseSystem};
    let pairs = [[0u32, 5u32]];
    let bad_pair = SparseSystem {
        pattern_id: 1,
        pairs: &pairs,
        diag: &[1.0, 1.0],
        off: &[-0.1],
        dimension: 3,
        positions: None,
        dominance: 1.0,
    };
    let good_pairs = [[0u32, 1u32]];
    let bad_diag = SparseSystem {
        pairs: &good_pairs,
        diag: &[1.0, 0.0],
        pattern_id: 2,
        ..bad_pair
    };
    let mut x = [0.0; 2];
    for solver in [
        &mut DirectSolver::new(FillOrdering::Amd, 1 << 20) as &mut dyn LinearSolver,
        &mut IterativeSolver::new(1e-10, 100),
    ] {
        let e = solver.solve(&bad_pair, &[1.0, 1.0], &mut x).unwrap_err();
        println!("refused: {e}");
        assert_eq!(e.key(), "system.pairs[0]");
        let e = solver.solve(&bad_diag, &[1.0, 1.0], &mut x).unwrap_err();
        assert_eq!(e.key(), "system.diag[1]");
        let e = solver.solve(&bad_diag, &[1.0], &mut x).unwrap_err();
        assert_eq!(e.key(), "system.rhs");
    }
}
