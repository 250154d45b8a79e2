use grit_mechanical::SetupError;
use grit_mechanical::setup::{Dimension, Motion, RuptureSpec, TimeStep};

use super::*;
use crate::build::{self as generate, LatticeKind, PackingSpec, Periodicity, RadiusLaw, Target};

const IMPACT: &str = include_str!("../../scenarios/impact.toml");
const COLUMN: &str = include_str!("../../scenarios/column.toml");
const BAR: &str = include_str!("../../scenarios/bar.toml");

/// A small valid 3D scene that the refusal tests break one key at a time.
const BASE: &str = r#"title = "base"

[domain]
dimension = 3

[time]
step_fraction = 0.1

[stop]
end_time = 1.0

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1

[[group]]
name = "wall"
motion = "fixed"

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
radii = [
  0.001,
  0.001,
]
"#;

/// 1-based line of the first line of `src` containing `needle`.
pub(super) fn line_of(src: &str, needle: &str) -> usize {
    src.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in the source"))
}

fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` not in BASE");
    BASE.replacen(from, to, 1)
}

/// Parses `src`, expects a refusal on `line` about `key` whose message contains `fragment`.
#[track_caller]
pub(super) fn refused(src: &str, line: usize, key: &str, fragment: &str) -> SceneError {
    let err = match parse(src, "t.toml") {
        Ok(_) => panic!("accepted a scene that should be refused ({key}: {fragment})"),
        Err(e) => e,
    };
    let shown = err.to_string();
    assert_eq!(err.line, line, "wrong line in: {shown}");
    assert_eq!(err.key, key, "wrong key in: {shown}");
    assert!(shown.starts_with(&format!("t.toml:{line}: ")), "{shown}");
    assert!(shown.contains(&format!("key '{key}'")), "{shown}");
    assert!(
        shown.contains(fragment),
        "`{fragment}` missing from: {shown}"
    );
    err
}

// ---------------------------------------------------------------- shipped scenes

#[test]
fn base_scene_parses() {
    let s = parse(BASE, "dir/base.toml").unwrap();
    assert_eq!(s.setup.particles.len(), 2);
    assert_eq!(s.setup.groups.len(), 2);
    assert_eq!(s.setup.groups[0].name, "free");
    assert_eq!(s.setup.groups[1].motion, Motion::Fixed);
    assert_eq!(s.setup.time_step, TimeStep::Fraction(0.1));
    assert_eq!(s.output.every, 1000);
    assert_eq!(s.title, "base");
    assert_eq!(s.units, Units::derived("m", "kg", "s"));
    assert_eq!(s.units.force, "kg*m/s^2");
    // Default tangential stiffness 2/7 K, default skin 0.2 × mean radius.
    assert!(
        (s.setup.materials[0]
            .contact
            .linear()
            .unwrap()
            .tangential_stiffness
            - 1.0e5 * 2.0 / 7.0)
            .abs()
            < 1e-9
    );
    assert!((s.setup.skin - 0.2e-3).abs() < 1e-15);
    // Bond tolerance: a fraction of the smaller radius, default 0.05.
    assert_eq!(s.setup.solids[0].tolerance, 0.05);
}

#[test]
fn impact_scene() {
    let s = parse(IMPACT, "scenarios/impact.toml").unwrap();
    let p = &s.setup.particles;
    assert_eq!(p.len(), 2);
    assert_eq!(s.setup.dimension, Dimension::Three);
    assert_eq!(s.setup.gravity, grit_mechanical::Vec3::zeros());
    assert_eq!(s.setup.groups.len(), 1);
    assert_eq!(s.setup.groups[0].motion, Motion::Free);
    let c = *s.setup.materials[0].contact.linear().unwrap();
    assert_eq!((c.damping, c.adhesion, c.friction), (0.1, 0.0, 0.0));
    assert_eq!(p[0].velocity.x, 0.1);
    assert_eq!(p[1].velocity.x, -0.1);
    assert_eq!(p[0].radius, p[1].radius);
    assert!((s.setup.skin - 0.2 * 0.001).abs() < 1e-15);
    // Expected restitution and the stop ≈ contact start + 3 t_c.
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let omega = (c.stiffness / (m / 2.0)).sqrt();
    let alpha: f64 = c.damping;
    let tc = std::f64::consts::PI / (omega * (1.0 - alpha * alpha).sqrt());
    let e = (-alpha * std::f64::consts::PI / (1.0 - alpha * alpha).sqrt()).exp();
    assert!((e - 0.7292).abs() < 5e-5);
    let gap = (p[1].position.x - p[0].position.x) - 2.0 * p[0].radius;
    let t_contact = gap / (p[0].velocity.x - p[1].velocity.x);
    let end = s.stop.end_time.unwrap();
    assert!(
        (end - (t_contact + 3.0 * tc)).abs() < 0.1 * tc,
        "end {end} vs {}",
        t_contact + 3.0 * tc
    );
    assert_eq!(
        s.output.file.as_deref(),
        Some(std::path::Path::new("scenarios/impact.nc"))
    );
}

#[test]
fn column_scene() {
    let s = parse(COLUMN, "scenarios/column.toml").unwrap();
    let p = &s.setup.particles;
    assert_eq!(p.len(), 400 + 3000);
    assert_eq!(s.setup.periodic, [true, true, false]);
    assert_eq!(s.setup.groups[1].name, "floor");
    assert_eq!(s.setup.groups[1].motion, Motion::Fixed);
    assert!(
        p[..400]
            .iter()
            .all(|q| q.group == 1 && q.position.z == 0.001)
    );
    assert!(p[400..].iter().all(|q| q.group == 0 && q.radius == 0.001));
    // Column inside its box, surfaces inside in z, centres inside the period in x, y.
    for q in &p[400..] {
        assert!(q.position.z >= 0.003 - 1e-12 && q.position.z <= 0.033 + 1e-12);
        assert!((0.0..0.04).contains(&q.position.x) && (0.0..0.04).contains(&q.position.y));
    }
    assert!((s.setup.skin - 0.2e-3).abs() < 1e-12);
    assert_eq!(s.setup.gravity.z, -9.81);
    assert_eq!(s.setup.materials[0].contact.linear().unwrap().friction, 0.3);
    // Cost estimate of the scene: particles × steps ≤ 3e8 at step_fraction 0.2, with
    // the stable step of a damped pair, (2/ω)(√(1+α²) − α), ω = √(K/M), M = m/2.
    let TimeStep::Fraction(f) = s.setup.time_step else {
        panic!()
    };
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let c = *s.setup.materials[0].contact.linear().unwrap();
    let omega = (c.stiffness / (m / 2.0)).sqrt();
    let dt = f * 2.0 / omega * ((1.0 + c.damping * c.damping).sqrt() - c.damping);
    let steps = s.stop.end_time.unwrap() / dt;
    assert!(p.len() as f64 * steps <= 3e8);
    let frames = steps / s.output.every as f64;
    assert!((25.0..=35.0).contains(&frames), "{frames} frames");
}

#[test]
fn bar_scene() {
    let s = parse(BAR, "scenarios/bar.toml").unwrap();
    let p = &s.setup.particles;
    assert_eq!(s.setup.dimension, Dimension::Two);
    assert_eq!(p.len(), 160);
    assert!(p.iter().all(|q| q.position.y == 0.0 && q.solid == Some(0)));
    let motions: Vec<Motion> = s.setup.groups.iter().map(|g| g.motion).collect();
    assert_eq!(motions[0], Motion::Free);
    assert_eq!(motions[1], Motion::Fixed);
    assert_eq!(
        motions[2],
        Motion::Velocity(grit_mechanical::Vec3::new(0.001, 0.0, 0.0))
    );
    assert_eq!(p.iter().filter(|q| q.group == 1).count(), 8);
    assert_eq!(p.iter().filter(|q| q.group == 2).count(), 8);
    assert_eq!(
        s.setup.solids[0].bond.rupture(),
        RuptureSpec::Equivalent { yield_force: 5.0 }
    );
    assert_eq!(s.setup.solids[0].tolerance, 0.05);
    assert_eq!(s.stop.broken_bonds, Some(8));
    assert_eq!(s.stop.end_time, Some(0.25));
    // The blocks continue one another: every disc has a touching neighbour in the next column.
    let max_x = p.iter().map(|q| q.position.x).fold(f64::MIN, f64::max);
    assert!(
        p.iter()
            .filter(|q| q.group == 2)
            .all(|q| q.position.x >= 0.077 - 1e-12)
    );
    assert!((max_x - (0.077 + 0.002 + 0.001)).abs() < 1e-12);
}

#[test]
fn the_example_of_the_docs_parses() {
    let doc = include_str!("../../docs/scenes.md");
    let start = doc.find("## A complete example").unwrap();
    let body = &doc[start..];
    let from = body.find("```toml\n").unwrap() + "```toml\n".len();
    let to = from + body[from..].find("```").unwrap();
    let s = parse(&body[from..to], "docs/plate.toml").unwrap();
    assert_eq!(s.setup.materials.len(), 2);
    assert_eq!(s.setup.interactions[0].materials, (0, 1));
    assert_eq!(s.setup.groups.len(), 3);
    assert_eq!(s.stop.detached, Some((0, 20)));
    let fcc = s
        .setup
        .particles
        .iter()
        .filter(|p| p.solid == Some(0))
        .count();
    assert_eq!(fcc, 4 * 49);
    assert_eq!(s.setup.particles.last().unwrap().group, 2);
}

