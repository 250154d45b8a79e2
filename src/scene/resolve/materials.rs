//! `[[material]]` and `[[interaction]]`: the materials and their contact
//! laws, each read by its contact model's parameter table (the registry of
//! `grit_mechanical::models::contact`: the keys, limits and defaults are the
//! model's, not listed here).

use grit_mechanical::models::contact::{CONTACT_MODELS, ContactModelEntry, DEFAULT_CONTACT_MODEL};
use grit_mechanical::models::param::{Fallback, Param};
use grit_mechanical::setup::{ContactSpec, InteractionContact, InteractionSpec, MaterialSpec};

use super::names::{material_pair, name, resolve_pair, unique};
use crate::scene::error::SceneError;
use crate::scene::parse::file::{InteractionKeys, MaterialKeys};
use crate::scene::parse::model::{ModelKeys, ModelTable};
use crate::scene::parse::{Loc, Parsed, Section, field};

/// A value > 0, if given.
pub(crate) fn positive(sec: &Section, v: Option<Loc<f64>>) -> Result<Option<Loc<f64>>, SceneError> {
    if let Some(l) = &v {
        sec.check(l, l.v > 0.0, "must be > 0")?;
    }
    Ok(v)
}

/// A value ≥ 0, if given.
pub(crate) fn non_negative(
    sec: &Section,
    v: Option<Loc<f64>>,
) -> Result<Option<Loc<f64>>, SceneError> {
    if let Some(l) = &v {
        sec.check(l, l.v >= 0.0, "must be ≥ 0")?;
    }
    Ok(v)
}

/// A damping ratio α in [0, 1), 0 when not given.
pub(crate) fn damping(sec: &Section, v: Option<Loc<f64>>) -> Result<f64, SceneError> {
    match v {
        Some(l) => {
            sec.check(&l, (0.0..1.0).contains(&l.v), "α must be in [0, 1)")?;
            Ok(l.v)
        }
        None => Ok(0.0),
    }
}

/// The contact model of a material: its `contact_model`, or `"linear"`.
fn contact_model(
    sec: &Section,
    m: &MaterialKeys,
) -> Result<&'static ContactModelEntry, SceneError> {
    let Some(l) = sec.get(field!(m, contact_model)) else {
        return Ok(
            ContactModelEntry::find(DEFAULT_CONTACT_MODEL).expect("the default is registered")
        );
    };
    ContactModelEntry::find(&l.v).ok_or_else(|| {
        sec.err_at(
            &l.key,
            l.line,
            format!(
                "unknown contact model \"{}\" (known: {})",
                l.v,
                ContactModelEntry::known()
            ),
        )
    })
}

/// Which parameter table of a contact model a table is read by.
#[derive(Debug, Clone, Copy)]
enum Table {
    Material,
    Interaction,
}

impl Table {
    fn params(self, model: &ContactModelEntry) -> &'static [Param] {
        match self {
            Table::Material => model.material,
            Table::Interaction => model.interaction,
        }
    }

    /// The model keys such a table takes: of every model, in registry order.
    fn keys(self) -> &'static [&'static str] {
        match self {
            Table::Material => MaterialKeys::model_keys(),
            Table::Interaction => InteractionKeys::model_keys(),
        }
    }
}

/// The values of the parameters of contact model `model` for a `table`,
/// read from its model keys `given`, in the order of the model's table: a
/// key of another model is refused (the first in registry order), each
/// value is checked against its limit ("must be > 0", "α must be in
/// [0, 1)", …) and a required key must be there.
fn model_params(
    sec: &Section,
    given: &ModelKeys,
    model: &ContactModelEntry,
    table: Table,
) -> Result<Vec<Option<f64>>, SceneError> {
    let params = table.params(model);
    for key in table.keys().iter().filter(|k| given.has(k)) {
        if params.iter().any(|p| p.key == *key) {
            continue;
        }
        let owners: Vec<String> = CONTACT_MODELS
            .iter()
            .filter(|m| table.params(m).iter().any(|p| p.key == *key))
            .map(|m| format!("\"{}\"", m.keyword))
            .collect();
        return Err(sec.err(
            key,
            format!(
                "not a key of contact_model \"{}\" (it belongs to {})",
                model.keyword,
                owners.join(", ")
            ),
        ));
    }
    let mut values = Vec::with_capacity(params.len());
    for p in params {
        let v = sec.get(given.field(p.key));
        match &v {
            Some(l) => sec.check(l, p.limit.holds(l.v), p.limit.scene_message())?,
            None if p.fallback == Fallback::Required => return Err(sec.missing(p.key)),
            None => {}
        }
        values.push(v.map(|l| l.v));
    }
    Ok(values)
}

/// The materials, their names unique; with their sections.
pub(crate) fn materials(p: &Parsed) -> Result<(Vec<MaterialSpec>, Vec<Section<'_>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "material");
    let mut specs = Vec::with_capacity(secs.len());
    let mut names = Vec::with_capacity(secs.len());
    for (sec, m) in secs.iter().zip(&p.file.material.0) {
        let n = name(sec, sec.get(field!(m.keys, name)))?;
        let density = sec
            .req("density", positive(sec, sec.get(field!(m.keys, density)))?)?
            .v;
        let model = contact_model(sec, &m.keys)?;
        let values = model_params(sec, &m.model, model, Table::Material)?;
        let contact = ContactSpec::from_values(model.keyword, &values)
            .expect("a registered model with its required values");
        specs.push(MaterialSpec {
            name: n.v.clone(),
            density,
            contact,
        });
        names.push(n);
    }
    if specs.is_empty() {
        return Err(p.cx.err(
            1,
            "",
            "material",
            "no [[material]] is given; at least one is required",
        ));
    }
    unique("material", &secs.iter().zip(&names).collect::<Vec<_>>())?;
    Ok((specs, secs))
}

/// The interactions, one per pair of materials, with the keys of the
/// scene's contact model (`model`, the first material's); with their sections.
pub(crate) fn interactions<'p>(
    p: &'p Parsed,
    materials: &[&str],
    model: &str,
) -> Result<(Vec<InteractionSpec>, Vec<Section<'p>>), SceneError> {
    let model = ContactModelEntry::find(model).expect("a material's model is registered");
    let secs = Section::entries(&p.cx, &p.index, "interaction");
    let mut specs: Vec<InteractionSpec> = Vec::with_capacity(secs.len());
    for (sec, it) in secs.iter().zip(&p.file.interaction.0) {
        let m = material_pair(sec, sec.list(field!(it.keys, materials)))?;
        let values = model_params(sec, &it.model, model, Table::Interaction)?;
        let contact = InteractionContact::from_values(model.keyword, &values)
            .expect("a registered model with its required values");
        let pair = resolve_pair(sec, &m, materials)?;
        if let Some(prev) = specs.iter().position(|s| s.materials == pair) {
            return Err(sec.err_at(
                &m.key,
                m.line,
                format!(
                    "the pair \"{}\"–\"{}\" already has an [[interaction]] at line {}",
                    m.v[0],
                    m.v[1],
                    secs[prev].line()
                ),
            ));
        }
        specs.push(InteractionSpec {
            materials: pair,
            contact,
        });
    }
    Ok((specs, secs))
}
