//! The thermal solver as a co-simulation unit (docs/coupling.md, "Thermal
//! unit"): the value-reference layout, the pair list turned into conductances,
//! implicit steps and explicit sub-steps, the heat outputs, the refusals.

mod common;
use common::*;
use grit_coupling::{Call, Causality, State, Unit, UnitError};
use grit_thermal::conductance::{
    bond_conductance, contact_conductance, disc_contact_conductance, mixed_conductivity,
};
use grit_thermal::unit::{Block, Scalar, TIME_REFERENCE, explicit_sub_steps};
use grit_thermal::{
    ConductanceGraph, ImposedTemperature, IntegratorKind, LinearSolverKind, SetupError,
    TemperatureDependence, ThermalMaterial, ThermalSetup, ThermalSolver, ThermalUnit,
};
use std::f64::consts::PI;

#[test]
fn thermal_unit_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<ThermalUnit>();
}

#[test]
fn layout_matches_docs_coupling() {
    let (n, p) = (3, 2);
    let mut setup = ThermalSetup::new(vec![1.0; n], vec![300.0, 310.0, 320.0]);
    setup.imposed_temperature = vec![ImposedTemperature {
        particles: vec![2],
        temperature: 350.0,
    }];
    let monitored = vec![
        ("left".to_string(), vec![0]),
        ("all".to_string(), vec![0, 1, 2]),
    ];
    let mut u = ThermalUnit::new(setup, p, monitored, "mm", "mJ").unwrap();
    let vars: Vec<grit_coupling::Variable> = u.variables().iter().collect();
    // 4 + 3N + 4P + M + G + 7
    assert_eq!(vars.len(), 4 + 3 * n + 4 * p + 2 + 1 + 7);
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(v.value_reference(), k as u32, "{}", v.name());
        assert!(
            !v.description().is_empty(),
            "{} has no description",
            v.name()
        );
    }
    use Causality::{Input, Output};
    let expected: Vec<(&str, Causality, &str)> = vec![
        ("time", Output, "s"),
        ("T[1]", Output, "K"),
        ("T[2]", Output, "K"),
        ("T[3]", Output, "K"),
        ("heat[1]", Input, "mJ"),
        ("heat[2]", Input, "mJ"),
        ("heat[3]", Input, "mJ"),
        ("radius[1]", Input, "mm"),
        ("radius[2]", Input, "mm"),
        ("radius[3]", Input, "mm"),
        ("pair_count", Input, "1"),
        ("pair_i[1]", Input, "1"),
        ("pair_i[2]", Input, "1"),
        ("pair_j[1]", Input, "1"),
        ("pair_j[2]", Input, "1"),
        ("pair_radius[1]", Input, "mm"),
        ("pair_radius[2]", Input, "mm"),
        ("pair_length[1]", Input, "mm"),
        ("pair_length[2]", Input, "mm"),
        ("heat_content", Output, "mJ"),
        ("balance_residual", Output, "mJ"),
        ("set_heat_in[1]", Output, "mJ"),
        ("set_heat_in[2]", Output, "mJ"),
        ("reservoir_heat[1]", Output, "mJ"),
        ("maximum_principle.steps", Output, "1"),
        ("maximum_principle.oscillating_steps", Output, "1"),
        ("maximum_principle.first_oscillating_step", Output, "1"),
        ("maximum_principle.worst_violations", Output, "1"),
        ("maximum_principle.worst_excess", Output, "K"),
        ("maximum_principle.worst_reversals", Output, "1"),
        ("maximum_principle.worst_reversal", Output, "K"),
    ];
    let got: Vec<(String, Causality, &str)> = vars
        .iter()
        .map(|v| (v.name().into_owned(), v.causality(), v.unit()))
        .collect();
    let expected: Vec<(String, Causality, &str)> = expected
        .into_iter()
        .map(|(name, c, unit)| (name.to_string(), c, unit))
        .collect();
    assert_eq!(got, expected);
    assert!(vars[21].description().contains("'left'"));
    // The formulas of docs/coupling.md.
    let (n, p, m) = (n as u32, p as u32, 2);
    assert_eq!(u.scalar_reference(Scalar::Time), 0);
    assert_eq!(u.reference(Block::Temperature, 0), 1);
    assert_eq!(u.reference(Block::Heat, 0), 1 + n);
    assert_eq!(u.reference(Block::Radius, 2), 1 + 2 * n + 2);
    assert_eq!(u.scalar_reference(Scalar::PairCount), 1 + 3 * n);
    assert_eq!(u.reference(Block::PairI, 0), 2 + 3 * n);
    assert_eq!(u.reference(Block::PairJ, 1), 2 + 3 * n + p + 1);
    assert_eq!(u.reference(Block::PairRadius, 0), 2 + 3 * n + 2 * p);
    assert_eq!(u.reference(Block::PairLength, 1), 2 + 3 * n + 3 * p + 1);
    assert_eq!(u.scalar_reference(Scalar::HeatContent), 2 + 3 * n + 4 * p);
    assert_eq!(
        u.scalar_reference(Scalar::BalanceResidual),
        3 + 3 * n + 4 * p
    );
    assert_eq!(u.reference(Block::SetHeatIn, 1), 4 + 3 * n + 4 * p + 1);
    assert_eq!(u.reference(Block::ReservoirHeat, 0), 4 + 3 * n + 4 * p + m);
    assert_eq!(
        u.reference(Block::MaximumPrinciple, 0),
        4 + 3 * n + 4 * p + m + 1
    );
    // Defaults: T the initial temperatures (the imposed one at its value),
    // inputs 0, heat content Σ C T.
    u.enter_initialization_mode().unwrap();
    assert_eq!(temperatures(&u), [300.0, 310.0, 350.0]);
    let all: Vec<u32> = (0..vars_len(&u)).collect();
    let mut out = vec![f64::NAN; all.len()];
    u.get_real(&all, &mut out).unwrap();
    assert_eq!(out[0], 0.0);
    assert!(out[4..19].iter().all(|&v| v == 0.0), "{:?}", &out[4..19]);
    assert_eq!(out[19], 960.0);
    // no step yet: first_oscillating_step −1, everything else 0
    assert!(out[20..24].iter().all(|&v| v == 0.0));
    assert_eq!(out[24..], [0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0]);
}

