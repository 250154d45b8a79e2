//! The refusals of the parse stage (serde's, mapped back to the messages of
//! the loader before it): each message below is the one the loader gave.

use super::parse::choices::{Axis, MotionKind};
use super::parse::fields::{fields, variants};
use super::parse::file::{MaterialKeys, SceneFile};
use super::parse::model::ModelTable;
use super::tests::{line_of, refused};
use super::*;

/// A small valid scene that the tests break one key at a time.
const SCENE: &str = r#"[domain]
dimension = 3

[time]
step_fraction = 0.1

[stop]
end_time = 1.0

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5

[[solid]]
name = "piece"
stiffness = 1.0e6
tangential_stiffness = 5.0e5
yield_force = 10.0

[[particles]]
material = "steel"
positions = [
  [0.0, 0.0, 0.0],
  [0.003, 0.0, 0.0],
]
radius = 0.001
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(SCENE.contains(from), "`{from}` not in SCENE");
    SCENE.replacen(from, to, 1)
}

#[test]
fn the_scene_parses() {
    let s = parse(SCENE, "t.toml").unwrap();
    assert_eq!(s.setup.particles.len(), 2);
}

#[test]
fn numbers_out_of_range_are_syntax_errors() {
    for (value, message) in [
        (
            "1e400",
            "TOML syntax error: floating-point number overflowed (`1e400`)",
        ),
        (
            "99999999999999999999",
            "TOML syntax error: integer number overflowed (`99999999999999999999`)",
        ),
    ] {
        let src = edit("density = 7800.0", &format!("density = {value}"));
        let e = parse(&src, "t.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("t.toml:{}: {message}", line_of(&src, "density"))
        );
    }
}

#[test]
fn wrong_types_name_the_type_found() {
    for (value, found) in [
        ("1979-05-27", "expected a number, got a date-time"),
        ("{ a = 1 }", "expected a number, got an inline table"),
        ("[1.0]", "expected a number, got an array"),
        ("true", "expected a number, got a boolean"),
        ("\"x\"", "expected a number, got a string"),
        ("-inf", "must be a finite number, got -inf"),
    ] {
        let src = edit("density = 7800.0", &format!("density = {value}"));
        let e = refused(&src, line_of(&src, "density"), "density", found);
        assert_eq!(e.context, "material \"steel\"");
    }
    // a table written with a header or dotted keys where a value is meant
    let src = edit("dimension = 3", "dimension = 3\ngravity.x = 1");
    refused(
        &src,
        line_of(&src, "gravity"),
        "gravity",
        "expected a value, got a table",
    );
    let src = format!("[[title]]\nx = 1\n{SCENE}");
    refused(&src, 1, "title", "expected a value, got an array of tables");
    let src = edit("[domain]\ndimension = 3", "domain = 3");
    let e = refused(
        &src,
        1,
        "domain",
        "expected a table [domain], got an integer",
    );
    assert_eq!(e.context, "");
}

#[test]
fn points_and_counts_are_refused_by_their_length_first() {
    let src = edit("  [0.003, 0.0, 0.0],", "  [0.003, \"x\"],");
    refused(
        &src,
        line_of(&src, "\"x\"]"),
        "positions[1]",
        "expected 3 numbers [x, y, z], got 2",
    );
    let src = edit("  [0.003, 0.0, 0.0],", "  [0.003, 0.0, \"x\"],");
    refused(
        &src,
        line_of(&src, "\"x\"]"),
        "positions[1][2]",
        "expected a number, got a string",
    );
    let lattice = "\n[[lattice]]\nmaterial = \"steel\"\nkind = \"cubic\"\norigin = [0.0, 0.0, 0.01]\nradius = 0.001\ncount = [[0.0, 0.0, 0.0]]\n";
    let src = format!("{SCENE}{lattice}");
    refused(
        &src,
        line_of(&src, "count = [["),
        "count",
        "expected 3 integers [nx, ny, nz], got 1 entries",
    );
}

#[test]
fn choices_and_entries_are_located_at_their_element() {
    let src = edit(
        "dimension = 3",
        "dimension = 3\nperiodic = [\"w\"]\nlower = [0.0, 0.0, 0.0]\nupper = [1.0, 1.0, 1.0]",
    );
    refused(
        &src,
        line_of(&src, "periodic"),
        "periodic[0]",
        "must be one of \"x\", \"y\", \"z\", got \"w\"",
    );
    // an entry of a nested array of tables that is no table: named by the array alone
    let src = edit("yield_force = 10.0", "yield_force = 10.0\nlaw = [1]");
    let e = refused(
        &src,
        line_of(&src, "law"),
        "law[0]",
        "expected a table, got an integer",
    );
    assert_eq!(e.context, "");
    // a sub-table written as a section: its keys are prefixed
    let src = edit(
        "end_time = 1.0",
        "end_time = 1.0\n[stop.detached]\nsolid = \"piece\"\ncout = 2",
    );
    let e = refused(
        &src,
        line_of(&src, "cout"),
        "detached.cout",
        "unknown key; did you mean 'count'? (expected one of 'solid', 'count')",
    );
    assert_eq!(e.context, "[stop]");
}

