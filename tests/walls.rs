//! `[[wall]]` (docs/scenes.md): a plane or a cylinder meets a particle as a
//! particle of infinite radius and mass would; a ball rests in a drum on
//! m g; a servo lid reaches its target force; a spinning floor drags a ball
//! along ω × r; a restart mid-contact and the thread count change no bit;
//! the refusals, located.

mod common;

use common::{scratch, values, write_scene};

/// One steel ball (R = 1 mm) moving at `velocity` toward what `target` adds,
/// 400 steps of 1 µs, friction 0.3.
fn ball(velocity: &str, target: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-6
[stop]
steps = 400
[output]
every = 100
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
friction = 0.3
[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0010503]]
radius = 0.001
velocity = {velocity}
{target}"#
    )
}

const FLOOR: &str = r#"[[wall]]
name = "floor"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

/// The floor as a fixed sphere of radius 100 m whose top is at z = 0.
const BIG: &str = r#"[[group]]
name = "big"
motion = "fixed"
[[particles]]
material = "steel"
group = "big"
positions = [[0.0, 0.0, -100.0]]
radius = 100.0
"#;

fn last(out: &std::path::Path, name: &str, width: usize) -> Vec<f64> {
    let v = values(out, name);
    v[v.len() - width..].to_vec()
}

/// An oblique impact with friction on the plane and on the sphere of 100 m:
/// the same rebound velocity and spin to the curvature of the big sphere
/// (the ball slides 25 µm on it: 2.5·10⁻⁷ of its radius), the head-on
/// frictionless one to 10⁻⁹.
#[test]
fn a_wall_contact_is_a_contact_with_a_particle_of_infinite_radius() {
    for (velocity, tolerance) in [("[0.1, 0.0, -0.5]", 1e-5), ("[0.0, 0.0, -0.5]", 1e-9)] {
        let (_, wall) = common::run_text("walls", "wall", &ball(velocity, FLOOR));
        let (_, sphere) = common::run_text("walls", "sphere", &ball(velocity, BIG));
        // the ball is particle 1 in both files
        let v_wall = &values(&wall, "velocities");
        let v_sphere = &values(&sphere, "velocities");
        let (a, b) = (
            &v_wall[v_wall.len() - 3..],
            &v_sphere[v_sphere.len() - 6..v_sphere.len() - 3],
        );
        for k in 0..3 {
            assert!(
                (a[k] - b[k]).abs() <= tolerance * 0.5,
                "{velocity}: v[{k}] {} against {}",
                a[k],
                b[k]
            );
        }
        // the ball rebounded: v_z ≈ e 0.5 with e = exp(−απ/√(1−α²)) = 0.729
        assert!((a[2] - 0.3646).abs() < 2e-3, "{}", a[2]);
        // the angular speed |ω| (one value per particle and frame)
        let w_wall = last(&wall, "spin", 1)[0];
        let w_sphere = last(&sphere, "spin", 2)[0];
        assert!(
            (w_wall - w_sphere).abs() <= tolerance * w_wall.abs().max(1.0),
            "{velocity}: |ω| {w_wall} against {w_sphere}"
        );
    }
}

