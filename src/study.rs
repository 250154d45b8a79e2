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

mod knob;
mod measure;
mod report;

use std::path::{Path, PathBuf};

use serde_json::Value;
use toml_edit::DocumentMut;

use crate::run::{self, RunOptions};
use crate::scene::{self, Scene, StudyResult};
use knob::{Knob, Reference, Setting};
use measure::{Observed, Scale};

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

/// One line of the study's outputs.
pub struct Row {
    /// The setting's number (from 1), or `ref` for a reference run apart.
    pub label: String,
    pub setting: Setting,
    pub is_reference: bool,
    pub outcome: Outcome,
}

/// How a run went.
pub enum Outcome {
    Done(RunRecord),
    /// The run stopped with this message (a setting that blows up is a result too).
    Failed(String),
}

/// What a study keeps of one run.
pub struct RunRecord {
    pub steps: u64,
    /// Simulated time at the end.
    pub time: f64,
    pub wall: f64,
    /// Particle-steps per second.
    pub rate: f64,
    /// The value of each result, and its error against the reference.
    pub values: Vec<f64>,
    pub errors: Vec<f64>,
}

/// A run's summary and results, or why it failed.
type Ran = Result<(Value, Vec<Observed>), String>;

/// A setting checked and ready to run.
struct Planned {
    label: String,
    setting: Setting,
    is_reference: bool,
    scene_file: PathBuf,
    nc: PathBuf,
    json: PathBuf,
}

/// `grit study SCENE --vary ... [--reference ...] [--out-dir DIR] [--threads N]`.
pub fn run(scene_path: &Path, o: &StudyOptions) -> Result<(), String> {
    if o.vary.is_empty() {
        return Err("give at least one --vary KNOB=V1,V2,...".into());
    }
    if o.threads == Some(0) {
        return Err("--threads must be at least 1".into());
    }
    if o.repeat == 0 {
        return Err("--repeat must be at least 1".into());
    }
    let base = scene::load(scene_path).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("{}: cannot read the scene file: {e}", scene_path.display()))?;
    let doc: DocumentMut = text
        .parse()
        .map_err(|e| format!("{}: {e}", scene_path.display()))?;
    let knobs = o
        .vary
        .iter()
        .map(|a| Knob::parse(a))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, k) in knobs.iter().enumerate() {
        if let Some(j) = knobs[..i].iter().find(|j| j.path == k.path) {
            return Err(format!(
                "--vary {}: {} is already varied by --vary {}",
                k.arg, k.path, j.arg
            ));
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
    std::fs::create_dir_all(&dir)
        .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    let end_time = common_end_time(&base, scene_path, &knobs)?;

    let digits = settings.len().to_string().len();
    let mut plan: Vec<Planned> = settings
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let stem = format!("s{:0digits$}", i + 1);
            planned(
                &dir,
                (i + 1).to_string(),
                &stem,
                s.clone(),
                ref_index == Some(i),
            )
        })
        .collect();
    if ref_index.is_none() {
        plan.push(planned(&dir, "ref".into(), "ref", reference.clone(), true));
    }
    let edit = Edit {
        doc: &doc,
        knobs: &knobs,
        title: &base.title,
        end_time,
    };
    for p in &plan {
        edit.check(p)?;
    }

    let results = base.study.clone();
    eprintln!(
        "study: {} runs of {} ({} setting(s), reference: {}){}",
        plan.len(),
        scene_path.display(),
        settings.len(),
        reference.describe(&knobs),
        end_time.map_or(String::new(), |t| format!(
            "; every run stops at t = {t:e} (stop.steps of the scene at its own step)"
        ))
    );
    // the reference first: nothing can be compared without it
    let order: Vec<usize> = plan
        .iter()
        .position(|p| p.is_reference)
        .into_iter()
        .chain((0..plan.len()).filter(|&i| !plan[i].is_reference))
        .collect();
    let mut done: Vec<Option<Ran>> = (0..plan.len()).map(|_| None).collect();
    for (n, &i) in order.iter().enumerate() {
        let p = &plan[i];
        eprintln!(
            "study: run {}/{}: setting {} ({})",
            n + 1,
            plan.len(),
            p.label,
            p.setting.describe(&knobs)
        );
        let outcome = run_setting(p, o.threads, o.repeat).and_then(|summary| {
            let observed = measure::observe(&results, &summary, &p.nc)?;
            Ok((summary, observed))
        });
        if let Err(e) = &outcome {
            if p.is_reference {
                return Err(format!(
                    "the reference run (setting {}: {}) failed: {e}",
                    p.label,
                    p.setting.describe(&knobs)
                ));
            }
            eprintln!("study: setting {} failed: {e}", p.label);
        }
        done[i] = Some(outcome);
    }

    let ref_run = plan.iter().position(|p| p.is_reference).expect("planned");
    let Some(Ok((_, ref_obs))) = &done[ref_run] else {
        unreachable!("the reference ran first and succeeded")
    };
    let ref_obs = ref_obs.clone();
    let scale = Scale::of(&scene::load(&plan[ref_run].scene_file).map_err(|e| e.to_string())?);
    let rows: Vec<Row> = plan
        .iter()
        .zip(done)
        .map(|(p, d)| Row {
            label: p.label.clone(),
            setting: p.setting.clone(),
            is_reference: p.is_reference,
            outcome: match d {
                Some(Ok((summary, obs))) => {
                    Outcome::Done(record(&results, &summary, &obs, &ref_obs, &scale))
                }
                Some(Err(e)) => Outcome::Failed(e),
                None => Outcome::Failed("not run".into()),
            },
        })
        .collect();

    println!("{}", report::table(&knobs, &results, &rows));
    println!(
        "* reference: {}{}",
        reference.describe(&knobs),
        if ref_index.is_none() {
            " (run apart, row ref)"
        } else {
            ""
        }
    );
    for (r, obs) in results.iter().zip(&ref_obs) {
        let note =
            measure::reference_scale(*r, obs, &scale).map_or(String::new(), |s| format!("; {s}"));
        println!(
            "  {}: error {}{note} (value: {})",
            r.name(),
            measure::error_meaning(*r),
            measure::value_meaning(*r)
        );
    }
    let csv = dir.join("study.csv");
    crate::plot::write_atomically(&csv, report::csv(&knobs, &results, &rows).as_bytes())
        .map_err(|e| crate::error_message(&e.at(&csv)))?;
    let png = dir.join("study.png");
    report::pareto(&png, &base.title, &results, &rows).map_err(|e| crate::error_message(&e))?;
    println!("{}\n{}", csv.display(), png.display());
    Ok(())
}

