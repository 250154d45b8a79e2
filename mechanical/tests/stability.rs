//! Issue 7: stability at the extremes. Contact stiffness over six decades
//! and a stiffness ratio of 10⁶ (with a mass ratio of 10³) in one scene at
//! 0.9 Δt_c; refusal above Δt_c; energy at α = 0 against velocity Verlet's
//! Δt² law; α → 1 without overshoot; a radius ratio of 100; scale invariance
//! from 10⁻⁹ to 10³; a long run without drift.
//!
//! Velocity Verlet on a harmonic two-body contact of frequency ω conserves
//! ½Mv² + ½Kδ²(1 − x) on the steps, x = (ωΔt/2)² (x = 0.81 fraction² at α = 0).
//! Hence, whatever the phase of the steps against the contact, the
//! restitution lies in [√(1 − x), 1/√(1 − x)] and the energy on the steps in
//! [(1 − x), 1/(1 − x)] E₀; a sustained oscillation's energy error peaks at
//! x/(1 − x) E₀.

mod common;
use common::*;
use grit_mechanical::setup::{
    Dimension, MechanicalSetup, Motion, ParticleSpec, RuptureSpec, TimeStep,
};
use grit_mechanical::{MechanicalSolver, SetupError, Vec3};

const R: f64 = 1.0;

/// x = (ωΔt/2)².
fn verlet_x(omega_dt: f64) -> f64 {
    0.25 * omega_dt * omega_dt
}

/// Two unit spheres (ρ = 1, stiffness `k`, damping `alpha`) closing head-on at
/// `v` (negative: moving apart) with surface gap `gap`.
fn head_on(dim: Dimension, k: f64, alpha: f64, v: f64, gap: f64, fraction: f64) -> MechanicalSetup {
    let pair = approaching(Vec3::zeros(), (R, 0, 0.5 * v), (R, 0, -0.5 * v), gap);
    setup(
        dim,
        vec![material(1.0, contact(k, alpha))],
        pair.to_vec(),
        fraction,
    )
}

/// K = 10⁴ for two unit spheres: their mass, ω = √(K/(m/2)), and the closing
/// speed 0.01 R ω (deepest overlap 0.01 R at α = 0).
fn unit_pair() -> (f64, f64, f64, f64) {
    let k = 1.0e4;
    let mass = mass_of(Dimension::Three, 1.0, R);
    let omega = (k / (0.5 * mass)).sqrt();
    (k, mass, omega, 0.01 * R * omega)
}

/// Steps until every pair of `pairs` has touched and its gap exceeds its
/// `clear` again (or `max_steps`); returns each pair's course and the
/// smallest and largest energy balance over the run / its initial value.
fn run_pairs(
    m: &mut MechanicalSolver,
    pairs: &[(usize, usize)],
    clear: &[f64],
    max_steps: u64,
) -> (Vec<PairCourse>, f64, f64) {
    let e0 = m.energies().balance();
    let (mut lo, mut hi) = (1.0f64, 1.0f64);
    let mut courses = vec![PairCourse::default(); pairs.len()];
    for _ in 0..max_steps {
        m.step();
        let e = m.energies().balance() / e0;
        lo = lo.min(e);
        hi = hi.max(e);
        for (c, &(a, b)) in courses.iter_mut().zip(pairs) {
            c.record(m, a, b);
        }
        if courses
            .iter()
            .zip(clear)
            .all(|(c, &clear)| c.episodes > 0 && c.gap > clear)
        {
            break;
        }
    }
    (courses, lo, hi)
}

/// Asserts the refusal of an absolute step 1.0001 × Δt_c, with the limit and
/// its reason in the message.
fn assert_refused_above_critical(s: &MechanicalSetup, critical: f64, reason: &str) {
    let step = 1.0001 * critical;
    let err = MechanicalSolver::new(&MechanicalSetup {
        time_step: TimeStep::Absolute(step),
        ..s.clone()
    })
    .unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, SetupError::StepAboveCritical { .. }),
        "{err:?}"
    );
    assert_eq!(err.key(), "time.step");
    assert!(
        message.contains(&format!("Δt = {step:e}"))
            && message.contains(&format!("Δt_c = {critical:e}"))
            && message.contains(reason),
        "{message}"
    );
}

