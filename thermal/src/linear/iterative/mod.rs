//! Iterative solver: faer's preconditioned conjugate gradient
//! (`faer::matrix_free::conjugate_gradient`; Hestenes & Stiefel 1952) with a
//! Jacobi, a Chebyshev-polynomial or a smoothed aggregation multigrid
//! preconditioner ([`Preconditioner`]; multigrid: the `multigrid` module),
//! warm-started from the guess handed in (the increment δ = 0, i.e. T⁽ⁿ⁾, for
//! the implicit integrators).
//!
//! The operator is a full (both triangles) CSR matrix with the diagonal kept
//! apart, built once per pattern; each step only its values are refilled.
//! One iteration costs one product, O(nnz(A)), plus a few O(N) vector
//! operations. With Jacobi scaling the condition number of C/Δt + θL is at
//! most 1 + 2 max_i θ Σ_j H_ij Δt / C_i, so the iteration count grows like the
//! square root of Δt / Δt_explicit (and is bounded by the graph's own
//! conditioning at very large steps).
//!
//! **Chebyshev preconditioner** (`Preconditioner::Chebyshev { degree: m }`):
//! z = P r = D^{-½} p_m(Â) D^{-½} r with Â = D^{-½} A D^{-½}, the result of
//! m + 1 steps of the Chebyshev iteration for Â ẑ = D^{-½} r from ẑ = 0 (Saad,
//! *Iterative Methods for Sparse Linear Systems*, 2nd ed., Alg. 12.1, in its
//! three-term form): 1 − λ p_m(λ) is the scaled Chebyshev polynomial
//! T_{m+1}((θ − λ)/δ)/T_{m+1}(θ/δ) of an interval [α, β], θ = (α + β)/2,
//! δ = (β − α)/2. β = 1 + ρ, ρ = max_i Σ_j |a_ij| / a_ii < 1, bounds the
//! spectrum of Â (Gershgorin on the similar D⁻¹A); α = max(1 − ρ, β/30) is
//! raised above the spectrum's lower bound 1 − ρ (see `LOWER_RATIO`). P is
//! symmetric, and positive definite whatever α: |1 − λp(λ)| < 1 on [α, β]
//! and 0 < 1 − λp(λ) < 1 on (0, α), so p > 0 on all of (0, β]. Each
//! application costs m fused passes over the rows (one product with Â, stored
//! in f32, and the recurrence); CG then needs ~(m + 1)^0.9 times fewer
//! iterations (measured), and as many times fewer of faer's vector updates,
//! for about the same total number of sparse products.
//!
//! The products (the operator's and the preconditioner's) run on rayon in
//! fixed chunks of rows, each row computed on its own in a fixed order, and
//! faer's vector operations run sequentially: the result does not depend on
//! the thread count.
//!
//! Files: `operator.rs` (A · x over fixed row chunks), `precondition.rs`
//! (Jacobi, Chebyshev and multigrid, as faer preconditioners), `structure.rs`
//! (the CSR built per pattern and refilled per step), `multigrid/` (the
//! hierarchy and its V-cycle), this file (the solver and the multigrid
//! rebuild rule).

mod multigrid;
mod operator;
mod precondition;
mod structure;

pub use multigrid::MultigridStats;

use crate::error::{RestoreError, ThermalError};
use crate::linear::{
    LinearSolver, LinearState, LinearTimings, MultigridLag, SolveInfo, SolverCounters, SolverUsed,
    SparseSystem,
};
use crate::setup::Preconditioner;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::InitialGuessStatus;
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::{MatMut, MatRef, Par};
use precondition::ChebyshevCoefficients;
use std::sync::Mutex;
use std::time::{Duration, Instant};
use structure::Structure;

/// Preconditioned conjugate gradient (faer's), Jacobi, Chebyshev or
/// multigrid.
pub struct IterativeSolver {
    tolerance: f64,
    max_iterations: usize,
    preconditioner: Preconditioner,
    /// `Preconditioner::Auto`: the Chebyshev degree fitted per solve
    /// ([`precondition::fitted_degree`]), up to the preconditioner's.
    fit_degree: bool,
    /// The Chebyshev degree of the last solve.
    degree: usize,
    structure: Option<Structure>,
    radius: f64,
    counters: SolverCounters,
    last_solve: Duration,
    last_setup: Duration,
    last_hierarchy: Duration,
    /// Multigrid: the hierarchy's origin and rule counts (none before the
    /// first build of a pattern).
    lag: Option<MultigridLag>,
    /// Multigrid: a restored hierarchy origin, for the pattern id given,
    /// to rebuild from at the next solve.
    restored: Option<(u64, MultigridLag)>,
}

