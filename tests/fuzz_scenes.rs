//! Fuzz test of the scene checker (issue 18, item 8): random mutations of
//! the shipped scenes — keys deleted or duplicated, values scaled by
//! 10^±k, signs flipped, NaN and infinities, types swapped, tables
//! dropped, text cut short — through the path of `grit check` (parse within
//! a memory budget, prepare the engine, the thermal time scales). Every
//! outcome must be a refusal that says where (the file and a line, key or
//! table) or a scene whose derived quantities are all finite; nothing may
//! panic.
//!
//! 10⁴ mutations by default, split over two threads, each from its own
//! seed (so the cases do not depend on the threads). A longer soak:
//! `GRIT_FUZZ_MUTATIONS=1000000 cargo test --release --test fuzz_scenes`;
//! `GRIT_FUZZ_SEED` moves the seeds. A failing case is written to
//! `target/fuzz-failures/` with the mutations that made it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use grit::scene::{self, Budget};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml_edit::{DocumentMut, Item, Value};

/// The memory budget of the fuzzed scenes: the program and some 30,000
/// particles, so that a count scaled up is refused by the estimate instead
/// of being built.
const BUDGET: u64 = 64 << 20;
/// The file name the scenes are checked under (every refusal must name it).
const FILE: &str = "fuzz.toml";

/// Keys whose value bounds the work of a generator (sweeps, trials): scaled
/// up they make `grit check` itself long, by design, so they are only
/// scaled down here.
const WORK_BOUNDS: &[&str] = &["max_iterations", "max_attempts", "max_sweeps"];

/// Scenes whose check relaxes a dense packing of thousands of particles
/// (about a second each): a twentieth of the share of the others, so that
/// 10⁴ cases fit in the suite's time (the soak gives them more).
const SLOW: &[&str] = &["abrasion_"];

/// The share of a base scene among the cases.
fn weight(name: &str) -> f64 {
    if SLOW.iter().any(|s| name.starts_with(s)) {
        0.05
    } else {
        1.0
    }
}

/// One mutated scene and what made it.
struct Case {
    base: String,
    mutations: Vec<String>,
    text: String,
}

/// What the check path said.
enum Outcome {
    Refused(String),
    Accepted,
}

fn shipped_scenes() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files = Vec::new();
    let mut stack = vec![root];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

/// A table's path: each key, with its index in an array of tables.
type TablePath = Vec<(String, Option<usize>)>;

