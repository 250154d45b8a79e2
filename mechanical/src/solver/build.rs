//! Set-up: the solver of a [`MechanicalSetup`] — particles, groups, the
//! contact table, the critical step (with the impact speed a Hertz contact
//! needs), the neighbour list and the solid joints.

use super::parts::{PairOrder, RigidLink, ThermalState};
use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::bond::BondSet;
use crate::critical::{CriticalStep, critical_time_step};
use crate::domain::{Dimension, Domain};
use crate::energy::Dissipation;
use crate::error::SetupError;
use crate::group::Group;
use crate::joint_laws::LawTable;
use crate::models::bond::BondLaws;
use crate::models::contact::ContactTable;
use crate::models::spring::{ImpactSpeed, SceneScales};
use crate::neighbour::{GeometryOnly, NeighbourList};
use crate::orientation::Orientation;
use crate::particles::ParticleSet;
use crate::setup::{MechanicalSetup, Motion, TimeStep};
use crate::validate::{contact_table, positive, validate};
use nalgebra::UnitQuaternion;
use std::f64::consts::PI;

impl MechanicalSolver {
    pub fn new(setup: &MechanicalSetup) -> Result<Self, SetupError> {
        validate(setup)?;
        let domain = Domain {
            dimension: setup.dimension,
            periodic: setup.periodic,
            lower: setup.box_lower,
            upper: setup.box_upper,
        };
        let n = setup.particles.len();
        let mut groups = groups(setup);
        let p = particle_set(setup, &mut groups);
        let has_solids = setup.particles.iter().any(|s| s.solid.is_some());
        let table = contact_table(setup)?;
        let law_table = LawTable::new(&setup.solids);
        let bond_laws = if has_solids {
            law_table.bond_laws()?
        } else {
            BondLaws::default()
        };
        super::derived::check_particles(setup, &p)?;
        let critical = critical_step(setup, &p, &table, &bond_laws)?;
        let dt = time_step(setup.time_step, &critical)?;
        super::derived::check_steps(&critical, dt)?;
        let friction = table.any_friction();
        let loads = super::stages::all_loads(setup);
        let mut solver = MechanicalSolver {
            shifts: domain.image_shifts(),
            domain,
            particles: p,
            table,
            neighbours: NeighbourList::new(setup.skin),
            bonds: None,
            groups,
            solid_names: setup.solids.iter().map(|s| s.name.clone()).collect(),
            gravity: setup.gravity,
            friction,
            dt,
            critical,
            time: 0.0,
            steps: 0,
            non_finite: false,
            dissipated: Dissipation::default(),
            energies: Vec::new(),
            scratch: Vec::new(),
            scratch_vec: Vec::new(),
            sin_cos: Vec::new(),
            background_damping: setup.background_damping,
            load_share: vec![Vec3::zeros(); loads.len()],
            load_active: (0..loads.len()).map(|k| k < setup.loads.len()).collect(),
            loads,
            stage_plan: super::stages::StagePlan::new(setup),
            walls: setup
                .walls
                .iter()
                .map(|w| super::walls::Wall::new(w, n))
                .collect(),
            wall_sums: Vec::new(),
            load_work: 0.0,
            thermal: setup.thermal.as_ref().map(|spec| {
                let radii: Vec<f64> = setup.particles.iter().map(|s| s.radius).collect();
                Box::new(ThermalState {
                    spec: spec.clone(),
                    softening: spec
                        .softening
                        .iter()
                        .map(|l| l.as_ref().map(|l| l.normalised(spec.reference_temperature)))
                        .collect(),
                    base_radius: radii.clone(),
                    built_radius: radii,
                    growth: 0.0,
                    temperature: vec![spec.reference_temperature; n],
                    pending: vec![0.0; n],
                    pending_any: false,
                })
            }),
            pair_order: PairOrder::default(),
        };
        solver
            .neighbours
            .check_domain(&solver.domain, &solver.particles)?;
        solver.rebuild();
        // after the rebuild, which lists each group's members: a rigid group
        // moves at its velocity from the start (its kinetic energy is there
        // at t = 0, not added unbooked by the first kick)
        for g in &solver.groups {
            if g.is_rigid() {
                for &m in &g.members {
                    solver.particles.velocity[m as usize] = g.velocity;
                }
            }
        }
        let centres: Vec<Option<Vec3>> = setup.groups.iter().map(|g| g.centre).collect();
        solver.start_turning(&centres);
        if has_solids {
            let solid_of: Vec<Option<usize>> = solver
                .particles
                .id
                .iter()
                .map(|&id| setup.particles[id as usize].solid)
                .collect();
            let (mut bonds, links) = solver.make_bonds(setup, &solid_of, &law_table, bond_laws);
            solver.pair_order.rigid_links = links;
            if solver.thermal.is_some() {
                bonds.enable_thermal();
            }
            solver.neighbours.mark_joined(&bonds);
            solver.bonds = Some(bonds);
        }
        if !setup.stages.is_empty() {
            // the first stage's drivers, spins and loads are those of t = 0:
            // its forces are the ones the first step starts from (entering
            // it again at the run's start changes nothing)
            solver.enter_stage(Some(0), 0.0)?;
        }
        solver.compute_forces();
        // the forces at t = 0 start the first step; they dissipate nothing yet
        solver.dissipated = Dissipation::default();
        solver
            .particles
            .dissipated_total
            .iter_mut()
            .for_each(|d| *d = 0.0);
        Ok(solver)
    }

