//! The trajectory writer: creates (or reopens) a file, appends frames, each
//! synced, and marks the file complete or failed.

use std::path::{Path, PathBuf};

use super::define::define;
use super::error::OutputError;
use super::header::{
    Frame, STATUS_ATTRIBUTE, STATUS_COMPLETE, STATUS_FAILED, STATUS_RUNNING, TrajectoryHeader,
    validate_header,
};
use super::nc::put;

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
        if let Err(super::reader::ReadError::Damaged { why, .. }) = super::reader::damage(path) {
            return Err(fail(format!(
                "the trajectory is damaged: {why}; the checkpoint continues after frame {frames}"
            )));
        }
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
