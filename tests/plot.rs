//! End-to-end tests of `grit plot`: a mechanics-only run's figures, and
//! refusals through the program (exit code, message, nothing written). The figures themselves are tested in src/plot/tests.rs.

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

/// The two spheres, the first pushed by a group at a constant velocity.
fn pushed() -> String {
    TWO_SPHERES.replace(
        "[[particles]]\nmaterial = \"steel\"\npositions = [[0.0, 0.0, 0.0], [0.0025, 0.0, 0.0]]",
        "[[group]]\nname = \"piston\"\nmotion = \"velocity\"\nvelocity = [1.0, 0.0, 0.0]\n\n\
         [[particles]]\nmaterial = \"steel\"\ngroup = \"piston\"\npositions = [[0.0, 0.0, 0.0]]\n\
         radius = 0.001\n\n[[particles]]\nmaterial = \"steel\"\npositions = [[0.0025, 0.0, 0.0]]",
    )
    .replace("velocities = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]", "velocity = [-1.0, 0.0, 0.0]")
}

fn files_in(dir: &std::path::Path) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    files
}

fn run_scene(dir: &std::path::Path, text: &str) -> PathBuf {
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let traj = dir.join("mech.nc");
    let run = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        traj.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    traj
}

#[test]
fn plot_draws_a_mechanics_only_run() {
    let dir = scratch("mechanics");
    let traj = run_scene(&dir, &pushed());
    let out = grit(&["plot", traj.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let printed = String::from_utf8_lossy(&out.stdout).into_owned();
    let frames = dir.join("mech_particles.png");
    let groups = dir.join("mech_groups.png");
    assert_eq!(
        printed.lines().collect::<Vec<_>>(),
        [frames.to_str().unwrap(), groups.to_str().unwrap()]
    );
    let img = image::open(&frames).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 1160));
    // coloured by group: the free sphere and the piston, two palette colours
    let count = |img: &image::RgbImage, c: [u8; 3]| img.pixels().filter(|p| p.0 == c).count();
    let (free, piston) = (count(&img, [31, 119, 180]), count(&img, [255, 127, 14]));
    assert!(free > 1000 && piston > 1000, "{free} {piston}");
    let img = image::open(&groups).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1000, 1100));
    // the piston's x force and x displacement: the first palette colour
    assert!(count(&img, [31, 119, 180]) > 300);

    // colour by a field the run does not write: refused, nothing written
    std::fs::remove_file(&frames).unwrap();
    std::fs::remove_file(&groups).unwrap();
    let out = grit(&["plot", traj.to_str().unwrap(), "--color-by", "broken"]);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("mech.nc") && msg.contains("colour by broken"),
        "{msg}"
    );
    assert!(msg.contains("`bonds`") && msg.contains("group"), "{msg}");
    assert!(!msg.contains("panicked"), "{msg}");
    assert!(out.stdout.is_empty());
    assert_eq!(files_in(&dir), ["mech.nc", "scene.toml"], "nothing written");
    // an unknown field: clap lists the fields
    let out = grit(&["plot", traj.to_str().unwrap(), "--color-by", "colour"]);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("velocity") && msg.contains("temperature"),
        "{msg}"
    );
    // by speed: drawn
    let out = grit(&["plot", traj.to_str().unwrap(), "--color-by", "velocity"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(frames.is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Free particles only, no wall: the particles, and a note for the groups.
#[test]
fn plot_notes_a_run_without_groups() {
    let dir = scratch("free");
    let traj = run_scene(&dir, TWO_SPHERES);
    let out = grit(&["plot", traj.to_str().unwrap()]);
    let msg = stderr(&out);
    assert!(out.status.success(), "{msg}");
    assert!(
        msg.contains("no mech_groups.png") && msg.contains("no group beyond the free particles"),
        "{msg}"
    );
    assert_eq!(
        files_in(&dir),
        ["mech.nc", "mech_particles.png", "scene.toml"]
    );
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
