//! `grit calibrate`: virtual tests against the lattices' analytic moduli and
//! conductivities, and the refusals.
//!
//! A Bravais lattice (2D hexagonal, 3D fcc) deforms affinely under a uniform
//! strain and its particles do not rotate (the joints' grip torques cancel by
//! symmetry), so the energy density is W = (1/V_p) Σ over the half bonds of
//! ½ s² [k_n (n·ε·n)² + k_s (|ε n|² − (n·ε·n)²)]; its stiffness tensor gives E
//! and ν (2D: E = 2√3 k_n (k_n + k_s)/(3 k_n + k_s), ν = (k_n − k_s)/(3 k_n +
//! k_s) per unit thickness). A joint of conductance H = k A_b/L_b conducts the
//! same way: k_eff = (1/V_p) Σ H s² n n. The finite samples differ from the
//! infinite lattice by their surface layer (its particles have fewer joints):
//! about 1/(rows across), which sets the tolerances.

mod common;

use grit::calibrate::{conduction, elastic, sample};

const KN: f64 = 1.0e6;
const KS: f64 = 3.0e5;

fn scene(dimension: usize, block: &str) -> String {
    let (lo, hi) = if dimension == 2 {
        ("[-1.0, 0.0, -1.0]", "[1.0, 0.0, 1.0]")
    } else {
        ("[-1.0, -1.0, -1.0]", "[1.0, 1.0, 1.0]")
    };
    format!(
        r#"
[domain]
dimension = {dimension}
lower = {lo}
upper = {hi}
[time]
step_fraction = 0.5
[stop]
steps = 1
[[material]]
name = "silica"
density = 2200.0
stiffness = {KN:e}
damping = 0.1
[[solid]]
name = "block"
stiffness = {KN:e}
tangential_stiffness = {KS:e}
yield_force = 50.0
{block}
[thermal]
[[thermal.material]]
material = "silica"
conductivity = 1.4
specific_heat = 730.0
"#
    )
}

fn lattice(kind: &str, count: [usize; 3]) -> String {
    format!(
        "[[lattice]]\nmaterial = \"silica\"\nsolid = \"block\"\nkind = \"{kind}\"\norigin = [0.0, 0.0, 0.0]\ncount = {count:?}\nradius = 0.001\n"
    )
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn a_hexagonal_lattice_gives_the_analytic_moduli_and_conductivity() {
    let text = scene(2, &lattice("hexagonal", [48, 1, 24]));
    let sc = grit::scene::parse(&text, "hex.toml").unwrap();
    let s = sample::sample(&sc.setup, "hex.toml", "block", None).unwrap();
    assert_eq!(s.axis, 0);
    let t = elastic::elastic(&s, 1.0, |_| {}).unwrap();
    let e = 2.0 * 3f64.sqrt() * KN * (KN + KS) / (3.0 * KN + KS);
    let nu = (KN - KS) / (3.0 * KN + KS);
    // the surface rows carry 1/6 less: 2 rows × 1/6 / 24 rows ≈ 1.4 % softer
    assert!(
        rel(t.young_modulus, e) < 0.025,
        "E {:e} against {e:e}",
        t.young_modulus
    );
    assert!(
        rel(t.poisson_ratio, nu) < 0.03,
        "ν {} against {nu}",
        t.poisson_ratio
    );
    // H = k 2 r_b / L_b = k between touching discs: k_eff = √3 k
    let h =
        conduction::conduction(&s, &[1.4], grit_thermal::ConductanceKind::default_for(2)).unwrap();
    assert!(
        rel(h.conductivity, 3f64.sqrt() * 1.4) < 0.025,
        "k {}",
        h.conductivity
    );
    // the first joint breaks when its F₁ reaches F_y: a stress of E ε₁
    let e1 = t.first_rupture_strain.unwrap();
    assert!(e1 > 0.0 && e1 < 0.05, "{e1}");
}

#[test]
fn a_missing_solid_and_a_small_sample_are_refused_and_nothing_is_written() {
    let dir = common::scratch("calibrate", "refusals");
    let path = common::write_scene(&dir, &scene(2, &lattice("hexagonal", [10, 1, 6])));
    let json = dir.join("out.json");
    let out = common::grit(&[
        "calibrate",
        path.to_str().unwrap(),
        "--solid",
        "plate",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let e = common::stderr(&out);
    assert!(
        e.contains("has no solid named 'plate' (its solids: 'block')"),
        "{e}"
    );
    let out = common::grit(&[
        "calibrate",
        path.to_str().unwrap(),
        "--solid",
        "block",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let e = common::stderr(&out);
    assert!(
        e.contains("solid 'block': its sample has 60 particles")
            && e.contains("needs at least 150 particles"),
        "{e}"
    );
    assert!(!json.exists(), "nothing written on failure");
    let out = common::grit(&[
        "calibrate",
        path.to_str().unwrap(),
        "--solid",
        "block",
        "--axis",
        "y",
    ]);
    assert!(
        common::stderr(&out).contains("is not a loading axis"),
        "{}",
        common::stderr(&out)
    );
}
