use super::*;
use crate::setup::spaced_spheres;
use crate::unit::SubSteps;
use grit_coupling::State;
use grit_coupling::{Causality, Variable};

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
    let vars: Vec<Variable> = u.variables().iter().collect();
    assert_eq!(vars.len(), 2 + 12 * n + 4 * 2);
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(v.value_reference(), k as u32, "{}", v.name());
    }
    assert_eq!(vars[0].name(), "time");
    assert_eq!(vars[0].unit(), "s");
    let names: Vec<String> = vars.iter().map(|v| v.name().into_owned()).collect();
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
        assert_eq!(v.causality(), expected, "{}", v.name());
    }
    assert!(vars[1 + 4 * n..1 + 5 * n].iter().all(|v| v.unit() == "K"));
    assert!(vars[1..1 + 3 * n].iter().all(|v| v.unit() == "m"));
    assert!(vars[1 + 3 * n..1 + 4 * n].iter().all(|v| v.unit() == "J"));
    assert!(vars[1 + 5 * n..1 + 6 * n].iter().all(|v| v.unit() == "m"));
    assert!(
        vars[1 + 6 * n..2 + 6 * n + 4]
            .iter()
            .all(|v| v.unit() == "1")
    );
    assert!(
        vars[2 + 6 * n + 4..2 + 6 * n + 8]
            .iter()
            .all(|v| v.unit() == "m")
    );
    assert!(
        vars[2 + 6 * n + 8..2 + 9 * n + 8]
            .iter()
            .all(|v| v.unit() == "m/s")
    );
    assert!(vars[2 + 9 * n + 8..].iter().all(|v| v.unit() == "J/m"));
    assert_eq!(u.motion_reference(MotionBlock::Vx, 0), 2 + 6 * 3 + 8);
    assert_eq!(u.motion_reference(MotionBlock::Fz, 2), 2 + 12 * 3 + 8 - 1);
    assert_eq!(u.reference(Block::Y, 1), 5);
    assert_eq!(u.reference(Block::Temperature, 2), 15);
    assert_eq!(u.reference(Block::Radius, 0), 16);
    assert_eq!(u.pair_count_reference(), 19);
    assert_eq!(u.pair_reference(PairBlock::I, 1), 21);
    assert_eq!(u.pair_reference(PairBlock::Length, 1), 27);
    assert_eq!(vars[u.reference(Block::Heat, 0) as usize].name(), "heat[1]");
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(
            u.value_reference_of_slot(u.locate(k as u32)),
            k as u32,
            "{}",
            v.name()
        );
    }
}

