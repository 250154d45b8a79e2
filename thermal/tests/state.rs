//! The thermal unit's state (`Unit::save_state` / `restore_state`): a fresh
//! unit given a saved state steps on bit for bit as the one it came from,
//! counters included, for every integrator and linear solver; a state of
//! another unit is refused and changes nothing.

mod common;
use common::*;
use grit_coupling::Unit;
use grit_thermal::unit::Block;
use grit_thermal::{IntegratorKind, LinearSolverKind, ThermalSetup, ThermalUnit};

fn unit(kind: IntegratorKind, linear: LinearSolverKind, n: usize) -> ThermalUnit {
    let c: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
    let t: Vec<f64> = (0..n).map(|i| 300.0 + 7.0 * i as f64).collect();
    let setup = with_scheme(ThermalSetup::new(c, t), kind, linear);
    let mut u = ThermalUnit::new(setup, 8, vec![("low".into(), vec![0, 1])], "m", "J").unwrap();
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    u
}

/// The same pairs and heat every step (so that a direct factor is reused),
/// then other radii from step `change` on.
fn inputs(u: &mut ThermalUnit, step: usize) {
    let n = u.particle_count();
    let a = if step < 8 { 0.01 } else { 0.02 };
    let pairs = [
        (1, 2, a, 0.0),
        (2, 3, 0.01, 0.0),
        (3, 4, 0.05, 0.1),
        (4, 5, a, 0.0),
    ];
    set_pairs(u, &pairs);
    let refs: Vec<_> = (0..n).map(|i| u.reference(Block::Heat, i)).collect();
    let values: Vec<f64> = (0..n).map(|i| 0.5 * i as f64).collect();
    u.set_real(&refs, &values).unwrap();
}

/// Temperatures, heat content, set heat and the solver counters after each step.
fn run(u: &mut ThermalUnit, from: usize, steps: usize) -> Vec<(Vec<u64>, String)> {
    (from..from + steps)
        .map(|s| {
            inputs(u, s);
            let t = u.time();
            u.do_step(t, 0.05).unwrap();
            let mut bits: Vec<u64> = u
                .solver()
                .temperatures()
                .iter()
                .map(|x| x.to_bits())
                .collect();
            bits.push(u.heat_content().to_bits());
            bits.extend(u.set_heat_in().iter().map(|x| x.to_bits()));
            (
                bits,
                format!("{:?} {}", u.solver().counters(), u.pattern_changes()),
            )
        })
        .collect()
}

#[test]
fn a_restored_thermal_unit_steps_on_bit_for_bit_with_the_same_counters() {
    for (kind, linear) in [
        (IntegratorKind::BackwardEuler, LinearSolverKind::Direct),
        (IntegratorKind::BackwardEuler, LinearSolverKind::Auto),
        (IntegratorKind::CrankNicolson, LinearSolverKind::Iterative),
        (IntegratorKind::ExplicitEuler, LinearSolverKind::Auto),
    ] {
        let mut a = unit(kind, linear, 6);
        run(&mut a, 0, 5);
        let saved = a.save_state().unwrap();
        let first = run(&mut a, 5, 6);
        let mut b = unit(kind, linear, 6);
        b.restore_state(&saved).unwrap();
        let again = run(&mut b, 5, 6);
        assert_eq!(first, again, "{kind:?} {linear:?}");
        // and back into the first unit
        a.restore_state(&saved).unwrap();
        assert_eq!(run(&mut a, 5, 6), first, "{kind:?} {linear:?} set back");
    }
}

#[test]
fn a_state_of_another_unit_is_refused_and_changes_nothing() {
    let mut a = unit(IntegratorKind::BackwardEuler, LinearSolverKind::Direct, 6);
    run(&mut a, 0, 3);
    let saved = a.save_state().unwrap();
    let mut other = unit(IntegratorKind::BackwardEuler, LinearSolverKind::Direct, 7);
    let before = other.solver().temperatures().to_vec();
    let e = other.restore_state(&saved).unwrap_err().to_string();
    assert!(e.contains("another thermal unit"), "{e}");
    assert_eq!(other.solver().temperatures(), &before[..]);
    let e = other
        .restore_state(&saved[..saved.len() - 3])
        .unwrap_err()
        .to_string();
    assert!(e.contains("damaged or truncated"), "{e}");
    // another integrator's state
    let mut explicit = unit(IntegratorKind::ExplicitEuler, LinearSolverKind::Auto, 6);
    let e = explicit.restore_state(&saved).unwrap_err().to_string();
    assert!(e.contains("cannot restore"), "{e}");
}
