//! `grit run`: a scene from its file to the trajectory and the summary.
//!
//! The run is a sequence of plain stages on one `Run`: set up (scene,
//! engine, probes, output files; a checkpoint restored over them), step
//! (advance, check, sample the probes that sample every step, write a frame
//! every `output.every` steps, checkpoint), finish (the trajectory marked
//! complete or failed, the summary). The probes are reached only through
//! [`Probes`].

mod error;
mod files;
mod frame;
mod stages;
mod stop;
mod threads;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

use grit_mechanical::energy::Energies;
use serde_json::{Value, json};

pub use error::RunError;
use error::io;
use files::{Files, SummaryFile, output_path};
pub use stages::StageProgress;
use stages::Stages;
pub use threads::{
    MAX_THREADS_PER_CORE, PARTICLES_PER_THREAD, ThreadCountError, check_thread_count,
    default_threads, thread_pool,
};
use threads::{run_threads, sized_pool};

use super::checkpoint::{self, Checkpoint, LoopState};
use super::core::{Engine, prepare};
use super::coupled::SteadyOutcome;
use super::monitor::Monitor;
use super::options::{RunOptions, UnitsMode};
use super::shared;
use super::signals;
use crate::output::summary;
use crate::output::trajectory::{Frame, TrajectoryHeader, TrajectoryWriter};
use crate::probes::{Probes, View};
use crate::scene::{self, Scene};
use crate::stops::Watch;

/// The scene of `grit run`: as given, else the one a checkpoint records.
pub fn scene_of(scene: Option<&Path>, restart: Option<&Path>) -> Result<PathBuf, RunError> {
    match (scene, restart) {
        (Some(s), _) => Ok(s.to_path_buf()),
        (None, Some(c)) => {
            let c = checkpoint::read(c)?;
            Ok(checkpoint::resolve(&c.scene_path, &c.scene_absolute))
        }
        (None, None) => Err(RunError::NoScene),
    }
}

/// Runs the scene at `scene_path`; returns the summary (also written to
/// `options.summary`). The scene is read and set up on one thread per
/// core; it runs on `options.threads`, or on [`default_threads`].
pub fn run(
    scene_path: &Path,
    options: &RunOptions,
    monitor: &mut dyn Monitor,
) -> Result<Value, RunError> {
    let pool = thread_pool(options.threads)?;
    pool.install(|| run_in_pool(scene_path, options, monitor))
}

fn run_in_pool(
    scene_path: &Path,
    options: &RunOptions,
    monitor: &mut dyn Monitor,
) -> Result<Value, RunError> {
    let restart = options
        .restart
        .as_deref()
        .map(checkpoint::read)
        .transpose()?;
    check_output_paths(
        options.out.as_deref(),
        options.summary.as_deref(),
        options.checkpoint.as_deref(),
    )?;
    if options.units == UnitsMode::Shared {
        if options.restart.is_some() || options.checkpoint_every.is_some() {
            return Err(RunError::SharedCheckpoint);
        }
        let scene = scene::load(scene_path)?;
        let out = output_path(&scene, scene_path, options);
        let summary = options.summary.as_deref();
        let threads = run_threads(options, scene.setup.particles.len());
        return Ok(shared::run(scene_path, summary, &out, threads, monitor)?);
    }
    if options.checkpoint_every == Some(0) {
        return Err(RunError::ZeroCheckpointEvery);
    }
    if let Some(c) = &restart {
        let text = std::fs::read_to_string(scene_path).map_err(io("read the scene", scene_path))?;
        if text != c.scene_text {
            return Err(RunError::SceneChanged {
                scene: scene_path.to_path_buf(),
                checkpoint: options.restart.clone().unwrap_or_default(),
            });
        }
    }
    let (scene, engine) = prepare(scene_path)?;
    match sized_pool(options, engine.solver().particles().len())? {
        Some(pool) => {
            pool.install(|| run_prepared(scene_path, options, monitor, scene, engine, restart))
        }
        None => run_prepared(scene_path, options, monitor, scene, engine, restart),
    }
}

