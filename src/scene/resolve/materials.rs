//! `[[material]]` and `[[interaction]]`: the materials and their contact laws.

use grit_mechanical::setup::{ContactParams, InteractionSpec, MaterialSpec};

use super::names::{material_pair, name, resolve_pair, unique};
use crate::scene::error::SceneError;
use crate::scene::parse::file::ContactKeys;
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

/// The contact keys of a material or an interaction (paper eq. 1–4 and the
/// Cundall–Strack friction): K > 0 required, α ∈ [0, 1), γ ≥ 0, μ ≥ 0,
/// k_t > 0 (default 2/7 K).
pub(crate) fn contact_params(sec: &Section, c: ContactKeys) -> Result<ContactParams, SceneError> {
    let stiffness = sec
        .req("stiffness", positive(sec, sec.get(field!(c, stiffness)))?)?
        .v;
    let damping = damping(sec, sec.get(field!(c, damping)))?;
    let adhesion = non_negative(sec, sec.get(field!(c, adhesion)))?.map_or(0.0, |l| l.v);
    let friction = non_negative(sec, sec.get(field!(c, friction)))?.map_or(0.0, |l| l.v);
    let tangential_stiffness = positive(sec, sec.get(field!(c, tangential_stiffness)))?
        .map_or(2.0 / 7.0 * stiffness, |l| l.v);
    Ok(ContactParams {
        stiffness,
        damping,
        adhesion,
        friction,
        tangential_stiffness,
    })
}

/// The materials, their names unique; with their sections.
pub(crate) fn materials(p: &Parsed) -> Result<(Vec<MaterialSpec>, Vec<Section<'_>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "material");
    let mut specs = Vec::with_capacity(secs.len());
    let mut names = Vec::with_capacity(secs.len());
    for (sec, m) in secs.iter().zip(&p.file.material.0) {
        let n = name(sec, sec.get(field!(m, name)))?;
        let density = sec
            .req("density", positive(sec, sec.get(field!(m, density)))?)?
            .v;
        let contact = contact_params(sec, m.contact())?;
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

/// The interactions, one per pair of materials; with their sections.
pub(crate) fn interactions<'p>(
    p: &'p Parsed,
    materials: &[&str],
) -> Result<(Vec<InteractionSpec>, Vec<Section<'p>>), SceneError> {
    let secs = Section::entries(&p.cx, &p.index, "interaction");
    let mut specs: Vec<InteractionSpec> = Vec::with_capacity(secs.len());
    for (sec, it) in secs.iter().zip(&p.file.interaction.0) {
        let m = material_pair(sec, sec.list(field!(it, materials)))?;
        let contact = contact_params(sec, it.contact())?;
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
