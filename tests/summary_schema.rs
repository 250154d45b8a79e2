//! The summary JSON against its schema, the table of docs/output.md
//! ("Summary (JSON)"): small mechanics-only and coupled scenes are run and
//! their summaries checked key by key: every key is documented, every key
//! documented as present is there, the types are the documented ones, no
//! string is a program's debug text, and the keywords are the documented
//! ones (the scene's spelling).

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{run_with_summary, scratch, write_scene};
use serde_json::Value;

/// One row of the schema table.
#[derive(Debug, Clone)]
struct Row {
    key: String,
    /// JSON types: number, string, bool, null, object, array.
    types: Vec<String>,
    /// The documented keywords of a `keyword: a, b` type.
    keywords: Option<Vec<String>>,
    unit: String,
    present: String,
}

/// The rows of the table of `docs/output.md`'s "## Summary (JSON)".
fn schema() -> Vec<Row> {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/output.md"))
            .expect("docs/output.md reads");
    parse_schema(&text)
}

fn parse_schema(text: &str) -> Vec<Row> {
    let start = text
        .find("## Summary (JSON)")
        .expect("docs/output.md has a \"## Summary (JSON)\" section");
    let section = &text[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |e| e + 3);
    let mut rows = Vec::new();
    for line in section[..end].lines() {
        if !line.starts_with("| `") {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert!(cells.len() >= 5, "a schema row of 5 columns: {line}");
        let key = cells[0].trim_matches('`').to_string();
        let (types, keywords) = match cells[1].strip_prefix("keyword: ") {
            Some(list) => (
                vec!["string".to_string()],
                Some(list.split(", ").map(str::to_string).collect()),
            ),
            None => (cells[1].split(" or ").map(str::to_string).collect(), None),
        };
        for t in &types {
            assert!(
                ["number", "string", "bool", "null", "object", "array"].contains(&t.as_str()),
                "{key}: unknown type {t:?}"
            );
        }
        let present = cells[3].to_string();
        assert!(
            ["always", "inprocess", "coupled", "shared", "optional"].contains(&present.as_str()),
            "{key}: unknown presence {present:?}"
        );
        rows.push(Row {
            key,
            types,
            keywords,
            unit: cells[2].trim_matches('`').to_string(),
            present,
        });
    }
    assert!(!rows.is_empty(), "the schema table has rows");
    rows
}

fn json_type(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

/// The key's path in the schema's spelling: a concrete key, else `*` when
/// the schema has a name key there.
fn schema_key(rows: &[Row], parent: &str, key: &str) -> String {
    let join = |k: &str| {
        if parent.is_empty() {
            k.to_string()
        } else {
            format!("{parent}.{k}")
        }
    };
    let (exact, named) = (join(key), join("*"));
    if !rows.iter().any(|r| r.key == exact) && rows.iter().any(|r| r.key == named) {
        named
    } else {
        exact
    }
}

/// Whether `s` reads like Rust's `{:?}` of a struct, an option or an enum
/// variant: `Name { field: …`, `Some(…)`, `None`, or one CamelCase word.
fn looks_like_debug(s: &str) -> bool {
    let t = s.trim();
    let camel = |w: &str| {
        let mut c = w.chars();
        c.next().is_some_and(|c| c.is_ascii_uppercase())
            && w.chars().all(|c| c.is_ascii_alphanumeric())
            && w.chars().skip(1).any(|c| c.is_ascii_uppercase())
            && w.chars().any(|c| c.is_ascii_lowercase())
    };
    let struct_syntax = t.split(" { ").count() > 1
        && t.split(" { ").next().is_some_and(|head| {
            head.rsplit(' ')
                .next()
                .is_some_and(|w| w.chars().next().is_some_and(|c| c.is_ascii_uppercase()))
        })
        && t.contains(": ");
    struct_syntax
        || t.starts_with("Some(")
        || t == "None"
        || camel(t)
        || (t.starts_with('[') && t.ends_with(']'))
        || (t.starts_with('{') && t.ends_with('}'))
}

/// How a summary was made: which presence marks make a key required.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    Mechanics,
    Coupled,
    Shared,
}

/// What is wrong with `summary` against `rows`, for a run of kind `run`.
fn check(rows: &[Row], summary: &Value, run: Run) -> Vec<String> {
    let mut errors = Vec::new();
    let mut seen = BTreeSet::new();
    walk(rows, "", summary, &mut seen, &mut errors);
    // every key documented as present, under each instance of its parent
    let required = |p: &str| match run {
        Run::Mechanics => p == "always" || p == "inprocess",
        Run::Coupled => p == "always" || p == "inprocess" || p == "coupled",
        Run::Shared => p == "always" || p == "coupled" || p == "shared",
    };
    for r in rows.iter().filter(|r| required(&r.present)) {
        let (parent, last) = match r.key.rfind(['.', '[']) {
            Some(i) if r.key[i..].starts_with('.') => (&r.key[..i], &r.key[i + 1..]),
            Some(_) => continue, // an array's elements: the array's own row
            None => ("", r.key.as_str()),
        };
        if last == "*" {
            continue;
        }
        for p in instances(summary, parent) {
            if let Value::Object(m) = p
                && !m.contains_key(last)
            {
                errors.push(format!("{}: documented as {}, missing", r.key, r.present));
            }
        }
    }
    // every unit named is one of the summary's own labels
    for r in rows {
        if let Some(kind) = r.unit.strip_prefix("units.")
            && summary["units"].get(kind).is_none()
        {
            errors.push(format!(
                "{}: unit units.{kind} is not in the summary's units",
                r.key
            ));
        }
    }
    errors
}

/// The values at the schema path `path` (`[]`: every element, `*`: every key).
fn instances<'a>(v: &'a Value, path: &str) -> Vec<&'a Value> {
    if path.is_empty() {
        return vec![v];
    }
    let mut now = vec![v];
    for part in path.split('.') {
        let (name, arrays) = match part.find("[]") {
            Some(i) => (&part[..i], part[i..].matches("[]").count()),
            None => (part, 0),
        };
        let mut next: Vec<&Value> = Vec::new();
        for x in now {
            if name == "*" {
                if let Value::Object(m) = x {
                    next.extend(m.values());
                }
            } else if let Some(y) = x.get(name) {
                next.push(y);
            }
        }
        for _ in 0..arrays {
            next = next
                .into_iter()
                .filter_map(Value::as_array)
                .flatten()
                .collect();
        }
        now = next;
    }
    now
}

