//! The Hertz–Mindlin contact model against the analytic Hertz impact, its
//! damping map, its friction, and the scenes it refuses.

mod common;
use common::*;
use grit_mechanical::models::contact::hertz_mindlin::damping_ratio;
use grit_mechanical::setup::{
    ContactSpec, Dimension, GroupSpec, HertzMindlinParams, MechanicalSetup, Motion,
};
use grit_mechanical::{MechanicalSolver, Vec3};

/// Steel-like spheres of 1 mm radius.
const E: f64 = 2.0e11;
const NU: f64 = 0.3;
const R: f64 = 1.0e-3;
const RHO: f64 = 7800.0;

fn hertz(restitution: f64, friction: f64) -> ContactSpec {
    HertzMindlinParams {
        young_modulus: E,
        poisson_ratio: NU,
        restitution,
        friction,
    }
    .into()
}

/// Two spheres approaching head-on at ±v/2 (relative speed v), 0.1 R apart.
fn head_on(restitution: f64, v: f64, fraction: f64) -> MechanicalSetup {
    let [a, b] = approaching(Vec3::zeros(), (R, 0, 0.5 * v), (R, 0, -0.5 * v), 0.1 * R);
    let mut s = setup(
        Dimension::Three,
        vec![material(RHO, hertz(restitution, 0.0))],
        vec![a, b],
        fraction,
    );
    s.skin = 0.1 * R;
    s
}

/// What one head-on impact gives: restitution, largest overlap, contact
/// duration (gap crossings interpolated in time), steps in contact.
struct Impact {
    restitution: f64,
    max_overlap: f64,
    duration: f64,
    steps: usize,
    /// (energy balance after − before) / kinetic energy before.
    ledger_error: f64,
}

fn impact(restitution: f64, v: f64, fraction: f64) -> Impact {
    let mut m = MechanicalSolver::new(&head_on(restitution, v, fraction)).unwrap();
    let before = m.energies();
    let mut course = PairCourse::default();
    let (mut start, mut end, mut steps) = (None, None, 0);
    let mut previous = (0.0, gap_and_rate(&m, 0, 1).0);
    while end.is_none() {
        m.step();
        course.record(&m, 0, 1);
        let g = course.gap;
        let crossing = previous.0 + (m.time() - previous.0) * previous.1 / (previous.1 - g);
        if start.is_none() && g < 0.0 {
            start = Some(crossing);
        } else if start.is_some() && g >= 0.0 {
            end = Some(crossing);
        }
        if g < 0.0 {
            steps += 1;
        }
        previous = (m.time(), g);
        assert!(m.steps() < 1_000_000, "no rebound");
    }
    assert_eq!((course.episodes, course.overlap_maxima), (1, 1));
    Impact {
        restitution: course.rate / v,
        max_overlap: course.max_overlap,
        duration: end.unwrap() - start.unwrap(),
        steps,
        ledger_error: (m.energies().balance() - before.balance()) / before.kinetic,
    }
}

/// m* = m/2, R* = R/2, E* = E/(2(1 − ν²)) of two equal spheres.
fn pair_constants() -> (f64, f64, f64) {
    let m = mass_of(Dimension::Three, RHO, R);
    (0.5 * m, 0.5 * R, E / (2.0 * (1.0 - NU * NU)))
}

#[test]
fn elastic_impact_matches_the_analytic_overlap_and_duration() {
    serial(|| {
        let v = 1.0;
        let (m, r, e) = pair_constants();
        let overlap = (15.0 * m * v * v / (16.0 * e * r.sqrt())).powf(0.4);
        let duration = 2.868 * (m * m / (r * e * e * v)).powf(0.2);
        let got = impact(1.0, v, 0.01);
        eprintln!(
            "δ_max = {:e} ({overlap:e}), t_c = {:e} ({duration:e}), {} steps, e = {}",
            got.max_overlap, got.duration, got.steps, got.restitution
        );
        assert!(got.steps >= 100, "{} steps per contact", got.steps);
        // tolerance: 1 % (issue 12); Verlet's error at 200 steps is ~10⁻⁴
        assert!((got.max_overlap - overlap).abs() < 0.01 * overlap);
        assert!((got.duration - duration).abs() < 0.01 * duration);
        assert!((got.restitution - 1.0).abs() < 0.01);
    })
}

