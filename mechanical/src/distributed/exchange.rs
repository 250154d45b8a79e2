//! Migration of particles to the rank that owns them and the ghost layer
//! around each rank's sub-box, over any [`Transport`].

use super::transport::{Transport, TransportError};
use crate::Vec3;
use crate::decomposition::Decomposition;
use crate::domain::wrap_along;
use crate::orientation::Orientation;
use crate::particles::ParticleSet;
use nalgebra::{Quaternion, UnitQuaternion};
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
    fn consistent(&self) -> bool {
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

    fn clear(&mut self, kind: u8) {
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

const UNTRACKED: u8 = 0;
const PLANAR: u8 = 1;
const SPATIAL: u8 = 2;

const MIGRATE: u8 = 1;
const GHOSTS: u8 = 2;
const UPDATE: u8 = 3;

/// kind (u8), failed (u8), orientation kind (u8), record count (u32).
const HEADER: usize = 7;

fn kind_name(kind: u8) -> &'static str {
    match kind {
        MIGRATE => "migration",
        GHOSTS => "ghost",
        _ => "ghost update",
    }
}

/// Bytes of one orientation.
fn orientation_bytes(kind: u8) -> usize {
    match kind {
        PLANAR => 8,
        SPATIAL => 32,
        _ => 0,
    }
}

/// Bytes of one record of a message `kind`.
fn record_bytes(kind: u8, orientation: u8) -> usize {
    orientation_bytes(orientation)
        + match kind {
            // id; x, v, ω, F, τ; R, m, 1/m, 1/I, dissipated, Σ dissipated; material, group, free
            MIGRATE => 4 + 5 * 24 + 6 * 8 + 2 + 2 + 1,
            // id, shift; x + sL, v, ω; R, m; material, group, free
            GHOSTS => 4 + 3 + 3 * 24 + 2 * 8 + 2 + 2 + 1,
            // id; x + sL, v, ω
            _ => 4 + 3 * 24,
        }
}

fn orientation_kind(o: &Orientation) -> u8 {
    match o {
        Orientation::Untracked => UNTRACKED,
        Orientation::Planar(_) => PLANAR,
        Orientation::Spatial(_) => SPATIAL,
    }
}

fn check_arrays(p: &ParticleSet) -> Result<(), ExchangeError> {
    let n = p.id.len();
    if p.arrays_hold(n) {
        Ok(())
    } else {
        Err(ExchangeError::Arrays(n))
    }
}

fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

// ---- encoding: little-endian, bit for bit ----

fn put_u32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_u16(b: &mut Vec<u8>, v: u16) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_f64(b: &mut Vec<u8>, v: f64) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_vec3(b: &mut Vec<u8>, v: &Vec3) {
    put_f64(b, v.x);
    put_f64(b, v.y);
    put_f64(b, v.z);
}
fn put_orientation(b: &mut Vec<u8>, o: &Orientation, i: usize) {
    match o {
        Orientation::Untracked => {}
        Orientation::Planar(t) => put_f64(b, t[i]),
        Orientation::Spatial(q) => {
            for c in q[i].coords.iter() {
                put_f64(b, *c);
            }
        }
    }
}

fn start(b: &mut Vec<u8>, kind: u8, orientation: u8) {
    b.clear();
    b.extend_from_slice(&[kind, 0, orientation, 0, 0, 0, 0]);
}

/// Writes the record count and the failed flag into a started message.
fn finish(b: &mut [u8], count: usize, failed: bool) {
    b[1] = u8::from(failed);
    b[3..7].copy_from_slice(&(count as u32).to_le_bytes());
}

/// A message checked against its header: the records start at HEADER.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    from: usize,
}

impl<'a> Reader<'a> {
    /// Checks the header of `bytes` from rank `from` (kind, failed flag,
    /// orientation, length) and returns the reader and the record count.
    fn open(
        bytes: &'a [u8],
        from: usize,
        kind: u8,
        orientation: u8,
    ) -> Result<(Self, usize), ExchangeError> {
        if bytes.len() < HEADER {
            return Err(ExchangeError::Length {
                from,
                expected: HEADER,
                got: bytes.len(),
            });
        }
        if bytes[0] != kind {
            return Err(ExchangeError::Kind {
                from,
                expected: kind_name(kind),
                got: bytes[0],
            });
        }
        if bytes[1] != 0 {
            return Err(ExchangeError::PeerFailed(from));
        }
        if bytes[2] != orientation {
            return Err(ExchangeError::Orientation {
                from,
                expected: orientation,
                got: bytes[2],
            });
        }
        let count = u32::from_le_bytes([bytes[3], bytes[4], bytes[5], bytes[6]]) as usize;
        let expected = count
            .checked_mul(record_bytes(kind, orientation))
            .and_then(|r| r.checked_add(HEADER))
            .unwrap_or(usize::MAX);
        if bytes.len() != expected {
            return Err(ExchangeError::Length {
                from,
                expected,
                got: bytes.len(),
            });
        }
        Ok((
            Reader {
                bytes,
                at: HEADER,
                from,
            },
            count,
        ))
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], ExchangeError> {
        let out = self
            .bytes
            .get(self.at..self.at + N)
            .and_then(|s| <[u8; N]>::try_from(s).ok())
            .ok_or(ExchangeError::Length {
                from: self.from,
                expected: self.at + N,
                got: self.bytes.len(),
            })?;
        self.at += N;
        Ok(out)
    }
    fn u8(&mut self) -> Result<u8, ExchangeError> {
        Ok(self.take::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, ExchangeError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    fn u32(&mut self) -> Result<u32, ExchangeError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn f64(&mut self) -> Result<f64, ExchangeError> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    fn vec3(&mut self) -> Result<Vec3, ExchangeError> {
        Ok(Vec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// One orientation onto `o` (of the kind the header was checked against).
    fn orientation_onto(&mut self, o: &mut Orientation) -> Result<(), ExchangeError> {
        match o {
            Orientation::Untracked => {}
            Orientation::Planar(t) => t.push(self.f64()?),
            Orientation::Spatial(q) => {
                let (i, j, k, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
                q.push(UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)));
            }
        }
        Ok(())
    }
    /// One orientation into slot `at` of `o`.
    fn orientation_at(&mut self, o: &mut Orientation, at: usize) -> Result<(), ExchangeError> {
        match o {
            Orientation::Untracked => {}
            Orientation::Planar(t) => t[at] = self.f64()?,
            Orientation::Spatial(q) => {
                let (i, j, k, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
                q[at] = UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k));
            }
        }
        Ok(())
    }
}

// ---- in-place reordering with reused scratch ----

#[derive(Debug, Default)]
struct Scratch {
    vec3: Vec<Vec3>,
    f64: Vec<f64>,
    u32: Vec<u32>,
    u16: Vec<u16>,
    bool: Vec<bool>,
    shift: Vec<[i8; 3]>,
    quaternion: Vec<UnitQuaternion<f64>>,
}

/// `v[k] = old v[order[k]]` through `scratch` (swapped in, so both keep
/// their capacity).
fn gather<T: Copy>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&o| v[o as usize]));
    std::mem::swap(v, scratch);
}

