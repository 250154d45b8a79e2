//! The automatic choice between the direct and the iterative solver, and of
//! the iterative solver's preconditioner, per step.
//!
//! A cost model, deterministic (it uses counts, never timings, so a run does
//! not depend on the machine's load), with constants measured on this
//! project's 2-core machine by `bench_implicit --crossover` and
//! `bench_implicit --multigrid` (docs/thermal.md), in units of one
//! Jacobi-CG iteration, c_cg (N + 2 pairs) seconds:
//!
//! * CG with a polynomial preconditioner: it(d) · f, with d = max_i θ Σ_j
//!   H_ij Δt / C_i the dominance (the Jacobi-scaled condition number is at
//!   most 1 + 2d), it(d) the fitted Jacobi-CG iteration count
//!   ([`AutoRule::cg_iterations`], capped by 8.5 N^{1/dim},
//!   [`AutoRule::cg_iterations_for`]) and f the cost of the preconditioner
//!   against Jacobi: 1 for Jacobi, (1 + q m)/(m + 1)^0.9 for Chebyshev of
//!   degree m (its m products cost q of a Jacobi-CG iteration each, and it
//!   cuts the iterations by ~(m + 1)^0.9; [`AutoRule::preconditioner_factor`]).
//! * CG with multigrid: it_mg(d) · q_mg + s_mg · b, it_mg(d) = 2 + 2.5
//!   log₁₀ max(d, 1) the measured iterations (nearly independent of N),
//!   q_mg the cost of one of them (3 in 2D, 7 in 3D), s_mg that of a
//!   hierarchy build (60, 100) and b = 0.2 the builds per solve
//!   ([`AutoRule::multigrid_units`]).
//! * Cholesky (numeric + solve, nested-dissection ordering, 6-neighbour
//!   graphs): t = a N^p, factor bytes = b N^q, with (a, p, b, q) per dimension;
//!   when the factor of this very matrix is already held, only the solve,
//!   t = s · factor bytes.
//! * A factor estimated above `max_factor_bytes` rules the direct solver out.
//!
//! With `Preconditioner::Auto` (the default) CG uses the cheaper of Chebyshev
//! 8 and multigrid; the solver with the smaller estimate is used. In
//! practice: CG with Chebyshev for every step up to ~100 × the explicit
//! limit at any size, and for 3D above ~3·10³ unknowns at any step up to
//! ~3·10³ × the limit; CG with multigrid for large 3D systems (N ≳ 3·10⁴)
//! above ~3·10³ × the limit and for 2D systems of ~10⁶ unknowns above ~10³
//! × the limit; the direct solver for smaller 2D systems at ≳ 10³ × the
//! limit and for tiny 3D systems at large steps. (With Jacobi the CG region is
//! smaller: a few tens of times the limit, 3D above ~2·10⁴ unknowns.)

use crate::error::{RestoreError, ThermalError};
use crate::linear::direct::DirectSolver;
use crate::linear::iterative::IterativeSolver;
use crate::linear::{
    LinearSolver, LinearState, LinearTimings, SolveInfo, SolverCounters, SolverUsed, SparseSystem,
};
use crate::setup::{LinearSolverSettings, Preconditioner};

/// A power law t = coefficient · N^exponent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    pub coefficient: f64,
    pub exponent: f64,
}

impl PowerLaw {
    pub fn at(&self, n: usize) -> f64 {
        self.coefficient * (n as f64).powf(self.exponent)
    }
}

