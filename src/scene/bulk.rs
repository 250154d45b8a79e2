//! `bulk = { … }` of a `[[solid]]` (docs/calibration.md, "Bulk targets"):
//! read with the solid (resolve: the targets, their limits, the law keys
//! they replace, the packing the solid's blocks make), then turned into the
//! joint law's micro parameters and the particles' conductivity once the
//! particles are made (between build and check: the mean diameter is the
//! made particles'), through the table of [`crate::bulk`].

use grit_mechanical::MechanicalSetup;
use grit_mechanical::models::param::Param;
use grit_mechanical::setup::BondSpec;

use super::error::SceneError;
use super::parse::file::Bulk;
use super::parse::model::ModelKeys;
use super::parse::values::Table;
use super::parse::{Parsed, Section, field};
use super::resolve::{BlockPlan, Body};
use super::source::BlockKind;
use crate::build::LatticeKind;
use crate::build::packing::{PackingMethod, RadiusLaw, Target};
use crate::bulk::{Derived, Given, PackingKind, Relations, Targets, derive, short};

/// The law keys each target replaces.
const REPLACES: [(&str, &[&str]); 3] = [
    ("young_modulus", &["stiffness"]),
    ("poisson_ratio", &["tangential_stiffness"]),
    (
        "tensile_strength",
        &[
            "yield_force",
            "normal_rupture",
            "tangential_rupture",
            "unbreakable",
        ],
    ),
];

/// A solid's targets, as read.
#[derive(Debug, Clone)]
pub(crate) struct BulkPlan {
    pub targets: Targets,
    /// (key, full key, line) of every target given.
    located: Vec<(&'static str, String, usize)>,
    label: String,
    line: usize,
    /// The law's values, the derived ones as placeholders, and its keyword.
    values: Vec<Option<f64>>,
    keyword: &'static str,
    params: &'static [Param],
    given: Given,
    /// The packing the solid's blocks make (set with the blocks).
    pub packing: Option<PackingKind>,
}

/// The micro parameters derived for one solid, as `grit check` prints them.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivedSolid {
    pub solid: String,
    pub packing: PackingKind,
    pub targets: Targets,
    pub derived: Derived,
    /// The material whose conductivity `conductivity` derives.
    pub material: Option<String>,
    /// How the solid's packing differs from the table's reference.
    pub notes: Vec<String>,
}

