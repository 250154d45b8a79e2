//! The memory check of a scene: its [`Estimate`] from the resolved blocks
//! (before any particle is made) and again from the made particles (before
//! the solvers allocate), refused when it exceeds what the machine leaves a
//! run, at the key that sets the largest part.

use grit_thermal::{IntegratorKind, LinearSolverKind, Preconditioner};

use crate::memory::{Available, Counts, Estimate, Factor, Heat, available, human};

use super::error::SceneError;
use super::parse::{Parsed, Section};
use super::resolve::{Body, Resolved};

/// How much memory a scene may plan for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// What this machine leaves a run ([`available`]).
    Machine,
    /// At most this many bytes (tests, and the fuzz test's small scenes).
    Bytes(u64),
}

/// A scene's estimate and what it was checked against.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryPlan {
    pub estimate: Estimate,
    /// None: neither the kernel nor `GRIT_MEMORY_LIMIT` says (not checked).
    pub available: Option<Available>,
}

/// The counts of a resolved scene: `particles` made so far (None: the blocks'
/// estimates).
fn counts(r: &Resolved, particles: Option<(f64, f64)>) -> Counts {
    let (n, in_solids) = particles.unwrap_or_else(|| {
        r.blocks.iter().fold((0.0, 0.0), |(n, s), b| {
            let k = b.estimated();
            let solid = match &b.body {
                Body::Laminate { parts, .. } => parts.iter().any(|p| p.solid.is_some()),
                _ => b.ids.solid.is_some(),
            };
            (n + k, s + if solid { k } else { 0.0 })
        })
    });
    let thermal = r.thermal.as_ref().map(|t| Heat {
        multigrid: t.integrator != IntegratorKind::ExplicitEuler
            && t.solver.kind != LinearSolverKind::Direct
            && match t.solver.preconditioner {
                Preconditioner::Multigrid => true,
                Preconditioner::Auto => {
                    n >= grit_thermal::footprint::automatic_multigrid_min_nodes() as f64
                }
                _ => false,
            },
        factor: match (t.integrator, t.solver.kind) {
            (IntegratorKind::ExplicitEuler, _) | (_, LinearSolverKind::Iterative) => Factor::None,
            (_, LinearSolverKind::Direct) => Factor::UpTo(t.solver.max_factor_bytes as f64),
            (_, LinearSolverKind::Auto) => {
                Factor::UpTo(grit_thermal::footprint::automatic_factor_cap())
            }
        },
    });
    Counts {
        particles: n,
        in_solids,
        dimension: if r.domain.two_d { 2 } else { 3 },
        skin_fraction: r.skin_fraction,
        walls: r.walls.len(),
        thermal,
    }
}

/// The estimate of `r` before its particles are made, checked against the
/// budget.
pub(crate) fn before_build(
    p: &Parsed,
    r: &Resolved,
    budget: Budget,
) -> Result<MemoryPlan, SceneError> {
    check(p, r, Estimate::of(&counts(r, None)), budget)
}

/// The estimate of `r` with its particles made (`setup`), checked again.
pub(crate) fn after_build(
    p: &Parsed,
    r: &Resolved,
    setup: &grit_mechanical::MechanicalSetup,
    budget: Budget,
) -> Result<MemoryPlan, SceneError> {
    let n = setup.particles.len() as f64;
    let in_solids = setup.particles.iter().filter(|s| s.solid.is_some()).count() as f64;
    check(p, r, Estimate::of(&counts(r, Some((n, in_solids)))), budget)
}

fn check(
    p: &Parsed,
    r: &Resolved,
    estimate: Estimate,
    budget: Budget,
) -> Result<MemoryPlan, SceneError> {
    let available = match budget {
        Budget::Machine => available().map_err(|e| p.cx.err(0, "", "", e.to_string()))?,
        Budget::Bytes(bytes) => Some(Available {
            bytes,
            source: crate::memory::Source::Budget,
        }),
    };
    let plan = MemoryPlan {
        estimate,
        available,
    };
    match available {
        Some(a) if plan.estimate.total() > a.bytes as f64 => Err(refusal(p, r, &plan, a)),
        _ => Ok(plan),
    }
}

/// The refusal of a scene that does not fit, at the key of its largest
/// block (or `[thermal] solver` when the factor is the largest part).
fn refusal(p: &Parsed, r: &Resolved, plan: &MemoryPlan, a: Available) -> SceneError {
    let e = &plan.estimate;
    let message = format!(
        "the scene needs about {} of memory ({}) and {} is available ({}): make it smaller, or run it where more memory is free (docs/memory.md)",
        human(e.total()),
        breakdown(e),
        human(a.bytes as f64),
        a.source,
    );
    if e.largest().what == crate::memory::estimate::FACTOR
        && let Some(sec) = Section::at(&p.cx, &p.index, "thermal")
    {
        return sec.err("solver", message);
    }
    let biggest = r
        .blocks
        .iter()
        .max_by(|a, b| a.estimated().total_cmp(&b.estimated()));
    match biggest {
        Some(b) => {
            let (key, line) = b.size_key();
            b.sec.err_at(&key, line, message)
        }
        None => p.cx.err(1, "", "particles", message),
    }
}

/// The parts of an estimate, largest first: `particles 4.1 GiB, …`.
pub fn breakdown(e: &Estimate) -> String {
    let mut parts: Vec<_> = e.parts.iter().filter(|p| p.bytes() > 0.0).collect();
    parts.sort_by(|a, b| b.bytes().total_cmp(&a.bytes()));
    parts
        .iter()
        .map(|p| format!("{} {}", p.what, human(p.bytes())))
        .collect::<Vec<_>>()
        .join(", ")
}
