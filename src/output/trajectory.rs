//! AMBER-convention NetCDF trajectory writer (DESIGN §5).
//!
//! The file is classic netCDF with 64-bit offsets (CDF-2), the encoding the AMBER
//! trajectory convention asks for and the one every reader tried accepts (netCDF4,
//! scipy, OVITO). Layout, as `ncdump -h` would show it:
//!
//! ```text
//! dimensions:
//!     frame = UNLIMITED ; atom = N ; spatial = 3 ; cell_spatial = 3 ;
//!     cell_angular = 3 ; label = 5 ;
//!     <series>_dim = W ;           // one per per-frame series of width W > 1
//!     series_label = L ;           // only when some series has column labels
//! variables:
//!     char spatial(spatial) ;                      // "xyz"
//!     char cell_spatial(cell_spatial) ;            // "abc"
//!     char cell_angular(cell_angular, label) ;     // "alpha", "beta ", "gamma"
//!     double time(frame) ;                         // units = time unit
//!     double cell_origin(frame, cell_spatial) ;    // units = length unit
//!     double cell_lengths(frame, cell_spatial) ;   // 0 on a non-periodic axis
//!     double cell_angles(frame, cell_angular) ;    // 90, units = "degree"
//!     double coordinates(frame, atom, spatial) ;   // also velocities, forces
//!     double <scalar>(frame, atom) ;               // radius first, then the others
//!     int <int field>(frame, atom) ;               // e.g. id, group, type
//!     double <series>(frame) or (frame, <series>_dim) ;
//!     char <series>_labels(<series>_dim, series_label) ;  // NUL-padded column names
//! global attributes:
//!     Conventions = "AMBER" ; ConventionVersion = "1.0" ; program = "grit" ;
//!     programVersion ; title ; grit_status = "running " | "complete" ;
//! ```
//!
//! Every per-frame variable has a `units` (`"1"` when dimensionless) and a
//! `long_name` attribute. 2D scenes still use `spatial` = 3 (z written as given,
//! normally 0).
//!
//! Completeness: `grit_status` reads [`STATUS_RUNNING`] from creation on and is
//! rewritten in place to [`STATUS_COMPLETE`] by [`TrajectoryWriter::finish`]. Both
//! strings are 8 bytes, so the rewrite happens in data mode without growing the
//! header (netCDF-3 allows changing an existing attribute in data mode when the new
//! value is no longer than the old one). A run that dies leaves "running ".
//!
//! Every frame is followed by `sync()`, which also writes the record count into the
//! header: a reader (or a crash) sees every frame that was completely written. If
//! the process is killed in the middle of a frame, the header still holds the count
//! of the last synced frame, so the half-written frame is not visible.
//!
//! libnetcdf serialises all calls behind one lock: write from one thread.

use std::path::{Path, PathBuf};

use netcdf::types::{NcTypeDescriptor, NcVariableType};

/// Name of the global attribute that marks whether the run finished.
pub const STATUS_ATTRIBUTE: &str = "grit_status";
/// Value of [`STATUS_ATTRIBUTE`] while frames are being appended (or after a crash).
/// Same length as [`STATUS_COMPLETE`] so that it can be rewritten in place.
pub const STATUS_RUNNING: &str = "running ";
/// Value of [`STATUS_ATTRIBUTE`] once [`TrajectoryWriter::finish`] succeeded.
pub const STATUS_COMPLETE: &str = "complete";
/// Value of [`STATUS_ATTRIBUTE`] after a run stopped on an error
/// ([`TrajectoryWriter::fail`]): the frames before it are whole.
pub const STATUS_FAILED: &str = "failed  ";

/// Length of the AMBER `label` dimension (`cell_angular` names are 5 characters).
const LABEL_LEN: usize = 5;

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

/// Everything fixed for the whole file, given to [`TrajectoryWriter::create`].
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
    /// Column names for series of width > 1: `(series name, one label per column)`.
    /// Written as a char variable `<name>_labels(<name>_dim, series_label)`.
    pub series_labels: Vec<(String, Vec<String>)>,
}

/// One frame's data. Slices are borrowed; each must have the length the header
/// implies (checked by [`TrajectoryWriter::write_frame`]).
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

