//! The stages of a run (`[[stage]]`, docs/scenes.md): which one the run is
//! in and where it began, its own stop conditions, and the report of each
//! stage that ended. A run without stages has none of this.

use grit_mechanical::MechanicalSolver;
use serde_json::{Value, json};

use super::error::RunError;
use super::stop::{self, Origin};
use crate::engine::core::Engine;
use crate::scene::Scene;
use crate::stops::Watch;

/// The stage a run is in.
pub struct Stages {
    index: usize,
    origin: Origin,
    /// Driver and load work, and dissipated energy, at the stage's start.
    start_work: f64,
    start_dissipated: f64,
    /// The stage's `[[stage.stop.when]]` conditions.
    watch: Watch,
    /// Why they stopped the stage at the last check, if they did.
    pending: Option<String>,
    /// The reports of the stages that ended (JSON text).
    reports: Vec<String>,
}

/// What a checkpoint keeps of [`Stages`].
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageProgress {
    index: usize,
    origin: Origin,
    start_work: f64,
    start_dissipated: f64,
    stops: Vec<Vec<u8>>,
    pending: Option<String>,
    reports: Vec<String>,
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
        for k in 1..scene.stages.len() {
            watch(scene, k, 0.0, recorded)?;
        }
        let mut stages = Stages {
            index: 0,
            origin: Origin::default(),
            start_work: 0.0,
            start_dissipated: 0.0,
            watch: watch(scene, 0, 0.0, recorded)?,
            pending: None,
            reports: Vec::new(),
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
        if p.index >= scene.stages.len() {
            return Err(RunError::StopState);
        }
        let mut w = watch(scene, p.index, p.origin.time, recorded)?;
        if !w.restore(&p.stops) {
            return Err(RunError::StopState);
        }
        engine.enter_stage(scene, p.index, p.origin.time, true)?;
        *self = Stages {
            index: p.index,
            origin: p.origin,
            start_work: p.start_work,
            start_dissipated: p.start_dissipated,
            watch: w,
            pending: p.pending.clone(),
            reports: p.reports.clone(),
        };
        Ok(())
    }

    pub fn save(&self) -> StageProgress {
        StageProgress {
            index: self.index,
            origin: self.origin,
            start_work: self.start_work,
            start_dissipated: self.start_dissipated,
            stops: self.watch.save(),
            pending: self.pending.clone(),
            reports: self.reports.clone(),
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
        self.index = k;
        self.origin = Origin {
            step: m.steps(),
            time: m.time(),
            broken: m.broken_bonds(),
        };
        self.start_work = e.driver_work;
        self.start_dissipated = e.dissipated.total();
        self.watch = watch(scene, k, m.time(), recorded)?;
        self.pending = None;
        engine.enter_stage(scene, k, self.origin.time, false)?;
        Ok(())
    }

    /// Asks the stage's `[[stage.stop.when]]` conditions after a step.
    pub fn check(&mut self, m: &MechanicalSolver) {
        if self.pending.is_none() {
            self.pending = self.watch.check(m);
        }
    }

    /// Hands the stage's series conditions the values of a frame.
    pub fn frame(&mut self, series: &[Vec<f64>]) {
        self.watch.frame(series);
    }

    /// Why the stage ends now, if it does.
    pub fn ended(&self, scene: &Scene, m: &MechanicalSolver, stride: u64) -> Option<String> {
        self.pending
            .clone()
            .or_else(|| stop::reason(&scene.stages[self.index].stop, m, stride, &self.origin))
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
        let name = &scene.stages[self.index].name;
        if self.index + 1 == scene.stages.len() {
            return Ok(Some(format!("stage '{name}' (the last): {reason}")));
        }
        self.begin(scene, engine, self.index + 1, recorded)?;
        Ok(None)
    }

    /// Keeps the report of the stage the run is in, ended for `reason`.
    pub fn close(&mut self, scene: &Scene, engine: &mut Engine, reason: &str) {
        let e = engine.solver_mut().energies();
        let m = engine.solver();
        let report = json!({
            "name": scene.stages[self.index].name,
            "stop_reason": reason,
            "start_step": self.origin.step,
            "end_step": m.steps(),
            "start_time": self.origin.time,
            "end_time": m.time(),
            "steps": m.steps() - self.origin.step,
            "broken_bonds": m.broken_bonds() - self.origin.broken,
            "driver_work": e.driver_work - self.start_work,
            "dissipated": e.dissipated.total() - self.start_dissipated,
            "kinetic_energy": e.kinetic + e.rotational,
        });
        self.reports.push(report.to_string());
    }

    /// The reports of the stages that ended, in order.
    pub fn reports(&self) -> Value {
        Value::Array(
            self.reports
                .iter()
                .map(|r| serde_json::from_str(r).unwrap_or(Value::Null))
                .collect(),
        )
    }

    /// Whether the stage the run is in has its report.
    pub fn closed(&self) -> bool {
        self.reports.len() > self.index
    }
}