fn walk(
    rows: &[Row],
    path: &str,
    v: &Value,
    seen: &mut BTreeSet<String>,
    errors: &mut Vec<String>,
) {
    if !path.is_empty() {
        seen.insert(path.to_string());
        let Some(row) = rows.iter().find(|r| r.key == path) else {
            errors.push(format!("{path}: not in docs/output.md"));
            return;
        };
        let t = json_type(v);
        if !row.types.iter().any(|d| d == t) {
            errors.push(format!(
                "{path}: a {t}, documented as {}",
                row.types.join(" or ")
            ));
        }
        if let Value::String(s) = v {
            if looks_like_debug(s) {
                errors.push(format!("{path}: {s:?} reads like debug output"));
            }
            if let Some(k) = &row.keywords
                && !k.contains(s)
            {
                errors.push(format!("{path}: {s:?} is not one of the keywords {k:?}"));
            }
        }
    }
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                walk(rows, &schema_key(rows, path, k), x, seen, errors);
            }
        }
        Value::Array(a) => {
            for x in a {
                walk(rows, &format!("{path}[]"), x, seen, errors);
            }
        }
        _ => {}
    }
}

/// `text` of a scene stopped after `steps` steps, a frame every `every`.
fn shortened(text: &str, steps: u64, every: u64) -> String {
    let mut out = String::new();
    let mut stop = false;
    let mut every_done = false;
    for line in text.lines() {
        if line.trim_start().starts_with("every") && line.contains('=') && !every_done {
            out.push_str(&format!("every = {every}\n"));
            every_done = true;
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.trim() == "[stop]" {
            out.push_str(&format!("steps = {steps}\n"));
            stop = true;
        }
    }
    if !stop {
        out.push_str(&format!("\n[stop]\nsteps = {steps}\n"));
    }
    out
}

/// Runs `file` (relative to the repository), shortened when `steps` is
/// given, and returns its summary.
fn summary_of(name: &str, file: &str, steps: Option<u64>) -> Value {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(file))
        .expect("the scene reads");
    let text = match steps {
        Some(n) => shortened(&text, n, 100),
        None => text,
    };
    summary_of_text(name, &text)
}

