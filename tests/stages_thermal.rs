//! `[[stage]]` in coupled scenes (docs/scenes.md): a stage switches a flux
//! on; the shipped bed settles, then is heated from its floor; the coupled
//! energy balance carries through.

mod common;

use common::values;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A coupled bar of 20 discs, adiabatic but for a flux on its first disc:
/// no power in the first stage (every temperature stays 300 K exactly), 2 W
/// in the second, whose flux heat is 2 W × its duration; an imposed group's
/// value changed by a stage is reported as the stage sets it.
#[test]
fn a_stage_switches_a_flux_on_and_its_heat_is_power_times_duration() {
    let text = common::flux_bar("");
    let (v, out) = common::run_text("stages", "flux", &text);
    let stages = v["stages"].as_array().unwrap();
    assert_eq!(stages[0]["steps"], 1000);
    assert_eq!(stages[1]["steps"], 2000);
    let t2 = stages[1]["end_time"].as_f64().unwrap() - stages[1]["start_time"].as_f64().unwrap();
    let heat = v["thermal"]["flux_heat"].as_f64().unwrap();
    assert!(
        rel(heat, 2.0 * t2) < 1e-12,
        "{heat:e} against {:e}",
        2.0 * t2
    );
    // the frame at the end of the cold stage (frame 1, step 1000): 300 K
    let t = values(&out, "temperature");
    let n = 20;
    assert!(
        t[n..2 * n].iter().all(|&x| x == 300.0),
        "{:?}",
        &t[n..2 * n]
    );
    assert!(t[t.len() - n] > 300.0);
    // the heat balance closes over both stages
    let residual = v["thermal"]["energy_balance_residual"].as_f64();
    if let Some(r) = residual {
        assert!(r.abs() < 1e-9 * heat, "{r:e}");
    }
}

/// scenarios/bed_settle_heat.toml: the bed settles in its first stage (the
/// kinetic energy, before the 0.3 s limit), warmed by its own dissipation
/// only (by mK: the floor is held at the initial 293.15 K), then the floor
/// at 400 K warms it from below in the second, the spheres next to it the
/// most; the coupled energy balance carries through the change of the
/// floor's temperature to 10⁻⁹ of the heat moved.
#[test]
fn the_shipped_bed_settles_then_is_heated() {
    let text = include_str!("../scenarios/bed_settle_heat.toml");
    let (v, out) = common::run_text("stages", "bed", text);
    let stages = v["stages"].as_array().unwrap();
    let (settle, heat) = (&stages[0], &stages[1]);
    assert!(
        settle["stop_reason"]
            .as_str()
            .unwrap()
            .contains("kinetic energy"),
        "{}",
        settle["stop_reason"]
    );
    let t1 = settle["end_time"].as_f64().unwrap();
    assert!(t1 < 0.3, "{t1}");
    assert_eq!(heat["stop_reason"], "duration 0.05 reached");
    let times = values(&out, "time");
    let settled = times.iter().position(|&t| t == t1).unwrap();
    let temperatures = values(&out, "temperature");
    let n = 400;
    // only the settling's own dissipation warmed it: by a few mK
    let at_settle = &temperatures[settled * n..(settled + 1) * n];
    assert!(at_settle.iter().all(|&t| (293.15..293.16).contains(&t)));
    let last = &temperatures[temperatures.len() - n..];
    assert!(last.iter().all(|&t| t > 293.15 && t < 400.0));
    // the hottest sphere lies on the floor (z < R + 1 %)
    let z = values(&out, "coordinates");
    let hottest = (0..n).max_by(|&a, &b| last[a].total_cmp(&last[b])).unwrap();
    assert!(z[z.len() - 3 * n + 3 * hottest + 2] < 0.000505);
    let balance = values(&out, "coupled_energy_balance");
    let moved = -v["thermal"]["reservoir_heat"]["wall floor"]
        .as_f64()
        .unwrap();
    assert!(moved > 0.2, "{moved}");
    let drift = (balance[balance.len() - 1] - balance[settled]).abs();
    assert!(
        drift < 1e-9 * moved,
        "balance drifted by {drift:e} of {moved:e}"
    );
    // the side walls hold the bed
    assert!(v["walls"][1]["contacts"].as_u64().unwrap() > 0);
    assert!(v["walls"][1]["force"][0].as_f64().unwrap() < 0.0);
}