/// The multigrid hierarchy is rebuilt after this many solves with it.
pub const MULTIGRID_MAX_SOLVES: usize = 10;

/// Whether the multigrid hierarchy built as `lag` says is to be rebuilt
/// for `system` (a deterministic rule on counts, never timings): after
/// [`MULTIGRID_MAX_SOLVES`] solves; when the last solve needed more than
/// max(first + 2, 1.5 × first) iterations (the hierarchy no longer fits the
/// matrix); when the dominance left [½, 2] × its value at the build (a new
/// step size). The coarse levels of a lagged hierarchy are those of an
/// earlier matrix, its fine level the current one: still SPD (the module
/// docs of `multigrid`), only less accurate.
pub fn multigrid_needs_rebuild(lag: &MultigridLag, system: &SparseSystem<'_>) -> bool {
    let ratio = system.dominance / lag.dominance;
    lag.diag.len() != system.len()
        || lag.off.len() != system.off.len()
        || lag.solves >= MULTIGRID_MAX_SOLVES
        || lag.last_iterations
            > (lag.first_iterations.saturating_add(2))
                .max(lag.first_iterations.saturating_mul(3) / 2)
        || !(0.5..=2.0).contains(&ratio)
}

impl IterativeSolver {
    /// With Chebyshev 8 ([`Preconditioner::POLYNOMIAL`]).
    pub fn new(tolerance: f64, max_iterations: usize) -> Self {
        IterativeSolver {
            tolerance,
            max_iterations,
            preconditioner: Preconditioner::POLYNOMIAL,
            fit_degree: false,
            degree: 0,
            structure: None,
            radius: 0.0,
            counters: SolverCounters::default(),
            last_solve: Duration::ZERO,
            last_setup: Duration::ZERO,
            last_hierarchy: Duration::ZERO,
            lag: None,
            restored: None,
        }
    }

    /// The same solver with `preconditioner` (`Auto`: Chebyshev of the
    /// fitted degree up to 8, the choice of multigrid being the
    /// [`crate::AutoSolver`]'s).
    pub fn with_preconditioner(mut self, preconditioner: Preconditioner) -> Self {
        self.fit_degree = preconditioner == Preconditioner::Auto;
        let preconditioner = match preconditioner {
            Preconditioner::Auto => Preconditioner::POLYNOMIAL,
            p => p,
        };
        if preconditioner != self.preconditioner {
            self.structure = None;
        }
        self.preconditioner = preconditioner;
        self
    }

    pub fn preconditioner(&self) -> Preconditioner {
        self.preconditioner
    }

    /// Entries of the stored operator (off-diagonal, both triangles).
    pub fn operator_len(&self) -> usize {
        self.structure.as_ref().map_or(0, |s| s.col.len())
    }

    /// The multigrid hierarchy of the last solve (empty for the other
    /// preconditioners).
    pub fn multigrid_stats(&self) -> MultigridStats {
        match (&self.structure, self.preconditioner) {
            (Some(s), Preconditioner::Multigrid) => s.multigrid.stats(s.col.len()),
            _ => MultigridStats::default(),
        }
    }

    /// The Chebyshev degree of the last solve (0 for the other
    /// preconditioners).
    pub fn chebyshev_degree(&self) -> usize {
        self.degree
    }

    /// Gershgorin radius ρ = max_i Σ_j |a_ij| / a_ii of the last system
    /// prepared (0 before any): D⁻¹A's spectrum lies in [1 − ρ, 1 + ρ].
    pub fn gershgorin_radius(&self) -> f64 {
        self.radius
    }

    /// out = P r with the preconditioner of `system`, as CG applies it (for
    /// tests and diagnostics). Builds the structure if the pattern is new.
    pub fn apply_preconditioner(
        &mut self,
        system: &SparseSystem<'_>,
        r: &[f64],
        out: &mut [f64],
    ) -> Result<(), ThermalError> {
        system.check(r, out)?;
        if system.is_empty() {
            return Ok(());
        }
        self.prepare(system)?;
        let Some(s) = self.structure.as_ref() else {
            return Err(ThermalError::Backend("no CG structure".into()));
        };
        s.precond(self.preconditioner).apply_slices(r, out);
        Ok(())
    }

