//! The walls in the step (`crate::wall`): their contacts with the particles
//! (after the pair loop and the gather, so that rigid groups feel them),
//! their drivers' half kicks and their drift, their tangential histories
//! (per particle in storage order, permuted at rebuilds), their energies.
//!
//! A wall contact is the scene's contact law between the particle's
//! material and the wall's, with the wall as a particle of radius
//! [`WALL_RADIUS`] and infinite mass (M = m_i): one pass over the particles
//! per wall, O(N), parallel by fixed chunks of [`parallel::CHUNK`] summed in
//! order (the same bits whatever the thread count). The heat of a wall
//! contact goes to the particle: a wall has no thermal state.

use rayon::prelude::*;

use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::energy::Energies;
use crate::group::Group;
use crate::models::contact::{
    ContactKinematics, ContactModel, ContactVisitor, Friction, Frictionless, PairTable,
    WithFriction,
};
use crate::parallel::CHUNK;
use crate::particles::ParticleSet;
use crate::wall::{WALL_RADIUS, WallSpec};

/// A wall and its motion.
#[derive(Debug)]
pub struct Wall {
    pub spec: WallSpec,
    /// Its rigid-body state: driver, ramp, velocity, force on it, work,
    /// displacement (no members).
    pub body: Group,
    /// Tangential spring of each particle against it (storage order).
    pub(super) history: Vec<Vec3>,
    /// Particles touching it at the last force computation.
    pub contacts: usize,
    /// Elastic energy of its contacts then.
    pub(super) elastic: f64,
    /// Power of its spin then, Σ f_i · (ω × (c_i − o)) over its contacts
    /// (f_i the force on the particle, c_i the contact point): booked as
    /// driver work at each half kick, as a driven wall's translation is.
    pub(super) spin_power: f64,
    /// A wall held at a temperature: the particles its conduction pairs list.
    pub(super) conduction: Option<WallCandidates>,
}

/// The particles (storage order, by id) the conduction pairs of a wall held
/// at a temperature list: those within the Verlet skin of its surface at
/// the neighbour build `built`, chosen again at the next build or when a
/// particle outside them touches it. The pattern then changes at rebuilds
/// only, not each time a contact opens or closes.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallCandidates {
    pub(super) built: Option<u64>,
    pub(super) members: Vec<u32>,
}

impl Wall {
    pub(super) fn new(spec: &WallSpec, particles: usize) -> Wall {
        let mut body = Group::new(spec.name.clone(), spec.motion, spec.ramp.clone());
        body.mass = spec.mass;
        body.velocity = crate::group::initial_velocity(&spec.motion, &spec.ramp);
        Wall {
            spec: spec.clone(),
            body,
            history: vec![Vec3::zeros(); particles],
            contacts: 0,
            elastic: 0.0,
            spin_power: 0.0,
            conduction: spec.temperature.map(|_| WallCandidates::default()),
        }
    }
}

/// What a wall's contacts add up to over one chunk of particles.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct WallSum {
    /// Force on the particles.
    force: Vec3,
    elastic: f64,
    damped: f64,
    slipped: f64,
    spin_power: f64,
    contacts: usize,
}

/// What a wall's surface does at a contact: its velocity there (a
/// translation and a spin about its axis through `origin`).
struct Surface {
    velocity: Vec3,
    spin: f64,
    axis: Vec3,
    origin: Vec3,
}

struct WallContacts<'a> {
    particles: &'a mut ParticleSet,
    wall: &'a mut Wall,
    sums: &'a mut Vec<WallSum>,
    dt: f64,
    friction: bool,
}

impl ContactVisitor for WallContacts<'_> {
    type Output = WallSum;

    fn visit<M: ContactModel>(self, table: &PairTable<M::Pair>) -> WallSum {
        if self.friction {
            wall_forces::<M, WithFriction>(table, self)
        } else {
            wall_forces::<M, Frictionless>(table, self)
        }
    }
}

