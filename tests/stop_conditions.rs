//! `[[stop.when]]` (docs/scenes.md, "Stop conditions"): each condition fires
//! at the step its definition gives, computed here from the mechanics
//! alone; "any" and "all"; the state across a checkpoint.

mod common;

use common::{grit, scratch, stderr, write_scene};
use grit_mechanical::MechanicalSolver;

/// A 2D chain of four bonded discs (R = 1 mm) along x: the first held
/// (`anchor`), the last pulled along +x at 0.1 mm/s (`puller`). A joint
/// breaks at F_y = 1 N, an elongation of 1 µm: after about 10 ms.
fn chain(stop: &str) -> String {
    format!(
        r#"[domain]
dimension = 2
[time]
step_fraction = 0.5
[stop]
{stop}
[output]
every = 100000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e6
damping = 0.1
[[group]]
name = "anchor"
motion = "fixed"
[[group]]
name = "puller"
motion = "velocity"
velocity = [1.0e-4, 0.0, 0.0]
[[solid]]
name = "bar"
stiffness = 1.0e6
tangential_stiffness = 5.0e5
damping = 0.1
yield_force = 1.0
[[particles]]
material = "steel"
solid = "bar"
group = "anchor"
positions = [[0.0, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
solid = "bar"
positions = [[0.002, 0.0, 0.0], [0.004, 0.0, 0.0]]
radius = 0.001
[[particles]]
material = "steel"
solid = "bar"
group = "puller"
positions = [[0.006, 0.0, 0.0]]
radius = 0.001
"#
    )
}

/// `grit run` of `text`: the summary's steps and stop reason.
fn run(name: &str, text: &str) -> (u64, String) {
    let v = summary(name, text);
    (
        v["steps"].as_u64().unwrap(),
        v["stop_reason"].as_str().unwrap().to_string(),
    )
}

/// `grit run` of `text`: its summary.
fn summary(name: &str, text: &str) -> serde_json::Value {
    common::run_text("stop_conditions", name, text).0
}

#[test]
fn a_force_drop_and_a_split_fire_at_the_step_the_first_joint_breaks() {
    let first = summary("broken", &chain("end_time = 0.1\nbroken_bonds = 1"));
    let broken = first["steps"].as_u64().unwrap();
    // the chain is quasi-static: its three joints carry the same force and
    // may go at one step; a chain in n + 1 pieces after n ruptures
    let pieces = first["broken_bonds"].as_u64().unwrap() + 1;
    assert!(broken > 10, "{broken}");
    // the force on the puller falls from its peak to about 0 when its joint
    // or another breaks
    let (drop, reason) = run(
        "drop",
        &chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"force_drop\"\ngroup = \"puller\"\naxis = \"x\"\nfraction = 0.5",
        ),
    );
    assert_eq!(drop, broken, "{reason}");
    assert!(reason.contains("force on group 'puller'"), "{reason}");
    // a split holds from the rupture on: with `after` = 0.05 it is first
    // asked, and fires, at the first step at or past 0.05
    let dt = 0.1 / run("dt", &chain("steps = 1000000\nend_time = 0.1")).0 as f64;
    let (late, _) = run(
        "late",
        &chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 2\nafter = 0.05",
        ),
    );
    assert_eq!(late, (0.05 / dt).ceil() as u64, "dt {dt:e}");
    // the chain in two pieces
    let (split, reason) = run(
        "split",
        &chain("end_time = 0.1\n[[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 2"),
    );
    assert_eq!(split, broken, "{reason}");
    assert!(
        reason.contains(&format!("solid 'bar' in {pieces} fragments")),
        "{reason}"
    );
    // "all": both at once; "any" with one that never holds: the other
    let (all, reason) = run(
        "all",
        &chain(
            "end_time = 0.1\ncombine = \"all\"\n[[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 2\n\
             [[stop.when]]\nkind = \"force_drop\"\ngroup = \"puller\"\nfraction = 0.5\nafter = 1e-3",
        ),
    );
    assert_eq!(all, broken);
    assert!(reason.contains(" and "), "{reason}");
    // four pieces of one particle: none of at least two
    assert_eq!(pieces, 4);
    let (whole, reason) = run(
        "whole",
        &chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 2\nmin_particles = 2",
        ),
    );
    assert!(reason.contains("end_time"), "{whole}: {reason}");
    let (any, _) = run(
        "any",
        &chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 3\n\
             [[stop.when]]\nkind = \"fragments\"\nsolid = \"bar\"\ncount = 2",
        ),
    );
    assert_eq!(any, broken);
}

