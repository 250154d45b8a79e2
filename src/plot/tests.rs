//! Tests of the figures of `grit plot`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use plotters::prelude::*;

use super::chart::{axis_label, color, number, pick_frames, tick_number};
use super::friction::Friction;
use super::groups::GroupForces;
use super::heat_partition::{HeatPartition, heat_fluxes, heat_fractions};
use super::particles::{ParticleFrames, class_color, scale_color, scale_range, scale_tick};
use super::render::FONT_FAMILY;
use super::temperature_profile::{PROFILE_FRAMES, TemperatureProfile, profile_title};
use super::*;
use crate::output::trajectory::reader::default_labels;
use crate::output::trajectory::{
    FieldSpec, Frame, SeriesSpec, Trajectory, TrajectoryHeader, TrajectoryWriter, Units,
};

/// A fresh folder in the temp dir, removed on drop.
struct TempDir(PathBuf);
impl TempDir {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let name = format!("grit-plot-{}-{tag}-{n}", std::process::id());
        let path = std::env::temp_dir().join(name);
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        Self(path)
    }
    fn files(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn spec(name: &str, units: &str, width: usize) -> SeriesSpec {
    SeriesSpec {
        name: name.into(),
        units: units.into(),
        long_name: name.replace('_', " "),
        width,
    }
}

fn field(name: &str, units: &str) -> FieldSpec {
    FieldSpec {
        name: name.into(),
        units: units.into(),
        long_name: name.into(),
    }
}

const BINS: usize = 6;
const FRAMES: usize = 9;
const DT: f64 = 0.5;

/// Heat into the two sets at frame `f`: nothing in the first two frames, then
/// 1 J + 2 J per frame into the lower body and a third of it into the upper.
fn heat(f: usize) -> [f64; 2] {
    if f < 2 {
        [0.0, 0.0]
    } else {
        let q = 1.0 + 2.0 * (f - 2) as f64;
        [q, q / 3.0]
    }
}

/// Writes a small trajectory with the series named in `with` (among
/// temperature_profile+profile_position, heat_into, reservoir_heat,
/// friction_coefficient); always kinetic_energy.
fn write_file(path: &Path, with: &[&str]) {
    let has = |n: &str| with.contains(&n);
    let mut series = vec![spec("kinetic_energy", "J", 1)];
    let mut labels = Vec::new();
    if has("temperature_profile") {
        series.push(spec("temperature_profile", "K", BINS));
        series.push(spec("profile_position", "mm", BINS));
    }
    if has("heat_into") {
        series.push(spec("heat_into", "J", 2));
        labels.push((
            "heat_into".to_string(),
            vec!["lower_body".to_string(), "upper_body".to_string()],
        ));
    }
    if has("heat_into_one") {
        series.push(spec("heat_into", "J", 1));
        labels.push(("heat_into".to_string(), vec!["lower_body".to_string()]));
    }
    if has("reservoir_heat") {
        series.push(spec("reservoir_heat", "J", 2));
        labels.push((
            "reservoir_heat".to_string(),
            vec!["bottom_plate".to_string(), "top_plate".to_string()],
        ));
    }
    if has("friction_coefficient") {
        series.push(spec("friction_coefficient", "1", 1));
    }
    if has("groups") {
        series.push(spec("group_force", "N", 6));
        series.push(spec("group_displacement", "mm", 6));
        for name in ["group_force", "group_displacement"] {
            let l = ["free", "piston"]
                .iter()
                .flat_map(|g| ["x", "y", "z"].map(|a| format!("{g}.{a}")))
                .collect();
            labels.push((name.to_string(), l));
        }
    }
    let mut scalar_fields = vec![field("radius", "mm")];
    if has("temperature_profile") {
        scalar_fields.push(field("temperature", "K"));
    }
    let header = TrajectoryHeader {
        n_atoms: 2,
        title: "plot test".into(),
        program_version: "0.1.0".into(),
        units: Units {
            length: "mm".into(),
            time: "ms".into(),
            mass: "mg".into(),
            velocity: "mm/ms".into(),
            force: "N".into(),
            energy: "J".into(),
        },
        periodic: [false; 3],
        cell_origin: [0.0; 3],
        cell_lengths: [0.0; 3],
        scalar_fields,
        int_fields: if has("groups") {
            vec![field("group", "1")]
        } else {
            vec![]
        },
        series: series.clone(),
        series_labels: labels,
    };
    let mut w = TrajectoryWriter::create(path, header).unwrap();
    let still = [[0.0; 3]; 2];
    for f in 0..FRAMES {
        // two discs side by side along x, the second moving up
        let x = [[0.0, 0.0, 0.0], [1.5, 0.0, 0.2 * f as f64]];
        let s = f as f64;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        for sp in &series {
            columns.push(match sp.name.as_str() {
                "kinetic_energy" => vec![0.1 * s],
                "temperature_profile" => (0..BINS)
                    .map(|b| {
                        let z = b as f64 - 2.5;
                        300.0 + 10.0 * s * (-z * z / 4.0).exp()
                    })
                    .collect(),
                "profile_position" => (0..BINS).map(|b| -2.5 + b as f64).collect(),
                "heat_into" => heat(f)[..sp.width].to_vec(),
                "reservoir_heat" => vec![-0.5 * s, -0.25 * s],
                "friction_coefficient" => vec![0.3 + 0.01 * s],
                "group_force" => vec![0.0, 0.0, 0.0, 0.0, 0.0, -2.0 * s],
                "group_displacement" => vec![0.0, 0.0, 0.0, 0.1 * s, 0.0, 0.0],
                other => panic!("{other}"),
            });
        }
        let col_refs: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let radius = [0.5, 0.5];
        let temperature = [300.0 + s, 300.0];
        let groups: [&[i32]; 1] = [&[0, 1]];
        let scalars: Vec<&[f64]> = if has("temperature_profile") {
            vec![&radius, &temperature]
        } else {
            vec![&radius]
        };
        w.write_frame(&Frame {
            time: DT * s,
            coordinates: &x,
            velocities: &still,
            forces: &still,
            scalars: &scalars,
            ints: if has("groups") { &groups } else { &[] },
            series: &col_refs,
        })
        .unwrap();
    }
    w.finish().unwrap();
}

const ALL: &[&str] = &[
    "temperature_profile",
    "heat_into",
    "reservoir_heat",
    "friction_coefficient",
];

fn count_color(img: &image::RgbImage, c: RGBColor) -> usize {
    img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count()
}

#[test]
fn writes_the_figures_with_their_size_and_lines() {
    let dir = TempDir::new("all");
    let file = dir.0.join("run.nc");
    write_file(&file, ALL);
    let report = plot(&file, None, &Options::default()).unwrap();
    let expected: Vec<PathBuf> = [
        "run_temperature_profile.png",
        "run_heat_partition.png",
        "run_friction.png",
        "run_particles.png",
    ]
    .iter()
    .map(|n| dir.0.join(n))
    .collect();
    assert_eq!(report.written, expected);
    // the file has no group series: that figure is a note
    assert_eq!(report.skipped.len(), 1, "{:?}", report.skipped);
    assert!(
        report.skipped[0].contains("run_groups.png"),
        "{:?}",
        report.skipped
    );
    assert!(report.errors.is_empty(), "{:?}", report.errors);
    // Nothing else, and no temporary file, left in the folder.
    assert_eq!(
        dir.files(),
        [
            "run.nc",
            "run_friction.png",
            "run_heat_partition.png",
            "run_particles.png",
            "run_temperature_profile.png"
        ]
    );

    // (figure, size, colours of its lines)
    let cases = [
        (&expected[0], TemperatureProfile.size(), PROFILE_FRAMES),
        (&expected[1], HeatPartition.size(), 2),
        (&expected[2], Friction.size(), 1),
    ];
    for (path, (w, h), n_lines) in cases {
        let img = image::open(path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (w, h), "{}", path.display());
        for k in 0..n_lines {
            let n = count_color(&img, color(k));
            assert!(n > 300, "{}: {n} pixels of line colour {k}", path.display());
        }
        // Not one of the colours of a line that is not there.
        assert_eq!(count_color(&img, color(n_lines)), 0, "{}", path.display());
        // Axes and text: dark pixels.
        let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
        assert!(dark > 2000, "{}: {dark} dark pixels", path.display());
    }
    // a coupled run's particles are coloured by temperature by default:
    // the hottest (the heated disc at the last frame) at the top of viridis,
    // the coldest at its bottom
    let img = image::open(&expected[3]).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), ParticleFrames.size());
    for end in [0.0, 1.0] {
        let c = scale_color(end, (0.0, 1.0));
        assert!(count_color(&img, c) > 1000, "viridis {end}: {c:?}");
    }
}

