//! The keys of the composite-machining scenes (docs/scenes.md "Composite
//! machining"): joint laws per pair of materials (`[[solid.law]]`), the
//! `[[laminate]]` and `[[polygon]]` particle blocks, and the `[cutting]`
//! outputs. Geometry is in `laminate.rs`; `validate.rs` calls in here at
//! three places.

use grit_mechanical::MechanicalSetup;
use grit_mechanical::joint_laws::{LawTable, PairLawSpec};
use grit_mechanical::setup::Motion;
use toml_edit::TableLike;

use super::error::{SceneError, num};
use super::generate::{LatticeKind, MAX_PARTICLES};
use super::laminate::{self, LaminateSpec};
use super::locate::BlockKind;
use super::reader::{Cx, Loc, LocList, Section};
use super::schema::{
    BlockBody, PerParticle, RawBlock, RawSolid, SOLID_KEYS, array_sections, peek_str, positive,
    read_bond_law, read_material_pair,
};
use super::validate::{resolve, resolve_pair};

/// The keys of a `[[solid.law]]`: its name, its pair of materials, and the
/// joint-law keys of a `[[solid]]`.
pub(crate) fn solid_law_keys() -> Vec<&'static str> {
    let own = ["name", "tolerance", "law"];
    ["name", "materials"]
        .into_iter()
        .chain(SOLID_KEYS.iter().copied().filter(|k| !own.contains(k)))
        .collect()
}
pub(crate) const LAMINATE_KEYS: &[&str] = &[
    "lower",
    "upper",
    "radius",
    "kind",
    "angle",
    "pattern",
    "fibre_material",
    "matrix_material",
    "solid",
    "group",
    "base_group",
    "base_bottom",
    "base_left",
    "base_right",
];
pub(crate) const POLYGON_KEYS: &[&str] =
    &["material", "group", "solid", "vertices", "radius", "kind"];
pub(crate) const CUTTING_KEYS: &[&str] = &["tool", "workpiece", "base", "fibre_laws"];

/// `[cutting]`: what the cutting outputs are about (src/cutting.rs).
#[derive(Debug, Clone, PartialEq)]
pub struct CuttingSettings {
    /// The tool: a rigid group moving at an imposed velocity along x.
    pub tool: usize,
    /// The solid cut.
    pub workpiece: usize,
    /// The held group that anchors the workpiece: a particle still joined to
    /// it (through intact joints) is attached, any other is detached.
    pub base: usize,
    /// Laws (numbered as `grit_mechanical::joint_laws::LawTable`) whose broken
    /// joints count as broken fibre; the others of the workpiece are matrix.
    pub fibre_laws: Vec<usize>,
}

/// The `[[solid.law]]` entries of each solid, in solid order, with names
/// unique across the scene (the solids' own laws are named after them).
pub(crate) fn solid_laws(
    cx: &Cx,
    root: &toml_edit::Table,
    solids: &[RawSolid],
    material_names: &[&str],
) -> Result<Vec<Vec<PairLawSpec>>, SceneError> {
    let mut out = Vec::with_capacity(solids.len());
    let law_keys = solid_law_keys();
    // (name, line) of every law so far: the solids' own first
    let mut names: Vec<(String, usize)> = solids
        .iter()
        .map(|s| (s.name.v.clone(), s.sec.line()))
        .collect();
    for (k, solid) in solids.iter().enumerate() {
        let Some(table) = nth_table(root, "solid", k) else {
            out.push(Vec::new());
            continue;
        };
        let solid_name = &solid.name.v;
        let mut laws: Vec<(PairLawSpec, usize)> = Vec::new();
        for (_, sec) in array_sections(cx, table, "law", &law_keys, |t, i| {
            match peek_str(t, "name") {
                Some(n) => format!("solid \"{solid_name}\" law \"{n}\""),
                None => format!("solid \"{solid_name}\" [[solid.law]] #{}", i + 1),
            }
        })? {
            let name = sec.req("name", sec.string("name")?)?;
            if name.v.is_empty() {
                return Err(sec.err("name", "must not be empty"));
            }
            if let Some((_, line)) = names.iter().find(|(n, _)| *n == name.v) {
                return Err(sec.err_at(
                    &name.key,
                    name.line,
                    format!(
                        "a joint law \"{}\" is already defined at line {line} (a solid's own law takes the solid's name)",
                        name.v
                    ),
                ));
            }
            names.push((name.v.clone(), name.line));
            let materials = read_material_pair(&sec)?;
            let pair = resolve_pair(&sec, &materials, material_names)?;
            if let Some((_, line)) = laws.iter().find(|(l, _)| l.materials == pair) {
                return Err(sec.err_at(
                    &materials.key,
                    materials.line,
                    format!(
                        "the pair \"{}\"–\"{}\" already has a law in solid \"{solid_name}\" at line {line}",
                        materials.v[0], materials.v[1]
                    ),
                ));
            }
            let bond = read_bond_law(&sec)?;
            laws.push((
                PairLawSpec {
                    name: name.v,
                    materials: pair,
                    bond: bond.into(),
                },
                sec.line(),
            ));
        }
        out.push(laws.into_iter().map(|(l, _)| l).collect());
    }
    Ok(out)
}

