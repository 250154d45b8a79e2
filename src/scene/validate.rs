//! From the document to a checked `MechanicalSetup`: names resolved,
//! dimension rules, particles generated, overlaps refused.

use std::path::Path;

use grit_mechanical::MechanicalSetup;
use grit_mechanical::setup::{
    Dimension, GroupSpec, InteractionSpec, MaterialSpec, Motion, ParticleSpec, SolidSpec, TimeStep,
};
use toml_edit::Document;

use super::clusters;
use super::dense::{self, Relaxation};
use super::error::{SceneError, num};
use super::generate::{self, MAX_PARTICLES, PackingMethod, PackingSpec, Periodicity, Target};
use super::locate::{BlockInfo, BlockKind, SceneSource};
use super::reader::{Cx, Lines, Loc, LocList, Section, closest};
use super::schema::*;
use super::thermal::{self, CommunicationStep, Names};
use super::{Friction, OutputSettings, Scene, StopConditions, Units};

const AXES: [&str; 3] = ["x", "y", "z"];

/// Relative overlap (of the smaller radius) above which two particles are refused.
pub(crate) const OVERLAP_TOLERANCE: f64 = 1e-6;

/// Centres and radii of the particles of one block.
type Placed = (Vec<[f64; 3]>, Vec<f64>);

