//! The mechanical pipeline: per step, half kick → drift → (rebuild the
//! neighbour list if needed) → contact and bond forces → gather → half kick.
//!
//! Between steps, [`MechanicalSolver::set_temperatures`] lets temperatures act
//! on a scene with thermal coupling, and [`MechanicalSolver::conduction_pairs`]
//! hands out the conduction geometry (docs/coupling.md).

use crate::Vec3;
use crate::bond::BondSet;
use crate::contact::{CoulombSpring, Frictionless, LinearNormal};
use crate::critical::{CriticalStep, critical_time_step};
use crate::domain::Domain;
use crate::energy::{Dissipation, Energies};
use crate::error::SetupError;
use crate::forces::{ChunkEnergies, ContactContext, contact_forces, gather};
use crate::group::Group;
use crate::integrator::{impose_group_velocity, kick_and_drift, kick_free};
use crate::joint_laws::LawTable;
use crate::material::PairTable;
use crate::neighbour::NeighbourList;
use crate::orientation::Orientation;
use crate::parallel;
use crate::particles::ParticleSet;
use crate::setup::{Dimension, MechanicalSetup, ThermalCoupling, TimeStep};
use crate::validate::{positive, validate};
use nalgebra::UnitQuaternion;
use rayon::prelude::*;
use std::f64::consts::PI;

/// One touching pair, as [`MechanicalSolver::contacts`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    pub i: usize,
    pub j: usize,
    pub overlap: f64,
    pub dissipated: f64,
}

/// The conduction pair list of docs/coupling.md "The pair list": every
/// neighbour-list pair and every intact joint, once each, sorted by
/// (id_i, id_j) with id_i < id_j (ids from 0, the input order).
///
/// A joint: `radius` = r_b = min(R_i, R_j), `length` = L_b = |x_j − x_i|.
/// A contact (touching or not): `radius` = a = √(R* δ), R* = R_i R_j/(R_i + R_j),
/// δ = R_i + R_j − |x_j − x_i| (minimum image), a = 0 when δ ≤ 0; `length` = 0.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConductionPairs {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub radius: Vec<f64>,
    pub length: Vec<f64>,
}

impl ConductionPairs {
    pub fn len(&self) -> usize {
        self.i.len()
    }

    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Whether pair k is a solid joint (its length is > 0).
    pub fn is_bond(&self, k: usize) -> bool {
        self.length[k] > 0.0
    }
}

/// One pair of the conduction list: particle indices, image shift, kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct PairKey {
    /// (id_i, id_j) with id_i < id_j, then 0 for a joint and 1 for a contact,
    /// so that a joint sorts before the contact of the same pair.
    ids: (u32, u32),
    kind: u8,
    i: u32,
    j: u32,
    shift: u8,
}

/// Sorted order of the conduction pairs, valid until the neighbour list is
/// rebuilt or a joint breaks.
#[derive(Debug, Default)]
struct PairOrder {
    /// (neighbour builds, broken joints) when `keys` was sorted.
    built: Option<(u64, u64)>,
    keys: Vec<PairKey>,
}

/// What a scene with thermal coupling keeps (per-particle arrays by id).
#[derive(Debug)]
struct ThermalState {
    spec: ThermalCoupling,
    /// R⁰ by id: radii at T_ref.
    base_radius: Vec<f64>,
    /// Radii at the last neighbour build, by id.
    built_radius: Vec<f64>,
    /// max over particles of (R − R at the last build)⁺.
    growth: f64,
    /// Temperatures last set, by id (T_ref at set-up).
    temperature: Vec<f64>,
    /// Energy released by softening, by particle index, added to `dissipated`
    /// at the next step.
    pending: Vec<f64>,
    pending_any: bool,
}

/// What a group carries between steps (its driver is configuration).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct GroupState {
    members: Vec<u32>,
    mass: f64,
    velocity: Vec3,
    force: Vec3,
    driver_work: f64,
    displacement: Vec3,
}

/// What the thermal coupling carries between steps (its spec is configuration).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct ThermalDynamic {
    base_radius: Vec<f64>,
    built_radius: Vec<f64>,
    growth: f64,
    temperature: Vec<f64>,
    pending: Vec<f64>,
    pending_any: bool,
}

