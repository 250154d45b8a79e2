//! Particle orientations: an angle about y for 2D discs, a unit quaternion for
//! 3D spheres, so that a planar scene pays for no 3D rotation. Only scenes with
//! solid joints track orientation (grip points rotate with their particles).

use crate::Vec3;
use nalgebra::{UnitQuaternion, Vector3};

#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Orientation {
    /// Scene without solid joints: orientation is not needed.
    #[default]
    Untracked,
    /// Angle θ of rotation about +y (discs in the x–z plane).
    Planar(Vec<f64>),
    Spatial(Vec<UnitQuaternion<f64>>),
}

impl Orientation {
    /// Advances every orientation by ω Δt (exact rotation for constant ω).
    pub fn advance(&mut self, angular_velocity: &[Vec3], dt: f64) {
        use rayon::prelude::*;
        match self {
            Orientation::Untracked => {}
            Orientation::Planar(theta) => theta
                .par_iter_mut()
                .zip(angular_velocity.par_iter())
                .for_each(|(t, w)| *t += w.y * dt),
            Orientation::Spatial(q) => {
                q.par_iter_mut()
                    .zip(angular_velocity.par_iter())
                    .for_each(|(q, w)| {
                        *q = UnitQuaternion::from_scaled_axis(Vector3::new(w.x, w.y, w.z) * dt) * *q
                    })
            }
        }
    }

    /// Rotates the body-frame vector `v` of particle `i` into the lab frame.
    #[inline]
    pub fn rotate(&self, i: usize, v: &Vec3) -> Vec3 {
        match self {
            Orientation::Untracked => *v,
            Orientation::Planar(theta) => rotate_about_y(theta[i], v),
            Orientation::Spatial(q) => q[i] * v,
        }
    }

    /// (sin θ_i, cos θ_i) of every planar orientation into `out` (emptied
    /// for the others): computed once per step for [`Self::rotate_with`],
    /// not once per joint end. Cost O(N), in parallel.
    pub fn planar_sin_cos(&self, out: &mut Vec<(f64, f64)>) {
        use rayon::prelude::*;
        out.clear();
        if let Orientation::Planar(theta) = self {
            theta.par_iter().map(|t| t.sin_cos()).collect_into_vec(out);
        }
    }

    /// [`Self::rotate`] with the table of [`Self::planar_sin_cos`]: the same
    /// bits.
    #[inline]
    pub fn rotate_with(&self, sin_cos: &[(f64, f64)], i: usize, v: &Vec3) -> Vec3 {
        match self {
            Orientation::Planar(_) => rotate_sin_cos(sin_cos[i], v),
            _ => self.rotate(i, v),
        }
    }

    /// Rotates the lab-frame vector `v` into the body frame of particle `i`.
    pub fn rotate_inverse(&self, i: usize, v: &Vec3) -> Vec3 {
        match self {
            Orientation::Untracked => *v,
            Orientation::Planar(theta) => rotate_about_y(-theta[i], v),
            Orientation::Spatial(q) => q[i].inverse() * v,
        }
    }

    /// Reorders to `new[k] = old[order[k]]`.
    pub fn permute(&mut self, order: &[u32]) {
        match self {
            Orientation::Untracked => {}
            Orientation::Planar(t) => *t = order.iter().map(|&o| t[o as usize]).collect(),
            Orientation::Spatial(q) => *q = order.iter().map(|&o| q[o as usize]).collect(),
        }
    }
}

/// Rotation by θ about +y: ω × r with ω = (0, ω, 0) moves (x, z) by (ω z, −ω x).
#[inline]
fn rotate_about_y(theta: f64, v: &Vec3) -> Vec3 {
    rotate_sin_cos(theta.sin_cos(), v)
}

#[inline]
fn rotate_sin_cos((s, c): (f64, f64), v: &Vec3) -> Vec3 {
    Vec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_and_spatial_agree_for_rotation_about_y() {
        let w = vec![Vec3::new(0.0, 0.7, 0.0)];
        let mut planar = Orientation::Planar(vec![0.0]);
        let mut spatial = Orientation::Spatial(vec![UnitQuaternion::identity()]);
        for _ in 0..10 {
            planar.advance(&w, 0.1);
            spatial.advance(&w, 0.1);
        }
        let v = Vec3::new(1.0, 0.0, 0.5);
        let a = planar.rotate(0, &v);
        let b = spatial.rotate(0, &v);
        assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        // ω × r direction for small angles: x grows with z
        let small = rotate_about_y(1e-6, &Vec3::new(0.0, 0.0, 1.0));
        assert!(small.x > 0.0);
        assert!((planar.rotate_inverse(0, &a) - v).norm() < 1e-12);
    }

    #[test]
    fn the_rotation_table_gives_the_bits_of_rotate() {
        let theta: Vec<f64> = (0..50).map(|k| -7.0 + 0.29 * k as f64).collect();
        let v = Vec3::new(0.3, -0.2, 1.7);
        for o in [
            Orientation::Planar(theta),
            Orientation::Spatial(vec![UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3); 50]),
            Orientation::Untracked,
        ] {
            let mut table = vec![(9.0, 9.0)];
            o.planar_sin_cos(&mut table);
            assert_eq!(
                table.len(),
                if matches!(o, Orientation::Planar(_)) {
                    50
                } else {
                    0
                }
            );
            for i in 0..50 {
                let (a, b) = (o.rotate(i, &v), o.rotate_with(&table, i, &v));
                assert_eq!(
                    [a.x, a.y, a.z].map(f64::to_bits),
                    [b.x, b.y, b.z].map(f64::to_bits)
                );
            }
        }
    }
}
