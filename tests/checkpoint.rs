//! Checkpoint and restart of `grit run` (docs/checkpoint.md): a restarted run
//! writes the same file, frame for frame and bit for bit, as the run that was
//! not interrupted; SIGTERM leaves a checkpoint to continue from; SIGKILL
//! leaves a readable file with every finished frame; a changed scene or a
//! damaged checkpoint is refused with its message.

mod common;

use common::{grit, scratch, stderr, write_scene};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Every numeric variable of a trajectory, as the bits of its values, and
/// the global `grit_status`.
struct Contents {
    frames: usize,
    status: String,
    variables: BTreeMap<String, (Vec<usize>, Vec<u64>)>,
}

fn contents(path: &Path) -> Contents {
    let file = netcdf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let frames = file.dimension("frame").map_or(0, |d| d.len());
    let status = match file.attribute("grit_status").unwrap().value().unwrap() {
        netcdf::AttributeValue::Str(s) => s,
        other => panic!("grit_status is {other:?}"),
    };
    let mut variables = BTreeMap::new();
    for var in file.variables() {
        if matches!(var.vartype(), netcdf::types::NcVariableType::Char) {
            continue;
        }
        let shape: Vec<usize> = var.dimensions().iter().map(|d| d.len()).collect();
        let values: Vec<f64> = var.get_values::<f64, _>(..).unwrap();
        let bits = values.iter().map(|v| v.to_bits()).collect();
        variables.insert(var.name(), (shape, bits));
    }
    Contents {
        frames,
        status,
        variables,
    }
}

/// The values of `name` in frame `frame` (per-frame variables have the frame first).
fn frame_of(c: &Contents, name: &str, frame: usize) -> Vec<u64> {
    let (shape, bits) = &c.variables[name];
    let per: usize = shape[1..].iter().product();
    bits[frame * per..(frame + 1) * per].to_vec()
}

/// Whether `name` is a per-frame variable of `c`.
fn per_frame(c: &Contents, name: &str) -> bool {
    let file_frames = c.frames;
    c.variables[name].0.first() == Some(&file_frames)
}

/// Asserts that `b` holds exactly the frames of `a` (every numeric
/// variable, every frame, bit for bit) and the same status.
fn assert_same_file(a: &Path, b: &Path) {
    let (ca, cb) = (contents(a), contents(b));
    assert_eq!(
        ca.frames,
        cb.frames,
        "frames of {} and {}",
        a.display(),
        b.display()
    );
    assert_eq!(ca.status, cb.status);
    assert_eq!(
        ca.variables.keys().collect::<Vec<_>>(),
        cb.variables.keys().collect::<Vec<_>>()
    );
    for name in ca.variables.keys() {
        if per_frame(&ca, name) {
            for f in 0..ca.frames {
                assert!(
                    frame_of(&ca, name, f) == frame_of(&cb, name, f),
                    "{name} differs in frame {f} between {} and {}",
                    a.display(),
                    b.display()
                );
            }
        } else {
            assert!(ca.variables[name] == cb.variables[name], "{name} differs");
        }
    }
    // the files themselves are the same bytes
    assert!(
        std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
        "{} and {} differ as bytes",
        a.display(),
        b.display()
    );
}

/// Asserts that the first `frames` frames of `partial` equal those of `full`.
fn assert_prefix(full: &Path, partial: &Path, frames: usize) {
    let (cf, cp) = (contents(full), contents(partial));
    assert!(cp.frames >= frames && cf.frames >= frames);
    for name in cf.variables.keys() {
        if per_frame(&cf, name) {
            for f in 0..frames {
                assert!(
                    frame_of(&cf, name, f) == frame_of(&cp, name, f),
                    "{name} differs in frame {f}"
                );
            }
        }
    }
}

/// Writes NaN over every frame from `from` on (time, coordinates, velocities,
/// forces), so that a restart must write them again.
fn spoil_frames_from(path: &Path, from: usize) {
    let mut file = netcdf::append(path).unwrap();
    let frames = file.dimension("frame").unwrap().len();
    let atoms = file.dimension("atom").unwrap().len();
    for f in from..frames {
        file.variable_mut("time")
            .unwrap()
            .put_values(&[f64::NAN], [f])
            .unwrap();
        for name in ["coordinates", "velocities", "forces"] {
            file.variable_mut(name)
                .unwrap()
                .put_values(&vec![f64::NAN; 3 * atoms], (f, .., ..))
                .unwrap();
        }
    }
    file.sync().unwrap();
}

/// The summary without what depends on the machine (wall time, rate, the
/// measured peak memory) and on the file names.
fn comparable(mut s: serde_json::Value) -> serde_json::Value {
    let o = s.as_object_mut().unwrap();
    for key in [
        "wall_seconds",
        "particle_steps_per_second",
        "peak_memory_bytes",
        "output",
        "scene",
    ] {
        o.remove(key);
    }
    s
}

