//! Solid joints (paper Fig. 1, eq. 5–6): elastic links whose ends are grip
//! points on the two particle surfaces, on the initial line of centres; the
//! grip points move and rotate with their particles.
//!
//! With n the current line of centres, L = |x_j − x_i| − R_i − R_j the
//! surface gap on it (L₀ at set-up, the initial grip-to-grip gap), d = g_j −
//! g_i the grip-to-grip vector and l = d − (d·n) n its tangential part: the
//! scene's bond law ([`crate::models::bond`]) gives F₁ and F₂ from δ = L₀ − L
//! and l (the paper's law: F₁ = K δ − 2α√(K M_ij) L̇, F₂ = k l, eq. 5). The
//! normal force −F₁ n on i acts through the centres, F₂ at the grip g_i, so
//! bonds carry torques; since n turns with the centres, the centres carry
//! F₂ (1 − d·n/|r|) and the grips' torques F₂ (r = x_j − x_i): the force
//! conjugate to l, so that a joint across a gap (tolerance ≳ 0.1) conserves
//! energy and angular momentum. L is measured on the centres, not between the grips
//! (d·n, the same to second order in the grips' turn): a joined pair feels its
//! joint alone (DESIGN.md §2), and a gap between the grips would let two
//! discs turning like gears (grips turning the same way round the pair, d
//! staying along n and shortening by 2R(1 − cos θ)) pass through each other
//! unresisted. A
//! bond breaks in traction by the law's rupture criterion (eq. 6), in
//! compression only by a compressive strength the law is given; a broken bond is gone for good and its elastic energy is released as
//! dissipation.
//!
//! With thermal coupling (`setup::ThermalCoupling`) a joint also carries a
//! softening factor s ∈ [0, 1] that multiplies K, k and the rupture forces, and
//! its rest state follows the particle radii (see [`JointThermal`]).

use crate::Vec3;
use crate::domain::Domain;
use crate::models::bond::{BondLaw, BondLaws, BondVisitor, JointKinematics};
use crate::orientation::Orientation;
use crate::particles::ParticleSet;
use crate::softening::Normalised;
use rayon::prelude::*;

/// Result of one bond over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BondSlot {
    /// Force on i (the force on j is its opposite).
    pub force_i: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
    /// Signed normal force F₁ (negative in traction) and |F₂|.
    pub normal_force: f64,
    pub tangential_force: f64,
    pub elastic_energy: f64,
    /// Damping over the step, plus the elastic energy released if it broke.
    pub dissipated: f64,
    /// Elastic energy released by breaking this step.
    pub released: f64,
    pub broke: bool,
}

/// Structure-of-arrays bond storage; absent from a scene without solids.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct BondSet {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub law: Vec<u16>,
    /// Grip offsets in the body frames of i and j.
    pub grip_i: Vec<Vec3>,
    pub grip_j: Vec<Vec3>,
    /// L₀
    pub rest_gap: Vec<f64>,
    /// The law's constant per joint ([`BondLaw::joint_constant`]; the paper's
    /// law: 2 α √(K M_ij)).
    pub constant: Vec<f64>,
    pub shift: Vec<u8>,
    pub intact: Vec<bool>,
    pub slots: Vec<BondSlot>,
    pub laws: BondLaws,
    /// Per law: its solid and its name (`joint_laws::LawTable`); empty when
    /// law index = solid index.
    pub law_solid: Vec<u16>,
    pub law_names: Vec<String>,
    /// Per law: whether its joints, while intact, exclude contact between
    /// their particles (the rule; `SolidSpec::contact_while_bonded` = false);
    /// empty: every law does.
    pub law_excludes_contact: Vec<bool>,
    /// Per particle (in particle order): intact bonds now and at set-up, solid index.
    pub count: Vec<u16>,
    pub initial_count: Vec<u16>,
    pub solid: Vec<u16>,
    /// Incidence lists: bond index × 2 + side (0: particle is i, 1: it is j).
    pub incidence_start: Vec<u32>,
    pub incidence: Vec<u32>,
    pub broken: u64,
    /// Of the broken joints, those broken in compression (by the law's
    /// compressive strength).
    #[serde(default)]
    pub crushed: u64,
    /// Set-up rest state and softening, in a scene with thermal coupling only.
    pub thermal: Option<JointThermal>,
}

