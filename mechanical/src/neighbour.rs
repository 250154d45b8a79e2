//! Broad phase: linked cells with a Verlet skin (Allen & Tildesley §5.3).
//!
//! Cells are at least 2 R_max + skin wide; each particle keeps the partners
//! j > i within R_i + R_j + skin (a half list, CSR by particle). The list is
//! rebuilt once any particle has moved more than skin / 2 since the last build,
//! which guarantees that no contact is missed in between. Building costs
//! O(N) for bounded density; between builds a step costs one O(N) displacement
//! check. Periodic images are resolved at build time: each pair stores the
//! image shift that gives the minimum-image separation.

use crate::Vec3;
use crate::bond::BondSet;
use crate::cells::CellGrid;
use crate::domain::{Dimension, Domain};
use crate::error::SetupError;
use crate::models::contact::{ContactModel, PairTable};
use crate::parallel::{Bounds, CHUNK};
use crate::particles::ParticleSet;
use rayon::prelude::*;

/// What a neighbour pair was at the last force computation (one byte: with
/// it a [`PairEntry`] is 16 bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum PairState {
    /// Apart: its slot and history are zero.
    Apart,
    /// Touching: the contact law acted on it.
    Touching,
    /// Held by an intact joint that excludes contact (DESIGN.md §2: a joined
    /// pair feels its joint alone): the contact law gives it no force, no
    /// damping, no friction history and no energy (its slot and history stay
    /// zero) until the joint breaks ([`NeighbourList::mark_joined`],
    /// [`NeighbourList::release_broken`]).
    Joined,
}

/// One neighbour pair (i, j) with j > i; i is implied by the CSR row.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairEntry {
    pub j: u32,
    /// Index into [`Domain::image_shifts`].
    pub shift: u8,
    /// Index into the [`PairTable`].
    pub params: u16,
    /// The contact model's constant of the pair ([`ContactModel::pair_constant`];
    /// the linear law: 2 α √(K M_ij)).
    pub constant: f64,
    /// Apart, touching or joined at the last force computation.
    pub state: PairState,
}

/// What a neighbour build stores per pair besides its geometry: the index of
/// its pair of materials in the pair table, and the model's constant.
pub trait PairRule: Sync {
    fn entry(&self, material_i: u16, material_j: u16, m_eq: f64) -> (u16, f64);
}

/// The pair table of a contact model as a [`PairRule`].
pub struct ModelRule<'a, M: ContactModel>(pub &'a PairTable<M::Pair>);

impl<M: ContactModel> PairRule for ModelRule<'_, M> {
    #[inline]
    fn entry(&self, material_i: u16, material_j: u16, m_eq: f64) -> (u16, f64) {
        let params = self.0.index(material_i, material_j);
        (params, M::pair_constant(self.0.get(params), m_eq))
    }
}

/// No pair constants: a list for the geometry only.
pub struct GeometryOnly;

impl PairRule for GeometryOnly {
    fn entry(&self, _: u16, _: u16, _: f64) -> (u16, f64) {
        (0, 0.0)
    }
}

/// What a far pair (one whose second particle lies beyond the next chunk)
/// hands to its second particle j.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairSlot {
    pub force_j: Vec3,
    pub torque_j: Vec3,
    /// j's half of the energy the contact dissipated over the last step.
    pub dissipated_j: f64,
}

/// Image code of no periodic shift (see [`Domain::image_shifts`]).
const NO_SHIFT: u8 = 13;

/// Most particles in one chunk of the force loop: pairs reaching further
/// than the next chunk go through slots ([`PairSlot`]).
pub const MAX_CHUNK: usize = 1 << 16;