/// Every (table path, key) of a document that holds a value, arrays of
/// tables included (`material[1]`).
fn keys(doc: &DocumentMut) -> Vec<(TablePath, String)> {
    fn walk(t: &toml_edit::Table, path: &mut TablePath, out: &mut Vec<(TablePath, String)>) {
        for (k, item) in t.iter() {
            match item {
                Item::Value(_) => out.push((path.clone(), k.to_string())),
                Item::Table(sub) => {
                    path.push((k.to_string(), None));
                    walk(sub, path, out);
                    path.pop();
                }
                Item::ArrayOfTables(a) => {
                    for (i, sub) in a.iter().enumerate() {
                        path.push((k.to_string(), Some(i)));
                        walk(sub, path, out);
                        path.pop();
                    }
                }
                Item::None => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(doc.as_table(), &mut Vec::new(), &mut out);
    out
}

fn table_at<'d>(
    doc: &'d mut DocumentMut,
    path: &[(String, Option<usize>)],
) -> Option<&'d mut toml_edit::Table> {
    let mut t = doc.as_table_mut();
    for (k, i) in path {
        t = match (t.get_mut(k)?, i) {
            (Item::Table(sub), None) => sub,
            (Item::ArrayOfTables(a), Some(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(t)
}

fn path_text(path: &[(String, Option<usize>)], key: &str) -> String {
    let mut s: Vec<String> = path
        .iter()
        .map(|(k, i)| match i {
            Some(i) => format!("{k}[{i}]"),
            None => k.clone(),
        })
        .collect();
    s.push(key.to_string());
    s.join(".")
}

/// A number scaled by 10^k, k in ±1..=12 (integers stay integers when they
/// can).
fn scaled(v: &Value, rng: &mut ChaCha8Rng, key: &str) -> Option<Value> {
    let mut k: i32 = rng.random_range(1..=12);
    if WORK_BOUNDS.contains(&key) || rng.random_bool(0.5) {
        k = -k;
    }
    match v {
        Value::Float(f) => Some(Value::from(f.value() * 10f64.powi(k))),
        Value::Integer(i) => {
            let i = *i.value();
            if k > 0 {
                Some(match i.checked_mul(10i64.pow(k as u32)) {
                    Some(x) => Value::from(x),
                    None => Value::from(i as f64 * 10f64.powi(k)),
                })
            } else {
                Some(Value::from(i as f64 * 10f64.powi(k)))
            }
        }
        Value::Array(a) => {
            let mut out = toml_edit::Array::new();
            for x in a.iter() {
                out.push(scaled(x, rng, key).unwrap_or_else(|| x.clone()));
            }
            Some(Value::Array(out))
        }
        _ => None,
    }
}

fn negated(v: &Value) -> Option<Value> {
    match v {
        Value::Float(f) => Some(Value::from(-f.value())),
        Value::Integer(i) => Some(Value::from(-i.value())),
        Value::Array(a) => {
            let mut out = toml_edit::Array::new();
            for x in a.iter() {
                out.push(negated(x).unwrap_or_else(|| x.clone()));
            }
            Some(Value::Array(out))
        }
        _ => None,
    }
}

/// A value of another type, or a non-finite number.
fn swapped(v: &Value, rng: &mut ChaCha8Rng) -> Value {
    let special = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
    ];
    match rng.random_range(0..6) {
        0 => Value::from(special[rng.random_range(0..special.len())]),
        1 => Value::from(v.to_string().trim().to_string()),
        2 => Value::from(rng.random_bool(0.5)),
        3 => Value::from(rng.random_range(-3i64..=3)),
        4 => {
            let mut a = toml_edit::Array::new();
            a.push(v.clone());
            Value::Array(a)
        }
        _ => match v {
            Value::Array(a) if !a.is_empty() => {
                a.get(rng.random_range(0..a.len())).unwrap().clone()
            }
            _ => Value::from("nonsense"),
        },
    }
}

/// Applies one random mutation; returns what it did.
fn mutate(text: &mut String, rng: &mut ChaCha8Rng) -> String {
    let kind = rng.random_range(0..10);
    if kind == 0 {
        // text cut short at a character boundary
        let mut at = rng.random_range(0..=text.len());
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        text.truncate(at);
        return format!("cut at byte {at}");
    }
    if kind == 1 {
        // a line duplicated (a key twice, or a table header twice)
        let lines: Vec<&str> = text.lines().collect();
        if lines.is_empty() {
            return "nothing to duplicate".into();
        }
        let k = rng.random_range(0..lines.len());
        let mut out: Vec<&str> = lines.clone();
        out.insert(k, lines[k]);
        let what = format!("line {} duplicated: {}", k + 1, lines[k]);
        *text = out.join("\n") + "\n";
        return what;
    }
    let Ok(mut doc) = text.parse::<DocumentMut>() else {
        return "not TOML any more".into();
    };
    let all = keys(&doc);
    if all.is_empty() {
        return "no keys".into();
    }
    let (path, key) = all[rng.random_range(0..all.len())].clone();
    let at = path_text(&path, &key);
    let Some(table) = table_at(&mut doc, &path) else {
        return "no table".into();
    };
    let value = table.get(&key).and_then(|i| i.as_value()).cloned().unwrap();
    let what = match kind {
        2 => {
            table.remove(&key);
            format!("{at} deleted")
        }
        3..=5 => match scaled(&value, rng, &key) {
            Some(v) => {
                let w = format!("{at} = {v} (scaled)");
                table.insert(&key, Item::Value(v));
                w
            }
            None => format!("{at} not a number"),
        },
        6 => match negated(&value) {
            Some(v) => {
                let w = format!("{at} = {v} (sign flipped)");
                table.insert(&key, Item::Value(v));
                w
            }
            None => format!("{at} not a number"),
        },
        7..=8 => {
            let v = swapped(&value, rng);
            let w = format!("{at} = {v} (swapped)");
            table.insert(&key, Item::Value(v));
            w
        }
        _ => {
            // a whole table dropped (the one the key is in)
            let w = format!("the table of {at} dropped");
            if let Some((k, i)) = path.last().cloned()
                && let Some(parent) = table_at(&mut doc, &path[..path.len() - 1])
            {
                match (parent.get_mut(&k), i) {
                    (Some(Item::ArrayOfTables(a)), Some(i)) => {
                        a.remove(i);
                    }
                    _ => {
                        parent.remove(&k);
                    }
                }
            }
            w
        }
    };
    *text = doc.to_string();
    what
}

/// The refusal says where: the file, then a line, a key or a table.
fn located(message: &str) -> bool {
    let Some(rest) = message.strip_prefix(&format!("{FILE}:")) else {
        return false;
    };
    rest.starts_with(|c: char| c.is_ascii_digit()) || rest.contains(" key '") || rest.contains('[')
}

/// Every derived quantity `grit check` prints is finite (and a step is
/// not 0); the first that is not, in words.
fn not_finite(scene: &scene::Scene, engine: &mut grit::engine::Engine) -> Option<String> {
    let bad = |x: f64| !x.is_finite();
    let total = scene.memory.estimate.total();
    if bad(total) {
        return Some(format!("memory estimate {total}"));
    }
    let m = engine.solver();
    let (dt, dtc) = (m.time_step(), m.critical_step().step);
    if bad(dt) || dt <= 0.0 || bad(dtc) || dtc <= 0.0 {
        return Some(format!("time step {dt:e}, critical {dtc:e}"));
    }
    let damping = m.critical_step().damping_rate * dt;
    if bad(damping) {
        return Some(format!("α ω Δt = {damping}"));
    }
    let p = m.particles();
    for i in 0..p.len() {
        let values = [p.mass[i], p.inv_mass[i], p.inv_inertia[i], p.radius[i]];
        if values.iter().any(|&v| bad(v)) || p.mass[i] < f64::MIN_POSITIVE {
            return Some(format!("particle {i}: mass, 1/m, 1/I, R = {values:?}"));
        }
        if bad(p.position[i].norm_squared()) || bad(p.velocity[i].norm_squared()) {
            return Some(format!("particle {i}: position or velocity not finite"));
        }
    }
    let e = engine.solver_mut().energies();
    for (what, v) in [
        ("kinetic", e.kinetic),
        ("rotational", e.rotational),
        ("elastic", e.elastic),
        ("gravitational", e.gravitational),
    ] {
        if bad(v) {
            return Some(format!("{what} energy {v}"));
        }
    }
    None
}

/// The check path of `grit check` on one text.
fn check(text: &str) -> Result<Outcome, String> {
    let scene = match scene::parse_within(text, FILE, Budget::Bytes(BUDGET)) {
        Ok(s) => s,
        Err(e) => return Ok(Outcome::Refused(e.to_string())),
    };
    let (scene, mut engine) = match grit::engine::prepare_scene(scene) {
        Ok(x) => x,
        Err(e) => return Ok(Outcome::Refused(e.to_string())),
    };
    if let Some(c) = engine.coupled_mut() {
        match grit::engine::time_scales::time_scales(&scene, c) {
            Err(e) => return Ok(Outcome::Refused(e.to_string())),
            Ok(s) => {
                let conducting = s.limit_particle.is_some();
                if !(s.explicit_limit > 0.0 && (s.explicit_limit.is_finite() || !conducting)) {
                    return Err(format!("explicit limit {:e}", s.explicit_limit));
                }
                if let Some(t) = s.solids.iter().find(|t| !t.diffusion_time.is_finite()) {
                    return Err(format!(
                        "solid {}: diffusion time {:e}",
                        t.solid, t.diffusion_time
                    ));
                }
            }
        }
    }
    match not_finite(&scene, &mut engine) {
        Some(what) => Err(what),
        None => Ok(Outcome::Accepted),
    }
}

fn mutations() -> usize {
    std::env::var("GRIT_FUZZ_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

fn seed() -> u64 {
    std::env::var("GRIT_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(18)
}

/// Case `k`: a scene and 1–3 mutations, from seed + k.
fn case(k: usize, scenes: &[(String, String)]) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed().wrapping_mul(1_000_003).wrapping_add(k as u64));
    let total: f64 = scenes.iter().map(|(n, _)| weight(n)).sum();
    let mut pick = rng.random_range(0.0..total);
    let (base, text) = scenes
        .iter()
        .find(|(n, _)| {
            pick -= weight(n);
            pick < 0.0
        })
        .unwrap_or(&scenes[scenes.len() - 1]);
    let mut text = text.clone();
    let count = rng.random_range(1..=3);
    let mutations = (0..count).map(|_| mutate(&mut text, &mut rng)).collect();
    Case {
        base: base.clone(),
        mutations,
        text,
    }
}

/// Tally of one thread's cases.
#[derive(Default)]
struct Tally {
    refused: usize,
    accepted: usize,
    failures: Vec<(Case, String)>,
    slowest: (Duration, String),
}

/// The case a thread is checking, and since when (for the watchdog).
type Current = Mutex<Option<(usize, Instant)>>;

fn run(range: std::ops::Range<usize>, scenes: &[(String, String)], current: &Current) -> Tally {
    let mut t = Tally::default();
    for k in range {
        let c = case(k, scenes);
        let started = Instant::now();
        *current.lock().unwrap() = Some((k, started));
        let outcome = catch_unwind(AssertUnwindSafe(|| check(&c.text)));
        let took = started.elapsed();
        if took > t.slowest.0 {
            t.slowest = (
                took,
                format!("case {k} ({}: {})", c.base, c.mutations.join("; ")),
            );
        }
        match outcome {
            Ok(Ok(Outcome::Refused(message))) if located(&message) => t.refused += 1,
            Ok(Ok(Outcome::Refused(message))) => t
                .failures
                .push((c, format!("refused without a location: {message}"))),
            Ok(Ok(Outcome::Accepted)) => t.accepted += 1,
            Ok(Err(what)) => t.failures.push((c, format!("accepted with {what}"))),
            Err(panic) => {
                let message = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                t.failures.push((c, format!("panicked: {message}")));
            }
        }
    }
    t
}

fn write_failures(failures: &[(Case, String)]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    for (k, (c, why)) in failures.iter().enumerate().take(50) {
        let head = format!(
            "# from {}: {}\n# {}\n",
            c.base,
            c.mutations.join("; "),
            why.replace('\n', " ")
        );
        let _ = std::fs::write(dir.join(format!("case_{k}.toml")), head + &c.text);
    }
    dir
}

/// A case that takes longer than this is a hang (the slowest case of 10⁴
/// takes under a second).
const HANG: Duration = Duration::from_secs(60);

/// Ends the test process when a case hangs (a thread cannot be stopped),
/// after writing the case to `target/fuzz-failures/`.
fn watchdog(current: &[Current; 2], done: &AtomicBool, scenes: &[(String, String)]) {
    while !done.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(200));
        for slot in current {
            if let Some((k, since)) = *slot.lock().unwrap()
                && since.elapsed() > HANG
            {
                let c = case(k, scenes);
                let dir = write_failures(&[(c, format!("hangs: more than {HANG:?}"))]);
                eprintln!(
                    "case {k} has run for more than {HANG:?}: a hang; written to {}",
                    dir.display()
                );
                std::process::exit(101);
            }
        }
    }
}

#[test]
fn mutated_scenes_are_refused_with_a_location_or_have_finite_derived_quantities() {
    let scenes = shipped_scenes();
    assert!(scenes.len() >= 20, "{} shipped scenes", scenes.len());
    let n = mutations();
    let started = Instant::now();
    let half = n / 2;
    let current: [Current; 2] = [Mutex::new(None), Mutex::new(None)];
    let done = AtomicBool::new(false);
    let (a, b) = std::thread::scope(|s| {
        s.spawn(|| watchdog(&current, &done, &scenes));
        let first = s.spawn(|| run(0..half, &scenes, &current[0]));
        let second = s.spawn(|| run(half..n, &scenes, &current[1]));
        let tallies = (first.join().unwrap(), second.join().unwrap());
        done.store(true, Ordering::Relaxed);
        tallies
    });
    let refused = a.refused + b.refused;
    let accepted = a.accepted + b.accepted;
    let slowest = if a.slowest.0 > b.slowest.0 {
        a.slowest
    } else {
        b.slowest
    };
    let mut failures = a.failures;
    failures.extend(b.failures);
    eprintln!(
        "{n} mutations of {} scenes in {:.1} s: {refused} refused with a location, {accepted} accepted with finite derived quantities, {} failures; slowest {:.2} s: {}",
        scenes.len(),
        started.elapsed().as_secs_f64(),
        failures.len(),
        slowest.0.as_secs_f64(),
        slowest.1,
    );
    assert_eq!(refused + accepted + failures.len(), n);
    if !failures.is_empty() {
        let dir = write_failures(&failures);
        let shown: Vec<String> = failures
            .iter()
            .take(12)
            .map(|(c, why)| format!("{} [{}]: {why}", c.base, c.mutations.join("; ")))
            .collect();
        panic!(
            "{} of {n} mutated scenes failed (cases in {}):\n{}",
            failures.len(),
            dir.display(),
            shown.join("\n")
        );
    }
    // the mutations reach past the parser: some scenes are built and accepted
    assert!(accepted > n / 20, "only {accepted} of {n} accepted");
}