/// What the joints of a scene with thermal coupling keep besides the law.
///
/// With f = R/R⁰ the radius factor of each particle, the grip offsets are
/// f_i a_i⁰ and f_j a_j⁰ and the rest gap is L₀ = ½(f_i + f_j) L₀⁰, so the
/// rest centre distance of a straight joint, f_i R_i⁰ + L₀ + f_j R_j⁰, is
/// exactly f D⁰ when both ends share f: a bar heated uniformly lengthens by
/// β ΔT × its length. The softening s multiplies K, k and the rupture forces;
/// the damping coefficient 2α√(K M_ij) keeps its set-up value.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct JointThermal {
    /// Grip offsets (body frames) and L₀ at T_ref, the set-up values.
    pub grip_i: Vec<Vec3>,
    pub grip_j: Vec<Vec3>,
    pub rest_gap: Vec<f64>,
    /// s per joint (its law's [`crate::softening::SofteningLaw::factor`]), 1 without softening.
    pub softening: Vec<f64>,
    /// Elastic energy released by the last change of s, per joint (scratch).
    released: Vec<f64>,
}

/// What [`BondSet::apply_temperatures`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Softened {
    /// Elastic energy lost (negative when joints stiffened back).
    pub released: f64,
    /// Joints broken because s reached 0.
    pub broken: u64,
    /// Joints whose s changed (the broken ones included).
    pub changed: u64,
}

impl BondSet {
    /// Creates joints between the pairs given (indices in particle order).
    pub fn new(
        particles: &ParticleSet,
        domain: &Domain,
        pairs: &[(u32, u32, u16)],
        laws: BondLaws,
        solid_of: Vec<u16>,
    ) -> BondSet {
        let mut b = BondSet {
            laws,
            solid: solid_of,
            ..Default::default()
        };
        for &(i, j, law) in pairs {
            let (iu, ju) = (i as usize, j as usize);
            let d = domain.minimum_image(particles.position[ju] - particles.position[iu]);
            let dist = d.norm();
            let n = d / dist;
            let (ri, rj) = (particles.radius[iu], particles.radius[ju]);
            let (mi, mj) = (particles.mass[iu], particles.mass[ju]);
            let m_eq = match (particles.free[iu], particles.free[ju]) {
                (true, false) => mi,
                (false, true) => mj,
                _ => mi * mj / (mi + mj),
            };
            b.i.push(i);
            b.j.push(j);
            b.law.push(law);
            b.grip_i
                .push(particles.orientation.rotate_inverse(iu, &(n * ri)));
            b.grip_j
                .push(particles.orientation.rotate_inverse(ju, &(-n * rj)));
            b.rest_gap.push(dist - ri - rj);
            b.constant.push(b.laws.joint_constant(law as usize, m_eq));
            b.shift
                .push(domain.image_code(&(particles.position[ju] - particles.position[iu])));
            b.intact.push(true);
        }
        b.slots = vec![BondSlot::default(); b.i.len()];
        b.count = vec![0; particles.len()];
        for (&i, &j) in b.i.iter().zip(&b.j) {
            b.count[i as usize] += 1;
            b.count[j as usize] += 1;
        }
        b.initial_count = b.count.clone();
        b.index();
        b
    }

    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether joint `b`, while intact, excludes contact between its
    /// particles (its law's [`Self::law_excludes_contact`]).
    #[inline]
    pub fn excludes_contact(&self, b: usize) -> bool {
        self.law_excludes_contact
            .get(self.law[b] as usize)
            .copied()
            .unwrap_or(true)
    }

    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Keeps the set-up rest state for thermal coupling; every s starts at 1.
    pub fn enable_thermal(&mut self) {
        let n = self.len();
        self.thermal = Some(JointThermal {
            grip_i: self.grip_i.clone(),
            grip_j: self.grip_j.clone(),
            rest_gap: self.rest_gap.clone(),
            softening: vec![1.0; n],
            released: vec![0.0; n],
        });
    }

