//! `[[stage]]` (docs/scenes.md): stages run one after another in one run,
//! each from the state the one before left; what a stage changes (a rigid
//! group's motion and ramp, loads, damping, imposed temperatures and fluxes)
//! against the analytic motion; a restart in any stage bit for bit; the
//! refusals, located.

mod common;

use common::{scratch, stderr, values, write_scene};

/// A fixed sphere "plate" and a free sphere "ball" (R = 1 mm, ρ = 7800) far
/// apart in empty space, Δt = 10 µs; `stages` appended.
fn two_spheres(stages: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-5
[output]
every = 1000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[group]]
name = "plate"
motion = "fixed"
[[group]]
name = "ball"
motion = "free"
[[particles]]
material = "steel"
group = "plate"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
group = "ball"
positions = [[0.01, 0.0, 0.0]]
radius = 0.001
{stages}"#
    )
}

const MASS: f64 = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;

fn run(name: &str, text: &str) -> serde_json::Value {
    common::run_text("stages", name, text).0
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn group<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    v["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == name)
        .unwrap()
}

const WAIT_THEN_MOVE: &str = r#"
[[stage]]
name = "wait"
[stage.stop]
steps = 100

[[stage]]
name = "move"
[stage.stop]
duration = 3.0e-3
[[stage.group]]
name = "plate"
motion = "velocity"
velocity = [0.0, 0.0, 0.2]
ramp_time = 1.0e-3
[[stage.load]]
group = "ball"
force = [1.0e-3, 0.0, 0.0]
"#;

/// Stage 1 holds the plate for 100 steps; stage 2 moves it at 0.2 m/s ramped
/// over 1 ms from the stage's start (z = v (t₂ − T/2), exact for a linear
/// ramp) and pushes the ball with 1 mN (v = F t₂ / m), each counted from the
/// stage's start.
#[test]
fn a_stage_moves_a_held_plate_and_loads_a_ball_from_its_own_start() {
    let v = run("move", &two_spheres(WAIT_THEN_MOVE));
    let stages = v["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2);
    let (wait, moving) = (&stages[0], &stages[1]);
    assert_eq!(wait["name"], "wait");
    assert_eq!(wait["steps"], 100);
    assert_eq!(wait["stop_reason"], "100 steps done");
    assert_eq!(wait["driver_work"], 0.0);
    assert_eq!(moving["start_step"], 100);
    assert_eq!(moving["steps"], 300);
    assert_eq!(moving["stop_reason"], "duration 0.003 reached");
    assert_eq!(
        v["stop_reason"],
        "stage 'move' (the last): duration 0.003 reached"
    );
    let t2 = 300.0 * 1.0e-5;
    let plate = group(&v, "plate");
    let z = plate["displacement"][2].as_f64().unwrap();
    assert!(rel(z, 0.2 * (t2 - 0.5e-3)) < 1e-12, "plate z = {z:e}");
    // the ball: v = F t₂ / m, its kinetic energy the load's work
    let kinetic = moving["kinetic_energy"].as_f64().unwrap();
    let ball = 0.5 * MASS * (1.0e-3 * t2 / MASS).powi(2);
    let plate_kinetic = 0.5 * MASS * 0.2f64.powi(2);
    assert!(
        rel(kinetic, ball + plate_kinetic) < 1e-12,
        "{kinetic:e} against {:e}",
        ball + plate_kinetic
    );
    let work = moving["driver_work"].as_f64().unwrap();
    assert!(rel(work, kinetic) < 1e-12, "{work:e}");
    // stage 1 ended with a frame of its own: 0, 100 (the stage's end), 400
    assert_eq!(v["frames"], 3);
}

/// A checkpoint inside the second stage (step 250): the restarted run ends
/// as the uninterrupted one, bit for bit, its stages' reports included.
#[test]
fn a_restart_in_a_stage_goes_on_bit_for_bit() {
    let dir = common::run_and_restart("stages", "restart", &two_spheres(WAIT_THEN_MOVE), 250);
    let (a, b) = (
        common::read_summary(&dir.join("a.json")),
        common::read_summary(&dir.join("b.json")),
    );
    assert_eq!(a["energies"], b["energies"]);
    assert_eq!(a["groups"], b["groups"]);
    assert_eq!(a["stages"], b["stages"]);
    assert_eq!(a["stop_reason"], b["stop_reason"]);
    let positions = |f: &str| values(&dir.join(f), "coordinates");
    assert_eq!(positions("a.nc"), positions("b.nc"));
}

/// A ball dropped onto a held floor under background damping settles in the
/// first stage (its kinetic energy below the threshold for a window); the
/// second, undamped, starts at that step with the floor raised at 1 mm/s.
#[test]
fn a_settling_stage_ends_when_the_kinetic_energy_has_fallen() {
    let text = r#"[domain]
dimension = 3
gravity = [0.0, 0.0, -9.81]
[time]
step_fraction = 0.05
[output]
every = 100000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e4
damping = 0.3
[[group]]
name = "floor"
motion = "fixed"
[[particles]]
material = "steel"
group = "floor"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0021]]
radius = 0.001

[[stage]]
name = "settle"
background_damping = 100.0
[stage.stop]
duration = 1.0
[[stage.stop.when]]
kind = "kinetic_energy"
below = 1.0e-15
window = 1.0e-3

[[stage]]
name = "raise"
[stage.stop]
duration = 1.0e-2
[[stage.group]]
name = "floor"
motion = "velocity"
velocity = [0.0, 0.0, 1.0e-3]
"#;
    let v = run("settle", text);
    let stages = v["stages"].as_array().unwrap();
    let (settle, raise) = (&stages[0], &stages[1]);
    let reason = settle["stop_reason"].as_str().unwrap();
    assert!(reason.contains("kinetic energy"), "{reason}");
    let t1 = settle["end_time"].as_f64().unwrap();
    assert!(t1 > 1.0e-3 && t1 < 1.0, "settled at {t1}");
    // per particle below 1e-15 J: both particles, the held floor at rest
    assert!(settle["kinetic_energy"].as_f64().unwrap() < 2.0e-15);
    assert_eq!(raise["start_step"], settle["end_step"]);
    // the damping was the first stage's only
    let lost = v["energies"]["dissipated"]["background_damping"]
        .as_f64()
        .unwrap();
    assert!(lost > 0.0);
    let floor = group(&v, "floor");
    let z = floor["displacement"][2].as_f64().unwrap();
    let t2 = raise["end_time"].as_f64().unwrap() - t1;
    assert!(rel(z, 1.0e-3 * t2) < 1e-9, "floor z = {z:e}");
}

