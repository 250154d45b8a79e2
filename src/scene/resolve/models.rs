//! The keys of a model picked by keyword (a contact model in `[[material]]`,
//! a bond law in `[[solid]]`): the keyword itself, then the model's own keys
//! read through its parameter table ([`Param`]), the same way for every kind
//! of model.

use grit_mechanical::models::param::{Fallback, Param, RuleError};

use crate::scene::error::SceneError;
use crate::scene::parse::model::ModelKeys;
use crate::scene::parse::{Loc, Section};

/// One kind of model, as the scene names it.
pub(crate) struct Kind {
    /// The key that picks the model: `contact_model`, `joint_model`.
    pub key: &'static str,
    /// What the unknown-keyword refusal calls it: `contact model`, `joint model`.
    pub noun: &'static str,
    /// Every model of the kind: keyword and parameter table, in registry order.
    pub models: Vec<(&'static str, &'static [Param])>,
}

impl Kind {
    /// The model named by `given` (the picking key, if the table has it), or
    /// `default`: its keyword and table. An unknown keyword is refused at its
    /// line with the known ones.
    pub fn pick(
        &self,
        sec: &Section,
        given: Option<Loc<String>>,
        default: &str,
    ) -> Result<(&'static str, &'static [Param]), SceneError> {
        let keyword = given.as_ref().map_or(default, |l| l.v.as_str());
        if let Some(&model) = self.models.iter().find(|(k, _)| *k == keyword) {
            return Ok(model);
        }
        let known: Vec<String> = self.models.iter().map(|m| format!("\"{}\"", m.0)).collect();
        let message = format!(
            "unknown {} \"{keyword}\" (known: {})",
            self.noun,
            known.join(", ")
        );
        Err(match &given {
            Some(l) => sec.err_at(&l.key, l.line, message),
            None => sec.err_at(self.key, sec.line(), message),
        })
    }

    /// The values of the parameters `params` of model `keyword`, read from
    /// the model keys `given` of a table that takes `keys`, in the order of
    /// the model's table: a key of another model is refused (the first in
    /// registry order), each value is checked against its limit ("must be > 0",
    /// "α must be in [0, 1)", …) and a required key must be there.
    pub fn values(
        &self,
        sec: &Section,
        given: &ModelKeys,
        keys: &[&str],
        (keyword, params): (&str, &[Param]),
        derived: &[&str],
    ) -> Result<Vec<Option<f64>>, SceneError> {
        for key in keys.iter().filter(|k| given.has(k)) {
            if params.iter().any(|p| p.key == *key) {
                continue;
            }
            let owners: Vec<String> = self
                .models
                .iter()
                .filter(|m| m.1.iter().any(|p| p.key == *key))
                .map(|m| format!("\"{}\"", m.0))
                .collect();
            return Err(sec.err(
                key,
                format!(
                    "not a key of {} \"{keyword}\" (it belongs to {})",
                    self.key,
                    owners.join(", ")
                ),
            ));
        }
        let mut values = Vec::with_capacity(params.len());
        for p in params {
            let v = sec.get(given.field(p.key));
            match &v {
                Some(l) => sec.check(l, p.limit.holds(l.v), p.limit.scene_message())?,
                None if p.fallback == Fallback::Required && !derived.contains(&p.key) => {
                    return Err(sec.missing(p.key));
                }
                None => {}
            }
            values.push(v.map(|l| l.v));
        }
        Ok(values)
    }
}

/// The refusal of a model's rule across its keys, placed in the table: a
/// missing key and a rule of the whole table at the table's line, a rule
/// broken by a key at that key's line.
pub(crate) fn rule_error(sec: &Section, given: &ModelKeys, e: RuleError) -> SceneError {
    match e {
        RuleError::Missing { key } => sec.missing(key),
        RuleError::Table { key, message } => sec.err_at(key, sec.line(), message),
        RuleError::Key { key, message } => {
            let line = sec.get(given.field(key)).map_or(sec.line(), |l| l.line);
            sec.err_at(key, line, message)
        }
    }
}
