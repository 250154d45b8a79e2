//! Iterative solver: faer's preconditioned conjugate gradient
//! (`faer::matrix_free::conjugate_gradient`; Hestenes & Stiefel 1952) with a
//! Jacobi (diagonal) preconditioner, warm-started from the guess handed in
//! (the increment δ = 0, i.e. T⁽ⁿ⁾, for the implicit integrators).
//!
//! The operator is a full (both triangles) CSR matrix with the diagonal kept
//! apart, built once per pattern; each step only its values are refilled.
//! One iteration costs one product, O(nnz(A)), plus a few O(N) vector
//! operations. With Jacobi scaling the condition number of C/Δt + θL is at
//! most 1 + 2 max_i θ Σ_j H_ij Δt / C_i, so the iteration count grows like the
//! square root of Δt / Δt_explicit (and is bounded by the graph's own
//! conditioning at very large steps).
//!
//! The product runs on rayon in fixed chunks of rows, each row summed in a
//! fixed order, and faer's vector operations run sequentially: the result does
//! not depend on the thread count.

use crate::error::ThermalError;
use crate::linear::{
    LinearSolver, LinearTimings, SolveInfo, SolverCounters, SolverUsed, SparseSystem,
};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::matrix_free::{InitialGuessStatus, LinOp};
use faer::reborrow::ReborrowMut;
use faer::{ColRef, MatMut, MatRef, Par};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Rows per parallel task of the product.
const ROW_CHUNK: usize = 4096;

/// A · x with A = diag + the off-diagonal CSR entries.
#[derive(Debug, Clone, Copy)]
struct Operator<'a> {
    row_ptr: &'a [usize],
    col: &'a [u32],
    val: &'a [f64],
    diag: &'a [f64],
}

impl Operator<'_> {
    fn row(&self, i: usize, x: impl Fn(usize) -> f64) -> f64 {
        let mut s = self.diag[i] * x(i);
        for e in self.row_ptr[i]..self.row_ptr[i + 1] {
            s += self.val[e] * x(self.col[e] as usize);
        }
        s
    }

    fn product(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(ROW_CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                let first = c * ROW_CHUNK;
                for (k, yi) in chunk.iter_mut().enumerate() {
                    *yi = self.row(first + k, |j| x[j]);
                }
            });
    }
}

impl LinOp<f64> for Operator<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }

    fn nrows(&self) -> usize {
        self.diag.len()
    }

    fn ncols(&self) -> usize {
        self.diag.len()
    }

    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        let mut out = out;
        for j in 0..rhs.ncols() {
            let x = rhs.col(j);
            let mut y = out.rb_mut().col_mut(j);
            if let (Some(xs), Some(ys)) = (x.try_as_col_major(), y.rb_mut().try_as_col_major_mut())
            {
                self.product(xs.as_slice(), ys.as_slice_mut());
            } else {
                for i in 0..self.diag.len() {
                    y[i] = self.row(i, |k| x[k]);
                }
            }
        }
    }

    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        // Real symmetric: the conjugate is the operator itself.
        self.apply(out, rhs, par, stack);
    }
}

struct Structure {
    pattern_id: u64,
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    /// Pair of each off-diagonal entry.
    entry_pair: Vec<u32>,
    val: Vec<f64>,
    inv_diag: Vec<f64>,
    stack: MemBuffer,
}

/// Jacobi-preconditioned conjugate gradient.
pub struct IterativeSolver {
    tolerance: f64,
    max_iterations: usize,
    structure: Option<Structure>,
    counters: SolverCounters,
    last_solve: Duration,
    last_setup: Duration,
}

impl IterativeSolver {
    pub fn new(tolerance: f64, max_iterations: usize) -> Self {
        IterativeSolver {
            tolerance,
            max_iterations,
            structure: None,
            counters: SolverCounters::default(),
            last_solve: Duration::ZERO,
            last_setup: Duration::ZERO,
        }
    }

    /// Entries of the stored operator (off-diagonal, both triangles).
    pub fn operator_len(&self) -> usize {
        self.structure.as_ref().map_or(0, |s| s.col.len())
    }

    fn build(&mut self, system: &SparseSystem<'_>) -> Result<(), ThermalError> {
        let start = Instant::now();
        self.structure = None;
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
        let val = vec![0.0; m];
        let inv_diag = vec![1.0; n];
        let req = {
            let op = Operator {
                row_ptr: &row_ptr,
                col: &col,
                val: &val,
                diag: &inv_diag,
            };
            let precond = ColRef::from_slice(&inv_diag).as_diagonal();
            conjugate_gradient_scratch(precond, op, 1, Par::Seq)
        };
        let stack = MemBuffer::try_new(req)
            .map_err(|e| ThermalError::Backend(format!("CG scratch: {e:?}")))?;
        self.structure = Some(Structure {
            pattern_id: system.pattern_id,
            row_ptr,
            col,
            entry_pair,
            val,
            inv_diag,
            stack,
        });
        self.last_setup = start.elapsed();
        Ok(())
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
        let mut info = SolveInfo {
            used: SolverUsed::Iterative,
            ..Default::default()
        };
        system.check(b, x)?;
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
        let Some(s) = self.structure.as_mut() else {
            return Err(ThermalError::Backend("no CG structure".into()));
        };
        for (v, &p) in s.val.iter_mut().zip(&s.entry_pair) {
            *v = system.off[p as usize];
        }
        for (inv, d) in s.inv_diag.iter_mut().zip(system.diag) {
            *inv = 1.0 / d;
        }
        let op = Operator {
            row_ptr: &s.row_ptr,
            col: &s.col,
            val: &s.val,
            diag: system.diag,
        };
        let precond = ColRef::from_slice(&s.inv_diag).as_diagonal();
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
            MemStack::new(&mut s.stack),
        );
        self.last_solve = start.elapsed();
        match result {
            Ok(cg) => {
                info.iterations = cg.iter_count;
                info.relative_residual = cg.rel_residual;
                self.counters.iterative_solves += 1;
                self.counters.cg_iterations += cg.iter_count;
                Ok(info)
            }
            Err(CgError::NoConvergence { .. }) => {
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
            Err(CgError::NonPositiveDefinitePreconditioner) => Err(ThermalError::Backend(
                "conjugate gradient: the Jacobi preconditioner is not positive definite".into(),
            )),
        }
    }

    fn counters(&self) -> SolverCounters {
        self.counters
    }

    fn timings(&self) -> LinearTimings {
        LinearTimings {
            symbolic: self.last_setup,
            numeric: Duration::ZERO,
            solve: self.last_solve,
        }
    }
}
