//! `grit run`: a scene from its file to the trajectory and the summary.

use crate::checkpoint::{Checkpoint, EngineState, LoopState};
use crate::coupled::{Coupled, Profile};
use crate::cutting::CuttingProbe;
use crate::damage::DamageProfile;
use crate::output::trajectory::{
    FieldSpec, Frame, SeriesSpec, TrajectoryHeader, TrajectoryWriter, Units as OutUnits,
};
use crate::scene::{self, Scene};
use grit_mechanical::MechanicalSolver;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};
use signal_hook::consts::{SIGINT, SIGTERM};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: Option<PathBuf>,
    pub summary: Option<PathBuf>,
    pub threads: Option<usize>,
    pub units: UnitsMode,
    /// Write a checkpoint every this many mechanical steps (at the first
    /// communication step that reaches a multiple, in a coupled run).
    pub checkpoint_every: Option<u64>,
    /// The checkpoint file (default: the output's path with extension `.checkpoint`).
    pub checkpoint: Option<PathBuf>,
    /// Continue the run of this checkpoint.
    pub restart: Option<PathBuf>,
    /// Catch SIGINT and SIGTERM: write a checkpoint and stop (the command line does).
    pub catch_signals: bool,
}

/// Where the units of a run live.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum UnitsMode {
    /// The solvers in this process (no master at all for mechanics only).
    #[value(name = "inprocess")]
    #[default]
    InProcess,
    /// The units' FMI 2.0 shared libraries, loaded with libloading.
    Shared,
}

/// What advances a run: the mechanical solver alone (a scene without
/// `[thermal]`: no thermal state, no master), or the coupled units.
pub enum Engine {
    Mechanics(Box<MechanicalSolver>),
    Coupled(Box<Coupled>),
}

impl Engine {
    pub fn solver(&self) -> &MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver(),
        }
    }

    pub fn solver_mut(&mut self) -> &mut MechanicalSolver {
        match self {
            Engine::Mechanics(m) => m,
            Engine::Coupled(c) => c.mechanics.solver_mut(),
        }
    }

    pub fn coupled(&self) -> Option<&Coupled> {
        match self {
            Engine::Mechanics(_) => None,
            Engine::Coupled(c) => Some(c),
        }
    }

    pub fn coupled_mut(&mut self) -> Option<&mut Coupled> {
        match self {
            Engine::Mechanics(_) => None,
            Engine::Coupled(c) => Some(c),
        }
    }

    /// Mechanical steps per advance: 1, or the communication step n.
    pub fn stride(&self) -> u64 {
        self.coupled().map_or(1, Coupled::ratio)
    }

    /// One mechanical step, or one communication step of the coupled units.
    pub fn advance(&mut self) -> Result<(), String> {
        match self {
            Engine::Mechanics(m) => {
                m.step();
                Ok(())
            }
            Engine::Coupled(c) => c.advance(),
        }
    }
}

/// Loads a scene and builds its solver(s), with every refusal located in the file.
pub fn prepare(path: &Path) -> Result<(Scene, Engine), String> {
    let scene = scene::load(path).map_err(|e| e.to_string())?;
    let solver =
        MechanicalSolver::new(&scene.setup).map_err(|e| scene.source.locate(&e).to_string())?;
    let engine = if scene.thermal.is_some() {
        Engine::Coupled(Box::new(Coupled::new(&scene, solver)?))
    } else {
        Engine::Mechanics(Box::new(solver))
    };
    Ok((scene, engine))
}

pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err("--threads must be at least 1".into());
        }
        b = b.num_threads(t);
    }
    b.build()
        .map_err(|e| format!("cannot start the thread pool: {e}"))
}

