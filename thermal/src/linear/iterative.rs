//! Iterative solver: faer's preconditioned conjugate gradient
//! (`faer::matrix_free::conjugate_gradient`; Hestenes & Stiefel 1952) with a
//! Jacobi or a Chebyshev-polynomial preconditioner ([`Preconditioner`]),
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

use crate::error::{RestoreError, ThermalError};
use crate::linear::{
    LinearSolver, LinearState, LinearTimings, SolveInfo, SolverCounters, SolverUsed, SparseSystem,
};
use crate::setup::Preconditioner;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::reborrow::ReborrowMut;
use faer::{MatMut, MatRef, Par};
use rayon::prelude::*;
use std::sync::Mutex;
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
        let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
        let mut s = self.diag[i] * x(i);
        for (v, &j) in self.val[lo..hi].iter().zip(&self.col[lo..hi]) {
            s += v * x(j as usize);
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

/// Below this Gershgorin radius the matrix is taken as diagonal: z = D⁻¹ r.
const DIAGONAL_RADIUS: f64 = 1e-12;

/// The Chebyshev interval is [max(1 − ρ, β/LOWER_RATIO), β]: the lower end
/// is raised above the Gershgorin bound 1 − ρ, so that the polynomial
/// equioscillates only over the bulk of the spectrum and leaves the few
/// smallest eigenvalues to CG (which removes isolated ones in a few
/// iterations); p stays positive on (0, β], so P stays positive definite.
/// λ_max/30 is also the usual lower end of Chebyshev smoothers (Adams et al.,
/// J. Comput. Phys. 188 (2003) 593); measured on the benchmark graph (3D
/// 10⁵, degree 3, 100 × and 10⁴ × the explicit limit): 10–30 give the same
/// counts within 10 %, 60–100 up to 60 % more at 100 ×, the Gershgorin end
/// 1 − ρ 2.2–4.6 × more.
const LOWER_RATIO: f64 = 30.0;

/// The coefficients of the Chebyshev preconditioner, in the form used by
/// [`CgPrecond::apply_slices`]: with Â = D^{-½} A D^{-½} (unit diagonal),
/// r̂ = D^{-½} r and w = θ ẑ (the iterates scaled by θ, so that w₁ = r̂),
///
///   w_{j+1} = w_j + c1_j (w_j − w_{j−1}) + c2_j (θ r̂ − Â w_j),  w₀ = 0,
///
/// and z = D^{-½} w_{m+1} / θ (Saad's Algorithm 12.1: ρ₀ = δ/θ,
/// ρ_j = 1/(2θ/δ − ρ_{j−1}), c1_j = ρ_j ρ_{j−1}, c2_j = 2ρ_j/δ).
#[derive(Debug, Clone, Default, PartialEq)]
struct ChebyshevCoefficients {
    /// θ = (α + β)/2.
    theta: f64,
    /// (c1_j, c2_j, θ c2_j), j = 1..m; empty for a diagonal matrix.
    steps: Vec<(f64, f64, f64)>,
}

impl ChebyshevCoefficients {
    fn new(degree: usize, radius: f64) -> Self {
        if radius.is_nan() || radius <= DIAGONAL_RADIUS {
            // A diagonal (or numerically so): D⁻¹ is the inverse.
            return ChebyshevCoefficients {
                theta: 1.0,
                steps: Vec::new(),
            };
        }
        // β bounds the spectrum of the f32-rounded Â too: rounding moves its
        // eigenvalues by at most 2⁻²⁴ ρ.
        let upper = (1.0 + radius) * (1.0 + 1e-6);
        let lower = (1.0 - radius).max(upper / LOWER_RATIO);
        let theta = 0.5 * (upper + lower);
        let delta = 0.5 * (upper - lower);
        let sigma = theta / delta;
        let mut rho_prev = 1.0 / sigma;
        let mut steps = Vec::with_capacity(degree);
        for _ in 0..degree {
            let rho = 1.0 / (2.0 * sigma - rho_prev);
            let c2 = 2.0 * rho / delta;
            steps.push((rho * rho_prev, c2, c2 * theta));
            rho_prev = rho;
        }
        ChebyshevCoefficients { theta, steps }
    }
}

/// The Jacobi-scaled matrix Â = D^{-½} A D^{-½} of the Chebyshev
/// preconditioner: unit diagonal (not stored), off-diagonal entries in f32
/// on the operator's CSR pattern (half the bytes per product; the rounding is
/// symmetric, so P stays exactly symmetric, and it moves Â's spectrum by at
/// most 2⁻²⁴ ρ, inside the interval's margin).
#[derive(Debug, Clone, Copy)]
struct ScaledMatrix<'a> {
    row_ptr: &'a [usize],
    col: &'a [u32],
    val: &'a [f32],
    /// s_i = a_ii^{-½}.
    scale: &'a [f64],
}

