//! Reads a grit trajectory back: per-frame series (with their units and
//! column labels) and per-particle variables, for `grit plot` and `grit study`.

use std::path::{Path, PathBuf};

/// A trajectory that cannot be read as grit wrote it; every message starts
/// with the file's path.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{}: no such file", path.display())]
    NotFound { path: PathBuf },
    #[error("{}: cannot read the file", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: is a folder, not a trajectory", path.display())]
    Folder { path: PathBuf },
    #[error("{}: cannot read it as a NetCDF trajectory", path.display())]
    NotNetcdf {
        path: PathBuf,
        #[source]
        source: netcdf::Error,
    },
    /// The file lacks the `frame` dimension or the `time` variable.
    #[error("{}: not a grit trajectory (no {missing})", path.display())]
    NotGrit {
        path: PathBuf,
        missing: &'static str,
    },
    /// The file is cut short or its header is damaged
    /// ([`super::integrity::check`]).
    #[error("{}: the trajectory is damaged: {why}", path.display())]
    Damaged {
        path: PathBuf,
        why: String,
        /// Frames that are whole (0 when the header itself is damaged).
        readable: u64,
    },
    #[error("{}: the trajectory has no frames yet", path.display())]
    NoFrames { path: PathBuf },
    #[error("{}: no variable `{name}`", path.display())]
    NoVariable { path: PathBuf, name: String },
    #[error(
        "{}: `{name}` has dimensions ({dims}), expected (frame) or (frame, {name}_dim)",
        path.display()
    )]
    NotSeries {
        path: PathBuf,
        name: String,
        dims: String,
    },
    #[error("{}: `{name}` is not a per-particle variable", path.display())]
    NotPerParticle { path: PathBuf, name: String },
    #[error("{}: cannot read `{name}`", path.display())]
    Variable {
        path: PathBuf,
        name: String,
        #[source]
        source: netcdf::Error,
    },
    #[error(
        "{}: `{name}` has {found} values, expected {frames} frames × {width}",
        path.display()
    )]
    SeriesLength {
        path: PathBuf,
        name: String,
        found: usize,
        frames: usize,
        width: usize,
    },
    #[error("{}: `{name}` has {found} values for {particles} particles", path.display())]
    ParticleCount {
        path: PathBuf,
        name: String,
        found: usize,
        particles: usize,
    },
    #[error("{}: the particle variables differ in length", path.display())]
    ParticleLengths { path: PathBuf },
}

/// An open grit trajectory.
pub struct Trajectory {
    path: PathBuf,
    file: netcdf::File,
    frames: usize,
}

/// A per-frame series read whole: `rows[frame][column]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    /// The `units` attribute (empty when there is none).
    pub units: String,
    /// One name per column: the `<name>_labels` variable (width 1: the
    /// variable's attribute `label`), else `name` (width 1) or `name[k]`.
    pub labels: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Series {
    pub fn width(&self) -> usize {
        self.labels.len()
    }

    /// Values of column `k`, one per frame.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// One frame's particles as the disc figures draw them: (x, z), radius,
/// `state`, `type`, and `temperature` where the file has it.
#[derive(Debug, Clone)]
pub struct Particles {
    pub xz: Vec<(f64, f64)>,
    pub radius: Vec<f64>,
    pub state: Vec<i32>,
    pub kind: Vec<i32>,
    /// Particle temperatures (K), in a coupled run's file only.
    pub temperature: Option<Vec<f64>>,
    pub time: f64,
}

/// Refuses a trajectory whose file is cut short or whose header is
/// damaged, saying how many frames are whole.
pub fn damage(path: &Path) -> Result<(), ReadError> {
    use super::integrity::{Integrity, check};
    let damaged = |why: String, readable: u64| ReadError::Damaged {
        path: path.to_path_buf(),
        why,
        readable,
    };
    match check(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })? {
        Integrity::CutShort {
            records,
            readable,
            size,
            needed,
        } => Err(damaged(
            format!(
                "it is cut short ({size} bytes of the {needed} its header promises): \
                 {readable} of its {records} frames can be read"
            ),
            readable,
        )),
        Integrity::BadHeader { size, why } => Err(damaged(
            format!(
                "its NetCDF header is damaged ({why}; the file has {size} bytes): no frame can be read"
            ),
            0,
        )),
        Integrity::Whole { .. } | Integrity::NotClassic => Ok(()),
    }
}

