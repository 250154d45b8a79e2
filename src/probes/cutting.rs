//! The outputs of an orthogonal-cutting run (a scene with `[cutting]`,
//! docs/output.md "Cutting"): the force on the tool, the broken joints per
//! law, the damage depth below the machined surface, the detached material
//! and its fragments, and a per-particle state for the figures.
//!
//! Definitions (the tool moves along ±x, the workpiece lies below it):
//! - cutting force F_c = −F·ĉ, ĉ the tool's direction of motion, F the
//!   contact force on the tool: positive when the workpiece resists the cut;
//!   thrust force F_t = F_z: positive when the workpiece pushes the tool up.
//! - attached: a workpiece particle joined, through intact joints, to a
//!   particle of the base group; detached: any other workpiece particle.
//! - chip fragments: the connected components (by intact joints) of the
//!   detached particles; a lone particle is a fragment of size 1.
//! - machined surface: the lowest point of the tool, z_tip = min (z − R) over
//!   its particles. Damage depth: the deepest broken joint with an attached
//!   end below z_tip (its midpoint if both ends are attached, else the
//!   attached end), in mean workpiece radii (0 when none).
//! - state per particle: −1 not of the workpiece (the tool), 0 attached and
//!   intact, 1 attached with a broken fibre joint, 2 detached.

mod analysis;

use grit_mechanical::{MechanicalSolver, Vec3};
use serde_json::{Value, json};

pub use analysis::{
    Connectivity, components, connectivity, deepest_below, profile_stats, stack_top,
};

use super::probe::{Probe, ProbeError, Record, View, decode, encode};
use crate::output::trajectory::{FieldSpec, SeriesSpec};
use crate::scene::{CuttingSettings, Units};

const NAME: &str = "cutting";

pub fn make(view: &View) -> Option<Box<dyn Probe>> {
    let c = view.scene.cutting.as_ref()?;
    Some(Box::new(CuttingProbe::new(c, view.solver)))
}

/// Particle state written as the `state` field.
pub const NOT_WORKPIECE: i32 = -1;
pub const INTACT: i32 = 0;
pub const FIBRE_BROKEN: i32 = 1;
pub const DETACHED: i32 = 2;

/// Width of the surface-profile bins, in mean radii.
const SURFACE_BIN: f64 = 4.0;
/// Largest gap (in mean radii) within the stack of particles under the
/// machined surface: a wider one separates the workpiece from a chip above.
const SURFACE_GAP: f64 = 2.0;

/// What one frame found.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// The series, in the order of its [`Probe::series`].
    pub series: Vec<Vec<f64>>,
    /// The `state` field, in id order.
    pub state: Vec<i32>,
}

/// The cutting outputs of one run.
pub struct CuttingProbe {
    settings: CuttingSettings,
    law_names: Vec<String>,
    /// Per law: counted as fibre, counted as matrix (a law of the workpiece
    /// that is not a fibre law).
    fibre: Vec<bool>,
    matrix: Vec<bool>,
    /// Mean radius of the workpiece particles.
    mean_radius: f64,
    /// The tool's direction of motion (unit).
    direction: Vec3,
    /// Smallest x (for motion along +x; largest for −x) of the workpiece at
    /// the start: where the machined surface begins.
    entry: f64,
    /// Top of the workpiece at the start, max (z + R).
    top: f64,
    /// (time, cutting force, thrust force) per frame, the forces averaged
    /// over the steps since the frame before.
    forces: Vec<(f64, f64, f64)>,
    /// Σ cutting force, Σ thrust force and steps since the last frame.
    sums: (f64, f64, u64),
    max_damage: f64,
}

/// What a [`CuttingProbe`] accumulates during a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CuttingProgress {
    forces: Vec<(f64, f64, f64)>,
    sums: (f64, f64, u64),
    max_damage: f64,
}

