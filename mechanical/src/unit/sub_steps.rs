//! How the mechanical unit covers a communication step h with its step Δt:
//! n steps of Δt when h is a whole multiple n Δt (to [`STEP_TOLERANCE`]),
//! else k = ⌈h / Δt⌉ sub-steps of Δt' = h / k ≤ Δt ([`least_sub_steps`], the
//! thermal unit's rule for its explicit sub-steps).

use super::MechanicalUnit;
use grit_coupling::unit::{STEP_TOLERANCE, UnitError, least_sub_steps};

/// The most mechanical steps one communication step may take. A guard
/// against an h that would run for hours or overflow the count, not a
/// stability rule: 10⁹ steps of the smallest scene take longer than a
/// master waits for one fmi2DoStep.
pub const MAX_SUB_STEPS: u64 = 1_000_000_000;

/// The steps of one communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SubSteps {
    /// h = n Δt to [`STEP_TOLERANCE`] relative: n steps of the scene's Δt
    /// itself, as the in-process engine takes them (bit-identical).
    Whole(u64),
    /// Any other h: `count` = ⌈h / Δt⌉ steps of `step` = h / count ≤ Δt.
    Reduced { count: u64, step: f64 },
}

impl SubSteps {
    /// The steps of a communication step `step` (finite and > 0, checked by
    /// `check_step`) under the scene's step `dt`; refused above
    /// [`MAX_SUB_STEPS`].
    pub fn plan(step: f64, dt: f64) -> Result<SubSteps, UnitError> {
        let ratio = step / dt;
        // ⌈h / Δt⌉ ≤ MAX_SUB_STEPS then bounds either plan's count
        if ratio.is_nan() || ratio > MAX_SUB_STEPS as f64 {
            return Err(UnitError::StepFailed(format!(
                "the communication step h = {step:e} needs more than {MAX_SUB_STEPS} mechanical steps of Δt = {dt:e} (h / Δt = {ratio:e})"
            )));
        }
        let whole = ratio.round();
        if whole >= 1.0 && (ratio - whole).abs() <= STEP_TOLERANCE * whole {
            return Ok(SubSteps::Whole(whole as u64));
        }
        let count = least_sub_steps(step, dt);
        Ok(SubSteps::Reduced {
            count,
            step: step / count as f64,
        })
    }

    /// How many steps.
    pub fn count(self) -> u64 {
        match self {
            SubSteps::Whole(n) => n,
            SubSteps::Reduced { count, .. } => count,
        }
    }
}

impl MechanicalUnit {
    /// `count` solver steps of its current Δt, the heat of each added to
    /// `heat`; a position that goes non-finite stops them with an error.
    /// The heat is summed in storage order (one pass without an index per
    /// step) and put into id order at the end and when a neighbour rebuild
    /// may have reordered the particles: each particle's sum takes the same
    /// additions in the same order as `heat[id] += d` each step would.
    pub(super) fn sub_steps(&mut self, count: u64) -> Result<(), UnitError> {
        self.gather_sums();
        let mut builds = self.solver.neighbours().builds;
        let mut result = Ok(());
        for _ in 0..count {
            self.solver.step();
            if self.solver.neighbours().builds != builds {
                builds = self.solver.neighbours().builds;
                self.scatter_sums();
                self.gather_sums();
            }
            let p = self.solver.particles();
            for (s, &d) in self.sums.iter_mut().zip(&p.dissipated) {
                *s += d;
            }
            if self.solver.went_non_finite() {
                result = Err(UnitError::StepFailed(format!(
                    "a particle position went non-finite at t = {:e}",
                    self.time()
                )));
                break;
            }
        }
        self.scatter_sums();
        result
    }

    /// `sums` = `heat` in the particles' current storage order `sum_ids`.
    fn gather_sums(&mut self) {
        self.sum_ids.clone_from(&self.solver.particles().id);
        self.sums.clear();
        self.sums
            .extend(self.sum_ids.iter().map(|&id| self.heat[id as usize]));
    }

    /// `heat[id]` = the running sum of the particle `id` (`sums` in the
    /// storage order `sum_ids`).
    fn scatter_sums(&mut self) {
        for (&s, &id) in self.sums.iter().zip(&self.sum_ids) {
            self.heat[id as usize] = s;
        }
    }
}
