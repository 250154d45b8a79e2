//! The stages of a run (`[[stage]]`, docs/scenes.md): which one the run is
//! in and where it began, its own stop conditions, and the report of each
//! stage that ended. A run without stages has none of this.

use grit_mechanical::MechanicalSolver;
use serde_json::Value;

use super::error::RunError;
use super::stop::{self, Origin};
use crate::engine::core::Engine;
use crate::scene::Scene;
use crate::stops::{Combine, Watch};

/// Where the run is in its stages: the plain part of [`Stages`], kept in
/// checkpoints as it is.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Clock {
    index: usize,
    origin: Origin,
    /// Driver and load work, and dissipated energy, at the stage's start.
    start_work: f64,
    start_dissipated: f64,
    /// Why the stage's `[[stage.stop.when]]` stopped it at the last check,
    /// if they did.
    pending: Option<String>,
    /// The reports of the stages that ended.
    reports: Vec<StageReport>,
}

/// What the summary's `stages` says of a stage that ended.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct StageReport {
    name: String,
    stop_reason: String,
    start_step: u64,
    end_step: u64,
    start_time: f64,
    end_time: f64,
    steps: u64,
    broken_bonds: u64,
    driver_work: f64,
    dissipated: f64,
    kinetic_energy: f64,
}

/// The stage a run is in.
pub struct Stages {
    clock: Clock,
    /// The stage's `[[stage.stop.when]]` conditions.
    watch: Watch,
}

/// What a checkpoint keeps of [`Stages`].
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageProgress {
    clock: Clock,
    stops: Vec<Vec<u8>>,
}

/// The watch of stage `k`'s conditions, its times counted from `start`,
/// its series found among the run's.
fn watch(
    scene: &Scene,
    k: usize,
    start: f64,
    recorded: &[(String, usize)],
) -> Result<Watch, RunError> {
    let s = &scene.stages[k].stop;
    let mut w = Watch::new(&s.when, s.combine).starting_at(start);
    w.bind(recorded).map_err(|what| RunError::StageSeries {
        stage: scene.stages[k].name.clone(),
        what,
    })?;
    Ok(w)
}

impl Stages {
    /// Checks every stage's watched series against the run's, and puts a
    /// fresh run in its first stage (None: the scene has no stages).
    pub fn start(
        scene: &Scene,
        engine: &mut Engine,
        recorded: &[(String, usize)],
    ) -> Result<Option<Stages>, RunError> {
        if scene.stages.is_empty() {
            return Ok(None);
        }
        // the first stage's are checked as it begins
        for k in 1..scene.stages.len() {
            watch(scene, k, 0.0, recorded)?;
        }
        let mut stages = Stages {
            clock: Clock::default(),
            watch: Watch::new(&[], Combine::Any),
        };
        stages.begin(scene, engine, 0, recorded)?;
        Ok(Some(stages))
    }

    /// Back to a checkpoint's progress: the engine (already restored) put
    /// back in its stage.
    pub fn restore(
        &mut self,
        scene: &Scene,
        engine: &mut Engine,
        p: &StageProgress,
        recorded: &[(String, usize)],
    ) -> Result<(), RunError> {
        let c = &p.clock;
        if c.index >= scene.stages.len() {
            return Err(RunError::StopState);
        }
        let mut w = watch(scene, c.index, c.origin.time, recorded)?;
        if !w.restore(&p.stops) {
            return Err(RunError::StopState);
        }
        engine.enter_stage(scene, c.index, c.origin.time, true)?;
        self.clock = c.clone();
        self.watch = w;
        Ok(())
    }

    pub fn save(&self) -> StageProgress {
        StageProgress {
            clock: self.clock.clone(),
            stops: self.watch.save(),
        }
    }

    /// Stage `k` begins now.
    fn begin(
        &mut self,
        scene: &Scene,
        engine: &mut Engine,
        k: usize,
        recorded: &[(String, usize)],
    ) -> Result<(), RunError> {
        let e = engine.solver_mut().energies();
        let m = engine.solver();
        let c = &mut self.clock;
        c.index = k;
        c.origin = Origin {
            step: m.steps(),
            time: m.time(),
            broken: m.broken_bonds(),
        };
        c.start_work = e.driver_work;
        c.start_dissipated = e.dissipated.total();
        c.pending = None;
        self.watch = watch(scene, k, m.time(), recorded)?;
        engine.enter_stage(scene, k, c.origin.time, false)?;
        Ok(())
    }

    /// Asks the stage's `[[stage.stop.when]]` conditions after a step.
    pub fn check(&mut self, m: &MechanicalSolver) {
        if self.clock.pending.is_none() {
            self.clock.pending = self.watch.check(m);
        }
    }

    /// Hands the stage's series conditions the values of a frame.
    pub fn frame(&mut self, series: &[Vec<f64>]) {
        self.watch.frame(series);
    }

    /// Why the stage ends now, if it does.
    pub fn ended(&self, scene: &Scene, m: &MechanicalSolver, stride: u64) -> Option<String> {
        let c = &self.clock;
        c.pending
            .clone()
            .or_else(|| stop::reason(&scene.stages[c.index].stop, m, stride, &c.origin))
    }

    /// Ends the stage for `reason` (its report kept) and begins the next;
    /// after the last, the run's stop reason.
    pub fn next(
        &mut self,
        scene: &Scene,
        engine: &mut Engine,
        reason: &str,
        recorded: &[(String, usize)],
    ) -> Result<Option<String>, RunError> {
        self.close(scene, engine, reason);
        let k = self.clock.index;
        if k + 1 == scene.stages.len() {
            let name = &scene.stages[k].name;
            return Ok(Some(format!("stage '{name}' (the last): {reason}")));
        }
        self.begin(scene, engine, k + 1, recorded)?;
        Ok(None)
    }

    /// Keeps the report of the stage the run is in, ended for `reason`.
    pub fn close(&mut self, scene: &Scene, engine: &mut Engine, reason: &str) {
        let e = engine.solver_mut().energies();
        let m = engine.solver();
        let c = &mut self.clock;
        c.reports.push(StageReport {
            name: scene.stages[c.index].name.clone(),
            stop_reason: reason.to_string(),
            start_step: c.origin.step,
            end_step: m.steps(),
            start_time: c.origin.time,
            end_time: m.time(),
            steps: m.steps() - c.origin.step,
            broken_bonds: m.broken_bonds() - c.origin.broken,
            driver_work: e.driver_work - c.start_work,
            dissipated: e.dissipated.total() - c.start_dissipated,
            kinetic_energy: e.kinetic + e.rotational,
        });
    }

    /// The reports of the stages that ended, in order.
    pub fn reports(&self) -> Value {
        serde_json::to_value(&self.clock.reports).unwrap_or(Value::Null)
    }

    /// Whether the stage the run is in has its report.
    pub fn closed(&self) -> bool {
        self.clock.reports.len() > self.clock.index
    }
}