impl CuttingProbe {
    pub fn new(settings: &CuttingSettings, m: &MechanicalSolver) -> Self {
        let p = m.particles();
        let bonds = m.bonds();
        let laws = bonds.map_or(0, |b| b.laws.len());
        let law_solid = |l: usize| {
            bonds
                .and_then(|b| b.law_solid.get(l).copied())
                .map_or(l, usize::from)
        };
        let fibre: Vec<bool> = (0..laws)
            .map(|l| settings.fibre_laws.contains(&l))
            .collect();
        let matrix: Vec<bool> = (0..laws)
            .map(|l| !fibre[l] && law_solid(l) == settings.workpiece)
            .collect();
        let member = members(settings, m);
        let radii: Vec<f64> = (0..p.len())
            .filter(|&i| member[i])
            .map(|i| p.radius[i])
            .collect();
        let mean_radius = radii.iter().sum::<f64>() / radii.len().max(1) as f64;
        let v = m.groups()[settings.tool].velocity;
        let direction = if v.norm() > 0.0 {
            v / v.norm()
        } else {
            Vec3::x()
        };
        let sign = direction.x.signum();
        let entry = (0..p.len())
            .filter(|&i| member[i])
            .map(|i| sign * (p.position[i].x - p.radius[i]))
            .fold(f64::INFINITY, f64::min)
            * sign;
        let top = (0..p.len())
            .filter(|&i| member[i])
            .map(|i| p.position[i].z + p.radius[i])
            .fold(f64::NEG_INFINITY, f64::max);
        CuttingProbe {
            top,
            settings: settings.clone(),
            law_names: bonds.map_or_else(Vec::new, |b| b.law_names.clone()),
            fibre,
            matrix,
            mean_radius,
            direction,
            entry,
            forces: Vec::new(),
            sums: (0.0, 0.0, 0),
            max_damage: 0.0,
        }
    }

    /// z of the tool's lowest point and x of its leading point.
    fn tool_tip(&self, m: &MechanicalSolver) -> (f64, f64) {
        let p = m.particles();
        let members = &m.groups()[self.settings.tool].members;
        let sign = self.direction.x.signum();
        let x = members
            .iter()
            .map(|&i| sign * (p.position[i as usize].x + sign * p.radius[i as usize]))
            .fold(f64::NEG_INFINITY, f64::max)
            * sign;
        (tool_bottom(&self.settings, m), x)
    }

