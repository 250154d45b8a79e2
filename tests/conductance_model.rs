//! `[thermal] conductance` end to end: the dimension's default law named by
//! its keyword gives the same temperatures as the scene without the key (2D
//! discs, 3D spheres), an unknown keyword is refused with the known ones, and
//! a model of the other dimension is refused with the reason, at the key's line.

mod common;
use common::*;
use std::path::Path;

/// tests/data/small_sliding.toml (2D, coupled), its `[thermal]` given `extra`.
fn sliding(extra: &str) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml"),
    )
    .unwrap();
    assert_eq!(text.matches("\n[thermal]\n").count(), 1);
    text.replace("\n[thermal]\n", &format!("\n[thermal]\n{extra}"))
        .replace("steps = 6000", "steps = 2000")
}

/// tests/data/small_column.toml (3D), 4000 steps, made coupled: the floor
/// held at 350 K.
fn column(extra: &str) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_column.toml"),
    )
    .unwrap();
    let text = text.replace("steps = 1500", "steps = 4000");
    format!(
        "{text}\n[thermal]\n{extra}\n[[thermal.material]]\nmaterial = \"glass\"\n\
         conductivity = 1.0\nspecific_heat = 800.0\n\n[[thermal.imposed]]\n\
         group = \"floor\"\ntemperature = 350.0\n"
    )
}

/// The temperatures of a run of `text` (named `name` in `dir`).
fn temperatures(dir: &Path, name: &str, text: &str) -> Vec<f64> {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{name}.nc"));
    let o = grit_run(&scene, &out, &dir.join(format!("{name}.json")), &[]);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    values(&out, "temperature")
}

/// `grit check` of `text`: refused, its stderr.
fn refused(dir: &Path, text: &str) -> String {
    let scene = write_scene(dir, text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    assert!(!o.status.success(), "accepted");
    stderr(&o)
}

#[test]
fn the_default_law_by_its_keyword_gives_the_same_run() {
    let dir = scratch("conductance", "same");
    for (name, default, named) in [
        (
            "2d",
            sliding(""),
            sliding("conductance = \"disc_constriction\"\n"),
        ),
        (
            "3d",
            column(""),
            column("conductance = \"batchelor_obrien\"\n"),
        ),
    ] {
        let a = temperatures(&dir, &format!("{name}-default"), &default);
        let b = temperatures(&dir, &format!("{name}-named"), &named);
        // heat reached free particles: the comparison is not of the
        // initial (293.15 K) and imposed (293.15 K, 350 K) values alone
        let warmed = a
            .iter()
            .filter(|&&t| (t - 293.15).abs() > 1e-9 && (t - 350.0).abs() > 1e-9)
            .count();
        println!("{name}: {warmed} temperatures off the initial and imposed values");
        assert!(warmed > 100, "{name}: only {warmed} temperatures changed");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{name}");
    }
}

#[test]
fn an_unknown_keyword_is_refused_with_the_known_ones() {
    let dir = scratch("conductance", "unknown");
    let text = sliding("conductance = \"lens\"\n");
    let line = text
        .lines()
        .position(|l| l.starts_with("conductance"))
        .unwrap()
        + 1;
    let e = refused(&dir, &text);
    assert!(e.contains(&format!("scene.toml:{line}")), "{e}");
    assert!(
        e.contains("must be one of \"batchelor_obrien\", \"disc_constriction\", got \"lens\""),
        "{e}"
    );
}

#[test]
fn a_model_of_the_other_dimension_is_refused_with_the_reason() {
    let dir = scratch("conductance", "dimension");
    let e = refused(&dir, &sliding("conductance = \"batchelor_obrien\"\n"));
    assert!(
        e.contains("\"batchelor_obrien\" holds in 3D only, and the scene is 2D: "),
        "{e}"
    );
    assert!(e.contains("per unit thickness"), "{e}");
    let e = refused(&dir, &column("conductance = \"disc_constriction\"\n"));
    assert!(
        e.contains("\"disc_constriction\" holds in 2D only, and the scene is 3D: "),
        "{e}"
    );
}
