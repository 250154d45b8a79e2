//! `grit export vtk`: a .pvd collection listing every frame of a trajectory
//! at its time, one .vtu per frame, and refusals in words.

mod common;

use common::{grit, stderr};

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("export_vtk", name)
}

/// Runs `scene` into `dir/run.nc` and exports it into `dir/vtk`.
fn run_and_export(scene: &str, dir: &Path) -> (PathBuf, PathBuf) {
    let nc = dir.join("run.nc");
    let o = grit(&["run", scene, "--out", nc.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("vtk");
    let o = grit(&[
        "export",
        "vtk",
        nc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("run.pvd"), "{said}");
    (nc, out)
}

/// The (timestep, file) of every DataSet of the collection `pvd`.
fn datasets(pvd: &Path) -> Vec<(f64, String)> {
    let text = std::fs::read_to_string(pvd).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("Collection"));
    doc.descendants()
        .filter(|n| n.has_tag_name("DataSet"))
        .map(|n| {
            (
                n.attribute("timestep").unwrap().parse().unwrap(),
                n.attribute("file").unwrap().to_string(),
            )
        })
        .collect()
}

/// Checks the collection of `nc` in `out`: every frame at its exact time,
/// each file there, an UnstructuredGrid with one point per particle and
/// the arrays `expected`.
fn check_collection(nc: &Path, out: &Path, expected: &[&str], absent: &[&str]) {
    let times = common::values(nc, "time");
    let atoms = netcdf::open(nc).unwrap().dimension_len("atom").unwrap();
    let sets = datasets(&out.join("run.pvd"));
    assert_eq!(sets.len(), times.len(), "one DataSet per frame");
    assert!(times.len() > 1);
    for (k, ((t, file), time)) in sets.iter().zip(&times).enumerate() {
        assert_eq!(t, time, "frame {k}");
        assert_eq!(file, &format!("run_{k:04}.vtu"));
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(text.contains("type=\"UnstructuredGrid\""), "{file}");
        assert!(
            text.contains(&format!("NumberOfPoints=\"{atoms}\"")),
            "{file}"
        );
        for name in expected {
            assert!(text.contains(&format!("Name=\"{name}\"")), "{file}: {name}");
        }
        for name in absent {
            assert!(
                !text.contains(&format!("Name=\"{name}\"")),
                "{file}: {name}"
            );
        }
    }
    let files = std::fs::read_dir(out).unwrap().count();
    assert_eq!(
        files,
        times.len() + 1,
        "the .vtu files and the .pvd, no more"
    );
}

#[test]
fn a_coupled_2d_run_is_exported_frame_by_frame() {
    let dir = scratch("coupled");
    let (nc, out) = run_and_export("tests/data/small_sliding.toml", &dir);
    check_collection(
        &nc,
        &out,
        &[
            "velocities [m/s]",
            "radius [m]",
            "temperature [K]",
            "type",
            "group",
            "id",
        ],
        &["coordinates [m]"],
    );
}

#[test]
fn a_mechanics_only_3d_run_is_exported_and_a_second_export_replaces_the_first() {
    let dir = scratch("column");
    let (nc, out) = run_and_export("tests/data/small_column.toml", &dir);
    check_collection(
        &nc,
        &out,
        &["velocities [m/s]", "forces [N]", "radius [m]", "type"],
        &["temperature [K]"],
    );
    let o = grit(&[
        "export",
        "vtk",
        nc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    check_collection(&nc, &out, &["radius [m]"], &[]);
}

#[test]
fn missing_files_non_trajectories_and_a_file_as_out_are_refused_in_words() {
    let dir = scratch("refusals");
    let text = dir.join("notes.txt");
    std::fs::write(&text, "not netcdf").unwrap();
    let nc = dir.join("run.nc");
    let o = grit(&[
        "run",
        "tests/data/small_column.toml",
        "--out",
        nc.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let missing = dir.join("missing.nc");
    let (m, t, n) = (
        missing.to_str().unwrap(),
        text.to_str().unwrap(),
        nc.to_str().unwrap(),
    );
    let out = dir.join("vtk");
    let o_dir = out.to_str().unwrap();
    let under = format!("{t}/vtk");
    let cases: [(Vec<&str>, String); 5] = [
        (
            vec!["export", "vtk", m, "--out", o_dir],
            format!("{m}: no such file"),
        ),
        (
            vec!["export", "vtk", t, "--out", o_dir],
            format!("{t}: cannot read it as a NetCDF trajectory"),
        ),
        (
            vec!["export", "vtk", o_dir, "--out", o_dir],
            format!("{o_dir}: is a folder, not a trajectory"),
        ),
        (
            vec!["export", "vtk", n, "--out", t],
            format!("cannot create the folder {t}: a file of that name exists"),
        ),
        (
            vec!["export", "vtk", n, "--out", &under],
            format!("{t} is a file, not a folder"),
        ),
    ];
    std::fs::create_dir(&out).unwrap();
    for (args, message) in &cases {
        let r = grit(args);
        let err = stderr(&r);
        assert!(!r.status.success(), "{args:?} succeeded");
        assert!(err.contains(message.as_str()), "{args:?}: {err}");
        assert!(!err.contains("os error"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        0,
        "nothing written"
    );
    assert_eq!(std::fs::read(&text).unwrap(), b"not netcdf");
}
