//! The `[thermal]` and `[coupling]` sections (docs/scenes.md): what turns a
//! mechanics-only scene into a coupled one.

use grit_coupling::Scheme;
use grit_thermal::{
    ConductanceKind, IntegratorKind, LinearSolverKind, LinearSolverSettings, Preconditioner,
    TemperatureDependence, ThermalMaterial,
};
use toml_edit::Table;

use super::error::{SceneError, num};
use super::reader::{Cx, Loc, Section};
use super::schema::{array_sections, peek_str, section};
use super::validate::resolve;

pub(crate) const THERMAL_KEYS: &[&str] = &[
    "initial_temperature",
    "integrator",
    "solver",
    "tolerance",
    "preconditioner",
    "conductance",
    "monitor",
    "profile_axis",
    "profile_bins",
    "material",
    "imposed",
    "flux",
    "solid",
];
pub(crate) const THERMAL_MATERIAL_KEYS: &[&str] = &[
    "material",
    "conductivity",
    "specific_heat",
    "expansion",
    "reference_temperature",
    "conductivity_slope",
    "specific_heat_slope",
];
pub(crate) const IMPOSED_KEYS: &[&str] = &["group", "temperature"];
pub(crate) const FLUX_KEYS: &[&str] = &["group", "power"];
pub(crate) const THERMAL_SOLID_KEYS: &[&str] = &["solid", "softening_temperature"];
pub(crate) const COUPLING_KEYS: &[&str] = &["scheme", "ratio", "step", "pair_capacity"];

/// Default communication step, in mechanical steps.
pub(crate) const DEFAULT_RATIO: u64 = 10;
/// Default initial temperature (K).
pub(crate) const DEFAULT_TEMPERATURE: f64 = 293.15;
/// Most bins of a temperature profile.
pub(crate) const MAX_PROFILE_BINS: u64 = 10_000;

/// A named set of particles: every particle of a solid, or of a group.
#[derive(Debug, Clone, PartialEq)]
pub enum ParticleSelection {
    Solid(usize),
    Group(usize),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Monitor {
    pub name: String,
    pub selection: ParticleSelection,
}

/// A group held at a temperature, or heated by a power.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupValue {
    pub name: String,
    pub group: usize,
    pub value: f64,
}

/// The thermal part of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalScene {
    pub initial_temperature: f64,
    /// Per mechanical material, in its order.
    pub materials: Vec<ThermalMaterial>,
    /// β per mechanical material (1/K), 0 = none.
    pub expansion: Vec<f64>,
    /// T_soft per solid (K), or None.
    pub softening: Vec<Option<f64>>,
    pub imposed: Vec<GroupValue>,
    pub flux: Vec<GroupValue>,
    pub integrator: IntegratorKind,
    pub solver: LinearSolverSettings,
    pub monitor: Vec<Monitor>,
    /// (axis, bins) of the temperature profile written per frame.
    pub profile: Option<(usize, usize)>,
    /// The conductance model; None: the dimension's default.
    pub conductance: Option<ConductanceKind>,
}

impl ThermalScene {
    /// Whether temperatures act on the mechanics (expansion or softening).
    pub fn two_way(&self) -> bool {
        self.expansion.iter().any(|&b| b != 0.0) || self.softening.iter().any(Option::is_some)
    }
}

/// The communication step: a ratio n of mechanical steps, or an absolute step
/// turned into one when Δt is known.
#[derive(Debug, Clone, PartialEq)]
pub enum CommunicationStep {
    Ratio(u64),
    /// (h, line of the key) — resolved against Δt at run time.
    Step(f64, usize),
}

#[derive(Debug, Clone, PartialEq)]
pub struct CouplingSettings {
    pub scheme: Scheme,
    pub step: CommunicationStep,
    /// Capacity of the pair list; None: the units' default.
    pub pair_capacity: Option<usize>,
}

/// Reads one checked number of a section.
type NumberReader<'r> = &'r dyn Fn(&Section, &str) -> Result<Option<Loc<f64>>, SceneError>;

/// Names the thermal section resolves against.
pub(crate) struct Names<'n> {
    pub materials: &'n [&'n str],
    pub groups: &'n [&'n str],
    pub solids: &'n [&'n str],
    pub two_d: bool,
}

