//! The loader's refusals of a scene's layout: the 2D plane, overlaps, lengths, stop conditions, generators that cannot place, the domain, group motions, syntax, interactions.
use grit_mechanical::setup::Motion;

use super::tests::{BASE, edit, line_of, refused};
use super::*;

// ---------------------------------------------------------------- refusals

/// BASE made 2D.
fn base_2d() -> String {
    edit("dimension = 3", "dimension = 2")
}

#[test]
fn refuses_2d_out_of_plane() {
    let src = base_2d().replace("  [0.003, 0.0, 0.0],", "  [0.003, 0.5, 0.0],");
    refused(
        &src,
        line_of(&src, "0.5"),
        "positions[1]",
        "y must be 0, got 0.5",
    );
    let src = base_2d().replace("radii = [", "velocity = [0.0, 1.0, 0.0]\nradii = [");
    refused(
        &src,
        line_of(&src, "velocity"),
        "velocity",
        "y must be 0, got 1",
    );
    let src = base_2d().replace(
        "dimension = 2",
        "dimension = 2\nperiodic = [\"y\"]\nlower = [0.0, 0.0, 0.0]\nupper = [1.0, 1.0, 1.0]",
    );
    refused(
        &src,
        line_of(&src, "periodic"),
        "periodic[0]",
        "cannot be periodic along y",
    );
    let src = base_2d().replace("radii = [", "angular_velocity = [1.0, 0.0, 0.0]\nradii = [");
    refused(
        &src,
        line_of(&src, "angular_velocity"),
        "angular_velocity",
        "rotate about y only",
    );
    let src = base_2d().replace(
        "dimension = 2",
        "dimension = 2\ngravity = [0.0, -9.81, 0.0]",
    );
    refused(&src, line_of(&src, "gravity"), "gravity[1]", "y must be 0");
    assert!(parse(&base_2d(), "t.toml").is_ok());
}

#[test]
fn refuses_overlapping_particles() {
    let src = edit("  [0.003, 0.0, 0.0],", "  [0.0019, 0.0, 0.0],");
    let e = refused(
        &src,
        line_of(&src, "0.0019"),
        "positions[1]",
        "particles 0 and 1 overlap by 0.0001",
    );
    assert!(e.message.contains("0.1 of the smaller radius"), "{e}");
    // Touching within 1e-6 of the radius is accepted.
    assert!(
        parse(
            &edit("  [0.003, 0.0, 0.0],", "  [0.0019999999995, 0.0, 0.0],"),
            "t.toml"
        )
        .is_ok()
    );
    // Across blocks: a later explicit block against the first one.
    let src = format!(
        "{BASE}\n[[particles]]\nmaterial = \"steel\"\npositions = [[0.0, 0.0015, 0.0]]\nradius = 0.001\n"
    );
    let e = refused(
        &src,
        line_of(&src, "0.0015"),
        "positions[0]",
        "particles 0 and 2 overlap",
    );
    assert_eq!(e.context, "[[particles]] #2");
    // Against a generated lattice (the explicit particle is blamed).
    let src = format!(
        "{BASE}\n[[lattice]]\nmaterial = \"steel\"\nkind = \"cubic\"\norigin = [0.0, 0.0, 0.0015]\ncount = [2, 2, 2]\nradius = 0.001\n"
    );
    let e = refused(
        &src,
        line_of(&src, "  [0.0, 0.0, 0.0],"),
        "positions[0]",
        "particles 0 and 2 overlap",
    );
    assert!(e.message.contains("[[lattice]] #1"), "{e}");
}

#[test]
fn refuses_lengths_that_do_not_match() {
    let src = edit("  0.001,\n  0.001,\n]", "  0.001,\n]");
    refused(
        &src,
        line_of(&src, "radii"),
        "radii",
        "has 1 entries but positions has 2",
    );
    let src = edit("radii = [", "velocities = [[1.0, 0.0, 0.0]]\nradii = [");
    refused(
        &src,
        line_of(&src, "velocities"),
        "velocities",
        "has 1 entries but positions has 2",
    );
    let src = edit("radii = [", "radius = 0.001\nradii = [");
    refused(&src, line_of(&src, "radii"), "radii", "not both");
}

