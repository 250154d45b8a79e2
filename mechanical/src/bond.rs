//! Solid joints (paper Fig. 1, eq. 5–6): elastic links whose ends are grip
//! points on the two particle surfaces, on the initial line of centres; the
//! grip points move and rotate with their particles.
//!
//! With n the current line of centres, d = g_j − g_i the grip-to-grip vector,
//! L = d·n its normal part and l = d − L n its tangential part:
//! F₁ = K (L₀ − L) + 2α√(K M_ij)(−L̇) (the contact law with δ = L₀ − L, which
//! may be negative), F₂ = k l (eq. 5). The force on i, −F₁ n + k l, acts at
//! g_i, so bonds carry torques. A bond breaks only in traction (δ < 0), by
//! eq. 6 or by separate rupture forces; a broken bond is gone for good and
//! its elastic energy is released as dissipation.
//!
//! With thermal coupling (`setup::ThermalCoupling`) a joint also carries a
//! softening factor s ∈ [0, 1] that multiplies K, k and the rupture forces, and
//! its rest state follows the particle radii (see [`JointThermal`]).

use crate::Vec3;
use crate::domain::Domain;
use crate::orientation::Orientation;
use crate::particles::ParticleSet;
use crate::setup::{BondLawSpec, RuptureSpec};
use rayon::prelude::*;

impl RuptureSpec {
    /// Whether a stretched joint breaks, given the tensile part of its normal
    /// force, `tension` = max(−F₁, 0), and |F₂|: √(t² + 3F₂²) ≥ F_y (eq. 6), or
    /// t ≥ F_n,r or |F₂| ≥ F_t,r.
    #[inline]
    pub fn breaks(&self, tension: f64, f2: f64) -> bool {
        self.breaks_softened(tension, f2, 1.0)
    }

