//! Temperature-dependent conductivity and heat capacity, evaluated at the
//! start-of-step temperatures; heat capacity from mass × specific heat.

mod common;
use grit_thermal::{
    Capacity, ConductanceGraph, IntegratorKind, TemperatureDependence, ThermalMaterial,
    ThermalSetup, ThermalSolver,
};

#[test]
fn properties_are_taken_at_the_start_of_step_temperatures() {
    let dependence = TemperatureDependence {
        reference_temperature: 300.0,
        conductivity_slope: 2e-3,
        heat_capacity_slope: 1e-3,
    };
    let mut s = ThermalSetup::new(vec![], vec![400.0, 300.0]);
    s.capacity = Capacity::Mass(vec![2.0, 4.0]);
    s.materials = vec![
        ThermalMaterial {
            conductivity: 10.0,
            specific_heat: Some(500.0),
            temperature_dependence: Some(dependence.clone()),
        },
        ThermalMaterial {
            conductivity: 30.0,
            specific_heat: Some(800.0),
            temperature_dependence: None,
        },
    ];
    s.material = vec![0, 1];
    s.integrator = IntegratorKind::ExplicitEuler;
    let mut solver = ThermalSolver::new(s).unwrap();
    // C at T⁽⁰⁾: 2·500·(1 + 1e-3·100) = 1100, 4·800 = 3200.
    assert_eq!(solver.heat_capacities(), &[1100.0, 3200.0]);
    let mut graph = ConductanceGraph::with_pairs(2, [(0, 1)]).unwrap();
    graph.conductances_mut()[0] = 5.0; // at the reference conductivities
    let dt = 1.0;
    let r = solver.step(dt, &graph, &[0.0, 0.0]).unwrap();
    // k̄ scales by f_i f_j (k_i + k_j)/(k_i f_i + k_j f_j), f_0 = 1.2, f_1 = 1.
    let phi = 1.2 * 1.0 * 40.0 / (10.0 * 1.2 + 30.0 * 1.0);
    let q = 5.0 * phi * (300.0 - 400.0) * dt;
    let t = solver.temperatures().to_vec();
    println!(
        "T after one step: {t:?}; expected {} and {}",
        400.0 + q / 1100.0,
        300.0 - q / 3200.0
    );
    assert!((t[0] - (400.0 + q / 1100.0)).abs() < 1e-12);
    assert!((t[1] - (300.0 - q / 3200.0)).abs() < 1e-12);
    // The balance uses C at T⁽ⁿ⁾: exact for the step.
    assert!(r.residual.abs() <= 1e-14 * r.balance_scale);
    // C of particle 0 is now at its new temperature (the next step's C).
    let expected_c0 = 1000.0 * (1.0 + 1e-3 * (t[0] - 300.0));
    assert!((solver.heat_capacities()[0] - expected_c0).abs() < 1e-9);
    assert_eq!(solver.heat_capacities()[1], 3200.0);
}