fn gather_orientation(o: &mut Orientation, order: &[u32], s: &mut Scratch) {
    match o {
        Orientation::Untracked => {}
        Orientation::Planar(t) => gather(t, order, &mut s.f64),
        Orientation::Spatial(q) => gather(q, order, &mut s.quaternion),
    }
}

/// Keeps the entries of `v` whose `keep` is true, in order.
fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = 0;
    v.retain(|_| {
        k += 1;
        keep[k - 1]
    });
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
    decomposition: Decomposition,
    rank: usize,
    /// The stencil ([`Self::neighbours`]).
    neighbours: Vec<usize>,
    /// Every other rank.
    others: Vec<usize>,
    send: Vec<Vec<u8>>,
    receive: Vec<Vec<u8>>,
    /// Ghosts of this rank's own particles on itself (periodic images).
    own: Vec<u8>,
    keep: Vec<bool>,
    counts: Vec<usize>,
    order: Vec<u32>,
    destinations: Vec<(usize, [i8; 3])>,
    scratch: Scratch,
    /// Per neighbour, then for the rank itself (last): the (index, shift)
    /// of every ghost sent at the last build, in message order.
    sent: Vec<Vec<(u32, [i8; 3])>>,
    /// Ghosts received at the last build per neighbour, then from itself.
    received: Vec<usize>,
    /// `place[a]`: where the a-th ghost in arrival order went in the sorted set.
    place: Vec<u32>,
    /// The particle count the ghosts were built from (None: not built).
    built: Option<usize>,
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

    fn check_transport<T: Transport>(&self, t: &T) -> Result<(), ExchangeError> {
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
    fn abort<T: Transport>(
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
        let keep = &self.keep;
        retain(&mut p.id, keep);
        retain(&mut p.position, keep);
        retain(&mut p.velocity, keep);
        retain(&mut p.angular_velocity, keep);
        retain(&mut p.force, keep);
        retain(&mut p.torque, keep);
        retain(&mut p.radius, keep);
        retain(&mut p.mass, keep);
        retain(&mut p.inv_mass, keep);
        retain(&mut p.inv_inertia, keep);
        retain(&mut p.material, keep);
        retain(&mut p.group, keep);
        retain(&mut p.free, keep);
        retain(&mut p.dissipated, keep);
        retain(&mut p.dissipated_total, keep);
        match &mut p.orientation {
            Orientation::Untracked => {}
            Orientation::Planar(t) => retain(t, keep),
            Orientation::Spatial(q) => retain(q, keep),
        }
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
            let (o, s) = (&self.order, &mut self.scratch);
            gather(&mut p.id, o, &mut s.u32);
            gather(&mut p.position, o, &mut s.vec3);
            gather(&mut p.velocity, o, &mut s.vec3);
            gather(&mut p.angular_velocity, o, &mut s.vec3);
            gather(&mut p.force, o, &mut s.vec3);
            gather(&mut p.torque, o, &mut s.vec3);
            gather(&mut p.radius, o, &mut s.f64);
            gather(&mut p.mass, o, &mut s.f64);
            gather(&mut p.inv_mass, o, &mut s.f64);
            gather(&mut p.inv_inertia, o, &mut s.f64);
            gather(&mut p.material, o, &mut s.u16);
            gather(&mut p.group, o, &mut s.u16);
            gather(&mut p.free, o, &mut s.bool);
            gather(&mut p.dissipated, o, &mut s.f64);
            gather(&mut p.dissipated_total, o, &mut s.f64);
            gather_orientation(&mut p.orientation, o, s);
        }
        self.built = None;
        Ok(Migrated { sent, received })
    }

    /// Rebuilds `ghosts` from scratch: every particle of `particles` (this
    /// rank's, after [`Self::migrate`]) goes, with its image shift, to every
    /// rank [`Decomposition::ghost_destinations`] names, itself included for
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
        gather_orientation(&mut g.orientation, o, s);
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
