//! The keys of the composite-machining scenes (cutting.rs, laminate.rs):
//! shipped scenes, joints and laws of a laminate, refusals with line and key.

use grit_mechanical::MechanicalSolver;
use grit_mechanical::setup::{Motion, RuptureSpec};

use super::tests::{line_of, refused};
use super::*;

const CUTTING: [(&str, &str, f64); 4] = [
    (
        "scenarios/cutting_0.toml",
        include_str!("../../scenarios/cutting_0.toml"),
        0.0,
    ),
    (
        "scenarios/cutting_45.toml",
        include_str!("../../scenarios/cutting_45.toml"),
        45.0,
    ),
    (
        "scenarios/cutting_90.toml",
        include_str!("../../scenarios/cutting_90.toml"),
        90.0,
    ),
    (
        "scenarios/cutting_m45.toml",
        include_str!("../../scenarios/cutting_m45.toml"),
        -45.0,
    ),
];
const SMALL: &str = include_str!("../../tests/data/cutting_small.toml");

/// A small cutting scene that the refusal tests break one key at a time.
const BASE: &str = r#"[domain]
dimension = 2

[time]
step_fraction = 0.25

[stop]
steps = 10

[[material]]
name = "fibre"
density = 1.0
stiffness = 0.425

[[material]]
name = "matrix"
density = 0.729
stiffness = 0.028

[[material]]
name = "tool"
density = 8.31
stiffness = 1.0

[[group]]
name = "base"
motion = "fixed"

[[group]]
name = "tool"
motion = "velocity"
velocity = [0.01, 0.0, 0.0]

[[solid]]
name = "workpiece"
stiffness = 0.028
tangential_stiffness = 0.01
normal_rupture = 0.001292
tangential_rupture = 0.00034

[[solid.law]]
name = "fibre"
materials = ["fibre", "fibre"]
stiffness = 0.425
tangential_stiffness = 0.0166
normal_rupture = 0.07926
tangential_rupture = 0.00273

[[laminate]]
lower = [0.0, 0.0, 0.0]
upper = [20.0, 0.0, 10.0]
radius = 0.5
angle = 45.0
pattern = "FFMFFMFFMM"
fibre_material = "fibre"
matrix_material = "matrix"
solid = "workpiece"
base_group = "base"
base_bottom = 1.0
base_right = 1.0

[[polygon]]
material = "tool"
group = "tool"
radius = 0.5
vertices = [[-1.0, 0.0, 8.0], [-1.7, 0.0, 12.0], [-6.0, 0.0, 12.0], [-6.0, 0.0, 8.6]]

