//! The ghost layer of a rank ([`GhostSet`]): built from every rank's
//! particles through [`crate::decomposition::Decomposition::ghost_destinations`] and updated in
//! place between two builds.

use super::exchange::{Exchange, ExchangeError, check_arrays, xyz};
use super::message::{
    GHOSTS, PLANAR, Reader, SPATIAL, UPDATE, finish, orientation_kind, put_f64, put_orientation,
    put_u16, put_u32, put_vec3, start,
};
use super::transport::Transport;
use crate::Vec3;
use crate::orientation::Orientation;
use crate::particles::ParticleSet;

/// The ghosts of a rank, structure-of-arrays, sorted by (id, shift): copies
/// of other ranks' particles (or periodic images of its own) within one
/// interaction width of its sub-box, with what a contact or joint force
/// on this rank needs of them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GhostSet {
    pub id: Vec<u32>,
    /// The periodic image: `position` is the owner's x + shift · L.
    pub shift: Vec<[i8; 3]>,
    /// The rank that owns the particle.
    pub owner: Vec<u32>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub angular_velocity: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub material: Vec<u16>,
    pub group: Vec<u16>,
    pub free: Vec<bool>,
    /// Of the owner's kind (untracked, planar θ or quaternion).
    pub orientation: Orientation,
}

impl GhostSet {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Every array as long as the ids.
    pub(super) fn consistent(&self) -> bool {
        let n = self.id.len();
        let orientation = match &self.orientation {
            Orientation::Untracked => n,
            Orientation::Planar(t) => t.len(),
            Orientation::Spatial(q) => q.len(),
        };
        [
            self.shift.len(),
            self.owner.len(),
            self.position.len(),
            self.velocity.len(),
            self.angular_velocity.len(),
            self.radius.len(),
            self.mass.len(),
            self.material.len(),
            self.group.len(),
            self.free.len(),
            orientation,
        ]
        .iter()
        .all(|&l| l == n)
    }

    pub(super) fn clear(&mut self, kind: u8) {
        self.id.clear();
        self.shift.clear();
        self.owner.clear();
        self.position.clear();
        self.velocity.clear();
        self.angular_velocity.clear();
        self.radius.clear();
        self.mass.clear();
        self.material.clear();
        self.group.clear();
        self.free.clear();
        match (&mut self.orientation, kind) {
            (Orientation::Planar(t), PLANAR) => t.clear(),
            (Orientation::Spatial(q), SPATIAL) => q.clear(),
            (o, PLANAR) => *o = Orientation::Planar(Vec::new()),
            (o, SPATIAL) => *o = Orientation::Spatial(Vec::new()),
            (o, _) => *o = Orientation::Untracked,
        }
    }
}

#[derive(Debug, Default)]
pub(super) struct Scratch {
    vec3: Vec<Vec3>,
    f64: Vec<f64>,
    u32: Vec<u32>,
    u16: Vec<u16>,
    bool: Vec<bool>,
    shift: Vec<[i8; 3]>,
}

/// `v[k] = old v[order[k]]` through `scratch` (swapped in, so both keep
/// their capacity).
pub(super) fn gather<T: Copy>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&o| v[o as usize]));
    std::mem::swap(v, scratch);
}