/// Entry `k` of the top-level array of tables `name` (or inline array).
fn nth_table<'a>(root: &'a toml_edit::Table, name: &str, k: usize) -> Option<&'a dyn TableLike> {
    match root.get(name)? {
        toml_edit::Item::ArrayOfTables(a) => a.get(k).map(|t| t as &dyn TableLike),
        toml_edit::Item::Value(toml_edit::Value::Array(a)) => {
            a.get(k)?.as_inline_table().map(|t| t as &dyn TableLike)
        }
        _ => None,
    }
}

fn lattice_kind(sec: &Section) -> Result<LatticeKind, SceneError> {
    Ok(match sec.choice("kind", &["hexagonal", "square"])? {
        Some(k) if k.v == "square" => LatticeKind::Square,
        _ => LatticeKind::Hexagonal,
    })
}

/// Refuses a 3D scene for a 2D-only block, and y ≠ 0.
fn two_d_only(sec: &Section, two_d: bool, what: &str) -> Result<(), SceneError> {
    if two_d {
        Ok(())
    } else {
        Err(sec.err_at(
            "",
            sec.line(),
            format!("{what} is a 2D block (x–z plane): give [domain] dimension = 2"),
        ))
    }
}

/// Refuses a point off the x–z plane of a 2D scene, at its key.
pub(crate) fn y_zero(sec: &Section, l: &Loc<[f64; 3]>) -> Result<(), SceneError> {
    if l.v[1] != 0.0 {
        return Err(sec.err_at(
            &format!("{}[1]", l.key),
            l.line,
            format!(
                "a 2D scene lies in the x–z plane: y must be 0, got {}",
                num(l.v[1])
            ),
        ));
    }
    Ok(())
}

/// A block of explicit positions made by a generator, with the block's line
/// for every particle.
fn generated<'a>(
    offset: usize,
    sec: Section<'a>,
    material: Loc<String>,
    group: Option<Loc<String>>,
    solid: Option<Loc<String>>,
    positions: Vec<[f64; 3]>,
    radius: Loc<f64>,
) -> RawBlock<'a> {
    let line = sec.line();
    RawBlock {
        kind: BlockKind::Generated,
        offset,
        material,
        group,
        solid,
        velocities: PerParticle::None,
        angular_velocities: PerParticle::None,
        body: BlockBody::Explicit {
            positions: LocList {
                lines: vec![line; positions.len()],
                v: positions,
                line,
                key: "particle".into(),
            },
            radii: PerParticle::One(radius),
        },
        sec,
    }
}

