//! `grit run`: the progress bar, the units' warnings, and the line that
//! says what the run did.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use crate::engine::run::{self, RunError};
use crate::engine::{Monitor, RunOptions, UnitsMode};

/// Where the units run, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
enum UnitsArg {
    /// The solvers in this process (no master at all for mechanics only).
    #[value(name = "inprocess")]
    #[default]
    InProcess,
    /// The units' FMI 2.0 shared libraries, loaded with libloading.
    Shared,
}

#[derive(clap::Args)]
pub struct Args {
    /// The scene file (with --restart: the checkpoint's scene when left out).
    #[arg(required_unless_present = "restart")]
    scene: Option<PathBuf>,
    /// Trajectory file (default: the scene's output.file, else SCENE.nc here).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Summary JSON file.
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Worker threads (default: one per 8192 particles, at least one, at most
    /// one per core; at most 8 per core when given). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Where the units run: in this process, or as FMI 2.0 shared
    /// libraries loaded through their C ABI (unpacked FMUs written next to
    /// the output; the trajectory then holds what crosses the ABI).
    #[arg(long, value_enum, default_value_t = UnitsArg::InProcess)]
    units: UnitsArg,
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
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let scene = run::scene_of(a.scene.as_deref(), a.restart.as_deref())?;
    let options = RunOptions {
        out: a.out,
        summary: a.summary,
        threads: a.threads,
        units: match a.units {
            UnitsArg::InProcess => UnitsMode::InProcess,
            UnitsArg::Shared => UnitsMode::Shared,
        },
        checkpoint_every: a.checkpoint_every,
        checkpoint: a.checkpoint,
        restart: a.restart,
        catch_signals: true,
    };
    let s = run::run(&scene, &options, &mut Bar::default())?;
    outln!(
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
    Ok(())
}

/// The signal an interrupted run stopped on, anywhere in `error`'s chain.
pub fn interrupted_by(error: &anyhow::Error) -> Option<i32> {
    error
        .chain()
        .find_map(|e| e.downcast_ref::<RunError>())
        .and_then(RunError::signal)
}

/// A run's progress on stderr: a bar of the steps (a spinner when the stop
/// conditions do not fix their number), and the units' warnings.
#[derive(Default)]
pub struct Bar(Option<ProgressBar>);

impl Monitor for Bar {
    fn start(&mut self, expected: Option<u64>, first: u64) {
        let bar = match expected {
            Some(n) => ProgressBar::new(n),
            None => ProgressBar::new_spinner(),
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps, ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_position(first);
        self.0 = Some(bar);
    }

    fn progress(&mut self, step: u64, time: f64, time_unit: &str, rate: f64) {
        if let Some(bar) = &self.0 {
            bar.set_position(step);
            bar.set_message(format!(
                "t = {time:.4e} {time_unit}, {rate:.3e} particle-steps/s"
            ));
        }
    }

    fn warning(&mut self, text: &str) {
        eprintln!("warning: {text}");
    }

    fn note(&mut self, text: &str) {
        eprintln!("{text}");
    }

    fn finish(&mut self) {
        if let Some(bar) = self.0.take() {
            bar.finish_and_clear();
        }
    }
}
