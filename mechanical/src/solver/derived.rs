//! The quantities the set-up derives from the scene's numbers, checked:
//! each number may be in its range while what grit makes of it is not (a
//! mass that underflows to 0, a stiffness that makes the critical step 0, a
//! kinetic energy that overflows). Each refusal names the keys that lead
//! there.

use crate::critical::CriticalStep;
use crate::error::SetupError;
use crate::particles::ParticleSet;
use crate::setup::MechanicalSetup;

/// Each particle's mass and moment of inertia (as `p`, built in input order
/// from `setup`, holds them) finite and > 0, and its kinetic energy finite.
/// The error's key is the material's density or the particle's velocity.
pub(super) fn check_particles(setup: &MechanicalSetup, p: &ParticleSet) -> Result<(), SetupError> {
    for (k, s) in setup.particles.iter().enumerate() {
        let (mass, inertia) = (p.mass[k], 1.0 / p.inv_inertia[k]);
        let material = &setup.materials[s.material];
        let (rho, r) = (material.density, s.radius);
        for (what, value) in [("mass", mass), ("moment of inertia", inertia)] {
            if !(value.is_finite() && value >= f64::MIN_POSITIVE) {
                return Err(SetupError::invalid(
                    format!("material[{}].density", s.material),
                    format!(
                        "particle {k}'s {what} is {value:e}: the density {rho:e} of material \
                         \"{}\" and the radius {r:e} give no finite {what} > 0 (it {})",
                        material.name,
                        if value.is_finite() {
                            "underflows"
                        } else {
                            "overflows"
                        }
                    ),
                ));
            }
        }
        let v2 = s.velocity.norm_squared();
        let w2 = s.angular_velocity.norm_squared();
        let energy = 0.5 * mass * v2 + 0.5 * inertia * w2;
        if !energy.is_finite() {
            let field = if (0.5 * mass * v2).is_finite() {
                "angular_velocity"
            } else {
                "velocity"
            };
            return Err(SetupError::invalid(
                format!("particle[{k}].{field}"),
                format!(
                    "its kinetic energy ½ m v² + ½ I ω² overflows (m = {mass:e}, \
                     v = [{:e}, {:e}, {:e}], ω = [{:e}, {:e}, {:e}])",
                    s.velocity.x,
                    s.velocity.y,
                    s.velocity.z,
                    s.angular_velocity.x,
                    s.angular_velocity.y,
                    s.angular_velocity.z
                ),
            ));
        }
    }
    Ok(())
}

/// The critical step finite and > 0, the time step finite and > 0, and
/// the damping's α ω Δt finite.
pub(super) fn check_steps(critical: &CriticalStep, dt: f64) -> Result<(), SetupError> {
    let c = critical.step;
    if !(c.is_finite() && c > 0.0) {
        return Err(SetupError::invalid(
            "time",
            format!(
                "the critical step Δt_c is {c:e} ({}): the stiffnesses and masses give no \
                 finite step > 0; lower the materials' `stiffness` or raise their `density` or the radii",
                critical.reason
            ),
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SetupError::invalid(
            "time",
            format!("the time step Δt is {dt:e} (Δt_c = {c:e}): it must be finite and > 0"),
        ));
    }
    let excess = critical.damping_rate * dt;
    if !excess.is_finite() {
        return Err(SetupError::invalid(
            "time",
            format!(
                "the damping's α ω Δt is {excess:e} ({}): the stiffnesses and masses give no \
                 finite frequency; lower the materials' `stiffness` or raise their `density`",
                critical.reason
            ),
        ));
    }
    Ok(())
}
