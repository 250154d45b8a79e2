//! `grit calibrate`: the bulk properties of a scene's solid, from virtual
//! tests (docs/calibration.md).

use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::calibrate::{Calibration, Progress, calibrate};

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
    /// The `[[solid]]` to calibrate.
    #[arg(long)]
    solid: String,
    /// Write the results as JSON here (in the scene's units: SI in an SI scene), only
    /// when every test passed.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Loading axis (default: the solid's longest extent).
    #[arg(long, value_parser = ["x", "y", "z"])]
    axis: Option<String>,
    /// Packings (seeds) of a random solid to calibrate on.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    packings: u32,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let axis = a.axis.as_deref().map(|s| match s {
        "x" => 0,
        "y" => 1,
        _ => 2,
    });
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}").expect("a valid template"),
    );
    let started = std::time::Instant::now();
    let result = calibrate(
        &a.scene,
        &a.solid,
        axis,
        a.packings as usize,
        |p: Progress| {
            bar.set_message(format!(
                "packing {}/{}: {} (step {})",
                p.packing + 1,
                p.packings,
                p.test,
                p.steps
            ));
            bar.tick();
        },
    );
    bar.finish_and_clear();
    let c = result
        .with_context(|| format!("calibrating solid '{}' of {}", a.solid, a.scene.display()))?;
    print_table(&c, started.elapsed().as_secs_f64());
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&c.to_json())?;
        let tmp = path.with_extension("json.part");
        std::fs::write(&tmp, text + "\n").with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn print_table(c: &Calibration, seconds: f64) {
    let p0 = &c.packings[0];
    println!("solid        {} of {}", c.solid, c.scene);
    println!(
        "sample       {} particles, {} joints, {}D, loaded along {}, section {:.4e} {}, {:.4e} {} between the grips, φ = {:.3}",
        p0.particles,
        p0.joints,
        c.dimension,
        ["x", "y", "z"][c.axis],
        p0.area,
        c.units.area,
        p0.free_length,
        c.units.length,
        p0.volume_fraction,
    );
    if c.dimension == 2 {
        println!("             2D: in-plane moduli of a plate of unit thickness in plane stress");
    }
    println!("{:<18} {:>14} {:>10}  unit", "measure", "value", "spread");
    for (key, unit, v) in c.summary() {
        match v {
            Some((m, s)) => println!("{key:<18} {m:>14.5e} {:>9.2}%  {unit}", 100.0 * s),
            None => println!("{key:<18} {:>14} {:>10}  {unit}", "–", ""),
        }
    }
    for (k, p) in c.packings.iter().enumerate() {
        let seed = p
            .seed
            .map_or("lattice".to_string(), |s| format!("seed {s}"));
        println!(
            "packing {} ({seed}): E tension {:.5e}, compression {:.5e} {} (converged in {} and {} steps); ν {:.4}{}{}",
            k + 1,
            p.tension.young_modulus,
            p.compression.young_modulus,
            c.units.stress,
            p.tension.steps,
            p.compression.steps,
            p.poisson_ratio(),
            p.strength.map_or(String::new(), |s| format!(
                "; strength {:.4e} {} at strain {:.3e}, stopped after {} steps when the stress fell below half its peak ({} joints broken)",
                s.tensile_strength, c.units.stress, s.peak_strain, s.steps, s.broken_joints
            )),
            p.conduction.map_or(String::new(), |h| format!(
                "; k {:.4e} {} = {:.4} × the particles' (steady state solved directly)",
                h.conductivity, c.units.conductivity, h.factor
            )),
        );
    }
    for n in &c.notes {
        println!("note         {n}");
    }
    println!("time         {seconds:.1} s");
}
