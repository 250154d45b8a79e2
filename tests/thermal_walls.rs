//! `[[wall]] temperature` (docs/scenes.md): a wall whose surface is held at
//! a temperature conducts to the particles touching it through their own
//! constriction (3D H = 4 k a, a = √(R δ)); its heat is booked as a
//! reservoir's, a stage may change its temperature, a restart and the
//! shared units change no bit; the refusals, located.

mod common;

use common::{values, write_scene};

/// One steel ball (R = 1 mm, k = 50 W/(m·K), c = 450 J/(kg·K)) held fixed
/// on a floor it overlaps by δ = 1 µm, the floor at 400 K, the ball at
/// 300 K; m = 1000: each communication step of 1 ms is 1 s of conduction.
fn ball_on_hot_floor(extra: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-6
[stop]
steps = 3000
[output]
every = 1000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[group]]
name = "ball"
motion = "fixed"
[[particles]]
material = "steel"
group = "ball"
positions = [[0.0, 0.0, 0.000999]]
radius = 0.001
[[wall]]
name = "floor"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
temperature = 400.0
[thermal]
initial_temperature = 300.0
acceleration = 1000.0
[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = 450.0
[coupling]
ratio = 1000
{extra}"#
    )
}

/// T_w − T shrinks by 1/(1 + H h/C) per communication step (backward
/// Euler, h = 1 s of conduction), H = 4 k √(R δ): to 10⁻¹² of the rise; the
/// floor's reservoir gave the ball's C ΔT; the balance closes.
#[test]
fn a_ball_on_a_hot_floor_warms_by_its_constriction_conductance() {
    let (v, out) = common::run_text("thermal_walls", "ball", &ball_on_hot_floor(""));
    let (r, delta, k, c) = (1e-3, 1e-6, 50.0, 450.0);
    let mass = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let capacity = mass * c;
    let h = 4.0 * k * (r * delta).sqrt();
    let t = values(&out, "temperature");
    assert_eq!(t.len(), 4, "one ball, frames at 0, 1000, 2000, 3000 steps");
    let mut d: f64 = 100.0;
    for (frame, &temperature) in t.iter().enumerate() {
        let expected = 400.0 - d;
        println!("frame {frame}: T = {temperature} K, backward Euler {expected} K");
        assert!(
            (temperature - expected).abs() < 1e-9,
            "frame {frame}: {temperature} against {expected}"
        );
        d /= 1.0 + h * 1.0 / capacity;
    }
    // the exact exponential, for the record: backward Euler's error at HΔt/C = 0.43
    let exact = 400.0 - 100.0 * (-3.0 * h / capacity).exp();
    println!("T(3 s) = {} K, exact {exact} K", t[3]);
    assert!((t[3] - exact).abs() < 0.1 * (exact - 300.0));
    // the unit's heat is at its capacities C/m (m = 1000, docs/thermal.md)
    let gave = -v["thermal"]["reservoir_heat"]["wall floor"]
        .as_f64()
        .unwrap();
    let gained = capacity / 1000.0 * (t[3] - 300.0);
    assert!((gave - gained).abs() < 1e-12 * gained, "{gave} vs {gained}");
    // the balance stays at its start, the elastic energy ½ k δ² of the contact
    let balance = values(&out, "coupled_energy_balance");
    let drift = (balance[3] - balance[0]).abs();
    assert!((balance[0] - 0.5 * 1e5 * delta * delta).abs() < 1e-20);
    assert!(drift < 1e-12 * gained, "{drift:e}");
}

/// The same ball on an adiabatic floor, and 2 mm above the hot one: no heat.
#[test]
fn an_adiabatic_or_untouched_floor_gives_no_heat() {
    let adiabatic = ball_on_hot_floor("").replace("temperature = 400.0\n", "");
    let (_, out) = common::run_text("thermal_walls", "adiabatic", &adiabatic);
    assert!(values(&out, "temperature").iter().all(|&t| t == 300.0));
    let apart = ball_on_hot_floor("").replace("0.000999]", "0.003]");
    let (v, out) = common::run_text("thermal_walls", "apart", &apart);
    assert!(values(&out, "temperature").iter().all(|&t| t == 300.0));
    assert_eq!(v["thermal"]["reservoir_heat"]["wall floor"], 0.0);
}

