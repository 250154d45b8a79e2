//! End-to-end tests of `grit plot`: refusals through the program (exit code,
//! message, nothing written). The figures themselves are tested in src/plot/tests.rs.

mod common;

use common::{grit, stderr};

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    common::scratch("plot-cli", name)
}

const TWO_SPHERES: &str = r#"
[domain]
dimension = 3

[time]
step_fraction = 0.05

[stop]
end_time = 1.0e-4

[output]
every = 50

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1

[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0], [0.0025, 0.0, 0.0]]
radius = 0.001
velocities = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
"#;

#[test]
fn plot_refuses_a_mechanics_only_run() {
    let dir = scratch("mechanics");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, TWO_SPHERES).unwrap();
    let traj = dir.join("mech.nc");
    let run = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        traj.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));

    let out = grit(&["plot", traj.to_str().unwrap()]);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{msg}");
    assert!(msg.contains("mech.nc"), "{msg}");
    assert!(
        msg.contains("`temperature_profile`") && msg.contains("`heat_into`"),
        "{msg}"
    );
    assert!(msg.contains("coupled"), "{msg}");
    assert!(!msg.contains("panicked"), "{msg}");
    assert!(out.stdout.is_empty());
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["mech.nc", "scene.toml"], "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_refuses_a_missing_file() {
    let dir = scratch("missing");
    let path = dir.join("absent.nc");
    let out = grit(&["plot", path.to_str().unwrap()]);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("absent.nc") && msg.contains("no such file"),
        "{msg}"
    );
    assert!(!msg.contains("panicked"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}
