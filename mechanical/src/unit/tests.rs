use super::*;
use crate::setup::spaced_spheres;
use grit_coupling::Causality;
use grit_coupling::State;

impl MechanicalUnit {
    /// Inverse of `locate`, for the layout test.
    fn value_reference_of_slot(&self, slot: Slot) -> u32 {
        match slot {
            Slot::Time => TIME_REFERENCE,
            Slot::Particle(b, id) => self.reference(b, id),
            Slot::PairCount => self.pair_count_reference(),
            Slot::Pair(b, k) => self.pair_reference(b, k),
            Slot::Motion(b, id) => self.motion_reference(b, id),
        }
    }
}

fn unit(n: usize) -> MechanicalUnit {
    MechanicalUnit::new(MechanicalSolver::new(&spaced_spheres(n)).unwrap(), "m", "J")
}

fn initialised(n: usize) -> MechanicalUnit {
    let mut u = unit(n);
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    u
}

#[test]
fn variables_are_contiguous_blocks_in_id_order() {
    let n = 3;
    let solver = MechanicalSolver::new(&spaced_spheres(n)).unwrap();
    let u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 2);
    let vars = u.variables();
    assert_eq!(vars.len(), 2 + 12 * n + 4 * 2);
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(v.value_reference, k as u32, "{}", v.name);
    }
    assert_eq!(vars[0].name, "time");
    assert_eq!(vars[0].unit, "s");
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "time",
            "x[1]",
            "x[2]",
            "x[3]",
            "y[1]",
            "y[2]",
            "y[3]",
            "z[1]",
            "z[2]",
            "z[3]",
            "heat[1]",
            "heat[2]",
            "heat[3]",
            "T[1]",
            "T[2]",
            "T[3]",
            "radius[1]",
            "radius[2]",
            "radius[3]",
            "pair_count",
            "pair_i[1]",
            "pair_i[2]",
            "pair_j[1]",
            "pair_j[2]",
            "pair_radius[1]",
            "pair_radius[2]",
            "pair_length[1]",
            "pair_length[2]",
            "vx[1]",
            "vx[2]",
            "vx[3]",
            "vy[1]",
            "vy[2]",
            "vy[3]",
            "vz[1]",
            "vz[2]",
            "vz[3]",
            "fx[1]",
            "fx[2]",
            "fx[3]",
            "fy[1]",
            "fy[2]",
            "fy[3]",
            "fz[1]",
            "fz[2]",
            "fz[3]"
        ]
    );
    for (k, v) in vars.iter().enumerate() {
        let input = (1 + 4 * n..1 + 5 * n).contains(&k);
        let expected = if input {
            Causality::Input
        } else {
            Causality::Output
        };
        assert_eq!(v.causality, expected, "{}", v.name);
    }
    assert!(vars[1 + 4 * n..1 + 5 * n].iter().all(|v| v.unit == "K"));
    assert!(vars[1..1 + 3 * n].iter().all(|v| v.unit == "m"));
    assert!(vars[1 + 3 * n..1 + 4 * n].iter().all(|v| v.unit == "J"));
    assert!(vars[1 + 5 * n..1 + 6 * n].iter().all(|v| v.unit == "m"));
    assert!(vars[1 + 6 * n..2 + 6 * n + 4].iter().all(|v| v.unit == "1"));
    assert!(
        vars[2 + 6 * n + 4..2 + 6 * n + 8]
            .iter()
            .all(|v| v.unit == "m")
    );
    assert!(
        vars[2 + 6 * n + 8..2 + 9 * n + 8]
            .iter()
            .all(|v| v.unit == "m/s")
    );
    assert!(vars[2 + 9 * n + 8..].iter().all(|v| v.unit == "J/m"));
    assert_eq!(u.motion_reference(MotionBlock::Vx, 0), 2 + 6 * 3 + 8);
    assert_eq!(u.motion_reference(MotionBlock::Fz, 2), 2 + 12 * 3 + 8 - 1);
    assert_eq!(u.reference(Block::Y, 1), 5);
    assert_eq!(u.reference(Block::Temperature, 2), 15);
    assert_eq!(u.reference(Block::Radius, 0), 16);
    assert_eq!(u.pair_count_reference(), 19);
    assert_eq!(u.pair_reference(PairBlock::I, 1), 21);
    assert_eq!(u.pair_reference(PairBlock::Length, 1), 27);
    assert_eq!(vars[u.reference(Block::Heat, 0) as usize].name, "heat[1]");
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(
            u.value_reference_of_slot(u.locate(k as u32)),
            k as u32,
            "{}",
            v.name
        );
    }
}

