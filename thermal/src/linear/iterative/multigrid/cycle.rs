//! The passes of the V-cycle: Chebyshev smoothing, residual, restriction,
//! prolongation, and the dense Cholesky factor of the coarsest level. Every
//! pass runs over fixed row chunks (rayon), each row computed on its own in a
//! fixed order; the Cholesky solve is sequential.

use super::super::operator::{CsrRows, Operator, for_rows};
use super::super::precondition::ChebyshevCoefficients;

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

/// The dense Cholesky factor L (A = L Lᵀ) of a small SPD matrix, lower
/// triangle column-major. Factor O(n³/3), solve O(n²), sequential.
#[derive(Debug, Default)]
pub(super) struct DenseCholesky {
    n: usize,
    l: Vec<f64>,
}

impl DenseCholesky {
    /// Factors `op`; `None` if a pivot is not positive (rounding on a
    /// nearly singular matrix), so that the caller falls back to smoothing.
    pub(super) fn new(op: Operator<'_>, mut l: Vec<f64>) -> Option<Self> {
        let n = op.diag.len();
        l.clear();
        l.resize(n * n, 0.0);
        for i in 0..n {
            l[i * n + i] = op.diag[i];
            for e in op.off.row_ptr[i]..op.off.row_ptr[i + 1] {
                let j = op.off.col[e] as usize;
                // Lower triangle: entry (max, min) at column min.
                if j < i {
                    l[j * n + i] += op.off.val[e];
                }
            }
        }
        for k in 0..n {
            let mut d = l[k * n + k];
            for p in 0..k {
                d -= l[p * n + k] * l[p * n + k];
            }
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let d = d.sqrt();
            l[k * n + k] = d;
            for i in k + 1..n {
                let mut s = l[k * n + i];
                for p in 0..k {
                    s -= l[p * n + i] * l[p * n + k];
                }
                l[k * n + i] = s / d;
            }
        }
        Some(DenseCholesky { n, l })
    }

    /// Gives the buffer back for the next factorisation.
    pub(super) fn into_buffer(self) -> Vec<f64> {
        self.l
    }

    /// x = A⁻¹ b.
    pub(super) fn solve(&self, b: &[f64], x: &mut [f64]) {
        let (n, l) = (self.n, &self.l);
        x.copy_from_slice(b);
        for k in 0..n {
            x[k] /= l[k * n + k];
            let xk = x[k];
            for i in k + 1..n {
                x[i] -= l[k * n + i] * xk;
            }
        }
        for k in (0..n).rev() {
            let mut s = x[k];
            for i in k + 1..n {
                s -= l[k * n + i] * x[i];
            }
            x[k] = s / l[k * n + k];
        }
    }
}
