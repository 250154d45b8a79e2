//! When the run loop stops: the scene's stop conditions, and the checks for
//! a state that went non-finite.

use grit_mechanical::MechanicalSolver;

use super::error::RunError;
use crate::engine::core::Engine;
use crate::scene::{Scene, StopConditions};

/// Where a set of stop conditions counts from: the run's start, or a
/// stage's (its step, time and broken joints then).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Origin {
    pub step: u64,
    pub time: f64,
    pub broken: u64,
}

/// Why a run (or a stage, counted from `origin`) stopped, if one of the
/// conditions `s` holds now.
pub fn reason(
    s: &StopConditions,
    m: &MechanicalSolver,
    stride: u64,
    origin: &Origin,
) -> Option<String> {
    // stop at the step (or communication step) closest to the end time
    let half = 0.5 * stride as f64 * m.time_step();
    if let Some(t) = s.end_time
        && m.time() + half >= t
    {
        return Some(format!("end_time {t} reached"));
    }
    if let Some(d) = s.duration
        && m.time() - origin.time + half >= d
    {
        return Some(format!("duration {d} reached"));
    }
    if let Some(n) = s.steps
        && m.steps() - origin.step >= n
    {
        return Some(format!("{n} steps done"));
    }
    if let Some(n) = s.broken_bonds
        && m.broken_bonds() - origin.broken >= n
    {
        return Some(format!(
            "{} bonds broken (limit {n})",
            m.broken_bonds() - origin.broken
        ));
    }
    if let Some((solid, n)) = s.detached {
        let d = m.detached(solid);
        if d >= n {
            return Some(format!(
                "{d} particles detached from solid '{}' (limit {n})",
                m.solid_names()[solid]
            ));
        }
    }
    None
}

/// Estimated steps of the run, when the stop conditions fix it.
pub fn expected_steps(scene: &Scene, m: &MechanicalSolver) -> Option<u64> {
    let by_time = scene
        .stop
        .end_time
        .map(|t| (t / m.time_step()).round() as u64);
    match (by_time, scene.stop.steps) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// The first particle with a non-finite temperature (by id).
pub fn non_finite_temperature(engine: &Engine) -> Option<RunError> {
    let m = engine.solver();
    let c = engine.coupled()?;
    let i = c.temperatures().iter().position(|t| !t.is_finite())?;
    Some(RunError::NonFinite {
        step: m.steps(),
        time: m.time(),
        particle: i + 1,
        what: format!("temperature {}", c.temperatures()[i]),
    })
}

/// The first particle with a non-finite temperature, position or velocity.
pub fn non_finite(engine: &Engine) -> Option<RunError> {
    if let Some(e) = non_finite_temperature(engine) {
        return Some(e);
    }
    let m = engine.solver();
    let p = m.particles();
    for i in 0..p.len() {
        for (what, v) in [("position", &p.position[i]), ("velocity", &p.velocity[i])] {
            if !v.iter().all(|x| x.is_finite()) {
                return Some(RunError::NonFinite {
                    step: m.steps(),
                    time: m.time(),
                    particle: p.id[i] as usize + 1,
                    what: format!("{what} {:?}", v.as_slice()),
                });
            }
        }
    }
    None
}