/// The particle blocks of the `[[laminate]]` and `[[polygon]]` entries (a
/// laminate gives up to four: fibre and matrix, free and base), to be placed
/// with the explicit ones.
pub(crate) fn generated_blocks<'a>(
    cx: &'a Cx,
    root: &'a toml_edit::Table,
    two_d: bool,
) -> Result<Vec<RawBlock<'a>>, SceneError> {
    let mut out = Vec::new();
    let label =
        |what: &'static str| move |_: &dyn TableLike, i: usize| format!("[[{what}]] #{}", i + 1);
    // one copy of the sections per block a laminate can make
    let copies: Vec<Vec<(usize, Section<'a>)>> = (0..4)
        .map(|_| array_sections(cx, root, "laminate", LAMINATE_KEYS, label("laminate")))
        .collect::<Result<_, _>>()?;
    let mut copies: Vec<_> = copies.into_iter().map(|c| c.into_iter()).collect();
    let entries = copies[0].len();
    for _ in 0..entries {
        let mut secs: Vec<(usize, Section<'a>)> =
            copies.iter_mut().filter_map(|c| c.next()).collect();
        let (offset, sec) = &secs[0];
        let offset = *offset;
        two_d_only(sec, two_d, "[[laminate]]")?;
        let spec = read_laminate(sec)?;
        let fibre = sec.req("fibre_material", sec.string("fibre_material")?)?;
        let matrix = sec.req("matrix_material", sec.string("matrix_material")?)?;
        let solid = sec.string("solid")?;
        let group = sec.string("group")?;
        let base_group = sec.string("base_group")?;
        // thickness of the held layers along the bottom, the left and the right side
        let mut base = [0.0f64; 3];
        for (k, key) in ["base_bottom", "base_left", "base_right"]
            .into_iter()
            .enumerate()
        {
            let Some(t) = sec.f64(key)? else { continue };
            sec.check(&t, t.v >= 0.0, "must be ≥ 0")?;
            if base_group.is_none() {
                return Err(sec.err_at(
                    &t.key,
                    t.line,
                    "is only used with base_group (the group of the particles within these distances of the box's sides)",
                ));
            }
            base[k] = t.v;
        }
        if base_group.is_some() && base.iter().all(|t| *t == 0.0) {
            return Err(sec.err_at(
                "base_bottom",
                sec.key_line("base_group"),
                "base_group needs a held layer: give base_bottom, base_left or base_right > 0",
            ));
        }
        let radius = sec.req("radius", positive(sec, "radius")?)?;
        let nodes = spec.nodes();
        if nodes.is_empty() {
            return Err(sec.err_at(
                "upper",
                sec.key_line("upper"),
                format!(
                    "the box holds no disc of radius {} on the lattice",
                    num(spec.radius)
                ),
            ));
        }
        // (fibre?, base?) → positions
        let mut parts: [Vec<[f64; 3]>; 4] = Default::default();
        for n in &nodes {
            let [x, z] = n.position;
            let in_base = z - spec.lower[1] < base[0]
                || x - spec.lower[0] < base[1]
                || spec.upper[0] - x < base[2];
            let k = usize::from(!n.fibre) + 2 * usize::from(in_base);
            parts[k].push([n.position[0], 0.0, n.position[1]]);
        }
        for (k, positions) in parts.into_iter().enumerate().rev() {
            let (offset_k, sec_k) = secs.pop().expect("four copies");
            debug_assert_eq!(offset_k, offset);
            if positions.is_empty() {
                continue;
            }
            let material = if k % 2 == 0 {
                fibre.clone()
            } else {
                matrix.clone()
            };
            let g = if k >= 2 {
                base_group.clone()
            } else {
                group.clone()
            };
            out.push(generated(
                offset,
                sec_k,
                material,
                g,
                solid.clone(),
                positions,
                radius.clone(),
            ));
        }
    }
    // blocks of one laminate in the order fibre, matrix, base fibre, base matrix
    out.reverse();
    for (offset, mut sec) in array_sections(cx, root, "polygon", POLYGON_KEYS, label("polygon"))? {
        two_d_only(&sec, two_d, "[[polygon]]")?;
        let material = sec.req("material", sec.string("material")?)?;
        let group = sec.string("group")?;
        let solid = sec.string("solid")?;
        let radius = sec.req("radius", positive(&sec, "radius")?)?;
        let kind = lattice_kind(&sec)?;
        let vertices = sec.vec3_list("vertices")?;
        let vertices = sec.req("vertices", vertices)?;
        for (i, v) in vertices.v.iter().enumerate() {
            y_zero(
                &sec,
                &Loc {
                    v: *v,
                    line: vertices.elem_line(i),
                    key: vertices.elem_key(i),
                },
            )?;
        }
        let v2: Vec<[f64; 2]> = vertices.v.iter().map(|v| [v[0], v[2]]).collect();
        if let Some(problem) = laminate::polygon_problem(&v2, radius.v) {
            return Err(sec.err_at(&vertices.key, vertices.line, problem));
        }
        let area = 0.5
            * (0..v2.len())
                .map(|a| {
                    let (p, q) = (v2[a], v2[(a + 1) % v2.len()]);
                    p[0] * q[1] - q[0] * p[1]
                })
                .sum::<f64>()
                .abs();
        if area / (radius.v * radius.v * 3.0) > MAX_PARTICLES as f64 {
            return Err(sec.err_at(
                &radius.key,
                radius.line,
                format!("would make more than {MAX_PARTICLES} particles"),
            ));
        }
        let positions: Vec<[f64; 3]> = laminate::fill_polygon(&v2, radius.v, kind)
            .into_iter()
            .map(|p| [p[0], 0.0, p[1]])
            .collect();
        out.push(generated(
            offset, sec, material, group, solid, positions, radius,
        ));
    }
    Ok(out)
}

fn read_laminate(sec: &Section) -> Result<LaminateSpec, SceneError> {
    let lower = sec.req("lower", sec.vec3("lower")?)?;
    let upper = sec.req("upper", sec.vec3("upper")?)?;
    y_zero(sec, &lower)?;
    y_zero(sec, &upper)?;
    let radius = sec.req("radius", positive(sec, "radius")?)?;
    for a in [0, 2] {
        if upper.v[a] - lower.v[a] < 2.0 * radius.v {
            return Err(sec.err_at(
                &format!("upper[{a}]"),
                upper.line,
                format!(
                    "must be at least a diameter 2 × radius = {} above lower[{a}] = {}, got {}",
                    num(2.0 * radius.v),
                    num(lower.v[a]),
                    num(upper.v[a])
                ),
            ));
        }
    }
    let angle = sec.req("angle", sec.f64("angle")?)?;
    sec.check(
        &angle,
        angle.v.abs() <= 360.0,
        "must be an angle in degrees within [-360, 360]",
    )?;
    let pattern = sec.req("pattern", sec.string("pattern")?)?;
    let rows = laminate::parse_pattern(&pattern.v)
        .map_err(|e| sec.err_at(&pattern.key, pattern.line, e))?;
    let spec = LaminateSpec {
        lower: [lower.v[0], lower.v[2]],
        upper: [upper.v[0], upper.v[2]],
        radius: radius.v,
        kind: lattice_kind(sec)?,
        angle: angle.v.to_radians(),
        pattern: rows,
    };
    let count = spec.expected_count();
    if count.is_nan() || count > MAX_PARTICLES as f64 {
        return Err(sec.err_at(
            &upper.key,
            upper.line,
            format!("would make more than {MAX_PARTICLES} particles"),
        ));
    }
    Ok(spec)
}

/// `[cutting]`, checked against the built setup: the tool a rigid group at an
/// imposed velocity along x, the base a fixed group, the fibre laws laws of
/// the workpiece.
pub(crate) fn cutting(
    cx: &Cx,
    root: &toml_edit::Table,
    setup: &MechanicalSetup,
) -> Result<Option<CuttingSettings>, SceneError> {
    let Some(sec) = super::schema::section(cx, root, "cutting", CUTTING_KEYS)? else {
        return Ok(None);
    };
    let group_names: Vec<&str> = setup.groups.iter().map(|g| g.name.as_str()).collect();
    let solid_names: Vec<&str> = setup.solids.iter().map(|s| s.name.as_str()).collect();
    let tool_name = sec.req("tool", sec.string("tool")?)?;
    let tool = resolve(&sec, &tool_name, "group", &group_names)?;
    match setup.groups[tool].motion {
        Motion::Velocity(v) if v.x != 0.0 && v.y == 0.0 && v.z == 0.0 => {}
        _ => {
            return Err(sec.err_at(
                &tool_name.key,
                tool_name.line,
                format!(
                    "the tool group \"{}\" must have motion = \"velocity\" with a velocity along x only (the cutting direction; the workpiece lies below the tool, along −z)",
                    tool_name.v
                ),
            ));
        }
    }
    let workpiece_name = sec.req("workpiece", sec.string("workpiece")?)?;
    let workpiece = resolve(&sec, &workpiece_name, "solid", &solid_names)?;
    let base_name = sec.req("base", sec.string("base")?)?;
    let base = resolve(&sec, &base_name, "group", &group_names)?;
    if setup.groups[base].motion != Motion::Fixed {
        return Err(sec.err_at(
            &base_name.key,
            base_name.line,
            format!(
                "the base group \"{}\" must have motion = \"fixed\" (it holds the workpiece)",
                base_name.v
            ),
        ));
    }
    let anchored = setup
        .particles
        .iter()
        .any(|p| p.group == base && p.solid == Some(workpiece));
    if !anchored {
        return Err(sec.err_at(
            &base_name.key,
            base_name.line,
            format!(
                "no particle of solid \"{}\" is in the base group \"{}\"",
                workpiece_name.v, base_name.v
            ),
        ));
    }
    let laws = LawTable::new(&setup.solids);
    let own: Vec<&str> = (0..laws.len())
        .filter(|&l| laws.solid[l] as usize == workpiece)
        .map(|l| laws.names[l].as_str())
        .collect();
    let mut fibre_laws = Vec::new();
    if let Some(list) = sec.string_list("fibre_laws")? {
        for (i, name) in list.v.iter().enumerate() {
            let loc = Loc {
                v: name.clone(),
                line: list.elem_line(i),
                key: list.elem_key(i),
            };
            let k = resolve(&sec, &loc, "joint law of the workpiece", &own)?;
            let law = (0..laws.len())
                .filter(|&l| laws.solid[l] as usize == workpiece)
                .nth(k)
                .unwrap_or(0);
            if fibre_laws.contains(&law) {
                return Err(sec.err_at(
                    &loc.key,
                    loc.line,
                    format!("law \"{name}\" is listed twice"),
                ));
            }
            fibre_laws.push(law);
        }
    }
    Ok(Some(CuttingSettings {
        tool,
        workpiece,
        base,
        fibre_laws,
    }))
}