/// The constants of the cost model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoRule {
    /// Seconds per stored matrix entry (N + 2 pairs) per Jacobi-CG iteration.
    pub cg_entry_seconds: f64,
    /// The Jacobi-CG iteration count is also capped by this × N^{1/dim}
    /// (the graph's own conditioning bounds it at very large steps: κ of a
    /// lattice Laplacian grows like its side squared).
    pub cg_iterations_per_side: f64,
    /// The CG preconditioner the estimate is for.
    pub preconditioner: Preconditioner,
    /// Cost of one product of the Chebyshev preconditioner, as a fraction of
    /// one Jacobi-CG iteration (q).
    pub chebyshev_product_cost: f64,
    /// Cost of one multigrid-CG iteration, in Jacobi-CG iterations (q_mg),
    /// in 2D and 3D (the 3D coarse matrices are denser: ~34 entries per row
    /// on the first coarse level against ~15).
    pub multigrid_iteration_cost: [f64; 2],
    /// Cost of a multigrid hierarchy build, in Jacobi-CG iterations (s_mg),
    /// in 2D and 3D.
    pub multigrid_build_cost: [f64; 2],
    /// `Auto` considers multigrid only from this many unknowns on (below,
    /// the measured gains were nil or within the noise: 3D and 2D 10⁴).
    pub multigrid_min_unknowns: usize,
    /// Hierarchy builds per solve assumed (b; at most one per
    /// [`crate::linear::iterative::MULTIGRID_MAX_SOLVES`] solves, more when
    /// the step or the contacts change).
    pub multigrid_builds_per_solve: f64,
    /// Cholesky numeric factorisation + solve, seconds, in 2D and 3D.
    pub direct_seconds_2d: PowerLaw,
    pub direct_seconds_3d: PowerLaw,
    /// Cholesky factor size, bytes, in 2D and 3D.
    pub factor_bytes_2d: PowerLaw,
    pub factor_bytes_3d: PowerLaw,
    /// Triangular solves, seconds per byte of factor.
    pub solve_seconds_per_byte: f64,
    /// Factors estimated above this are not attempted.
    pub max_factor_bytes: f64,
}

impl Default for AutoRule {
    fn default() -> Self {
        AutoRule {
            cg_entry_seconds: 4.0e-9,
            cg_iterations_per_side: 8.5,
            preconditioner: Preconditioner::default(),
            chebyshev_product_cost: 0.25,
            multigrid_iteration_cost: [3.0, 7.0],
            multigrid_build_cost: [60.0, 100.0],
            multigrid_builds_per_solve: 0.2,
            multigrid_min_unknowns: 20_000,
            direct_seconds_2d: PowerLaw {
                coefficient: 3.9e-7,
                exponent: 1.097,
            },
            direct_seconds_3d: PowerLaw {
                coefficient: 3.18e-9,
                exponent: 1.739,
            },
            factor_bytes_2d: PowerLaw {
                coefficient: 135.7,
                exponent: 1.108,
            },
            factor_bytes_3d: PowerLaw {
                coefficient: 35.0,
                exponent: 1.412,
            },
            solve_seconds_per_byte: 2.5e-10,
            max_factor_bytes: 4.0 * (1u64 << 30) as f64,
        }
    }
}

impl AutoRule {
    /// Estimated CG iterations at dominance d (tolerance ~1e-8): 4 + 5.5 √d
    /// up to d = 100, then 59 (d/100)^0.4 (the measured counts grow slower
    /// than √d there, bounded by the graph's own spectrum).
    pub fn cg_iterations(dominance: f64) -> f64 {
        let d = dominance.max(0.0);
        if d <= 100.0 {
            4.0 + 5.5 * d.sqrt()
        } else {
            59.0 * (d / 100.0).powf(0.4)
        }
    }

    /// CG time with the polynomial preconditioner `preconditioner` over
    /// Jacobi-CG time: 1 for Jacobi, (1 + q m)/(m + 1)^0.9 for Chebyshev of
    /// degree m (measured: the iterations fall as (m + 1)^-0.9, e.g. 53 →
    /// 12, 9, 7 for m = 4, 6, 8 at 3D 10⁶ and 100 ×; one product costs q ≈
    /// 0.2–0.35 of a Jacobi iteration, most of which is faer's vector
    /// updates). Multigrid and `Auto` are not polynomial: NaN (see
    /// [`Self::cg_units`]).
    pub fn preconditioner_factor(&self, preconditioner: Preconditioner) -> f64 {
        match preconditioner {
            Preconditioner::Jacobi => 1.0,
            Preconditioner::Chebyshev { degree } => {
                let m = degree as f64;
                (1.0 + self.chebyshev_product_cost * m) / (m + 1.0).powf(0.9)
            }
            Preconditioner::Multigrid | Preconditioner::Auto => f64::NAN,
        }
    }

    /// Estimated multigrid-CG iterations at dominance d: 2 + 2.5 log₁₀
    /// max(d, 1) (measured on the 3D and 2D benchmark graphs, 10⁴–10⁶
    /// unknowns, tolerance 1e-8: 2, 7, 8–12 at d = 1, 10², 10⁴, the same at
    /// every N within ±2).
    pub fn multigrid_iterations(dominance: f64) -> f64 {
        2.0 + 2.5 * dominance.max(1.0).log10()
    }

