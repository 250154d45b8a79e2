//! Smoothed aggregation algebraic multigrid (SA-AMG; Vaněk, Mandel &
//! Brezina, *Algebraic multigrid by smoothed aggregation for second and
//! fourth order elliptic problems*, Computing 56 (1996) 179) as the
//! preconditioner of CG: z = B r, one symmetric V-cycle from zero.
//!
//! **Hierarchy.** Level 0 is A = C/Δt + θL itself. From level l to l + 1:
//! * strength: j strongly connected to i when |a_ij| ≥ ε_l √(a_ii a_jj),
//!   ε_l = 0.08 · 2^{-l} (Vaněk et al.'s choice);
//! * aggregation of the strong graph in three greedy passes in node order
//!   (`aggregate.rs`); nodes with no strong connection are left out (the
//!   smoother alone treats them — at small steps, where the capacity
//!   dominates the diagonal, that is every node and the preconditioner is
//!   the smoother);
//! * tentative prolongator T: the constant on each aggregate (the
//!   near-null space of L; of A only when Δt is large, which is when a
//!   coarse correction is needed), smoothed with the filtered matrix A^F
//!   (weak entries dropped and added to the diagonal, so A^F 1 = A 1):
//!   P = (I − ω D_F⁻¹A^F) T, ω = (4/3)/β_F, β_F = 1 + max_i Σ_strong
//!   |a_ij|/a^F_ii ≥ λ_max(D_F⁻¹A^F) (Gershgorin);
//! * Galerkin coarse matrix A_{l+1} = Pᵀ A_l P (`galerkin.rs`), SPD when A_l
//!   is and P has full column rank.
//!
//! Coarsening stops at ≤ [`COARSEST`] unknowns (dense Cholesky there,
//! `cycle.rs`), after [`MAX_LEVELS`] levels, or when the aggregates no
//! longer shrink the level below [`MIN_COARSENING`] of its size (the last
//! level then has no exact solve: its cycle is the smoothing alone).
//!
//! **Cycle.** On each level: pre-smoothing x = S b with S = D^{-½}p_m(Â)D^{-½}
//! = p_m(D⁻¹A)D⁻¹, the Chebyshev polynomial of degree m = [`SMOOTHER_DEGREE`]
//! (fine level) or [`COARSE_SMOOTHER_DEGREE`] on [β/30, β] of
//! `precondition.rs`, β = 1 + max_i Σ_j |a_ij|/a_ii ≥ λ_max(D⁻¹A_l), applied
//! with Â = D^{-½}AD^{-½} stored in f32 (`ScaledMatrix::polynomial`, the
//! Chebyshev preconditioner's own kernel: a third fewer bytes per product);
//! r = b − Ax with A itself (f64); the coarse correction x += P B_{l+1} Pᵀ r;
//! post-smoothing x += S(b − Ax).
//!
//! **Why B is symmetric positive definite.** With the same S before and
//! after, B = S̄ + (I − SA) P B_{l+1} Pᵀ (I − AS), S̄ = 2S − SAS (S is a
//! polynomial in D⁻¹A times D⁻¹, so S = Sᵀ): B is symmetric. 2S − SAS is
//! positive definite when the spectrum of S^{½}AS^{½} lies in (0, 2), i.e.
//! |1 − λp(λ)| < 1 on the spectrum of D⁻¹A, which the Chebyshev polynomial
//! guarantees on (0, β] with β a Gershgorin bound; the second term is
//! positive semidefinite when B_{l+1} is SPD — by induction, down to the
//! Cholesky solve (or the smoothing alone) of the coarsest level. This
//! holds for any coarse matrix, so it does not depend on the quality of the
//! aggregates. The f32 Â keeps S exactly symmetric (â_ij and â_ji round the
//! same product) and moves its spectrum by at most 2⁻²⁴ρ, inside β's margin;
//! S stays positive definite (p > 0 on (0, β] and near 0), so S^{½}AS^{½} is
//! congruent to A and its spectrum stays in (0, 2). In rounding, B is
//! symmetric to ~10⁻¹⁴ (the tests measure it).
//!
//! **Reuse.** [`Hierarchy::refresh`] builds the hierarchy from one matrix:
//! the strong connections and all values (P, R, A P, the coarse matrices,
//! the coarsest factor) are recomputed; the aggregates and sparsity patterns
//! of a level are kept while its strong connections are exactly those they
//! were built from (so a build is a function of its matrix alone).
//! [`Hierarchy::refresh_fine_level`] keeps the coarse levels of an earlier
//! build and brings only level 0 (diagonal, D⁻¹, smoother; the off-diagonal
//! values are the operator's) to the current matrix: a lagged preconditioner,
//! still SPD by the argument above. When to build is the iterative solver's
//! rule on counts (`super::multigrid_needs_rebuild`).
//!
//! **Cost.** A build: O(nnz(A) · row(P) + nnz(P) · row(AP)) on rayon; plus,
//! where the strong graph changed, the sequential aggregation and the
//! pattern unions (rows on rayon); a build allocates (per-task column maps,
//! new patterns). A fine-level refresh: O(nnz(A)), no allocation. Per CG
//! iteration: on each level 2m products with Â_l (m per smoothing), two with
//! A_l (the residuals) and one with P and R each; the coarse levels add their
//! operator complexity Σ nnz(A_l)/nnz(A_0) (1.8 on the 3D benchmark graph
//! at large steps). Work vectors are kept: no allocation per cycle.