#[test]
fn contact_stiffness_over_six_decades_gives_one_dimensionless_collision() {
    // K = 1 … 10⁶, R = 1, ρ = 1 (3D); closing speed 0.01 R ω (deepest overlap
    // 0.01 R) and gap 0.1 R: the same scene in the time unit 1/ω. At 0.9 and
    // 0.2 Δt_c the restitution, the largest E/E₀, the deepest overlap / R and
    // the step count must be the same at every K (tolerance 10⁻¹⁰ relative),
    // within Verlet's bounds, and a step above Δt_c is refused at every K.
    serial(|| {
        let mass = mass_of(Dimension::Three, 1.0, R);
        for fraction in [0.9, 0.2] {
            let mut results: Vec<(f64, f64, f64, u64)> = Vec::new();
            for e in 0..=6 {
                let k = 10f64.powi(e);
                let omega = (k / (0.5 * mass)).sqrt();
                let v = 0.01 * R * omega;
                let s = head_on(Dimension::Three, k, 0.0, v, 0.1 * R, fraction);
                let mut m = MechanicalSolver::new(&s).unwrap();
                let critical = m.critical_step().step;
                assert!(
                    (critical * omega - 2.0).abs() < 1e-12,
                    "Δt_c ω = {}",
                    critical * omega
                );
                assert_refused_above_critical(&s, critical, &format!("K_eff = {k:e}"));
                let (c, _, hi) = run_pairs(&mut m, &[(0, 1)], &[0.1 * R], 100_000);
                assert_eq!(c[0].episodes, 1);
                results.push((c[0].rate / v, hi, c[0].max_overlap / R, m.steps()));
            }
            let (e0, h0, d0, n0) = results[0];
            let spread = results
                .iter()
                .map(|r| {
                    ((r.0 - e0) / e0)
                        .abs()
                        .max(((r.1 - h0) / h0).abs())
                        .max(((r.2 - d0) / d0).abs())
                })
                .fold(0.0, f64::max);
            let x = verlet_x(2.0 * fraction);
            println!(
                "K = 1 … 1e6 at {fraction} Δt_c: restitution {e0:.6} (Verlet bounds [{:.4}, {:.4}]), \
                 largest E/E₀ {h0:.6} (bound {:.4}), deepest overlap {d0:.5} R, {n0} steps; \
                 largest relative spread over K {spread:.1e}",
                (1.0 - x).sqrt(),
                1.0 / (1.0 - x).sqrt(),
                1.0 / (1.0 - x)
            );
            assert!(spread <= 1e-10, "the collision depends on K: {results:?}");
            assert!(results.iter().all(|r| r.3 == n0), "{results:?}");
            assert!(e0 > (1.0 - x).sqrt() - 1e-9 && e0 < 1.0 / (1.0 - x).sqrt() + 1e-9);
            assert!(h0 < (1.0 + 1e-9) / (1.0 - x));
        }
    })
}

