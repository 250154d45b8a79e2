//! `motion = "servo"` (docs/scenes.md, `[[group]]`): a wall that presses
//! with a target force. Against a linear contact of stiffness K it is a
//! first-order loop, δ(t) = δ∞ (1 − e^{−t/τ}) with τ = (1 + g c)/(g K), c
//! the contact's damping constant; beyond contact it moves at `max_speed`.

mod common;

use common::{grit, scratch, stderr, write_scene};

const K: f64 = 1.0e5;
const GAIN: f64 = 1.0e-3;

/// A sphere (R = 1 mm) of group `wall` above a fixed one, `gap` between
/// their surfaces; the wall presses down with 1 N.
fn walled(gap: f64, end_time: f64, extra: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-6
[stop]
end_time = {end_time:e}
[output]
every = 100000
[[material]]
name = "steel"
density = 7800.0
stiffness = {K:e}
damping = 0.1
[[group]]
name = "wall"
motion = "servo"
axis = "z"
force = -1.0
servo_gain = {GAIN:e}
max_speed = 0.01
{extra}
[[group]]
name = "base"
motion = "fixed"
[[particles]]
material = "steel"
group = "base"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
group = "wall"
positions = [[0.0, 0.0, {:e}]]
radius = 0.001
"#,
        0.002 + gap
    )
}

fn wall(v: &serde_json::Value) -> &serde_json::Value {
    v["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == "wall")
        .unwrap()
}

#[test]
fn a_servo_wall_reaches_its_force_as_a_first_order_loop() {
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    // a wall against a fixed sphere: the pair's mass is the wall's
    let c = 2.0 * 0.1 * (K * m).sqrt();
    let tau = (1.0 + GAIN * c) / (GAIN * K);
    for (periods, fraction) in [
        (1.0_f64, 1.0 - (-1.0_f64).exp()),
        (5.0, 1.0 - (-5.0_f64).exp()),
    ] {
        let (v, _) = common::run_text(
            "servo",
            &format!("t{periods}"),
            &walled(0.0, periods * tau, ""),
        );
        let f = wall(&v)["force"][2].as_f64().unwrap();
        assert!(
            (f - fraction).abs() < 0.01,
            "after {periods} τ: {f} N against {fraction} N"
        );
    }
    // the ramp of the target: after 5 τ of a 1 τ ramp, the force is there
    let (v, _) = common::run_text(
        "servo",
        "ramped",
        &walled(0.0, 8.0 * tau, &format!("ramp_time = {tau:e}")),
    );
    let f = wall(&v)["force"][2].as_f64().unwrap();
    assert!((f - 1.0).abs() < 0.01, "{f}");
}

/// Away from contact the servo asks for g F = 1 mm/s: at a `max_speed` of
/// 0.5 mm/s the wall moves at that.
#[test]
fn a_servo_wall_away_from_contact_moves_at_its_largest_speed() {
    let text = walled(1.0e-4, 5.0e-3, "").replace("max_speed = 0.01", "max_speed = 5.0e-4");
    let (v, _) = common::run_text("servo", "gap", &text);
    let z = wall(&v)["displacement"][2].as_f64().unwrap();
    assert!((z + 5.0e-4 * 5.0e-3).abs() < 1e-15, "{z}");
    let (v, _) = common::run_text("servo", "gap-free", &walled(1.0e-4, 5.0e-3, ""));
    let z = wall(&v)["displacement"][2].as_f64().unwrap();
    assert!((z + GAIN * 1.0 * 5.0e-3).abs() < 1e-15, "{z}");
}

#[test]
fn a_servo_without_its_gain_is_refused() {
    let dir = scratch("servo", "refused");
    let text = walled(0.0, 1e-3, "").replace("servo_gain = 1e-3\n", "");
    let scene = write_scene(&dir, &text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("servo_gain") && e.contains("missing"),
        "{e}"
    );
    let text = walled(0.0, 1e-3, "").replace("motion = \"servo\"", "motion = \"force\"");
    let scene = write_scene(&dir, &text);
    let o = grit(&["check", scene.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("only used with motion = \"servo\""),
        "{e}"
    );
}