    /// Where every broken joint with an attached end is (x, z): its midpoint
    /// when both ends are attached, else its attached end.
    fn broken_below<'a>(
        m: &'a MechanicalSolver,
        attached: &'a [bool],
    ) -> impl Iterator<Item = (f64, f64)> + 'a {
        let p = m.particles();
        m.bonds().into_iter().flat_map(move |b| {
            (0..b.len())
                .filter(move |&k| !b.intact[k])
                .map(move |k| (b.i[k] as usize, b.j[k] as usize))
                .filter_map(move |(i, j)| {
                    // where the crack is: between the two ends while both are
                    // attached, else at the attached end (the other may have
                    // flown far away with a chip)
                    let at = match (attached[i], attached[j]) {
                        (true, true) => 0.5 * (p.position[i] + p.position[j]),
                        (true, false) => p.position[i],
                        (false, true) => p.position[j],
                        (false, false) => return None,
                    };
                    Some((at.x, at.z))
                })
        })
    }

    /// Cutting and thrust force on the tool now.
    fn tool_forces(&self, m: &MechanicalSolver) -> (f64, f64) {
        let f = m.group_force(self.settings.tool);
        (-f.dot(&self.direction), f.z)
    }

    /// The frame's series and states; keeps what the summary needs. The
    /// forces are the means over the steps sampled since the last frame (at
    /// the first frame, the forces now).
    pub fn observe(&mut self, m: &MechanicalSolver) -> Observation {
        let (cutting, thrust) = match self.sums {
            (_, _, 0) => self.tool_forces(m),
            (c, t, n) => (c / n as f64, t / n as f64),
        };
        self.sums = (0.0, 0.0, 0);
        self.forces.push((m.time(), cutting, thrust));
        let by_law = m.bonds().map_or_else(Vec::new, |b| b.broken_by_law());
        let sum_of = |which: &[bool]| -> f64 {
            by_law
                .iter()
                .zip(which)
                .filter(|(_, w)| **w)
                .map(|(n, _)| *n as f64)
                .sum()
        };
        let (member, c) = workpiece(&self.settings, m);
        let (tip_z, _) = self.tool_tip(m);
        let depth = deepest_below(
            tip_z,
            Self::broken_below(m, &c.attached).map(|(_, z)| z),
            self.mean_radius,
        );
        self.max_damage = self.max_damage.max(depth);
        // states, by particle index, then in id order
        let mut fibre_broken = vec![false; member.len()];
        if let Some(b) = m.bonds() {
            for k in (0..b.len()).filter(|&k| !b.intact[k] && self.fibre[b.law[k] as usize]) {
                fibre_broken[b.i[k] as usize] = true;
                fibre_broken[b.j[k] as usize] = true;
            }
        }
        let state_of = |i: usize| match (member[i], c.attached[i], fibre_broken[i]) {
            (false, _, _) => NOT_WORKPIECE,
            (true, false, _) => DETACHED,
            (true, true, true) => FIBRE_BROKEN,
            (true, true, false) => INTACT,
        };
        let state = m
            .index_of_id()
            .iter()
            .map(|&i| state_of(i as usize))
            .collect();
        let detached = member.iter().zip(&c.attached).filter(|(m, a)| **m && !**a);
        let by_law_f64: Vec<f64> = if by_law.is_empty() {
            vec![0.0]
        } else {
            by_law.iter().map(|&n| n as f64).collect()
        };
        Observation {
            series: vec![
                vec![cutting],
                vec![thrust],
                by_law_f64,
                vec![sum_of(&self.fibre)],
                vec![sum_of(&self.matrix)],
                vec![depth],
                vec![detached.count() as f64],
                vec![c.fragments.len() as f64],
            ],
            state,
        }
    }

    /// The machined surface behind the tool, in bins of [`SURFACE_BIN`] mean
    /// radii along x from where the workpiece began to 2 mean radii behind
    /// the tool's leading point; per bin, relative to the tool's lowest point
    /// and in mean radii: the top of the workpiece, i.e. of the stack of its
    /// particles (attached or not) that rises from the lowest one without a
    /// gap wider than [`SURFACE_GAP`] mean radii, so that a chip or a peeled
    /// layer above is not counted (NaN for a bin without particles); and the
    /// depth of the deepest broken joint with an attached end (0 without one).
    fn profiles(&self, m: &MechanicalSolver, member: &[bool], attached: &[bool]) -> Profiles {
        let p = m.particles();
        let (tip_z, tip_x) = self.tool_tip(m);
        let r = self.mean_radius;
        let width = SURFACE_BIN * r;
        let sign = self.direction.x.signum();
        let travelled = sign * (tip_x - self.entry) - 2.0 * r;
        let bins = (travelled / width).floor().max(0.0) as usize;
        let bin_of = |x: f64| {
            let s = sign * (x - self.entry);
            (s >= 0.0)
                .then(|| (s / width) as usize)
                .filter(|&b| b < bins)
        };
        let mut stacks: Vec<Vec<(f64, f64)>> = vec![Vec::new(); bins];
        for i in (0..p.len()).filter(|&i| member[i]) {
            if let Some(b) = bin_of(p.position[i].x) {
                let (z, ri) = (p.position[i].z, p.radius[i]);
                stacks[b].push((z - ri, z + ri));
            }
        }
        let surface = stacks
            .iter_mut()
            .map(|s| stack_top(s, SURFACE_GAP * r).map_or(f64::NAN, |top| (top - tip_z) / r))
            .collect();
        let mut damage = vec![0.0f64; bins];
        for (x, z) in Self::broken_below(m, attached) {
            if let Some(b) = bin_of(x) {
                damage[b] = damage[b].max((tip_z - z) / r);
            }
        }
        Profiles {
            position: (0..bins)
                .map(|b| self.entry + sign * (b as f64 + 0.5) * width)
                .collect(),
            surface,
            damage,
        }
    }

    /// The summary's `cutting` entry, from the last frame's state.
    fn summary_json(&self, m: &MechanicalSolver) -> Value {
        let (member, c) = workpiece(&self.settings, m);
        let half = &self.forces[self.forces.len() / 2..];
        let stats = |pick: fn(&(f64, f64, f64)) -> f64| {
            let all: Vec<f64> = self.forces.iter().map(pick).collect();
            json!({
                "mean_second_half": half.iter().map(pick).sum::<f64>() / half.len().max(1) as f64,
                "max": all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                "last": all.last(),
            })
        };
        let by_law = m.bonds().map_or_else(Vec::new, |b| b.broken_by_law());
        let laws: serde_json::Map<String, Value> = self
            .law_names
            .iter()
            .zip(&by_law)
            .map(|(n, k)| (n.clone(), json!(k)))
            .collect();
        let sum_of = |which: &[bool]| -> u64 {
            by_law
                .iter()
                .zip(which)
                .filter(|(_, w)| **w)
                .map(|(n, _)| *n)
                .sum()
        };
        let (tip_z, _) = self.tool_tip(m);
        let r = self.mean_radius;
        let depths: Vec<f64> = Self::broken_below(m, &c.attached)
            .map(|(_, z)| (tip_z - z) / r)
            .filter(|d| *d > 0.0)
            .collect();
        let mut histogram =
            vec![0u64; depths.iter().fold(0.0f64, |a, &d| a.max(d)).ceil() as usize];
        let last = histogram.len().saturating_sub(1);
        for d in &depths {
            histogram[(*d as usize).min(last)] += 1;
        }
        let pr = self.profiles(m, &member, &c.attached);
        // a chip not broken off: attached material lifted clear of the
        // workpiece's initial top
        let p = m.particles();
        let lifted = (0..p.len())
            .filter(|&i| c.attached[i] && p.position[i].z - p.radius[i] > self.top)
            .count();
        // the half of the machined length nearest the tool: past the entry
        let steady = pr.position.len() / 2..pr.position.len();
        let nullable = |v: &[f64]| -> Vec<Value> {
            v.iter()
                .map(|h| if h.is_finite() { json!(h) } else { Value::Null })
                .collect()
        };
        let surface = match profile_stats(&pr.surface[steady.clone()]) {
            Some((mean, rms, lo, hi)) => json!({
                "mean_height": mean,
                "rms_roughness": rms,
                "lowest": lo,
                "highest": hi,
            }),
            None => Value::Null,
        };
        let damage_steady = profile_stats(&pr.damage[steady.clone()]).map_or(
            Value::Null,
            |(mean, _, _, hi)| json!({"mean": mean, "max": hi}),
        );
        let fragments = |sizes: &[usize]| {
            let total: usize = sizes.iter().sum();
            let squares: usize = sizes.iter().map(|s| s * s).sum();
            json!({
                "count": sizes.len(),
                "particles": total,
                "mean": if sizes.is_empty() { 0.0 } else { total as f64 / sizes.len() as f64 },
                "weighted_mean": if total == 0 { 0.0 } else { squares as f64 / total as f64 },
                "largest": sizes.first().copied().unwrap_or(0),
                "sizes": sizes,
            })
        };
        json!({
            "mean_radius": r,
            "cutting_force": stats(|f| f.1),
            "thrust_force": stats(|f| f.2),
            "broken_bonds_by_law": laws,
            "broken_fibre_bonds": sum_of(&self.fibre),
            "broken_matrix_bonds": sum_of(&self.matrix),
            "damage_depth": {
                "last": deepest_below(tip_z, depths.iter().map(|d| tip_z - d * r), r),
                "max": self.max_damage,
                "steady": damage_steady,
            },
            "broken_below_surface": depths.len(),
            "damage_histogram": histogram,
            "detached_particles": c.fragments.iter().sum::<usize>(),
            "lifted_attached": lifted,
            "fragments": fragments(&c.fragments),
            "chips": fragments(&c.chips),
            "surface": surface,
            "profile": {
                "bin_width": SURFACE_BIN * r,
                "steady_from": pr.position.get(steady.start),
                "position": pr.position,
                "surface": nullable(&pr.surface),
                "damage": pr.damage,
            },
        })
    }
}