/// Errors of the output module; every message starts with the file path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The header cannot describe a valid file (nothing was created).
    #[error("{}: invalid trajectory header: {reason}", path.display())]
    InvalidHeader { path: PathBuf, reason: String },
    /// A frame array has the wrong length (nothing of this frame was written).
    #[error(
        "{}: frame {frame}: `{field}` has {actual} values, expected {expected}",
        path.display()
    )]
    FrameLength {
        path: PathBuf,
        frame: usize,
        field: String,
        expected: usize,
        actual: usize,
    },
    /// A frame value that cannot be written (e.g. a non-finite time).
    #[error("{}: frame {frame}: {reason}", path.display())]
    InvalidFrame {
        path: PathBuf,
        frame: usize,
        reason: String,
    },
    /// A file to continue does not fit the run.
    #[error("{}: cannot continue the run in this file: {action}", path.display())]
    Reopen { path: PathBuf, action: String },
    /// The netCDF library failed while doing `action`.
    #[error("{}: {action}: {source}", path.display())]
    Netcdf {
        path: PathBuf,
        action: String,
        #[source]
        source: netcdf::Error,
    },
}

/// NetCDF `NC_CHAR`: the crate has no built-in char type.
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct NcChar(i8);

// SAFETY: `NcChar` is a transparent one-byte type, the size of NC_CHAR, with no
// padding and no `Drop`.
unsafe impl NcTypeDescriptor for NcChar {
    fn type_descriptor() -> NcVariableType {
        NcVariableType::Char
    }
}

/// Bytes of `text`, cut or padded with `pad` to `width`.
fn chars(text: &str, width: usize, pad: u8) -> Vec<NcChar> {
    let mut bytes: Vec<u8> = text.bytes().take(width).collect();
    bytes.resize(width, pad);
    bytes.into_iter().map(|b| NcChar(b as i8)).collect()
}

/// Cell lengths as written: the box on periodic axes, 0 on the others.
fn written_cell_lengths(header: &TrajectoryHeader) -> [f64; 3] {
    std::array::from_fn(|k| {
        if header.periodic[k] {
            header.cell_lengths[k]
        } else {
            0.0
        }
    })
}

/// Writes an AMBER-convention trajectory frame by frame.
#[derive(Debug)]
pub struct TrajectoryWriter {
    file: netcdf::FileMut,
    path: PathBuf,
    header: TrajectoryHeader,
    /// Cell lengths as written (0 on non-periodic axes).
    cell_lengths: [f64; 3],
    frames: usize,
}

impl TrajectoryWriter {
    /// Creates (or overwrites) `path`, defines every dimension, variable and
    /// attribute, writes the label variables, and syncs. On failure after the file
    /// was created the half-made file is removed.
    pub fn create(path: &Path, header: TrajectoryHeader) -> Result<Self, OutputError> {
        validate_header(path, &header)?;
        let mut file =
            netcdf::create_with(path, netcdf::Options::_64BIT_OFFSET).map_err(|source| {
                OutputError::Netcdf {
                    path: path.to_path_buf(),
                    action: "cannot create the file".into(),
                    source,
                }
            })?;
        let cell_lengths = written_cell_lengths(&header);
        match define(&mut file, &header) {
            Ok(()) => Ok(Self {
                file,
                path: path.to_path_buf(),
                header,
                cell_lengths,
                frames: 0,
            }),
            Err((action, source)) => {
                drop(file);
                let _ = std::fs::remove_file(path);
                Err(OutputError::Netcdf {
                    path: path.to_path_buf(),
                    action,
                    source,
                })
            }
        }
    }

    /// Reopens a trajectory that `header` created (a restarted run) to write
    /// on from frame `frames`; frames the file holds past it are written
    /// over. Marks it running again. Refuses a file that holds fewer frames,
    /// or another number of atoms.
    pub fn reopen(
        path: &Path,
        header: TrajectoryHeader,
        frames: usize,
    ) -> Result<Self, OutputError> {
        let fail = |action: String| OutputError::Reopen {
            path: path.to_path_buf(),
            action,
        };
        let mut file = netcdf::append(path).map_err(|source| OutputError::Netcdf {
            path: path.to_path_buf(),
            action: "cannot reopen the file to continue the run".into(),
            source,
        })?;
        let held = file.dimension("frame").map_or(0, |d| d.len());
        if held < frames {
            return Err(fail(format!(
                "it holds {held} frames, fewer than the {frames} written before the checkpoint"
            )));
        }
        let atoms = file.dimension("atom").map_or(0, |d| d.len());
        if atoms != header.n_atoms {
            return Err(fail(format!(
                "it holds {atoms} atoms, the scene has {}",
                header.n_atoms
            )));
        }
        file.add_attribute(STATUS_ATTRIBUTE, STATUS_RUNNING)
            .map_err(|source| OutputError::Netcdf {
                path: path.to_path_buf(),
                action: "marking the file running".into(),
                source,
            })?;
        let cell_lengths = written_cell_lengths(&header);
        Ok(Self {
            file,
            path: path.to_path_buf(),
            header,
            cell_lengths,
            frames,
        })
    }

