use super::*;
use crate::Vec3;
use crate::setup::spaced_spheres;

#[test]
fn a_non_finite_velocity_is_caught_at_the_next_drift() {
    let mut m = MechanicalSolver::new(&spaced_spheres(2)).unwrap();
    m.step();
    assert!(!m.went_non_finite());
    m.particles_mut().velocity[1].x = f64::NAN;
    m.step();
    assert!(m.went_non_finite());
    // it stays set, and the state is not rebuilt around the NaN
    let builds = m.neighbours().builds;
    m.step();
    assert!(m.went_non_finite());
    assert_eq!(m.neighbours().builds, builds);
}

#[test]
fn a_restored_state_steps_on_bit_for_bit_and_another_scene_is_refused() {
    let mut a = MechanicalSolver::new(&spaced_spheres(3)).unwrap();
    a.particles_mut().velocity[0].x = 0.5;
    for _ in 0..20 {
        a.step();
    }
    let saved = a.state();
    let mut b = MechanicalSolver::new(&spaced_spheres(3)).unwrap();
    b.restore(saved.clone()).unwrap();
    for _ in 0..50 {
        a.step();
        b.step();
    }
    let bits = |m: &MechanicalSolver| {
        let p = m.particles();
        (p.position.iter().chain(&p.velocity).chain(&p.force))
            .flat_map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .chain([m.time().to_bits(), m.dissipated.total().to_bits()])
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.steps(), b.steps());
    let mut other = MechanicalSolver::new(&spaced_spheres(2)).unwrap();
    let before = other.state().particles.position.clone();
    let e = other.restore(saved).unwrap_err();
    assert!(e.to_string().contains("another scene"), "{e}");
    assert_eq!(other.particles().position, before, "nothing changed");
    // one array short (of those the id check would not catch), or
    // orientations of another kind: refused, nothing changed
    let mut short = a.state();
    short.particles.inv_inertia.pop();
    assert_eq!(b.restore(short), Err(RestoreError::ParticleCount(3)));
    let mut turned = a.state();
    turned.particles.orientation = crate::orientation::Orientation::Planar(vec![0.0; 3]);
    assert_eq!(b.restore(turned), Err(RestoreError::Particles));
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn the_pair_order_is_kept_between_rebuilds_and_gives_the_same_list() {
    // three unit spheres in a row, 1.99 apart: two touching pairs
    let mut s = spaced_spheres(3);
    for (k, p) in s.particles.iter_mut().enumerate() {
        p.position = Vec3::new(1.99 * k as f64, 0.0, 0.0);
    }
    let mut m = MechanicalSolver::new(&s).unwrap();
    let mut cached = ConductionPairs::default();
    m.conduction_pairs(&mut cached);
    assert_eq!(
        (cached.i.clone(), cached.j.clone()),
        (vec![0, 1], vec![1, 2])
    );
    let order = m.pair_order.built;
    let builds = m.neighbours().builds;
    for _ in 0..5 {
        m.step();
    }
    assert_eq!(m.neighbours().builds, builds, "no rebuild");
    m.conduction_pairs(&mut cached);
    assert_eq!(m.pair_order.built, order, "not sorted again");
    let mut fresh = ConductionPairs::default();
    m.pair_order.built = None;
    m.conduction_pairs(&mut fresh);
    assert_eq!(cached, fresh);
    // the particles pushed apart: a = √(R* δ) of the current overlap
    let d = m.particles().position[1] - m.particles().position[0];
    let a = (0.5 * (2.0 - d.norm())).sqrt();
    assert!((cached.radius[0] - a).abs() < 1e-15);
}

#[test]
fn kinetic_damping_relaxes_a_pulled_joint_to_its_static_elongation() {
    use crate::setup::{BondLawSpec, GroupSpec, Motion, RuptureSpec, SolidSpec};
    // two unit spheres joined at contact, K = 1e3, no damping anywhere:
    // sphere 0 held, sphere 1 pulled along x by F = 1 → elongation F/K
    let mut s = spaced_spheres(2);
    s.particles[0].position = Vec3::zeros();
    s.particles[1].position = Vec3::new(2.0, 0.0, 0.0);
    s.materials[0].contact = crate::setup::ContactParams {
        stiffness: 1.0e3,
        damping: 0.0,
        adhesion: 0.0,
        friction: 0.0,
        tangential_stiffness: 1.0,
    }
    .into();
    s.groups.push(GroupSpec {
        name: "held".into(),
        motion: Motion::Fixed,
        ramp: Default::default(),
        rotation: Default::default(),
        centre: None,
    });
    s.groups.push(GroupSpec {
        name: "pulled".into(),
        motion: Motion::Force {
            axis: 0,
            force: 1.0,
            velocity: Vec3::zeros(),
        },
        ramp: Default::default(),
        rotation: Default::default(),
        centre: None,
    });
    for (k, p) in s.particles.iter_mut().enumerate() {
        p.group = k + 1;
        p.solid = Some(0);
    }
    s.solids.push(SolidSpec {
        name: "rod".into(),
        bond: BondLawSpec {
            stiffness: 1.0e3,
            tangential_stiffness: 1.0e3,
            damping: 0.0,
            rupture: RuptureSpec::Unbreakable,
            compressive_rupture: None,
        }
        .into(),
        tolerance: 0.05,
        pair_laws: vec![],
        contact_while_bonded: false,
    });
    let gap = |m: &MechanicalSolver| {
        let id = m.index_of_id();
        let p = m.particles();
        (p.position[id[1] as usize] - p.position[id[0] as usize]).x - 2.0
    };
    let mut m = MechanicalSolver::new(&s).unwrap();
    let mut last = 0.0;
    let mut arrests = 0;
    for _ in 0..20_000 {
        m.step();
        let e = m.kinetic_energy();
        if e < last {
            m.arrest();
            arrests += 1;
            last = 0.0;
        } else {
            last = e;
        }
    }
    // undamped, the pulled sphere would oscillate between 0 and 2 F/K
    assert!(arrests > 2, "{arrests} arrests");
    assert!((gap(&m) - 1.0e-3).abs() < 1.0e-9, "gap {:e}", gap(&m));
    assert!(m.kinetic_energy() < 1e-20, "{:e}", m.kinetic_energy());
}

#[test]
fn set_time_step_takes_a_step_up_to_the_critical_one_and_refuses_others() {
    use crate::error::TimeStepError;
    let mut m = MechanicalSolver::new(&spaced_spheres(2)).unwrap();
    let (dt, critical) = (m.time_step(), m.critical_step().step);
    for bad in [0.0, -dt, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(m.set_time_step(bad), Err(TimeStepError::NotPositive(_))),
            "{bad}"
        );
    }
    let above = m.set_time_step(critical * (1.0 + 1e-12)).unwrap_err();
    assert!(matches!(above, TimeStepError::AboveCritical { .. }));
    assert!(
        above.to_string().contains("above the critical step"),
        "{above}"
    );
    assert_eq!(m.time_step(), dt, "a refused step leaves Δt as it was");
    m.set_time_step(critical).unwrap();
    assert_eq!(m.time_step(), critical);
    m.set_time_step(0.5 * dt).unwrap();
    m.step();
    assert_eq!(m.time(), 0.5 * dt);
}
