//! End-to-end tests of coupled runs (DESIGN.md §6 case 6 and issue 4): the
//! first law across the two units, convergence in the communication step,
//! output independent of the frame interval and thread count, and thermal
//! expansion through the master.

mod common;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("coupled", name)
}

/// Runs `text` as a scene; returns the trajectory path and the summary.
fn run(dir: &Path, name: &str, text: &str, threads: &str) -> (PathBuf, serde_json::Value) {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{name}.nc"));
    let summary = dir.join(format!("{name}.json"));
    let json = common::run_with_summary(&scene, &out, &summary, threads);
    (out, json)
}

/// Per-atom values of frame `frame` (negative: from the end).
fn frame_values(path: &Path, name: &str, frame: isize) -> Vec<f64> {
    let file = netcdf::open(path).unwrap();
    let frames = file.dimension("frame").unwrap().len() as isize;
    let f = if frame < 0 { frames + frame } else { frame } as usize;
    file.variable(name)
        .unwrap()
        .get_values::<f64, _>((f, ..))
        .unwrap()
}

/// Two dense layers of discs thrown at each other in a periodic box: damping
/// and friction turn their kinetic energy into heat; nothing leaves the box.
const ADIABATIC: &str = r#"
[domain]
dimension = 2
periodic = ["x", "z"]
lower = [0.0, 0.0, 0.0]
upper = [0.02, 0.0, 0.02]

[time]
step_fraction = 0.05

[stop]
steps = 6000

[output]
every = 600

[[material]]
name = "grain"
density = 2500.0
stiffness = 1.0e6
damping = 0.3
friction = 0.4

[[packing]]
material = "grain"
lower = [0.0, 0.0, 0.001]
upper = [0.02, 0.0, 0.008]
radius_min = 0.0006
radius_max = 0.0009
volume_fraction = 0.6
method = "dense"
seed = 3
velocity = [0.0, 0.0, 0.5]

[[packing]]
material = "grain"
lower = [0.0, 0.0, 0.011]
upper = [0.02, 0.0, 0.018]
radius_min = 0.0006
radius_max = 0.0009
volume_fraction = 0.6
method = "dense"
seed = 4
velocity = [0.0, 0.0, -0.5]

[thermal]
initial_temperature = 300.0

[[thermal.material]]
material = "grain"
conductivity = 1.0
specific_heat = 800.0

[coupling]
scheme = "SCHEME"
ratio = RATIO
"#;

#[test]
fn the_first_law_holds_across_the_units_for_n_1_10_100() {
    let dir = scratch("adiabatic");
    for scheme in ["sequential", "parallel"] {
        for n in [1, 10, 100] {
            let text = ADIABATIC
                .replace("SCHEME", scheme)
                .replace("RATIO", &n.to_string());
            let (out, s) = run(&dir, &format!("{scheme}-{n}"), &text, "2");
            let balance = common::values(&out, "coupled_energy_balance");
            let kinetic = common::values(&out, "kinetic_energy");
            let e0 = balance[0];
            assert!(
                (e0 - kinetic[0]).abs() <= 1e-12 * e0,
                "E0 is the kinetic energy"
            );
            let t = &s["thermal"];
            let stored = t["thermal_energy"].as_f64().unwrap();
            // most of the energy has become heat: the test is not vacuous
            assert!(
                stored > 0.5 * e0,
                "{scheme} n = {n}: stored {stored} of {e0}"
            );
            // kinetic + elastic + heat (+ heat in transit) is conserved exactly
            // as well as the mechanics alone conserves kinetic + elastic +
            // dissipated: the coupling adds nothing but round-off
            // (to the round-off of Σ C_i T_i, the number the heat is taken from)
            let content: f64 = frame_values(&out, "mass", 0).iter().sum::<f64>() * 800.0 * 300.0;
            let mechanical = common::values(&out, "energy_balance");
            for (f, (b, m)) in balance.iter().zip(&mechanical).enumerate() {
                assert!(
                    (b - m).abs() <= 1e-14 * content,
                    "{scheme} n = {n}, frame {f}: coupled balance {b} vs mechanical {m}"
                );
            }
            // and the mechanics' own error, O(Δt) from booking damping and
            // slip with half-step velocities (docs/mechanics.md), stays below
            // 1e-2 E0 at Δt = 0.05 Δt_c (measured: 6.8e-3)
            let worst = balance
                .iter()
                .map(|b| (b - e0).abs() / e0)
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-2,
                "{scheme} n = {n}: balance drifts by {worst:e} E0"
            );
            // the heat handed over equals the dissipation to round-off
            let handed = t["heat_handed_over"].as_f64().unwrap();
            let transit = t["heat_in_transit"].as_f64().unwrap();
            let dissipated = t["dissipated"].as_f64().unwrap();
            assert!(
                (handed + transit - dissipated).abs() <= 1e-12 * dissipated,
                "{scheme} n = {n}: handed {handed} + transit {transit} vs dissipated {dissipated}"
            );
            if scheme == "sequential" {
                assert_eq!(transit, 0.0);
            }
            // what the thermal unit stored is what it was handed, to round-off
            assert!(
                (stored - handed).abs() <= 1e-14 * content,
                "{scheme} n = {n}: stored {stored} vs handed {handed}"
            );
        }
    }
}

