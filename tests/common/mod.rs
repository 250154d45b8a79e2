//! Helpers shared by the end-to-end tests: run the `grit` program, scratch folders.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `grit` with `args` from the repository's root.
pub fn grit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("grit runs")
}

/// A fresh, empty folder for one test: `<tmp>/grit-<suite>-<pid>-<name>`.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grit-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every value of variable `name` of a trajectory, flattened.
pub fn values(path: &Path, name: &str) -> Vec<f64> {
    let file = netcdf::open(path).unwrap();
    file.variable(name)
        .unwrap_or_else(|| panic!("no {name} in {}", path.display()))
        .get_values::<f64, _>(..)
        .unwrap()
}

/// Line (1-based) of the first line of `text` that starts with `prefix`.
pub fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + 1
}

/// Writes `text` as `dir/scene.toml`.
pub fn write_scene(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `grit fmu SCENE --out-dir DIR`, checked: the folder of `mechanical.fmu`
/// and `thermal.fmu`.
pub fn grit_fmu(scene: &Path, dir: &Path) -> PathBuf {
    let o = grit(&[
        "fmu",
        scene.to_str().unwrap(),
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir.to_path_buf()
}

/// `grit run SCENE --out OUT --summary SUMMARY --threads THREADS`: checks that
/// it succeeded and returns the summary.
pub fn run_with_summary(
    scene: &Path,
    out: &Path,
    summary: &Path,
    threads: &str,
) -> serde_json::Value {
    run_units_with_summary_and_stderr(scene, out, summary, threads, "inprocess").0
}

/// Writes `text` as a scene into a fresh folder (`scratch(suite, name)`),
/// runs it (2 threads) and returns its summary and its output file.
pub fn run_text(suite: &str, name: &str, text: &str) -> (serde_json::Value, PathBuf) {
    let dir = scratch(suite, name);
    let scene = write_scene(&dir, text);
    let out = dir.join("o.nc");
    (
        run_with_summary(&scene, &out, &dir.join("s.json"), "2"),
        out,
    )
}

/// `grit run SCENE --out OUT --summary SUMMARY` and any `extra` arguments,
/// whatever its outcome.
pub fn grit_run(scene: &Path, out: &Path, summary: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    grit(&args)
}

/// [`run_with_summary`] with `--units UNITS` (inprocess or shared), also
/// returning what the run wrote on stderr.
pub fn run_units_with_summary_and_stderr(
    scene: &Path,
    out: &Path,
    summary: &Path,
    threads: &str,
    units: &str,
) -> (serde_json::Value, String) {
    let o = grit_run(
        scene,
        out,
        summary,
        &["--threads", threads, "--units", units],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
    (json, stderr(&o))
}

/// The hot bar of tests/data/hot_bar.toml, its imposed end turned into a
/// flux of 0 W: a "cold" stage of 1000 steps, then a "heated" one of 2000
/// with the flux at 2 W and `heated` (more keys of that stage).
pub fn flux_bar(heated: &str) -> String {
    hot_bar("backward_euler")
        .replace(
            "[[thermal.imposed]]\ngroup = \"hot\"\ntemperature = 400.0",
            "[[thermal.flux]]\ngroup = \"hot\"\npower = 0.0",
        )
        .replace("[stop]\nsteps = 4000\n", "")
        + &format!(
            r#"
[[stage]]
name = "cold"
[stage.stop]
steps = 1000
[[stage]]
name = "heated"
[stage.stop]
steps = 2000
{heated}[[stage.flux]]
group = "hot"
power = 2.0
"#
        )
}

/// The hot bar of tests/data/hot_bar.toml (a bonded bar held at 400 K at one
/// end, n = 1000, 4000 steps) under `integrator`: "crank_nicolson" (the file
/// as it is) oscillates, "backward_euler" does not.
pub fn hot_bar(integrator: &str) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hot_bar.toml"),
    )
    .unwrap();
    let key = "integrator = \"crank_nicolson\"";
    assert_eq!(
        text.matches(key).count(),
        1,
        "the hot bar's integrator moved"
    );
    text.replace(key, &format!("integrator = \"{integrator}\""))
}

/// `grit run` of [`hot_bar`] under `integrator` with `--units UNITS`
/// (inprocess or shared), 1 thread, in `dir` (`INTEGRATOR.toml`,
/// `INTEGRATOR-UNITS.nc`, `.json`): the summary and stderr.
pub fn run_hot_bar(dir: &Path, integrator: &str, units: &str) -> (serde_json::Value, String) {
    let scene = dir.join(format!("{integrator}.toml"));
    std::fs::write(&scene, hot_bar(integrator)).unwrap();
    let out = |ext: &str| dir.join(format!("{integrator}-{units}.{ext}"));
    run_units_with_summary_and_stderr(&scene, &out("nc"), &out("json"), "1", units)
}

/// A calibration scene: one material "silica" (ρ = 2200 kg/m³, contact
/// stiffness `contact`), one solid "block" with the keys `solid` made by
/// `block`, and `[thermal]` with the material's keys `thermal`, in a
/// domain of ±1 m.
pub fn calibration_scene(
    dimension: usize,
    contact: f64,
    solid: &str,
    block: &str,
    thermal: &str,
) -> String {
    let (lo, hi) = if dimension == 2 {
        ("[-1.0, 0.0, -1.0]", "[1.0, 0.0, 1.0]")
    } else {
        ("[-1.0, -1.0, -1.0]", "[1.0, 1.0, 1.0]")
    };
    format!(
        "[domain]\ndimension = {dimension}\nlower = {lo}\nupper = {hi}\n\
         [time]\nstep_fraction = 0.5\n[stop]\nsteps = 1\n\
         [[material]]\nname = \"silica\"\ndensity = 2200.0\nstiffness = {contact:e}\ndamping = 0.1\n\
         [[solid]]\nname = \"block\"\n{solid}\n{block}\n\
         [thermal]\n[[thermal.material]]\nmaterial = \"silica\"\n{thermal}\nspecific_heat = 730.0\n"
    )
}

/// Runs `text` whole (`a.nc`, `a.json`), then again with a checkpoint every
/// `step` steps (`b.nc`) restarted from the one at `step` (`b.json`), in
/// `scratch(suite, name)`; returns the folder. Both must succeed.
pub fn run_and_restart(suite: &str, name: &str, text: &str, step: u64) -> PathBuf {
    let dir = scratch(suite, name);
    let path = write_scene(&dir, text);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let every = step.to_string();
    let runs: [Vec<String>; 3] = [
        vec![
            "run".into(),
            s(&path),
            "--out".into(),
            s(&dir.join("a.nc")),
            "--summary".into(),
            s(&dir.join("a.json")),
        ],
        vec![
            "run".into(),
            s(&path),
            "--out".into(),
            s(&dir.join("b.nc")),
            "--checkpoint-every".into(),
            every,
            "--checkpoint".into(),
            s(&dir.join("ck-{step}")),
        ],
        vec![
            "run".into(),
            "--restart".into(),
            s(&dir.join(format!("ck-{step}"))),
            "--summary".into(),
            s(&dir.join("b.json")),
        ],
    ];
    for args in runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = grit(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    dir
}

/// The summary JSON at `path`.
pub fn read_summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