/// The example of docs/scenes.md's `[[stage]]` section parses in a scene
/// with a tool, a floor and a bed.
#[test]
fn the_documented_stage_example_is_read_as_written() {
    let doc = include_str!("../docs/scenes.md");
    let section = &doc[doc.find("## `[[stage]]`").unwrap()..];
    let from = section.find("```toml\n").unwrap() + "```toml\n".len();
    let example = &section[from..from + section[from..].find("```").unwrap()];
    let scene = format!(
        r#"[domain]
dimension = 3
[time]
step_fraction = 0.1
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
[[group]]
name = "tool"
motion = "fixed"
[[group]]
name = "floor"
motion = "fixed"
[[particles]]
material = "steel"
group = "tool"
positions = [[0.0, 0.0, 0.01]]
radius = 0.001
[[particles]]
material = "steel"
group = "floor"
positions = [[0.0, 0.0, -0.01]]
radius = 0.001
[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
[thermal]
[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = 450.0
[[thermal.imposed]]
group = "floor"
temperature = 293.15
{example}"#
    );
    let s = grit::scene::parse(&scene, "doc.toml").unwrap();
    assert_eq!(s.stages.len(), 2);
    assert_eq!(s.stages[0].stop.when.len(), 1);
    assert_eq!(s.stages[1].imposed, vec![(0, 350.0)]);
    assert_eq!(s.setup.stages[0].background_damping, Some(200.0));
    assert_eq!(s.setup.stages[1].drivers.len(), 1);
    assert_eq!(s.setup.stages[1].drivers[0].ramp.points.len(), 2);
}

/// What a stage cannot be, each refusal at its line and key.
#[test]
fn bad_stages_are_refused_with_their_place() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.group]]\nname = \"plat\"\nmotion = \"fixed\"\n",
            "group \"plat\" is not defined; did you mean \"plate\"",
            "name = \"plat\"",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.group]]\nname = \"ball\"\nmotion = \"fixed\"\n",
            "is free for the whole run",
            "name = \"ball\"",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.group]]\nname = \"plate\"\nmotion = \"free\"\n",
            "is rigid for the whole run",
            "motion = \"free\"",
        ),
        (
            "[[stage]]\nname = \"a\"\n[[stage]]\nname = \"b\"\n[stage.stop]\nsteps = 10\n",
            "a stage needs [stage.stop]",
            "[[stage]]\nname = \"a\"",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n",
            "stage \"a\" is already defined",
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage]]\nname = \"a\"",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.group]]\nname = \"plate\"\nmotion = \"velocity\"\nvelocity = [0.0, 0.0, 1.0]\nramp_times = [0.0, 2.0, 1.0]\nramp_factors = [0.0, 1.0, 0.5]\n",
            "the times must increase: 1 after 2",
            "ramp_times",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.imposed]]\ngroup = \"plate\"\ntemperature = 400.0\n",
            "needs a [thermal] section",
            "[[stage.imposed]]",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\n[[stage.stop.when]]\nkind = \"kinetic_energy\"\nbelow = 1.0\n",
            "needs duration, end_time or steps beside it",
            "[stage.stop]",
        ),
        (
            "[[stage]]\nname = \"a\"\nbackground_damping = -1.0\n[stage.stop]\nsteps = 10\n",
            "must be ≥ 0 and finite, got -1",
            "background_damping",
        ),
        (
            "[stop]\nduration = 1.0\n",
            "counts from the start of a stage",
            "duration",
        ),
    ];
    for (stages, message, at) in cases {
        let text = two_spheres(stages);
        let e = grit::scene::parse(&text, "s.toml").unwrap_err();
        let from = text.len() - stages.len();
        let line = text[..from + text[from..].find(at).unwrap()]
            .matches('\n')
            .count()
            + 1;
        let last_line = line + at.matches('\n').count();
        assert!(e.to_string().contains(message), "{stages}: {e}");
        assert!(
            (line..=last_line).contains(&e.line),
            "{stages}: at line {} (want {line}): {e}",
            e.line
        );
    }
}