#[test]
fn default_pair_capacity_is_joints_plus_8n_in_3d_and_4n_in_2d() {
    let u = unit(5);
    assert_eq!(u.pair_capacity(), 8 * 5);
    let mut s = spaced_spheres(5);
    s.dimension = Dimension::Two;
    for p in &mut s.particles {
        p.position.y = 0.0;
    }
    let u = MechanicalUnit::new(MechanicalSolver::new(&s).unwrap(), "m", "J");
    assert_eq!(u.pair_capacity(), 4 * 5);
    // two touching spheres of one solid: one joint
    let mut s = spaced_spheres(2);
    s.particles[1].position = s.particles[0].position + crate::Vec3::new(2.0, 0.0, 0.0);
    s.solids.push(crate::setup::SolidSpec {
        name: "s".into(),
        bond: crate::setup::BondLawSpec {
            stiffness: 1.0e3,
            tangential_stiffness: 1.0e2,
            damping: 0.1,
            rupture: crate::setup::RuptureSpec::Unbreakable,
            compressive_rupture: None,
        }
        .into(),
        tolerance: 0.01,
        pair_laws: Vec::new(),
        contact_while_bonded: false,
    });
    for p in &mut s.particles {
        p.solid = Some(0);
    }
    let u = MechanicalUnit::new(MechanicalSolver::new(&s).unwrap(), "m", "J");
    assert_eq!(u.solver().bond_count(), 1);
    assert_eq!(u.pair_capacity(), 1 + 8 * 2);
}

/// Three unit spheres: ids 0 and 2 overlap by 0.02, id 1 is far away.
fn overlapping() -> crate::setup::MechanicalSetup {
    let mut s = spaced_spheres(3);
    s.particles[2].position = crate::Vec3::zeros();
    s.particles[0].position = crate::Vec3::new(1.98, 0.0, 0.0);
    s.particles[1].position = crate::Vec3::new(10.0, 0.0, 0.0);
    s
}

