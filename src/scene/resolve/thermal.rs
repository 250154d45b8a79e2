//! `[thermal]` (with its arrays) and `[coupling]`: the thermal part of a
//! coupled scene, names resolved against the mechanical ones.

use grit_coupling::Scheme;
use grit_thermal::{
    ConductanceKind, IntegratorKind, LinearSolverSettings, Preconditioner, TemperatureDependence,
    ThermalMaterial,
};

use super::joint_thermal::{LawInfo, joint_laws};
use super::names::{Names, resolve};
use crate::scene::error::{SceneError, num};
use crate::scene::parse::file_thermal::Thermal;
use crate::scene::parse::{Loc, Parsed, Section, field};
use crate::scene::source::SectionInfo;
use crate::scene::thermal::{
    CommunicationStep, ContinuationSettings, CouplingSettings, DEFAULT_RATIO, DEFAULT_TEMPERATURE,
    GroupValue, MAX_PROFILE_BINS, Monitor, ParticleSelection, ThermalScene,
};

/// A value finite and > 0 (not subnormal), if given.
pub(super) fn positive(sec: &Section, v: Option<Loc<f64>>) -> Result<Option<Loc<f64>>, SceneError> {
    if let Some(l) = &v {
        sec.check(l, l.v.is_finite() && l.v > 0.0, "must be finite and > 0")?;
    }
    super::materials::positive(sec, v)
}

/// An absolute temperature, if given.
pub(super) fn temperature(
    sec: &Section,
    v: Option<Loc<f64>>,
) -> Result<Option<Loc<f64>>, SceneError> {
    if let Some(l) = &v {
        sec.check(
            l,
            l.v > 0.0 && l.v.is_finite(),
            "must be an absolute temperature in K, finite and > 0",
        )?;
    }
    Ok(v)
}