    /// Joints between neighbours of one solid closer than its tolerance, each
    /// with the law of its pair of materials (`LawTable::law_of`); the pairs
    /// of one rigid group get no joint but a rigid link (`PairOrder::rigid_links`).
    fn make_bonds(
        &self,
        setup: &MechanicalSetup,
        solid_of: &[Option<usize>],
        laws: &LawTable,
        bond_laws: BondLaws,
    ) -> (BondSet, Vec<RigidLink>) {
        let p = &self.particles;
        let r_max = p.radius.iter().cloned().fold(0.0, f64::max);
        let tol = setup.solids.iter().map(|s| s.tolerance).fold(0.0, f64::max);
        let mut search = NeighbourList::new((tol * r_max).max(1e-12 * r_max));
        // the search list sees every pair, rigid ones included; it is built on
        // a copy sorted into its own cells (its grid is finer than the main
        // list's, by which `p` is sorted), then mapped back
        let mut all_free = p.clone();
        all_free.free.iter_mut().for_each(|f| *f = true);
        let order = search.spatial_order(&self.domain, &all_free);
        all_free.permute(&order);
        search.build(&self.domain, &all_free, &GeometryOnly, &[], false);
        let mut pairs = Vec::new();
        let mut links = Vec::new();
        for k in 0..p.len() {
            let i = order[k] as usize;
            for e in &search.pairs[search.start[k] as usize..search.start[k + 1] as usize] {
                let j = order[e.j as usize] as usize;
                let (Some(si), Some(sj)) = (solid_of[i], solid_of[j]) else {
                    continue;
                };
                if si != sj {
                    continue;
                }
                let d = p.position[j] + self.shifts[e.shift as usize] - p.position[i];
                let gap = d.norm() - p.radius[i] - p.radius[j];
                if gap < setup.solids[si].tolerance * p.radius[i].min(p.radius[j]) {
                    let law = laws.law_of(si, p.material[i] as usize, p.material[j] as usize);
                    if !p.free[i] && !p.free[j] && p.group[i] == p.group[j] {
                        let (a, b) = (p.id[i], p.id[j]);
                        links.push(RigidLink {
                            ids: (a.min(b), a.max(b)),
                            law,
                        });
                    } else {
                        pairs.push((i as u32, j as u32, law));
                    }
                }
            }
        }
        let solid_index = solid_of
            .iter()
            .map(|s| s.map_or(u16::MAX, |s| s as u16))
            .collect();
        let mut bonds = BondSet::new(p, &self.domain, &pairs, bond_laws, solid_index);
        bonds.law_solid = laws.solid.clone();
        bonds.law_names = laws.names.clone();
        bonds.law_excludes_contact = laws
            .solid
            .iter()
            .map(|&s| !setup.solids[s as usize].contact_while_bonded)
            .collect();
        links.sort_unstable();
        links.dedup();
        (bonds, links)
    }
}

