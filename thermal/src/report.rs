//! The per-step report: the energy balance and the discrete maximum principle.
//!
//! Balance over the free particles f, for a scheme of weight θ:
//!
//! Σ_f C_i ΔT_i = Σ_f Q_i + Σ_f P_i Δt + Δt Σ_{i∈f, j∈b} H_ij (T_j^θ − T_i^θ),
//!
//! T^θ = θ T⁽ⁿ⁺¹⁾ + (1−θ) T⁽ⁿ⁾, b the imposed-temperature particles (their
//! exchange with the free ones is the boundary heat; heat and flux handed to
//! an imposed particle are absorbed by its reservoir and reported apart).
//! Conduction between free particles cancels pairwise, so the residual is
//! round-off for the explicit scheme and the direct solver, and round-off
//! again after the implicit integrators' defect correction.
//!
//! Maximum principle: with no sources, every new free temperature lies within
//! [min, max] of the old temperatures and the imposed values (old and new);
//! a source Q_i widens particle i's share of the bound by Q_i/C_i. Backward
//! Euler (A an M-matrix, row sums ≥ C_i/Δt), explicit Euler below its limit
//! and Crank–Nicolson below min_i 2C_i/Σ_j H_ij satisfy it; a violation
//! beyond 10⁻⁶ of the range is reported as an oscillation.
//!
//! Reversal (the local check): with S_i = Σ_j H_ij and m_i = Σ_j H_ij T_j^θ / S_i
//! the mean of i's neighbours at the scheme's weight, every θ-step satisfies
//! exactly T_i⁽ⁿ⁺¹⁾ − m_i − q_i = r_i (T_i⁽ⁿ⁾ − m_i), with
//! r_i = (C_i/Δt − (1−θ)S_i)/(C_i/Δt + θS_i) and q_i = (Q_i + P_iΔt)/(C_i + θS_iΔt).
//! r_i ≥ 0 for backward Euler at any step, for explicit Euler below its limit
//! and for Crank–Nicolson below 2C_i/S_i; above it Crank–Nicolson's r_i < 0
//! flips particle i's deviation from its neighbourhood to the other side (the
//! stiff modes' amplification → −1). Such a flip beyond the same threshold is
//! counted as a reversal. It catches the oscillation the global bound cannot
//! see: a 10⁴ K jump between two halves, which Crank–Nicolson at a large step
//! turns into a profile with a new extremum that still lies within [min, max].

use crate::linear::SolverUsed;
use crate::system::{NONE, Unknowns};

/// What one step did, and its energy balance (J).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    pub dt: f64,
    /// Σ_f C_i ΔT_i, with C_i at the start-of-step temperatures.
    pub stored: f64,
    /// Heat released into free particles (the `heat` array).
    pub source_heat: f64,
    /// Imposed flux into free particles, P Δt.
    pub flux_heat: f64,
    /// Heat from imposed-temperature particles into free ones.
    pub boundary_heat: f64,
    /// Heat and flux handed to imposed-temperature particles (absorbed).
    pub absorbed_by_imposed: f64,
    /// stored − (source_heat + flux_heat + boundary_heat).
    pub residual: f64,
    /// The scale against which `residual` is round-off (≲ 1e-14 × this):
    /// Σ_f (C_i |T_i| + |C_i ΔT_i| + |Q_i| + |P_i| Δt) + Σ_{f–b pairs} Δt H (|T_f| + |T_b|)
    /// (differences of temperatures carry the round-off of the temperatures).
    pub balance_scale: f64,
    pub solver: SolverUsed,
    pub cg_iterations: usize,
    pub cg_relative_residual: f64,
    /// The symbolic factorisation was (re)done this step.
    pub symbolic_factorised: bool,
    /// The numeric factorisation was redone this step.
    pub refactorised: bool,
    /// Energy defect of the linear solve removed by the uniform shift (J).
    pub energy_correction: f64,
    /// Largest amount (K) by which a free temperature left its
    /// maximum-principle bounds (0 if none).
    pub max_principle_excess: f64,
    /// Number of free particles whose new temperature left those bounds by
    /// more than the `oscillating` threshold.
    pub max_principle_violations: usize,
    /// Largest amount (K) by which a free temperature was flipped to the
    /// other side of its neighbours' mean (module doc, "Reversal"; 0 if none).
    pub reversal_excess: f64,
    /// Number of free particles whose reversal exceeds the threshold.
    pub reversals: usize,
    /// `max_principle_excess` or `reversal_excess` is above 10⁻⁶ of the
    /// temperature range: the scheme oscillates (Crank–Nicolson at a large step).
    pub oscillating: bool,
}