    /// Marks the file failed (`grit_status` = "failed  "), syncs and closes
    /// it: the frames written stay readable.
    pub fn fail(self) -> Result<(), OutputError> {
        self.close_with_status(STATUS_FAILED, "marking the file failed")
    }

    /// Rewrites `grit_status` to `status` (8 bytes, like [`STATUS_RUNNING`]:
    /// netCDF-3 rewrites it in place in data mode), syncs and closes the file.
    fn close_with_status(mut self, status: &str, action: &str) -> Result<(), OutputError> {
        let path = self.path.clone();
        let nc = |action: &str, source: netcdf::Error| OutputError::Netcdf {
            path: path.clone(),
            action: action.into(),
            source,
        };
        self.file
            .add_attribute(STATUS_ATTRIBUTE, status)
            .map_err(|e| nc(action, e))?;
        self.file.sync().map_err(|e| nc("sync", e))?;
        self.file.close().map_err(|e| nc("closing the file", e))
    }

    /// Checks every array length, appends the frame, then syncs it to disk.
    /// A length error writes nothing.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        self.check_frame(frame)?;
        let i = self.frames;
        let path = self.path.clone();
        let nc = |what: &str, source: netcdf::Error| OutputError::Netcdf {
            path: path.clone(),
            action: format!("writing frame {i}: {what}"),
            source,
        };
        let h = &self.header;
        let file = &mut self.file;

        put(file, "time", &[frame.time], [i]).map_err(|e| nc("time", e))?;
        put(file, "cell_origin", &h.cell_origin, (i, ..)).map_err(|e| nc("cell_origin", e))?;
        put(file, "cell_lengths", &self.cell_lengths, (i, ..))
            .map_err(|e| nc("cell_lengths", e))?;
        put(file, "cell_angles", &[90.0; 3], (i, ..)).map_err(|e| nc("cell_angles", e))?;
        for (name, data) in [
            ("coordinates", frame.coordinates),
            ("velocities", frame.velocities),
            ("forces", frame.forces),
        ] {
            put(file, name, data.as_flattened(), (i, .., ..)).map_err(|e| nc(name, e))?;
        }
        for (spec, data) in h.scalar_fields.iter().zip(frame.scalars) {
            put(file, &spec.name, data, (i, ..)).map_err(|e| nc(&spec.name, e))?;
        }
        for (spec, data) in h.int_fields.iter().zip(frame.ints) {
            put(file, &spec.name, data, (i, ..)).map_err(|e| nc(&spec.name, e))?;
        }
        for (spec, data) in h.series.iter().zip(frame.series) {
            if spec.width == 1 {
                put(file, &spec.name, data, [i]).map_err(|e| nc(&spec.name, e))?;
            } else {
                put(file, &spec.name, data, (i, ..)).map_err(|e| nc(&spec.name, e))?;
            }
        }
        file.sync().map_err(|e| nc("sync", e))?;
        self.frames += 1;
        Ok(())
    }

    /// Number of frames appended so far.
    pub fn frames_written(&self) -> usize {
        self.frames
    }

    /// Marks the file complete (`grit_status` = "complete"), syncs and closes it.
    pub fn finish(self) -> Result<(), OutputError> {
        self.close_with_status(STATUS_COMPLETE, "marking the file complete")
    }

    fn check_frame(&self, frame: &Frame) -> Result<(), OutputError> {
        let h = &self.header;
        let n = h.n_atoms;
        let err = |field: &str, expected: usize, actual: usize| OutputError::FrameLength {
            path: self.path.clone(),
            frame: self.frames,
            field: field.to_string(),
            expected,
            actual,
        };
        if !frame.time.is_finite() {
            return Err(OutputError::InvalidFrame {
                path: self.path.clone(),
                frame: self.frames,
                reason: format!("time is {}", frame.time),
            });
        }
        for (name, len) in [
            ("coordinates", frame.coordinates.len()),
            ("velocities", frame.velocities.len()),
            ("forces", frame.forces.len()),
        ] {
            if len != n {
                return Err(err(name, n, len));
            }
        }
        if frame.scalars.len() != h.scalar_fields.len() {
            return Err(err(
                "scalar fields (count)",
                h.scalar_fields.len(),
                frame.scalars.len(),
            ));
        }
        for (spec, data) in h.scalar_fields.iter().zip(frame.scalars) {
            if data.len() != n {
                return Err(err(&spec.name, n, data.len()));
            }
        }
        if frame.ints.len() != h.int_fields.len() {
            return Err(err(
                "int fields (count)",
                h.int_fields.len(),
                frame.ints.len(),
            ));
        }
        for (spec, data) in h.int_fields.iter().zip(frame.ints) {
            if data.len() != n {
                return Err(err(&spec.name, n, data.len()));
            }
        }
        if frame.series.len() != h.series.len() {
            return Err(err("series (count)", h.series.len(), frame.series.len()));
        }
        for (spec, data) in h.series.iter().zip(frame.series) {
            if data.len() != spec.width {
                return Err(err(&spec.name, spec.width, data.len()));
            }
        }
        Ok(())
    }
}