/// The groups, with the imposed velocity of the driven ones (a force-driven
/// group is free along its axis).
fn groups(setup: &MechanicalSetup) -> Vec<Group> {
    setup
        .groups
        .iter()
        .map(|g| {
            let mut group = Group::new(g.name.clone(), g.motion, g.ramp.clone());
            group.rotation = g.rotation;
            group.velocity = crate::group::initial_velocity(&g.motion, &g.ramp);
            group
        })
        .collect()
}

/// A particle's mass and moment of inertia from its material's density
/// (sphere: m = ρ 4/3 π R³, I = 2/5 m R²; disc: m = ρ π R², I = ½ m R²).
pub(super) fn mass_and_inertia(
    setup: &MechanicalSetup,
    s: &crate::setup::ParticleSpec,
) -> (f64, f64) {
    let rho = setup.materials[s.material].density;
    match setup.dimension {
        Dimension::Three => {
            let m = rho * 4.0 / 3.0 * PI * s.radius.powi(3);
            (m, 0.4 * m * s.radius * s.radius)
        }
        Dimension::Two => {
            let m = rho * PI * s.radius * s.radius;
            (m, 0.5 * m * s.radius * s.radius)
        }
    }
}

/// The particles in input order, with masses and inertias
/// ([`mass_and_inertia`]); adds each particle's mass to its group's.
fn particle_set(setup: &MechanicalSetup, groups: &mut [Group]) -> ParticleSet {
    let n = setup.particles.len();
    let mut p = ParticleSet::default();
    for (k, s) in setup.particles.iter().enumerate() {
        let (mass, inertia) = mass_and_inertia(setup, s);
        let free = !groups[s.group].is_rigid();
        p.id.push(k as u32);
        p.position.push(s.position);
        p.velocity.push(s.velocity);
        p.angular_velocity.push(if free {
            s.angular_velocity
        } else {
            Vec3::zeros()
        });
        p.radius.push(s.radius);
        p.mass.push(mass);
        p.inv_mass.push(1.0 / mass);
        p.inv_inertia.push(1.0 / inertia);
        p.material.push(s.material as u16);
        p.group.push(s.group as u16);
        p.free.push(free);
        groups[s.group].mass += mass;
    }
    p.force = vec![Vec3::zeros(); n];
    p.torque = vec![Vec3::zeros(); n];
    p.dissipated = vec![0.0; n];
    p.dissipated_total = vec![0.0; n];
    let has_solids = setup.particles.iter().any(|s| s.solid.is_some());
    p.orientation = match (has_solids, setup.dimension) {
        (false, _) => Orientation::Untracked,
        (true, Dimension::Two) => Orientation::Planar(vec![0.0; n]),
        (true, Dimension::Three) => Orientation::Spatial(vec![UnitQuaternion::identity(); n]),
    };
    p
}