/// `bulk` of solid `k` (section `sec`), its limits checked; None without it.
pub(crate) fn read(
    p: &Parsed,
    sec: &Section,
    k: usize,
    table: Option<&Table<Bulk>>,
) -> Result<Option<(BulkPlan, Vec<&'static str>)>, SceneError> {
    let (Some(b), Some(t)) = (
        Section::sub(&p.cx, &p.index, &format!("solid[{k}]"), "bulk"),
        table,
    ) else {
        return Ok(None);
    };
    let t = &t.0;
    let fields = [
        ("young_modulus", b.get(field!(t, young_modulus))),
        ("poisson_ratio", b.get(field!(t, poisson_ratio))),
        ("tensile_strength", b.get(field!(t, tensile_strength))),
        ("conductivity", b.get(field!(t, conductivity))),
    ];
    let value = |i: usize| fields[i].1.as_ref().map(|l| l.v);
    let targets = Targets {
        young_modulus: value(0),
        poisson_ratio: value(1),
        tensile_strength: value(2),
        conductivity: value(3),
    };
    let located: Vec<(&'static str, String, usize)> = fields
        .iter()
        .filter_map(|(k, l)| l.as_ref().map(|l| (*k, l.key.clone(), l.line)))
        .collect();
    if located.is_empty() {
        return Err(b.err_at(
            "bulk",
            b.line(),
            "is empty: give young_modulus, poisson_ratio, tensile_strength or conductivity",
        ));
    }
    let plan = BulkPlan {
        targets,
        located,
        label: sec.info.label.clone(),
        line: b.line(),
        values: Vec::new(),
        keyword: "",
        params: &[],
        given: Given::default(),
        packing: None,
    };
    if let Err(e) = targets.check() {
        return Err(plan.error(&p.cx, e));
    }
    // the law keys that may be absent: E derives k_n (and k_s with ν, or
    // refuses without ν and k_s: at the derive stage, with the reason)
    let has = |t: &str| plan.located.iter().any(|(k, ..)| *k == t);
    let mut replaced = Vec::new();
    if has("young_modulus") {
        replaced.extend(["stiffness", "tangential_stiffness"]);
    }
    if has("poisson_ratio") {
        replaced.push("tangential_stiffness");
    }
    if has("tensile_strength") {
        replaced.push("yield_force");
    }
    Ok(Some((plan, replaced)))
}

impl BulkPlan {
    /// The refusal `e`, at its target's key (or the law key it names).
    fn error(&self, cx: &super::parse::Cx, e: crate::bulk::BulkError) -> SceneError {
        let key = e.key();
        match self.located.iter().find(|(k, ..)| *k == key) {
            Some((_, full, line)) => cx.err(*line, self.label.clone(), full.clone(), e.to_string()),
            None => cx.err(self.line, self.label.clone(), key, e.to_string()),
        }
    }

    /// The law keys the targets replace refused where the scene gives them,
    /// then set to placeholders in `values` (the law's, in `params` order)
    /// until the particles are made. Keeps what the scene gives itself.
    pub fn take_law(
        &mut self,
        sec: &Section,
        given: &ModelKeys,
        (keyword, params): (&'static str, &'static [Param]),
        replaced: &[&'static str],
        values: &mut [Option<f64>],
    ) -> Result<(), SceneError> {
        let at = |key: &str| params.iter().position(|p| p.key == key);
        for (target, keys) in REPLACES {
            if !self.located.iter().any(|(k, ..)| *k == target) {
                continue;
            }
            for key in keys {
                if given.has(key) {
                    return Err(sec.err(
                        key,
                        format!("is derived from bulk.{target}: give one of the two"),
                    ));
                }
            }
        }
        let position = |key: &str| {
            at(key).ok_or_else(|| {
                sec.err_at(
                    "bulk",
                    self.line,
                    format!(
                        "bulk targets are derived for the \"linear\" joint law, which has {key}; joint_model = \"{keyword}\" has not"
                    ),
                )
            })
        };
        let stiffness = position("stiffness")?;
        let tangential = position("tangential_stiffness")?;
        self.given = Given {
            stiffness: values[stiffness],
            tangential_stiffness: values[tangential],
        };
        for key in replaced {
            let i = position(key)?;
            values[i] = values[i].or(Some(1.0));
        }
        self.values = values.to_vec();
        self.keyword = keyword;
        self.params = params;
        Ok(())
    }

    /// Whether `conductivity` is a target.
    pub fn derives_conductivity(&self) -> bool {
        self.targets.conductivity.is_some()
    }
}

/// The packing solid `k`'s blocks make, if the table has it; None for a
/// solid without particles (nothing to derive: it has no joints). Blocks of
/// a rigid group (`rigid[g]`: a wall glued to the solid, whose joints take
/// the solid's law) do not count: the bulk is the rest's.
pub(crate) fn packing_of(
    blocks: &[BlockPlan],
    k: usize,
    two_d: bool,
    rigid: &[bool],
) -> Result<Option<PackingKind>, String> {
    let mut kinds = Vec::new();
    let counted = |b: &&BlockPlan| {
        b.ids.solid == Some(k) && !rigid.get(b.ids.group).copied().unwrap_or(false)
    };
    for b in blocks.iter().filter(counted) {
        let kind = match (&b.body, two_d) {
            (
                Body::Lattice {
                    lattice: LatticeKind::Hexagonal,
                    ..
                },
                true,
            ) => Some(PackingKind::Hexagonal2d),
            (
                Body::Lattice {
                    lattice: LatticeKind::Fcc,
                    ..
                },
                false,
            ) => Some(PackingKind::Fcc3d),
            (Body::Packing { plan, .. }, _) if plan.method == PackingMethod::Dense => {
                Some(if two_d {
                    PackingKind::Dense2d
                } else {
                    PackingKind::Dense3d
                })
            }
            _ => None,
        };
        let Some(kind) = kind else {
            let what = match (&b.body, b.kind) {
                (Body::Lattice { lattice, .. }, _) => {
                    format!("a {} lattice", format!("{lattice:?}").to_lowercase())
                }
                (Body::Packing { .. }, _) => "an \"rsa\" packing".to_string(),
                (_, BlockKind::Particles) => "a [[particles]] block".to_string(),
                (_, BlockKind::Clusters) => "a [[clusters]] block".to_string(),
                _ => "a generated block".to_string(),
            };
            return Err(format!(
                "needs a packing the micro–macro table has (2D hexagonal lattice, fcc lattice, \"dense\" packing); the solid is made by {what} at line {}",
                b.sec.line()
            ));
        };
        kinds.push((kind, b.sec.line()));
    }
    match kinds.as_slice() {
        [] => Ok(None),
        [(first, _), rest @ ..] => match rest.iter().find(|(k, _)| k != first) {
            Some((other, line)) => Err(format!(
                "needs one kind of packing: the solid is a {} and a {} (line {line})",
                first.describe(),
                other.describe()
            )),
            None => Ok(Some(*first)),
        },
    }
}

/// The refusal of a bulk target with `message`, at the solid's `bulk` line.
pub(crate) fn refuse(p: &Parsed, plan: &BulkPlan, message: impl Into<String>) -> SceneError {
    p.cx.err(plan.line, plan.label.clone(), "bulk", message)
}

/// The micro parameters of every solid with targets, set in `setup`
/// (`plans[k]`: solid k's); with the particles' conductivity per material
/// (None: as the scene gives it).
pub(crate) fn apply(
    p: &Parsed,
    plans: &[Option<BulkPlan>],
    blocks: &[BlockPlan],
    setup: &mut MechanicalSetup,
) -> Result<(Vec<DerivedSolid>, Vec<Option<f64>>), SceneError> {
    let mut out = Vec::new();
    let mut conductivity = vec![None; setup.materials.len()];
    for (k, plan) in plans.iter().enumerate() {
        let Some((plan, packing)) = plan.as_ref().and_then(|p| Some((p, p.packing?))) else {
            continue;
        };
        let rel = Relations::shipped()
            .get(packing)
            .ok_or_else(|| refuse(p, plan, format!("the table has no {}", packing.describe())))?;
        let mine: Vec<_> = setup
            .particles
            .iter()
            .filter(|q| q.solid == Some(k))
            .collect();
        let mean_diameter = crate::build::common::mean_diameter(mine.iter().map(|q| q.radius));
        let derived = derive(rel, &plan.targets, plan.given, mean_diameter)
            .map_err(|e| plan.error(&p.cx, e))?;
        let mut values = plan.values.clone();
        let at = |key: &str| plan.params.iter().position(|q| q.key == key);
        let set = |values: &mut Vec<Option<f64>>, key: &str, v: f64| {
            if let Some(i) = at(key) {
                values[i] = Some(v);
            }
        };
        set(&mut values, "stiffness", derived.stiffness);
        set(
            &mut values,
            "tangential_stiffness",
            derived.tangential_stiffness,
        );
        if let Some(f) = derived.yield_force {
            set(&mut values, "yield_force", f);
        }
        setup.solids[k].bond = BondSpec::from_values(plan.keyword, &values)
            .expect("a registered law")
            .map_err(|e| refuse(p, plan, e.to_string()))?;
        let material = if let Some(kp) = derived.particle_conductivity {
            let m = mine.first().map_or(0, |q| q.material);
            conductivity[m] = Some(kp);
            Some(setup.materials[m].name.clone())
        } else {
            None
        };
        let mut notes = Vec::new();
        if packing.is_random() {
            notes.extend(random_notes(blocks, k, rel));
        }
        out.push(DerivedSolid {
            solid: setup.solids[k].name.clone(),
            packing,
            targets: plan.targets,
            derived,
            material,
            notes,
        });
    }
    Ok((out, conductivity))
}

/// How a dense packing's generator keys differ from the table's reference
/// (its relations hold for that packing; `grit calibrate` measures this one).
fn random_notes(blocks: &[BlockPlan], k: usize, rel: &crate::bulk::PackingRelation) -> Vec<String> {
    let mut notes = Vec::new();
    for b in blocks.iter().filter(|b| b.ids.solid == Some(k)) {
        let Body::Packing { plan, .. } = &b.body else {
            continue;
        };
        let ratio = match plan.radius {
            RadiusLaw::Fixed(_) => 1.0,
            RadiusLaw::Uniform(a, b) => b / a,
        };
        if (ratio - rel.radius_ratio).abs() > 0.05 * rel.radius_ratio {
            notes.push(format!(
                "radius_max/radius_min is {} (line {}), the table's reference {}: run grit calibrate to see what this packing gives",
                short(ratio),
                b.sec.line(),
                short(rel.radius_ratio)
            ));
        }
        if let Target::Fraction(f) = plan.target
            && (f - rel.volume_fraction_asked).abs() > 0.02
        {
            notes.push(format!(
                "volume_fraction is {} (line {}), the table's reference {}: run grit calibrate to see what this packing gives",
                short(f),
                b.sec.line(),
                short(rel.volume_fraction_asked)
            ));
        }
    }
    notes
}