#[test]
fn a_mechanics_only_run_gets_its_particles_and_its_groups() {
    let dir = TempDir::new("mech");
    let file = dir.0.join("mech.nc");
    write_file(&file, &["groups"]);
    let report = plot(&file, None, &Options::default()).unwrap();
    let frames = dir.0.join("mech_particles.png");
    let groups = dir.0.join("mech_groups.png");
    assert_eq!(report.written, [frames.clone(), groups.clone()]);
    assert!(report.errors.is_empty(), "{:?}", report.errors);
    // the coupled figures are not considered: no note about them
    assert!(report.skipped.is_empty(), "{:?}", report.skipped);

    // by group (the default without temperatures): the free disc and the
    // piston in the first two palette colours, each drawn in four panels
    let img = image::open(&frames).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 1160));
    let (free, piston) = (count_color(&img, color(0)), count_color(&img, color(1)));
    assert!(free > 2000 && piston > 2000, "{free} {piston}");
    assert_eq!(count_color(&img, color(2)), 0);

    // forces and displacements: the piston's z force (its third column)
    // and its x displacement (its first), the zero columns left out
    let img = image::open(&groups).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), GroupForces.size());
    assert!(count_color(&img, color(2)) > 300, "force line");
    assert!(count_color(&img, color(0)) > 300, "displacement line");
    assert_eq!(
        count_color(&img, color(1)),
        0,
        "the y columns are 0: not drawn"
    );
}

