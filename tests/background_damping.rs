//! `[time] background_damping` (docs/scenes.md, docs/mechanics.md): the free
//! particles' velocities × e^{−c Δt} each step, the kinetic energy taken
//! booked as its own term and, in a coupled run, reported as lost (not
//! heat): both energy balances close.

mod common;

use common::{grit, scratch, stderr, write_scene};

/// One free sphere (R = 1 mm, ρ = 7800) moving at 0.1 m/s through empty space.
fn coasting(time: &str) -> String {
    format!(
        r#"[domain]
dimension = 3
[time]
step = 1.0e-5
{time}
[stop]
steps = 1000
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1
[[particles]]
material = "steel"
positions = [[0.0, 0.0, 0.0]]
velocity = [0.1, 0.0, 0.0]
radius = 0.001
"#
    )
}

fn run(name: &str, text: &str) -> (serde_json::Value, std::path::PathBuf) {
    common::run_text("background_damping", name, text)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// v(t) = v₀ e^{−ct}; the energy booked is ½ m v₀² (1 − e^{−2ct}), and the
/// balance stays at ½ m v₀².
#[test]
fn a_coasting_sphere_slows_as_e_to_the_minus_ct_and_the_ledger_closes() {
    let c: f64 = 50.0;
    let (v, _) = run("coast", &coasting(&format!("background_damping = {c}")));
    let t: f64 = 1000.0 * 1.0e-5;
    let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let e0 = 0.5 * m * 0.01;
    let e = &v["energies"];
    let kinetic = e["kinetic"].as_f64().unwrap();
    assert!(
        rel(kinetic, e0 * (-2.0 * c * t).exp()) < 1e-12,
        "{kinetic:e}"
    );
    let lost = e["dissipated"]["background_damping"].as_f64().unwrap();
    assert!(
        rel(lost, e0 * (1.0 - (-2.0 * c * t).exp())) < 1e-12,
        "{lost:e}"
    );
    assert!(rel(e["balance"].as_f64().unwrap(), e0) < 1e-12, "{e}");
    // without it: no such term in the summary, the sphere coasts
    let (v, _) = run("free", &coasting(""));
    assert!(
        v["energies"]["dissipated"]
            .get("background_damping")
            .is_none()
    );
    assert!(rel(v["energies"]["kinetic"].as_f64().unwrap(), e0) < 1e-12);
}

/// The small coupled sliding contact with background damping: the energy it
/// takes is not heat, and the coupled balance, which counts it as lost,
/// holds.
#[test]
fn in_a_coupled_run_the_background_damping_is_lost_and_the_balance_holds() {
    let text = std::fs::read_to_string("tests/data/small_sliding.toml")
        .unwrap()
        .replace(
            "step_fraction = 0.2\n",
            "step_fraction = 0.2\nbackground_damping = 200.0\n",
        );
    let (v, out) = run("coupled", &text);
    let lost = v["energies"]["dissipated"]["background_damping"]
        .as_f64()
        .unwrap();
    let file = netcdf::open(&out).unwrap();
    let series = |name: &str| -> Vec<f64> {
        file.variable(name)
            .unwrap_or_else(|| panic!("{name}"))
            .get_values::<f64, _>(..)
            .unwrap()
    };
    let balance = series("coupled_energy_balance");
    let handed = series("heat_handed_over");
    let dissipated = series("dissipated_energy");
    let last = balance.len() - 1;
    // the mechanics' dissipation = heat handed over + background damping
    assert!(
        rel(dissipated[last] - handed[last], lost) < 1e-6,
        "{} − {} against {lost:e}",
        dissipated[last],
        handed[last]
    );
    // the coupled balance drifts exactly as the mechanics' own (its
    // integration error, 0.2 % of the work), not by the 0.2 J/m lost
    let mechanical = series("energy_balance");
    let work = series("driver_work")[last];
    let drift = balance[last] - balance[0];
    let own = mechanical[last] - mechanical[0];
    assert!(lost > 0.03 * work, "lost {lost:e} of {work:e}");
    assert!(
        (drift - own).abs() < 1e-9 * work,
        "drift {drift:e} against {own:e}"
    );
    assert!(own.abs() < 0.005 * work, "{own:e}");
}

#[test]
fn grit_check_says_the_background_damping() {
    let dir = scratch("background_damping", "check");
    let scene = write_scene(&dir, &coasting("background_damping = 50.0"));
    let o = grit(&["check", scene.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    // e^{−50 × 1e-5}
    assert!(
        o.status.success()
            && out.contains("background c = 5e1 1/s")
            && out.contains("× 0.999500 per step"),
        "{out}"
    );
}

#[test]
fn a_negative_rate_is_refused_at_its_key() {
    let dir = scratch("background_damping", "refused");
    let scene = write_scene(&dir, &coasting("background_damping = -1.0"));
    let o = grit(&["check", scene.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains(":5:")
            && e.contains("background_damping")
            && e.contains("must be ≥ 0"),
        "{e}"
    );
}
