//! End-to-end tests of the `grit` program: scenes in, exit codes, messages and
//! files out.

mod common;

use common::{grit, grit_run, line_of, write_scene};

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

const TWO_SPHERES: &str = r#"
[domain]
dimension = 3

[time]
step_fraction = 0.05

[stop]
end_time = 2.0e-4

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

/// Runs a refused scene; returns stderr after checking that nothing was written.
fn refused(name: &str, text: &str) -> String {
    let dir = scratch(name);
    let scene = write_scene(&dir, text);
    let out = dir.join("out.nc");
    let o = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{name}: accepted\n{stderr}");
    assert!(
        !out.exists(),
        "{name}: an output file was written for a refused scene"
    );
    assert!(
        stderr.contains("scene.toml:"),
        "{name}: the file is not named: {stderr}"
    );
    stderr
}

#[test]
fn refusals_name_file_line_and_key() {
    let t = TWO_SPHERES.replace("damping = 0.1", "damping = 0.1\nhardness = 3.0");
    let e = refused("unknown-key", &t);
    assert!(
        e.contains("hardness") && e.contains(&format!(":{}:", line_of(&t, "hardness"))),
        "{e}"
    );

    let t = TWO_SPHERES.replace("stiffness = 1.0e5", "stiffness = -1.0e5");
    let e = refused("negative-stiffness", &t);
    assert!(
        e.contains("stiffness") && e.contains(&format!(":{}:", line_of(&t, "stiffness"))),
        "{e}"
    );

    let t = TWO_SPHERES.replace("damping = 0.1", "damping = 1.0");
    let e = refused("alpha-one", &t);
    assert!(
        e.contains("damping") && e.contains(&format!(":{}:", line_of(&t, "damping"))),
        "{e}"
    );

    let t = TWO_SPHERES.replace("radius = 0.001", "radius = 0.0");
    let e = refused("zero-radius", &t);
    assert!(
        e.contains("radius") && e.contains(&format!(":{}:", line_of(&t, "radius"))),
        "{e}"
    );

    // 10 % overlap between the two explicit spheres
    let t = TWO_SPHERES.replace("[0.0025, 0.0, 0.0]]", "[0.0018, 0.0, 0.0]]");
    let e = refused("overlap", &t);
    assert!(e.contains("overlap"), "{e}");

    // an absolute step above the critical one: the limit is in the message
    let t = TWO_SPHERES.replace("step_fraction = 0.05", "step = 1.0e-3");
    let e = refused("step-above-critical", &t);
    assert!(e.contains("critical") && e.contains("e-5"), "{e}");
}

#[test]
fn an_unwritable_summary_is_refused_before_the_run() {
    let dir = scratch("summary");
    let scene = write_scene(&dir, TWO_SPHERES);
    let out = dir.join("out.nc");
    let summary = dir.join("missing-folder").join("s.json");
    let o = grit_run(&scene, &out, &summary, &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("cannot write the summary") && stderr.contains("s.json"),
        "{stderr}"
    );
    assert!(!out.exists(), "the run went ahead");
}

#[test]
fn check_prints_the_derived_figures() {
    let dir = scratch("check");
    let scene = write_scene(&dir, TWO_SPHERES);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("particles    2 (2 free)"), "{out}");
    // Δt_c = 2 √(M/K) (√(1+α²) − α), M = m/2, m = 7800 · 4/3 π 10⁻⁹
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let critical = 2.0 * (0.5 * m / 1.0e5f64).sqrt() * ((1.0f64 + 0.01).sqrt() - 0.1);
    let line = out.lines().find(|l| l.starts_with("critical")).unwrap();
    let printed: f64 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!(
        (printed / critical - 1.0).abs() < 1e-12,
        "{line} vs {critical}"
    );
    assert!(out.contains("= 0.0500 Δt_c"), "{out}");
    // the damping ledger's first-order excess α ω Δt, ω = √(K/M):
    // 0.1 · 0.05 · 2(√1.01 − 0.1) = 9.05e-3
    let excess = 0.1 * (1.0e5 / (0.5 * m)).sqrt() * 0.05 * critical;
    assert!((excess - 9.05e-3).abs() < 5e-6, "{excess}");
    assert!(
        out.contains("damping      α ω Δt = 9.05e-3: the ledger books"),
        "{out}"
    );
    assert!(!dir.join("scene.nc").exists());
}

/// The trajectory and the summary of a run with a given thread count.
fn run_column(threads: &str, dir: &Path) -> (Vec<u8>, serde_json::Value) {
    run_column_on(Some(threads), dir)
}