#[test]
fn a_million_in_stiffness_and_a_thousand_in_mass_in_one_scene_at_nine_tenths_of_the_critical_step()
{
    // Material 0 stiff (K = 10⁶), 1 soft (K = 1), ρ = 1; radii 0.1 (light)
    // and 1 (heavy): m_heavy / m_light = 10³. Seven head-on pairs far apart, every
    // pairing; `a` moves at 0.01 r_min ω_p towards `b` at rest (gap 0.005 r_min).
    // Δt_c = 2√((m_light/2)/K_max) must be the worst pair's limit (the two light
    // stiff particles, ω_p Δt = 1.8 at 0.9 Δt_c) and conservative for every other:
    // each restitution within its own Verlet bounds, the energy within
    // [1 − x_max, 1/(1 − x_max)] E₀ (tolerance 10⁻⁹), the soft pairs' restitution
    // within 10⁻⁶ of 1.
    serial(|| {
        let (k_stiff, k_soft) = (1.0e6, 1.0);
        let (light, heavy) = (0.1, 1.0);
        // (r_a, material a, r_b, material b, b fixed)
        let specs = [
            (light, 0, light, 0, false),
            (light, 0, heavy, 0, false),
            (light, 0, heavy, 0, true),
            (heavy, 0, heavy, 0, false),
            (heavy, 0, heavy, 1, false),
            (heavy, 1, heavy, 1, false),
            (light, 1, light, 1, false),
        ];
        let stiffness = [k_stiff, k_soft];
        let mass = |r: f64| mass_of(Dimension::Three, 1.0, r);
        let mut particles = Vec::new();
        let mut expected = Vec::new();
        for (p, &(ra, ma, rb, mb, fixed)) in specs.iter().enumerate() {
            let (ka, kb) = (stiffness[ma], stiffness[mb]);
            let k = 2.0 * ka * kb / (ka + kb);
            let m_eq = if fixed {
                mass(ra)
            } else {
                mass(ra) * mass(rb) / (mass(ra) + mass(rb))
            };
            let omega = (k / m_eq).sqrt();
            let r_min = ra.min(rb);
            let v = 0.01 * r_min * omega;
            let mut pair = approaching(
                Vec3::new(0.0, 0.0, 5.0 * p as f64),
                (ra, ma, v),
                (rb, mb, 0.0),
                0.005 * r_min,
            );
            if fixed {
                pair[1].group = 1;
            }
            particles.extend(pair);
            expected.push((omega, v, r_min));
        }
        let mut s = setup(
            Dimension::Three,
            vec![
                material(1.0, contact(k_stiff, 0.0)),
                material(1.0, contact(k_soft, 0.0)),
            ],
            particles,
            0.9,
        );
        s.groups.push(group("wall", Motion::Fixed));
        s.skin = 0.1 * light;
        let mut m = MechanicalSolver::new(&s).unwrap();
        let dt = m.time_step();
        let critical = m.critical_step().step;
        let bound = 2.0 * (0.5 * mass(light) / k_stiff).sqrt();
        assert!(
            (critical - bound).abs() < 1e-12 * bound,
            "{critical} vs {bound}"
        );
        assert_refused_above_critical(&s, critical, "contact normal spring: K_eff = 1e6");
        let pairs: Vec<(usize, usize)> = (0..specs.len()).map(|p| (2 * p, 2 * p + 1)).collect();
        let clear: Vec<f64> = expected.iter().map(|e| 0.005 * e.2).collect();
        let (courses, lo, hi) = run_pairs(&mut m, &pairs, &clear, 200_000);
        let x_max = expected
            .iter()
            .map(|e| verlet_x(e.0 * dt))
            .fold(0.0, f64::max);
        println!(
            "Δt = 0.9 Δt_c = {dt:.3e}, {} steps; E/E₀ in [{lo:.6}, {hi:.6}] (bounds [{:.4}, {:.4}])",
            m.steps(),
            1.0 - x_max,
            1.0 / (1.0 - x_max)
        );
        for (p, (c, &(omega, v, _))) in courses.iter().zip(&expected).enumerate() {
            let x = verlet_x(omega * dt);
            let e = c.rate / v;
            let (e_lo, e_hi) = ((1.0 - x).sqrt(), 1.0 / (1.0 - x).sqrt());
            println!(
                "pair {p} {:?}: ω Δt = {:.3e}, restitution {e:.9} (bounds [{e_lo:.9}, {e_hi:.9}]), {} contact(s)",
                specs[p],
                omega * dt,
                c.episodes
            );
            assert_eq!(c.episodes, 1, "pair {p}");
            assert!(
                omega * dt < 2.0 && e > e_lo - 1e-9 && e < e_hi + 1e-9,
                "pair {p}: e = {e}"
            );
            if specs[p].1 == 1 && specs[p].3 == 1 {
                assert!((e - 1.0).abs() < 1e-6, "soft pair {p}: e = {e}");
            }
        }
        assert!(lo > 1.0 - x_max - 1e-9 && hi < (1.0 + 1e-9) / (1.0 - x_max));
    })
}

/// Two particles of solid 0 joined by one joint (surface gap 0.01 R, below the
/// tolerance 0.05), moving apart at closing speed −v: a harmonic oscillator of
/// the joint's normal spring alone (amplitude v/ω < the gap: the contact stays open).
fn bonded_pair(dim: Dimension, k: f64, v: f64, fraction: f64) -> MechanicalSetup {
    let mut s = head_on(dim, k, 0.0, -v, 0.01 * R, fraction);
    for p in &mut s.particles {
        p.solid = Some(0);
    }
    s.solids
        .push(solid(bond_law(k, 0.0, RuptureSpec::Unbreakable), 0.05));
    s
}

/// Largest |E − E₀| / E₀ over `steps` steps.
fn worst_energy_error(m: &mut MechanicalSolver, steps: u64) -> f64 {
    let e0 = m.energies().balance();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        m.step();
        worst = worst.max((m.energies().balance() / e0 - 1.0).abs());
    }
    worst
}

