//! `grit run`.

use std::path::PathBuf;

use crate::run::{self, RunOptions, UnitsMode};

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
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Where the units run: in this process, or as FMI 2.0 shared
    /// libraries loaded through their C ABI (unpacked FMUs written next to
    /// the output; the trajectory then holds what crosses the ABI).
    #[arg(long, value_enum, default_value_t = UnitsMode::InProcess)]
    units: UnitsMode,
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
    let scene =
        run::scene_of(a.scene.as_deref(), a.restart.as_deref()).map_err(anyhow::Error::msg)?;
    let s = run::run(
        &scene,
        &RunOptions {
            out: a.out,
            summary: a.summary,
            threads: a.threads,
            units: a.units,
            checkpoint_every: a.checkpoint_every,
            checkpoint: a.checkpoint,
            restart: a.restart,
            catch_signals: true,
        },
    )
    .map_err(anyhow::Error::msg)?;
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
    Ok(())
}
