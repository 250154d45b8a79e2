//! What temperatures do to the mechanics of a scene with thermal coupling.

use super::pipeline::MechanicalSolver;
use crate::error::SetupError;
use crate::setup::ThermalCoupling;
use rayon::prelude::*;

impl MechanicalSolver {
    /// The thermal coupling of the scene, if any.
    pub fn thermal(&self) -> Option<&ThermalCoupling> {
        self.thermal.as_ref().map(|t| &t.spec)
    }

    /// Temperatures last set, by id (T_ref until set); `None` without thermal coupling.
    pub fn temperatures(&self) -> Option<&[f64]> {
        self.thermal.as_ref().map(|t| &t.temperature[..])
    }

    /// Radii at T_ref, R⁰, by id; `None` without thermal coupling.
    pub fn reference_radii(&self) -> Option<&[f64]> {
        self.thermal.as_ref().map(|t| &t.base_radius[..])
    }

    /// Lets the temperatures `t_by_id` (K, by id) act on a scene with thermal
    /// coupling, until the next call:
    ///
    /// - radii R_i = R_i⁰ (1 + β_m (T_i − T_ref)), masses and inertias unchanged;
    /// - joints: grips and rest gap scaled with the radii (see
    ///   [`crate::bond::JointThermal`]), and K, k and the rupture forces × s,
    ///   s = clamp((T_soft − T̄)/(T_soft − T_ref), 0, 1), T̄ = ½(T_i + T_j); the
    ///   damping coefficient keeps its set-up value. A joint whose s reaches 0
    ///   breaks (counted in [`Self::broken_bonds`]).
    ///
    /// The elastic energy E a joint holds scales with s; the loss E (1 − s₁/s₀)
    /// (negative on cooling) is booked as rupture dissipation, half to each end,
    /// in `dissipated_total` now and in `dissipated` of the next step. The work
    /// of the radius change on the springs is not booked: it shows in the
    /// elastic energy from the next force computation on.
    ///
    /// The forces of the last step are kept for the next half kick. The
    /// neighbour list is rebuilt once displacement + radius growth since the
    /// last build exceeds skin / 2. Nothing is changed when the call fails:
    /// no thermal coupling, a length other than N, a non-finite temperature, a
    /// radius that would not be positive, or radii too large for a periodic box.
    /// Cost O(N + joints), no allocation.
    pub fn set_temperatures(&mut self, t_by_id: &[f64]) -> Result<(), SetupError> {
        let Some(th) = &mut self.thermal else {
            return Err(SetupError::invalid(
                "thermal",
                "the scene has no thermal coupling: temperatures do not act on the mechanics",
            ));
        };
        let n = self.particles.len();
        if t_by_id.len() != n {
            return Err(SetupError::invalid(
                "temperature",
                format!("{n} particles but {} temperatures", t_by_id.len()),
            ));
        }
        let t_ref = th.spec.reference_temperature;
        let beta = &th.spec.expansion;
        let material = &self.particles.material;
        let ids = &self.particles.id;
        let base = &th.base_radius;
        let factor =
            |i: usize| 1.0 + beta[material[i] as usize] * (t_by_id[ids[i] as usize] - t_ref);
        // refuse before changing anything: the smallest offending id
        let bad = (0..n)
            .into_par_iter()
            .filter(|&i| {
                let t = t_by_id[ids[i] as usize];
                !(t.is_finite() && factor(i) > 0.0)
            })
            .map(|i| ids[i])
            .min();
        if let Some(id) = bad {
            let t = t_by_id[id as usize];
            return Err(SetupError::invalid(
                format!("temperature[{id}]"),
                if t.is_finite() {
                    format!(
                        "T = {t} K gives a radius ≤ 0 (1 + β (T − T_ref) ≤ 0, T_ref = {t_ref} K)"
                    )
                } else {
                    format!("must be finite, got {t}")
                },
            ));
        }
        if let Some(b) = &self.bonds {
            let temperature = |i: usize| t_by_id[ids[i] as usize];
            if let Some((k, t, s)) = b.first_negative_softening(temperature, &th.softening) {
                let (i, j) = (ids[b.i[k] as usize], ids[b.j[k] as usize]);
                let law = b
                    .law_names
                    .get(b.law[k] as usize)
                    .map_or("", String::as_str);
                return Err(SetupError::invalid(
                    format!("temperature[{}]", i.min(j)),
                    format!(
                        "the joint between particles {i} and {j} (law \"{law}\") is at T̄ = {t} K, where its softening law gives s = {s} < 0 (a negative stiffness): the law's curve must stay ≥ 0 over the temperatures the run reaches"
                    ),
                ));
            }
        }
        let r_max = (0..n)
            .into_par_iter()
            .map(|i| base[ids[i] as usize] * factor(i))
            .reduce(|| 0.0, f64::max);
        self.neighbours.check_domain_for(&self.domain, r_max)?;
        let built = &th.built_radius;
        th.growth = self
            .particles
            .radius
            .par_iter_mut()
            .enumerate()
            .map(|(i, r)| {
                let id = ids[i] as usize;
                *r = base[id] * factor(i);
                *r - built[id]
            })
            .reduce(|| 0.0, f64::max);
        th.temperature.copy_from_slice(t_by_id);
        if let Some(b) = &mut self.bonds {
            let temperature = |i: usize| t_by_id[ids[i] as usize];
            let softened = b.apply_temperatures(
                factor,
                temperature,
                &th.softening,
                &mut th.pending,
                &mut self.particles.dissipated_total,
                &mut self.scratch,
            );
            th.pending_any |= softened.changed > 0;
            self.dissipated.rupture += softened.released;
            if softened.broken > 0 {
                self.neighbours.release_broken(b);
            }
        }
        Ok(())
    }
}