/// The variable table is one block per field (and per monitored set,
/// reservoir and tally output), not one entry per scalar: its blocks and heap
/// size do not grow with the particles or the pair capacity.
#[test]
fn the_variable_table_does_not_grow_with_the_particles() {
    let table = |n: usize, p: usize| {
        let setup = ThermalSetup::new(vec![1.0; n], vec![300.0; n]);
        let monitored = vec![("left".to_string(), vec![0])];
        let u = ThermalUnit::new(setup, p, monitored, "m", "J").unwrap();
        let v = u.variables();
        (v.len(), v.blocks().len(), v.heap_bytes())
    };
    let (small, large) = (table(2, 3), table(20_000, 160_000));
    assert_eq!(small.0, 4 + 3 * 2 + 4 * 3 + 1 + 7);
    assert_eq!(large.0, 4 + 3 * 20_000 + 4 * 160_000 + 1 + 7);
    assert_eq!((small.1, large.1), (19, 19));
    assert_eq!(small.2, large.2);
    assert!(large.2 < 8 * 1024, "{} bytes", large.2);
}

fn vars_len(u: &ThermalUnit) -> u32 {
    u.variables().len() as u32
}

#[test]
fn the_pair_list_gives_the_conductance_laws() {
    // Materials k = 1 and 3 (k̄ = 1.5); contact a = 0.01, bond r_b = 0.2, L_b = 0.5.
    let pairs: [Pair; 2] = [(1, 2, 0.01, 0.0), (2, 3, 0.2, 0.5)];
    for dimension in [2, 3] {
        let mut setup = ThermalSetup::new(vec![1.0; 3], vec![300.0; 3]);
        setup.dimension = dimension;
        setup.materials = vec![ThermalMaterial::new(1.0), ThermalMaterial::new(3.0)];
        setup.material = vec![0, 1, 0];
        let mut u = initialised(ThermalUnit::new(setup, 4, vec![], "m", "J").unwrap());
        set_block(&mut u, Block::Radius, &[0.1, 0.2, 0.3]);
        set_pairs(&mut u, &pairs);
        step(&mut u, 1e-3);
        let h = u.graph().conductances();
        let k = mixed_conductivity(1.0, 3.0);
        let (contact, bond) = if dimension == 3 {
            (
                contact_conductance(k, 0.01),
                bond_conductance(k, PI * 0.2 * 0.2, 0.5),
            )
        } else {
            (
                disc_contact_conductance(1.0, 0.1, 3.0, 0.2, 0.01),
                bond_conductance(k, 2.0 * 0.2, 0.5),
            )
        };
        assert_eq!(u.graph().pairs(), [[0, 1], [1, 2]]);
        // 3D: 2 k̄ a = 0.03, k̄ π r² / L = 0.12 π; identical arithmetic, so equal.
        assert_eq!(h, [contact, bond], "{dimension}D");
        if dimension == 3 {
            assert!((contact - 0.03).abs() < 1e-15 && (bond - 0.12 * PI).abs() < 1e-15);
        }
    }
}

/// Two particles joined by a bond, through the unit (3D, k = 1).
fn two_body_unit(integrator: IntegratorKind, c: [f64; 2], r: f64, l: f64) -> ThermalUnit {
    let setup = with_scheme(
        ThermalSetup::new(c.to_vec(), vec![400.0, 300.0]),
        integrator,
        LinearSolverKind::Direct,
    );
    let mut u = initialised(ThermalUnit::new(setup, 1, vec![], "m", "J").unwrap());
    set_pairs(&mut u, &[(1, 2, r, l)]);
    u
}

#[test]
fn backward_euler_through_the_unit_is_the_discrete_two_body_solution() {
    let (c, r, l) = ([2.0, 3.0], 0.1, 0.05);
    let h_bond = PI * r * r / l;
    let lambda = h_bond * (1.0 / c[0] + 1.0 / c[1]);
    let total = c[0] + c[1];
    let mean = (c[0] * 400.0 + c[1] * 300.0) / total;
    // Over λt = 2: BE multiplies T₁ − T₂ by 1/(1 + λh) per communication step.
    let run = |x: f64| -> (f64, f64) {
        let h = x / lambda;
        let steps = (2.0 / x).round() as usize;
        let mut u = two_body_unit(IntegratorKind::BackwardEuler, c, r, l);
        let mut d = 100.0;
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            step(&mut u, h);
            d /= 1.0 + x;
            let t = temperatures(&u);
            let exact = [mean + c[1] / total * d, mean - c[0] / total * d];
            worst = worst
                .max((t[0] - exact[0]).abs())
                .max((t[1] - exact[1]).abs());
        }
        assert_eq!(u.last_sub_steps(), 1);
        let t = temperatures(&u);
        let analytic = 100.0 * (-2.0f64).exp();
        (worst, ((t[0] - t[1]) / analytic - 1.0).abs())
    };
    let mut previous = f64::NAN;
    for x in [0.2, 0.1, 0.05, 0.025] {
        let (discrete, analytic) = run(x);
        println!(
            "unit BE two-body, λh = {x}: max |T − T_BE| = {discrete:.2e} K, \
             relative error of T₁ − T₂ against e^(−λt) at λt = 2: {analytic:.3e}"
        );
        assert!(
            discrete < 1e-11,
            "λh = {x}: {discrete:e} K from the discrete solution"
        );
        // First order: ≈ λt·x/2 = x, within [x/2, 2x]; halving h halves it.
        assert!(
            analytic < 2.0 * x && analytic > 0.5 * x,
            "λh = {x}: {analytic:e}"
        );
        if previous.is_finite() {
            let ratio = previous / analytic;
            assert!((1.8..2.2).contains(&ratio), "error ratio {ratio}");
        }
        previous = analytic;
    }
}