impl StepReport {
    /// Σ of the heat that came in: sources + flux + boundaries.
    pub fn heat_in(&self) -> f64 {
        self.source_heat + self.flux_heat + self.boundary_heat
    }
}

/// Maximum-principle violations over many steps (a run), so that an
/// oscillating scheme is reported to the user and not only in one step's report.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct OscillationTally {
    /// Solver steps taken, and those flagged `oscillating`.
    pub steps: u64,
    pub oscillating_steps: u64,
    /// Index (from 0, in `steps`) of the first flagged step.
    pub first_oscillating_step: Option<u64>,
    /// Largest `max_principle_violations` and `max_principle_excess` (K) of a step.
    pub worst_violations: usize,
    pub worst_excess: f64,
    /// Largest `reversals` and `reversal_excess` (K) of a step.
    pub worst_reversals: usize,
    pub worst_reversal: f64,
}

impl OscillationTally {
    pub fn add(&mut self, report: &StepReport) {
        if report.oscillating {
            self.first_oscillating_step.get_or_insert(self.steps);
            self.oscillating_steps += 1;
            self.worst_violations = self.worst_violations.max(report.max_principle_violations);
            self.worst_excess = self.worst_excess.max(report.max_principle_excess);
            self.worst_reversals = self.worst_reversals.max(report.reversals);
            self.worst_reversal = self.worst_reversal.max(report.reversal_excess);
        }
        self.steps += 1;
    }

    /// The warning a run gives at its first oscillating step (`None` while no
    /// step oscillated), from the tally so far: the in-process coupled run
    /// prints it (`warning: ` + this) and the thermal unit hands it over
    /// through [`grit_coupling::Unit::take_warnings`] (an exported unit logs it
    /// with fmi2Warning).
    pub fn warning(&self) -> Option<String> {
        let first = self.first_oscillating_step?;
        Some(format!(
            "thermal step {} oscillates: {} particles flipped across their \
             neighbours' mean (by up to {:.3e} K), {} outside the range of the previous \
             temperatures (by up to {:.3e} K), the discrete maximum principle broken \
             (Crank–Nicolson above twice the explicit limit); use backward Euler or a \
             smaller step; totals in the summary's thermal.maximum_principle \
             (the thermal unit's outputs maximum_principle.*)",
            first + 1,
            self.worst_reversals,
            self.worst_reversal,
            self.worst_violations,
            self.worst_excess
        ))
    }