mod aggregate;
mod cycle;
mod galerkin;

use super::operator::{CsrRows, Operator, ROW_CHUNK, row_chunks};
use super::precondition::{ChebyshevCoefficients, ScaledMatrix};
use cycle::DenseCholesky;
use galerkin::{CoarseMatrix, Transfer};
use rayon::prelude::*;
use std::sync::Mutex;

/// Largest level solved by dense Cholesky.
pub(crate) const COARSEST: usize = 256;
/// Most levels of the hierarchy.
pub(crate) const MAX_LEVELS: usize = 12;
/// A coarse level must have at most this fraction of the unknowns of the
/// level above, else coarsening stops.
pub(crate) const MIN_COARSENING: f64 = 0.6;
/// Degree of the Chebyshev smoother on the fine level.
pub(crate) const SMOOTHER_DEGREE: usize = 3;
/// Degree of the Chebyshev smoother on the coarse levels.
pub(crate) const COARSE_SMOOTHER_DEGREE: usize = 2;
/// Strength threshold ε at level 0, halved per level.
pub(crate) const STRENGTH: f64 = 0.08;

/// One level: its matrix (level 0: the solver's operator), Â for the
/// smoother (coarse levels; the fine level's is the solver's), the smoother,
/// and the transfer to the level below (none at the last).
#[derive(Debug, Default)]
struct Level {
    matrix: CoarseMatrix,
    /// Â = D^{-½} A D^{-½}'s off-diagonal entries (f32) on the matrix's
    /// pattern, and a_ii^{-½}; empty at level 0.
    scaled: Vec<f32>,
    scale: Vec<f64>,
    radius: f64,
    smoother: ChebyshevCoefficients,
    transfer: Option<Transfer>,
    /// The strong flags of the current values, before comparison.
    strong: Vec<bool>,
}

/// Work vectors of one level: right-hand side and iterate (coarse levels),
/// residual, and the smoother's D^{-½} r and two iterates.
#[derive(Debug, Default)]
struct Work {
    b: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    rhat: Vec<f64>,
    wa: Vec<f64>,
    wb: Vec<f64>,
}

/// Sizes of the hierarchy, for reports.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MultigridStats {
    /// Unknowns per level, fine first.
    pub sizes: Vec<usize>,
    /// Off-diagonal entries per level.
    pub entries: Vec<usize>,
    /// Times the aggregates (and patterns) of some level were rebuilt.
    pub rebuilds: usize,
    /// Bytes of the hierarchy (matrices, transfers, work vectors, factor).
    pub bytes: usize,
    /// The coarsest level is solved by Cholesky (else smoothed only).
    pub exact_coarsest: bool,
}

/// The SA-AMG hierarchy of one matrix.
#[derive(Debug, Default)]
pub(super) struct Hierarchy {
    /// levels[0].matrix holds only the fine diagonal (its off-diagonal
    /// values are the operator's).
    levels: Vec<Level>,
    /// Levels in use (the vector may hold deeper ones from an earlier
    /// solve, kept for their buffers).
    depth: usize,
    coarsest: Option<DenseCholesky>,
    factor_buffer: Vec<f64>,
    work: Mutex<Vec<Work>>,
    rebuilds: usize,
}

impl Hierarchy {
    /// The operator of level l with matrix `matrix` (at level 0 only its
    /// diagonal is used: the off-diagonal part is `fine`).
    fn operator<'a>(matrix: &'a CoarseMatrix, fine: CsrRows<'a, f64>, l: usize) -> Operator<'a> {
        if l == 0 {
            Operator {
                off: fine,
                diag: &matrix.diag,
            }
        } else {
            matrix.operator()
        }
    }