/// Refuses, before any work, output files that cannot be written: a path
/// that is a folder, or one under a file ([`crate::paths::check_file`]).
fn check_output_paths(
    out: Option<&Path>,
    summary: Option<&Path>,
    checkpoint: Option<&Path>,
) -> Result<(), RunError> {
    let files = [
        ("write the trajectory", out),
        ("write the summary", summary),
        ("write the checkpoint", checkpoint),
    ];
    for (doing, path) in files {
        if let Some(path) = path {
            crate::paths::check_file(doing, path)?;
        }
    }
    Ok(())
}

/// The run of a prepared scene, on the current pool.
fn run_prepared(
    scene_path: &Path,
    options: &RunOptions,
    monitor: &mut dyn Monitor,
    scene: Scene,
    engine: Engine,
    restart: Option<Checkpoint>,
) -> Result<Value, RunError> {
    let threads = rayon::current_num_threads();
    let files = Files::new(&scene, scene_path, options, restart.as_ref())?;
    check_output_paths(Some(&files.out), None, Some(&files.checkpoint_path))?;
    let (mut run, summary_file) = Run::start(scene_path, scene, engine, files, options, restart)?;
    let signal = if options.catch_signals {
        Some(signals::catch()?)
    } else {
        None
    };
    let started = Instant::now();
    let first_step = run.engine.solver().steps();
    let ended = run.steps(signal, monitor, started);
    monitor.finish();
    let reason = match ended {
        Ok(reason) => reason,
        Err(stop) => {
            summary_file.remove();
            return Err(run.stopped(stop));
        }
    };
    let frames = run.writer.frames_written();
    let Run {
        scene,
        mut engine,
        probes,
        writer,
        files,
        stages,
        ..
    } = run;
    writer.finish()?;
    let facts = summary::Facts {
        scene_path,
        out: &files.out,
        frames,
        wall: started.elapsed().as_secs_f64(),
        threads,
        reason: &reason,
    };
    let mut value = summarise(&scene, &mut engine, &probes, &facts, first_step);
    if let Some(st) = &stages {
        value["stages"] = st.reports();
    }
    summary_file.write(&value)?;
    Ok(value)
}

/// The summary: the run's facts, the coupled engine's `thermal` section and
/// every probe's part.
fn summarise(
    scene: &Scene,
    engine: &mut Engine,
    probes: &Probes,
    facts: &summary::Facts,
    first_step: u64,
) -> Value {
    let e = engine.solver_mut().energies();
    let m = engine.solver();
    let mut value = summary::run(scene, m, facts);
    // a restarted run's rate: the steps done in this process over its wall time
    value["particle_steps_per_second"] =
        json!(m.particles().len() as f64 * (m.steps() - first_step) as f64 / facts.wall);
    if let Some(c) = engine.coupled() {
        value["thermal"] = c.summary(scene, &e);
    }
    probes.summary(&view(scene, engine, &e), &mut value);
    value
}

/// What the probes see of `engine` now.
fn view<'a>(scene: &'a Scene, engine: &'a Engine, e: &'a Energies) -> View<'a> {
    View {
        scene,
        solver: engine.solver(),
        energies: e,
        thermal: engine.coupled().map(|c| c.thermal_view(e)),
    }
}

/// Returns the engine and the probes to the checkpoint `c` and reopens its
/// trajectory at the checkpoint's frame; also gives the step of the last
/// frame written.
fn resume(
    scene: &Scene,
    engine: &mut Engine,
    probes: &mut Probes,
    (watch, stages, recorded): (&mut Watch, Option<&mut Stages>, &[(String, usize)]),
    c: Checkpoint,
    out: &Path,
    header: TrajectoryHeader,
) -> Result<(TrajectoryWriter, u64), RunError> {
    engine.restore(c.engine)?;
    probes.restore(&c.run.probes)?;
    if !watch.restore(&c.run.stops) {
        return Err(RunError::StopState);
    }
    match (stages, &c.run.stages) {
        (Some(st), Some(p)) => st.restore(scene, engine, p, recorded)?,
        (None, None) => {}
        _ => return Err(RunError::StopState),
    }
    let writer = TrajectoryWriter::reopen(out, header, c.frames)?;
    Ok((writer, c.run.last_written))
}