    /// The tally as outputs of the thermal unit, `maximum_principle.<name>`:
    /// (name, unit, description), in the order of [`Self::outputs`].
    pub const OUTPUTS: [(&'static str, &'static str, &'static str); 7] = [
        (
            "steps",
            "1",
            "solver steps since the start (explicit sub-steps one by one)",
        ),
        (
            "oscillating_steps",
            "1",
            "solver steps that broke the discrete maximum principle (Crank–Nicolson oscillation)",
        ),
        (
            "first_oscillating_step",
            "1",
            "index from 0 of the first oscillating solver step, -1 if none",
        ),
        (
            "worst_violations",
            "1",
            "most particles of one step outside the range of the previous temperatures",
        ),
        (
            "worst_excess",
            "K",
            "largest excess of a temperature over that range",
        ),
        (
            "worst_reversals",
            "1",
            "most particles of one step flipped across their neighbours' mean",
        ),
        ("worst_reversal", "K", "largest such flip"),
    ];

    /// The values of [`Self::OUTPUTS`] (counts as exact whole numbers below 2⁵³).
    pub fn outputs(&self) -> [f64; 7] {
        [
            self.steps as f64,
            self.oscillating_steps as f64,
            self.first_oscillating_step.map_or(-1.0, |s| s as f64),
            self.worst_violations as f64,
            self.worst_excess,
            self.worst_reversals as f64,
            self.worst_reversal,
        ]
    }

    /// The tally back from the values of [`Self::outputs`].
    pub fn from_outputs(v: [f64; 7]) -> Self {
        OscillationTally {
            steps: v[0] as u64,
            oscillating_steps: v[1] as u64,
            first_oscillating_step: (v[2] >= 0.0).then_some(v[2] as u64),
            worst_violations: v[3] as usize,
            worst_excess: v[4],
            worst_reversals: v[5] as usize,
            worst_reversal: v[6],
        }
    }

    /// Adds the steps of `other`, taken after these.
    pub fn merge(&mut self, other: &OscillationTally) {
        if let Some(first) = other.first_oscillating_step {
            self.first_oscillating_step
                .get_or_insert(self.steps + first);
        }
        self.steps += other.steps;
        self.oscillating_steps += other.oscillating_steps;
        self.worst_violations = self.worst_violations.max(other.worst_violations);
        self.worst_excess = self.worst_excess.max(other.worst_excess);
        self.worst_reversals = self.worst_reversals.max(other.worst_reversals);
        self.worst_reversal = self.worst_reversal.max(other.worst_reversal);
    }
}

/// Inputs of the balance.
pub struct BalanceInput<'a> {
    pub dt: f64,
    pub theta: f64,
    pub pairs: &'a [[u32; 2]],
    pub conductance: &'a [f64],
    pub capacity: &'a [f64],
    pub heat: &'a [f64],
    pub flux_power: &'a [f64],
    pub old: &'a [f64],
    pub new: &'a [f64],
    pub unknowns: &'a Unknowns,
}

