//! Stage 2, resolve: every table read into the solver's terms — required
//! keys, the limits of one key at a time, defaults, keys that exclude one
//! another, and names turned into indices ("material \"x\" is not defined;
//! did you mean …"). Nothing is generated yet: particle blocks become
//! [`BlockPlan`]s holding their generator's spec.

mod blocks;
mod bodies;
mod extras;
mod generated;
mod joint_thermal;
mod materials;
mod models;
mod names;
mod settings;
mod stages;
mod stop_when;
mod thermal;
pub(crate) mod walls;

use grit_mechanical::setup::{
    GroupSpec, InteractionSpec, LoadSpec, MaterialSpec, SolidSpec, TimeStep,
};

pub(crate) use blocks::{BlockPlan, Body, Ids, PerParticle};
pub(crate) use bodies::v3;
#[cfg(test)]
pub(crate) use bodies::{JointModelOf, mixed_joint_models};
pub(crate) use extras::{CuttingPlan, DamagePlan};
use names::Names;
pub(crate) use settings::DomainPlan;

use super::bulk::{self, BulkPlan};
use super::error::SceneError;
use super::parse::choices::Axis;
use super::parse::{Loc, Parsed, Section};
use super::source::SectionInfo;
use super::thermal::{CouplingSettings, ThermalScene};
use super::types::{Friction, OutputSettings, Stage, StopConditions, Units};
use crate::build::MAX_PARTICLES;

/// A scene read and resolved, its particles still to be made.
pub(crate) struct Resolved<'p> {
    pub title: String,
    pub units: Units,
    pub domain: DomainPlan,
    pub time_step: TimeStep,
    /// `[time] impact_speed`: the speed the critical step of a Hertz contact is taken at.
    pub impact_speed: Option<f64>,
    /// `[time] background_damping` (1/time; 0: none).
    pub background_damping: f64,
    /// `[[load]]`: external forces on groups of free particles.
    pub loads: Vec<LoadSpec>,
    /// Verlet skin, × the mean radius.
    pub skin_fraction: f64,
    pub stop: StopConditions,
    /// `[[stage]]`: the scene's part of each, and the mechanical part.
    pub stages: Vec<Stage>,
    pub stage_specs: Vec<grit_mechanical::stage::StageSpec>,
    /// `[[wall]]`.
    pub walls: Vec<grit_mechanical::wall::WallSpec>,
    pub output: OutputSettings,
    /// The friction coefficient's axes as given (checked with the domain).
    pub friction_axes: Option<(Loc<Axis>, Loc<Axis>)>,
    pub materials: Vec<MaterialSpec>,
    pub interactions: Vec<InteractionSpec>,
    pub groups: Vec<GroupSpec>,
    pub solids: Vec<SolidSpec>,
    /// Per solid, its `bulk` targets (derived once the particles are made).
    pub bulk: Vec<Option<BulkPlan>>,
    /// In file order.
    pub blocks: Vec<BlockPlan<'p>>,
    pub thermal: Option<ThermalScene>,
    pub coupling: Option<CouplingSettings>,
    pub damage: Option<DamagePlan<'p>>,
    pub cutting: Option<CuttingPlan<'p>>,
    /// `[study] results`, if given (with the section).
    pub study: Option<extras::StudyPlan<'p>>,
    /// Where the scene's tables are, for [`super::source::SceneSource`].
    pub infos: Infos,
}