    /// Builds the structure if the pattern is new, then refills the values,
    /// the inverse diagonal and, for Chebyshev, Â and the coefficients.
    fn prepare(&mut self, system: &SparseSystem<'_>) -> Result<(), ThermalError> {
        if self
            .structure
            .as_ref()
            .is_none_or(|s| s.pattern_id != system.pattern_id)
        {
            self.build(system)?;
        }
        let Some(s) = self.structure.as_mut() else {
            return Err(ThermalError::Backend("no CG structure".into()));
        };
        self.radius = s.refill(system, self.preconditioner);
        self.last_hierarchy = Duration::ZERO;
        match self.preconditioner {
            Preconditioner::Chebyshev { degree } => {
                self.degree = if self.fit_degree {
                    precondition::fitted_degree(degree, self.radius, self.tolerance)
                } else {
                    degree
                };
                s.chebyshev = ChebyshevCoefficients::new(self.degree, self.radius);
            }
            Preconditioner::Multigrid => {
                let start = Instant::now();
                let restored = self
                    .restored
                    .take()
                    .filter(|(id, lag)| {
                        *id == system.pattern_id
                            && lag.diag.len() == system.len()
                            && lag.off.len() == system.off.len()
                    })
                    .map(|(_, lag)| lag);
                if let Some(lag) = restored {
                    let origin = SparseSystem {
                        diag: &lag.diag,
                        off: &lag.off,
                        ..*system
                    };
                    s.refill(&origin, self.preconditioner);
                    s.refresh_multigrid(&lag.diag);
                    s.refill(system, self.preconditioner);
                    s.refresh_fine_level(system.diag);
                    self.lag = Some(lag);
                } else if self
                    .lag
                    .as_ref()
                    .is_none_or(|lag| multigrid_needs_rebuild(lag, system))
                {
                    s.refresh_multigrid(system.diag);
                    self.lag = Some(MultigridLag {
                        diag: system.diag.to_vec(),
                        off: system.off.to_vec(),
                        dominance: system.dominance,
                        ..Default::default()
                    });
                } else {
                    s.refresh_fine_level(system.diag);
                }
                self.last_hierarchy = start.elapsed();
            }
            Preconditioner::Jacobi | Preconditioner::Auto => {}
        }
        Ok(())
    }

    fn build(&mut self, system: &SparseSystem<'_>) -> Result<(), ThermalError> {
        let start = Instant::now();
        self.structure = None;
        self.lag = None;
        system.check_pattern()?;
        let n = system.len();
        let mut row_ptr = vec![0usize; n + 1];
        for &[a, b] in system.pairs {
            row_ptr[a as usize + 1] += 1;
            row_ptr[b as usize + 1] += 1;
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
        }
        let m = row_ptr[n];
        let mut cursor = row_ptr.clone();
        let mut entries = vec![(0u32, 0u32); m];
        for (p, &[a, b]) in system.pairs.iter().enumerate() {
            entries[cursor[a as usize]] = (b, p as u32);
            cursor[a as usize] += 1;
            entries[cursor[b as usize]] = (a, p as u32);
            cursor[b as usize] += 1;
        }
        for i in 0..n {
            entries[row_ptr[i]..row_ptr[i + 1]].sort_unstable();
        }
        let col: Vec<u32> = entries.iter().map(|e| e.0).collect();
        let entry_pair: Vec<u32> = entries.iter().map(|e| e.1).collect();
        let chebyshev = matches!(self.preconditioner, Preconditioner::Chebyshev { .. });
        let scaled = chebyshev || self.preconditioner == Preconditioner::Multigrid;
        let mut s = Structure {
            pattern_id: system.pattern_id,
            row_ptr,
            col,
            entry_pair,
            val: vec![0.0; m],
            inv_diag: vec![1.0; n],
            scaled_val: if scaled { vec![0.0; m] } else { Vec::new() },
            scale: if scaled { vec![1.0; n] } else { Vec::new() },
            chebyshev: ChebyshevCoefficients::default(),
            work: Mutex::new(if chebyshev {
                vec![0.0; 3 * n]
            } else {
                Vec::new()
            }),
            stack: MemBuffer::new(StackReq::EMPTY),
            multigrid: Default::default(),
        };
        let req = {
            let diag = vec![1.0; n];
            conjugate_gradient_scratch(
                s.precond(self.preconditioner),
                s.operator(&diag),
                1,
                Par::Seq,
            )
        };
        s.stack = MemBuffer::try_new(req)
            .map_err(|e| ThermalError::Backend(format!("CG scratch: {e:?}")))?;
        self.structure = Some(s);
        self.last_setup = start.elapsed();
        Ok(())
    }
}

impl IterativeSolver {
    /// Counts a solve with the multigrid hierarchy for its rebuild rule.
    fn count_solve(lag: &mut Option<MultigridLag>, kind: Preconditioner, iterations: usize) {
        if let (Preconditioner::Multigrid, Some(lag)) = (kind, lag.as_mut()) {
            if lag.solves == 0 {
                lag.first_iterations = iterations;
            }
            lag.solves += 1;
            lag.last_iterations = iterations;
        }
    }
}