/// The same with the Hertz–Mindlin law (R* = R_i on the wall, R_i (1 −
/// 10⁻⁵) on the sphere of 100 m): the rebound velocities agree to 10⁻⁴.
#[test]
fn a_hertz_wall_contact_is_one_with_a_sphere_of_infinite_radius() {
    let hertz = |text: String| {
        text.replace(
            "stiffness = 1.0e5\ndamping = 0.1\nfriction = 0.3\n",
            "contact_model = \"hertz_mindlin\"\nyoung_modulus = 2.0e11\npoisson_ratio = 0.3\nrestitution = 0.9\nfriction = 0.3\n",
        )
        .replace("step = 1.0e-6", "step = 5.0e-8\nimpact_speed = 1.0")
        .replace("steps = 400", "steps = 3000")
        // the first touch between two steps, not at one (a contact that
        // starts a step earlier has a tangential spring a step longer)
        .replace("0.0010503", "0.00105031")
    };
    let (_, wall) = common::run_text(
        "walls",
        "hertz_wall",
        &hertz(ball("[0.1, 0.0, -0.5]", FLOOR)),
    );
    let (_, sphere) = common::run_text(
        "walls",
        "hertz_sphere",
        &hertz(ball("[0.1, 0.0, -0.5]", BIG)),
    );
    let (a, b) = (values(&wall, "velocities"), values(&sphere, "velocities"));
    let (a, b) = (&a[a.len() - 3..], &b[b.len() - 6..b.len() - 3]);
    assert!(a[2] > 0.4, "it rebounded: {}", a[2]);
    for k in [0, 2] {
        assert!(
            (a[k] - b[k]).abs() < 1e-4 * a[k].abs(),
            "v[{k}] {} against {}",
            a[k],
            b[k]
        );
    }
}

/// A ball in a horizontal drum (a cylinder along y, R = 5 mm) settles under
/// gravity with background damping: the drum carries m g, the ball rests at
/// its bottom at the linear contact's overlap m g / K.
#[test]
fn a_ball_in_a_drum_rests_on_m_g() {
    let text = r#"[domain]
dimension = 3
gravity = [0.0, 0.0, -9.81]
[time]
step_fraction = 0.1
background_damping = 300.0
[stop]
end_time = 0.1
[output]
every = 100000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e4
damping = 0.3
[[particles]]
material = "steel"
positions = [[0.0, 0.0, -0.0035]]
radius = 0.001
[[wall]]
name = "drum"
kind = "cylinder"
material = "steel"
point = [0.0, 0.0, 0.0]
direction = [0.0, 1.0, 0.0]
radius = 0.005
"#;
    let (v, out) = common::run_text("walls", "drum", text);
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let drum = &v["walls"][0];
    assert_eq!(drum["contacts"], 1);
    let fz = drum["force"][2].as_f64().unwrap();
    assert!(((-fz) - m * 9.81).abs() < 1e-9 * m * 9.81, "{fz:e}");
    let z = last(&out, "coordinates", 3)[2];
    let rest = -(0.005 - 0.001) - m * 9.81 / 1.0e4;
    assert!((z - rest).abs() < 1e-12, "z = {z:e}, expected {rest:e}");
}

/// A ball between a floor and a servo lid (no gravity): the lid comes down
/// at g × 1 N = 1 cm/s, touches, and its force settles on the target of 1 N; the
/// loop's time constant (1 + g c)/(g K/2) is 2.0 ms (two contacts in series),
/// so 100 ms (50 ms to come down at g × 1 N = 1 cm/s) leave it within 10⁻⁶ N.
#[test]
fn a_servo_lid_presses_with_its_target_force() {
    let text = r#"[domain]
dimension = 3
[time]
step = 1.0e-6
[stop]
end_time = 0.1
[output]
every = 500
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.001]]
radius = 0.001
[[wall]]
name = "floor"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[wall]]
name = "lid"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0025]
normal = [0.0, 0.0, -1.0]
motion = "servo"
axis = "z"
force = -1.0
servo_gain = 1.0e-2
max_speed = 0.05
"#;
    let (v, out) = common::run_text("walls", "servo", text);
    // within 5 τ = 10 ms of its first touch the force is within 1 % of 1 N
    let times = values(&out, "time");
    let force: Vec<f64> = values(&out, "wall_force").chunks(6).map(|f| f[5]).collect();
    let touch = force.iter().position(|&f| f > 0.0).unwrap();
    let settled = times
        .iter()
        .position(|&t| t >= times[touch] + 0.010)
        .unwrap();
    assert!(
        (force[settled] - 1.0).abs() < 1e-2,
        "{} N at {} s",
        force[settled],
        times[settled]
    );
    let lid = &v["walls"][1];
    let f = lid["force"][2].as_f64().unwrap();
    assert!((f - 1.0).abs() < 1e-6, "lid force {f}");
    let floor = v["walls"][0]["force"][2].as_f64().unwrap();
    assert!((floor + 1.0).abs() < 1e-6, "floor force {floor}");
    // the lid went down by the gap and the two overlaps F/K
    let dz = lid["displacement"][2].as_f64().unwrap();
    assert!((dz + (0.0005 + 2.0 * 1.0 / 1.0e5)).abs() < 1e-9, "{dz:e}");
}