impl ScaledMatrix<'_> {
    /// Σ_j â_ij w_j over the off-diagonal entries of row i.
    fn off_row(&self, i: usize, w: &[f64]) -> f64 {
        let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
        let mut s = 0.0;
        for (&v, &j) in self.val[lo..hi].iter().zip(&self.col[lo..hi]) {
            s += f64::from(v) * w[j as usize];
        }
        s
    }
}

/// The preconditioners, as faer `Precond`s (z = P r, `apply` out of place).
#[derive(Debug, Clone, Copy)]
enum CgPrecond<'a> {
    Jacobi {
        inv_diag: &'a [f64],
    },
    Chebyshev {
        matrix: ScaledMatrix<'a>,
        coefficients: &'a ChebyshevCoefficients,
        /// Three vectors of the system's size: r̂ and two iterates.
        work: &'a Mutex<Vec<f64>>,
    },
}

/// `f(chunk index, chunk)` over `out` in chunks of `ROW_CHUNK` rows, on rayon.
fn for_rows(out: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync + Send) {
    out.par_chunks_mut(ROW_CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| f(c * ROW_CHUNK, chunk));
}

impl CgPrecond<'_> {
    fn len(&self) -> usize {
        match self {
            CgPrecond::Jacobi { inv_diag } => inv_diag.len(),
            CgPrecond::Chebyshev { matrix, .. } => matrix.scale.len(),
        }
    }

    /// out = P r.
    fn apply_slices(&self, r: &[f64], out: &mut [f64]) {
        match *self {
            CgPrecond::Jacobi { inv_diag } => {
                for_rows(out, |start, z| {
                    for (k, z) in z.iter_mut().enumerate() {
                        *z = inv_diag[start + k] * r[start + k];
                    }
                });
            }
            CgPrecond::Chebyshev {
                matrix,
                coefficients,
                work,
            } => {
                let n = self.len();
                let scale = matrix.scale;
                let theta = coefficients.theta;
                let m = coefficients.steps.len();
                if m == 0 {
                    for_rows(out, |start, z| {
                        for (k, z) in z.iter_mut().enumerate() {
                            let s = scale[start + k];
                            *z = s * s * r[start + k];
                        }
                    });
                    return;
                }
                let mut guard = work.lock().unwrap_or_else(|e| e.into_inner());
                let buffers: &mut Vec<f64> = &mut guard;
                buffers.resize(3 * n, 0.0);
                let (rhat, rest) = buffers.split_at_mut(n);
                let (a, b) = rest.split_at_mut(n);
                // w₁ = r̂ = D^{-½} r.
                for_rows(rhat, |start, w| {
                    for (k, w) in w.iter_mut().enumerate() {
                        *w = scale[start + k] * r[start + k];
                    }
                });
                let rhat: &[f64] = rhat;
                // w_{j+1} = f(w_j, w_{j−1}) per row: w₂ from r̂ into a, w₃
                // from a (w₁ = r̂) into b, then in place over the older one
                // (w₄ over w₂ in a, …); the last one goes to `out`.
                for (j, &(c1, c2, c3)) in coefficients.steps.iter().enumerate() {
                    let last = j + 1 == m;
                    let (cur, other): (&[f64], &mut [f64]) = match j {
                        0 => (rhat, &mut *a),
                        _ if j % 2 == 1 => (&*a, &mut *b),
                        _ => (&*b, &mut *a),
                    };
                    let next = |i: usize, older: f64| {
                        let wi = cur[i];
                        let aw = wi + matrix.off_row(i, cur);
                        wi + c1 * (wi - older) + c3 * rhat[i] - c2 * aw
                    };
                    let older_of = |i: usize, other: &[f64]| match j {
                        0 => 0.0,
                        1 => rhat[i],
                        _ => other[i],
                    };
                    if last {
                        // z = D^{-½} w_{m+1} / θ, straight into `out`.
                        let other: &[f64] = other;
                        for_rows(out, |start, z| {
                            for (k, z) in z.iter_mut().enumerate() {
                                let i = start + k;
                                *z = scale[i] / theta * next(i, older_of(i, other));
                            }
                        });
                    } else {
                        for_rows(other, |start, w| {
                            for (k, w) in w.iter_mut().enumerate() {
                                let i = start + k;
                                let older = match j {
                                    0 => 0.0,
                                    1 => rhat[i],
                                    _ => *w,
                                };
                                *w = next(i, older);
                            }
                        });
                    }
                }
            }
        }
    }
}

