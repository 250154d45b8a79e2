//! Standard output of the commands. `println!` panics when the reader has
//! gone (`grit check scene.toml | head`); [`line`] turns that into
//! [`ClosedStdout`], which ends grit quietly with success.

use std::io::{ErrorKind, Write};

/// The reader of grit's standard output went away (a closed pipe).
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed")]
pub struct ClosedStdout;

/// Writes one line to standard output. A closed pipe gives [`ClosedStdout`],
/// another failure an error that names standard output.
pub fn line(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{args}") {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(ClosedStdout.into()),
        Err(e) => Err(anyhow::Error::new(e).context("cannot write to standard output")),
    }
}

/// Whether `error` is, or was caused by, a closed standard output.
pub fn is_closed(error: &anyhow::Error) -> bool {
    error.chain().any(|e| e.is::<ClosedStdout>())
}