fn positive(sec: &Section, key: &str) -> Result<Option<Loc<f64>>, SceneError> {
    let v = sec.f64(key)?;
    if let Some(l) = &v {
        sec.check(l, l.v > 0.0 && l.v.is_finite(), "must be finite and > 0")?;
    }
    Ok(v)
}

fn temperature(sec: &Section, key: &str) -> Result<Option<Loc<f64>>, SceneError> {
    let v = sec.f64(key)?;
    if let Some(l) = &v {
        sec.check(
            l,
            l.v > 0.0 && l.v.is_finite(),
            "must be an absolute temperature in K, finite and > 0",
        )?;
    }
    Ok(v)
}

fn axis(sec: &Section, key: &str, two_d: bool) -> Result<Option<usize>, SceneError> {
    let Some(a) = sec.choice(key, &["x", "y", "z"])? else {
        return Ok(None);
    };
    if two_d && a.v == "y" {
        return Err(sec.err_at(
            &a.key,
            a.line,
            "a 2D scene lies in the x–z plane: axis must be \"x\" or \"z\"",
        ));
    }
    Ok(Some(super::schema::axis_index(&a.v)))
}

/// `conductance`: a keyword of the conductance table, refused (with the
/// model's reason) in a dimension the model does not hold in.
fn conductance(sec: &Section, two_d: bool) -> Result<Option<ConductanceKind>, SceneError> {
    let Some(l) = sec.choice("conductance", ConductanceKind::KEYWORDS)? else {
        return Ok(None);
    };
    let kind = ConductanceKind::from_keyword(&l.v)
        .map_err(|e| sec.err_at(&l.key, l.line, e.to_string()))?;
    kind.check_dimension(if two_d { 2 } else { 3 })
        .map_err(|e| sec.err_at(&l.key, l.line, e.to_string()))?;
    Ok(Some(kind))
}

