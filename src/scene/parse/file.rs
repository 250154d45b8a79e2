//! The shape of a scene file (docs/scenes.md): one struct per table, one
//! field per key, in the order the "did you mean" hints list them. Every
//! value is optional here; what is required, the limits and the names are
//! the later stages' business.

use std::sync::LazyLock;

use grit_mechanical::models::{bond, contact};
use serde::Deserialize;
use toml::Spanned;

use super::choices::{
    Axis, LatticeName, MethodName, MotionKind, OrientationName, PlaneLattice, RotationKind,
    WallKind,
};
use super::fields::fields;
use super::file_thermal::{Coupling, Thermal};
use super::model::{ModelTable, WithModel};
use super::values::{Choice, Count3, Flag, Int, List, Num, Str, Table, Tables, Triple};

type V<T> = Option<Spanned<T>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub title: V<Str>,
    pub units: Option<Table<Units>>,
    pub domain: Option<Table<Domain>>,
    pub time: Option<Table<Time>>,
    pub neighbour: Option<Table<Neighbour>>,
    pub stop: Option<Table<Stop>>,
    pub output: Option<Table<Output>>,
    #[serde(default)]
    pub material: Tables<Material>,
    #[serde(default)]
    pub interaction: Tables<Interaction>,
    #[serde(default)]
    pub group: Tables<Group>,
    #[serde(default)]
    pub load: Tables<Load>,
    #[serde(default)]
    pub solid: Tables<Solid>,
    #[serde(default)]
    pub particles: Tables<Particles>,
    #[serde(default)]
    pub lattice: Tables<Lattice>,
    #[serde(default)]
    pub packing: Tables<Packing>,
    #[serde(default)]
    pub clusters: Tables<Clusters>,
    pub damage: Option<Table<Damage>>,
    pub thermal: Option<Table<Thermal>>,
    pub coupling: Option<Table<Coupling>>,
    #[serde(default)]
    pub laminate: Tables<Laminate>,
    #[serde(default)]
    pub polygon: Tables<Polygon>,
    pub cutting: Option<Table<Cutting>>,
    pub study: Option<Table<Study>>,
    #[serde(default)]
    pub stage: Tables<Stage>,
    #[serde(default)]
    pub wall: Tables<Wall>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Units {
    pub length: V<Str>,
    pub mass: V<Str>,
    pub time: V<Str>,
    pub force: V<Str>,
    pub energy: V<Str>,
    pub velocity: V<Str>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Domain {
    pub dimension: V<Int>,
    pub periodic: V<List<Choice<Axis>>>,
    pub lower: V<Triple>,
    pub upper: V<Triple>,
    pub gravity: V<Triple>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Time {
    pub step_fraction: V<Num>,
    pub step: V<Num>,
    pub impact_speed: V<Num>,
    pub background_damping: V<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Neighbour {
    pub skin: V<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Stop {
    pub end_time: V<Num>,
    pub duration: V<Num>,
    pub steps: V<Int>,
    pub broken_bonds: V<Int>,
    pub detached: Option<Table<Detached>>,
    pub combine: V<Str>,
    #[serde(default)]
    pub when: Tables<When>,
}

/// A `[[wall]]`: a plane or a cylinder, its material, and how it moves
/// (the motion keys of a `[[group]]`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Wall {
    pub name: V<Str>,
    pub kind: V<Choice<WallKind>>,
    pub material: V<Str>,
    pub point: V<Triple>,
    pub normal: V<Triple>,
    pub direction: V<Triple>,
    pub radius: V<Num>,
    pub inside: V<Flag>,
    pub lower: V<Triple>,
    pub upper: V<Triple>,
    pub motion: V<Choice<MotionKind>>,
    pub velocity: V<Triple>,
    pub axis: V<Choice<Axis>>,
    pub force: V<Num>,
    pub servo_gain: V<Num>,
    pub max_speed: V<Num>,
    pub mass: V<Num>,
    pub spin: V<Num>,
    pub temperature: V<Num>,
    pub ramp_time: V<Num>,
    pub ramp_times: V<List<Num>>,
    pub ramp_factors: V<List<Num>>,
}

/// A `[[stage]]`: a part of the run with its own stop conditions and what
/// it changes of the scene while it lasts.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Stage {
    pub name: V<Str>,
    pub background_damping: V<Num>,
    pub stop: Option<Table<Stop>>,
    #[serde(default)]
    pub group: Tables<Group>,
    /// `[[stage.wall]]`: a wall's motion, with a `[[group]]`'s keys.
    #[serde(default)]
    pub wall: Tables<Group>,
    #[serde(default)]
    pub load: Tables<Load>,
    #[serde(default)]
    pub imposed: Tables<StageValue>,
    #[serde(default)]
    pub flux: Tables<StageValue>,
    pub coupling: Option<Table<StageCoupling>>,
}

/// `[stage.coupling]`: the communication step during a stage.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StageCoupling {
    pub ratio: V<Int>,
}

/// A `[[stage.imposed]]` (`temperature`) or `[[stage.flux]]` (`power`): the
/// value of a `[[thermal.imposed]]` or `[[thermal.flux]]` group during a stage.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StageValue {
    pub group: V<Str>,
    pub wall: V<Str>,
    pub temperature: V<Num>,
    pub power: V<Num>,
}