/// Reads `[thermal]` and its arrays, resolving names against `names`
/// (`two_d`: the scene is 2D, for the conductance model's dimension).
pub(crate) fn thermal(
    p: &Parsed,
    names: &Names,
    two_d: bool,
    derived_conductivity: &[Option<String>],
    laws: &[LawInfo],
) -> Result<Option<ThermalScene>, SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "thermal"), &p.file.thermal) else {
        return Ok(None);
    };
    let t = &t.0;
    let initial_temperature = temperature(&sec, sec.get(field!(t, initial_temperature)))?
        .map_or(DEFAULT_TEMPERATURE, |l| l.v);
    let integrator = sec
        .get(field!(t, integrator))
        .map_or(IntegratorKind::BackwardEuler, |l| l.v.value.into());
    let solver = solver(&sec, t, integrator)?;
    let (materials, expansion) =
        materials(p, &sec, names, initial_temperature, derived_conductivity)?;
    let imposed = group_values(p, "imposed", names, |s, i| {
        let v = &t.imposed.0[i];
        Ok((
            s.get(field!(v, group)),
            temperature(s, s.get(field!(v, temperature)))?,
            "temperature",
        ))
    })?;
    let mut imposed = imposed;
    for ((s, e), g) in Section::entries(&p.cx, &p.index, "thermal.imposed")
        .iter()
        .zip(&t.imposed.0)
        .zip(&mut imposed)
    {
        g.region = match (s.get(field!(e, lower)), s.get(field!(e, upper))) {
            (None, None) => None,
            (Some(lo), Some(hi)) => {
                if let Some(k) =
                    (0..3).find(|&k| lo.v[k].partial_cmp(&hi.v[k]).is_none_or(|o| o.is_gt()))
                {
                    return Err(s.err_at(
                        &hi.key,
                        hi.line,
                        format!(
                            "must be ≥ lower in every component: {} < {} along {}",
                            num(hi.v[k]),
                            num(lo.v[k]),
                            ["x", "y", "z"][k]
                        ),
                    ));
                }
                Some([lo.v, hi.v])
            }
            (Some(_), None) => return Err(s.missing("upper")),
            (None, Some(_)) => return Err(s.missing("lower")),
        };
    }
    let flux = group_values(p, "flux", names, |s, i| {
        let v = &t.flux.0[i];
        let power = s.get(field!(v, power));
        if let Some(l) = &power {
            s.check(l, l.v.is_finite(), "must be finite")?;
        }
        Ok((s.get(field!(v, group)), power, "power"))
    })?;
    let joints = joint_laws(p, t, names, laws, &materials, initial_temperature, two_d)?;
    let monitor = monitor(&sec, t, names)?;
    let bins = sec.get(field!(t, profile_bins));
    let profile = match (sec.get(field!(t, profile_axis)), bins) {
        (Some(a), Some(b)) => {
            if b.v == 0 || b.v > MAX_PROFILE_BINS {
                return Err(sec.err_at(
                    &b.key,
                    b.line,
                    format!("must lie in 1..={MAX_PROFILE_BINS}, got {}", b.v),
                ));
            }
            Some((a.v.value.index(), b.v as usize))
        }
        (Some(_), None) => return Err(sec.missing("profile_bins")),
        (None, Some(_)) => return Err(sec.missing("profile_axis")),
        (None, None) => None,
    };
    let conductance = conductance(&sec, t, two_d)?;
    let acceleration = match sec.get(field!(t, acceleration)) {
        Some(l) => {
            sec.check(
                &l,
                l.v.is_finite() && l.v > 0.0,
                "must be finite and > 0 (the thermal unit advances m × each communication step)",
            )?;
            l.v
        }
        None => 1.0,
    };
    let conduction_acceleration = match sec.get(field!(t, conduction_acceleration)) {
        Some(l) => {
            sec.check(
                &l,
                l.v.is_finite() && l.v > 0.0,
                "must be finite and > 0 (every conductance × r)",
            )?;
            l.v
        }
        None => 1.0,
    };
    // a wall held at a temperature is a reservoir too
    let held_wall = p.file.wall.0.iter().any(|w| w.temperature.is_some());
    let continuation = continuation(&sec, t, !imposed.is_empty() || held_wall)?;
    if continuation.is_some() {
        let at = sec
            .get(field!(t, continuation_window))
            .map_or(0, |l| l.line);
        let refuse = |why: &str| sec.err_at("continuation_window", at, why.to_string());
        if materials.iter().any(|m| m.temperature_dependence.is_some()) {
            return Err(refuse(
                "temperature-dependent k or c make the steady problem nonlinear, which the continuation does not solve; use acceleration",
            ));
        }
    }
    Ok(Some(ThermalScene {
        continuation,
        acceleration,
        conduction_acceleration,
        initial_temperature,
        materials,
        expansion,
        softening: joints.softening,
        conduction_radius_factor: joints.conduction_radius_factor,
        imposed,
        flux,
        integrator,
        solver,
        monitor,
        profile,
        conductance,
    }))
}

/// `continuation_window` and `continuation_tolerance` (default 0.02);
/// `imposed`: whether the scene holds a group at a temperature, without
/// which the steady problem is singular.
fn continuation(
    sec: &Section,
    t: &Thermal,
    imposed: bool,
) -> Result<Option<ContinuationSettings>, SceneError> {
    let window = sec.get(field!(t, continuation_window));
    let tolerance = sec.get(field!(t, continuation_tolerance));
    let Some(w) = window else {
        return match tolerance {
            Some(l) => Err(sec.err_at(&l.key, l.line, "needs continuation_window")),
            None => Ok(None),
        };
    };
    sec.check(
        &w,
        w.v.is_finite() && w.v > 0.0,
        "must be a time, finite and > 0",
    )?;
    if let Some(l) = &tolerance {
        sec.check(l, l.v > 0.0 && l.v < 1.0, "must lie in (0, 1)")?;
    }
    if !imposed {
        return Err(sec.err_at(
            &w.key,
            w.line,
            "a steady solve needs a [[thermal.imposed]] group or a [[wall]] with a temperature: without one the steady problem is singular (the heat has nowhere to go and the temperatures are fixed only up to a constant)",
        ));
    }
    Ok(Some(ContinuationSettings {
        window: w.v,
        tolerance: tolerance.map_or(0.02, |l| l.v),
    }))
}

