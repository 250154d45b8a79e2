//! The loader's refusals of single keys: unknown, missing, mistyped, unresolved, out of range; each breaks the base scene one key at a time.
use grit_mechanical::setup::{RuptureSpec, TimeStep};

use super::tests::{BASE, edit, line_of, refused};
use super::*;
use crate::scene::parse::homes;

// ---------------------------------------------------------------- refusals

#[test]
fn refuses_unknown_keys() {
    let src = edit("damping = 0.1\n", "damping = 0.1\nstifness = 3\n");
    let e = refused(&src, line_of(&src, "stifness"), "stifness", "unknown key");
    assert!(e.message.contains("did you mean 'stiffness'"), "{e}");
    assert_eq!(e.context, "material \"steel\"");
    let src = edit("[domain]\n", "[domian]\nx = 1\n[domain]\n");
    refused(
        &src,
        line_of(&src, "[domian]"),
        "domian",
        "did you mean 'domain'",
    );
    let src = edit(
        "end_time = 1.0\n",
        "end_time = 1.0\ndetached = { solid = \"piece\", cout = 3 }\n",
    );
    refused(&src, line_of(&src, "cout"), "detached.cout", "unknown key");
}

/// A key that another table takes is answered with that table, in every
/// kind of table: an array of tables, a table, a nested one, the top level.
#[test]
fn a_key_in_the_wrong_table_is_told_where_it_belongs() {
    let cases = [
        // (after this text, insert, the key, where it belongs)
        (
            "damping = 0.1\n",
            "expansion = 1e-5\n",
            "expansion",
            "[[thermal.material]]",
        ),
        (
            "damping = 0.1\n",
            "specific_heat = 486.0\n",
            "specific_heat",
            "[[thermal.material]]",
        ),
        (
            "step_fraction = 0.1\n",
            "end_time = 2.0\n",
            "end_time",
            "[stop] or [stage.stop]",
        ),
        ("end_time = 1.0\n", "skin = 0.4\n", "skin", "[neighbour]"),
        (
            "motion = \"fixed\"\n",
            "density = 1.0\n",
            "density",
            "[[material]]",
        ),
        (
            "title = \"base\"\n",
            "step_fraction = 0.1\n",
            "step_fraction",
            "[time]",
        ),
        (
            "yield_force = 10.0\n",
            "title = \"x\"\n",
            "title",
            homes::TOP_LEVEL,
        ),
    ];
    for (after, insert, key, home) in cases {
        let src = edit(after, &format!("{after}{insert}"));
        let e = refused(&src, line_of(&src, insert.trim()), key, "unknown key here");
        assert!(
            e.message.contains(&format!("it belongs in {home};")),
            "{key}: {e}"
        );
        // and the table's own keys are still listed
        assert!(e.message.contains("expected one of"), "{e}");
    }
    // a typo of the table's own key keeps its hint and names no other table
    let src = edit("damping = 0.1\n", "damping = 0.1\ndensty = 3.0\n");
    let e = refused(
        &src,
        line_of(&src, "densty"),
        "densty",
        "did you mean 'density'",
    );
    assert!(!e.message.contains("belongs"), "{e}");
}

/// Every table of the file's shape is in the table of homes, under the key
/// its parent takes it by.
#[test]
fn the_table_of_homes_covers_the_scene_file() {
    use crate::scene::parse::homes::{SECTIONS, TOP_LEVEL};
    // a table by its path, written as [path] or [[path]]
    let keys_of = |path: &str| {
        SECTIONS
            .iter()
            .find(|(l, _)| l.trim_matches(|c| c == '[' || c == ']') == path)
            .map(|(_, k)| *k)
            .unwrap_or_else(|| panic!("{path} is not in the table"))
    };
    let top = SECTIONS[0].1;
    for (label, keys) in SECTIONS.iter().filter(|(l, _)| *l != TOP_LEVEL) {
        assert!(!keys.is_empty(), "{label} has no keys");
        let path = label.trim_matches(|c| c == '[' || c == ']');
        let (parent, key) = match path.rsplit_once('.') {
            Some((p, k)) => (keys_of(p), k),
            None => (top, path),
        };
        assert!(
            parent.contains(&key),
            "{label}: its parent takes no '{key}'"
        );
    }
    for key in top.iter().filter(|k| **k != "title") {
        assert!(
            SECTIONS
                .iter()
                .any(|(l, _)| *l == format!("[{key}]") || *l == format!("[[{key}]]")),
            "the top-level table '{key}' is not in the table of homes"
        );
    }
}

#[test]
fn refuses_missing_keys() {
    let src = edit("density = 7800.0\n", "");
    refused(
        &src,
        line_of(&src, "[[material]]"),
        "density",
        "required key is missing",
    );
    let src = edit("[domain]\ndimension = 3\n", "[domain]\n");
    refused(&src, line_of(&src, "[domain]"), "dimension", "missing");
    let src = edit("[time]\nstep_fraction = 0.1\n", "");
    refused(&src, 1, "time", "required section [time]");
}