#[test]
fn every_key_is_documented() {
    use super::parse::file::*;
    use super::parse::file_thermal::*;
    use super::parse::keys;
    use super::parse::model::ModelTable;
    let doc = include_str!("../../docs/scenes.md");
    let tables: [(&str, &[&str]); 22] = [
        ("top", keys::<SceneFile>()),
        ("units", keys::<Units>()),
        ("domain", keys::<Domain>()),
        ("time", keys::<Time>()),
        ("neighbour", keys::<Neighbour>()),
        ("stop", keys::<Stop>()),
        ("detached", keys::<Detached>()),
        ("output", keys::<Output>()),
        ("material", MaterialKeys::all_keys()),
        ("interaction", InteractionKeys::all_keys()),
        ("group", keys::<Group>()),
        ("solid", SolidKeys::all_keys()),
        ("solid.law", SolidLawKeys::all_keys()),
        ("lattice", keys::<Lattice>()),
        ("packing", keys::<Packing>()),
        ("thermal", keys::<Thermal>()),
        ("thermal.material", keys::<ThermalMaterial>()),
        ("thermal.imposed", keys::<Imposed>()),
        ("thermal.flux", keys::<Flux>()),
        ("thermal.solid", keys::<ThermalSolid>()),
        ("coupling", keys::<Coupling>()),
        ("study", keys::<Study>()),
    ];
    for (table, keys) in tables
        .into_iter()
        .chain([("particles", keys::<Particles>())])
    {
        for key in keys {
            assert!(
                doc.contains(&format!("`{key}`"))
                    || doc.contains(&format!("[[{table}.{key}]]"))
                    || doc.contains(&format!("[{key}]"))
                    || doc.contains(&format!("[[{key}]]")),
                "{table}.{key} is not in docs/scenes.md"
            );
        }
    }
}