/// `conductance`: a keyword of the thermal crate's conductance table,
/// refused (with the model's reason) in a dimension the model does not hold in.
fn conductance(
    sec: &Section,
    t: &Thermal,
    two_d: bool,
) -> Result<Option<ConductanceKind>, SceneError> {
    let Some(l) = sec.get(field!(t, conductance)) else {
        return Ok(None);
    };
    let kind = ConductanceKind::from_keyword(&l.v).map_err(|_| {
        let list = ConductanceKind::KEYWORDS
            .iter()
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(", ");
        sec.err_at(
            &l.key,
            l.line,
            format!("must be one of {list}, got \"{}\"", l.v),
        )
    })?;
    kind.check_dimension(if two_d { 2 } else { 3 })
        .map_err(|e| sec.err_at(&l.key, l.line, e.to_string()))?;
    Ok(Some(kind))
}

/// The linear solver of the implicit integrators.
fn solver(
    sec: &Section,
    t: &Thermal,
    integrator: IntegratorKind,
) -> Result<LinearSolverSettings, SceneError> {
    let mut solver = LinearSolverSettings::default();
    if let Some(l) = sec.get(field!(t, solver)) {
        if integrator == IntegratorKind::ExplicitEuler {
            return Err(sec.err_at(
                &l.key,
                l.line,
                "is only used by the implicit integrators (backward_euler, crank_nicolson), not by integrator = \"explicit_euler\"",
            ));
        }
        solver.kind = l.v.value.into();
    }
    if let Some(l) = sec.get(field!(t, tolerance)) {
        sec.check(&l, l.v > 0.0 && l.v < 1.0, "must lie in (0, 1)")?;
        solver.tolerance = l.v;
    }
    if let Some(l) = sec.get(field!(t, preconditioner)) {
        let degree = l.v.strip_prefix("chebyshev").map(|d| {
            if d.is_empty() {
                Ok(8)
            } else {
                d.parse::<usize>()
            }
        });
        solver.preconditioner = match (l.v.as_str(), degree) {
            ("jacobi", _) => Preconditioner::Jacobi,
            ("multigrid", _) => Preconditioner::Multigrid,
            (_, Some(Ok(degree))) if (1..=grit_thermal::MAX_CHEBYSHEV_DEGREE).contains(&degree) => {
                Preconditioner::Chebyshev { degree }
            }
            _ => {
                return Err(sec.err_at(
                    &l.key,
                    l.line,
                    format!(
                        "must be \"jacobi\", \"multigrid\", \"chebyshev\" or \"chebyshevM\" with M in 1..={}, got \"{}\"",
                        grit_thermal::MAX_CHEBYSHEV_DEGREE,
                        l.v
                    ),
                ));
            }
        };
    }
    Ok(solver)
}

/// The `[[thermal.material]]` entry of each mechanical material (by its
/// `material` key), None where it has none: for errors found later.
pub(crate) fn material_infos(p: &Parsed, materials: &[String]) -> Vec<Option<SectionInfo>> {
    let tables = p
        .file
        .thermal
        .as_ref()
        .map_or(&[][..], |t| &t.0.material.0[..]);
    let mut out = vec![None; materials.len()];
    for (m, t) in Section::entries(&p.cx, &p.index, "thermal.material")
        .iter()
        .zip(tables)
    {
        if let Some(name) = m.get(field!(t, material))
            && let Some(k) = materials.iter().position(|n| *n == name.v)
            && out[k].is_none()
        {
            out[k] = Some(m.info.clone());
        }
    }
    out
}

