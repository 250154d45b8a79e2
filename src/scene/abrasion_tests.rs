//! Loader tests of the abrasion scenes: `[[clusters]]` (the abrasive plates)
//! and `[damage]` (the broken-joint profile), and the four shipped scenes of
//! Table 1.

use grit_mechanical::MechanicalSolver;
use grit_mechanical::setup::RuptureSpec;

use super::tests::{line_of, refused};
use super::*;

/// A 2D periodic box with a bonded silica lattice above a band of plates.
const BASE: &str = r#"title = "clusters"

[domain]
dimension = 2
periodic = ["x"]
lower = [0.0, 0.0, 0.0]
upper = [0.04, 0.0, 0.02]

[time]
step_fraction = 0.2

[stop]
end_time = 1.0e-3

[damage]
solid = "silica"

[[material]]
name = "glass"
density = 2200.0
stiffness = 1.0e7

[[solid]]
name = "silica"
stiffness = 1.0e7
tangential_stiffness = 5.0e6
yield_force = 100.0

[[solid]]
name = "plates"
tolerance = 0.1
stiffness = 1.0e7
tangential_stiffness = 5.0e6
unbreakable = true

[[lattice]]
material = "glass"
solid = "silica"
kind = "hexagonal"
origin = [0.0005, 0.0, 0.0105]
count = [40, 1, 4]
radius = 0.0005

