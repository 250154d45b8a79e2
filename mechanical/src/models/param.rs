//! The parameters a model takes: one scene key each, with its limit and default.
//!
//! A model lists its keys once ([`Param`]); the scene loader reads them by that
//! list (unknown and foreign keys refused), and [`validate`] checks a setup built
//! in code against the same limits, with keyed [`SetupError`]s such as
//! `material[2].young_modulus`.

use crate::error::SetupError;

/// The range a parameter must lie in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// > 0 and finite.
    Positive,
    /// ≥ 0 and finite.
    NonNegative,
    /// A damping ratio α in [0, 1).
    DampingRatio,
    /// A coefficient of restitution e in (0, 1].
    Restitution,
    /// A Poisson ratio ν in (−1, 0.5].
    PoissonRatio,
    /// A flag: `true` (1) or `false` (0); a scene gives it as a boolean.
    Flag,
}

impl Limit {
    pub fn holds(self, v: f64) -> bool {
        match self {
            Limit::Positive => v > 0.0 && v.is_finite(),
            Limit::NonNegative => v >= 0.0 && v.is_finite(),
            Limit::DampingRatio => (0.0..1.0).contains(&v),
            Limit::Restitution => v > 0.0 && v <= 1.0,
            Limit::PoissonRatio => v > -1.0 && v <= 0.5,
            Limit::Flag => v == 0.0 || v == 1.0,
        }
    }

    /// The limit as the scene loader states it (it appends the value found).
    pub fn scene_message(self) -> &'static str {
        match self {
            Limit::Positive => "must be > 0",
            Limit::NonNegative => "must be ≥ 0",
            Limit::DampingRatio => "α must be in [0, 1)",
            Limit::Restitution => "e must be in (0, 1]",
            Limit::PoissonRatio => "ν must be in (−1, 0.5]",
            Limit::Flag => "must be true or false",
        }
    }

    /// The set-up error message for the value `v` outside the limit.
    pub fn message(self, v: f64) -> String {
        match self {
            Limit::Positive => format!("must be > 0 and finite, got {v}"),
            Limit::NonNegative => format!("must be ≥ 0 and finite, got {v}"),
            Limit::DampingRatio => format!("damping ratio α must be in [0, 1), got {v}"),
            Limit::Restitution => format!("restitution e must be in (0, 1], got {v}"),
            Limit::PoissonRatio => format!("Poisson ratio ν must be in (−1, 0.5], got {v}"),
            Limit::Flag => format!("must be true (1) or false (0), got {v}"),
        }
    }
}

/// What a parameter is when the scene does not give it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fallback {
    Required,
    Value(f64),
    /// Set by the model from other keys (the text says how, for the docs).
    Derived(&'static str),
    /// Not set: another rule applies (e.g. the mixing rule of an interaction).
    Unset(&'static str),
}

/// One parameter of a model: its scene key, limit and default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    pub key: &'static str,
    pub limit: Limit,
    pub fallback: Fallback,
}

impl Param {
    pub const fn new(key: &'static str, limit: Limit, fallback: Fallback) -> Param {
        Param {
            key,
            limit,
            fallback,
        }
    }
}

/// A flag's value: 1 for `true`, 0 for `false`.
pub fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// A rule across a model's parameters that the given values break (e.g. "exactly
/// one rupture law"), as a scene loader places it: each value is already within
/// its limit and every required one is given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RuleError {
    /// `key` is needed by the keys given (at the table).
    #[error("{key}: required key is missing")]
    Missing { key: &'static str },
    /// The table as a whole breaks the rule; reported under `key`, at the table.
    #[error("{key}: {message}")]
    Table { key: &'static str, message: String },
    /// The given key `key` breaks the rule, at its own line.
    #[error("{key}: {message}")]
    Key { key: &'static str, message: String },
}

/// Checks `values` (in the order of `params`; `None`: not given) against the
/// limits; the error's key is `{prefix}.{key}`.
pub fn validate(prefix: &str, params: &[Param], values: &[Option<f64>]) -> Result<(), SetupError> {
    for (p, v) in params.iter().zip(values) {
        match v {
            Some(v) if !p.limit.holds(*v) => {
                return Err(SetupError::invalid(
                    format!("{prefix}.{}", p.key),
                    p.limit.message(*v),
                ));
            }
            None if p.fallback == Fallback::Required => {
                return Err(SetupError::invalid(
                    format!("{prefix}.{}", p.key),
                    "is required",
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// The value of parameter `k`, or its [`Fallback::Value`]; `None` when it is
/// not given and has no value of its own (required, derived or unset).
pub fn value(params: &[Param], values: &[Option<f64>], k: usize) -> Option<f64> {
    match (values.get(k).copied().flatten(), params[k].fallback) {
        (Some(v), _) => Some(v),
        (None, Fallback::Value(v)) => Some(v),
        (None, _) => None,
    }
}

/// Whether `values` has one entry per parameter and every required one given.
pub fn complete(params: &[Param], values: &[Option<f64>]) -> bool {
    values.len() == params.len()
        && params
            .iter()
            .zip(values)
            .all(|(p, v)| v.is_some() || p.fallback != Fallback::Required)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: &[Param] = &[
        Param::new("k", Limit::Positive, Fallback::Required),
        Param::new("e", Limit::Restitution, Fallback::Value(1.0)),
        Param::new("nu", Limit::PoissonRatio, Fallback::Unset("mixing")),
    ];

    #[test]
    fn limits_and_keys() {
        assert!(validate("m[0]", PARAMS, &[Some(1.0), None, Some(0.5)]).is_ok());
        let e = validate("m[0]", PARAMS, &[Some(1.0), Some(0.0), None]).unwrap_err();
        assert_eq!(e.key(), "m[0].e");
        assert!(e.to_string().contains("(0, 1], got 0"), "{e}");
        let e = validate("m[1]", PARAMS, &[None, None, None]).unwrap_err();
        assert_eq!(e.key(), "m[1].k");
        let e = validate("m[0]", PARAMS, &[Some(1.0), None, Some(-1.0)]).unwrap_err();
        assert_eq!(e.key(), "m[0].nu");
        assert!(!Limit::Positive.holds(f64::INFINITY));
        assert!(!Limit::DampingRatio.holds(f64::NAN));
        assert_eq!(value(PARAMS, &[Some(2.0), None, None], 1), Some(1.0));
        assert_eq!(value(PARAMS, &[Some(2.0), None, None], 2), None);
        assert!(complete(PARAMS, &[Some(2.0), None, None]));
        assert!(!complete(PARAMS, &[None, None, None]));
        assert!(!complete(PARAMS, &[Some(2.0)]));
    }
}