/// The places of the tables errors found later are located in.
pub(crate) struct Infos {
    pub sections: Vec<(&'static str, SectionInfo)>,
    pub materials: Vec<SectionInfo>,
    pub interactions: Vec<SectionInfo>,
    pub groups: Vec<SectionInfo>,
    pub solids: Vec<SectionInfo>,
    /// The `[[thermal.material]]` entry of each material, if it has one.
    pub thermal_materials: Vec<Option<SectionInfo>>,
}

fn infos(secs: &[Section]) -> Vec<SectionInfo> {
    secs.iter().map(|s| s.info.clone()).collect()
}

/// Reads and resolves the parsed scene `p` (named `file_name`).
pub(crate) fn resolve<'p>(p: &'p Parsed, file_name: &str) -> Result<Resolved<'p>, SceneError> {
    let title = settings::title(p, file_name);
    let domain = settings::domain(p)?;
    let units = settings::units(p, domain.two_d)?;
    let (time_step, impact_speed, background_damping) = settings::time_step(p)?;
    let skin_fraction = settings::skin_fraction(p)?;
    let staged = !p.file.stage.0.is_empty();
    let (mut stop, detached) = settings::stop(p, staged)?;
    let mut output = settings::output(p, file_name)?;

    let (materials, material_secs) = materials::materials(p)?;
    let mut names = Names {
        materials: materials.iter().map(|m| m.name.clone()).collect(),
        ..Names::default()
    };
    let model = materials[0].contact.keyword();
    let (interactions, interaction_secs) = materials::interactions(p, &names.materials(), model)?;
    let (groups, group_secs) = bodies::groups(p)?;
    names.groups = groups.iter().map(|g| g.name.clone()).collect();
    let loads = bodies::loads(p, &names.groups(), &groups)?;
    let walls = walls::walls(p, &names, domain.two_d)?;
    let (solid_plans, solid_secs) = bodies::solids(p)?;
    names.solids = solid_plans.iter().map(|s| s.name.clone()).collect();
    let laws = bodies::solid_laws(p, &solid_plans, &solid_secs, &names.materials())?;
    (stop.when, stop.combine) = stop_when::when(p, &names, domain.two_d)?;
    if let Some((sec, solid, count)) = &detached {
        stop.detached = Some((
            names::resolve(sec, solid, "solid", &names.solids())?,
            *count,
        ));
    }
    let stop_sec = Section::at(&p.cx, &p.index, "stop");
    if let Some(sec) = &stop_sec {
        settings::refuse_endless(sec, &stop, detached.is_some(), None)?;
    }

    let tolerances: Vec<f64> = solid_plans.iter().map(|s| s.tolerance).collect();
    let blocks = blocks_in_file_order(p, &names, domain.two_d, &tolerances)?;
    let mut solid_plans = solid_plans;
    let derived_conductivity =
        bulk_packings(p, &names, &mut solid_plans, &blocks, domain.two_d, &groups)?;
    let law_info: Vec<joint_thermal::LawInfo> = solid_plans
        .iter()
        .enumerate()
        .map(|(s, plan)| joint_thermal::LawInfo {
            solid: s,
            name: plan.name.clone(),
            materials: None,
        })
        .chain(laws.iter().enumerate().flat_map(|(s, pair)| {
            pair.iter().map(move |l| joint_thermal::LawInfo {
                solid: s,
                name: l.name.clone(),
                materials: Some(l.materials),
            })
        }))
        .collect();
    let mut thermal = thermal::thermal(p, &names, domain.two_d, &derived_conductivity, &law_info)?;
    if thermal.is_none()
        && let Some(plan) = solid_plans
            .iter()
            .filter_map(|s| s.bulk.as_ref())
            .find(|b| b.derives_conductivity())
    {
        return Err(bulk::refuse(
            p,
            plan,
            "conductivity needs a [thermal] section (a mechanics-only scene has no conductivity)",
        ));
    }
    let coupling = thermal::coupling(p, thermal.is_some())?;
    let (stages, stage_specs) = stages::stages(
        p,
        &stages::Against {
            names: &names,
            groups: &groups,
            walls: &walls,
            two_d: domain.two_d,
            thermal: thermal.as_ref(),
            run_stop: stop_sec.as_ref().map(|_| &stop),
            every: output.every,
        },
    )?;
    let mut friction_axes = None;
    if let Some((sec, (group, normal, sliding))) = settings::friction_keys(p)? {
        output.friction = Some(Friction {
            group: names::resolve(&sec, &group, "group", &names.groups())?,
            normal_axis: normal.v.index(),
            sliding_axis: sliding.v.index(),
        });
        friction_axes = Some((normal, sliding));
    }

    let bulk_plans: Vec<Option<BulkPlan>> = solid_plans.iter_mut().map(|s| s.bulk.take()).collect();
    let solids: Vec<SolidSpec> = solid_plans
        .into_iter()
        .zip(laws)
        .map(|(s, pair_laws)| SolidSpec {
            name: s.name,
            bond: s.bond,
            tolerance: s.tolerance,
            pair_laws,
            contact_while_bonded: false,
        })
        .collect();
    let damage = extras::damage(p, &names)?;
    let cutting = extras::cutting(p, &names, &groups, &solids)?;
    if let Some(c) = &cutting {
        cutting_needs_thermal(p, c, thermal.as_mut())?;
    }
    let study = extras::study(p)?;

    let mut sections = Vec::new();
    for name in [
        "units",
        "domain",
        "time",
        "neighbour",
        "stop",
        "output",
        "coupling",
    ] {
        if let Some(info) = p.index.get(name) {
            sections.push((name, info.clone()));
        }
    }
    Ok(Resolved {
        title,
        units,
        domain,
        time_step,
        impact_speed,
        background_damping,
        loads,
        skin_fraction,
        stop,
        stages,
        stage_specs,
        walls,
        output,
        friction_axes,
        materials,
        interactions,
        groups,
        solids,
        bulk: bulk_plans,
        blocks,
        thermal,
        coupling,
        damage,
        cutting,
        study,
        infos: Infos {
            sections,
            materials: infos(&material_secs),
            interactions: infos(&interaction_secs),
            groups: infos(&group_secs),
            solids: infos(&solid_secs),
            thermal_materials: thermal::material_infos(p, &names.materials),
        },
    })
}

