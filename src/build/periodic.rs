//! The periodic box the generators measure separations in.

use grit_mechanical::domain::minimum_image_along;

/// Periodic box for distances: on a periodic axis, separations are taken by
/// minimum image over the period `upper − lower`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodicity {
    pub periodic: [bool; 3],
    pub lower: [f64; 3],
    pub upper: [f64; 3],
}

impl Periodicity {
    /// No periodic axis.
    pub fn none() -> Self {
        Periodicity {
            periodic: [false; 3],
            lower: [0.0; 3],
            upper: [0.0; 3],
        }
    }

    /// The period along axis `a`, if it is periodic with a positive length.
    #[inline]
    fn period(&self, a: usize) -> Option<f64> {
        let l = self.upper[a] - self.lower[a];
        (self.periodic[a] && l > 0.0).then_some(l)
    }

    /// `b − a`, by minimum image on the periodic axes.
    #[inline]
    pub fn delta(&self, a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        for (ax, dx) in d.iter_mut().enumerate() {
            if let Some(l) = self.period(ax) {
                *dx = minimum_image_along(*dx, l);
            }
        }
        d
    }

    /// [`Self::delta`] for separations mostly within half a period: a
    /// component within ±l/2 is already its own minimum image (but for the
    /// sign at exactly half a period, where both images are as near) and is
    /// kept, so that `round` (a library call) is paid only by the pairs that
    /// cross the boundary.
    #[inline]
    pub fn delta_near(&self, a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        let mut d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        for (ax, dx) in d.iter_mut().enumerate() {
            if let Some(l) = self.period(ax) {
                let h = 0.5 * l;
                if *dx > h || *dx < -h {
                    *dx = minimum_image_along(*dx, l);
                }
            }
        }
        d
    }

    /// |b − a| by minimum image.
    #[inline]
    pub fn distance(&self, a: &[f64; 3], b: &[f64; 3]) -> f64 {
        let d = self.delta(a, b);
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_deltas_take_the_nearest_image() {
        let per = Periodicity {
            periodic: [true, false, false],
            lower: [0.0; 3],
            upper: [10.0, 1.0, 1.0],
        };
        let (a, b) = ([0.5, 0.0, 0.0], [9.0, 2.0, 0.0]);
        assert_eq!(per.delta(&a, &b), [-1.5, 2.0, 0.0]);
        assert_eq!(per.delta_near(&a, &b), [-1.5, 2.0, 0.0]);
        assert_eq!(per.delta_near(&a, &[3.0, 0.0, 0.0]), [2.5, 0.0, 0.0]);
        assert_eq!(per.distance(&a, &b), 2.5);
        assert_eq!(
            Periodicity::none().distance(&a, &b),
            (8.5f64.powi(2) + 4.0).sqrt()
        );
    }
}
