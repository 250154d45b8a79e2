//! grit: a coupled thermo-mechanical discrete element solver, the library
//! behind the `grit` program (`src/main.rs` parses the command line and
//! calls [`cli`]).
//!
//! Modules, by role; imports run one way, cli → study → engine → probes →
//! output → scene → build (plot → probes, output):
//!
//! - [`cli`]: the command line, one file per command (`run`, `check`, `fmu`,
//!   `study`, `bench`, `plot`): the clap types, everything printed for the
//!   user, `anyhow` with context.
//! - [`scene`]: scene files, TOML in, a checked scene out.
//! - [`build`]: the particle generators of the scene's blocks (lattices,
//!   packings, clusters, laminates, polygons), plain specs in, particles out.
//! - [`engine`]: what advances a run — the mechanics alone or the coupled
//!   units (`coupled`, `units`), the run loop (`run`), checkpoints
//!   (`checkpoint`), the units through their shared libraries (`shared`)
//!   and their FMUs (`fmu`).
//! - [`probes`]: everything a run records besides the particle frames, one
//!   [`probes::Probe`] per file, registered in [`probes::PROBES`].
//! - [`output`]: the NetCDF trajectory (writer and reader) and the summary JSON.
//! - [`plot`]: PNG figures, one [`plot::Figure`] per file, registered in
//!   [`plot::FIGURES`].
//! - [`study`]: `grit study`, one scene at several settings against a reference.
//! - [`bench`](mod@bench): `grit bench`, the reference granular bed timed.
//!
//! Library errors are `thiserror` enums whose sources chain
//! ([`error_message`] joins them as the program prints them).

pub mod bench;
pub mod build;
pub mod bulk;
pub mod calibrate;
pub mod cli;
pub mod engine;
pub mod graph;
pub mod memory;
pub mod output;
pub mod paths;
pub mod plot;
pub mod probes;
pub mod scene;
pub mod stops;
pub mod study;

/// `error` followed by its sources, joined by ": " (what `grit: …` shows):
/// for a message that must hold the whole chain as text.
pub fn error_message(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    #[test]
    fn an_error_message_holds_the_whole_chain() {
        let e = crate::plot::PlotError::Write(std::io::Error::other("disk full"))
            .at(Path::new("out/fig.png"));
        assert_eq!(e.to_string(), "out/fig.png");
        assert_eq!(
            super::error_message(&e),
            "out/fig.png: cannot write the file: disk full"
        );
    }
}
