//! Where a key belongs: every table a scene file can hold, with its keys
//! (read from the serde types, as the hints are), so that a key written in
//! the wrong table is answered with the table that takes it ("`expansion`
//! belongs in [[thermal.material]]").

use std::sync::LazyLock;

use super::fields::fields;
use super::file::{
    Bulk, Clusters, Cutting, Damage, Detached, Domain, Group, InteractionKeys, Laminate, Lattice,
    Load, MaterialKeys, Neighbour, Output, Packing, Particles, Polygon, SceneFile, SolidKeys,
    SolidLawKeys, Stage, StageCoupling, StageValue, Stop, Study, Time, Units, Wall, When,
};
use super::file_thermal::{Coupling, Flux, Imposed, Thermal, ThermalMaterial, ThermalSolid};
use super::model::ModelTable;

/// The top level's label in [`SECTIONS`].
pub(crate) const TOP_LEVEL: &str = "the top level";

type Keys = &'static [&'static str];

/// Each table of a scene file as it is written there, and its keys.
pub(crate) static SECTIONS: LazyLock<Vec<(&'static str, Keys)>> = LazyLock::new(|| {
    vec![
        (TOP_LEVEL, fields::<SceneFile>()),
        ("[units]", fields::<Units>()),
        ("[domain]", fields::<Domain>()),
        ("[time]", fields::<Time>()),
        ("[neighbour]", fields::<Neighbour>()),
        ("[stop]", fields::<Stop>()),
        ("[stop.detached]", fields::<Detached>()),
        ("[[stop.when]]", fields::<When>()),
        ("[output]", fields::<Output>()),
        ("[[material]]", MaterialKeys::all_keys()),
        ("[[interaction]]", InteractionKeys::all_keys()),
        ("[[group]]", fields::<Group>()),
        ("[[load]]", fields::<Load>()),
        ("[[solid]]", SolidKeys::all_keys()),
        ("[solid.bulk]", fields::<Bulk>()),
        ("[[solid.law]]", SolidLawKeys::all_keys()),
        ("[[particles]]", fields::<Particles>()),
        ("[[lattice]]", fields::<Lattice>()),
        ("[[packing]]", fields::<Packing>()),
        ("[[clusters]]", fields::<Clusters>()),
        ("[damage]", fields::<Damage>()),
        ("[thermal]", fields::<Thermal>()),
        ("[[thermal.material]]", fields::<ThermalMaterial>()),
        ("[[thermal.imposed]]", fields::<Imposed>()),
        ("[[thermal.flux]]", fields::<Flux>()),
        ("[[thermal.solid]]", fields::<ThermalSolid>()),
        ("[coupling]", fields::<Coupling>()),
        ("[[laminate]]", fields::<Laminate>()),
        ("[[polygon]]", fields::<Polygon>()),
        ("[cutting]", fields::<Cutting>()),
        ("[study]", fields::<Study>()),
        ("[[stage]]", fields::<Stage>()),
        ("[stage.stop]", fields::<Stop>()),
        ("[[stage.group]]", fields::<Group>()),
        ("[[stage.wall]]", fields::<Group>()),
        ("[[stage.load]]", fields::<Load>()),
        ("[[stage.imposed]]", fields::<StageValue>()),
        ("[[stage.flux]]", fields::<StageValue>()),
        ("[stage.coupling]", fields::<StageCoupling>()),
        ("[[wall]]", fields::<Wall>()),
    ]
});

/// The tables other than the one refusing `key` (whose keys are `here`)
/// that take it, as "[[a]] or [b]"; none when no other table does.
pub(crate) fn elsewhere(key: &str, here: &[&str]) -> Option<String> {
    let homes: Vec<&str> = SECTIONS
        .iter()
        .filter(|(_, keys)| keys.contains(&key) && !same_keys(keys, here))
        .map(|(label, _)| *label)
        .collect();
    match homes.as_slice() {
        [] => None,
        [one] => Some(one.to_string()),
        [rest @ .., last] => Some(format!("{} or {last}", rest.join(", "))),
    }
}

fn same_keys(a: &[&str], b: &[&str]) -> bool {
    a.len() == b.len() && a.iter().all(|k| b.contains(k))
}
