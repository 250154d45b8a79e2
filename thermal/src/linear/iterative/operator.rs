//! The operator A · x of the conjugate gradient, A = diag + the off-diagonal
//! CSR entries, and the fixed row chunks every parallel pass uses.

use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::LinOp;
use faer::reborrow::ReborrowMut;
use faer::{MatMut, MatRef, Par};
use rayon::prelude::*;

/// Rows per parallel task of the product.
pub(super) const ROW_CHUNK: usize = 4096;

/// Off-diagonal entries in CSR: those of row i are `val[row_ptr[i]..row_ptr[i + 1]]`,
/// in the columns `col[..]` (f64 in the operator, f32 in the Chebyshev matrix Â).
#[derive(Debug, Clone, Copy)]
pub(super) struct CsrRows<'a, V> {
    pub(super) row_ptr: &'a [usize],
    pub(super) col: &'a [u32],
    pub(super) val: &'a [V],
}

impl<V: Copy + Into<f64>> CsrRows<'_, V> {
    /// s + Σ_j a_ij x_j over the entries of row i, added in storage order.
    #[inline]
    pub(super) fn dot(&self, i: usize, s: f64, x: impl Fn(usize) -> f64) -> f64 {
        let (lo, hi) = (self.row_ptr[i], self.row_ptr[i + 1]);
        let mut s = s;
        for (&v, &j) in self.val[lo..hi].iter().zip(&self.col[lo..hi]) {
            s += v.into() * x(j as usize);
        }
        s
    }
}

/// A · x with A = diag + the off-diagonal CSR entries.
#[derive(Debug, Clone, Copy)]
pub(super) struct Operator<'a> {
    pub(super) off: CsrRows<'a, f64>,
    pub(super) diag: &'a [f64],
}

impl Operator<'_> {
    pub(super) fn row(&self, i: usize, x: impl Fn(usize) -> f64) -> f64 {
        self.off.dot(i, self.diag[i] * x(i), x)
    }

    pub(super) fn product(&self, x: &[f64], y: &mut [f64]) {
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

/// `f(chunk index, chunk)` over `out` in chunks of `ROW_CHUNK` rows, on rayon.
pub(super) fn for_rows(out: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync + Send) {
    out.par_chunks_mut(ROW_CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| f(c * ROW_CHUNK, chunk));
}

/// The CSR values of rows `row_ptr[c·ROW_CHUNK] ..`, one slice per chunk of
/// `ROW_CHUNK` rows.
pub(super) fn row_chunks<'a, T>(mut values: &'a mut [T], row_ptr: &[usize]) -> Vec<&'a mut [T]> {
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
