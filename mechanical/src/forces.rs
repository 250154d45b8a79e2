//! Narrow phase: contact forces over the half neighbour list, in parallel
//! over chunks of particles fixed by the data, in two phases. The chunks are
//! cut so that a pair of chunk c reaches no further than chunk c + 1
//! ([`NeighbourList::chunks`]); phase 0 computes the pairs of the even
//! chunks, phase 1 those of the odd ones, each adding to both its particles
//! at once (chunks c and c + 1 belong to one task). The rare far pair
//! (through a periodic image, or beyond [`crate::neighbour::MAX_CHUNK`])
//! leaves its second particle's share in a slot, which a gather adds
//! afterwards. Every particle therefore sums its contributions in an order
//! fixed by the data (its chunk's pairs and the previous chunk's, in a phase
//! order fixed by the chunk's parity, then slots of far pairs, then its
//! joints), whatever the thread count.

use crate::Vec3;
use crate::bond::BondSet;
use crate::models::contact::{ContactKinematics, ContactModel, Friction, PairTable};
use crate::neighbour::{NeighbourList, PairEntry, PairSlot, PairState};
use crate::parallel::{Cut, Split, for_each_chunk};
use crate::particles::ParticleSet;
use rayon::prelude::*;

/// Energy terms of the last step of one chunk of particles, for the pairs
/// whose first member is in the chunk: (elastic, damping, friction).
pub type ChunkEnergies = Vec3;

struct ContactState<'a> {
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    dissipated: &'a mut [f64],
    energies: &'a mut [ChunkEnergies],
    pairs: &'a mut [PairEntry],
    slots: &'a mut [PairSlot],
    history: &'a mut [Vec3],
}

impl Split for ContactState<'_> {
    fn split(self, at: Cut) -> (Self, Self) {
        let (f0, f1) = self.force.split_at_mut(at.particle);
        let (t0, t1) = self.torque.split_at_mut(at.particle);
        let (d0, d1) = self.dissipated.split_at_mut(at.particle);
        let (e0, e1) = self.energies.split_at_mut(at.chunk);
        let (s0, s1) = self.slots.split_at_mut(at.far);
        let (q0, q1) = self.pairs.split_at_mut(at.pair);
        let (h0, h1) = if self.history.is_empty() {
            (Default::default(), Default::default())
        } else {
            self.history.split_at_mut(at.pair)
        };
        (
            ContactState {
                force: f0,
                torque: t0,
                dissipated: d0,
                energies: e0,
                pairs: q0,
                slots: s0,
                history: h0,
            },
            ContactState {
                force: f1,
                torque: t1,
                dissipated: d1,
                energies: e1,
                pairs: q1,
                slots: s1,
                history: h1,
            },
        )
    }
}

/// What the contact loop reads besides the particles and pairs.
pub struct ContactContext<'a, P> {
    /// The pair table of the scene's contact model.
    pub table: &'a PairTable<P>,
    /// Periodic image shifts (see `Domain::image_shifts`).
    pub shifts: &'a [Vec3; 27],
    pub dt: f64,
}

