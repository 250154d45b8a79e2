//! The one error type of the scene loader.

pub(crate) use crate::build::num;

/// A scene file the loader refuses, located in the file.
///
/// Displays as `scenarios/x.toml:17: material "steel" key 'stiffness': must be > 0, got -3`:
/// the file, the 1-based line, the section (`context`), the key and the limit broken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.shown())]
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

    /// `file:line: context key 'key': message`, leaving out what is empty.
    fn shown(&self) -> String {
        let mut s = self.file.clone();
        if self.line > 0 {
            s.push_str(&format!(":{}", self.line));
        }
        s.push_str(": ");
        match (self.context.is_empty(), self.key.is_empty()) {
            (false, false) => s.push_str(&format!("{} key '{}': ", self.context, self.key)),
            (true, false) => s.push_str(&format!("key '{}': ", self.key)),
            (false, true) => s.push_str(&format!("{}: ", self.context)),
            (true, true) => {}
        }
        s.push_str(&self.message);
        s
    }
}