    /// Rest state and softening for the radius factors `factor(i)` = R_i/R_i⁰
    /// and temperatures `temperature(i)` of the particles (by index): grips
    /// f a⁰, L₀ = ½(f_i + f_j) L₀⁰, s = `softening[law]`.factor(T̄) with
    /// T̄ = ½(T_i + T_j) (1 without a law), never above the joint's s before:
    /// softening is not undone on cooling. The caller has checked that no s
    /// is negative ([`Self::first_negative_softening`]).
    ///
    /// A change of s from s₀ to s₁ scales the joint's stored elastic energy E
    /// (at the positions of the last force computation) to E s₁/s₀; the
    /// difference E (1 − s₁/s₀) is released, half into `pending[i]` and
    /// `dissipated_total[i]` of each end. A joint whose s reaches 0 breaks.
    /// Does nothing without [`Self::enable_thermal`].
    #[allow(clippy::too_many_arguments)]
    pub fn apply_temperatures<F, T>(
        &mut self,
        factor: F,
        temperature: T,
        softening: &[Option<Normalised>],
        pending: &mut [f64],
        dissipated_total: &mut [f64],
        scratch: &mut Vec<f64>,
    ) -> Softened
    where
        F: Fn(usize) -> f64 + Sync,
        T: Fn(usize) -> f64 + Sync,
    {
        let BondSet {
            i,
            j,
            law,
            grip_i,
            grip_j,
            rest_gap,
            intact,
            slots,
            count,
            incidence_start,
            incidence,
            broken,
            thermal,
            ..
        } = self;
        let Some(th) = thermal else {
            return Softened::default();
        };
        let (i, j, law) = (&*i, &*j, &*law);
        let (newly_broken, changed) = grip_i
            .par_iter_mut()
            .zip(grip_j.par_iter_mut())
            .zip(rest_gap.par_iter_mut())
            .zip(intact.par_iter_mut())
            .zip(slots.par_iter_mut())
            .zip(th.softening.par_iter_mut())
            .zip(th.released.par_iter_mut())
            .enumerate()
            .map(|(b, ((((((gi, gj), gap), intact), slot), s), released))| {
                *released = 0.0;
                if !*intact {
                    return (0, 0);
                }
                let (pi, pj) = (i[b] as usize, j[b] as usize);
                let (fi, fj) = (factor(pi), factor(pj));
                *gi = th.grip_i[b] * fi;
                *gj = th.grip_j[b] * fj;
                *gap = 0.5 * (fi + fj) * th.rest_gap[b];
                // s only falls: a joint that cools keeps the lowest s it had
                // (re-stiffening its stored strain would take the energy
                // E (s₁/s₀ − 1) out of the heat, 49 E from the rubbery 0.02)
                let s1 = match &softening[law[b] as usize] {
                    None => 1.0,
                    Some(soft) => {
                        let mean = 0.5 * (temperature(pi) + temperature(pj));
                        soft.at(mean).clamp(0.0, *s)
                    }
                };
                if s1 == *s {
                    return (0, 0);
                }
                let e = slot.elastic_energy;
                let kept = e * (s1 / *s);
                *released = e - kept;
                *s = s1;
                if s1 > 0.0 {
                    slot.elastic_energy = kept;
                    (0, 1)
                } else {
                    *intact = false;
                    *slot = BondSlot {
                        released: e,
                        broke: true,
                        ..Default::default()
                    };
                    (1, 1)
                }
            })
            .reduce(|| (0u64, 0u64), |a, b| (a.0 + b.0, a.1 + b.1));
        *broken += newly_broken;
        let released = &th.released;
        if changed == 0 {
            return Softened::default();
        }
        let intact = &*intact;
        let (incidence_start, incidence) = (&*incidence_start, &*incidence);
        pending
            .par_iter_mut()
            .zip(dissipated_total.par_iter_mut())
            .zip(count.par_iter_mut())
            .enumerate()
            .for_each(|(p, ((pending, total), c))| {
                let mut d = 0.0;
                let mut alive = 0;
                for &code in
                    &incidence[incidence_start[p] as usize..incidence_start[p + 1] as usize]
                {
                    let b = (code >> 1) as usize;
                    d += 0.5 * released[b];
                    alive += intact[b] as u16;
                }
                *pending += d;
                *total += d;
                *c = alive;
            });
        Softened {
            released: crate::parallel::sum(released.len(), scratch, |b| released[b]),
            broken: newly_broken,
            changed,
        }
    }