#[test]
fn load_reads_a_file_and_resolves_output_next_to_it() {
    let dir = std::env::temp_dir().join(format!("grit-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("impact.toml");
    std::fs::write(&path, IMPACT).unwrap();
    let s = load(&path).unwrap();
    assert_eq!(s.output.file, Some(dir.join("impact.nc")));
    assert_eq!(s.source.file_name, path.display().to_string());
    let missing = load(&dir.join("nope.toml")).unwrap_err();
    assert_eq!(missing.line, 0);
    assert!(missing.to_string().contains("cannot read"), "{missing}");
    std::fs::remove_dir_all(&dir).ok();
}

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

// ---------------------------------------------------------------- particle origins and locate

#[test]
fn locates_setup_errors_in_the_file() {
    let s = parse(BASE, "t.toml").unwrap();
    let src = &s.source;
    let e = src.locate(&SetupError::invalid(
        "material[0].stiffness",
        "too stiff for the step",
    ));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "stiffness = 1.0e5"), "stiffness")
    );
    assert_eq!(
        e.to_string(),
        format!(
            "t.toml:{}: material \"steel\" key 'stiffness': too stiff for the step",
            e.line
        )
    );
    let e = src.locate(&SetupError::invalid("particle[1].radius", "bad"));
    assert_eq!(e.line, line_of(BASE, "radii") + 2);
    assert_eq!(e.key, "radii[1]");
    let e = src.locate(&SetupError::invalid("particle[0].position", "bad"));
    assert_eq!(e.line, line_of(BASE, "[0.0, 0.0, 0.0]"));
    let e = src.locate(&SetupError::invalid("solid[0].bond.stiffness", "bad"));
    assert_eq!(
        (e.line, e.context.as_str()),
        (line_of(BASE, "stiffness = 1.0e6"), "solid \"piece\"")
    );
    let e = src.locate(&SetupError::invalid("solid[0].bond.rupture", "bad"));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "yield_force"), "yield_force")
    );
    let e = src.locate(&SetupError::StepAboveCritical {
        step: 1.0,
        critical: 0.5,
        reason: "contact".into(),
    });
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "[time]"), "step_fraction")
    );
    assert!(
        e.message.contains("critical step") && !e.message.starts_with("time.step"),
        "{e}"
    );
    let e = src.locate(&SetupError::invalid("group[1]", "bad"));
    assert_eq!(
        (e.line, e.context.as_str()),
        (line_of(BASE, "[[group]]"), "group \"wall\"")
    );
    // Keys the solver's set-up uses.
    let e = src.locate(&SetupError::invalid(
        "solid[0].bond.yield_force",
        "must be > 0",
    ));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "yield_force"), "yield_force")
    );
    let e = src.locate(&SetupError::invalid(
        "time.step_fraction",
        "must be in (0, 1]",
    ));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "[time]"), "step_fraction")
    );
    let e = src.locate(&SetupError::invalid(
        "domain",
        "a 2D scene lies in the x–z plane",
    ));
    assert_eq!(
        e.to_string(),
        format!(
            "t.toml:{}: [domain]: a 2D scene lies in the x–z plane",
            line_of(BASE, "[domain]")
        )
    );
    let e = src.locate(&SetupError::invalid("domain.dimension", "bad"));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(BASE, "dimension"), "dimension")
    );
    let e = src.locate(&SetupError::invalid("neighbour.skin", "must be > 0"));
    assert_eq!(
        (e.line, e.context.as_str(), e.key.as_str()),
        (1, "[neighbour]", "skin")
    );
    let e = src.locate(&SetupError::invalid("gravity", "bad"));
    assert_eq!(e.line, line_of(BASE, "[domain]"));
    let e = src.locate(&SetupError::invalid("mystery", "bad"));
    assert_eq!((e.line, e.key.as_str()), (1, "mystery"));
    let o = src.particle_origin(1).unwrap();
    assert_eq!(
        (o.block.as_str(), o.line, o.index),
        ("[[particles]] #1", line_of(BASE, "[0.003"), 1)
    );
    assert!(src.particle_origin(2).is_none());
}