#[test]
fn refuses_a_material_without_name() {
    let src = edit("name = \"steel\"\n", "");
    let e = refused(
        &src,
        line_of(&src, "[[material]]"),
        "name",
        "required key is missing",
    );
    assert_eq!(e.context, "[[material]] #1");
}

#[test]
fn refuses_wrong_types() {
    let src = edit("density = 7800.0", "density = \"heavy\"");
    refused(
        &src,
        line_of(&src, "heavy"),
        "density",
        "expected a number, got a string",
    );
    let src = edit("dimension = 3", "dimension = 3.5");
    refused(
        &src,
        line_of(&src, "dimension"),
        "dimension",
        "must be an integer",
    );
    let src = edit("  [0.003, 0.0, 0.0],", "  [0.003, 0.0],");
    refused(
        &src,
        line_of(&src, "[0.003, 0.0]"),
        "positions[1]",
        "expected 3 numbers",
    );
    let src = edit("[[group]]\nname = \"wall\"", "[group]\nname = \"wall\"");
    refused(
        &src,
        line_of(&src, "[group]"),
        "group",
        "expected an array of tables [[group]]",
    );
    let src = edit("end_time = 1.0", "end_time = nan");
    refused(&src, line_of(&src, "nan"), "end_time", "finite");
}

#[test]
fn refuses_names_that_do_not_resolve() {
    let src = edit(
        "material = \"steel\"\npositions",
        "material = \"copper\"\npositions",
    );
    let e = refused(
        &src,
        line_of(&src, "copper"),
        "material",
        "material \"copper\" is not defined",
    );
    assert_eq!(e.context, "[[particles]] #1");
    let src = edit(
        "material = \"steel\"\npositions",
        "material = \"steel\"\ngroup = \"wal\"\npositions",
    );
    refused(
        &src,
        line_of(&src, "\"wal\""),
        "group",
        "did you mean \"wall\"? (defined: \"free\", \"wall\")",
    );
    let src = edit(
        "material = \"steel\"\npositions",
        "material = \"steel\"\nsolid = \"peice\"\npositions",
    );
    refused(
        &src,
        line_of(&src, "peice"),
        "solid",
        "solid \"peice\" is not defined",
    );
    let src = format!("{BASE}\n[[material]]\nname = \"steel\"\ndensity = 1.0\nstiffness = 1.0\n");
    let second = src
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("name = \"steel\""))
        .nth(1)
        .unwrap()
        .0
        + 1;
    let first = line_of(BASE, "name = \"steel\"");
    refused(
        &src,
        second,
        "name",
        &format!("material \"steel\" is already defined at line {first}"),
    );
}

#[test]
fn refuses_non_positive_parameters() {
    // The message of the brief, to the letter.
    let src = edit("stiffness = 1.0e5", "stiffness = -3");
    let e = refused(
        &src,
        line_of(&src, "stiffness = -3"),
        "stiffness",
        "must be > 0, got -3",
    );
    assert_eq!(
        e.to_string(),
        format!(
            "t.toml:{}: material \"steel\" key 'stiffness': must be > 0, got -3",
            line_of(&src, "-3")
        )
    );
    let src = edit("density = 7800.0", "density = 0");
    refused(
        &src,
        line_of(&src, "density"),
        "density",
        "must be > 0, got 0",
    );
    let src = edit(
        "damping = 0.1\n",
        "damping = 0.1\ntangential_stiffness = 0.0\n",
    );
    refused(
        &src,
        line_of(&src, "tangential_stiffness"),
        "tangential_stiffness",
        "must be > 0",
    );
    let src = edit("stiffness = 1.0e6", "stiffness = -1.0e6");
    let e = refused(
        &src,
        line_of(&src, "-1.0e6"),
        "stiffness",
        "must be > 0, got -1e6",
    );
    assert_eq!(e.context, "solid \"piece\"");
    let src = edit("tangential_stiffness = 5.0e5", "tangential_stiffness = 0");
    refused(
        &src,
        line_of(&src, "tangential_stiffness = 0"),
        "tangential_stiffness",
        "must be > 0",
    );
}

#[test]
fn refuses_a_negative_radius_in_an_explicit_list() {
    let src = edit("  0.001,\n]", "  -0.001,\n]");
    let e = refused(
        &src,
        line_of(&src, "-0.001"),
        "radii[1]",
        "must be > 0, got -0.001",
    );
    assert_eq!(e.context, "[[particles]] #1");
    let src = BASE.replace("radii = [\n  0.001,\n  0.001,\n]", "radius = 0.0");
    refused(
        &src,
        line_of(&src, "radius = 0.0"),
        "radius",
        "must be > 0, got 0",
    );
}

#[test]
fn refuses_damping_outside_its_range() {
    let src = edit("damping = 0.1", "damping = 1.0");
    refused(
        &src,
        line_of(&src, "damping = 1.0"),
        "damping",
        "α must be in [0, 1), got 1",
    );
    let src = edit("yield_force = 10.0", "yield_force = 10.0\ndamping = -0.2");
    refused(&src, line_of(&src, "-0.2"), "damping", "got -0.2");
}