/// A wall held at 400 K touching one particle (C = 2 J/K, k = 1, 300 K)
/// through a spot of radius a: node N + 1 of the pair list, H = 4 k a (3D)
/// or the disc's constriction (2D), its heat reported as the last reservoir's.
/// Backward Euler: T_w − T multiplied by 1/(1 + HΔt/C) per step.
#[test]
fn a_wall_held_at_a_temperature_is_a_reservoir_node_of_the_pair_list() {
    for dimension in [3, 2] {
        let (c, a, dt, tw) = (2.0, 0.01, 5.0, 400.0);
        let mut setup = with_scheme(
            ThermalSetup::new(vec![c], vec![300.0]),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Direct,
        );
        setup.dimension = dimension;
        setup.walls = vec![grit_thermal::ThermalWall {
            name: "heater".into(),
            temperature: tw,
        }];
        let mut u = initialised(ThermalUnit::new(setup, 2, vec![], "m", "J").unwrap());
        assert_eq!(u.particle_count(), 1);
        assert_eq!(u.wall_names(), ["heater"]);
        let reservoir = u.reference(Block::ReservoirHeat, 0);
        let var = u.variables().get(reservoir).unwrap();
        assert_eq!(var.name(), "reservoir_heat[1]");
        assert!(
            var.description().contains("wall 'heater'"),
            "{}",
            var.description()
        );
        let radius = 0.05;
        u.set_real(&[u.reference(Block::Radius, 0)], &[radius])
            .unwrap();
        set_pairs(&mut u, &[(1, 2, a, 0.0)]);
        let h = if dimension == 3 {
            4.0 * a
        } else {
            1.0 / grit_thermal::conductance::disc_constriction_resistance(1.0, radius, a)
        };
        let mut d: f64 = tw - 300.0;
        for _ in 0..20 {
            let before = temperatures(&u)[0];
            step(&mut u, dt);
            d /= 1.0 + h * dt / c;
            let t = temperatures(&u)[0];
            assert!(
                (t - (tw - d)).abs() < 1e-11,
                "{dimension}D: {t} vs {}",
                tw - d
            );
            // the heat the wall gave is the particle's gain
            let q = u.reservoir_heat()[0];
            assert!(
                (q + c * (t - before)).abs() < 1e-11,
                "{q} vs {}",
                c * (t - before)
            );
            assert!((u.heat_content() - c * t).abs() < 1e-10);
        }
        // a colder wall from now on (group 0: the setup has no imposed one)
        u.set_imposed_temperature(0, 250.0).unwrap();
        step(&mut u, dt);
        assert!(temperatures(&u)[0] < tw - d);
        // a pair naming a node past the wall is refused
        set_pairs(&mut u, &[(1, 3, a, 0.0)]);
        let e = u.do_step(u.time(), dt).unwrap_err().to_string();
        assert!(
            e.contains("pair_j[1] = 3 is not a particle id in 1..=1 or a wall in 2..=2"),
            "{e}"
        );
        set_pairs(&mut u, &[(1, 2, a, 0.1)]);
        let e = u.do_step(u.time(), dt).unwrap_err().to_string();
        assert!(e.contains("a wall's pair is a contact"), "{e}");
    }
}

#[test]
fn explicit_euler_sub_steps_match_direct_solver_steps_bit_for_bit() {
    // 2D bond: H = k̄ 2 r_b / L_b = 0.5; limit = min C_i/ΣH = 2 s exactly.
    let (c, r, l) = ([1.0, 2.0], 0.25, 1.0);
    let mut setup = ThermalSetup::new(c.to_vec(), vec![400.0, 300.0]);
    setup.dimension = 2;
    setup.integrator = IntegratorKind::ExplicitEuler;
    let mut u = initialised(ThermalUnit::new(setup.clone(), 1, vec![], "m", "J").unwrap());
    set_pairs(&mut u, &[(1, 2, r, l)]);
    let heat = [0.3, -0.1];
    set_block(&mut u, Block::Heat, &heat);

    let mut direct = ThermalSolver::new(setup).unwrap();
    let mut graph = ConductanceGraph::with_pairs(2, [(0, 1)]).unwrap();
    graph.conductances_mut()[0] = bond_conductance(mixed_conductivity(1.0, 1.0), 2.0 * r, l);
    let (limit, _) = direct.explicit_limit(&graph).unwrap();
    assert_eq!(limit, 2.0);
    let h = 10.0 * limit;
    let sub_heat = heat.map(|q| q / 10.0);
    for comm in 0..3 {
        step(&mut u, h);
        assert_eq!(u.last_sub_steps(), 10);
        for _ in 0..10 {
            direct.step(h / 10.0, &graph, &sub_heat).unwrap();
        }
        assert_eq!(u.solver().progress().0, 10 * (comm + 1));
        assert_eq!(
            temperatures(&u),
            direct.temperatures(),
            "communication step {comm}"
        );
        assert_eq!(u.heat_content(), direct.heat_content());
    }
    // Just above 10 × the limit: 11 sub-steps.
    step(&mut u, h * (1.0 + 1e-12));
    assert_eq!(u.last_sub_steps(), 11);
}

