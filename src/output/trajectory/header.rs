//! What a trajectory holds: its header (fields, series, units, cell), one
//! frame's data, and the checks a header passes before a file is created.

use std::path::Path;

use super::error::OutputError;

/// Name of the global attribute that marks whether the run finished.
pub const STATUS_ATTRIBUTE: &str = "grit_status";
/// Value of [`STATUS_ATTRIBUTE`] while frames are being appended (or after a crash).
/// Same length as [`STATUS_COMPLETE`] so that it can be rewritten in place.
pub const STATUS_RUNNING: &str = "running ";
/// Value of [`STATUS_ATTRIBUTE`] once [`super::TrajectoryWriter::finish`] succeeded.
pub const STATUS_COMPLETE: &str = "complete";
/// Value of [`STATUS_ATTRIBUTE`] after a run stopped on an error
/// ([`super::TrajectoryWriter::fail`]): the frames before it are whole.
pub const STATUS_FAILED: &str = "failed  ";

/// Length of the AMBER `label` dimension (`cell_angular` names are 5 characters).
pub(super) const LABEL_LEN: usize = 5;

/// Longest field or series name accepted: netCDF allows 256 bytes and the writer
/// appends `_labels` to series names.
const MAX_NAME_LEN: usize = 240;

/// Names the writer defines itself; fields and series may not reuse them.
const RESERVED_NAMES: &[&str] = &[
    "frame",
    "atom",
    "spatial",
    "cell_spatial",
    "cell_angular",
    "label",
    "series_label",
    "time",
    "cell_origin",
    "cell_lengths",
    "cell_angles",
    "coordinates",
    "velocities",
    "forces",
];
/// A per-atom, per-frame quantity stored as a `[frame, atom]` variable.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    pub name: String,
    /// Value of the `units` attribute; `"1"` when dimensionless. Must not be empty.
    pub units: String,
    pub long_name: String,
}

/// A per-frame scene quantity (forces on groups, energies, heat into bodies...).
/// Stored as `[frame]` when `width == 1`, else as `[frame, <name>_dim]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSpec {
    pub name: String,
    /// Value of the `units` attribute; `"1"` when dimensionless. Must not be empty.
    pub units: String,
    pub long_name: String,
    /// Number of values per frame (at least 1).
    pub width: usize,
}

impl SeriesSpec {
    pub fn new(name: &str, units: &str, long_name: &str, width: usize) -> Self {
        SeriesSpec {
            name: name.into(),
            units: units.into(),
            long_name: long_name.into(),
            width,
        }
    }
}

/// Unit names written into the `units` attributes of the built-in variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    pub length: String,
    pub time: String,
    pub mass: String,
    pub velocity: String,
    pub force: String,
    pub energy: String,
}

/// Everything fixed for the whole file, given to [`super::TrajectoryWriter::create`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryHeader {
    /// Number of particles (at least 1: in a classic file a zero-length dimension
    /// would be a second unlimited one).
    pub n_atoms: usize,
    pub title: String,
    pub program_version: String,
    pub units: Units,
    pub periodic: [bool; 3],
    pub cell_origin: [f64; 3],
    /// Cell edge lengths. Must be > 0 on a periodic axis; on a non-periodic axis
    /// the file holds 0 whatever is given here (AMBER/OVITO read 0 as "not
    /// periodic").
    pub cell_lengths: [f64; 3],
    /// Per-atom f64 fields; the first one must be `radius`.
    pub scalar_fields: Vec<FieldSpec>,
    /// Per-atom i32 fields (id, group, type, bonds...).
    pub int_fields: Vec<FieldSpec>,
    /// Per-frame scene series.
    pub series: Vec<SeriesSpec>,
    /// Column names: `(series name, one label per column)`. Written as a
    /// char variable `<name>_labels(<name>_dim, series_label)`; for a series
    /// of width 1, as its attribute `label`.
    pub series_labels: Vec<(String, Vec<String>)>,
}

