//! The preconditioners of the conjugate gradient, as faer `Precond`s:
//! Jacobi (z = D⁻¹ r), the Chebyshev polynomial of the module docs of
//! [`super`], and the multigrid V-cycle of [`super::multigrid`].

use super::multigrid::Hierarchy;
use super::operator::{CsrRows, for_rows};
use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::{LinOp, Precond};
use faer::reborrow::ReborrowMut;
use faer::{MatMut, MatRef, Par};
use std::sync::Mutex;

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

/// One product of the Chebyshev preconditioner against one CG iteration
/// (the cost model's q, [`crate::AutoRule::chebyshev_product_cost`]).
const PRODUCT_COST: f64 = 0.25;

/// The Chebyshev degree m ≤ `max` of least estimated cost k(m) (1 + q m),
/// for a system of Gershgorin radius ρ solved to the relative tolerance tol
/// (`Preconditioner::Auto`). While the interval is Gershgorin's own
/// [1 − ρ, 1 + ρ] (ρ ≤ (L − 1)/(L + 1), L = `LOWER_RATIO`), the
/// preconditioned spectrum lies in [1 − ε, 1 + ε], ε = 1/T_{m+1}(1/ρ), and
/// CG needs at most k(m) = ⌈ln(2/tol) / ln(1/r)⌉ iterations, r = (√κ − 1)/
/// (√κ + 1), κ = (1 + ε)/(1 − ε) (the usual bound). Small steps (ρ ≪ 1)
/// get degree 1–3, where 8 costs 2–4 × more for the same single
/// iteration; wider spectra get `max`. A diagonal gets 0 (Jacobi).
pub(super) fn fitted_degree(max: usize, radius: f64, tolerance: f64) -> usize {
    if radius.is_nan() || !(tolerance > 0.0 && tolerance < 1.0) {
        return max;
    }
    if radius <= DIAGONAL_RADIUS {
        return 0;
    }
    if radius > (LOWER_RATIO - 1.0) / (LOWER_RATIO + 1.0) {
        return max;
    }
    let reduction = (2.0 / tolerance).ln();
    let width = (1.0 / radius).acosh();
    let cost = |m: usize| {
        let eps = 1.0 / ((m as f64 + 1.0) * width).cosh();
        let kappa = (1.0 + eps) / (1.0 - eps);
        let r = (kappa.sqrt() - 1.0) / (kappa.sqrt() + 1.0);
        let iterations = (reduction / (1.0 / r).ln()).ceil().max(1.0);
        iterations * (1.0 + PRODUCT_COST * m as f64)
    };
    // the first of equal costs: the lowest degree
    (0..=max)
        .fold((max, f64::INFINITY), |(best, c), m| {
            let cm = cost(m);
            if cm < c { (m, cm) } else { (best, c) }
        })
        .0
}

/// The coefficients of the Chebyshev preconditioner, in the form used by
/// [`CgPrecond::apply_slices`]: with Â = D^{-½} A D^{-½} (unit diagonal),
/// r̂ = D^{-½} r and w = θ ẑ (the iterates scaled by θ, so that w₁ = r̂),
///
///   w_{j+1} = w_j + c1_j (w_j − w_{j−1}) + c2_j (θ r̂ − Â w_j),  w₀ = 0,
///
/// and z = D^{-½} w_{m+1} / θ (Saad's Algorithm 12.1: ρ₀ = δ/θ,
/// ρ_j = 1/(2θ/δ − ρ_{j−1}), c1_j = ρ_j ρ_{j−1}, c2_j = 2ρ_j/δ).
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct ChebyshevCoefficients {
    /// θ = (α + β)/2.
    pub(super) theta: f64,
    /// (c1_j, c2_j, θ c2_j), j = 1..m; empty for a diagonal matrix.
    pub(super) steps: Vec<(f64, f64, f64)>,
}

impl ChebyshevCoefficients {
    pub(super) fn new(degree: usize, radius: f64) -> Self {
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
pub(super) struct ScaledMatrix<'a> {
    pub(super) off: CsrRows<'a, f32>,
    /// s_i = a_ii^{-½}.
    pub(super) scale: &'a [f64],
}

impl ScaledMatrix<'_> {
    /// Σ_j â_ij w_j over the off-diagonal entries of row i.
    fn off_row(&self, i: usize, w: &[f64]) -> f64 {
        self.off.dot(i, 0.0, |j| w[j])
    }
}

