//! The automatic choice between the direct and the iterative solver, per step.
//!
//! A cost model, deterministic (it uses counts, never timings, so a run does
//! not depend on the machine's load), with constants measured on this
//! project's 2-core machine by `bench_implicit --crossover` (docs/thermal.md):
//!
//! * CG: t = c_cg (N + 2 pairs) · it(d) · f, with d = max_i θ Σ_j H_ij Δt / C_i
//!   the dominance (the Jacobi-scaled condition number is at most 1 + 2d),
//!   it(d) the fitted Jacobi-CG iteration count ([`AutoRule::cg_iterations`],
//!   capped by 8.5 N^{1/dim}, [`AutoRule::cg_iterations_for`])
//!   and f the cost of the preconditioner against Jacobi: 1 for Jacobi,
//!   (1 + q m)/(m + 1)^0.9 for Chebyshev of degree m (its m products cost q
//!   of a Jacobi-CG iteration each, and it cuts the iterations by
//!   ~(m + 1)^0.9; [`AutoRule::preconditioner_factor`]).
//! * Cholesky (numeric + solve, nested-dissection ordering, 6-neighbour
//!   graphs): t = a N^p, factor bytes = b N^q, with (a, p, b, q) per dimension;
//!   when the factor of this very matrix is already held, only the solve,
//!   t = s · factor bytes.
//! * A factor estimated above `max_factor_bytes` rules the direct solver out.
//!
//! The solver with the smaller estimate is used. In practice, with the
//! default Chebyshev preconditioner: CG for every step up to ~100 × the
//! explicit limit at any size, and for 3D above ~3·10³ unknowns at any step
//! up to 10⁴ × the limit; the direct solver for 2D at ≳ 10³ × the limit and
//! for tiny 3D systems at large steps. (With Jacobi the CG region is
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

    /// CG time with `self.preconditioner` over Jacobi-CG time: 1 for
    /// Jacobi, (1 + q m)/(m + 1)^0.9 for Chebyshev of degree m (measured:
    /// the iterations fall as (m + 1)^-0.9, e.g. 53 → 12, 9, 7 for m = 4, 6,
    /// 8 at 3D 10⁶ and 100 ×; one product costs q ≈ 0.2–0.35 of a Jacobi
    /// iteration, most of which is faer's vector updates).
    pub fn preconditioner_factor(&self) -> f64 {
        match self.preconditioner {
            Preconditioner::Jacobi => 1.0,
            Preconditioner::Chebyshev { degree } => {
                let m = degree as f64;
                (1.0 + self.chebyshev_product_cost * m) / (m + 1.0).powf(0.9)
            }
            Preconditioner::Multigrid => 1.0,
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
        self.cg_entry_seconds
            * entries
            * self.cg_iterations_for(system)
            * self.preconditioner_factor()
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

/// Holds both solvers; the direct one is analysed only when first chosen.
pub struct AutoSolver {
    pub rule: AutoRule,
    direct: DirectSolver,
    iterative: IterativeSolver,
    last: SolverUsed,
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
            last: SolverUsed::None,
        }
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
        self.last = self.rule.choose(system, factored);
        match self.last {
            SolverUsed::Direct => self.direct.solve(system, b, x),
            _ => self.iterative.solve(system, b, x),
        }
    }

    fn save_state(&self) -> LinearState {
        let d = self.direct.save_state();
        LinearState {
            counters: vec![d.counters[0], self.iterative.counters()],
            factored: d.factored,
            multigrid: self.iterative.save_state().multigrid,
        }
    }

    fn restore_state(&mut self, state: &LinearState, pattern_id: u64) -> Result<(), RestoreError> {
        let [d, i] = &state.counters[..] else {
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
                factored: None,
                multigrid: state.multigrid.clone(),
            },
            pattern_id,
        )
    }

    fn counters(&self) -> SolverCounters {
        let d = self.direct.counters();
        let i = self.iterative.counters();
        SolverCounters {
            symbolic_factorisations: d.symbolic_factorisations,
            numeric_factorisations: d.numeric_factorisations,
            direct_solves: d.direct_solves,
            iterative_solves: i.iterative_solves,
            cg_iterations: i.cg_iterations,
        }
    }

    /// The timings of the solver that ran last.
    fn timings(&self) -> LinearTimings {
        match self.last {
            SolverUsed::Direct => self.direct.timings(),
            _ => self.iterative.timings(),
        }
    }

    fn factor_len(&self) -> usize {
        self.direct.factor_len()
    }

    fn multigrid_stats(&self) -> crate::MultigridStats {
        self.iterative.multigrid_stats()
    }
}