#[test]
fn a_field_the_file_lacks_is_refused() {
    let dir = TempDir::new("field");
    let file = dir.0.join("f.nc");
    write_file(&file, &["friction_coefficient"]);
    for (by, variable) in [
        (ColorBy::Broken, "`bonds`"),
        (ColorBy::Temperature, "`temperature`"),
        (ColorBy::Group, "`group`"),
        (ColorBy::State, "`state`"),
    ] {
        let options = Options { color_by: Some(by) };
        let msg = plot(&file, None, &options).unwrap_err().to_string();
        assert!(msg.contains("f.nc"), "{msg}");
        assert!(msg.contains(&format!("colour by {}", by.name())), "{msg}");
        assert!(msg.contains(variable), "{msg}");
        // the per-particle variables it has
        assert!(
            msg.contains("coordinates, velocities, forces, radius"),
            "{msg}"
        );
    }
    assert_eq!(dir.files(), ["f.nc"], "nothing written");
    // one it has: drawn
    let options = Options {
        color_by: Some(ColorBy::Velocity),
    };
    let report = plot(&file, None, &options).unwrap();
    assert!(report.written.contains(&dir.0.join("f_particles.png")));
}

#[test]
fn colours_of_classes_and_of_a_scale() {
    let classes = [-1, 0, 2];
    let c: Vec<RGBColor> = classes.iter().map(|&v| class_color(v, &classes)).collect();
    assert!(c[0] != c[1] && c[1] != c[2] && c[0] != c[2], "{c:?}");
    assert_eq!(c[0], color(0));
    assert_eq!(class_color(5, &classes), RGBColor(160, 160, 160));
    let range = (300.0, 400.0);
    let (cold, hot) = (scale_color(300.0, range), scale_color(400.0, range));
    assert_ne!(cold, hot);
    assert_eq!(scale_color(250.0, range), cold, "clamped");
    assert_eq!(scale_color(f64::NAN, range), RGBColor(160, 160, 160));
    assert_eq!(scale_range([2.0, f64::NAN, -1.0].into_iter()), (-1.0, 2.0));
    assert_eq!(scale_range([3.0, 3.0].into_iter()), (3.0, 4.0));
    assert_eq!(scale_range(std::iter::empty()), (0.0, 1.0));
    assert_eq!(scale_tick(293.125, 0.05), "293.125");
    assert_eq!(scale_tick(2.0, 4.0), "2");
}