fn run_ok(args: &[&str]) {
    let o = grit(args);
    assert!(o.status.success(), "grit {args:?}: {}", stderr(&o));
}

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Run uninterrupted (2 threads); run with checkpoints every `every` steps
/// (1 thread) into b.nc; spoil b.nc past the frames of the checkpoint at
/// `step`, restart from it, and compare the files and summaries.
fn restart_matches(
    name: &str,
    scene_text: &str,
    every: u64,
    step: u64,
    frames_at_step: usize,
) -> serde_json::Value {
    let dir = scratch("checkpoint", name);
    let scene = write_scene(&dir, scene_text);
    let (a, b) = (dir.join("a.nc"), dir.join("b.nc"));
    let (sa, sr) = (dir.join("a.json"), dir.join("r.json"));
    run_ok(&[
        "run",
        s(&scene),
        "--out",
        s(&a),
        "--summary",
        s(&sa),
        "--threads",
        "2",
    ]);
    let every_text = every.to_string();
    let pattern = dir.join("ck-{step}");
    run_ok(&[
        "run",
        s(&scene),
        "--out",
        s(&b),
        "--threads",
        "1",
        "--checkpoint-every",
        &every_text,
        "--checkpoint",
        s(&pattern),
    ]);
    // checkpoints do not change the run
    assert_same_file(&a, &b);
    let checkpoint = dir.join(format!("ck-{step}"));
    assert!(checkpoint.exists(), "{} missing", checkpoint.display());
    spoil_frames_from(&b, frames_at_step);
    assert_ne!(
        contents(&b).variables["coordinates"],
        contents(&a).variables["coordinates"]
    );
    run_ok(&[
        "run",
        "--restart",
        s(&checkpoint),
        "--summary",
        s(&sr),
        "--threads",
        "2",
    ]);
    assert_same_file(&a, &b);
    assert_eq!(comparable(summary(&sa)), comparable(summary(&sr)));
    summary(&sr)
}

fn sliding() -> String {
    std::fs::read_to_string("tests/data/small_sliding.toml").unwrap()
}

#[test]
fn a_restarted_mechanics_run_is_bit_identical() {
    let text = std::fs::read_to_string("tests/data/small_column.toml").unwrap();
    // frames at 0, 500: the checkpoint at step 700 holds 2
    let _ = restart_matches("column", &text, 700, 700, 2);
}

#[test]
fn a_restarted_coupled_run_is_bit_identical() {
    // communication steps of 10: the checkpoint at 2500 follows frames 0, 1000, 2000
    let _ = restart_matches("sliding", &sliding(), 2500, 2500, 3);
}

#[test]
fn a_restarted_parallel_coupled_run_is_bit_identical() {
    // the Jacobi scheme carries the heat in transit across the checkpoint;
    // with the friction coefficient and the temperature profile, whose
    // history and last value the summary reports
    let text = sliding()
        .replace("[coupling]\n", "[coupling]\nscheme = \"parallel\"\n")
        .replace(
            "[output]\nevery = 1000\n",
            "[output]\nevery = 1000\nfriction_group = \"upper_wall\"\nnormal_axis = \"z\"\nsliding_axis = \"x\"\n",
        )
        .replace(
            "[thermal]\ninitial_temperature = 293.15\n",
            "[thermal]\ninitial_temperature = 293.15\nprofile_axis = \"z\"\nprofile_bins = 6\n",
        );
    for key in ["scheme = \"parallel\"", "friction_group", "profile_bins"] {
        assert!(text.contains(key), "{key}");
    }
    let s = restart_matches("parallel", &text, 3300, 3300, 4);
    assert!(
        s["friction_coefficient"]["frames_averaged"].as_u64() == Some(4),
        "{s}"
    );
    assert!(s["thermal"]["profile"]["temperature"].is_array(), "{s}");
    assert_eq!(s["thermal"]["scheme"], "parallel");
}

#[test]
fn a_restarted_cutting_run_is_bit_identical() {
    // the cutting probe's force means and history cross the checkpoint
    // (frames at 0, 1000, 2000 before step 2500; the run ends at 7245)
    let text = std::fs::read_to_string("tests/data/cutting_small.toml").unwrap();
    let _ = restart_matches("cutting", &text, 2500, 2500, 3);
}

#[test]
fn a_restarted_abrasion_run_is_bit_identical() {
    // the damage profile; the run stops on detached particles (step 18426)
    let text = std::fs::read_to_string("tests/data/abrasion_small.toml").unwrap();
    let _ = restart_matches("abrasion", &text, 7000, 7000, 4);
}