    /// Recomputes the hierarchy for the matrix diag + `fine` (the module
    /// docs: values always, aggregates and patterns where the strong
    /// connections changed).
    pub(super) fn refresh(&mut self, fine: CsrRows<'_, f64>, diag: &[f64]) {
        if self.levels.is_empty() {
            self.levels.push(Level::default());
        }
        self.levels[0].matrix.diag.clear();
        self.levels[0].matrix.diag.extend_from_slice(diag);
        let mut l = 0;
        let exact = loop {
            let n = self.levels[l].matrix.diag.len();
            Self::smoother(&mut self.levels[l], fine, l);
            if n <= COARSEST || l + 1 == MAX_LEVELS {
                break n <= COARSEST;
            }
            if self.strength_changed(fine, l) {
                self.rebuild(fine, l);
            }
            let (upper, lower) = self.levels.split_at_mut(l + 1);
            let Level {
                matrix, transfer, ..
            } = &mut upper[l];
            let Some(transfer) = transfer.as_mut() else {
                break false;
            };
            let nc = transfer.coarse_len;
            if nc == 0 || nc as f64 > MIN_COARSENING * n as f64 {
                break false;
            }
            let op = Self::operator(matrix, fine, l);
            transfer.numeric(op, &mut lower[0].matrix);
            l += 1;
        };
        self.depth = l + 1;
        let buffer = match self.coarsest.take() {
            Some(f) => f.into_buffer(),
            None => std::mem::take(&mut self.factor_buffer),
        };
        if exact {
            let op = Self::operator(&self.levels[l].matrix, fine, l);
            self.coarsest = DenseCholesky::new(op, buffer);
        } else {
            self.factor_buffer = buffer;
        }
        let work = self.work.get_mut().unwrap_or_else(|e| e.into_inner());
        work.resize_with(self.depth, Work::default);
        for (w, level) in work.iter_mut().zip(&self.levels) {
            let n = level.matrix.diag.len();
            for v in [
                &mut w.b,
                &mut w.x,
                &mut w.r,
                &mut w.rhat,
                &mut w.wa,
                &mut w.wb,
            ] {
                v.resize(n, 0.0);
            }
        }
    }

    /// Keeps the coarse levels and transfers, and brings level 0 (its
    /// diagonal, D⁻¹, smoother) to the matrix diag + `fine`; a hierarchy of
    /// one level (nothing coarse to keep) is recomputed whole.
    pub(super) fn refresh_fine_level(&mut self, fine: CsrRows<'_, f64>, diag: &[f64]) {
        if self.depth <= 1 || self.levels[0].matrix.diag.len() != diag.len() {
            self.refresh(fine, diag);
            return;
        }
        self.levels[0].matrix.diag.clear();
        self.levels[0].matrix.diag.extend_from_slice(diag);
        Self::smoother(&mut self.levels[0], fine, 0);
    }

    /// The Gershgorin radius ρ = max_i Σ_j |a_ij|/a_ii (≥ λ_max(D⁻¹A) − 1),
    /// the Chebyshev coefficients and, below level 0, Â of level l. O(nnz),
    /// rows in parallel over fixed chunks (a max: the same on any pool).
    fn smoother(level: &mut Level, fine: CsrRows<'_, f64>, l: usize) {
        let Level {
            matrix,
            scaled,
            scale,
            ..
        } = level;
        let op = Self::operator(matrix, fine, l);
        let off = op.off;
        let coarse = l > 0;
        if coarse {
            scale.clear();
            scale.extend(op.diag.iter().map(|d| 1.0 / d.sqrt()));
            scaled.resize(off.val.len(), 0.0);
        } else {
            scale.clear();
            scaled.clear();
        }
        let scale: &[f64] = scale;
        let n = op.diag.len();
        let mut chunks = if coarse {
            row_chunks(scaled, off.row_ptr)
        } else {
            Vec::new()
        };
        chunks.resize_with(n.div_ceil(ROW_CHUNK), Default::default);
        let radius = chunks
            .into_par_iter()
            .enumerate()
            .map(|(c, out)| {
                let first = c * ROW_CHUNK;
                let base = off.row_ptr[first];
                let mut worst = 0.0f64;
                for i in first..(first + ROW_CHUNK).min(n) {
                    let (lo, hi) = (off.row_ptr[i], off.row_ptr[i + 1]);
                    let mut sum = 0.0;
                    for e in lo..hi {
                        sum += off.val[e].abs();
                        if coarse {
                            let j = off.col[e] as usize;
                            out[e - base] = (off.val[e] * scale[i] * scale[j]) as f32;
                        }
                    }
                    worst = worst.max(sum / op.diag[i]);
                }
                worst
            })
            .reduce(|| 0.0, f64::max);
        level.radius = radius;
        let degree = if l == 0 {
            SMOOTHER_DEGREE
        } else {
            COARSE_SMOOTHER_DEGREE
        };
        level.smoother = ChebyshevCoefficients::new(degree, radius);
    }

    /// Computes level l's strong connections; true if they differ from
    /// those its transfer was built from (or it has none).
    fn strength_changed(&mut self, fine: CsrRows<'_, f64>, l: usize) -> bool {
        let Level {
            matrix,
            transfer,
            strong,
            ..
        } = &mut self.levels[l];
        let op = Self::operator(matrix, fine, l);
        aggregate::strength(op, STRENGTH * 0.5f64.powi(l as i32), strong);
        transfer.as_ref().is_none_or(|t| t.strong != *strong)
    }

