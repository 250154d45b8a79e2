//! SIGINT and SIGTERM during a run: they only raise a flag that the run loop
//! checks after every advance; it then writes a checkpoint and stops, and the
//! command line exits with 128 + the signal's number.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGINT, SIGTERM};

/// The signal that stopped the run (SIGINT or SIGTERM), 0 while none came.
static SIGNAL: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// From now on SIGINT and SIGTERM only raise the flag returned.
pub fn catch() -> Result<&'static AtomicUsize, CatchError> {
    let flag = SIGNAL.get_or_init(|| Arc::new(AtomicUsize::new(0)));
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(flag), signal as usize)
            .map_err(|source| CatchError { signal, source })?;
    }
    Ok(flag)
}

/// A signal handler that could not be installed.
#[derive(Debug, thiserror::Error)]
#[error("cannot catch signal {signal}")]
pub struct CatchError {
    signal: i32,
    #[source]
    source: std::io::Error,
}

/// The signal a caught flag holds, if one came.
pub fn received(flag: &AtomicUsize) -> Option<i32> {
    let s = flag.load(Ordering::Relaxed);
    (s != 0).then_some(s as i32)
}

/// "SIGINT" or "SIGTERM".
pub fn name(signal: i32) -> &'static str {
    if signal == SIGINT {
        "SIGINT"
    } else {
        "SIGTERM"
    }
}