/// A ball resting on a floor that spins about z at 10 rad/s, 2 mm from the
/// axis: friction drags it along ω × r (+y), not across it.
#[test]
fn a_spinning_floor_drags_a_ball_along_its_surface_velocity() {
    let (_, out) = common::run_text("walls", "spin", SPINNING);
    let v = last(&out, "velocities", 3);
    assert!(v[1] > 1.0e-3, "v_y = {:e}", v[1]);
    assert!(v[0].abs() < 1e-2 * v[1], "v_x = {:e}", v[0]);
    // it cannot outrun the surface under it: |v| < ω r (2 cm/s)
    assert!(v[1] < 0.02 + 1e-9, "v_y = {:e}", v[1]);
}

/// A ball 2 mm off the axis of a table spinning at 10 rad/s.
const SPINNING: &str = r#"[domain]
dimension = 3
gravity = [0.0, 0.0, -9.81]
[time]
step_fraction = 0.1
[stop]
end_time = 2.0e-3
[output]
every = 100000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.3
friction = 0.5
[[particles]]
material = "steel"
positions = [[0.002, 0.0, 0.000999]]
radius = 0.001
[[wall]]
name = "table"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
spin = 10.0
"#;

/// A ball resting on the spinning table (its static overlap m g / k): the
/// spin's work, Σ f · (ω × r) at the contact, is booked as driver work and
/// the ledger closes to 10⁻⁶ of it (it goes into the ball's motion and the
/// friction's slip).
#[test]
fn a_spinning_walls_work_is_booked() {
    let text = SPINNING.replace("0.000999]", "0.0009999967953]");
    let (v, out) = common::run_text("walls", "spin_work", &text);
    let work = v["energies"]["driver_work"].as_f64().unwrap();
    let balance = values(&out, "energy_balance");
    let drift = (balance[balance.len() - 1] - balance[0]).abs();
    let kinetic = v["energies"]["kinetic"].as_f64().unwrap();
    println!("spin work {work:e} J, kinetic {kinetic:e} J, drift {drift:e} J");
    assert!(work > kinetic && kinetic > 1e-10, "{work:e} {kinetic:e}");
    assert!(drift < 1e-6 * work, "drift {drift:e} of {work:e}");
}

/// The table held still in a first stage (`[[stage.wall]] spin = 0`), then
/// spinning at its `[[wall]]` spin: the ball rests, then is dragged; the
/// ledger closes through the change to 10⁻³ of the spin's work (the
/// abrupt start costs the work of about half a step, P Δt/2 ≈ 2·10⁻¹² J).
#[test]
fn a_stage_stops_and_starts_a_walls_spin() {
    let text = SPINNING.replace("0.000999]", "0.0009999967953]")
        + r#"[[stage]]
name = "still"
[stage.stop]
steps = 500
[[stage.wall]]
name = "table"
motion = "fixed"
spin = 0.0
[[stage]]
name = "spinning"
"#;
    let (v, out) = common::run_text("walls", "spin_stage", &text);
    let times = values(&out, "time");
    let t1 = v["stages"][0]["end_time"].as_f64().unwrap();
    let k = times.iter().position(|&t| t == t1).unwrap();
    let vel = values(&out, "velocities");
    assert!(
        vel[3 * k..3 * k + 2].iter().all(|&x| x.abs() < 1e-15),
        "{:?}",
        &vel[3 * k..3 * k + 3]
    );
    assert!(vel[vel.len() - 2] > 1e-3, "v_y = {:e}", vel[vel.len() - 2]);
    let work = v["energies"]["driver_work"].as_f64().unwrap();
    let balance = values(&out, "energy_balance");
    let drift = (balance[balance.len() - 1] - balance[0]).abs();
    assert!(
        work > 0.0 && drift < 1e-3 * work,
        "drift {drift:e} of {work:e}"
    );
}