fn wall_forces<M: ContactModel, F: Friction>(
    table: &PairTable<M::Pair>,
    cx: WallContacts,
) -> WallSum {
    let WallContacts {
        particles,
        wall,
        sums,
        dt,
        ..
    } = cx;
    let ParticleSet {
        position,
        velocity,
        angular_velocity,
        radius,
        mass,
        material,
        force,
        torque,
        dissipated,
        dissipated_total,
        ..
    } = particles;
    let (position, velocity, angular_velocity, radius, mass, material) = (
        &*position,
        &*velocity,
        &*angular_velocity,
        &*radius,
        &*mass,
        &*material,
    );
    let shift = wall.body.displacement;
    let surface = Surface {
        velocity: wall.body.velocity,
        spin: wall.spec.spin,
        axis: wall.spec.shape.axis(),
        origin: wall.spec.shape.origin() + shift,
    };
    let (spec, wall_material) = (&wall.spec, wall.spec.material);
    force
        .par_chunks_mut(CHUNK)
        .zip(torque.par_chunks_mut(CHUNK))
        .zip(dissipated.par_chunks_mut(CHUNK))
        .zip(dissipated_total.par_chunks_mut(CHUNK))
        .zip(wall.history.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((((f, t), d), total), h))| {
            let mut sum = WallSum::default();
            for k in 0..f.len() {
                let i = c * CHUNK + k;
                let x = position[i];
                let ri = radius[i];
                let Some((s, n)) = spec.gap(&x, &shift).filter(|(s, _)| *s < ri) else {
                    if F::ACTIVE {
                        h[k] = Vec3::zeros();
                    }
                    continue;
                };
                let overlap = ri - s;
                let contact = x + n * s;
                let turning = surface.axis.cross(&(contact - surface.origin)) * surface.spin;
                let vw = surface.velocity + turning;
                let vrel = vw - velocity[i];
                let vn = vrel.dot(&n);
                let arm = ri - 0.5 * overlap;
                let tangential_velocity = if F::ACTIVE {
                    vrel - n * vn - (angular_velocity[i] * arm).cross(&n)
                } else {
                    Vec3::zeros()
                };
                let kin = ContactKinematics {
                    normal: n,
                    overlap,
                    approach_rate: -vn,
                    tangential_velocity,
                    radius_i: ri,
                    radius_j: WALL_RADIUS,
                    dt,
                };
                let pair = table.pair(material[i] as usize, wall_material);
                let fnorm = M::normal_force(pair, M::pair_constant(pair, mass[i]), &kin);
                let mut on_i = -n * fnorm.magnitude;
                let mut lost = fnorm.dissipated;
                sum.damped += fnorm.dissipated;
                sum.elastic += fnorm.elastic_energy;
                if F::ACTIVE {
                    let ft = M::tangential_force(pair, &kin, &fnorm, &mut h[k]);
                    on_i += ft.force;
                    lost += ft.dissipated;
                    sum.slipped += ft.dissipated;
                    sum.elastic += ft.elastic_energy;
                    t[k] += n.cross(&ft.force) * arm;
                }
                f[k] += on_i;
                d[k] += lost;
                total[k] += lost;
                sum.force += on_i;
                sum.spin_power += on_i.dot(&turning);
                sum.contacts += 1;
            }
            sum
        })
        .collect_into_vec(sums);
    sums.iter().fold(WallSum::default(), |a, b| WallSum {
        force: a.force + b.force,
        elastic: a.elastic + b.elastic,
        damped: a.damped + b.damped,
        slipped: a.slipped + b.slipped,
        spin_power: a.spin_power + b.spin_power,
        contacts: a.contacts + b.contacts,
    })
}

impl MechanicalSolver {
    /// Every wall's contact forces on the particles, the force on it, and
    /// the energies of its contacts.
    pub(super) fn wall_forces(&mut self) {
        for wall in &mut self.walls {
            let sum = self.table.visit(WallContacts {
                particles: &mut self.particles,
                wall,
                sums: &mut self.wall_sums,
                dt: self.dt,
                friction: self.friction,
            });
            wall.body.force = -sum.force;
            wall.elastic = sum.elastic;
            wall.spin_power = sum.spin_power;
            wall.contacts = sum.contacts;
            self.dissipated.contact_damping += sum.damped;
            self.dissipated.friction += sum.slipped;
        }
    }

    /// The walls' half kicks (as rigid groups', [`Group::kick`]), and
    /// their spins' work over the half step.
    pub(super) fn kick_walls(&mut self, first: bool) {
        let half_dt = 0.5 * self.dt;
        for w in &mut self.walls {
            w.body.kick(&self.gravity, half_dt, self.time, first);
            w.body.driver_work += w.spin_power * half_dt;
        }
    }

    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Adds the walls' kinetic and gravitational energy (a force-driven
    /// wall's mass; the others have none), their contacts' elastic energy and
    /// their drivers' work to `e`.
    pub(super) fn add_wall_energies(&self, e: &mut Energies) {
        let (mut kinetic, mut gravitational, mut elastic, mut work) = (0.0, 0.0, 0.0, 0.0);
        for w in &self.walls {
            kinetic += 0.5 * w.body.mass * w.body.velocity.norm_squared();
            if w.body.driver.as_ref().is_some_and(|d| d.feels_gravity()) {
                gravitational -= w.body.mass * self.gravity.dot(&w.body.displacement);
            }
            elastic += w.elastic;
            work += w.body.driver_work;
        }
        e.kinetic += kinetic;
        e.gravitational += gravitational;
        e.elastic += elastic;
        e.driver_work += work;
    }
}
