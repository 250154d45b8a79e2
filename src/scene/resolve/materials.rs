//! `[[material]]` and `[[interaction]]`: the materials and their contact
//! laws, each read by its contact model's parameter table (the registry of
//! `grit_mechanical::models::contact`, through [`super::models::Kind`]: the
//! keys, limits and defaults are the model's, not listed here).

use grit_mechanical::models::contact::{CONTACT_MODELS, DEFAULT_CONTACT_MODEL};
use grit_mechanical::setup::{ContactSpec, InteractionContact, InteractionSpec, MaterialSpec};

use super::models::Kind;
use super::names::{material_pair, name, resolve_pair, unique};
use crate::scene::error::SceneError;
use crate::scene::parse::file::{InteractionKeys, MaterialKeys};
use crate::scene::parse::model::ModelTable;
use crate::scene::parse::{Loc, Parsed, Section, field};

/// A value > 0, if given.
pub(crate) fn positive(sec: &Section, v: Option<Loc<f64>>) -> Result<Option<Loc<f64>>, SceneError> {
    if let Some(l) = &v {
        sec.check(l, l.v > 0.0, "must be > 0")?;
        sec.check(
            l,
            l.v >= f64::MIN_POSITIVE,
            "must be at least 2.2e-308: a subnormal number loses its digits, and what is derived from it overflows",
        )?;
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

/// The contact models, with their tables for a `[[material]]` or an
/// `[[interaction]]`.
fn contact_models(interaction: bool) -> Kind {
    Kind {
        key: "contact_model",
        noun: "contact model",
        models: CONTACT_MODELS
            .iter()
            .map(|m| {
                let params = if interaction {
                    m.interaction
                } else {
                    m.material
                };
                (m.keyword, params)
            })
            .collect(),
    }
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
        let kind = contact_models(false);
        let given = sec.get(field!(m.keys, contact_model));
        let model = kind.pick(sec, given, DEFAULT_CONTACT_MODEL)?;
        let values = kind.values(sec, &m.model, MaterialKeys::model_keys(), model, &[])?;
        let contact = ContactSpec::from_values(model.0, &values)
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
    let kind = contact_models(true);
    let model = *kind
        .models
        .iter()
        .find(|m| m.0 == model)
        .expect("a material's model is registered");
    let secs = Section::entries(&p.cx, &p.index, "interaction");
    let mut specs: Vec<InteractionSpec> = Vec::with_capacity(secs.len());
    for (sec, it) in secs.iter().zip(&p.file.interaction.0) {
        let m = material_pair(sec, sec.list(field!(it.keys, materials)))?;
        let values = kind.values(sec, &it.model, InteractionKeys::model_keys(), model, &[])?;
        let contact = InteractionContact::from_values(model.0, &values)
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