#[test]
fn energy_error_at_alpha_zero_shrinks_as_the_step_squared() {
    // A head-on collision (K = 10⁴, closing speed 0.01 R ω, through the whole
    // contact) and a bonded oscillator (30 periods), at 0.2, 0.1, 0.05 Δt_c
    // (collision ω Δt = 0.4, 0.2, 0.1, x = 0.04, 0.01, 0.0025; the joint alone
    // at 1/√2 of that, Δt_c counting joint and contact in parallel). Verlet's error peaks at
    // x/(1 − x) E₀: asserted within [0.99, 1 + 10⁻⁶] × that for the oscillator
    // (many periods sample the peak) and [0.95, 1 + 10⁻⁶] × for the single
    // collision (a few dozen steps sample it); each halving of Δt divides
    // the oscillator's error by 4(1 − x_fine)/(1 − x_coarse) within 0.5 %, the
    // collision's by 4 within 5 %.
    serial(|| {
        let (k, _, omega, v) = unit_pair();
        let mut rows = Vec::new();
        for fraction in [0.2, 0.1, 0.05] {
            let x = verlet_x(2.0 * fraction);
            let predicted = x / (1.0 - x);
            let s = head_on(Dimension::Three, k, 0.0, v, 0.02 * R, fraction);
            let mut m = MechanicalSolver::new(&s).unwrap();
            let (_, lo, hi) = run_pairs(&mut m, &[(0, 1)], &[0.02 * R], 100_000);
            let collision = (1.0 - lo).max(hi - 1.0);
            let mut m = MechanicalSolver::new(&bonded_pair(Dimension::Three, k, 0.4 * v, fraction))
                .unwrap();
            assert_eq!(m.bond_count(), 1);
            // Δt_c counts the joint and the contact in parallel (2K): here the
            // joint alone oscillates, at ω Δt = 2 fraction / √2
            let xb = verlet_x(omega * m.time_step());
            let predicted_bond = xb / (1.0 - xb);
            let period = 2.0 * std::f64::consts::PI / omega;
            let steps = (30.0 * period / m.time_step()) as u64;
            let oscillator = worst_energy_error(&mut m, steps);
            assert_eq!(m.contact_count(), 0, "the contact closed");
            println!(
                "{fraction} Δt_c: collision {collision:.4e} ({:.3} × x/(1−x) = {predicted:.4e}), \
                 bonded oscillator {oscillator:.4e} ({:.4} × x/(1−x) = {predicted_bond:.4e})",
                collision / predicted,
                oscillator / predicted_bond
            );
            assert!(
                oscillator <= (1.0 + 1e-6) * predicted_bond && oscillator >= 0.99 * predicted_bond
            );
            assert!(collision <= (1.0 + 1e-6) * predicted && collision >= 0.95 * predicted);
            rows.push((xb, collision, oscillator));
        }
        for w in rows.windows(2) {
            let ((xc, cc, oc), (xf, cf, of)) = (w[0], w[1]);
            let expected = 4.0 * (1.0 - xf) / (1.0 - xc);
            println!(
                "halving Δt: oscillator error ÷ {:.4} (predicted {expected:.4}), collision ÷ {:.3}",
                oc / of,
                cc / cf
            );
            assert!((oc / of / expected - 1.0).abs() < 0.005);
            assert!((cc / cf / 4.0 - 1.0).abs() < 0.05);
        }
    })
}