/// `put_values` on the variable `name`.
fn put<T, E>(
    file: &mut netcdf::FileMut,
    name: &str,
    data: &[T],
    extents: E,
) -> Result<(), netcdf::Error>
where
    T: NcTypeDescriptor,
    E: TryInto<netcdf::Extents>,
    E::Error: Into<netcdf::Error>,
{
    let mut var = file
        .variable_mut(name)
        .ok_or_else(|| netcdf::Error::NotFound(format!("variable {name}")))?;
    var.put_values(data, extents)
}

/// netCDF names, conservatively: the crate reads `/` as a group path (in a classic
/// file `a/b` would silently define `b`), so it is refused here with the rest.
fn check_name(name: &str) -> Result<(), String> {
    let Some(first) = name.chars().next() else {
        return Err("a field or series has an empty name".into());
    };
    if !(first.is_alphanumeric() || first == '_') {
        return Err(format!(
            "`{name}`: a name must start with a letter, digit or `_`"
        ));
    }
    if name.contains('/') || name.chars().any(char::is_control) || name.ends_with(' ') {
        return Err(format!(
            "`{name}`: a name may not contain `/` or control characters nor end in a space"
        ));
    }
    if name.len() > MAX_NAME_LEN {
        return Err(format!("`{name}` is longer than {MAX_NAME_LEN} bytes"));
    }
    Ok(())
}