#[test]
fn particle_order_follows_the_file() {
    let src = format!(
        "{BASE}\n[[lattice]]\nmaterial = \"steel\"\nkind = \"cubic\"\norigin = [0.0, 0.0, 0.01]\ncount = [2, 1, 1]\nradius = 0.001\n\
         \n[[particles]]\nmaterial = \"steel\"\ngroup = \"wall\"\npositions = [[0.0, 0.0, 0.02]]\nradius = 0.002\n"
    );
    let s = parse(&src, "t.toml").unwrap();
    let p = &s.setup.particles;
    assert_eq!(p.len(), 5);
    assert_eq!(p[2].position.z, 0.01);
    assert_eq!(p[4].radius, 0.002);
    assert_eq!(p[4].group, 1);
    assert_eq!(s.source.particle_origin(3).unwrap().block, "[[lattice]] #1");
    assert_eq!(
        s.source.particle_origin(4).unwrap().block,
        "[[particles]] #2"
    );
    let e = s
        .source
        .locate(&SetupError::invalid("particle[4].group", "bad"));
    assert_eq!(
        (e.line, e.key.as_str()),
        (line_of(&src, "group = \"wall\""), "group")
    );
}

// ---------------------------------------------------------------- generators

fn min_distance(p: &[[f64; 3]]) -> f64 {
    let mut d = f64::INFINITY;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            d = d.min(Periodicity::none().distance(&p[i], &p[j]));
        }
    }
    d
}

#[test]
fn lattice_counts_and_spacings() {
    let s = 0.002;
    let sq = generate::lattice(LatticeKind::Square, [0.0; 3], [3, 1, 2], s);
    assert_eq!(sq.len(), 6);
    assert!(sq.iter().all(|p| p[1] == 0.0));
    assert!((min_distance(&sq) - s).abs() < 1e-12);
    let hex = generate::lattice(LatticeKind::Hexagonal, [0.0; 3], [4, 1, 3], s);
    assert_eq!(hex.len(), 12);
    assert!((min_distance(&hex) - s).abs() < 1e-12);
    assert!((hex[4][2] - s * 3f64.sqrt() / 2.0).abs() < 1e-15);
    assert!((hex[4][0] - s / 2.0).abs() < 1e-15);
    let cubic = generate::lattice(LatticeKind::Cubic, [1.0, 2.0, 3.0], [2, 3, 4], s);
    assert_eq!(cubic.len(), 24);
    assert_eq!(cubic[0], [1.0, 2.0, 3.0]);
    assert!((min_distance(&cubic) - s).abs() < 1e-12);
    let fcc = generate::lattice(LatticeKind::Fcc, [0.0; 3], [3, 3, 3], s);
    assert_eq!(fcc.len(), 4 * 27);
    assert!((min_distance(&fcc) - s).abs() < 1e-12);
    // An fcc node inside the lattice touches 12 others.
    let a = s * 2f64.sqrt();
    let centre = [a, a, a];
    let touching = fcc
        .iter()
        .filter(|p| (Periodicity::none().distance(p, &centre) - s).abs() < 1e-9)
        .count();
    assert_eq!(touching, 12);
    assert_eq!(LatticeKind::Fcc.node_count([2, 2, 2]), Some(32));
}

fn packing_spec(seed: u64) -> PackingSpec {
    PackingSpec {
        two_d: false,
        lower: [0.0, 0.0, 0.0],
        upper: [0.02, 0.02, 0.02],
        wrap: [false; 3],
        radius: RadiusLaw::Fixed(0.001),
        target: Target::Count(300),
        seed,
        max_attempts: 1_000_000,
    }
}

fn assert_no_overlap(p: &[[f64; 3]], r: &[f64], per: &Periodicity) {
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            assert!(
                per.distance(&p[i], &p[j]) >= r[i] + r[j] - 1e-15,
                "{i} and {j} overlap"
            );
        }
    }
}

#[test]
fn packing_reaches_its_count_without_overlap_inside_the_box() {
    let spec = packing_spec(7);
    let a = generate::pack(&spec, &Periodicity::none(), &[]).unwrap();
    assert_eq!(a.positions.len(), 300);
    assert_no_overlap(&a.positions, &a.radii, &Periodicity::none());
    for (p, r) in a.positions.iter().zip(&a.radii) {
        for ((x, lo), hi) in p.iter().zip(spec.lower).zip(spec.upper) {
            assert!(x - r >= lo && x + r <= hi);
        }
    }
    let b = generate::pack(&spec, &Periodicity::none(), &[]).unwrap();
    assert_eq!(a, b, "same seed, same packing");
    let c = generate::pack(&packing_spec(8), &Periodicity::none(), &[]).unwrap();
    assert_ne!(a.positions, c.positions);
}