#[test]
fn refuses_negative_adhesion_friction_and_rupture() {
    let src = edit("damping = 0.1\n", "damping = 0.1\nadhesion = -1.0\n");
    refused(
        &src,
        line_of(&src, "adhesion"),
        "adhesion",
        "must be ≥ 0, got -1",
    );
    let src = edit("damping = 0.1\n", "damping = 0.1\nfriction = -0.3\n");
    refused(
        &src,
        line_of(&src, "friction"),
        "friction",
        "must be ≥ 0, got -0.3",
    );
    let src = edit("yield_force = 10.0", "yield_force = -10.0");
    refused(
        &src,
        line_of(&src, "yield_force"),
        "yield_force",
        "must be > 0, got -10",
    );
    let src = edit(
        "yield_force = 10.0",
        "normal_rupture = 1.0\ntangential_rupture = -2.0",
    );
    refused(
        &src,
        line_of(&src, "tangential_rupture"),
        "tangential_rupture",
        "must be > 0, got -2",
    );
}

#[test]
fn refuses_rupture_choices_other_than_one() {
    let src = edit(
        "yield_force = 10.0",
        "yield_force = 10.0\nunbreakable = true",
    );
    refused(
        &src,
        line_of(&src, "unbreakable"),
        "unbreakable",
        "exactly one of",
    );
    let src = edit("yield_force = 10.0", "unbreakable = false");
    refused(
        &src,
        line_of(&src, "[[solid]]"),
        "yield_force",
        "no rupture law",
    );
    let src = edit("yield_force = 10.0", "normal_rupture = 1.0");
    refused(
        &src,
        line_of(&src, "[[solid]]"),
        "tangential_rupture",
        "missing",
    );
    let s = parse(
        &edit(
            "yield_force = 10.0",
            "normal_rupture = 1.0\ntangential_rupture = 2.0",
        ),
        "t.toml",
    )
    .unwrap();
    assert_eq!(
        s.setup.solids[0].bond.rupture(),
        RuptureSpec::Separate {
            normal: 1.0,
            tangential: 2.0
        }
    );
    let s = parse(&edit("yield_force = 10.0", "unbreakable = true"), "t.toml").unwrap();
    assert_eq!(s.setup.solids[0].bond.rupture(), RuptureSpec::Unbreakable);
}

#[test]
fn reads_or_refuses_a_compressive_rupture() {
    let src = edit(
        "yield_force = 10.0",
        "yield_force = 10.0\ncompressive_rupture = 30.0",
    );
    let s = parse(&src, "t.toml").unwrap();
    let law = s.setup.solids[0].bond.linear().copied().unwrap();
    assert_eq!(law.compressive_rupture, Some(30.0));
    assert_eq!(law.rupture, RuptureSpec::Equivalent { yield_force: 10.0 });
    let s = parse(BASE, "t.toml").unwrap();
    assert_eq!(
        s.setup.solids[0].bond.linear().unwrap().compressive_rupture,
        None
    );
    for (value, shown) in [("-1.0", "-1"), ("0", "0"), ("0.0", "0")] {
        let src = edit(
            "yield_force = 10.0",
            &format!("yield_force = 10.0\ncompressive_rupture = {value}"),
        );
        refused(
            &src,
            line_of(&src, "compressive_rupture"),
            "compressive_rupture",
            &format!("must be > 0, got {shown}"),
        );
    }
    let src = edit(
        "yield_force = 10.0",
        "unbreakable = true\ncompressive_rupture = 30.0",
    );
    let e = refused(
        &src,
        line_of(&src, "compressive_rupture"),
        "compressive_rupture",
        "compressive_rupture and unbreakable = true are both given",
    );
    assert_eq!(e.context, "solid \"piece\"");
}

#[test]
fn refuses_both_or_neither_time_step() {
    let src = edit("step_fraction = 0.1", "step_fraction = 0.1\nstep = 1e-6");
    refused(&src, line_of(&src, "step = 1e-6"), "step", "not both");
    let src = edit("step_fraction = 0.1", "");
    refused(
        &src,
        line_of(&src, "[time]"),
        "step_fraction",
        "required key is missing",
    );
    let src = edit("step_fraction = 0.1", "step_fraction = 1.5");
    refused(
        &src,
        line_of(&src, "1.5"),
        "step_fraction",
        "must be in (0, 1], got 1.5",
    );
    let src = edit("step_fraction = 0.1", "step_fraction = 0.0");
    refused(
        &src,
        line_of(&src, "step_fraction"),
        "step_fraction",
        "must be in (0, 1], got 0",
    );
    let s = parse(&edit("step_fraction = 0.1", "step = 1e-6"), "t.toml").unwrap();
    assert_eq!(s.setup.time_step, TimeStep::Absolute(1e-6));
}
