//! Ramped drivers (docs/scenes.md, `[[group]]` `ramp_time`, `ramp_times`,
//! `ramp_factors`): a rigid group alone under a ramped force or velocity,
//! against its analytic motion and work; the refusals.

mod common;

use common::{grit, scratch, stderr, write_scene};

/// One sphere (R = 1 mm, ρ = 7800) in group `body`, moved by `motion`.
fn alone(motion: &str, end_time: f64) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-5
[stop]
end_time = {end_time:e}
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[group]]
name = "body"
{motion}
[[particles]]
material = "steel"
group = "body"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
"#
    )
}

/// `grit run`: the summary of the group `body`.
fn body(name: &str, text: &str) -> serde_json::Value {
    let v = common::run_text("ramps", name, text).0;
    let g = v["groups"].as_array().unwrap();
    g.iter().find(|g| g["name"] == "body").unwrap().clone()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// F(t) = F t/T up to T, F after: v(2T) = 3FT/(2M), z(2T) = 7FT²/(6M), and
/// the driver's work is the kinetic energy ½ M v².
#[test]
fn a_force_ramp_gives_the_analytic_motion_and_work() {
    let (force, t) = (2.0e-3, 0.01);
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let g = body(
        "force",
        &alone(
            &format!("motion = \"force\"\naxis = \"z\"\nforce = {force:e}\nramp_time = {t:e}"),
            2.0 * t,
        ),
    );
    let v = g["velocity"][2].as_f64().unwrap();
    let z = g["displacement"][2].as_f64().unwrap();
    assert!(rel(v, 1.5 * force * t / m) < 1e-9, "v {v:e}");
    // velocity Verlet under a linear force: second order, (Δt/T)² = 1e-6
    assert!(rel(z, 7.0 / 6.0 * force * t * t / m) < 1e-5, "z {z:e}");
    let work = g["driver_work"].as_f64().unwrap();
    assert!(rel(work, 0.5 * m * v * v) < 1e-9, "work {work:e}");
}

/// f = 0, 1, 1, 0 at 0, T, 2T, 3T: the group travels v T/2 + v T + v T/2
/// and stops.
#[test]
fn a_velocity_table_travels_the_area_under_its_ramp() {
    let (speed, t) = (0.1, 0.01);
    let g = body(
        "velocity",
        &alone(
            &format!(
                "motion = \"velocity\"\nvelocity = [{speed:e}, 0.0, 0.0]\n\
                 ramp_times = [0.0, {t:e}, {:e}, {:e}]\nramp_factors = [0.0, 1.0, 1.0, 0.0]",
                2.0 * t,
                3.0 * t
            ),
            3.0 * t,
        ),
    );
    let x = g["displacement"][0].as_f64().unwrap();
    assert!(rel(x, 2.0 * speed * t) < 1e-9, "x {x:e}");
    assert!(g["velocity"][0].as_f64().unwrap().abs() < 1e-9 * speed);
}

#[test]
fn bad_ramps_are_refused_at_their_key() {
    let dir = scratch("ramps", "refusals");
    let check = |motion: &str| {
        let scene = write_scene(&dir, &alone(motion, 0.01));
        let o = grit(&["check", scene.to_str().unwrap()]);
        assert!(!o.status.success());
        stderr(&o)
    };
    let e = check(
        "motion = \"velocity\"\nvelocity = [0.1, 0.0, 0.0]\nramp_times = [0.0, 0.02, 0.01]\nramp_factors = [0.0, 1.0, 0.5]",
    );
    assert!(
        e.contains(":16:")
            && e.contains("ramp_times[2]")
            && e.contains("the times must increase: 0.01 after 0.02"),
        "{e}"
    );
    let e = check("motion = \"fixed\"\nramp_time = 0.01");
    assert!(
        e.contains("ramp_time") && e.contains("only with motion = \"velocity\" or \"force\""),
        "{e}"
    );
    let e = check(
        "motion = \"velocity\"\nvelocity = [0.1, 0.0, 0.0]\nramp_time = 0.01\nramp_times = [0.0, 1.0]\nramp_factors = [0.0, 1.0]",
    );
    assert!(e.contains("both given"), "{e}");
    let e = check(
        "motion = \"velocity\"\nvelocity = [0.1, 0.0, 0.0]\nramp_times = [0.0, 1.0]\nramp_factors = [0.0]",
    );
    assert!(e.contains("needs as many factors as ramp_times"), "{e}");
    let e = check("motion = \"velocity\"\nvelocity = [0.1, 0.0, 0.0]\nramp_time = -1.0");
    assert!(e.contains("must be > 0"), "{e}");
}