[[clusters]]
material = "glass"
solid = "plates"
lower = [0.0, 0.0, 0.0]
upper = [0.04, 0.0, 0.01]
radius = 0.0005
size = 4
count = 20
seed = 3
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` not in BASE");
    BASE.replacen(from, to, 1)
}

/// The clusters of a parsed scene: (positions, radius) of each, in order.
fn clusters_of(s: &Scene, first: usize, size: usize) -> Vec<Vec<[f64; 3]>> {
    s.setup.particles[first..]
        .chunks(size)
        .map(|c| {
            c.iter()
                .map(|p| [p.position.x, p.position.y, p.position.z])
                .collect()
        })
        .collect()
}

fn periodic_distance(a: &[f64; 3], b: &[f64; 3], period: f64) -> f64 {
    let mut dx = b[0] - a[0];
    dx -= period * (dx / period).round();
    (dx * dx + (b[2] - a[2]).powi(2)).sqrt()
}

#[test]
fn clusters_are_straight_touching_lines_apart_from_one_another() {
    let s = parse(BASE, "t.toml").unwrap();
    let first = 160;
    assert_eq!(s.setup.particles.len(), first + 20 * 4);
    let r = 0.0005;
    let plates = s.setup.particles[first..].iter();
    assert!(plates.clone().all(|p| p.solid == Some(1) && p.radius == r));
    let clusters = clusters_of(&s, first, 4);
    for c in &clusters {
        // inside the box: the period along x, the surfaces along z
        for p in c {
            assert!((0.0..0.04).contains(&p[0]), "{p:?}");
            assert!(p[2] >= r - 1e-12 && p[2] <= 0.01 - r + 1e-12, "{p:?}");
            assert_eq!(p[1], 0.0);
        }
        // touching neighbours on one straight line
        for k in 0..3 {
            let d = periodic_distance(&c[k], &c[k + 1], 0.04);
            assert!((d - 2.0 * r).abs() < 1e-12 * r, "{d}");
        }
        let d = periodic_distance(&c[0], &c[3], 0.04);
        assert!((d - 6.0 * r).abs() < 1e-9 * r, "not straight: {d}");
    }
    // every pair of particles of different clusters keeps more than the
    // plates' bonding distance (0.1 r) apart
    for (a, ca) in clusters.iter().enumerate() {
        for cb in &clusters[a + 1..] {
            for p in ca {
                for q in cb {
                    let gap = periodic_distance(p, q, 0.04) - 2.0 * r;
                    assert!(gap >= 0.1 * r, "gap {gap}");
                }
            }
        }
    }
    // random orientations: not all along one axis
    let horizontal = clusters
        .iter()
        .filter(|c| (c[0][2] - c[3][2]).abs() < 1e-12)
        .count();
    assert!(horizontal < 20);
    // the same seed gives the same clusters, another seed others
    assert_eq!(
        parse(BASE, "t.toml").unwrap().setup.particles,
        s.setup.particles
    );
    let other = parse(&edit("seed = 3", "seed = 4"), "t.toml").unwrap();
    assert_ne!(other.setup.particles, s.setup.particles);
}

#[test]
fn each_cluster_gets_its_own_joints_and_no_other() {
    let s = parse(BASE, "t.toml").unwrap();
    let m = MechanicalSolver::new(&s.setup).unwrap();
    let b = m.bonds().unwrap();
    let ids = &m.particles().id;
    let first = 160;
    let mut joints: Vec<(usize, usize)> = (0..b.len())
        .filter(|&k| b.law[k] == 1)
        .map(|k| {
            let (i, j) = (ids[b.i[k] as usize] as usize, ids[b.j[k] as usize] as usize);
            (i.min(j) - first, i.max(j) - first)
        })
        .collect();
    joints.sort();
    // 3 joints per plate, between consecutive particles of one cluster
    let expected: Vec<(usize, usize)> = (0..20)
        .flat_map(|c| (0..3).map(move |k| (4 * c + k, 4 * c + k + 1)))
        .collect();
    assert_eq!(joints, expected);
    assert_eq!(s.setup.solids[1].bond.rupture(), RuptureSpec::Unbreakable);
}

#[test]
fn clusters_along_an_axis_and_in_3d() {
    let s = parse(&edit("seed = 3", "seed = 3\norientation = \"x\""), "t.toml").unwrap();
    for c in clusters_of(&s, 160, 4) {
        assert!(c.iter().all(|p| p[2] == c[0][2]), "{c:?}");
    }
    let s = parse(
        &edit("seed = 3", "seed = 3\norientation = \"z\"").replace("count = 20", "count = 5"),
        "t.toml",
    )
    .unwrap();
    for c in clusters_of(&s, 160, 4) {
        assert!(c.iter().all(|p| p[0] == c[0][0]), "{c:?}");
    }
    let three = r#"
[domain]
dimension = 3

[time]
step_fraction = 0.2

[stop]
steps = 1

[[material]]
name = "m"
density = 1.0
stiffness = 1.0

[[solid]]
name = "rods"
stiffness = 1.0
tangential_stiffness = 1.0
unbreakable = true

[[clusters]]
material = "m"
solid = "rods"
lower = [0.0, 0.0, 0.0]
upper = [20.0, 20.0, 20.0]
radius = 0.5
size = 3
count = 30
"#;
    let s = parse(three, "t.toml").unwrap();
    assert_eq!(s.setup.particles.len(), 90);
    let m = MechanicalSolver::new(&s.setup).unwrap();
    assert_eq!(m.bond_count(), 60);
    let off_plane = s
        .setup
        .particles
        .iter()
        .filter(|p| p.position.y != s.setup.particles[0].position.y);
    assert!(off_plane.count() > 0);
}

/// Each case: (edit of BASE: from, to), the text on the refused line, the key,
/// a fragment of the message.
type Refusal<'a> = ((&'a str, &'a str), &'a str, &'a str, &'a str);

#[track_caller]
fn refuses_all(cases: &[Refusal]) {
    for &((from, to), line, key, fragment) in cases {
        let t = edit(from, to);
        refused(&t, line_of(&t, line), key, fragment);
    }
}

#[test]
fn refuses_cluster_blocks_with_file_line_and_key() {
    let z = "seed = 3";
    let box_top = "upper = [0.04, 0.0, 0.01]";
    refuses_all(&[
        (
            ("solid = \"plates\"\nlower", "lower"),
            "[[clusters]]",
            "solid",
            "joints of their solid",
        ),
        (
            ("size = 4", "size = 0"),
            "size = 0",
            "size",
            "must be in 1..=1000, got 0",
        ),
        (
            ("count = 20", "count = 0"),
            "count = 0",
            "count",
            "must be in 1..=1000000, got 0",
        ),
        (
            ("radius = 0.0005\nsize", "radius = -0.0005\nsize"),
            "-0.0005",
            "radius",
            "must be > 0",
        ),
        (
            (z, "seed = 3\norientation = \"y\""),
            "orientation",
            "orientation",
            "x–z plane",
        ),
        (
            (z, "seed = 3\norientation = \"diagonal\""),
            "orientation",
            "orientation",
            "must be one of",
        ),
        (
            (box_top, "upper = [0.04, 0.001, 0.01]"),
            "0.001, 0.01",
            "upper[1]",
            "y must be 0",
        ),
        (
            (z, "seed = 3\nspacing = 2.0"),
            "spacing",
            "spacing",
            "unknown key",
        ),
        (
            ("solid = \"plates\"\nlower", "solid = \"plate\"\nlower"),
            "\"plate\"",
            "solid",
            "did you mean \"plates\"",
        ),
        // a box too low for a particle
        (
            (box_top, "upper = [0.04, 0.0, 0.0009]"),
            "0.0009",
            "upper",
            "narrower than a cluster",
        ),
        // along the periodic axis: inside the domain's period or exactly it
        (
            (
                "lower = [0.0, 0.0, 0.0]\nupper = [0.04, 0.0, 0.01]",
                "lower = [-0.01, 0.0, 0.0]\nupper = [0.04, 0.0, 0.01]",
            ),
            box_top,
            "upper",
            "periodic axis x",
        ),
        // more than the box can hold, at once; more than random addition reaches
        (
            ("count = 20", "count = 400"),
            "count = 400",
            "count",
            "above even the closest packing",
        ),
        (
            ("count = 20", "count = 100\nmax_attempts = 5000"),
            "count = 100",
            "count",
            "cannot be reached",
        ),
    ]);
    // too short for a cluster along its axis
    let t = edit(z, "seed = 3\norientation = \"z\"").replace(box_top, "upper = [0.04, 0.0, 0.003]");
    refused(&t, line_of(&t, "0.0, 0.003]"), "upper", "its length 0.004");
}

#[test]
fn damage_table_defaults_and_choices() {
    let s = parse(BASE, "t.toml").unwrap();
    assert_eq!(
        s.damage,
        Some(DamageSettings {
            solid: 0,
            axis: 2,
            surface: Surface::Min,
            bins: 40,
            max_depth: None,
        })
    );
    let t = edit(
        "solid = \"silica\"\n\n[[material]]",
        "solid = \"silica\"\naxis = \"z\"\nsurface = \"max\"\nbins = 12\nmax_depth = 6.5\n\n[[material]]",
    );
    let s = parse(&t, "t.toml").unwrap();
    let d = s.damage.unwrap();
    assert_eq!(
        (d.surface, d.bins, d.max_depth),
        (Surface::Max, 12, Some(6.5))
    );
    assert!(
        parse(
            &BASE.replace("[damage]\nsolid = \"silica\"\n", ""),
            "t.toml"
        )
        .unwrap()
        .damage
        .is_none()
    );
}

#[test]
fn refuses_damage_tables_with_file_line_and_key() {
    let table = "solid = \"silica\"\n\n[[material]]";
    let with = |key: &str| format!("solid = \"silica\"\n{key}\n\n[[material]]");
    let (bins, depth, x, y, surface, bin) = (
        with("bins = 0"),
        with("max_depth = -1.0"),
        with("axis = \"x\""),
        with("axis = \"y\""),
        with("surface = \"top\""),
        with("bin = 3"),
    );
    let head = "[damage]\nsolid = \"silica\"";
    refuses_all(&[
        (
            (table, &bins),
            "bins = 0",
            "bins",
            "must be in 1..=10000, got 0",
        ),
        ((table, &depth), "max_depth", "max_depth", "must be > 0"),
        ((table, &x), "axis = \"x\"", "axis", "periodic along x"),
        ((table, &y), "axis = \"y\"", "axis", "x–z plane"),
        (
            (table, &surface),
            "surface",
            "surface",
            "must be one of \"min\", \"max\"",
        ),
        ((table, &bin), "bin = 3", "bin", "did you mean 'bins'"),
        (
            (head, "[damage]\nsolid = \"silicon\""),
            "\"silicon\"",
            "solid",
            "did you mean \"silica\"",
        ),
        (
            (head, "[damage]\nbins = 3"),
            "[damage]",
            "solid",
            "required key is missing",
        ),
    ]);
    // a solid without particles has no joint to count
    let t = edit("[[solid]]\nname = \"silica\"", "[[solid]]\nname = \"empty\"\nstiffness = 1.0\ntangential_stiffness = 1.0\nunbreakable = true\n\n[[solid]]\nname = \"silica\"")
        .replace(head, "[damage]\nsolid = \"empty\"");
    refused(
        &t,
        line_of(&t, "solid = \"empty\""),
        "solid",
        "has 0 particle(s)",
    );
}

#[test]
fn the_new_keys_are_documented() {
    let doc = include_str!("../../docs/scenes.md");
    for (table, keys) in [
        ("clusters", parse::keys::<parse::file::Clusters>()),
        ("damage", parse::keys::<parse::file::Damage>()),
    ] {
        assert!(
            doc.contains(&format!("[{table}]")),
            "no [{table}] in docs/scenes.md"
        );
        for key in keys {
            assert!(
                doc.contains(&format!("| `{key}` |")),
                "{table}.{key} is not in docs/scenes.md"
            );
        }
    }
}

/// (file, plates, plate radius / silica mean radius) of Table 1.
const TABLE_1: [(&str, &str, usize, f64); 4] = [
    (
        "DiscreteBig",
        include_str!("../../scenarios/abrasion_discrete_big.toml"),
        6,
        2.0,
    ),
    (
        "LayerOfLittle",
        include_str!("../../scenarios/abrasion_layer_of_little.toml"),
        39,
        1.0,
    ),
    (
        "DiscreteLittle",
        include_str!("../../scenarios/abrasion_discrete_little.toml"),
        19,
        1.0,
    ),
    (
        "LayerOfBig",
        include_str!("../../scenarios/abrasion_layer_of_big.toml"),
        24,
        2.0,
    ),
];

#[test]
fn the_four_scenes_of_table_1() {
    let mut loads = Vec::new();
    for (name, text, plates, size) in TABLE_1 {
        let s = parse(text, &format!("scenarios/{name}.toml")).unwrap();
        assert!(s.title.contains(name), "{}", s.title);
        let silica = s
            .setup
            .solids
            .iter()
            .position(|x| x.name == "silica")
            .unwrap();
        let abrasive = s
            .setup
            .solids
            .iter()
            .position(|x| x.name == "plates")
            .unwrap();
        assert_eq!(
            s.setup.solids[abrasive].bond.rupture(),
            RuptureSpec::Unbreakable
        );
        assert!(matches!(
            s.setup.solids[silica].bond.rupture(),
            RuptureSpec::Equivalent { .. }
        ));
        assert_eq!(s.stop.detached, Some((silica, 150)), "{name}");
        assert!(s.stop.end_time.is_some(), "{name}: no safety stop");
        assert_eq!(s.damage.as_ref().map(|d| d.solid), Some(silica));
        let p = &s.setup.particles;
        let members: Vec<_> = p.iter().filter(|q| q.solid == Some(silica)).collect();
        let mean = members.iter().map(|q| q.radius).sum::<f64>() / members.len() as f64;
        let plate: Vec<_> = p.iter().filter(|q| q.solid == Some(abrasive)).collect();
        assert_eq!(plate.len(), 4 * plates, "{name}");
        assert!(
            (plate[0].radius / mean - size).abs() < 0.02 * size,
            "{name}: {}",
            plate[0].radius / mean
        );
        assert_eq!(s.setup.periodic, [true, false, false]);
        // one wall driven along x, one loaded along z
        let motions: Vec<_> = s.setup.groups.iter().map(|g| g.motion).collect();
        assert!(motions.iter().any(
            |m| matches!(m, grit_mechanical::setup::Motion::Velocity(v) if v.x > 0.0 && v.z == 0.0)
        ));
        let load = motions.iter().find_map(|m| match m {
            grit_mechanical::setup::Motion::Force { axis: 2, force, .. } => Some(*force),
            _ => None,
        });
        loads.push(load.expect("a wall under a normal load"));
    }
    // the four cases differ by their abrasive only
    assert!(loads.iter().all(|&l| l == loads[0] && l < 0.0), "{loads:?}");
}

/// The four ramped scenes are their scenes with the upper wall's load
/// ramped over 1 ms, and nothing else.
#[test]
fn the_ramped_scenes_differ_by_their_ramp_alone() {
    let ramped_scenes = [
        (
            TABLE_1[0].1,
            include_str!("../../scenarios/abrasion_discrete_big_ramped.toml"),
        ),
        (
            TABLE_1[2].1,
            include_str!("../../scenarios/abrasion_discrete_little_ramped.toml"),
        ),
        (
            TABLE_1[1].1,
            include_str!("../../scenarios/abrasion_layer_of_little_ramped.toml"),
        ),
        (
            TABLE_1[3].1,
            include_str!("../../scenarios/abrasion_layer_of_big_ramped.toml"),
        ),
    ];
    for (plain, ramped) in ramped_scenes {
        let plain = parse(plain, "plain.toml").unwrap();
        let ramped = parse(ramped, "ramped.toml").unwrap();
        let mut setup = ramped.setup.clone();
        let wall = setup
            .groups
            .iter_mut()
            .find(|g| g.name == "upper_wall")
            .unwrap();
        assert_eq!(wall.ramp, grit_mechanical::ramp::Ramp::linear(1.0e-3));
        wall.ramp = Default::default();
        assert!(
            setup == plain.setup,
            "{}: the setups differ beyond the ramp",
            ramped.title
        );
        assert_eq!(ramped.stop, plain.stop);
    }
}