/// The preconditioners, as faer `Precond`s (z = P r, `apply` out of place).
#[derive(Debug, Clone, Copy)]
pub(super) enum CgPrecond<'a> {
    Jacobi {
        inv_diag: &'a [f64],
    },
    Chebyshev {
        matrix: ScaledMatrix<'a>,
        coefficients: &'a ChebyshevCoefficients,
        /// Three vectors of the system's size: r̂ and two iterates.
        work: &'a Mutex<Vec<f64>>,
    },
    Multigrid {
        /// The off-diagonal part of the fine matrix.
        fine: CsrRows<'a, f64>,
        /// Â of the fine matrix, for the fine level's smoother.
        scaled: ScaledMatrix<'a>,
        hierarchy: &'a Hierarchy,
    },
}

impl CgPrecond<'_> {
    pub(super) fn len(&self) -> usize {
        match self {
            CgPrecond::Jacobi { inv_diag } => inv_diag.len(),
            CgPrecond::Chebyshev { matrix, .. } => matrix.scale.len(),
            CgPrecond::Multigrid { fine, .. } => fine.row_ptr.len() - 1,
        }
    }

    /// out = P r.
    pub(super) fn apply_slices(&self, r: &[f64], out: &mut [f64]) {
        match *self {
            CgPrecond::Multigrid {
                fine,
                scaled,
                hierarchy,
            } => hierarchy.apply(fine, scaled, r, out),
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
                let mut guard = work.lock().unwrap_or_else(|e| e.into_inner());
                let buffers: &mut Vec<f64> = &mut guard;
                buffers.resize(3 * n, 0.0);
                let (rhat, rest) = buffers.split_at_mut(n);
                let (a, b) = rest.split_at_mut(n);
                matrix.polynomial(coefficients, r, out, false, [rhat, a, b]);
            }
        }
    }
}

impl ScaledMatrix<'_> {
    /// out = D^{-½} p_m(Â) D^{-½} r (with `add`: out += …), the Chebyshev
    /// polynomial of [`ChebyshevCoefficients`]: m products with Â, rows in
    /// parallel over fixed chunks, each row on its own (the same bits on any
    /// pool). `work`: r̂ and two iterates, each of the system's size.
    pub(super) fn polynomial(
        &self,
        coefficients: &ChebyshevCoefficients,
        r: &[f64],
        out: &mut [f64],
        add: bool,
        work: [&mut [f64]; 3],
    ) {
        let scale = self.scale;
        let theta = coefficients.theta;
        let m = coefficients.steps.len();
        let put = |z: &mut f64, v: f64| *z = if add { *z + v } else { v };
        if m == 0 {
            for_rows(out, |start, z| {
                for (k, z) in z.iter_mut().enumerate() {
                    let s = scale[start + k];
                    put(z, s * s * r[start + k]);
                }
            });
            return;
        }
        let [rhat, a, b] = work;
        // w₁ = r̂ = D^{-½} r.
        for_rows(rhat, |start, w| {
            for (k, w) in w.iter_mut().enumerate() {
                *w = scale[start + k] * r[start + k];
            }
        });
        let rhat: &[f64] = rhat;
        // w_{j+1} = f(w_j, w_{j−1}) per row: w₂ from r̂ into a, w₃ from a
        // (w₁ = r̂) into b, then in place over the older one (w₄ over w₂ in
        // a, …); the last one goes to `out`.
        for (j, &(c1, c2, c3)) in coefficients.steps.iter().enumerate() {
            let last = j + 1 == m;
            let (cur, other): (&[f64], &mut [f64]) = match j {
                0 => (rhat, &mut *a),
                _ if j % 2 == 1 => (&*a, &mut *b),
                _ => (&*b, &mut *a),
            };
            let next = |i: usize, older: f64| {
                let wi = cur[i];
                let aw = wi + self.off_row(i, cur);
                wi + c1 * (wi - older) + c3 * rhat[i] - c2 * aw
            };
            let older_of = |i: usize, other: &[f64]| match j {
                0 => 0.0,
                1 => rhat[i],
                _ => other[i],
            };
            if last {
                // D^{-½} w_{m+1} / θ, straight into `out`.
                let other: &[f64] = other;
                for_rows(out, |start, z| {
                    for (k, z) in z.iter_mut().enumerate() {
                        let i = start + k;
                        put(z, scale[i] / theta * next(i, older_of(i, other)));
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