/// Contact forces of every neighbour pair not joined ([`PairState::Joined`]:
/// no contact while its joint lives), added straight into
/// `particles.force`/`torque`/`dissipated` of both members (the second
/// member's share of a far pair into its slot), with the contact model `M`
/// and friction on or off (`F`), both fixed for the whole loop. Cost:
/// O(pairs).
pub fn contact_forces<M: ContactModel, F: Friction>(
    cx: &ContactContext<M::Pair>,
    particles: &mut ParticleSet,
    list: &mut NeighbourList,
    energies: &mut [ChunkEnergies],
) {
    let ContactContext { table, shifts, dt } = *cx;
    let ParticleSet {
        position,
        velocity,
        angular_velocity,
        radius,
        force,
        torque,
        dissipated,
        ..
    } = particles;
    let (position, velocity, angular_velocity, radius) =
        (&*position, &*velocity, &*angular_velocity, &*radius);
    let NeighbourList {
        start,
        pairs,
        slots,
        history,
        chunks,
        phases,
        far_pairs,
        ..
    } = list;
    let (start, chunks, far_pairs) = (&*start, &*chunks, &*far_pairs);
    for (phase, bounds) in phases.iter().enumerate() {
        let state = ContactState {
            force: &mut force[..],
            torque: &mut torque[..],
            dissipated: &mut dissipated[..],
            energies: &mut energies[..],
            pairs: &mut pairs[..],
            slots: &mut slots[..],
            history: &mut history[..],
        };
        for_each_chunk(bounds, state, &|k, s: ContactState| {
            let c = bounds.chunk[k];
            if phase == 0 {
                s.force.fill(Vec3::zeros());
                s.torque.fill(Vec3::zeros());
                s.dissipated.fill(0.0);
            }
            if c % 2 != phase {
                return;
            }
            let i0 = chunks.particle[c];
            let far_bound = i0 + s.force.len();
            let p0 = chunks.pair[c];
            // a far pair's slot (rare): its place among the chunk's far pairs
            let chunk_far = &far_pairs[chunks.far[c]..chunks.far[c + 1]];
            let slot_of = |q: usize| {
                chunk_far
                    .binary_search(&((p0 + q) as u32))
                    .expect("a far pair has a slot")
            };
            let mut chunk_energy = Vec3::zeros();
            for (k, i) in (i0..chunks.particle[c + 1]).enumerate() {
                let xi = position[i];
                let vi = velocity[i];
                let wi = angular_velocity[i];
                let ri = radius[i];
                let mut f = Vec3::zeros();
                let mut t = Vec3::zeros();
                let mut elastic = 0.0;
                let mut damped = 0.0;
                let mut slipped = 0.0;
                let row = start[i] as usize - p0..start[i + 1] as usize - p0;
                for (q, e) in row.clone().zip(&mut s.pairs[row]) {
                    let j = e.j as usize;
                    let d = position[j] + shifts[e.shift as usize] - xi;
                    let r2 = d.norm_squared();
                    let rj = radius[j];
                    let reach = ri + rj;
                    if r2 >= reach * reach {
                        // most separated pairs stay separated: clear only on separation
                        if e.state == PairState::Touching {
                            e.state = PairState::Apart;
                            if j >= far_bound {
                                s.slots[slot_of(q)] = PairSlot::default();
                            }
                            if F::ACTIVE {
                                s.history[q] = Vec3::zeros();
                            }
                        }
                        continue;
                    }
                    // a pair held by a joint feels the joint alone (one
                    // predictable branch; never taken in a scene without joints)
                    match e.state {
                        PairState::Joined => continue,
                        // written on change only: a touching pair's entry stays clean
                        PairState::Apart => e.state = PairState::Touching,
                        PairState::Touching => {}
                    }
                    let dist = r2.sqrt();
                    let n = d * (1.0 / dist);
                    let overlap = reach - dist;
                    let vrel = velocity[j] - vi;
                    let vn = vrel.dot(&n);
                    let (arm_i, arm_j) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
                    let tangential_velocity = if F::ACTIVE {
                        vrel - n * vn - (wi * arm_i + angular_velocity[j] * arm_j).cross(&n)
                    } else {
                        Vec3::zeros()
                    };
                    let kin = ContactKinematics {
                        normal: n,
                        overlap,
                        approach_rate: -vn,
                        tangential_velocity,
                        radius_i: ri,
                        radius_j: rj,
                        dt,
                    };
                    let pair = table.get(e.params);
                    let fnorm = M::normal_force(pair, e.constant, &kin);
                    let mut pair_force = -n * fnorm.magnitude;
                    let mut pair_lost = fnorm.dissipated;
                    damped += fnorm.dissipated;
                    elastic += fnorm.elastic_energy;
                    let mut torque_j = Vec3::zeros();
                    if F::ACTIVE {
                        let ft = M::tangential_force(pair, &kin, &fnorm, &mut s.history[q]);
                        pair_force += ft.force;
                        pair_lost += ft.dissipated;
                        slipped += ft.dissipated;
                        elastic += ft.elastic_energy;
                        let nxf = n.cross(&ft.force);
                        t += nxf * arm_i;
                        torque_j = nxf * arm_j;
                    }
                    f += pair_force;
                    if j < far_bound {
                        s.force[j - i0] -= pair_force;
                        s.torque[j - i0] += torque_j;
                        s.dissipated[j - i0] += 0.5 * pair_lost;
                    } else {
                        s.slots[slot_of(q)] = PairSlot {
                            force_j: -pair_force,
                            torque_j,
                            dissipated_j: 0.5 * pair_lost,
                        };
                    }
                }
                s.force[k] += f;
                s.torque[k] += t;
                s.dissipated[k] += 0.5 * (damped + slipped);
                chunk_energy += Vec3::new(elastic, damped, slipped);
            }
            s.energies[0] = chunk_energy;
        });
    }
}

/// Adds to every particle the shares of the far pairs it is the second
/// member of, and of its joints, and counts its intact joints.
pub fn gather(particles: &mut ParticleSet, list: &NeighbourList, bonds: Option<&mut BondSet>) {
    let ParticleSet {
        force,
        torque,
        dissipated,
        dissipated_total,
        ..
    } = particles;
    let incoming_start = &list.incoming_start;
    let incoming = &list.incoming;
    let slots = &list.slots;
    let contacts = |i: usize, f: &mut Vec3, t: &mut Vec3, d: &mut f64| {
        for &k in &incoming[incoming_start[i] as usize..incoming_start[i + 1] as usize] {
            let s = &slots[k as usize];
            *f += s.force_j;
            *t += s.torque_j;
            *d += s.dissipated_j;
        }
    };
    match bonds {
        None => force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .zip(dissipated.par_iter_mut())
            .zip(dissipated_total.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((f, t), d), total))| {
                contacts(i, f, t, d);
                *total += *d;
            }),
        Some(bonds) => {
            let BondSet {
                incidence_start,
                incidence,
                slots: bslots,
                intact,
                count,
                ..
            } = bonds;
            let (incidence_start, incidence, bslots, intact) =
                (&*incidence_start, &*incidence, &*bslots, &*intact);
            force
                .par_iter_mut()
                .zip(torque.par_iter_mut())
                .zip(dissipated.par_iter_mut())
                .zip(dissipated_total.par_iter_mut())
                .zip(count.par_iter_mut())
                .enumerate()
                .for_each(|(i, ((((f, t), d), total), c))| {
                    contacts(i, f, t, d);
                    let mut alive = 0;
                    for &code in
                        &incidence[incidence_start[i] as usize..incidence_start[i + 1] as usize]
                    {
                        let b = (code >> 1) as usize;
                        let s = &bslots[b];
                        if code & 1 == 0 {
                            *f += s.force_i;
                            *t += s.torque_i;
                        } else {
                            *f -= s.force_i;
                            *t += s.torque_j;
                        }
                        *d += 0.5 * s.dissipated;
                        alive += intact[b] as u16;
                    }
                    *c = alive;
                    *total += *d;
                });
        }
    }
}