impl Exchange {
    /// Rebuilds `ghosts` from scratch: every particle of `particles` (this
    /// rank's, after [`Self::migrate`]) goes, with its image shift, to every
    /// rank [`crate::decomposition::Decomposition::ghost_destinations`] names, itself included for
    /// a periodic image; what arrives is sorted by (id, shift). Collective.
    /// Returns the number of ghosts this rank sent.
    pub fn build_ghosts<T: Transport>(
        &mut self,
        t: &mut T,
        particles: &ParticleSet,
        ghosts: &mut GhostSet,
    ) -> Result<usize, ExchangeError> {
        self.check_transport(t)?;
        self.built = None;
        if let Err(e) = check_arrays(particles) {
            let peers = std::mem::take(&mut self.neighbours);
            let e = self.abort(t, &peers, GHOSTS, e);
            self.neighbours = peers;
            return Err(e);
        }
        let p = particles;
        let d = &self.decomposition;
        let me = self.rank;
        let kind = orientation_kind(&p.orientation);
        let n = self.neighbours.len();
        for b in self.send[..n].iter_mut().chain([&mut self.own]) {
            start(b, GHOSTS, kind);
        }
        for s in &mut self.sent {
            s.clear();
        }
        let mut failure = None;
        for i in 0..p.len() {
            let x = xyz(&p.position[i]);
            d.ghost_destinations(x, &mut self.destinations);
            for &(to, shift) in &self.destinations {
                let slot = if to == me {
                    n
                } else {
                    match self.neighbours.binary_search(&to) {
                        Ok(s) => s,
                        Err(_) => {
                            failure.get_or_insert(ExchangeError::GhostTooFar {
                                id: p.id[i],
                                rank: me,
                                to,
                            });
                            continue;
                        }
                    }
                };
                self.sent[slot].push((i as u32, shift));
                let b = if slot == n {
                    &mut self.own
                } else {
                    &mut self.send[slot]
                };
                put_u32(b, p.id[i]);
                b.extend(shift.iter().map(|&s| s as u8));
                let image = d.image(x, shift);
                for c in image {
                    put_f64(b, c);
                }
                put_vec3(b, &p.velocity[i]);
                put_vec3(b, &p.angular_velocity[i]);
                put_f64(b, p.radius[i]);
                put_f64(b, p.mass[i]);
                put_u16(b, p.material[i]);
                put_u16(b, p.group[i]);
                b.push(u8::from(p.free[i]));
                put_orientation(b, &p.orientation, i);
            }
        }
        let failed = failure.is_some();
        for (s, b) in self.send[..n].iter_mut().enumerate() {
            finish(b, self.sent[s].len(), failed);
        }
        let own_count = self.sent[n].len();
        finish(&mut self.own, own_count, failed);
        t.exchange(&self.neighbours, &self.send[..n], &mut self.receive[..n])?;
        if let Some(e) = failure {
            return Err(e);
        }
        for (s, &from) in self.neighbours.iter().enumerate() {
            self.received[s] = Reader::open(&self.receive[s], from, GHOSTS, kind)?.1;
        }
        self.received[n] = own_count;
        ghosts.clear(kind);
        let g = ghosts;
        let sources = self.receive[..n]
            .iter()
            .zip(self.neighbours.iter().copied())
            .chain([(&self.own, me)]);
        for (bytes, from) in sources {
            let (mut r, count) = Reader::open(bytes, from, GHOSTS, kind)?;
            for _ in 0..count {
                g.id.push(r.u32()?);
                g.shift.push([r.u8()? as i8, r.u8()? as i8, r.u8()? as i8]);
                g.owner.push(from as u32);
                g.position.push(r.vec3()?);
                g.velocity.push(r.vec3()?);
                g.angular_velocity.push(r.vec3()?);
                g.radius.push(r.f64()?);
                g.mass.push(r.f64()?);
                g.material.push(r.u16()?);
                g.group.push(r.u16()?);
                g.free.push(r.u8()? != 0);
                r.orientation_onto(&mut g.orientation)?;
            }
        }
        self.order.clear();
        self.order.extend(0..g.len() as u32);
        let (ids, shifts) = (&g.id, &g.shift);
        self.order
            .sort_unstable_by_key(|&k| (ids[k as usize], shifts[k as usize]));
        let (o, s) = (&self.order, &mut self.scratch);
        gather(&mut g.id, o, &mut s.u32);
        gather(&mut g.shift, o, &mut s.shift);
        gather(&mut g.owner, o, &mut s.u32);
        gather(&mut g.position, o, &mut s.vec3);
        gather(&mut g.velocity, o, &mut s.vec3);
        gather(&mut g.angular_velocity, o, &mut s.vec3);
        gather(&mut g.radius, o, &mut s.f64);
        gather(&mut g.mass, o, &mut s.f64);
        gather(&mut g.material, o, &mut s.u16);
        gather(&mut g.group, o, &mut s.u16);
        gather(&mut g.free, o, &mut s.bool);
        g.orientation.permute(o);
        self.place.clear();
        self.place.resize(g.len(), 0);
        for (k, &a) in self.order.iter().enumerate() {
            self.place[a as usize] = k as u32;
        }
        self.built = Some(p.len());
        Ok(self.sent.iter().map(Vec::len).sum())
    }

    /// Refreshes the position (with its image shift), velocity, angular
    /// velocity and orientation of the ghosts of the last
    /// [`Self::build_ghosts`], in place, for particles that have moved but
    /// not been reordered or migrated since. Collective.
    pub fn update_ghosts<T: Transport>(
        &mut self,
        t: &mut T,
        particles: &ParticleSet,
        ghosts: &mut GhostSet,
    ) -> Result<(), ExchangeError> {
        self.check_transport(t)?;
        let p = particles;
        let kind = orientation_kind(&p.orientation);
        let refused = if let Err(e) = check_arrays(p) {
            Some(e)
        } else if self.built != Some(p.len())
            || ghosts.len() != self.place.len()
            || !ghosts.consistent()
            || orientation_kind(&ghosts.orientation) != kind
        {
            Some(ExchangeError::Stale)
        } else {
            None
        };
        if let Some(e) = refused {
            let peers = std::mem::take(&mut self.neighbours);
            let e = self.abort(t, &peers, UPDATE, e);
            self.neighbours = peers;
            return Err(e);
        }
        let d = &self.decomposition;
        let me = self.rank;
        let n = self.neighbours.len();
        for (slot, sent) in self.sent.iter().enumerate() {
            let b = if slot == n {
                &mut self.own
            } else {
                &mut self.send[slot]
            };
            start(b, UPDATE, kind);
            for &(i, shift) in sent {
                let i = i as usize;
                put_u32(b, p.id[i]);
                for c in d.image(xyz(&p.position[i]), shift) {
                    put_f64(b, c);
                }
                put_vec3(b, &p.velocity[i]);
                put_vec3(b, &p.angular_velocity[i]);
                put_orientation(b, &p.orientation, i);
            }
            finish(b, sent.len(), false);
        }
        t.exchange(&self.neighbours, &self.send[..n], &mut self.receive[..n])?;
        let sources = self.receive[..n]
            .iter()
            .zip(self.neighbours.iter().copied())
            .chain([(&self.own, me)]);
        let mut arrival = 0;
        for (slot, (bytes, from)) in sources.enumerate() {
            let (mut r, count) = Reader::open(bytes, from, UPDATE, kind)?;
            if count != self.received[slot] {
                return Err(ExchangeError::UpdateCount {
                    from,
                    expected: self.received[slot],
                    got: count,
                });
            }
            for _ in 0..count {
                let k = self.place[arrival] as usize;
                arrival += 1;
                if r.u32()? != ghosts.id[k] {
                    return Err(ExchangeError::Stale);
                }
                ghosts.position[k] = r.vec3()?;
                ghosts.velocity[k] = r.vec3()?;
                ghosts.angular_velocity[k] = r.vec3()?;
                r.orientation_at(&mut ghosts.orientation, k)?;
            }
        }
        Ok(())
    }
}