#[test]
fn refuses_a_stop_without_condition() {
    let src = edit("end_time = 1.0\n", "");
    refused(
        &src,
        line_of(&src, "[stop]"),
        "end_time",
        "no stop condition",
    );
    let src = edit("[stop]\nend_time = 1.0\n", "");
    refused(&src, 1, "stop", "required section [stop]");
    let src = edit("end_time = 1.0", "steps = 0");
    refused(&src, line_of(&src, "steps"), "steps", "must be ≥ 1, got 0");
}

#[test]
fn refuses_detached_naming_an_unknown_solid() {
    let src = edit(
        "end_time = 1.0",
        "detached = { solid = \"bar\", count = 150 }",
    );
    refused(
        &src,
        line_of(&src, "detached"),
        "detached.solid",
        "solid \"bar\" is not defined",
    );
    let src = edit(
        "end_time = 1.0",
        "detached = { solid = \"piece\", count = 150 }",
    );
    let s = parse(&src, "t.toml").unwrap();
    assert_eq!(s.stop.detached, Some((0, 150)));
    assert_eq!(s.stop.end_time, None);
}

#[test]
fn refuses_a_lattice_count_of_zero() {
    let src = format!(
        "{BASE}\n[[lattice]]\nmaterial = \"steel\"\nkind = \"cubic\"\norigin = [0.0, 0.0, 0.01]\ncount = [3, 0, 2]\nradius = 0.001\n"
    );
    refused(
        &src,
        line_of(&src, "count = [3, 0, 2]"),
        "count[1]",
        "must be ≥ 1, got 0",
    );
    let src = src.replace("count = [3, 0, 2]", "count = [100000, 100000, 100000]");
    refused(
        &src,
        line_of(&src, "count = [1"),
        "count",
        "would make more than",
    );
    let src = src.replace(
        "count = [100000, 100000, 100000]",
        "count = [2, 2, 2]\nspacing = 0.0015",
    );
    refused(
        &src,
        line_of(&src, "spacing"),
        "spacing",
        "must be ≥ 2 × radius",
    );
    let src = src
        .replace("kind = \"cubic\"", "kind = \"square\"")
        .replace("spacing = 0.0015", "");
    refused(
        &src,
        line_of(&src, "kind"),
        "kind",
        "a 3D scene takes kind = \"cubic\" or \"fcc\"",
    );
}

#[test]
fn refuses_a_packing_that_cannot_be_reached() {
    let src = format!(
        "{BASE}\n[[packing]]\nmaterial = \"steel\"\nlower = [0.0, 0.0, 0.01]\nupper = [0.01, 0.01, 0.02]\nradius = 0.001\nvolume_fraction = 0.6\nseed = 3\n"
    );
    let e = refused(
        &src,
        line_of(&src, "volume_fraction"),
        "volume_fraction",
        "cannot be reached",
    );
    assert!(
        e.message.contains("placed") && e.message.contains("jams near 0.38 in 3D"),
        "{e}"
    );
    let ok = parse(
        &src.replace("volume_fraction = 0.6", "volume_fraction = 0.2"),
        "t.toml",
    )
    .unwrap();
    let placed: f64 = ok.setup.particles[2..]
        .iter()
        .map(|p| 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3))
        .sum();
    assert!(placed >= 0.2 * 1e-6);
}

#[test]
fn refuses_periodic_without_box_and_other_domain_errors() {
    let src = edit("dimension = 3", "dimension = 3\nperiodic = [\"x\"]");
    refused(
        &src,
        line_of(&src, "[domain]"),
        "lower",
        "required key is missing",
    );
    let src = edit("dimension = 3", "dimension = 4");
    refused(
        &src,
        line_of(&src, "dimension"),
        "dimension",
        "must be 2 or 3, got 4",
    );
    let src = edit(
        "dimension = 3",
        "dimension = 3\nperiodic = [\"x\"]\nlower = [0.0, -1.0, -1.0]\nupper = [0.002, 1.0, 1.0]",
    );
    refused(
        &src,
        line_of(&src, "[0.003"),
        "positions[1]",
        "outside the periodic box",
    );
}