#[test]
fn packing_avoids_existing_particles_wraps_and_mixes_radii() {
    let per = Periodicity {
        periodic: [true, true, false],
        lower: [0.0; 3],
        upper: [0.02, 0.02, 0.02],
    };
    let mut spec = packing_spec(1);
    spec.wrap = [true, true, false];
    spec.radius = RadiusLaw::Uniform(0.0005, 0.0015);
    spec.target = Target::Fraction(0.2);
    let big = ([0.01, 0.01, 0.01], 0.004);
    let a = generate::pack(&spec, &per, &[big]).unwrap();
    let vol: f64 = a
        .radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    assert!(vol >= 0.2 * 0.02f64.powi(3));
    assert!(a.radii.iter().all(|r| (0.0005..=0.0015).contains(r)));
    let mut p = a.positions.clone();
    let mut r = a.radii.clone();
    p.push(big.0);
    r.push(big.1);
    assert_no_overlap(&p, &r, &per);
    // Some particles cross the periodic boundary (surface outside the box).
    assert!(
        a.positions
            .iter()
            .zip(&a.radii)
            .any(|(p, r)| p[0] < *r || p[0] > 0.02 - r)
    );
    // 2D: discs in the x–z plane.
    let spec2 = PackingSpec {
        two_d: true,
        lower: [0.0; 3],
        upper: [0.02, 0.0, 0.02],
        target: Target::Count(50),
        ..packing_spec(2)
    };
    let d = generate::pack(&spec2, &Periodicity::none(), &[]).unwrap();
    assert_eq!(d.positions.len(), 50);
    assert!(d.positions.iter().all(|p| p[1] == 0.0));
}

#[test]
fn packing_gives_up_and_says_what_it_reached() {
    let mut spec = packing_spec(1);
    spec.upper = [0.006, 0.006, 0.006];
    spec.target = Target::Count(1000);
    spec.max_attempts = 20_000;
    let u = generate::pack(&spec, &Periodicity::none(), &[]).unwrap_err();
    assert_eq!(u.attempts, 20_000);
    assert!(u.placed > 0 && u.placed < 1000);
    assert!(u.fraction > 0.0 && u.fraction < 0.45);
}

#[test]
fn overlap_check_of_1e5_particles() {
    let mut p = generate::lattice(LatticeKind::Cubic, [0.0; 3], [50, 50, 40], 0.002);
    let mut r = vec![0.001; p.len()];
    let (stats, found) = generate::find_overlap(&p, &r, &Periodicity::none(), 1e-6);
    assert_eq!(stats.particles, 100_000);
    assert!(found.is_none());
    // At least each touching pair (3 per node, less the faces) was looked at, and not all N² pairs.
    assert!(
        stats.pairs >= 3 * 100_000 - 3 * 2500 && stats.pairs < 30 * 100_000,
        "{}",
        stats.pairs
    );
    p.push([0.0505, 0.05, 0.04]);
    r.push(0.001);
    let (_, found) = generate::find_overlap(&p, &r, &Periodicity::none(), 1e-6);
    let o = found.unwrap();
    assert_eq!(o.j, 100_000);
    assert!((o.depth - (0.002 - 0.0005)).abs() < 1e-12, "{o:?}");
}

#[test]
fn overlap_check_sees_through_periodic_boundaries() {
    let per = Periodicity {
        periodic: [true, false, false],
        lower: [0.0; 3],
        upper: [0.01, 1.0, 1.0],
    };
    let p = vec![[0.0005, 0.0, 0.0], [0.0095, 0.0, 0.0]];
    let r = vec![0.001, 0.001];
    let (_, found) = generate::find_overlap(&p, &r, &per, 1e-6);
    assert!((found.unwrap().depth - 0.001).abs() < 1e-12);
    let (_, found) = generate::find_overlap(&p, &r, &Periodicity::none(), 1e-6);
    assert!(found.is_none());
}

#[test]
fn refuses_a_packing_denser_than_any_packing() {
    let src = format!(
        "{BASE}\n[[packing]]\nmaterial = \"steel\"\nlower = [0.0, 0.0, 0.01]\nupper = [0.01, 0.01, 0.02]\nradius = 0.001\ncount = 200\n"
    );
    refused(
        &src,
        line_of(&src, "count = 200"),
        "count",
        "above even the closest packing",
    );
}

