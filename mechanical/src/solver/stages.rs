//! Stages: the scene's configuration and what each stage changes of it
//! (drivers, loads, background damping), applied between steps by
//! [`MechanicalSolver::enter_stage`]. Configuration, not state: a restored
//! solver is put back in its stage by the caller.

use super::pipeline::MechanicalSolver;
use crate::Vec3;
use crate::error::SetupError;
use crate::group::Group;
use crate::ramp::Ramp;
use crate::setup::{MechanicalSetup, Motion, Rotation};
use crate::stage::StageSpec;

/// The scene's own drivers and damping, and the stages' changes.
#[derive(Debug, Default)]
pub(super) struct StagePlan {
    /// Each group's motion and ramp as the scene gives them.
    base_motions: Vec<(Motion, Ramp)>,
    /// Each wall's.
    base_walls: Vec<(Motion, Ramp)>,
    /// Each group's rotation and each wall's spin, as the scene gives them.
    base_rotations: Vec<Rotation>,
    base_spins: Vec<f64>,
    base_damping: f64,
    /// The scene's loads come first in the solver's list (`..base_loads`),
    /// then each stage's (`stage_loads[k]`).
    base_loads: usize,
    stage_loads: Vec<std::ops::Range<usize>>,
    stages: Vec<StageSpec>,
    current: Option<usize>,
}

impl StagePlan {
    pub(super) fn new(setup: &MechanicalSetup) -> StagePlan {
        let mut stage_loads = Vec::with_capacity(setup.stages.len());
        let mut next = setup.loads.len();
        for s in &setup.stages {
            stage_loads.push(next..next + s.loads.len());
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
            base_rotations: setup.groups.iter().map(|g| g.rotation).collect(),
            base_spins: setup.walls.iter().map(|w| w.spin).collect(),
            base_damping: setup.background_damping,
            base_loads: setup.loads.len(),
            stage_loads,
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
    /// time `start`: each rigid group's and wall's driver (a turning group's
    /// imposed ω, a wall's spin) is the stage's or the scene's, the stage's loads act besides the scene's from `start`
    /// (their share is put into the forces the next half kick uses), the
    /// background damping is the stage's or the scene's. The ramps of the
    /// stage count from `start`.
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
                // an imposed rotation: the stage's ω, else the scene's
                if let Rotation::Imposed(w) = plan.base_rotations[k] {
                    g.rotation =
                        Rotation::Imposed(set.and_then(|d| d.angular_velocity).unwrap_or(w));
                }
            }
        }
        for (k, (w, base)) in self.walls.iter_mut().zip(&plan.base_walls).enumerate() {
            let set = spec.and_then(|s| s.walls.iter().find(|d| d.group == k));
            drive(&mut w.body, set, base, start, book, |g| {
                -g.mass * gravity.dot(&g.displacement)
            });
            w.spec.spin = set.and_then(|d| d.spin).unwrap_or(plan.base_spins[k]);
        }
        let own = stage.map_or(0..0, |k| plan.stage_loads[k].clone());
        for (k, active) in self.load_active.iter_mut().enumerate() {
            *active = k < plan.base_loads || own.contains(&k);
        }
        if let Some(s) = spec {
            for (l, spec) in self.loads[own].iter_mut().zip(&s.loads) {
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
            let share = self.load_share_now(k);
            let change = share - self.load_share[k];
            if change != Vec3::zeros() {
                for &m in &self.groups[self.loads[k].group].members {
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