/// Why a run stopped.
fn stop_reason(scene: &Scene, m: &MechanicalSolver, stride: u64) -> Option<String> {
    let s = &scene.stop;
    // stop at the step (or communication step) closest to the end time
    if let Some(t) = s.end_time
        && m.time() + 0.5 * stride as f64 * m.time_step() >= t
    {
        return Some(format!("end_time {t} reached"));
    }
    if let Some(n) = s.steps
        && m.steps() >= n
    {
        return Some(format!("{n} steps done"));
    }
    if let Some(n) = s.broken_bonds
        && m.broken_bonds() >= n
    {
        return Some(format!("{} bonds broken (limit {n})", m.broken_bonds()));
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
fn expected_steps(scene: &Scene, m: &MechanicalSolver) -> Option<u64> {
    let by_time = scene
        .stop
        .end_time
        .map(|t| (t / m.time_step()).round() as u64);
    match (by_time, scene.stop.steps) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Per-frame series of the scene, in the order of [`series_specs`].
fn series_values(scene: &Scene, m: &mut MechanicalSolver) -> Vec<Vec<f64>> {
    let e = m.energies();
    let groups = m.groups().len();
    let mut forces = Vec::with_capacity(3 * groups);
    let mut moved = Vec::with_capacity(3 * groups);
    for g in 0..groups {
        forces.extend(m.group_force(g).iter());
        moved.extend(m.groups()[g].displacement.iter());
    }
    vec![
        vec![e.kinetic],
        vec![e.rotational],
        vec![e.elastic],
        vec![e.gravitational],
        vec![e.dissipated.total()],
        vec![e.driver_work],
        vec![e.balance()],
        vec![m.broken_bonds() as f64],
        forces,
        moved,
    ]
    .into_iter()
    .chain(scene.output.friction.as_ref().map(|f| {
        let force = m.group_force(f.group);
        let normal = force[f.normal_axis].abs();
        vec![if normal > 0.0 {
            force[f.sliding_axis].abs() / normal
        } else {
            0.0
        }]
    }))
    .collect()
}

fn series_specs(scene: &Scene, groups: usize) -> Vec<SeriesSpec> {
    let u = &scene.units;
    let s = |name: &str, units: &str, long: &str, width: usize| SeriesSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
        width,
    };
    vec![
        s(
            "kinetic_energy",
            &u.energy,
            "translational kinetic energy",
            1,
        ),
        s(
            "rotational_energy",
            &u.energy,
            "rotational kinetic energy",
            1,
        ),
        s(
            "elastic_energy",
            &u.energy,
            "energy stored in contacts and bonds",
            1,
        ),
        s(
            "gravitational_energy",
            &u.energy,
            "gravitational potential energy",
            1,
        ),
        s(
            "dissipated_energy",
            &u.energy,
            "energy dissipated since the start",
            1,
        ),
        s(
            "driver_work",
            &u.energy,
            "work done by the group drivers since the start",
            1,
        ),
        s(
            "energy_balance",
            &u.energy,
            "kinetic + elastic + gravitational + dissipated - driver work",
            1,
        ),
        s(
            "broken_bonds",
            "1",
            "solid joints broken since the start",
            1,
        ),
        s(
            "group_force",
            &u.force,
            "contact and bond force on each group (x, y, z per group)",
            3 * groups,
        ),
        s(
            "group_displacement",
            &u.length,
            "displacement of each rigid group since the start",
            3 * groups,
        ),
    ]
    .into_iter()
    .chain(scene.output.friction.as_ref().map(|f| {
        s(
            "friction_coefficient",
            "1",
            &format!(
                "|F_{}| / |F_{}| of the contact and joint force on group {}",
                ["x", "y", "z"][f.sliding_axis],
                ["x", "y", "z"][f.normal_axis],
                scene.setup.groups[f.group].name
            ),
            1,
        )
    }))
    .collect()
}

struct FrameData {
    coordinates: Vec<[f64; 3]>,
    velocities: Vec<[f64; 3]>,
    forces: Vec<[f64; 3]>,
    scalars: Vec<Vec<f64>>,
    ints: Vec<Vec<i32>>,
}

/// Gathers the particle arrays in id order.
fn frame_data(m: &MechanicalSolver, order: &mut Vec<u32>) -> FrameData {
    let p = m.particles();
    order.resize(p.len(), 0);
    p.fill_index_of_id(order);
    let v3 = |a: &[grit_mechanical::Vec3]| {
        order
            .iter()
            .map(|&i| a[i as usize].into())
            .collect::<Vec<[f64; 3]>>()
    };
    let f64s = |a: &[f64]| order.iter().map(|&i| a[i as usize]).collect::<Vec<f64>>();
    let mut ints = vec![
        order.iter().map(|&i| p.id[i as usize] as i32 + 1).collect(),
        order.iter().map(|&i| p.group[i as usize] as i32).collect(),
        order
            .iter()
            .map(|&i| p.material[i as usize] as i32 + 1)
            .collect(),
    ];
    if let Some(b) = m.bonds() {
        ints.push(order.iter().map(|&i| b.count[i as usize] as i32).collect());
    }
    FrameData {
        coordinates: v3(&p.position),
        velocities: v3(&p.velocity),
        forces: v3(&p.force),
        scalars: vec![
            f64s(&p.radius),
            f64s(&p.mass),
            f64s(&p.dissipated_total),
            order
                .iter()
                .map(|&i| p.angular_velocity[i as usize].norm())
                .collect(),
        ],
        ints,
    }
}

/// First particle with a non-finite temperature (by id), as a message.
fn non_finite_temperature(engine: &Engine) -> Option<String> {
    let m = engine.solver();
    let c = engine.coupled()?;
    let i = c.temperatures().iter().position(|t| !t.is_finite())?;
    Some(format!(
        "the run went non-finite at step {} (t = {:e}): particle {} has temperature {}; the output holds the frames before",
        m.steps(),
        m.time(),
        i + 1,
        c.temperatures()[i]
    ))
}

/// First particle with a non-finite position, velocity or temperature, as a message.
fn non_finite(engine: &Engine) -> Option<String> {
    if let Some(message) = non_finite_temperature(engine) {
        return Some(message);
    }
    let m = engine.solver();
    let p = m.particles();
    for i in 0..p.len() {
        for (what, v) in [("position", &p.position[i]), ("velocity", &p.velocity[i])] {
            if !v.iter().all(|x| x.is_finite()) {
                return Some(format!(
                    "the run went non-finite at step {} (t = {:e}): particle {} has {} {:?}; the output holds the frames before",
                    m.steps(),
                    m.time(),
                    p.id[i] + 1,
                    what,
                    v.as_slice()
                ));
            }
        }
    }
    None
}

/// The scene of `grit run`: as given, else the one a checkpoint records.
pub fn scene_of(scene: Option<&Path>, restart: Option<&Path>) -> Result<PathBuf, String> {
    match (scene, restart) {
        (Some(s), _) => Ok(s.to_path_buf()),
        (None, Some(c)) => {
            let c = crate::checkpoint::read(c)?;
            Ok(crate::checkpoint::resolve(&c.scene_path, &c.scene_absolute))
        }
        (None, None) => Err("grit run needs a scene file (or --restart CHECKPOINT)".into()),
    }
}

pub fn run(scene_path: &Path, options: &RunOptions) -> Result<Value, String> {
    let pool = thread_pool(options.threads)?;
    pool.install(|| run_in_pool(scene_path, options, pool.current_num_threads()))
}

/// The trajectory file: `--out`, else the scene's `output.file`, else
/// `<scene stem>.nc` in the current folder.
fn output_path(scene: &Scene, scene_path: &Path, options: &RunOptions) -> PathBuf {
    options
        .out
        .clone()
        .or_else(|| scene.output.file.clone())
        .unwrap_or_else(|| {
            PathBuf::from(format!(
                "{}.nc",
                scene_path
                    .file_stem()
                    .map_or("grit".into(), |s| s.to_string_lossy())
            ))
        })
}

/// The signal that stopped the run (SIGINT or SIGTERM), 0 while none came.
static SIGNAL: std::sync::OnceLock<Arc<AtomicUsize>> = std::sync::OnceLock::new();

/// The signal a run stopped on after writing its checkpoint, if any: grit
/// then exits with 128 + its number.
pub fn interrupted_by() -> Option<i32> {
    let s = SIGNAL.get()?.load(Ordering::Relaxed);
    (s != 0).then_some(s as i32)
}

/// From now on SIGINT and SIGTERM only raise the flag the run loop checks
/// after every advance (it then writes a checkpoint and stops).
fn catch_signals() -> Result<&'static AtomicUsize, String> {
    let flag = SIGNAL.get_or_init(|| Arc::new(AtomicUsize::new(0)));
    for sig in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(sig, Arc::clone(flag), sig as usize)
            .map_err(|e| format!("cannot catch signal {sig}: {e}"))?;
    }
    Ok(flag)
}

