//! Geometric walls: planes (bounded or not) and cylinders. A wall meets the
//! particles with its material's contact law, as a particle of infinite
//! radius and mass would (R* = R_i, M = m_i); it moves as a rigid group does,
//! under a driver (fixed, imposed velocity, imposed force on a given mass,
//! servo; a ramp), and may spin about its own axis (a turntable, a roller):
//! its surface then moves at ω × r under the particles, its shape stays.

use crate::Vec3;
use crate::ramp::Ramp;
use crate::setup::Motion;

/// The radius a wall stands in for in the contact law: R_i R/(R_i + R) is
/// R_i to an ulp for any particle below 10¹⁰⁰.
pub const WALL_RADIUS: f64 = 1.0e200;

/// The surface of a wall, at its set-up place.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum WallShape {
    /// The plane through `point` with unit `normal`, the particles on the
    /// side the normal points to (it is one-sided: a centre behind it is
    /// pushed back out).
    Plane { point: Vec3, normal: Vec3 },
    /// The cylinder of `radius` about the line through `point` along unit
    /// `direction`; the particles inside it (`inside`, a drum or a die) or
    /// outside (a roller, a pin).
    Cylinder {
        point: Vec3,
        direction: Vec3,
        radius: f64,
        inside: bool,
    },
}

impl WallShape {
    /// The distance s from a centre `x` to the surface moved by `shift`
    /// (negative behind a plane), and the unit normal from the centre
    /// toward the surface; None where it is undefined (a centre on a
    /// cylinder's axis).
    #[inline]
    pub fn distance(&self, x: &Vec3, shift: &Vec3) -> Option<(f64, Vec3)> {
        match self {
            WallShape::Plane { point, normal } => Some(((x - point - shift).dot(normal), -normal)),
            WallShape::Cylinder {
                point,
                direction,
                radius,
                inside,
            } => {
                let d = x - point - shift;
                let radial = d - direction * d.dot(direction);
                let rho = radial.norm();
                if rho <= 1e-300 {
                    return None;
                }
                let out = radial / rho;
                Some(if *inside {
                    (radius - rho, out)
                } else {
                    (rho - radius, -out)
                })
            }
        }
    }

    /// The axis a spin turns about: a plane's normal, a cylinder's direction.
    pub fn axis(&self) -> Vec3 {
        match self {
            WallShape::Plane { normal, .. } => *normal,
            WallShape::Cylinder { direction, .. } => *direction,
        }
    }

    /// A point of the spin axis.
    pub fn origin(&self) -> Vec3 {
        match self {
            WallShape::Plane { point, .. } | WallShape::Cylinder { point, .. } => *point,
        }
    }
}

/// A wall of the set-up.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallSpec {
    pub name: String,
    pub shape: WallShape,
    /// The `[[material]]` whose contact law (with the particle's material)
    /// the wall's contacts follow.
    pub material: usize,
    /// Fixed, velocity, force or servo (never free).
    pub motion: Motion,
    pub ramp: Ramp,
    /// The wall's mass, for `Motion::Force` (0 otherwise: the driver alone
    /// sets its velocity).
    pub mass: f64,
    /// Angular velocity about its axis (rad/time, right-handed about
    /// [`WallShape::axis`]).
    pub spin: f64,
    /// Only particles whose centre lies in this box (lower, upper; moving
    /// with the wall) touch it; None: unbounded.
    pub bounds: Option<[Vec3; 2]>,
    /// In a coupled scene, the temperature its surface is held at (K): its
    /// contacts then conduct to the thermal unit's node of it
    /// (`MechanicalSolver::conduction_pairs`). None: adiabatic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f64>,
}

impl WallSpec {
    /// [`WallShape::distance`] of a centre `x` inside the bounds (moved by
    /// `shift`, the wall's displacement); None outside them.
    #[inline]
    pub fn gap(&self, x: &Vec3, shift: &Vec3) -> Option<(f64, Vec3)> {
        let inside = self.bounds.is_none_or(|[lo, hi]| {
            let y = x - shift;
            (0..3).all(|a| lo[a] <= y[a] && y[a] <= hi[a])
        });
        if inside {
            self.shape.distance(x, shift)
        } else {
            None
        }
    }
}
