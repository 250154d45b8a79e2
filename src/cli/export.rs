//! `grit export`: a trajectory in another format (for now VTK, for ParaView).

use std::path::PathBuf;

use anyhow::Context;

use crate::output::trajectory::Trajectory;
use crate::output::vtk;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    format: Format,
}

#[derive(clap::Subcommand)]
enum Format {
    /// VTK for ParaView: DIR/<RUN>.pvd (open this one) and one XML
    /// UnstructuredGrid DIR/<RUN>_<frame>.vtu per frame, with every
    /// per-particle variable of the trajectory (docs/output.md).
    Vtk(VtkArgs),
}

#[derive(clap::Args)]
struct VtkArgs {
    /// A trajectory (.nc) written by `grit run`.
    file: PathBuf,
    /// Folder for the files (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    match a.format {
        Format::Vtk(a) => export_vtk(a),
    }
}

fn export_vtk(a: VtkArgs) -> anyhow::Result<()> {
    let traj = Trajectory::open(&a.file)?;
    let export = vtk::export(&traj, &a.out).with_context(|| {
        format!(
            "cannot export {} as VTK into {}",
            a.file.display(),
            a.out.display()
        )
    })?;
    outln!(
        "{} ({} frames, arrays: {})",
        export.pvd.display(),
        export.frames.len(),
        export.arrays.join(", ")
    );
    Ok(())
}
