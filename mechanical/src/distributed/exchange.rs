//! Migration of particles to the rank that owns them and the ghost layer
//! around each rank's sub-box, over any [`Transport`].

use super::ghosts::Scratch;
use super::message::{
    MIGRATE, Reader, UNTRACKED, finish, orientation_kind, put_f64, put_orientation, put_u16,
    put_u32, put_vec3, start,
};
use super::transport::{Transport, TransportError};
use crate::Vec3;
use crate::decomposition::Decomposition;
use crate::domain::wrap_along;
use crate::particles::ParticleSet;
use thiserror::Error;

/// An exchange that could not be carried out. After an error the ranks'
/// particle sets are no longer a partition of the scene: the run stops.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ExchangeError {
    #[error(transparent)]
    Transport(#[from] TransportError),
    #[error("the transport has {transport} ranks and the decomposition {decomposition}")]
    Ranks {
        transport: usize,
        decomposition: usize,
    },
    #[error("rank {rank} is not one of the decomposition's {ranks} ranks")]
    Rank { rank: usize, ranks: usize },
    #[error("the transport is rank {transport}, the exchange was made for rank {exchange}")]
    WrongRank { transport: usize, exchange: usize },
    #[error("the particle arrays are not all {0} long (ids)")]
    Arrays(usize),
    #[error("the message from rank {from} is {got} bytes long; its header makes it {expected}")]
    Length {
        from: usize,
        expected: usize,
        got: usize,
    },
    #[error("the message from rank {from} is of kind {got}, a {expected} message was expected")]
    Kind {
        from: usize,
        expected: &'static str,
        got: u8,
    },
    #[error(
        "the message from rank {from} carries orientations of kind {got}, this rank's are of kind {expected} \
         (0 untracked, 1 planar, 2 spatial)"
    )]
    Orientation { from: usize, expected: u8, got: u8 },
    #[error(
        "particle {id} belongs to rank {owner}, which is not a neighbour of rank {rank}: it moved farther \
         than one sub-box since the last migration (migrate with Reach::All)"
    )]
    TooFar { id: u32, rank: usize, owner: usize },
    #[error(
        "particle {id} is needed as a ghost on rank {to}, which is not a neighbour of rank {rank}: \
         a sub-box is narrower than the interaction width"
    )]
    GhostTooFar { id: u32, rank: usize, to: usize },
    #[error(
        "particle {id} arrived from rank {from} but belongs to rank {owner}: the ranks do not share one decomposition"
    )]
    NotOwned { id: u32, from: usize, owner: usize },
    #[error("particle id {0} is on this rank twice")]
    DuplicateId(u32),
    #[error("rank {0} failed in this exchange (its own error says why)")]
    PeerFailed(usize),
    #[error("the ghost update from rank {from} holds {got} ghosts, {expected} were built from it")]
    UpdateCount {
        from: usize,
        expected: usize,
        got: usize,
    },
    #[error("the particles changed since the ghosts were built: rebuild the ghosts")]
    Stale,
}

/// Where migrating particles may go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// To the sub-boxes around this one only (one message to each of them):
    /// particles that moved less than one sub-box since the last migration.
    /// One that went farther is refused ([`ExchangeError::TooFar`]).
    Neighbours,
    /// To any rank (one message to each of the P − 1 others): the first
    /// distribution, or after a change of the cuts.
    All,
}

/// What one migration moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Migrated {
    pub sent: usize,
    pub received: usize,
}

pub(super) fn check_arrays(p: &ParticleSet) -> Result<(), ExchangeError> {
    let n = p.id.len();
    if p.arrays_hold(n) {
        Ok(())
    } else {
        Err(ExchangeError::Arrays(n))
    }
}

