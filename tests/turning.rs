//! Rigid groups that turn (`[[group]] angular_velocity`, `rotation`;
//! docs/scenes.md): an imposed rotation turns the group exactly and rigidly;
//! a free one keeps its angular momentum without torque, swings as a
//! compound pendulum under gravity, and shares its angular momentum with a
//! ball that hits it; a restart mid-swing changes no bit; the refusals.

mod common;

use common::{grit, scratch, stderr, values, write_scene};

const MASS: f64 = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;

fn scene(gravity: &str, steps: u64, every: u64, rest: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
gravity = {gravity}
[time]
step = 1.0e-5
[stop]
steps = {steps}
[output]
every = {every}
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
{rest}"#
    )
}

/// Two spheres 4 mm apart turned at 100 rad/s about z for 1000 steps of
/// 10 µs (1 rad): they sit where the rotation puts them, to 10⁻¹²,
/// still 4 mm apart; with a ramp over 5 ms the angle is ω (t − T/2).
#[test]
fn an_imposed_rotation_turns_the_group_exactly() {
    for (ramp, angle) in [
        ("", 1.0f64),
        ("ramp_time = 5.0e-3\n", 100.0 * (0.01 - 0.0025)),
    ] {
        let rest = format!(
            r#"[[group]]
name = "rotor"
motion = "fixed"
angular_velocity = [0.0, 0.0, 100.0]
{ramp}[[particles]]
material = "steel"
group = "rotor"
positions = [[-0.002, 0.0, 0.0], [0.002, 0.0, 0.0]]
radius = 0.001
"#
        );
        let (v, out) = common::run_text(
            "turning",
            "imposed",
            &scene("[0.0, 0.0, 0.0]", 1000, 1000, &rest),
        );
        let x = values(&out, "coordinates");
        let last = &x[x.len() - 6..];
        let (c, s) = (angle.cos(), angle.sin());
        for (k, e) in [0.002 * c, 0.002 * s, 0.0].iter().enumerate() {
            assert!(
                (last[3 + k] - e).abs() < 1e-14,
                "{ramp}: x[{k}] = {}, expected {e}",
                last[3 + k]
            );
        }
        let d = ((last[3] - last[0]).powi(2) + (last[4] - last[1]).powi(2)).sqrt();
        assert!((d - 0.004).abs() < 1e-15, "{d}");
        // ½ Σ m (ω r)² + ½ Σ I ω²
        let kinetic = v["energies"]["kinetic"].as_f64().unwrap();
        let expected = 2.0 * 0.5 * MASS * (100.0f64 * 0.002).powi(2);
        assert!((kinetic - expected).abs() < 1e-12 * expected, "{kinetic:e}");
        assert_eq!(v["groups"][1]["angular_velocity"][2], 100.0);
    }
}

/// The rotor at 100 rad/s for 500 steps (0.5 rad), then a stage at
/// −50 rad/s for 500 (−0.25 rad): it sits at 0.25 rad, to 10⁻¹⁴; the change
/// of its kinetic energy is booked as driver work (the ledger closes to
/// 10⁻¹² of it); a restart inside the second stage changes no bit.
#[test]
fn a_stage_changes_an_imposed_angular_velocity() {
    let rest = r#"[[group]]
name = "rotor"
motion = "fixed"
angular_velocity = [0.0, 0.0, 100.0]
[[particles]]
material = "steel"
group = "rotor"
positions = [[-0.002, 0.0, 0.0], [0.002, 0.0, 0.0]]
radius = 0.001
[[stage]]
name = "fast"
[stage.stop]
steps = 500
[[stage]]
name = "back"
[stage.stop]
steps = 500
[[stage.group]]
name = "rotor"
motion = "fixed"
angular_velocity = [0.0, 0.0, -50.0]
"#;
    let text = scene("[0.0, 0.0, 0.0]", 1000, 100, rest).replace("[stop]\nsteps = 1000\n", "");
    let dir = common::run_and_restart("turning", "stage", &text, 700);
    let x = values(&dir.join("a.nc"), "coordinates");
    let last = &x[x.len() - 6..];
    let angle: f64 = 0.25;
    for (k, e) in [0.002 * angle.cos(), 0.002 * angle.sin()]
        .iter()
        .enumerate()
    {
        assert!(
            (last[3 + k] - e).abs() < 1e-14,
            "x[{k}] = {}, expected {e}",
            last[3 + k]
        );
    }
    assert_eq!(x, values(&dir.join("b.nc"), "coordinates"));
    let v = common::read_summary(&dir.join("a.json"));
    let kinetic = v["energies"]["kinetic"].as_f64().unwrap();
    let expected = 2.0 * 0.5 * MASS * (50.0f64 * 0.002).powi(2);
    assert!((kinetic - expected).abs() < 1e-12 * expected, "{kinetic:e}");
    let balance = values(&dir.join("a.nc"), "energy_balance");
    let drift = (balance[balance.len() - 1] - balance[0]).abs();
    assert!(drift < 1e-12 * expected, "drift {drift:e}");
}

