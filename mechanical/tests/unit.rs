//! The mechanical solver behind the co-simulation unit interface: outputs in id
//! order, and the heat handed out per communication step equal to the energy
//! dissipated over its sub-steps.

mod common;
use common::*;
use grit_coupling::Unit;
use grit_mechanical::setup::{Dimension, MechanicalSetup};
use grit_mechanical::unit::{Block, MechanicalUnit, TIME_REFERENCE};
use grit_mechanical::{MechanicalSolver, Vec3};

/// Two damped spheres in head-on (slightly oblique) impact; the second is given
/// first so that the index order differs from the id order after a rebuild.
fn impact() -> MechanicalSetup {
    let (r, k, alpha, v0) = (1.0, 1.0e4, 0.3, 0.5);
    setup(
        Dimension::Three,
        vec![material(1.0, contact(k, alpha))],
        vec![
            particle(Vec3::new(1.05, 0.05, -0.05), Vec3::new(-v0, 0.0, 0.0), r),
            particle(Vec3::new(-1.05, 0.0, 0.0), Vec3::new(v0, 0.0, 0.0), r),
        ],
        0.05,
    )
}

fn started(s: &MechanicalSetup) -> MechanicalUnit {
    let mut u = MechanicalUnit::new(MechanicalSolver::new(s).unwrap(), "m", "J");
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    u
}

#[test]
fn positions_are_the_solvers_in_id_order() {
    serial(|| {
        let mut u = started(&impact());
        let n = u.particle_count();
        let refs: Vec<u32> = [Block::X, Block::Y, Block::Z]
            .iter()
            .flat_map(|&b| (0..n).map(move |id| (b, id)))
            .map(|(b, id)| u.reference(b, id))
            .collect();
        let dt = u.solver().time_step();
        let h = 7.0 * dt;
        let mut t = 0.0;
        // through the impact (gap 0.1 closed at relative speed 1, contact ~0.05)
        for _ in 0..(0.3 / h).ceil() as usize {
            let mut out = vec![0.0; refs.len()];
            u.get_real(&refs, &mut out).unwrap();
            let index = u.solver().index_of_id();
            let p = u.solver().particles();
            for id in 0..n {
                let x = p.position[index[id] as usize];
                assert_eq!([out[id], out[n + id], out[2 * n + id]], [x.x, x.y, x.z]);
            }
            let mut time = [0.0];
            u.get_real(&[TIME_REFERENCE], &mut time).unwrap();
            assert_eq!(time[0], u.solver().time());
            u.do_step(t, h).unwrap();
            t += h;
        }
        assert!(u.solver().neighbours().builds > 1, "no rebuild exercised");
        // the pair did collide (damped): energy was dissipated
        assert!(u.solver().particles().dissipated_total.iter().sum::<f64>() > 0.0);
    });
}

/// Per-particle heat over communication steps of `n` sub-steps, through the unit
/// and from a plain solver run; both in id order.
fn heat_series(n: usize, steps: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let s = impact();
    let mut u = started(&s);
    let mut plain = MechanicalSolver::new(&s).unwrap();
    let dt = plain.time_step();
    let refs = [u.reference(Block::Heat, 0), u.reference(Block::Heat, 1)];
    let (mut through_unit, mut direct) = (vec![], vec![]);
    for k in 0..steps {
        u.do_step(k as f64 * n as f64 * dt, n as f64 * dt).unwrap();
        let mut out = [0.0; 2];
        u.get_real(&refs, &mut out).unwrap();
        through_unit.push(out);
        let mut sum = [0.0; 2];
        for _ in 0..n {
            plain.step();
            let p = plain.particles();
            for (&id, &d) in p.id.iter().zip(&p.dissipated) {
                sum[id as usize] += d;
            }
        }
        direct.push(sum);
    }
    (through_unit, direct)
}

#[test]
fn heat_over_a_communication_step_is_the_dissipation_of_its_sub_steps() {
    serial(|| {
        for n in [1, 10] {
            // the gap of 0.1 closes at relative speed 1 and the contact lasts
            // ~0.05: 0.3 time units cover the whole impact
            let dt = MechanicalSolver::new(&impact()).unwrap().time_step();
            let steps = (0.3 / (n as f64 * dt)).ceil() as usize;
            let (unit, plain) = heat_series(n, steps);
            let mut total = 0.0;
            for (a, b) in unit.iter().zip(&plain) {
                for i in 0..2 {
                    assert!(
                        (a[i] - b[i]).abs() <= 1e-14 * b[i].abs().max(1e-300),
                        "n = {n}: {} vs {}",
                        a[i],
                        b[i]
                    );
                    total += a[i];
                }
            }
            assert!(total > 0.0, "n = {n}: nothing dissipated");
            // the impact spans several communication steps, even for n = 10
            let heated = unit.iter().filter(|h| h[0] + h[1] > 0.0).count();
            assert!(heated >= 3, "n = {n}: {heated} heated steps");
            // and the sum over all communication steps is the solver's ledger
            let s = impact();
            let mut m = MechanicalSolver::new(&s).unwrap();
            for _ in 0..steps * n {
                m.step();
            }
            let booked = m.energies().dissipated.total();
            assert!(
                (total - booked).abs() <= 1e-12 * booked,
                "n = {n}: {total} vs {booked}"
            );
        }
    });
}