#[test]
fn text_is_rendered_with_the_bundled_font() {
    register_font().unwrap();
    let (w, h) = (200u32, 60u32);
    let mut pixels = vec![255u8; (w * h * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        area.draw_text(
            "grit 1.5 K",
            &TextStyle::from((FONT_FAMILY, 30).into_font()).color(&BLACK),
            (10, 10),
        )
        .unwrap();
        area.present().unwrap();
    }
    let inked = pixels.chunks(3).filter(|p| p[0] < 128).count();
    assert!(inked > 100, "{inked} inked pixels");
}

#[test]
fn out_folder_is_created_and_used() {
    let dir = TempDir::new("out");
    let file = dir.0.join("coupled.nc");
    write_file(&file, &["heat_into"]);
    let out = dir.0.join("figures/sub");
    let report = plot(&file, Some(&out), &Options::default()).unwrap();
    assert_eq!(
        report.written,
        [
            out.join("coupled_heat_partition.png"),
            out.join("coupled_particles.png")
        ]
    );
    assert!(report.written[0].is_file());
    // The missing temperature profile, friction and group series are
    // reported as skipped.
    assert_eq!(report.skipped.len(), 3, "{:?}", report.skipped);
    assert!(report.skipped[0].contains("`temperature_profile`"));
    assert!(report.skipped[1].contains("`friction_coefficient`"));
    assert!(report.skipped[2].contains("`group_force`"));
}

#[test]
fn heat_fractions_of_a_synthetic_file() {
    let dir = TempDir::new("fractions");
    let file = dir.0.join("run.nc");
    write_file(&file, ALL);
    let traj = Trajectory::open(&file).unwrap();
    let time = traj.time().unwrap();
    let heat_into = traj.series("heat_into").unwrap();
    assert_eq!(heat_into.labels, ["lower_body", "upper_body"]);
    assert_eq!(heat_into.units, "J");
    assert_eq!(time.units, "ms");

    let fractions = heat_fractions(&time.column(0), &heat_into.rows);
    // The first two frames have no heat yet and are left out.
    assert_eq!(fractions.len(), FRAMES - 2);
    for (k, (t, fr)) in fractions.iter().enumerate() {
        assert_eq!(*t, DT * (k + 2) as f64);
        assert_eq!(fr.len(), 2);
        assert!((fr[0] - 0.75).abs() < 1e-12, "{fr:?}");
        assert!((fr[1] - 0.25).abs() < 1e-12, "{fr:?}");
    }

    let fluxes = heat_fluxes(&time.column(0), &heat_into.rows);
    assert_eq!(fluxes.len(), FRAMES - 1);
    // Frame 1 -> 2: 1 J and 1/3 J in 0.5 ms.
    assert!((fluxes[1].0 - 0.75).abs() < 1e-12);
    assert!((fluxes[1].1[0] - 2.0).abs() < 1e-12);
    assert!((fluxes[1].1[1] - 2.0 / 3.0).abs() < 1e-12);
    // Then 2 J per frame into the lower body: 4 J/ms.
    for (_, rate) in &fluxes[2..] {
        assert!((rate[0] - 4.0).abs() < 1e-12, "{rate:?}");
        assert!((rate[1] - 4.0 / 3.0).abs() < 1e-12, "{rate:?}");
    }
}

#[test]
fn heat_fractions_by_hand() {
    let time = [0.0, 1.0, 2.0, 3.0];
    let heat = vec![
        vec![0.0, 0.0, 0.0],
        vec![1.0, 3.0, -2.0],
        vec![0.1, 0.2, 0.7],
        vec![f64::NAN, 1.0, 1.0],
    ];
    let fr = heat_fractions(&time, &heat);
    assert_eq!(fr.len(), 2);
    assert_eq!(fr[0].0, 1.0);
    for (got, want) in fr[0].1.iter().zip([0.5, 1.5, -1.0]) {
        assert!((got - want).abs() < 1e-12);
    }
    for (got, want) in fr[1].1.iter().zip([0.1, 0.2, 0.7]) {
        assert!((got - want).abs() < 1e-12);
    }
    // A repeated time gives no flux point.
    let fl = heat_fluxes(&[0.0, 1.0, 1.0, 3.0], &heat);
    assert_eq!(fl.len(), 2);
    assert_eq!(fl[0].0, 0.5);
    assert_eq!(fl[1].0, 2.0);
}

#[test]
fn picks_about_five_frames_including_the_last() {
    assert_eq!(pick_frames(10, 5), [0, 2, 5, 7, 9]);
    assert_eq!(pick_frames(101, 5), [0, 25, 50, 75, 100]);
    assert_eq!(pick_frames(3, 5), [0, 1, 2]);
    assert_eq!(pick_frames(1, 5), [0]);
    assert!(pick_frames(0, 5).is_empty());
}

#[test]
fn refuses_missing_and_unreadable_files() {
    let dir = TempDir::new("missing");
    let file = dir.0.join("absent.nc");
    let msg = plot(&file, None, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("absent.nc") && msg.contains("no such file"),
        "{msg}"
    );

    let junk = dir.0.join("junk.nc");
    std::fs::write(&junk, b"not a netcdf file").unwrap();
    let msg = plot(&junk, None, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("junk.nc") && msg.contains("NetCDF"), "{msg}");

    let msg = plot(&dir.0, None, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("folder"), "{msg}");
    assert_eq!(dir.files(), ["junk.nc"]);
}

#[test]
fn atomic_write_leaves_nothing_on_error() {
    let dir = TempDir::new("atomic");
    // The target is a non-empty folder: the rename fails.
    let target = dir.0.join("fig.png");
    std::fs::create_dir_all(target.join("inner")).unwrap();
    let msg = write_atomically(&target, b"png").unwrap_err().to_string();
    assert!(msg.contains("cannot write"), "{msg}");
    assert_eq!(dir.files(), ["fig.png"]);
    assert!(target.is_dir());
}

#[test]
fn ticks_over_a_narrow_span_are_told_apart() {
    // 300.0010 … 300.0040 K in steps of 0.0005: four significant digits
    // would print "300" seven times.
    let ticks: Vec<f64> = (0..7).map(|k| 300.001 + 0.0005 * k as f64).collect();
    assert!(ticks.iter().all(|&v| number(v) == "300"));
    let labels: Vec<String> = ticks
        .iter()
        .map(|&v| tick_number(v, 0.003 / 10.0))
        .collect();
    let distinct: std::collections::BTreeSet<&String> = labels.iter().collect();
    assert_eq!(distinct.len(), ticks.len(), "{labels:?}");
    assert_eq!(labels[1], "300.00150");
    // wide spans keep the compact form
    assert_eq!(tick_number(250.0, 10.0), "250");
    assert_eq!(tick_number(0.125, 0.05), "0.125");
}

#[test]
fn formats_numbers_and_labels() {
    assert_eq!(number(0.0), "0");
    assert_eq!(number(300.0), "300");
    assert_eq!(number(0.125), "0.125");
    assert_eq!(number(1.5e-4), "1.5e-4");
    assert_eq!(number(2.0e6), "2e6");
    assert_eq!(number(-12.34567), "-12.35");
    assert_eq!(axis_label("time", "ms"), "time (ms)");
    assert_eq!(
        axis_label("friction coefficient", "1"),
        "friction coefficient"
    );
    assert_eq!(default_labels("mu", 1), ["mu"]);
    assert_eq!(default_labels("q", 2), ["q[0]", "q[1]"]);
}

#[test]
fn a_single_monitored_set_is_labelled_by_its_name() {
    let dir = TempDir::new("one-set");
    let file = dir.0.join("one.nc");
    write_file(&file, &["heat_into_one"]);
    let traj = Trajectory::open(&file).unwrap();
    let heat = traj.series("heat_into").unwrap();
    assert_eq!(heat.width(), 1);
    assert_eq!(heat.labels, ["lower_body"]);
    // a series of width 1 without a label (and files before the attribute)
    assert_eq!(
        traj.series("kinetic_energy").unwrap().labels,
        ["kinetic_energy"]
    );
    // the figure draws its one line
    let report = plot(&file, None, &Options::default()).unwrap();
    assert!(
        report
            .written
            .contains(&dir.0.join("one_heat_partition.png")),
        "{:?}",
        report.written
    );
}

#[test]
fn the_profile_is_titled_from_the_file() {
    // what the probe writes for a heated bed (scenarios/bed_settle_heat.toml)
    let bed = profile_title(
        Some("mean particle temperature per bin along z"),
        Some("a bed settled, then heated from below"),
    );
    assert_eq!(
        bed,
        "Temperature along z: a bed settled, then heated from below"
    );
    assert!(!bed.contains("contact"), "{bed}");
    assert_eq!(
        profile_title(Some("mean particle temperature per bin along x"), None),
        "Temperature along x"
    );
    assert_eq!(profile_title(None, Some(" ")), "Temperature profile");
    let long = profile_title(
        Some("… along z"),
        Some("Richard (c): a third body that dissipates by friction mostly"),
    );
    assert_eq!(long.chars().count(), 70, "{long}");
    assert!(long.starts_with("Temperature along z: Richard (c)") && long.ends_with('…'));
    // read from a file
    let dir = TempDir::new("title");
    let file = dir.0.join("t.nc");
    write_file(&file, &["temperature_profile"]);
    let traj = Trajectory::open(&file).unwrap();
    assert_eq!(
        traj.long_name("temperature_profile").as_deref(),
        Some("temperature profile")
    );
    assert_eq!(traj.title().as_deref(), Some("plot test"));
}
