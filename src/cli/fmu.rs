//! `grit fmu`: the paths of the FMUs written.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> anyhow::Result<()> {
    crate::engine::run::check_thread_count(a.threads)?;
    let written =
        crate::engine::fmu::export(&a.scene, &a.out_dir, a.library_dir.as_deref(), a.threads)?;
    for path in written {
        outln!("{}", path.display());
    }
    Ok(())
}