    /// New aggregates and patterns for level l → l + 1 from the strong
    /// connections just computed; the levels below are to be rebuilt.
    fn rebuild(&mut self, fine: CsrRows<'_, f64>, l: usize) {
        if self.levels.len() == l + 1 {
            self.levels.push(Level::default());
        }
        let (upper, lower) = self.levels.split_at_mut(l + 1);
        let Level {
            matrix,
            transfer,
            strong,
            ..
        } = &mut upper[l];
        let op = Self::operator(matrix, fine, l);
        let strong = std::mem::take(strong);
        let mut agg = transfer.take().map(|t| t.agg).unwrap_or_default();
        let coarse_len = aggregate::aggregate(op, &strong, &mut agg);
        let (t, coarse) = Transfer::symbolic(op, strong, agg, coarse_len);
        *transfer = Some(t);
        lower[0].matrix = coarse;
        for deeper in lower.iter_mut() {
            deeper.transfer = None;
        }
        self.rebuilds += 1;
    }

    /// Sizes and memory of the hierarchy in use.
    pub(super) fn stats(&self, fine_entries: usize) -> MultigridStats {
        let levels = &self.levels[..self.depth.min(self.levels.len())];
        let mut s = MultigridStats {
            rebuilds: self.rebuilds,
            exact_coarsest: self.coarsest.is_some(),
            ..Default::default()
        };
        let mut bytes = 0;
        for (l, level) in levels.iter().enumerate() {
            let n = level.matrix.diag.len();
            let entries = if l == 0 {
                fine_entries
            } else {
                level.matrix.val.len()
            };
            s.sizes.push(n);
            s.entries.push(entries);
            // diag, six work vectors; coarse matrices 12 B per entry, their
            // Â 4 B per entry and D^{-½}.
            bytes += 7 * 8 * n + level.strong.len();
            if l > 0 {
                bytes += 16 * entries + 8 * (n + 1) + 8 * n;
            }
            if let Some(t) = level.transfer.as_ref().filter(|_| l + 1 < levels.len()) {
                bytes += 12 * t.entries() + 4 * n + t.strong.len();
            }
        }
        if self.coarsest.is_some() {
            let n = levels.last().map_or(0, |l| l.matrix.diag.len());
            bytes += 8 * n * n;
        }
        s.bytes = bytes;
        s
    }

    /// out = B r, one V-cycle (the module docs), with `fine` the
    /// off-diagonal part of level 0.
    pub(super) fn apply(
        &self,
        fine: CsrRows<'_, f64>,
        scaled: ScaledMatrix<'_>,
        r: &[f64],
        out: &mut [f64],
    ) {
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        self.cycle(fine, scaled, 0, r, out, &mut guard[..self.depth]);
    }

    fn cycle(
        &self,
        fine: CsrRows<'_, f64>,
        scaled: ScaledMatrix<'_>,
        l: usize,
        b: &[f64],
        x: &mut [f64],
        work: &mut [Work],
    ) {
        let level = &self.levels[l];
        let op = Self::operator(&level.matrix, fine, l);
        let last = l + 1 == self.depth;
        if last && let Some(factor) = &self.coarsest {
            factor.solve(b, x);
            return;
        }
        let Some((w, below)) = work.split_first_mut() else {
            return;
        };
        // Smoothing with Â in f32 (a third fewer bytes per product than A);
        // the residuals with A itself.
        let smoothing = if l == 0 {
            scaled
        } else {
            ScaledMatrix {
                off: CsrRows {
                    row_ptr: op.off.row_ptr,
                    col: op.off.col,
                    val: &level.scaled,
                },
                scale: &level.scale,
            }
        };
        let smooth = |r: &[f64], x: &mut [f64], add: bool, w: &mut Work| {
            let work = [&mut w.rhat[..], &mut w.wa[..], &mut w.wb[..]];
            smoothing.polynomial(&level.smoother, r, x, add, work);
        };
        smooth(b, x, false, w);
        if !last && let Some(t) = &level.transfer {
            cycle::residual(op, b, x, &mut w.r);
            let (mut bc, mut xc) = {
                let c = &mut below[0];
                (std::mem::take(&mut c.b), std::mem::take(&mut c.x))
            };
            cycle::multiply(t.restriction(), &w.r, &mut bc, false);
            self.cycle(fine, scaled, l + 1, &bc, &mut xc, below);
            cycle::multiply(t.prolongator(), &xc, x, true);
            let c = &mut below[0];
            c.b = bc;
            c.x = xc;
        }
        let mut r = std::mem::take(&mut w.r);
        cycle::residual(op, b, x, &mut r);
        smooth(&r, x, true, w);
        w.r = r;
    }
}