/// The whole dynamic state of a [`MechanicalSolver`]: everything a step
/// changes, in the current storage order (particles, orientations, the
/// neighbour list with its tangential spring history, the reference positions
/// and cell grid of the last rebuild, joints with their broken state, the
/// groups' motion, time, steps, the dissipation ledger, the energies of the
/// last force computation, the thermal coupling's radii and temperatures).
/// The configuration (laws, drivers, tables) is rebuilt from the setup; a
/// solver built from the same setup and given this state steps on bit for
/// bit as the one it was taken from. Only the sorted conduction pair order
/// is left out: it is a cache, sorted again (to the same order) on demand.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MechanicalState {
    particles: ParticleSet,
    neighbours: NeighbourList,
    bonds: Option<BondSet>,
    groups: Vec<GroupState>,
    time: f64,
    steps: u64,
    non_finite: bool,
    dissipated: Dissipation,
    energies: Vec<ChunkEnergies>,
    thermal: Option<ThermalDynamic>,
}

/// Discrete element solver of one scene.
#[derive(Debug)]
pub struct MechanicalSolver {
    domain: Domain,
    particles: ParticleSet,
    table: PairTable,
    neighbours: NeighbourList,
    bonds: Option<BondSet>,
    groups: Vec<Group>,
    solid_names: Vec<String>,
    gravity: Vec3,
    friction: bool,
    dt: f64,
    critical: CriticalStep,
    time: f64,
    steps: u64,
    /// Set once a position went NaN or infinite.
    non_finite: bool,
    dissipated: Dissipation,
    /// Energy terms of the last step per force-loop chunk.
    energies: Vec<ChunkEnergies>,
    shifts: [Vec3; 27],
    scratch: Vec<f64>,
    scratch_vec: Vec<Vec3>,
    thermal: Option<Box<ThermalState>>,
    pair_order: PairOrder,
}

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
        let mut groups: Vec<Group> = setup
            .groups
            .iter()
            .map(|g| Group::new(g.name.clone(), g.motion))
            .collect();
        let mut p = ParticleSet::default();
        for (k, s) in setup.particles.iter().enumerate() {
            let rho = setup.materials[s.material].density;
            let (mass, inertia) = match setup.dimension {
                Dimension::Three => {
                    let m = rho * 4.0 / 3.0 * PI * s.radius.powi(3);
                    (m, 0.4 * m * s.radius * s.radius)
                }
                Dimension::Two => {
                    let m = rho * PI * s.radius * s.radius;
                    (m, 0.5 * m * s.radius * s.radius)
                }
            };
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
        for (g, spec) in groups.iter_mut().zip(&setup.groups) {
            if let crate::setup::Motion::Velocity(v) = spec.motion {
                g.velocity = v;
            }
            if let crate::setup::Motion::Force { velocity, axis, .. } = spec.motion {
                g.velocity = velocity;
                g.velocity[axis] = 0.0;
            }
        }
        let table = PairTable::new(&setup.materials, &setup.interactions);
        let law_table = LawTable::new(&setup.solids);
        let bond_laws = &law_table.laws;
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
        let critical = critical_time_step(
            &table,
            if has_solids { bond_laws } else { &[] },
            lightest,
            setup.dimension,
        );
        let dt = match setup.time_step {
            TimeStep::Fraction(f) => {
                if !(f > 0.0 && f <= 1.0) {
                    return Err(SetupError::invalid(
                        "time.step_fraction",
                        format!("must be in (0, 1], got {f}"),
                    ));
                }
                f * critical.step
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
                dt
            }
        };
        let friction = table.any_friction();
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
            thermal: setup.thermal.as_ref().map(|spec| {
                let radii: Vec<f64> = setup.particles.iter().map(|s| s.radius).collect();
                Box::new(ThermalState {
                    spec: spec.clone(),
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
        if has_solids {
            let solid_of: Vec<Option<usize>> = solver
                .particles
                .id
                .iter()
                .map(|&id| setup.particles[id as usize].solid)
                .collect();
            let mut bonds = solver.make_bonds(setup, &solid_of, &law_table);
            if solver.thermal.is_some() {
                bonds.enable_thermal();
            }
            solver.bonds = Some(bonds);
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
    /// with the law of its pair of materials (`LawTable::law_of`).
    fn make_bonds(
        &self,
        setup: &MechanicalSetup,
        solid_of: &[Option<usize>],
        laws: &LawTable,
    ) -> BondSet {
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
        search.build(&self.domain, &all_free, &self.table, &[], false);
        let mut pairs = Vec::new();
        for k in 0..p.len() {
            let i = order[k] as usize;
            for e in &search.pairs[search.start[k] as usize..search.start[k + 1] as usize] {
                let j = order[e.j as usize] as usize;
                let (Some(si), Some(sj)) = (solid_of[i], solid_of[j]) else {
                    continue;
                };
                if si != sj || (!p.free[i] && !p.free[j] && p.group[i] == p.group[j]) {
                    continue;
                }
                let d = p.position[j] + self.shifts[e.shift as usize] - p.position[i];
                let gap = d.norm() - p.radius[i] - p.radius[j];
                if gap < setup.solids[si].tolerance * p.radius[i].min(p.radius[j]) {
                    let law = laws.law_of(si, p.material[i] as usize, p.material[j] as usize);
                    pairs.push((i as u32, j as u32, law));
                }
            }
        }
        let solid_index = solid_of
            .iter()
            .map(|s| s.map_or(u16::MAX, |s| s as u16))
            .collect();
        let mut bonds = BondSet::new(p, &self.domain, &pairs, laws.laws.clone(), solid_index);
        bonds.law_solid = laws.solid.clone();
        bonds.law_names = laws.names.clone();
        bonds
    }

    /// Wraps positions, sorts particles into cell order and rebuilds the pair list.
    fn rebuild(&mut self) {
        for x in &mut self.particles.position {
            self.domain.wrap(x);
        }
        let carried = self.neighbours.carry_history(&self.particles);
        let order = self.neighbours.spatial_order(&self.domain, &self.particles);
        let identity = order.iter().enumerate().all(|(k, &o)| k as u32 == o);
        if !identity {
            self.particles.permute(&order);
            if let Some(t) = &mut self.thermal
                && t.pending_any
            {
                t.pending = order.iter().map(|&o| t.pending[o as usize]).collect();
            }
            let mut new_index = vec![0u32; order.len()];
            for (k, &o) in order.iter().enumerate() {
                new_index[o as usize] = k as u32;
            }
            if let Some(b) = &mut self.bonds {
                b.permute_particles(&order, &new_index, &self.domain, &self.particles);
            }
        } else if let Some(b) = &mut self.bonds {
            b.refresh_shifts(&self.domain, &self.particles);
        }
        for g in &mut self.groups {
            g.members.clear();
        }
        for (i, &g) in self.particles.group.iter().enumerate() {
            self.groups[g as usize].members.push(i as u32);
        }
        self.neighbours.build(
            &self.domain,
            &self.particles,
            &self.table,
            &carried,
            self.friction,
        );
        self.energies
            .resize(self.neighbours.chunk_particles.len() - 1, Vec3::zeros());
        if let Some(t) = &mut self.thermal {
            for (&id, &r) in self.particles.id.iter().zip(&self.particles.radius) {
                t.built_radius[id as usize] = r;
            }
            t.growth = 0.0;
        }
    }

    fn compute_forces(&mut self) {
        let (p, nl, e) = (
            &mut self.particles,
            &mut self.neighbours,
            &mut self.energies,
        );
        let (table, shifts, dt) = (&self.table, &self.shifts, self.dt);
        if self.friction {
            let cx = ContactContext {
                normal_law: &LinearNormal,
                tangential_law: &CoulombSpring,
                table,
                shifts,
                dt,
            };
            contact_forces(&cx, p, nl, e);
        } else {
            let cx = ContactContext {
                normal_law: &LinearNormal,
                tangential_law: &Frictionless,
                table,
                shifts,
                dt,
            };
            contact_forces(&cx, p, nl, e);
        }
        if let Some(b) = &mut self.bonds {
            b.compute(&self.particles, &self.shifts, self.dt);
        }
        gather(&mut self.particles, &self.neighbours, self.bonds.as_mut());
        for g in self.groups.iter_mut().filter(|g| g.is_rigid()) {
            g.force = g
                .members
                .iter()
                .fold(Vec3::zeros(), |a, &m| a + self.particles.force[m as usize]);
        }
        let lost = self.energies.iter().fold(Vec3::zeros(), |a, b| a + b);
        self.dissipated.contact_damping += lost.y;
        self.dissipated.friction += lost.z;
        if let Some(b) = &mut self.bonds {
            let slots = &b.slots;
            let bl = parallel::sum_vec(slots.len(), &mut self.scratch_vec, |k| {
                let s = &slots[k];
                Vec3::new(s.dissipated - s.released, s.released, s.broke as u8 as f64)
            });
            self.dissipated.bond_damping += bl.x;
            self.dissipated.rupture += bl.y;
            b.broken += bl.z as u64;
        }
    }

    /// Half kick of the rigid groups through their drivers.
    fn kick_groups(&mut self) {
        for g in self.groups.iter_mut().filter(|g| g.is_rigid()) {
            g.kick(&self.gravity, 0.5 * self.dt);
            impose_group_velocity(&mut self.particles, g);
        }
    }

    /// Advances one step of Δt.
    pub fn step(&mut self) {
        self.kick_groups();
        let (reference, limit2) = match &self.thermal {
            None => self.neighbours.rebuild_check(),
            Some(t) => self.neighbours.rebuild_check_grown(t.growth),
        };
        let moved = kick_and_drift(
            &mut self.particles,
            &self.gravity,
            self.dt,
            reference,
            limit2,
        );
        self.particles
            .orientation
            .advance(&self.particles.angular_velocity, self.dt);
        for g in self.groups.iter_mut().filter(|g| g.is_rigid()) {
            g.displacement += g.velocity * self.dt;
        }
        self.time += self.dt;
        self.steps += 1;
        // a non-finite state is left as it is for the caller to report
        // (`went_non_finite`); rebuilding cells around it would be meaningless
        self.non_finite |= moved.non_finite;
        if moved.beyond && !self.non_finite {
            self.rebuild();
        }
        self.compute_forces();
        if let Some(t) = &mut self.thermal
            && t.pending_any
        {
            // softening released at the start of this step counts in its dissipation
            for (d, p) in self.particles.dissipated.iter_mut().zip(&mut t.pending) {
                *d += *p;
                *p = 0.0;
            }
            t.pending_any = false;
        }
        kick_free(&mut self.particles, &self.gravity, 0.5 * self.dt);
        self.kick_groups();
    }

    /// A copy of the dynamic state (see [`MechanicalState`]).
    pub fn state(&self) -> MechanicalState {
        MechanicalState {
            particles: self.particles.clone(),
            neighbours: self.neighbours.clone(),
            bonds: self.bonds.clone(),
            groups: self
                .groups
                .iter()
                .map(|g| GroupState {
                    members: g.members.clone(),
                    mass: g.mass,
                    velocity: g.velocity,
                    force: g.force,
                    driver_work: g.driver_work,
                    displacement: g.displacement,
                })
                .collect(),
            time: self.time,
            steps: self.steps,
            non_finite: self.non_finite,
            dissipated: self.dissipated,
            energies: self.energies.clone(),
            thermal: self.thermal.as_ref().map(|t| ThermalDynamic {
                base_radius: t.base_radius.clone(),
                built_radius: t.built_radius.clone(),
                growth: t.growth,
                temperature: t.temperature.clone(),
                pending: t.pending.clone(),
                pending_any: t.pending_any,
            }),
        }
    }

    /// Returns to `state`, taken from a solver built from the same setup.
    /// Refuses, changing nothing, a state whose sizes do not fit this solver
    /// (particles, joints, groups, thermal coupling, neighbour arrays).
    pub fn restore(&mut self, state: MechanicalState) -> Result<(), String> {
        let n = self.particles.len();
        let p = &state.particles;
        let lengths = [
            p.id.len(),
            p.position.len(),
            p.velocity.len(),
            p.angular_velocity.len(),
            p.force.len(),
            p.torque.len(),
            p.radius.len(),
            p.mass.len(),
            p.inv_mass.len(),
            p.inv_inertia.len(),
            p.material.len(),
            p.group.len(),
            p.free.len(),
            p.dissipated.len(),
            p.dissipated_total.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "the state is of another scene: its particle arrays are not all {n} long"
            ));
        }
        let mut seen = vec![false; n];
        for &id in &p.id {
            match seen.get_mut(id as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err("the state's particle ids are not 0..N once each".into()),
            }
        }
        let orientation_ok = match (&self.particles.orientation, &p.orientation) {
            (Orientation::Untracked, Orientation::Untracked) => true,
            (Orientation::Planar(_), Orientation::Planar(t)) => t.len() == n,
            (Orientation::Spatial(_), Orientation::Spatial(q)) => q.len() == n,
            _ => false,
        };
        if !orientation_ok
            || p.group.iter().any(|&g| g as usize >= self.groups.len())
            || p.material
                .iter()
                .any(|&m| m as usize >= self.table.materials())
        {
            return Err("the state is of another scene (orientations, groups or materials)".into());
        }
        let nl = &state.neighbours;
        let pairs = nl.pairs.len();
        if nl.start.len() != n + 1
            || nl.start.first() != Some(&0)
            || nl.start.last().map(|&s| s as usize) != Some(pairs)
            || nl.start.windows(2).any(|w| w[0] > w[1])
            || nl.pairs.iter().any(|e| {
                e.j as usize >= n
                    || e.shift >= 27
                    || e.params as usize >= self.table.materials().pow(2)
            })
            || nl.slots.len() != pairs
            || nl.dissipated.len() != pairs
            || !(nl.history.is_empty() || nl.history.len() == pairs)
            || nl.chunk_particles.len() < 2
            || state.energies.len() != nl.chunk_particles.len() - 1
            || nl.skin.to_bits() != self.neighbours.skin.to_bits()
        {
            return Err("the state's neighbour list does not fit this scene".into());
        }
        let bonds_ok = match (&self.bonds, &state.bonds) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                b.len() == a.len()
                    && b.j.len() == a.len()
                    && b.intact.len() == a.len()
                    && b.slots.len() == a.len()
                    && b.count.len() == n
                    && b.i.iter().chain(&b.j).all(|&i| (i as usize) < n)
                    && b.thermal.is_some() == a.thermal.is_some()
                    && b.law.iter().all(|&l| (l as usize) < b.laws.len())
            }
            _ => false,
        };
        if !bonds_ok {
            return Err("the state's solid joints do not fit this scene".into());
        }
        if state.groups.len() != self.groups.len()
            || state
                .groups
                .iter()
                .any(|g| g.members.iter().any(|&m| m as usize >= n))
        {
            return Err("the state's groups do not fit this scene".into());
        }
        let thermal_ok = match (&self.thermal, &state.thermal) {
            (None, None) => true,
            (Some(_), Some(t)) => [
                t.base_radius.len(),
                t.built_radius.len(),
                t.temperature.len(),
                t.pending.len(),
            ]
            .iter()
            .all(|&l| l == n),
            _ => false,
        };
        if !thermal_ok {
            return Err("the state's thermal coupling does not fit this scene".into());
        }
        let MechanicalState {
            particles,
            neighbours,
            bonds,
            groups,
            time,
            steps,
            non_finite,
            dissipated,
            energies,
            thermal,
        } = state;
        self.particles = particles;
        self.neighbours = neighbours;
        self.bonds = bonds;
        for (g, s) in self.groups.iter_mut().zip(groups) {
            g.members = s.members;
            g.mass = s.mass;
            g.velocity = s.velocity;
            g.force = s.force;
            g.driver_work = s.driver_work;
            g.displacement = s.displacement;
        }
        self.time = time;
        self.steps = steps;
        self.non_finite = non_finite;
        self.dissipated = dissipated;
        self.energies = energies;
        if let (Some(t), Some(s)) = (&mut self.thermal, thermal) {
            t.base_radius = s.base_radius;
            t.built_radius = s.built_radius;
            t.growth = s.growth;
            t.temperature = s.temperature;
            t.pending = s.pending;
            t.pending_any = s.pending_any;
        }
        self.pair_order = PairOrder::default();
        Ok(())
    }

    /// The thermal coupling of the scene, if any.
    pub fn thermal(&self) -> Option<&ThermalCoupling> {
        self.thermal.as_ref().map(|t| &t.spec)
    }

    /// Temperatures last set, by id (T_ref until set); `None` without thermal coupling.
    pub fn temperatures(&self) -> Option<&[f64]> {
        self.thermal.as_ref().map(|t| &t.temperature[..])
    }

    /// Radii at T_ref, R⁰, by id; `None` without thermal coupling.
    pub fn reference_radii(&self) -> Option<&[f64]> {
        self.thermal.as_ref().map(|t| &t.base_radius[..])
    }

    /// Lets the temperatures `t_by_id` (K, by id) act on a scene with thermal
    /// coupling, until the next call:
    ///
    /// - radii R_i = R_i⁰ (1 + β_m (T_i − T_ref)), masses and inertias unchanged;
    /// - joints: grips and rest gap scaled with the radii (see
    ///   [`crate::bond::JointThermal`]), and K, k and the rupture forces × s,
    ///   s = clamp((T_soft − T̄)/(T_soft − T_ref), 0, 1), T̄ = ½(T_i + T_j); the
    ///   damping coefficient keeps its set-up value. A joint whose s reaches 0
    ///   breaks (counted in [`Self::broken_bonds`]).
    ///
    /// The elastic energy E a joint holds scales with s; the loss E (1 − s₁/s₀)
    /// (negative on cooling) is booked as rupture dissipation, half to each end,
    /// in `dissipated_total` now and in `dissipated` of the next step. The work
    /// of the radius change on the springs is not booked: it shows in the
    /// elastic energy from the next force computation on.
    ///
    /// The forces of the last step are kept for the next half kick. The
    /// neighbour list is rebuilt once displacement + radius growth since the
    /// last build exceeds skin / 2. Nothing is changed when the call fails:
    /// no thermal coupling, a length other than N, a non-finite temperature, a
    /// radius that would not be positive, or radii too large for a periodic box.
    /// Cost O(N + joints), no allocation.
    pub fn set_temperatures(&mut self, t_by_id: &[f64]) -> Result<(), SetupError> {
        let Some(th) = &mut self.thermal else {
            return Err(SetupError::invalid(
                "thermal",
                "the scene has no thermal coupling: temperatures do not act on the mechanics",
            ));
        };
        let n = self.particles.len();
        if t_by_id.len() != n {
            return Err(SetupError::invalid(
                "temperature",
                format!("{n} particles but {} temperatures", t_by_id.len()),
            ));
        }
        let t_ref = th.spec.reference_temperature;
        let beta = &th.spec.expansion;
        let material = &self.particles.material;
        let ids = &self.particles.id;
        let base = &th.base_radius;
        let factor =
            |i: usize| 1.0 + beta[material[i] as usize] * (t_by_id[ids[i] as usize] - t_ref);
        // refuse before changing anything: the smallest offending id
        let bad = (0..n)
            .into_par_iter()
            .filter(|&i| {
                let t = t_by_id[ids[i] as usize];
                !(t.is_finite() && factor(i) > 0.0)
            })
            .map(|i| ids[i])
            .min();
        if let Some(id) = bad {
            let t = t_by_id[id as usize];
            return Err(SetupError::invalid(
                format!("temperature[{id}]"),
                if t.is_finite() {
                    format!(
                        "T = {t} K gives a radius ≤ 0 (1 + β (T − T_ref) ≤ 0, T_ref = {t_ref} K)"
                    )
                } else {
                    format!("must be finite, got {t}")
                },
            ));
        }
        let r_max = (0..n)
            .into_par_iter()
            .map(|i| base[ids[i] as usize] * factor(i))
            .reduce(|| 0.0, f64::max);
        self.neighbours.check_domain_for(&self.domain, r_max)?;
        let built = &th.built_radius;
        th.growth = self
            .particles
            .radius
            .par_iter_mut()
            .enumerate()
            .map(|(i, r)| {
                let id = ids[i] as usize;
                *r = base[id] * factor(i);
                *r - built[id]
            })
            .reduce(|| 0.0, f64::max);
        th.temperature.copy_from_slice(t_by_id);
        if let Some(b) = &mut self.bonds {
            let temperature = |i: usize| t_by_id[ids[i] as usize];
            let softened = b.apply_temperatures(
                factor,
                temperature,
                t_ref,
                &th.spec.softening,
                &mut th.pending,
                &mut self.particles.dissipated_total,
                &mut self.scratch,
            );
            th.pending_any |= softened.changed > 0;
            self.dissipated.rupture += softened.released;
        }
        Ok(())
    }

    /// Fills `out` with the conduction pair list of the current state (see
    /// [`ConductionPairs`]); periodic pairs use the image shift of the
    /// neighbour list (joints: their own minimum-image shift). The sorted order
    /// is kept until the neighbour list is rebuilt or a joint breaks, so a call
    /// in between costs O(pairs) without sorting or allocating (`out` is reused).
    /// The result does not depend on the thread count.
    pub fn conduction_pairs(&mut self, out: &mut ConductionPairs) {
        let key = (self.neighbours.builds, self.broken_bonds());
        if self.pair_order.built != Some(key) {
            self.sort_pairs();
            self.pair_order.built = Some(key);
        }
        let keys = &self.pair_order.keys;
        let m = keys.len();
        out.i.clear();
        out.i.extend(keys.iter().map(|k| k.ids.0));
        out.j.clear();
        out.j.extend(keys.iter().map(|k| k.ids.1));
        out.radius.resize(m, 0.0);
        out.length.resize(m, 0.0);
        let (p, shifts) = (&self.particles, &self.shifts);
        out.radius
            .par_iter_mut()
            .zip(out.length.par_iter_mut())
            .zip(keys.par_iter())
            .for_each(|((radius, length), k)| {
                let (i, j) = (k.i as usize, k.j as usize);
                let d = (p.position[j] + shifts[k.shift as usize] - p.position[i]).norm();
                let (ri, rj) = (p.radius[i], p.radius[j]);
                if k.kind == 0 {
                    *radius = ri.min(rj);
                    *length = d;
                } else {
                    let overlap = ri + rj - d;
                    *radius = if overlap > 0.0 {
                        (ri * rj / (ri + rj) * overlap).sqrt()
                    } else {
                        0.0
                    };
                    *length = 0.0;
                }
            });
    }

    /// Sorts the neighbour pairs and intact joints by (id_i, id_j), a joint
    /// replacing the neighbour entry of the same pair.
    fn sort_pairs(&mut self) {
        let (p, nl) = (&self.particles, &self.neighbours);
        let keys = &mut self.pair_order.keys;
        keys.clear();
        let ordered = |a: u32, b: u32| {
            let (x, y) = (p.id[a as usize], p.id[b as usize]);
            (x.min(y), x.max(y))
        };
        if let Some(b) = &self.bonds {
            for k in (0..b.len()).filter(|&k| b.intact[k]) {
                keys.push(PairKey {
                    ids: ordered(b.i[k], b.j[k]),
                    kind: 0,
                    i: b.i[k],
                    j: b.j[k],
                    shift: b.shift[k],
                });
            }
        }
        for i in 0..p.len() {
            for e in &nl.pairs[nl.start[i] as usize..nl.start[i + 1] as usize] {
                keys.push(PairKey {
                    ids: ordered(i as u32, e.j),
                    kind: 1,
                    i: i as u32,
                    j: e.j,
                    shift: e.shift,
                });
            }
        }
        // keys are unique (kind included): the order is the same for any thread count
        keys.par_sort_unstable();
        keys.dedup_by_key(|k| k.ids);
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether a position has gone NaN or infinite (checked at every drift).
    pub fn went_non_finite(&self) -> bool {
        self.non_finite
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    pub fn time_step(&self) -> f64 {
        self.dt
    }
    pub fn critical_step(&self) -> &CriticalStep {
        &self.critical
    }
    pub fn particles(&self) -> &ParticleSet {
        &self.particles
    }
    pub fn domain(&self) -> &Domain {
        &self.domain
    }
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }
    pub fn bonds(&self) -> Option<&BondSet> {
        self.bonds.as_ref()
    }
    pub fn neighbours(&self) -> &NeighbourList {
        &self.neighbours
    }
    pub fn solid_names(&self) -> &[String] {
        &self.solid_names
    }

    /// Contact and bond force on group `g` (gravity excluded).
    pub fn group_force(&self, g: usize) -> Vec3 {
        let group = &self.groups[g];
        if group.is_rigid() {
            return group.force;
        }
        let (f, m) = (&self.particles.force, &group.members);
        let mut scratch = Vec::new();
        parallel::sum_vec(m.len(), &mut scratch, |k| f[m[k] as usize])
    }

    pub fn broken_bonds(&self) -> u64 {
        self.bonds.as_ref().map_or(0, |b| b.broken)
    }

    pub fn bond_count(&self) -> usize {
        self.bonds.as_ref().map_or(0, |b| b.len())
    }

    /// Particles of solid `s` that had joints at set-up and have none left.
    pub fn detached(&self, s: usize) -> u64 {
        self.bonds.as_ref().map_or(0, |b| {
            (0..b.count.len())
                .filter(|&i| b.solid[i] as usize == s && b.initial_count[i] > 0 && b.count[i] == 0)
                .count() as u64
        })
    }

    /// Every touching pair of the last force computation: particle indices
    /// (current order), overlap δ, and the energy the contact dissipated
    /// over the last step.
    pub fn contacts(&self) -> impl Iterator<Item = ContactRecord> + '_ {
        let p = &self.particles;
        let nl = &self.neighbours;
        (0..p.len()).flat_map(move |i| {
            (nl.start[i] as usize..nl.start[i + 1] as usize).filter_map(move |k| {
                let e = &nl.pairs[k];
                let j = e.j as usize;
                let d = p.position[j] + self.shifts[e.shift as usize] - p.position[i];
                let overlap = p.radius[i] + p.radius[j] - d.norm();
                (e.touching && overlap > 0.0).then(|| ContactRecord {
                    i,
                    j,
                    overlap,
                    dissipated: nl.dissipated[k],
                })
            })
        })
    }

    /// Number of touching pairs.
    pub fn contact_count(&self) -> usize {
        self.contacts().count()
    }

    /// The scene's energies now, summed in a fixed order.
    pub fn energies(&mut self) -> Energies {
        let p = &self.particles;
        let gravity_on: Vec<bool> = self
            .groups
            .iter()
            .map(|g| g.driver.as_ref().is_none_or(|d| d.feels_gravity()))
            .collect();
        let s = &mut self.scratch;
        let kinetic = parallel::sum(p.len(), s, |i| {
            0.5 * p.mass[i] * p.velocity[i].norm_squared()
        });
        let rotational = parallel::sum(p.len(), s, |i| {
            0.5 * p.angular_velocity[i].norm_squared() / p.inv_inertia[i]
        });
        let g = self.gravity;
        let gravitational = parallel::sum(p.len(), s, |i| {
            if gravity_on[p.group[i] as usize] {
                -p.mass[i] * g.dot(&p.position[i])
            } else {
                0.0
            }
        });
        let mut elastic = self.energies.iter().map(|e| e.x).sum::<f64>();
        if let Some(b) = &self.bonds {
            let slots = &b.slots;
            elastic += parallel::sum(slots.len(), s, |k| slots[k].elastic_energy);
        }
        Energies {
            kinetic,
            rotational,
            elastic,
            gravitational,
            dissipated: self.dissipated,
            driver_work: self.groups.iter().map(|g| g.driver_work).sum(),
        }
    }

    #[cfg(test)]
    pub(crate) fn particles_mut(&mut self) -> &mut ParticleSet {
        &mut self.particles
    }

    /// Bytes held by the particle, pair and bond arrays.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let n = self.particles.len();
        let per_particle = 7 * size_of::<Vec3>() + 6 * size_of::<f64>() + 5;
        let nl = &self.neighbours;
        let per_pair = size_of::<crate::neighbour::PairEntry>()
            + size_of::<crate::neighbour::PairSlot>()
            + size_of::<f64>()
            + size_of::<u32>()
            + if nl.history.is_empty() {
                0
            } else {
                size_of::<Vec3>()
            };
        let bonds = self.bonds.as_ref().map_or(0, |b| {
            b.len()
                * (2 * 4
                    + 2
                    + 2 * size_of::<Vec3>()
                    + 2 * 8
                    + 2
                    + size_of::<crate::bond::BondSlot>()
                    + 8)
                + n * 10
        });
        let thermal = self.thermal.as_ref().map_or(0, |_| {
            4 * n * size_of::<f64>()
                + self.bonds.as_ref().map_or(0, |b| {
                    b.len() * (2 * size_of::<Vec3>() + 3 * size_of::<f64>())
                })
        });
        n * per_particle
            + nl.pairs.capacity() * per_pair
            + bonds
            + thermal
            + self.pair_order.keys.capacity() * size_of::<PairKey>()
    }

    /// Particle ids in index order → index; use to write arrays in id order.
    pub fn index_of_id(&self) -> Vec<u32> {
        self.particles.index_of_id()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::spaced_spheres;

    #[test]
    fn a_non_finite_velocity_is_caught_at_the_next_drift() {
        let mut m = MechanicalSolver::new(&spaced_spheres(2)).unwrap();
        m.step();
        assert!(!m.went_non_finite());
        m.particles_mut().velocity[1].x = f64::NAN;
        m.step();
        assert!(m.went_non_finite());
        // it stays set, and the state is not rebuilt around the NaN
        let builds = m.neighbours().builds;
        m.step();
        assert!(m.went_non_finite());
        assert_eq!(m.neighbours().builds, builds);
    }

    #[test]
    fn a_restored_state_steps_on_bit_for_bit_and_another_scene_is_refused() {
        let mut a = MechanicalSolver::new(&spaced_spheres(3)).unwrap();
        a.particles_mut().velocity[0].x = 0.5;
        for _ in 0..20 {
            a.step();
        }
        let saved = a.state();
        let mut b = MechanicalSolver::new(&spaced_spheres(3)).unwrap();
        b.restore(saved.clone()).unwrap();
        for _ in 0..50 {
            a.step();
            b.step();
        }
        let bits = |m: &MechanicalSolver| {
            let p = m.particles();
            (p.position.iter().chain(&p.velocity).chain(&p.force))
                .flat_map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                .chain([m.time().to_bits(), m.dissipated.total().to_bits()])
                .collect::<Vec<u64>>()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(a.steps(), b.steps());
        let mut other = MechanicalSolver::new(&spaced_spheres(2)).unwrap();
        let before = other.state().particles.position.clone();
        let e = other.restore(saved).unwrap_err();
        assert!(e.contains("another scene"), "{e}");
        assert_eq!(other.particles().position, before, "nothing changed");
    }

    #[test]
    fn the_pair_order_is_kept_between_rebuilds_and_gives_the_same_list() {
        // three unit spheres in a row, 1.99 apart: two touching pairs
        let mut s = spaced_spheres(3);
        for (k, p) in s.particles.iter_mut().enumerate() {
            p.position = Vec3::new(1.99 * k as f64, 0.0, 0.0);
        }
        let mut m = MechanicalSolver::new(&s).unwrap();
        let mut cached = ConductionPairs::default();
        m.conduction_pairs(&mut cached);
        assert_eq!(
            (cached.i.clone(), cached.j.clone()),
            (vec![0, 1], vec![1, 2])
        );
        let order = m.pair_order.built;
        let builds = m.neighbours().builds;
        for _ in 0..5 {
            m.step();
        }
        assert_eq!(m.neighbours().builds, builds, "no rebuild");
        m.conduction_pairs(&mut cached);
        assert_eq!(m.pair_order.built, order, "not sorted again");
        let mut fresh = ConductionPairs::default();
        m.pair_order.built = None;
        m.conduction_pairs(&mut fresh);
        assert_eq!(cached, fresh);
        // the particles pushed apart: a = √(R* δ) of the current overlap
        let d = m.particles().position[1] - m.particles().position[0];
        let a = (0.5 * (2.0 - d.norm())).sqrt();
        assert!((cached.radius[0] - a).abs() < 1e-15);
    }
}
