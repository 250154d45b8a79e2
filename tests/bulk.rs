//! Bulk targets in, the same bulk properties out: a solid given silica's
//! E, ν, tensile strength and conductivity (`bulk = { … }`), calibrated by
//! `grit calibrate`'s virtual tests, gives them back within the issue's
//! tolerances — 3 % (E, k), 5 % (ν), 10 % (strength) — on the four packings
//! the table has (docs/calibration.md, "Bulk targets"). The random packings
//! use seeds the table was not measured on (11–13), and the mean over the
//! three, as `grit calibrate` reports it.

mod common;

use grit::calibrate::{Options, calibrate};

/// Silica (Corning 7980 fused silica data sheet: E = 72.7 GPa, ν = 0.16,
/// k = 1.38 W/(m K); design tensile strength ≈ 50 MPa), rounded.
const BULK: &str = "bulk = { young_modulus = 72.0e9, poisson_ratio = 0.17, tensile_strength = 50.0e6, conductivity = 1.4 }";
const TARGETS: [(&str, f64, f64); 4] = [
    ("young_modulus", 72.0e9, 0.03),
    ("poisson_ratio", 0.17, 0.05),
    ("tensile_strength", 50.0e6, 0.10),
    ("conductivity", 1.4, 0.03),
];

fn scene(dimension: usize, block: &str) -> String {
    common::calibration_scene(dimension, 1.0e8, BULK, block, "")
}

/// Calibrates the solid of `text` and checks every target; returns the
/// relative errors in the order of [`TARGETS`].
fn reproduces(name: &str, text: &str) -> Vec<f64> {
    let dir = common::scratch("bulk", name);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let c = calibrate(&path, "block", &Options::default(), |_| {}).unwrap();
    let summary = c.summary();
    let errors: Vec<f64> = TARGETS
        .iter()
        .zip(summary)
        .map(|((key, want, _), (got_key, _, got))| {
            assert_eq!(*key, got_key);
            let (mean, _) = got.unwrap_or_else(|| panic!("{name}: no {key}"));
            mean / want - 1.0
        })
        .collect();
    let shown: Vec<String> = TARGETS
        .iter()
        .zip(&errors)
        .map(|((key, ..), e)| format!("{key} {:+.2} %", 100.0 * e))
        .collect();
    eprintln!("{name}: {}", shown.join(", "));
    for ((key, _, tol), e) in TARGETS.iter().zip(&errors) {
        assert!(
            e.abs() <= *tol,
            "{name}: {key} off the target by {:+.2} % (tolerance {} %): {}",
            100.0 * e,
            100.0 * tol,
            shown.join(", ")
        );
    }
    errors
}

#[test]
fn a_hexagonal_lattice_reproduces_silica() {
    let block = "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"hexagonal\"\n\
                 origin = [0.0, 0.0, 0.0]\ncount = [40, 1, 20]\nradius = 0.001\n";
    reproduces("hexagonal", &scene(2, block));
}

#[test]
fn an_fcc_lattice_reproduces_silica() {
    let block = "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"fcc\"\n\
                 origin = [0.0, 0.0, 0.0]\ncount = [12, 6, 6]\nradius = 0.001\n";
    reproduces("fcc", &scene(3, block));
}

#[test]
fn a_dense_2d_packing_reproduces_silica() {
    let block = "[[packing]]\nmaterial = \"silica\"\nsolid = \"block\"\nlower = [0.0, 0.0, 0.0]\n\
                 upper = [0.12, 0.0, 0.06]\nradius_min = 0.0008\nradius_max = 0.0012\n\
                 volume_fraction = 0.8\nmethod = \"dense\"\nseed = 11\n";
    reproduces("dense_2d", &scene(2, block));
}

#[test]
fn a_dense_3d_packing_reproduces_silica() {
    let block = "[[packing]]\nmaterial = \"silica\"\nsolid = \"block\"\nlower = [0.0, 0.0, 0.0]\n\
                 upper = [0.04, 0.0, 0.02]\nradius_min = 0.0008\nradius_max = 0.0012\n\
                 volume_fraction = 0.6\nmethod = \"dense\"\nseed = 11\n";
    reproduces(
        "dense_3d",
        &scene(3, &block.replace("[0.04, 0.0, 0.02]", "[0.04, 0.02, 0.02]")),
    );
}