[cutting]
tool = "tool"
workpiece = "workpiece"
base = "base"
fibre_laws = ["fibre"]
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` not in BASE");
    BASE.replacen(from, to, 1)
}

/// Joints the laminate must have: every pair of touching workpiece discs
/// (centres 2R apart to round-off) but those of two base particles, which
/// are held together anyway.
fn touching_pairs(s: &Scene) -> Vec<(usize, usize)> {
    let p = &s.setup.particles;
    let mut out = Vec::new();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let (a, b) = (&p[i], &p[j]);
            if a.solid.is_none() || a.solid != b.solid {
                continue;
            }
            if a.group == b.group && s.setup.groups[a.group].motion != Motion::Free {
                continue;
            }
            let d = (a.position - b.position).norm();
            if d < (a.radius + b.radius) * (1.0 + 1e-9) {
                out.push((i, j));
            }
        }
    }
    out
}

#[test]
fn base_scene_parses_into_a_laminate_a_tool_and_the_cutting_outputs() {
    let s = parse(BASE, "t.toml").unwrap();
    let solid = &s.setup.solids[0];
    assert_eq!(solid.pair_laws.len(), 1);
    assert_eq!(solid.pair_laws[0].name, "fibre");
    assert_eq!(solid.pair_laws[0].materials, (0, 0));
    assert_eq!(
        solid.pair_laws[0].bond.rupture(),
        RuptureSpec::Separate {
            normal: 0.07926,
            tangential: 0.00273
        }
    );
    let p = &s.setup.particles;
    let fibre = p.iter().filter(|q| q.material == 0).count();
    let matrix = p.iter().filter(|q| q.material == 1).count();
    let tool = p.iter().filter(|q| q.group == 2).count();
    assert!(tool > 10, "{tool} tool particles");
    assert!(
        p.iter()
            .filter(|q| q.group == 2)
            .all(|q| q.material == 2 && q.solid.is_none())
    );
    // 6 fibre rows in 10 (the edges of a small box shift it a little)
    let phi = fibre as f64 / (fibre + matrix) as f64;
    assert!((phi - 0.6).abs() < 0.05, "fibre fraction {phi}");
    // the base: within 1 of the bottom or of the right side, and only there
    for q in p.iter().filter(|q| q.solid == Some(0)) {
        let held = q.position.z < 1.0 || q.position.x > 19.0;
        assert_eq!(q.group == 1, held, "{:?}", q.position);
    }
    let c = s.cutting.as_ref().unwrap();
    assert_eq!((c.tool, c.workpiece, c.base), (2, 0, 1));
    // law 0 is the solid's own, law 1 its first pair law
    assert_eq!(c.fibre_laws, [1]);
}

#[test]
fn every_touching_pair_of_a_laminate_is_joined_with_the_law_of_its_materials() {
    for angle in [0.0, 45.0, 90.0, -45.0] {
        let src = edit("angle = 45.0", &format!("angle = {angle}"));
        let s = parse(&src, "t.toml").unwrap();
        let m = MechanicalSolver::new(&s.setup).unwrap();
        let pairs = touching_pairs(&s);
        assert!(pairs.len() > 400, "{angle}°: {} pairs", pairs.len());
        assert_eq!(m.bond_count(), pairs.len(), "{angle}°: joints");
        let b = m.bonds().unwrap();
        let ids = &m.particles().id;
        let mut joined: Vec<(usize, usize)> = (0..b.len())
            .map(|k| {
                let (i, j) = (ids[b.i[k] as usize] as usize, ids[b.j[k] as usize] as usize);
                (i.min(j), i.max(j))
            })
            .collect();
        joined.sort_unstable();
        assert_eq!(
            joined, pairs,
            "{angle}°: the joined pairs are the touching ones"
        );
        for k in 0..b.len() {
            let (i, j) = (ids[b.i[k] as usize] as usize, ids[b.j[k] as usize] as usize);
            let both_fibre =
                s.setup.particles[i].material == 0 && s.setup.particles[j].material == 0;
            assert_eq!(b.law[k], u16::from(both_fibre), "{angle}°: joint {i}–{j}");
        }
    }
}

#[test]
fn shipped_cutting_scenes_parse_with_their_fibre_angle() {
    let mut counts = Vec::new();
    for (file, text, angle) in CUTTING {
        let s = parse(text, file).unwrap();
        let c = s.cutting.as_ref().expect("[cutting]");
        let p = &s.setup.particles;
        let work: Vec<_> = p.iter().filter(|q| q.solid == Some(c.workpiece)).collect();
        let fibre = work.iter().filter(|q| q.material == 0).count();
        let phi = fibre as f64 / work.len() as f64;
        assert!((phi - 0.6).abs() < 0.02, "{file}: fibre fraction {phi}");
        // two touching fibre particles of one row lie along the fibre angle:
        // the most common direction among fibre–fibre neighbours
        let a = angle.to_radians();
        let along = work
            .windows(2)
            .filter(|w| w[0].material == 0 && w[1].material == 0)
            .filter(|w| (w[1].position - w[0].position).norm() < 1.0 + 1e-9)
            .filter(|w| {
                let d = (w[1].position - w[0].position).normalize();
                (d.x * a.sin() - d.z * a.cos()).abs() < 1e-9
            })
            .count();
        assert!(
            along > work.len() / 4,
            "{file}: {along} fibre steps along {angle}°"
        );
        assert!(matches!(s.setup.groups[c.tool].motion, Motion::Velocity(v) if v.x > 0.0));
        counts.push(p.len());
    }
    // the same box for every angle: particle counts within a few percent
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!((*hi - *lo) as f64 / (*lo as f64) < 0.03, "{counts:?}");
    let small = parse(SMALL, "tests/data/cutting_small.toml").unwrap();
    assert!(small.cutting.is_some());
    assert!(small.setup.particles.len() < 1500);
}

#[test]
fn every_cutting_key_is_documented() {
    use super::parse::file::*;
    use super::parse::keys;
    let doc = include_str!("../../docs/scenes.md");
    for (table, keys) in [
        ("solid.law", keys::<SolidLaw>()),
        ("laminate", keys::<Laminate>()),
        ("polygon", keys::<Polygon>()),
        ("cutting", keys::<Cutting>()),
    ] {
        assert!(doc.contains(&format!("[{table}]")), "{table}");
        for key in keys {
            assert!(
                doc.contains(&format!("`{key}`")),
                "{table}.{key} is not in docs/scenes.md"
            );
        }
    }
}

/// One edit of [`BASE`] and its expected refusal: (from, to, the text on the
/// line refused, the key, a fragment of the message).
type Refusal<'a> = (&'a str, &'a str, &'a str, &'a str, &'a str);

#[track_caller]
fn refusals(cases: &[Refusal]) {
    for &(from, to, at, key, fragment) in cases {
        let src = edit(from, to);
        refused(&src, line_of(&src, at), key, fragment);
    }
}

#[test]
fn refuses_bad_solid_laws() {
    let again = "[[solid.law]]\nname = \"again\"\nmaterials = [\"fibre\", \"fibre\"] # twice\n\
                 stiffness = 1.0\ntangential_stiffness = 1.0\nunbreakable = true\n\n[[laminate]]";
    let ruptures = "normal_rupture = 0.07926\ntangential_rupture = 0.00273\n";
    let ff = "materials = [\"fibre\", \"fibre\"]";
    refusals(&[
        (
            ff,
            "materials = [\"fibre\", \"fibber\"]",
            "fibber",
            "materials[1]",
            "did you mean \"fibre\"",
        ),
        (
            "[[laminate]]",
            again,
            "# twice",
            "materials",
            "already has a law",
        ),
        (
            ruptures,
            "",
            "[[solid.law]]",
            "yield_force",
            "no rupture law",
        ),
        (
            "stiffness = 0.425\ntangential",
            "stifness = 0.425\ntangential",
            "stifness",
            "stifness",
            "did you mean 'stiffness'",
        ),
        (
            "stiffness = 0.425\ntangential",
            "stiffness = -0.425\ntangential",
            "-0.425",
            "stiffness",
            "must be > 0",
        ),
        (
            ff,
            "materials = [\"fibre\"]",
            "materials = [\"fibre\"]",
            "materials",
            "two material names",
        ),
    ]);
    // the law's name is the context; a name taken by a solid's own law
    let e = refused(
        &edit(ff, "materials = [\"fibre\", \"fibber\"]"),
        line_of(BASE, ff),
        "materials[1]",
        "is not defined",
    );
    assert_eq!(e.context, "solid \"workpiece\" law \"fibre\"");
    let src = edit(
        "name = \"fibre\"\nmaterials",
        "name = \"workpiece\"\nmaterials",
    );
    refused(&src, line_of(&src, ff) - 1, "name", "already defined");
}

#[test]
fn refuses_bad_laminates() {
    let base = "base_group = \"base\"\n";
    refusals(&[
        (
            "pattern = \"FFMFFMFFMM\"",
            "pattern = \"FFMXM\"",
            "FFMXM",
            "pattern",
            "got 'X'",
        ),
        (
            "pattern = \"FFMFFMFFMM\"",
            "pattern = \"MMM\"",
            "\"MMM\"",
            "pattern",
            "no fibre row",
        ),
        (
            "fibre_material = \"fibre\"",
            "fibre_material = \"carbon\"",
            "carbon",
            "fibre_material",
            "material \"carbon\" is not defined",
        ),
        (
            "upper = [20.0, 0.0, 10.0]",
            "upper = [20.0, 0.0, 0.5]",
            "upper = [20.0",
            "upper[2]",
            "at least a diameter",
        ),
        (
            "upper = [20.0, 0.0, 10.0]",
            "upper = [20.0, 1.0, 10.0]",
            "upper = [20.0",
            "upper[1]",
            "y must be 0",
        ),
        (
            "angle = 45.0",
            "angle = 400.0",
            "angle = 400",
            "angle",
            "within [-360, 360]",
        ),
        (
            base,
            "",
            "base_bottom",
            "base_bottom",
            "only used with base_group",
        ),
        (
            "base_bottom = 1.0\nbase_right = 1.0\n",
            "",
            "base_group",
            "base_bottom",
            "needs a held layer",
        ),
        (
            "base_right = 1.0",
            "base_right = -1.0",
            "base_right",
            "base_right",
            "must be ≥ 0",
        ),
        (
            "angle = 45.0\n",
            "",
            "[[laminate]]",
            "angle",
            "required key is missing",
        ),
    ]);
    let src = edit("dimension = 2", "dimension = 3");
    let e = parse(&src, "t.toml").unwrap_err();
    assert_eq!(e.line, line_of(&src, "[[laminate]]"), "{e}");
    assert!(e.to_string().contains("a 2D block"), "{e}");
    // a laminate overlapping another block is refused by the overlap check
    let src = edit(
        "[[polygon]]",
        "[[particles]]\nmaterial = \"tool\"\npositions = [[10.0, 0.0, 5.0]]\nradius = 0.5\n\n[[polygon]]",
    );
    let e = refused(
        &src,
        line_of(&src, "[[10.0, 0.0, 5.0]]"),
        "positions[0]",
        "overlap",
    );
    assert!(e.message.contains("[[laminate]] #1"), "{e}");
}

#[test]
fn refuses_bad_polygons() {
    let tool =
        "vertices = [[-1.0, 0.0, 8.0], [-1.7, 0.0, 12.0], [-6.0, 0.0, 12.0], [-6.0, 0.0, 8.6]]";
    let crossing =
        "vertices = [[-1.0, 0.0, 8.0], [-6.0, 0.0, 12.0], [-1.7, 0.0, 12.0], [-6.0, 0.0, 8.6]]";
    refusals(&[
        (tool, crossing, "vertices", "vertices", "must be simple"),
        (
            "[-6.0, 0.0, 12.0]",
            "[-6.0, 0.5, 12.0]",
            "vertices",
            "vertices[2][1]",
            "y must be 0",
        ),
        (
            tool,
            "vertices = [[-1.0, 0.0, 8.0], [-6.0, 0.0, 8.0]]",
            "vertices",
            "vertices",
            "at least 3 vertices",
        ),
        (
            "radius = 0.5\nvertices",
            "radius = 3.0\nvertices",
            "vertices",
            "vertices",
            "too thin",
        ),
        (
            "radius = 0.5\nvertices",
            "vertices",
            "[[polygon]]",
            "radius",
            "required key is missing",
        ),
    ]);
}

#[test]
fn refuses_bad_cutting_sections() {
    let tool = "tool = \"tool\"";
    let lines = "fibre_laws";
    refusals(&[
        (
            "motion = \"velocity\"\nvelocity = [0.01, 0.0, 0.0]",
            "motion = \"fixed\"",
            tool,
            "tool",
            "must have motion = \"velocity\"",
        ),
        (
            "velocity = [0.01, 0.0, 0.0]",
            "velocity = [0.01, 0.0, -0.01]",
            tool,
            "tool",
            "along x only",
        ),
        (
            "base = \"base\"",
            "base = \"tool\"",
            "base = \"tool\"",
            "base",
            "must have motion = \"fixed\"",
        ),
        (
            "base = \"base\"",
            "base = \"bass\"",
            "bass",
            "base",
            "did you mean \"base\"",
        ),
        (
            "workpiece = \"workpiece\"",
            "workpiece = \"tool\"",
            "workpiece = \"tool\"",
            "workpiece",
            "solid \"tool\" is not defined",
        ),
        (
            "fibre_laws = [\"fibre\"]",
            "fibre_laws = [\"fibre\", \"fiber\"]",
            lines,
            "fibre_laws[1]",
            "did you mean \"fibre\"",
        ),
        (
            "fibre_laws = [\"fibre\"]",
            "fibre_laws = [\"fibre\", \"fibre\"]",
            lines,
            "fibre_laws[1]",
            "listed twice",
        ),
        (
            "base = \"base\"\n",
            "base = \"base\"\nspeed = 1.0\n",
            "speed",
            "speed",
            "unknown key",
        ),
        (
            "tool = \"tool\"\n",
            "",
            "[cutting]",
            "tool",
            "required key is missing",
        ),
        // no particle of the workpiece in the base
        (
            "base_group = \"base\"\nbase_bottom = 1.0\nbase_right = 1.0\n",
            "",
            "base = \"base\"",
            "base",
            "no particle of solid",
        ),
    ]);
}