    /// The first intact joint (in joint order) whose law gives s < 0 at the
    /// mean temperature of its ends, `temperature(i)` by particle index:
    /// (joint, T̄, s). Only laws that can go negative are looked at.
    pub fn first_negative_softening<T>(
        &self,
        temperature: T,
        softening: &[Option<Normalised>],
    ) -> Option<(usize, f64, f64)>
    where
        T: Fn(usize) -> f64 + Sync,
    {
        if !softening.iter().flatten().any(|s| s.law.can_go_negative()) {
            return None;
        }
        (0..self.len())
            .into_par_iter()
            .filter_map(|b| {
                let soft = softening[self.law[b] as usize].as_ref()?;
                if !self.intact[b] || !soft.law.can_go_negative() {
                    return None;
                }
                let t = 0.5 * (temperature(self.i[b] as usize) + temperature(self.j[b] as usize));
                let s = soft.at(t);
                (s < 0.0).then_some((b, t, s))
            })
            .min_by_key(|&(b, ..)| b)
    }

    fn index(&mut self) {
        let n = self.count.len();
        self.incidence_start = vec![0; n + 1];
        for (&i, &j) in self.i.iter().zip(&self.j) {
            self.incidence_start[i as usize + 1] += 1;
            self.incidence_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.incidence_start[k + 1] += self.incidence_start[k];
        }
        let mut fill = self.incidence_start[..n].to_vec();
        self.incidence = vec![0; 2 * self.i.len()];
        for b in 0..self.i.len() {
            for (side, p) in [(0, self.i[b]), (1, self.j[b])] {
                let p = p as usize;
                self.incidence[fill[p] as usize] = 2 * b as u32 + side;
                fill[p] += 1;
            }
        }
    }

    /// Follows a particle reordering `new[k] = old[order[k]]`; `new_index[old]`
    /// is its inverse. Bond shifts are refreshed for the wrapped positions.
    pub fn permute_particles(
        &mut self,
        order: &[u32],
        new_index: &[u32],
        domain: &Domain,
        particles: &ParticleSet,
    ) {
        for k in &mut self.i {
            *k = new_index[*k as usize];
        }
        for k in &mut self.j {
            *k = new_index[*k as usize];
        }
        let apply = |v: &Vec<u16>| order.iter().map(|&o| v[o as usize]).collect::<Vec<u16>>();
        self.count = apply(&self.count);
        self.initial_count = apply(&self.initial_count);
        self.solid = apply(&self.solid);
        self.refresh_shifts(domain, particles);
        self.index();
    }

    /// Minimum-image shift of every bond for the current (wrapped) positions.
    pub fn refresh_shifts(&mut self, domain: &Domain, particles: &ParticleSet) {
        for b in 0..self.i.len() {
            let d = particles.position[self.j[b] as usize] - particles.position[self.i[b] as usize];
            self.shift[b] = domain.image_code(&d);
        }
    }

    /// Computes every intact joint's force into its slot and breaks joints
    /// that meet their rupture criterion (their force is then not applied);
    /// counts those broken in compression into [`Self::crushed`].
    /// `sin_cos` is a reused buffer for the particles' planar rotations.
    pub fn compute(
        &mut self,
        particles: &ParticleSet,
        shifts: &[Vec3; 27],
        dt: f64,
        sin_cos: &mut Vec<(f64, f64)>,
    ) {
        particles.orientation.planar_sin_cos(sin_cos);
        self.crushed += self.laws.visit(JointLoop {
            sin_cos,
            i: &self.i,
            j: &self.j,
            law: &self.law,
            grip_i: &self.grip_i,
            grip_j: &self.grip_j,
            rest_gap: &self.rest_gap,
            constant: &self.constant,
            shift: &self.shift,
            intact: &mut self.intact,
            slots: &mut self.slots,
            softening: self.thermal.as_ref().map(|t| &t.softening[..]),
            particles,
            shifts,
            dt,
        });
    }

