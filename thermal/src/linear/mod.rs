//! Linear solvers for the SPD system A x = b of the implicit integrators.
//!
//! A is given as its diagonal and one value per (unordered) off-diagonal pair
//! ([`SparseSystem`]); each solver builds its own storage from the pattern once
//! per pattern and refills only the values each step.
//!
//! * [`direct::DirectSolver`]: faer's supernodal/simplicial sparse Cholesky.
//! * [`iterative::IterativeSolver`]: faer's conjugate gradient with a
//!   Jacobi, Chebyshev-polynomial or smoothed aggregation multigrid
//!   preconditioner.
//! * [`auto::AutoSolver`]: picks the solver (and, with
//!   `Preconditioner::Auto`, the preconditioner) per step.

pub mod auto;
pub mod direct;
pub mod iterative;

use crate::error::{RestoreError, ThermalError};

/// The system handed to a linear solver: A = diag(diag) + Σ_p off_p (e_a e_bᵀ +
/// e_b e_aᵀ) over `pairs` (a pair may repeat; its values add).
pub struct SparseSystem<'a> {
    /// Identifies the pattern (`pairs` and the size): equal ids, equal patterns.
    pub pattern_id: u64,
    pub pairs: &'a [[u32; 2]],
    pub diag: &'a [f64],
    pub off: &'a [f64],
    /// 2 or 3.
    pub dimension: usize,
    /// Positions of the unknowns, for a geometric ordering.
    pub positions: Option<&'a [[f64; 3]]>,
    /// max_i (A_ii − c_i)/c_i, c_i the capacity part of the diagonal.
    pub dominance: f64,
}

impl SparseSystem<'_> {
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }

    /// Checks the sizes of the system and of `b` and `x`, and that the
    /// diagonal is finite and positive. Cost O(N).
    pub fn check(&self, b: &[f64], x: &[f64]) -> Result<(), ThermalError> {
        let n = self.len();
        if self.off.len() != self.pairs.len() {
            return Err(ThermalError::invalid(
                "system.off",
                format!(
                    "has {} values for {} pairs",
                    self.off.len(),
                    self.pairs.len()
                ),
            ));
        }
        if b.len() != n || x.len() != n {
            return Err(ThermalError::invalid(
                "system.rhs",
                format!(
                    "b has {} and x {} entries for {n} unknowns",
                    b.len(),
                    x.len()
                ),
            ));
        }
        if let Some(i) = self.diag.iter().position(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(ThermalError::invalid(
                format!("system.diag[{i}]"),
                format!("must be finite and > 0, got {}", self.diag[i]),
            ));
        }
        Ok(())
    }

    /// The start of every solve: `b` and `x` checked ([`Self::check`]) and
    /// the info of a solve by `used`, to be filled in (the whole info of the
    /// solve of an empty system).
    pub(crate) fn start_solve(
        &self,
        b: &[f64],
        x: &[f64],
        used: SolverUsed,
    ) -> Result<SolveInfo, ThermalError> {
        self.check(b, x)?;
        Ok(SolveInfo {
            used,
            ..Default::default()
        })
    }

    /// Checks that every pair joins two distinct unknowns. Cost O(pairs);
    /// the solvers call it once per pattern.
    pub fn check_pattern(&self) -> Result<(), ThermalError> {
        let n = self.len();
        if u32::try_from(n).is_err() {
            return Err(ThermalError::invalid(
                "system",
                format!("{n} unknowns is above the limit of {}", u32::MAX),
            ));
        }
        for (k, &[a, b]) in self.pairs.iter().enumerate() {
            if a as usize >= n || b as usize >= n || a == b {
                return Err(ThermalError::invalid(
                    format!("system.pairs[{k}]"),
                    format!("({a}, {b}) is not a pair of distinct unknowns below {n}"),
                ));
            }
        }
        Ok(())
    }
}

/// Which linear solver ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverUsed {
    /// No linear solve (explicit step, or no free particle).
    #[default]
    None,
    Direct,
    Iterative,
}

