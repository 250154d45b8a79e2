//! Dense packings (collective rearrangement).

use super::tests::{BASE, COLUMN, line_of, refused};
use super::*;
use crate::build::{PackingSpec, Periodicity, RadiusLaw, Target};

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