fn signal_name(sig: usize) -> &'static str {
    if sig == SIGINT as usize {
        "SIGINT"
    } else {
        "SIGTERM"
    }
}

impl Engine {
    /// The dynamic state, for a checkpoint.
    fn state(&self) -> Result<EngineState, String> {
        Ok(match self {
            Engine::Mechanics(m) => EngineState::Mechanics(Box::new(m.state())),
            Engine::Coupled(c) => EngineState::Coupled(Box::new(c.state()?)),
        })
    }

    /// Returns to a checkpoint's state (the engine is built from the same scene).
    fn restore(&mut self, state: EngineState) -> Result<(), String> {
        match (self, state) {
            (Engine::Mechanics(m), EngineState::Mechanics(s)) => {
                m.restore(*s).map_err(|e| e.to_string())
            }
            (Engine::Coupled(c), EngineState::Coupled(s)) => c.restore(*s),
            _ => Err(
                "the checkpoint is of a run with another engine (mechanics only / coupled)".into(),
            ),
        }
    }
}

/// Why the step loop ended early: an error (the output is marked failed), or
/// a signal after the checkpoint was written (the output can be continued).
enum Stop {
    Failed(String),
    Interrupted(String),
}

impl From<String> for Stop {
    fn from(e: String) -> Self {
        Stop::Failed(e)
    }
}

