//! `bulk = { … }` on a `[[solid]]`: the derived micro parameters, and the
//! refusals (non-physical and unreachable values, keys a target replaces,
//! packings the table has not got), each at its key and line.

use grit_mechanical::setup::{BondSpec, RuptureSpec};

use super::tests::{line_of, refused};
use super::*;
use crate::bulk::{PackingKind, Relations};

const SCENE: &str = r#"
[domain]
dimension = 2
lower = [-0.01, 0.0, -0.01]
upper = [0.07, 0.0, 0.04]
[time]
step_fraction = 0.5
[stop]
steps = 1
[[material]]
name = "silica"
density = 2200.0
stiffness = 1.0e7
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e7
[[solid]]
name = "block"
bulk = { young_modulus = 72.0e9, poisson_ratio = 0.17, tensile_strength = 50.0e6, conductivity = 1.4 }
[[lattice]]
material = "silica"
solid = "block"
kind = "hexagonal"
origin = [0.0, 0.0, 0.0]
count = [30, 1, 15]
radius = 0.001
[thermal]
[[thermal.material]]
material = "silica"
specific_heat = 730.0
[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = 460.0
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(SCENE.contains(from), "{from}");
    SCENE.replacen(from, to, 1)
}

fn linear(b: &BondSpec) -> grit_mechanical::setup::BondLawSpec {
    match b {
        BondSpec::Linear(l) => *l,
    }
}

#[test]
fn targets_give_the_micro_parameters_the_table_inverts() {
    let s = parse(SCENE, "t.toml").unwrap();
    let rel = Relations::shipped().get(PackingKind::Hexagonal2d).unwrap();
    let [d] = &s.derived[..] else {
        panic!("{:?}", s.derived)
    };
    assert_eq!(d.packing, PackingKind::Hexagonal2d);
    let law = linear(&s.setup.solids[0].bond);
    let r = law.tangential_stiffness / law.stiffness;
    let at = |f: fn(&crate::bulk::RelationPoint) -> f64| rel.at(r, f).unwrap();
    // ν and E back from the table at the derived ratio
    assert!((at(|p| p.poisson_ratio) - 0.17).abs() < 1e-9);
    assert!((law.stiffness * at(|p| p.modulus_factor) / 72e9 - 1.0).abs() < 1e-9);
    let RuptureSpec::Equivalent { yield_force } = law.rupture else {
        panic!("{:?}", law.rupture)
    };
    // 2D: σ_t = f_σ F_y / d̄, d̄ = 2 mm
    assert!((yield_force * at(|p| p.strength_factor) / 0.002 / 50e6 - 1.0).abs() < 1e-9);
    let t = s.thermal.as_ref().unwrap();
    assert!((t.materials[0].conductivity * rel.conductivity_factor - 1.4).abs() < 1e-12);
    assert_eq!(
        t.materials[1].conductivity, 50.0,
        "another material keeps its own"
    );
    assert_eq!(d.material.as_deref(), Some("silica"));
}

#[test]
fn non_physical_and_unreachable_targets_are_refused_at_their_key() {
    let line = line_of(SCENE, "bulk = ");
    for (from, to, key, fragment) in [
        (
            "young_modulus = 72.0e9",
            "young_modulus = 0.0",
            "bulk.young_modulus",
            "must be > 0, got 0",
        ),
        (
            "poisson_ratio = 0.17",
            "poisson_ratio = 0.5",
            "bulk.poisson_ratio",
            "in (−1, 0.5)",
        ),
        (
            "tensile_strength = 50.0e6",
            "tensile_strength = -1.0",
            "bulk.tensile_strength",
            "must be > 0",
        ),
        (
            "conductivity = 1.4",
            "conductivity = 0.0",
            "bulk.conductivity",
            "must be > 0",
        ),
        (
            "poisson_ratio = 0.17",
            "poisson_ratio = 0.4",
            "bulk.poisson_ratio",
            "is out of reach of a 2D hexagonal lattice: ν in",
        ),
    ] {
        let e = refused(&edit(from, to), line, key, fragment);
        if to.contains("0.4") {
            assert!(e.message.contains("k_s/k_n in 0.05–1"), "{e}");
        }
    }
}

#[test]
fn keys_a_target_replaces_are_refused_where_the_scene_gives_them() {
    let src = edit(
        "name = \"block\"\n",
        "name = \"block\"\nstiffness = 1.0e6\n",
    );
    refused(
        &src,
        line_of(&src, "stiffness = 1.0e6"),
        "stiffness",
        "is derived from bulk.young_modulus",
    );
    let src = edit(
        "name = \"block\"\n",
        "name = \"block\"\nyield_force = 3.0\n",
    );
    refused(
        &src,
        line_of(&src, "yield_force = 3.0"),
        "yield_force",
        "is derived from bulk.tensile_strength",
    );
    let src = edit(
        "material = \"silica\"\nspecific_heat",
        "material = \"silica\"\nconductivity = 1.0\nspecific_heat",
    );
    refused(
        &src,
        line_of(&src, "conductivity = 1.0"),
        "conductivity",
        "is derived from solid \"block\"'s bulk.conductivity",
    );
    // E alone needs the ratio from somewhere
    let src = edit("poisson_ratio = 0.17, ", "");
    refused(
        &src,
        line_of(&src, "bulk = "),
        "bulk.young_modulus",
        "needs bulk.poisson_ratio or tangential_stiffness",
    );
}