/// A stage changes the floor's temperature: held at the initial 300 K
/// first (no heat), then at 400 K; a restart inside the second stage goes
/// on bit for bit.
#[test]
fn a_stage_heats_the_floor_and_a_restart_changes_no_bit() {
    let text = ball_on_hot_floor(
        r#"[[stage]]
name = "cold"
[stage.stop]
steps = 1000
[[stage.imposed]]
wall = "floor"
temperature = 300.0
[[stage]]
name = "hot"
[stage.stop]
steps = 2000
"#,
    )
    .replace("[stop]\nsteps = 3000\n", "");
    let dir = common::run_and_restart("thermal_walls", "stage", &text, 2000);
    let t = values(&dir.join("a.nc"), "temperature");
    assert_eq!(t[..2], [300.0, 300.0], "{t:?}");
    assert!(t[2] > 300.0 && t[3] > t[2]);
    for name in ["temperature", "coordinates"] {
        assert_eq!(
            values(&dir.join("a.nc"), name),
            values(&dir.join("b.nc"), name)
        );
    }
}

/// Through the C ABI (`--units shared`) the wall's node and pairs cross as
/// in process: the same temperatures, bit for bit.
#[test]
fn a_hot_floor_runs_the_same_through_the_shared_units() {
    let dir = common::scratch("thermal_walls", "shared");
    let path = write_scene(&dir, &ball_on_hot_floor(""));
    for units in ["inprocess", "shared"] {
        common::run_units_with_summary_and_stderr(
            &path,
            &dir.join(format!("{units}.nc")),
            &dir.join(format!("{units}.json")),
            "1",
            units,
        );
    }
    let t = values(&dir.join("shared.nc"), "temperature");
    assert_eq!(values(&dir.join("inprocess.nc"), "temperature"), t);
    assert!(t[3] > 300.0);
}

/// A wall's temperature without [thermal], ≤ 0, and a stage that heats an
/// adiabatic wall or gives a wall a flux: located refusals.
#[test]
fn bad_wall_temperatures_are_refused_with_their_place() {
    let dir = common::scratch("thermal_walls", "refusals");
    let cold = ball_on_hot_floor("");
    let no_thermal = cold[..cold.find("[thermal]").unwrap()].to_string();
    let cases = [
        (
            no_thermal,
            "wall \"floor\" key 'temperature': needs a [thermal] section",
        ),
        (
            cold.replace("temperature = 400.0", "temperature = -4.0"),
            "key 'temperature': must be > 0 K and finite",
        ),
        (
            ball_on_hot_floor(
                "[[stage]]\n[stage.stop]\nsteps = 10\n[[stage.imposed]]\nwall = \"floor\"\ntemperature = 350.0\n",
            )
            .replace("temperature = 400.0\n[thermal]", "[thermal]"),
            "wall \"floor\" is adiabatic: a stage changes the temperature of a wall held at one",
        ),
        (
            ball_on_hot_floor(
                "[[stage]]\n[stage.stop]\nsteps = 10\n[[stage.flux]]\nwall = \"floor\"\npower = 1.0\n",
            ),
            "is a key of [[stage.imposed]]: a wall has a temperature, not a flux",
        ),
        (
            ball_on_hot_floor(
                "[[stage]]\n[stage.stop]\nsteps = 10\n[[stage.imposed]]\nwall = \"flor\"\ntemperature = 350.0\n",
            ),
            "wall \"flor\" is not defined; did you mean \"floor\"?",
        ),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let sub = dir.join(k.to_string());
        std::fs::create_dir_all(&sub).unwrap();
        let path = write_scene(&sub, text);
        let out = common::grit(&["check", path.to_str().unwrap()]);
        let err = common::stderr(&out);
        assert!(!out.status.success(), "case {k} passed");
        assert!(err.contains(expected), "case {k}: {err}");
        assert!(
            err.contains("scene.toml:"),
            "case {k} is not located: {err}"
        );
    }
}

/// The example of docs/scenes.md's "A wall's temperature" is read as
/// written: the floor held at 293.15 K, at 400 K during the stage.
#[test]
fn the_documented_wall_temperature_example_is_read_as_written() {
    let doc = include_str!("../docs/scenes.md");
    let section = &doc[doc.find("### A wall's temperature").unwrap()..];
    let from = section.find("```toml\n").unwrap() + "```toml\n".len();
    let example = &section[from..from + section[from..].find("```").unwrap()];
    let scene = ball_on_hot_floor("");
    let (a, b) = (
        scene.find("[[wall]]").unwrap(),
        scene.find("[thermal]").unwrap(),
    );
    let scene = format!("{}{}{example}", &scene[..a], &scene[b..]);
    let s = grit::scene::parse(&scene, "doc.toml").unwrap();
    assert_eq!(s.setup.walls[0].temperature, Some(293.15));
    assert_eq!(s.stages[0].imposed, [(0, 400.0)]);
}