/// A checkpoint in the middle of the oblique impact (the tangential history
/// of the wall contact inside it): the restart ends bit for bit as the run
/// without one.
#[test]
fn a_restart_in_a_wall_contact_goes_on_bit_for_bit() {
    let dir = common::run_and_restart("walls", "restart", &ball("[0.1, 0.0, -0.5]", FLOOR), 130);
    for name in ["coordinates", "velocities", "spin", "wall_force"] {
        assert_eq!(
            values(&dir.join("a.nc"), name),
            values(&dir.join("b.nc"), name),
            "{name}"
        );
    }
}

/// 4096 spheres on a floor (two chunks of the wall pass): 1 and 2 threads
/// give the same bits.
#[test]
fn the_wall_pass_is_the_same_whatever_the_thread_count() {
    let text = r#"[domain]
dimension = 3
gravity = [0.0, 0.0, -9.81]
[time]
step_fraction = 0.1
[stop]
steps = 200
[output]
every = 100
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.3
friction = 0.3
[[lattice]]
material = "steel"
kind = "cubic"
origin = [0.001, 0.001, 0.001]
count = [16, 16, 16]
radius = 0.001
spacing = 0.0021
[[wall]]
name = "floor"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;
    let dir = scratch("walls", "threads");
    let path = write_scene(&dir, text);
    let one = common::run_with_summary(&path, &dir.join("1.nc"), &dir.join("1.json"), "1");
    let two = common::run_with_summary(&path, &dir.join("2.nc"), &dir.join("2.json"), "2");
    assert_eq!(one["walls"], two["walls"]);
    assert_eq!(one["walls"][0]["contacts"], 256);
    assert_eq!(
        values(&dir.join("1.nc"), "coordinates"),
        values(&dir.join("2.nc"), "coordinates")
    );
}

/// The example of docs/scenes.md's `[[wall]]` section is read as written.
#[test]
fn the_documented_wall_example_is_read_as_written() {
    let doc = include_str!("../docs/scenes.md");
    let section = &doc[doc.find("## `[[wall]]`").unwrap()..];
    let from = section.find("```toml\n").unwrap() + "```toml\n".len();
    let example = &section[from..from + section[from..].find("```").unwrap()];
    let scene = ball("[0.0, 0.0, 0.0]", example).replace("0.0010503", "0.005");
    let s = grit::scene::parse(&scene, "doc.toml").unwrap();
    assert_eq!(s.setup.walls.len(), 2);
    assert!(matches!(
        s.setup.walls[1].motion,
        grit_mechanical::setup::Motion::Servo { axis: 2, .. }
    ));
}

