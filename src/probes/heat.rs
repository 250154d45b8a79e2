//! The heat ledger of a coupled run at every frame: heat stored, heat handed
//! over by the mechanics, the coupled energy balance (kinetic + rotational +
//! elastic + gravitational − driver work + heat stored + heat in transit +
//! heat absorbed by imposed groups − imposed flux heat, constant up to the
//! integration error), and the heat into each monitored set and imposed group.
//! The totals are the coupled engine's (`engine::coupled`), which also writes
//! the summary's `thermal` section.

use super::probe::{Probe, Record, Thermal, View, spec};
use crate::output::trajectory::SeriesSpec;
use crate::scene::Units;

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    let t = view.thermal.as_ref()?;
    Some(Box::new(Heat {
        monitor_names: t.monitor_names.to_vec(),
        imposed_names: t.imposed_names.to_vec(),
    }))
}

/// The heat series; their widths follow the monitored sets and imposed groups.
pub struct Heat {
    monitor_names: Vec<String>,
    imposed_names: Vec<String>,
}

impl Probe for Heat {
    fn series(&self, u: &Units) -> Vec<SeriesSpec> {
        let mut out = vec![
            spec(
                "thermal_energy",
                &u.energy,
                "heat stored since the start, sum of C_i (T_i - T_i0)",
                1,
            ),
            spec(
                "heat_handed_over",
                &u.energy,
                "mechanical dissipation handed to the thermal unit since the start",
                1,
            ),
            spec(
                "coupled_energy_balance",
                &u.energy,
                "kinetic + rotational + elastic + gravitational - driver work + heat stored + heat in transit + heat absorbed by imposed groups - imposed flux heat + background damping (lost)",
                1,
            ),
        ];
        if !self.monitor_names.is_empty() {
            out.push(spec(
                "heat_into",
                &u.energy,
                "heat conducted into each monitored set across its boundary since the start",
                self.monitor_names.len(),
            ));
        }
        if !self.imposed_names.is_empty() {
            out.push(spec(
                "reservoir_heat",
                &u.energy,
                "heat absorbed by each imposed-temperature group since the start",
                self.imposed_names.len(),
            ));
        }
        out
    }

    fn labels(&self) -> Vec<(String, Vec<String>)> {
        let mut out = Vec::new();
        if !self.monitor_names.is_empty() {
            out.push(("heat_into".to_string(), self.monitor_names.clone()));
        }
        if !self.imposed_names.is_empty() {
            out.push(("reservoir_heat".to_string(), self.imposed_names.clone()));
        }
        out
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let Some(t) = &view.thermal else {
            return;
        };
        record
            .series
            .extend(values(t, &self.monitor_names, &self.imposed_names));
    }
}

fn values(t: &Thermal, monitors: &[String], imposed: &[String]) -> Vec<Vec<f64>> {
    let mut out = vec![
        vec![t.thermal_energy],
        vec![t.heat_handed_over],
        vec![t.energy_balance],
    ];
    if !monitors.is_empty() {
        out.push(t.heat_into.to_vec());
    }
    if !imposed.is_empty() {
        out.push(t.reservoir_heat.to_vec());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_monitored_set_and_one_imposed_group_are_named() {
        let heat = Heat {
            monitor_names: vec!["lower".into()],
            imposed_names: vec!["wall floor".into()],
        };
        assert_eq!(
            heat.labels(),
            [
                ("heat_into".to_string(), vec!["lower".to_string()]),
                ("reservoir_heat".to_string(), vec!["wall floor".to_string()]),
            ]
        );
    }
}