/// One `[[stop.when]]`: a condition of a kind of `crate::stops::KINDS`,
/// with the keys that kind takes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct When {
    pub kind: V<Str>,
    pub after: V<Num>,
    pub below: V<Num>,
    pub window: V<Num>,
    pub group: V<Str>,
    pub axis: V<Choice<Axis>>,
    pub fraction: V<Num>,
    pub solid: V<Str>,
    pub count: V<Int>,
    pub min_particles: V<Int>,
    pub series: V<Str>,
    pub above: V<Num>,
    pub column: V<Int>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Detached {
    pub solid: V<Str>,
    pub count: V<Int>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Output {
    pub every: V<Int>,
    pub file: V<Str>,
    pub friction_group: V<Str>,
    pub normal_axis: V<Choice<Axis>>,
    pub sliding_axis: V<Choice<Axis>>,
}

/// A `[[material]]`: its own keys, and its contact model's.
pub(crate) type Material = WithModel<MaterialKeys>;

/// The keys of every `[[material]]`; `contact_model` names the model whose
/// keys it takes besides (default `"linear"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialKeys {
    pub name: V<Str>,
    pub density: V<Num>,
    pub contact_model: V<Str>,
}

/// An `[[interaction]]`: its materials, and the keys of the scene's contact model.
pub(crate) type Interaction = WithModel<InteractionKeys>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InteractionKeys {
    pub materials: V<List<Str>>,
}

/// The [`ModelTable`] of `$t`, taking the model keys that `$keys` lists and
/// reading those that `$flags` lists as booleans; the own key `$last` (a
/// sub-table) comes after the model keys in a hint.
macro_rules! model_table {
    ($($t:ty => $keys:path, $flags:path $(, last = $last:literal)?);* $(;)?) => {$(
        impl ModelTable for $t {
            fn own_keys() -> &'static [&'static str] {
                static KEYS: LazyLock<&'static [&'static str]> = LazyLock::new(fields::<$t>);
                &KEYS
            }
            fn model_keys() -> &'static [&'static str] {
                static KEYS: LazyLock<Vec<&'static str>> = LazyLock::new($keys);
                &KEYS
            }
            fn flag_keys() -> &'static [&'static str] {
                static KEYS: LazyLock<Vec<&'static str>> = LazyLock::new($flags);
                &KEYS
            }
            fn all_keys() -> &'static [&'static str] {
                static KEYS: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
                    let last: &[&str] = &[$($last)?];
                    let own = <$t>::own_keys().iter().filter(|k| !last.contains(k));
                    own.chain(<$t>::model_keys())
                        .chain(<$t>::own_keys().iter().filter(|k| last.contains(k)))
                        .copied()
                        .collect()
                });
                &KEYS
            }
        }
    )*};
}

fn no_flags() -> Vec<&'static str> {
    Vec::new()
}

model_table!(
    MaterialKeys => contact::material_keys, no_flags;
    InteractionKeys => contact::interaction_keys, no_flags;
    SolidKeys => bond::law_keys, bond::flag_keys, last = "law";
    SolidLawKeys => bond::law_keys, bond::flag_keys;
);

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Group {
    pub name: V<Str>,
    pub motion: V<Choice<MotionKind>>,
    pub velocity: V<Triple>,
    pub axis: V<Choice<Axis>>,
    pub force: V<Num>,
    pub servo_gain: V<Num>,
    pub max_speed: V<Num>,
    pub ramp_time: V<Num>,
    pub ramp_times: V<List<Num>>,
    pub ramp_factors: V<List<Num>>,
    pub angular_velocity: V<Triple>,
    pub rotation: V<Choice<RotationKind>>,
    pub centre: V<Triple>,
    /// `[[stage.wall]]` only: the wall's spin during the stage.
    pub spin: V<Num>,
}

