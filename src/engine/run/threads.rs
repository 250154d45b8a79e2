//! How many worker threads a run uses: the pool of `--threads`, or one
//! sized to the scene.

use super::RunError;
use crate::engine::options::RunOptions;

/// Threads per core above which a thread count is refused: beyond a few per
/// core more threads only add their switching (and results do not depend on
/// the count), and tens of thousands of them exhaust the system.
pub const MAX_THREADS_PER_CORE: usize = 8;

/// A thread count the user gave that grit does not start.
#[derive(Debug, thiserror::Error)]
pub enum ThreadCountError {
    #[error("--threads must be at least 1")]
    Zero,
    #[error(
        "--threads {threads} is more than {MAX_THREADS_PER_CORE} per core ({limit} on the \
         {cores} cores here): more threads only add their switching, and results do not \
         depend on the count"
    )]
    TooMany {
        threads: usize,
        cores: usize,
        limit: usize,
    },
}

/// `threads` when it is 1 to [`MAX_THREADS_PER_CORE`] × the cores of this
/// machine.
pub fn check_thread_count(threads: usize) -> Result<usize, ThreadCountError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let limit = MAX_THREADS_PER_CORE * cores;
    match threads {
        0 => Err(ThreadCountError::Zero),
        t if t > limit => Err(ThreadCountError::TooMany {
            threads: t,
            cores,
            limit,
        }),
        t => Ok(t),
    }
}

/// A pool of `threads` workers (default: one per core), checked by
/// [`check_thread_count`].
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, RunError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(check_thread_count(t)?);
    }
    b.build().map_err(RunError::ThreadPool)
}

/// Particles per worker thread below which another thread does not pay:
/// the force loop runs in two phases over chunks of at least
/// `grit_mechanical::parallel::CHUNK` (2048) particles, so a thread needs two
/// chunks (one per phase) to have work of its own in each; with fewer
/// particles the threads only add their synchronisation (the structure, not
/// a timing: docs/benchmark.md, "Threads that never slow a run").
pub const PARTICLES_PER_THREAD: usize = 4 * grit_mechanical::parallel::CHUNK;

/// The thread count of a run of `particles` particles on `cores` cores when
/// the user gives none: one per [`PARTICLES_PER_THREAD`] particles, at least
/// one, at most one per core. Results do not depend on it.
pub fn default_threads(particles: usize, cores: usize) -> usize {
    (particles / PARTICLES_PER_THREAD).clamp(1, cores.max(1))
}

/// The pool a scene of `particles` particles runs in: the current one when
/// the user gave a count or the default equals it, else a smaller one.
pub(super) fn sized_pool(
    options: &RunOptions,
    particles: usize,
) -> Result<Option<rayon::ThreadPool>, RunError> {
    let t = run_threads(options, particles);
    if t == rayon::current_num_threads() {
        Ok(None)
    } else {
        thread_pool(Some(t)).map(Some)
    }
}

/// The thread count a scene of `particles` particles runs on, inside the
/// pool of [`thread_pool`]`(options.threads)`: the count given, else
/// [`default_threads`] on the pool's threads.
pub(super) fn run_threads(options: &RunOptions, particles: usize) -> usize {
    let current = rayon::current_num_threads();
    match options.threads {
        Some(_) => current,
        None => default_threads(particles, current),
    }
}