/// Per particle (current order): of the workpiece solid.
pub(super) fn members(settings: &CuttingSettings, m: &MechanicalSolver) -> Vec<bool> {
    match m.bonds() {
        Some(b) => b
            .solid
            .iter()
            .map(|&s| s as usize == settings.workpiece)
            .collect(),
        None => vec![false; m.particles().len()],
    }
}

/// The machined surface: z of the tool's lowest point, min (z − R) over its
/// particles.
pub(super) fn tool_bottom(settings: &CuttingSettings, m: &MechanicalSolver) -> f64 {
    let p = m.particles();
    m.groups()[settings.tool]
        .members
        .iter()
        .map(|&i| p.position[i as usize].z - p.radius[i as usize])
        .fold(f64::INFINITY, f64::min)
}

/// The workpiece's members and their connectivity through intact joints
/// (current order): attached to the base, fragments and chips.
pub(super) fn workpiece(
    settings: &CuttingSettings,
    m: &MechanicalSolver,
) -> (Vec<bool>, Connectivity) {
    let member = members(settings, m);
    let base = settings.base as u16;
    let p = m.particles();
    let anchor: Vec<bool> = p.group.iter().map(|&g| g == base).collect();
    let z: Vec<f64> = p.position.iter().map(|x| x.z).collect();
    let surface = tool_bottom(settings, m);
    let c = match m.bonds() {
        Some(b) => connectivity(
            &member,
            &anchor,
            (0..b.len())
                .filter(|&k| b.intact[k])
                .map(|k| (b.i[k] as usize, b.j[k] as usize))
                .filter(|&(i, j)| member[i] && member[j]),
            &z,
            surface,
        ),
        None => connectivity(&member, &anchor, std::iter::empty(), &z, surface),
    };
    (member, c)
}

