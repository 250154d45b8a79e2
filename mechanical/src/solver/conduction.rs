//! The conduction pair list handed to the thermal unit (docs/coupling.md).

use super::parts::{PairKey, RigidLink};
use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::models::contact::{ContactModel, ContactVisitor, PairTable};
use crate::particles::ParticleSet;
use crate::wall::WALL_RADIUS;
use rayon::prelude::*;

/// The conduction pair list of docs/coupling.md "The pair list": every
/// neighbour-list pair, every intact joint and every rigid link (a pair of one
/// solid inside one rigid group, conducting as its joint would), once each,
/// sorted by (id_i, id_j) with id_i < id_j (ids from 0, the input order).
///
/// A joint or a rigid link: `radius` = r_b = f min(R_i, R_j), f its law's conduction radius
/// factor (`ThermalCoupling::conduction_radius_factor`, 1 without it),
/// `length` = L_b = |x_j − x_i|.
/// A contact (touching or not): `radius` = the contact model's contact radius
/// (both models: a = √(R* δ), R* = R_i R_j/(R_i + R_j)), δ = R_i + R_j −
/// |x_j − x_i| (minimum image), a = 0 when δ ≤ 0; `length` = 0.
///
/// Then, for each wall held at a temperature (w-th of them, in the scene's
/// order), the pairs (id_i, N + w) of the particles within the Verlet skin
/// of its surface (`walls::WallCandidates`), by id: `radius` the contact
/// model's contact radius with R_j = [`WALL_RADIUS`] and δ = R_i − s (s the
/// centre's distance to the surface), 0 when not touching; `length` = 0.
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

impl MechanicalSolver {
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
        let factor = self
            .thermal
            .as_ref()
            .map_or(&[][..], |t| &t.spec.conduction_radius_factor[..]);
        self.table.visit(Radii {
            particles: &self.particles,
            shifts: &self.shifts,
            keys,
            factor,
            out,
        });
        self.wall_conduction_pairs(out);
    }

    /// Appends the pairs of the walls held at a temperature (see
    /// [`ConductionPairs`]). Cost O(N) per such wall; no allocation between
    /// neighbour builds.
    fn wall_conduction_pairs(&mut self, out: &mut ConductionPairs) {
        if self.walls.iter().all(|w| w.conduction.is_none()) {
            return;
        }
        let contact_radius = self.table.visit(ContactRadius);
        let (p, builds, skin) = (
            &self.particles,
            self.neighbours.builds,
            self.neighbours.skin,
        );
        let n = p.len();
        let mut node = n as u32;
        for wall in &mut self.walls {
            let Some(c) = wall.conduction.as_mut() else {
                continue;
            };
            let (spec, shift) = (&wall.spec, wall.body.displacement);
            let gap = |i: usize| {
                spec.gap(&p.position[i], &shift)
                    .map_or(f64::INFINITY, |g| g.0)
            };
            // a particle outside the members touches it: more touch in all
            // than among the members
            let touching = |i: &u32| gap(*i as usize) < p.radius[*i as usize];
            let stale = c.built != Some(builds)
                || (0..n as u32).filter(touching).count()
                    > c.members.iter().filter(|i| touching(i)).count();
            if stale {
                c.members.clear();
                c.members.extend(
                    (0..n as u32).filter(|&i| gap(i as usize) < p.radius[i as usize] + skin),
                );
                c.members.sort_unstable_by_key(|&i| p.id[i as usize]);
                c.built = Some(builds);
            }
            for &i in &c.members {
                let i = i as usize;
                let overlap = p.radius[i] - gap(i);
                out.i.push(p.id[i]);
                out.j.push(node);
                out.radius.push(if overlap > 0.0 {
                    contact_radius(p.radius[i], WALL_RADIUS, overlap)
                } else {
                    0.0
                });
                out.length.push(0.0);
            }
            node += 1;
        }
    }

    /// Sorts the neighbour pairs, intact joints and rigid links by (id_i,
    /// id_j), a joint or link replacing the neighbour entry of the same pair.
    fn sort_pairs(&mut self) {
        let (p, nl) = (&self.particles, &self.neighbours);
        let keys = &mut self.pair_order.keys;
        keys.clear();
        let ordered = |a: u32, b: u32| {
            let (x, y) = (p.id[a as usize], p.id[b as usize]);
            (x.min(y), x.max(y))
        };
        let links = &self.pair_order.rigid_links;
        if !links.is_empty() {
            let index = &mut self.pair_order.index;
            index.resize(p.len(), 0);
            p.fill_index_of_id(index);
            for &RigidLink { ids, law } in links {
                let (i, j) = (index[ids.0 as usize], index[ids.1 as usize]);
                let d = p.position[j as usize] - p.position[i as usize];
                keys.push(PairKey {
                    ids,
                    kind: 0,
                    i,
                    j,
                    shift: self.domain.image_code(&d),
                    law,
                });
            }
        }
        if let Some(b) = &self.bonds {
            for k in (0..b.len()).filter(|&k| b.intact[k]) {
                keys.push(PairKey {
                    ids: ordered(b.i[k], b.j[k]),
                    kind: 0,
                    i: b.i[k],
                    j: b.j[k],
                    shift: b.shift[k],
                    law: b.law[k],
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
                    law: 0,
                });
            }
        }
        // keys are unique (kind included): the order is the same for any thread count
        keys.par_sort_unstable();
        keys.dedup_by_key(|k| k.ids);
    }
}

/// The contact model's contact radius a(R_i, R_j, δ).
struct ContactRadius;

impl ContactVisitor for ContactRadius {
    type Output = fn(f64, f64, f64) -> f64;

    fn visit<M: ContactModel>(self, _: &PairTable<M::Pair>) -> Self::Output {
        M::contact_radius
    }
}

/// Fills the radius and length of every conduction pair, with the contact
/// model's contact radius.
struct Radii<'a> {
    particles: &'a ParticleSet,
    shifts: &'a [Vec3; 27],
    keys: &'a [PairKey],
    /// Per law; empty: 1.
    factor: &'a [f64],
    out: &'a mut ConductionPairs,
}

impl ContactVisitor for Radii<'_> {
    type Output = ();

    fn visit<M: ContactModel>(self, _: &PairTable<M::Pair>) {
        let Radii {
            particles: p,
            shifts,
            keys,
            factor,
            out,
        } = self;
        out.radius
            .par_iter_mut()
            .zip(out.length.par_iter_mut())
            .zip(keys.par_iter())
            .for_each(|((radius, length), k)| {
                let (i, j) = (k.i as usize, k.j as usize);
                let d = (p.position[j] + shifts[k.shift as usize] - p.position[i]).norm();
                let (ri, rj) = (p.radius[i], p.radius[j]);
                if k.kind == 0 {
                    *radius = ri.min(rj) * factor.get(k.law as usize).copied().unwrap_or(1.0);
                    *length = d;
                } else {
                    let overlap = ri + rj - d;
                    *radius = if overlap > 0.0 {
                        M::contact_radius(ri, rj, overlap)
                    } else {
                        0.0
                    };
                    *length = 0.0;
                }
            });
    }
}