#[test]
fn pair_outputs_hold_the_pair_list_with_ids_from_1() {
    let solver = MechanicalSolver::new(&overlapping()).unwrap();
    let mut u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 2);
    u.enter_initialization_mode().unwrap();
    let refs = [
        u.pair_count_reference(),
        u.pair_reference(PairBlock::I, 0),
        u.pair_reference(PairBlock::J, 0),
        u.pair_reference(PairBlock::Radius, 0),
        u.pair_reference(PairBlock::Length, 0),
        u.pair_reference(PairBlock::I, 1),
        u.pair_reference(PairBlock::Radius, 1),
        u.reference(Block::Radius, 1),
    ];
    let mut out = [f64::NAN; 8];
    u.get_real(&refs, &mut out).unwrap();
    // a = √(R* δ) with R* = ½, δ = 0.02: 0.1; tolerance: round-off
    let a = (0.5f64 * (2.0 - 1.98)).sqrt();
    assert_eq!(out[..3], [1.0, 1.0, 3.0]);
    assert!((out[3] - a).abs() < 1e-15, "{}", out[3]);
    assert_eq!(out[4..], [0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn a_pair_list_longer_than_the_capacity_is_refused_naming_the_key() {
    let solver = MechanicalSolver::new(&overlapping()).unwrap();
    let mut u = MechanicalUnit::with_pair_capacity(solver, "m", "J", 0);
    u.enter_initialization_mode().unwrap();
    let e = u.exit_initialization_mode().unwrap_err().to_string();
    assert!(
        e.contains("is 1 long") && e.contains("P = 0") && e.contains(PAIR_CAPACITY_KEY),
        "{e}"
    );
    assert_eq!(
        u.life_cycle().state(),
        grit_coupling::State::InitializationMode
    );
}

#[test]
fn temperatures_are_stored_and_set_checks_everything_first() {
    let mut u = unit(2);
    let (t1, t2) = (
        u.reference(Block::Temperature, 0),
        u.reference(Block::Temperature, 1),
    );
    // inputs can be set before initialisation
    u.set_real(&[t2], &[400.0]).unwrap();
    assert_eq!(u.temperatures(), [DEFAULT_TEMPERATURE, 400.0]);
    // one bad reference and nothing is written
    let x1 = u.reference(Block::X, 0);
    let e = u.set_real(&[t1, x1], &[500.0, 1.0]).unwrap_err();
    assert!(matches!(e, UnitError::NotSettable { reference, .. } if reference == x1));
    assert_eq!(
        e.to_string(),
        "x[1] (value reference 1) is output and cannot be set"
    );
    assert_eq!(
        u.set_real(&[t1, 99], &[1.0, 2.0]),
        Err(UnitError::UnknownReference(99))
    );
    assert_eq!(u.temperatures(), [DEFAULT_TEMPERATURE, 400.0]);
    assert!(matches!(
        u.set_real(&[t1], &[1.0, 2.0]),
        Err(UnitError::LengthMismatch { .. })
    ));
    assert!(matches!(
        u.set_real(&[TIME_REFERENCE], &[1.0]),
        Err(UnitError::NotSettable { .. })
    ));
}

#[test]
fn setup_experiment_shifts_the_time_and_sets_the_stop_time() {
    let mut u = unit(2);
    u.setup_experiment(5.0, Some(5.0 + 3.0 * u.solver().time_step()))
        .unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    let dt = u.solver().time_step();
    let mut t = [0.0];
    u.get_real(&[TIME_REFERENCE], &mut t).unwrap();
    assert_eq!(t[0], 5.0);
    u.do_step(5.0, 2.0 * dt).unwrap();
    u.get_real(&[TIME_REFERENCE], &mut t).unwrap();
    assert!((t[0] - (5.0 + 2.0 * dt)).abs() < 1e-12);
    let e = u.do_step(t[0], 2.0 * dt).unwrap_err();
    assert!(e.to_string().contains("past the stop time"), "{e}");
    u.do_step(t[0], dt).unwrap();
    assert_eq!(u.life_cycle().state(), State::StepMode);
}

#[test]
fn bad_steps_are_refused_and_leave_the_unit_unchanged() {
    let mut u = initialised(2);
    let dt = u.solver().time_step();
    let e = u.do_step(0.0, 2.5 * dt).unwrap_err();
    assert!(e.to_string().contains("not a whole multiple"), "{e}");
    for h in [0.0, -dt, 0.4 * dt, f64::NAN] {
        assert!(u.do_step(0.0, h).is_err(), "h = {h}");
    }
    let e = u.do_step(dt, dt).unwrap_err();
    assert!(e.to_string().contains("but the unit is at"), "{e}");
    assert_eq!(u.solver().steps(), 0);
    // within 1e-9 relative is a whole multiple
    u.do_step(0.0, 4.0 * dt * (1.0 + 1e-12)).unwrap();
    assert_eq!(u.solver().steps(), 4);
}

#[test]
fn out_of_order_calls_are_refused() {
    let mut u = unit(2);
    let mut out = [0.0];
    assert_eq!(
        u.get_real(&[0], &mut out),
        Err(UnitError::OutOfOrder {
            call: Call::GetReal,
            state: State::Instantiated
        })
    );
    assert!(u.do_step(0.0, u.solver().time_step()).is_err());
    assert!(u.exit_initialization_mode().is_err());
    assert!(u.terminate().is_err());
    u.enter_initialization_mode().unwrap();
    assert_eq!(
        u.setup_experiment(0.0, None).unwrap_err().to_string(),
        "fmi2SetupExperiment is not allowed in state InitializationMode"
    );
    assert!(u.do_step(0.0, u.solver().time_step()).is_err());
    u.exit_initialization_mode().unwrap();
    assert!(u.enter_initialization_mode().is_err());
    u.terminate().unwrap();
    let dt = u.solver().time_step();
    assert_eq!(
        u.do_step(0.0, dt).unwrap_err().to_string(),
        "fmi2DoStep is not allowed in state Terminated"
    );
    assert!(
        u.set_real(&[u.reference(Block::Temperature, 0)], &[1.0])
            .is_err()
    );
    // outputs stay readable after terminate
    u.get_real(&[0], &mut out).unwrap();
    assert_eq!(u.solver().steps(), 0);
}

/// A contiguous block of references (the master's connections) is read a
/// segment at a time: the same values as one reference at a time, for
/// every block and for ranges that start and end inside blocks; an unknown
/// end is refused with the first unknown reference.
#[test]
fn a_contiguous_read_gives_the_values_one_at_a_time_gives() {
    // a row of overlapping spheres: a pair list to read
    let mut setup = spaced_spheres(6);
    for (k, p) in setup.particles.iter_mut().enumerate() {
        p.position = crate::Vec3::new(1.9 * k as f64, 0.0, 0.0);
    }
    let mut u = MechanicalUnit::new(MechanicalSolver::new(&setup).unwrap(), "m", "J");
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    for _ in 0..3 {
        u.do_step(u.time(), 10.0 * u.solver().time_step()).unwrap();
    }
    assert!(u.pairs().len() >= 5, "{} pairs", u.pairs().len());
    let len = u.variables().len() as u32;
    let p = u.pair_capacity() as u32;
    for (first, count) in [(0, len), (5, len - 9), (1 + 6 * 6, 1 + 4 * p), (40, 3)] {
        let refs: Vec<u32> = (first..first + count).collect();
        let mut block = vec![f64::NAN; refs.len()];
        u.get_real(&refs, &mut block).unwrap();
        let mut single = vec![f64::NAN; refs.len()];
        for (k, &r) in refs.iter().enumerate() {
            u.get_real(&[r], &mut single[k..k + 1]).unwrap();
        }
        assert_eq!(
            block.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            single.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "from {first}, {count} values"
        );
    }
    let refs: Vec<u32> = (len - 2..len + 3).collect();
    let mut out = vec![0.0; refs.len()];
    assert_eq!(
        u.get_real(&refs, &mut out).unwrap_err().to_string(),
        UnitError::UnknownReference(len).to_string()
    );
}