#[test]
fn the_sub_step_count_never_exceeds_the_limit() {
    assert_eq!(explicit_sub_steps(20.0, 2.0), 10);
    assert_eq!(explicit_sub_steps(1.0, 2.0), 1);
    assert_eq!(explicit_sub_steps(2.0, 2.0), 1);
    assert_eq!(explicit_sub_steps(1.0, f64::INFINITY), 1);
    assert_eq!(explicit_sub_steps(1.0, 1e-300), u64::MAX);
    let mut rng = Rng::new(7);
    let mut bumped = 0;
    for _ in 0..100_000 {
        let limit = rng.range(1e-6, 1e-3);
        let h = limit * rng.range(1.0, 50.0).floor();
        let k = explicit_sub_steps(h, limit);
        assert!(
            h / k as f64 <= limit,
            "h = {h:e}, limit = {limit:e}, k = {k}"
        );
        assert!(k == 1 || h / (k - 1) as f64 > limit);
        bumped += (k as f64 != (h / limit).ceil()) as usize;
    }
    println!("sub-step count corrected for round-off in {bumped} of 100000 cases");
}

/// Six particles in 3D: contacts and bonds, two materials.
fn adiabatic_unit(kind: IntegratorKind, linear: LinearSolverKind) -> ThermalUnit {
    let mut rng = Rng::new(3);
    let c: Vec<f64> = (0..6).map(|_| rng.range(0.5, 2.0)).collect();
    let t: Vec<f64> = (0..6).map(|_| rng.range(280.0, 420.0)).collect();
    let mut setup = with_scheme(ThermalSetup::new(c, t), kind, linear);
    setup.materials = vec![ThermalMaterial::new(1.0), ThermalMaterial::new(4.0)];
    setup.material = vec![0, 1, 0, 1, 1, 0];
    initialised(ThermalUnit::new(setup, 8, vec![("odd".into(), vec![0, 2, 4])], "m", "J").unwrap())
}

#[test]
fn adiabatic_heat_in_equals_the_change_of_heat_content() {
    let first: [Pair; 5] = [
        (1, 2, 0.05, 0.0),
        (1, 3, 0.1, 0.3),
        (2, 4, 0.0, 0.0),
        (3, 5, 0.08, 0.0),
        (4, 6, 0.06, 0.2),
    ];
    let second: [Pair; 6] = [
        (1, 2, 0.05, 0.0),
        (1, 3, 0.1, 0.3),
        (2, 5, 0.07, 0.0),
        (3, 5, 0.08, 0.0),
        (4, 6, 0.06, 0.2),
        (5, 6, 0.04, 0.0),
    ];
    for (kind, linear) in all_schemes() {
        let mut u = adiabatic_unit(kind, linear);
        let mut rng = Rng::new(11);
        let e0 = u.heat_content();
        let mut heat_in = 0.0;
        let mut worst_residual: f64 = 0.0;
        for s in 0..40 {
            set_pairs(&mut u, if s < 20 { &first } else { &second });
            let q: Vec<f64> = (0..6).map(|_| rng.range(-0.5, 1.0)).collect();
            heat_in += q.iter().sum::<f64>();
            set_block(&mut u, Block::Heat, &q);
            step(&mut u, 5.0);
            worst_residual =
                worst_residual.max(get(&u, u.scalar_reference(Scalar::BalanceResidual)).abs());
        }
        let e1 = get(&u, u.scalar_reference(Scalar::HeatContent));
        let rel = ((e1 - e0) - heat_in).abs() / e1;
        println!(
            "unit adiabatic {kind:?}/{linear:?}: |ΔΣCT − Σ heat| / ΣCT = {rel:.1e}, \
             max |balance_residual| / ΣCT = {:.1e}, heat in {heat_in:.3} J, \
             last step {} sub-steps",
            worst_residual / e1,
            u.last_sub_steps()
        );
        assert!(rel <= 1e-12, "{kind:?}/{linear:?}: {rel:e}");
        assert!(
            worst_residual <= 1e-12 * e1,
            "{kind:?}/{linear:?}: {worst_residual:e}"
        );
        assert_eq!(u.pattern_changes(), 2);
        if kind == IntegratorKind::ExplicitEuler {
            assert!(
                u.last_sub_steps() > 1,
                "h = 0.5 s is above the explicit limit"
            );
        }
    }
}

#[test]
fn chain_between_reservoirs_at_steady_state() {
    // 6 particles in a row, 1 held at 400 K and 6 at 300 K, five bonds.
    let (hot, cold) = (400.0, 300.0);
    let links: [(f64, f64); 5] = [
        (0.1, 0.5),
        (0.05, 0.2),
        (0.08, 0.4),
        (0.12, 0.3),
        (0.06, 0.25),
    ];
    let h_link: Vec<f64> = links.iter().map(|&(r, l)| PI * r * r / l).collect();
    let h_chain = 1.0 / h_link.iter().map(|h| 1.0 / h).sum::<f64>();
    let mut setup = with_scheme(
        ThermalSetup::new(vec![1.0; 6], vec![350.0; 6]),
        IntegratorKind::BackwardEuler,
        LinearSolverKind::Direct,
    );
    setup.imposed_temperature = vec![
        ImposedTemperature {
            particles: vec![0],
            temperature: hot,
        },
        ImposedTemperature {
            particles: vec![5],
            temperature: cold,
        },
    ];
    let monitored = vec![
        ("middle".to_string(), vec![1, 2, 3, 4]),
        ("hot end".to_string(), vec![0, 1]),
    ];
    let mut u = initialised(ThermalUnit::new(setup, 5, monitored, "m", "J").unwrap());
    let pairs: Vec<Pair> = links
        .iter()
        .enumerate()
        .map(|(k, &(r, l))| (k + 1, k + 2, r, l))
        .collect();
    set_pairs(&mut u, &pairs);
    let h = 1e4; // ≫ C/H: steady in a few backward Euler steps
    let q_hot = 2.5; // heat released into the hot reservoir particle
    let mut heat = vec![0.0; 6];
    heat[0] = q_hot;
    set_block(&mut u, Block::Heat, &heat);
    for _ in 0..10 {
        step(&mut u, h);
    }
    let expected = h_chain * (hot - cold) * h;
    let r_hot = get(&u, u.reference(Block::ReservoirHeat, 0));
    let r_cold = get(&u, u.reference(Block::ReservoirHeat, 1));
    let middle = get(&u, u.reference(Block::SetHeatIn, 0));
    let hot_end = get(&u, u.reference(Block::SetHeatIn, 1));
    let rel = |a: f64, b: f64| (a - b).abs() / expected;
    println!(
        "unit chain: H_chain ΔT h = {expected:.6e} J; reservoir hot {r_hot:.6e} (− q {q_hot}), \
         cold {r_cold:.6e}, middle set {middle:.1e}, hot-end set {hot_end:.6e}"
    );
    // The hot reservoir gives H_chain ΔT h and absorbs the heat released into it.
    assert!(rel(r_hot - q_hot, -expected) < 1e-9, "hot {r_hot:e}");
    assert!(rel(r_cold, expected) < 1e-9, "cold {r_cold:e}");
    assert!(rel(r_hot - q_hot, -r_cold) < 1e-9);
    assert!(middle.abs() / expected < 1e-9, "middle set {middle:e}");
    // Particles 1–2 ("hot end") lose to particle 3 what crosses the chain.
    assert!(rel(hot_end, -expected) < 1e-9, "hot end {hot_end:e}");
    // The solver's record of the step gives the same boundary heat.
    let last = u.solver().last_step().unwrap();
    assert_eq!(last.pattern_id, u.graph().pattern_id());
    let direct = last.flow_into(u.graph().pairs(), |i| (1..=4).contains(&i));
    assert!(
        (direct - middle).abs() <= 1e-12 * expected,
        "{direct:e} vs {middle:e}"
    );
    // The imposed temperatures stay.
    let t = temperatures(&u);
    assert_eq!((t[0], t[5]), (hot, cold));
}