#[test]
fn never_panics_on_mangled_scenes() {
    // Deterministic mutations of valid scenes: every one is parsed or refused
    // with a located error, none panics.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let pieces = [
        "-", "0", "1e308", "-1e308", "\"", "[", "]", "=", "\n", ",", ".", "nan", "inf", "{", "}",
        "x", "[[", "1e-300",
    ];
    let mut refused_count = 0;
    for base in [BASE, IMPACT, BAR] {
        for _ in 0..700 {
            let mut s: Vec<char> = base.chars().collect();
            for _ in 0..rng.random_range(1..4usize) {
                let at = rng.random_range(0..s.len());
                match rng.random_range(0..3u32) {
                    0 => {
                        s.remove(at);
                    }
                    1 => {
                        let p = pieces[rng.random_range(0..pieces.len())];
                        for (k, c) in p.chars().enumerate() {
                            s.insert(at + k, c);
                        }
                    }
                    _ => {
                        let p = pieces[rng.random_range(0..pieces.len())];
                        let end = (at + p.len()).min(s.len());
                        s.splice(at..end, p.chars());
                    }
                }
            }
            let src: String = s.into_iter().collect();
            if let Err(e) = parse(&src, "m.toml") {
                refused_count += 1;
                assert!(e.line >= 1 && e.to_string().starts_with("m.toml:"), "{e}");
            }
        }
    }
    assert!(
        refused_count > 1000,
        "only {refused_count} of 2100 mangled scenes refused"
    );
}

// ---------------------------------------------------------------- dense packings

use crate::build::dense::{self, Relaxation};

/// The largest overlap of a set of particles, as a fraction of the smaller
/// radius of its pair (all pairs, by minimum image on periodic axes).
fn largest_overlap(p: &[[f64; 3]], r: &[f64], per: &Periodicity) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let over = r[i] + r[j] - per.distance(&p[i], &p[j]);
            worst = worst.max(over / r[i].min(r[j]));
        }
    }
    worst
}

fn dense_spec(two_d: bool, upper: [f64; 3], radius: RadiusLaw, phi: f64, seed: u64) -> PackingSpec {
    PackingSpec {
        two_d,
        lower: [0.0; 3],
        upper,
        wrap: [false; 3],
        radius,
        target: Target::Fraction(phi),
        seed,
        max_attempts: 0,
    }
}

fn relaxation() -> Relaxation {
    Relaxation::standard(dense::DEFAULT_MAX_ITERATIONS, 0.5e-6)
}

fn fraction_of(spec: &PackingSpec, radii: &[f64]) -> f64 {
    radii.iter().map(|&r| spec.particle_volume(r)).sum::<f64>() / spec.box_volume()
}

/// Every surface inside the box along the axes that do not wrap.
fn assert_inside(spec: &PackingSpec, p: &[[f64; 3]], r: &[f64]) {
    let axes: &[usize] = if spec.two_d { &[0, 2] } else { &[0, 1, 2] };
    for (q, &r) in p.iter().zip(r) {
        for &a in axes {
            if spec.wrap[a] {
                assert!(q[a] >= spec.lower[a] && q[a] < spec.upper[a], "{q:?}");
            } else {
                assert!(
                    q[a] - r >= spec.lower[a] - 1e-12 && q[a] + r <= spec.upper[a] + 1e-12,
                    "{q:?} (R = {r}) leaves the box along axis {a}"
                );
            }
        }
    }
}

#[test]
fn dense_packing_reaches_055_in_3d_with_walls() {
    let spec = dense_spec(false, [0.028; 3], RadiusLaw::Fixed(0.001), 0.55, 7);
    let none = Periodicity::none();
    let a = dense::pack_dense(&spec, &none, &[], &relaxation()).unwrap();
    assert_eq!(a.positions.len(), 2883);
    assert!(fraction_of(&spec, &a.radii) >= 0.55);
    assert!(a.iterations > 10, "{} iterations", a.iterations);
    let worst = largest_overlap(&a.positions, &a.radii, &none);
    assert!(worst <= 1e-6, "overlap {worst} of the radius left");
    assert_inside(&spec, &a.positions, &a.radii);
    // The random centres were relaxed, not just accepted: the spheres touch.
    assert!(worst > -1e-2, "no pair within 1 % of contact");
    let b = dense::pack_dense(&spec, &none, &[], &relaxation()).unwrap();
    assert_eq!(a, b, "same seed, same packing");
    let c = dense::pack_dense(
        &dense_spec(false, [0.028; 3], RadiusLaw::Fixed(0.001), 0.55, 8),
        &none,
        &[],
        &relaxation(),
    )
    .unwrap();
    assert_ne!(a.positions, c.positions, "another seed, another packing");
}

