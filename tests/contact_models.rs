//! End-to-end: the contact model picked by `[[material]] contact_model`, the
//! shipped Hertz scene, and the scenes refused with their file, line and key.

mod common;

use common::{grit, line_of, scratch, values, write_scene};

const HERTZ: &str = r#"
[domain]
dimension = 3

[time]
step_fraction = 0.01

[stop]
end_time = 4.0e-5

[output]
every = 100

[[material]]
name = "steel"
density = 7800.0
contact_model = "hertz_mindlin"
young_modulus = 2.0e11
poisson_ratio = 0.3
restitution = 0.7

[[particles]]
material = "steel"
positions = [[-0.00101, 0.0, 0.0], [0.00101, 0.0, 0.0]]
radius = 0.001
velocities = [[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]]
"#;

/// `grit check` of a refused scene: its stderr.
fn refused(name: &str, text: &str) -> String {
    let dir = scratch("contact-models", name);
    let scene = write_scene(&dir, text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{name}: accepted\n{stderr}");
    stderr
}

/// The relative velocity (v_2 − v_1)_x in the last frame of a run of `text`.
fn rebound(name: &str, text: &str) -> f64 {
    let dir = scratch("contact-models", name);
    let scene = write_scene(&dir, text);
    let out = dir.join("out.nc");
    let o = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = values(&out, "velocities");
    let last = &v[v.len() - 6..];
    last[3] - last[0]
}

#[test]
fn the_shipped_hertz_scene_rebounds_with_its_restitution() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/impact_hertz.toml"),
    )
    .unwrap();
    let v = rebound("shipped", &text);
    // restitution 0.9 at a relative speed of 1 m/s; tolerance 2 % (issue 12)
    assert!((v - 0.9).abs() < 0.018, "{v}");
    let v = rebound("given", HERTZ);
    assert!((v - 0.7).abs() < 0.014, "{v}");
}

#[test]
fn an_interaction_sets_the_pair_restitution() {
    let text = format!(
        "{HERTZ}\n[[interaction]]\nmaterials = [\"steel\", \"steel\"]\nrestitution = 0.5\n"
    );
    let v = rebound("interaction", &text);
    // tolerance 2 % (issue 12)
    assert!((v - 0.5).abs() < 0.01, "{v}");
}

#[test]
fn keys_of_the_other_model_and_bad_values_are_refused_at_their_line() {
    let cases = [
        (
            "adhesion",
            HERTZ.replace("restitution = 0.7", "restitution = 0.7\nadhesion = 0.1"),
            "adhesion",
            "key 'adhesion': not a key of contact_model \"hertz_mindlin\" (it belongs to \"linear\")",
        ),
        (
            "stiffness",
            HERTZ.replace("restitution = 0.7", "restitution = 0.7\nstiffness = 1.0e5"),
            "stiffness",
            "not a key of contact_model \"hertz_mindlin\"",
        ),
        (
            "unknown",
            HERTZ.replace("\"hertz_mindlin\"", "\"jkr\""),
            "contact_model",
            "unknown contact model \"jkr\" (known: \"linear\", \"hertz_mindlin\")",
        ),
        (
            "restitution",
            HERTZ.replace("restitution = 0.7", "restitution = 0.0"),
            "restitution",
            "key 'restitution': e must be in (0, 1], got 0",
        ),
        (
            "poisson",
            HERTZ.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7"),
            "poisson_ratio",
            "ν must be in (−1, 0.5], got 0.7",
        ),
        (
            "linear-with-young",
            HERTZ
                .replace("contact_model = \"hertz_mindlin\"", "stiffness = 1.0e5")
                .replace("poisson_ratio = 0.3\n", "")
                .replace("restitution = 0.7\n", ""),
            "young_modulus",
            "not a key of contact_model \"linear\" (it belongs to \"hertz_mindlin\")",
        ),
        (
            "interaction-stiffness",
            format!(
                "{HERTZ}\n[[interaction]]\nmaterials = [\"steel\", \"steel\"]\nstiffness = 1.0\n"
            ),
            "stiffness = 1.0\n",
            "not a key of contact_model \"hertz_mindlin\"",
        ),
        (
            "impact-speed",
            HERTZ.replace(
                "step_fraction = 0.01",
                "step_fraction = 0.01\nimpact_speed = -1.0",
            ),
            "impact_speed",
            "key 'impact_speed': must be > 0, got -1",
        ),
    ];
    for (name, text, at, message) in cases {
        let e = refused(name, &text);
        eprintln!("{name}: {e}");
        assert!(e.contains(message), "{name}: {e}");
        let line = line_of(&text, at.trim_end());
        assert!(
            e.contains(&format!("scene.toml:{line}:")),
            "{name}: line {line}: {e}"
        );
    }
    // a missing required key: the section's line
    let text = HERTZ.replace("poisson_ratio = 0.3\n", "");
    let e = refused("missing", &text);
    assert!(
        e.contains("key 'poisson_ratio': required key is missing"),
        "{e}"
    );
}

#[test]
fn a_2d_hertz_scene_a_mixed_scene_and_a_still_one_are_refused() {
    // every y is 0 already: only the dimension changes
    let two_d = HERTZ.replace("dimension = 3", "dimension = 2");
    let e = refused("2d", &two_d);
    assert!(
        e.contains("contact_model \"hertz_mindlin\" is a law of 3D spheres")
            && e.contains(&format!("scene.toml:{}:", line_of(&two_d, "contact_model"))),
        "{e}"
    );
    let mixed =
        format!("{HERTZ}\n[[material]]\nname = \"rubber\"\ndensity = 1100.0\nstiffness = 1.0e4\n");
    let e = refused("mixed", &mixed);
    assert!(
        e.contains("material \"rubber\" has contact_model \"linear\" and material \"steel\" has \"hertz_mindlin\""),
        "{e}"
    );
    let still = HERTZ.replace(
        "[[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]]",
        "[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]",
    );
    let e = refused("still", &still);
    assert!(e.contains("give [time] impact_speed"), "{e}");
    // with the speed given it loads, and `grit check` says which speed it used
    let given = still.replace(
        "step_fraction = 0.01",
        "step_fraction = 0.01\nimpact_speed = 2.0",
    );
    let dir = scratch("contact-models", "given-speed");
    let scene = write_scene(&dir, &given);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("v = 2e0 (time.impact_speed)"), "{stdout}");
}