#[test]
fn grit_check_prints_the_derived_micro_parameters() {
    let block = "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"hexagonal\"\n\
                 origin = [0.0, 0.0, 0.0]\ncount = [40, 1, 20]\nradius = 0.001\n";
    let dir = common::scratch("bulk", "check");
    let path = dir.join("hex.toml");
    std::fs::write(&path, scene(2, block)).unwrap();
    let out = common::grit(&["check", path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = grit::scene::load(&path).unwrap();
    let d = &s.derived[0].derived;
    for line in [
        "bulk         solid \"block\", a 2D hexagonal lattice of mean diameter 2.0000e-3 m"
            .to_string(),
        format!(
            "  derived    stiffness {:.4e} N/m, tangential_stiffness {:.4e} N/m (k_s/k_n = {:.4})",
            d.stiffness, d.tangential_stiffness, d.stiffness_ratio
        ),
        format!(
            "  derived    yield_force {:.4e} N (eq. 6)",
            d.yield_force.unwrap()
        ),
        format!(
            "  derived    conductivity of material \"silica\" {:.4e} W/(m K) (the particles')",
            1.4 / 3f64.sqrt() * (3f64.sqrt() / d_factor())
        ),
    ] {
        assert!(text.contains(&line), "`{line}` not in:\n{text}");
    }
    // 2D hexagonal, ν = 0.17: the affine lattice has r = (1 − 3ν)/(1 + ν) =
    // 0.4188; the sample's ν reads 2 % high (its grips hold the ends), so
    // the table asks a little more k_s
    assert!(
        (0.4188..0.4388).contains(&d.stiffness_ratio),
        "{}",
        d.stiffness_ratio
    );
}

/// k/k_p of the 2D hexagonal reference (√3 within 0.03 %).
fn d_factor() -> f64 {
    let f = grit::bulk::Relations::shipped()
        .get(grit::bulk::PackingKind::Hexagonal2d)
        .unwrap()
        .conductivity_factor;
    assert!((f / 3f64.sqrt() - 1.0).abs() < 3e-4, "{f}");
    f
}

/// `grit calibrate --relations` measures what the shipped table holds (the
/// 2D hexagonal reference at two of its ratios; the whole table takes about
/// 12 minutes), and the affine lattice's E/K and k/k_p.
#[test]
fn the_relations_command_measures_the_shipped_table() {
    use grit::bulk::{PackingKind, Relations};
    let kind = PackingKind::Hexagonal2d;
    let measured = grit::calibrate::relations::measure(kind, &[0.3, 0.5], |_, _, _| {}).unwrap();
    let shipped = Relations::shipped().get(kind).unwrap();
    for p in &measured.point {
        let q = shipped
            .point
            .iter()
            .find(|q| q.stiffness_ratio == p.stiffness_ratio)
            .unwrap();
        let same = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-9;
        assert!(same(p.modulus_factor, q.modulus_factor), "{p:?} {q:?}");
        assert!(same(p.poisson_ratio, q.poisson_ratio), "{p:?} {q:?}");
        assert!(same(p.strength_factor, q.strength_factor), "{p:?} {q:?}");
        let r = p.stiffness_ratio;
        let affine = 2.0 * 3f64.sqrt() * (1.0 + r) / (3.0 + r);
        assert!((p.modulus_factor / affine - 1.0).abs() < 0.003, "{p:?}");
    }
    assert!((measured.conductivity_factor / shipped.conductivity_factor - 1.0).abs() < 1e-9);
    assert_eq!(measured.particles, shipped.particles);
}

/// `grit plot --relations PNG` draws the shipped table: a 1800 × 600 PNG of
/// three panels.
#[test]
fn the_relations_figure_is_drawn() {
    let png = common::scratch("bulk", "figure").join("relations.png");
    let out = common::grit(&["plot", "--relations", png.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (1800, 600), "IHDR width and height");
    assert!(
        bytes.len() > 20_000,
        "three drawn panels, not a blank image"
    );
}
