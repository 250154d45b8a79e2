//! Defines a new trajectory file: global attributes, dimensions, variables
//! with their `units` and `long_name`, and the label variables' values, in
//! the order `ncdump -h` shows them (module doc of [`super`]).

use netcdf::types::NcTypeDescriptor;

use super::header::{LABEL_LEN, STATUS_ATTRIBUTE, STATUS_RUNNING, TrajectoryHeader};
use super::nc::{NcChar, chars, put};

/// What failed while defining the file, and the netCDF error.
pub(super) type DefineError = (String, netcdf::Error);

fn at<T>(action: impl Into<String>, r: Result<T, netcdf::Error>) -> Result<T, DefineError> {
    r.map_err(|e| (action.into(), e))
}

/// Defines the whole file, leaves define mode, writes the label variables and the
/// first sync.
pub(super) fn define(file: &mut netcdf::FileMut, h: &TrajectoryHeader) -> Result<(), DefineError> {
    global_attributes(file, h)?;
    let label_width = dimensions(file, h)?;
    label_variables(file, h)?;
    data_variables(file, h)?;
    at("leaving define mode", file.enddef())?;
    label_values(file, h, label_width)?;
    at("sync", file.sync())
}

fn global_attributes(file: &mut netcdf::FileMut, h: &TrajectoryHeader) -> Result<(), DefineError> {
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
    Ok(())
}

/// Defines the dimensions; returns the width of `series_label`, if any
/// series has column labels.
fn dimensions(
    file: &mut netcdf::FileMut,
    h: &TrajectoryHeader,
) -> Result<Option<usize>, DefineError> {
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
    let label_width = column_labels(h)
        .flat_map(|(_, labels)| labels.iter().map(String::len))
        .max();
    if let Some(width) = label_width {
        at(
            "dimension `series_label`",
            file.add_dimension("series_label", width),
        )?;
    }
    Ok(label_width)
}

/// The char variables: axis and cell names, and the series' column names.
fn label_variables(file: &mut netcdf::FileMut, h: &TrajectoryHeader) -> Result<(), DefineError> {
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
    for (name, _) in column_labels(h) {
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
    Ok(())
}

/// The column labels of the series of width > 1 (those of a series of
/// width 1 are its attribute `label`).
fn column_labels(h: &TrajectoryHeader) -> impl Iterator<Item = &(String, Vec<String>)> {
    h.series_labels
        .iter()
        .filter(|(name, _)| h.series.iter().any(|s| &s.name == name && s.width > 1))
}

/// One per-frame variable with its `units` and `long_name`.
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
    let mut attributes = || -> Result<(), netcdf::Error> {
        var.put_attribute("units", units)?;
        var.put_attribute("long_name", long_name)?;
        Ok(())
    };
    at(format!("attributes of `{name}`"), attributes())
}

/// The per-frame variables: time and cell, the particle vectors, the
/// header's fields and series.
fn data_variables(file: &mut netcdf::FileMut, h: &TrajectoryHeader) -> Result<(), DefineError> {
    let u = &h.units;
    data_var::<f64>(file, "time", &["frame"], &u.time, "simulation time")?;
    for (name, units, long_name) in [
        ("cell_origin", u.length.as_str(), "cell origin"),
        ("cell_lengths", u.length.as_str(), "cell lengths"),
    ] {
        data_var::<f64>(file, name, &["frame", "cell_spatial"], units, long_name)?;
    }
    data_var::<f64>(
        file,
        "cell_angles",
        &["frame", "cell_angular"],
        "degree",
        "cell angles",
    )?;
    for (name, units, long_name) in [
        ("coordinates", &u.length, "particle positions"),
        ("velocities", &u.velocity, "particle velocities"),
        ("forces", &u.force, "forces on particles"),
    ] {
        data_var::<f64>(file, name, &["frame", "atom", "spatial"], units, long_name)?;
    }
    for f in &h.scalar_fields {
        data_var::<f64>(file, &f.name, &["frame", "atom"], &f.units, &f.long_name)?;
    }
    for f in &h.int_fields {
        data_var::<i32>(file, &f.name, &["frame", "atom"], &f.units, &f.long_name)?;
    }
    for s in &h.series {
        if s.width == 1 {
            data_var::<f64>(file, &s.name, &["frame"], &s.units, &s.long_name)?;
            // a series of one column has no `<name>_dim` to label: its one
            // name is the attribute `label`
            if let Some((_, labels)) = h.series_labels.iter().find(|(n, _)| n == &s.name) {
                let mut var = file.variable_mut(&s.name).ok_or_else(|| {
                    (
                        format!("attributes of `{}`", s.name),
                        netcdf::Error::NotFound(s.name.clone()),
                    )
                })?;
                at(
                    format!("attributes of `{}`", s.name),
                    var.put_attribute("label", labels[0].as_str()),
                )?;
            }
        } else {
            let dim = format!("{}_dim", s.name);
            data_var::<f64>(file, &s.name, &["frame", &dim], &s.units, &s.long_name)?;
        }
    }
    Ok(())
}

/// Writes the label variables' values (data mode).
fn label_values(
    file: &mut netcdf::FileMut,
    h: &TrajectoryHeader,
    label_width: Option<usize>,
) -> Result<(), DefineError> {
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
        for (name, labels) in column_labels(h) {
            let var_name = format!("{name}_labels");
            let data: Vec<NcChar> = labels.iter().flat_map(|l| chars(l, width, 0)).collect();
            at(
                format!("writing `{var_name}`"),
                put(file, &var_name, &data, (.., ..)),
            )?;
        }
    }
    Ok(())
}