/// The 2D disc (R = 1 mm, unit thickness) on the hot floor: H is the
/// disc's own constriction, 1/H = (ln(R/a) + 3/2)/(π k), a = √(R δ); the
/// temperatures follow backward Euler with it to 10⁻⁹ K.
#[test]
fn a_disc_on_a_hot_floor_warms_by_its_own_constriction() {
    let text = ball_on_hot_floor("").replace("dimension = 3", "dimension = 2");
    let (_, out) = common::run_text("thermal_walls", "disc", &text);
    let (r, delta, k, c) = (1e-3, 1e-6, 50.0, 450.0);
    // per unit thickness, at the unit's capacities C/m
    let capacity = 7800.0 * std::f64::consts::PI * r * r * c / 1000.0;
    let a: f64 = (r * delta).sqrt();
    let h = std::f64::consts::PI * k / ((r / a).ln() + 1.5);
    let mut d: f64 = 100.0;
    for (frame, &t) in values(&out, "temperature").iter().enumerate() {
        assert!(
            (t - (400.0 - d)).abs() < 1e-9,
            "frame {frame}: {t} against {}",
            400.0 - d
        );
        d /= 1.0 + h * 1e-3 / capacity;
    }
    assert!(d < 99.0);
}

/// A floor driven up at 1 m/s toward a fixed ball 2 mm above it (beyond the
/// Verlet skin at the start, and no neighbour rebuild ever: nothing else
/// moves): the ball is listed when it touches and takes heat from the floor
/// (its temperature alone would not tell: the contact damping warms it too).
#[test]
fn a_moving_hot_wall_finds_the_particles_it_reaches() {
    let text = ball_on_hot_floor("")
        .replace("0.000999]", "0.003]")
        .replace("steps = 3000", "steps = 2100")
        .replace("ratio = 1000", "ratio = 10")
        .replace(
            "temperature = 400.0\n",
            "temperature = 400.0\nmotion = \"velocity\"\nvelocity = [0.0, 0.0, 1.0]\n",
        );
    let (v, out) = common::run_text("thermal_walls", "moving", &text);
    let t = values(&out, "temperature");
    assert_eq!(t[..3], [300.0, 300.0, 300.0], "{t:?}");
    assert!(t[t.len() - 1] > 300.0, "{t:?}");
    assert!(
        v["thermal"]["reservoir_heat"]["wall floor"]
            .as_f64()
            .unwrap()
            < 0.0
    );
}

/// `grit check` says which walls are held at a temperature, and a stage's
/// change of one by the wall's name.
#[test]
fn grit_check_names_the_held_wall_and_its_stage() {
    let text = ball_on_hot_floor(
        "[[stage]]\nname = \"hot\"\n[stage.stop]\nsteps = 10\n[[stage.imposed]]\nwall = \"floor\"\ntemperature = 350.0\n",
    );
    let dir = common::scratch("thermal_walls", "check");
    let path = write_scene(&dir, &text);
    let out = common::grit(&["check", path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", common::stderr(&out));
    assert!(
        text.contains("its surface held at 400 K (its contacts conduct)"),
        "{text}"
    );
    assert!(text.contains("'floor' held at 350 K"), "{text}");
}

/// A thermal continuation with the hot floor as its only reservoir: the
/// steady state of the ball with no heat source is the floor's 400 K.
#[test]
fn a_hot_floor_is_the_reservoir_of_a_steady_solve() {
    let text = ball_on_hot_floor("").replace(
        "acceleration = 1000.0\n",
        "acceleration = 1000.0\ncontinuation_window = 1.0e-3\ncontinuation_tolerance = 0.1\n",
    );
    let (v, out) = common::run_text("thermal_walls", "steady", &text);
    let t = values(&out, "temperature");
    assert!((t[t.len() - 1] - 400.0).abs() < 1e-9, "{t:?}");
    assert_eq!(v["thermal"]["continuation"]["steady"], true);
    assert_eq!(
        v["thermal"]["continuation"]["solution"]["floating_particles"],
        0
    );
}