#[test]
fn an_unchanged_pair_list_keeps_the_pattern() {
    let setup = with_scheme(
        ThermalSetup::new(vec![1.0; 4], vec![300.0, 320.0, 340.0, 360.0]),
        IntegratorKind::BackwardEuler,
        LinearSolverKind::Direct,
    );
    let mut u = initialised(ThermalUnit::new(setup, 4, vec![], "m", "J").unwrap());
    assert_eq!(u.pattern_changes(), 0);
    let mut pairs: Vec<Pair> = vec![(1, 2, 0.01, 0.0), (2, 3, 0.0, 0.0), (3, 4, 0.05, 0.1)];
    set_pairs(&mut u, &pairs);
    step(&mut u, 0.1);
    let id = u.graph().pattern_id();
    for s in 0..5 {
        // New radii (contacts opening and closing), same pairs.
        pairs[1].2 = 0.002 * s as f64;
        pairs[0].2 = 0.01 / (1 + s) as f64;
        set_pairs(&mut u, &pairs);
        step(&mut u, 0.1);
        assert_eq!(u.graph().pattern_id(), id);
    }
    assert_eq!(u.pattern_changes(), 1);
    assert_eq!(u.solver().counters().symbolic_factorisations, 1);
    // One numeric factorisation per step with new values (step 1 of the loop
    // repeats the first step's radii: the factor is reused).
    assert_eq!(u.solver().counters().numeric_factorisations, 5);
    pairs.push((1, 4, 0.01, 0.0));
    set_pairs(&mut u, &pairs);
    step(&mut u, 0.1);
    assert_ne!(u.graph().pattern_id(), id);
    assert_eq!(u.pattern_changes(), 2);
    assert_eq!(u.solver().counters().symbolic_factorisations, 2);
}

/// Everything a refused call must leave as it was.
fn snapshot(u: &ThermalUnit) -> (Vec<f64>, f64, f64, usize, usize, State) {
    (
        u.solver().temperatures().to_vec(),
        u.time(),
        u.heat_content(),
        u.pattern_changes(),
        u.solver().progress().0,
        u.life_cycle().state(),
    )
}

