//! Heat on its own time scale (issue 14): the thermal acceleration m, the
//! time scales `grit check` says before a run, and the refusals.

mod common;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("heat_time_scale", name)
}

/// `text` with its one `key` replaced by `with` (a scene the tests edit).
fn replace_once(text: &str, key: &str, with: &str) -> String {
    assert_eq!(
        text.matches(key).count(),
        1,
        "'{key}' moved in the test scene"
    );
    text.replace(key, with)
}

/// The hot bar (tests/data/hot_bar.toml) under backward Euler with `[thermal]`
/// `extra` keys and the steel's specific heat `c`.
fn bar(extra: &str, c: f64) -> String {
    let text = common::hot_bar("backward_euler");
    replace_once(
        &text,
        "specific_heat = 1.0",
        &format!("specific_heat = {c:?}"),
    )
    .replace("[thermal]\n", &format!("[thermal]\n{extra}\n"))
}

/// `grit run` of `text` (as NAME.toml in its own scratch folder) with
/// `extra` arguments, whatever its outcome: the output, trajectory and
/// summary paths.
fn run_raw(name: &str, text: &str, extra: &[&str]) -> (std::process::Output, PathBuf, PathBuf) {
    let dir = scratch(name);
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let (out, summary) = (
        dir.join(format!("{name}.nc")),
        dir.join(format!("{name}.json")),
    );
    let o = common::grit_run(&scene, &out, &summary, extra);
    (o, out, summary)
}

fn run(dir: &Path, name: &str, text: &str) -> (Vec<f64>, serde_json::Value) {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{name}.nc"));
    let json = common::run_with_summary(&scene, &out, &dir.join(format!("{name}.json")), "1");
    let file = netcdf::open(&out).unwrap();
    let frames = file.dimension("frame").unwrap().len();
    let t = file
        .variable("temperature")
        .unwrap()
        .get_values::<f64, _>((frames - 1, ..))
        .unwrap();
    (t, json)
}

/// C dT/dτ = F(T) with τ = m t is (C/m) dT/dt = F(T): the accelerated bar
/// has the temperatures of the bar of specific heat c/m, to rounding, while
/// the unaccelerated one is kelvins away; the summary keeps both times.
#[test]
fn an_acceleration_m_gives_the_temperatures_of_c_over_m() {
    let dir = scratch("acceleration");
    let (accelerated, json) = run(&dir, "m10", &bar("acceleration = 10.0", 1.0));
    let (divided, _) = run(&dir, "c01", &bar("", 0.1));
    let (plain, _) = run(&dir, "m1", &bar("", 1.0));
    let largest = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let same = largest(&accelerated, &divided);
    let apart = largest(&accelerated, &plain);
    eprintln!("m = 10 against c/10: {same:e} K; against m = 1: {apart} K");
    assert!(same < 1e-9, "m = 10 and c/10 differ by {same} K");
    assert!(apart > 1.0, "m = 10 changed the bar by only {apart} K");
    let t = &json["thermal"];
    assert_eq!(t["acceleration"], 10.0);
    let (mech, therm) = (
        t["mechanical_time"].as_f64().unwrap(),
        t["thermal_time"].as_f64().unwrap(),
    );
    assert!(mech > 0.0 && (therm - 10.0 * mech).abs() <= 1e-12 * therm);
    // 2D: energies per metre of thickness, flow rates in W/m
    assert_eq!(t["units"]["energy"], "J/m");
    assert_eq!(t["units"]["power"], "W/m");
}