/// Why the steps ended early: an error (the output is marked failed), or a
/// signal after the checkpoint was written (the output can be continued).
enum Stop {
    Failed(RunError),
    Interrupted(RunError),
}

impl From<RunError> for Stop {
    fn from(e: RunError) -> Self {
        Stop::Failed(e)
    }
}

/// A run being stepped.
struct Run<'a> {
    scene_path: &'a Path,
    scene: Scene,
    engine: Engine,
    probes: Probes,
    /// The `[[stop.when]]` conditions.
    watch: Watch,
    /// The stage the run is in (a scene of `[[stage]]`s).
    stages: Option<Stages>,
    /// The recorded series (name, width), for the stages' conditions.
    recorded: Vec<(String, usize)>,
    writer: TrajectoryWriter,
    files: Files,
    /// Storage index of each particle id, reused between frames.
    order: Vec<u32>,
    /// Step of the last frame written.
    last_written: u64,
}

impl<'a> Run<'a> {
    /// Builds the probes from the set-up state, opens the output (after the
    /// restore of a checkpoint, if any) and the summary file.
    fn start(
        scene_path: &'a Path,
        scene: Scene,
        mut engine: Engine,
        files: Files,
        options: &RunOptions,
        restart: Option<Checkpoint>,
    ) -> Result<(Run<'a>, SummaryFile), RunError> {
        // the probes take the set-up state: built before a restore
        let e = engine.solver_mut().energies();
        let mut probes = Probes::new(&view(&scene, &engine, &e));
        let header = frame::header(&scene, &engine, &probes);
        if let Some(dir) = files.out.parent().filter(|d| !d.as_os_str().is_empty()) {
            crate::paths::create_dir(dir)?;
        }
        let summary_file = SummaryFile::open(options.summary.as_deref())?;
        let mut watch = Watch::new(&scene.stop.when, scene.stop.combine);
        let recorded: Vec<(String, usize)> = probes
            .series(&scene.units)
            .into_iter()
            .map(|s| (s.name, s.width))
            .collect();
        watch
            .bind(&recorded)
            .map_err(|what| RunError::StopSeries {
                path: scene_path.to_path_buf(),
                what,
            })
            .inspect_err(|_| summary_file.remove())?;
        let mut stages =
            Stages::start(&scene, &mut engine, &recorded).inspect_err(|_| summary_file.remove())?;
        let opened = match restart {
            Some(c) => resume(
                &scene,
                &mut engine,
                &mut probes,
                (&mut watch, stages.as_mut(), &recorded),
                c,
                &files.out,
                header,
            ),
            None => TrajectoryWriter::create(&files.out, header)
                .map(|w| (w, 0))
                .map_err(RunError::from),
        };
        let (writer, last_written) = opened.inspect_err(|_| summary_file.remove())?;
        let run = Run {
            scene_path,
            scene,
            engine,
            probes,
            watch,
            stages,
            recorded,
            writer,
            files,
            order: Vec::new(),
            last_written,
        };
        Ok((run, summary_file))
    }