impl LinOp<f64> for CgPrecond<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }

    fn nrows(&self) -> usize {
        self.len()
    }

    fn ncols(&self) -> usize {
        self.len()
    }

    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        let n = self.len();
        let mut out = out;
        for j in 0..rhs.ncols() {
            let r = rhs.col(j);
            let mut z = out.rb_mut().col_mut(j);
            if let (Some(rs), Some(zs)) = (r.try_as_col_major(), z.rb_mut().try_as_col_major_mut())
            {
                self.apply_slices(rs.as_slice(), zs.as_slice_mut());
            } else {
                // Not reached from faer's CG (contiguous columns).
                let rs: Vec<f64> = (0..n).map(|i| r[i]).collect();
                let mut zs = vec![0.0; n];
                self.apply_slices(&rs, &mut zs);
                for (i, v) in zs.into_iter().enumerate() {
                    z[i] = v;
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
        // Real symmetric: the conjugate is the preconditioner itself.
        self.apply(out, rhs, par, stack);
    }
}

/// faer's CG calls `apply` (out of place); the in-place forms are faer's
/// defaults (a temporary and a copy).
impl Precond<f64> for CgPrecond<'_> {}

/// The CSR values of rows `row_ptr[c·ROW_CHUNK] ..`, one slice per chunk of
/// `ROW_CHUNK` rows.
fn row_chunks<'a, T>(mut values: &'a mut [T], row_ptr: &[usize]) -> Vec<&'a mut [T]> {
    let rows = row_ptr.len() - 1;
    let mut chunks = Vec::with_capacity(rows.div_ceil(ROW_CHUNK));
    let mut start = 0;
    while start < rows {
        let end = (start + ROW_CHUNK).min(rows);
        let (head, tail) = values.split_at_mut(row_ptr[end] - row_ptr[start]);
        chunks.push(head);
        values = tail;
        start = end;
    }
    chunks
}

struct Structure {
    pattern_id: u64,
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    /// Pair of each off-diagonal entry.
    entry_pair: Vec<u32>,
    val: Vec<f64>,
    inv_diag: Vec<f64>,
    /// Chebyshev only: Â's off-diagonal entries (f32), a_ii^{-½}, the
    /// coefficients for the current values, the work vectors.
    scaled_val: Vec<f32>,
    scale: Vec<f64>,
    chebyshev: ChebyshevCoefficients,
    work: Mutex<Vec<f64>>,
    stack: MemBuffer,
}

impl Structure {
    fn operator<'a>(&'a self, diag: &'a [f64]) -> Operator<'a> {
        Operator {
            row_ptr: &self.row_ptr,
            col: &self.col,
            val: &self.val,
            diag,
        }
    }

