//! The lattice and random-packing generators, and the overlap check.

use super::tests::{BAR, BASE, IMPACT, line_of, refused};
use super::*;
use crate::build::{self as generate, LatticeKind, PackingSpec, Periodicity, RadiusLaw, Target};

// ---------------------------------------------------------------- generators

pub(super) fn min_distance(p: &[[f64; 3]]) -> f64 {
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

pub(super) fn assert_no_overlap(p: &[[f64; 3]], r: &[f64], per: &Periodicity) {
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
