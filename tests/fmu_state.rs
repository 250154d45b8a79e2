//! The FMU state functions of both exported units, through the importer
//! (`SharedUnit`, the C ABI): a state taken, steps done, the state set back
//! and the steps redone give the same outputs bit for bit; a state
//! serialized and deserialized into a fresh instance does too; a state of
//! the other unit is refused with its message.

mod common;

use grit_coupling::fmi2::import::SharedUnit;
use grit_coupling::{Connection, Master, Scheme, SendUnit, Unit};
use grit_mechanical::description::MechanicalDescription;
use std::io::Read;
use std::path::{Path, PathBuf};

/// `grit fmu` of the small sliding scene, both FMUs unpacked: (mechanical, thermal).
fn unpacked_units(dir: &Path) -> (PathBuf, PathBuf) {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml");
    let out = common::grit_fmu(&scene, &dir.join("fmus"));
    let unpack = |name: &str| {
        let target = dir.join(name);
        let file = std::fs::File::open(out.join(format!("{name}.fmu"))).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        for i in 0..zip.len() {
            let mut f = zip.by_index(i).unwrap();
            let path = target.join(f.name());
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            std::fs::write(path, bytes).unwrap();
        }
        target
    };
    (unpack("mechanical"), unpack("thermal"))
}

fn reference(unit: &SharedUnit, name: &str) -> u32 {
    unit.variables()
        .find(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference()
}

/// Mechanics heat, radius, pair count + pairs → thermal; thermal T → mechanics.
fn connections(m: &SharedUnit, t: &SharedUnit, n: usize, p: usize) -> Vec<Connection> {
    vec![
        Connection::block(0, reference(m, "heat[1]"), 1, reference(t, "heat[1]"), n),
        Connection::block(
            0,
            reference(m, "radius[1]"),
            1,
            reference(t, "radius[1]"),
            n,
        ),
        Connection::block(
            0,
            reference(m, "pair_count"),
            1,
            reference(t, "pair_count"),
            1 + 4 * p,
        ),
        Connection::block(1, reference(t, "T[1]"), 0, reference(m, "T[1]"), n),
    ]
}

/// Every output and input of both units, as bits.
fn snapshot(units: &[SharedUnit; 2]) -> Vec<Vec<u64>> {
    units
        .iter()
        .map(|u| {
            let refs: Vec<u32> = u.variables().iter().map(|v| v.value_reference()).collect();
            let mut out = vec![0.0; refs.len()];
            u.get_real(&refs, &mut out).unwrap();
            out.iter().map(|x| x.to_bits()).collect()
        })
        .collect()
}

fn steps(master: &mut Master, units: &mut [SharedUnit; 2], k: usize) -> Vec<Vec<Vec<u64>>> {
    (0..k)
        .map(|_| {
            let [a, b] = units;
            let mut lent: [&mut dyn SendUnit; 2] = [a, b];
            master.do_step(&mut lent).unwrap();
            snapshot(units)
        })
        .collect()
}

#[test]
fn fmu_states_set_back_and_deserialized_redo_the_same_steps() {
    let dir = common::scratch("fmu-state", "redo");
    let (mech_dir, therm_dir) = unpacked_units(&dir);
    let description = MechanicalDescription::read(&mech_dir.join("resources")).unwrap();
    let solver = grit_mechanical::MechanicalSolver::new(&description.setup).unwrap();
    let (n, p) = (solver.particles().len(), description.pair_capacity);
    let h = 10.0 * solver.time_step();
    let load = |tag: &str| {
        [
            SharedUnit::load(&mech_dir, &format!("mechanical-{tag}")).unwrap(),
            SharedUnit::load(&therm_dir, &format!("thermal-{tag}")).unwrap(),
        ]
    };
    let mut units = load("a");
    let names = vec!["mechanical".to_string(), "thermal".to_string()];
    let mut master = Master::new(
        names.clone(),
        Scheme::Sequential,
        h,
        connections(&units[0], &units[1], n, p),
    )
    .unwrap();
    {
        let [a, b] = &mut units;
        let mut lent: [&mut dyn SendUnit; 2] = [a, b];
        master.initialise(&mut lent, 0.0, None).unwrap();
    }
    steps(&mut master, &mut units, 30);
    // get (and serialize) the state of both, at communication step 30
    let saved = [
        units[0].save_state().unwrap(),
        units[1].save_state().unwrap(),
    ];
    let progress = master.progress();
    let first = steps(&mut master, &mut units, 40);
    assert_ne!(first[0], first[39], "the units move");
    // set the state back into the same instances, redo the steps
    units[0].restore_state(&saved[0]).unwrap();
    units[1].restore_state(&saved[1]).unwrap();
    master.restore_progress(progress);
    let again = steps(&mut master, &mut units, 40);
    assert!(first == again, "set back: the steps differ");
    // into fresh instances (initialised, then the state deserialized and set)
    let mut fresh = load("b");
    let mut master_b = Master::new(
        names,
        Scheme::Sequential,
        h,
        connections(&fresh[0], &fresh[1], n, p),
    )
    .unwrap();
    {
        let [a, b] = &mut fresh;
        let mut lent: [&mut dyn SendUnit; 2] = [a, b];
        master_b.initialise(&mut lent, 0.0, None).unwrap();
    }
    fresh[0].restore_state(&saved[0]).unwrap();
    fresh[1].restore_state(&saved[1]).unwrap();
    master_b.restore_progress(progress);
    let third = steps(&mut master_b, &mut fresh, 40);
    assert!(first == third, "deserialized: the steps differ");
    // a state of the other unit is refused, and nothing changes
    let before = snapshot(&fresh);
    let e = fresh[1].restore_state(&saved[0]).unwrap_err().to_string();
    assert!(e.contains("fmi2SetFMUstate returned Error"), "{e}");
    assert!(
        e.contains("damaged or truncated") || e.contains("another"),
        "{e}"
    );
    assert!(snapshot(&fresh) == before);
    // bytes that are no state are refused at deserialization
    let e = fresh[0]
        .restore_state(b"not a state")
        .unwrap_err()
        .to_string();
    assert!(e.contains("fmi2DeSerializeFMUstate returned Error"), "{e}");
    assert!(e.contains("not a grit state"), "{e}");
}