/// One `[[thermal.material]]` per mechanical material, in its order, and the
/// expansion coefficient β of each.
fn materials(
    p: &Parsed,
    sec: &Section,
    names: &Names,
    initial_temperature: f64,
    derived_conductivity: &[Option<String>],
) -> Result<(Vec<ThermalMaterial>, Vec<f64>), SceneError> {
    let tables = p
        .file
        .thermal
        .as_ref()
        .map_or(&[][..], |t| &t.0.material.0[..]);
    let mut out: Vec<Option<(ThermalMaterial, f64, usize)>> = vec![None; names.materials.len()];
    for (m, t) in Section::entries(&p.cx, &p.index, "thermal.material")
        .iter()
        .zip(tables)
    {
        let name = m.need(field!(t, material))?;
        let index = resolve(m, &name, "material", &names.materials())?;
        if let Some((_, _, line)) = &out[index] {
            return Err(m.err_at(
                &name.key,
                name.line,
                format!(
                    "material \"{}\" already has thermal properties at line {line}",
                    name.v
                ),
            ));
        }
        let given = positive(m, m.get(field!(t, conductivity)))?;
        let conductivity = match (&derived_conductivity[index], given) {
            (Some(solid), Some(l)) => {
                return Err(m.err_at(
                    &l.key,
                    l.line,
                    format!(
                        "is derived from solid \"{solid}\"'s bulk.conductivity: give one of the two"
                    ),
                ));
            }
            // set once the particles are made
            (Some(_), None) => 1.0,
            (None, given) => m.req("conductivity", given)?.v,
        };
        let specific_heat = m
            .req(
                "specific_heat",
                positive(m, m.get(field!(t, specific_heat)))?,
            )?
            .v;
        let expansion = match m.get(field!(t, expansion)) {
            Some(l) => {
                m.check(&l, l.v >= 0.0 && l.v.is_finite(), "must be finite and ≥ 0")?;
                l.v
            }
            None => 0.0,
        };
        let slope = |l: Option<Loc<f64>>| -> Result<Option<f64>, SceneError> {
            match l {
                Some(l) => {
                    m.check(&l, l.v.is_finite(), "must be finite")?;
                    Ok(Some(l.v))
                }
                None => Ok(None),
            }
        };
        let ks = slope(m.get(field!(t, conductivity_slope)))?;
        let cs = slope(m.get(field!(t, specific_heat_slope)))?;
        let reference = temperature(m, m.get(field!(t, reference_temperature)))?;
        let temperature_dependence = if ks.is_some() || cs.is_some() {
            let d = TemperatureDependence {
                reference_temperature: reference.map_or(initial_temperature, |l| l.v),
                conductivity_slope: ks.unwrap_or(0.0),
                heat_capacity_slope: cs.unwrap_or(0.0),
            };
            let at_start = |s: f64| 1.0 + s * (initial_temperature - d.reference_temperature);
            for (key, s) in [
                ("conductivity_slope", d.conductivity_slope),
                ("specific_heat_slope", d.heat_capacity_slope),
            ] {
                if at_start(s) <= 0.0 {
                    return Err(m.err(
                        key,
                        format!(
                            "gives a property ≤ 0 at the initial temperature {} K",
                            num(initial_temperature)
                        ),
                    ));
                }
            }
            Some(d)
        } else {
            if let Some(r) = reference {
                return Err(m.err_at(
                    &r.key,
                    r.line,
                    "is only used with conductivity_slope or specific_heat_slope",
                ));
            }
            None
        };
        out[index] = Some((
            ThermalMaterial {
                conductivity,
                specific_heat: Some(specific_heat),
                temperature_dependence,
            },
            expansion,
            m.line(),
        ));
    }
    if let Some(i) = out.iter().position(Option::is_none) {
        return Err(sec.err_at(
            "material",
            sec.line(),
            format!(
                "material \"{}\" has no [[thermal.material]] entry (conductivity, specific_heat): every material needs one in a coupled scene",
                names.materials[i]
            ),
        ));
    }
    Ok(out.into_iter().flatten().map(|(m, b, _)| (m, b)).unzip())
}

