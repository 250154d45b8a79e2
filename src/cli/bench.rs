//! `grit bench`: the timings of the reference bed, one line each.

use std::ops::ControlFlow;
use std::path::PathBuf;

use anyhow::Context;

use crate::bench::{self, Blocks, Variant};

/// The physics variants, as named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum VariantArg {
    /// The LAMMPS workload as it is: Coulomb friction, no adhesion, no joints.
    Base,
    /// Friction off (μ = 0): the frictionless tangential law, no spring history.
    Frictionless,
    /// Constant adhesion γ = 0.1 m g on every contact (paper eq. 1; m of a sphere of diameter 1).
    Adhesion,
    /// Every pair of touching free spheres joined by an unbreakable solid joint
    /// (eq. 5, K = kn, k = kn/2, the contact's α): joint arrays and orientations.
    Bonded,
}

impl From<VariantArg> for Variant {
    fn from(v: VariantArg) -> Variant {
        match v {
            VariantArg::Base => Variant::Base,
            VariantArg::Frictionless => Variant::Frictionless,
            VariantArg::Adhesion => Variant::Adhesion,
            VariantArg::Bonded => Variant::Bonded,
        }
    }
}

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
    variant: Vec<VariantArg>,
    /// Time step instead of the workload's 1e-4; a tiny step (1e-8) keeps
    /// the bed's contacts as they are, so that variants are timed on the
    /// same contacts.
    #[arg(long)]
    time_step: Option<f64>,
    /// Repeat the bed RX × RY times along x and y (LAMMPS `replicate RX RY 1`,
    /// as `bench/in.bed.lmp -var rx RX -var ry RY`): 4,2 gives 256,000 spheres.
    #[arg(long, value_delimiter = ',', value_name = "RX,RY")]
    replicate: Option<Vec<usize>>,
    /// Measure the memory bandwidth with STREAM's copy kernel (two arrays of
    /// 512 MB, median of 5 passes) at each thread count instead of timing the
    /// bed: the roofline of docs/benchmark.md.
    #[arg(long)]
    bandwidth: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    for &t in &a.threads {
        crate::engine::run::check_thread_count(t)?;
    }
    if a.bandwidth {
        for &t in &a.threads {
            let rate = bench::copy_bandwidth(512 << 20, t, 5)?;
            outln!(
                "copy kernel (STREAM), {t} thread(s): {:.2} GB/s (median of 5)",
                rate / 1e9
            );
        }
        return Ok(());
    }
    bench::check_time_step(a.time_step)?;
    let mut bed = bench::read_lammps_data(&a.data)?;
    if let Some(r) = &a.replicate {
        if r.len() != 2 || r.contains(&0) {
            anyhow::bail!("--replicate takes two counts of at least 1, as 4,2; got {r:?}");
        }
        bed = bed.replicate(r[0], r[1]);
    }
    outln!(
        "bed: {} spheres from {}, {} warm-up + {} × {} timed steps",
        bed.atoms.len(),
        a.data.display(),
        a.warmup,
        a.repeats,
        a.steps
    );
    outln!(
        "variant       path                 threads  particle-steps/s (median)  per thread  contacts/sphere  rebuilds  joints  memory (MB)"
    );
    let variants: Vec<Variant> = a.variant.iter().map(|&v| v.into()).collect();
    let blocks = Blocks {
        steps: a.steps,
        warmup: a.warmup,
        repeats: a.repeats,
    };
    let mut failed = None;
    bench::run(
        &bed,
        &a.threads,
        &blocks,
        a.unit_ratio,
        &variants,
        a.time_step,
        &mut |line| {
            let m = line.timing.median();
            let printed = crate::cli::stdout::line(format_args!(
                "{:<13} {:<20} {:>7}  {:>26.3e}  {:>10.3e}  {:>15.2}  {:>8}  {:>6}  {:>11.1}",
                format!("{:?}", line.variant).to_lowercase(),
                line.path,
                line.threads,
                m,
                m / line.threads as f64,
                line.timing.contacts_per_particle,
                line.timing.rebuilds,
                line.timing.joints,
                line.timing.memory_bytes as f64 / 1e6
            ));
            match printed {
                Ok(()) => ControlFlow::Continue(()),
                Err(e) => {
                    failed = Some(e);
                    ControlFlow::Break(())
                }
            }
        },
    )
    .with_context(|| format!("cannot time the bed of {}", a.data.display()))?;
    failed.map_or(Ok(()), Err)
}