    /// [`Self::breaks`] with every rupture force multiplied by the softening
    /// factor s: √(t² + 3F₂²) ≥ s F_y, or t ≥ s F_n,r or |F₂| ≥ s F_t,r.
    #[inline]
    pub fn breaks_softened(&self, tension: f64, f2: f64, s: f64) -> bool {
        match *self {
            RuptureSpec::Unbreakable => false,
            RuptureSpec::Equivalent { yield_force } => {
                (tension * tension + 3.0 * f2 * f2).sqrt() >= s * yield_force
            }
            RuptureSpec::Separate { normal, tangential } => {
                tension >= s * normal || f2 >= s * tangential
            }
        }
    }
}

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
    /// 2 α √(K M_ij)
    pub damping: Vec<f64>,
    pub shift: Vec<u8>,
    pub intact: Vec<bool>,
    pub slots: Vec<BondSlot>,
    pub laws: Vec<BondLawSpec>,
    /// Per law: its solid and its name (`joint_laws::LawTable`); empty when
    /// law index = solid index.
    pub law_solid: Vec<u16>,
    pub law_names: Vec<String>,
    /// Per particle (in particle order): intact bonds now and at set-up, solid index.
    pub count: Vec<u16>,
    pub initial_count: Vec<u16>,
    pub solid: Vec<u16>,
    /// Incidence lists: bond index × 2 + side (0: particle is i, 1: it is j).
    pub incidence_start: Vec<u32>,
    pub incidence: Vec<u32>,
    pub broken: u64,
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
    /// s = clamp((T_soft − T̄)/(T_soft − T_ref), 0, 1) per joint, 1 without softening.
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
        laws: Vec<BondLawSpec>,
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
            let spec = &b.laws[law as usize];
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
            b.damping
                .push(2.0 * spec.damping * (spec.stiffness * m_eq).sqrt());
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
    /// f a⁰, L₀ = ½(f_i + f_j) L₀⁰, s = clamp((T_soft − T̄)/(T_soft − T_ref), 0, 1)
    /// with T̄ = ½(T_i + T_j) and `softening[solid]` = T_soft.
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
        reference_temperature: f64,
        softening: &[Option<f64>],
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
            law_solid,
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
        let (i, j, law, law_solid) = (&*i, &*j, &*law, &*law_solid);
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
                let l = law[b] as usize;
                let solid = law_solid.get(l).map_or(l, |&s| s as usize);
                let s1 = match softening[solid] {
                    None => 1.0,
                    Some(t_soft) => {
                        let mean = 0.5 * (temperature(pi) + temperature(pj));
                        ((t_soft - mean) / (t_soft - reference_temperature)).clamp(0.0, 1.0)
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
    /// that meet their rupture criterion (their force is then not applied).
    pub fn compute(&mut self, particles: &ParticleSet, shifts: &[Vec3; 27], dt: f64) {
        let BondSet {
            i,
            j,
            law,
            grip_i,
            grip_j,
            rest_gap,
            damping,
            shift,
            intact,
            slots,
            laws,
            thermal,
            ..
        } = self;
        let softening = thermal.as_ref().map(|t| &t.softening[..]);
        let orientation: &Orientation = &particles.orientation;
        slots
            .par_iter_mut()
            .zip(intact.par_iter_mut())
            .enumerate()
            .for_each(|(b, (slot, intact))| {
                if !*intact {
                    *slot = BondSlot::default();
                    return;
                }
                let (pi, pj) = (i[b] as usize, j[b] as usize);
                let spec = &laws[law[b] as usize];
                // s multiplies K, k and the rupture forces (1 without softening)
                let s = softening.map_or(1.0, |v| v[b]);
                let (k_n, k_t) = (s * spec.stiffness, s * spec.tangential_stiffness);
                let centres =
                    particles.position[pj] + shifts[shift[b] as usize] - particles.position[pi];
                let n = centres / centres.norm();
                let ai = orientation.rotate(pi, &grip_i[b]);
                let aj = orientation.rotate(pj, &grip_j[b]);
                let d = centres + aj - ai;
                let gap = d.dot(&n);
                let l = d - n * gap;
                let vgi = particles.velocity[pi] + particles.angular_velocity[pi].cross(&ai);
                let vgj = particles.velocity[pj] + particles.angular_velocity[pj].cross(&aj);
                let opening_rate = (vgj - vgi).dot(&n);
                let delta = rest_gap[b] - gap;
                let f1 = k_n * delta - damping[b] * opening_rate;
                let f2 = l * k_t;
                let f2_len = f2.norm();
                let elastic = 0.5 * k_n * delta * delta + 0.5 * k_t * l.norm_squared();
                let damped = damping[b] * opening_rate * opening_rate * dt;
                if delta < 0.0 && spec.rupture.breaks_softened((-f1).max(0.0), f2_len, s) {
                    *intact = false;
                    *slot = BondSlot {
                        normal_force: f1,
                        tangential_force: f2_len,
                        dissipated: damped + elastic,
                        released: elastic,
                        broke: true,
                        ..Default::default()
                    };
                    return;
                }
                let force_i = -n * f1 + f2;
                *slot = BondSlot {
                    force_i,
                    torque_i: ai.cross(&force_i),
                    torque_j: aj.cross(&(-force_i)),
                    normal_force: f1,
                    tangential_force: f2_len,
                    elastic_energy: elastic,
                    dissipated: damped,
                    released: 0.0,
                    broke: false,
                };
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rupture_criteria() {
        let eq = RuptureSpec::Equivalent { yield_force: 2.0 };
        assert!(!eq.breaks(1.9, 0.0));
        assert!(eq.breaks(2.0, 0.0));
        assert!(eq.breaks(1.0, 1.0)); // √(1 + 3) = 2
        assert!(!eq.breaks(1.0, 0.99));
        let sep = RuptureSpec::Separate {
            normal: 1.0,
            tangential: 0.1,
        };
        assert!(sep.breaks(1.0, 0.0));
        assert!(sep.breaks(0.1, 0.1));
        assert!(!sep.breaks(0.9, 0.09));
        assert!(!RuptureSpec::Unbreakable.breaks(1e300, 1e300));
        // softened: every rupture force × s
        assert!(!eq.breaks_softened(0.99, 0.0, 0.5) && eq.breaks_softened(1.0, 0.0, 0.5));
        assert!(!sep.breaks_softened(0.49, 0.049, 0.5));
        assert!(sep.breaks_softened(0.5, 0.0, 0.5) && sep.breaks_softened(0.0, 0.05, 0.5));
    }
}