#[test]
fn dense_packing_reaches_075_in_2d() {
    let spec = dense_spec(true, [0.1, 0.0, 0.1], RadiusLaw::Fixed(0.001), 0.75, 3);
    let none = Periodicity::none();
    let a = dense::pack_dense(&spec, &none, &[], &relaxation()).unwrap();
    assert_eq!(a.positions.len(), 2388);
    assert!(fraction_of(&spec, &a.radii) >= 0.75);
    assert!(a.positions.iter().all(|p| p[1] == 0.0));
    let worst = largest_overlap(&a.positions, &a.radii, &none);
    assert!(worst <= 1e-6, "overlap {worst} of the radius left");
    assert_inside(&spec, &a.positions, &a.radii);
    let b = dense::pack_dense(&spec, &none, &[], &relaxation()).unwrap();
    assert_eq!(a, b, "same seed, same packing");
    let other = PackingSpec {
        seed: 4,
        ..spec.clone()
    };
    let c = dense::pack_dense(&other, &none, &[], &relaxation()).unwrap();
    assert_ne!(a.positions, c.positions, "another seed, another packing");
}

#[test]
fn dense_packing_relaxes_overlaps_through_the_periodic_boundary() {
    // A pair overlapping by a radius only through the boundary x = 0 ≡ 0.01
    // (0.009 apart in the box, 0.001 through it), and one inside the box
    // whose lower particle is pushed out through x = 0.
    let per = Periodicity {
        periodic: [true, false, false],
        lower: [0.0; 3],
        upper: [0.01, 1.0, 1.0],
    };
    let spec = PackingSpec {
        upper: [0.01, 0.01, 0.01],
        wrap: [true, false, false],
        ..dense_spec(false, [0.0; 3], RadiusLaw::Fixed(0.001), 0.1, 0)
    };
    let start = vec![
        [0.0005, 0.005, 0.002],
        [0.0095, 0.005, 0.002],
        [0.0012, 0.005, 0.007],
        [0.0002, 0.005, 0.007],
    ];
    let r = vec![0.001; 4];
    assert!((largest_overlap(&start[..2], &r[..2], &per) - 1.0).abs() < 1e-9);
    assert!(largest_overlap(&start[..2], &r[..2], &Periodicity::none()) <= 0.0);
    let out =
        dense::relax_packing(&spec, &per, &[], &relaxation(), start.clone(), r.clone()).unwrap();
    let p = &out.positions;
    assert!(largest_overlap(p, &r, &per) <= 1e-6, "{p:?}");
    // Pushed apart along the line of centres through the boundary: along x only,
    // the first pair still neighbours only through it.
    for (q, s) in p.iter().zip(&start) {
        assert_eq!((q[1], q[2]), (s[1], s[2]));
        assert!((0.0..0.01).contains(&q[0]), "{q:?} outside the period");
    }
    assert!(p[0][0] > 0.0005 && p[1][0] < 0.0095 && p[1][0] - p[0][0] > 0.005);
    assert!(per.distance(&p[0], &p[1]) >= 0.002);
    // The particle at x = 0.0002 went out through x = 0 and came back in at the top.
    assert!(p[3][0] > 0.009, "{:?}", p[3]);

    // A whole packing at φ = 0.60, periodic in x and y, walls in z.
    let per = Periodicity {
        periodic: [true, true, false],
        lower: [0.0; 3],
        upper: [0.025, 0.025, 1.0],
    };
    let spec = PackingSpec {
        wrap: [true, true, false],
        ..dense_spec(false, [0.025, 0.025, 0.02], RadiusLaw::Fixed(0.001), 0.6, 5)
    };
    let a = dense::pack_dense(&spec, &per, &[], &relaxation()).unwrap();
    assert_eq!(a.positions.len(), 1791);
    assert!(largest_overlap(&a.positions, &a.radii, &per) <= 1e-6);
    assert_inside(&spec, &a.positions, &a.radii);
    // Some particles straddle the boundary and touch their neighbours through it.
    let (p, l) = (&a.positions, 0.025);
    assert!(p.iter().any(|q| q[0] < 0.001 || q[0] > l - 0.001));
    let through = (0..p.len())
        .flat_map(|i| (i + 1..p.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            (p[i][0] - p[j][0]).abs() > l / 2.0 && per.distance(&p[i], &p[j]) < 0.002 * 1.01
        })
        .count();
    assert!(through > 20, "{through} contacts through the boundary in x");
}

