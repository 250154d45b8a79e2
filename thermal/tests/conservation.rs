//! Energy bookkeeping: an adiabatic system conserves Σ C_i T_i to round-off
//! with every integrator and both linear solvers; a heat source Q raises it
//! by Q; an imposed flux adds P Δt; imposed-temperature particles exchange
//! heat that the report accounts for.

mod common;
use common::*;
use grit_thermal::{ImposedFlux, ImposedTemperature, IntegratorKind, ThermalSolver};

/// Step size for a scheme: 0.9 × the explicit limit for explicit Euler,
/// 50 × for the implicit ones.
fn step_for(kind: IntegratorKind, limit: f64) -> f64 {
    match kind {
        IntegratorKind::ExplicitEuler => 0.9 * limit,
        _ => 50.0 * limit,
    }
}

#[test]
fn adiabatic_conserves_heat_content_and_sources_add_exactly() {
    for (dimension, (pairs, pos)) in [(3, lattice3d(8)), (2, lattice2d(20))] {
        for (kind, linear) in all_schemes() {
            let mut rng = Rng::new(7);
            let n = pos.len();
            let setup = with_scheme(random_setup(&mut rng, &pos, dimension), kind, linear);
            let c = match &setup.capacity {
                grit_thermal::Capacity::HeatCapacity(c) => c.clone(),
                _ => unreachable!(),
            };
            let mut solver = ThermalSolver::new(setup).unwrap();
            let mut graph = random_graph(&mut rng, n, &pairs);
            let e0 = heat_content(&c, solver.temperatures());
            // Ten steps without sources, with conductances changing each step.
            for _ in 0..10 {
                for h in graph.conductances_mut() {
                    *h = rng.range(0.5, 1.5);
                }
                let dt = step_for(kind, solver.explicit_limit(&graph).unwrap().0);
                solver.step(dt, &graph, &vec![0.0; n]).unwrap();
            }
            let e1 = heat_content(&c, solver.temperatures());
            let scale: f64 = c
                .iter()
                .zip(solver.temperatures())
                .map(|(c, t)| c * t.abs())
                .sum();
            let drift = (e1 - e0).abs() / scale;
            // Ten steps with random sources.
            let mut total_q = 0.0;
            let mut worst_step = 0.0f64;
            for _ in 0..10 {
                let heat: Vec<f64> = (0..n).map(|_| rng.range(-0.5, 2.0)).collect();
                total_q += heat.iter().sum::<f64>();
                let before = heat_content(&c, solver.temperatures());
                let dt = step_for(kind, solver.explicit_limit(&graph).unwrap().0);
                let r = solver.step(dt, &graph, &heat).unwrap();
                let after = heat_content(&c, solver.temperatures());
                let q: f64 = heat.iter().sum();
                worst_step = worst_step.max(((after - before) - q).abs() / scale);
                assert!(
                    r.residual.abs() <= 1e-14 * r.balance_scale,
                    "report residual {} (scale {})",
                    r.residual,
                    r.balance_scale
                );
            }
            let e2 = heat_content(&c, solver.temperatures());
            let source_error = ((e2 - e1) - total_q).abs() / scale;
            println!(
                "{dimension}D {kind:?}/{linear:?}: adiabatic drift of ΣCT over 10 steps {drift:.1e}; \
                 source Q = {total_q:.2} J: |Δ(ΣCT) − Q| / ΣC|T| = {source_error:.1e} (worst step {worst_step:.1e})"
            );
            assert!(drift < 1e-14, "{kind:?}/{linear:?}: drift {drift:e}");
            assert!(
                source_error < 1e-14,
                "{kind:?}/{linear:?}: source error {source_error:e}"
            );
        }
    }
}