#[test]
fn refusals_name_the_problem_and_leave_the_state_unchanged() {
    let make = || {
        let setup = ThermalSetup::new(vec![1.0; 3], vec![300.0, 310.0, 320.0]);
        ThermalUnit::new(setup, 2, vec![("a".into(), vec![0])], "m", "J").unwrap()
    };
    // Out of order.
    let mut u = make();
    let e = u.do_step(0.0, 1.0).unwrap_err();
    assert_eq!(
        e,
        UnitError::OutOfOrder {
            call: Call::DoStep,
            state: State::Instantiated
        }
    );
    assert_eq!(
        e.to_string(),
        "fmi2DoStep is not allowed in state Instantiated"
    );
    assert_eq!(
        u.get_real(&[0], &mut [0.0]).unwrap_err().to_string(),
        "fmi2GetReal is not allowed in state Instantiated"
    );
    u.enter_initialization_mode().unwrap();
    assert_eq!(
        u.do_step(0.0, 1.0).unwrap_err().to_string(),
        "fmi2DoStep is not allowed in state InitializationMode"
    );
    u.exit_initialization_mode().unwrap();
    assert_eq!(
        u.exit_initialization_mode().unwrap_err().to_string(),
        "fmi2ExitInitializationMode is not allowed in state StepMode"
    );

    // Unknown references and outputs, nothing written.
    let len = u.variables().len() as u32;
    assert_eq!(len, 4 + 9 + 8 + 1 + 7);
    let heat1 = u.reference(Block::Heat, 0);
    assert_eq!(
        u.get_real(&[len], &mut [0.0]).unwrap_err().to_string(),
        "unknown value reference 29"
    );
    assert_eq!(
        u.set_real(&[heat1, len], &[5.0, 1.0]),
        Err(UnitError::UnknownReference(len))
    );
    assert_eq!(get(&u, heat1), 0.0);
    assert_eq!(
        u.set_real(&[heat1, 1], &[5.0, 1.0])
            .unwrap_err()
            .to_string(),
        "T[1] (value reference 1) is output and cannot be set"
    );
    assert_eq!(get(&u, heat1), 0.0);
    assert!(matches!(
        u.set_real(&[TIME_REFERENCE], &[1.0]),
        Err(UnitError::NotSettable { .. })
    ));
    assert_eq!(
        u.set_real(&[u.reference(Block::MaximumPrinciple, 1)], &[0.0])
            .unwrap_err()
            .to_string(),
        "maximum_principle.oscillating_steps (value reference 23) is output and cannot be set"
    );
    assert!(matches!(
        u.set_real(&[heat1], &[1.0, 2.0]),
        Err(UnitError::LengthMismatch { .. })
    ));

    // Bad pair lists and steps.
    let good: [Pair; 2] = [(1, 2, 0.01, 0.0), (2, 3, 0.01, 0.0)];
    set_pairs(&mut u, &good);
    step(&mut u, 0.1);
    let before = snapshot(&u);
    let count = u.scalar_reference(Scalar::PairCount);
    let cases: Vec<(Vec<Pair>, Option<f64>, &str)> = vec![
        (
            good.to_vec(),
            Some(3.0),
            "step failed: pair_count = 3 is above the pair capacity P = 2; raise coupling.pair_capacity",
        ),
        (
            good.to_vec(),
            Some(1.5),
            "step failed: pair_count = 1.5 is not a whole number ≥ 0",
        ),
        (
            vec![(0, 2, 0.01, 0.0)],
            None,
            "step failed: pair 1: pair_i[1] = 0 is not a particle id in 1..=3",
        ),
        (
            vec![(1, 2, 0.01, 0.0), (2, 4, 0.01, 0.0)],
            None,
            "step failed: pair 2: pair_j[2] = 4 is not a particle id in 1..=3",
        ),
        (
            vec![(1, 2, 0.01, 0.0), (2, 2, 0.01, 0.0)],
            None,
            "step failed: pair 2: joins particle 2 to itself",
        ),
        (
            vec![(1, 2, -0.1, 0.0)],
            None,
            "step failed: pair 1: pair_radius[1] = -0.1 must be finite and ≥ 0",
        ),
        (
            vec![(1, 2, 0.1, f64::NAN)],
            None,
            "step failed: pair 1: pair_length[1] = NaN must be finite and ≥ 0",
        ),
    ];
    for (pairs, count_override, message) in cases {
        set_pairs(&mut u, &pairs);
        if let Some(c) = count_override {
            u.set_real(&[count], &[c]).unwrap();
        }
        let t = u.time();
        let e = u.do_step(t, 0.1).unwrap_err();
        assert!(matches!(e, UnitError::StepFailed(_)));
        assert_eq!(e.to_string(), message);
        assert_eq!(snapshot(&u), before, "{message}");
    }
    set_pairs(&mut u, &good);
    set_block(&mut u, Block::Heat, &[0.0, f64::INFINITY, 0.0]);
    assert_eq!(
        u.do_step(u.time(), 0.1).unwrap_err().to_string(),
        "step failed: heat[2] = inf must be finite"
    );
    set_block(&mut u, Block::Heat, &[0.0; 3]);
    let e = u.do_step(u.time() + 1.0, 0.1).unwrap_err().to_string();
    assert!(e.contains("but the unit is at t = 1e-1"), "{e}");
    let e = u.do_step(u.time(), -0.1).unwrap_err().to_string();
    assert!(e.contains("must be finite and > 0"), "{e}");
    assert_eq!(snapshot(&u), before);
    // The repaired list steps again.
    step(&mut u, 0.1);
    assert_eq!(u.solver().progress().0, 2);

    // After terminate: no step, no input; outputs stay readable.
    u.terminate().unwrap();
    assert_eq!(
        u.do_step(u.time(), 0.1).unwrap_err().to_string(),
        "fmi2DoStep is not allowed in state Terminated"
    );
    assert_eq!(
        u.set_real(&[heat1], &[1.0]).unwrap_err().to_string(),
        "fmi2SetReal is not allowed in state Terminated"
    );
    assert!(get(&u, u.reference(Block::Temperature, 0)).is_finite());

    // 2D: the disc contact law needs the particle radii.
    let mut setup = ThermalSetup::new(vec![1.0; 2], vec![300.0; 2]);
    setup.dimension = 2;
    let mut u = initialised(ThermalUnit::new(setup, 1, vec![], "m", "J").unwrap());
    set_pairs(&mut u, &[(1, 2, 0.01, 0.0)]);
    assert_eq!(
        u.do_step(0.0, 0.1).unwrap_err().to_string(),
        "step failed: pair 1: the 2D contact law needs radius[1] > 0"
    );
    set_block(&mut u, Block::Radius, &[0.1, -1.0]);
    assert_eq!(
        u.do_step(0.0, 0.1).unwrap_err().to_string(),
        "step failed: radius[2] = -1 must be finite and ≥ 0"
    );
    set_block(&mut u, Block::Radius, &[0.1, 0.1]);
    step(&mut u, 0.1);
    assert_eq!(u.solver().progress().0, 1);
}

