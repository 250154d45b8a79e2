//! `grit bench`.

use std::path::PathBuf;

use crate::bench::{self, Blocks, Variant};

#[derive(clap::Args)]
pub struct Args {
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
    variant: Vec<Variant>,
    /// Time step instead of the workload's 1e-4; a tiny step (1e-8) keeps
    /// the bed's contacts as they are, so that variants are timed on the
    /// same contacts.
    #[arg(long)]
    time_step: Option<f64>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    bench::run(
        &a.data,
        &a.threads,
        &Blocks {
            steps: a.steps,
            warmup: a.warmup,
            repeats: a.repeats,
        },
        a.unit_ratio,
        &a.variant,
        a.time_step,
    )
    .map_err(anyhow::Error::msg)
}
