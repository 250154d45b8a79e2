//! The memory estimate (docs/memory.md): a scene that does not fit is
//! refused before it is built, at the key that sets its size, with the
//! estimate and what is available; the estimate holds against the peak the
//! kernel measures.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{read_summary, scratch, write_scene};

/// `grit ARGS` with `GRIT_MEMORY_LIMIT` set to `limit`.
fn grit_within(limit: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("GRIT_MEMORY_LIMIT", limit)
        .output()
        .expect("grit runs")
}

/// A scene of one lattice of `count` cells (`kind`, 2D or 3D), `steps`
/// steps; `solid`: its particles joined; `thermal`: heat with `solver`.
fn lattice(
    count: [u64; 3],
    dimension: u32,
    solid: bool,
    thermal: Option<&str>,
    steps: u64,
) -> String {
    let kind = if dimension == 2 { "hexagonal" } else { "fcc" };
    let mut s = format!(
        "title = \"memory\"\n[domain]\ndimension = {dimension}\n[time]\nstep_fraction = 0.1\n\
         [stop]\nsteps = {steps}\n[output]\nevery = {steps}\nfile = \"out.nc\"\n\
         [[material]]\nname = \"m\"\ndensity = 1000.0\nstiffness = 1.0e5\ndamping = 0.3\nfriction = 0.3\n"
    );
    if solid {
        s += "[[solid]]\nname = \"s\"\nstiffness = 1.0e5\ntangential_stiffness = 1.0e5\ndamping = 0.1\nyield_force = 1.0e9\n";
    }
    s += &format!(
        "[[lattice]]\nmaterial = \"m\"\nkind = \"{kind}\"\norigin = [0.0, 0.0, 0.0]\ncount = [{}, {}, {}]\nradius = 0.001\n",
        count[0], count[1], count[2]
    );
    if solid {
        s += "solid = \"s\"\n";
    }
    if let Some(solver) = thermal {
        s += &format!(
            "[thermal]\ninitial_temperature = 293.0\nsolver = \"{solver}\"\n\
             [[thermal.material]]\nmaterial = \"m\"\nconductivity = 10.0\nspecific_heat = 500.0\n"
        );
    }
    s
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout)
}

#[test]
fn a_scene_larger_than_the_memory_is_refused_at_its_size_key_before_it_is_built() {
    let dir = scratch("memory", "refused");
    // 4 · 160³ = 16.4 million particles: about 13 GiB, refused at a 1 GiB limit
    let scene = write_scene(&dir, &lattice([160, 160, 160], 3, false, None, 10));
    let s = scene.to_str().unwrap();
    let out = dir.join("out.nc");
    for args in [
        vec!["check", s],
        vec!["run", s, "--out", out.to_str().unwrap()],
    ] {
        let started = std::time::Instant::now();
        let r = grit_within("1G", &args);
        let err = text(&r);
        assert!(!r.status.success(), "{args:?} ran: {err}");
        // refused before the 16 million particles were made (that alone takes
        // seconds and gigabytes)
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{args:?}: took {:?}",
            started.elapsed()
        );
        assert!(
            err.contains(&format!(
                "{s}:21: [[lattice]] #1 key 'count': the scene needs about"
            )),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("and 1.0 GiB is available (GRIT_MEMORY_LIMIT)"),
            "{err}"
        );
        assert!(
            err.contains("particles ") && err.contains("neighbour pairs "),
            "{err}"
        );
        assert!(!out.exists(), "{args:?} left an output file");
    }
}

#[test]
fn a_cholesky_factor_too_large_is_refused_at_the_solver_key() {
    let dir = scratch("memory", "factor");
    // 3D, 4 · 20³ = 32,000 particles: the direct solver's factor (~80 MiB)
    // is the largest part
    let scene = write_scene(&dir, &lattice([20, 20, 20], 3, false, Some("direct"), 10));
    let r = grit_within("150M", &["check", scene.to_str().unwrap()]);
    let err = text(&r);
    assert!(!r.status.success(), "{err}");
    assert!(
        err.contains("[thermal] key 'solver': the scene needs about"),
        "{err}"
    );
    assert!(err.contains("heat: Cholesky factor"), "{err}");
    // the iterative solver holds no factor: the same scene fits
    let cg = write_scene(
        &dir,
        &lattice([20, 20, 20], 3, false, Some("iterative"), 10),
    );
    let r = grit_within("150M", &["check", cg.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r));
}