    /// Steps until a stop condition holds; returns why it stopped.
    fn steps(
        &mut self,
        signal: Option<&AtomicUsize>,
        monitor: &mut dyn Monitor,
        started: Instant,
    ) -> Result<String, Stop> {
        let first_step = self.engine.solver().steps();
        monitor.start(
            stop::expected_steps(&self.scene, self.engine.solver()),
            first_step,
        );
        let n = self.engine.solver().particles().len() as f64;
        let every = self.scene.output.every.max(1);
        if first_step == 0 && self.writer.frames_written() == 0 {
            self.write_frame()?;
        }
        let reason = loop {
            // a stage may change the communication step
            let stride = self.engine.stride();
            let run_origin = stop::Origin::default();
            if let Some(r) =
                stop::reason(&self.scene.stop, self.engine.solver(), stride, &run_origin)
            {
                break r;
            }
            if let Some(r) = self.turn_stage()? {
                break r;
            }
            let before = self.engine.solver().steps();
            self.advance(monitor)?;
            let m = self.engine.solver();
            let steps = m.steps();
            let temperatures = self.engine.coupled().map(|c| c.temperatures());
            self.probes.sample(m, temperatures);
            if let Some(r) = self.continue_thermally()? {
                break r;
            }
            if steps.is_multiple_of(every) {
                self.write_frame()?;
                self.last_written = steps;
            }
            if let Some(r) = self.watch.check(self.engine.solver()) {
                break r;
            }
            if let Some(st) = &mut self.stages {
                st.check(self.engine.solver());
            }
            if steps / 100 != before / 100 {
                let m = self.engine.solver();
                let rate = n * (steps - first_step) as f64 / started.elapsed().as_secs_f64();
                monitor.progress(steps, m.time(), &self.scene.units.time, rate);
            }
            if let Some(k) = self.files.checkpoint_every
                && steps / k != before / k
            {
                self.save()?;
            }
            if let Some(sig) = signal.and_then(signals::received) {
                let checkpoint = self.save()?;
                return Err(Stop::Interrupted(RunError::Interrupted {
                    signal: sig,
                    step: steps,
                    time: self.engine.solver().time(),
                    checkpoint,
                }));
            }
        };
        if self.last_written != self.engine.solver().steps() {
            self.write_frame()?;
        }
        if let Some(st) = &mut self.stages
            && !st.closed()
        {
            st.close(&self.scene, &mut self.engine, &reason);
        }
        let two_way = self.scene.thermal.as_ref().is_some_and(|t| t.two_way());
        if let Some(w) = self
            .engine
            .coupled()
            .and_then(|c| c.continuation())
            .and_then(|c| c.unfinished(&reason, two_way))
        {
            monitor.warning(&w);
        }
        Ok(reason)
    }

    /// Ends the stage the run is in when its conditions hold (a frame of
    /// the state it leaves written) and begins the next, as many as end at
    /// once; after the last, the run's stop reason.
    fn turn_stage(&mut self) -> Result<Option<String>, RunError> {
        loop {
            let stride = self.engine.stride();
            let Some(st) = &self.stages else {
                return Ok(None);
            };
            let Some(reason) = st.ended(&self.scene, self.engine.solver(), stride) else {
                return Ok(None);
            };
            let steps = self.engine.solver().steps();
            if self.last_written != steps {
                self.write_frame()?;
                self.last_written = steps;
            }
            let st = self.stages.as_mut().expect("checked above");
            if let Some(end) = st.next(&self.scene, &mut self.engine, &reason, &self.recorded)? {
                return Ok(Some(end));
            }
        }
    }

    /// The thermal continuation's steady solve, once its criterion holds:
    /// the temperatures set to the steady state, and why the run stops.
    fn continue_thermally(&mut self) -> Result<Option<String>, RunError> {
        let Some(c) = self.engine.coupled_mut().filter(|c| c.continuation_ready()) else {
            return Ok(None);
        };
        let outcome = c.solve_steady(&self.scene)?;
        let t = self.engine.solver().time();
        let unit = &self.scene.units.time;
        Ok(match outcome {
            SteadyOutcome::Again => None,
            SteadyOutcome::Done { floating, solves } if solves > 1 => Some(format!(
                "thermal continuation: the fixed point of mechanics and heat reached at t = {t:e} {unit} after {solves} steady solves ({floating} particles with no path to an imposed temperature keep theirs)"
            )),
            SteadyOutcome::Done { floating, .. } => Some(format!(
                "thermal continuation: the mechanics is steady at t = {t:e} {unit}, the thermal steady state solved ({floating} particles with no path to an imposed temperature keep theirs)"
            )),
            SteadyOutcome::NotConverged { solves, change } => Some(format!(
                "thermal continuation: no fixed point of mechanics and heat after {solves} steady solves (the last two differ by up to {change:.3e} K); the last one is kept"
            )),
        })
    }