/// One frame's data. Slices are borrowed; each must have the length the header
/// implies (checked by [`super::TrajectoryWriter::write_frame`]).
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    pub time: f64,
    pub coordinates: &'a [[f64; 3]],
    pub velocities: &'a [[f64; 3]],
    pub forces: &'a [[f64; 3]],
    /// Same order as `header.scalar_fields`, each of length `n_atoms`.
    pub scalars: &'a [&'a [f64]],
    /// Same order as `header.int_fields`, each of length `n_atoms`.
    pub ints: &'a [&'a [i32]],
    /// Same order as `header.series`, each of its width.
    pub series: &'a [&'a [f64]],
}
/// The reason a field or series name is refused, if it is: netCDF names,
/// conservatively (the crate reads `/` as a group path, so that in a classic
/// file `a/b` would silently define `b`).
fn refused_name(name: &str) -> Option<String> {
    let Some(first) = name.chars().next() else {
        return Some("a field or series has an empty name".into());
    };
    if !(first.is_alphanumeric() || first == '_') {
        return Some(format!(
            "`{name}`: a name must start with a letter, digit or `_`"
        ));
    }
    if name.contains('/') || name.chars().any(char::is_control) || name.ends_with(' ') {
        return Some(format!(
            "`{name}`: a name may not contain `/` or control characters nor end in a space"
        ));
    }
    if name.len() > MAX_NAME_LEN {
        return Some(format!("`{name}` is longer than {MAX_NAME_LEN} bytes"));
    }
    None
}

pub(super) fn validate_header(path: &Path, h: &TrajectoryHeader) -> Result<(), OutputError> {
    let bad = |reason: String| {
        Err(OutputError::InvalidHeader {
            path: path.to_path_buf(),
            reason,
        })
    };
    if h.n_atoms == 0 {
        return bad("n_atoms is 0: a trajectory needs at least one particle".into());
    }
    match h.scalar_fields.first() {
        Some(f) if f.name == "radius" => {}
        Some(f) => {
            return bad(format!(
                "the first scalar field must be `radius`, not `{}`",
                f.name
            ));
        }
        None => return bad("the scalar fields must start with `radius`".into()),
    }
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        if !h.cell_origin[k].is_finite() {
            return bad(format!("cell_origin on {axis} is {}", h.cell_origin[k]));
        }
        if h.periodic[k] && !(h.cell_lengths[k].is_finite() && h.cell_lengths[k] > 0.0) {
            return bad(format!(
                "periodic axis {axis} needs a cell length > 0, got {}",
                h.cell_lengths[k]
            ));
        }
    }
    let units = &h.units;
    for (what, u) in [
        ("length", &units.length),
        ("time", &units.time),
        ("mass", &units.mass),
        ("velocity", &units.velocity),
        ("force", &units.force),
        ("energy", &units.energy),
    ] {
        if u.trim().is_empty() {
            return bad(format!("the {what} unit is empty"));
        }
    }
    let mut names: Vec<&str> = Vec::new();
    let fields = h.scalar_fields.iter().chain(&h.int_fields);
    let all = fields
        .map(|f| (&f.name, &f.units))
        .chain(h.series.iter().map(|s| (&s.name, &s.units)));
    for (name, units) in all {
        if let Some(why) = refused_name(name) {
            return bad(why);
        }
        if RESERVED_NAMES.contains(&name.as_str()) {
            return bad(format!("`{name}` is a name the trajectory defines itself"));
        }
        if names.contains(&name.as_str()) {
            return bad(format!("`{name}` is defined twice"));
        }
        if units.trim().is_empty() {
            return bad(format!(
                "`{name}` has an empty unit (use \"1\" for dimensionless)"
            ));
        }
        names.push(name);
    }
    for s in &h.series {
        if s.width == 0 {
            return bad(format!("series `{}` has width 0", s.name));
        }
        for derived in [format!("{}_dim", s.name), format!("{}_labels", s.name)] {
            if names.contains(&derived.as_str()) {
                return bad(format!(
                    "`{derived}` clashes with a name derived from series `{}`",
                    s.name
                ));
            }
        }
    }
    for (k, (name, labels)) in h.series_labels.iter().enumerate() {
        let Some(s) = h.series.iter().find(|s| &s.name == name) else {
            return bad(format!("labels given for `{name}`, which is not a series"));
        };
        if labels.len() != s.width {
            return bad(format!(
                "series `{name}` has width {} but {} labels",
                s.width,
                labels.len()
            ));
        }
        if h.series_labels[..k].iter().any(|(other, _)| other == name) {
            return bad(format!("labels given twice for `{name}`"));
        }
        if labels.iter().any(|l| l.is_empty() || l.contains('\0')) {
            return bad(format!(
                "series `{name}` has an empty label or one with a NUL"
            ));
        }
    }
    Ok(())
}