/// The critical step of the contact model's springs on every pair of
/// materials and of the bond laws' springs, for the lightest free particle
/// and, for a law whose stiffness grows with the overlap, the largest free
/// one (of all particles if none is free): a pair of free particles has
/// m* ≥ m_min/2 and R* ≤ R_max/2, a free particle against a rigid one
/// m* = m_free and R* < R_free, which bound its frequency from above too.
fn critical_step(
    setup: &MechanicalSetup,
    p: &ParticleSet,
    table: &ContactTable,
    bond_laws: &BondLaws,
) -> Result<CriticalStep, SetupError> {
    let lightest = p
        .mass
        .iter()
        .zip(&p.free)
        .filter(|(_, f)| **f)
        .map(|(m, _)| *m)
        .fold(f64::INFINITY, f64::min);
    let lightest = if lightest.is_finite() {
        lightest
    } else {
        p.mass.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let any_free = p.free.iter().any(|&f| f);
    let largest = p
        .radius
        .iter()
        .zip(&p.free)
        .filter(|(_, f)| **f || !any_free)
        .map(|(r, _)| *r)
        .fold(0.0, f64::max);
    let scales = SceneScales {
        pair_mass: 0.5 * lightest,
        pair_radius: 0.5 * largest,
        speed: impact_speed(setup),
    };
    Ok(critical_time_step(
        &table.springs(&scales)?,
        &bond_laws.springs(),
        lightest,
        setup.dimension,
    ))
}

/// Δt from the scene's step: a fraction of Δt_c in (0, 1], or an absolute
/// step refused above Δt_c.
fn time_step(step: TimeStep, critical: &CriticalStep) -> Result<f64, SetupError> {
    match step {
        TimeStep::Fraction(f) => {
            if !(f > 0.0 && f <= 1.0) {
                return Err(SetupError::invalid(
                    "time.step_fraction",
                    format!("must be in (0, 1], got {f}"),
                ));
            }
            Ok(f * critical.step)
        }
        TimeStep::Absolute(dt) => {
            positive("time.step".into(), dt)?;
            if dt > critical.step {
                return Err(SetupError::StepAboveCritical {
                    step: dt,
                    critical: critical.step,
                    reason: critical.reason.clone(),
                });
            }
            Ok(dt)
        }
    }
}

/// The largest relative speed of two particles the set-up foresees: the
/// scene's `impact_speed` if it gives one; else the sum of the two largest
/// speeds among the free particles' initial velocities and the driven groups'
/// imposed velocities, plus, under gravity g, the speed √(2|g|H) of a fall
/// through the particles' extent H along g. What drivers or contacts add later
/// (an imposed force, a packing's own motion) is not foreseen.
pub(super) fn impact_speed(setup: &MechanicalSetup) -> ImpactSpeed {
    if let Some(v) = setup.impact_speed {
        return ImpactSpeed {
            value: v,
            source: "time.impact_speed".into(),
        };
    }
    let mut top = [0.0f64; 2];
    let mut push = |s: f64| {
        if s > top[0] {
            top = [s, top[0]];
        } else if s > top[1] {
            top[1] = s;
        }
    };
    // the scene's drivers and every stage's (one Δt for the whole run)
    let stage_drivers = setup
        .stages
        .iter()
        .flat_map(|s| s.drivers.iter().chain(&s.walls));
    let drivers = setup
        .groups
        .iter()
        .map(|g| (g.motion, &g.ramp))
        .chain(stage_drivers.map(|d| (d.motion, &d.ramp)))
        .chain(setup.walls.iter().map(|w| (w.motion, &w.ramp)));
    for (motion, ramp) in drivers {
        match motion {
            Motion::Velocity(v) => push(v.norm() * ramp.peak()),
            Motion::Force { velocity: v, .. } => push(v.norm()),
            Motion::Servo {
                velocity: v,
                max_speed,
                ..
            } => push(v.norm() + max_speed),
            Motion::Free | Motion::Fixed => {}
        }
    }
    for s in &setup.particles {
        if setup.groups[s.group].motion == Motion::Free {
            push(s.velocity.norm());
        }
    }
    // a turning group's members: |ω| times their distance from its centre
    for (k, g) in setup.groups.iter().enumerate() {
        let w = match g.rotation {
            crate::setup::Rotation::None => continue,
            crate::setup::Rotation::Imposed(w) => w.norm() * g.ramp.peak(),
            crate::setup::Rotation::Free(w) => w.norm(),
        };
        let members = setup.particles.iter().filter(|s| s.group == k);
        let centre = g.centre.unwrap_or_else(|| {
            super::turning::centre_of_mass(
                members
                    .clone()
                    .map(|s| (s.position, mass_and_inertia(setup, s).0)),
            )
        });
        let reach = members
            .map(|s| (s.position - centre).norm() + s.radius)
            .fold(0.0, f64::max);
        push(w * reach);
    }
    let moving = top[0] + top[1];
    let mut source = format!("initial and driver speeds {:e} + {:e}", top[0], top[1]);
    let g = setup.gravity.norm();
    if g == 0.0 {
        return ImpactSpeed {
            value: moving,
            source,
        };
    }
    let along = |x: &Vec3| x.dot(&setup.gravity) / g;
    let (lo, hi) = setup
        .particles
        .iter()
        .map(|s| along(&s.position))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
            (lo.min(h), hi.max(h))
        });
    let fall = (2.0 * g * (hi - lo)).sqrt();
    source.push_str(&format!(
        " and a fall √(2|g|H) = {fall:e} through H = {:e}",
        hi - lo
    ));
    ImpactSpeed {
        value: moving + fall,
        source,
    }
}
