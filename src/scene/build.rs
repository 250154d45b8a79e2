//! Stage 3, build: the particles of every block made by the generators of
//! `crate::build`, the refusals of the generators located at the block's
//! keys, then the solver's set-up. In two steps: [`fixed`], the blocks whose
//! positions depend on no other (explicit lists, lattices, laminates,
//! polygons); [`random`], the packings and clusters in file order, each
//! around everything placed so far.

use grit_mechanical::MechanicalSetup;
use grit_mechanical::setup::{Dimension, ParticleSpec, ThermalCoupling};

use crate::build::MAX_PARTICLES;
use crate::build::clusters::{ClusterError, place_clusters};
use crate::build::laminate::{LaminateError, place_laminate};
use crate::build::lattice::finite_lattice;
use crate::build::packing::{BoxError, PackingError, place_packing};
use crate::build::polygon::{PolygonError, place_polygon};

use super::error::SceneError;
use super::parse::{Loc, Parsed};
use super::resolve::{BlockPlan, Body, Ids, Resolved, too_many, v3};
use super::source::{BlockInfo, SceneSource};

/// Centres and radii of the particles of one block.
type Placed = (Vec<[f64; 3]>, Vec<f64>);

/// One block as built (a laminate makes one per part: fibre, matrix, base
/// fibre, base matrix).
pub(crate) struct Made<'r, 'p> {
    pub plan: &'r BlockPlan<'p>,
    pub ids: Ids,
    pub positions: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
}

/// The built scene: the blocks, the set-up and where each particle came from.
pub(crate) struct Built<'r, 'p> {
    pub blocks: Vec<Made<'r, 'p>>,
    pub setup: MechanicalSetup,
    pub source: SceneSource,
}

/// The blocks of a scene, one slot per block made (a laminate makes up to
/// four): the packings and clusters still empty.
pub(crate) struct Slots<'r, 'p>(Vec<(&'r BlockPlan<'p>, Option<Made<'r, 'p>>)>);

impl<'r, 'p> Slots<'r, 'p> {
    /// The blocks made so far.
    pub fn made(&self) -> impl Iterator<Item = &Made<'r, 'p>> {
        self.0.iter().filter_map(|(_, m)| m.as_ref())
    }
}

/// Makes the blocks of `r` whose positions depend on no other.
pub(crate) fn fixed<'r, 'p>(r: &'r Resolved<'p>) -> Result<Slots<'r, 'p>, SceneError> {
    let mut slots = Vec::with_capacity(r.blocks.len());
    for b in &r.blocks {
        slots.extend(fixed_block(b)?.into_iter().map(|m| (b, m)));
    }
    Ok(Slots(slots))
}

/// Makes the packings and clusters of `r`, in file order, each around
/// everything placed so far; then the set-up of the whole scene.
pub(crate) fn random<'r, 'p>(
    p: &Parsed,
    text: &str,
    r: &'r Resolved<'p>,
    Slots(mut slots): Slots<'r, 'p>,
) -> Result<Built<'r, 'p>, SceneError> {
    for k in 0..slots.len() {
        if slots[k].1.is_some() {
            continue;
        }
        let b = slots[k].0;
        let existing: Vec<([f64; 3], f64)> = slots
            .iter()
            .filter_map(|(_, m)| m.as_ref())
            .flat_map(|m| m.positions.iter().copied().zip(m.radii.iter().copied()))
            .collect();
        let (positions, radii) = random_block(b, r, &existing)?;
        slots[k].1 = Some(Made {
            plan: b,
            ids: b.ids,
            positions,
            radii,
        });
    }
    assemble(
        p,
        text,
        r,
        slots.into_iter().filter_map(|(_, m)| m).collect(),
    )
}

/// The particles of the built `blocks` with where each came from, and the set-up.
fn assemble<'r, 'p>(
    p: &Parsed,
    text: &str,
    r: &'r Resolved<'p>,
    blocks: Vec<Made<'r, 'p>>,
) -> Result<Built<'r, 'p>, SceneError> {
    let mut particles = Vec::new();
    let mut infos = Vec::with_capacity(blocks.len());
    for m in &blocks {
        let first = particles.len();
        for (i, (q, rad)) in m.positions.iter().zip(&m.radii).enumerate() {
            particles.push(ParticleSpec {
                position: v3(*q),
                velocity: v3(m.plan.velocities.get(i, [0.0; 3])),
                angular_velocity: v3(m.plan.angular_velocities.get(i, [0.0; 3])),
                radius: *rad,
                material: m.ids.material,
                group: m.ids.group,
                solid: m.ids.solid,
            });
        }
        infos.push(BlockInfo {
            kind: m.plan.kind,
            section: m.plan.sec.info.clone(),
            first,
            count: m.positions.len(),
        });
    }
    if particles.is_empty() {
        return Err(p.cx.err(1, "", "particles", "the scene has no particles"));
    }
    if particles.len() as u64 > MAX_PARTICLES {
        return Err(too_many(p));
    }
    let source = SceneSource {
        file_name: p.cx.file.clone(),
        text: text.to_string(),
        sections: r.infos.sections.clone(),
        materials: r.infos.materials.clone(),
        interactions: r.infos.interactions.clone(),
        groups: r.infos.groups.clone(),
        solids: r.infos.solids.clone(),
        thermal_materials: r.infos.thermal_materials.clone(),
        blocks: infos,
    };
    let setup = setup(r, particles);
    Ok(Built {
        blocks,
        setup,
        source,
    })
}

