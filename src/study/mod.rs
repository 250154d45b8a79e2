//! `grit study`: one scene run at several settings (the cartesian product of
//! the `--vary` lists), each compared with a reference run in the results the
//! scene declares (`[study] results`, docs/scenes.md), against its cost: a
//! table on stdout, `study.csv` and a Pareto plot `study.png`
//! (docs/speed-accuracy.md).
//!
//! A setting is applied by editing the scene's TOML document (toml_edit) and
//! writing it as `<out-dir>/sNN.toml`, which the normal loader then checks:
//! a bad value is refused with the loader's message (file, line, key, limit),
//! prefixed with the `--vary` argument responsible. Every setting is checked
//! before anything runs.

mod edit;
mod error;
mod knob;
mod measure;
mod report;

use std::path::{Path, PathBuf};

use serde_json::Value;
use toml_edit::DocumentMut;

use crate::engine::run as engine_run;
use crate::engine::{Monitor, RunOptions, prepare};
use crate::scene::{self, Scene, StudyResult};
use edit::{Edit, Planned};
pub use error::StudyError;
use knob::{Knob, Reference, Setting};
pub use knob::{KnobError, VaryError};
pub use measure::MeasureError;
use measure::{Observed, Scale};
pub use report::{Outcome, Row, RunRecord};

/// The command line of `grit study`.
#[derive(Debug, Clone, Default)]
pub struct StudyOptions {
    /// `KNOB=V1,V2,...`, one per knob.
    pub vary: Vec<String>,
    /// `finest`, a setting number, or `KNOB=V,...`.
    pub reference: String,
    /// Folder of the scenes, trajectories, summaries, CSV and plot (default
    /// `study_<scene stem>`).
    pub out_dir: Option<PathBuf>,
    /// Worker threads of every run.
    pub threads: Option<usize>,
    /// Runs of each setting: the wall time is their median (≥ 1).
    pub repeat: usize,
}

/// What `grit study` shows on stdout: the table, the notes under it (the
/// reference and what each error means), and the files written.
pub struct Report {
    pub table: String,
    pub notes: Vec<String>,
    pub csv: PathBuf,
    pub png: PathBuf,
}

/// A run's summary and results, or why it failed.
type Ran = Result<(Value, Vec<Observed>), StudyError>;

/// Everything a study runs, checked before the first run.
struct Plan {
    base: Scene,
    knobs: Vec<Knob>,
    settings: Vec<Setting>,
    reference: Setting,
    /// The reference's index among the settings (None: run apart).
    ref_index: Option<usize>,
    dir: PathBuf,
    end_time: Option<f64>,
    planned: Vec<Planned>,
}

/// `grit study SCENE --vary ... [--reference ...] [--out-dir DIR] [--threads N]`:
/// every setting checked, then run (the reference first), compared, and
/// written to `study.csv` and `study.png`. `monitor` hears the progress
/// (notes, each run's steps).
pub fn run(
    scene_path: &Path,
    o: &StudyOptions,
    monitor: &mut dyn Monitor,
) -> Result<Report, StudyError> {
    let plan = plan(scene_path, o)?;
    let results = plan.base.study.clone();
    monitor.note(&format!(
        "study: {} runs of {} ({} setting(s), reference: {}){}",
        plan.planned.len(),
        scene_path.display(),
        plan.settings.len(),
        plan.reference.describe(&plan.knobs),
        plan.end_time.map_or(String::new(), |t| format!(
            "; every run stops at t = {t:e} (stop.steps of the scene at its own step)"
        ))
    ));
    let done = execute(&plan, &results, o, monitor)?;
    report(&plan, &results, done)
}