/// A per-particle variable of the file: dimensions `(frame, atom)` (one
/// component) or `(frame, atom, spatial)` (three).
#[derive(Debug, Clone, PartialEq)]
pub struct AtomVariable {
    pub name: String,
    /// The `units` attribute (empty when there is none).
    pub units: String,
    /// 1 or 3 values per particle.
    pub components: usize,
    /// Stored as an integer type (read with [`Trajectory::atom_ints`]), else
    /// as floating point ([`Trajectory::atom_floats`]).
    pub integer: bool,
}

impl Trajectory {
    /// Opens `path`; refuses anything that is not a readable NetCDF file with a
    /// `frame` dimension, a `time` variable and at least one frame.
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let at = || path.to_path_buf();
        match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(ReadError::NotFound { path: at() });
            }
            Err(source) => return Err(ReadError::Io { path: at(), source }),
            Ok(m) if m.is_dir() => return Err(ReadError::Folder { path: at() }),
            Ok(_) => {}
        }
        damage(path)?;
        let file =
            netcdf::open(path).map_err(|source| ReadError::NotNetcdf { path: at(), source })?;
        let frames = file.dimension_len("frame").ok_or(ReadError::NotGrit {
            path: at(),
            missing: "`frame` dimension",
        })?;
        if file.variable("time").is_none() {
            return Err(ReadError::NotGrit {
                path: at(),
                missing: "`time` variable",
            });
        }
        if frames == 0 {
            return Err(ReadError::NoFrames { path: at() });
        }
        Ok(Self {
            path: path.to_path_buf(),
            file,
            frames,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The global attribute `title`, trimmed, if the file has one.
    pub fn title(&self) -> Option<String> {
        match self.file.attribute("title")?.value().ok()? {
            netcdf::AttributeValue::Str(s) => Some(s.trim().to_string()),
            _ => None,
        }
    }

    /// The `long_name` attribute of the variable `name`, trimmed, if it has one.
    pub fn long_name(&self, name: &str) -> Option<String> {
        match self.file.variable(name)?.attribute_value("long_name")? {
            Ok(netcdf::AttributeValue::Str(s)) => Some(s.trim().to_string()),
            _ => None,
        }
    }

    /// Whether the file has a variable `name`.
    pub fn has(&self, name: &str) -> bool {
        self.file.variable(name).is_some()
    }

    /// The `time` variable as a series of width 1.
    pub fn time(&self) -> Result<Series, ReadError> {
        self.series("time")
    }

    fn variable(&self, name: &str) -> Result<netcdf::Variable<'_>, ReadError> {
        self.file
            .variable(name)
            .ok_or_else(|| ReadError::NoVariable {
                path: self.path.clone(),
                name: name.to_string(),
            })
    }

    fn read_failed(&self, name: &str) -> impl FnOnce(netcdf::Error) -> ReadError {
        let (path, name) = (self.path.clone(), name.to_string());
        move |source| ReadError::Variable { path, name, source }
    }

    /// Reads the per-frame series `name`: `(frame)` or `(frame, <name>_dim)`.
    pub fn series(&self, name: &str) -> Result<Series, ReadError> {
        let var = self.variable(name)?;
        let dims: Vec<(String, usize)> = var
            .dimensions()
            .iter()
            .map(|d| (d.name(), d.len()))
            .collect();
        let width = match dims.as_slice() {
            [(f, _)] if f == "frame" => 1,
            [(f, _), (_, w)] if f == "frame" && *w > 0 => *w,
            _ => {
                let shape: Vec<&str> = dims.iter().map(|(n, _)| n.as_str()).collect();
                return Err(ReadError::NotSeries {
                    path: self.path.clone(),
                    name: name.to_string(),
                    dims: shape.join(", "),
                });
            }
        };
        let flat: Vec<f64> = var.get_values(..).map_err(self.read_failed(name))?;
        if flat.len() != self.frames * width {
            return Err(ReadError::SeriesLength {
                path: self.path.clone(),
                name: name.to_string(),
                found: flat.len(),
                frames: self.frames,
                width,
            });
        }
        let units = match var.attribute_value("units") {
            Some(Ok(netcdf::AttributeValue::Str(s))) => s.trim().to_string(),
            _ => String::new(),
        };
        let labels = if width == 1 {
            match var.attribute_value("label") {
                Some(Ok(netcdf::AttributeValue::Str(s))) if !s.trim().is_empty() => {
                    vec![s.trim().to_string()]
                }
                _ => default_labels(name, 1),
            }
        } else {
            self.labels(name, width)
                .unwrap_or_else(|| default_labels(name, width))
        };
        Ok(Series {
            name: name.to_string(),
            units,
            labels,
            rows: flat.chunks(width).map(<[f64]>::to_vec).collect(),
        })
    }

    /// The per-particle variable `name` of `frame` (`(frame, atom)` or
    /// `(frame, atom, spatial)`), in file order, with the particle ids
    /// (`id`) beside it: `(ids, values)`, `values` holding one or three per id.
    pub fn atom_values(&self, name: &str, frame: usize) -> Result<(Vec<i32>, Vec<f64>), ReadError> {
        let var = self.variable(name)?;
        let values: Vec<f64> = match var.dimensions().len() {
            2 => var.get_values((frame, ..)),
            3 => var.get_values((frame, .., ..)),
            _ => {
                return Err(ReadError::NotPerParticle {
                    path: self.path.clone(),
                    name: name.to_string(),
                });
            }
        }
        .map_err(self.read_failed(name))?;
        let ids: Vec<i32> = self
            .variable("id")?
            .get_values((frame, ..))
            .map_err(self.read_failed("id"))?;
        if ids.is_empty() || !values.len().is_multiple_of(ids.len()) {
            return Err(ReadError::ParticleCount {
                path: self.path.clone(),
                name: name.to_string(),
                found: values.len(),
                particles: ids.len(),
            });
        }
        Ok((ids, values))
    }

    /// Every per-particle variable (`(frame, atom)` or `(frame, atom,
    /// spatial)`, numeric), in file order.
    pub fn atom_variables(&self) -> Vec<AtomVariable> {
        use netcdf::types::NcVariableType;
        self.file
            .variables()
            .filter_map(|var| {
                let dims: Vec<String> = var.dimensions().iter().map(|d| d.name()).collect();
                let components = match dims.iter().map(String::as_str).collect::<Vec<_>>()[..] {
                    ["frame", "atom"] => 1,
                    ["frame", "atom", "spatial"] => 3,
                    _ => return None,
                };
                let integer = match var.vartype() {
                    NcVariableType::Int(_) => true,
                    NcVariableType::Float(_) => false,
                    _ => return None,
                };
                let units = match var.attribute_value("units") {
                    Some(Ok(netcdf::AttributeValue::Str(s))) => s.trim().to_string(),
                    _ => String::new(),
                };
                Some(AtomVariable {
                    name: var.name(),
                    units,
                    components,
                    integer,
                })
            })
            .collect()
    }

    /// The number of particles (the `atom` dimension; 0 when absent).
    pub fn atoms(&self) -> usize {
        self.file.dimension_len("atom").unwrap_or(0)
    }

    /// The values of `var` at `frame` as floating point, `var.components`
    /// per particle, checked against the particle count.
    pub fn atom_floats(&self, var: &AtomVariable, frame: usize) -> Result<Vec<f64>, ReadError> {
        self.atom_read(var, frame)
    }

    /// The values of the integer variable `var` at `frame`, `var.components`
    /// per particle, checked against the particle count.
    pub fn atom_ints(&self, var: &AtomVariable, frame: usize) -> Result<Vec<i32>, ReadError> {
        self.atom_read(var, frame)
    }

    fn atom_read<T: netcdf::NcTypeDescriptor + Copy>(
        &self,
        var: &AtomVariable,
        frame: usize,
    ) -> Result<Vec<T>, ReadError> {
        let v = self.variable(&var.name)?;
        let values: Vec<T> = match var.components {
            1 => v.get_values((frame, ..)),
            _ => v.get_values((frame, .., ..)),
        }
        .map_err(self.read_failed(&var.name))?;
        let particles = self.atoms();
        if values.len() != particles * var.components {
            return Err(ReadError::ParticleCount {
                path: self.path.clone(),
                name: var.name.clone(),
                found: values.len(),
                particles,
            });
        }
        Ok(values)
    }

    /// The particles of `frame` for the disc figures (`type` 0 when absent).
    pub fn particles(&self, frame: usize) -> Result<Particles, ReadError> {
        let coords: Vec<f64> = self
            .variable("coordinates")?
            .get_values((frame, .., ..))
            .map_err(self.read_failed("coordinates"))?;
        let per_atom = |name: &str| -> Result<Vec<f64>, ReadError> {
            self.variable(name)?
                .get_values((frame, ..))
                .map_err(self.read_failed(name))
        };
        let ints = |name: &str| -> Result<Vec<i32>, ReadError> {
            self.variable(name)?
                .get_values((frame, ..))
                .map_err(self.read_failed(name))
        };
        let radius = per_atom("radius")?;
        let state = ints("state")?;
        let kind = if self.has("type") {
            ints("type")?
        } else {
            vec![0; radius.len()]
        };
        let temperature = if self.has("temperature") {
            Some(per_atom("temperature")?)
        } else {
            None
        };
        let n = radius.len();
        if coords.len() != 3 * n
            || state.len() != n
            || kind.len() != n
            || temperature.as_ref().is_some_and(|t| t.len() != n)
        {
            return Err(ReadError::ParticleLengths {
                path: self.path.clone(),
            });
        }
        let time = self.time()?.rows[frame][0];
        Ok(Particles {
            xz: coords.chunks(3).map(|c| (c[0], c[2])).collect(),
            radius,
            state,
            kind,
            temperature,
            time,
        })
    }

    /// Column names from `char <name>_labels(<name>_dim, series_label)`, if the
    /// variable is there and holds `width` names.
    fn labels(&self, name: &str, width: usize) -> Option<Vec<String>> {
        let var = self.file.variable(&format!("{name}_labels"))?;
        let [rows, len] = var.dimensions() else {
            return None;
        };
        let (rows, len) = (rows.len(), len.len());
        if rows != width || len == 0 {
            return None;
        }
        let raw = var.get_raw_values(..).ok()?;
        if raw.len() != rows * len {
            return None;
        }
        let labels: Vec<String> = raw
            .chunks(len)
            .map(|c| {
                String::from_utf8_lossy(c)
                    .trim_end_matches(['\0', ' '])
                    .to_string()
            })
            .collect();
        (!labels.iter().any(String::is_empty)).then_some(labels)
    }
}

/// Column names of a series without a `<name>_labels` variable (or, of
/// width 1, without a `label` attribute: files before 2026-12).
pub fn default_labels(name: &str, width: usize) -> Vec<String> {
    if width == 1 {
        vec![name.to_string()]
    } else {
        (0..width).map(|k| format!("{name}[{k}]")).collect()
    }
}
