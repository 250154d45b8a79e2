//! grit: coupled thermo-mechanical discrete element solver (command line).

mod bench;
mod build;
mod checkpoint;
mod coupled;
mod cutting;
mod damage;
mod damage_plot;
mod fmu;
mod output;
mod plot;
mod run;
mod scene;
mod shared;
mod study;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "grit",
    version,
    about = "Coupled thermo-mechanical discrete element solver"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: NetCDF trajectory (AMBER convention) and a JSON summary.
    ///
    /// A run can be checkpointed (--checkpoint-every, and always on SIGINT or
    /// SIGTERM, after which grit exits with 128 + the signal's number) and
    /// continued from its checkpoint (--restart), bit for bit as if it had
    /// not stopped; see docs/checkpoint.md.
    Run {
        /// The scene file (with --restart: the checkpoint's scene when left out).
        #[arg(required_unless_present = "restart")]
        scene: Option<PathBuf>,
        /// Trajectory file (default: the scene's output.file, else SCENE.nc here).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Summary JSON file.
        #[arg(long)]
        summary: Option<PathBuf>,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Where the units run: in this process, or as FMI 2.0 shared
        /// libraries loaded through their C ABI (unpacked FMUs written next to
        /// the output; the trajectory then holds what crosses the ABI).
        #[arg(long, value_enum, default_value_t = run::UnitsMode::InProcess)]
        units: run::UnitsMode,
        /// Write a checkpoint every N mechanical steps (a coupled run: at the
        /// end of the first communication step that reaches each multiple of N).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Checkpoint file (default: the output's path with extension .checkpoint).
        #[arg(long, value_name = "PATH")]
        checkpoint: Option<PathBuf>,
        /// Continue the run of this checkpoint: same scene (refused if its
        /// text changed), same output file, written on from the checkpoint's frame.
        #[arg(long, value_name = "CHECKPOINT")]
        restart: Option<PathBuf>,
    },
    /// Export the scene's units as FMI 2.0 co-simulation FMUs (mechanical.fmu,
    /// and thermal.fmu for a coupled scene).
    Fmu {
        scene: PathBuf,
        /// Folder for the .fmu files.
        #[arg(long)]
        out_dir: PathBuf,
        /// Folder of the units' shared libraries (default: next to this program).
        #[arg(long)]
        library_dir: Option<PathBuf>,
        /// Threads of each unit instance's own pool.
        #[arg(long, default_value_t = 1)]
        threads: usize,
    },
    /// Run a scene at several settings and compare each with a reference run:
    /// wall time, particle-steps/s and the error in the scene's results
    /// (table, study.csv, study.png; docs/speed-accuracy.md).
    Study {
        scene: PathBuf,
        /// KNOB=V1,V2,...: step_fraction, ratio, integrator, skin, scheme or a
        /// dotted TOML path (time.step, material[0].friction); repeat for more
        /// knobs: the settings are the cartesian product of the lists.
        #[arg(long, required = true)]
        vary: Vec<String>,
        /// finest (every knob at its finest value), a setting number (from
        /// 1), or KNOB=V,... (the finest for the knobs not named; run apart
        /// when not among the settings).
        #[arg(long, default_value = "finest")]
        reference: String,
        /// Folder of the runs, study.csv and study.png (default: study_<scene stem>).
        #[arg(long)]
        out_dir: Option<PathBuf>,
        /// Worker threads of every run (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Runs of each setting; the wall time reported is their median, and
        /// the repeats must give the same results.
        #[arg(long, default_value_t = 1)]
        repeat: usize,
    },
    /// Check a scene and print its derived figures; runs nothing.
    Check { scene: PathBuf },
    /// Time the solver on the reference granular bed (LAMMPS data file).
    Bench {
        /// LAMMPS data file of the bed.
        #[arg(long, default_value = "../shared/bench/bed32k.data")]
        data: PathBuf,
        /// Thread counts to time, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
        /// Steps per timed block.
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        /// Untimed steps before the timed blocks.
        #[arg(long, default_value_t = 200)]
        warmup: u64,
        /// Timed blocks; the median is reported.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Also time the bed through the mechanical co-simulation unit and
        /// the coupling master, in communication steps of this many steps.
        #[arg(long)]
        unit_ratio: Option<u64>,
        /// Physics variants to time, comma-separated: base, frictionless,
        /// adhesion, bonded (each switches one model against base).
        #[arg(long, value_enum, value_delimiter = ',', default_value = "base")]
        variant: Vec<bench::Variant>,
        /// Time step instead of the workload's 1e-4; a tiny step (1e-8) keeps
        /// the bed's contacts as they are, so that variants are timed on the
        /// same contacts.
        #[arg(long)]
        time_step: Option<f64>,
    },
    /// Draw PNG figures (temperature profile, heat partition, friction; the
    /// particles, forces and damage of a cutting run) from trajectories, or,
    /// with --compare, the broken-joint profiles of several runs on one figure.
    Plot {
        /// Trajectories (.nc) written by `grit run`.
        #[arg(required_unless_present = "compare")]
        files: Vec<PathBuf>,
        /// Trajectories of scenes with [damage]: their broken-joint profiles on
        /// one figure (paper Fig. 3).
        #[arg(long, num_args = 1.., conflicts_with_all = ["files", "side_by_side"])]
        compare: Vec<PathBuf>,
        /// Folder for the figures (default: the folder of each FILE); with
        /// --compare, the PNG file (default: damage_compare.png beside the
        /// first file).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Instead: the last frames of all FILES (cutting runs) side by side
        /// in this one PNG file.
        #[arg(long, value_name = "PNG")]
        side_by_side: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scene,
            out,
            summary,
            threads,
            units,
            checkpoint_every,
            checkpoint,
            restart,
        } => run::scene_of(scene.as_deref(), restart.as_deref())
            .and_then(|scene| {
                run::run(
                    &scene,
                    &run::RunOptions {
                        out,
                        summary,
                        threads,
                        units,
                        checkpoint_every,
                        checkpoint,
                        restart,
                        catch_signals: true,
                    },
                )
                .map(|s| (scene, s))
            })
            .map(|(scene, s)| {
                println!(
                    "{}: {} steps, t = {:e}, {} frames -> {} ({:.3e} particle-steps/s, {})",
                    scene.display(),
                    s["steps"],
                    s["time"].as_f64().unwrap_or(0.0),
                    s["frames"],
                    s["output"].as_str().unwrap_or(""),
                    s["particle_steps_per_second"].as_f64().unwrap_or(0.0),
                    s["stop_reason"]
                        .as_str()
                        .unwrap_or("units through the C ABI")
                );
            }),
        Command::Fmu {
            scene,
            out_dir,
            library_dir,
            threads,
        } => fmu::run(&scene, &out_dir, library_dir.as_deref(), threads).map(|written| {
            for path in written {
                println!("{}", path.display());
            }
        }),
        Command::Study {
            scene,
            vary,
            reference,
            out_dir,
            threads,
            repeat,
        } => study::run(
            &scene,
            &study::StudyOptions {
                vary,
                reference,
                out_dir,
                threads,
                repeat,
            },
        ),
        Command::Check { scene } => check(&scene),
        Command::Bench {
            data,
            threads,
            steps,
            warmup,
            repeats,
            unit_ratio,
            variant,
            time_step,
        } => bench::run(
            &data,
            &threads,
            &bench::Blocks {
                steps,
                warmup,
                repeats,
            },
            unit_ratio,
            &variant,
            time_step,
        ),
        Command::Plot {
            files,
            compare,
            out,
            side_by_side,
        } => {
            if compare.is_empty() {
                plot::run_files(&files, out.as_deref(), side_by_side.as_deref())
            } else {
                damage_plot::run(&compare, out.as_deref())
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("grit: {message}");
            match run::interrupted_by() {
                Some(sig) => ExitCode::from((128 + sig) as u8),
                None => ExitCode::FAILURE,
            }
        }
    }
}

