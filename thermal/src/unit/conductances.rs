//! The pair list turned into the graph's conductances: the pattern set when
//! the list changed, then H of every pair by the unit's conductance model
//! (contact: `pair_length` = 0, radius a = `pair_radius`; bond: radius r_b =
//! `pair_radius`, length L_b = `pair_length` > 0; a wall's contact: the
//! particle's constriction alone), in one loop monomorphised
//! per model: the model is dispatched once per fill, never per pair.

use super::ThermalUnit;
use super::step::step_failed;
use crate::models::conductance::{ConductanceModel, ModelVisitor};
use grit_coupling::unit::UnitError;

/// The inputs of one fill; `h[k]` is set for `pairs[k]`.
struct Fill<'a> {
    h: &'a mut [f64],
    pairs: &'a [[u32; 2]],
    pair_radius: &'a [f64],
    pair_length: &'a [f64],
    radius: &'a [f64],
    conductivity: &'a [f64],
    /// N: a node from N on is a wall.
    particles: usize,
    /// r of [`crate::setup::ThermalSetup::conduction_acceleration`].
    factor: f64,
}

impl ModelVisitor for Fill<'_> {
    type Output = ();

    fn visit<M: ConductanceModel>(self, model: M) {
        for (k, (h, &[i, j])) in self.h.iter_mut().zip(self.pairs).enumerate() {
            let (i, j) = (i as usize, j as usize);
            let (r, l) = (self.pair_radius[k], self.pair_length[k]);
            if i.max(j) >= self.particles {
                let p = i.min(j);
                *h = self.factor * model.wall_contact(r, self.radius[p], self.conductivity[p]);
                continue;
            }
            let (ki, kj) = (self.conductivity[i], self.conductivity[j]);
            *h = self.factor
                * if l > 0.0 {
                    model.bond(r, l, ki, kj)
                } else if M::USES_PARTICLE_RADII {
                    model.contact(r, self.radius[i], self.radius[j], ki, kj)
                } else {
                    model.contact(r, 0.0, 0.0, ki, kj)
                };
        }
    }
}

impl ThermalUnit {
    /// Sets the graph's pattern (only when the list changed) and its conductances.
    pub(super) fn fill_graph(&mut self) -> Result<(), UnitError> {
        if self.graph.pairs() != &self.pairs[..] {
            self.graph
                .set_pattern(self.pairs.iter().map(|&[i, j]| (i as usize, j as usize)))
                .map_err(|e| step_failed(e.to_string()))?;
            self.pattern_changes += 1;
        }
        self.conductance.visit(Fill {
            h: self.graph.conductances_mut(),
            pairs: &self.pairs,
            pair_radius: &self.pair_radius,
            pair_length: &self.pair_length,
            radius: &self.radius,
            conductivity: &self.conductivity,
            particles: self.layout.n as usize,
            factor: self.conduction_acceleration,
        });
        Ok(())
    }
}
