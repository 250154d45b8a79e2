//! The heat solver's set-up refusals located in the scene file: a heat
//! capacity m c or a conductance out of range (at the `[[thermal.material]]`
//! key that makes it), a pair capacity too small at the start (at
//! `[coupling] pair_capacity`). End to end, through `grit check` and `grit run`.

mod common;

use std::path::{Path, PathBuf};

use common::{grit, line_of, write_scene};

fn scratch(name: &str) -> PathBuf {
    common::scratch("thermal-setup", name)
}

/// tests/data/small_sliding.toml and its first line that starts with `key`.
fn small_sliding_line(key: &str) -> (String, String) {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml"),
    )
    .unwrap();
    let line = base
        .lines()
        .find(|l| l.trim_start().starts_with(key))
        .unwrap()
        .to_string();
    (base, line)
}

/// A heat capacity m c that underflows is refused at set-up, naming the
/// specific heat that leads there.
#[test]
fn a_heat_capacity_that_underflows_is_refused() {
    let (base, line) = small_sliding_line("specific_heat");
    // normal, but m c (m ~ 1.5e-3 kg per metre) is subnormal
    let text = base.replace(&line, "specific_heat = 1.0e-306");
    let dir = scratch("heat-capacity");
    let scene = write_scene(&dir, &text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted");
    let at = format!(
        "{}:{}: thermal.material \"steel\" key 'specific_heat': ",
        scene.display(),
        line_of(&text, "specific_heat")
    );
    assert!(err.contains(&at), "{err}");
    assert!(
        err.contains("heat capacity m c") && err.contains("underflows"),
        "{err}"
    );
    // a subnormal value itself is refused as one
    let text = base.replace(&line, "specific_heat = 1.0e-310");
    let o = grit(&["check", write_scene(&dir, &text).to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key 'specific_heat': must be at least 2.2e-308"),
        "{err}"
    );
}

#[test]
fn a_conductance_out_of_range_is_refused_at_the_conductivity_key() {
    let (base, line) = small_sliding_line("conductivity");
    let dir = scratch("conductance");
    for (k, says) in [
        // k² of the harmonic mean overflows: the conductance is not a number
        ("1.0e300", "it overflows; conductivity 1e300 is too large"),
        ("1.0e-320", "must be at least 2.2e-308"),
    ] {
        let text = base.replace(&line, &format!("conductivity = {k}"));
        let scene = write_scene(&dir, &text);
        for command in ["check", "run"] {
            let out = dir.join("run.nc");
            let mut args = vec![command, scene.to_str().unwrap()];
            if command == "run" {
                args.extend(["--out", out.to_str().unwrap()]);
            }
            let o = grit(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{command} accepted conductivity {k}");
            let at = format!(
                "{}:{}: thermal.material \"steel\" key 'conductivity': ",
                scene.display(),
                line_of(&text, "conductivity")
            );
            assert!(
                err.contains(&at) && err.contains(says),
                "{command} {k}: {err}"
            );
            assert!(!out.exists(), "{command} left {}", out.display());
        }
    }
}

#[test]
fn a_pair_capacity_too_small_at_the_start_is_refused_at_its_key() {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml"),
    )
    .unwrap();
    let text = base.replace("[coupling]\n", "[coupling]\npair_capacity = 10\n");
    assert_ne!(text, base);
    let dir = scratch("pair-capacity");
    let scene = write_scene(&dir, &text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted");
    let at = format!(
        "{}:{}: [coupling] key 'pair_capacity': the conduction pair list holds ",
        scene.display(),
        line_of(&text, "pair_capacity")
    );
    assert!(
        err.contains(&at) && err.contains("more than pair_capacity = 10"),
        "{err}"
    );
}