/// Runs a planned setting `repeat` times and returns the first run's
/// summary with the median wall time of the runs (and the rate at it). The
/// repeats must give the same summary but for the wall time and the rate:
/// grit is deterministic, and a difference stops the study.
fn run_setting(p: &Planned, threads: Option<usize>, repeat: usize) -> Result<Value, String> {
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
        }
        s
    };
    let mut first = run::run(&p.scene_file, &options)?;
    let mut walls = vec![first["wall_seconds"].as_f64().unwrap_or(f64::NAN)];
    for k in 2..=repeat {
        let again = run::run(&p.scene_file, &options)?;
        if without_cost(&again) != without_cost(&first) {
            return Err(format!(
                "run {k} of setting {} gave another summary than run 1; grit runs are deterministic, so this is a bug to report",
                p.label
            ));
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
        eprintln!(
            "study: setting {}: {repeat} runs, wall seconds {}; median {wall}",
            p.label,
            each.join(", ")
        );
    }
    let work = first["particles"].as_f64().unwrap_or(f64::NAN)
        * first["steps"].as_f64().unwrap_or(f64::NAN);
    first["wall_seconds"] = serde_json::json!(wall);
    first["particle_steps_per_second"] = serde_json::json!(work / wall);
    Ok(first)
}

fn planned(dir: &Path, label: String, stem: &str, setting: Setting, is_reference: bool) -> Planned {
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
fn common_end_time(base: &Scene, path: &Path, knobs: &[Knob]) -> Result<Option<f64>, String> {
    let Some(steps) = base.stop.steps else {
        return Ok(None);
    };
    if !knobs.iter().any(|k| k.changes_step) {
        return Ok(None);
    }
    let (_, engine) = run::prepare(path)?;
    let t = steps as f64 * engine.solver().time_step();
    Ok(Some(base.stop.end_time.map_or(t, |e| e.min(t))))
}

/// The base document and what every setting changes in it.
struct Edit<'a> {
    doc: &'a DocumentMut,
    knobs: &'a [Knob],
    /// The base scene's title, kept when the file has none (the default title
    /// would be the setting file's name).
    title: &'a str,
    end_time: Option<f64>,
}

impl Edit<'_> {
    /// The scene text of `setting`.
    fn text(&self, setting: &Setting, only: Option<usize>) -> Result<String, String> {
        let mut d = self.doc.clone();
        if d.get("title").is_none() {
            d["title"] = toml_edit::value(self.title);
        }
        for (i, (k, v)) in self.knobs.iter().zip(&setting.0).enumerate() {
            if only.is_none_or(|o| o == i) {
                k.apply(&mut d, v)?;
            }
        }
        if let Some(t) = self.end_time
            && let Some(stop) = d.get_mut("stop").and_then(|s| s.as_table_like_mut())
        {
            stop.remove("steps");
            stop.insert("end_time", toml_edit::value(t));
        }
        Ok(d.to_string())
    }

    /// Writes the setting's scene file and builds it as `grit run` would;
    /// a refusal names the `--vary` argument(s) responsible.
    fn check(&self, p: &Planned) -> Result<(), String> {
        let text = self.text(&p.setting, None)?;
        std::fs::write(&p.scene_file, &text)
            .map_err(|e| format!("{}: cannot write the scene: {e}", p.scene_file.display()))?;
        let Err(e) = run::prepare(&p.scene_file) else {
            return Ok(());
        };
        let name = p.scene_file.display().to_string();
        // which knob is refused on its own
        let alone: Vec<String> = (0..self.knobs.len())
            .filter(|&i| {
                self.text(&p.setting, Some(i)).is_ok_and(|t| {
                    scene::parse(&t, &name).map_or(true, |s| {
                        grit_mechanical::MechanicalSolver::new(&s.setup).is_err()
                    })
                })
            })
            .map(|i| {
                format!(
                    "--vary {} (value {})",
                    self.knobs[i].arg, p.setting.0[i].text
                )
            })
            .collect();
        let who = if alone.is_empty() {
            format!(
                "the setting {} ({})",
                p.label,
                self.knobs
                    .iter()
                    .zip(&p.setting.0)
                    .map(|(k, v)| format!("--vary {} value {}", k.arg, v.text))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            alone.join(", ")
        };
        Err(format!("{who}: {e}"))
    }
}