#[test]
fn damped_impact_rebounds_with_the_requested_restitution() {
    serial(|| {
        for e in [0.3, 0.5, 0.7, 0.9, 1.0] {
            for v in [0.1, 1.0] {
                let got = impact(e, v, 0.01);
                eprintln!(
                    "e = {e}, v = {v}: {:.5} ({:+.3} %), {} steps, ledger {:+.2e}",
                    got.restitution,
                    100.0 * (got.restitution / e - 1.0),
                    got.steps,
                    got.ledger_error
                );
                // the dashpot's work is booked with the half-step velocity:
                // too much by at most α ω Δt of the damped energy (1 − e²) E₀,
                // ω Δt = 0.01 × 2(√(1+α²) − α) at the largest overlap (10⁻⁵: what
                // Verlet leaves of its bounded energy error once the contact ends)
                let alpha = (5.0f64 / 6.0).sqrt() * damping_ratio(e);
                let omega_dt = 0.01 * 2.0 * ((1.0 + alpha * alpha).sqrt() - alpha);
                let bound = alpha * omega_dt * (1.0 - e * e);
                assert!(
                    got.ledger_error > -1e-5 && got.ledger_error < bound + 1e-5,
                    "ledger {} above {bound}",
                    got.ledger_error
                );
                // tolerance: 2 % of e (issue 12)
                assert!(
                    (got.restitution - e).abs() < 0.02 * e,
                    "e = {e}: {}",
                    got.restitution
                );
            }
        }
    })
}

/// RK4 on the dimensionless Hertz–Tsuji impact ξ'' = −ξ^{3/2} − √5 β ξ^{1/4} ξ',
/// ξ(0) = 0, ξ'(0) = 1: restitution −ξ'(end) and duration, the end
/// interpolated where ξ returns to 0.
fn dimensionless_impact(beta: f64, h: f64) -> (f64, f64) {
    let g = 5.0f64.sqrt() * beta;
    let acc = |x: f64, v: f64| {
        let x = x.max(0.0);
        -x.powf(1.5) - g * x.powf(0.25) * v
    };
    let (mut x, mut v, mut t) = (0.0f64, 1.0f64, 0.0);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        t += h;
        if xn < 0.0 && t > 10.0 * h {
            let f = x / (x - xn);
            return (-(v + f * (vn - v)), t - h + f * h);
        }
        (x, v) = (xn, vn);
    }
}

#[test]
fn the_damping_map_is_the_solved_dimensionless_impact() {
    // e → β(e) → the impact solved once, in the units δ_0 and δ_0/v: it
    // rebounds with e (the map is exact for the force not clipped)
    for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.99] {
        let (got, duration) = dimensionless_impact(damping_ratio(e), 1e-4);
        eprintln!("e = {e}: {got:.7}, duration {duration:.5}");
        // tolerance: RK4 at h = 10⁻⁴ near the ξ^{1/4} singularity, measured ~10⁻⁶
        assert!((got - e).abs() < 1e-5, "e = {e}: {got}");
    }
    // e = 1: t_c v/δ_0 = 2.9432 (5/4)^{2/5} (the Hertz duration in these units)
    let (got, duration) = dimensionless_impact(0.0, 1e-4);
    assert!((got - 1.0).abs() < 1e-6);
    assert!(
        (duration - 2.94320 * 1.25f64.powf(0.4)).abs() < 1e-4,
        "{duration}"
    );
}

#[test]
fn the_critical_step_is_the_hertz_stiffness_at_the_impact_speed() {
    let (m, r, e) = pair_constants();
    for (v, given) in [(1.0, None), (3.0, Some(3.0))] {
        let mut s = head_on(0.5, 1.0, 0.5);
        s.impact_speed = given;
        let solver = MechanicalSolver::new(&s).unwrap();
        let c = solver.critical_step();
        let overlap = (15.0 * m * v * v / (16.0 * e * r.sqrt())).powf(0.4);
        let k = 2.0 * e * (r * overlap).sqrt();
        let alpha = (5.0f64 / 6.0).sqrt() * damping_ratio(0.5);
        let expected = 2.0 * (m / k).sqrt() * ((1.0 + alpha * alpha).sqrt() - alpha);
        eprintln!("{}", c.reason);
        // tolerance: round-off
        assert!(
            (c.step - expected).abs() < 1e-12 * expected,
            "{} vs {expected}",
            c.step
        );
        let source = if given.is_some() {
            "time.impact_speed".to_string()
        } else {
            "initial and driver speeds".to_string()
        };
        assert!(
            c.reason.contains(&format!("v = {v:e} ({source}")),
            "{}",
            c.reason
        );
        assert!(
            c.reason.starts_with("contact normal spring"),
            "{}",
            c.reason
        );
    }
    // nothing moves and no gravity: the speed must be given
    let mut s = head_on(0.5, 0.0, 0.5);
    s.impact_speed = None;
    let err = MechanicalSolver::new(&s).unwrap_err();
    assert_eq!(err.key(), "time.impact_speed");
    assert!(
        err.to_string().contains("give [time] impact_speed"),
        "{err}"
    );
}

