//! `grit plot`.

use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::plot::{self, cutting, cutting_heat, damage};

#[derive(clap::Args)]
pub struct Args {
    /// Trajectories (.nc) written by `grit run`.
    #[arg(required_unless_present_any = ["compare", "relations"])]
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
    /// in this one PNG file; for coupled cuts also their temperature maps,
    /// four frames each, in <PNG stem>_temperature.png.
    #[arg(long, value_name = "PNG")]
    side_by_side: Option<PathBuf>,
    /// Instead: the micro–macro relations of `bulk` targets (the table in
    /// the binary, src/bulk/relations.toml) in this PNG file.
    #[arg(long, value_name = "PNG", conflicts_with_all = ["files", "compare", "side_by_side", "out"])]
    relations: Option<PathBuf>,
    /// The field the particle frames (<stem>_particles.png) are coloured
    /// by (default: temperature in a coupled run, else group).
    #[arg(long, value_enum, value_name = "FIELD", conflicts_with_all = ["compare", "side_by_side", "relations"])]
    color_by: Option<plot::ColorBy>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(png) = &a.relations {
        plot::relations::draw(crate::bulk::Relations::shipped(), png)?;
        outln!("{}", png.display());
        return Ok(());
    }
    if !a.compare.is_empty() {
        let png = damage::run(&a.compare, a.out.as_deref())?;
        outln!("{}", png.display());
        return Ok(());
    }
    match &a.side_by_side {
        Some(png) => {
            if a.out.is_some() {
                bail!("give --out (a folder) or --side-by-side (a PNG file), not both");
            }
            let files: Vec<&Path> = a.files.iter().map(PathBuf::as_path).collect();
            cutting::side_by_side(&files, png)?;
            outln!("{}", png.display());
            if cutting_heat::all_coupled(&files) {
                let maps = cutting_heat::temperature_png(png);
                cutting_heat::side_by_side_temperature(&files, &maps)?;
                outln!("{}", maps.display());
            }
            Ok(())
        }
        None => {
            let options = plot::Options {
                color_by: a.color_by,
            };
            a.files
                .iter()
                .try_for_each(|f| figures(f, a.out.as_deref(), &options))
        }
    }
}

/// The figures of one file: the notes on stderr, the paths on stdout.
fn figures(file: &Path, out: Option<&Path>, options: &plot::Options) -> anyhow::Result<()> {
    let report = plot::plot(file, out, options)?;
    for note in &report.skipped {
        eprintln!("grit plot: {note}");
    }
    for path in &report.written {
        outln!("{}", path.display());
    }
    if report.errors.is_empty() {
        return Ok(());
    }
    let errors: Vec<String> = report
        .errors
        .iter()
        .map(|e| crate::error_message(e))
        .collect();
    bail!("{}", errors.join("\n"))
}
