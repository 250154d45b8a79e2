//! The walls of a scene with `[[wall]]`: per frame, the contact force on
//! each wall and its displacement; in the summary, each wall's state.

use serde_json::{Value, json};

use super::probe::{Probe, Record, View, spec, xyz_labels};
use crate::output::trajectory::SeriesSpec;
use crate::scene::Units;

/// Recorded when the scene has walls.
pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    let walls = view.solver.walls();
    (!walls.is_empty()).then(|| {
        Box::new(Walls {
            names: walls.iter().map(|w| w.spec.name.clone()).collect(),
        }) as Box<dyn Probe>
    })
}

/// The forces and displacements of the walls.
pub struct Walls {
    names: Vec<String>,
}

impl Probe for Walls {
    fn series(&self, u: &Units) -> Vec<SeriesSpec> {
        let n = self.names.len();
        vec![
            spec(
                "wall_force",
                &u.force,
                "contact force on each wall (x, y, z per wall)",
                3 * n,
            ),
            spec(
                "wall_displacement",
                &u.length,
                "displacement of each wall since the start",
                3 * n,
            ),
        ]
    }

    fn labels(&self) -> Vec<(String, Vec<String>)> {
        xyz_labels(&["wall_force", "wall_displacement"], &self.names)
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let walls = view.solver.walls();
        record.series.push(
            walls
                .iter()
                .flat_map(|w| w.body.force.iter().copied())
                .collect(),
        );
        record.series.push(
            walls
                .iter()
                .flat_map(|w| w.body.displacement.iter().copied())
                .collect(),
        );
    }

    fn summary(&self, view: &View, summary: &mut Value) {
        let walls: Vec<Value> = view
            .solver
            .walls()
            .iter()
            .map(|w| {
                json!({
                    "name": w.spec.name,
                    "contacts": w.contacts,
                    "force": w.body.force.as_slice(),
                    "velocity": w.body.velocity.as_slice(),
                    "displacement": w.body.displacement.as_slice(),
                    "driver_work": w.body.driver_work,
                })
            })
            .collect();
        summary["walls"] = json!(walls);
    }
}