fn check(path: &std::path::Path) -> Result<(), String> {
    let (scene, engine) = run::prepare(path)?;
    let m = engine.solver();
    let p = m.particles();
    let free = p.free.iter().filter(|f| **f).count();
    println!("scene        {} ({})", path.display(), scene.title);
    println!(
        "dimension    {:?}, periodic {:?}",
        m.domain().dimension,
        m.domain().periodic
    );
    println!("particles    {} ({} free)", p.len(), free);
    println!("bonds        {}", m.bond_count());
    if let Some(b) = m.bonds().filter(|b| b.law_names.len() > 1) {
        let mut per_law = vec![0usize; b.law_names.len()];
        b.law.iter().for_each(|&l| per_law[l as usize] += 1);
        let list: Vec<String> = b
            .law_names
            .iter()
            .zip(&per_law)
            .map(|(n, k)| format!("{n} {k}"))
            .collect();
        println!("joint laws   {}", list.join(", "));
    }
    for g in m.groups() {
        println!(
            "group        {:<12} {:>8} particles, mass {:e}, rigid {}",
            g.name,
            g.members.len(),
            g.mass,
            g.is_rigid()
        );
    }
    println!(
        "contacts     {} at t = 0, {} neighbour pairs",
        m.contact_count(),
        m.neighbours().pairs.len()
    );
    let c = m.critical_step();
    println!(
        "critical Δt  {:e} {} ({})",
        c.step, scene.units.time, c.reason
    );
    println!(
        "time step    {:e} {} = {:.4} Δt_c",
        m.time_step(),
        scene.units.time,
        m.time_step() / c.step
    );
    if c.damping_rate > 0.0 {
        println!(
            "damping      α ω Δt = {:.2e}: the ledger books about this fraction of the damped energy too much (first order in Δt; docs/mechanics.md)",
            c.damping_rate * m.time_step()
        );
    }
    if let Some(t) = scene.stop.end_time {
        println!(
            "steps        {} to end_time {t}",
            (t / m.time_step()).round() as u64
        );
    }
    println!(
        "memory       {:.1} MiB (particle, pair and bond arrays)",
        m.memory_bytes() as f64 / (1 << 20) as f64
    );
    match (engine.coupled(), &scene.thermal) {
        (Some(c), Some(t)) => {
            println!(
                "coupling     {} scheme, n = {} steps, h = {:e} {}; pair capacity {}",
                scene
                    .coupling
                    .as_ref()
                    .map_or("sequential", |c| c.scheme.name()),
                c.ratio(),
                c.ratio() as f64 * m.time_step(),
                scene.units.time,
                c.thermal.pair_capacity()
            );
            println!(
                "thermal      {:?}, linear solver {:?}, T0 = {} K, {} imposed group(s), {} flux group(s), two-way: {}",
                t.integrator,
                t.solver.kind,
                t.initial_temperature,
                t.imposed.len(),
                t.flux.len(),
                t.two_way()
            );
        }
        _ => println!("thermal      none (mechanics only)"),
    }
    Ok(())
}