#[test]
fn a_limit_that_is_not_a_size_is_refused_in_words() {
    let dir = scratch("memory", "limit");
    let scene = write_scene(&dir, &lattice([2, 2, 2], 3, false, None, 10));
    let r = grit_within("lots", &["check", scene.to_str().unwrap()]);
    let err = text(&r);
    assert!(!r.status.success());
    assert!(
        err.contains("GRIT_MEMORY_LIMIT = \"lots\" is not a size"),
        "{err}"
    );
}

#[test]
fn check_prints_the_whole_estimate() {
    let dir = scratch("memory", "check");
    let scene = write_scene(&dir, &lattice([10, 10, 10], 3, true, Some("auto"), 10));
    let r = grit_within("20G", &["check", scene.to_str().unwrap()]);
    let out = text(&r);
    assert!(r.status.success(), "{out}");
    for part in [
        "memory       about ",
        "available (GRIT_MEMORY_LIMIT)",
        "  particles ",
        "  neighbour pairs ",
        "  solid joints ",
        "  heat: nodes ",
        "  heat: conductances ",
        "  heat: Cholesky factor ",
        "  solver arrays made ",
    ] {
        assert!(out.contains(part), "no {part:?} in\n{out}");
    }
}

/// A multigrid hierarchy is estimated where one may be held: the
/// preconditioner asked for, or the automatic one from the size where it may
/// pick multigrid (20,000 nodes); not for Chebyshev, nor below that size.
#[test]
fn a_multigrid_hierarchy_is_estimated_where_one_may_be_held() {
    let dir = scratch("memory", "multigrid");
    let part = "  heat: multigrid hierarchy ";
    // fcc: 4 particles per cell
    for (count, preconditioner, expected) in [
        (10, "multigrid", true),
        (20, "auto", true),
        (10, "auto", false),
        (20, "chebyshev4", false),
    ] {
        // without the key, the automatic choice
        let key = match preconditioner {
            "auto" => String::new(),
            p => format!("preconditioner = \"{p}\"\n"),
        };
        let scene_text = lattice([count, count, count], 3, false, Some("iterative"), 10).replace(
            "solver = \"iterative\"\n",
            &format!("solver = \"iterative\"\n{key}"),
        );
        let scene = write_scene(&dir, &scene_text);
        let r = grit_within("20G", &["check", scene.to_str().unwrap()]);
        let out = text(&r);
        assert!(r.status.success(), "{out}");
        assert_eq!(
            out.contains(part),
            expected,
            "{preconditioner}, {} particles:\n{out}",
            4 * count * count * count
        );
    }
}

/// Runs `text` and gives the summary's estimate over the measured peak.
fn estimate_over_peak(dir: &Path, name: &str, scene_text: &str) -> (f64, f64) {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, scene_text).unwrap();
    let out = dir.join(format!("{name}.nc"));
    let summary = dir.join(format!("{name}.json"));
    let r = common::grit_run(&scene, &out, &summary, &["--threads", "1"]);
    assert!(r.status.success(), "{name}: {}", text(&r));
    let s = read_summary(&summary);
    let estimate = s["memory_estimate_bytes"].as_f64().unwrap();
    let peak = s["peak_memory_bytes"].as_f64().unwrap();
    (estimate / peak, peak)
}

#[test]
fn the_estimate_holds_against_the_measured_peak() {
    let dir = scratch("memory", "peak");
    // large enough that the particles, not the program, make the peak
    let cases = [
        ("mechanics_3d", lattice([30, 30, 30], 3, false, None, 10)),
        ("joints_3d", lattice([30, 30, 30], 3, true, None, 10)),
        ("joints_2d", lattice([400, 1, 400], 2, true, None, 10)),
        (
            "coupled_3d_cg",
            lattice([20, 20, 20], 3, false, Some("iterative"), 10),
        ),
        (
            "coupled_2d_direct",
            lattice([200, 1, 200], 2, false, Some("direct"), 10),
        ),
    ];
    let mut report = Vec::new();
    for (name, scene) in &cases {
        let (ratio, peak) = estimate_over_peak(&dir, name, scene);
        report.push(format!(
            "{name}: estimate / peak = {ratio:.2} (peak {:.0} MiB)",
            peak / 1048576.0
        ));
        assert!(
            (1.0..=2.0).contains(&ratio),
            "{name}: the estimate is {ratio:.2} × the measured peak ({:.0} MiB); it must lie in [1, 2]\n{}",
            peak / 1048576.0,
            report.join("\n")
        );
    }
    eprintln!("{}", report.join("\n"));
}
