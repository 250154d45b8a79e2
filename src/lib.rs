//! grit: a coupled thermo-mechanical discrete element solver.

pub mod bench;
pub mod cli;
pub mod engine;
pub mod output;
pub mod plot;
pub mod probes;
pub mod scene;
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
