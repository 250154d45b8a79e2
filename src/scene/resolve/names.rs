//! Names → indices: a name given where a material, group, solid, … is meant
//! resolves among those defined, or is refused with the list (and a hint).

use crate::scene::error::SceneError;
use crate::scene::parse::hints::closest;
use crate::scene::parse::{Loc, LocList, Section};

/// The names the scene defines, in their index order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Names {
    pub materials: Vec<String>,
    /// "free" first (group 0).
    pub groups: Vec<String>,
    pub solids: Vec<String>,
}

impl Names {
    pub fn materials(&self) -> Vec<&str> {
        self.materials.iter().map(String::as_str).collect()
    }
    pub fn groups(&self) -> Vec<&str> {
        self.groups.iter().map(String::as_str).collect()
    }
    pub fn solids(&self) -> Vec<&str> {
        self.solids.iter().map(String::as_str).collect()
    }
}

/// Resolves a name among `defined`, or refuses it with the list.
pub(crate) fn resolve(
    sec: &Section,
    loc: &Loc<String>,
    what: &str,
    defined: &[&str],
) -> Result<usize, SceneError> {
    if let Some(i) = defined.iter().position(|d| *d == loc.v) {
        return Ok(i);
    }
    let list = defined
        .iter()
        .map(|d| format!("\"{d}\""))
        .collect::<Vec<_>>()
        .join(", ");
    let hint = match (defined.is_empty(), closest(&loc.v, defined)) {
        (true, _) => format!("no [[{what}]] is defined"),
        (false, Some(c)) => format!("did you mean \"{c}\"? (defined: {list})"),
        (false, None) => format!("defined: {list}"),
    };
    Err(sec.err_at(
        &loc.key,
        loc.line,
        format!("{what} \"{}\" is not defined; {hint}", loc.v),
    ))
}

/// The `materials` key of an `[[interaction]]` or a `[[solid.law]]`: two names.
pub(crate) fn material_pair(
    sec: &Section,
    materials: Option<LocList<String>>,
) -> Result<LocList<String>, SceneError> {
    let materials = sec.req("materials", materials)?;
    if materials.v.len() != 2 {
        return Err(sec.err_at(
            &materials.key,
            materials.line,
            format!("expected two material names, got {}", materials.v.len()),
        ));
    }
    Ok(materials)
}

/// Resolves a pair of material names (a `materials` key), smaller index first.
pub(crate) fn resolve_pair(
    sec: &Section,
    names: &LocList<String>,
    materials: &[&str],
) -> Result<(usize, usize), SceneError> {
    let mut ids = [0usize; 2];
    for (e, id) in ids.iter_mut().enumerate() {
        *id = resolve(sec, &names.elem(e), "material", materials)?;
    }
    Ok((ids[0].min(ids[1]), ids[0].max(ids[1])))
}

/// Refuses the second definition of a name.
pub(crate) fn unique(kind: &str, names: &[(&Section, &Loc<String>)]) -> Result<(), SceneError> {
    for (i, (sec, n)) in names.iter().enumerate() {
        if let Some((_, first)) = names[..i].iter().find(|(_, m)| m.v == n.v) {
            return Err(sec.err_at(
                &n.key,
                n.line,
                format!(
                    "{kind} \"{}\" is already defined at line {}",
                    n.v, first.line
                ),
            ));
        }
    }
    Ok(())
}

/// A name that must not be empty.
pub(crate) fn name(sec: &Section, name: Option<Loc<String>>) -> Result<Loc<String>, SceneError> {
    let name = sec.req("name", name)?;
    if name.v.is_empty() {
        return Err(sec.err("name", "must not be empty"));
    }
    Ok(name)
}
