//! Tests of the trajectory writer.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use netcdf::types::NcVariableType;

use super::header::LABEL_LEN;
use super::nc::NcChar;
use super::*;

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

/// A file cut at any byte says how many of its frames are whole: the count
/// falls by one at each record's end, every cut inside the header is a
/// damaged header, and the reader and a restart refuse the file with it.
#[test]
fn a_cut_file_says_how_many_frames_are_whole() {
    use super::integrity::{Integrity, check_bytes};
    let tmp = TempPath::new("cut");
    let mut w = TrajectoryWriter::create(&tmp.0, header(3)).unwrap();
    for k in 0..4 {
        write(&mut w, k as f64, &data(k)).unwrap();
    }
    w.finish().unwrap();
    let bytes = std::fs::read(&tmp.0).unwrap();
    assert_eq!(check_bytes(&bytes), Integrity::Whole { records: 4 });
    let mut last = 0;
    let mut header_cuts = 0;
    for cut in 0..bytes.len() {
        match check_bytes(&bytes[..cut]) {
            Integrity::CutShort {
                records, readable, ..
            } => {
                assert_eq!(records, 4);
                assert!(readable >= last && readable < 4, "cut {cut}: {readable}");
                last = readable;
            }
            Integrity::BadHeader { .. } => {
                assert_eq!(last, 0, "cut {cut}: a damaged header after data");
                header_cuts += 1;
            }
            other => panic!("cut {cut} of {}: {other:?}", bytes.len()),
        }
    }
    assert_eq!(last, 3, "one byte short leaves 3 whole frames");
    assert!(header_cuts > 100, "{header_cuts}");
    // a classic file that is not grit's, and not NetCDF at all
    assert_eq!(check_bytes(b"\x89HDF\r\n\x1a\n...."), Integrity::NotClassic);

    // the reader and a restart refuse the cut file with the count
    std::fs::write(&tmp.0, &bytes[..bytes.len() - 1]).unwrap();
    let e = reader::Trajectory::open(&tmp.0).err().unwrap();
    let text = e.to_string();
    assert!(
        text.contains("the trajectory is damaged: it is cut short"),
        "{text}"
    );
    assert!(text.contains("3 of its 4 frames can be read"), "{text}");
    let e = TrajectoryWriter::reopen(&tmp.0, header(3), 2)
        .err()
        .unwrap();
    assert!(e.to_string().contains("the trajectory is damaged"), "{e}");
    std::fs::write(&tmp.0, &bytes[..100]).unwrap();
    let e = reader::Trajectory::open(&tmp.0).err().unwrap();
    assert!(
        e.to_string().contains("its NetCDF header is damaged")
            && e.to_string().contains("no frame can be read"),
        "{e}"
    );
}