impl Probe for CuttingProbe {
    fn int_fields(&self) -> Vec<FieldSpec> {
        vec![FieldSpec {
            name: "state".into(),
            units: "1".into(),
            long_name: "-1 not of the workpiece, 0 attached and intact, 1 attached with a broken fibre joint, 2 detached".into(),
        }]
    }

    fn series(&self, u: &Units) -> Vec<SeriesSpec> {
        let s = SeriesSpec::new;
        vec![
            s(
                "cutting_force",
                &u.force,
                "force of the workpiece on the tool against its motion, mean over the steps since the last frame",
                1,
            ),
            s(
                "thrust_force",
                &u.force,
                "force of the workpiece on the tool along +z (away from the workpiece), mean over the steps since the last frame",
                1,
            ),
            s(
                "broken_bonds_by_law",
                "1",
                "joints broken since the start, per joint law",
                self.law_names.len().max(1),
            ),
            s(
                "broken_fibre_bonds",
                "1",
                "broken joints of the fibre laws",
                1,
            ),
            s(
                "broken_matrix_bonds",
                "1",
                "broken joints of the workpiece's other laws",
                1,
            ),
            s(
                "damage_depth",
                "1",
                "deepest broken joint below the tool's lowest point, in mean workpiece radii",
                1,
            ),
            s(
                "detached_particles",
                "1",
                "workpiece particles no longer joined to the base",
                1,
            ),
            s(
                "chip_fragments",
                "1",
                "connected components of the detached particles",
                1,
            ),
        ]
    }

    fn labels(&self) -> Vec<(String, Vec<String>)> {
        if self.law_names.len() > 1 {
            vec![("broken_bonds_by_law".into(), self.law_names.clone())]
        } else {
            Vec::new()
        }
    }

    /// Every step: the tool forces are averaged over the steps between frames.
    fn every_step(&self) -> bool {
        true
    }

    /// Adds this step's tool forces to the means of the next frame (O(1):
    /// the force on a rigid group is kept by the solver).
    fn sample(&mut self, m: &MechanicalSolver) {
        let (c, t) = self.tool_forces(m);
        self.sums = (self.sums.0 + c, self.sums.1 + t, self.sums.2 + 1);
    }

    fn record(&mut self, view: &View, record: &mut Record) {
        let o = self.observe(view.solver);
        record.series.extend(o.series);
        record.ints.push(o.state);
    }

    fn summary(&self, view: &View, summary: &mut Value) {
        summary["cutting"] = self.summary_json(view.solver);
    }

    /// What the probe has accumulated (the rest is fixed at set-up).
    fn save(&self) -> Result<Vec<u8>, ProbeError> {
        encode(
            NAME,
            &CuttingProgress {
                forces: self.forces.clone(),
                sums: self.sums,
                max_damage: self.max_damage,
            },
        )
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), ProbeError> {
        let p: CuttingProgress = decode(NAME, state)?;
        self.forces = p.forces;
        self.sums = p.sums;
        self.max_damage = p.max_damage;
        Ok(())
    }
}

/// Per-bin profiles along the machined surface ([`CuttingProbe::profiles`]).
struct Profiles {
    position: Vec<f64>,
    surface: Vec<f64>,
    damage: Vec<f64>,
}