#[test]
fn strong_damping_has_no_overshoot_and_the_analytic_restitution() {
    // α = 0.9, 0.95, 0.99 (e = exp(−απ/√(1−α²)) = 1.5·10⁻³, 7.1·10⁻⁵,
    // 2.7·10⁻¹⁰) at 0.9, 0.5, 0.1, 0.01, 0.001 Δt_c, for three contact times:
    // * one contact, whose overlap rises to one maximum and falls (no overshoot);
    // * no negative restitution: the final separation rate is ≥ 0 and, once the
    //   pair has separated, it never approaches again (or it stays in contact);
    // * at 0.001 Δt_c the restitution matches e within 5 % of e + 10⁻⁹;
    // * the ledger books the damping with the half-step velocity: its excess is
    //   first order, balance/E₀ − 1 = α ω Δt within 5 % at 0.01 and 0.001 Δt_c;
    // * near Δt_c the scheme's damping all but vanishes: at 0.9 Δt_c the pair
    //   rebounds with e > 0.9 (measured 0.98–1.005): stable, but strong
    //   damping needs a small step fraction to be accurate (docs/mechanics.md).
    serial(|| {
        let (k, mass, omega, v) = unit_pair();
        let e0 = 0.25 * mass * v * v;
        for alpha in [0.9, 0.95, 0.99] {
            let analytic = (-alpha * std::f64::consts::PI / (1.0f64 - alpha * alpha).sqrt()).exp();
            let contact_time = std::f64::consts::PI / (omega * (1.0f64 - alpha * alpha).sqrt());
            let mut line = Vec::new();
            for fraction in [0.9, 0.5, 0.1, 0.01, 0.001] {
                let s = head_on(Dimension::Three, k, alpha, v, 0.001 * R, fraction);
                let mut m = MechanicalSolver::new(&s).unwrap();
                let steps = (3.0 * contact_time / m.time_step()) as u64 + 10;
                let mut c = PairCourse::default();
                let (mut separated, mut came_back) = (false, false);
                for _ in 0..steps {
                    m.step();
                    c.record(&m, 0, 1);
                    separated |= c.episodes > 0 && c.gap >= 0.0;
                    came_back |= separated && c.rate < 0.0;
                }
                let e = c.rate / v;
                let excess = m.energies().balance() / e0 - 1.0;
                let omega_dt = omega * m.time_step();
                line.push(format!(
                    "{fraction}: e = {e:.3e}{}, balance/E₀ − 1 = {excess:.3e} (α ω Δt = {:.3e})",
                    if separated { "" } else { " (in contact)" },
                    alpha * omega_dt
                ));
                let at = format!("α = {alpha} at {fraction} Δt_c");
                assert_eq!(c.episodes, 1, "{at}: a second contact");
                assert_eq!(c.overlap_maxima, 1, "{at}: the overlap oscillated");
                assert!(c.rate >= 0.0 && !came_back, "{at}: negative restitution");
                if fraction <= 0.01 {
                    assert!(
                        (excess / (alpha * omega_dt) - 1.0).abs() < 0.05,
                        "{at}: balance excess {excess:e}"
                    );
                }
                if fraction == 0.001 {
                    assert!(
                        (e - analytic).abs() < 0.05 * analytic + 1e-9,
                        "{at}: e = {e}, analytic {analytic}"
                    );
                }
                if fraction == 0.9 {
                    assert!(e > 0.9, "{at}: e = {e}");
                }
            }
            println!("α = {alpha} (e = {analytic:.3e}): {}", line.join("; "));
        }
    })
}

/// Pairs (i < j, by index) whose spheres overlap, by brute force, and pairs
/// within R_i + R_j + `reach`.
fn brute_force_pairs(m: &MechanicalSolver, reach: f64) -> (usize, usize) {
    let p = m.particles();
    let (mut touching, mut near) = (0, 0);
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = (p.position[j] - p.position[i]).norm();
            let r = p.radius[i] + p.radius[j];
            touching += (d < r) as usize;
            near += (d < r + reach) as usize;
        }
    }
    (touching, near)
}