    fn precond(&self, kind: Preconditioner) -> CgPrecond<'_> {
        match kind {
            Preconditioner::Jacobi => CgPrecond::Jacobi {
                inv_diag: &self.inv_diag,
            },
            Preconditioner::Chebyshev { .. } => CgPrecond::Chebyshev {
                matrix: ScaledMatrix {
                    row_ptr: &self.row_ptr,
                    col: &self.col,
                    val: &self.scaled_val,
                    scale: &self.scale,
                },
                coefficients: &self.chebyshev,
                work: &self.work,
            },
        }
    }

    /// Refills the values from `system` (same pattern), in parallel over
    /// fixed row chunks; for Chebyshev also Â and its coefficients. Returns
    /// the Gershgorin radius ρ = max_i Σ_j |a_ij| / a_ii (a max: the same
    /// whatever the chunking).
    fn refill(&mut self, system: &SparseSystem<'_>, kind: Preconditioner) -> f64 {
        let chebyshev = matches!(kind, Preconditioner::Chebyshev { .. });
        let diag = system.diag;
        let off = system.off;
        for_rows(&mut self.inv_diag, |start, inv| {
            for (k, v) in inv.iter_mut().enumerate() {
                *v = 1.0 / diag[start + k];
            }
        });
        if chebyshev {
            let n = diag.len();
            self.scale.resize(n, 0.0);
            self.scaled_val.resize(self.col.len(), 0.0);
            for_rows(&mut self.scale, |start, s| {
                for (k, v) in s.iter_mut().enumerate() {
                    *v = 1.0 / diag[start + k].sqrt();
                }
            });
        }
        let (row_ptr, col, pair) = (&self.row_ptr, &self.col, &self.entry_pair);
        let (inv_diag, scale) = (&self.inv_diag, &self.scale);
        let val_chunks = row_chunks(&mut self.val, row_ptr);
        let mut scaled_chunks = if chebyshev {
            row_chunks(&mut self.scaled_val, row_ptr)
        } else {
            Vec::new()
        };
        let mut scaled_iter: Vec<Option<&mut [f32]>> = scaled_chunks.drain(..).map(Some).collect();
        scaled_iter.resize_with(val_chunks.len(), || None);
        val_chunks
            .into_par_iter()
            .zip(scaled_iter)
            .enumerate()
            .map(|(c, (vals, mut scaled))| {
                let first_row = c * ROW_CHUNK;
                let last_row = (first_row + ROW_CHUNK).min(inv_diag.len());
                let base = row_ptr[first_row];
                let mut worst = 0.0f64;
                for i in first_row..last_row {
                    let (lo, hi) = (row_ptr[i], row_ptr[i + 1]);
                    let mut sum = 0.0;
                    for e in lo..hi {
                        let v = off[pair[e] as usize];
                        vals[e - base] = v;
                        sum += v.abs();
                        if let Some(sv) = scaled.as_deref_mut() {
                            sv[e - base] = (v * scale[i] * scale[col[e] as usize]) as f32;
                        }
                    }
                    worst = worst.max(sum * inv_diag[i]);
                }
                worst
            })
            .reduce(|| 0.0, f64::max)
    }
}

/// Preconditioned conjugate gradient (faer's), Jacobi or Chebyshev.
pub struct IterativeSolver {
    tolerance: f64,
    max_iterations: usize,
    preconditioner: Preconditioner,
    structure: Option<Structure>,
    radius: f64,
    counters: SolverCounters,
    last_solve: Duration,
    last_setup: Duration,
}

impl IterativeSolver {
    /// With the default preconditioner ([`Preconditioner::default`]).
    pub fn new(tolerance: f64, max_iterations: usize) -> Self {
        IterativeSolver {
            tolerance,
            max_iterations,
            preconditioner: Preconditioner::default(),
            structure: None,
            radius: 0.0,
            counters: SolverCounters::default(),
            last_solve: Duration::ZERO,
            last_setup: Duration::ZERO,
        }
    }

    /// The same solver with `preconditioner`.
    pub fn with_preconditioner(mut self, preconditioner: Preconditioner) -> Self {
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
        if let Preconditioner::Chebyshev { degree } = self.preconditioner {
            s.chebyshev = ChebyshevCoefficients::new(degree, self.radius);
        }
        Ok(())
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
        let chebyshev = matches!(self.preconditioner, Preconditioner::Chebyshev { .. });
        let mut s = Structure {
            pattern_id: system.pattern_id,
            row_ptr,
            col,
            entry_pair,
            val: vec![0.0; m],
            inv_diag: vec![1.0; n],
            scaled_val: if chebyshev { vec![0.0; m] } else { Vec::new() },
            scale: if chebyshev { vec![1.0; n] } else { Vec::new() },
            chebyshev: ChebyshevCoefficients::default(),
            work: Mutex::new(if chebyshev {
                vec![0.0; 3 * n]
            } else {
                Vec::new()
            }),
            stack: MemBuffer::new(StackReq::EMPTY),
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
            Err(CgError::NonPositiveDefinitePreconditioner) => Err(ThermalError::Backend(format!(
                "conjugate gradient: the {kind:?} preconditioner found not positive definite"
            ))),
        };
        s.stack = stack;
        self.last_solve = start.elapsed();
        outcome
    }

    fn restore_state(&mut self, state: &LinearState, _: u64) -> Result<(), RestoreError> {
        match (&state.counters[..], &state.factored) {
            ([c], None) => {
                self.counters = *c;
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

    fn timings(&self) -> LinearTimings {
        LinearTimings {
            symbolic: self.last_setup,
            numeric: Duration::ZERO,
            solve: self.last_solve,
        }
    }
}