#[test]
fn the_first_refusal_in_the_file_is_reported() {
    let src = edit("end_time = 1.0", "end_tim = 1.0").replacen(
        "stiffness = 1.0e5",
        "stifness = 1.0e5",
        1,
    );
    refused(
        &src,
        line_of(&src, "end_tim"),
        "end_tim",
        "did you mean 'end_time'?",
    );
}

#[test]
fn keys_and_choices_come_from_the_derive() {
    assert_eq!(
        fields::<MaterialKeys>(),
        ["name", "density", "contact_model"]
    );
    // then the keys of every contact model, in registry order, once each
    assert_eq!(
        MaterialKeys::all_keys(),
        [
            "name",
            "density",
            "contact_model",
            "stiffness",
            "damping",
            "adhesion",
            "friction",
            "tangential_stiffness",
            "young_modulus",
            "poisson_ratio",
            "restitution"
        ]
    );
    assert_eq!(fields::<SceneFile>().len(), 25);
    assert_eq!(
        variants::<MotionKind>(),
        ["free", "fixed", "velocity", "force", "servo"]
    );
    assert_eq!(variants::<Axis>(), ["x", "y", "z"]);
    let src = edit(
        "[[particles]]",
        "[[group]]\nname = \"g\"\nmotion = \"held\"\n\n[[particles]]",
    );
    refused(
        &src,
        line_of(&src, "held"),
        "motion",
        "must be one of \"free\", \"fixed\", \"velocity\", \"force\", \"servo\", got \"held\"",
    );
}

#[test]
fn the_keys_of_a_contact_model_are_refused_and_located_as_the_others() {
    // a misspelt model key: the hint lists the table's keys and every model's
    let src = edit(
        "stiffness = 1.0e5\n\n[[solid]]",
        "stifness = 1.0e5\n\n[[solid]]",
    );
    let e = refused(
        &src,
        line_of(&src, "stifness"),
        "stifness",
        "unknown key; did you mean 'stiffness'? (expected one of 'name', 'density', 'contact_model', 'stiffness',",
    );
    assert!(e.message.contains("'poisson_ratio', 'restitution')"), "{e}");
    // a model key of the wrong type, at its line
    let src = edit(
        "stiffness = 1.0e5\n\n[[solid]]",
        "stiffness = 1.0e5\nfriction = \"high\"\n\n[[solid]]",
    );
    refused(
        &src,
        line_of(&src, "friction"),
        "friction",
        "expected a number, got a string",
    );
    // a key of the other model, and the model's own limit
    let hertz = "contact_model = \"hertz_mindlin\"\nyoung_modulus = 2.0e11\npoisson_ratio = 0.3";
    let src = edit(
        "stiffness = 1.0e5\n\n[[solid]]",
        &format!("{hertz}\ndamping = 0.1\n\n[[solid]]"),
    );
    refused(
        &src,
        line_of(&src, "damping"),
        "damping",
        "not a key of contact_model \"hertz_mindlin\" (it belongs to \"linear\")",
    );
    let src = edit("stiffness = 1.0e5", &hertz.replace("0.3", "-1.0"));
    refused(
        &src,
        line_of(&src, "poisson_ratio"),
        "poisson_ratio",
        "ν must be in (−1, 0.5], got -1",
    );
    let s = parse(&edit("stiffness = 1.0e5", hertz), "t.toml").unwrap();
    assert_eq!(s.setup.materials[0].contact.keyword(), "hertz_mindlin");
}

#[test]
fn an_interaction_takes_the_keys_of_the_scenes_model() {
    let src = format!(
        "{SCENE}\n[[interaction]]\nmaterials = [\"steel\", \"steel\"]\nrestitusion = 0.5\n"
    );
    refused(
        &src,
        line_of(&src, "restitusion"),
        "restitusion",
        "unknown key; did you mean 'restitution'? (expected one of 'materials', 'stiffness',",
    );
    // restitution is a key of the Hertz interaction only
    let src = src.replace("restitusion", "restitution");
    refused(
        &src,
        line_of(&src, "restitution"),
        "restitution",
        "not a key of contact_model \"linear\" (it belongs to \"hertz_mindlin\")",
    );
    let src = src.replace("restitution = 0.5", "friction = 0.5");
    refused(
        &src,
        line_of(&src, "[[interaction]]"),
        "stiffness",
        "required key is missing",
    );
}