/// A sphere of a rigid group pressed onto a fixed one by `overlap` and
/// dragged along x at `speed`.
fn dragged(friction: f64, overlap: f64, speed: f64) -> MechanicalSetup {
    let mut bottom = particle(Vec3::zeros(), Vec3::zeros(), R);
    bottom.group = 1;
    let mut top = particle(Vec3::new(0.0, 0.0, 2.0 * R - overlap), Vec3::zeros(), R);
    top.group = 2;
    let mut s = setup(
        Dimension::Three,
        vec![material(RHO, hertz(1.0, friction))],
        vec![bottom, top],
        0.5,
    );
    s.groups.push(GroupSpec {
        name: "base".into(),
        motion: Motion::Fixed,
        ramp: Default::default(),
        rotation: Default::default(),
        centre: None,
    });
    s.groups.push(GroupSpec {
        name: "slider".into(),
        motion: Motion::Velocity(Vec3::new(speed, 0.0, 0.0)),
        ramp: Default::default(),
        rotation: Default::default(),
        centre: None,
    });
    s.skin = 0.1 * R;
    s
}

#[test]
fn friction_sticks_with_the_mindlin_stiffness_then_slips_at_mu_fn() {
    serial(|| {
        let (mu, overlap, speed) = (0.3, 1.0e-6, 1.0e-3);
        let mut m = MechanicalSolver::new(&dragged(mu, overlap, speed)).unwrap();
        m.step();
        let g_star = E / (4.0 * (2.0 - NU) * (1.0 + NU));
        let e_star = E / (2.0 * (1.0 - NU * NU));
        // slip starts once 8 G* a u = μ (4/3) E* a δ: u_s = μ E* δ / (6 G*)
        let slip = mu * e_star * overlap / (6.0 * g_star);
        let (mut stuck, mut slid) = (0, 0);
        let mut previous: Option<(f64, f64)> = None;
        while m.time() * speed < 3.0 * overlap {
            m.step();
            let p = m.particles();
            let (top, bottom) = (index(&m, 1), index(&m, 0));
            let d = p.position[top] - p.position[bottom];
            let n = d / d.norm();
            let f = m.group_force(2);
            let f_n = f.dot(&n);
            let f_t = (f - n * f_n).norm();
            let delta = 2.0 * R - d.norm();
            let a = (0.5 * R * delta).sqrt();
            let u = p.position[top].x;
            // tolerance: round-off
            assert!(
                (f_n - 4.0 / 3.0 * e_star * a * delta).abs() < 1e-9 * f_n,
                "{f_n}"
            );
            if u < 0.8 * slip {
                // sticking: the spring stiffens by S_t = 8 G* a per unit of
                // the slider's displacement (tolerance 0.1 %: a changes by
                // ~10⁻⁶ over the run, the tangent plane turns by u/2R)
                if let Some((f0, u0)) = previous {
                    let slope = (f_t - f0) / (u - u0);
                    let s_t = 8.0 * g_star * a;
                    assert!((slope - s_t).abs() < 1e-3 * s_t, "stick: {slope} vs {s_t}");
                    stuck += 1;
                }
                previous = Some((f_t, u));
            } else if u > 2.0 * slip {
                slid += 1;
                // tolerance: round-off
                assert!(
                    (f_t - mu * f_n).abs() < 1e-9 * f_n,
                    "slip: {f_t} vs {}",
                    mu * f_n
                );
            }
        }
        eprintln!("{stuck} steps stuck, {slid} slipping");
        assert!(stuck > 10 && slid > 10);
        assert!(m.energies().dissipated.friction > 0.0);
    })
}

#[test]
fn a_2d_scene_and_a_scene_of_two_models_are_refused() {
    let mut s = head_on(0.9, 1.0, 0.1);
    s.dimension = Dimension::Two;
    for p in &mut s.particles {
        p.position.y = 0.0;
    }
    let err = MechanicalSolver::new(&s).unwrap_err();
    eprintln!("{err}");
    assert_eq!(err.key(), "material[0].contact_model");
    assert!(
        err.to_string()
            .contains("\"hertz_mindlin\" is a law of 3D spheres"),
        "{err}"
    );

    let mut s = head_on(0.9, 1.0, 0.1);
    s.materials[0].name = "steel".into();
    let mut rubber = material(1100.0, contact(1.0e4, 0.1));
    rubber.name = "rubber".into();
    s.materials.push(rubber);
    s.particles[1].material = 1;
    let err = MechanicalSolver::new(&s).unwrap_err();
    eprintln!("{err}");
    assert_eq!(err.key(), "material[1].contact_model");
    let text = err.to_string();
    assert!(
        text.contains("material \"rubber\" has contact_model \"linear\"")
            && text.contains("material \"steel\" has \"hertz_mindlin\""),
        "{text}"
    );
    // the restitution's limit, keyed
    let mut s = head_on(0.9, 1.0, 0.1);
    s.materials[0].contact = hertz(1.5, 0.0);
    let err = MechanicalSolver::new(&s).unwrap_err();
    assert_eq!(err.key(), "material[0].restitution");
    assert!(err.to_string().contains("(0, 1], got 1.5"), "{err}");
}