#[test]
fn packings_and_scenes_the_table_cannot_serve_are_refused() {
    let line = line_of(SCENE, "bulk = ");
    let src = edit("kind = \"hexagonal\"", "kind = \"square\"");
    refused(&src, line, "bulk", "the solid is made by a square lattice");
    let src = edit("[thermal]\n", "[unused]\n").replace(
        "[[thermal.material]]\nmaterial = \"silica\"\nspecific_heat = 730.0\n[[thermal.material]]\nmaterial = \"steel\"\nconductivity = 50.0\nspecific_heat = 460.0\n",
        "",
    );
    let src = src.replace("[unused]\n", "");
    refused(&src, line, "bulk", "conductivity needs a [thermal] section");
    let src = format!(
        "{SCENE}[[particles]]\nmaterial = \"silica\"\npositions = [[0.065, 0.0, 0.035]]\nradius = 0.001\n"
    );
    refused(&src, line, "bulk", "give the solid its own material");
    let src = edit(
        "bulk = { young_modulus = 72.0e9, poisson_ratio = 0.17, tensile_strength = 50.0e6, conductivity = 1.4 }",
        "bulk = { }",
    );
    refused(&src, line, "bulk", "is empty");
    let src = edit(
        "conductivity = 1.4 }\n",
        "conductivity = 1.4 }\n[[solid.law]]\nname = \"x\"\nmaterials = [\"silica\", \"steel\"]\nstiffness = 1.0\ntangential_stiffness = 1.0\nunbreakable = true\n",
    );
    refused(&src, line, "bulk", "needs one joint law");
}

#[test]
fn a_dense_packing_takes_the_tables_joint_tolerance() {
    let dense = "[[packing]]\nmaterial = \"silica\"\nsolid = \"block\"\nlower = [0.0, 0.0, 0.0]\nupper = [0.06, 0.0, 0.03]\nradius_min = 0.0008\nradius_max = 0.0012\nvolume_fraction = 0.8\nmethod = \"dense\"\nseed = 1\n";
    let lattice = "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"hexagonal\"\norigin = [0.0, 0.0, 0.0]\ncount = [30, 1, 15]\nradius = 0.001\n";
    let src = edit(lattice, dense);
    let s = parse(&src, "t.toml").unwrap();
    let rel = Relations::shipped().get(PackingKind::Dense2d).unwrap();
    assert_eq!(s.setup.solids[0].tolerance, rel.tolerance);
    assert_eq!(s.derived[0].packing, PackingKind::Dense2d);
    assert!(s.derived[0].notes.is_empty(), "{:?}", s.derived[0].notes);
    let src = src.replace("name = \"block\"\n", "name = \"block\"\ntolerance = 0.05\n");
    refused(
        &src,
        line_of(&src, "tolerance = 0.05"),
        "tolerance",
        "must be 1.5 (the table's)",
    );
    let src = edit(
        lattice,
        &dense.replace("radius_max = 0.0012", "radius_max = 0.002"),
    );
    let s = parse(&src, "t.toml").unwrap();
    assert!(
        s.derived[0].notes[0].contains("radius_max/radius_min is 2.5"),
        "{:?}",
        s.derived[0].notes
    );
}

#[test]
fn a_wall_glued_to_the_solid_does_not_count_for_its_packing() {
    // a fixed row of a square lattice, part of the solid (as the abrasion
    // silica's upper wall): the packing is the hexagonal lattice's
    let wall = "[[group]]\nname = \"wall\"\nmotion = \"fixed\"\n[[lattice]]\nmaterial = \"silica\"\n\
                group = \"wall\"\nsolid = \"block\"\nkind = \"square\"\norigin = [0.0, 0.0, 0.0275]\n\
                count = [30, 1, 1]\nradius = 0.001\n";
    let src = edit("[thermal]\n", &format!("{wall}[thermal]\n"));
    let s = parse(&src, "t.toml").unwrap();
    assert_eq!(s.derived[0].packing, PackingKind::Hexagonal2d);
    // free, the same row makes the solid two kinds of packing
    let src = src.replace("motion = \"fixed\"", "motion = \"free\"");
    refused(
        &src,
        line_of(&src, "bulk = "),
        "bulk",
        "the solid is made by a square lattice",
    );
}