/// Runs the scene `text` on one thread in a fresh folder and returns its
/// summary.
fn summary_of_text(name: &str, text: &str) -> Value {
    let dir = scratch("summary-schema", name);
    let scene = write_scene(&dir, text);
    run_with_summary(&scene, &dir.join("o.nc"), &dir.join("s.json"), "1")
}

fn assert_schema(name: &str, summary: &Value, coupled: bool) {
    let run = if coupled {
        Run::Coupled
    } else {
        Run::Mechanics
    };
    let errors = check(&schema(), summary, run);
    assert!(
        errors.is_empty(),
        "{name}: the summary does not follow docs/output.md:\n{}",
        errors.join("\n")
    );
    assert_eq!(summary["units_mode"], "inprocess", "{name}");
    assert_eq!(summary.get("thermal").is_some(), coupled, "{name}");
}

#[test]
fn a_mechanics_only_3d_summary_follows_the_documented_schema() {
    let s = summary_of("column", "tests/data/small_column.toml", None);
    assert_schema("small_column", &s, false);
    // 3D, SI: the usual names
    for (kind, label) in [
        ("energy", "J"),
        ("force", "N"),
        ("power", "W"),
        ("length", "m"),
        ("time", "s"),
        ("mass", "kg"),
        ("torque", "N*m"),
        ("temperature", "K"),
    ] {
        assert_eq!(s["units"][kind], label, "units.{kind}");
    }
}

#[test]
fn mechanics_only_probes_follow_the_documented_schema() {
    // damage (abrasion), cutting
    for (name, file) in [
        ("abrasion", "tests/data/abrasion_small.toml"),
        ("cutting", "tests/data/cutting_small.toml"),
    ] {
        let s = summary_of(name, file, Some(600));
        assert_schema(name, &s, false);
    }
}

#[test]
fn a_coupled_2d_summary_follows_the_documented_schema() {
    let s = summary_of("sliding", "tests/data/small_sliding.toml", None);
    assert_schema("small_sliding", &s, true);
    let t = &s["thermal"];
    assert_eq!(t["integrator"], "backward_euler");
    assert_eq!(t["scheme"], "sequential");
    let counters = t["solver_counters"].as_object().expect("an object");
    assert!(counters.values().all(Value::is_u64), "{counters:?}");
    // 2D, SI: per metre of thickness
    for (kind, label) in [
        ("energy", "J/m"),
        ("force", "N/m"),
        ("power", "W/m"),
        ("torque", "N*m/m"),
    ] {
        assert_eq!(s["units"][kind], label, "units.{kind}");
    }
}

#[test]
fn coupled_scenes_with_walls_stages_continuation_and_cutting_follow_the_schema() {
    for (name, file, steps) in [
        ("bed", "scenarios/bed_settle_heat.toml", Some(300)),
        ("steel", "scenarios/sliding_steel.toml", Some(300)),
        (
            "cutting_heat",
            "tests/data/cutting_heat_small.toml",
            Some(600),
        ),
        ("hot_bar", "tests/data/hot_bar.toml", None),
    ] {
        let s = summary_of(name, file, steps);
        assert_schema(name, &s, true);
    }
}

