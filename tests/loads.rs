//! `[[load]]` (docs/scenes.md): an external force on a group of free
//! particles, shared by its members; its work booked with the drivers', so
//! the energy balance closes; the refusals.

mod common;

use common::{grit, scratch, stderr, write_scene};

/// Spheres (R = 1 mm, ρ = 7800) at `positions`, in group `tip` (free), under `load`.
fn scene(positions: &str, load: &str, extra: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
{extra}
[time]
step = 1.0e-5
[stop]
steps = 1000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[group]]
name = "tip"
motion = "free"
[[particles]]
material = "steel"
group = "tip"
positions = {positions}
radius = 0.001
[[load]]
group = "tip"
{load}
"#
    )
}

fn run(name: &str, text: &str) -> serde_json::Value {
    common::run_text("loads", name, text).0
}

fn mass() -> f64 {
    7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A constant force F on one sphere: x = F t²/(2m) (velocity Verlet is
/// exact under a constant force), the work F x is the kinetic energy.
#[test]
fn a_point_force_accelerates_its_particle_and_its_work_is_booked() {
    let f = 1.0e-3;
    let v = run(
        "point",
        &scene(
            "[[0.0, 0.0, 0.0]]",
            &format!("force = [{f:e}, 0.0, 0.0]"),
            "",
        ),
    );
    let t: f64 = 1000.0 * 1.0e-5;
    let e = &v["energies"];
    let kinetic = e["kinetic"].as_f64().unwrap();
    let speed = f * t / mass();
    assert!(rel(kinetic, 0.5 * mass() * speed * speed) < 1e-12, "{e}");
    let work = e["driver_work"].as_f64().unwrap();
    assert!(rel(work, f * f * t * t / (2.0 * mass())) < 1e-12, "{e}");
    assert!(e["balance"].as_f64().unwrap().abs() < 1e-12 * work, "{e}");
}

/// Two spheres share the load: each feels F/2. Under gravity and a ramped
/// load, the balance (with gravity's energy and the load's work) closes.
#[test]
fn a_load_is_shared_and_a_ramped_load_under_gravity_balances() {
    let f = 1.0e-3;
    let v = run(
        "shared",
        &scene(
            "[[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]",
            &format!("force = [{f:e}, 0.0, 0.0]"),
            "",
        ),
    );
    let t: f64 = 1000.0 * 1.0e-5;
    let each = 0.5 * f * t / mass();
    let kinetic = v["energies"]["kinetic"].as_f64().unwrap();
    assert!(
        rel(kinetic, 2.0 * 0.5 * mass() * each * each) < 1e-12,
        "{v}"
    );
    let v = run(
        "ramped",
        &scene(
            "[[0.0, 0.0, 0.0]]",
            &format!("force = [0.0, 0.0, {f:e}]\nramp_time = 5.0e-3"),
            "gravity = [0.0, 0.0, -9.81]",
        ),
    );
    let e = &v["energies"];
    let work = e["driver_work"].as_f64().unwrap();
    // the ramp: v_z = F/m (t − T/2) − g t at t = 2T
    let vz = f / mass() * (t - 2.5e-3) - 9.81 * t;
    assert!(
        rel(e["kinetic"].as_f64().unwrap(), 0.5 * mass() * vz * vz) < 1e-9,
        "{e}"
    );
    // gravity's energy is exact, its kicks see the changing acceleration:
    // the scheme's error, of order (Δt/T)² = 4e-6 of the work
    assert!(
        e["balance"].as_f64().unwrap().abs() < 1e-5 * work.abs(),
        "{e}"
    );
}

#[test]
fn a_load_on_a_rigid_or_unknown_group_is_refused() {
    let dir = scratch("loads", "refused");
    let check = |text: &str| {
        let path = write_scene(&dir, text);
        let o = grit(&["check", path.to_str().unwrap()]);
        assert!(!o.status.success());
        stderr(&o)
    };
    let rigid = scene("[[0.0, 0.0, 0.0]]", "force = [1.0, 0.0, 0.0]", "")
        .replace("motion = \"free\"", "motion = \"fixed\"");
    let e = check(&rigid);
    assert!(e.contains("key 'group'") && e.contains("is rigid"), "{e}");
    let unknown = scene("[[0.0, 0.0, 0.0]]", "force = [1.0, 0.0, 0.0]", "")
        .replace("[[load]]\ngroup = \"tip\"", "[[load]]\ngroup = \"tp\"");
    let e = check(&unknown);
    assert!(e.contains("did you mean \"tip\""), "{e}");
    // grit check says the load
    let path = write_scene(
        &dir,
        &scene(
            "[[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]",
            "force = [1.0, 0.0, 0.0]\nramp_time = 0.001",
            "",
        ),
    );
    let o = grit(&["check", path.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success()
            && out.contains("load         [1e0, 0e0, 0e0] N on group 'tip' (2 particles), ramped"),
        "{out}"
    );
    let missing = scene("[[0.0, 0.0, 0.0]]", "", "");
    let e = check(&missing);
    assert!(e.contains("key 'force'") && e.contains("missing"), "{e}");
}

/// The `[[load]]` example of docs/scenes.md on a free disc in 2D: it parses,
/// and the disc's kinetic energy after the ramp is the load's work.
#[test]
fn the_example_of_the_docs_loads_its_tip() {
    let doc = std::fs::read_to_string("docs/scenes.md").unwrap();
    let body = &doc[doc.find("## `[[load]]`").unwrap()..];
    let from = body.find("```toml\n").unwrap() + "```toml\n".len();
    let to = from + body[from..].find("```").unwrap();
    let text = format!(
        "[domain]\ndimension = 2\n[time]\nstep = 1.0e-5\n[stop]\nsteps = 400\n\
         [[material]]\nname = \"steel\"\ndensity = 7800.0\nstiffness = 1.0e5\ndamping = 0.1\n{}\
         [[particles]]\nmaterial = \"steel\"\ngroup = \"tip\"\npositions = [[0.0, 0.0, 0.0]]\nradius = 0.001\n",
        &body[from..to]
    );
    let v = run("docs", &text);
    let e = &v["energies"];
    let work = e["driver_work"].as_f64().unwrap();
    assert!(
        work > 0.0 && rel(e["kinetic"].as_f64().unwrap(), work) < 1e-9,
        "{e}"
    );
}

/// A checkpoint in the middle of a ramped load: the restart ends with the
/// same energies, the load's work included, bit for bit.
#[test]
fn a_restart_keeps_the_work_of_the_loads() {
    let text = scene(
        "[[0.0, 0.0, 0.0]]",
        "force = [1.0e-3, 0.0, 0.0]\nramp_time = 5.0e-3",
        "gravity = [0.0, 0.0, -9.81]",
    );
    let dir = scratch("loads", "restart");
    let path = write_scene(&dir, &text);
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let (whole, restarted) = (dir.join("whole.json"), dir.join("restarted.json"));
    let o = grit(&[
        "run",
        &s(&path),
        "--out",
        &s(&dir.join("a.nc")),
        "--summary",
        &s(&whole),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = grit(&[
        "run",
        &s(&path),
        "--out",
        &s(&dir.join("b.nc")),
        "--checkpoint-every",
        "300",
        "--checkpoint",
        &s(&dir.join("ck-{step}")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = grit(&[
        "run",
        "--restart",
        &s(&dir.join("ck-300")),
        "--summary",
        &s(&restarted),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, b) = (read(&whole), read(&restarted));
    assert_eq!(a["energies"], b["energies"]);
    assert!(a["energies"]["driver_work"].as_f64().unwrap() > 0.0);
}
