//! `grit calibrate`: virtual tests against the lattices' analytic moduli and
//! conductivities, and the refusals.
//!
//! A Bravais lattice (2D hexagonal, 3D fcc) deforms affinely under a uniform
//! strain and its particles do not rotate (the joints' grip torques cancel by
//! symmetry), so the energy density is W = (1/V_p) Σ over the half bonds of
//! ½ s² [k_n (n·ε·n)² + k_s (|ε n|² − (n·ε·n)²)]; its stiffness tensor gives E
//! and ν (2D: E = 2√3 k_n (k_n + k_s)/(3 k_n + k_s), ν = (k_n − k_s)/(3 k_n +
//! k_s) per unit thickness). A joint of conductance H = k A_b/L_b conducts the
//! same way: k_eff = (1/V_p) Σ H s² n n. The finite samples differ from the
//! infinite lattice by their surface layer (its particles have fewer joints):
//! about 1/(rows across), which sets the tolerances.

mod common;

use grit::calibrate::{conduction, elastic, sample};
use nalgebra::{Matrix3, Matrix6, Vector3};

const KN: f64 = 1.0e6;
const KS: f64 = 3.0e5;

fn scene(dimension: usize, block: &str) -> String {
    common::calibration_scene(
        dimension,
        KN,
        &format!("stiffness = {KN:e}\ntangential_stiffness = {KS:e}\nyield_force = 50.0"),
        block,
        "conductivity = 1.4",
    )
}

fn lattice(kind: &str, count: [usize; 3]) -> String {
    format!(
        "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"{kind}\"\norigin = [0.0, 0.0, 0.0]\ncount = {count:?}\nradius = 0.001\n"
    )
}

/// E, ν along x of the affine lattice with half-bond directions `dirs`,
/// spacing s = 2 mm, volume per particle `vp` (3D).
fn affine_3d(dirs: &[Vector3<f64>], s: f64, vp: f64) -> (f64, f64) {
    let voigt = |v: &[f64; 6]| {
        Matrix3::new(
            v[0],
            v[5] / 2.0,
            v[4] / 2.0,
            v[5] / 2.0,
            v[1],
            v[3] / 2.0,
            v[4] / 2.0,
            v[3] / 2.0,
            v[2],
        )
    };
    let w = |v: [f64; 6]| {
        let e = voigt(&v);
        dirs.iter()
            .map(|n| {
                let en = e * n;
                let nn = n.dot(&en);
                0.5 * s * s * (KN * nn * nn + KS * (en.norm_squared() - nn * nn))
            })
            .sum::<f64>()
            / vp
    };
    let unit = |i: usize| {
        let mut v = [0.0; 6];
        v[i] = 1.0;
        v
    };
    let mut c = Matrix6::zeros();
    for i in 0..6 {
        for j in 0..6 {
            let mut both = unit(i);
            both[j] += 1.0;
            c[(i, j)] = if i == j {
                2.0 * w(unit(i))
            } else {
                w(both) - w(unit(i)) - w(unit(j))
            };
        }
    }
    let s_ = c.try_inverse().expect("a stable lattice");
    (1.0 / s_[(0, 0)], -s_[(1, 0)] / s_[(0, 0)])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// |got − want| < tol |want|, or a message naming the measure.
fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        rel(got, want) < tol,
        "{what} {got:e} against {want:e} (tolerance {tol})"
    );
}