impl LinearSolver for IterativeSolver {
    fn solve(
        &mut self,
        system: &SparseSystem<'_>,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<SolveInfo, ThermalError> {
        let n = system.len();
        let mut info = system.start_solve(b, x, SolverUsed::Iterative)?;
        if n == 0 {
            return Ok(info);
        }
        if self
            .structure
            .as_ref()
            .is_none_or(|s| s.pattern_id != system.pattern_id)
        {
            self.build(system)?;
        }
        let start = Instant::now();
        self.prepare(system)?;
        let kind = self.preconditioner;
        let Some(s) = self.structure.as_mut() else {
            return Err(ThermalError::Backend("no CG structure".into()));
        };
        let mut stack = std::mem::replace(&mut s.stack, MemBuffer::new(StackReq::EMPTY));
        let op = s.operator(system.diag);
        let precond = s.precond(kind);
        // Always `MaybeNonZero`: in faer 0.24.4 the `Zero` path never sets the
        // initial residual r = b (it stays uninitialised scratch), so it would
        // return garbage. The cost is one extra product per solve.
        let params = CgParams {
            initial_guess: InitialGuessStatus::MaybeNonZero,
            abs_tolerance: 0.0,
            rel_tolerance: self.tolerance,
            max_iters: self.max_iterations,
            ..Default::default()
        };
        let result = conjugate_gradient(
            MatMut::from_column_major_slice_mut(x, n, 1),
            precond,
            op,
            MatRef::from_column_major_slice(b, n, 1),
            params,
            |_| {},
            Par::Seq,
            MemStack::new(&mut stack),
        );
        let outcome = match result {
            Ok(cg) => {
                info.iterations = cg.iter_count;
                Self::count_solve(&mut self.lag, kind, cg.iter_count);
                info.relative_residual = cg.rel_residual;
                self.counters.iterative_solves += 1;
                self.counters.cg_iterations += cg.iter_count;
                Ok(info)
            }
            Err(CgError::NoConvergence { .. }) => {
                Self::count_solve(&mut self.lag, kind, usize::MAX);
                // faer 0.24.4 reports the *initial* residual here; measure the
                // final one: ‖b − A x‖ / ‖b‖.
                let mut worst = 0.0;
                let mut norm_b = 0.0;
                for (i, bi) in b.iter().enumerate() {
                    let ri = bi - op.row(i, |k| x[k]);
                    worst += ri * ri;
                    norm_b += bi * bi;
                }
                Err(ThermalError::NoConvergence {
                    iterations: self.max_iterations,
                    residual: (worst / norm_b).sqrt(),
                    tolerance: self.tolerance,
                })
            }
            Err(CgError::NonPositiveDefiniteOperator) => Err(ThermalError::Backend(
                "conjugate gradient: C/Δt + θL found not positive definite".into(),
            )),
            Err(CgError::NonPositiveDefinitePreconditioner) => Err(ThermalError::Backend(format!(
                "conjugate gradient: the {kind:?} preconditioner found not positive definite"
            ))),
        };
        s.stack = stack;
        self.last_solve = start.elapsed().saturating_sub(self.last_hierarchy);
        outcome
    }

    fn save_state(&self) -> LinearState {
        LinearState {
            counters: vec![self.counters],
            factored: None,
            // A restored origin not yet rebuilt from is still the state.
            multigrid: match self.preconditioner {
                Preconditioner::Multigrid => self
                    .restored
                    .as_ref()
                    .map(|(_, lag)| lag.clone())
                    .or_else(|| self.lag.clone()),
                _ => None,
            },
        }
    }

    fn restore_state(&mut self, state: &LinearState, pattern_id: u64) -> Result<(), RestoreError> {
        match (&state.counters[..], &state.factored) {
            ([c], None) => {
                self.counters = *c;
                self.restored = state.multigrid.clone().map(|lag| (pattern_id, lag));
                Ok(())
            }
            _ => Err(RestoreError::OtherLinearSolver {
                solver: "an iterative",
            }),
        }
    }

    fn counters(&self) -> SolverCounters {
        self.counters
    }

    fn multigrid_stats(&self) -> MultigridStats {
        IterativeSolver::multigrid_stats(self)
    }

    fn timings(&self) -> LinearTimings {
        LinearTimings {
            symbolic: self.last_setup,
            numeric: self.last_hierarchy,
            solve: self.last_solve,
        }
    }
}
