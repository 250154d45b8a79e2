//! End-to-end tests of `grit study` (issue 7) on the small scenes of
//! tests/data: the reference row, convergence in the communication ratio and
//! in the step fraction, the CSV and the PNG, the reference rules, refusals.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("study", name)
}

/// `grit study SCENE ARGS --out-dir DIR --threads 1`: checks that it
/// succeeded and returns stdout.
fn study(scene: &str, args: &[&str], dir: &Path) -> String {
    let mut all = vec!["study", scene];
    all.extend(args);
    all.extend(["--out-dir", dir.to_str().unwrap(), "--threads", "1"]);
    let o = common::grit(&all);
    assert!(o.status.success(), "{}", common::stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The CSV: its header and one map per row.
fn csv(dir: &Path) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let text = std::fs::read_to_string(dir.join("study.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), head.len(), "{l}");
            head.iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect();
    (head, rows)
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = '{}' is not a number", row[key]))
}

#[test]
fn errors_shrink_with_the_communication_ratio_and_the_reference_has_none() {
    let dir = scratch("ratio");
    let out = study(
        "tests/data/small_sliding.toml",
        &["--vary", "ratio=100,10,1"],
        &dir,
    );
    let (head, rows) = csv(&dir);
    let expected = [
        "setting",
        "reference",
        "ratio",
        "status",
        "steps",
        "time",
        "wall_seconds",
        "particle_steps_per_second",
        "heat_partition_value",
        "heat_partition_error",
        "temperature_value",
        "temperature_error",
        "energy_balance_value",
        "energy_balance_error",
    ];
    assert_eq!(head, expected);
    assert_eq!(rows.len(), 3);
    // finest: the smallest ratio, setting 3
    assert_eq!(
        (rows[2]["ratio"].as_str(), rows[2]["reference"].as_str()),
        ("1", "1")
    );
    assert!(rows[..2].iter().all(|r| r["reference"] == "0"));
    for key in ["heat_partition_error", "temperature_error"] {
        assert_eq!(num(&rows[2], key), 0.0, "{key}");
    }
    for r in &rows {
        assert_eq!(r["status"], "ok");
        assert!(num(r, "wall_seconds") > 0.0 && num(r, "particle_steps_per_second") > 0.0);
    }
    // one-way coupled: the mechanics is the same for every n, and the
    // temperatures converge in n to first order (docs/coupling.md: 0.0065,
    // 0.061 K for n = 10, 100 on this scene); a rate of 10 ± a factor 2
    let (e100, e10) = (
        num(&rows[0], "temperature_error"),
        num(&rows[1], "temperature_error"),
    );
    assert!(e10 > 0.0 && e100 > e10, "{e100} {e10}");
    assert!((5.0..20.0).contains(&(e100 / e10)), "rate {}", e100 / e10);
    let (h100, h10) = (
        num(&rows[0], "heat_partition_error"),
        num(&rows[1], "heat_partition_error"),
    );
    assert!(h10 > 0.0 && h100 > h10, "{h100} {h10}");
    // the energy balance of the mechanics does not depend on n
    assert_eq!(
        rows[0]["energy_balance_value"],
        rows[2]["energy_balance_value"]
    );
    // the table: a header and the three settings, the reference starred
    assert!(
        out.contains("temperature") && out.lines().any(|l| l.starts_with("3* ")),
        "{out}"
    );
    let png = std::fs::read(dir.join("study.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000);
    assert!(
        !std::fs::read_dir(&dir).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".tmp"))
    );
}

#[test]
fn the_energy_residual_shrinks_with_the_step_and_all_runs_cover_the_same_time() {
    let dir = scratch("step");
    study(
        "tests/data/small_sliding.toml",
        &["--vary", "step_fraction=0.2,0.1,0.05", "--vary", "ratio=10"],
        &dir,
    );
    let (_, rows) = csv(&dir);
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[2]["reference"], "1");
    // the scene stops after 6000 steps at 0.2: every setting stops at that time
    let steps: Vec<f64> = rows.iter().map(|r| num(r, "steps")).collect();
    assert_eq!(steps, [6000.0, 12000.0, 24000.0]);
    let t0 = num(&rows[0], "time");
    assert!(rows.iter().all(|r| (num(r, "time") - t0).abs() < 1e-9 * t0));
    // the mechanics books damping with half-step velocities: O(Δt) drift
    // (docs/mechanics.md); halving the step divides it by 1.5 to 4
    let r: Vec<f64> = rows
        .iter()
        .map(|r| num(r, "energy_balance_value"))
        .collect();
    for k in 0..2 {
        assert!((1.5..4.0).contains(&(r[k] / r[k + 1])), "residuals {r:?}");
    }
}

#[test]
fn a_reference_outside_the_settings_is_run_apart() {
    let dir = scratch("apart");
    let out = study(
        "tests/data/abrasion_small.toml",
        &["--vary", "skin=0.2,0.5", "--reference", "skin=0.3"],
        &dir,
    );
    let (head, rows) = csv(&dir);
    for key in [
        "damage_profile_error",
        "damage_decay_error",
        "energy_balance_error",
    ] {
        assert!(head.iter().any(|h| h == key), "{head:?}");
    }
    assert_eq!(rows.len(), 3);
    assert_eq!(
        rows.iter()
            .map(|r| (r["setting"].as_str(), r["reference"].as_str()))
            .collect::<Vec<_>>(),
        [("1", "0"), ("2", "0"), ("ref", "1")]
    );
    assert_eq!(rows[2]["skin"], "0.3");
    assert_eq!(num(&rows[2], "damage_profile_error"), 0.0);
    assert!(num(&rows[0], "damage_profile_error") >= 0.0);
    assert!(out.contains("run apart"), "{out}");
    assert!(dir.join("ref.toml").exists() && dir.join("ref.nc").exists());
}

#[test]
fn a_setting_number_is_a_reference_and_scenes_declare_their_results() {
    let dir = scratch("index");
    let text = std::fs::read_to_string("tests/data/small_column.toml").unwrap()
        + "\n[study]\nresults = [\"positions\", \"energy_balance\"]\n";
    let scene = common::write_scene(&dir, &text);
    study(
        scene.to_str().unwrap(),
        &["--vary", "skin=0.1,0.4", "--reference", "2"],
        &dir.join("out"),
    );
    let (head, rows) = csv(&dir.join("out"));
    assert!(
        head.contains(&"positions_error".to_string())
            && !head.iter().any(|h| h.starts_with("temperature"))
    );
    assert_eq!(rows[1]["reference"], "1");
    assert_eq!(num(&rows[1], "positions_error"), 0.0);
    // the skin changes which pairs are listed, not the forces: measured
    // exactly 0 here (the energy sums differ in the 12th digit)
    let e = num(&rows[0], "positions_error");
    assert!((0.0..1e-3).contains(&e), "{e}");
}

#[test]
fn bad_knobs_and_values_are_refused_before_anything_runs() {
    let dir = scratch("refused");
    let d = dir.to_str().unwrap();
    let sliding = "tests/data/small_sliding.toml";
    for (scene, args, says) in [
        (
            sliding,
            vec!["--vary", "stepsize=0.1"],
            vec!["--vary stepsize=0.1", "unknown knob 'stepsize'"],
        ),
        (
            sliding,
            vec!["--vary", "ratio=10,0"],
            vec![
                "--vary ratio=10,0 (value 0)",
                "s2.toml:",
                "[coupling] key 'ratio': must be ≥ 1, got 0",
            ],
        ),
        (
            sliding,
            vec![
                "--vary",
                "ratio=10",
                "--vary",
                "integrator=backward_euler,implicit",
            ],
            vec![
                "--vary integrator=backward_euler,implicit (value implicit)",
                "[thermal] key 'integrator'",
            ],
        ),
        (
            sliding,
            vec!["--vary", "time.stepfraction=0.1"],
            vec![
                "--vary time.stepfraction=0.1",
                "key 'stepfraction': unknown key; did you mean 'step_fraction'?",
            ],
        ),
        (
            "tests/data/small_column.toml",
            vec!["--vary", "scheme=parallel"],
            vec![
                "--vary scheme=parallel",
                "[coupling] needs a [thermal] section",
            ],
        ),
        (
            sliding,
            vec!["--vary", "ratio=1,10", "--reference", "3"],
            vec!["--reference 3: there are settings 1 to 2"],
        ),
        (
            sliding,
            vec!["--vary", "ratio=1,10", "--reference", "skin=0.3"],
            vec!["'skin' is not a varied knob"],
        ),
        (
            sliding,
            vec!["--vary", "ratio=10", "--repeat", "0"],
            vec!["--repeat must be at least 1"],
        ),
    ] {
        let mut all = vec!["study", scene];
        all.extend(&args);
        all.extend(["--out-dir", d]);
        let o = common::grit(&all);
        let err = common::stderr(&o);
        assert!(!o.status.success(), "{args:?} ran");
        for s in says {
            assert!(err.contains(s), "{args:?}: '{s}' not in {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            !dir.join("study.csv").exists() && !dir.join("s1.nc").exists(),
            "{args:?} ran"
        );
    }
}

/// `--repeat 3`: each setting runs three times, the repeats agree (grit is
/// deterministic; a difference would stop the study), and the CSV's wall
/// time is the median of the three printed on stderr.
#[test]
fn repeated_runs_give_the_median_wall_time() {
    let dir = scratch("repeat");
    let out = dir.join("out");
    let o = common::grit(&[
        "study",
        "tests/data/small_column.toml",
        "--vary",
        "skin=0.2",
        "--repeat",
        "3",
        "--threads",
        "1",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    let err = common::stderr(&o);
    assert!(o.status.success(), "{err}");
    // "study: setting 1: 3 runs, wall seconds A, B, C; median M"
    let line = err
        .lines()
        .find(|l| l.starts_with("study: setting 1: 3 runs, wall seconds "))
        .unwrap_or_else(|| panic!("no repeat line in {err}"));
    let (each, median) = line
        .trim_start_matches("study: setting 1: 3 runs, wall seconds ")
        .split_once("; median ")
        .unwrap();
    let walls: Vec<f64> = each.split(", ").map(|w| w.parse().unwrap()).collect();
    assert_eq!(walls.len(), 3, "{line}");
    assert!(walls.windows(2).all(|w| w[0] <= w[1]), "sorted: {line}");
    let median: f64 = median.parse().unwrap();
    assert_eq!(median, walls[1], "{line}");
    let (_, rows) = csv(&out);
    assert_eq!(rows.len(), 1);
    assert_eq!(num(&rows[0], "wall_seconds"), median);
    let steps = num(&rows[0], "steps");
    let rate = num(&rows[0], "particle_steps_per_second");
    assert!(
        (rate * median / (450.0 + 64.0) / steps - 1.0).abs() < 1e-12,
        "rate {rate} at {median} s for {steps} steps"
    );
}