#[test]
fn radius_ratio_of_a_hundred_in_one_scene() {
    // A free sphere of radius 100 and 120 of radius 1 (ρ = 1, K = 10⁴, α = 0):
    // along 60 directions, an inner small sphere 0.5 from its surface and an
    // outer one 0.5 behind it, both moving in at v = 0.02 ω r. Each inner one
    // bounces off the big one, meets the outer one, bounces again: every small
    // sphere ends moving out. Asserted: at every step the solver's contact
    // count equals the brute-force count of overlapping pairs (the cells, 200
    // small radii wide, miss nothing); the listed pairs never exceed the
    // brute-force pairs within R_i + R_j + 2 skin, and the arrays stay within
    // 512 B per particle and listed pair; every small sphere ends moving out at
    // > 0.5 v; E/E₀ within [1 − x, 1/(1 − x)] for the fastest pair
    // (x = (ω_ss Δt/2)², tolerance 10⁻⁹).
    serial(|| {
        let (big, small, k) = (100.0, 1.0, 1.0e4);
        let m_small = mass_of(Dimension::Three, 1.0, small);
        let omega = (k / m_small).sqrt();
        let v = 0.02 * small * omega;
        let mut particles = vec![particle(Vec3::zeros(), Vec3::zeros(), big)];
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let directions = 60;
        for d in 0..directions {
            let z = 1.0 - 2.0 * (d as f64 + 0.5) / directions as f64;
            let (s, phi) = ((1.0 - z * z).sqrt(), golden * d as f64);
            let u = Vec3::new(s * phi.cos(), s * phi.sin(), z);
            for offset in [0.5, 3.0] {
                particles.push(particle(u * (big + small + offset), -u * v, small));
            }
        }
        let mut s = setup(
            Dimension::Three,
            vec![material(1.0, contact(k, 0.0))],
            particles,
            0.2,
        );
        s.skin = 0.1 * small;
        let mut m = MechanicalSolver::new(&s).unwrap();
        let x = verlet_x(std::f64::consts::SQRT_2 * omega * m.time_step());
        let e0 = m.energies().balance();
        let (mut lo, mut hi) = (1.0f64, 1.0f64);
        let (mut most_contacts, mut most_pairs, mut most_bytes) = (0, 0, 0);
        for _ in 0..3000 {
            m.step();
            let e = m.energies().balance() / e0;
            lo = lo.min(e);
            hi = hi.max(e);
            let (touching, near) = brute_force_pairs(&m, 2.0 * s.skin);
            assert_eq!(m.contact_count(), touching, "step {}", m.steps());
            let listed = m.neighbours().pairs.len();
            assert!(listed <= near, "{listed} listed pairs, {near} within reach");
            let bytes = m.memory_bytes();
            assert!(bytes <= 512 * (m.particles().len() + listed), "{bytes} B");
            most_contacts = most_contacts.max(touching);
            most_pairs = most_pairs.max(listed);
            most_bytes = most_bytes.max(bytes);
        }
        let p = m.particles();
        let centre = p.position[index(&m, 0)];
        let slowest = (1..p.len())
            .map(|id| {
                let i = index(&m, id);
                let u = (p.position[i] - centre).normalize();
                (p.velocity[i] - p.velocity[index(&m, 0)]).dot(&u) / v
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "radius ratio 100: {} builds, up to {most_contacts} contacts and {most_pairs} listed pairs, \
             {most_bytes} B; slowest outward speed {slowest:.3} v; E/E₀ in [{lo:.6}, {hi:.6}] \
             (bounds [{:.4}, {:.4}])",
            m.neighbours().builds,
            1.0 - x,
            1.0 / (1.0 - x)
        );
        assert!(most_contacts >= directions, "the collisions did not happen");
        assert!(
            slowest > 0.5,
            "a small sphere is still moving in: {slowest} v"
        );
        assert!(lo > 1.0 - x - 1e-9 && hi < (1.0 + 1e-9) / (1.0 - x));
    })
}

/// The scene of `scale_invariance…` at length unit `l` (time unit √l, density
/// 1: mass unit l³, stiffness l², force l³, energy l⁴, gravity 9.81 in every
/// unit): a fixed floor of three spheres, two free spheres thrown at it with
/// spin, and a bonded pair falling on it (joint yield force 0.002 K R, so that
/// the impact may break it); K = 10⁵ l², α = 0.3, adhesion 0.02 K R, μ = 0.5.
fn scaled_scene(l: f64) -> MechanicalSetup {
    let t = l.sqrt();
    let (k, r) = (1.0e5 * l * l, l);
    let params = grit_mechanical::setup::ContactParams {
        adhesion: 0.02 * k * r,
        friction: 0.5,
        ..contact(k, 0.3)
    };
    let at = |x: f64, y: f64, z: f64| Vec3::new(x, y, z) * l;
    let speed = |x: f64, y: f64, z: f64| Vec3::new(x, y, z) * (l / t);
    let mut particles = Vec::new();
    for x in [-2.2, 0.0, 2.2] {
        let mut p = particle(at(x, 0.0, 0.0), Vec3::zeros(), 1.1 * r);
        p.group = 1;
        particles.push(p);
    }
    let mut a = particle(at(-0.3, 0.0, 2.4), speed(0.5, 0.0, -1.0), 0.9 * r);
    a.angular_velocity = Vec3::new(0.0, 2.0, 0.0) / t;
    let mut b = particle(at(1.4, 0.3, 2.5), speed(-0.4, 0.1, -0.8), 1.0 * r);
    b.angular_velocity = Vec3::new(1.0, 0.0, -1.0) / t;
    particles.extend([a, b]);
    particles.extend([4.6, 6.62].map(|z| ParticleSpec {
        solid: Some(0),
        ..particle(at(1.0, -0.2, z), speed(0.0, 0.0, -2.0), r)
    }));
    let mut s = setup(
        Dimension::Three,
        vec![material(1.0, params)],
        particles,
        0.2,
    );
    s.groups.push(group("floor", Motion::Fixed));
    s.gravity = Vec3::new(0.0, 0.0, -9.81);
    s.skin = 0.1 * r;
    s.solids.push(solid(
        bond_law(
            k,
            0.3,
            RuptureSpec::Equivalent {
                yield_force: 0.002 * k * r,
            },
        ),
        0.05,
    ));
    s
}

/// Positions / L, velocities / V, spins × T in id order, and the energies / E
/// (`energy_terms`), after
/// `steps` steps at length unit `l`; with the contact and broken-joint counts.
fn scaled_run(l: f64, steps: u64) -> (Vec<f64>, Vec<f64>, (usize, u64)) {
    let t = l.sqrt();
    let mut m = MechanicalSolver::new(&scaled_scene(l)).unwrap();
    for _ in 0..steps {
        m.step();
    }
    let p = m.particles();
    let mut state = Vec::new();
    for id in 0..p.len() {
        let i = index(&m, id);
        state.extend((p.position[i] / l).iter());
        state.extend((p.velocity[i] * (t / l)).iter());
        state.extend((p.angular_velocity[i] * t).iter());
    }
    state.push(m.time() / t);
    let counts = (m.contact_count(), m.broken_bonds());
    let scale = l.powi(4);
    let energies = energy_terms(&m.energies())
        .iter()
        .map(|x| x / scale)
        .collect();
    (state, energies, counts)
}

/// Largest |a − b| over the largest |b|.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let size = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()))
        / size
}

