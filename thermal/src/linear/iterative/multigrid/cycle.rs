//! The passes of the V-cycle: Chebyshev smoothing, residual, restriction,
//! prolongation, and the dense Cholesky factor of the coarsest level. Every
//! pass runs over fixed row chunks (rayon), each row computed on its own in a
//! fixed order; the Cholesky solve is sequential.

use super::super::operator::{CsrRows, Operator, for_rows};
use super::super::precondition::ChebyshevCoefficients;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{MatMut, MatRef, Par};

/// out = S r (or out += S r with `add`), S = p_m(D⁻¹A) D⁻¹ the Chebyshev
/// polynomial of [`ChebyshevCoefficients`] (the iteration of
/// `precondition.rs` written in the unscaled iterates w = D^{-½} ŵ:
/// w₁ = D⁻¹r, w_{j+1} = w_j + c1_j (w_j − w_{j−1}) + D⁻¹(θ c2_j r − c2_j A w_j),
/// S r = w_{m+1}/θ). `wa`, `wb`: work vectors of the level's size. m products.
#[allow(clippy::too_many_arguments)]
pub(super) fn smooth(
    op: Operator<'_>,
    inv_diag: &[f64],
    coefficients: &ChebyshevCoefficients,
    r: &[f64],
    out: &mut [f64],
    add: bool,
    wa: &mut [f64],
    wb: &mut [f64],
) {
    let theta = coefficients.theta;
    let m = coefficients.steps.len();
    if m == 0 {
        for_rows(out, |start, z| {
            for (k, z) in z.iter_mut().enumerate() {
                let v = inv_diag[start + k] * r[start + k];
                *z = if add { *z + v } else { v };
            }
        });
        return;
    }
    for_rows(wb, |start, w| {
        for (k, w) in w.iter_mut().enumerate() {
            *w = inv_diag[start + k] * r[start + k];
        }
    });
    // Step j reads w_j from `cur` and w_{j−1} from the other buffer (0 at
    // j = 0), and writes w_{j+1} over w_{j−1}: w₂ into wa, w₃ into wb, ….
    for (j, &(c1, c2, c3)) in coefficients.steps.iter().enumerate() {
        let last = j + 1 == m;
        let (cur, other): (&[f64], &mut [f64]) = if j % 2 == 0 {
            (&*wb, &mut *wa)
        } else {
            (&*wa, &mut *wb)
        };
        let next = |i: usize, older: f64| {
            let wi = cur[i];
            let aw = op.row(i, |k| cur[k]);
            wi + c1 * (wi - older) + (c3 * r[i] - c2 * aw) * inv_diag[i]
        };
        if last {
            let other: &[f64] = other;
            for_rows(out, |start, z| {
                for (k, z) in z.iter_mut().enumerate() {
                    let i = start + k;
                    let older = if j == 0 { 0.0 } else { other[i] };
                    let v = next(i, older) / theta;
                    *z = if add { *z + v } else { v };
                }
            });
        } else {
            for_rows(other, |start, w| {
                for (k, w) in w.iter_mut().enumerate() {
                    let older = if j == 0 { 0.0 } else { *w };
                    *w = next(start + k, older);
                }
            });
        }
    }
}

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
