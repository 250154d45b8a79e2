//! `grit calibrate`: the bulk properties of a scene's solid, from virtual
//! tests (docs/calibration.md).

use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::calibrate::{Calibration, Options, Progress, calibrate};

#[derive(clap::Args)]
pub struct Args {
    #[arg(required_unless_present = "relations")]
    scene: Option<PathBuf>,
    /// The `[[solid]]` to calibrate.
    #[arg(long, required_unless_present = "relations")]
    solid: Option<String>,
    /// Measure the micro–macro table of `bulk = { … }` targets again on the
    /// four reference packings (scenarios/calibration/) and write it here
    /// (the crate's is src/bulk/relations.toml); about 10 minutes.
    #[arg(long, conflicts_with_all = ["scene", "solid", "json", "axis", "compressive_strength", "material_angle"])]
    relations: Option<PathBuf>,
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
    /// Also compress the sample to failure: the compressive strength (slower
    /// than the tension test: it runs to several times the first joint's
    /// rupture strain).
    #[arg(long)]
    compressive_strength: bool,
    /// The material's first axis, degrees from +x toward +z, for the shear
    /// modulus G₁₂ in its axes (default: a laminate's fibre angle).
    #[arg(long, allow_hyphen_values = true, value_parser = finite_angle)]
    material_angle: Option<f64>,
}

/// A finite angle in degrees.
fn finite_angle(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("'{s}' is not a finite angle in degrees")),
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(out) = &a.relations {
        return relations(out);
    }
    let (Some(scene), Some(solid)) = (&a.scene, &a.solid) else {
        anyhow::bail!("give a scene and --solid, or --relations");
    };
    let axis = a.axis.as_deref().map(|s| match s {
        "x" => 0,
        "y" => 1,
        _ => 2,
    });
    let bar = spinner();
    let started = std::time::Instant::now();
    let options = Options {
        axis,
        packings: a.packings as usize,
        compressive_strength: a.compressive_strength,
        material_angle: a.material_angle,
    };
    let result = calibrate(scene, solid, &options, |p: Progress| {
        bar.set_message(progress(&p));
        bar.tick();
    });
    bar.finish_and_clear();
    let c =
        result.with_context(|| format!("calibrating solid '{solid}' of {}", scene.display()))?;
    print_table(&c, started.elapsed().as_secs_f64())?;
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&c.to_json())?;
        write_whole(path, &(text + "\n"))?;
    }
    Ok(())
}

/// One step of the work, as the spinner says it.
fn progress(p: &Progress) -> String {
    format!(
        "packing {}/{}: {} (step {})",
        p.packing + 1,
        p.packings,
        p.test,
        p.steps
    )
}

/// The progress display: a spinner, the time and the current test.
fn spinner() -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}").expect("a valid template"),
    );
    bar
}

/// Writes `text` to `path` through a `.part` file renamed at the end: a
/// failed write leaves nothing that looks complete.
fn write_whole(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    let tmp = path.with_extension("part");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    outln!("wrote {}", path.display());
    Ok(())
}

/// `--relations OUT`: the table measured again.
fn relations(out: &std::path::Path) -> anyhow::Result<()> {
    let bar = spinner();
    let started = std::time::Instant::now();
    let table = crate::calibrate::relations::measure_all(|kind, r, p| {
        bar.set_message(format!(
            "{} at k_s/k_n = {r}: {}",
            kind.describe(),
            progress(&p)
        ));
        bar.tick();
    });
    bar.finish_and_clear();
    let table = table.context("measuring the micro–macro relations")?;
    for p in &table.packing {
        outln!(
            "{:<26} {} particles, z = {:.2}, φ = {:.3}, k/k_p = {:.4}",
            p.packing.describe(),
            p.particles,
            p.coordination,
            p.volume_fraction,
            p.conductivity_factor
        );
        for q in &p.point {
            outln!(
                "  k_s/k_n {:<5} E d^(D-2)/K {:.4} ({:.1}%)  ν {:.4} ({:.1}%)  σ d^(D-1)/F_y {:.4} ({:.1}%)",
                q.stiffness_ratio,
                q.modulus_factor,
                100.0 * q.modulus_spread,
                q.poisson_ratio,
                100.0 * q.poisson_spread,
                q.strength_factor,
                100.0 * q.strength_spread
            );
        }
    }
    outln!("time         {:.1} s", started.elapsed().as_secs_f64());
    write_whole(out, &crate::calibrate::relations::to_toml(&table)?)
}

fn print_table(c: &Calibration, seconds: f64) -> anyhow::Result<()> {
    let p0 = &c.packings[0];
    outln!("solid        {} of {}", c.solid, c.scene);
    outln!(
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
        outln!("             2D: in-plane moduli of a plate of unit thickness in plane stress");
    }
    outln!("{:<18} {:>14} {:>10}  unit", "measure", "value", "spread");
    for (key, unit, v) in c.summary() {
        match v {
            Some((m, s)) => outln!("{key:<18} {m:>14.5e} {:>9.2}%  {unit}", 100.0 * s),
            None => outln!("{key:<18} {:>14} {:>10}  {unit}", "–", ""),
        }
    }
    for (k, p) in c.packings.iter().enumerate() {
        let seed = p
            .seed
            .map_or("lattice".to_string(), |s| format!("seed {s}"));
        outln!(
            "packing {} ({seed}): E tension {:.5e}, compression {:.5e} {} (converged in {} and {} steps); ν {:.4}{}{}{}{}",
            k + 1,
            p.tension.young_modulus,
            p.compression.young_modulus,
            c.units.stress,
            p.tension.steps,
            p.compression.steps,
            p.poisson_ratio(),
            p.shear_modulus().map_or(String::new(), |g| format!(
                "; G12 {g:.5e} {} in axes at {:.1}°",
                c.units.stress,
                c.material_angle.unwrap_or(0.0)
            )),
            p.strength
                .map_or(String::new(), |s| strength("tensile strength", &s, c)),
            p.compressive
                .map_or(String::new(), |s| strength("compressive strength", &s, c)),
            p.conduction.map_or(String::new(), |h| format!(
                "; k {:.4e} {} = {:.4} × the particles' (steady state solved directly)",
                h.conductivity, c.units.conductivity, h.factor
            )),
        );
    }
    for n in &c.notes {
        outln!("note         {n}");
    }
    outln!("time         {seconds:.1} s");
    Ok(())
}

/// A strength test's line: the peak, where, and why it stopped.
fn strength(what: &str, s: &crate::calibrate::strength::Strength, c: &Calibration) -> String {
    let why = match s.end {
        crate::calibrate::strength::End::Fell => "the stress fell below half its peak",
        crate::calibrate::strength::End::CohesionLost => {
            "every joint of the measuring region had broken"
        }
    };
    let crushed = if s.crushed_joints > 0 {
        format!(", {} of them crushed", s.crushed_joints)
    } else {
        String::new()
    };
    format!(
        "; {what} {:.4e} {} at strain {:.3e}, stopped after {} steps when {why} ({} joints broken{crushed})",
        s.peak_stress, c.units.stress, s.peak_strain, s.steps, s.broken_joints
    )
}