#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    pub skin: f64,
    /// CSR row starts: pairs of particle i are `start[i]..start[i + 1]`.
    pub start: Vec<u32>,
    pub pairs: Vec<PairEntry>,
    /// Tangential spring elongations per pair; empty when no pair has friction.
    pub history: Vec<Vec3>,
    /// The chunks of the force loop, fixed by the data: at least [`CHUNK`]
    /// particles each (but the last), and long enough that the pairs of
    /// chunk c without an image shift reach no further than chunk c + 1
    /// (up to [`MAX_CHUNK`] particles). `far[c]` counts the far pairs before
    /// chunk c.
    #[serde(skip)]
    pub chunks: Bounds,
    /// The two phases of the force loop: phase 0 is chunks (0, 1), (2, 3), …,
    /// phase 1 chunks (0), (1, 2), (3, 4), …; in each piece the first chunk's
    /// pairs are computed and add to both chunks' particles.
    #[serde(skip)]
    pub phases: [Bounds; 2],
    /// The far pairs, ascending: pairs whose second particle lies beyond the
    /// chunk after its first's.
    #[serde(skip)]
    pub far_pairs: Vec<u32>,
    /// One per far pair: its second particle's share. Unlike the chunks,
    /// phases, far pairs and their transpose (derived from the pairs by
    /// [`Self::derive_chunks`], not saved), saved in a checkpoint.
    pub slots: Vec<PairSlot>,
    /// Transposed far pairs: the slots in which particle j is the second
    /// member, ascending.
    #[serde(skip)]
    pub incoming_start: Vec<u32>,
    #[serde(skip)]
    pub incoming: Vec<u32>,
    reference: Vec<Vec3>,
    grid: CellGrid,
    cell_start: Vec<u32>,
    pub builds: u64,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    /// Interaction range of the cells: 2 R_max + skin.
    pub fn cutoff(&self, particles: &ParticleSet) -> f64 {
        2.0 * particles.radius.iter().cloned().fold(0.0, f64::max) + self.skin
    }

    /// Refuses periodic axes too short for three cells (a pair would then be
    /// seen through two images).
    pub fn check_domain(&self, domain: &Domain, particles: &ParticleSet) -> Result<(), SetupError> {
        self.check_domain_for(domain, particles.radius.iter().cloned().fold(0.0, f64::max))
    }

    /// [`Self::check_domain`] for particles whose largest radius is `r_max`.
    pub fn check_domain_for(&self, domain: &Domain, r_max: f64) -> Result<(), SetupError> {
        let cutoff = 2.0 * r_max + self.skin;
        for a in 0..3 {
            if domain.periodic[a] && domain.length(a) < 3.0 * cutoff {
                return Err(SetupError::invalid(
                    "domain.periodic",
                    format!(
                        "periodic axis {} is {:e} long; it must be at least 3 × (2 R_max + skin) = {:e}",
                        ["x", "y", "z"][a],
                        domain.length(a),
                        3.0 * cutoff
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Positions at the last build, and the squared displacement (skin/2)²
    /// beyond which the list must be rebuilt.
    pub fn rebuild_check(&self) -> (&[Vec3], f64) {
        (&self.reference, 0.25 * self.skin * self.skin)
    }

    /// [`Self::rebuild_check`] when radii have grown by up to `growth` since
    /// the last build: a pair out of the list can touch only once
    /// d_i + d_j + g_i + g_j > skin, so the limit is (skin/2 − growth)²; a
    /// negative limit (growth ≥ skin/2) makes every particle beyond it.
    pub fn rebuild_check_grown(&self, growth: f64) -> (&[Vec3], f64) {
        let limit = 0.5 * self.skin - growth.max(0.0);
        (
            &self.reference,
            if limit > 0.0 { limit * limit } else { -1.0 },
        )
    }

    /// Cell grid for the current positions (wrapped on periodic axes), and
    /// the spatial order of the particles: by cell, then by id.
    pub fn spatial_order(&mut self, domain: &Domain, particles: &ParticleSet) -> Vec<u32> {
        let cutoff = self.cutoff(particles);
        let n = particles.len();
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for x in &particles.position {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        let mut grid = CellGrid::default();
        for a in 0..3 {
            let (origin, extent) = if domain.periodic[a] {
                (domain.lower[a], domain.length(a))
            } else {
                (lo[a], (hi[a] - lo[a]).max(0.0))
            };
            let inactive = domain.dimension == Dimension::Two && a == 1;
            let count = if inactive {
                1
            } else {
                ((extent / cutoff).floor() as usize).max(1)
            };
            grid.origin[a] = origin;
            grid.count[a] = count;
            grid.size[a] = if extent > 0.0 {
                extent / count as f64
            } else {
                cutoff
            };
        }
        // Keep the cell count bounded when a few particles fly far away (or
        // a periodic box is far larger than the particles): halve the
        // longest open axis, then the longest periodic one (its cells still
        // tile the period).
        let limit = (8 * n).max(27);
        let cells = |g: &CellGrid| g.count.iter().fold(1usize, |p, &c| p.saturating_mul(c));
        while cells(&grid) > limit {
            let Some(a) = (0..3)
                .filter(|&a| grid.count[a] > 1)
                .max_by_key(|&a| (!domain.periodic[a], grid.count[a]))
            else {
                break;
            };
            grid.count[a] = grid.count[a].div_ceil(2);
            grid.size[a] = if domain.periodic[a] {
                domain.length(a) / grid.count[a] as f64
            } else {
                grid.size[a] * 2.0
            };
        }
        self.grid = grid;
        let mut keyed: Vec<(u32, u32, u32)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let c = self.grid.linear(self.grid.coord(&particles.position[i]));
                (c as u32, particles.id[i], i as u32)
            })
            .collect();
        keyed.par_sort_unstable();
        keyed.into_iter().map(|(_, _, i)| i).collect()
    }

    /// Builds the pair list for particles already in spatial order (see
    /// [`Self::spatial_order`]); `carried` are tangential elongations of the
    /// previous list keyed by (id_a < id_b); `rule` gives each pair's table
    /// index and constant.
    pub fn build<R: PairRule>(
        &mut self,
        domain: &Domain,
        particles: &ParticleSet,
        rule: &R,
        carried: &[((u32, u32), Vec3)],
        with_history: bool,
    ) {
        self.fill_cells(particles);
        let chunks = self.find_pairs(domain, particles, rule);
        self.assemble(&chunks);
        self.derive_chunks(particles.len());
        self.slots.clear();
        self.slots.resize(self.far_pairs.len(), PairSlot::default());
        self.carry_in_history(particles, carried, with_history);
        self.reference.clear();
        self.reference.extend_from_slice(&particles.position);
        self.builds += 1;
    }

    /// Counting sort of the particles (already in cell order) into the cells:
    /// particles of cell c are `cell_start[c]..cell_start[c + 1]`.
    fn fill_cells(&mut self, particles: &ParticleSet) {
        let grid = &self.grid;
        let ncell = grid.count.iter().product::<usize>();
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for x in &particles.position {
            self.cell_start[grid.linear(grid.coord(x)) + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
    }

    /// The pairs (i, j > i) within R_i + R_j + skin, per fixed chunk of
    /// particles (in parallel), each row closest partner first.
    fn find_pairs<R: PairRule>(
        &self,
        domain: &Domain,
        particles: &ParticleSet,
        rule: &R,
    ) -> Vec<(Vec<u32>, Vec<PairEntry>)> {
        let n = particles.len();
        let (grid, cell_start, skin) = (&self.grid, &self.cell_start, self.skin);
        let planar = domain.dimension == Dimension::Two;
        let shifts = domain.image_shifts();
        let mass_of = |i: usize| (particles.free[i], particles.mass[i]);
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut counts = Vec::with_capacity(CHUNK);
                let mut list = Vec::with_capacity(CHUNK * 8);
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let before = list.len();
                    let xi = particles.position[i];
                    let ri = particles.radius[i];
                    grid.for_each_stencil_cell(
                        grid.coord(&xi),
                        domain.periodic,
                        planar,
                        |lc, shift_code| {
                            let shift = shifts[shift_code as usize];
                            for j in cell_start[lc] as usize..cell_start[lc + 1] as usize {
                                if j <= i {
                                    continue;
                                }
                                let (fi, mi) = mass_of(i);
                                let (fj, mj) = mass_of(j);
                                if !fi && !fj && particles.group[i] == particles.group[j] {
                                    continue;
                                }
                                let d = particles.position[j] + shift - xi;
                                let reach = ri + particles.radius[j] + skin;
                                if d.norm_squared() >= reach * reach {
                                    continue;
                                }
                                let m_eq = match (fi, fj) {
                                    (true, true) | (false, false) => mi * mj / (mi + mj),
                                    (true, false) => mi,
                                    (false, true) => mj,
                                };
                                let (params, constant) =
                                    rule.entry(particles.material[i], particles.material[j], m_eq);
                                list.push(PairEntry {
                                    j: j as u32,
                                    shift: shift_code,
                                    params,
                                    constant,
                                    state: PairState::Touching,
                                });
                            }
                        },
                    );
                    // closest partners first: the pairs in contact lead each row,
                    // which keeps the touching test of the force loop predictable
                    let gap = |e: &PairEntry| {
                        let j = e.j as usize;
                        (particles.position[j] + shifts[e.shift as usize] - xi).norm()
                            - ri
                            - particles.radius[j]
                    };
                    list[before..]
                        .sort_unstable_by(|a, b| gap(a).total_cmp(&gap(b)).then(a.j.cmp(&b.j)));
                    counts.push((list.len() - before) as u32);
                }
                (counts, list)
            })
            .collect()
    }

    /// The chunks' pairs concatenated in order into the CSR rows.
    fn assemble(&mut self, chunks: &[(Vec<u32>, Vec<PairEntry>)]) {
        self.start.clear();
        self.start.push(0);
        self.pairs.clear();
        for (counts, list) in chunks {
            for &k in counts {
                let last = *self.start.last().unwrap_or(&0);
                self.start.push(last + k);
            }
            self.pairs.extend_from_slice(list);
        }
    }

    /// The chunks of the force loop ([`Self::chunks`]), cut greedily: chunk
    /// c + 1 ends at the furthest unshifted partner of chunk c, or [`CHUNK`]
    /// particles on, whichever is further (at most [`MAX_CHUNK`]); then the far
    /// pairs and the two phases. O(pairs), serial.
    fn cut_chunks(&mut self, n: usize) {
        let mut bounds = vec![0];
        if n > 0 {
            let reach = |i0: usize, i1: usize| {
                self.pairs[self.start[i0] as usize..self.start[i1] as usize]
                    .iter()
                    .filter(|e| e.shift == NO_SHIFT)
                    .map(|e| e.j as usize + 1)
                    .max()
                    .unwrap_or(0)
            };
            let (mut b0, mut b1) = (0, n.min(CHUNK));
            bounds.push(b1);
            while b1 < n {
                let b2 = reach(b0, b1).max(b1 + CHUNK).min(b1 + MAX_CHUNK).min(n);
                bounds.push(b2);
                (b0, b1) = (b1, b2);
            }
        }
        let count = bounds.len() - 1;
        self.far_pairs.clear();
        let mut far = vec![0];
        for c in 0..count {
            let limit = bounds[(c + 2).min(count)] as u32;
            for p in self.start[bounds[c]]..self.start[bounds[c + 1]] {
                if self.pairs[p as usize].j >= limit {
                    self.far_pairs.push(p);
                }
            }
            far.push(self.far_pairs.len());
        }
        self.chunks = Bounds {
            chunk: (0..=count).collect(),
            pair: bounds.iter().map(|&b| self.start[b] as usize).collect(),
            particle: bounds,
            far,
        };
        let leads = |first: usize| {
            let mut at = vec![0];
            at.extend((first..count).step_by(2));
            at.push(count);
            at.dedup();
            self.chunks.merged(&at)
        };
        self.phases = [leads(2), leads(1)];
    }

    /// The slots of the far pairs by second particle ([`Self::incoming`]).
    fn transpose_far(&mut self, n: usize) {
        self.incoming_start.clear();
        self.incoming_start.resize(n + 1, 0);
        for &p in &self.far_pairs {
            self.incoming_start[self.pairs[p as usize].j as usize + 1] += 1;
        }
        for k in 0..n {
            self.incoming_start[k + 1] += self.incoming_start[k];
        }
        self.incoming.clear();
        self.incoming.resize(self.incoming_start[n] as usize, 0);
        let mut fill: Vec<u32> = self.incoming_start[..n].to_vec();
        for (slot, &p) in self.far_pairs.iter().enumerate() {
            let j = self.pairs[p as usize].j as usize;
            self.incoming[fill[j] as usize] = slot as u32;
            fill[j] += 1;
        }
    }

    /// The chunks, phases, far pairs and their transpose from the pairs, as a
    /// build makes them (the slots are left as they are): at a build, and
    /// for a list restored from a checkpoint, which does not hold them.
    /// O(pairs).
    pub fn derive_chunks(&mut self, n: usize) {
        self.cut_chunks(n);
        self.transpose_far(n);
    }

    /// The slot of pair `p`, if it is a far pair. O(log far pairs).
    pub fn slot_of(&self, p: usize) -> Option<usize> {
        self.far_pairs.binary_search(&(p as u32)).ok()
    }

    /// Tangential spring history per pair (when friction is on), with the
    /// elongations `carried` over from the previous list.
    fn carry_in_history(
        &mut self,
        particles: &ParticleSet,
        carried: &[((u32, u32), Vec3)],
        with_history: bool,
    ) {
        self.history.clear();
        if !with_history {
            return;
        }
        self.history.resize(self.pairs.len(), Vec3::zeros());
        if carried.is_empty() {
            return;
        }
        let ids = &particles.id;
        for i in 0..particles.len() {
            for p in self.start[i] as usize..self.start[i + 1] as usize {
                let (a, b) = (ids[i], ids[self.pairs[p].j as usize]);
                let (key, sign) = if a < b { ((a, b), 1.0) } else { ((b, a), -1.0) };
                if let Ok(k) = carried.binary_search_by(|(c, _)| c.cmp(&key)) {
                    self.history[p] = carried[k].1 * sign;
                }
            }
        }
    }

    /// Marks every pair held by an intact joint that excludes contact
    /// ([`BondSet::excludes_contact`]) as [`PairState::Joined`]; called after
    /// each build (pairs come out of it touching) and once the joints exist.
    /// O(joints × row length), serial; nothing without joints.
    pub fn mark_joined(&mut self, bonds: &BondSet) {
        for b in 0..bonds.len() {
            if bonds.intact[b] && bonds.excludes_contact(b) {
                self.set_joined(bonds.i[b], bonds.j[b], true);
            }
        }
    }

    /// Makes the pairs of the joints broken by the last joint computation
    /// (their slot says `broke`) ordinary pairs again: apart until the next
    /// contact computation finds them touching. O(joints), serial; call it
    /// only when some joint broke.
    pub fn release_broken(&mut self, bonds: &BondSet) {
        for b in 0..bonds.len() {
            if bonds.slots[b].broke {
                self.set_joined(bonds.i[b], bonds.j[b], false);
            }
        }
    }

    /// Marks the pair of particles `a` and `b` (indices, either order)
    /// joined (its slot and history cleared) or, if it was
    /// joined, apart. Nothing if the pair is not in the list (a gap beyond the
    /// skin). O(row length): a periodic pair is in the list through one image
    /// only (`check_domain`).
    pub fn set_joined(&mut self, a: u32, b: u32, joined: bool) {
        let (i, j) = (a.min(b) as usize, a.max(b));
        let row = self.start[i] as usize..self.start[i + 1] as usize;
        let Some(p) = row.into_iter().find(|&p| self.pairs[p].j == j) else {
            return;
        };
        let e = &mut self.pairs[p];
        if joined {
            e.state = PairState::Joined;
            if let Some(k) = self.slot_of(p) {
                self.slots[k] = PairSlot::default();
            }
            if let Some(h) = self.history.get_mut(p) {
                *h = Vec3::zeros();
            }
        } else if e.state == PairState::Joined {
            e.state = PairState::Apart;
        }
    }

    /// Tangential elongations of the touching pairs, keyed by (id_a < id_b),
    /// sorted, to carry over a rebuild.
    pub fn carry_history(&self, particles: &ParticleSet) -> Vec<((u32, u32), Vec3)> {
        let mut carried = Vec::new();
        if self.history.is_empty() {
            return carried;
        }
        for i in 0..self.start.len().saturating_sub(1) {
            for p in self.start[i] as usize..self.start[i + 1] as usize {
                let h = self.history[p];
                if h != Vec3::zeros() {
                    let (a, b) = (particles.id[i], particles.id[self.pairs[p].j as usize]);
                    carried.push(if a < b { ((a, b), h) } else { ((b, a), -h) });
                }
            }
        }
        carried.sort_unstable_by_key(|x| x.0);
        carried
    }
}
