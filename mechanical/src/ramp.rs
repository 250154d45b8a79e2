//! A driver's ramp: the factor f(t) by which a rigid group's (or a wall's,
//! or a load's) imposed velocity, force or angular velocity is multiplied, piecewise linear between time–factor
//! points and constant beyond the first and the last. No ramp: f = 1.

/// f(t) through the points `(t_k, f_k)`, times strictly increasing; empty:
/// f = 1 at all times.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Ramp {
    pub points: Vec<(f64, f64)>,
}

impl Ramp {
    /// From 0 at t = 0 to 1 at t = `time`, 1 after.
    pub fn linear(time: f64) -> Ramp {
        Ramp {
            points: vec![(0.0, 0.0), (time, 1.0)],
        }
    }

    pub fn is_none(&self) -> bool {
        self.points.is_empty()
    }

    /// f(t).
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        match p.iter().position(|&(tk, _)| tk > t) {
            None => p.last().map_or(1.0, |l| l.1),
            Some(0) => p[0].1,
            Some(k) => {
                let ((t0, f0), (t1, f1)) = (p[k - 1], p[k]);
                f0 + (f1 - f0) * (t - t0) / (t1 - t0)
            }
        }
    }

    /// The same ramp with its times moved by `start` (a stage's ramp, whose
    /// times count from the stage's start).
    pub fn shifted(&self, start: f64) -> Ramp {
        Ramp {
            points: self.points.iter().map(|&(t, f)| (t + start, f)).collect(),
        }
    }

    /// The largest |f| (1 without a ramp): the fastest the group goes.
    pub fn peak(&self) -> f64 {
        if self.points.is_empty() {
            1.0
        } else {
            self.points.iter().map(|p| p.1.abs()).fold(0.0, f64::max)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_factor_is_piecewise_linear_and_constant_outside() {
        let r = Ramp {
            points: vec![(1.0, 0.0), (2.0, 1.0), (4.0, -1.0)],
        };
        for (t, f) in [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.5, 0.5),
            (2.0, 1.0),
            (3.0, 0.0),
            (4.0, -1.0),
            (9.0, -1.0),
        ] {
            assert_eq!(r.at(t), f, "t = {t}");
        }
        assert_eq!(r.peak(), 1.0);
        assert_eq!(Ramp::default().at(5.0), 1.0);
        assert_eq!(Ramp::linear(2.0).at(0.5), 0.25);
    }
}