#[test]
fn dense_polydisperse_packing_around_a_fixed_ball() {
    let spec = dense_spec(
        false,
        [0.03; 3],
        RadiusLaw::Uniform(0.0005, 0.0015),
        0.55,
        2,
    );
    let none = Periodicity::none();
    let ball = ([0.015, 0.015, 0.015], 0.004);
    let a = dense::pack_dense(&spec, &none, &[ball], &relaxation()).unwrap();
    assert!(fraction_of(&spec, &a.radii) >= 0.55);
    assert!(a.radii.iter().all(|r| (0.0005..=0.0015).contains(r)));
    let (lo, hi) = a
        .radii
        .iter()
        .fold((1.0f64, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    assert!(hi - lo > 0.0009, "radii in [{lo}, {hi}]");
    assert_inside(&spec, &a.positions, &a.radii);
    let mut p = a.positions.clone();
    let mut r = a.radii.clone();
    p.push(ball.0);
    r.push(ball.1);
    let worst = largest_overlap(&p, &r, &none);
    assert!(worst <= 1e-6, "overlap {worst} left");
    // Grains were pushed against the ball, not kept off it.
    let nearest = a
        .positions
        .iter()
        .zip(&a.radii)
        .map(|(q, r)| none.distance(q, &ball.0) - r - ball.1)
        .fold(f64::INFINITY, f64::min);
    assert!(nearest < 1e-5, "nearest grain {nearest} from the ball");
}

#[test]
fn dense_packing_in_a_scene_avoids_other_blocks() {
    // A 2 × 2 lattice inside the packing box; the loader's overlap check runs on all.
    let src = format!(
        "{BASE}\n[[lattice]]\nmaterial = \"steel\"\nkind = \"cubic\"\norigin = [0.004, 0.004, 0.014]\ncount = [2, 2, 1]\nradius = 0.001\n\n[[packing]]\nmaterial = \"steel\"\nlower = [0.0, 0.0, 0.01]\nupper = [0.01, 0.01, 0.02]\nradius = 0.0005\nvolume_fraction = 0.55\nmethod = \"dense\"\nseed = 3\n"
    );
    let s = parse(&src, "t.toml").unwrap();
    let p = &s.setup.particles;
    assert_eq!(p.len(), 2 + 4 + 1051);
    assert!(p[6..].iter().all(|q| q.radius == 0.0005));
    let pos: Vec<[f64; 3]> = p
        .iter()
        .map(|q| [q.position.x, q.position.y, q.position.z])
        .collect();
    let r: Vec<f64> = p.iter().map(|q| q.radius).collect();
    assert!(largest_overlap(&pos, &r, &Periodicity::none()) <= 1e-6);
    // The same block without method = "dense" is refused: RSA jams.
    let rsa = src.replace("method = \"dense\"\n", "");
    let e = refused(
        &rsa,
        line_of(&rsa, "volume_fraction"),
        "volume_fraction",
        "random sequential addition placed",
    );
    assert!(e.message.contains("use method = \"dense\""), "{e}");
}

#[test]
fn dense_packing_refuses_070_in_3d() {
    let src = format!(
        "{BASE}\n[[packing]]\nmaterial = \"steel\"\nlower = [0.0, 0.0, 0.01]\nupper = [0.01, 0.01, 0.02]\nradius = 0.0007\nvolume_fraction = 0.7\nmethod = \"dense\"\n"
    );
    let e = refused(
        &src,
        line_of(&src, "volume_fraction"),
        "volume_fraction",
        "volume_fraction = 0.7 cannot be reached: the dense packing of 488 particles at volume fraction 0.70",
    );
    assert!(e.message.contains("still overlaps by"), "{e}");
    assert!(
        e.message
            .contains("after 2000 iterations (the overlaps stopped shrinking"),
        "{e}"
    );
    assert!(
        e.message.contains("about 0.60 in 3D") && e.message.contains("Lower the volume fraction"),
        "{e}"
    );
    // The cap on iterations is said too.
    let src = src
        .replace("volume_fraction = 0.7", "volume_fraction = 0.55")
        .replace(
            "method = \"dense\"",
            "method = \"dense\"\nmax_iterations = 3",
        );
    let e = refused(
        &src,
        line_of(&src, "volume_fraction"),
        "volume_fraction",
        "after 3 iterations (max_iterations reached)",
    );
    assert!(e.message.contains("volume fraction 0.55"), "{e}");
}

#[test]
fn packing_method_keys() {
    let block = "\n[[packing]]\nmaterial = \"steel\"\nlower = [0.0, 0.0, 0.01]\nupper = [0.01, 0.01, 0.02]\nradius = 0.001\ncount = 10\n";
    let with = |extra: &str| format!("{BASE}{block}{extra}\n");
    let src = with("method = \"close\"");
    refused(
        &src,
        line_of(&src, "method"),
        "method",
        "must be one of \"rsa\", \"dense\", got \"close\"",
    );
    let src = with("method = \"dense\"\nmax_attempts = 100");
    refused(
        &src,
        line_of(&src, "max_attempts"),
        "max_attempts",
        "only used with method = \"rsa\"",
    );
    let src = with("max_iterations = 100");
    refused(
        &src,
        line_of(&src, "max_iterations"),
        "max_iterations",
        "only used with method = \"dense\"",
    );
    let src = with("method = \"dense\"\nmax_iterations = 0");
    refused(
        &src,
        line_of(&src, "max_iterations"),
        "max_iterations",
        "must be ≥ 1, got 0",
    );
    // The default is RSA: the shipped column is the same with method = "rsa" written out.
    assert!(!COLUMN.contains("method"));
    let explicit = COLUMN.replace("seed = 1", "seed = 1\nmethod = \"rsa\"");
    assert_ne!(explicit, COLUMN);
    assert_eq!(
        parse(COLUMN, "c.toml").unwrap().setup.particles,
        parse(&explicit, "c.toml").unwrap().setup.particles
    );
}