#[test]
fn a_turning_group_and_a_solved_continuation_follow_the_schema() {
    // a group turning freely about a fixed pivot: its centre, angular
    // velocity and momentum, torque
    let turning = r#"[domain]
dimension = 3
gravity = [0.0, 0.0, -9.81]
[time]
step = 1.0e-5
[stop]
steps = 200
[output]
every = 100
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[group]]
name = "bob"
motion = "fixed"
rotation = "free"
centre = [0.0, 0.0, 0.0]
[[particles]]
material = "steel"
group = "bob"
positions = [[0.0005, 0.0, -0.01]]
radius = 0.001
"#;
    let s = summary_of_text("turning", turning);
    assert_schema("turning", &s, false);
    assert!(
        s["groups"][1]["angular_momentum"].is_array(),
        "{}",
        s["groups"]
    );
    assert_eq!(s["units"]["angular_velocity"], "rad/s");
    assert_eq!(s["units"]["angular_momentum"], "kg*m^2/s");
    // the small sliding contact's continuation, solved (tests/heat_time_scale.rs)
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small_sliding.toml"),
    )
    .expect("the scene reads");
    let key = "monitor = [\"lower\", \"upper\"]\n";
    assert_eq!(
        text.matches(key).count(),
        1,
        "the sliding scene's monitor moved"
    );
    let text = text
        .replace(
            key,
            &format!("{key}continuation_window = 2.0e-4\ncontinuation_tolerance = 0.05\n"),
        )
        .replace("steps = 6000", "steps = 60000");
    let s = summary_of_text("continuation", &text);
    assert_schema("continuation", &s, true);
    assert!(
        s["thermal"]["continuation"]["solution"].is_object(),
        "{}",
        s["thermal"]
    );
}

#[test]
fn a_shared_units_summary_follows_the_schema() {
    let dir = scratch("summary-schema", "shared");
    let (s, _) = common::run_hot_bar(&dir, "backward_euler", "shared");
    let errors = check(&schema(), &s, Run::Shared);
    assert!(errors.is_empty(), "--units shared:\n{}", errors.join("\n"));
    assert_eq!(s["units_mode"], "shared");
    assert_eq!(s["units"]["energy"], "J/m");
    let thermal: Vec<&String> = s["thermal"]
        .as_object()
        .expect("an object")
        .keys()
        .collect();
    assert_eq!(thermal, ["maximum_principle"]);
}

/// The checker finds what it is there to find.
#[test]
fn the_check_refuses_debug_text_camel_case_undocumented_and_missing_keys() {
    let rows = schema();
    let s = summary_of("refusals", "tests/data/hot_bar.toml", None);
    assert!(check(&rows, &s, Run::Coupled).is_empty());
    let refused = |edit: &dyn Fn(&mut Value), what: &str| {
        let mut bad = s.clone();
        edit(&mut bad);
        let errors = check(&rows, &bad, Run::Coupled);
        assert!(
            errors.iter().any(|e| e.contains(what)),
            "expected an error with {what:?}, got {errors:?}"
        );
    };
    refused(
        &|v| {
            v["thermal"]["solver_counters"] =
                "SolverCounters { symbolic_factorisations: 0, direct_solves: 1 }".into()
        },
        "thermal.solver_counters: a string",
    );
    refused(
        &|v| v["thermal"]["integrator"] = "BackwardEuler".into(),
        "reads like debug output",
    );
    refused(
        &|v| v["thermal"]["linear_solver"] = "cholesky".into(),
        "is not one of the keywords",
    );
    refused(
        &|v| v["stop_reason"] = "Some(3)".into(),
        "reads like debug output",
    );
    refused(
        &|v| v["invented"] = 1.into(),
        "invented: not in docs/output.md",
    );
    refused(
        &|v| {
            v["units"].as_object_mut().unwrap().remove("energy");
        },
        "units.energy: documented as always, missing",
    );
    refused(
        &|v| {
            v["thermal"].as_object_mut().unwrap().remove("scheme");
        },
        "thermal.scheme: documented as inprocess, missing",
    );
    refused(&|v| v["steps"] = "4000".into(), "steps: a string");
    // a mechanics-only summary need not have the coupled keys, a coupled one must
    let mut no_thermal = s.clone();
    no_thermal.as_object_mut().unwrap().remove("thermal");
    assert!(check(&rows, &no_thermal, Run::Mechanics).is_empty());
    assert!(!check(&rows, &no_thermal, Run::Coupled).is_empty());
    assert!(looks_like_debug("LinearSolverKind"));
    assert!(!looks_like_debug("backward_euler"));
    assert!(!looks_like_debug("end_time 0.2 reached"));
}
