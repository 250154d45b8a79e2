//! The solver and its step: kicks, drift, neighbour rebuilds, the force
//! loops of the scene's contact and bond models, and what a run reads back.

use super::parts::{ContactRecord, PairOrder, ThermalState};
use crate::Vec3;
use crate::bond::BondSet;
use crate::critical::CriticalStep;
use crate::domain::Domain;
use crate::energy::{Dissipation, Energies};
use crate::forces::{ChunkEnergies, ContactContext, contact_forces, gather};
use crate::group::Group;
use crate::integrator::{impose_group_velocity, kick_and_drift, kick_free};
use crate::models::contact::{
    ContactModel, ContactTable, ContactVisitor, Frictionless, PairTable, WithFriction,
};
use crate::neighbour::{ModelRule, NeighbourList, PairState};
use crate::parallel;
use crate::particles::ParticleSet;
use crate::setup::LoadSpec;
use rayon::prelude::*;

/// Discrete element solver of one scene.
#[derive(Debug)]
pub struct MechanicalSolver {
    pub(super) domain: Domain,
    pub(super) particles: ParticleSet,
    /// The pair table of the scene's contact model.
    pub(super) table: ContactTable,
    pub(super) neighbours: NeighbourList,
    pub(super) bonds: Option<BondSet>,
    pub(super) groups: Vec<Group>,
    pub(super) solid_names: Vec<String>,
    pub(super) gravity: Vec3,
    /// Whether some pair has friction: the force loop with the tangential law.
    pub(super) friction: bool,
    pub(super) dt: f64,
    pub(super) critical: CriticalStep,
    pub(super) time: f64,
    pub(super) steps: u64,
    /// Set once a position went NaN or infinite.
    pub(super) non_finite: bool,
    pub(super) dissipated: Dissipation,
    /// Energy terms of the last step per force-loop chunk.
    pub(super) energies: Vec<ChunkEnergies>,
    pub(super) shifts: [Vec3; 27],
    pub(super) scratch: Vec<f64>,
    pub(super) scratch_vec: Vec<Vec3>,
    /// The particles' planar rotations of this step (the joint loop's).
    pub(super) sin_cos: Vec<(f64, f64)>,
    /// Background viscous damping rate (1/time; 0: none).
    pub(super) background_damping: f64,
    /// External loads, and the force on each member of each at the last
    /// force computation.
    pub(super) loads: Vec<LoadSpec>,
    pub(super) load_share: Vec<Vec3>,
    /// Whether each load acts in the current stage.
    pub(super) load_active: Vec<bool>,
    pub(super) stage_plan: super::stages::StagePlan,
    /// Geometric walls, and their per-chunk sums (reused).
    pub(super) walls: Vec<super::walls::Wall>,
    pub(super) wall_sums: Vec<super::walls::WallSum>,
    /// The loads' work since the start (booked with the drivers').
    pub(super) load_work: f64,
    pub(super) thermal: Option<Box<ThermalState>>,
    pub(super) pair_order: PairOrder,
}