#[test]
fn refuses_group_motion_errors() {
    let src = edit("motion = \"fixed\"", "motion = \"velocity\"");
    refused(
        &src,
        line_of(&src, "[[group]]"),
        "velocity",
        "required key is missing",
    );
    let src = edit("motion = \"fixed\"", "motion = \"fixd\"");
    refused(&src, line_of(&src, "fixd"), "motion", "must be one of");
    let src = edit("motion = \"fixed\"", "motion = \"fixed\"\nforce = 3.0");
    refused(
        &src,
        line_of(&src, "force = 3.0"),
        "force",
        "only used with motion = \"force\"",
    );
    let src = edit(
        "motion = \"fixed\"",
        "motion = \"force\"\naxis = \"z\"\nforce = -100.0\nvelocity = [0.0, 0.0, 1.0]",
    );
    refused(
        &src,
        line_of(&src, "velocity = "),
        "velocity[2]",
        "free under motion",
    );
    let s = parse(
        &edit(
            "motion = \"fixed\"",
            "motion = \"force\"\naxis = \"z\"\nforce = -100.0",
        ),
        "t.toml",
    )
    .unwrap();
    assert_eq!(
        s.setup.groups[1].motion,
        Motion::Force {
            axis: 2,
            force: -100.0,
            velocity: grit_mechanical::Vec3::zeros()
        }
    );
    let src = edit("name = \"wall\"", "name = \"free\"");
    refused(&src, line_of(&src, "\"free\""), "name", "implicit group");
}

#[test]
fn refuses_syntax_errors_with_their_line() {
    let src = edit("density = 7800.0", "density = 7800.0\ndensity = 1.0");
    let e = parse(&src, "t.toml").unwrap_err();
    assert_eq!(e.line, line_of(&src, "density = 1.0"));
    assert!(
        e.to_string().starts_with(&format!(
            "t.toml:{}: TOML syntax error: duplicate key",
            e.line
        )),
        "{e}"
    );
}

#[test]
fn refuses_interaction_errors() {
    let src =
        format!("{BASE}\n[[interaction]]\nmaterials = [\"steel\", \"glas\"]\nstiffness = 1.0\n");
    refused(
        &src,
        line_of(&src, "glas"),
        "materials[1]",
        "material \"glas\" is not defined",
    );
    let src =
        format!("{BASE}\n[[interaction]]\nmaterials = [\"steel\", \"steel\"]\nstiffness = -1.0\n");
    let e = refused(&src, line_of(&src, "-1.0"), "stiffness", "must be > 0");
    assert_eq!(e.context, "interaction [\"steel\", \"steel\"]");
    let ok = format!(
        "{BASE}\n[[interaction]]\nmaterials = [\"steel\", \"steel\"]\nstiffness = 2.0\nfriction = 0.5\n"
    );
    let s = parse(&ok, "t.toml").unwrap();
    assert_eq!(s.setup.interactions[0].materials, (0, 0));
    assert_eq!(
        s.setup.interactions[0].contact.linear().unwrap().friction,
        0.5
    );
}

#[test]
fn every_error_names_file_line_and_key() {
    // Broken inputs that must never panic, and always locate themselves.
    let inputs = [
        "",
        "[[material]]\n",
        "domain = 3\n",
        "[domain]\ndimension = \"three\"\n",
        "title = 3\n",
        "[[particles]]\npositions = 3\n",
        "material = [1, 2]\n",
        "[domain]\ndimension = 3\n[time]\nstep = -1\n",
        "x = [\n",
    ];
    for src in inputs {
        let e = parse(src, "f.toml").unwrap_err();
        assert!(e.line >= 1, "{e}");
        assert!(
            e.to_string().starts_with(&format!("f.toml:{}: ", e.line)),
            "{e}"
        );
    }
}
