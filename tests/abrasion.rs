//! End-to-end tests of the abrasion scenes (paper Fig. 2, Fig. 3, Table 1) on
//! the reduced scene tests/data/abrasion_small.toml: the run stops by the
//! detached condition, the broken-joint profile adds up, the plates stay whole,
//! the fit is there, and `grit plot --compare` draws the profiles.

mod common;

use common::{grit, stderr};

use std::path::{Path, PathBuf};

const SMALL: &str = "tests/data/abrasion_small.toml";
/// Plates of the small scene and particles per plate (the last block of the file).
const PLATES: usize = 3;
const SIZE: usize = 4;

fn scratch(name: &str) -> PathBuf {
    common::scratch("abrasion", name)
}

/// Runs the small scene with `threads`; returns the trajectory and the summary.
fn run_small(dir: &Path, threads: &str) -> (PathBuf, serde_json::Value) {
    let out = dir.join(format!("small-{threads}.nc"));
    let summary = dir.join(format!("small-{threads}.json"));
    let json = common::run_with_summary(Path::new(SMALL), &out, &summary, threads);
    (out, json)
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_small_abrasion_scene_counts_its_damage_by_depth() {
    let dir = scratch("run");
    let (nc, s) = run_small(&dir, "2");
    // stopped by the detached condition, not the safety end_time
    let reason = s["stop_reason"].as_str().unwrap();
    assert!(reason.contains("detached from solid 'silica'"), "{reason}");
    assert!(s["detached"]["silica"].as_u64().unwrap() >= 10);
    assert_eq!(s["detached"]["plates"], 0);

    let d = &s["damage"];
    assert_eq!(d["solid"], "silica");
    let hist = numbers(&d["broken_bonds_by_depth"]);
    assert_eq!(hist.len(), 10);
    let beyond = d["beyond_max_depth"].as_u64().unwrap();
    let total = hist.iter().sum::<f64>() as u64 + beyond;
    // every broken joint of the run is a silica joint, and each is in the profile
    assert_eq!(total, d["broken_bonds"].as_u64().unwrap());
    assert_eq!(total, s["broken_bonds"].as_u64().unwrap());
    assert!(total >= 10, "{total}");
    assert_eq!(
        numbers(&d["depth"]),
        (0..10).map(|k| k as f64 + 0.5).collect::<Vec<_>>()
    );
    let joints = numbers(&d["joints_by_depth"]);
    assert!(
        hist.iter().zip(&joints).all(|(b, j)| b <= j),
        "{hist:?} {joints:?}"
    );
    // the mean radius of the silica discs (0.7–1.3 mm and the 1 mm wall row)
    let r = d["mean_radius"].as_f64().unwrap();
    assert!((0.9e-3..1.1e-3).contains(&r), "{r}");

    // the fit: a finite, positive decay length in mean radii
    let fit = &d["fit"];
    let lambda = fit["decay_length"].as_f64().expect("a fit");
    assert!(lambda.is_finite() && lambda > 0.0, "{lambda}");
    let r2 = fit["r_squared"].as_f64().unwrap();
    assert!(r2 > 0.0 && r2 <= 1.0, "{r2}");
    assert!(d["fit_failure"].is_null());

    // per frame: the histogram only grows, and its last frame is the summary's
    let frames = s["frames"].as_u64().unwrap() as usize;
    let series = common::values(&nc, "broken_bonds_by_depth");
    assert_eq!(series.len(), 10 * frames);
    let rows: Vec<&[f64]> = series.chunks(10).collect();
    assert!(rows[0].iter().all(|&n| n == 0.0));
    for w in rows.windows(2) {
        assert!(w[0].iter().zip(w[1]).all(|(a, b)| a <= b));
    }
    assert_eq!(rows[frames - 1], &hist[..]);
    let depth = common::values(&nc, "damage_depth");
    assert_eq!(&depth[depth.len() - 10..], &numbers(&d["depth"])[..]);

    // the plates are unbreakable: every plate keeps its 3 joints (ends 1, middle 2)
    let bonds = common::values(&nc, "bonds");
    let n = s["particles"].as_u64().unwrap() as usize;
    let last = &bonds[bonds.len() - n..];
    let plates = &last[n - PLATES * SIZE..];
    for plate in plates.chunks(SIZE) {
        assert_eq!(plate, [1.0, 2.0, 2.0, 1.0], "{plates:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_profile_does_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let (_, one) = run_small(&dir, "1");
    let (_, two) = run_small(&dir, "2");
    assert_eq!(one["steps"], two["steps"]);
    assert_eq!(
        one["damage"]["broken_bonds_by_depth"],
        two["damage"]["broken_bonds_by_depth"]
    );
    assert_eq!(one["damage"]["fit"], two["damage"]["fit"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_compare_draws_the_profiles_on_one_figure() {
    let dir = scratch("compare");
    let (nc, _) = run_small(&dir, "2");
    // a second run under a higher load, for a second profile
    let text = std::fs::read_to_string(SMALL)
        .unwrap()
        .replace("force = -2000.0", "force = -2600.0")
        .replace(
            "title = \"abrasion small\"",
            "title = \"abrasion small, heavier\"",
        );
    let heavier = dir.join("heavier.toml");
    std::fs::write(&heavier, text).unwrap();
    let copy = dir.join("heavier.nc");
    let o = grit(&[
        "run",
        heavier.to_str().unwrap(),
        "--out",
        copy.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = dir.join("figures").join("fig3.png");
    let o = grit(&[
        "plot",
        "--compare",
        nc.to_str().unwrap(),
        copy.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        png.display().to_string()
    );
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1000, 700));
    // not blank: both runs' colours (Tableau blue and orange), axes and text
    for c in [[31u8, 119, 180], [255, 127, 14]] {
        let n = img.pixels().filter(|p| p.0 == c).count();
        assert!(n > 200, "{n} pixels of {c:?}");
    }
    let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
    assert!(dark > 2000, "{dark} dark pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_compare_refuses_files_without_a_profile() {
    let dir = scratch("compare-refused");
    let scene = dir.join("two.toml");
    std::fs::write(
        &scene,
        r#"
[domain]
dimension = 3

[time]
step_fraction = 0.1

[stop]
steps = 10

[[material]]
name = "m"
density = 1.0
stiffness = 1.0

[[particles]]
material = "m"
positions = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]]
radius = 1.0
"#,
    )
    .unwrap();
    let plain = dir.join("two.nc");
    let o = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = dir.join("fig.png");
    let o = grit(&[
        "plot",
        "--compare",
        plain.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("two.nc") && msg.contains("`broken_bonds_by_depth`"),
        "{msg}"
    );
    assert!(msg.contains("[damage]"), "{msg}");
    assert!(!png.exists());
    let o = grit(&[
        "plot",
        "--compare",
        plain.to_str().unwrap(),
        "--out",
        dir.join("fig.jpg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("give --out FILE.png"), "{}", stderr(&o));
    let o = grit(&["plot", "--compare", dir.join("absent.nc").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("absent.nc") && stderr(&o).contains("no such file"));
    // neither a file nor --compare: clap's usage error
    let o = grit(&["plot"]);
    assert!(!o.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}