#[test]
fn a_hexagonal_lattice_gives_the_analytic_moduli_and_conductivity() {
    let text = scene(2, &lattice("hexagonal", [48, 1, 24]));
    let sc = grit::scene::parse(&text, "hex.toml").unwrap();
    let s = sample::sample(&sc.setup, "hex.toml", "block", None).unwrap();
    assert_eq!(s.axis, 0);
    let t = elastic::elastic(&s, 1.0, |_| {}).unwrap();
    let e = 2.0 * 3f64.sqrt() * KN * (KN + KS) / (3.0 * KN + KS);
    let nu = (KN - KS) / (3.0 * KN + KS);
    // the interior's stress leaves the surface layer out: the bulk
    assert_close(t.young_modulus, e, 0.01, "E");
    // ν: the grips, held across, leave +2 % at the ends of a sample twice as long as wide
    assert_close(t.poisson_ratio, nu, 0.03, "ν");
    // the sample's own, with its surface rows (1/6 fewer joints): about 1/(3 × 24) softer
    assert!(
        rel(t.sample_modulus, e * (1.0 - 1.0 / 72.0)) < 0.01,
        "{t:?}"
    );
    // H = k 2 r_b / L_b = k between touching discs: k_eff = √3 k
    let h =
        conduction::conduction(&s, &[1.4], grit_thermal::ConductanceKind::default_for(2)).unwrap();
    assert_close(h.conductivity, 3f64.sqrt() * 1.4, 0.01, "k");
    // the first joint breaks when its F₁ reaches F_y: a stress of E ε₁
    let e1 = t.first_rupture_strain.unwrap();
    // the bulk's joints along x break first, at F_y / (K s) = 0.025 (those at ±60° carry
    // F_eq = 0.29 of theirs); the grips concentrate the load a little
    assert!((0.015..=0.0251).contains(&e1), "{e1}");
}

#[test]
fn an_fcc_lattice_gives_the_analytic_moduli_and_conductivity() {
    let text = scene(3, &lattice("fcc", [12, 6, 6]));
    let sc = grit::scene::parse(&text, "fcc.toml").unwrap();
    let s = sample::sample(&sc.setup, "fcc.toml", "block", None).unwrap();
    let t = elastic::elastic(&s, 1.0, |_| {}).unwrap();
    let r = 1.0 / 2f64.sqrt();
    let dirs: Vec<Vector3<f64>> = [
        [1., 1., 0.],
        [1., -1., 0.],
        [1., 0., 1.],
        [1., 0., -1.],
        [0., 1., 1.],
        [0., 1., -1.],
    ]
    .iter()
    .map(|d| Vector3::new(d[0], d[1], d[2]) * r)
    .collect();
    let sp = 0.002;
    let vp = sp * sp * sp / 2f64.sqrt();
    let (e, nu) = affine_3d(&dirs, sp, vp);
    assert_close(t.young_modulus, e, 0.02, "E");
    // the free faces of a sample 12 layers wide raise ν by about 6 % (7 % with
    // central joints alone, against ν = 1/3; docs/calibration.md)
    assert_close(t.poisson_ratio, nu, 0.08, "ν");
    // H = k π r_b² / L_b = k π r / 2; k_eff = (1/V_p) Σ H s² n_x² over the 6 half bonds
    let hb = 1.4 * std::f64::consts::PI * 0.001 / 2.0;
    let k = dirs.iter().map(|n| hb * sp * sp * n.x * n.x).sum::<f64>() / vp;
    let h =
        conduction::conduction(&s, &[1.4], grit_thermal::ConductanceKind::default_for(3)).unwrap();
    assert_close(h.conductivity, k, 0.02, "k");
}