#[test]
fn imposed_flux_adds_its_power_times_the_step() {
    for (kind, linear) in all_schemes() {
        let mut rng = Rng::new(3);
        let (pairs, pos) = lattice3d(6);
        let n = pos.len();
        let mut setup = with_scheme(random_setup(&mut rng, &pos, 3), kind, linear);
        setup.imposed_flux = vec![
            ImposedFlux {
                particles: (0..36).collect(),
                power: 12.5,
            },
            ImposedFlux {
                particles: vec![200, 201],
                power: -3.0,
            },
        ];
        let mut solver = ThermalSolver::new(setup).unwrap();
        let graph = random_graph(&mut rng, n, &pairs);
        let dt = step_for(kind, solver.explicit_limit(&graph).unwrap().0);
        let e0 = solver.heat_content();
        let mut expected = 0.0;
        for k in 0..5 {
            if k == 3 {
                solver.set_flux_power(0, 20.0).unwrap();
            }
            let p = if k >= 3 { 20.0 - 3.0 } else { 12.5 - 3.0 };
            expected += p * dt;
            let r = solver.step(dt, &graph, &vec![0.0; n]).unwrap();
            assert!((r.flux_heat - p * dt).abs() < 1e-12 * p * dt);
        }
        let gained = solver.heat_content() - e0;
        let scale: f64 = solver.heat_content();
        let rel = (gained - expected).abs() / scale;
        println!(
            "{kind:?}/{linear:?}: flux heat {gained:.9} J, expected Σ P Δt = {expected:.9} J; \
             |difference| / ΣCT = {rel:.1e} ({:.1e} of the flux heat)",
            (gained - expected).abs() / expected
        );
        assert!(rel < 1e-14, "{kind:?}/{linear:?}: {rel:e}");
    }
}

#[test]
fn imposed_temperatures_exchange_heat_and_the_report_balances() {
    for (kind, linear) in all_schemes() {
        let mut rng = Rng::new(9);
        let (pairs, pos) = lattice3d(7);
        let n = pos.len();
        let mut setup = with_scheme(random_setup(&mut rng, &pos, 3), kind, linear);
        // Bottom layer hot, top layer cold.
        setup.imposed_temperature = vec![
            ImposedTemperature {
                particles: (0..49).collect(),
                temperature: 500.0,
            },
            ImposedTemperature {
                particles: (n - 49..n).collect(),
                temperature: 200.0,
            },
        ];
        let mut solver = ThermalSolver::new(setup).unwrap();
        let graph = random_graph(&mut rng, n, &pairs);
        let dt = step_for(kind, solver.explicit_limit(&graph).unwrap().0);
        let free: Vec<usize> = (0..n).filter(|&i| !solver.is_imposed(i)).collect();
        let mut worst = 0.0f64;
        let mut boundary_total = 0.0;
        for k in 0..8 {
            if k == 4 {
                solver.set_imposed_temperature(1, 250.0).unwrap();
            }
            let c = solver.heat_capacities().to_vec();
            let before: f64 = free.iter().map(|&i| c[i] * solver.temperatures()[i]).sum();
            let mut heat = vec![0.0; n];
            heat[60] = 5.0; // free
            heat[3] = 7.0; // imposed: absorbed
            let r = solver.step(dt, &graph, &heat).unwrap();
            let after: f64 = free.iter().map(|&i| c[i] * solver.temperatures()[i]).sum();
            assert!((r.absorbed_by_imposed - 7.0).abs() < 1e-15);
            assert!((r.source_heat - 5.0).abs() < 1e-15);
            let direct = (after - before) - (r.source_heat + r.boundary_heat);
            worst = worst
                .max(r.residual.abs() / r.balance_scale)
                .max(direct.abs() / r.balance_scale);
            boundary_total += r.boundary_heat;
        }
        assert_eq!(solver.temperatures()[n - 1], 250.0);
        println!(
            "{kind:?}/{linear:?}: heat in from the imposed layers over 8 steps {boundary_total:.3} J; worst |residual| / scale {worst:.1e}"
        );
        assert!(boundary_total > 0.0);
        assert!(worst < 1e-14, "{kind:?}/{linear:?}: {worst:e}");
    }
}
