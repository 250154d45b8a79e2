//! The mechanical ledger of every run: the energies (kinetic, rotational,
//! elastic, gravitational, dissipated, driver work and their balance), the
//! broken joints, and the contact and joint force on each group with the
//! group's displacement; in the summary, the final energies (dissipation by
//! mechanism) and each group's state.

use serde_json::{Value, json};

use super::probe::{Probe, Record, View, spec, xyz_labels};
use crate::output::trajectory::SeriesSpec;
use crate::scene::Units;

/// Recorded in every run.
pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    Some(Box::new(Ledger {
        group_names: view
            .solver
            .groups()
            .iter()
            .map(|g| g.name.clone())
            .collect(),
    }))
}

/// The energies, broken joints and group forces of a run.
pub struct Ledger {
    group_names: Vec<String>,
}

impl Probe for Ledger {
    fn series(&self, u: &Units) -> Vec<SeriesSpec> {
        let groups = self.group_names.len();
        vec![
            spec(
                "kinetic_energy",
                &u.energy,
                "translational kinetic energy",
                1,
            ),
            spec(
                "rotational_energy",
                &u.energy,
                "rotational kinetic energy",
                1,
            ),
            spec(
                "elastic_energy",
                &u.energy,
                "energy stored in contacts and bonds",
                1,
            ),
            spec(
                "gravitational_energy",
                &u.energy,
                "gravitational potential energy",
                1,
            ),
            spec(
                "dissipated_energy",
                &u.energy,
                "energy dissipated since the start",
                1,
            ),
            spec(
                "driver_work",
                &u.energy,
                "work done by the group drivers since the start",
                1,
            ),
            spec(
                "energy_balance",
                &u.energy,
                "kinetic + elastic + gravitational + dissipated - driver work",
                1,
            ),
            spec(
                "broken_bonds",
                "1",
                "solid joints broken since the start",
                1,
            ),
            spec(
                "group_force",
                &u.force,
                "contact and bond force on each group (x, y, z per group)",
                3 * groups,
            ),
            spec(
                "group_displacement",
                &u.length,
                "displacement of each rigid group since the start",
                3 * groups,
            ),
        ]
    }

    fn labels(&self) -> Vec<(String, Vec<String>)> {
        xyz_labels(&["group_force", "group_displacement"], &self.group_names)
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let (m, e) = (view.solver, view.energies);
        let groups = m.groups().len();
        let mut forces = Vec::with_capacity(3 * groups);
        let mut moved = Vec::with_capacity(3 * groups);
        for g in 0..groups {
            forces.extend(m.group_force(g).iter());
            moved.extend(m.groups()[g].displacement.iter());
        }
        record.series.extend([
            vec![e.kinetic],
            vec![e.rotational],
            vec![e.elastic],
            vec![e.gravitational],
            vec![e.dissipated.total()],
            vec![e.driver_work],
            vec![e.balance()],
            vec![m.broken_bonds() as f64],
            forces,
            moved,
        ]);
    }

    fn summary(&self, view: &View, summary: &mut Value) {
        let (m, e) = (view.solver, view.energies);
        let groups: Vec<Value> = (0..m.groups().len())
            .map(|g| {
                let group = &m.groups()[g];
                let mut v = json!({
                    "name": group.name,
                    "particles": group.members.len(),
                    "rigid": group.is_rigid(),
                    "force": m.group_force(g).as_slice(),
                    "velocity": group.velocity.as_slice(),
                    "displacement": group.displacement.as_slice(),
                    "driver_work": group.driver_work,
                });
                if group.turns() {
                    v["centre"] = json!(group.centre.as_slice());
                    v["angular_velocity"] = json!(group.angular_velocity.as_slice());
                    if matches!(group.rotation, grit_mechanical::setup::Rotation::Free(_)) {
                        v["angular_momentum"] = json!(group.angular_momentum.as_slice());
                    }
                    v["torque"] = json!(group.torque.as_slice());
                }
                v
            })
            .collect();
        let mut dissipated = json!({
            "contact_damping": e.dissipated.contact_damping,
            "friction": e.dissipated.friction,
            "bond_damping": e.dissipated.bond_damping,
            "rupture": e.dissipated.rupture,
            "total": e.dissipated.total(),
        });
        // a stage's damping booked, whatever the damping is now
        if m.background_damping() > 0.0 || e.dissipated.background > 0.0 {
            dissipated["background_damping"] = json!(e.dissipated.background);
        }
        summary["energies"] = json!({
            "kinetic": e.kinetic,
            "rotational": e.rotational,
            "elastic": e.elastic,
            "gravitational": e.gravitational,
            "dissipated": dissipated,
            "driver_work": e.driver_work,
            "balance": e.balance(),
        });
        summary["groups"] = json!(groups);
    }
}