/// The small sliding contact with ratio n and frames every `every` steps;
/// with `expanding`, the third body's radii expand with temperature, so that
/// the mechanics feels the temperatures one communication step late.
fn sliding(n: u64, every: u64, expanding: bool) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml"),
    )
    .unwrap();
    let beta = if expanding { "1.0e-3" } else { "0.0" };
    text.replace("ratio = 10", &format!("ratio = {n}"))
        .replace("every = 1000", &format!("every = {every}"))
        .replace("expansion = 0.0", &format!("expansion = {beta}"))
}

fn l2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
        / (a.len() as f64).sqrt()
}

/// One-way coupled (the mechanics is the same for every n), the error against
/// n = 1 is the coupling's own: the heat of n steps released over one thermal
/// step, the conduction geometry of the step's end used for the whole step,
/// and backward Euler's error at h = n Δt. With two-way coupling the granular
/// flow is chaotic: a change of a radius by round-off ends in a different
/// packing, and the particle temperatures differ by ~1 K whatever n (measured:
/// 1.21, 1.23, 1.27 K for n = 10, 100, 1000) — see the bar below for a
/// two-way case.
#[test]
fn the_coupled_result_converges_as_n_goes_to_1() {
    let dir = scratch("converge");
    let mut temperature = Vec::new();
    let mut heat = Vec::new();
    for n in [1, 10, 100, 1000] {
        let (out, s) = run(&dir, &format!("n{n}"), &sliding(n, 1000, false), "2");
        temperature.push(frame_values(&out, "temperature", -1));
        heat.push(s["thermal"]["thermal_energy"].as_f64().unwrap());
    }
    let rise: f64 = temperature[0]
        .iter()
        .map(|t| t - 293.15)
        .fold(0.0, f64::max);
    assert!(rise > 1.0, "the scene must heat up: {rise} K");
    let errors: Vec<f64> = (1..4)
        .map(|k| l2(&temperature[k], &temperature[0]))
        .collect();
    let heat_errors: Vec<f64> = (1..4)
        .map(|k| (heat[k] - heat[0]).abs() / heat[0])
        .collect();
    eprintln!("temperature L2 error against n = 1 (K), n = 10, 100, 1000: {errors:?}");
    eprintln!("relative error of the stored heat: {heat_errors:?}");
    assert!(
        errors[0] < errors[1] && errors[1] < errors[2],
        "the error must fall with n: {errors:?}"
    );
    assert!(
        errors[0] < 0.05 * rise,
        "n = 10 within 5 % of the rise: {errors:?}"
    );
}

#[test]
fn frames_and_threads_do_not_change_a_coupled_result() {
    let dir = scratch("frames");
    let mut last = Vec::new();
    for (every, threads) in [(10, "1"), (100, "1"), (100, "3")] {
        let (out, _) = run(
            &dir,
            &format!("every{every}-{threads}"),
            &sliding(10, every, true),
            threads,
        );
        let file = netcdf::open(&out).unwrap();
        let frames = file.dimension("frame").unwrap().len();
        let coordinates = file
            .variable("coordinates")
            .unwrap()
            .get_values::<f64, _>((frames - 1, .., ..))
            .unwrap();
        last.push((coordinates, frame_values(&out, "temperature", -1)));
    }
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    for k in 1..3 {
        assert!(same(&last[0].0, &last[k].0), "coordinates differ (run {k})");
        assert!(
            same(&last[0].1, &last[k].1),
            "temperatures differ (run {k})"
        );
    }
}

/// One disc heated by an imposed power: ΔT = P t / C, and its radius follows
/// R = R⁰(1 + β ΔT) with the temperature of one communication step before.
const HEATED: &str = r#"
[domain]
dimension = 2

[time]
step_fraction = 0.1

[stop]
steps = 400

[output]
every = 20

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e6

[[group]]
name = "heater"
motion = "free"

[[particles]]
material = "steel"
group = "heater"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001

[thermal]
initial_temperature = 300.0