/// The variable table is one block per field, not one entry per scalar: its
/// blocks and heap size do not grow with the particles or the pair capacity.
#[test]
fn the_variable_table_does_not_grow_with_the_particles() {
    let table = |n: usize, p: usize| {
        let solver = MechanicalSolver::new(&spaced_spheres(n)).unwrap();
        let u = MechanicalUnit::with_pair_capacity(solver, "m", "J", p);
        (
            u.variables().len(),
            u.variables().blocks().len(),
            u.variables().heap_bytes(),
        )
    };
    let (small, large) = (table(2, 3), table(2000, 16_000));
    assert_eq!(small.0, 2 + 12 * 2 + 4 * 3);
    assert_eq!(large.0, 2 + 12 * 2000 + 4 * 16_000);
    assert_eq!(small.1, 18);
    assert_eq!(large.1, 18);
    assert_eq!(small.2, large.2);
    assert!(large.2 < 8 * 1024, "{} bytes", large.2);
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
    for h in [0.0, -dt, f64::NAN, f64::INFINITY] {
        let e = u.do_step(0.0, h).unwrap_err();
        assert!(
            e.to_string().contains("must be finite and > 0"),
            "h = {h}: {e}"
        );
    }
    // more than MAX_SUB_STEPS steps, whole multiple or not
    for m in [2e9, 2.5e9, 1e300] {
        let e = u.do_step(0.0, m * dt).unwrap_err();
        assert!(
            e.to_string()
                .contains("needs more than 1000000000 mechanical steps"),
            "h = {m} Δt: {e}"
        );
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

/// Two unit spheres on the x axis, 2.2 apart, closing at 2 (±1 each),
/// frictionless and undamped: an elastic collision, over well before t = 3.
fn elastic_pair() -> MechanicalUnit {
    let mut setup = spaced_spheres(2);
    setup.materials[0].contact = crate::setup::ContactParams {
        stiffness: 1.0e3,
        damping: 0.0,
        adhesion: 0.0,
        friction: 0.0,
        tangential_stiffness: 1.0,
    }
    .into();
    for (k, p) in setup.particles.iter_mut().enumerate() {
        let s = if k == 0 { -1.0 } else { 1.0 };
        p.position = crate::Vec3::new(1.1 * s, 0.0, 0.0);
        p.velocity = crate::Vec3::new(-s, 0.0, 0.0);
    }
    let mut u = MechanicalUnit::new(MechanicalSolver::new(&setup).unwrap(), "m", "J");
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    u
}

/// One free sphere under gravity, thrown: velocity Verlet is exact for a
/// constant force, whatever the step.
fn thrown_sphere() -> (MechanicalUnit, crate::Vec3, crate::Vec3, crate::Vec3) {
    let mut setup = spaced_spheres(1);
    let (x0, v0, g) = (
        crate::Vec3::new(0.25, -0.5, 1.0),
        crate::Vec3::new(0.75, 0.5, 2.0),
        crate::Vec3::new(0.0, -0.5, -9.81),
    );
    setup.gravity = g;
    setup.particles[0].position = x0;
    setup.particles[0].velocity = v0;
    let mut u = MechanicalUnit::new(MechanicalSolver::new(&setup).unwrap(), "m", "J");
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    (u, x0, v0, g)
}

fn bits(v: &[crate::Vec3]) -> Vec<u64> {
    v.iter()
        .flat_map(|x| x.iter().map(|c| c.to_bits()))
        .collect()
}

/// A communication step h that is not a whole multiple of Δt is taken as
/// k = ⌈h / Δt⌉ sub-steps of h / k: the solver counts k steps per
/// communication step, the unit's clock is on the master's communication
/// points exactly, and the solver's step is Δt again afterwards.
#[test]
fn a_step_that_is_not_a_multiple_takes_ceil_sub_steps_and_ends_on_t_plus_h() {
    for (m, k, start) in [
        (2.5, 3, 0.0),
        (0.3, 1, 0.0),
        (7.01, 8, 0.0),
        (1.0 + 1e-6, 2, 0.0),
        (2.5, 3, 5.0),
        (7.01, 8, 1.0 / 3.0),
    ] {
        let mut u = unit(2);
        u.setup_experiment(start, None).unwrap();
        u.enter_initialization_mode().unwrap();
        u.exit_initialization_mode().unwrap();
        let dt = u.solver().time_step();
        let h = m * dt;
        assert_eq!(
            SubSteps::plan(h, dt).unwrap(),
            SubSteps::Reduced {
                count: k,
                step: h / k as f64
            },
            "h = {m} Δt"
        );
        let mut t = start;
        for c in 1..=5u64 {
            u.do_step(t, h).unwrap();
            t += h;
            assert_eq!(u.solver().steps(), c * k, "h = {m} Δt");
            assert_eq!(u.time(), t, "h = {m} Δt, communication step {c}");
            let mut out = [0.0];
            u.get_real(&[TIME_REFERENCE], &mut out).unwrap();
            assert_eq!(out[0], t);
            assert_eq!(u.solver().time_step().to_bits(), dt.to_bits());
        }
    }
}

/// A whole multiple (to 1e-9 relative) takes n steps of Δt itself: the
/// same bits as the solver stepped n times directly.
#[test]
fn a_whole_multiple_gives_the_bits_of_stepping_by_dt() {
    let mut setup = spaced_spheres(6);
    for (k, p) in setup.particles.iter_mut().enumerate() {
        p.position = crate::Vec3::new(1.9 * k as f64, 0.1 * k as f64, 0.0);
        p.velocity = crate::Vec3::new(if k % 2 == 0 { 0.5 } else { -0.5 }, 0.0, 0.1);
    }
    let mut u = MechanicalUnit::new(MechanicalSolver::new(&setup).unwrap(), "m", "J");
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    let mut direct = MechanicalSolver::new(&setup).unwrap();
    let dt = direct.time_step();
    for (n, fuzz) in [(10u64, 1.0), (1, 1.0), (4, 1.0 + 1e-12), (7, 1.0 - 1e-12)] {
        let h = n as f64 * dt * fuzz;
        assert_eq!(SubSteps::plan(h, dt).unwrap(), SubSteps::Whole(n));
        u.do_step(u.time(), h).unwrap();
        for _ in 0..n {
            direct.step();
        }
        let (a, b) = (u.solver().particles(), direct.particles());
        assert_eq!(bits(&a.position), bits(&b.position), "{n} steps");
        assert_eq!(bits(&a.velocity), bits(&b.velocity), "{n} steps");
        assert_eq!(u.solver().time().to_bits(), direct.time().to_bits());
    }
    assert!(!u.pairs().is_empty(), "the spheres touched");
}

/// Free flight under gravity: x0 + v0 t + ½ g t² to rounding at every
/// communication point, for steps that are not multiples of Δt.
#[test]
fn a_free_flight_is_exact_to_rounding_at_any_step() {
    for m in [2.5, 0.3, 7.01] {
        let (mut u, x0, v0, g) = thrown_sphere();
        let h = m * u.solver().time_step();
        let mut t = 0.0;
        let mut worst = 0.0f64;
        for _ in 0..40 {
            u.do_step(t, h).unwrap();
            t += h;
            let exact = x0 + v0 * t + g * (0.5 * t * t);
            let p = u.solver().particles();
            worst = worst.max((p.position[0] - exact).norm() / exact.norm());
        }
        println!("h = {m} Δt: free flight, max |x − x_exact| / |x| = {worst:.2e}");
        assert!(worst <= 1e-13, "h = {m} Δt: {worst:e}");
    }
}

/// An elastic head-on collision stepped with h = 2.5, 0.3 and 7.01 Δt
/// (Δt = 0.1 of the critical step, ω Δt = 0.2): the kinetic energy after
/// the rebound equals the initial one to 1e-2 relative, the bound
/// (ω Δt)²/4 of velocity Verlet's energy error, which the run stepped by Δt
/// itself meets too (6.9e-3 measured; the smaller sub-steps 1.1e-3,
/// 2.4e-4, 4.8e-4); the velocities differ from that run's by less than
/// 1e-2 of the speed (3.5–4.0e-3 measured: both are within the
/// integrator's O(Δt²) error of the exact rebound).
#[test]
fn an_elastic_collision_keeps_its_energy_at_any_step() {
    let mut reference = elastic_pair();
    let dt = reference.solver().time_step();
    let end = 3.0;
    let n = (end / dt).ceil() as u64;
    reference.do_step(0.0, n as f64 * dt).unwrap();
    let t_end = reference.time();
    let e0 = 2.0 * 0.5 * reference.solver().particles().mass[0];
    let v_ref = reference.solver().particles().velocity.clone();
    assert!(
        v_ref[0].x < -0.9 && v_ref[1].x > 0.9,
        "rebounded: {v_ref:?}"
    );
    let e_ref = reference.solver_mut().energies();
    let energy_ref = (e_ref.kinetic + e_ref.elastic - e0).abs() / e0;
    println!("h = Δt: |E − E0| / E0 = {energy_ref:.2e}");
    assert!(energy_ref <= 1e-2, "{energy_ref:e}");
    for m in [2.5, 0.3, 7.01] {
        let mut u = elastic_pair();
        let h = m * dt;
        let steps = (t_end / h).floor() as u64;
        let mut t = 0.0;
        for _ in 0..steps {
            u.do_step(t, h).unwrap();
            t += h;
        }
        // the rest in one step that is not a multiple either
        u.do_step(t, t_end - t).unwrap();
        assert_eq!(u.time(), t_end);
        let e = u.solver_mut().energies();
        let v = &u.solver().particles().velocity;
        let energy = (e.kinetic + e.elastic - e0).abs() / e0;
        let dv = (v[0] - v_ref[0]).norm().max((v[1] - v_ref[1]).norm());
        println!("h = {m} Δt: |E − E0| / E0 = {energy:.2e}, |v − v(Δt run)| = {dv:.2e}");
        assert!(energy <= 1e-2, "h = {m} Δt: {energy:e}");
        assert!(dv <= 1e-2, "h = {m} Δt: {dv:e}");
    }
}

#[test]
fn the_pair_list_handed_as_such_has_the_values_of_its_block() {
    let mut u = MechanicalUnit::new(MechanicalSolver::new(&overlapping()).unwrap(), "m", "J");
    let first = u.pair_count_reference();
    let refs: Vec<u32> = (first..first + 1 + 4 * u.pair_capacity() as u32).collect();
    let block = ReferenceBlock::new(&refs).unwrap();
    // refused before initialisation, as a get of the values is
    assert_eq!(
        u.get_pair_block(block).unwrap_err(),
        u.get_real_block(block, &mut vec![0.0; refs.len()])
            .unwrap_err()
    );
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization_mode().unwrap();
    u.exit_initialization_mode().unwrap();
    for _ in 0..2 {
        let view = u.get_pair_block(block).unwrap().unwrap();
        assert!(!view.i.is_empty());
        let mut values = vec![f64::NAN; refs.len()];
        u.get_real_block(block, &mut values).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&view.values()), bits(&values));
        u.do_step(u.time(), u.solver().time_step()).unwrap();
    }
    // any other block goes by values
    let heat: Vec<u32> = (u.reference(Block::Heat, 0)..=u.reference(Block::Heat, 1)).collect();
    assert_eq!(
        u.get_pair_block(ReferenceBlock::new(&heat).unwrap()),
        Ok(None)
    );
    assert_eq!(
        u.get_pair_block(ReferenceBlock::new(&refs[..5]).unwrap()),
        Ok(None)
    );
}
