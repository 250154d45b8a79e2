//! Stages: the scene's configuration and what each stage changes of it
//! (drivers, loads, background damping), applied between steps by
//! [`MechanicalSolver::enter_stage`]. Configuration, not state: a restored
//! solver is put back in its stage by the caller.

use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::error::SetupError;
use crate::group::Group;
use crate::ramp::Ramp;
use crate::setup::{MechanicalSetup, Motion};
use crate::stage::StageSpec;

/// The scene's own drivers and damping, and the stages' changes.
#[derive(Debug, Default)]
pub(super) struct StagePlan {
    /// Each group's motion and ramp as the scene gives them.
    base_motions: Vec<(Motion, Ramp)>,
    /// Each wall's.
    base_walls: Vec<(Motion, Ramp)>,
    base_damping: f64,
    /// The scene's loads come first in the solver's list; then each stage's.
    base_loads: usize,
    /// Per stage, the index of its first load in the solver's list.
    first_load: Vec<usize>,
    stages: Vec<StageSpec>,
    current: Option<usize>,
}

impl StagePlan {
    pub(super) fn new(setup: &MechanicalSetup) -> StagePlan {
        let mut first_load = Vec::with_capacity(setup.stages.len());
        let mut next = setup.loads.len();
        for s in &setup.stages {
            first_load.push(next);
            next += s.loads.len();
        }
        StagePlan {
            base_motions: setup
                .groups
                .iter()
                .map(|g| (g.motion, g.ramp.clone()))
                .collect(),
            base_walls: setup
                .walls
                .iter()
                .map(|w| (w.motion, w.ramp.clone()))
                .collect(),
            base_damping: setup.background_damping,
            base_loads: setup.loads.len(),
            first_load,
            stages: setup.stages.clone(),
            current: None,
        }
    }
}

/// Gives `g` the stage's motion `set` (its ramp from `start`), else the
/// scene's `base`. `book`: when it starts (or stops) feeling gravity, its
/// potential (`potential`) enters (or leaves) the energies with its new
/// driver, booked as driver work so that the balance carries on unbroken.
fn drive(
    g: &mut Group,
    set: Option<&crate::stage::StageDriver>,
    (motion, ramp): &(Motion, Ramp),
    start: f64,
    book: bool,
    potential: impl Fn(&Group) -> f64,
) {
    let felt = g.driver.as_ref().is_some_and(|d| d.feels_gravity());
    match set {
        Some(d) => g.set_motion(d.motion, d.ramp.shifted(start)),
        None => g.set_motion(*motion, ramp.clone()),
    }
    let feels = g.driver.as_ref().is_some_and(|d| d.feels_gravity());
    if book && felt != feels {
        let u = potential(g);
        g.driver_work += if feels { u } else { -u };
    }
}

/// Every load of a run: the scene's, then each stage's in stage order.
pub(super) fn all_loads(setup: &MechanicalSetup) -> Vec<crate::setup::LoadSpec> {
    let stage_loads = setup.stages.iter().flat_map(|s| s.loads.iter().cloned());
    setup.loads.iter().cloned().chain(stage_loads).collect()
}

impl MechanicalSolver {
    /// Puts the solver in stage `stage` (None: the scene as it is) begun at
    /// time `start`: each rigid group's driver is the stage's or the scene's,
    /// the stage's loads act besides the scene's (from the next force
    /// computation: the half kick that follows uses the forces already
    /// computed, and books their work), the background damping is the
    /// stage's or the scene's. The ramps of the stage count from `start`.
    pub fn enter_stage(&mut self, stage: Option<usize>, start: f64) -> Result<(), SetupError> {
        self.configure_stage(stage, start, true)
    }

    /// Puts a restored solver back in the stage its state was taken in:
    /// [`Self::enter_stage`] without booking again what entering it booked.
    pub fn resume_stage(&mut self, stage: Option<usize>, start: f64) -> Result<(), SetupError> {
        self.configure_stage(stage, start, false)
    }

    fn configure_stage(
        &mut self,
        stage: Option<usize>,
        start: f64,
        book: bool,
    ) -> Result<(), SetupError> {
        let plan = &self.stage_plan;
        let spec = match stage {
            None => None,
            Some(k) => Some(plan.stages.get(k).ok_or_else(|| {
                SetupError::invalid(
                    "stage",
                    format!("stage {k} does not exist: there are {}", plan.stages.len()),
                )
            })?),
        };
        let (particles, gravity) = (&self.particles, self.gravity);
        for (k, (g, base)) in self.groups.iter_mut().zip(&plan.base_motions).enumerate() {
            if g.is_rigid() {
                let set = spec.and_then(|s| s.drivers.iter().find(|d| d.group == k));
                // the potential −Σ m g·x of its members
                let potential = |g: &Group| -> f64 {
                    g.members
                        .iter()
                        .map(|&i| {
                            -particles.mass[i as usize]
                                * gravity.dot(&particles.position[i as usize])
                        })
                        .sum()
                };
                drive(g, set, base, start, book, potential);
            }
        }
        for (k, (w, base)) in self.walls.iter_mut().zip(&plan.base_walls).enumerate() {
            let set = spec.and_then(|s| s.walls.iter().find(|d| d.group == k));
            drive(&mut w.body, set, base, start, book, |g| {
                -g.mass * gravity.dot(&g.displacement)
            });
        }
        let first = spec.map(|_| plan.first_load[stage.unwrap_or(0)]);
        for (k, active) in self.load_active.iter_mut().enumerate() {
            *active = k < plan.base_loads
                || first.is_some_and(|f| k >= f && k < f + spec.map_or(0, |s| s.loads.len()));
        }
        if let (Some(s), Some(f)) = (spec, first) {
            for (l, spec) in self.loads[f..].iter_mut().zip(&s.loads) {
                l.ramp = spec.ramp.shifted(start);
            }
        }
        self.background_damping = spec
            .and_then(|s| s.background_damping)
            .unwrap_or(plan.base_damping);
        self.stage_plan.current = stage;
        if book {
            self.share_loads_now();
        }
        Ok(())
    }

    /// The loads a stage starts (or ends) act from its start: their share,
    /// F f(t)/n at this time, goes into (or out of) the forces the next half
    /// kick uses, as a load of the scene's is in the forces at t = 0.
    fn share_loads_now(&mut self) {
        for k in 0..self.loads.len() {
            let l = &self.loads[k];
            let members = &self.groups[l.group].members;
            let share = if self.load_active[k] {
                l.force * (l.ramp.at(self.time) / members.len().max(1) as f64)
            } else {
                Vec3::zeros()
            };
            let change = share - self.load_share[k];
            if change != Vec3::zeros() {
                for &m in members {
                    self.particles.force[m as usize] += change;
                }
                self.load_share[k] = share;
            }
        }
    }

    /// The stage the solver is in (None: the scene as it is).
    pub fn stage(&self) -> Option<usize> {
        self.stage_plan.current
    }
}
