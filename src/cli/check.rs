//! `grit check`: a scene's derived figures, nothing run.

mod drivers;

use crate::scene::Keyword;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    check(&a.scene)
}

fn check(path: &std::path::Path) -> anyhow::Result<()> {
    let (scene, mut engine) = crate::engine::prepare(path)?;
    let scales = match engine.coupled_mut() {
        Some(c) => Some(crate::engine::time_scales::time_scales(&scene, c)?),
        None => None,
    };
    let m = engine.solver();
    let p = m.particles();
    let free = p.free.iter().filter(|f| **f).count();
    outln!("scene        {} ({})", path.display(), scene.title);
    let periodic: Vec<&str> = ["x", "y", "z"]
        .into_iter()
        .zip(m.domain().periodic)
        .filter_map(|(axis, p)| p.then_some(axis))
        .collect();
    outln!(
        "dimension    {}, periodic {}",
        match m.domain().dimension {
            grit_mechanical::setup::Dimension::Two => "2 (the x–z plane)",
            grit_mechanical::setup::Dimension::Three => "3",
        },
        if periodic.is_empty() {
            "along no axis".to_string()
        } else {
            format!("along {}", periodic.join(", "))
        }
    );
    outln!("particles    {} ({} free)", p.len(), free);
    outln!("bonds        {}", m.bond_count());
    if let Some(b) = m.bonds().filter(|b| b.law_names.len() > 1) {
        let mut per_law = vec![0usize; b.law_names.len()];
        b.law.iter().for_each(|&l| per_law[l as usize] += 1);
        let list: Vec<String> = b
            .law_names
            .iter()
            .zip(&per_law)
            .map(|(n, k)| format!("{n} {k}"))
            .collect();
        outln!("joint laws   {}", list.join(", "));
    }
    let links = m.rigid_links().count();
    if links > 0 {
        outln!(
            "rigid links  {links} (pairs of a solid inside one rigid group: no joint; they conduct as one)"
        );
    }
    for d in &scene.derived {
        print_derived(d, &scene.units)?;
    }
    for g in m.groups() {
        outln!(
            "group        {:<12} {:>8} particles, mass {:e}, rigid {}",
            g.name,
            g.members.len(),
            g.mass,
            g.is_rigid()
        );
    }
    outln!(
        "contacts     {} at t = 0, {} neighbour pairs",
        m.contact_count(),
        m.neighbours().pairs.len()
    );
    let c = m.critical_step();
    outln!(
        "critical Δt  {:e} {} ({})",
        c.step,
        scene.units.time,
        c.reason
    );
    outln!(
        "time step    {:e} {} = {:.4} Δt_c",
        m.time_step(),
        scene.units.time,
        m.time_step() / c.step
    );
    if c.damping_rate > 0.0 {
        outln!(
            "damping      α ω Δt = {:.2e}: the ledger books about this fraction of the damped energy too much (first order in Δt; docs/mechanics.md)",
            c.damping_rate * m.time_step()
        );
    }
    if let Some(t) = scene.stop.end_time {
        outln!(
            "steps        {} to end_time {t}",
            (t / m.time_step()).round() as u64
        );
    }
    for (k, w) in scene.stop.when.iter().enumerate() {
        let combine = match scene.stop.combine {
            crate::stops::Combine::Any => "any",
            crate::stops::Combine::All => "all",
        };
        outln!(
            "stop when    #{} {}{} (combined: {combine})",
            k + 1,
            w.kind,
            if w.after > 0.0 {
                format!(", from t = {:e}", w.after)
            } else {
                String::new()
            }
        );
    }
    drivers::print(&scene, m)?;
    memory(&scene, m)?;
    match (engine.coupled(), &scene.thermal) {
        (Some(c), Some(t)) => {
            outln!(
                "coupling     {} scheme, n = {} steps, h = {:e} {}; pair capacity {}",
                scene
                    .coupling
                    .as_ref()
                    .map_or("sequential", |c| c.scheme.keyword()),
                c.ratio(),
                c.ratio() as f64 * m.time_step(),
                scene.units.time,
                c.thermal.pair_capacity()
            );
            outln!(
                "thermal      {}, linear solver {}, T0 = {} K, {} imposed group(s), {} flux group(s), two-way: {}",
                t.integrator.keyword(),
                t.solver.kind.keyword(),
                t.initial_temperature,
                t.imposed.len(),
                t.flux.len(),
                t.two_way()
            );
        }
        _ => outln!("thermal      none (mechanics only)"),
    }
    if let Some(s) = &scales {
        print_time_scales(s, &scene)?;
    }
    Ok(())
}

