use grit_mechanical::SetupError;
use grit_mechanical::setup::{Dimension, Motion, RuptureSpec, TimeStep};

use super::*;

pub(super) const IMPACT: &str = include_str!("../../scenarios/impact.toml");
pub(super) const COLUMN: &str = include_str!("../../scenarios/column.toml");
pub(super) const BAR: &str = include_str!("../../scenarios/bar.toml");

/// A small valid 3D scene that the refusal tests break one key at a time.
pub(super) const BASE: &str = r#"title = "base"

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

pub(super) fn edit(from: &str, to: &str) -> String {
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

/// The default scene of `make run` is in physical units: steel's ρ and c,
/// both first bodies' conductivity from steel's bulk k, a cohesive third
/// body, and the thermal continuation that brings it to its steady state.
#[test]
fn the_default_scene_is_steel_in_physical_units() {
    let s = parse(
        include_str!("../../scenarios/sliding_steel.toml"),
        "scenarios/sliding_steel.toml",
    )
    .unwrap();
    let t = s.thermal.as_ref().unwrap();
    let names: Vec<&str> = s.setup.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["steel", "steel_upper", "debris"]);
    for (m, spec) in t.materials.iter().zip(&s.setup.materials) {
        assert_eq!(spec.density, 7850.0);
        assert_eq!(m.specific_heat, Some(486.0));
    }
    assert_eq!(t.materials[2].conductivity, 5.0);
    let bulk: Vec<Option<f64>> = s.derived.iter().map(|d| d.targets.conductivity).collect();
    assert_eq!(bulk, [Some(49.8), Some(49.8)]);
    let debris = s.setup.materials[2].contact.linear().unwrap();
    assert_eq!(debris.adhesion, 50.0);
    let c = t.continuation.unwrap();
    assert_eq!((c.window, c.tolerance), (2.0e-3, 0.1));
    assert_eq!(t.acceleration, 1.0);
    assert_eq!(s.units.power, "W/m");
}

#[test]
fn units_in_2d_are_per_metre_of_thickness() {
    let u = Units::derived("m", "kg", "s", true);
    assert_eq!(
        [&u.mass, &u.force, &u.energy, &u.power],
        ["kg/m", "N/m", "J/m", "W/m"]
    );
    let u = Units::derived("mm", "g", "ms", true);
    assert_eq!(u.energy, "(g*mm^2/ms^2)/mm");
    assert_eq!(u.power, "(g*mm^2/ms^3)/mm");
    assert!(!u.si);
}

/// The rotational labels: rad/s, N*m (N*m/m in 2D), kg*m^2/s; a given force
/// label gives the torque's.
#[test]
fn rotational_units_and_a_given_force_label() {
    let u = Units::derived("m", "kg", "s", false);
    assert_eq!(
        [&u.angular_velocity, &u.torque, &u.angular_momentum],
        ["rad/s", "N*m", "kg*m^2/s"]
    );
    let u = Units::derived("m", "kg", "s", true);
    assert_eq!([&u.torque, &u.angular_momentum], ["N*m/m", "kg*m^2/s/m"]);
    let mut u = Units::derived("in", "lb", "s", false);
    u.set_force("lbf".into());
    assert_eq!((u.force.as_str(), u.torque.as_str()), ("lbf", "lbf*in"));
    u.set_force("kN/m".into());
    assert_eq!(u.torque, "(kN/m)*in");
}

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
    assert_eq!(s.units, Units::derived("m", "kg", "s", false));
    assert_eq!(
        [&s.units.force, &s.units.energy, &s.units.power],
        ["N", "J", "W"]
    );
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
    let tables: [(&str, &[&str]); 27] = [
        ("top", keys::<SceneFile>()),
        ("units", keys::<Units>()),
        ("domain", keys::<Domain>()),
        ("time", keys::<Time>()),
        ("neighbour", keys::<Neighbour>()),
        ("stop", keys::<Stop>()),
        ("detached", keys::<Detached>()),
        ("stop.when", keys::<When>()),
        ("output", keys::<Output>()),
        ("material", MaterialKeys::all_keys()),
        ("interaction", InteractionKeys::all_keys()),
        ("group", keys::<Group>()),
        ("load", keys::<Load>()),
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
        ("stage", keys::<Stage>()),
        ("stage.imposed", keys::<StageValue>()),
        ("wall", keys::<Wall>()),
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