    /// Estimated multigrid-CG cost for `system`, in Jacobi-CG iterations:
    /// it_mg(d) q_mg + s_mg b.
    pub fn multigrid_units(&self, system: &SparseSystem<'_>) -> f64 {
        let k = usize::from(system.dimension != 2);
        Self::multigrid_iterations(system.dominance) * self.multigrid_iteration_cost[k]
            + self.multigrid_build_cost[k] * self.multigrid_builds_per_solve
    }

    /// The preconditioner CG uses for `system`: `self.preconditioner`, or
    /// for `Auto` the cheaper estimate of multigrid and Chebyshev 8
    /// (Chebyshev on a tie, and below `multigrid_min_unknowns`).
    pub fn choose_preconditioner(&self, system: &SparseSystem<'_>) -> Preconditioner {
        match self.preconditioner {
            Preconditioner::Auto if system.len() < self.multigrid_min_unknowns => {
                Preconditioner::POLYNOMIAL
            }
            Preconditioner::Auto => {
                let polynomial = self.cg_iterations_for(system)
                    * self.preconditioner_factor(Preconditioner::POLYNOMIAL);
                if self.multigrid_units(system) < polynomial {
                    Preconditioner::Multigrid
                } else {
                    Preconditioner::POLYNOMIAL
                }
            }
            p => p,
        }
    }

    /// Estimated CG cost for `system` with the preconditioner
    /// [`Self::choose_preconditioner`] picks, in Jacobi-CG iterations.
    pub fn cg_units(&self, system: &SparseSystem<'_>) -> f64 {
        match self.choose_preconditioner(system) {
            Preconditioner::Multigrid => self.multigrid_units(system),
            p => self.cg_iterations_for(system) * self.preconditioner_factor(p),
        }
    }

    /// Estimated Jacobi-CG iterations for `system`: [`Self::cg_iterations`]
    /// capped by `cg_iterations_per_side` N^{1/dim}.
    pub fn cg_iterations_for(&self, system: &SparseSystem<'_>) -> f64 {
        let side = (system.len() as f64).powf(1.0 / system.dimension.max(1) as f64);
        Self::cg_iterations(system.dominance).min(self.cg_iterations_per_side * side)
    }

    /// Estimated CG time (s) for `system`.
    pub fn cg_seconds(&self, system: &SparseSystem<'_>) -> f64 {
        let entries = (system.len() + 2 * system.pairs.len()) as f64;
        self.cg_entry_seconds * entries * self.cg_units(system)
    }

    /// Estimated Cholesky factor size (bytes) for `system`.
    pub fn factor_bytes(&self, system: &SparseSystem<'_>) -> f64 {
        if system.dimension == 2 {
            self.factor_bytes_2d.at(system.len())
        } else {
            self.factor_bytes_3d.at(system.len())
        }
    }

    /// Estimated direct time (s): numeric + solve, or only the solve when the
    /// factor of this matrix is held (`factored`).
    pub fn direct_seconds(&self, system: &SparseSystem<'_>, factored: bool) -> f64 {
        let solve = self.solve_seconds_per_byte * self.factor_bytes(system);
        if factored {
            solve
        } else if system.dimension == 2 {
            self.direct_seconds_2d.at(system.len())
        } else {
            self.direct_seconds_3d.at(system.len())
        }
    }

    /// The solver the rule picks for `system`.
    pub fn choose(&self, system: &SparseSystem<'_>, factored: bool) -> SolverUsed {
        if !factored && self.factor_bytes(system) > self.max_factor_bytes {
            return SolverUsed::Iterative;
        }
        if self.direct_seconds(system, factored) < self.cg_seconds(system) {
            SolverUsed::Direct
        } else {
            SolverUsed::Iterative
        }
    }
}

/// Holds the solvers: direct, CG with the polynomial (or the set)
/// preconditioner, and, with `Preconditioner::Auto`, CG with multigrid;
/// each builds its structures only when first chosen.
pub struct AutoSolver {
    pub rule: AutoRule,
    direct: DirectSolver,
    iterative: IterativeSolver,
    multigrid: IterativeSolver,
    /// The direct solver may be chosen (false for `LinearSolverKind::Iterative`
    /// with `Preconditioner::Auto`: only the preconditioner is chosen).
    allow_direct: bool,
    last: SolverUsed,
    last_multigrid: bool,
}