/// Reads the knobs and the reference, and writes and checks every setting's scene.
fn plan(scene_path: &Path, o: &StudyOptions) -> Result<Plan, StudyError> {
    if o.vary.is_empty() {
        return Err(StudyError::NoKnob);
    }
    if let Some(t) = o.threads {
        crate::engine::run::check_thread_count(t)?;
    }
    if o.repeat == 0 {
        return Err(StudyError::ZeroRepeat);
    }
    let base = scene::load(scene_path)?;
    let text = std::fs::read_to_string(scene_path).map_err(|source| StudyError::ReadScene {
        path: scene_path.to_path_buf(),
        source,
    })?;
    let doc: DocumentMut = text.parse().map_err(|source| StudyError::Toml {
        path: scene_path.to_path_buf(),
        source,
    })?;
    let knobs = o
        .vary
        .iter()
        .map(|a| Knob::parse(a))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, k) in knobs.iter().enumerate() {
        if let Some(j) = knobs[..i].iter().find(|j| j.path == k.path) {
            return Err(StudyError::VariedTwice {
                arg: k.arg.clone(),
                path: k.path.clone(),
                other: j.arg.clone(),
            });
        }
    }
    let settings = knob::product(&knobs);
    let (reference, ref_index) = Reference::parse(&o.reference)?.choose(&knobs, &settings)?;
    let dir = o.out_dir.clone().unwrap_or_else(|| {
        let stem = scene_path
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy());
        PathBuf::from(format!("study_{stem}"))
    });
    crate::paths::create_dir(&dir)?;
    let end_time = common_end_time(&base, scene_path, &knobs)?;
    let digits = settings.len().to_string().len();
    let mut planned: Vec<Planned> = settings
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let stem = format!("s{:0digits$}", i + 1);
            planned_at(
                &dir,
                (i + 1).to_string(),
                &stem,
                s.clone(),
                ref_index == Some(i),
            )
        })
        .collect();
    if ref_index.is_none() {
        planned.push(planned_at(
            &dir,
            "ref".into(),
            "ref",
            reference.clone(),
            true,
        ));
    }
    let edit = Edit {
        doc: &doc,
        knobs: &knobs,
        title: &base.title,
        end_time,
    };
    for p in &planned {
        edit.check(p)?;
    }
    Ok(Plan {
        base,
        knobs,
        settings,
        reference,
        ref_index,
        dir,
        end_time,
        planned,
    })
}

/// Runs every planned setting, the reference first (nothing can be compared
/// without it: its failure stops the study).
fn execute(
    plan: &Plan,
    results: &[StudyResult],
    o: &StudyOptions,
    monitor: &mut dyn Monitor,
) -> Result<Vec<Option<Ran>>, StudyError> {
    let planned = &plan.planned;
    let order: Vec<usize> = planned
        .iter()
        .position(|p| p.is_reference)
        .into_iter()
        .chain((0..planned.len()).filter(|&i| !planned[i].is_reference))
        .collect();
    let mut done: Vec<Option<Ran>> = (0..planned.len()).map(|_| None).collect();
    for (n, &i) in order.iter().enumerate() {
        let p = &planned[i];
        monitor.note(&format!(
            "study: run {}/{}: setting {} ({})",
            n + 1,
            planned.len(),
            p.label,
            p.setting.describe(&plan.knobs)
        ));
        let outcome = run_setting(p, o.threads, o.repeat, monitor).and_then(|summary| {
            let observed = measure::observe(results, &summary, &p.nc)?;
            Ok((summary, observed))
        });
        if let Err(e) = outcome {
            if p.is_reference {
                return Err(StudyError::ReferenceFailed {
                    label: p.label.clone(),
                    setting: p.setting.describe(&plan.knobs),
                    source: Box::new(e),
                });
            }
            monitor.note(&format!(
                "study: setting {} failed: {}",
                p.label,
                crate::error_message(&e)
            ));
            done[i] = Some(Err(e));
            continue;
        }
        done[i] = Some(outcome);
    }
    Ok(done)
}

/// The rows against the reference, the table and its notes, the CSV and the plot.
fn report(
    plan: &Plan,
    results: &[StudyResult],
    done: Vec<Option<Ran>>,
) -> Result<Report, StudyError> {
    let knobs = &plan.knobs;
    let ref_run = plan
        .planned
        .iter()
        .position(|p| p.is_reference)
        .expect("planned");
    let Some(Ok((_, ref_obs))) = &done[ref_run] else {
        unreachable!("the reference ran first and succeeded")
    };
    let ref_obs = ref_obs.clone();
    let scale = Scale::of(&scene::load(&plan.planned[ref_run].scene_file)?);
    let rows: Vec<Row> = plan
        .planned
        .iter()
        .zip(done)
        .map(|(p, d)| Row {
            label: p.label.clone(),
            setting: p.setting.clone(),
            is_reference: p.is_reference,
            outcome: match d {
                Some(Ok((summary, obs))) => {
                    Outcome::Done(record(results, &summary, &obs, &ref_obs, &scale))
                }
                Some(Err(e)) => Outcome::Failed(crate::error_message(&e)),
                None => Outcome::Failed("not run".into()),
            },
        })
        .collect();
    let mut notes = vec![format!(
        "* reference: {}{}",
        plan.reference.describe(knobs),
        if plan.ref_index.is_none() {
            " (run apart, row ref)"
        } else {
            ""
        }
    )];
    for (r, obs) in results.iter().zip(&ref_obs) {
        let note =
            measure::reference_scale(*r, obs, &scale).map_or(String::new(), |s| format!("; {s}"));
        notes.push(format!(
            "  {}: error {}{note} (value: {})",
            r.name(),
            measure::error_meaning(*r),
            measure::value_meaning(*r)
        ));
    }
    let table = report::table(knobs, results, &rows);
    let csv = plan.dir.join("study.csv");
    crate::plot::write_atomically(&csv, report::csv(knobs, results, &rows).as_bytes()).map_err(
        |source| StudyError::Output {
            path: csv.clone(),
            source,
        },
    )?;
    let png = plan.dir.join("study.png");
    report::pareto(&png, &plan.base.title, results, &rows)?;
    Ok(Report {
        table,
        notes,
        csv,
        png,
    })
}