/// The particles of a block that depends on no other, in slots (a laminate
/// fills one per part it makes); None for a packing or clusters block.
fn fixed_block<'r, 'p>(b: &'r BlockPlan<'p>) -> Result<Vec<Option<Made<'r, 'p>>>, SceneError> {
    let one = |(positions, radii): Placed| {
        vec![Some(Made {
            plan: b,
            ids: b.ids,
            positions,
            radii,
        })]
    };
    Ok(match &b.body {
        Body::Explicit { positions, radii } => {
            let r: Vec<f64> = (0..positions.v.len()).map(|i| radii.get(i, 0.0)).collect();
            one((positions.v.clone(), r))
        }
        Body::Lattice {
            lattice,
            origin,
            count,
            radius,
            spacing,
            ..
        } => {
            let p = finite_lattice(*lattice, origin.v, count.v, *spacing)
                .map_err(|e| b.sec.err_at(&count.key, count.line, e.to_string()))?;
            let r = vec![*radius; p.len()];
            one((p, r))
        }
        Body::Laminate {
            spec,
            lower,
            upper,
            radius,
            base,
            parts,
        } => {
            let made = place_laminate(lower.v, upper.v, spec, *base).map_err(|e| {
                let (key, line) = match &e {
                    LaminateError::Thin { axis, .. } => (format!("upper[{axis}]"), upper.line),
                    LaminateError::TooMany => (upper.key.clone(), upper.line),
                    LaminateError::Empty { .. } => ("upper".into(), b.sec.key_line("upper")),
                };
                b.sec.err_at(&key, line, e.to_string())
            })?;
            made.into_iter()
                .enumerate()
                .filter(|(_, p)| !p.is_empty())
                .map(|(k, positions)| {
                    Some(Made {
                        plan: b,
                        ids: parts[k],
                        radii: vec![radius.v; positions.len()],
                        positions,
                    })
                })
                .collect()
        }
        Body::Polygon {
            vertices,
            radius,
            kind,
        } => {
            let p = place_polygon(&vertices.v, radius.v, *kind).map_err(|e| match e {
                PolygonError::TooMany => b.sec.err_at(&radius.key, radius.line, e.to_string()),
                _ => b.sec.err_at(&vertices.key, vertices.line, e.to_string()),
            })?;
            let r = vec![radius.v; p.len()];
            one((p, r))
        }
        Body::Packing { .. } | Body::Clusters { .. } => vec![None],
    })
}

/// Key and line of a refusal of the packing or clusters box.
fn box_key(e: &BoxError, upper: &Loc<[f64; 3]>) -> (String, usize) {
    match e {
        BoxError::Empty { axis, .. } => (format!("upper[{axis}]"), upper.line),
        BoxError::Infinite | BoxError::Straddles { .. } => (upper.key.clone(), upper.line),
    }
}

/// The particles of a packing or clusters block, around `existing`.
fn random_block(
    b: &BlockPlan,
    r: &Resolved,
    existing: &[([f64; 3], f64)],
) -> Result<Placed, SceneError> {
    let per = &r.domain.per;
    match &b.body {
        Body::Packing {
            plan,
            upper,
            target,
            ..
        } => place_packing(plan, per, existing).map_err(|e| {
            let (key, line) = match &e {
                PackingError::Box(e) => box_key(e, upper),
                PackingError::Narrow { .. } => (upper.key.clone(), upper.line),
                _ => target.clone(),
            };
            b.sec.err_at(&key, line, e.to_string())
        }),
        Body::Clusters {
            spec,
            upper,
            radius,
            count,
            ..
        } => {
            let p = place_clusters(spec, per, existing).map_err(|e| {
                let (key, line) = match &e {
                    ClusterError::Box(e) => box_key(e, upper),
                    ClusterError::LongerThanPeriod { .. } => (radius.key.clone(), radius.line),
                    ClusterError::Narrow { .. } => (upper.key.clone(), upper.line),
                    ClusterError::TooDense { .. } | ClusterError::Unreached { .. } => {
                        (count.key.clone(), count.line)
                    }
                };
                b.sec.err_at(&key, line, e.to_string())
            })?;
            let radii = vec![spec.radius; p.len()];
            Ok((p, radii))
        }
        _ => unreachable!("only packings and clusters are placed around others"),
    }
}

/// The solver's set-up of the built particles: the skin is the scene's
/// fraction × the mean radius.
fn setup(r: &Resolved, particles: Vec<ParticleSpec>) -> MechanicalSetup {
    let mean_radius = particles.iter().map(|p| p.radius).sum::<f64>() / particles.len() as f64;
    let d = &r.domain;
    MechanicalSetup {
        dimension: if d.two_d {
            Dimension::Two
        } else {
            Dimension::Three
        },
        periodic: d.periodic,
        box_lower: v3(d.box_lower),
        box_upper: v3(d.box_upper),
        gravity: v3(d.gravity),
        materials: r.materials.clone(),
        interactions: r.interactions.clone(),
        groups: r.groups.clone(),
        solids: r.solids.clone(),
        particles,
        time_step: r.time_step,
        impact_speed: r.impact_speed,
        background_damping: r.background_damping,
        loads: r.loads.clone(),
        stages: r.stage_specs.clone(),
        walls: r.walls.clone(),
        skin: r.skin_fraction * mean_radius,
        thermal: r
            .thermal
            .as_ref()
            .filter(|t| t.two_way() || !t.conduction_radius_factor.is_empty())
            .map(|t| ThermalCoupling {
                reference_temperature: t.initial_temperature,
                expansion: t.expansion.clone(),
                softening: t.softening.clone(),
                conduction_radius_factor: t.conduction_radius_factor.clone(),
            }),
    }
}