#[test]
fn monitored_sets_are_validated() {
    let make = |monitored: Vec<(String, Vec<usize>)>| -> SetupError {
        let setup = ThermalSetup::new(vec![1.0; 3], vec![300.0; 3]);
        match ThermalUnit::new(setup, 1, monitored, "m", "J") {
            Err(e) => e,
            Ok(_) => panic!("accepted"),
        }
    };
    assert_eq!(
        make(vec![("top".into(), vec![0, 3])]).to_string(),
        "monitored[0].particles[1]: set 'top': index 3 is above the last particle 2"
    );
    assert_eq!(
        make(vec![("top".into(), vec![1, 2, 1])]).to_string(),
        "monitored[0].particles[2]: set 'top': particle 1 is listed twice"
    );
    assert_eq!(
        make(vec![("a".into(), vec![0]), ("a".into(), vec![1])]).to_string(),
        "monitored[1].name: 'a' is also the name of monitored[0]"
    );
    assert_eq!(
        make(vec![(String::new(), vec![0])]).to_string(),
        "monitored[0].name: is empty"
    );
    // A bad setup is refused with its own key.
    let setup = ThermalSetup::new(vec![1.0, -1.0], vec![300.0; 2]);
    let e = ThermalUnit::new(setup, 1, vec![], "m", "J").err().unwrap();
    assert_eq!(e.key(), "particle[1].heat_capacity");
    let setup = ThermalSetup::new(vec![1.0], vec![300.0]);
    let e = ThermalUnit::new(setup, usize::MAX / 2, vec![], "m", "J")
        .err()
        .unwrap();
    assert_eq!(e.key(), "coupling.pair_capacity");
}

#[test]
fn a_refused_explicit_sub_step_rolls_the_step_back() {
    // k(T) grows with T: the heat released into particle 1 raises H during the
    // sub-steps, so the limit they were counted with no longer holds.
    let mut setup = ThermalSetup::new(vec![1.0, 1.0], vec![300.0, 300.0]);
    setup.integrator = IntegratorKind::ExplicitEuler;
    setup.materials[0].temperature_dependence = Some(TemperatureDependence {
        reference_temperature: 300.0,
        conductivity_slope: 0.01,
        heat_capacity_slope: 0.0,
    });
    let mut u = initialised(ThermalUnit::new(setup, 1, vec![], "m", "J").unwrap());
    set_pairs(&mut u, &[(1, 2, 0.1, 0.0)]); // H = 2 k a = 0.2 W/K, limit 5 s
    set_block(&mut u, Block::Heat, &[10.0, 0.0]);
    step(&mut u, 5.0);
    assert_eq!(u.last_sub_steps(), 1);
    set_block(&mut u, Block::Heat, &[1000.0, 0.0]);
    let before = snapshot(&u);
    let e = u.do_step(5.0, 50.0).unwrap_err().to_string();
    println!("refused sub-step: {e}");
    // The first sub-step is below the limit it was counted with, so a later
    // one is refused.
    assert!(
        e.starts_with("step failed: thermal solver: step: Δt = ")
            && e.contains("s is above the explicit Euler limit"),
        "{e}"
    );
    // The sub-steps taken before the refusal are undone.
    assert_eq!(snapshot(&u), before);
    assert!(u.solver().last_step().is_none());
    // Shorter communication steps go through.
    set_block(&mut u, Block::Heat, &[10.0, 0.0]);
    step(&mut u, 2.0);
    assert_eq!(u.solver().progress().0, 2);
}