/// Bad walls, each refused at its line and key.
#[test]
fn bad_walls_are_refused_with_their_place() {
    let wall = |keys: &str| format!("[[wall]]\nname = \"w\"\nmaterial = \"steel\"\n{keys}");
    let cases: Vec<(String, &str, &str)> = vec![
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0011]\nnormal = [0.0, 0.0, 1.0]\n"),
            "wall \"w\" starts inside 1 particle(s): particle 1",
            "point = [0.0, 0.0, 0.0011]",
        ),
        (
            wall("point = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"),
            "required key is missing",
            "[[wall]]",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n"),
            "must be a non-zero direction",
            "normal = [0.0, 0.0, 0.0]",
        ),
        (
            wall("kind = \"cylinder\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"),
            "is a key of a plane wall",
            "normal = [0.0, 0.0, 1.0]",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nmotion = \"force\"\naxis = \"z\"\nforce = 1.0\n"),
            "required with motion = \"force\"",
            "[[wall]]",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nmass = 1.0\n"),
            "is only used with motion = \"force\"",
            "mass = 1.0",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nmotion = \"free\"\n"),
            "a wall is never free",
            "motion = \"free\"",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nlower = [0.0, 0.0, 0.0]\n"),
            "required key is missing",
            "[[wall]]",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nvelocity = [1.0, 0.0, 0.0]\n"),
            "needs motion = \"velocity\"",
            "velocity = [1.0, 0.0, 0.0]",
        ),
        (
            wall("kind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nmaterial_ = 1\n"),
            "unknown key",
            "material_",
        ),
        (
            "[[wall]]\nname = \"w\"\nmaterial = \"stel\"\nkind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n".to_string(),
            "material \"stel\" is not defined; did you mean \"steel\"",
            "material = \"stel\"",
        ),
    ];
    for (walls, message, at) in &cases {
        let text = ball("[0.0, 0.0, 0.0]", walls);
        let e = grit::scene::parse(&text, "s.toml").unwrap_err();
        let from = text.len() - walls.len();
        let line = text[..from + text[from..].find(at).unwrap()]
            .matches('\n')
            .count()
            + 1;
        assert!(e.to_string().contains(message), "{walls}: {e}");
        assert_eq!(e.line, line, "{walls}: {e}");
    }
    // 2D: a cylinder's axis is y
    let text = ball("[0.0, 0.0, 0.0]", "").replace("dimension = 3", "dimension = 2")
        + "[[wall]]\nname = \"w\"\nmaterial = \"steel\"\nkind = \"cylinder\"\npoint = [0.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 1.0]\nradius = 0.01\n";
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(
        e.to_string().contains("must be along y in a 2D scene"),
        "{e}"
    );
}

/// The shipped bed without its stages (the floor at 400 K from the start),
/// 2000 steps coupled: the units through the C ABI (`--units shared`) move
/// and heat it as the in-process run does, bit for bit, walls included.
#[test]
fn walls_run_the_same_through_the_shared_units() {
    let text = include_str!("../scenarios/bed_settle_heat.toml");
    let text = text[..text.find("[[stage]]").unwrap()]
        .replace("temperature = 293.15 ", "temperature = 400.0 ")
        .replace("[time]\n", "[stop]\nsteps = 2000\n[time]\n");
    let dir = scratch("walls", "shared");
    let path = write_scene(&dir, &text);
    for units in ["inprocess", "shared"] {
        common::run_units_with_summary_and_stderr(
            &path,
            &dir.join(format!("{units}.nc")),
            &dir.join(format!("{units}.json")),
            "1",
            units,
        );
    }
    for name in ["coordinates", "temperature"] {
        assert_eq!(
            values(&dir.join("inprocess.nc"), name),
            values(&dir.join("shared.nc"), name),
            "{name}"
        );
    }
    let t = values(&dir.join("shared.nc"), "temperature");
    assert!(t[t.len() - 400..].iter().any(|&x| x > 293.15));
}

/// A stage's `spin` on a plane of a 2D scene, and a group's turning keys
/// under `[[stage.wall]]`: located refusals.
#[test]
fn bad_stage_spins_are_refused_with_their_place() {
    let base = ball("[0.0, 0.0, 0.0]", FLOOR).replace("[stop]\nsteps = 400\n", "");
    let stage = |keys: &str| {
        format!(
            "{base}[[stage]]\n[stage.stop]\nsteps = 10\n[[stage.wall]]\nname = \"floor\"\nmotion = \"fixed\"\n{keys}"
        )
    };
    for (text, message) in [
        (
            stage("spin = 1.0\n").replace("dimension = 3", "dimension = 2"),
            "a plane of a 2D scene cannot spin",
        ),
        (
            stage("angular_velocity = [0.0, 0.0, 1.0]\n"),
            "a wall turns by its spin: [[stage.wall]] spin",
        ),
    ] {
        let e = grit::scene::parse(&text, "s.toml").unwrap_err().to_string();
        assert!(e.contains(message), "{e}");
        assert!(
            e.contains("s.toml:") && e.contains("[[stage]] #1 wall \"floor\""),
            "{e}"
        );
    }
}
