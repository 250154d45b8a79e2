//! The simulation box: dimension, periodic axes and their lengths.

use crate::Vec3;

/// Spatial dimension: 3D spheres, or 2D discs in the x–z plane (y = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Dimension {
    Two,
    Three,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    pub dimension: Dimension,
    pub periodic: [bool; 3],
    pub lower: Vec3,
    pub upper: Vec3,
}

impl Domain {
    /// Box length along `axis`; meaningful on periodic axes.
    pub fn length(&self, axis: usize) -> f64 {
        self.upper[axis] - self.lower[axis]
    }

    /// Box lengths with 0 on non-periodic axes (AMBER `cell_lengths`).
    pub fn cell_lengths(&self) -> [f64; 3] {
        std::array::from_fn(|a| {
            if self.periodic[a] {
                self.length(a)
            } else {
                0.0
            }
        })
    }

    /// Axes that carry motion: x, z in 2D, all three in 3D.
    pub fn active_axes(&self) -> &'static [usize] {
        match self.dimension {
            Dimension::Two => &[0, 2],
            Dimension::Three => &[0, 1, 2],
        }
    }

    /// Brings `x` into [lower, upper) on periodic axes.
    pub fn wrap(&self, x: &mut Vec3) {
        for a in 0..3 {
            if self.periodic[a] {
                x[a] = wrap_along(x[a], self.lower[a], self.upper[a]);
            }
        }
    }

    /// Minimum-image form of the separation `d` ([`minimum_image_along`] on
    /// each periodic axis).
    pub fn minimum_image(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.periodic[a] {
                d[a] = minimum_image_along(d[a], self.length(a));
            }
        }
        d
    }

    /// Shift vectors of the 27 periodic images, indexed by
    /// `(sx + 1) + 3 (sy + 1) + 9 (sz + 1)` with s ∈ {−1, 0, 1}.
    pub fn image_shifts(&self) -> [Vec3; 27] {
        std::array::from_fn(|code| {
            let s = [
                (code % 3) as f64 - 1.0,
                ((code / 3) % 3) as f64 - 1.0,
                (code / 9) as f64 - 1.0,
            ];
            Vec3::from_fn(|a, _| {
                if self.periodic[a] {
                    s[a] * self.length(a)
                } else {
                    0.0
                }
            })
        })
    }

    /// Image code of the shift that brings `d` to its minimum image.
    pub fn image_code(&self, d: &Vec3) -> u8 {
        let mut code = 0;
        let mut weight = 1;
        for a in 0..3 {
            let s = if self.periodic[a] {
                -(d[a] / self.length(a)).round().clamp(-1.0, 1.0) as i32
            } else {
                0
            };
            code += (s + 1) * weight;
            weight *= 3;
        }
        code as u8
    }
}

/// `x` brought into [lower, upper) along a periodic axis: the one
/// definition of wrapping ([`Domain::wrap`] and the exchange between ranks
/// use it).
#[inline]
pub fn wrap_along(x: f64, lower: f64, upper: f64) -> f64 {
    let l = upper - lower;
    let shifted = x - lower;
    let x = lower + shifted - l * (shifted / l).floor();
    if x >= upper { lower } else { x }
}

/// Minimum image of the separation component `d` along a periodic axis of
/// length `l`: d − l round(d / l) (Allen & Tildesley §1.5.2). The one
/// definition of the minimum image: [`Domain::minimum_image`] and the scene
/// generators use it.
#[inline]
pub fn minimum_image_along(d: f64, l: f64) -> f64 {
    d - l * (d / l).round()
}

/// Image code of no shift.
pub const NO_SHIFT: u8 = 13;

#[cfg(test)]
mod tests {
    use super::*;

    fn periodic_x() -> Domain {
        Domain {
            dimension: Dimension::Three,
            periodic: [true, false, false],
            lower: Vec3::new(0.0, 0.0, 0.0),
            upper: Vec3::new(10.0, 1.0, 1.0),
        }
    }

    #[test]
    fn wrap_and_minimum_image() {
        let d = periodic_x();
        let mut x = Vec3::new(-0.5, 3.0, -2.0);
        d.wrap(&mut x);
        assert_eq!(x, Vec3::new(9.5, 3.0, -2.0));
        let sep = d.minimum_image(Vec3::new(9.0, 0.5, 4.0));
        assert_eq!(sep, Vec3::new(-1.0, 0.5, 4.0));
    }

    #[test]
    fn image_code_gives_minimum_image_shift() {
        let d = periodic_x();
        let shifts = d.image_shifts();
        let sep = Vec3::new(9.0, 0.5, 0.0);
        let code = d.image_code(&sep);
        assert_eq!(sep + shifts[code as usize], Vec3::new(-1.0, 0.5, 0.0));
        assert_eq!(d.image_code(&Vec3::new(1.0, 0.0, 0.0)), NO_SHIFT);
        assert_eq!(shifts[NO_SHIFT as usize], Vec3::zeros());
    }
}