/// A thermal stage on a group with no `[[thermal.imposed]]` entry, and the
/// thermal continuation, are refused; `--units shared` refuses stages.
#[test]
fn stages_refuse_what_they_cannot_change() {
    let bar = common::hot_bar("backward_euler");
    let text = bar.clone()
        + "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.flux]]\ngroup = \"hot\"\npower = 1.0\n";
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("group \"hot\" has no [[thermal.flux]] entry"),
        "{e}"
    );
    let text = bar.clone()
        + "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.imposed]]\ngroup = \"hot\"\npower = 1.0\n";
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(e.to_string().contains("is a key of [[stage.flux]]"), "{e}");
    let text = bar.replace("[thermal]\n", "[thermal]\ncontinuation_window = 1.0e-3\n")
        + "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n";
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(e.to_string().contains("no thermal continuation"), "{e}");
    let dir = scratch("stages", "shared");
    let path = write_scene(&dir, &two_spheres(WAIT_THEN_MOVE));
    let o = common::grit_run(
        &path,
        &dir.join("o.nc"),
        &dir.join("s.json"),
        &["--units", "shared"],
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--units shared runs one stage"),
        "{}",
        stderr(&o)
    );
}

/// A wall held in the first stage and lowered at 0.1 m/s in the second:
/// it moves by v × the second stage's duration, and not before.
#[test]
fn a_stage_moves_a_wall() {
    let walls = r#"
[[wall]]
name = "lid"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.05]
normal = [0.0, 0.0, -1.0]
[[stage]]
name = "hold"
[stage.stop]
steps = 100
[[stage]]
name = "lower"
[stage.stop]
steps = 200
[[stage.wall]]
name = "lid"
motion = "velocity"
velocity = [0.0, 0.0, -0.1]
"#;
    let v = run("wall", &two_spheres(walls));
    let lid = &v["walls"][0];
    let dz = lid["displacement"][2].as_f64().unwrap();
    assert!(rel(dz, -0.1 * 200.0 * 1.0e-5) < 1e-12, "{dz:e}");
    let stages = v["stages"].as_array().unwrap();
    assert_eq!(stages[1]["steps"], 200);
    // a force on a wall without mass is refused, located
    let bad = walls.replace(
        "motion = \"velocity\"\nvelocity = [0.0, 0.0, -0.1]",
        "motion = \"force\"\naxis = \"z\"\nforce = -1.0",
    );
    let text = two_spheres(&bad);
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(e.to_string().contains("has no mass"), "{e}");
    assert!(
        e.to_string().contains("stage \"lower\" wall \"lid\""),
        "{e}"
    );
}