    /// One advance of the engine, its warnings passed on, and the checks of
    /// the state it left.
    fn advance(&mut self, monitor: &mut dyn Monitor) -> Result<(), RunError> {
        let before = self.engine.solver().steps();
        let t_before = self.engine.solver().time();
        if let Err(e) = self.engine.advance() {
            return Err(
                stop::non_finite(&self.engine).unwrap_or_else(|| RunError::StepFailed {
                    step: before,
                    time: t_before,
                    cause: crate::error_message(&e),
                }),
            );
        }
        for w in self.engine.take_warnings() {
            monitor.warning(&w);
        }
        let m = self.engine.solver();
        if m.went_non_finite() {
            let step = m.steps();
            return Err(
                stop::non_finite(&self.engine).unwrap_or(RunError::NonFiniteSomewhere { step })
            );
        }
        // temperatures are checked after every communication step (O(N))
        match stop::non_finite_temperature(&self.engine) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Writes the frame of the state now: the particles and every probe's values.
    fn write_frame(&mut self) -> Result<(), RunError> {
        if let Some(e) = stop::non_finite(&self.engine) {
            return Err(e);
        }
        let e = self.engine.solver_mut().energies();
        let record = self.probes.record(&view(&self.scene, &self.engine, &e));
        self.watch.frame(&record.series);
        if let Some(st) = &mut self.stages {
            st.frame(&record.series);
        }
        let m = self.engine.solver();
        let mut d = frame::frame_data(m, &mut self.order);
        d.ints.extend(record.ints);
        if let Some(c) = self.engine.coupled() {
            d.scalars.push(c.temperatures().to_vec());
        }
        let scalars: Vec<&[f64]> = d.scalars.iter().map(|v| v.as_slice()).collect();
        let ints: Vec<&[i32]> = d.ints.iter().map(|v| v.as_slice()).collect();
        let series: Vec<&[f64]> = record.series.iter().map(|v| v.as_slice()).collect();
        self.writer.write_frame(&Frame {
            time: m.time(),
            coordinates: &d.coordinates,
            velocities: &d.velocities,
            forces: &d.forces,
            scalars: &scalars,
            ints: &ints,
            series: &series,
        })?;
        Ok(())
    }

    /// Writes a checkpoint (`{step}` in its name replaced by the step);
    /// returns its path.
    fn save(&self) -> Result<PathBuf, RunError> {
        let f = &self.files;
        let path = checkpoint::numbered(&f.checkpoint_path, self.engine.solver().steps());
        let run = LoopState {
            last_written: self.last_written,
            probes: self.probes.save()?,
            stops: self.watch.save(),
            stages: self.stages.as_ref().map(Stages::save),
        };
        checkpoint::write(
            &path,
            &Checkpoint {
                scene_path: self.scene_path.to_path_buf(),
                scene_absolute: f.scene_absolute.clone(),
                scene_text: self.scene.source.text.clone(),
                output: f.out.clone(),
                output_absolute: f.out_absolute.clone(),
                frames: self.writer.frames_written(),
                every: f.checkpoint_every,
                path: f.checkpoint_option.clone(),
                engine: self.engine.state()?,
                run,
            },
        )?;
        Ok(path)
    }

    /// The error of steps that ended early; a failed run's output is marked
    /// failed, an interrupted one's is left to be continued.
    fn stopped(self, stop: Stop) -> RunError {
        match stop {
            Stop::Interrupted(e) => e,
            Stop::Failed(e) => match self.writer.fail() {
                Ok(()) => e,
                Err(marking) => RunError::NotMarkedFailed {
                    message: crate::error_message(&e),
                    marking: crate::error_message(&marking),
                },
            },
        }
    }
}