fn run_in_pool(scene_path: &Path, options: &RunOptions, threads: usize) -> Result<Value, String> {
    let restart = options
        .restart
        .as_deref()
        .map(crate::checkpoint::read)
        .transpose()?;
    if options.units == UnitsMode::Shared {
        if options.restart.is_some() || options.checkpoint_every.is_some() {
            return Err(
                "--restart and --checkpoint-every need --units inprocess (the default)".into(),
            );
        }
        let scene = scene::load(scene_path).map_err(|e| e.to_string())?;
        let out = output_path(&scene, scene_path, options);
        return crate::shared::run(scene_path, options, &out, threads);
    }
    if options.checkpoint_every == Some(0) {
        return Err("--checkpoint-every must be at least 1 step".into());
    }
    if let Some(c) = &restart {
        let text = std::fs::read_to_string(scene_path)
            .map_err(|e| format!("{}: {e}", scene_path.display()))?;
        if text != c.scene_text {
            return Err(format!(
                "{}: the scene changed since the checkpoint {} was written; a run continues only on the scene it started from",
                scene_path.display(),
                options
                    .restart
                    .as_deref()
                    .unwrap_or(Path::new(""))
                    .display()
            ));
        }
    }
    let (scene, mut engine) = prepare(scene_path)?;
    let m = engine.solver();
    let out =
        match &restart {
            Some(c) => {
                if let Some(o) = options.out.as_ref().filter(|o| {
                    crate::checkpoint::absolute(o) != c.output_absolute && **o != c.output
                }) {
                    return Err(format!(
                        "--out {}: the checkpoint continues {}; leave --out out or give that file",
                        o.display(),
                        c.output.display()
                    ));
                }
                crate::checkpoint::resolve(&c.output, &c.output_absolute)
            }
            None => output_path(&scene, scene_path, options),
        };
    let checkpoint_every = options
        .checkpoint_every
        .or(restart.as_ref().and_then(|c| c.every));
    let checkpoint_option = options
        .checkpoint
        .clone()
        .or(restart.as_ref().and_then(|c| c.path.clone()));
    let checkpoint_path = checkpoint_option
        .clone()
        .unwrap_or_else(|| crate::checkpoint::default_path(&out));
    let u = &scene.units;
    // profile, damage and cutting probes take the set-up state: built before a restore
    let profile = engine
        .coupled()
        .and_then(|_| scene.thermal.as_ref()?.profile)
        .map(|(axis, bins)| Profile::new(m, axis, bins));
    let damage = (scene.damage.as_ref()).map(|d| DamageProfile::new(d, &scene.setup, m));
    // shared by the frame writer and the step loop (forces averaged over the steps)
    let cutting = std::cell::RefCell::new(scene.cutting.as_ref().map(|c| CuttingProbe::new(c, m)));
    let field = |name: &str, units: &str, long: &str| FieldSpec {
        name: name.into(),
        units: units.into(),
        long_name: long.into(),
    };
    let mut int_fields = vec![
        field("id", "1", "particle identifier, 1-based, in scene order"),
        field("group", "1", "group index (0: free particles)"),
        field("type", "1", "material index, 1-based"),
    ];
    if m.bonds().is_some() {
        int_fields.push(field("bonds", "1", "intact solid joints of the particle"));
    }
    if cutting.borrow().is_some() {
        int_fields.push(CuttingProbe::state_field());
    }
    let groups = m.groups().len();
    let header = TrajectoryHeader {
        n_atoms: m.particles().len(),
        title: scene.title.clone(),
        program_version: env!("CARGO_PKG_VERSION").into(),
        units: OutUnits {
            length: u.length.clone(),
            time: u.time.clone(),
            mass: u.mass.clone(),
            velocity: u.velocity.clone(),
            force: u.force.clone(),
            energy: u.energy.clone(),
        },
        periodic: m.domain().periodic,
        cell_origin: m.domain().lower.into(),
        cell_lengths: m.domain().cell_lengths(),
        scalar_fields: vec![
            field("radius", &u.length, "particle radius"),
            field("mass", &u.mass, "particle mass"),
            field(
                "dissipated",
                &u.energy,
                "mechanical energy dissipated into the particle since the start",
            ),
            field("spin", &format!("1/{}", u.time), "angular speed"),
        ]
        .into_iter()
        .chain(
            engine
                .coupled()
                .map(|_| field("temperature", "K", "particle temperature")),
        )
        .collect(),
        int_fields,
        series: series_specs(&scene, groups)
            .into_iter()
            .chain(profile.iter().flat_map(|p| p.series_specs(u)))
            .chain(engine.coupled().into_iter().flat_map(|c| c.series_specs(u)))
            .chain(damage.iter().flat_map(DamageProfile::series_specs))
            .chain(cutting.borrow().iter().flat_map(|c| c.series_specs(u)))
            .collect(),
        series_labels: ["group_force", "group_displacement"]
            .iter()
            .map(|series| {
                let labels = m
                    .groups()
                    .iter()
                    .flat_map(|g| ["x", "y", "z"].map(|a| format!("{}.{a}", g.name)))
                    .collect();
                (series.to_string(), labels)
            })
            .chain(
                engine
                    .coupled()
                    .into_iter()
                    .flat_map(Coupled::series_labels),
            )
            .chain(
                cutting
                    .borrow()
                    .iter()
                    .flat_map(CuttingProbe::series_labels),
            )
            .collect(),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    // the summary file is opened before the run, so that a path that cannot be
    // written is refused before any work, and holds nothing until the run ends
    let mut summary_file = match &options.summary {
        Some(path) => Some(
            std::fs::File::create(path)
                .map(|f| (path.clone(), f))
                .map_err(|e| format!("{}: cannot write the summary: {e}", path.display()))?,
        ),
        None => None,
    };
    let remove_summary = |summary_file: &Option<(PathBuf, std::fs::File)>| {
        if let Some((path, _)) = summary_file {
            let _ = std::fs::remove_file(path);
        }
    };
    let mut acc = LoopState::default();
    let opened = match restart {
        Some(c) => engine.restore(c.engine).and_then(|()| {
            acc = c.run;
            if let (Some(probe), Some(p)) = (cutting.borrow_mut().as_mut(), acc.cutting.take()) {
                probe.restore(p);
            }
            TrajectoryWriter::reopen(&out, header, c.frames).map_err(|e| e.to_string())
        }),
        None => TrajectoryWriter::create(&out, header).map_err(|e| e.to_string()),
    };
    let mut writer = opened.inspect_err(|_| remove_summary(&summary_file))?;
    let signal = if options.catch_signals {
        Some(catch_signals()?)
    } else {
        None
    };
    let mut order = Vec::new();
    let mut write = |engine: &mut Engine,
                     writer: &mut TrajectoryWriter,
                     acc: &mut LoopState|
     -> Result<(), String> {
        if let Some(message) = non_finite(engine) {
            return Err(message);
        }
        let mut series = series_values(&scene, engine.solver_mut());
        if scene.output.friction.is_some()
            && let Some(mu) = series.last()
        {
            acc.friction_history.push(mu[0]);
        }
        if let Some(c) = engine.coupled_mut() {
            if let Some(p) = &profile {
                let values = p.series_values(c.mechanics.solver(), c.temperatures());
                acc.last_profile = Some(values.clone());
                series.extend(values);
            }
            series.extend(c.series_values());
        }
        if let Some(d) = &damage {
            series.extend(d.series_values(engine.solver()));
        }
        let observed = cutting
            .borrow_mut()
            .as_mut()
            .map(|c| c.observe(engine.solver()));
        if let Some(o) = &observed {
            series.extend(o.series.iter().cloned());
        }
        let m = engine.solver();
        let mut d = frame_data(m, &mut order);
        if let Some(o) = observed {
            d.ints.push(o.state);
        }
        if let Some(c) = engine.coupled() {
            d.scalars.push(c.temperatures().to_vec());
        }
        let scalars: Vec<&[f64]> = d.scalars.iter().map(|v| v.as_slice()).collect();
        let ints: Vec<&[i32]> = d.ints.iter().map(|v| v.as_slice()).collect();
        let series: Vec<&[f64]> = series.iter().map(|v| v.as_slice()).collect();
        writer
            .write_frame(&Frame {
                time: m.time(),
                coordinates: &d.coordinates,
                velocities: &d.velocities,
                forces: &d.forces,
                scalars: &scalars,
                ints: &ints,
                series: &series,
            })
            .map_err(|e| e.to_string())
    };
    let (scene_absolute, out_absolute) = (
        crate::checkpoint::absolute(scene_path),
        crate::checkpoint::absolute(&out),
    );
    // the checkpoint file; `{step}` in its name is replaced by the step
    let save = |engine: &Engine, writer: &TrajectoryWriter, acc: &LoopState| {
        let mut run = acc.clone();
        run.cutting = cutting.borrow().as_ref().map(CuttingProbe::progress);
        let path = crate::checkpoint::numbered(&checkpoint_path, engine.solver().steps());
        crate::checkpoint::write(
            &path,
            &Checkpoint {
                scene_path: scene_path.to_path_buf(),
                scene_absolute: scene_absolute.clone(),
                scene_text: scene.source.text.clone(),
                output: out.clone(),
                output_absolute: out_absolute.clone(),
                frames: writer.frames_written(),
                every: checkpoint_every,
                path: checkpoint_option.clone(),
                engine: engine.state()?,
                run,
            },
        )
        .map(|_| path)
    };
    let total = expected_steps(&scene, engine.solver());
    let bar = match total {
        Some(n) => ProgressBar::new(n),
        None => ProgressBar::new_spinner(),
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let n = engine.solver().particles().len() as f64;
    let stride = engine.stride();
    let started = Instant::now();
    let first_step = engine.solver().steps();
    bar.set_position(first_step);
    let every = scene.output.every.max(1);
    let ended: Result<String, Stop> = (|| {
        if first_step == 0 && writer.frames_written() == 0 {
            write(&mut engine, &mut writer, &mut acc)?;
        }
        let reason = loop {
            if let Some(r) = stop_reason(&scene, engine.solver(), stride) {
                break r;
            }
            let before = engine.solver().steps();
            let t_before = engine.solver().time();
            if let Err(e) = engine.advance() {
                return Err(Stop::Failed(non_finite(&engine).unwrap_or_else(|| {
                    format!(
                        "the run failed in the step from step {before} (t = {t_before:e}): {e}; the output holds the frames before"
                    )
                })));
            }
            let m = engine.solver();
            if m.went_non_finite() {
                return Err(Stop::Failed(non_finite(&engine).unwrap_or_else(|| {
                    format!("the run went non-finite at step {}", m.steps())
                })));
            }
            // temperatures are checked after every communication step (O(N))
            if let Some(message) = non_finite_temperature(&engine) {
                return Err(Stop::Failed(message));
            }
            let steps = m.steps();
            if let Some(c) = cutting.borrow_mut().as_mut() {
                c.sample(m);
            }
            if steps % every == 0 {
                write(&mut engine, &mut writer, &mut acc)?;
                acc.last_written = steps;
            }
            if steps / 100 != before / 100 {
                let m = engine.solver();
                bar.set_position(steps);
                let rate = n * (steps - first_step) as f64 / started.elapsed().as_secs_f64();
                bar.set_message(format!(
                    "t = {:.4e} {}, {:.3e} particle-steps/s",
                    m.time(),
                    scene.units.time,
                    rate
                ));
            }
            if let Some(k) = checkpoint_every
                && steps / k != before / k
            {
                save(&engine, &writer, &acc)?;
            }
            if let Some(sig) = signal
                .map(|s| s.load(Ordering::Relaxed))
                .filter(|&s| s != 0)
            {
                let path = save(&engine, &writer, &acc)?;
                return Err(Stop::Interrupted(format!(
                    "stopped by {} at step {steps} (t = {:e}): checkpoint written to {}; continue with `grit run --restart {}`",
                    signal_name(sig),
                    engine.solver().time(),
                    path.display(),
                    path.display()
                )));
            }
        };
        if acc.last_written != engine.solver().steps() {
            write(&mut engine, &mut writer, &mut acc)?;
        }
        Ok(reason)
    })();
    let reason = match ended {
        Ok(reason) => reason,
        Err(Stop::Interrupted(message)) => {
            bar.finish_and_clear();
            remove_summary(&summary_file);
            return Err(message);
        }
        Err(Stop::Failed(message)) => {
            bar.finish_and_clear();
            remove_summary(&summary_file);
            return Err(match writer.fail() {
                Ok(()) => message,
                Err(e) => format!("{message} ({e})"),
            });
        }
    };
    let frames = writer.frames_written();
    writer.finish().map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let friction_history = acc.friction_history;
    let last_profile = acc.last_profile;
    let mut summary = summary(
        scene_path,
        &scene,
        engine.solver_mut(),
        &out,
        frames,
        wall,
        threads,
        &reason,
    );
    // a restarted run's rate: the steps done in this process over its wall time
    summary["particle_steps_per_second"] =
        json!(n * (engine.solver().steps() - first_step) as f64 / wall);
    if !friction_history.is_empty() {
        // the mean over the frames of the second half of the run: past the
        // running-in transient of a sliding scene
        let half = &friction_history[friction_history.len() / 2..];
        summary["friction_coefficient"] = json!({
            "last": friction_history.last(),
            "mean_second_half": half.iter().sum::<f64>() / half.len() as f64,
            "frames_averaged": half.len(),
        });
    }
    if let Some(d) = &damage {
        summary["damage"] = d.summary(engine.solver());
    }
    if let Some(c) = cutting.borrow().as_ref() {
        summary["cutting"] = c.summary(engine.solver());
    }
    if let Some(c) = engine.coupled_mut() {
        summary["thermal"] = c.summary(&scene);
        if let Some(p) = &last_profile {
            let temperature: Vec<Value> = p[0]
                .iter()
                .map(|t| if t.is_finite() { json!(t) } else { Value::Null })
                .collect();
            summary["thermal"]["profile"] = json!({
                "position": p[1],
                "temperature": temperature,
            });
        }
    }
    if let Some((path, file)) = &mut summary_file {
        use std::io::Write;
        let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
        writeln!(file, "{text}").map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(summary)
}

#[allow(clippy::too_many_arguments)]
fn summary(
    scene_path: &Path,
    scene: &Scene,
    m: &mut MechanicalSolver,
    out: &Path,
    frames: usize,
    wall: f64,
    threads: usize,
    reason: &str,
) -> Value {
    let e = m.energies();
    let groups: Vec<Value> = (0..m.groups().len())
        .map(|g| {
            let group = &m.groups()[g];
            json!({
                "name": group.name,
                "particles": group.members.len(),
                "rigid": group.is_rigid(),
                "force": m.group_force(g).as_slice(),
                "velocity": group.velocity.as_slice(),
                "displacement": group.displacement.as_slice(),
                "driver_work": group.driver_work,
            })
        })
        .collect();
    let detached: serde_json::Map<String, Value> = m
        .solid_names()
        .iter()
        .enumerate()
        .map(|(s, name)| (name.clone(), json!(m.detached(s))))
        .collect();
    let n = m.particles().len();
    json!({
        "scene": scene_path.display().to_string(),
        "title": scene.title,
        "output": out.display().to_string(),
        "stop_reason": reason,
        "particles": n,
        "bonds": m.bond_count(),
        "steps": m.steps(),
        "time": m.time(),
        "time_step": m.time_step(),
        "critical_time_step": m.critical_step().step,
        "frames": frames,
        "threads": threads,
        "wall_seconds": wall,
        "particle_steps_per_second": n as f64 * m.steps() as f64 / wall,
        "neighbour_rebuilds": m.neighbours().builds,
        "contacts": m.contact_count(),
        "broken_bonds": m.broken_bonds(),
        "detached": detached,
        "energies": {
            "kinetic": e.kinetic,
            "rotational": e.rotational,
            "elastic": e.elastic,
            "gravitational": e.gravitational,
            "dissipated": {
                "contact_damping": e.dissipated.contact_damping,
                "friction": e.dissipated.friction,
                "bond_damping": e.dissipated.bond_damping,
                "rupture": e.dissipated.rupture,
                "total": e.dissipated.total(),
            },
            "driver_work": e.driver_work,
            "balance": e.balance(),
        },
        "groups": groups,
        "units": {
            "length": scene.units.length,
            "mass": scene.units.mass,
            "time": scene.units.time,
            "force": scene.units.force,
            "energy": scene.units.energy,
            "velocity": scene.units.velocity,
        },
    })
}