fn validate_header(path: &Path, h: &TrajectoryHeader) -> Result<(), OutputError> {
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
        if let Err(why) = check_name(name) {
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
        if s.width == 1 {
            return bad(format!("labels given for `{name}`, a series of width 1"));
        }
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

type DefineError = (String, netcdf::Error);

/// Defines the whole file, leaves define mode, writes the label variables and the
/// first sync.
fn define(file: &mut netcdf::FileMut, h: &TrajectoryHeader) -> Result<(), DefineError> {
    fn at<T>(action: impl Into<String>, r: Result<T, netcdf::Error>) -> Result<T, DefineError> {
        r.map_err(|e| (action.into(), e))
    }
    fn var_attrs(
        var: &mut netcdf::VariableMut,
        units: &str,
        long_name: &str,
    ) -> Result<(), netcdf::Error> {
        var.put_attribute("units", units)?;
        var.put_attribute("long_name", long_name)?;
        Ok(())
    }
    fn data_var<T: NcTypeDescriptor>(
        file: &mut netcdf::FileMut,
        name: &str,
        dims: &[&str],
        units: &str,
        long_name: &str,
    ) -> Result<(), DefineError> {
        let mut var = at(
            format!("defining variable `{name}`"),
            file.add_variable::<T>(name, dims),
        )?;
        at(
            format!("attributes of `{name}`"),
            var_attrs(&mut var, units, long_name),
        )
    }

    // Global attributes.
    for (name, value) in [
        ("Conventions", "AMBER"),
        ("ConventionVersion", "1.0"),
        ("program", "grit"),
        ("programVersion", h.program_version.as_str()),
        ("title", h.title.as_str()),
        (STATUS_ATTRIBUTE, STATUS_RUNNING),
    ] {
        at(
            format!("global attribute `{name}`"),
            file.add_attribute(name, value),
        )?;
    }

    // Dimensions.
    at("dimension `frame`", file.add_unlimited_dimension("frame"))?;
    for (name, len) in [
        ("atom", h.n_atoms),
        ("spatial", 3),
        ("cell_spatial", 3),
        ("cell_angular", 3),
        ("label", LABEL_LEN),
    ] {
        at(format!("dimension `{name}`"), file.add_dimension(name, len))?;
    }
    for s in h.series.iter().filter(|s| s.width > 1) {
        let dim = format!("{}_dim", s.name);
        at(
            format!("dimension `{dim}`"),
            file.add_dimension(&dim, s.width),
        )?;
    }
    let label_width = h
        .series_labels
        .iter()
        .flat_map(|(_, labels)| labels.iter().map(String::len))
        .max();
    if let Some(width) = label_width {
        at(
            "dimension `series_label`",
            file.add_dimension("series_label", width),
        )?;
    }

    // Label variables.
    for (name, dims, long_name) in [
        ("spatial", &["spatial"][..], "spatial axes"),
        ("cell_spatial", &["cell_spatial"][..], "cell edges"),
        (
            "cell_angular",
            &["cell_angular", "label"][..],
            "cell angles",
        ),
    ] {
        let mut var = at(
            format!("defining variable `{name}`"),
            file.add_variable::<NcChar>(name, dims),
        )?;
        at(
            format!("attributes of `{name}`"),
            var.put_attribute("long_name", long_name),
        )?;
    }
    for (name, _) in &h.series_labels {
        let var_name = format!("{name}_labels");
        let dim = format!("{name}_dim");
        let mut var = at(
            format!("defining variable `{var_name}`"),
            file.add_variable::<NcChar>(&var_name, &[&dim, "series_label"]),
        )?;
        at(
            format!("attributes of `{var_name}`"),
            var.put_attribute("long_name", format!("column names of {name}")),
        )?;
    }

    // Per-frame variables.
    let u = &h.units;
    data_var::<f64>(file, "time", &["frame"], &u.time, "simulation time")?;
    data_var::<f64>(
        file,
        "cell_origin",
        &["frame", "cell_spatial"],
        &u.length,
        "cell origin",
    )?;
    data_var::<f64>(
        file,
        "cell_lengths",
        &["frame", "cell_spatial"],
        &u.length,
        "cell lengths",
    )?;
    data_var::<f64>(
        file,
        "cell_angles",
        &["frame", "cell_angular"],
        "degree",
        "cell angles",
    )?;
    let per_atom_vec = ["frame", "atom", "spatial"];
    data_var::<f64>(
        file,
        "coordinates",
        &per_atom_vec,
        &u.length,
        "particle positions",
    )?;
    data_var::<f64>(
        file,
        "velocities",
        &per_atom_vec,
        &u.velocity,
        "particle velocities",
    )?;
    data_var::<f64>(
        file,
        "forces",
        &per_atom_vec,
        &u.force,
        "forces on particles",
    )?;
    for f in &h.scalar_fields {
        data_var::<f64>(file, &f.name, &["frame", "atom"], &f.units, &f.long_name)?;
    }
    for f in &h.int_fields {
        data_var::<i32>(file, &f.name, &["frame", "atom"], &f.units, &f.long_name)?;
    }
    for s in &h.series {
        if s.width == 1 {
            data_var::<f64>(file, &s.name, &["frame"], &s.units, &s.long_name)?;
        } else {
            let dim = format!("{}_dim", s.name);
            data_var::<f64>(file, &s.name, &["frame", &dim], &s.units, &s.long_name)?;
        }
    }

    at("leaving define mode", file.enddef())?;

    // Label values (data mode).
    at(
        "writing `spatial`",
        put(file, "spatial", &chars("xyz", 3, b' '), ..),
    )?;
    at(
        "writing `cell_spatial`",
        put(file, "cell_spatial", &chars("abc", 3, b' '), ..),
    )?;
    let angular: Vec<NcChar> = ["alpha", "beta", "gamma"]
        .iter()
        .flat_map(|s| chars(s, LABEL_LEN, b' '))
        .collect();
    at(
        "writing `cell_angular`",
        put(file, "cell_angular", &angular, (.., ..)),
    )?;
    if let Some(width) = label_width {
        for (name, labels) in &h.series_labels {
            let var_name = format!("{name}_labels");
            let data: Vec<NcChar> = labels.iter().flat_map(|l| chars(l, width, 0)).collect();
            at(
                format!("writing `{var_name}`"),
                put(file, &var_name, &data, (.., ..)),
            )?;
        }
    }
    at("sync", file.sync())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A unique path in the temp dir, removed on drop.
    struct TempPath(PathBuf);
    impl TempPath {
        fn new(tag: &str) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let name = format!("grit-trajectory-{}-{tag}-{n}.nc", std::process::id());
            let path = std::env::temp_dir().join(name);
            let _ = std::fs::remove_file(&path);
            Self(path)
        }
    }
    impl Drop for TempPath {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    fn field(name: &str, units: &str, long_name: &str) -> FieldSpec {
        FieldSpec {
            name: name.into(),
            units: units.into(),
            long_name: long_name.into(),
        }
    }

    fn series(name: &str, units: &str, long_name: &str, width: usize) -> SeriesSpec {
        SeriesSpec {
            name: name.into(),
            units: units.into(),
            long_name: long_name.into(),
            width,
        }
    }

    fn si() -> Units {
        Units {
            length: "m".into(),
            time: "s".into(),
            mass: "kg".into(),
            velocity: "m/s".into(),
            force: "N".into(),
            energy: "J".into(),
        }
    }

    fn header(n_atoms: usize) -> TrajectoryHeader {
        TrajectoryHeader {
            n_atoms,
            title: "unit test".into(),
            program_version: "0.1.0".into(),
            units: si(),
            periodic: [true, false, false],
            cell_origin: [-1.0, -2.0, -3.0],
            cell_lengths: [0.5, 7.0, 7.0],
            scalar_fields: vec![
                field("radius", "m", "particle radius"),
                field("temperature", "K", "particle temperature"),
            ],
            int_fields: vec![
                field("id", "1", "particle identifier"),
                field("group", "1", "particle group"),
            ],
            series: vec![
                series("kinetic_energy", "J", "total kinetic energy", 1),
                series("group_force", "N", "force on each group", 6),
            ],
            series_labels: vec![(
                "group_force".into(),
                ["g0_x", "g0_y", "g0_z", "g1_x", "g1_y", "g1_z"]
                    .map(String::from)
                    .to_vec(),
            )],
        }
    }

    struct Data {
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        f: Vec<[f64; 3]>,
        radius: Vec<f64>,
        temperature: Vec<f64>,
        id: Vec<i32>,
        group: Vec<i32>,
        energy: Vec<f64>,
        group_force: Vec<f64>,
    }

    fn data(k: usize) -> Data {
        let s = k as f64;
        Data {
            x: (0..3).map(|a| [a as f64 + s, 0.25 * s, -1.5]).collect(),
            v: (0..3).map(|a| [1.0, -(a as f64), s]).collect(),
            f: (0..3).map(|a| [0.0, 9.81 * a as f64, s]).collect(),
            radius: vec![0.001, 0.002, 0.003],
            temperature: vec![300.0 + s, 301.0, 302.0],
            id: vec![1, 2, 3],
            group: vec![0, 1, k as i32],
            energy: vec![0.5 * s],
            group_force: (0..6).map(|c| c as f64 + 10.0 * s).collect(),
        }
    }

    fn write(w: &mut TrajectoryWriter, time: f64, d: &Data) -> Result<(), OutputError> {
        w.write_frame(&Frame {
            time,
            coordinates: &d.x,
            velocities: &d.v,
            forces: &d.f,
            scalars: &[&d.radius, &d.temperature],
            ints: &[&d.id, &d.group],
            series: &[&d.energy, &d.group_force],
        })
    }

    fn text_attr(file: &netcdf::File, name: &str) -> String {
        match file.attribute(name).expect(name).value().unwrap() {
            netcdf::AttributeValue::Str(s) => s,
            other => panic!("{name} is not text: {other:?}"),
        }
    }

    fn var_text_attr(var: &netcdf::Variable, name: &str) -> String {
        match var.attribute_value(name).expect(name).unwrap() {
            netcdf::AttributeValue::Str(s) => s,
            other => panic!("{name} is not text: {other:?}"),
        }
    }

    fn read_chars(file: &netcdf::File, name: &str) -> String {
        let var = file.variable(name).expect(name);
        let raw: Vec<NcChar> = var.get_values(..).unwrap();
        raw.iter().map(|c| c.0 as u8 as char).collect()
    }

    #[test]
    fn writes_an_amber_trajectory() {
        let tmp = TempPath::new("roundtrip");
        let mut w = TrajectoryWriter::create(&tmp.0, header(3)).unwrap();
        let (d0, d1) = (data(0), data(1));
        write(&mut w, 0.0, &d0).unwrap();
        write(&mut w, 1.0e-4, &d1).unwrap();
        assert_eq!(w.frames_written(), 2);

        // Classic 64-bit offset: the file starts with "CDF\x02".
        let magic = std::fs::read(&tmp.0).unwrap();
        assert_eq!(&magic[..4], b"CDF\x02");

        // Readable while the writer is still open, and marked as running.
        {
            let file = netcdf::open(&tmp.0).unwrap();
            assert_eq!(text_attr(&file, STATUS_ATTRIBUTE), STATUS_RUNNING);
            assert_eq!(file.dimension_len("frame"), Some(2));
        }
        w.finish().unwrap();

        let file = netcdf::open(&tmp.0).unwrap();
        assert_eq!(text_attr(&file, STATUS_ATTRIBUTE), STATUS_COMPLETE);
        assert_eq!(text_attr(&file, "Conventions"), "AMBER");
        assert_eq!(text_attr(&file, "ConventionVersion"), "1.0");
        assert_eq!(text_attr(&file, "program"), "grit");
        assert_eq!(text_attr(&file, "programVersion"), "0.1.0");
        assert_eq!(text_attr(&file, "title"), "unit test");

        let frame_dim = file.dimension("frame").unwrap();
        assert!(frame_dim.is_unlimited());
        assert_eq!(frame_dim.len(), 2);
        for (name, len) in [
            ("atom", 3),
            ("spatial", 3),
            ("cell_spatial", 3),
            ("cell_angular", 3),
            ("label", LABEL_LEN),
            ("group_force_dim", 6),
            ("series_label", 4),
        ] {
            assert_eq!(file.dimension_len(name), Some(len), "dimension {name}");
        }

        assert_eq!(read_chars(&file, "spatial"), "xyz");
        assert_eq!(read_chars(&file, "cell_spatial"), "abc");
        assert_eq!(read_chars(&file, "cell_angular"), "alphabeta gamma");
        assert_eq!(
            read_chars(&file, "group_force_labels"),
            "g0_xg0_yg0_zg1_xg1_yg1_z"
        );

        // Units and long names on every per-frame variable.
        let expected_units = [
            ("time", "s"),
            ("cell_origin", "m"),
            ("cell_lengths", "m"),
            ("cell_angles", "degree"),
            ("coordinates", "m"),
            ("velocities", "m/s"),
            ("forces", "N"),
            ("radius", "m"),
            ("temperature", "K"),
            ("id", "1"),
            ("group", "1"),
            ("kinetic_energy", "J"),
            ("group_force", "N"),
        ];
        for (name, units) in expected_units {
            let var = file.variable(name).expect(name);
            assert_eq!(var_text_attr(&var, "units"), units, "units of {name}");
            assert!(
                !var_text_attr(&var, "long_name").is_empty(),
                "long_name of {name}"
            );
        }
        for var in file.variables() {
            if var.dimensions().first().map(|d| d.name()) == Some("frame".to_string()) {
                assert!(
                    var.attribute("units").is_some(),
                    "{} has no units",
                    var.name()
                );
            }
        }
        let coords = file.variable("coordinates").unwrap();
        assert_eq!(
            coords.vartype(),
            NcVariableType::Float(netcdf::types::FloatType::F64)
        );
        let dims: Vec<String> = coords.dimensions().iter().map(|d| d.name()).collect();
        assert_eq!(dims, ["frame", "atom", "spatial"]);

        // Values of frame 1.
        let get =
            |name: &str| -> Vec<f64> { file.variable(name).unwrap().get_values((1, ..)).unwrap() };
        let get3 = |name: &str| -> Vec<f64> {
            file.variable(name)
                .unwrap()
                .get_values((1, .., ..))
                .unwrap()
        };
        assert_eq!(get3("coordinates"), d1.x.as_flattened());
        assert_eq!(get3("velocities"), d1.v.as_flattened());
        assert_eq!(get3("forces"), d1.f.as_flattened());
        assert_eq!(get("radius"), d1.radius);
        assert_eq!(get("temperature"), d1.temperature);
        assert_eq!(get("cell_origin"), [-1.0, -2.0, -3.0]);
        assert_eq!(get("cell_lengths"), [0.5, 0.0, 0.0]);
        assert_eq!(get("cell_angles"), [90.0; 3]);
        assert_eq!(get("group_force"), d1.group_force);
        let group: Vec<i32> = file.variable("group").unwrap().get_values((1, ..)).unwrap();
        assert_eq!(group, d1.group);
        let time: Vec<f64> = file.variable("time").unwrap().get_values(..).unwrap();
        assert_eq!(time, [0.0, 1.0e-4]);
        let energy: Vec<f64> = file
            .variable("kinetic_energy")
            .unwrap()
            .get_values(..)
            .unwrap();
        assert_eq!(energy, [0.0, 0.5]);
        let x0: Vec<f64> = coords.get_values((0, .., ..)).unwrap();
        assert_eq!(x0, d0.x.as_flattened());
    }

    #[test]
    fn unfinished_file_stays_running_and_readable() {
        let tmp = TempPath::new("unfinished");
        let mut w = TrajectoryWriter::create(&tmp.0, header(3)).unwrap();
        write(&mut w, 0.0, &data(0)).unwrap();
        drop(w); // as if the run stopped without finish()
        let file = netcdf::open(&tmp.0).unwrap();
        assert_eq!(text_attr(&file, STATUS_ATTRIBUTE), STATUS_RUNNING);
        assert_eq!(file.dimension_len("frame"), Some(1));
    }

    #[test]
    fn refuses_wrong_lengths_and_writes_nothing() {
        let tmp = TempPath::new("refusal");
        let mut w = TrajectoryWriter::create(&tmp.0, header(3)).unwrap();
        let mut d = data(0);
        d.temperature.pop();
        let err = write(&mut w, 0.0, &d).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("`temperature`"), "{msg}");
        assert!(msg.contains("expected 3"), "{msg}");
        assert!(msg.contains(&tmp.0.display().to_string()), "{msg}");
        assert!(matches!(err, OutputError::FrameLength { frame: 0, .. }));

        let mut d = data(0);
        d.x.push([0.0; 3]);
        let msg = write(&mut w, 0.0, &d).unwrap_err().to_string();
        assert!(
            msg.contains("`coordinates`") && msg.contains("4 values"),
            "{msg}"
        );

        let mut d = data(0);
        d.group_force.pop();
        let msg = write(&mut w, 0.0, &d).unwrap_err().to_string();
        assert!(
            msg.contains("`group_force`") && msg.contains("expected 6"),
            "{msg}"
        );

        let msg = write(&mut w, f64::NAN, &data(0)).unwrap_err().to_string();
        assert!(msg.contains("time"), "{msg}");

        assert_eq!(w.frames_written(), 0);
        w.finish().unwrap();
        let file = netcdf::open(&tmp.0).unwrap();
        assert_eq!(file.dimension_len("frame"), Some(0));
    }

    #[test]
    fn refuses_bad_headers_without_creating_a_file() {
        let tmp = TempPath::new("badheader");
        let mut h = header(3);
        h.scalar_fields.remove(0);
        let msg = TrajectoryWriter::create(&tmp.0, h).unwrap_err().to_string();
        assert!(msg.contains("radius"), "{msg}");
        assert!(!tmp.0.exists());

        let mut h = header(3);
        h.int_fields.push(field("forces", "N", "clash"));
        let msg = TrajectoryWriter::create(&tmp.0, h).unwrap_err().to_string();
        assert!(msg.contains("`forces`"), "{msg}");

        let mut h = header(3);
        h.series_labels[0].1.pop();
        let msg = TrajectoryWriter::create(&tmp.0, h).unwrap_err().to_string();
        assert!(
            msg.contains("group_force") && msg.contains("5 labels"),
            "{msg}"
        );

        let mut h = header(3);
        h.scalar_fields[1].units.clear();
        let msg = TrajectoryWriter::create(&tmp.0, h).unwrap_err().to_string();
        assert!(
            msg.contains("`temperature`") && msg.contains("unit"),
            "{msg}"
        );

        let msg = TrajectoryWriter::create(&tmp.0, header(0))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("n_atoms"), "{msg}");
        assert!(!tmp.0.exists());
    }

    #[test]
    fn removes_a_half_made_file() {
        let tmp = TempPath::new("halfmade");
        // Passes the header checks, but a CDF-2 record variable is limited to 4 GiB
        // per record: 2^28 atoms x 3 x 8 bytes of coordinates is 6 GiB, refused
        // by libnetcdf at enddef, after the file was created.
        let err = TrajectoryWriter::create(&tmp.0, header(1 << 28)).unwrap_err();
        assert!(matches!(err, OutputError::Netcdf { .. }), "{err}");
        assert!(err.to_string().contains("define mode"), "{err}");
        assert!(!tmp.0.exists(), "the half-made file was left behind");
    }

    #[test]
    fn refuses_names_the_crate_would_misread() {
        let tmp = TempPath::new("slash");
        let mut h = header(3);
        h.int_fields
            .push(field("bad/name", "1", "would define `name`"));
        let msg = TrajectoryWriter::create(&tmp.0, h).unwrap_err().to_string();
        assert!(msg.contains("bad/name"), "{msg}");
        assert!(!tmp.0.exists());
    }

    #[test]
    fn fails_on_an_unwritable_path() {
        let dir = TempPath::new("nodir");
        let path = dir.0.join("inner.nc");
        let err = TrajectoryWriter::create(&path, header(1)).unwrap_err();
        assert!(err.to_string().contains("inner.nc"), "{err}");
    }
}