/// Setting a contiguous block of inputs (the master's connections: heat,
/// radius, the pair list) gives the unit the state setting each value in
/// turn gives: the same step, bit for bit.
#[test]
fn a_contiguous_set_is_the_same_as_one_value_at_a_time() {
    let make = || {
        let setup = with_scheme(
            ThermalSetup::new(vec![1.0, 2.0, 3.0], vec![300.0, 350.0, 400.0]),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Direct,
        );
        initialised(ThermalUnit::new(setup, 3, vec![], "m", "J").unwrap())
    };
    let (mut a, mut b) = (make(), make());
    let first = a.reference(Block::Heat, 0);
    let last = a.reference(Block::PairLength, 2);
    let refs: Vec<u32> = (first..=last).collect();
    // heat, radius, pair_count, then the pair blocks i, j, radius, length
    let mut values = vec![0.5, 0.0, -0.25, 0.1, 0.1, 0.1, 2.0];
    values.extend([1.0, 2.0, 0.0, 2.0, 3.0, 0.0, 0.01, 0.02, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(values.len(), refs.len());
    a.set_real(&refs, &values).unwrap();
    for (&r, &v) in refs.iter().zip(&values) {
        b.set_real(&[r], &[v]).unwrap();
    }
    step(&mut a, 1.0);
    step(&mut b, 1.0);
    let bits = |u: &ThermalUnit| {
        temperatures(u)
            .iter()
            .map(|t| t.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(temperatures(&a)[0] != 300.0);
}

#[test]
fn a_pair_list_taken_as_such_is_the_same_as_its_values() {
    use grit_coupling::PairView;
    use grit_coupling::unit::ReferenceBlock;
    let make = || {
        let setup = with_scheme(
            ThermalSetup::new(vec![1.0, 2.0, 3.0], vec![300.0, 350.0, 400.0]),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Direct,
        );
        initialised(ThermalUnit::new(setup, 4, vec![], "m", "J").unwrap())
    };
    let (mut taken, mut set) = (make(), make());
    let first = taken.scalar_reference(Scalar::PairCount);
    let refs: Vec<u32> = (first..=taken.reference(Block::PairLength, 3)).collect();
    let block = ReferenceBlock::new(&refs).unwrap();
    let all: Vec<u32> = (0..vars_len(&taken)).collect();
    let same = |a: &ThermalUnit, b: &ThermalUnit| {
        let (mut x, mut y) = (vec![0.0; all.len()], vec![0.0; all.len()]);
        a.get_real(&all, &mut x).unwrap();
        b.get_real(&all, &mut y).unwrap();
        let bits = |v: &[f64]| v.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x), bits(&y));
    };
    let list = |i, j, radius, length| PairView {
        capacity: 4,
        i,
        j,
        radius,
        length,
    };
    let lists = [
        list(&[0, 1], &[1, 2], &[0.01, 0.0], &[0.0, 0.0]),
        list(&[0, 0, 1], &[1, 2, 2], &[0.01, 0.2, 0.02], &[0.0, 1.5, 0.0]),
        // the same ids, other radii
        list(&[0, 0, 1], &[1, 2, 2], &[0.0, 0.2, 0.03], &[0.0, 1.5, 0.0]),
        // shorter: the slots past it read 0 again
        list(&[1], &[2], &[0.05], &[0.0]),
        list(
            &[0, 1, 0, 1],
            &[1, 2, 2, 0],
            &[0.01, 0.0, 0.0, 0.0],
            &[0.0; 4],
        ),
    ];
    for (k, view) in lists.into_iter().enumerate() {
        assert!(taken.set_pair_block(block, view).unwrap());
        set.set_real_block(block, &view.values()).unwrap();
        same(&taken, &set);
        if k == 2 {
            // a value set in between: the next list taken clears every slot
            for u in [&mut taken, &mut set] {
                u.set_real(&[u.reference(Block::PairRadius, 3)], &[0.5])
                    .unwrap();
            }
            same(&taken, &set);
            continue;
        }
        let (a, b) = (
            taken.do_step(taken.time(), 1.0),
            set.do_step(set.time(), 1.0),
        );
        // the last list joins particle 2 to 1 after 1 to 2: both accept it
        // or both refuse it with one message
        assert_eq!(a, b);
        same(&taken, &set);
    }
    // a pair joining a particle to itself is refused with the values' message
    let view = PairView {
        capacity: 4,
        i: &[0, 2],
        j: &[1, 2],
        radius: &[0.0; 2],
        length: &[0.0; 2],
    };
    assert!(taken.set_pair_block(block, view).unwrap());
    set.set_real_block(block, &view.values()).unwrap();
    let e = taken.do_step(taken.time(), 1.0).unwrap_err();
    assert_eq!(e, set.do_step(set.time(), 1.0).unwrap_err());
    assert_eq!(
        e.to_string(),
        "step failed: pair 2: joins particle 3 to itself"
    );
    // a list of another capacity is refused as its values would be; a block
    // other than the pair list goes by values
    let other = PairView {
        capacity: 3,
        ..view
    };
    assert!(matches!(
        taken.set_pair_block(block, other),
        Err(UnitError::LengthMismatch { .. })
    ));
    let heat = taken.reference(Block::Heat, 0);
    let heat: Vec<u32> = (heat..heat + 5).collect();
    let one = PairView {
        capacity: 1,
        i: &[0],
        j: &[1],
        radius: &[0.0],
        length: &[0.0],
    };
    let heat = ReferenceBlock::new(&heat).unwrap();
    assert_eq!(taken.set_pair_block(heat, one), Ok(false));
}

#[test]
fn a_list_taken_again_with_the_same_ids_is_checked_as_its_values() {
    use grit_coupling::PairView;
    use grit_coupling::unit::ReferenceBlock;
    // 2D: the disc constriction reads the particles' radii; a wall node
    let make = || {
        let mut setup = with_scheme(
            ThermalSetup::new(vec![1.0, 2.0], vec![300.0, 350.0]),
            IntegratorKind::BackwardEuler,
            LinearSolverKind::Direct,
        );
        setup.dimension = 2;
        setup.walls = vec![grit_thermal::ThermalWall {
            name: "heater".into(),
            temperature: 400.0,
        }];
        let mut u = initialised(ThermalUnit::new(setup, 2, vec![], "m", "J").unwrap());
        let r = [u.reference(Block::Radius, 0), u.reference(Block::Radius, 1)];
        u.set_real(&r, &[0.05, 0.05]).unwrap();
        u
    };
    let (mut taken, mut set) = (make(), make());
    let first = taken.scalar_reference(Scalar::PairCount);
    let refs: Vec<u32> = (first..=taken.reference(Block::PairLength, 1)).collect();
    let block = ReferenceBlock::new(&refs).unwrap();
    let bits = |u: &ThermalUnit| {
        temperatures(u)
            .iter()
            .map(|t| t.to_bits())
            .collect::<Vec<_>>()
    };
    let (i, j) = (&[0, 0][..], &[1, 2][..]);
    let list = |radius, length| PairView {
        capacity: 2,
        i,
        j,
        radius,
        length,
    };
    let mut outcomes = Vec::new();
    for (k, view) in [
        list(&[0.01, 0.02], &[0.0, 0.0]),
        // the same ids: the fast check
        list(&[0.02, 0.01], &[0.0, 0.0]),
        list(&[0.02, 0.01], &[0.0, 0.5]),
        list(&[0.02, -1.0], &[0.0, 0.0]),
        list(&[0.02, 0.01], &[0.0, 0.0]),
        list(&[0.02, 0.01], &[0.0, 0.0]),
    ]
    .into_iter()
    .enumerate()
    {
        if k == 5 {
            // a particle without a radius, which the law reads
            for u in [&mut taken, &mut set] {
                u.set_real(&[u.reference(Block::Radius, 0)], &[0.0])
                    .unwrap();
            }
        }
        assert!(taken.set_pair_block(block, view).unwrap());
        set.set_real_block(block, &view.values()).unwrap();
        let (a, b) = (
            taken.do_step(taken.time(), 1.0),
            set.do_step(set.time(), 1.0),
        );
        assert_eq!(a, b, "list {k}");
        assert_eq!(bits(&taken), bits(&set), "list {k}");
        outcomes.push(a.err().map(|e| e.to_string()));
    }
    assert_eq!(
        outcomes,
        [
            None,
            None,
            Some(
                "step failed: pair 2: a wall's pair is a contact, its pair_length[2] must be 0, got 0.5"
                    .into()
            ),
            Some("step failed: pair 2: pair_radius[2] = -1 must be finite and ≥ 0".into()),
            None,
            Some("step failed: pair 1: the 2D contact law needs radius[1] > 0".into()),
        ]
    );
    assert!(temperatures(&taken)[0] != 300.0);
}