/// `[cutting]`'s thermal keys need `[thermal]`; `cutting_speed` sets the
/// conduction acceleration r = |v_tool| / cutting_speed, so `[thermal]
/// conduction_acceleration` is then not given.
fn cutting_needs_thermal(
    p: &Parsed,
    c: &extras::CuttingPlan,
    thermal: Option<&mut ThermalScene>,
) -> Result<(), SceneError> {
    let sec = &c.sec;
    let Some(t) = thermal else {
        for (key, given) in [
            ("cutting_speed", c.cutting_speed.is_some()),
            ("rake_face", c.rake_face.is_some()),
            ("glass_transition", c.glass_transition.is_some()),
        ] {
            if given {
                return Err(sec.err(
                    key,
                    "needs a [thermal] section (a mechanics-only cut has no temperatures)",
                ));
            }
        }
        return Ok(());
    };
    if let Some((speed, r)) = &c.cutting_speed {
        let given = p
            .file
            .thermal
            .as_ref()
            .is_some_and(|t| t.0.conduction_acceleration.is_some());
        if given {
            return Err(sec.err_at(
                &speed.key,
                speed.line,
                "sets the conduction acceleration (|v_tool| / cutting_speed): leave [thermal] conduction_acceleration out",
            ));
        }
        t.conduction_acceleration = *r;
    }
    Ok(())
}