/// What a solve did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveInfo {
    pub used: SolverUsed,
    /// CG iterations (0 for the direct solver).
    pub iterations: usize,
    /// ‖b − A x‖₂ / ‖b‖₂ as reported by CG (0 for the direct solver).
    pub relative_residual: f64,
    /// A symbolic analysis (ordering + symbolic factorisation) was done.
    pub symbolic: bool,
    /// A numeric factorisation was done.
    pub numeric: bool,
}

/// Counters over the life of a solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct SolverCounters {
    pub symbolic_factorisations: usize,
    pub numeric_factorisations: usize,
    pub direct_solves: usize,
    pub iterative_solves: usize,
    pub cg_iterations: usize,
}

/// Wall-clock durations of the last stages a solver ran (zero for stages it
/// has not run).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearTimings {
    /// Pattern analysis: structure, ordering, symbolic factorisation (direct)
    /// or CSR build (iterative).
    pub symbolic: std::time::Duration,
    /// Numeric factorisation (direct), or the multigrid hierarchy's build or
    /// fine-level refresh (iterative with multigrid).
    pub numeric: std::time::Duration,
    /// Solve: triangular solves (direct) or value refill + CG (iterative).
    pub solve: std::time::Duration,
}

/// What a linear solver carries across steps that can change results or
/// counters: its counters (one per inner solver) and, for the direct solver,
/// the matrix values of the factor it holds (whether the next step can reuse
/// the factor decides which solver the automatic rule picks). The factor
/// itself is a cache: it is computed again, to the same bits, from these
/// values.
///
/// For the multigrid preconditioner, the matrix its hierarchy was built
/// from and the counts of the rebuild rule ([`MultigridLag`]): the hierarchy
/// is rebuilt from them, to the same bits, at the first solve after a
/// restore.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearState {
    pub counters: Vec<SolverCounters>,
    pub factored: Option<Vec<f64>>,
    pub multigrid: Option<MultigridLag>,
}

/// The multigrid hierarchy in use and its rebuild rule's counts: it was
/// built from the matrix diag(`diag`) + `off` (one value per pair) at
/// dominance `dominance`, and has served `solves` solves, the first with
/// `first_iterations` CG iterations, the last with `last_iterations`.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MultigridLag {
    pub diag: Vec<f64>,
    pub off: Vec<f64>,
    pub dominance: f64,
    pub solves: usize,
    pub first_iterations: usize,
    pub last_iterations: usize,
}

/// A linear solver of the SPD systems of the implicit integrators.
pub trait LinearSolver: Send {
    /// Solves A x = b. `x` holds the initial guess on entry (used by iterative
    /// solvers) and the solution on exit; `x` and `b` have the system's size.
    fn solve(
        &mut self,
        system: &SparseSystem<'_>,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<SolveInfo, ThermalError>;

    /// Counters since construction.
    fn counters(&self) -> SolverCounters;

    /// Durations of the last stages run.
    fn timings(&self) -> LinearTimings {
        LinearTimings::default()
    }

    /// Entries of the Cholesky factor held (0 for an iterative solver).
    fn factor_len(&self) -> usize {
        0
    }

    /// The multigrid hierarchy of the last solve (empty if none).
    fn multigrid_stats(&self) -> iterative::MultigridStats {
        iterative::MultigridStats::default()
    }

    /// The state to carry over a checkpoint ([`LinearState`]).
    fn save_state(&self) -> LinearState {
        LinearState {
            counters: vec![self.counters()],
            ..Default::default()
        }
    }

    /// Returns to a [`Self::save_state`] of the same kind of solver;
    /// `pattern_id` is the pattern the saved factor belongs to, renamed.
    fn restore_state(&mut self, state: &LinearState, pattern_id: u64) -> Result<(), RestoreError> {
        let _ = pattern_id;
        if state.counters.is_empty() && state.factored.is_none() && state.multigrid.is_none() {
            return Ok(());
        }
        Err(RestoreError::LinearSolverCannotRestore)
    }
}
