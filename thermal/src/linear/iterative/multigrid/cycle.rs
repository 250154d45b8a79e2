//! The passes of the V-cycle besides the smoothing
//! (`ScaledMatrix::polynomial`): residual, restriction, prolongation, and the
//! dense Cholesky factor of the coarsest level. Every pass runs over fixed row
//! chunks (rayon), each row computed on its own in a fixed order; the
//! Cholesky solve is sequential.

use super::super::operator::{CsrRows, Operator, for_rows};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{MatMut, MatRef, Par};

/// r = b − A x. One product.
pub(super) fn residual(op: Operator<'_>, b: &[f64], x: &[f64], r: &mut [f64]) {
    for_rows(r, |start, r| {
        for (k, r) in r.iter_mut().enumerate() {
            let i = start + k;
            *r = b[i] - op.row(i, |j| x[j]);
        }
    });
}

/// out = M v (`add`: out += M v) for a CSR matrix M (R or P).
pub(super) fn multiply(m: CsrRows<'_, f64>, v: &[f64], out: &mut [f64], add: bool) {
    for_rows(out, |start, y| {
        for (k, y) in y.iter_mut().enumerate() {
            let s = m.dot(start + k, 0.0, |j| v[j]);
            *y = if add { *y + s } else { s };
        }
    });
}

/// The dense Cholesky factor L (A = L Lᵀ) of the coarsest level's small SPD
/// matrix, lower triangle column-major: faer's dense LLT, sequential
/// (`Par::Seq`: the same bits on any pool). Factor O(n³/3), solve O(n²).
#[derive(Debug, Default)]
pub(super) struct DenseCholesky {
    n: usize,
    l: Vec<f64>,
}

impl DenseCholesky {
    /// Factors `op` in the buffer `l` (reused); `None` if a pivot is not
    /// positive (rounding on a nearly singular matrix), so that the caller
    /// falls back to smoothing.
    pub(super) fn new(op: Operator<'_>, mut l: Vec<f64>) -> Option<Self> {
        let n = op.diag.len();
        l.clear();
        l.resize(n * n, 0.0);
        // the lower triangle, which is all the factorisation reads
        for i in 0..n {
            l[i * n + i] = op.diag[i];
            for e in op.off.row_ptr[i]..op.off.row_ptr[i + 1] {
                let j = op.off.col[e] as usize;
                if j < i {
                    l[j * n + i] += op.off.val[e];
                }
            }
        }
        let mut stack = MemBuffer::new(llt::factor::cholesky_in_place_scratch::<f64>(
            n,
            Par::Seq,
            Default::default(),
        ));
        llt::factor::cholesky_in_place(
            MatMut::from_column_major_slice_mut(&mut l, n, n),
            Default::default(),
            Par::Seq,
            MemStack::new(&mut stack),
            Default::default(),
        )
        .ok()?;
        Some(DenseCholesky { n, l })
    }

    /// Gives the buffer back for the next factorisation.
    pub(super) fn into_buffer(self) -> Vec<f64> {
        self.l
    }

    /// x = A⁻¹ b.
    pub(super) fn solve(&self, b: &[f64], x: &mut [f64]) {
        let n = self.n;
        x.copy_from_slice(b);
        llt::solve::solve_in_place(
            MatRef::from_column_major_slice(&self.l, n, n),
            MatMut::from_column_major_slice_mut(x, n, 1),
            Par::Seq,
            MemStack::new(&mut []),
        );
    }
}