    /// Broken joints per law (index as in `joint_laws::LawTable`). A joint is
    /// never restored, so this is the count of joints broken since the start.
    /// O(joints), in a fixed order.
    pub fn broken_by_law(&self) -> Vec<u64> {
        let mut out = vec![0u64; self.laws.len()];
        for (&law, &intact) in self.law.iter().zip(&self.intact) {
            if !intact {
                out[law as usize] += 1;
            }
        }
        out
    }
}

/// The joint loop of [`BondSet::compute`], generic over the bond law.
struct JointLoop<'a> {
    i: &'a [u32],
    j: &'a [u32],
    law: &'a [u16],
    grip_i: &'a [Vec3],
    grip_j: &'a [Vec3],
    rest_gap: &'a [f64],
    constant: &'a [f64],
    shift: &'a [u8],
    intact: &'a mut [bool],
    slots: &'a mut [BondSlot],
    softening: Option<&'a [f64]>,
    particles: &'a ParticleSet,
    sin_cos: &'a [(f64, f64)],
    shifts: &'a [Vec3; 27],
    dt: f64,
}

impl BondVisitor for JointLoop<'_> {
    /// The joints crushed this step.
    type Output = u64;

    fn visit<B: BondLaw>(self, laws: &[B::Params]) -> u64 {
        let JointLoop {
            i,
            j,
            law,
            grip_i,
            grip_j,
            rest_gap,
            constant,
            shift,
            intact,
            slots,
            softening,
            particles,
            sin_cos,
            shifts,
            dt,
        } = self;
        let orientation: &Orientation = &particles.orientation;
        slots
            .par_iter_mut()
            .zip(intact.par_iter_mut())
            .enumerate()
            .map(|(b, (slot, intact))| {
                if !*intact {
                    *slot = BondSlot::default();
                    return 0;
                }
                let (pi, pj) = (i[b] as usize, j[b] as usize);
                let centres =
                    particles.position[pj] + shifts[shift[b] as usize] - particles.position[pi];
                let dist = centres.norm();
                let n = centres / dist;
                let ai = orientation.rotate_with(sin_cos, pi, &grip_i[b]);
                let aj = orientation.rotate_with(sin_cos, pj, &grip_j[b]);
                let d = centres + aj - ai;
                let gap = d.dot(&n);
                let centre_gap = dist - grip_i[b].norm() - grip_j[b].norm();
                let joint = JointKinematics {
                    overlap: rest_gap[b] - centre_gap,
                    tangential: d - n * gap,
                    opening_rate: (particles.velocity[pj] - particles.velocity[pi]).dot(&n),
                    // s multiplies the stiffnesses and the rupture forces (1 without softening)
                    softening: softening.map_or(1.0, |v| v[b]),
                    dt,
                };
                let f = B::force(&laws[law[b] as usize], constant[b], &joint);
                if f.breaks {
                    *intact = false;
                    *slot = BondSlot {
                        normal_force: f.normal,
                        tangential_force: f.tangential_magnitude,
                        dissipated: f.damped + f.elastic_energy,
                        released: f.elastic_energy,
                        broke: true,
                        ..Default::default()
                    };
                    return f.crushed as u64;
                }
                // F₂ is conjugate to l = d − (d·n) n, and n turns with the
                // centres: l̇ = ḋ_t − (d·n) ṅ, ṅ = (ṙ)_t / |r|. The centres
                // therefore carry F₂ (1 − d·n/|r|), the grips' torques F₂ in
                // full: the joint's work is then exactly −ΔU and the couple
                // of the grip forces is balanced, at any gap.
                let force_i = -n * f.normal + f.tangential * (1.0 - gap / dist);
                *slot = BondSlot {
                    force_i,
                    torque_i: ai.cross(&f.tangential),
                    torque_j: aj.cross(&(-f.tangential)),
                    normal_force: f.normal,
                    tangential_force: f.tangential_magnitude,
                    elastic_energy: f.elastic_energy,
                    dissipated: f.damped,
                    released: 0.0,
                    broke: false,
                };
                0
            })
            .sum()
    }
}
