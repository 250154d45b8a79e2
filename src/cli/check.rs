//! `grit check`: a scene's derived figures, nothing run.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    check(&a.scene)
}

fn check(path: &std::path::Path) -> anyhow::Result<()> {
    let (scene, engine) = crate::engine::prepare(path)?;
    let m = engine.solver();
    let p = m.particles();
    let free = p.free.iter().filter(|f| **f).count();
    println!("scene        {} ({})", path.display(), scene.title);
    println!(
        "dimension    {:?}, periodic {:?}",
        m.domain().dimension,
        m.domain().periodic
    );
    println!("particles    {} ({} free)", p.len(), free);
    println!("bonds        {}", m.bond_count());
    if let Some(b) = m.bonds().filter(|b| b.law_names.len() > 1) {
        let mut per_law = vec![0usize; b.law_names.len()];
        b.law.iter().for_each(|&l| per_law[l as usize] += 1);
        let list: Vec<String> = b
            .law_names
            .iter()
            .zip(&per_law)
            .map(|(n, k)| format!("{n} {k}"))
            .collect();
        println!("joint laws   {}", list.join(", "));
    }
    for d in &scene.derived {
        print_derived(d, &scene.units);
    }
    for g in m.groups() {
        println!(
            "group        {:<12} {:>8} particles, mass {:e}, rigid {}",
            g.name,
            g.members.len(),
            g.mass,
            g.is_rigid()
        );
    }
    println!(
        "contacts     {} at t = 0, {} neighbour pairs",
        m.contact_count(),
        m.neighbours().pairs.len()
    );
    let c = m.critical_step();
    println!(
        "critical Δt  {:e} {} ({})",
        c.step, scene.units.time, c.reason
    );
    println!(
        "time step    {:e} {} = {:.4} Δt_c",
        m.time_step(),
        scene.units.time,
        m.time_step() / c.step
    );
    if c.damping_rate > 0.0 {
        println!(
            "damping      α ω Δt = {:.2e}: the ledger books about this fraction of the damped energy too much (first order in Δt; docs/mechanics.md)",
            c.damping_rate * m.time_step()
        );
    }
    if let Some(t) = scene.stop.end_time {
        println!(
            "steps        {} to end_time {t}",
            (t / m.time_step()).round() as u64
        );
    }
    println!(
        "memory       {:.1} MiB (particle, pair and bond arrays)",
        m.memory_bytes() as f64 / (1 << 20) as f64
    );
    match (engine.coupled(), &scene.thermal) {
        (Some(c), Some(t)) => {
            println!(
                "coupling     {} scheme, n = {} steps, h = {:e} {}; pair capacity {}",
                scene
                    .coupling
                    .as_ref()
                    .map_or("sequential", |c| c.scheme.name()),
                c.ratio(),
                c.ratio() as f64 * m.time_step(),
                scene.units.time,
                c.thermal.pair_capacity()
            );
            println!(
                "thermal      {:?}, linear solver {:?}, T0 = {} K, {} imposed group(s), {} flux group(s), two-way: {}",
                t.integrator,
                t.solver.kind,
                t.initial_temperature,
                t.imposed.len(),
                t.flux.len(),
                t.two_way()
            );
        }
        _ => println!("thermal      none (mechanics only)"),
    }
    Ok(())
}

/// The micro parameters a solid's `bulk` targets derived, and what the
/// table predicts the solid gives.
fn print_derived(d: &crate::scene::DerivedSolid, u: &crate::scene::Units) {
    let v = &d.derived;
    let t = &d.targets;
    let si = u.length == "m" && u.mass == "kg" && u.time == "s";
    let f = if si { "N" } else { u.force.as_str() };
    let l = &u.length;
    let k_unit = crate::calibrate::MeasureUnits::of(u, d.packing.dimension()).conductivity;
    let target = |x: Option<f64>| x.map_or("(not a target)".to_string(), |x| format!("{x:.4e}"));
    println!(
        "bulk         solid \"{}\", a {} of mean diameter {:.4e} {l} (table: src/bulk/relations.toml)",
        d.solid,
        d.packing.describe(),
        v.mean_diameter
    );
    println!(
        "  targets    E {}, ν {}, tensile strength {}, k {}",
        target(t.young_modulus),
        target(t.poisson_ratio),
        target(t.tensile_strength),
        target(t.conductivity)
    );
    println!(
        "  derived    stiffness {:.4e} {f}/{l}, tangential_stiffness {:.4e} {f}/{l} (k_s/k_n = {:.4})",
        v.stiffness, v.tangential_stiffness, v.stiffness_ratio
    );
    if let Some(y) = v.yield_force {
        println!("  derived    yield_force {y:.4e} {f} (eq. 6)");
    }
    if let (Some(k), Some(m)) = (v.particle_conductivity, &d.material) {
        println!("  derived    conductivity of material \"{m}\" {k:.4e} {k_unit} (the particles')");
    }
    println!(
        "  predicted  E {:.4e}, ν {:.4} (the table at k_s/k_n = {:.4})",
        v.young_modulus, v.poisson_ratio, v.stiffness_ratio
    );
    for n in &d.notes {
        println!("  note       {n}");
    }
}