#[test]
fn a_changed_scene_and_a_damaged_checkpoint_are_refused() {
    let dir = scratch("checkpoint", "refusals");
    let scene = write_scene(&dir, &sliding());
    let out = dir.join("out.nc");
    run_ok(&[
        "run",
        s(&scene),
        "--out",
        s(&out),
        "--checkpoint-every",
        "3000",
    ]);
    let checkpoint = dir.join("out.checkpoint");
    assert!(
        checkpoint.exists(),
        "the default checkpoint is next to the output"
    );
    // a damaged checkpoint: cut short
    let bytes = std::fs::read(&checkpoint).unwrap();
    let cut = dir.join("cut.checkpoint");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = grit(&["run", "--restart", s(&cut)]);
    assert!(!o.status.success());
    assert!(
        stderr(&o)
            .contains("not a checkpoint grit can continue: the state is damaged or truncated"),
        "{}",
        stderr(&o)
    );
    // not a checkpoint at all
    let o = grit(&["run", "--restart", s(&scene)]);
    assert!(
        stderr(&o).contains("not a checkpoint grit can continue: not a grit state"),
        "{}",
        stderr(&o)
    );
    // another output file
    let o = grit(&[
        "run",
        "--restart",
        s(&checkpoint),
        "--out",
        s(&dir.join("other.nc")),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("the checkpoint continues"),
        "{}",
        stderr(&o)
    );
    // the scene changed (one comment line)
    std::fs::write(&scene, format!("{}\n# changed\n", sliding())).unwrap();
    let o = grit(&["run", "--restart", s(&checkpoint)]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("the scene changed since the checkpoint"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("scene.toml"), "{}", stderr(&o));
}

/// The sliding scene run ten times longer (about 2 s here), so that a signal
/// can reach it in the middle.
fn long_sliding(dir: &Path) -> PathBuf {
    let text = sliding()
        .replace("steps = 6000", "steps = 60000")
        .replace("every = 1000", "every = 5000");
    assert!(text.contains("steps = 60000") && text.contains("every = 5000"));
    write_scene(dir, &text)
}

/// Starts `grit run` in the background and waits until `out` holds at least
/// `frames` frames (read while it is being written).
fn start_and_wait(args: &[&str], out: &Path, frames: usize) -> std::process::Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_grit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let held = netcdf::open(out)
            .ok()
            .and_then(|f| f.dimension("frame").map(|d| d.len()))
            .unwrap_or(0);
        if held >= frames {
            return child;
        }
        if start.elapsed() > Duration::from_secs(120) || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "{} never held {frames} frames while grit ran",
                out.display()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &std::process::Child, name: &str) {
    let ok = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
}

#[test]
fn sigterm_leaves_a_checkpoint_that_restarts_bit_identically() {
    let dir = scratch("checkpoint", "sigterm");
    let scene = long_sliding(&dir);
    let (a, b) = (dir.join("a.nc"), dir.join("b.nc"));
    let (sa, sr) = (dir.join("a.json"), dir.join("r.json"));
    run_ok(&["run", s(&scene), "--out", s(&a), "--summary", s(&sa)]);
    let child = start_and_wait(&["run", s(&scene), "--out", s(&b)], &b, 3);
    signal(&child, "-TERM");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(128 + 15), "{err}");
    let checkpoint = dir.join("b.checkpoint");
    assert!(err.contains("stopped by SIGTERM at step"), "{err}");
    assert!(
        err.contains(&format!("checkpoint written to {}", checkpoint.display())),
        "{err}"
    );
    assert!(checkpoint.exists());
    let held = contents(&b);
    assert_eq!(
        held.status, "running ",
        "an interrupted run can be continued"
    );
    assert!(
        held.frames >= 3 && held.frames < 13,
        "{} frames",
        held.frames
    );
    run_ok(&["run", "--restart", s(&checkpoint), "--summary", s(&sr)]);
    assert_same_file(&a, &b);
    assert_eq!(comparable(summary(&sa)), comparable(summary(&sr)));
}

#[test]
fn sigkill_leaves_every_finished_frame_and_the_last_checkpoint() {
    let dir = scratch("checkpoint", "sigkill");
    let scene = long_sliding(&dir);
    let a = dir.join("a.nc");
    run_ok(&["run", s(&scene), "--out", s(&a)]);
    for frames in [1, 4, 8] {
        let b = dir.join(format!("b{frames}.nc"));
        let checkpoint = dir.join(format!("b{frames}.checkpoint"));
        let child = start_and_wait(
            &[
                "run",
                s(&scene),
                "--out",
                s(&b),
                "--checkpoint-every",
                "4000",
            ],
            &b,
            frames,
        );
        signal(&child, "-KILL");
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), None, "killed");
        let held = contents(&b);
        assert_eq!(held.status, "running ");
        assert!(held.frames >= frames, "{} frames", held.frames);
        assert_prefix(&a, &b, held.frames);
        // the last checkpoint (if one was written yet) continues the run
        if checkpoint.exists() {
            run_ok(&["run", "--restart", s(&checkpoint)]);
            assert_same_file(&a, &b);
        } else {
            assert!(
                frames < 4,
                "a checkpoint every 4000 steps by frame {frames}"
            );
        }
    }
}
