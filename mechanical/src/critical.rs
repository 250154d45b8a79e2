//! The critical time step of velocity Verlet for the scene's springs.

use crate::material::PairTable;
use crate::setup::{BondLawSpec, Dimension};

/// The critical step and what sets it.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalStep {
    pub step: f64,
    pub reason: String,
    /// Largest α ω over the same springs (1/time). Damping sees the
    /// half-step velocity, so the ledger books about α ω Δt × the dissipated
    /// energy too much (first order; `tests/stability.rs`, docs/mechanics.md).
    pub damping_rate: f64,
}

/// Δt_c = min over contact pair types and bond laws of (2/ω)(√(1+α²) − α),
/// ω = √(K_eff / M_min): the stability limit of a two-body spring–dashpot
/// integrated by velocity Verlet with the half-step velocity in the damping.
/// M_min = m_min / 2 (the lightest pair of free particles); K_eff is the
/// larger of the normal stiffness and (1 + m R²/I) k_t for a tangential spring,
/// whose frequency rotation raises by that factor (3.5 for spheres, 3 for discs).
pub fn critical_time_step(
    table: &PairTable,
    bond_laws: &[BondLawSpec],
    lightest_mass: f64,
    dimension: Dimension,
) -> CriticalStep {
    let rot = match dimension {
        Dimension::Three => 3.5,
        Dimension::Two => 3.0,
    };
    let m = 0.5 * lightest_mass;
    let limit = |k: f64, alpha: f64| 2.0 * (m / k).sqrt() * ((1.0 + alpha * alpha).sqrt() - alpha);
    let mut best = CriticalStep {
        step: f64::INFINITY,
        reason: String::new(),
        damping_rate: 0.0,
    };
    let mut consider = |k: f64, alpha: f64, what: &str| {
        best.damping_rate = best.damping_rate.max(alpha * (k / m).sqrt());
        let s = limit(k, alpha);
        if s < best.step {
            best.step = s;
            best.reason = format!("{what}: K_eff = {k:e}, α = {alpha}, M = {m:e}");
        }
    };
    for p in table.iter() {
        consider(p.stiffness, p.damping, "contact normal spring");
        if p.friction > 0.0 {
            consider(
                rot * p.tangential_stiffness,
                p.damping,
                "contact tangential spring",
            );
        }
    }
    // A joint whose particles also touch acts in parallel with the contact:
    // K = K_j + K_c, α = (α_j √K_j + α_c √K_c) / √K.
    let parallel = |kj: f64, aj: f64, kc: f64, ac: f64| {
        (
            kj + kc,
            (aj * kj.sqrt() + ac * kc.sqrt()) / (kj + kc).sqrt(),
        )
    };
    for b in bond_laws {
        consider(b.stiffness, b.damping, "solid joint normal spring");
        consider(
            rot * b.tangential_stiffness,
            b.damping,
            "solid joint tangential spring",
        );
        for p in table.iter() {
            let (k, a) = parallel(b.stiffness, b.damping, p.stiffness, p.damping);
            consider(k, a, "solid joint and contact normal springs in parallel");
            if p.friction > 0.0 {
                let (k, a) = parallel(
                    b.tangential_stiffness,
                    b.damping,
                    p.tangential_stiffness,
                    p.damping,
                );
                consider(
                    rot * k,
                    a,
                    "solid joint and contact tangential springs in parallel",
                );
            }
        }
    }
    best
}