/// A compound pendulum: one sphere 1 cm below a fixed pivot, turning freely
/// under gravity from 0.05 rad. Its half period between two passes through
/// the bottom is π √(I/(m g L)) (1 + θ₀²/16), I = m L² + 2/5 m R², to 10⁻⁶
/// (the series' next term is 2·10⁻⁸; measured: 1.8·10⁻⁸).
#[test]
fn a_freely_turning_group_swings_as_a_compound_pendulum() {
    let (l, theta0): (f64, f64) = (0.01, 0.05);
    let rest = format!(
        r#"[[group]]
name = "bob"
motion = "fixed"
rotation = "free"
centre = [0.0, 0.0, 0.0]
[[particles]]
material = "steel"
group = "bob"
positions = [[{}, 0.0, {}]]
radius = 0.001
"#,
        l * theta0.sin(),
        -l * theta0.cos()
    );
    let (_, out) = common::run_text(
        "turning",
        "pendulum",
        &scene("[0.0, 0.0, -9.81]", 40000, 10, &rest),
    );
    let x: Vec<f64> = values(&out, "coordinates")
        .chunks(3)
        .map(|p| p[0])
        .collect();
    let dt = 10.0 * 1.0e-5;
    // the times x passes through 0, linearly interpolated
    let crossings: Vec<f64> = (1..x.len())
        .filter(|&k| x[k - 1].signum() != x[k].signum())
        .map(|k| dt * ((k - 1) as f64 + x[k - 1] / (x[k - 1] - x[k])))
        .collect();
    assert!(crossings.len() >= 3, "{crossings:?}");
    let half = crossings[2] - crossings[1];
    let inertia = MASS * l * l + 0.4 * MASS * 1e-6;
    let expected = std::f64::consts::PI
        * (inertia / (MASS * 9.81 * l)).sqrt()
        * (1.0 + theta0 * theta0 / 16.0);
    assert!(
        (half / expected - 1.0).abs() < 1e-6,
        "half period {half} against {expected}"
    );
    // the ledger: no loss, so the balance stays where it started, to 10⁻⁶
    // of the swing's energy
    let balance = values(&out, "energy_balance");
    let swing = MASS * 9.81 * l * (1.0 - theta0.cos());
    let drift = (balance[balance.len() - 1] - balance[0]).abs();
    assert!(
        drift < 1e-6 * swing,
        "balance drifted by {drift:e} (swing {swing:e})"
    );
}