/// C dT/dt = Q − r L T: a conduction acceleration r = 10 gives the bar the
/// temperatures of the bar whose conductivity is 10 × (no heat source
/// there, so also c/10), to rounding; the summary gives the process time.
#[test]
fn a_conduction_acceleration_r_gives_the_temperatures_of_r_times_k() {
    let dir = scratch("conduction_acceleration");
    let (accelerated, json) = run(&dir, "r10", &bar("conduction_acceleration = 10.0", 1.0));
    let k10 = replace_once(&bar("", 1.0), "conductivity = 50.0", "conductivity = 500.0");
    let (conductive, _) = run(&dir, "k500", &k10);
    let (plain, _) = run(&dir, "r1", &bar("", 1.0));
    let largest = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let same = largest(&accelerated, &conductive);
    let apart = largest(&accelerated, &plain);
    eprintln!("r = 10 against 10 k: {same:e} K; against r = 1: {apart} K");
    assert!(same < 1e-9, "r = 10 and 10 k differ by {same} K");
    assert!(apart > 1.0, "r = 10 changed the bar by only {apart} K");
    let t = &json["thermal"];
    assert_eq!(t["conduction_acceleration"], 10.0);
    let (mech, process) = (
        t["mechanical_time"].as_f64().unwrap(),
        t["process_time"].as_f64().unwrap(),
    );
    assert!(mech > 0.0 && (process - 10.0 * mech).abs() <= 1e-12 * process);
    let (o, _, _) = run_raw("r0", &bar("conduction_acceleration = 0.0", 1.0), &[]);
    let e = common::stderr(&o);
    assert!(
        !o.status.success() && e.contains("conduction_acceleration") && e.contains("> 0"),
        "{e}"
    );
    // r < 1 is a mechanics slower than the real process: taken
    let (o, _, _) = run_raw("r05", &bar("conduction_acceleration = 0.5", 1.0), &[]);
    assert!(o.status.success(), "{}", common::stderr(&o));
}

#[test]
fn an_acceleration_that_is_not_positive_and_finite_is_refused() {
    let dir = scratch("refusals");
    for (value, limit) in [
        ("0.0", "must be finite and > 0"),
        ("-2.0", "must be finite and > 0"),
        ("inf", "must be a finite number, got inf"),
        ("nan", "must be a finite number, got NaN"),
    ] {
        let text = bar(&format!("acceleration = {value}"), 1.0);
        let scene = common::write_scene(&dir, &text);
        let out = common::grit(&["check", scene.to_str().unwrap()]);
        let e = common::stderr(&out);
        let line = text
            .lines()
            .position(|l| l.starts_with("acceleration"))
            .unwrap()
            + 1;
        assert!(!out.status.success(), "{value} accepted");
        assert!(
            e.contains("acceleration") && e.contains(limit) && e.contains(&format!(":{line}:")),
            "{value}: {e}"
        );
    }
}

/// The bar: 20 discs of R = 1 mm (L = 40 mm), ρ 7800, c 1, k 50 (2D, bonds
/// k̄ 2 r_b / L_b = 50 W/(m K) each): C/ΣH = 7800 π R² / 100 for an interior
/// disc, τ = L² ρ c / k = 0.2496 s, and m divides the limit and the steps.
#[test]
fn check_says_the_time_scales_and_the_knob_that_bridges_them() {
    let dir = scratch("check");
    for m in [1.0, 10.0] {
        let scene = common::write_scene(&dir, &bar(&format!("acceleration = {m:?}"), 1.0));
        let (s, mut engine) = grit::engine::prepare(&scene).unwrap();
        let c = engine.coupled_mut().unwrap();
        let scales = grit::engine::time_scales::time_scales(&s, c).unwrap();
        let limit = 7800.0 * std::f64::consts::PI * 1e-6 / 100.0 / m;
        assert!(
            (scales.explicit_limit - limit).abs() <= 1e-9 * limit,
            "{} against {limit}",
            scales.explicit_limit
        );
        let bar = &scales.solids[0];
        assert_eq!(bar.solid, "bar");
        assert!((bar.length - 0.04).abs() < 1e-15 && bar.axis == 0);
        assert!((bar.diffusion_time - 0.2496).abs() < 1e-12);
        let steps = 0.2496 / (m * scales.time_step);
        assert!((bar.mechanical_steps - steps).abs() <= 1e-12 * steps);
        let out = common::grit(&["check", scene.to_str().unwrap()]);
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(text.contains("L²ρc/k = 2.496e-1 s"), "{text}");
        // the run (4000 steps of 1.1e-5 s) is 18 % of τ at m = 1: say so and
        // give the m that reaches it; at m = 10 it is reached
        let note = text.lines().any(|l| l.contains("heat will not cross it"));
        assert_eq!(note, m == 1.0, "{text}");
        if m == 1.0 {
            let duration = 4000.0 * scales.time_step;
            let needed = format!("acceleration = {:.3e}", 0.2496 / duration);
            assert!(text.contains(&needed), "{needed} not in {text}");
        }
    }
}