/// The group and the value of one entry of a `[[thermal.imposed]]` or `[[thermal.flux]]`.
type Entry = (Option<Loc<String>>, Option<Loc<f64>>, &'static str);

/// Imposed temperatures or fluxes on groups (`[[thermal.{key}]]`), each group once.
fn group_values(
    p: &Parsed,
    key: &str,
    names: &Names,
    read: impl Fn(&Section, usize) -> Result<Entry, SceneError>,
) -> Result<Vec<GroupValue>, SceneError> {
    let mut out: Vec<(GroupValue, usize)> = Vec::new();
    for (i, s) in Section::entries(&p.cx, &p.index, &format!("thermal.{key}"))
        .iter()
        .enumerate()
    {
        let (name, value, value_key) = read(s, i)?;
        let name = s.req("group", name)?;
        let group = resolve(s, &name, "group", &names.groups())?;
        if let Some((_, line)) = out.iter().find(|(g, _)| g.group == group) {
            return Err(s.err_at(
                &name.key,
                name.line,
                format!(
                    "group \"{}\" is already in [[thermal.{key}]] at line {line}",
                    name.v
                ),
            ));
        }
        let value = s.req(value_key, value)?.v;
        out.push((
            GroupValue {
                name: name.v,
                group,
                value,
                region: None,
            },
            s.line(),
        ));
    }
    Ok(out.into_iter().map(|(g, _)| g).collect())
}

/// The monitored sets: solid names, else group names.
fn monitor(sec: &Section, t: &Thermal, names: &Names) -> Result<Vec<Monitor>, SceneError> {
    let mut monitor: Vec<Monitor> = Vec::new();
    let Some(list) = sec.list(field!(t, monitor)) else {
        return Ok(monitor);
    };
    for (i, name) in list.v.iter().enumerate() {
        let (in_solids, in_groups) = (
            names.solids.iter().position(|s| s == name),
            names.groups.iter().position(|g| g == name),
        );
        let at = |message: String| sec.err_at(&list.elem_key(i), list.elem_line(i), message);
        let selection = match (in_solids, in_groups) {
            (Some(_), Some(_)) => {
                return Err(at(format!(
                    "\"{name}\" names both a solid and a group: rename one"
                )));
            }
            (Some(s), None) => ParticleSelection::Solid(s),
            (None, Some(g)) => ParticleSelection::Group(g),
            (None, None) => return Err(at(format!("\"{name}\" is neither a solid nor a group"))),
        };
        if monitor.iter().any(|m| &m.name == name) {
            return Err(at(format!("\"{name}\" is listed twice")));
        }
        monitor.push(Monitor {
            name: name.clone(),
            selection,
        });
    }
    Ok(monitor)
}

/// Reads `[coupling]`; refused without `[thermal]`.
pub(crate) fn coupling(
    p: &Parsed,
    has_thermal: bool,
) -> Result<Option<CouplingSettings>, SceneError> {
    let (Some(sec), Some(t)) = (Section::at(&p.cx, &p.index, "coupling"), &p.file.coupling) else {
        return Ok(has_thermal.then_some(CouplingSettings {
            scheme: Scheme::Sequential,
            step: CommunicationStep::Ratio(DEFAULT_RATIO),
            pair_capacity: None,
        }));
    };
    let t = &t.0;
    if !has_thermal {
        return Err(sec.err_at(
            "coupling",
            sec.line(),
            "[coupling] needs a [thermal] section: a scene without one runs the mechanics alone",
        ));
    }
    let scheme = sec
        .get(field!(t, scheme))
        .map_or(Scheme::Sequential, |l| l.v.value.into());
    let step = match (sec.get(field!(t, ratio)), sec.get(field!(t, step))) {
        (Some(_), Some(s)) => {
            return Err(sec.err_at(&s.key, s.line, "give ratio or step, not both"));
        }
        (Some(r), None) => {
            if r.v == 0 {
                return Err(sec.err_at(&r.key, r.line, "must be ≥ 1, got 0"));
            }
            CommunicationStep::Ratio(r.v)
        }
        (None, Some(s)) => {
            sec.check(&s, s.v > 0.0 && s.v.is_finite(), "must be finite and > 0")?;
            CommunicationStep::Step(s.v, s.line)
        }
        (None, None) => CommunicationStep::Ratio(DEFAULT_RATIO),
    };
    let pair_capacity = match sec.get(field!(t, pair_capacity)) {
        Some(l) if l.v == 0 => return Err(sec.err_at(&l.key, l.line, "must be ≥ 1, got 0")),
        Some(l) if l.v > u32::MAX as u64 / 8 => {
            return Err(sec.err_at(
                &l.key,
                l.line,
                format!("must be ≤ {}, got {}", u32::MAX / 8, l.v),
            ));
        }
        other => other.map(|l| l.v as usize),
    };
    Ok(Some(CouplingSettings {
        scheme,
        step,
        pair_capacity,
    }))
}
