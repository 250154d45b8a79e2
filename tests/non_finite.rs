//! The non-finite stop: temperatures (coupled runs) are checked after every
//! communication step and positions at every drift, not only at frames; the
//! run stops with the step, the particle and the quantity, and the output
//! keeps the frames before, marked `grit_status = "failed  "`
//! (docs/output.md).

mod common;

use common::{grit_run, scratch, stderr, write_scene};

/// tests/data/small_sliding.toml with its upper wall heated by an absurd
/// power instead of held at 293.15 K, explicit Euler, and the steel made a
/// poor conductor of tiny heat capacity: the wall's temperature grows past
/// the largest f64 within the run.
fn overheated() -> String {
    let text = std::fs::read_to_string("tests/data/small_sliding.toml").unwrap();
    let text = replace_once(
        text,
        "[[thermal.imposed]]\ngroup = \"upper_wall\"\ntemperature = 293.15\n",
        "[[thermal.flux]]\ngroup = \"upper_wall\"\npower = 1.0e307\n",
    );
    let text = replace_once(
        text,
        "initial_temperature = 293.15\n",
        "initial_temperature = 293.15\nintegrator = \"explicit_euler\"\n",
    );
    // the first material block is the steel's
    let text = replace_once(text, "conductivity = 50.0\n", "conductivity = 1.0e-2\n");
    replace_once(text, "specific_heat = 5.0\n", "specific_heat = 5.0e-4\n")
}

fn replace_once(text: String, old: &str, new: &str) -> String {
    assert!(text.contains(old), "the scene lost `{old}`");
    text.replacen(old, new, 1)
}

/// `grit_status` of a trajectory.
fn status(file: &netcdf::File) -> String {
    match file.attribute("grit_status").unwrap().value().unwrap() {
        netcdf::AttributeValue::Str(s) => s,
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_non_finite_temperature_stops_the_run_at_its_step_and_keeps_the_frames_before() {
    let dir = scratch("non-finite", "overheated");
    let scene = write_scene(&dir, &overheated());
    let out = dir.join("out.nc");
    let summary = dir.join("summary.json");
    let o = grit_run(&scene, &out, &summary, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // "the run went non-finite at step S (t = …): particle P has temperature inf; …"
    let step: u64 = err
        .split("the run went non-finite at step ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in: {err}"));
    assert!(
        err.contains("has temperature inf") || err.contains("has temperature NaN"),
        "{err}"
    );
    assert!(
        err.contains("; the output holds the frames before"),
        "{err}"
    );
    let particle: usize = err
        .split("): particle ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no particle in: {err}"));
    // caught at the communication step it happened (steps of 10), between frames
    assert!(
        step.is_multiple_of(10) && !step.is_multiple_of(1000),
        "step {step}"
    );
    assert!(
        (1001..6000).contains(&step),
        "step {step}: after the first frames"
    );
    // the file opens, is marked failed, and holds every frame before the step
    let file = netcdf::open(&out).unwrap();
    assert_eq!(status(&file), "failed  ");
    let frames = file.dimension("frame").unwrap().len();
    assert_eq!(
        frames as u64,
        step.div_ceil(1000),
        "frames 0, 1000, … below step {step}"
    );
    let t: Vec<f64> = file
        .variable("temperature")
        .unwrap()
        .get_values(..)
        .unwrap();
    assert!(
        t.iter().all(|x| x.is_finite()),
        "the frames kept are finite"
    );
    let ids: Vec<i32> = file.variable("id").unwrap().get_values(..).unwrap();
    assert!(
        ids.contains(&(particle as i32)),
        "particle {particle} is in the file"
    );
    // the summary file is not left empty
    assert!(!summary.exists(), "no summary of a failed run");
}

/// tests/data/small_column.toml (mechanics only) with its floor pushed down
/// by the largest force an f64 holds: the floor's acceleration F/M overflows
/// at the first step and its positions become −∞ at the first drift.
#[test]
fn a_non_finite_position_stops_a_mechanics_only_run_at_its_first_drift() {
    let dir = scratch("non-finite", "pushed-floor");
    let text = std::fs::read_to_string("tests/data/small_column.toml").unwrap();
    let text = replace_once(
        text,
        "motion = \"fixed\"",
        "motion = \"force\"\naxis = \"z\"\nforce = -1.0e308",
    );
    let scene = write_scene(&dir, &text);
    let out = dir.join("out.nc");
    let summary = dir.join("summary.json");
    let o = grit_run(&scene, &out, &summary, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // the floor's first particle (id 1, scene order), at the first step
    assert!(
        err.contains("the run went non-finite at step 1 (t = ")
            && err.contains("): particle 1 has position [")
            && err.contains("-inf]; the output holds the frames before"),
        "{err}"
    );
    let file = netcdf::open(&out).unwrap();
    assert_eq!(status(&file), "failed  ");
    assert_eq!(file.dimension("frame").unwrap().len(), 1, "frame 0 only");
    let x: Vec<f64> = file
        .variable("coordinates")
        .unwrap()
        .get_values(..)
        .unwrap();
    assert!(x.iter().all(|v| v.is_finite()), "the frame kept is finite");
    assert!(!summary.exists(), "no summary of a failed run");
}

/// The overheated scene under backward Euler (the default): the linear solve
/// fails at the first communication step, before any temperature is stored.
/// The refusal says in which step, and the file keeps frame 0, marked failed.
#[test]
fn a_failed_thermal_step_names_the_step_and_keeps_the_frames_before() {
    let dir = scratch("non-finite", "failed-solve");
    let text = replace_once(overheated(), "integrator = \"explicit_euler\"\n", "");
    let scene = write_scene(&dir, &text);
    let (out, summary) = (dir.join("out.nc"), dir.join("summary.json"));
    let o = grit_run(&scene, &out, &summary, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(
            "the run failed in the step from step 0 (t = 0e0): unit 'thermal': step failed:"
        ) && err.ends_with("; the output holds the frames before\n"),
        "{err}"
    );
    let file = netcdf::open(&out).unwrap();
    assert_eq!(status(&file), "failed  ");
    assert_eq!(file.dimension("frame").unwrap().len(), 1, "frame 0 only");
    assert!(!summary.exists(), "no summary of a failed run");
}