/// [`run_column`], or without `--threads` when `threads` is None.
fn run_column_on(threads: Option<&str>, dir: &Path) -> (Vec<u8>, serde_json::Value) {
    let name = threads.unwrap_or("default");
    let out = dir.join(format!("column-{name}.nc"));
    let summary = dir.join(format!("column-{name}.json"));
    let mut args = vec![
        "run",
        "tests/data/small_column.toml",
        "--out",
        out.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ];
    if let Some(t) = threads {
        args.extend(["--threads", t]);
    }
    let o = grit(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    (std::fs::read(&out).unwrap(), json)
}

/// Without `--threads` a scene far below 8192 particles per thread runs on
/// one thread (more would only add their synchronisation), with the same
/// bits as any other count.
#[test]
fn a_small_scene_runs_on_one_thread_by_default() {
    let dir = scratch("default-threads");
    let (default, s) = run_column_on(None, &dir);
    let (two, _) = run_column("2", &dir);
    assert!(
        s["particles"].as_u64().unwrap() < 8192,
        "{}",
        s["particles"]
    );
    assert_eq!(s["threads"], 1);
    assert!(default == two, "trajectories differ");
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let (one, s1) = run_column("1", &dir);
    let (four, s4) = run_column("4", &dir);
    assert!(
        s1["neighbour_rebuilds"].as_u64().unwrap() > 1,
        "the run must rebuild its lists"
    );
    assert!(s1["frames"].as_u64().unwrap() >= 3);
    assert_eq!(s1["threads"], 1);
    assert_eq!(s4["threads"], 4);
    assert_eq!(s1["energies"], s4["energies"]);
    assert!(one == four, "trajectories differ between 1 and 4 threads");
}

/// A scene models only what it asks for: the mechanics-only column (no
/// `[thermal]`, no solid) has no temperature field, no joint field and no
/// thermal summary, and `grit check` says so.
#[test]
fn a_mechanics_only_scene_carries_no_thermal_or_joint_state() {
    let dir = scratch("only-what-is-asked");
    let (_, summary) = run_column("1", &dir);
    let file = netcdf::open(dir.join("column-1.nc")).unwrap();
    let names: Vec<String> = file.variables().map(|v| v.name()).collect();
    for absent in ["temperature", "bonds"] {
        assert!(!names.iter().any(|n| n == absent), "{absent} in {names:?}");
    }
    for present in ["coordinates", "radius", "dissipated"] {
        assert!(
            names.iter().any(|n| n == present),
            "{present} not in {names:?}"
        );
    }
    assert_eq!(summary["bonds"], 0);
    assert!(summary.get("thermal").is_none(), "{summary}");
    let check = grit(&["check", "tests/data/small_column.toml"]);
    let out = String::from_utf8_lossy(&check.stdout);
    assert!(out.contains("thermal      none (mechanics only)"), "{out}");
    assert!(out.contains("bonds        0"), "{out}");
}

/// Last frame's coordinates of a trajectory, flattened.
fn last_coordinates(path: &Path) -> Vec<f64> {
    let file = netcdf::open(path).unwrap();
    let frames = file.dimension("frame").unwrap().len();
    let var = file.variable("coordinates").unwrap();
    var.get_values::<f64, _>((frames - 1, .., ..)).unwrap()
}

#[test]
fn output_frequency_does_not_change_the_result() {
    let dir = scratch("every");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_column.toml"),
    )
    .unwrap();
    let mut last = Vec::new();
    for every in [10, 100] {
        let scene = dir.join(format!("every-{every}.toml"));
        std::fs::write(
            &scene,
            text.replace("every = 500", &format!("every = {every}")),
        )
        .unwrap();
        let out = dir.join(format!("every-{every}.nc"));
        let o = grit(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let file = netcdf::open(&out).unwrap();
        // frames at 0, every `every` steps of the 1500, and none extra at the end
        assert_eq!(file.dimension("frame").unwrap().len(), 1500 / every + 1);
        last.push(last_coordinates(&out));
    }
    assert!(
        last[0]
            .iter()
            .zip(&last[1])
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

/// Every touching pair of a solid's lattice gets a joint, however the
/// particles are sorted: a 30 × 6 hexagonal lattice has 29·6 + 59·5 = 469
/// joints, and 30·6 + 60·5 = 480 when periodic along x (a regression: the
/// joint search once read the cells of another grid and found 304 and 298).
#[test]
fn every_touching_pair_of_a_large_lattice_is_joined() {
    let dir = scratch("lattice-joints");
    for (periodic, expected) in [("[]", 469), ("[\"x\"]", 480)] {
        let scene = write_scene(
            &dir,
            &format!(
                r#"
[domain]
dimension = 2
periodic = {periodic}
lower = [0.0, 0.0, 0.0]
upper = [0.03, 0.0, 0.015]

[time]
step_fraction = 0.2

[stop]
steps = 10

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e8

[[solid]]
name = "plate"
stiffness = 1.0e8
tangential_stiffness = 5.0e7
unbreakable = true

[[lattice]]
material = "steel"
solid = "plate"
kind = "hexagonal"
origin = [0.00025, 0.0, 0.0005]
count = [30, 1, 6]
radius = 0.0005
"#
            ),
        );
        let o = grit(&["check", scene.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8_lossy(&o.stdout);
        let bonds = out
            .lines()
            .find_map(|l| l.strip_prefix("bonds"))
            .map(|v| v.trim().parse::<usize>().unwrap())
            .unwrap();
        assert_eq!(bonds, expected, "periodic = {periodic}");
    }
}

/// `grit check scene.toml | head`: a closed standard output ends grit
/// quietly with success, for a command that prints many lines (check) and
/// one that prints as it goes (bench, which then stops).
#[test]
fn a_closed_standard_output_ends_grit_quietly() {
    let dir = scratch("closed-pipe");
    let scene = write_scene(&dir, TWO_SPHERES);
    let closed = || {
        let (reader, writer) = std::io::pipe().expect("a pipe");
        drop(reader); // every write now fails with EPIPE
        std::process::Stdio::from(writer)
    };
    // a bed of 4 × 4 × 4 touching unit spheres (LAMMPS data, granular style)
    let mut bed = String::from("tiny bed\n\n64 atoms\n1 atom types\n\n");
    bed += "0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n\nAtoms\n\n";
    for k in 0..64 {
        let (x, y, z) = (k % 4, k / 4 % 4, k / 16);
        bed += &format!("{} 1 1 1 {}.5 {}.5 {}.5 0 0 0\n", k + 1, x, y, z);
    }
    let data = dir.join("bed.data");
    std::fs::write(&data, bed).unwrap();
    let bench = [
        "bench",
        "--data",
        data.to_str().unwrap(),
        "--threads",
        "1,1,1",
        "--steps",
        "2",
        "--warmup",
        "0",
        "--repeats",
        "1",
    ];
    let runs: [&[&str]; 2] = [&["check", scene.to_str().unwrap()], &bench];
    for args in runs {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_grit"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(closed())
            .output()
            .expect("grit runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{args:?}: {:?} {err}", o.status);
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

/// `--threads` beyond 8 per core is refused before anything is written,
/// with the limit; so is 0. Each command that takes a count checks it.
#[test]
fn a_thread_count_far_above_the_cores_is_refused() {
    let dir = scratch("threads");
    let scene = write_scene(&dir, TWO_SPHERES);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let limit = 8 * cores;
    let out = dir.join("run.nc");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let fmu_dir = dir.join("fmu");
    let too_many = (limit + 1).to_string();
    let runs: [Vec<&str>; 4] = [
        vec!["run", s, "--out", o, "--threads", "100000"],
        vec!["run", s, "--out", o, "--threads", &too_many],
        vec![
            "study",
            s,
            "--vary",
            "step_fraction=0.1",
            "--threads",
            &too_many,
        ],
        vec![
            "fmu",
            s,
            "--out-dir",
            fmu_dir.to_str().unwrap(),
            "--threads",
            &too_many,
        ],
    ];
    for args in &runs {
        let r = grit(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} ran");
        assert!(
            err.contains(&format!(
                "is more than 8 per core ({limit} on the {cores} cores here)"
            )),
            "{args:?}: {err}"
        );
    }
    let r = grit(&["run", s, "--out", o, "--threads", "0"]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--threads must be at least 1"));
    assert!(!out.exists(), "a refused run wrote its trajectory");
    assert!(!fmu_dir.exists(), "a refused export wrote its folder");
    // the limit itself runs
    let r = grit(&["run", s, "--out", o, "--threads", &limit.to_string()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}

/// Every output path is checked before the run: a folder where a file goes,
/// a file where a folder goes, each answered with what grit was doing, the
/// path and the part in the way, never a bare OS error; nothing is written.
#[test]
fn output_paths_in_the_way_are_refused_in_words() {
    let dir = scratch("paths");
    let scene = write_scene(&dir, TWO_SPHERES);
    let s = scene.to_str().unwrap();
    let file = dir.join("afile");
    std::fs::write(&file, "x").unwrap();
    let folder = dir.join("adir");
    std::fs::create_dir(&folder).unwrap();
    let (f, d) = (file.to_str().unwrap(), folder.to_str().unwrap());
    let ok = dir.join("ok.nc");
    let o = ok.to_str().unwrap();
    let under = format!("{f}/x");
    let cases: [(Vec<&str>, String); 8] = [
        (
            vec!["run", s, "--out", &under],
            format!("cannot write the trajectory {under}: {f} is a file, not a folder"),
        ),
        (
            vec!["run", s, "--out", d],
            format!("cannot write the trajectory {d}: it is a folder"),
        ),
        (
            vec!["run", s, "--out", o, "--summary", d],
            format!("cannot write the summary {d}: it is a folder"),
        ),
        (
            vec!["run", s, "--out", o, "--summary", &under],
            format!("cannot write the summary {under}: {f} is a file"),
        ),
        (
            vec!["run", s, "--out", o, "--checkpoint", &under],
            format!("cannot write the checkpoint {under}: {f} is a file"),
        ),
        (
            vec!["fmu", s, "--out-dir", f],
            format!("cannot create the folder {f}: a file of that name exists"),
        ),
        (
            vec!["fmu", s, "--out-dir", &under],
            format!("cannot create the folder {under}: {f} is a file, not a folder"),
        ),
        (
            vec!["study", s, "--vary", "step_fraction=0.1", "--out-dir", f],
            format!("cannot create the folder {f}: a file of that name exists"),
        ),
    ];
    for (args, message) in &cases {
        let r = grit(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} ran");
        assert!(err.contains(message.as_str()), "{args:?}: {err}");
        assert!(!err.contains("os error"), "{args:?}: {err}");
    }
    assert!(!ok.exists(), "a refused run wrote its trajectory");
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 0);
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}

/// A scene whose numbers are each in range but whose derived quantities
/// are not (a mass that underflows, a critical step of 0, a kinetic energy
/// that overflows, a run the clock would never finish) is refused at set-up
/// by `check` and `run`, at the key that leads there; `check` prints no
/// NaN, inf or zero step for the scenes it accepts.
#[test]
fn derived_quantities_out_of_range_are_refused_at_their_keys() {
    let cases = [
        // (key = value, the line refused, the key refused, words of the message)
        (
            "density = 7800.0",
            "density = 1.0e-300",
            "density",
            "density",
            "mass is",
        ),
        (
            "stiffness = 1.0e5",
            "stiffness = 1.0e300",
            "[time]",
            "step_fraction",
            "critical step Δt_c is 0e0",
        ),
        (
            "end_time = 2.0e-4",
            "end_time = 1.0e300",
            "end_time",
            "end_time",
            "more than 2⁵³",
        ),
        (
            "step_fraction = 0.05",
            "step_fraction = 1.0e-300",
            "end_time",
            "end_time",
            "more than 2⁵³",
        ),
        (
            "[[1.0, 0.0, 0.0], [-1.0",
            "[[1.0e200, 0.0, 0.0], [-1.0",
            "velocities",
            "velocities[0]",
            "kinetic energy",
        ),
    ];
    for (from, to, at, key, words) in cases {
        let text = TWO_SPHERES.replace(from, to);
        let err = refused(&format!("derived-{key}"), &text);
        let line = line_of(&text, at);
        assert!(err.contains(&format!("scene.toml:{line}:")), "{to}: {err}");
        assert!(err.contains(&format!("key '{key}'")), "{to}: {err}");
        assert!(err.contains(words), "{to}: {err}");
        let dir = scratch(&format!("derived-check-{key}"));
        let o = grit(&["check", write_scene(&dir, &text).to_str().unwrap()]);
        assert!(!o.status.success(), "check accepted {to}");
    }
    // an accepted scene at the edges of its ranges prints finite figures
    let text = TWO_SPHERES
        .replace("density = 7800.0", "density = 1.0e-100")
        .replace("stiffness = 1.0e5", "stiffness = 1.0e100")
        .replace("end_time = 2.0e-4", "end_time = 1.0e-104");
    let dir = scratch("derived-finite");
    let o = grit(&["check", write_scene(&dir, &text).to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // as words: "meminfo" holds "inf"
    let words: Vec<&str> = out
        .split(|c: char| !(c.is_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .collect();
    for bad in ["NaN", "inf", "-inf", "0e0"] {
        assert!(!words.contains(&bad), "{bad} in:\n{out}");
    }
}