/// Reads `[thermal]` and its arrays, resolving names against `names`.
pub(crate) fn thermal(
    cx: &Cx,
    root: &Table,
    names: &Names,
) -> Result<Option<ThermalScene>, SceneError> {
    let Some(sec) = section(cx, root, "thermal", THERMAL_KEYS)? else {
        return Ok(None);
    };
    let initial_temperature =
        temperature(&sec, "initial_temperature")?.map_or(DEFAULT_TEMPERATURE, |l| l.v);
    let integrator = match sec.choice(
        "integrator",
        &["explicit_euler", "backward_euler", "crank_nicolson"],
    )? {
        Some(l) if l.v == "explicit_euler" => IntegratorKind::ExplicitEuler,
        Some(l) if l.v == "crank_nicolson" => IntegratorKind::CrankNicolson,
        _ => IntegratorKind::BackwardEuler,
    };
    let mut solver = LinearSolverSettings::default();
    if let Some(l) = sec.choice("solver", &["auto", "direct", "iterative"])? {
        if integrator == IntegratorKind::ExplicitEuler {
            return Err(sec.err_at(
                &l.key,
                l.line,
                "is only used by the implicit integrators (backward_euler, crank_nicolson), not by integrator = \"explicit_euler\"",
            ));
        }
        solver.kind = match l.v.as_str() {
            "direct" => LinearSolverKind::Direct,
            "iterative" => LinearSolverKind::Iterative,
            _ => LinearSolverKind::Auto,
        };
    }
    if let Some(l) = sec.f64("tolerance")? {
        sec.check(&l, l.v > 0.0 && l.v < 1.0, "must lie in (0, 1)")?;
        solver.tolerance = l.v;
    }
    if let Some(l) = sec.string("preconditioner")? {
        solver.preconditioner = match l.v.as_str() {
            "jacobi" => Preconditioner::Jacobi,
            s => match s.strip_prefix("chebyshev").map(|d| {
                if d.is_empty() {
                    Ok(8)
                } else {
                    d.parse::<usize>()
                }
            }) {
                Some(Ok(degree)) if (1..=grit_thermal::MAX_CHEBYSHEV_DEGREE).contains(&degree) => {
                    Preconditioner::Chebyshev { degree }
                }
                _ => {
                    return Err(sec.err_at(
                        &l.key,
                        l.line,
                        format!(
                            "must be \"jacobi\", \"chebyshev\" or \"chebyshevM\" with M in 1..={}, got \"{}\"",
                            grit_thermal::MAX_CHEBYSHEV_DEGREE,
                            l.v
                        ),
                    ));
                }
            },
        };
    }

    // materials: one entry per mechanical material
    let thermal_table = root.get("thermal").and_then(|i| i.as_table());
    let empty = Table::new();
    let inner = thermal_table.unwrap_or(&empty);
    let mut materials: Vec<Option<(ThermalMaterial, f64, usize)>> =
        vec![None; names.materials.len()];
    for (_, m) in array_sections(
        cx,
        inner,
        "material",
        THERMAL_MATERIAL_KEYS,
        |t, i| match peek_str(t, "material") {
            Some(n) => format!("thermal.material \"{n}\""),
            None => format!("[[thermal.material]] #{}", i + 1),
        },
    )? {
        let name = m.req("material", m.string("material")?)?;
        let index = resolve(&m, &name, "material", names.materials)?;
        if let Some((_, _, line)) = &materials[index] {
            return Err(m.err_at(
                &name.key,
                name.line,
                format!(
                    "material \"{}\" already has thermal properties at line {line}",
                    name.v
                ),
            ));
        }
        let conductivity = m.req("conductivity", positive(&m, "conductivity")?)?.v;
        let specific_heat = m.req("specific_heat", positive(&m, "specific_heat")?)?.v;
        let expansion = match m.f64("expansion")? {
            Some(l) => {
                m.check(&l, l.v >= 0.0 && l.v.is_finite(), "must be finite and ≥ 0")?;
                l.v
            }
            None => 0.0,
        };
        let slope = |key: &str| -> Result<Option<f64>, SceneError> {
            match m.f64(key)? {
                Some(l) => {
                    m.check(&l, l.v.is_finite(), "must be finite")?;
                    Ok(Some(l.v))
                }
                None => Ok(None),
            }
        };
        let (ks, cs) = (slope("conductivity_slope")?, slope("specific_heat_slope")?);
        let reference = temperature(&m, "reference_temperature")?;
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
        materials[index] = Some((
            ThermalMaterial {
                conductivity,
                specific_heat: Some(specific_heat),
                temperature_dependence,
            },
            expansion,
            m.line(),
        ));
    }
    if let Some(i) = materials.iter().position(Option::is_none) {
        return Err(sec.err_at(
            "material",
            sec.line(),
            format!(
                "material \"{}\" has no [[thermal.material]] entry (conductivity, specific_heat): every material needs one in a coupled scene",
                names.materials[i]
            ),
        ));
    }
    let (materials, expansion): (Vec<ThermalMaterial>, Vec<f64>) = materials
        .into_iter()
        .flatten()
        .map(|(m, b, _)| (m, b))
        .unzip();

    // imposed temperatures and fluxes on groups
    let group_values = |key: &str,
                        allowed: &[&str],
                        value_key: &str,
                        check: NumberReader|
     -> Result<Vec<GroupValue>, SceneError> {
        let mut out: Vec<(GroupValue, usize)> = Vec::new();
        for (_, s) in array_sections(cx, inner, key, allowed, |t, i| match peek_str(t, "group") {
            Some(n) => format!("thermal.{key} \"{n}\""),
            None => format!("[[thermal.{key}]] #{}", i + 1),
        })? {
            let name = s.req("group", s.string("group")?)?;
            let group = resolve(&s, &name, "group", names.groups)?;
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
            let value = s.req(value_key, check(&s, value_key)?)?.v;
            out.push((
                GroupValue {
                    name: name.v,
                    group,
                    value,
                },
                s.line(),
            ));
        }
        Ok(out.into_iter().map(|(g, _)| g).collect())
    };
    let imposed = group_values("imposed", IMPOSED_KEYS, "temperature", &temperature)?;
    let finite = |s: &Section, key: &str| -> Result<Option<Loc<f64>>, SceneError> {
        let v = s.f64(key)?;
        if let Some(l) = &v {
            s.check(l, l.v.is_finite(), "must be finite")?;
        }
        Ok(v)
    };
    let flux = group_values("flux", FLUX_KEYS, "power", &finite)?;

    // softening of solids
    let mut softening = vec![None; names.solids.len()];
    for (_, s) in array_sections(
        cx,
        inner,
        "solid",
        THERMAL_SOLID_KEYS,
        |t, i| match peek_str(t, "solid") {
            Some(n) => format!("thermal.solid \"{n}\""),
            None => format!("[[thermal.solid]] #{}", i + 1),
        },
    )? {
        let name = s.req("solid", s.string("solid")?)?;
        let index = resolve(&s, &name, "solid", names.solids)?;
        let t = s.req(
            "softening_temperature",
            temperature(&s, "softening_temperature")?,
        )?;
        if t.v <= initial_temperature {
            return Err(s.err_at(
                &t.key,
                t.line,
                format!(
                    "must be above initial_temperature = {} K (joints are at full strength there), got {}",
                    num(initial_temperature),
                    num(t.v)
                ),
            ));
        }
        if softening[index].is_some() {
            return Err(s.err_at(
                &name.key,
                name.line,
                format!("solid \"{}\" is listed twice", name.v),
            ));
        }
        softening[index] = Some(t.v);
    }

    // monitored sets: solid names, else group names
    let mut monitor = Vec::new();
    if let Some(list) = sec.string_list("monitor")? {
        for (i, name) in list.v.iter().enumerate() {
            let (in_solids, in_groups) = (
                names.solids.iter().position(|s| s == name),
                names.groups.iter().position(|g| g == name),
            );
            let selection = match (in_solids, in_groups) {
                (Some(_), Some(_)) => {
                    return Err(sec.err_at(
                        &list.elem_key(i),
                        list.elem_line(i),
                        format!("\"{name}\" names both a solid and a group: rename one"),
                    ));
                }
                (Some(s), None) => ParticleSelection::Solid(s),
                (None, Some(g)) => ParticleSelection::Group(g),
                (None, None) => {
                    return Err(sec.err_at(
                        &list.elem_key(i),
                        list.elem_line(i),
                        format!("\"{name}\" is neither a solid nor a group"),
                    ));
                }
            };
            if monitor.iter().any(|m: &Monitor| &m.name == name) {
                return Err(sec.err_at(
                    &list.elem_key(i),
                    list.elem_line(i),
                    format!("\"{name}\" is listed twice"),
                ));
            }
            monitor.push(Monitor {
                name: name.clone(),
                selection,
            });
        }
    }

    let profile_axis = axis(&sec, "profile_axis", names.two_d)?;
    let bins = sec.int("profile_bins")?;
    let profile = match (profile_axis, bins) {
        (Some(a), Some(b)) => {
            if b.v == 0 || b.v > MAX_PROFILE_BINS {
                return Err(sec.err_at(
                    &b.key,
                    b.line,
                    format!("must lie in 1..={MAX_PROFILE_BINS}, got {}", b.v),
                ));
            }
            Some((a, b.v as usize))
        }
        (Some(_), None) => return Err(sec.missing("profile_bins")),
        (None, Some(_)) => return Err(sec.missing("profile_axis")),
        (None, None) => None,
    };

    Ok(Some(ThermalScene {
        initial_temperature,
        materials,
        expansion,
        softening,
        imposed,
        flux,
        integrator,
        solver,
        monitor,
        profile,
        conductance: conductance(&sec, names.two_d)?,
    }))
}

/// Reads `[coupling]`; refused without `[thermal]`.
pub(crate) fn coupling(
    cx: &Cx,
    root: &Table,
    has_thermal: bool,
) -> Result<Option<CouplingSettings>, SceneError> {
    let Some(sec) = section(cx, root, "coupling", COUPLING_KEYS)? else {
        return Ok(has_thermal.then_some(CouplingSettings {
            scheme: Scheme::Sequential,
            step: CommunicationStep::Ratio(DEFAULT_RATIO),
            pair_capacity: None,
        }));
    };
    if !has_thermal {
        return Err(sec.err_at(
            "coupling",
            sec.line(),
            "[coupling] needs a [thermal] section: a scene without one runs the mechanics alone",
        ));
    }
    let scheme = match sec.choice("scheme", &["sequential", "parallel"])? {
        Some(l) if l.v == "parallel" => Scheme::Parallel,
        _ => Scheme::Sequential,
    };
    let ratio = sec.int("ratio")?;
    let step = sec.f64("step")?;
    let step = match (ratio, step) {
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
    let pair_capacity = match sec.int("pair_capacity")? {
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