/// A free rod of two spheres on a fixed pivot at its centre, hit at one
/// end by a ball: without friction and gravity, the angular momentum about
/// the pivot, the rod's L plus the ball's r × m v, is the same before and
/// after the impact to 10⁻¹² (measured: 3·10⁻¹⁴).
#[test]
fn a_free_group_shares_its_angular_momentum_with_a_ball_that_hits_it() {
    let rest = r#"[[group]]
name = "rod"
motion = "fixed"
rotation = "free"
[[particles]]
material = "steel"
group = "rod"
positions = [[-0.005, 0.0, 0.0], [0.005, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
positions = [[0.005, 0.0, 0.00205]]
radius = 0.001
velocity = [0.0, 0.0, -0.2]
"#;
    let (v, out) = common::run_text(
        "turning",
        "hit",
        &scene("[0.0, 0.0, 0.0]", 2000, 2000, rest),
    );
    let rod = &v["groups"][1];
    let l_rod = rod["angular_momentum"][1].as_f64().unwrap();
    let x = values(&out, "coordinates");
    let u = values(&out, "velocities");
    let (x, u) = (&x[x.len() - 3..], &u[u.len() - 3..]);
    // L_y of the ball about the origin: m (z v_x − x v_z)
    let l_ball = MASS * (x[2] * u[0] - x[0] * u[2]);
    let before = MASS * (-(0.005) * (-0.2));
    assert!(
        l_rod.abs() > 0.1 * before.abs(),
        "the rod did not turn: {l_rod:e}"
    );
    assert!(
        (l_rod + l_ball - before).abs() < 1e-12 * before.abs(),
        "L before {before:e}, after {:e} (rod {l_rod:e}, ball {l_ball:e})",
        l_rod + l_ball
    );
}

/// A checkpoint mid-swing of the pendulum: the restart ends bit for bit.
#[test]
fn a_restart_mid_swing_goes_on_bit_for_bit() {
    let rest = r#"[[group]]
name = "bob"
motion = "fixed"
rotation = "free"
centre = [0.0, 0.0, 0.0]
[[particles]]
material = "steel"
group = "bob"
positions = [[0.001, 0.0, -0.01]]
radius = 0.001
"#;
    let dir = common::run_and_restart(
        "turning",
        "restart",
        &scene("[0.0, 0.0, -9.81]", 3000, 500, rest),
        1300,
    );
    assert_eq!(
        values(&dir.join("a.nc"), "coordinates"),
        values(&dir.join("b.nc"), "coordinates")
    );
    let read = |p: &str| common::read_summary(&dir.join(p));
    assert_eq!(read("a.json")["groups"], read("b.json")["groups"]);
}

/// What cannot turn, refused with its place.
#[test]
fn bad_rotations_are_refused() {
    let group = |keys: &str| {
        scene(
            "[0.0, 0.0, 0.0]",
            10,
            10,
            &format!(
                "[[group]]\nname = \"g\"\n{keys}[[particles]]\nmaterial = \"steel\"\ngroup = \"g\"\npositions = [[0.0, 0.0, 0.0]]\nradius = 0.001\n"
            ),
        )
    };
    for (keys, message) in [
        (
            "motion = \"free\"\nangular_velocity = [0.0, 0.0, 1.0]\n",
            "not with motion = \"free\"",
        ),
        (
            "motion = \"fixed\"\nrotation = \"imposed\"\n",
            "required key is missing",
        ),
        ("motion = \"fixed\"\nrotation = \"spinning\"\n", "rotation"),
    ] {
        let e = grit::scene::parse(&group(keys), "s.toml").unwrap_err();
        assert!(e.to_string().contains(message), "{keys}: {e}");
        assert!(e.to_string().contains("group \"g\""), "{keys}: {e}");
    }
    let dir = scratch("turning", "refusals");
    let periodic = group("motion = \"fixed\"\nangular_velocity = [0.0, 0.0, 1.0]\n").replace(
        "dimension = 3\n",
        "dimension = 3\nperiodic = [\"x\"]\nlower = [-0.01, -0.01, -0.01]\nupper = [0.01, 0.01, 0.01]\n",
    );
    let path = write_scene(&dir, &periodic);
    let o = grit(&["check", path.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("a turning group in a periodic box is not supported"),
        "{}",
        stderr(&o)
    );
    for (keys, stage_keys, message) in [
        (
            "motion = \"fixed\"\n",
            "angular_velocity = [0.0, 1.0, 0.0]\n",
            "group \"g\" does not turn at an imposed angular velocity",
        ),
        (
            "motion = \"fixed\"\nrotation = \"free\"\n",
            "angular_velocity = [0.0, 1.0, 0.0]\n",
            "does not turn at an imposed angular velocity",
        ),
        (
            "motion = \"fixed\"\nangular_velocity = [0.0, 0.0, 1.0]\n",
            "centre = [0.0, 0.0, 0.0]\n",
            "not how it turns",
        ),
        (
            "motion = \"fixed\"\nangular_velocity = [0.0, 0.0, 1.0]\n",
            "spin = 1.0\n",
            "is a key of [[stage.wall]]",
        ),
    ] {
        let staged = group(keys)
            + "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 5\n[[stage.group]]\nname = \"g\"\nmotion = \"fixed\"\n"
            + stage_keys;
        let e =
            grit::scene::parse(&staged.replace("[stop]\nsteps = 10\n", ""), "s.toml").unwrap_err();
        assert!(e.to_string().contains(message), "{stage_keys}: {e}");
        assert!(e.to_string().contains("s.toml:"), "{e}");
    }
    let e = grit::scene::parse(&group("motion = \"fixed\"\nspin = 1.0\n"), "s.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("is a key of [[wall]] and [[stage.wall]]"),
        "{e}"
    );
}

/// The example of docs/scenes.md's turning groups is read as written.
#[test]
fn the_documented_rotation_example_is_read_as_written() {
    let doc = include_str!("../docs/scenes.md");
    let section = &doc[doc.find("A turning group is rigid to rounding").unwrap()..];
    let from = section.find("```toml\n").unwrap() + "```toml\n".len();
    let example = &section[from..from + section[from..].find("```").unwrap()];
    let particles = "[[particles]]\nmaterial = \"steel\"\ngroup = \"arm\"\npositions = [[0.005, 0.0, 0.0]]\nradius = 0.001\n[[particles]]\nmaterial = \"steel\"\ngroup = \"roller\"\npositions = [[0.0, 0.0, 0.01]]\nradius = 0.001\n";
    let s = grit::scene::parse(
        &scene("[0.0, 0.0, 0.0]", 10, 10, &format!("{example}{particles}")),
        "doc.toml",
    )
    .unwrap();
    use grit_mechanical::setup::Rotation;
    assert!(matches!(s.setup.groups[1].rotation, Rotation::Free(_)));
    assert_eq!(
        s.setup.groups[2].rotation,
        Rotation::Imposed(grit_mechanical::Vec3::new(0.0, -10.0, 0.0))
    );
}
