//! The units as FMI 2.0 shared libraries: `grit fmu` packs them, and
//! `grit run --units shared` loads them through the C ABI and gives the same
//! result as the in-process run, bit for bit.

mod common;

use common::{grit, stderr};
use std::io::Read;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch("fmu", name)
}

/// The sliding-contact scene, cut to `steps` steps with frames every 100.
fn sliding_contact(dir: &Path, steps: u64) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sliding_contact.toml"),
    )
    .unwrap()
    .replace("end_time = 0.06", &format!("steps = {steps}"))
    .replace("every = 20000", "every = 100")
    .replace("file = \"sliding_contact.nc\"\n", "");
    let path = dir.join("sliding.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run(scene: &Path, out: &Path, units: &str) {
    let o = grit(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--units",
        units,
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{units}: {}", stderr(&o));
}

#[test]
fn shared_libraries_give_the_in_process_result_bit_for_bit() {
    let dir = scratch("identical");
    let scene = sliding_contact(&dir, 2000);
    let (inprocess, shared) = (dir.join("inprocess.nc"), dir.join("shared.nc"));
    run(&scene, &inprocess, "inprocess");
    run(&scene, &shared, "shared");
    for name in [
        "time",
        "coordinates",
        "velocities",
        "forces",
        "radius",
        "temperature",
    ] {
        let (a, b) = (
            common::values(&inprocess, name),
            common::values(&shared, name),
        );
        assert_eq!(a.len(), b.len(), "{name}: lengths");
        assert!(!a.is_empty(), "{name}: empty");
        let differing = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .count();
        assert_eq!(differing, 0, "{name}: {differing} values differ");
    }
    // the run did something: the third body heated up
    let t = common::values(&shared, "temperature");
    assert!(t.iter().cloned().fold(0.0, f64::max) > 293.2);
    assert!(
        !dir.join("shared.units").exists(),
        "the unpacked units are removed"
    );
}

fn unzip(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..archive.len())
        .map(|k| {
            let mut f = archive.by_index(k).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (f.name().to_string(), bytes)
        })
        .collect()
}

#[test]
fn grit_fmu_packs_one_unit_per_solver() {
    let dir = scratch("pack");
    let scene = sliding_contact(&dir, 100);
    let out = common::grit_fmu(&scene, &dir.join("fmus"));
    for (name, id, json) in [
        ("mechanical", "grit_mechanical", "mechanical.json"),
        ("thermal", "grit_thermal", "thermal.json"),
    ] {
        let files = unzip(&out.join(format!("{name}.fmu")));
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        for expected in [
            "modelDescription.xml".to_string(),
            format!("binaries/linux64/{id}.so"),
            format!("resources/{json}"),
            "resources/scene.toml".to_string(),
            "documentation/grit_fmi2.h".to_string(),
        ] {
            assert!(
                names.contains(&expected.as_str()),
                "{name}.fmu lacks {expected}: {names:?}"
            );
        }
        let get = |n: &str| &files.iter().find(|(f, _)| f == n).unwrap().1;
        let xml = String::from_utf8(get("modelDescription.xml").clone()).unwrap();
        let description = grit_coupling::fmi2::import::read_model_description(&xml).unwrap();
        assert_eq!(description.model_identifier, id);
        // the GUID of the XML is the one in the resources
        let resources: serde_json::Value =
            serde_json::from_slice(get(&format!("resources/{json}"))).unwrap();
        assert_eq!(resources["guid"].as_str().unwrap(), description.guid);
        // the library is an ELF shared object exporting the FMI functions
        let so = get(&format!("binaries/linux64/{id}.so"));
        assert_eq!(&so[..4], b"\x7fELF");
        assert!(so.windows(15).any(|w| w == b"fmi2Instantiate"));
    }
    assert!(!out.join(".mechanical.fmu.partial").exists());
}