/// tests/data/small_sliding.toml with `[thermal]` `extra` keys, `steps` steps.
fn sliding(extra: &str, steps: u64) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml");
    let key = "monitor = [\"lower\", \"upper\"]\n";
    replace_once(
        &std::fs::read_to_string(path).unwrap(),
        key,
        &format!("{key}{extra}\n"),
    )
    .replace("steps = 6000", &format!("steps = {steps}"))
}

/// The continuation on the small sliding contact: it stops once two windows
/// of 2·10⁻⁴ s agree within 5 %, and the steady state it solves sends the
/// mean dissipated power of the last window to the two held walls.
#[test]
fn a_continuation_solves_the_steady_state_once_the_mechanics_is_steady() {
    let dir = scratch("continuation");
    let extra = "continuation_window = 2.0e-4\ncontinuation_tolerance = 0.05";
    let (t, json) = run(&dir, "sliding", &sliding(extra, 60_000));
    assert!(
        json["stop_reason"]
            .as_str()
            .unwrap()
            .starts_with("thermal continuation: the mechanics is steady"),
        "{}",
        json["stop_reason"]
    );
    let c = &json["thermal"]["continuation"];
    assert_eq!(c["steady"], true);
    let windows = c["windows"].as_array().unwrap();
    let (a, b) = (
        windows[windows.len() - 2]["mean_power"].as_f64().unwrap(),
        windows[windows.len() - 1]["mean_power"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 0.05 * b, "{a} and {b}");
    let s = &c["solution"];
    let power = s["power"].as_f64().unwrap();
    let reservoirs: f64 = ["lower_wall", "upper_wall"]
        .iter()
        .map(|g| s["reservoir_heat_rate"][g].as_f64().unwrap())
        .sum();
    eprintln!("steady: P̄ {power} W/m, into the walls {reservoirs} W/m");
    assert!(
        (power - b).abs() <= 1e-9 * b,
        "the last window's power is the source"
    );
    assert!((reservoirs - power).abs() <= 1e-9 * power);
    // the final frame holds the steady state: hotter than the walls, and the
    // walls at their imposed 293.15 K
    let max = t.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = t.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(max > 300.0 && (min - 293.15).abs() < 1e-9, "{min} … {max}");
}

#[test]
fn a_continuation_that_never_becomes_steady_says_so_and_keeps_the_output() {
    let (o, out, summary) = run_raw(
        "unsteady",
        &sliding("continuation_window = 5.0e-3", 2000),
        &[],
    );
    assert!(o.status.success());
    let e = common::stderr(&o);
    assert!(
        e.contains("thermal continuation: the mechanics did not become steady before the run stopped (2000 steps done): fewer than two windows closed"),
        "{e}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["thermal"]["continuation"]["steady"], false);
    assert_eq!(json["steps"], 2000);
    assert!(out.exists());
}

#[test]
fn a_continuation_the_scene_cannot_have_is_refused_at_its_key() {
    let dir = scratch("continuation_refusals");
    let no_imposed = sliding("continuation_window = 1.0e-3", 100).replace(
        "[[thermal.imposed]]\ngroup = \"upper_wall\"\ntemperature = 293.15\n",
        "",
    );
    let no_imposed = no_imposed.replace(
        "[[thermal.imposed]]\ngroup = \"lower_wall\"\ntemperature = 293.15\n",
        "",
    );
    assert!(!no_imposed.contains("[[thermal.imposed]]"));
    let dependent = sliding("continuation_window = 1.0e-3", 100).replace(
        "conductivity = 10.0\nspecific_heat = 5.0",
        "conductivity = 10.0\nspecific_heat = 5.0\nconductivity_slope = 1.0e-3",
    );
    for (text, key, message) in [
        (
            no_imposed,
            "continuation_window",
            "the steady problem is singular",
        ),
        (
            dependent,
            "continuation_window",
            "temperature-dependent k or c",
        ),
        (
            sliding("continuation_window = 0.0", 100),
            "continuation_window",
            "must be a time, finite and > 0",
        ),
        (
            sliding("continuation_tolerance = 0.1", 100),
            "continuation_tolerance",
            "needs continuation_window",
        ),
        (
            sliding(
                "continuation_window = 1.0e-3\ncontinuation_tolerance = 1.5",
                100,
            ),
            "continuation_tolerance",
            "must lie in (0, 1)",
        ),
    ] {
        let scene = common::write_scene(&dir, &text);
        let out = common::grit(&["check", scene.to_str().unwrap()]);
        let e = common::stderr(&out);
        let line = text.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        assert!(!out.status.success(), "{key}: accepted");
        assert!(
            e.contains(key) && e.contains(message) && e.contains(&format!(":{line}:")),
            "{key}: {e}"
        );
    }
}

#[test]
fn a_continuation_through_the_shared_units_is_refused() {
    let (o, out, summary) = run_raw(
        "shared",
        &sliding("continuation_window = 1.0e-3", 100),
        &["--units", "shared"],
    );
    let e = common::stderr(&o);
    assert!(!o.status.success());
    assert!(
        e.contains("--units shared has no thermal continuation"),
        "{e}"
    );
    assert!(!out.exists() && !summary.exists());
}

/// The dissipation profile (Richard et al.'s "where the heat is generated"):
/// its bins and the particles they leave out hold every particle's
/// dissipated energy, so they sum to the heat the mechanics handed over.
#[test]
fn the_dissipation_profile_holds_all_the_heat_handed_over() {
    let dir = scratch("dissipation_profile");
    let (_, json) = run(
        &dir,
        "profile",
        &sliding("profile_axis = \"z\"\nprofile_bins = 8", 2000),
    );
    let p = &json["thermal"]["profile"];
    let bins: Vec<f64> = p["dissipated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let handed = json["thermal"]["heat_handed_over"].as_f64().unwrap();
    let sum: f64 = bins.iter().sum();
    // the particles held at a temperature are left out of the bins
    let outside = p["dissipated_outside"].as_f64().unwrap();
    eprintln!("bins {bins:?}: Σ {sum} J/m + {outside} J/m outside, handed over {handed} J/m");
    assert!(handed > 0.0 && (sum + outside - handed).abs() <= 1e-9 * handed);
    // the heat is released in the gap, not in the first bodies' far rows
    assert!(bins[0] < 0.05 * sum && bins[7] < 0.05 * sum);
    let t = json["time"].as_f64().unwrap();
    let power = p["mean_dissipated_power"][3].as_f64().unwrap();
    assert!((power - bins[3] / t).abs() <= 1e-12 * power.abs().max(1e-300));
}

/// A two-way scene (the third body expands, β = 10⁻⁴/K): after each steady
/// solve the mechanics runs on with the new temperatures until it is steady
/// again, and the solves repeat until the monitored bodies' mean
/// temperatures of two in a row agree within ε × their rise.
#[test]
fn a_two_way_continuation_iterates_to_a_fixed_point() {
    let dir = scratch("fixed_point");
    let two_way = |eps: &str| {
        sliding(
            &format!("continuation_window = 5.0e-4\ncontinuation_tolerance = {eps}"),
            100_000,
        )
        .replace("expansion = 0.0", "expansion = 1.0e-4")
    };
    let (_, json) = run(&dir, "loose", &two_way("0.1"));
    let reason = json["stop_reason"].as_str().unwrap();
    assert!(
        reason.contains("the fixed point of mechanics and heat reached"),
        "{reason}"
    );
    let solves = json["thermal"]["continuation"]["solves"]
        .as_array()
        .unwrap();
    let last = solves.last().unwrap();
    let (change, rise) = (
        last["largest_change"].as_f64().unwrap(),
        last["largest_rise"].as_f64().unwrap(),
    );
    eprintln!(
        "{} solves, the last change {change} K on a rise of {rise} K",
        solves.len()
    );
    assert!(solves.len() >= 2 && rise > 0.0 && change <= 0.1 * rise);
    assert!(solves[..solves.len() - 1].iter().skip(1).all(|s| {
        s["largest_change"].as_f64().unwrap() > 0.1 * s["largest_rise"].as_f64().unwrap()
    }));
}
