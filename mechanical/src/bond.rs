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
        match *self {
            RuptureSpec::Unbreakable => false,
            RuptureSpec::Equivalent { yield_force } => {
                (tension * tension + 3.0 * f2 * f2).sqrt() >= yield_force
            }
            RuptureSpec::Separate { normal, tangential } => tension >= normal || f2 >= tangential,
        }
    }
}

/// Result of one bond over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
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
#[derive(Debug, Clone, Default)]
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
    /// Per particle (in particle order): intact bonds now and at set-up, solid index.
    pub count: Vec<u16>,
    pub initial_count: Vec<u16>,
    pub solid: Vec<u16>,
    /// Incidence lists: bond index × 2 + side (0: particle is i, 1: it is j).
    pub incidence_start: Vec<u32>,
    pub incidence: Vec<u32>,
    pub broken: u64,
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
            ..
        } = self;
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
                let f1 = spec.stiffness * delta - damping[b] * opening_rate;
                let f2 = l * spec.tangential_stiffness;
                let f2_len = f2.norm();
                let elastic = 0.5 * spec.stiffness * delta * delta
                    + 0.5 * spec.tangential_stiffness * l.norm_squared();
                let damped = damping[b] * opening_rate * opening_rate * dt;
                if delta < 0.0 && spec.rupture.breaks((-f1).max(0.0), f2_len) {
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
    }
}