pub(super) fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The ranks whose sub-boxes touch `rank`'s (faces, edges, corners; across
/// periodic faces too), sorted, without `rank` itself.
fn stencil(d: &Decomposition, rank: usize) -> Vec<usize> {
    let index = d.grid.index_of(rank);
    let per_axis: [Vec<usize>; 3] = std::array::from_fn(|a| {
        let p = d.grid.counts[a] as isize;
        let mut slabs: Vec<usize> = (-1..=1)
            .filter_map(|off| {
                let k = index[a] as isize + off;
                if d.periodic[a] {
                    Some(k.rem_euclid(p) as usize)
                } else {
                    (0..p).contains(&k).then_some(k as usize)
                }
            })
            .collect();
        slabs.sort_unstable();
        slabs.dedup();
        slabs
    });
    let mut out = Vec::new();
    for &kx in &per_axis[0] {
        for &ky in &per_axis[1] {
            for &kz in &per_axis[2] {
                let r = d.grid.rank_of([kx, ky, kz]);
                if r != rank {
                    out.push(r);
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// One rank's end of the exchange: its neighbours, and the send, receive
/// and reordering buffers it reuses from call to call (after the first
/// calls, only growth allocates).
#[derive(Debug)]
pub struct Exchange {
    pub(super) decomposition: Decomposition,
    pub(super) rank: usize,
    /// The stencil ([`Self::neighbours`]).
    pub(super) neighbours: Vec<usize>,
    /// Every other rank.
    pub(super) others: Vec<usize>,
    pub(super) send: Vec<Vec<u8>>,
    pub(super) receive: Vec<Vec<u8>>,
    /// Ghosts of this rank's own particles on itself (periodic images).
    pub(super) own: Vec<u8>,
    pub(super) keep: Vec<bool>,
    pub(super) counts: Vec<usize>,
    pub(super) order: Vec<u32>,
    pub(super) destinations: Vec<(usize, [i8; 3])>,
    pub(super) scratch: Scratch,
    /// Per neighbour, then for the rank itself (last): the (index, shift)
    /// of every ghost sent at the last build, in message order.
    pub(super) sent: Vec<Vec<(u32, [i8; 3])>>,
    /// Ghosts received at the last build per neighbour, then from itself.
    pub(super) received: Vec<usize>,
    /// `place[a]`: where the a-th ghost in arrival order went in the sorted set.
    pub(super) place: Vec<u32>,
    /// The particle count the ghosts were built from (None: not built).
    pub(super) built: Option<usize>,
}

impl Exchange {
    /// The exchange of `rank` under `decomposition` (every rank holds the
    /// same decomposition).
    pub fn new(decomposition: Decomposition, rank: usize) -> Result<Self, ExchangeError> {
        let ranks = decomposition.grid.ranks();
        if rank >= ranks {
            return Err(ExchangeError::Rank { rank, ranks });
        }
        let neighbours = stencil(&decomposition, rank);
        let others: Vec<usize> = (0..ranks).filter(|&r| r != rank).collect();
        let slots = others.len();
        Ok(Exchange {
            decomposition,
            rank,
            sent: vec![Vec::new(); neighbours.len() + 1],
            received: vec![0; neighbours.len() + 1],
            neighbours,
            others,
            send: vec![Vec::new(); slots],
            receive: vec![Vec::new(); slots],
            own: Vec::new(),
            keep: Vec::new(),
            counts: Vec::new(),
            order: Vec::new(),
            destinations: Vec::new(),
            scratch: Scratch::default(),
            place: Vec::new(),
            built: None,
        })
    }

    pub fn decomposition(&self) -> &Decomposition {
        &self.decomposition
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The ranks whose sub-boxes touch this one's, across periodic faces
    /// too: those a ghost exchange and a [`Reach::Neighbours`] migration
    /// send one message each (at most 26 in 3D, 8 in 2D).
    pub fn neighbours(&self) -> &[usize] {
        &self.neighbours
    }

    pub(super) fn check_transport<T: Transport>(&self, t: &T) -> Result<(), ExchangeError> {
        let ranks = self.decomposition.grid.ranks();
        if t.size() != ranks {
            return Err(ExchangeError::Ranks {
                transport: t.size(),
                decomposition: ranks,
            });
        }
        if t.rank() != self.rank {
            return Err(ExchangeError::WrongRank {
                transport: t.rank(),
                exchange: self.rank,
            });
        }
        Ok(())
    }

    /// Sends `peers` an empty message flagged failed, so that they return
    /// [`ExchangeError::PeerFailed`] instead of waiting, and returns `error`.
    pub(super) fn abort<T: Transport>(
        &mut self,
        t: &mut T,
        peers: &[usize],
        kind: u8,
        error: ExchangeError,
    ) -> ExchangeError {
        let n = peers.len();
        for b in &mut self.send[..n] {
            start(b, kind, UNTRACKED);
            finish(b, 0, true);
        }
        match t.exchange(peers, &self.send[..n], &mut self.receive[..n]) {
            Ok(()) => error,
            Err(e) => e.into(),
        }
    }

    /// Sends every particle of `particles` (this rank's, owned ones only)
    /// that another rank owns to it, with all its arrays, and takes in those
    /// that arrive: positions are first wrapped into the box along periodic
    /// axes; the set is left sorted by id. Collective: every rank calls it
    /// with the same `reach`.
    pub fn migrate<T: Transport>(
        &mut self,
        t: &mut T,
        particles: &mut ParticleSet,
        reach: Reach,
    ) -> Result<Migrated, ExchangeError> {
        let peers = match reach {
            Reach::Neighbours => std::mem::take(&mut self.neighbours),
            Reach::All => std::mem::take(&mut self.others),
        };
        let result = self.migrate_with(t, particles, &peers);
        match reach {
            Reach::Neighbours => self.neighbours = peers,
            Reach::All => self.others = peers,
        }
        result
    }

    fn migrate_with<T: Transport>(
        &mut self,
        t: &mut T,
        p: &mut ParticleSet,
        peers: &[usize],
    ) -> Result<Migrated, ExchangeError> {
        self.check_transport(t)?;
        if let Err(e) = check_arrays(p) {
            return Err(self.abort(t, peers, MIGRATE, e));
        }
        let d = &self.decomposition;
        let me = self.rank;
        let kind = orientation_kind(&p.orientation);
        for x in &mut p.position {
            for a in 0..3 {
                if d.periodic[a] {
                    x[a] = wrap_along(x[a], d.lower[a], d.upper[a]);
                }
            }
        }
        let n = peers.len();
        for b in &mut self.send[..n] {
            start(b, MIGRATE, kind);
        }
        self.counts.clear();
        self.counts.resize(n, 0);
        self.keep.clear();
        let mut failure = None;
        for i in 0..p.len() {
            let owner = d.owner(xyz(&p.position[i]));
            if owner == me {
                self.keep.push(true);
                continue;
            }
            match peers.binary_search(&owner) {
                Ok(s) => {
                    self.keep.push(false);
                    self.counts[s] += 1;
                    let b = &mut self.send[s];
                    put_u32(b, p.id[i]);
                    put_vec3(b, &p.position[i]);
                    put_vec3(b, &p.velocity[i]);
                    put_vec3(b, &p.angular_velocity[i]);
                    put_vec3(b, &p.force[i]);
                    put_vec3(b, &p.torque[i]);
                    for v in [
                        p.radius[i],
                        p.mass[i],
                        p.inv_mass[i],
                        p.inv_inertia[i],
                        p.dissipated[i],
                        p.dissipated_total[i],
                    ] {
                        put_f64(b, v);
                    }
                    put_u16(b, p.material[i]);
                    put_u16(b, p.group[i]);
                    b.push(u8::from(p.free[i]));
                    put_orientation(b, &p.orientation, i);
                }
                Err(_) => {
                    self.keep.push(true);
                    failure.get_or_insert(ExchangeError::TooFar {
                        id: p.id[i],
                        rank: me,
                        owner,
                    });
                }
            }
        }
        for (b, &c) in self.send[..n].iter_mut().zip(self.counts.iter()) {
            finish(b, c, failure.is_some());
        }
        t.exchange(peers, &self.send[..n], &mut self.receive[..n])?;
        if let Some(e) = failure {
            return Err(e);
        }
        let mut received = 0;
        for (s, &from) in peers.iter().enumerate() {
            received += Reader::open(&self.receive[s], from, MIGRATE, kind)?.1;
        }
        let sent = self.counts.iter().sum();
        // the departed leave, the arrived join
        p.retain(&self.keep);
        for (s, &from) in peers.iter().enumerate() {
            let (mut r, count) = Reader::open(&self.receive[s], from, MIGRATE, kind)?;
            for _ in 0..count {
                let id = r.u32()?;
                let x = r.vec3()?;
                let owner = d.owner(xyz(&x));
                if owner != me {
                    return Err(ExchangeError::NotOwned { id, from, owner });
                }
                p.id.push(id);
                p.position.push(x);
                p.velocity.push(r.vec3()?);
                p.angular_velocity.push(r.vec3()?);
                p.force.push(r.vec3()?);
                p.torque.push(r.vec3()?);
                p.radius.push(r.f64()?);
                p.mass.push(r.f64()?);
                p.inv_mass.push(r.f64()?);
                p.inv_inertia.push(r.f64()?);
                p.dissipated.push(r.f64()?);
                p.dissipated_total.push(r.f64()?);
                p.material.push(r.u16()?);
                p.group.push(r.u16()?);
                p.free.push(r.u8()? != 0);
                r.orientation_onto(&mut p.orientation)?;
            }
        }
        // sorted by id, whatever order the messages came in
        self.order.clear();
        self.order.extend(0..p.len() as u32);
        let ids = &p.id;
        self.order.sort_unstable_by_key(|&i| ids[i as usize]);
        if let Some(w) = self
            .order
            .windows(2)
            .find(|w| ids[w[0] as usize] == ids[w[1] as usize])
        {
            return Err(ExchangeError::DuplicateId(ids[w[0] as usize]));
        }
        if self.order.iter().enumerate().any(|(k, &o)| k as u32 != o) {
            p.permute(&self.order);
        }
        self.built = None;
        Ok(Migrated { sent, received })
    }
}
