//! Why a bulk target cannot be turned into micro parameters.

/// A refusal of a `bulk` target; the scene locates it at the target's key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BulkError {
    /// A value no material has (E ≤ 0, ν outside (−1, 0.5), …).
    #[error("must be {limit}, got {value}")]
    NotPhysical {
        key: &'static str,
        value: f64,
        limit: &'static str,
    },
    /// A value the packing cannot give with the table's stiffness ratios.
    #[error("is out of reach of a {packing}: {reachable}, got {value}")]
    Unreachable {
        key: &'static str,
        value: f64,
        packing: &'static str,
        /// The reachable range and why, in words.
        reachable: String,
    },
    /// A target that needs a key the scene does not give, or a key that a
    /// target replaces.
    #[error("{message}")]
    Keys { key: &'static str, message: String },
}

impl BulkError {
    /// The key the refusal is about (`young_modulus`, `stiffness`, …).
    pub fn key(&self) -> &'static str {
        match self {
            BulkError::NotPhysical { key, .. }
            | BulkError::Unreachable { key, .. }
            | BulkError::Keys { key, .. } => key,
        }
    }
}

/// `x` with four significant digits, as the refusals print ranges.
pub fn short(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e4).contains(&x.abs()) {
        format!("{x:.4e}")
    } else {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