/// A `[[load]]`: an external force on a group of free particles.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Load {
    pub group: V<Str>,
    pub force: V<Triple>,
    pub ramp_time: V<Num>,
    pub ramp_times: V<List<Num>>,
    pub ramp_factors: V<List<Num>>,
}

/// A `[[solid]]`: its own keys, and its bond law's.
pub(crate) type Solid = WithModel<SolidKeys>;

/// The keys of every `[[solid]]`; `joint_model` names the bond law whose
/// keys it takes besides (default `"linear"`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolidKeys {
    pub name: V<Str>,
    pub tolerance: V<Num>,
    pub joint_model: V<Str>,
    pub bulk: Option<Table<Bulk>>,
    #[serde(default)]
    pub law: Tables<SolidLaw>,
}

/// `bulk = { … }` of a `[[solid]]`: the bulk properties its micro
/// parameters are derived from (any subset).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Bulk {
    pub young_modulus: V<Num>,
    pub poisson_ratio: V<Num>,
    pub tensile_strength: V<Num>,
    pub conductivity: V<Num>,
}

/// A `[[solid.law]]`: its own keys, and its bond law's.
pub(crate) type SolidLaw = WithModel<SolidLawKeys>;

/// The keys of every `[[solid.law]]`; `joint_model` defaults to its solid's.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolidLawKeys {
    pub name: V<Str>,
    pub materials: V<List<Str>>,
    pub joint_model: V<Str>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Particles {
    pub material: V<Str>,
    pub group: V<Str>,
    pub solid: V<Str>,
    pub positions: V<List<Triple>>,
    pub radius: V<Num>,
    pub radii: V<List<Num>>,
    pub velocity: V<Triple>,
    pub velocities: V<List<Triple>>,
    pub angular_velocity: V<Triple>,
    pub angular_velocities: V<List<Triple>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Lattice {
    pub material: V<Str>,
    pub group: V<Str>,
    pub solid: V<Str>,
    pub kind: V<Choice<LatticeName>>,
    pub origin: V<Triple>,
    pub count: V<Count3>,
    pub radius: V<Num>,
    pub spacing: V<Num>,
    pub velocity: V<Triple>,
    pub angular_velocity: V<Triple>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Packing {
    pub material: V<Str>,
    pub group: V<Str>,
    pub solid: V<Str>,
    pub lower: V<Triple>,
    pub upper: V<Triple>,
    pub radius: V<Num>,
    pub radius_min: V<Num>,
    pub radius_max: V<Num>,
    pub count: V<Int>,
    pub volume_fraction: V<Num>,
    pub seed: V<Int>,
    pub method: V<Choice<MethodName>>,
    pub max_attempts: V<Int>,
    pub max_iterations: V<Int>,
    pub velocity: V<Triple>,
    pub angular_velocity: V<Triple>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Clusters {
    pub material: V<Str>,
    pub group: V<Str>,
    pub solid: V<Str>,
    pub lower: V<Triple>,
    pub upper: V<Triple>,
    pub radius: V<Num>,
    pub size: V<Int>,
    pub count: V<Int>,
    pub seed: V<Int>,
    pub orientation: V<Choice<OrientationName>>,
    pub max_attempts: V<Int>,
    pub velocity: V<Triple>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Damage {
    pub solid: V<Str>,
    pub axis: V<Choice<Axis>>,
    pub surface: V<Choice<crate::scene::damage::Surface>>,
    pub bins: V<Int>,
    pub max_depth: V<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Laminate {
    pub lower: V<Triple>,
    pub upper: V<Triple>,
    pub radius: V<Num>,
    pub kind: V<Choice<PlaneLattice>>,
    pub angle: V<Num>,
    pub pattern: V<Str>,
    pub fibre_material: V<Str>,
    pub matrix_material: V<Str>,
    pub solid: V<Str>,
    pub group: V<Str>,
    pub base_group: V<Str>,
    pub base_bottom: V<Num>,
    pub base_left: V<Num>,
    pub base_right: V<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Polygon {
    pub material: V<Str>,
    pub group: V<Str>,
    pub solid: V<Str>,
    pub vertices: V<List<Triple>>,
    pub radius: V<Num>,
    pub kind: V<Choice<PlaneLattice>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Cutting {
    pub tool: V<Str>,
    pub workpiece: V<Str>,
    pub base: V<Str>,
    pub fibre_laws: V<List<Str>>,
    pub cutting_speed: V<Num>,
    pub rake_face: V<List<Triple>>,
    pub glass_transition: V<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Study {
    pub results: V<List<Str>>,
}
