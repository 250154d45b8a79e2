//! A trajectory as VTK files for ParaView: a `.pvd` collection (one
//! `<DataSet timestep=… file=…/>` per frame) and one XML UnstructuredGrid
//! (`.vtu`) per frame, written with `vtkio`.
//!
//! Each `.vtu` holds the particles as points (the `coordinates` of the
//! frame) with one vertex cell each, and every per-particle variable of the
//! trajectory (dimensions `(frame, atom)` or `(frame, atom, spatial)`,
//! `coordinates` aside) as a point-data array, 64-bit floats or 32-bit
//! integers as stored in the file, named `name [units]` (plain `name` when
//! the variable is dimensionless, units `1`, or has no units).
//!
//! The per-frame files are written first and the `.pvd` last, through a
//! temporary file renamed at the end: a failed export leaves no `.pvd`
//! (an older one of the same name is removed before the first frame).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
};

use crate::output::trajectory::reader::{AtomVariable, ReadError, Trajectory};
use crate::paths::{PathError, create_dir};

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Path(#[from] PathError),
    #[error("{}: no per-particle `coordinates` (frame, atom, spatial) to place the particles", path.display())]
    NoCoordinates { path: PathBuf },
    #[error("{}: frame {frame}: cannot encode it as VTK XML", path.display())]
    Encode {
        path: PathBuf,
        frame: usize,
        #[source]
        source: vtkio::Error,
    },
}

/// What an export wrote.
#[derive(Debug, Clone)]
pub struct Export {
    /// The collection, `DIR/<stem>.pvd`.
    pub pvd: PathBuf,
    /// The per-frame files, `DIR/<stem>_<frame>.vtu`, in frame order.
    pub frames: Vec<PathBuf>,
    /// The point-data array names of every frame file.
    pub arrays: Vec<String>,
}

/// The name of the point-data array of `var`: `name [units]`, or `name`
/// when it has no units or is dimensionless (`1`).
pub fn array_name(var: &AtomVariable) -> String {
    match var.units.as_str() {
        "" | "1" => var.name.clone(),
        units => format!("{} [{units}]", var.name),
    }
}

/// Writes the trajectory `traj` as `DIR/<stem>.pvd` and one `.vtu` per
/// frame, `<stem>` being the trajectory's file stem; creates `dir`.
pub fn export(traj: &Trajectory, dir: &Path) -> Result<Export, VtkError> {
    let vars = traj.atom_variables();
    let Some(coords) = vars
        .iter()
        .find(|v| v.name == "coordinates" && v.components == 3 && !v.integer)
    else {
        return Err(VtkError::NoCoordinates {
            path: traj.path().to_path_buf(),
        });
    };
    let fields: Vec<&AtomVariable> = vars.iter().filter(|v| v.name != "coordinates").collect();
    let times = traj.time()?.column(0);
    create_dir(dir)?;

    let stem = traj
        .path()
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "trajectory".into());
    let pvd = dir.join(format!("{stem}.pvd"));
    remove_old(&pvd)?;

    let digits = (traj.frames() - 1).to_string().len().max(4);
    let n = traj.atoms();
    let mut frames = Vec::with_capacity(traj.frames());
    for (frame, &time) in times.iter().enumerate() {
        let points = traj.atom_floats(coords, frame)?;
        let mut point = Vec::with_capacity(fields.len());
        for var in &fields {
            let array = match var.components {
                1 => DataArray::scalars(array_name(var), 1),
                _ => DataArray::vectors(array_name(var)),
            };
            let array = if var.integer {
                array.with_data(traj.atom_ints(var, frame)?)
            } else {
                array.with_data(traj.atom_floats(var, frame)?)
            };
            point.push(Attribute::DataArray(array));
        }
        let vtk = Vtk {
            version: Version::new((1, 0)),
            title: format!("{stem} frame {frame} t = {time}"),
            byte_order: ByteOrder::LittleEndian,
            file_path: None,
            data: DataSet::inline(UnstructuredGridPiece {
                points: points.into(),
                cells: Cells {
                    cell_verts: VertexNumbers::XML {
                        connectivity: (0..n as u64).collect(),
                        offsets: (1..=n as u64).collect(),
                    },
                    types: vec![CellType::Vertex; n],
                },
                data: Attributes {
                    point,
                    cell: Vec::new(),
                },
            }),
        };
        let name = format!("{stem}_{frame:0digits$}.vtu");
        let path = dir.join(&name);
        let mut bytes = Vec::new();
        vtk.write_xml(&mut bytes)
            .map_err(|source| VtkError::Encode {
                path: path.clone(),
                frame,
                source,
            })?;
        std::fs::write(&path, bytes)
            .map_err(|e| PathError::new("write the VTK file", &path, &e))?;
        frames.push(path);
    }

    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         \x20 <Collection>\n",
    );
    for (path, time) in frames.iter().zip(&times) {
        let file = path.file_name().unwrap_or_default().to_string_lossy();
        let _ = writeln!(
            xml,
            "    <DataSet timestep=\"{time:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
            escape(&file)
        );
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    let tmp = dir.join(format!(".{stem}.pvd.tmp"));
    std::fs::write(&tmp, xml).map_err(|e| PathError::new("write the VTK collection", &tmp, &e))?;
    std::fs::rename(&tmp, &pvd).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        PathError::new("write the VTK collection", &pvd, &e)
    })?;

    Ok(Export {
        pvd,
        frames,
        arrays: fields.iter().map(|v| array_name(v)).collect(),
    })
}

/// Removes an older collection at `pvd`, so that a failure part-way leaves
/// none that looks complete.
fn remove_old(pvd: &Path) -> Result<(), PathError> {
    if pvd.is_dir() {
        return Err(PathError {
            doing: "write the VTK collection",
            path: pvd.to_path_buf(),
            why: "it is a folder".into(),
        });
    }
    match std::fs::remove_file(pvd) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(PathError::new("replace the VTK collection", pvd, &e))
        }
        _ => Ok(()),
    }
}

/// `text` for an XML attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_names_carry_the_units() {
        let var = |name: &str, units: &str| AtomVariable {
            name: name.into(),
            units: units.into(),
            components: 1,
            integer: false,
        };
        assert_eq!(array_name(&var("velocities", "m/s")), "velocities [m/s]");
        assert_eq!(array_name(&var("type", "1")), "type");
        assert_eq!(array_name(&var("state", "")), "state");
    }

    #[test]
    fn attribute_values_are_escaped() {
        assert_eq!(escape("a&b<\"c\">"), "a&amp;b&lt;&quot;c&quot;&gt;");
    }
}
