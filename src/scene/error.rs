//! The one error type of the scene loader.

use std::fmt;

/// A scene file the loader refuses, located in the file.
///
/// Displays as `scenarios/x.toml:17: material "steel" key 'stiffness': must be > 0, got -3`:
/// the file, the 1-based line, the section (`context`), the key and the limit broken.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// File name as given to [`super::parse`] or [`super::load`].
    pub file: String,
    /// 1-based line; 0 when no line applies (the file could not be read).
    pub line: usize,
    /// The section the key belongs to, e.g. `material "steel"`, `[time]`,
    /// `[[particles]] #2`; empty for top-level keys.
    pub context: String,
    /// The scene key, e.g. `stiffness`, `radii[3]`, `detached.solid`; empty for
    /// errors that concern no key (TOML syntax errors).
    pub key: String,
    /// What is wrong, with the limit broken and the value found.
    pub message: String,
}

impl SceneError {
    pub(crate) fn new(
        file: &str,
        line: usize,
        context: impl Into<String>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        SceneError {
            file: file.to_string(),
            line,
            context: context.into(),
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        write!(f, ": ")?;
        match (self.context.is_empty(), self.key.is_empty()) {
            (false, false) => write!(f, "{} key '{}': ", self.context, self.key)?,
            (true, false) => write!(f, "key '{}': ", self.key)?,
            (false, true) => write!(f, "{}: ", self.context)?,
            (true, true) => {}
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

/// Formats a number for a message: plain for ordinary magnitudes, scientific
/// otherwise (`-3`, `0.25`, `1e-6`, `2.5e9`).
pub(crate) fn num(x: f64) -> String {
    // 9 significant digits: enough to show a value as written, not round-off.
    let x: f64 = format!("{x:.8e}").parse().unwrap_or(x);
    let a = x.abs();
    if x == 0.0 || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