[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = 500.0
expansion = 1.0e-3

[[thermal.flux]]
group = "heater"
power = 5.0e4

[coupling]
ratio = 20
"#;

#[test]
fn a_heated_free_disc_grows_by_beta_delta_t_r() {
    let dir = scratch("heated");
    let (out, _) = run(&dir, "heated", HEATED, "1");
    let time = common::values(&out, "time");
    let file = netcdf::open(&out).unwrap();
    let frames = file.dimension("frame").unwrap().len();
    assert_eq!(frames, 21);
    let mass = frame_values(&out, "mass", 0)[0];
    let c = mass * 500.0;
    let r0 = 0.001;
    let mut largest = 0.0f64;
    for (f, &t_f) in time.iter().enumerate().skip(1) {
        let t = frame_values(&out, "temperature", f as isize)[0];
        let dt_expected = 5.0e4 * t_f / c;
        assert!(
            ((t - 300.0) - dt_expected).abs() <= 1e-9 * dt_expected,
            "frame {f}: ΔT = {} vs P t / C = {dt_expected}",
            t - 300.0
        );
        // the mechanics steps with the temperature of the step before
        let before = frame_values(&out, "temperature", f as isize - 1)[0];
        let r = frame_values(&out, "radius", f as isize)[0];
        let expected = r0 * (1.0 + 1.0e-3 * (before - 300.0));
        assert!(
            (r - expected).abs() <= 1e-14 * r0,
            "frame {f}: R = {r} vs R⁰(1 + βΔT) = {expected}"
        );
        largest = largest.max(r / r0 - 1.0);
    }
    assert!(largest > 1e-3, "the disc must grow noticeably: {largest}");
}

/// The hot bar of tests/data/hot_bar.toml with backward Euler, n mechanical
/// steps per communication step, 6000 steps, and thermal expansion on: the bar
/// lengthens, two-way coupled and smooth.
fn two_way_hot_bar(n: u64) -> String {
    let text = common::hot_bar("backward_euler");
    for key in ["ratio = 1000", "steps = 4000", "expansion = 0.0"] {
        assert_eq!(text.matches(key).count(), 1, "{key} moved in the hot bar");
    }
    text.replace("ratio = 1000", &format!("ratio = {n}"))
        .replace("steps = 4000", "steps = 6000")
        .replace("expansion = 0.0", "expansion = 1.0e-3")
}

#[test]
fn a_two_way_coupled_bar_converges_as_n_goes_to_1() {
    let dir = scratch("bar");
    let mut end = Vec::new();
    for n in [1, 10, 100, 1000] {
        let (out, _) = run(&dir, &format!("bar{n}"), &two_way_hot_bar(n), "1");
        let file = netcdf::open(&out).unwrap();
        let frames = file.dimension("frame").unwrap().len();
        let x = file
            .variable("coordinates")
            .unwrap()
            .get_values::<f64, _>((frames - 1, 19, 0))
            .unwrap()[0];
        end.push(x);
    }
    // the free end has moved out by thermal expansion
    let lengthening = end[0] - 0.039;
    assert!(lengthening > 1e-6, "the bar must lengthen: {lengthening:e}");
    let errors: Vec<f64> = (1..4)
        .map(|k| (end[k] - end[0]).abs() / lengthening)
        .collect();
    eprintln!(
        "hot bar: lengthening {lengthening:e} m; error against n = 1 for n = 10, 100, 1000: {errors:?}"
    );
    assert!(
        errors[0] < errors[1] && errors[1] < errors[2],
        "the error must fall with n: {errors:?}"
    );
    assert!(
        errors[0] < 0.05,
        "n = 10 within 5 % of the lengthening: {errors:?}"
    );
}

#[test]
fn crank_nicolson_oscillation_reaches_the_summary_and_stderr_once() {
    // The hot bar without expansion, n = 1000: the communication step
    // (1.6·10⁻² s) is ~64 × the thermal explicit limit, on a 100 K jump.
    // Crank–Nicolson far above its monotone limit: the summary's
    // thermal.maximum_principle counts the oscillating steps and the reversed
    // particles, and stderr carries one warning; backward Euler on the same
    // scene reports nothing.
    let dir = scratch("hot-bar-oscillation");
    for integrator in ["crank_nicolson", "backward_euler"] {
        let (summary, err) = common::run_hot_bar(&dir, integrator, "inprocess");
        let o = &summary["thermal"]["maximum_principle"];
        let warnings = err.matches("warning: thermal step").count();
        println!("{integrator}: {o}; {warnings} warning(s): {err}");
        assert_eq!(o["steps"].as_u64(), Some(4), "{o}");
        if integrator == "crank_nicolson" {
            assert!(o["oscillating_steps"].as_u64().unwrap() >= 1, "{o}");
            assert_eq!(o["first_oscillating_step"].as_u64(), Some(0), "{o}");
            assert!(o["worst_reversals"].as_u64().unwrap() >= 1, "{o}");
            assert!(o["worst_reversal"].as_f64().unwrap() > 1.0, "{o}");
            assert_eq!(warnings, 1, "{err}");
            assert!(err.contains("thermal.maximum_principle"), "{err}");
        } else {
            assert_eq!(o["oscillating_steps"].as_u64(), Some(0), "{o}");
            assert_eq!(warnings, 0, "{err}");
        }
    }
}