#[test]
fn a_unit_with_a_broken_description_refuses_to_instantiate() {
    let dir = scratch("broken");
    let scene = sliding_contact(&dir, 100);
    let out = common::grit_fmu(&scene, &dir.join("fmus"));
    // unpack the thermal FMU and break its description
    let unpacked = dir.join("thermal");
    for (name, bytes) in unzip(&out.join("thermal.fmu")) {
        let path = unpacked.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
    let unit = grit_coupling::fmi2::import::SharedUnit::load(&unpacked, "ok");
    assert!(unit.is_ok(), "{:?}", unit.err());
    drop(unit);
    std::fs::write(unpacked.join("resources/thermal.json"), "{ \"guid\": 3,").unwrap();
    let e = grit_coupling::fmi2::import::SharedUnit::load(&unpacked, "broken")
        .err()
        .expect("a broken description is refused")
        .to_string();
    assert!(e.contains("fmi2Instantiate failed"), "{e}");
    assert!(
        e.contains("thermal.json:1: the unit description does not parse"),
        "{e}"
    );
}

#[test]
fn the_oscillation_warning_crosses_the_c_abi_once_with_the_in_process_text() {
    // The hot bar of tests/data/hot_bar.toml: Crank–Nicolson far above its
    // monotone limit. Through the shared libraries the thermal unit's
    // fmi2DoStep returns fmi2Warning once and logs the warning, which
    // `grit run --units shared` prints: the same single line as the
    // in-process run, and the same thermal.maximum_principle in the summary
    // (read from the unit's maximum_principle.* outputs). Backward Euler:
    // no warning, nothing counted.
    let dir = scratch("oscillation");
    for integrator in ["crank_nicolson", "backward_euler"] {
        let [(inprocess, err_in), (shared, err_shared)] =
            ["inprocess", "shared"].map(|units| common::run_hot_bar(&dir, integrator, units));
        let lines = |err: &str| -> Vec<String> {
            err.lines()
                .filter(|l| l.starts_with("warning: "))
                .map(str::to_string)
                .collect()
        };
        let (w_in, w_shared) = (lines(&err_in), lines(&err_shared));
        println!("{integrator}: in-process {w_in:?}; shared {w_shared:?}");
        let o = &shared["thermal"]["maximum_principle"];
        assert_eq!(o, &inprocess["thermal"]["maximum_principle"], "{o}");
        assert_eq!(o["steps"].as_u64(), Some(4), "{o}");
        assert_eq!(w_shared, w_in);
        let temperature = |units: &str| {
            common::values(&dir.join(format!("{integrator}-{units}.nc")), "temperature")
        };
        assert_eq!(temperature("shared"), temperature("inprocess"));
        if integrator == "crank_nicolson" {
            assert_eq!(w_shared.len(), 1, "{err_shared}");
            assert!(
                w_shared[0].starts_with("warning: thermal step 1 oscillates: "),
                "{w_shared:?}"
            );
            assert!(o["oscillating_steps"].as_u64().unwrap() >= 1, "{o}");
            assert_eq!(o["first_oscillating_step"].as_u64(), Some(0), "{o}");
            assert!(o["worst_reversal"].as_f64().unwrap() > 1.0, "{o}");
        } else {
            assert!(w_shared.is_empty(), "{err_shared}");
            assert_eq!(o["oscillating_steps"].as_u64(), Some(0), "{o}");
            assert!(o["first_oscillating_step"].is_null(), "{o}");
        }
    }
}

type InstantiateFn = unsafe extern "C" fn(
    grit_coupling::fmi2::types::Fmi2String,
    std::ffi::c_int,
    grit_coupling::fmi2::types::Fmi2String,
    grit_coupling::fmi2::types::Fmi2String,
    *const grit_coupling::fmi2::types::Fmi2CallbackFunctions,
    grit_coupling::fmi2::types::Fmi2Boolean,
    grit_coupling::fmi2::types::Fmi2Boolean,
) -> grit_coupling::fmi2::types::Fmi2Component;
type FreeFn = unsafe extern "C" fn(grit_coupling::fmi2::types::Fmi2Component);

#[test]
fn fmi2_instantiate_with_null_functions_gives_null_in_both_units() {
    // FMI 2.0: the callback functions are a required argument. Through the
    // C ABI of each packed library (libloading), a NULL `functions` gives
    // NULL, where the same arguments with a callbacks struct (all members
    // NULL) give an instance.
    use grit_coupling::fmi2::types::{FMI2_FALSE, Fmi2CallbackFunctions};
    use std::ffi::CString;
    let dir = scratch("null_functions");
    let scene = sliding_contact(&dir, 100);
    let out = common::grit_fmu(&scene, &dir.join("fmus"));
    for (name, id) in [
        ("mechanical", "grit_mechanical"),
        ("thermal", "grit_thermal"),
    ] {
        let unpacked = dir.join(name);
        for (file, bytes) in unzip(&out.join(format!("{name}.fmu"))) {
            let path = unpacked.join(file);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, bytes).unwrap();
        }
        let xml = std::fs::read_to_string(unpacked.join("modelDescription.xml")).unwrap();
        let description = grit_coupling::fmi2::import::read_model_description(&xml).unwrap();
        let uri = grit_coupling::fmi2::import::file_uri(&unpacked.join("resources"));
        let (instance, guid, uri) = (
            CString::new("unit").unwrap(),
            CString::new(description.guid).unwrap(),
            CString::new(uri).unwrap(),
        );
        let library = unpacked.join(format!("binaries/linux64/{id}.so"));
        // SAFETY: grit's own FMU library; loading it runs no initialiser
        // beyond Rust's, and the symbols are the standard FMI 2.0 signatures.
        let lib = unsafe { libloading::Library::new(&library) }.unwrap();
        // SAFETY: fmi2Instantiate and fmi2FreeInstance have these types
        // (coupling/include/grit_fmi2.h); `lib` outlives both.
        let (instantiate, free) = unsafe {
            (
                *lib.get::<InstantiateFn>(c"fmi2Instantiate").unwrap(),
                *lib.get::<FreeFn>(c"fmi2FreeInstance").unwrap(),
            )
        };
        let callbacks = Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        // SAFETY: NUL-terminated strings and a callbacks struct that outlive
        // the calls; the instance is freed once, then not used.
        unsafe {
            let refused = instantiate(
                instance.as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ptr(),
                std::ptr::null(),
                FMI2_FALSE,
                FMI2_FALSE,
            );
            assert!(refused.is_null(), "{name}: NULL functions accepted");
            let c = instantiate(
                instance.as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ptr(),
                &callbacks,
                FMI2_FALSE,
                FMI2_FALSE,
            );
            assert!(!c.is_null(), "{name}: the same call with callbacks refused");
            free(c);
        }
        drop(lib);
    }
}