/// Runs a planned setting `repeat` times and returns the first run's
/// summary with the median wall time of the runs (and the rate at it). The
/// repeats must give the same summary but for the wall time and the rate:
/// grit is deterministic, and a difference stops the study.
fn run_setting(
    p: &Planned,
    threads: Option<usize>,
    repeat: usize,
    monitor: &mut dyn Monitor,
) -> Result<Value, StudyError> {
    let options = RunOptions {
        out: Some(p.nc.clone()),
        summary: Some(p.json.clone()),
        threads,
        ..RunOptions::default()
    };
    let without_cost = |s: &Value| {
        let mut s = s.clone();
        if let Some(m) = s.as_object_mut() {
            m.remove("wall_seconds");
            m.remove("particle_steps_per_second");
            m.remove("peak_memory_bytes");
        }
        s
    };
    let mut first = engine_run::run(&p.scene_file, &options, monitor)?;
    let mut walls = vec![first["wall_seconds"].as_f64().unwrap_or(f64::NAN)];
    for k in 2..=repeat {
        let again = engine_run::run(&p.scene_file, &options, monitor)?;
        if without_cost(&again) != without_cost(&first) {
            return Err(StudyError::NotDeterministic {
                run: k,
                label: p.label.clone(),
            });
        }
        walls.push(again["wall_seconds"].as_f64().unwrap_or(f64::NAN));
    }
    walls.sort_by(f64::total_cmp);
    let mid = walls.len() / 2;
    let wall = if walls.len() % 2 == 1 {
        walls[mid]
    } else {
        0.5 * (walls[mid - 1] + walls[mid])
    };
    if repeat > 1 {
        let each: Vec<String> = walls.iter().map(|w| format!("{w}")).collect();
        monitor.note(&format!(
            "study: setting {}: {repeat} runs, wall seconds {}; median {wall}",
            p.label,
            each.join(", ")
        ));
    }
    let work = first["particles"].as_f64().unwrap_or(f64::NAN)
        * first["steps"].as_f64().unwrap_or(f64::NAN);
    first["wall_seconds"] = serde_json::json!(wall);
    first["particle_steps_per_second"] = serde_json::json!(work / wall);
    Ok(first)
}

fn planned_at(
    dir: &Path,
    label: String,
    stem: &str,
    setting: Setting,
    is_reference: bool,
) -> Planned {
    Planned {
        label,
        setting,
        is_reference,
        scene_file: dir.join(format!("{stem}.toml")),
        nc: dir.join(format!("{stem}.nc")),
        json: dir.join(format!("{stem}.json")),
    }
}

/// The run's cost and its results against the reference.
fn record(
    results: &[StudyResult],
    summary: &Value,
    obs: &[Observed],
    reference: &[Observed],
    scale: &Scale,
) -> RunRecord {
    let num = |k: &str| summary[k].as_f64().unwrap_or(f64::NAN);
    RunRecord {
        steps: summary["steps"].as_u64().unwrap_or(0),
        time: num("time"),
        wall: num("wall_seconds"),
        rate: num("particle_steps_per_second"),
        values: obs.iter().map(|o| o.value).collect(),
        errors: results
            .iter()
            .zip(obs.iter().zip(reference))
            .map(|(r, (o, ref_o))| measure::error(*r, o, ref_o, scale))
            .collect(),
    }
}

/// When a knob changes the time step and the scene stops after `stop.steps`,
/// the simulated time those steps cover at the scene's own step (with
/// `stop.end_time` if it comes first): every setting then stops at that time
/// instead, so that all cover the same time.
fn common_end_time(base: &Scene, path: &Path, knobs: &[Knob]) -> Result<Option<f64>, StudyError> {
    let Some(steps) = base.stop.steps else {
        return Ok(None);
    };
    if !knobs.iter().any(|k| k.changes_step) {
        return Ok(None);
    }
    let (_, engine) = prepare(path)?;
    let t = steps as f64 * engine.solver().time_step();
    Ok(Some(base.stop.end_time.map_or(t, |e| e.min(t))))
}