/// The thermal explicit limit, each solid's diffusion time and its cost in
/// mechanical steps, and the knob that bridges it when the run falls short.
fn print_time_scales(
    s: &crate::engine::time_scales::TimeScales,
    scene: &crate::scene::Scene,
) -> anyhow::Result<()> {
    let u = &scene.units;
    let axis = ["x", "y", "z"];
    let at = s
        .limit_particle
        .map_or(String::new(), |p| format!(", set by particle id {}", p + 1));
    let limit = if s.explicit_limit.is_finite() {
        format!(
            "min C_i/ΣH_ij {:.3e} {} ({:.3e} mechanical steps{at})",
            s.explicit_limit,
            u.time,
            s.explicit_limit / s.time_step
        )
    } else {
        "none: no particle conducts at the start".to_string()
    };
    outln!(
        "heat         explicit limit {limit}; acceleration m = {}, conduction acceleration r = {}",
        s.acceleration,
        s.conduction_acceleration
    );
    for d in &s.solids {
        let k = if d.bulk_conductivity {
            "its bulk conductivity"
        } else {
            "its material's, without the packing's conduction factor"
        };
        outln!(
            "  solid      \"{}\": L {:.3e} {} along {}, diffusion time L²ρc/k = {:.3e} {} (ρ {:.4e}, c {:.4e}, k {:.4e}: {k}) = {:.3e} mechanical steps at m = {}, r = {}",
            d.solid,
            d.length,
            u.length,
            axis[d.axis],
            d.diffusion_time,
            u.time,
            d.density,
            d.specific_heat,
            d.conductivity,
            d.mechanical_steps,
            s.acceleration,
            s.conduction_acceleration
        );
    }
    let Some(end) = scene
        .stop
        .end_time
        .or(scene.stop.steps.map(|n| n as f64 * s.time_step))
    else {
        return Ok(());
    };
    let thermal_end = end * s.acceleration * s.conduction_acceleration;
    if let Some(c) = scene.thermal.as_ref().and_then(|t| t.continuation) {
        outln!(
            "  note       continuation_window = {:e} {}: the run solves the thermal steady state once the mean dissipated power of two windows agrees within {} (docs/coupling.md, \"Bridging the time scales\")",
            c.window,
            u.time,
            c.tolerance
        );
        return Ok(());
    }
    if let Some(m) = s.acceleration_for(end)
        && let Some(slowest) = s
            .solids
            .iter()
            .max_by(|a, b| a.diffusion_time.total_cmp(&b.diffusion_time))
        && slowest.diffusion_time > thermal_end
    {
        outln!(
            "  note       the run ({end:e} {t}) is {:.1e} {t} of thermal time (× m r), {:.1} % of solid \"{}\"'s diffusion time: heat will not cross it. [thermal] acceleration = {:.3e} (or more) makes the thermal time reach it (docs/coupling.md, \"Bridging the time scales\")",
            thermal_end,
            100.0 * thermal_end / slowest.diffusion_time,
            slowest.solid,
            m,
            t = u.time
        );
    }
    Ok(())
}

/// The micro parameters a solid's `bulk` targets derived, and what the
/// table predicts the solid gives.
fn print_derived(d: &crate::scene::DerivedSolid, u: &crate::scene::Units) -> anyhow::Result<()> {
    let v = &d.derived;
    let t = &d.targets;
    let f = if u.si {
        "N".to_string()
    } else {
        format!("{}*{}/{}^2", u.base_mass, u.length, u.time)
    };
    let l = &u.length;
    let k_unit = crate::calibrate::MeasureUnits::of(u, d.packing.dimension()).conductivity;
    let target = |x: Option<f64>| x.map_or("(not a target)".to_string(), |x| format!("{x:.4e}"));
    outln!(
        "bulk         solid \"{}\", a {} of mean diameter {:.4e} {l} (table: src/bulk/relations.toml)",
        d.solid,
        d.packing.describe(),
        v.mean_diameter
    );
    outln!(
        "  targets    E {}, ν {}, tensile strength {}, k {}",
        target(t.young_modulus),
        target(t.poisson_ratio),
        target(t.tensile_strength),
        target(t.conductivity)
    );
    outln!(
        "  derived    stiffness {:.4e} {f}/{l}, tangential_stiffness {:.4e} {f}/{l} (k_s/k_n = {:.4})",
        v.stiffness,
        v.tangential_stiffness,
        v.stiffness_ratio
    );
    if let Some(y) = v.yield_force {
        outln!("  derived    yield_force {y:.4e} {f} (eq. 6)");
    }
    if let (Some(k), Some(m)) = (v.particle_conductivity, &d.material) {
        outln!("  derived    conductivity of material \"{m}\" {k:.4e} {k_unit} (the particles')");
    }
    outln!(
        "  predicted  E {:.4e}, ν {:.4} (the table at k_s/k_n = {:.4})",
        v.young_modulus,
        v.poisson_ratio,
        v.stiffness_ratio
    );
    for n in &d.notes {
        outln!("  note       {n}");
    }
    Ok(())
}

/// The memory estimate, part by part, against what is available; then what
/// the mechanical solver's arrays hold now that they are made.
fn memory(
    scene: &crate::scene::Scene,
    m: &grit_mechanical::MechanicalSolver,
) -> anyhow::Result<()> {
    use crate::memory::human;
    let plan = &scene.memory;
    let total = plan.estimate.total();
    match &plan.available {
        Some(a) => outln!(
            "memory       about {} needed, {} available ({}): {:.0} % of it",
            human(total),
            human(a.bytes as f64),
            a.source,
            100.0 * total / a.bytes as f64
        ),
        None => outln!(
            "memory       about {} needed; what is available is not known (no /proc/meminfo, no {})",
            human(total),
            crate::memory::available::LIMIT_VARIABLE
        ),
    }
    for part in &plan.estimate.parts {
        outln!(
            "  {:<22} {:>12} × {:>9} = {}",
            part.what,
            crate::build::common::num(part.count.round()),
            human(part.bytes_each),
            human(part.bytes())
        );
    }
    outln!(
        "  solver arrays made     {} (particle, pair and joint arrays, measured)",
        human(m.memory_bytes() as f64)
    );
    Ok(())
}
