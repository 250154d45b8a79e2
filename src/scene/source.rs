//! Where each part of a scene came from in its file, so that an error found
//! later (by the solver's set-up, in its own terms) points at the scene's line.

use grit_mechanical::SetupError;

use super::error::SceneError;

/// The lines of one table of the scene file.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct SectionInfo {
    /// Context of messages, e.g. `material "steel"` or `[time]`.
    pub label: String,
    /// Line of the table header (or of its key, for inline and dotted tables).
    pub line: usize,
    /// Line of each key given in the table.
    pub keys: Vec<(String, usize)>,
    /// Line of each element of the list-valued keys read (positions, radii, ...).
    pub elements: Vec<(String, Vec<u32>)>,
}

impl SectionInfo {
    pub fn key_line(&self, key: &str) -> Option<usize> {
        self.keys.iter().find(|(k, _)| k == key).map(|(_, l)| *l)
    }

    pub fn element_line(&self, key: &str, index: usize) -> Option<usize> {
        self.elements
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, lines)| lines.get(index))
            .map(|&l| l as usize)
    }
}

/// The kind of block that made a run of particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BlockKind {
    Particles,
    Lattice,
    Packing,
    Clusters,
    /// `[[laminate]]`, `[[polygon]]` (scene/cutting.rs)
    Generated,
}

/// A block of particles of the scene file and the particles it made.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockInfo {
    pub kind: BlockKind,
    pub section: SectionInfo,
    /// Index of the block's first particle in `MechanicalSetup::particles`.
    pub first: usize,
    pub count: usize,
}

impl BlockInfo {
    /// Line and scene key of `field` (`position`, `radius`, ...) of the block's
    /// `local`-th particle.
    pub fn field(&self, field: &str, local: usize) -> (usize, String) {
        let s = &self.section;
        let listed = |list: &str, single: &str| -> Option<(usize, String)> {
            if let Some(l) = s.element_line(list, local) {
                return Some((l, format!("{list}[{local}]")));
            }
            s.key_line(single).map(|l| (l, single.to_string()))
        };
        let found = match (self.kind, field) {
            (BlockKind::Particles, "position") => listed("positions", "positions"),
            (BlockKind::Lattice, "position") => listed("origin", "origin"),
            (BlockKind::Packing | BlockKind::Clusters, "position") => listed("lower", "lower"),
            (_, "radius") => listed("radii", "radius").or_else(|| {
                s.key_line("radius_min")
                    .map(|l| (l, "radius_min".to_string()))
            }),
            (_, "velocity") => listed("velocities", "velocity"),
            (_, "angular_velocity") => listed("angular_velocities", "angular_velocity"),
            (_, f @ ("material" | "group" | "solid")) => s.key_line(f).map(|l| (l, f.to_string())),
            _ => None,
        };
        found.unwrap_or_else(|| (s.line, field.to_string()))
    }
}

/// Where a particle of the setup came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleOrigin {
    /// The block that made it, e.g. `[[particles]] #1` or `[[lattice]] #2`.
    pub block: String,
    /// Line of the particle's position in an explicit list, else of the block's header.
    pub line: usize,
    /// Index of the particle within its block.
    pub index: usize,
}

/// The scene file as read, kept so that errors found later can be located.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSource {
    /// File name as given to `parse` / `load`.
    pub file_name: String,
    /// The file's text.
    pub text: String,
    pub(crate) sections: Vec<(&'static str, SectionInfo)>,
    pub(crate) materials: Vec<SectionInfo>,
    pub(crate) interactions: Vec<SectionInfo>,
    /// `[[group]]` entries; setup group `i` is entry `i - 1` (group 0 is "free").
    pub(crate) groups: Vec<SectionInfo>,
    pub(crate) solids: Vec<SectionInfo>,
    /// The `[[thermal.material]]` entry of each material, if any.
    pub(crate) thermal_materials: Vec<Option<SectionInfo>>,
    /// In particle order.
    pub(crate) blocks: Vec<BlockInfo>,
}

/// `material[1].contact.stiffness` → [("material", Some(1)), ("contact", None), ("stiffness", None)].
fn split_key(key: &str) -> Vec<(&str, Option<usize>)> {
    key.split('.')
        .map(|seg| match seg.find('[') {
            Some(b) if seg.ends_with(']') => (&seg[..b], seg[b + 1..seg.len() - 1].parse().ok()),
            _ => (seg, None),
        })
        .collect()
}

