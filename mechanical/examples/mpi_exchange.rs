//! The checks of tests/exchange.rs over MPI: migration and ghosts on every
//! layout against the serial plan, conservation, pair coverage, a ghost
//! update, a second migration, and the refusal of a message one byte short.
//! Run under `mpirun -np P` (tests/mpi/run.sh: P = 2, 3, 4); rank 0 prints
//! one line; the exit status is non-zero when any rank failed.
//!
//! Build: `cargo build --release -p grit-mechanical --features mpi --example mpi_exchange`.

#[path = "../tests/exchange_common/mod.rs"]
mod exchange_common;

use grit_mechanical::distributed::{MpiTransport, Transport};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("mpi_exchange: MPI could not be initialised (or was already)");
        return ExitCode::FAILURE;
    };
    let mut t = MpiTransport::new(universe.world());
    let (rank, ranks) = (t.rank(), t.size());
    let clock = Instant::now();
    let result = exchange_common::run_all(&mut t).and_then(|summary| {
        exchange_common::refuses_short_messages(&mut t)?;
        Ok(summary)
    });
    if let Err(e) = &result {
        eprintln!("mpi_exchange: rank {rank}: {e}");
    }
    // the checks stop together (exchange_common): every rank is here
    let (mut failed, mut totals) = match &result {
        Ok(s) => ([0u64], [s.migrated as u64, s.ghosts as u64, s.pairs as u64]),
        Err(_) => ([1u64], [0; 3]),
    };
    if t.all_reduce_sum_u64(&mut failed).is_err() || t.all_reduce_sum_u64(&mut totals).is_err() {
        eprintln!("mpi_exchange: rank {rank}: the final sums failed");
        return ExitCode::FAILURE;
    }
    if rank == 0 {
        let scenes = result.as_ref().map(|s| s.scenes).unwrap_or(0);
        if failed[0] == 0 {
            println!(
                "mpi_exchange: {ranks} ranks: ok ({scenes} scenes, {} particles migrated, {} ghosts, \
                 {} close pairs covered, short messages refused; {:.2} s)",
                totals[0],
                totals[1],
                totals[2],
                clock.elapsed().as_secs_f64()
            );
        } else {
            println!(
                "mpi_exchange: {ranks} ranks: FAILED ({} ranks report an error, above)",
                failed[0]
            );
        }
    }
    if failed[0] == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