#[test]
fn a_random_packing_is_calibrated_on_three_seeds_and_is_as_stiff_in_compression() {
    let dir = common::scratch("calibrate", "dense");
    let block = "[[packing]]\nmaterial = \"silica\"\nsolid = \"block\"\nlower = [0.0, 0.0, 0.0]\n\
                 upper = [0.06, 0.0, 0.03]\nradius_min = 0.0008\nradius_max = 0.0012\n\
                 volume_fraction = 0.8\nmethod = \"dense\"\nseed = 4\n";
    let path = common::write_scene(&dir, &scene(2, block));
    let json = dir.join("dense.json");
    let (ok, e) = calibrate(&path, "block", &["--json", json.to_str().unwrap()]);
    assert!(ok, "{e}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let packings = v["packings"].as_array().unwrap();
    let seeds: Vec<i64> = packings
        .iter()
        .map(|p| p["seed"].as_i64().unwrap())
        .collect();
    assert_eq!(seeds, [4, 5, 6]);
    for p in packings {
        // joints alone while they live: as stiff in compression as in traction
        let (t, c) = (
            p["tension"]["young_modulus"].as_f64().unwrap(),
            p["compression"]["young_modulus"].as_f64().unwrap(),
        );
        assert!(rel(c, t) < 0.02, "tension {t:e}, compression {c:e}");
        assert!(p["strength"]["broken_joints"].as_u64().unwrap() > 0, "{p}");
    }
    for key in [
        "young_modulus",
        "poisson_ratio",
        "tensile_strength",
        "conductivity",
    ] {
        let m = v[key].as_f64().unwrap();
        let s = v["spread"][key].as_f64().unwrap();
        // about 600 discs: ν scatters by tens of percent between seeds
        assert!(m > 0.0 && (0.0..1.0).contains(&s), "{key}: {m} spread {s}");
    }
    // a random 2D packing at φ ≈ 0.8 conducts less than the particles
    assert!(
        v["conductivity"].as_f64().unwrap() < 1.4,
        "{}",
        v["conductivity"]
    );
}

/// `grit calibrate SCENE --solid SOLID [extra]`: whether it passed, and stderr.
fn calibrate(scene: &std::path::Path, solid: &str, extra: &[&str]) -> (bool, String) {
    let mut args = vec!["calibrate", scene.to_str().unwrap(), "--solid", solid];
    args.extend_from_slice(extra);
    let out = common::grit(&args);
    (out.status.success(), common::stderr(&out))
}

#[test]
fn a_missing_solid_and_a_small_sample_are_refused_and_nothing_is_written() {
    let dir = common::scratch("calibrate", "refusals");
    let small = "[[packing]]\nmaterial = \"silica\"\nsolid = \"block\"\nlower = [0.0, 0.0, 0.0]\n\
                 upper = [0.04, 0.0, 0.02]\nradius = 0.001\ncount = 40\nseed = 1\n";
    let path = common::write_scene(&dir, &scene(2, small));
    let json = dir.join("out.json");
    let out = ["--json", json.to_str().unwrap()];
    let (ok, e) = calibrate(&path, "plate", &out);
    assert!(
        !ok && e.contains("has no solid named 'plate' (its solids: 'block')"),
        "{e}"
    );
    let (ok, e) = calibrate(&path, "block", &out);
    assert!(
        !ok && e.contains("solid 'block': its sample has 35 particles")
            && e.contains("needs at least 150 particles"),
        "{e}"
    );
    assert!(!json.exists(), "nothing written on failure");
    let (ok, e) = calibrate(&path, "block", &["--axis", "y"]);
    assert!(!ok && e.contains("is not a loading axis"), "{e}");
}

#[test]
fn a_body_too_thin_is_calibrated_on_a_larger_block_of_its_lattice() {
    // the sliding contact's lower body: 6 rows of hexagonally stacked steel
    // discs, given AISI 1045's E = 205 GPa, ν = 0.29, k = 49.8 W/(m K)
    let json = common::scratch("calibrate", "thin").join("lower.json");
    let (ok, e) = calibrate(
        std::path::Path::new("scenarios/sliding_contact.toml"),
        "lower",
        &["--json", json.to_str().unwrap()],
    );
    assert!(ok, "{e}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_close(v["young_modulus"].as_f64().unwrap(), 205.0e9, 0.03, "E");
    assert_close(v["poisson_ratio"].as_f64().unwrap(), 0.29, 0.05, "ν");
    assert_close(v["conductivity"].as_f64().unwrap(), 49.8, 0.03, "k");
    assert!(v["tensile_strength"].is_null(), "unbreakable joints");
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("calibrated on a larger block of its lattice"),
        "{notes}"
    );
}

/// G = τ₁₂ / γ₁₂ of the interior in axes at 30° and 45° to the load: the
/// affine hexagonal lattice is isotropic, G = E / (2(1 + ν)) = √3 (k_n + k_s) / 4.
#[test]
fn a_hexagonal_lattice_gives_the_analytic_shear_modulus_in_any_axes() {
    let text = scene(2, &lattice("hexagonal", [48, 1, 24]));
    let sc = grit::scene::parse(&text, "hex.toml").unwrap();
    let mut s = sample::sample(&sc.setup, "hex.toml", "block", None).unwrap();
    let g = 3f64.sqrt() * (KN + KS) / 4.0;
    for degrees in [30.0_f64, 45.0] {
        s.material_angle = Some(degrees.to_radians());
        let t = elastic::elastic(&s, 1.0, |_| {}).unwrap();
        assert_close(
            t.shear_modulus.unwrap(),
            g,
            0.01,
            &format!("G at {degrees}°"),
        );
    }
    // axes along the load's carry no shear: not measured
    s.material_angle = Some(0.0);
    assert!(
        elastic::elastic(&s, 1.0, |_| {})
            .unwrap()
            .shear_modulus
            .is_none()
    );
}

/// A laminate's G₁₂ is a constant of the material: the same whatever the
/// angle of its fibres to the load, and between its phases' (each an
/// isotropic hexagonal lattice, G = √3 (K + k)/4).
#[test]
fn a_laminate_has_one_shear_modulus_whatever_its_fibre_angle() {
    let base = std::fs::read_to_string("scenarios/cutting_45.toml").unwrap();
    let mut measured = Vec::new();
    for degrees in [30.0_f64, 60.0] {
        let text = base
            .replace("upper = [140, 0.0, 50]", "upper = [48, 0.0, 24]")
            .replace("angle = 45", &format!("angle = {degrees}"));
        let sc = grit::scene::parse(&text, "laminate.toml").unwrap();
        let mut s = sample::sample(&sc.setup, "laminate.toml", "workpiece", Some(0)).unwrap();
        s.material_angle = Some(degrees.to_radians());
        let t = elastic::elastic(&s, 1.0, |_| {}).unwrap();
        measured.push(t.shear_modulus.unwrap());
    }
    assert_close(measured[0], measured[1], 0.02, "G12 at 30° against 60°");
    let g = |k: f64| 3f64.sqrt() * 1.5 * k / 4.0;
    for g12 in measured {
        assert!(g(0.028) < g12 && g12 < g(0.425), "{g12}");
    }
}

/// Compression to failure: a lattice whose joints crush at F_c carries at
/// least E ε₁ (its first joint crushes at ε₁, and its contacts are as stiff
/// as the joints); with the paper's law, which never breaks a compressed
/// joint, and k_s = K/2 (ν = 0.145: every joint of the lattice is
/// compressed), there is no compressive strength, and grit says why.
#[test]
fn compression_to_failure_crushes_joints_or_says_the_solid_does_not_fail() {
    let dir = common::scratch("calibrate", "compression");
    let crushing = common::calibration_scene(
        2,
        KN,
        &format!(
            "stiffness = {KN:e}\ntangential_stiffness = {KS:e}\nyield_force = 50.0\ncompressive_rupture = 100.0"
        ),
        &lattice("hexagonal", [40, 1, 20]),
        "conductivity = 1.4",
    );
    let path = common::write_scene(&dir, &crushing);
    let json = dir.join("crushing.json");
    let (ok, e) = calibrate(
        &path,
        "block",
        &["--compressive-strength", "--json", json.to_str().unwrap()],
    );
    assert!(ok, "{e}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let p = &v["packings"][0];
    let first = p["compression"]["young_modulus"].as_f64().unwrap()
        * p["compression"]["first_rupture_strain"].as_f64().unwrap();
    let strength = v["compressive_strength"].as_f64().unwrap();
    assert!(
        strength >= first && strength < 3.0 * first,
        "{strength:e} against E ε₁ = {first:e}"
    );
    let c = &p["compressive"];
    assert!(c["crushed_joints"].as_u64().unwrap() > 0, "{c}");
    assert!(
        ["fell", "cohesion_lost"].contains(&c["end"].as_str().unwrap()),
        "{c}"
    );
    // far stronger in compression than in traction, as F_c = 2 F_y says
    assert!(strength > 2.0 * v["tensile_strength"].as_f64().unwrap());

    let paper = common::write_scene(
        &dir,
        &common::calibration_scene(
            2,
            KN,
            &format!(
                "stiffness = {KN:e}\ntangential_stiffness = {:e}\nyield_force = 50.0",
                KN / 2.0
            ),
            &lattice("hexagonal", [40, 1, 20]),
            "conductivity = 1.4",
        ),
    );
    let json = dir.join("paper.json");
    let (ok, e) = calibrate(
        &paper,
        "block",
        &["--compressive-strength", "--json", json.to_str().unwrap()],
    );
    assert!(ok, "{e}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["compressive_strength"].is_null(), "{v}");
    assert!(v["shear_modulus"].is_null(), "no material axes: {v}");
    assert!(
        v["notes"]
            .to_string()
            .contains("does not fail in uniaxial compression"),
        "{}",
        v["notes"]
    );
}