#[test]
fn scale_invariance_from_a_nanometre_to_a_kilometre() {
    // The scene at length units 10⁻⁹, 10⁻³, 1 and 10³ (time √L): after 4000
    // steps (impacts, friction, adhesion, spin, gravity, a joint) the
    // dimensionless state and energies must agree with the unit scene's within
    // 10⁻¹⁰ of their largest value, and the contact and broken-joint counts exactly.
    serial(|| {
        let steps = 4000;
        let (s1, e1, c1) = scaled_run(1.0, steps);
        println!(
            "unit scene after {steps} steps: {} contacts, {} broken joints, energies {e1:.4?}",
            c1.0, c1.1
        );
        for l in [1e-9, 1e-3, 1e3] {
            let (s, e, c) = scaled_run(l, steps);
            let (ds, de) = (relative_difference(&s, &s1), relative_difference(&e, &e1));
            println!("L = {l:e}: state differs by {ds:.1e}, energies by {de:.1e} (relative)");
            assert_eq!(c, c1, "L = {l:e}: counts");
            assert!(ds <= 1e-10 && de <= 1e-10, "L = {l:e}: {ds:e}, {de:e}");
        }
    })
}

/// The bonded pair of `energy_error…` at 0.1 Δt_c for `steps` steps: the
/// largest and the mean of (E − E₀)/E₀ over the first and the last `window`
/// steps, Verlet's predicted peak x/(1 − x), and the wall time (s).
fn long_run(steps: u64, window: u64) -> ([f64; 4], f64, f64) {
    let k = 1.0e4;
    let omega = (k / (0.5 * mass_of(Dimension::Two, 1.0, R))).sqrt();
    let mut m =
        MechanicalSolver::new(&bonded_pair(Dimension::Two, k, 0.004 * R * omega, 0.1)).unwrap();
    let x = verlet_x(omega * m.time_step());
    let e0 = m.energies().balance();
    let mut out = [0.0f64; 4];
    let start = std::time::Instant::now();
    for s in 0..steps {
        m.step();
        let err = m.energies().balance() / e0 - 1.0;
        let slot = if s < window {
            0
        } else if s >= steps - window {
            2
        } else {
            continue;
        };
        out[slot] = out[slot].max(err.abs());
        out[slot + 1] += err / window as f64;
    }
    let seconds = start.elapsed().as_secs_f64();
    assert_eq!(m.contact_count(), 0, "the contact closed");
    (out, x / (1.0 - x), seconds)
}

