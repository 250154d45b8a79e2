//! `grit study`: the table, its notes and the files written on stdout, the
//! progress on stderr.

use std::path::PathBuf;

use crate::study::{self, StudyOptions};

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
    /// KNOB=V1,V2,...: step_fraction, ratio, integrator, skin, acceleration, tool_speed, scheme or a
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
    /// Worker threads of every run (default: one per 8192 particles, at most
    /// one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Runs of each setting; the wall time reported is their median, and
    /// the repeats must give the same results.
    #[arg(long, default_value_t = 1)]
    repeat: usize,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let options = StudyOptions {
        vary: a.vary,
        reference: a.reference,
        out_dir: a.out_dir,
        threads: a.threads,
        repeat: a.repeat,
    };
    let report = study::run(&a.scene, &options, &mut super::run::Bar::default())?;
    outln!("{}", report.table);
    for note in &report.notes {
        outln!("{note}");
    }
    outln!("{}\n{}", report.csv.display(), report.png.display());
    Ok(())
}
