//! `grit fmu`: a scene's units as FMI 2.0 co-simulation FMUs, and the
//! unpacked FMU folders `grit run --units shared` loads.
//!
//! An FMU is a zip of `modelDescription.xml` (generated from the unit's own
//! variable list, start values read from the unit), the shared library under
//! `binaries/linux64/<modelIdentifier>.so`, and `resources/`: the unit's
//! description (`mechanical.json` / `thermal.json`, every particle as the
//! scene loader generated it) and the scene file itself, for reference. The
//! exported unit reads its description from the resource location it is given
//! at instantiation. `documentation/grit_fmi2.h` is the C header of the
//! exported functions.

use std::io::Write;
use std::path::{Path, PathBuf};

use grit_coupling::fmi2::description::{ModelInfo, model_description};
use grit_coupling::{Unit, UnitError};
use grit_mechanical::MechanicalSolver;
use grit_mechanical::description::MechanicalDescription;
use grit_thermal::description::ThermalDescription;

use super::error::EngineError;
use super::units;
use crate::scene::{Scene, SceneError};

/// The C header shipped in every FMU.
const HEADER: &str = include_str!("../../coupling/include/grit_fmi2.h");

/// Why an FMU (or an unpacked FMU folder) could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// The mechanical unit's description was refused.
    #[error(transparent)]
    MechanicalUnit(#[from] grit_mechanical::SetupError),
    /// The thermal unit's description was refused.
    #[error(transparent)]
    ThermalUnit(#[from] grit_thermal::SetupError),
    /// The generated modelDescription.xml was refused.
    #[error(transparent)]
    Description(#[from] grit_coupling::fmi2::description::ModelDescriptionError),
    #[error("cannot write the unit description")]
    Json(#[from] serde_json::Error),
    #[error("cannot find the grit program")]
    Program(#[source] std::io::Error),
    #[error("cannot find the folder of the grit program")]
    ProgramFolder,
    #[error(
        "{}: the {unit} unit's shared library is missing (build it with `cargo build --release --workspace`, or give --library-dir)",
        path.display()
    )]
    MissingLibrary { path: PathBuf, unit: &'static str },
    #[error(transparent)]
    Path(#[from] crate::paths::PathError),
    #[error("{}: {entry}", path.display())]
    ZipEntry {
        path: PathBuf,
        entry: String,
        #[source]
        source: zip::result::ZipError,
    },
    #[error("{}: {entry}", path.display())]
    EntryIo {
        path: PathBuf,
        entry: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{}", path.display())]
    Zip {
        path: PathBuf,
        #[source]
        source: zip::result::ZipError,
    },
}

/// An I/O error about the file at `path`.
fn io<'a>(doing: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> FmuError + 'a {
    move |e| FmuError::Path(crate::paths::PathError::new(doing, path, &e))
}

/// One unit to package.
pub struct Package {
    /// "mechanical" or "thermal": the FMU's file stem.
    pub name: &'static str,
    pub model_identifier: &'static str,
    /// Cargo's name of the shared library.
    pub library: &'static str,
    pub description_file: &'static str,
    pub description_json: String,
    pub model_description: String,
}

/// A stable GUID from the description's text (two FNV-1a 64-bit hashes).
pub fn guid(text: &str) -> String {
    let fnv = |seed: u64| {
        text.bytes().fold(seed, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x84222325_cbf29ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// Start values of a unit's inputs and parameters: what the unit itself holds
/// once in initialisation mode (FMPy does not apply the XML's start values, so
/// the two must agree).
fn start_values(unit: &mut dyn Unit) -> Result<Vec<Option<f64>>, UnitError> {
    unit.setup_experiment(0.0, None)?;
    unit.enter_initialization_mode()?;
    let refs: Vec<u32> = unit
        .variables()
        .iter()
        .map(|v| v.value_reference())
        .collect();
    let mut values = vec![0.0; refs.len()];
    unit.get_real(&refs, &mut values)?;
    let max = refs.iter().copied().max().unwrap_or(0) as usize;
    let mut by_reference = vec![None; max + 1];
    for (r, v) in refs.iter().zip(values) {
        by_reference[*r as usize] = Some(v);
    }
    Ok(by_reference)
}

fn xml(
    name: &str,
    identifier: &str,
    guid: &str,
    unit: &mut dyn Unit,
    step: f64,
    scene: &Scene,
) -> Result<String, FmuError> {
    let start = start_values(unit)?;
    let info = ModelInfo {
        model_name: format!("{} ({name} unit)", scene.title),
        model_identifier: identifier.to_string(),
        guid: guid.to_string(),
        description: format!(
            "grit's {name} solver on scene {}, as an FMI 2.0 co-simulation unit",
            scene.source.file_name
        ),
        generation_tool: format!("grit {}", env!("CARGO_PKG_VERSION")),
        default_step: Some(step),
        default_stop: scene.stop.end_time,
    };
    model_description(&info, unit.variables(), &|r| {
        start.get(r as usize).copied().flatten()
    })
    .map_err(FmuError::Description)
}

/// The packages of a scene: the mechanical unit, and the thermal one for a
/// coupled scene. `threads` is the size of each instance's pool.
pub fn packages(
    scene: &Scene,
    solver: &MechanicalSolver,
    threads: usize,
) -> Result<Vec<Package>, FmuError> {
    let n = units::ratio(scene, solver.time_step())?;
    let h = n as f64 * solver.time_step();
    let (mut mech, therm) = if scene.thermal.is_some() {
        let (m, t) = units::descriptions(scene, solver, threads)?;
        (m, Some(t))
    } else {
        (
            MechanicalDescription {
                guid: String::new(),
                setup: scene.setup.clone(),
                pair_capacity: grit_mechanical::unit::MechanicalUnit::default_pair_capacity(solver),
                length: scene.units.length.clone(),
                energy: scene.units.energy.clone(),
                threads,
            },
            None,
        )
    };
    let json = |v: &dyn erased::Json| v.to_json();
    mech.guid = guid(&json(&mech)?);
    let mut unit = mech.unit()?;
    let mut out = vec![Package {
        name: "mechanical",
        model_identifier: "grit_mechanical",
        library: "grit_mechanical_fmu",
        description_file: MechanicalDescription::FILE,
        model_description: xml(
            "mechanical",
            "grit_mechanical",
            &mech.guid,
            &mut unit,
            h,
            scene,
        )?,
        description_json: json(&mech)?,
    }];
    if let Some(mut t) = therm {
        t.guid = guid(&json(&t)?);
        let mut unit = t.unit()?;
        out.push(Package {
            name: "thermal",
            model_identifier: "grit_thermal",
            library: "grit_thermal_fmu",
            description_file: ThermalDescription::FILE,
            model_description: xml("thermal", "grit_thermal", &t.guid, &mut unit, h, scene)?,
            description_json: json(&t)?,
        });
    }
    Ok(out)
}

mod erased {
    /// Serialisation to pretty JSON for both description types.
    pub trait Json {
        fn to_json(&self) -> Result<String, serde_json::Error>;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> Result<String, serde_json::Error> {
            serde_json::to_string_pretty(self)
        }
    }
}

/// Where the shared libraries are: `dir`, else next to the running program
/// (target/release/ after `cargo build --release --workspace`).
pub fn library_dir(dir: Option<&Path>) -> Result<PathBuf, FmuError> {
    match dir {
        Some(d) => Ok(d.to_path_buf()),
        None => std::env::current_exe()
            .map_err(FmuError::Program)?
            .parent()
            .map(Path::to_path_buf)
            .ok_or(FmuError::ProgramFolder),
    }
}

fn library_path(dir: &Path, package: &Package) -> Result<PathBuf, FmuError> {
    let path = dir.join(format!("lib{}.so", package.library));
    if path.is_file() {
        Ok(path)
    } else {
        Err(FmuError::MissingLibrary {
            path,
            unit: package.name,
        })
    }
}

/// The files of one FMU: (path inside the FMU, contents).
fn files(
    package: &Package,
    scene_text: &str,
    library: &Path,
) -> Result<Vec<(String, Vec<u8>)>, FmuError> {
    let so = std::fs::read(library).map_err(io("read the unit's library", library))?;
    Ok(vec![
        (
            "modelDescription.xml".into(),
            package.model_description.clone().into_bytes(),
        ),
        (
            format!("binaries/linux64/{}.so", package.model_identifier),
            so,
        ),
        (
            format!("resources/{}", package.description_file),
            package.description_json.clone().into_bytes(),
        ),
        (
            "resources/scene.toml".into(),
            scene_text.as_bytes().to_vec(),
        ),
        (
            "documentation/grit_fmi2.h".into(),
            HEADER.as_bytes().to_vec(),
        ),
    ])
}

/// Writes the unpacked FMU of `package` into `dir` (created or replaced).
pub fn write_folder(
    dir: &Path,
    package: &Package,
    scene_text: &str,
    library_dir: &Path,
) -> Result<(), FmuError> {
    let library = library_path(library_dir, package)?;
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(io("replace the folder", dir))?;
    }
    for (name, bytes) in files(package, scene_text, &library)? {
        let path = dir.join(&name);
        if let Some(parent) = path.parent() {
            crate::paths::create_dir(parent)?;
        }
        std::fs::write(&path, bytes).map_err(io("write the file", &path))?;
    }
    Ok(())
}

/// Writes `<out_dir>/<name>.fmu`, through a temporary file renamed at the
/// end, so that a failure leaves no FMU that looks complete.
pub fn write_fmu(
    out_dir: &Path,
    package: &Package,
    scene_text: &str,
    library_dir: &Path,
) -> Result<PathBuf, FmuError> {
    let library = library_path(library_dir, package)?;
    crate::paths::create_dir(out_dir)?;
    let target = out_dir.join(format!("{}.fmu", package.name));
    let partial = out_dir.join(format!(".{}.fmu.partial", package.name));
    let entry = |name: &str| {
        let (path, entry) = (partial.clone(), name.to_string());
        move |source| FmuError::ZipEntry {
            path,
            entry,
            source,
        }
    };
    let result = (|| -> Result<(), FmuError> {
        let file = std::fs::File::create(&partial).map_err(io("create the FMU", &partial))?;
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(0o644);
        for (name, bytes) in files(package, scene_text, &library)? {
            zip.start_file(name.as_str(), options)
                .map_err(entry(&name))?;
            zip.write_all(&bytes).map_err(|source| FmuError::EntryIo {
                path: partial.clone(),
                entry: name.clone(),
                source,
            })?;
        }
        zip.finish().map_err(|source| FmuError::Zip {
            path: partial.clone(),
            source,
        })?;
        std::fs::rename(&partial, &target).map_err(io("write the FMU", &target))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result.map(|()| target)
}

/// `grit fmu SCENE --out-dir DIR`: one `.fmu` per unit; returns their paths.
pub fn export(
    scene_path: &Path,
    out_dir: &Path,
    library_dir_arg: Option<&Path>,
    threads: usize,
) -> Result<Vec<PathBuf>, FmuError> {
    crate::paths::check_dir(out_dir)?;
    let (scene, engine) = super::core::prepare(scene_path)?;
    let text = std::fs::read_to_string(scene_path).map_err(io("read the scene", scene_path))?;
    let libraries = library_dir(library_dir_arg)?;
    let mut written = Vec::new();
    for p in packages(&scene, engine.solver(), threads)? {
        written.push(write_fmu(out_dir, &p, &text, &libraries)?);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guids_are_stable_and_differ() {
        let a = guid("abc");
        assert_eq!(a, guid("abc"));
        assert_ne!(a, guid("abd"));
        assert_eq!(a.len(), 38);
        assert!(a.starts_with('{') && a.ends_with('}'));
        assert_eq!(a.matches('-').count(), 4);
    }
}