impl AutoSolver {
    pub fn new(settings: &LinearSolverSettings) -> Self {
        AutoSolver {
            rule: AutoRule {
                max_factor_bytes: settings.max_factor_bytes as f64,
                preconditioner: settings.preconditioner,
                ..AutoRule::default()
            },
            direct: DirectSolver::new(settings.ordering, settings.max_factor_bytes),
            iterative: IterativeSolver::new(settings.tolerance, settings.max_iterations)
                .with_preconditioner(settings.preconditioner),
            multigrid: IterativeSolver::new(settings.tolerance, settings.max_iterations)
                .with_preconditioner(Preconditioner::Multigrid),
            allow_direct: true,
            last: SolverUsed::None,
            last_multigrid: false,
        }
    }

    /// CG only, with the preconditioner chosen per solve
    /// (`LinearSolverKind::Iterative` with `Preconditioner::Auto`).
    pub fn iterative_only(settings: &LinearSolverSettings) -> Self {
        AutoSolver {
            allow_direct: false,
            ..Self::new(settings)
        }
    }

    /// CG with multigrid, used when the rule picks it.
    pub fn multigrid(&self) -> &IterativeSolver {
        &self.multigrid
    }

    pub fn direct(&self) -> &DirectSolver {
        &self.direct
    }

    pub fn iterative(&self) -> &IterativeSolver {
        &self.iterative
    }
}

impl LinearSolver for AutoSolver {
    fn solve(
        &mut self,
        system: &SparseSystem<'_>,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<SolveInfo, ThermalError> {
        // A factor of an old pattern is of no further use: free its memory.
        self.direct.release_if_stale(system.pattern_id);
        let factored = self.direct.factor_reusable(system);
        self.last = if self.allow_direct {
            self.rule.choose(system, factored)
        } else {
            SolverUsed::Iterative
        };
        self.last_multigrid = self.last == SolverUsed::Iterative
            && self.rule.choose_preconditioner(system) == Preconditioner::Multigrid;
        match (self.last, self.last_multigrid) {
            (SolverUsed::Direct, _) => self.direct.solve(system, b, x),
            (_, true) => self.multigrid.solve(system, b, x),
            _ => self.iterative.solve(system, b, x),
        }
    }

    /// Counters [direct, CG, CG with multigrid]; the multigrid hierarchy's
    /// origin.
    fn save_state(&self) -> LinearState {
        let d = self.direct.save_state();
        LinearState {
            counters: vec![
                d.counters[0],
                self.iterative.counters(),
                self.multigrid.counters(),
            ],
            factored: d.factored,
            multigrid: self.multigrid.save_state().multigrid,
        }
    }

    fn restore_state(&mut self, state: &LinearState, pattern_id: u64) -> Result<(), RestoreError> {
        let [d, i, m] = &state.counters[..] else {
            return Err(RestoreError::OtherLinearSolver {
                solver: "an automatic",
            });
        };
        self.direct.restore_state(
            &LinearState {
                counters: vec![*d],
                factored: state.factored.clone(),
                multigrid: None,
            },
            pattern_id,
        )?;
        self.iterative.restore_state(
            &LinearState {
                counters: vec![*i],
                ..Default::default()
            },
            pattern_id,
        )?;
        self.multigrid.restore_state(
            &LinearState {
                counters: vec![*m],
                factored: None,
                multigrid: state.multigrid.clone(),
            },
            pattern_id,
        )
    }

    fn counters(&self) -> SolverCounters {
        let d = self.direct.counters();
        let i = self.iterative.counters();
        let m = self.multigrid.counters();
        SolverCounters {
            symbolic_factorisations: d.symbolic_factorisations,
            numeric_factorisations: d.numeric_factorisations,
            direct_solves: d.direct_solves,
            iterative_solves: i.iterative_solves + m.iterative_solves,
            cg_iterations: i.cg_iterations + m.cg_iterations,
        }
    }

    /// The timings of the solver that ran last.
    fn timings(&self) -> LinearTimings {
        match (self.last, self.last_multigrid) {
            (SolverUsed::Direct, _) => self.direct.timings(),
            (_, true) => self.multigrid.timings(),
            _ => self.iterative.timings(),
        }
    }

    fn factor_len(&self) -> usize {
        self.direct.factor_len()
    }

    fn multigrid_stats(&self) -> crate::MultigridStats {
        self.multigrid.multigrid_stats()
    }
}
