//! The critical time step of velocity Verlet for the scene's springs.

use crate::domain::Dimension;
use crate::models::spring::{Spring, SpringKind};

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

/// Δt_c = min over the contact springs of every pair of materials and the
/// springs of every bond law of (2/ω)(√(1+α²) − α), ω = √(K_eff / M_min): the
/// stability limit of a two-body spring–dashpot integrated by velocity Verlet
/// with the half-step velocity in the damping. M_min = m_min / 2 (the lightest
/// pair of free particles); K_eff is the normal stiffness, or (1 + m R²/I) k_t
/// for a tangential spring, whose frequency rotation raises by that factor
/// (3.5 for spheres, 3 for discs). `contact` holds, per pair of materials, the
/// model's springs ([`crate::models::contact::ContactModel::springs`]: the
/// normal one, then the tangential one with friction); `bonds` the normal and
/// tangential spring of each bond law.
pub fn critical_time_step(
    contact: &[Vec<Spring>],
    bonds: &[[Spring; 2]],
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
    let mut consider = |k: f64, alpha: f64, what: &str, note: &Option<String>| {
        best.damping_rate = best.damping_rate.max(alpha * (k / m).sqrt());
        let s = limit(k, alpha);
        if s < best.step {
            best.step = s;
            best.reason = format!("{what}: K_eff = {k:e}, α = {alpha}, M = {m:e}");
            if let Some(note) = note {
                best.reason.push_str("; ");
                best.reason.push_str(note);
            }
        }
    };
    let scaled = |s: &Spring, k: f64| match s.kind {
        SpringKind::Normal => k,
        SpringKind::Tangential => rot * k,
    };
    for springs in contact {
        for s in springs {
            let what = match s.kind {
                SpringKind::Normal => "contact normal spring",
                SpringKind::Tangential => "contact tangential spring",
            };
            consider(scaled(s, s.stiffness), s.damping, what, &s.note);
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
    for [normal, tangential] in bonds {
        consider(
            normal.stiffness,
            normal.damping,
            "solid joint normal spring",
            &None,
        );
        consider(
            rot * tangential.stiffness,
            tangential.damping,
            "solid joint tangential spring",
            &None,
        );
        for springs in contact {
            for s in springs {
                let (joint, what) = match s.kind {
                    SpringKind::Normal => {
                        (normal, "solid joint and contact normal springs in parallel")
                    }
                    SpringKind::Tangential => (
                        tangential,
                        "solid joint and contact tangential springs in parallel",
                    ),
                };
                let (k, a) = parallel(joint.stiffness, joint.damping, s.stiffness, s.damping);
                consider(scaled(s, k), a, what, &s.note);
            }
        }
    }
    best
}