/// Asserts that the energy error of `long_run` has no secular growth: its
/// peaks over the first and the last window equal Verlet's x/(1 − x) within
/// 1 % and each other within 10⁻⁴, and its mean moved by less than 10⁻³ of the
/// peak (a window holds ~2250 periods of ~44.4 steps: its mean carries a
/// sampling error of that order, not a drift).
fn assert_no_drift(steps: u64, window: u64) {
    let ([first_max, first_mean, last_max, last_mean], predicted, seconds) =
        serial(|| long_run(steps, window));
    println!(
        "{steps} steps in {seconds:.1} s: |E − E₀|/E₀ peaks at {first_max:.6e} (first {window}) and \
         {last_max:.6e} (last {window}); predicted x/(1−x) = {predicted:.6e}; mean {first_mean:.3e} → \
         {last_mean:.3e}, moved by {:.1e} of the peak",
        (last_mean - first_mean).abs() / first_max
    );
    for peak in [first_max, last_max] {
        assert!(
            (peak / predicted - 1.0).abs() < 0.01 + 1e-9,
            "peak {peak:e}"
        );
    }
    assert!((last_max / first_max - 1.0).abs() < 1e-4);
    assert!((last_mean - first_mean).abs() < 1e-3 * first_max);
}

#[test]
fn ten_million_steps_without_energy_drift() {
    assert_no_drift(10_000_000, 1_000_000);
}

/// Three unit spheres in a row held in contact by adhesion γ = 0.01 K R (each
/// overlap at rest δ = γ/K), the fast mode excited: velocities (u/2, −u, u/2),
/// u = 0.002 R ω₃ (ω₃ = √(3K/m)), so the contacts never open while stable.
/// Returns the largest oscillation energy (E − E_rest) over `steps` steps / its
/// initial value, ω₃ Δt, and the contacts left at the end.
fn three_in_a_row(fraction: f64, steps: u64) -> (f64, f64, usize) {
    let (k, mass, _, _) = unit_pair();
    let gamma = 0.01 * k * R;
    let omega3 = (3.0 * k / mass).sqrt();
    let u = 0.002 * R * omega3;
    let spacing = 2.0 * R - gamma / k;
    let particles = [(-1.0, 0.5), (0.0, -1.0), (1.0, 0.5)]
        .map(|(x, v)| particle(Vec3::x() * (x * spacing), Vec3::x() * (v * u), R));
    let params = grit_mechanical::setup::ContactParams {
        adhesion: gamma,
        ..contact(k, 0.0)
    };
    let s = setup(
        Dimension::Three,
        vec![material(1.0, params)],
        particles.to_vec(),
        fraction,
    );
    let mut m = MechanicalSolver::new(&s).unwrap();
    let rest = 2.0 * (-gamma * gamma / (2.0 * k));
    let e0 = m.energies().balance() - rest;
    let mut hi: f64 = 1.0;
    for _ in 0..steps {
        m.step();
        hi = hi.max((m.energies().balance() - rest) / e0);
    }
    (hi, omega3 * m.time_step(), m.contact_count())
}

#[test]
fn the_critical_step_is_a_two_body_bound() {
    // A sphere between two others oscillates √(3/2) faster than a pair
    // (ω₃² = 3K/m against 2K/m): at 0.9 √(2/3) Δt_c (ω₃ Δt = 1.8) the row is
    // stable, its energy within 1/(1 − x) = 5.26 of the initial (tolerance
    // 10⁻⁶) over 10⁴ steps, both contacts closed; at 0.9 Δt_c (ω₃ Δt = 2.20
    // > 2) it is not: the energy grows (beyond 10 × E₀, twice the stable bound)
    // until the contacts tear open, within 200 steps.
    serial(|| {
        let (stable, wdt, closed) = three_in_a_row(0.9 * (2.0f64 / 3.0).sqrt(), 10_000);
        let x = verlet_x(wdt);
        let (unstable, wdt_fast, left) = three_in_a_row(0.9, 200);
        println!(
            "three in a row: ω₃ Δt = {wdt:.3}: largest E/E₀ {stable:.4} (bound {:.4}), {closed} contacts; \
             ω₃ Δt = {wdt_fast:.3}: E/E₀ reached {unstable:.1} in 200 steps, {left} contacts left",
            1.0 / (1.0 - x)
        );
        assert!((wdt - 1.8).abs() < 1e-12 && stable < (1.0 + 1e-6) / (1.0 - x));
        assert_eq!(closed, 2);
        assert!(wdt_fast > 2.0 && unstable > 10.0 && left < 2);
    })
}