/// Fills the balance and maximum-principle fields of `report`. Cost O(pairs + N);
/// `scratch` is resized to 3N (allocates only the first time).
pub fn fill_balance(report: &mut StepReport, b: &BalanceInput<'_>, scratch: &mut Vec<f64>) {
    let free = &b.unknowns.free_index;
    let (mut stored, mut source, mut flux, mut absorbed) = (0.0, 0.0, 0.0, 0.0);
    let mut scale = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, &r) in free.iter().enumerate() {
        if r != NONE {
            stored += b.capacity[i] * (b.new[i] - b.old[i]);
            source += b.heat[i];
            flux += b.flux_power[i] * b.dt;
            scale += b.capacity[i] * b.new[i].abs()
                + (b.capacity[i] * (b.new[i] - b.old[i])).abs()
                + b.heat[i].abs()
                + (b.flux_power[i] * b.dt).abs();
            let e = (b.heat[i] + b.flux_power[i] * b.dt) / b.capacity[i];
            lo = lo.min(b.old[i] + e.min(0.0));
            hi = hi.max(b.old[i] + e.max(0.0));
        } else {
            absorbed += b.heat[i] + b.flux_power[i] * b.dt;
            lo = lo.min(b.old[i]).min(b.new[i]);
            hi = hi.max(b.old[i]).max(b.new[i]);
        }
    }
    // The heat across the boundary to imposed nodes; for the reversals, S_i
    // and Σ_j H_ij T_j^θ per particle.
    let mut boundary = 0.0;
    let theta = b.theta;
    let n = free.len();
    scratch.clear();
    scratch.resize(2 * n, 0.0);
    // T^θ of every node, once (not twice per pair)
    scratch.extend((b.new.iter().zip(b.old)).map(|(&new, &old)| theta * new + (1.0 - theta) * old));
    let (sum_h, rest) = scratch.split_at_mut(n);
    let (sum_ht, weighted) = rest.split_at_mut(n);
    let weighted: &[f64] = weighted;
    for (&[i, j], &h) in b.pairs.iter().zip(b.conductance) {
        let (i, j) = (i as usize, j as usize);
        let (ti, tj) = (weighted[i], weighted[j]);
        let (fi, fj) = (free[i] != NONE, free[j] != NONE);
        if fi != fj {
            let (tf, tg) = if fi { (ti, tj) } else { (tj, ti) };
            boundary += b.dt * h * (tg - tf);
            scale += b.dt * h * (tg.abs() + tf.abs());
        }
        sum_h[i] += h;
        sum_h[j] += h;
        sum_ht[i] += h * tj;
        sum_ht[j] += h * ti;
    }
    let range = hi - lo;
    let magnitude = hi.abs().max(lo.abs()).max(1.0);
    let threshold = 1e-6 * range + 1e-12 * magnitude;
    let mut excess: f64 = 0.0;
    let mut violations = 0;
    for (i, &r) in free.iter().enumerate() {
        if r != NONE {
            let e = (b.new[i] - hi).max(lo - b.new[i]);
            excess = excess.max(e);
            violations += (e > threshold) as usize;
        }
    }
    let mut reversal: f64 = 0.0;
    let mut reversals = 0;
    for (i, &r) in free.iter().enumerate() {
        if r != NONE && sum_h[i] > 0.0 {
            let mean = sum_ht[i] / sum_h[i];
            let q =
                (b.heat[i] + b.flux_power[i] * b.dt) / (b.capacity[i] + theta * sum_h[i] * b.dt);
            let (before, after) = (b.old[i] - mean, b.new[i] - mean - q);
            if before * after < 0.0 {
                reversal = reversal.max(after.abs());
                reversals += (after.abs() > threshold) as usize;
            }
        }
    }
    report.stored = stored;
    report.source_heat = source;
    report.flux_heat = flux;
    report.boundary_heat = boundary;
    report.absorbed_by_imposed = absorbed;
    report.residual = stored - (source + flux + boundary);
    report.balance_scale = scale;
    report.max_principle_excess = excess;
    report.max_principle_violations = violations;
    report.reversal_excess = reversal;
    report.reversals = reversals;
    report.oscillating = excess > threshold || reversal > threshold;
}

/// What the last successful step of a [`crate::ThermalSolver`] used, to compute
/// its conducted heat after the fact: Δt, θ, T⁽ⁿ⁾, T⁽ⁿ⁺¹⁾ and the effective
/// conductance of each pair of the graph it ran on (pattern `pattern_id`).
#[derive(Debug, Clone, Copy)]
pub struct LastStep<'a> {
    pub dt: f64,
    pub theta: f64,
    pub pattern_id: u64,
    /// H_ij per graph pair as the step used them (after temperature scaling).
    pub conductance: &'a [f64],
    pub old: &'a [f64],
    pub new: &'a [f64],
}

impl LastStep<'_> {
    /// T_i^θ = θ T_i⁽ⁿ⁺¹⁾ + (1−θ) T_i⁽ⁿ⁾.
    pub fn weighted(&self, i: usize) -> f64 {
        self.theta * self.new[i] + (1.0 - self.theta) * self.old[i]
    }

    /// Heat conducted into `i` from `j` over the step along graph pair `k`:
    /// Δt H_k (T_j^θ − T_i^θ).
    pub fn pair_flow(&self, k: usize, i: usize, j: usize) -> f64 {
        self.dt * self.conductance[k] * (self.weighted(j) - self.weighted(i))
    }

    /// Heat conducted over the step into the particles where `inside` holds,
    /// Σ over the pairs with exactly one end inside of Δt H (T_out^θ − T_in^θ).
    /// `pairs` are the graph's (same pattern). Cost O(pairs).
    pub fn flow_into(&self, pairs: &[[u32; 2]], inside: impl Fn(usize) -> bool) -> f64 {
        let mut q = 0.0;
        for (k, &[i, j]) in pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            match (inside(i), inside(j)) {
                (true, false) => q += self.pair_flow(k, i, j),
                (false, true) => q += self.pair_flow(k, j, i),
                _ => {}
            }
        }
        q
    }
}