/// Two bonded free discs set ringing: the kinetic energy per particle falls
/// through the threshold at each half period and for good once the joint's
/// damping has taken the ringing out. Predicted by stepping the mechanics
/// and applying the definition.
/// The ringing pair, its threshold and window, and the steps at which the
/// energy last fell below the threshold and at which the window is full.
fn ringing() -> (String, f64, f64, u64, u64) {
    let chain = chain("end_time = 0.05");
    let text = chain[..chain.find("[[particles]]").unwrap()]
        .replace("damping = 0.1\nyield_force", "damping = 0.3\nyield_force")
        + "[[particles]]\nmaterial = \"steel\"\nsolid = \"bar\"\n\
           positions = [[0.0, 0.0, 0.0], [0.002, 0.0, 0.0]]\n\
           velocities = [[-1.0e-3, 0.0, 0.0], [1.0e-3, 0.0, 0.0]]\nradius = 0.001\n";
    let s = grit::scene::parse(&text, "ring.toml").unwrap();
    let text = text.to_string();
    let mut m = MechanicalSolver::new(&s.setup).unwrap();
    let e0 = m.kinetic_energy() / 2.0;
    let (below, window) = (1e-3 * e0, 2e-3);
    let mut since: Option<(f64, u64)> = None;
    let predicted = loop {
        m.step();
        if m.kinetic_energy() / 2.0 < below {
            let (t0, _) = *since.get_or_insert((m.time(), m.steps()));
            if m.time() - t0 >= window {
                break m.steps();
            }
        } else {
            since = None;
        }
        assert!(m.steps() < 100_000, "never settles");
    };
    (text, below, window, since.unwrap().1, predicted)
}

#[test]
fn the_kinetic_energy_fires_after_its_window_below_the_threshold() {
    let (text, below, window, _, predicted) = ringing();
    let stop = format!(
        "end_time = 0.05\n[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = {below:e}\nwindow = {window:e}"
    );
    let (steps, reason) = run("ring", &text.replace("end_time = 0.05", &stop));
    assert_eq!(steps, predicted, "{reason}");
    assert!(reason.contains("kinetic energy per particle"), "{reason}");
    // without the window it fires at the first dip, at a turning point of the ringing
    let stop =
        format!("end_time = 0.05\n[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = {below:e}");
    let (first, _) = run("ring0", &text.replace("end_time = 0.05", &stop));
    assert!(first < predicted, "{first} against {predicted}");
}

/// A checkpoint taken while the energy is below the threshold and its window
/// not yet full: the restart keeps the time it fell below, and stops where
/// the uninterrupted run did.
#[test]
fn a_restart_inside_the_window_stops_at_the_same_step() {
    let (text, below, window, since, predicted) = ringing();
    let stop = format!(
        "end_time = 0.05\n[[stop.when]]\nkind = \"kinetic_energy\"\nbelow = {below:e}\nwindow = {window:e}"
    );
    let text = text.replace("end_time = 0.05", &stop);
    let every = (since + predicted) / 2;
    assert!(
        since < every && every < predicted,
        "{since} {every} {predicted}"
    );
    let dir = scratch("stop_conditions", "restart");
    let scene = write_scene(&dir, &text);
    let ck = dir.join("ck-{step}");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let o = grit(&[
        "run",
        &s(&scene),
        "--out",
        &s(&dir.join("o.nc")),
        "--checkpoint-every",
        &every.to_string(),
        "--checkpoint",
        &s(&ck),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = dir.join("r.json");
    let o = grit(&[
        "run",
        "--restart",
        &s(&dir.join(format!("ck-{every}"))),
        "--summary",
        &s(&summary),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(v["steps"].as_u64().unwrap(), predicted, "{v}");
}

/// The example of docs/scenes.md, "[[stop.when]]", in the chain: it stops
/// at the rupture.
#[test]
fn the_example_of_the_docs_stops_the_chain_at_its_rupture() {
    let doc = std::fs::read_to_string("docs/scenes.md").unwrap();
    let body = &doc[doc.find("### `[[stop.when]]`").unwrap()..];
    let from = body.find("```toml\n[stop]\n").unwrap() + "```toml\n[stop]\n".len();
    let to = from + body[from..].find("```").unwrap();
    let (broken, _) = run("docs-broken", &chain("end_time = 0.1\nbroken_bonds = 1"));
    let (steps, reason) = run("docs", &chain(&body[from..to]));
    assert_eq!(steps, broken, "{reason}");
}

/// A recorded series past a value, asked at every frame: the broken-joint
/// count above 0.5 stops the chain at the first frame after its rupture; a
/// series the run does not record is refused before the run, with the list.
#[test]
fn a_series_past_a_value_stops_at_the_first_frame_after_it() {
    let (broken, _) = run("series-broken", &chain("end_time = 0.1\nbroken_bonds = 1"));
    let every = |text: String| text.replace("every = 100000", "every = 10");
    let (steps, reason) = run(
        "series",
        &every(chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"series\"\nseries = \"broken_bonds\"\nabove = 0.5",
        )),
    );
    assert_eq!(steps, broken.div_ceil(10) * 10, "{reason}");
    assert!(reason.contains("broken_bonds[1] = "), "{reason}");
    let dir = scratch("stop_conditions", "series-unknown");
    let scene = write_scene(
        &dir,
        &chain(
            "end_time = 0.1\n[[stop.when]]\nkind = \"series\"\nseries = \"friction\"\nabove = 0.5",
        ),
    );
    let o = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        dir.join("o.nc").to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("'friction' column 1 is not a recorded series")
            && e.contains("broken_bonds (1)"),
        "{e}"
    );
    assert!(!dir.join("o.nc").exists(), "nothing written");
}