fn syntax_error(cx: &Cx, text: &str, e: toml_edit::TomlError) -> SceneError {
    let line = cx.line_of(e.span(), 1);
    let mut message = format!("TOML syntax error: {}", e.message().trim());
    if let Some(s) = e.span()
        && s.end > s.start
        && s.end - s.start <= 60
        && let Some(snippet) = text.get(s.clone())
    {
        message.push_str(&format!(" (`{}`)", snippet.trim()));
    }
    cx.err(line, "", "", message)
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

/// Resolves a pair of material names (a `materials` key), smaller index first.
pub(crate) fn resolve_pair(
    sec: &Section,
    names: &LocList<String>,
    materials: &[&str],
) -> Result<(usize, usize), SceneError> {
    let mut ids = [0usize; 2];
    for (e, id) in ids.iter_mut().enumerate() {
        let loc = Loc {
            v: names.v[e].clone(),
            line: names.elem_line(e),
            key: names.elem_key(e),
        };
        *id = resolve(sec, &loc, "material", materials)?;
    }
    Ok((ids[0].min(ids[1]), ids[0].max(ids[1])))
}

fn unique(kind: &str, names: &[(&Section, &Loc<String>)]) -> Result<(), SceneError> {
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

pub(crate) fn build(text: &str, file: &str) -> Result<Scene, SceneError> {
    let cx = Cx {
        file: file.to_string(),
        lines: Lines::new(text),
    };
    let doc = Document::parse(text).map_err(|e| syntax_error(&cx, text, e))?;
    let root = doc.as_table();
    let top = Section::new(&cx, root, "", 1, TOP_KEYS)?;
    let missing_section = |name: &str, what: &str| {
        cx.err(
            1,
            "",
            name,
            format!("required section [{name}] is missing ({what})"),
        )
    };

    // ---- title, units
    let title = match top.string("title")? {
        Some(t) => t.v,
        None => Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let units_sec = section(&cx, root, "units", UNITS_KEYS)?;
    let units = match &units_sec {
        None => Units::default(),
        Some(sec) => {
            let label = |key: &str| -> Result<Option<String>, SceneError> {
                match sec.string(key)? {
                    Some(l) if l.v.trim().is_empty() => Err(sec.err(key, "must not be empty")),
                    other => Ok(other.map(|l| l.v)),
                }
            };
            let length = label("length")?.unwrap_or_else(|| "m".into());
            let mass = label("mass")?.unwrap_or_else(|| "kg".into());
            let time = label("time")?.unwrap_or_else(|| "s".into());
            let mut u = Units::derived(&length, &mass, &time);
            if let Some(f) = label("force")? {
                u.force = f;
            }
            if let Some(e) = label("energy")? {
                u.energy = e;
            }
            if let Some(v) = label("velocity")? {
                u.velocity = v;
            }
            u
        }
    };

    // ---- domain
    let dom = section(&cx, root, "domain", DOMAIN_KEYS)?
        .ok_or_else(|| missing_section("domain", "dimension = 2 or 3"))?;
    let dimension = dom.req("dimension", dom.int("dimension")?)?;
    let two_d = match dimension.v {
        2 => true,
        3 => false,
        d => return Err(dom.err("dimension", format!("must be 2 or 3, got {d}"))),
    };
    let mut periodic = [false; 3];
    if let Some(list) = dom.string_list("periodic")? {
        for (i, s) in list.v.iter().enumerate() {
            let Some(a) = AXES.iter().position(|x| x == s) else {
                return Err(dom.err_at(
                    &list.elem_key(i),
                    list.elem_line(i),
                    format!("must be one of \"x\", \"y\", \"z\", got \"{s}\""),
                ));
            };
            if periodic[a] {
                return Err(dom.err_at(
                    &list.elem_key(i),
                    list.elem_line(i),
                    format!("axis \"{s}\" is listed twice"),
                ));
            }
            if two_d && a == 1 {
                return Err(dom.err_at(
                    &list.elem_key(i),
                    list.elem_line(i),
                    "a 2D scene (x–z plane) cannot be periodic along y",
                ));
            }
            periodic[a] = true;
        }
    }
    let lower = dom.vec3("lower")?;
    let upper = dom.vec3("upper")?;
    let any_periodic = periodic.iter().any(|&p| p);
    if any_periodic {
        let lo = dom.req("lower", lower.clone())?;
        let hi = dom.req("upper", upper.clone())?;
        for a in 0..3 {
            if periodic[a] && hi.v[a] <= lo.v[a] {
                return Err(dom.err_at(
                    &format!("upper[{a}]"),
                    hi.line,
                    format!(
                        "must be > lower[{a}] = {} on periodic axis {}, got {}",
                        num(lo.v[a]),
                        AXES[a],
                        num(hi.v[a])
                    ),
                ));
            }
        }
    }
    let box_lower = lower.as_ref().map_or([0.0; 3], |l| l.v);
    let box_upper = upper.as_ref().map_or([0.0; 3], |l| l.v);
    let gravity = dom.vec3("gravity")?;
    if two_d
        && let Some(g) = &gravity
        && g.v[1] != 0.0
    {
        return Err(dom.err_at(
            "gravity[1]",
            g.line,
            format!(
                "a 2D scene lies in the x–z plane: y must be 0, got {}",
                num(g.v[1])
            ),
        ));
    }
    let gravity = gravity.map_or([0.0; 3], |g| g.v);
    let per = if any_periodic {
        Periodicity {
            periodic,
            lower: box_lower,
            upper: box_upper,
        }
    } else {
        Periodicity::none()
    };

    // ---- time
    let time = section(&cx, root, "time", TIME_KEYS)?
        .ok_or_else(|| missing_section("time", "step_fraction or step"))?;
    let fraction = time.f64("step_fraction")?;
    let step = time.f64("step")?;
    let impact_speed = match time.f64("impact_speed")? {
        Some(v) => {
            time.check(&v, v.v > 0.0, "must be > 0")?;
            Some(v.v)
        }
        None => None,
    };
    let time_step = match (fraction, step) {
        (Some(_), Some(s)) => {
            return Err(time.err_at(&s.key, s.line, "give step_fraction or step, not both"));
        }
        (None, None) => {
            return Err(time.err_at(
                "step_fraction",
                time.line(),
                "required key is missing: give step_fraction (a fraction of the critical step) or step",
            ));
        }
        (Some(f), None) => {
            time.check(&f, f.v > 0.0 && f.v <= 1.0, "must be in (0, 1]")?;
            TimeStep::Fraction(f.v)
        }
        (None, Some(s)) => {
            time.check(&s, s.v > 0.0, "must be > 0")?;
            TimeStep::Absolute(s.v)
        }
    };

    // ---- neighbour
    let neighbour = section(&cx, root, "neighbour", NEIGHBOUR_KEYS)?;
    let skin_fraction = match &neighbour {
        Some(sec) => match sec.f64("skin")? {
            Some(s) => {
                sec.check(&s, s.v > 0.0, "must be > 0")?;
                s.v
            }
            None => DEFAULT_SKIN,
        },
        None => DEFAULT_SKIN,
    };

    // ---- stop (names resolved below)
    let stop_sec = section(&cx, root, "stop", STOP_KEYS)?
        .ok_or_else(|| missing_section("stop", "end_time, steps, broken_bonds or detached"))?;
    let end_time = stop_sec.f64("end_time")?;
    if let Some(t) = &end_time {
        stop_sec.check(t, t.v > 0.0, "must be > 0")?;
    }
    let steps = stop_sec.int("steps")?;
    let broken_bonds = stop_sec.int("broken_bonds")?;
    for l in [&steps, &broken_bonds].into_iter().flatten() {
        if l.v == 0 {
            return Err(stop_sec.err_at(&l.key, l.line, "must be ≥ 1, got 0"));
        }
    }
    let detached = match stop_sec.sub("detached", DETACHED_KEYS)? {
        Some(d) => {
            let solid = d.req("solid", d.string("solid")?)?;
            let count = d.req("count", d.int("count")?)?;
            if count.v == 0 {
                return Err(d.err_at(&count.key, count.line, "must be ≥ 1, got 0"));
            }
            Some((d, solid, count.v))
        }
        None => None,
    };
    if end_time.is_none() && steps.is_none() && broken_bonds.is_none() && detached.is_none() {
        return Err(stop_sec.err_at(
            "end_time",
            stop_sec.line(),
            "no stop condition: give at least one of end_time, steps, broken_bonds, detached",
        ));
    }

    // ---- output
    let out_sec = section(&cx, root, "output", OUTPUT_KEYS)?;
    let mut output = OutputSettings {
        every: DEFAULT_EVERY,
        file: None,
        friction: None,
    };
    if let Some(sec) = &out_sec {
        if let Some(e) = sec.int("every")? {
            if e.v == 0 {
                return Err(sec.err_at(&e.key, e.line, "must be ≥ 1, got 0"));
            }
            output.every = e.v;
        }
        if let Some(f) = sec.string("file")? {
            if f.v.trim().is_empty() {
                return Err(sec.err_at(&f.key, f.line, "must not be empty"));
            }
            let folder = Path::new(file).parent().unwrap_or(Path::new(""));
            output.file = Some(folder.join(&f.v));
        }
    }

    // ---- materials
    let mut materials = Vec::new();
    for (_, sec) in array_sections(
        &cx,
        root,
        "material",
        &MATERIAL_KEYS,
        |t, i| match peek_str(t, "name") {
            Some(n) => format!("material \"{n}\""),
            None => format!("[[material]] #{}", i + 1),
        },
    )? {
        materials.push(read_material(sec)?);
    }
    if materials.is_empty() {
        return Err(cx.err(
            1,
            "",
            "material",
            "no [[material]] is given; at least one is required",
        ));
    }
    unique(
        "material",
        &materials
            .iter()
            .map(|m| (&m.sec, &m.name))
            .collect::<Vec<_>>(),
    )?;
    let material_names: Vec<&str> = materials.iter().map(|m| m.name.v.as_str()).collect();

    // ---- interactions
    let mut interactions = Vec::new();
    for (_, sec) in array_sections(&cx, root, "interaction", &INTERACTION_KEYS, |t, i| match t
        .get("materials")
        .and_then(|m| m.as_array())
    {
        Some(a) if a.len() == 2 && a.iter().all(|v| v.as_str().is_some()) => {
            let n: Vec<&str> = a.iter().filter_map(|v| v.as_str()).collect();
            format!("interaction [\"{}\", \"{}\"]", n[0], n[1])
        }
        _ => format!("[[interaction]] #{}", i + 1),
    })? {
        interactions.push(read_interaction(sec, materials[0].contact.keyword())?);
    }
    let mut interaction_specs: Vec<InteractionSpec> = Vec::new();
    for (k, it) in interactions.iter().enumerate() {
        let m = &it.materials;
        let pair = resolve_pair(&it.sec, m, &material_names)?;
        if let Some(prev) = interaction_specs.iter().position(|s| s.materials == pair) {
            return Err(it.sec.err_at(
                &m.key,
                m.line,
                format!(
                    "the pair \"{}\"–\"{}\" already has an [[interaction]] at line {}",
                    m.v[0],
                    m.v[1],
                    interactions[prev].sec.line()
                ),
            ));
        }
        debug_assert_eq!(interaction_specs.len(), k);
        interaction_specs.push(InteractionSpec {
            materials: pair,
            contact: it.contact,
        });
    }

    // ---- groups
    let mut groups = Vec::new();
    for (_, sec) in array_sections(&cx, root, "group", GROUP_KEYS, |t, i| {
        match peek_str(t, "name") {
            Some(n) => format!("group \"{n}\""),
            None => format!("[[group]] #{}", i + 1),
        }
    })? {
        groups.push(read_group(sec)?);
    }
    unique(
        "group",
        &groups.iter().map(|g| (&g.sec, &g.name)).collect::<Vec<_>>(),
    )?;
    if two_d {
        for g in &groups {
            if let Some(v) = &g.velocity
                && v.v[1] != 0.0
            {
                return Err(g.sec.err_at(
                    "velocity[1]",
                    v.line,
                    format!(
                        "a 2D scene lies in the x–z plane: y must be 0, got {}",
                        num(v.v[1])
                    ),
                ));
            }
            if let Some(a) = &g.axis
                && a.v == "y"
            {
                return Err(g.sec.err_at(
                    &a.key,
                    a.line,
                    "a 2D scene lies in the x–z plane: axis must be \"x\" or \"z\"",
                ));
            }
        }
    }
    let mut group_names: Vec<&str> = vec!["free"];
    group_names.extend(groups.iter().map(|g| g.name.v.as_str()));
    let mut group_specs = vec![GroupSpec {
        name: "free".into(),
        motion: Motion::Free,
    }];
    group_specs.extend(groups.iter().map(|g| GroupSpec {
        name: g.name.v.clone(),
        motion: g.motion,
    }));

    // ---- solids
    let mut solids = Vec::new();
    for (_, sec) in array_sections(&cx, root, "solid", SOLID_KEYS, |t, i| {
        match peek_str(t, "name") {
            Some(n) => format!("solid \"{n}\""),
            None => format!("[[solid]] #{}", i + 1),
        }
    })? {
        solids.push(read_solid(sec)?);
    }
    unique(
        "solid",
        &solids.iter().map(|s| (&s.sec, &s.name)).collect::<Vec<_>>(),
    )?;
    let solid_names: Vec<&str> = solids.iter().map(|s| s.name.v.as_str()).collect();
    let pair_laws = super::cutting::solid_laws(&cx, root, &solids, &material_names)?;

    let detached = match &detached {
        Some((d, solid, count)) => Some((resolve(d, solid, "solid", &solid_names)?, *count)),
        None => None,
    };

    // ---- thermal, coupling, friction output
    let thermal_scene = thermal::thermal(
        &cx,
        root,
        &Names {
            materials: &material_names,
            groups: &group_names,
            solids: &solid_names,
            two_d,
        },
    )?;
    let coupling = thermal::coupling(&cx, root, thermal_scene.is_some())?;
    if let (Some(c), Some(sec)) = (&coupling, &out_sec)
        && let CommunicationStep::Ratio(n) = c.step
        && !output.every.is_multiple_of(n)
    {
        return Err(sec.err(
            "every",
            format!(
                "must be a multiple of the communication step, coupling.ratio = {n} mechanical steps (frames are written between communication steps), got {}",
                output.every
            ),
        ));
    }
    if let Some(sec) = &out_sec {
        let group = sec.string("friction_group")?;
        let axis = |key: &str| -> Result<Option<Loc<String>>, SceneError> {
            let a = sec.choice(key, &AXES)?;
            if let Some(l) = &a
                && two_d
                && l.v == "y"
            {
                return Err(sec.err_at(
                    &l.key,
                    l.line,
                    "a 2D scene lies in the x–z plane: axis must be \"x\" or \"z\"",
                ));
            }
            Ok(a)
        };
        let (normal, sliding) = (axis("normal_axis")?, axis("sliding_axis")?);
        match (group, normal, sliding) {
            (Some(g), Some(n), Some(t)) => {
                let index = resolve(sec, &g, "group", &group_names)?;
                if n.v == t.v {
                    return Err(sec.err_at(
                        &t.key,
                        t.line,
                        format!("must differ from normal_axis = \"{}\"", n.v),
                    ));
                }
                output.friction = Some(Friction {
                    group: index,
                    normal_axis: axis_index(&n.v),
                    sliding_axis: axis_index(&t.v),
                });
            }
            (None, None, None) => {}
            (g, n, t) => {
                for (key, given) in [
                    ("friction_group", g.is_some()),
                    ("normal_axis", n.is_some()),
                    ("sliding_axis", t.is_some()),
                ] {
                    if !given {
                        return Err(sec.err_at(
                            key,
                            sec.line(),
                            "is missing: the friction coefficient needs friction_group, normal_axis and sliding_axis",
                        ));
                    }
                }
            }
        }
    }

    // ---- particle blocks, in file order
    let mut blocks = Vec::new();
    for (offset, sec) in array_sections(&cx, root, "particles", PARTICLES_KEYS, |_, i| {
        format!("[[particles]] #{}", i + 1)
    })? {
        blocks.push(read_particles(offset, sec)?);
    }
    for (offset, sec) in array_sections(&cx, root, "lattice", LATTICE_KEYS, |_, i| {
        format!("[[lattice]] #{}", i + 1)
    })? {
        blocks.push(read_lattice(offset, sec)?);
    }
    for (offset, sec) in array_sections(&cx, root, "packing", PACKING_KEYS, |_, i| {
        format!("[[packing]] #{}", i + 1)
    })? {
        blocks.push(read_packing(offset, sec)?);
    }
    for (offset, sec) in array_sections(&cx, root, "clusters", clusters::CLUSTERS_KEYS, |_, i| {
        format!("[[clusters]] #{}", i + 1)
    })? {
        blocks.push(clusters::read_clusters(offset, sec)?);
    }
    blocks.extend(super::cutting::generated_blocks(&cx, root, two_d)?);
    blocks.sort_by_key(|b| b.offset);
    if blocks.is_empty() {
        return Err(cx.err(
            1,
            "",
            "particles",
            "the scene has no particles: add [[particles]], [[lattice]] or [[packing]] blocks",
        ));
    }

    // Names, dimension rules, sizes.
    let mut ids = Vec::with_capacity(blocks.len());
    let mut expected_total = 0f64;
    for b in &blocks {
        let material = resolve(&b.sec, &b.material, "material", &material_names)?;
        let group = match &b.group {
            Some(g) => resolve(&b.sec, g, "group", &group_names)?,
            None => 0,
        };
        let solid = match &b.solid {
            Some(s) => Some(resolve(&b.sec, s, "solid", &solid_names)?),
            None => None,
        };
        ids.push((material, group, solid));
        let y_zero = |key: &str, line: usize, v: &[f64; 3]| -> Result<(), SceneError> {
            if two_d && v[1] != 0.0 {
                Err(b.sec.err_at(
                    key,
                    line,
                    format!(
                        "a 2D scene lies in the x–z plane: y must be 0, got {}",
                        num(v[1])
                    ),
                ))
            } else {
                Ok(())
            }
        };
        match &b.body {
            BlockBody::Explicit { positions, .. } => {
                for (i, p) in positions.v.iter().enumerate() {
                    y_zero(&positions.elem_key(i), positions.elem_line(i), p)?;
                }
                expected_total += positions.v.len() as f64;
            }
            BlockBody::Lattice {
                kind,
                lattice,
                origin,
                count,
                ..
            } => {
                if lattice.is_2d() != two_d {
                    let allowed = if two_d {
                        "\"square\" or \"hexagonal\""
                    } else {
                        "\"cubic\" or \"fcc\""
                    };
                    return Err(b.sec.err_at(
                        &kind.key,
                        kind.line,
                        format!(
                            "a {}D scene takes kind = {allowed}, got \"{}\"",
                            dimension.v, kind.v
                        ),
                    ));
                }
                y_zero(&origin.key, origin.line, &origin.v)?;
                if two_d && count.v[1] != 1 {
                    return Err(b.sec.err_at(
                        "count[1]",
                        count.line,
                        format!(
                            "a 2D lattice has one node along y: must be 1, got {}",
                            count.v[1]
                        ),
                    ));
                }
                expected_total += lattice.node_count(count.v).unwrap_or(u64::MAX) as f64;
            }
            BlockBody::Packing { lower, upper, .. } => {
                y_zero(&lower.key, lower.line, &lower.v)?;
                y_zero(&upper.key, upper.line, &upper.v)?;
            }
            BlockBody::Clusters(c) => expected_total += c.particles() as f64,
        }
        // Velocities: 2D keeps y = 0; angular velocities are about y only.
        if two_d {
            for (values, angular) in [(&b.velocities, false), (&b.angular_velocities, true)] {
                let n = match values {
                    PerParticle::None => 0,
                    PerParticle::One(_) => 1,
                    PerParticle::Each(l) => l.v.len(),
                };
                for i in 0..n {
                    let v = values.get(i, [0.0; 3]);
                    let (key, line) = values.at(i).unwrap_or_default();
                    if !angular {
                        y_zero(&key, line, &v)?;
                    } else if v[0] != 0.0 || v[2] != 0.0 {
                        return Err(b.sec.err_at(
                            &key,
                            line,
                            format!(
                                "2D discs rotate about y only: x and z must be 0, got [{}, {}, {}]",
                                num(v[0]),
                                num(v[1]),
                                num(v[2])
                            ),
                        ));
                    }
                }
            }
        }
    }
    if expected_total > MAX_PARTICLES as f64 {
        return Err(cx.err(
            1,
            "",
            "particles",
            format!("the scene would hold more than {MAX_PARTICLES} particles"),
        ));
    }

    // Fixed-position particles first (explicit lists and lattices) ...
    let mut made: Vec<Option<Placed>> = Vec::with_capacity(blocks.len());
    for b in &blocks {
        made.push(match &b.body {
            BlockBody::Explicit { positions, radii } => {
                let r: Vec<f64> = (0..positions.v.len()).map(|i| radii.get(i, 0.0)).collect();
                Some((positions.v.clone(), r))
            }
            BlockBody::Lattice {
                lattice,
                origin,
                count,
                radius,
                spacing,
                ..
            } => {
                let p = generate::lattice(*lattice, origin.v, count.v, *spacing);
                if p.iter().any(|q| q.iter().any(|x| !x.is_finite())) {
                    return Err(b.sec.err_at(
                        &count.key,
                        count.line,
                        "the lattice reaches beyond the range of numbers",
                    ));
                }
                let r = vec![radius.v; p.len()];
                Some((p, r))
            }
            BlockBody::Packing { .. } | BlockBody::Clusters(_) => None,
        });
    }
    // ... on periodic axes inside the box ...
    if any_periodic {
        for (b, m) in blocks.iter().zip(&made) {
            let Some((pos, _)) = m else { continue };
            for (i, p) in pos.iter().enumerate() {
                for a in 0..3 {
                    if periodic[a] && (p[a] < box_lower[a] || p[a] > box_upper[a]) {
                        let (line, key) = match &b.body {
                            BlockBody::Explicit { positions, .. } => {
                                (positions.elem_line(i), positions.elem_key(i))
                            }
                            BlockBody::Lattice { origin, .. } => (origin.line, origin.key.clone()),
                            BlockBody::Packing { .. } | BlockBody::Clusters(_) => {
                                (b.sec.line(), String::new())
                            }
                        };
                        let what = if b.kind == BlockKind::Lattice {
                            format!("node {i} at ")
                        } else {
                            String::new()
                        };
                        return Err(b.sec.err_at(
                            &key,
                            line,
                            format!(
                                "{what}{} = {} is outside the periodic box [{}, {}] of [domain]",
                                AXES[a],
                                num(p[a]),
                                num(box_lower[a]),
                                num(box_upper[a])
                            ),
                        ));
                    }
                }
            }
        }
    }
    // ... then the packings and clusters, in file order, around everything
    // placed so far.
    for k in 0..blocks.len() {
        let b = &blocks[k];
        if let BlockBody::Clusters(c) = &b.body {
            let cluster_context = clusters::Context {
                two_d,
                periodic,
                box_lower,
                box_upper,
                per: &per,
                tolerance: ids[k].2.map_or(0.0, |s| solids[s].tolerance),
                existing: &clusters::placed_so_far(&made),
            };
            made[k] = Some(clusters::place(&b.sec, c, &cluster_context)?);
            continue;
        }
        let BlockBody::Packing {
            lower,
            upper,
            radius,
            target,
            target_key,
            seed,
            method,
            max_attempts,
            max_iterations,
        } = &b.body
        else {
            continue;
        };
        let axes: &[usize] = if two_d { &[0, 2] } else { &[0, 1, 2] };
        let mut wrap = [false; 3];
        for &a in axes {
            if !(upper.v[a] - lower.v[a]).is_finite() {
                return Err(b.sec.err_at(
                    &upper.key,
                    upper.line,
                    "the box is wider than the range of numbers",
                ));
            }
            if upper.v[a] <= lower.v[a] {
                return Err(b.sec.err_at(
                    &format!("upper[{a}]"),
                    upper.line,
                    format!(
                        "must be > lower[{a}] = {}, got {}",
                        num(lower.v[a]),
                        num(upper.v[a])
                    ),
                ));
            }
            if periodic[a] {
                let l = box_upper[a] - box_lower[a];
                let same = (lower.v[a] - box_lower[a]).abs() <= 1e-9 * l
                    && (upper.v[a] - box_upper[a]).abs() <= 1e-9 * l;
                if same {
                    wrap[a] = true;
                } else if lower.v[a] < box_lower[a] || upper.v[a] > box_upper[a] {
                    return Err(b.sec.err_at(
                        &upper.key,
                        upper.line,
                        format!(
                            "along the periodic axis {} the box must lie inside the domain box [{}, {}] or be exactly it, got [{}, {}]",
                            AXES[a],
                            num(box_lower[a]),
                            num(box_upper[a]),
                            num(lower.v[a]),
                            num(upper.v[a])
                        ),
                    ));
                }
            }
            if !wrap[a] && upper.v[a] - lower.v[a] < 2.0 * radius.max() {
                return Err(b.sec.err_at(
                    &upper.key,
                    upper.line,
                    format!(
                        "the box is {} wide along {}, narrower than a particle diameter {}",
                        num(upper.v[a] - lower.v[a]),
                        AXES[a],
                        num(2.0 * radius.max())
                    ),
                ));
            }
        }
        let mut spec = PackingSpec {
            two_d,
            lower: lower.v,
            upper: upper.v,
            wrap,
            radius: *radius,
            target: *target,
            seed: *seed,
            max_attempts: 0,
        };
        let expected = spec.expected_count();
        if expected > MAX_PARTICLES as f64 {
            return Err(b.sec.err_at(
                &target_key.key,
                target_key.line,
                format!(
                    "would make about {} particles, more than {MAX_PARTICLES}",
                    num(expected.round())
                ),
            ));
        }
        let closest = if two_d { 0.9069 } else { 0.7405 };
        let asked = expected * spec.particle_volume(radius.mean()) / spec.box_volume();
        let reach = match (method, two_d) {
            (PackingMethod::Rsa, true) => "random sequential addition jams near 0.55 in 2D",
            (PackingMethod::Rsa, false) => "random sequential addition jams near 0.38 in 3D",
            (PackingMethod::Dense, true) => {
                "the dense method reaches about 0.80 in 2D (random close packing ≈ 0.84)"
            }
            (PackingMethod::Dense, false) => {
                "the dense method reaches about 0.60 in 3D (random close packing ≈ 0.64)"
            }
        };
        if asked > closest {
            return Err(b.sec.err_at(
                &target_key.key,
                target_key.line,
                format!(
                    "cannot be reached: it asks for a volume fraction of about {asked:.3}, above even the closest packing ({closest}); {reach}"
                ),
            ));
        }
        let existing = clusters::placed_so_far(&made);
        let goal = match target {
            Target::Count(n) => format!("count = {n}"),
            Target::Fraction(f) => format!("volume_fraction = {}", num(*f)),
        };
        made[k] = Some(match method {
            PackingMethod::Rsa => {
                spec.max_attempts =
                    max_attempts.unwrap_or_else(|| (1000.0 * expected.max(1.0)) as u64 + 100_000);
                match generate::pack(&spec, &per, &existing) {
                    Ok(p) => (p.positions, p.radii),
                    Err(u) => {
                        return Err(b.sec.err_at(
                            &target_key.key,
                            target_key.line,
                            format!(
                                "{goal} cannot be reached: random sequential addition placed {} particles (volume fraction {:.3}) in {} attempts and gave up; {reach}. Lower the target or enlarge the box, and let the loose packing settle under gravity, or use method = \"dense\"",
                                u.placed, u.fraction, u.attempts
                            ),
                        ));
                    }
                }
            }
            PackingMethod::Dense => {
                // Half the limit of the overlap check below, so that rounding
                // can never make it disagree.
                let relax = Relaxation::standard(
                    max_iterations.unwrap_or(dense::DEFAULT_MAX_ITERATIONS),
                    0.5 * OVERLAP_TOLERANCE,
                );
                match dense::pack_dense(&spec, &per, &existing, &relax) {
                    Ok(p) => (p.positions, p.radii),
                    Err(u) => {
                        let why = if u.stalled {
                            format!(
                                "the overlaps stopped shrinking: the largest did not halve in {} iterations",
                                relax.stall
                            )
                        } else {
                            "max_iterations reached".to_string()
                        };
                        return Err(b.sec.err_at(
                            &target_key.key,
                            target_key.line,
                            format!(
                                "{goal} cannot be reached: the dense packing of {} particles at volume fraction {:.3} still overlaps by {} = {} of the smaller radius after {} iterations ({why}); {reach}, less in a small box with walls. Lower the volume fraction",
                                u.particles,
                                u.fraction,
                                num(three_digits(u.overlap)),
                                num(three_digits(u.relative)),
                                u.iterations
                            ),
                        ));
                    }
                }
            }
        });
    }

    // ---- particles and where each came from
    let mut particles = Vec::new();
    let mut infos = Vec::with_capacity(blocks.len());
    for ((b, m), &(material, group, solid)) in blocks.iter().zip(made).zip(&ids) {
        let (pos, rad) = m.unwrap_or_default();
        let first = particles.len();
        for (i, (p, r)) in pos.iter().zip(&rad).enumerate() {
            particles.push(ParticleSpec {
                position: v3(*p),
                velocity: v3(b.velocities.get(i, [0.0; 3])),
                angular_velocity: v3(b.angular_velocities.get(i, [0.0; 3])),
                radius: *r,
                material,
                group,
                solid,
            });
        }
        infos.push(BlockInfo {
            kind: b.kind,
            section: b.sec.info.clone(),
            first,
            count: pos.len(),
        });
    }
    if particles.is_empty() {
        return Err(cx.err(1, "", "particles", "the scene has no particles"));
    }
    let damage = super::damage::damage(&cx, root, &solid_names, two_d, periodic, &particles)?;

    let mut source = SceneSource {
        file_name: file.to_string(),
        text: text.to_string(),
        sections: Vec::new(),
        materials: materials.iter().map(|m| m.sec.info.clone()).collect(),
        interactions: interactions.iter().map(|i| i.sec.info.clone()).collect(),
        groups: groups.iter().map(|g| g.sec.info.clone()).collect(),
        solids: solids.iter().map(|s| s.sec.info.clone()).collect(),
        blocks: infos,
    };
    for (name, sec) in [
        ("units", units_sec.as_ref()),
        ("domain", Some(&dom)),
        ("time", Some(&time)),
        ("neighbour", neighbour.as_ref()),
        ("stop", Some(&stop_sec)),
        ("output", out_sec.as_ref()),
    ] {
        if let Some(s) = sec {
            source.sections.push((name, s.info.clone()));
        }
    }

    // ---- overlaps
    let positions: Vec<[f64; 3]> = particles
        .iter()
        .map(|p| [p.position.x, p.position.y, p.position.z])
        .collect();
    let radii: Vec<f64> = particles.iter().map(|p| p.radius).collect();
    let (_, overlap) = generate::find_overlap(&positions, &radii, &per, OVERLAP_TOLERANCE);
    if let Some(o) = overlap {
        return Err(overlap_error(&source, o, &radii));
    }

    // ---- derived lengths
    let mean_radius = radii.iter().sum::<f64>() / radii.len() as f64;
    let solid_specs = solids
        .iter()
        .zip(pair_laws)
        .map(|(raw, pair_laws)| SolidSpec {
            name: raw.name.v.clone(),
            bond: raw.bond.into(),
            tolerance: raw.tolerance,
            pair_laws,
        })
        .collect();

    let setup = MechanicalSetup {
        dimension: if two_d {
            Dimension::Two
        } else {
            Dimension::Three
        },
        periodic,
        box_lower: v3(box_lower),
        box_upper: v3(box_upper),
        gravity: v3(gravity),
        materials: materials
            .iter()
            .map(|m| MaterialSpec {
                name: m.name.v.clone(),
                density: m.density,
                contact: m.contact,
            })
            .collect(),
        interactions: interaction_specs,
        groups: group_specs,
        solids: solid_specs,
        particles,
        time_step,
        impact_speed,
        skin: skin_fraction * mean_radius,
        thermal: thermal_scene.as_ref().filter(|t| t.two_way()).map(|t| {
            grit_mechanical::setup::ThermalCoupling {
                reference_temperature: t.initial_temperature,
                expansion: t.expansion.clone(),
                softening: t.softening.clone(),
            }
        }),
    };
    let cutting = super::cutting::cutting(&cx, root, &setup)?;
    let study = super::study::study(&cx, root, &output, thermal_scene.as_ref(), damage.as_ref())?;
    Ok(Scene {
        study,
        cutting,
        setup,
        units,
        stop: StopConditions {
            end_time: end_time.map(|l| l.v),
            steps: steps.map(|l| l.v),
            broken_bonds: broken_bonds.map(|l| l.v),
            detached,
        },
        output,
        title,
        source,
        thermal: thermal_scene,
        coupling,
        damage,
    })
}

/// `x` rounded to 3 significant digits.
fn three_digits(x: f64) -> f64 {
    format!("{x:.2e}").parse().unwrap_or(x)
}

/// Refusal of two overlapping particles, blamed on the later explicit one.
fn overlap_error(source: &SceneSource, o: generate::Overlap, radii: &[f64]) -> SceneError {
    let describe = |k: usize| -> (String, usize, String, String) {
        match (source.block_of(k), source.particle_origin(k)) {
            (Some(b), Some(origin)) => {
                let (line, key) = b.field("position", origin.index);
                let what = match b.kind {
                    BlockKind::Particles => format!("{key} of {}", origin.block),
                    _ => format!("particle #{} of {}", origin.index, origin.block),
                };
                (
                    origin.block,
                    line,
                    key,
                    format!("{what} (line {})", origin.line),
                )
            }
            _ => (String::new(), 1, String::new(), format!("particle {k}")),
        }
    };
    let explicit = |k: usize| {
        source
            .block_of(k)
            .is_some_and(|b| b.kind == BlockKind::Particles)
    };
    let blamed = if explicit(o.j) || !explicit(o.i) {
        o.j
    } else {
        o.i
    };
    let (label, line, key, _) = describe(blamed);
    let (_, _, _, what_i) = describe(o.i);
    let (_, _, _, what_j) = describe(o.j);
    let r_min = radii[o.i].min(radii[o.j]);
    SceneError::new(
        &source.file_name,
        line,
        label,
        key,
        format!(
            "particles {} and {} overlap by {} = {} of the smaller radius (at most {} allowed): {what_i}; {what_j}",
            o.i,
            o.j,
            num(o.depth),
            num(o.depth / r_min),
            num(OVERLAP_TOLERANCE)
        ),
    )
}