/// The packing of every solid with `bulk` targets (refused when the table
/// has not got it), a dense packing's joint tolerance set to the table's;
/// and per material, the solid whose `conductivity` target derives its
/// conductivity (refused when particles outside the solid use it too).
fn bulk_packings(
    p: &Parsed,
    names: &Names,
    solids: &mut [bodies::SolidPlan],
    blocks: &[BlockPlan],
    two_d: bool,
    groups: &[GroupSpec],
) -> Result<Vec<Option<String>>, SceneError> {
    let rigid: Vec<bool> = groups
        .iter()
        .map(|g| !matches!(g.motion, grit_mechanical::setup::Motion::Free))
        .collect();
    let mut derived = vec![None; names.materials.len()];
    for (k, s) in solids.iter_mut().enumerate() {
        let Some(plan) = s.bulk.as_mut() else {
            continue;
        };
        let Some(packing) =
            bulk::packing_of(blocks, k, two_d, &rigid).map_err(|m| bulk::refuse(p, plan, m))?
        else {
            continue;
        };
        plan.packing = Some(packing);
        let rel = crate::bulk::Relations::shipped().get(packing);
        if packing.is_random()
            && let Some(rel) = rel
            && (s.tolerance - rel.tolerance).abs() > 1e-12
        {
            match &s.tolerance_at {
                None => s.tolerance = rel.tolerance,
                Some((key, line)) => {
                    return Err(p.cx.err(
                        *line,
                        format!("solid \"{}\"", s.name),
                        key.clone(),
                        format!(
                            "must be {} (the table's) for bulk targets on a dense packing, whose relations were measured with joints to that distance; got {}",
                            crate::bulk::short(rel.tolerance),
                            crate::bulk::short(s.tolerance)
                        ),
                    ));
                }
            }
        }
        if plan.derives_conductivity() {
            let mine = |b: &&BlockPlan| b.ids.solid == Some(k);
            let mut materials: Vec<usize> =
                blocks.iter().filter(mine).map(|b| b.ids.material).collect();
            materials.dedup();
            let [m] = materials[..] else {
                return Err(bulk::refuse(
                    p,
                    plan,
                    "conductivity needs a solid of one material (it sets that material's conductivity)",
                ));
            };
            if let Some(other) = blocks
                .iter()
                .find(|b| b.ids.material == m && b.ids.solid != Some(k))
            {
                return Err(bulk::refuse(
                    p,
                    plan,
                    format!(
                        "conductivity sets the conductivity of material \"{}\", which the block at line {} uses outside solid \"{}\" too: give the solid its own material",
                        names.materials[m],
                        other.sec.line(),
                        s.name,
                    ),
                ));
            }
            derived[m] = Some(s.name.clone());
        }
    }
    Ok(derived)
}

/// Every particle block, read and resolved, in file order; refused when
/// there is none, or when they would make more than [`MAX_PARTICLES`].
fn blocks_in_file_order<'p>(
    p: &'p Parsed,
    names: &Names,
    two_d: bool,
    tolerances: &[f64],
) -> Result<Vec<BlockPlan<'p>>, SceneError> {
    let f = &p.file;
    let mut out = Vec::new();
    for e in entries(p, "particles", &f.particles.0) {
        out.push(blocks::particles(e, names)?);
    }
    for e in entries(p, "lattice", &f.lattice.0) {
        out.push(blocks::lattice(e, names)?);
    }
    for e in entries(p, "packing", &f.packing.0) {
        out.push(blocks::packing(e, names, two_d)?);
    }
    for e in entries(p, "clusters", &f.clusters.0) {
        out.push(generated::clusters(e, names, two_d, tolerances)?);
    }
    for e in entries(p, "laminate", &f.laminate.0) {
        out.push(generated::laminate(e, names)?);
    }
    for e in entries(p, "polygon", &f.polygon.0) {
        out.push(generated::polygon(e, names)?);
    }
    out.sort_by_key(|b| b.offset);
    if out.is_empty() {
        return Err(p.cx.err(
            1,
            "",
            "particles",
            "the scene has no particles: add [[particles]], [[lattice]] or [[packing]] blocks",
        ));
    }
    if out.iter().map(|b| b.expected()).sum::<f64>() > MAX_PARTICLES as f64 {
        return Err(too_many(p));
    }
    Ok(out)
}

/// The entries of the array of tables `key` with their typed tables and
/// byte offsets.
fn entries<'p, T>(p: &'p Parsed, key: &str, tables: &'p [T]) -> Vec<blocks::Entry<'p, T>> {
    Section::entries(&p.cx, &p.index, key)
        .into_iter()
        .zip(tables)
        .enumerate()
        .map(|(i, (sec, t))| (sec, t, p.index.offset(&format!("{key}[{i}]"))))
        .collect()
}

/// The refusal of a scene of more than [`MAX_PARTICLES`] particles.
pub(crate) fn too_many(p: &Parsed) -> SceneError {
    p.cx.err(
        1,
        "",
        "particles",
        format!("the scene would hold more than {MAX_PARTICLES} particles"),
    )
}
