//! Structure-of-arrays particle storage.

use crate::Vec3;
use crate::orientation::Orientation;

/// Per-particle state. Index order is a spatial (cell) order that changes at
/// neighbour rebuilds; `id` is the persistent input order.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ParticleSet {
    pub id: Vec<u32>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub angular_velocity: Vec<Vec3>,
    /// Force from contacts and bonds (gravity excluded).
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    /// 1 / I with I = 2/5 m R² (sphere) or 1/2 m R² (disc).
    pub inv_inertia: Vec<f64>,
    pub material: Vec<u16>,
    pub group: Vec<u16>,
    /// True for particles integrated on their own (not in a rigid or fixed group).
    pub free: Vec<bool>,
    /// Mechanical energy dissipated into each particle over the last step
    /// (damping, friction, bond rupture), split half and half between the two
    /// particles of a contact or bond.
    pub dissipated: Vec<f64>,
    /// Σ of `dissipated` since the start.
    pub dissipated_total: Vec<f64>,
    pub orientation: Orientation,
}

impl ParticleSet {
    /// ½ m v² + ½ I ω² of particle `i`.
    #[inline]
    pub fn kinetic_energy(&self, i: usize) -> f64 {
        let w = self.angular_velocity[i];
        0.5 * self.mass[i] * self.velocity[i].norm_squared()
            + 0.5 * w.norm_squared() / self.inv_inertia[i]
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Whether every per-particle array (orientations, where tracked,
    /// included) holds `n` entries.
    pub fn arrays_hold(&self, n: usize) -> bool {
        let orientation = match &self.orientation {
            Orientation::Untracked => n,
            Orientation::Planar(t) => t.len(),
            Orientation::Spatial(q) => q.len(),
        };
        [
            self.id.len(),
            self.position.len(),
            self.velocity.len(),
            self.angular_velocity.len(),
            self.force.len(),
            self.torque.len(),
            self.radius.len(),
            self.mass.len(),
            self.inv_mass.len(),
            self.inv_inertia.len(),
            self.material.len(),
            self.group.len(),
            self.free.len(),
            self.dissipated.len(),
            self.dissipated_total.len(),
            orientation,
        ]
        .iter()
        .all(|&l| l == n)
    }

    /// Reorders every per-particle array to `new[k] = old[order[k]]`.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            *v = order.iter().map(|&o| v[o as usize]).collect();
        }
        apply(&mut self.id, order);
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.angular_velocity, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.material, order);
        apply(&mut self.group, order);
        apply(&mut self.free, order);
        apply(&mut self.dissipated, order);
        apply(&mut self.dissipated_total, order);
        self.orientation.permute(order);
    }

    /// Keeps the particles whose `keep` is true, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        fn apply<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| k.next().copied().unwrap_or(false));
        }
        apply(&mut self.id, keep);
        apply(&mut self.position, keep);
        apply(&mut self.velocity, keep);
        apply(&mut self.angular_velocity, keep);
        apply(&mut self.force, keep);
        apply(&mut self.torque, keep);
        apply(&mut self.radius, keep);
        apply(&mut self.mass, keep);
        apply(&mut self.inv_mass, keep);
        apply(&mut self.inv_inertia, keep);
        apply(&mut self.material, keep);
        apply(&mut self.group, keep);
        apply(&mut self.free, keep);
        apply(&mut self.dissipated, keep);
        apply(&mut self.dissipated_total, keep);
        match &mut self.orientation {
            Orientation::Untracked => {}
            Orientation::Planar(t) => apply(t, keep),
            Orientation::Spatial(q) => apply(q, keep),
        }
    }

    /// `index[id]` = current index of the particle with that id.
    pub fn index_of_id(&self) -> Vec<u32> {
        let mut index = vec![0u32; self.len()];
        self.fill_index_of_id(&mut index);
        index
    }

    /// [`Self::index_of_id`] into a slice of the particle count, without allocating.
    pub fn fill_index_of_id(&self, index: &mut [u32]) {
        for (i, &id) in self.id.iter().enumerate() {
            index[id as usize] = i as u32;
        }
    }
}