/// The hot bar's flux stage with its own communication step (500 mechanical
/// steps against the scene's 1000): 1 + 4 communication steps, the flux heat
/// still P × the stage's duration, and a restart inside it bit for bit.
#[test]
fn a_stage_changes_the_communication_step() {
    let text = common::flux_bar("[stage.coupling]\nratio = 500\n");
    let dir = common::run_and_restart("stages", "ratio", &text, 2000);
    let (a, b) = (
        common::read_summary(&dir.join("a.json")),
        common::read_summary(&dir.join("b.json")),
    );
    assert_eq!(a["thermal"]["communication_steps"], 5);
    assert_eq!(a["steps"], 3000);
    let s = &a["stages"][1];
    let t2 = s["end_time"].as_f64().unwrap() - s["start_time"].as_f64().unwrap();
    let heat = a["thermal"]["flux_heat"].as_f64().unwrap();
    assert!(
        rel(heat, 2.0 * t2) < 1e-12,
        "{heat:e} against {:e}",
        2.0 * t2
    );
    assert_eq!(a["thermal"], b["thermal"]);
    assert_eq!(a["stages"], b["stages"]);
    assert_eq!(
        values(&dir.join("a.nc"), "temperature"),
        values(&dir.join("b.nc"), "temperature")
    );
    // refused: a ratio that does not divide output.every, and without [thermal]
    let bad = text.replace("ratio = 500", "ratio = 300");
    let e = grit::scene::parse(&bad, "s.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("output.every = 1000 is not a multiple of it"),
        "{e}"
    );
    let e = grit::scene::parse(
        &two_spheres(
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[stage.coupling]\nratio = 10\n",
        ),
        "s.toml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs a [thermal] section"), "{e}");
}
/// The 2D rules of `check::dimension` (y = 0, axes x or z, rotation about
/// y) reach the tables this issue added: walls, loads, turning groups and
/// the motions of stages, each refused at its line.
#[test]
fn the_2d_rules_reach_walls_loads_turning_groups_and_stages() {
    let base = two_spheres("")
        .replace("dimension = 3", "dimension = 2")
        .replace("[0.01, 0.0, 0.0]", "[0.01, 0.0, 0.003]")
        .replace("[output]", "[stop]\nsteps = 10\n[output]");
    let cases = [
        (
            "[[wall]]\nname = \"w\"\nkind = \"plane\"\nmaterial = \"steel\"\npoint = [0.0, 1.0, -0.01]\nnormal = [0.0, 0.0, 1.0]\n",
            "point = [0.0, 1.0, -0.01]",
        ),
        (
            "[[load]]\ngroup = \"ball\"\nforce = [0.0, 1.0, 0.0]\n",
            "force = [0.0, 1.0, 0.0]",
        ),
        (
            "[[stage]]\nname = \"a\"\n[stage.stop]\nsteps = 10\n[[stage.group]]\nname = \"plate\"\nmotion = \"velocity\"\nvelocity = [0.0, 1.0, 0.0]\n",
            "velocity = [0.0, 1.0, 0.0]",
        ),
    ];
    for (extra, at) in cases {
        let text = format!("{base}{extra}");
        let e = grit::scene::parse(&text, "s.toml").unwrap_err();
        let line = text.lines().position(|l| l == at).unwrap() + 1;
        assert!(e.to_string().contains("y must be 0, got 1"), "{extra}: {e}");
        assert_eq!(e.line, line, "{extra}: {e}");
    }
    let text = base.replace(
        "name = \"plate\"\nmotion = \"fixed\"\n",
        "name = \"plate\"\nmotion = \"fixed\"\nangular_velocity = [1.0, 0.0, 0.0]\n",
    );
    let e = grit::scene::parse(&text, "s.toml").unwrap_err();
    assert!(e.to_string().contains("rotate about y only"), "{e}");
}
