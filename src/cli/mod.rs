//! The command line: the clap types and one file per command. The only
//! place that prints for the user; errors carry `anyhow` context here.

/// `println!` for the commands: returns from the enclosing function with an
/// error when standard output cannot be written (a closed pipe ends grit
/// quietly: [`stdout::ClosedStdout`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::stdout::line(format_args!($($arg)*))?
    };
}

mod bench;
mod calibrate;
mod check;
mod export;
mod fmu;
mod plot;
mod run;
pub mod stdout;
mod study;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "grit",
    version,
    about = "Coupled thermo-mechanical discrete element solver"
)]
pub struct Cli {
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
    Run(run::Args),
    /// Export the scene's units as FMI 2.0 co-simulation FMUs (mechanical.fmu,
    /// and thermal.fmu for a coupled scene).
    Fmu(fmu::Args),
    /// Run a scene at several settings and compare each with a reference run:
    /// wall time, particle-steps/s and the error in the scene's results
    /// (table, study.csv, study.png; docs/speed-accuracy.md).
    Study(study::Args),
    /// Check a scene and print its derived figures; runs nothing.
    Check(check::Args),
    /// Measure the bulk properties of a scene's solid (E, ν, tensile
    /// strength, conductivity) by virtual tests on its packing
    /// (docs/calibration.md).
    Calibrate(calibrate::Args),
    /// Time the solver on the reference granular bed (LAMMPS data file).
    Bench(bench::Args),
    /// Draw PNG figures (temperature profile, heat partition, friction; the
    /// particles, forces and damage of a cutting run) from trajectories, or,
    /// with --compare, the broken-joint profiles of several runs on one figure.
    Plot(plot::Args),
    /// Write a trajectory in another format: `grit export vtk RUN.nc --out
    /// DIR` for ParaView (a .pvd collection of .vtu files).
    Export(export::Args),
}

/// Runs the command `cli` names.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Fmu(a) => fmu::run(a),
        Command::Study(a) => study::run(a),
        Command::Check(a) => check::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Export(a) => export::run(a),
    }
}

/// The exit status of a failed command: 128 + the signal's number when a
/// run stopped on SIGINT or SIGTERM (after writing its checkpoint), else 1.
pub fn exit_code(error: &anyhow::Error) -> ExitCode {
    match run::interrupted_by(error) {
        Some(sig) => ExitCode::from((128 + sig) as u8),
        None => ExitCode::FAILURE,
    }
}