impl MechanicalSolver {
    /// Wraps positions, sorts particles into cell order and rebuilds the pair list.
    pub(super) fn rebuild(&mut self) {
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
            for w in &mut self.walls {
                w.history = order.iter().map(|&o| w.history[o as usize]).collect();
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
        self.table.visit(Build {
            list: &mut self.neighbours,
            domain: &self.domain,
            particles: &self.particles,
            carried: &carried,
            with_history: self.friction,
        });
        if let Some(b) = &self.bonds {
            self.neighbours.mark_joined(b);
        }
        self.energies
            .resize(self.neighbours.chunks.len(), Vec3::zeros());
        if let Some(t) = &mut self.thermal {
            for (&id, &r) in self.particles.id.iter().zip(&self.particles.radius) {
                t.built_radius[id as usize] = r;
            }
            t.growth = 0.0;
        }
    }

    pub(super) fn compute_forces(&mut self) {
        self.table.visit(Contacts {
            particles: &mut self.particles,
            list: &mut self.neighbours,
            energies: &mut self.energies,
            shifts: &self.shifts,
            dt: self.dt,
            friction: self.friction,
        });
        if let Some(b) = &mut self.bonds {
            b.compute(&self.particles, &self.shifts, self.dt, &mut self.sin_cos);
        }
        gather(&mut self.particles, &self.neighbours, self.bonds.as_mut());
        if !self.walls.is_empty() {
            self.wall_forces();
        }
        if !self.loads.is_empty() {
            self.apply_loads();
        }
        for g in self.groups.iter_mut().filter(|g| g.is_rigid()) {
            g.force = g
                .members
                .iter()
                .fold(Vec3::zeros(), |a, &m| a + self.particles.force[m as usize]);
        }
        if self.groups.iter().any(|g| g.turns()) {
            self.turning_torques();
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
            if bl.z > 0.0 {
                // from the next step on, the broken joints' pairs are contacts
                self.neighbours.release_broken(b);
            }
        }
    }

    /// Half kick of the rigid groups through their drivers, at the start of
    /// a step (`first`) or at its end.
    fn kick_groups(&mut self, first: bool) {
        for k in 0..self.groups.len() {
            if !self.groups[k].is_rigid() {
                continue;
            }
            if self.groups[k].turns() {
                self.kick_turning(k, first);
                continue;
            }
            let g = &mut self.groups[k];
            g.kick(&self.gravity, 0.5 * self.dt, self.time, first);
            impose_group_velocity(&mut self.particles, g);
        }
        if !self.walls.is_empty() {
            self.kick_walls(first);
        }
    }

    /// Advances one step of Δt.
    pub fn step(&mut self) {
        self.kick_groups(true);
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
        if !self.loads.is_empty() {
            self.book_load_work();
        }
        self.particles
            .orientation
            .advance(&self.particles.angular_velocity, self.dt);
        for g in self.groups.iter_mut().filter(|g| g.is_rigid()) {
            g.displacement += g.velocity * self.dt;
            if g.turns() {
                g.centre += g.velocity * self.dt;
            }
        }
        for w in &mut self.walls {
            w.body.displacement += w.body.velocity * self.dt;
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
        if !self.loads.is_empty() {
            self.book_load_work();
        }
        self.kick_groups(false);
        if self.background_damping > 0.0 {
            self.damp_background();
        }
    }

    /// Each load's F f(t) / n on each of its group's n members, at the time
    /// of this force computation (none for a load its stage does not hold).
    fn apply_loads(&mut self) {
        for k in 0..self.loads.len() {
            let share = self.load_share_now(k);
            self.load_share[k] = share;
            if self.load_active[k] {
                for &m in &self.groups[self.loads[k].group].members {
                    self.particles.force[m as usize] += share;
                }
            }
        }
    }

    /// Load `k`'s force on each member now: F f(t) / n, or 0 when it does
    /// not act in the current stage.
    pub(super) fn load_share_now(&self, k: usize) -> Vec3 {
        if !self.load_active[k] {
            return Vec3::zeros();
        }
        let l = &self.loads[k];
        let n = self.groups[l.group].members.len().max(1) as f64;
        l.force * (l.ramp.at(self.time) / n)
    }

    /// The work of the loads over the half kick just taken, J·v̄ per member
    /// (as a driver's): J = f Δt/2 and v̄ the mean velocity over the kick,
    /// v − (F/m + g) Δt/4 with F the member's whole force.
    fn book_load_work(&mut self) {
        let (p, h) = (&self.particles, 0.5 * self.dt);
        // a load a stage just ended still books the half kick of its last force
        for (l, share) in self.loads.iter().zip(&self.load_share) {
            if *share == Vec3::zeros() {
                continue;
            }
            for &m in &self.groups[l.group].members {
                let i = m as usize;
                let mean = p.velocity[i] - (p.force[i] * p.inv_mass[i] + self.gravity) * (0.5 * h);
                self.load_work += (share * h).dot(&mean);
            }
        }
    }

    /// The free particles' v and ω × f = e^{−c Δt}: the kinetic energy they
    /// lose, (1 − f²) Σ (½ m v² + ½ I ω²), is booked as background damping.
    /// Cost O(N), one parallel pass to sum and one to scale.
    fn damp_background(&mut self) {
        let f = (-self.background_damping * self.dt).exp();
        let p = &self.particles;
        let kinetic = parallel::sum(p.len(), &mut self.scratch, |i| {
            if p.free[i] { p.kinetic_energy(i) } else { 0.0 }
        });
        self.dissipated.background += (1.0 - f * f) * kinetic;
        let ParticleSet {
            velocity,
            angular_velocity,
            free,
            ..
        } = &mut self.particles;
        velocity
            .par_iter_mut()
            .zip(angular_velocity.par_iter_mut())
            .zip(free.par_iter())
            .for_each(|((v, w), free)| {
                if *free {
                    *v *= f;
                    *w *= f;
                }
            });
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

    /// Sets the step Δt of the following steps (velocity Verlet with a
    /// changed step: each step's two half kicks and its drift use the step
    /// it is taken with). Refused, and the step left as it is, unless
    /// 0 < Δt ≤ the critical step. For a unit's sub-steps of a communication
    /// step (Δt' = h/k ≤ the scene's Δt), which sets the scene's step back
    /// after them; a saved state does not hold the step.
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), crate::error::TimeStepError> {
        use crate::error::TimeStepError;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(TimeStepError::NotPositive(dt));
        }
        if dt > self.critical.step {
            return Err(TimeStepError::AboveCritical {
                step: dt,
                critical: self.critical.step,
            });
        }
        self.dt = dt;
        Ok(())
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

    /// The background damping rate c (1/time; 0: none).
    pub fn background_damping(&self) -> f64 {
        self.background_damping
    }

    pub fn broken_bonds(&self) -> u64 {
        self.bonds.as_ref().map_or(0, |b| b.broken)
    }

    /// Of [`Self::broken_bonds`], those broken in compression
    /// (`compressive_rupture`).
    pub fn crushed_bonds(&self) -> u64 {
        self.bonds.as_ref().map_or(0, |b| b.crushed)
    }

    /// The rigid links (ids, smaller first): pairs of one solid inside one
    /// rigid group, which get no joint but conduct as one
    /// ([`crate::solver::ConductionPairs`]).
    pub fn rigid_links(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.pair_order.rigid_links.iter().map(|l| l.ids)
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
    /// (current order) and overlap δ.
    pub fn contacts(&self) -> impl Iterator<Item = ContactRecord> + '_ {
        let p = &self.particles;
        let nl = &self.neighbours;
        (0..p.len()).flat_map(move |i| {
            (nl.start[i] as usize..nl.start[i + 1] as usize).filter_map(move |k| {
                let e = &nl.pairs[k];
                let j = e.j as usize;
                let d = p.position[j] + self.shifts[e.shift as usize] - p.position[i];
                let overlap = p.radius[i] + p.radius[j] - d.norm();
                (e.state == PairState::Touching && overlap > 0.0).then_some(ContactRecord {
                    i,
                    j,
                    overlap,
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
            .map(super::turning::feels_gravity)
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
        let mut e = Energies {
            kinetic,
            rotational,
            elastic,
            gravitational,
            dissipated: self.dissipated,
            driver_work: self.groups.iter().map(|g| g.driver_work).sum::<f64>() + self.load_work,
        };
        if !self.walls.is_empty() {
            self.add_wall_energies(&mut e);
        }
        e
    }

    #[cfg(test)]
    pub(crate) fn particles_mut(&mut self) -> &mut ParticleSet {
        &mut self.particles
    }

    /// Bytes held by the particle, pair and bond arrays (and the walls'
    /// tangential histories).
    pub fn memory_bytes(&self) -> usize {
        let nl = &self.neighbours;
        crate::footprint::array_bytes(&crate::footprint::Lengths {
            particles: self.particles.len(),
            pairs: nl.pairs.capacity(),
            pair_history: !nl.history.is_empty(),
            slots: nl.slots.capacity(),
            joints: self.bonds.as_ref().map_or(0, |b| b.len()),
            pair_keys: self.pair_order.keys.capacity(),
            walls: self.walls.len(),
            thermal: self.thermal.is_some(),
        })
    }

    /// Particle ids in index order → index; use to write arrays in id order.
    pub fn index_of_id(&self) -> Vec<u32> {
        self.particles.index_of_id()
    }
}

/// The neighbour build with the contact model's pair constants.
struct Build<'a> {
    list: &'a mut NeighbourList,
    domain: &'a Domain,
    particles: &'a ParticleSet,
    carried: &'a [((u32, u32), Vec3)],
    with_history: bool,
}

impl ContactVisitor for Build<'_> {
    type Output = ();

    fn visit<M: ContactModel>(self, table: &PairTable<M::Pair>) {
        let rule = ModelRule::<M>(table);
        self.list.build(
            self.domain,
            self.particles,
            &rule,
            self.carried,
            self.with_history,
        );
    }
}

/// The contact force loop of the contact model, friction on or off.
struct Contacts<'a> {
    particles: &'a mut ParticleSet,
    list: &'a mut NeighbourList,
    energies: &'a mut [ChunkEnergies],
    shifts: &'a [Vec3; 27],
    dt: f64,
    friction: bool,
}

impl ContactVisitor for Contacts<'_> {
    type Output = ();

    fn visit<M: ContactModel>(self, table: &PairTable<M::Pair>) {
        let cx = ContactContext {
            table,
            shifts: self.shifts,
            dt: self.dt,
        };
        if self.friction {
            contact_forces::<M, WithFriction>(&cx, self.particles, self.list, self.energies);
        } else {
            contact_forces::<M, Frictionless>(&cx, self.particles, self.list, self.energies);
        }
    }
}
