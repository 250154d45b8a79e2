//! Tests of the run loop's stages: the probes a scene gets, in the order the
//! trajectory holds their series, their states across a checkpoint, and what
//! a run tells its monitor.

use std::path::{Path, PathBuf};

use super::view;
use crate::engine::core::prepare;
use crate::engine::monitor::Monitor;
use crate::engine::options::RunOptions;
use crate::probes::Probes;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The probes of the sliding contact (friction, temperature profile, two
/// monitored bodies, two imposed walls), from its set-up state.
fn sliding() -> (crate::scene::Scene, crate::engine::Engine) {
    prepare(&root().join("scenarios/sliding_contact.toml")).unwrap()
}

#[test]
fn the_probes_write_their_series_in_table_order() {
    let (scene, mut engine) = sliding();
    let e = engine.solver_mut().energies();
    let probes = Probes::new(&view(&scene, &engine, &e));
    let names: Vec<String> = probes
        .series(&scene.units)
        .into_iter()
        .map(|s| s.name)
        .collect();
    assert_eq!(
        names,
        [
            "kinetic_energy",
            "rotational_energy",
            "elastic_energy",
            "gravitational_energy",
            "dissipated_energy",
            "driver_work",
            "energy_balance",
            "broken_bonds",
            "group_force",
            "group_displacement",
            "friction_coefficient",
            "temperature_profile",
            "profile_position",
            "dissipation_profile",
            "thermal_energy",
            "heat_handed_over",
            "coupled_energy_balance",
            "heat_into",
            "reservoir_heat",
        ]
    );
    let labelled: Vec<String> = probes.labels().into_iter().map(|(n, _)| n).collect();
    assert_eq!(
        labelled,
        [
            "group_force",
            "group_displacement",
            "heat_into",
            "reservoir_heat"
        ]
    );
    assert!(probes.int_fields().is_empty(), "no cutting state");
}

#[test]
fn probe_states_survive_a_checkpoint_and_refuse_another_scene() {
    let (scene, mut engine) = sliding();
    let e = engine.solver_mut().energies();
    let v = view(&scene, &engine, &e);
    let mut a = Probes::new(&v);
    for _ in 0..3 {
        let record = a.record(&v);
        assert_eq!(record.series.len(), 19);
    }
    let mut b = Probes::new(&v);
    let (mut sa, mut sb) = (serde_json::json!({}), serde_json::json!({}));
    b.summary(&v, &mut sb);
    assert!(sb.get("friction_coefficient").is_none(), "no frame yet");
    b.restore(&a.save().unwrap()).unwrap();
    a.summary(&v, &mut sa);
    let mut sb = serde_json::json!({});
    b.summary(&v, &mut sb);
    assert_eq!(sa, sb);
    assert_eq!(sa["friction_coefficient"]["frames_averaged"], 2);
    assert_eq!(
        sa["thermal"]["profile"]["position"]
            .as_array()
            .unwrap()
            .len(),
        12
    );
    let mut states = a.save().unwrap();
    states.remove(1);
    let e = b.restore(&states).unwrap_err().to_string();
    assert!(
        e.contains("the checkpoint records the probes")
            && e.contains("\"friction\"")
            && e.contains("another scene"),
        "{e}"
    );
}

/// Two steel spheres meeting head-on, mechanics only: 250 steps, a frame every 50.
const TWO_SPHERES: &str = r#"
[domain]
dimension = 3

[time]
step_fraction = 0.05

[stop]
steps = 250

[output]
every = 50

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1

[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0], [0.0025, 0.0, 0.0]]
radius = 0.001
velocities = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
"#;

/// What a monitor heard.
#[derive(Default)]
struct Heard {
    starts: Vec<(Option<u64>, u64)>,
    steps: Vec<u64>,
    warnings: usize,
    finished: usize,
}

impl Monitor for Heard {
    fn start(&mut self, expected: Option<u64>, first: u64) {
        self.starts.push((expected, first));
    }
    fn progress(&mut self, step: u64, _time: f64, time_unit: &str, rate: f64) {
        assert_eq!(time_unit, "s");
        assert!(rate > 0.0, "{rate}");
        self.steps.push(step);
    }
    fn warning(&mut self, _text: &str) {
        self.warnings += 1;
    }
    fn finish(&mut self) {
        self.finished += 1;
    }
}

#[test]
fn a_run_tells_its_monitor_the_steps() {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("grit-run-monitor-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("two.toml");
    std::fs::write(&scene, TWO_SPHERES).unwrap();
    let options = RunOptions {
        out: Some(dir.join("two.nc")),
        threads: Some(1),
        ..RunOptions::default()
    };
    let mut heard = Heard::default();
    let summary = super::run(&scene, &options, &mut heard).unwrap();
    assert_eq!(summary["steps"], 250);
    assert_eq!(summary["frames"], 6);
    assert_eq!(heard.starts, [(Some(250), 0)]);
    // about every 100 steps
    assert_eq!(heard.steps, [100, 200]);
    assert_eq!((heard.warnings, heard.finished), (0, 1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_default_thread_count_gives_each_thread_two_chunks_and_stays_within_the_cores() {
    use super::{PARTICLES_PER_THREAD, default_threads};
    assert_eq!(PARTICLES_PER_THREAD, 8192);
    assert_eq!(default_threads(0, 2), 1);
    assert_eq!(default_threads(586, 2), 1);
    assert_eq!(default_threads(8191, 2), 1);
    assert_eq!(default_threads(16_384, 2), 2);
    assert_eq!(default_threads(32_000, 2), 2);
    assert_eq!(default_threads(32_000, 16), 3);
    assert_eq!(default_threads(256_000, 0), 1);
}
