//! Save and restore: the whole dynamic state of a solver.

use super::parts::PairOrder;
use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::bond::BondSet;
use crate::energy::Dissipation;
pub use crate::error::RestoreError;
use crate::forces::ChunkEnergies;
use crate::group::Group;
use crate::neighbour::NeighbourList;
use crate::particles::ParticleSet;

/// What a group carries between steps (its driver is configuration).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct GroupState {
    pub(super) members: Vec<u32>,
    pub(super) mass: f64,
    pub(super) velocity: Vec3,
    pub(super) force: Vec3,
    pub(super) driver_work: f64,
    pub(super) displacement: Vec3,
    /// A turning group's centre, ω, L and torque.
    #[serde(default)]
    pub(super) turning: [Vec3; 4],
}

/// What the thermal coupling carries between steps (its spec is configuration).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct ThermalDynamic {
    pub(super) base_radius: Vec<f64>,
    pub(super) built_radius: Vec<f64>,
    pub(super) growth: f64,
    pub(super) temperature: Vec<f64>,
    pub(super) pending: Vec<f64>,
    pub(super) pending_any: bool,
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
    pub(super) particles: ParticleSet,
    pub(super) neighbours: NeighbourList,
    pub(super) bonds: Option<BondSet>,
    pub(super) groups: Vec<GroupState>,
    pub(super) time: f64,
    pub(super) steps: u64,
    pub(super) non_finite: bool,
    pub(super) dissipated: Dissipation,
    pub(super) energies: Vec<ChunkEnergies>,
    pub(super) thermal: Option<ThermalDynamic>,
    /// The loads' work and last shares.
    #[serde(default)]
    pub(super) load_work: f64,
    #[serde(default)]
    pub(super) load_share: Vec<Vec3>,
    /// Each wall's motion and tangential histories.
    #[serde(default)]
    pub(super) walls: Vec<WallState>,
}

/// What a wall carries between steps: its body's motion (as a group's),
/// its tangential histories, its contacts' count and energy.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct WallState {
    body: GroupState,
    history: Vec<Vec3>,
    contacts: usize,
    elastic: f64,
    #[serde(default)]
    spin_power: f64,
    #[serde(default)]
    conduction: Option<super::walls::WallCandidates>,
}

impl GroupState {
    fn of(g: &Group) -> GroupState {
        GroupState {
            members: g.members.clone(),
            mass: g.mass,
            velocity: g.velocity,
            force: g.force,
            driver_work: g.driver_work,
            displacement: g.displacement,
            turning: [g.centre, g.angular_velocity, g.angular_momentum, g.torque],
        }
    }

    fn apply(self, g: &mut Group) {
        g.members = self.members;
        g.mass = self.mass;
        g.velocity = self.velocity;
        g.force = self.force;
        g.driver_work = self.driver_work;
        g.displacement = self.displacement;
        [g.centre, g.angular_velocity, g.angular_momentum, g.torque] = self.turning;
    }
}

impl MechanicalSolver {
    /// A copy of the dynamic state (see [`MechanicalState`]).
    pub fn state(&self) -> MechanicalState {
        MechanicalState {
            particles: self.particles.clone(),
            neighbours: self.neighbours.clone(),
            bonds: self.bonds.clone(),
            groups: self.groups.iter().map(GroupState::of).collect(),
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
            load_work: self.load_work,
            load_share: self.load_share.clone(),
            walls: self
                .walls
                .iter()
                .map(|w| WallState {
                    body: GroupState::of(&w.body),
                    history: w.history.clone(),
                    contacts: w.contacts,
                    elastic: w.elastic,
                    spin_power: w.spin_power,
                    conduction: w.conduction.clone(),
                })
                .collect(),
        }
    }

    /// Returns to `state`, taken from a solver built from the same setup.
    /// Refuses, changing nothing, a state whose sizes do not fit this solver
    /// (particles, joints, groups, thermal coupling, neighbour arrays).
    pub fn restore(&mut self, mut state: MechanicalState) -> Result<(), RestoreError> {
        let n = self.particles.len();
        let p = &state.particles;
        if !p.arrays_hold(n) {
            return Err(RestoreError::ParticleCount(n));
        }
        let mut seen = vec![false; n];
        for &id in &p.id {
            match seen.get_mut(id as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err(RestoreError::ParticleIds),
            }
        }
        // the same kind (the lengths are checked above)
        let orientation_ok = std::mem::discriminant(&self.particles.orientation)
            == std::mem::discriminant(&p.orientation);
        if !orientation_ok
            || p.group.iter().any(|&g| g as usize >= self.groups.len())
            || p.material
                .iter()
                .any(|&m| m as usize >= self.table.materials())
        {
            return Err(RestoreError::Particles);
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
            || (0..n).any(|i| {
                nl.pairs[nl.start[i] as usize..nl.start[i + 1] as usize]
                    .iter()
                    .any(|e| e.j as usize <= i)
            })
            || !(nl.history.is_empty() || nl.history.len() == pairs)
            || nl.skin.to_bits() != self.neighbours.skin.to_bits()
        {
            return Err(RestoreError::Neighbours);
        }
        state.neighbours.derive_chunks(n);
        let nl = &state.neighbours;
        if nl.slots.len() != nl.far_pairs.len() || state.energies.len() != nl.chunks.len() {
            return Err(RestoreError::Neighbours);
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
            return Err(RestoreError::Joints);
        }
        if state.groups.len() != self.groups.len()
            || state
                .groups
                .iter()
                .any(|g| g.members.iter().any(|&m| m as usize >= n))
        {
            return Err(RestoreError::Groups);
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
            return Err(RestoreError::Thermal);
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
            load_work,
            load_share,
            walls,
        } = state;
        if load_share.len() != self.loads.len() {
            return Err(RestoreError::Loads);
        }
        if walls.len() != self.walls.len() || walls.iter().any(|w| w.history.len() != n) {
            return Err(RestoreError::Walls);
        }
        for (w, s) in self.walls.iter_mut().zip(walls) {
            s.body.apply(&mut w.body);
            w.history = s.history;
            w.contacts = s.contacts;
            w.elastic = s.elastic;
            w.spin_power = s.spin_power;
            if w.conduction.is_some() {
                w.conduction = s.conduction;
            }
        }
        self.load_work = load_work;
        self.load_share = load_share;
        self.particles = particles;
        self.neighbours = neighbours;
        self.bonds = bonds;
        for (g, s) in self.groups.iter_mut().zip(groups) {
            s.apply(g);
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
        // the rigid links are of the set-up (ids), kept; the order is sorted again
        self.pair_order = PairOrder {
            rigid_links: std::mem::take(&mut self.pair_order.rigid_links),
            ..PairOrder::default()
        };
        Ok(())
    }
}