impl SceneSource {
    pub(crate) fn section(&self, name: &str) -> Option<&SectionInfo> {
        self.sections
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| s)
    }

    pub(crate) fn block_of(&self, particle: usize) -> Option<&BlockInfo> {
        let i = self
            .blocks
            .partition_point(|b| b.first + b.count <= particle);
        self.blocks
            .get(i)
            .filter(|b| b.first <= particle && particle < b.first + b.count)
    }

    /// Where particle `k` of the setup came from.
    pub fn particle_origin(&self, k: usize) -> Option<ParticleOrigin> {
        let b = self.block_of(k)?;
        let index = k - b.first;
        let line = match b.kind {
            BlockKind::Particles => b.field("position", index).0,
            _ => b.section.line,
        };
        Some(ParticleOrigin {
            block: b.section.label.clone(),
            line,
            index,
        })
    }

    fn error(&self, line: usize, context: &str, key: &str, message: &str) -> SceneError {
        SceneError::new(&self.file_name, line, context, key, message)
    }

    /// An error about `key` of material `material`'s `[[thermal.material]]`
    /// entry, on the key's line (the entry's line when the key is not
    /// written, the file when there is no entry).
    pub fn thermal_material_error(&self, material: usize, key: &str, message: &str) -> SceneError {
        match self
            .thermal_materials
            .get(material)
            .and_then(Option::as_ref)
        {
            Some(info) => {
                let line = info.key_line(key).unwrap_or(info.line);
                self.error(line, &info.label, key, message)
            }
            None => self.error(0, "[thermal]", key, message),
        }
    }

    /// An error about `key` of `[coupling]`, on its line.
    pub fn coupling_error(&self, key: &str, message: &str) -> SceneError {
        match self.section("coupling") {
            Some(info) => {
                let line = info.key_line(key).unwrap_or(info.line);
                self.error(line, &info.label, key, message)
            }
            None => self.error(0, "[coupling]", key, message),
        }
    }

    /// Maps an error of the heat solver's set-up keyed `material[i].key` to
    /// that material's `[[thermal.material]]` entry; other keys to `[thermal]`.
    pub fn locate_thermal(&self, err: &grit_thermal::SetupError) -> SceneError {
        let grit_thermal::SetupError::Invalid { key, message } = err;
        let segs = split_key(key);
        match segs.as_slice() {
            [("material", Some(i)), .., (last, None)] => {
                self.thermal_material_error(*i, last, message)
            }
            _ => self.error(0, "[thermal]", key, message),
        }
    }

    /// Maps an error of the solver's set-up (keyed in `MechanicalSetup` terms,
    /// see [`SetupError::key`]) to the scene file's line and key.
    pub fn locate(&self, err: &SetupError) -> SceneError {
        let message = match err {
            SetupError::Invalid { message, .. } => message.clone(),
            other => {
                let text = other.to_string();
                let prefix = format!("{}: ", other.key());
                text.strip_prefix(&prefix)
                    .map(str::to_string)
                    .unwrap_or(text)
            }
        };
        let key = err.key();
        let segs = split_key(key);
        let head = segs.first().copied().unwrap_or(("", None));
        let last = segs.last().map(|s| s.0).unwrap_or("");

        // Keyed sections: find the scene key for `last` within `info`.
        let in_section = |info: &SectionInfo, candidates: &[&str]| -> SceneError {
            for c in candidates {
                if let Some(l) = info.key_line(c) {
                    return self.error(l, &info.label, c, &message);
                }
            }
            let shown = candidates.first().copied().unwrap_or(last);
            self.error(info.line, &info.label, shown, &message)
        };

        match head {
            ("material", Some(i)) => match self.materials.get(i) {
                Some(info) => in_section(info, &[last]),
                None => self.error(1, "", key, &message),
            },
            ("interaction", Some(i)) => match self.interactions.get(i) {
                Some(info) => in_section(info, &[last]),
                None => self.error(1, "", key, &message),
            },
            ("group", Some(0)) => self.error(1, "group \"free\"", last, &message),
            ("group", Some(i)) => match self.groups.get(i - 1) {
                Some(info) if segs.len() == 1 => {
                    self.error(info.line, &info.label, "motion", &message)
                }
                Some(info) => in_section(info, &[last]),
                None => self.error(1, "", key, &message),
            },
            ("solid", Some(i)) => match self.solids.get(i) {
                Some(info) => {
                    let rupture = [
                        "yield_force",
                        "normal_rupture",
                        "tangential_rupture",
                        "unbreakable",
                    ];
                    match last {
                        "normal" => in_section(info, &["normal_rupture"]),
                        "tangential" if segs.iter().any(|s| s.0 == "rupture") => {
                            in_section(info, &["tangential_rupture"])
                        }
                        "rupture" => in_section(info, &rupture),
                        _ => in_section(info, &[last]),
                    }
                }
                None => self.error(1, "", key, &message),
            },
            ("particle", Some(k)) => match self.block_of(k) {
                Some(b) => {
                    let field = segs.get(1).map(|s| s.0).unwrap_or("position");
                    let (line, scene_key) = b.field(field, k - b.first);
                    let message =
                        format!("particle {k} (#{} of the block): {message}", k - b.first);
                    self.error(line, &b.section.label, &scene_key, &message)
                }
                None => self.error(1, "", key, &message),
            },
            ("time", _) => {
                let given = self
                    .section("time")
                    .and_then(|t| {
                        ["step_fraction", "step"]
                            .into_iter()
                            .find(|k| t.key_line(k).is_some())
                    })
                    .unwrap_or("step");
                match self.section("time") {
                    Some(info) => self.error(info.line, &info.label, given, &message),
                    None => self.error(1, "[time]", given, &message),
                }
            }
            ("skin", _) | ("neighbour", _) => match self.section("neighbour") {
                Some(info) => in_section(info, &["skin"]),
                None => self.error(1, "[neighbour]", "skin", &message),
            },
            (
                h @ ("dimension" | "periodic" | "box_lower" | "box_upper" | "gravity" | "domain"),
                _,
            ) => {
                let name = match (h, last) {
                    ("box_lower", _) => "lower",
                    ("box_upper", _) => "upper",
                    ("domain", l) => l,
                    (h, _) => h,
                };
                match self.section("domain") {
                    Some(info) if h == "domain" && segs.len() == 1 => {
                        self.error(info.line, &info.label, "", &message)
                    }
                    Some(info) => in_section(info, &[name]),
                    None => self.error(1, "[domain]", name, &message),
                }
            }
            (h, _) => match self.section(h) {
                Some(info) if segs.len() == 1 => self.error(info.line, &info.label, "", &message),
                Some(info) => in_section(info, &[last]),
                None => self.error(1, "", key, &message),
            },
        }
    }
}
