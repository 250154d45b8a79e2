//! The CSR structure of the operator and of the Chebyshev matrix Â, built
//! once per pattern; each step refills only the values.

use super::multigrid::Hierarchy;
use super::operator::{CsrRows, Operator, ROW_CHUNK, for_rows, row_chunks};
use super::precondition::{CgPrecond, ChebyshevCoefficients, ScaledMatrix};
use crate::linear::SparseSystem;
use crate::setup::Preconditioner;
use faer::dyn_stack::MemBuffer;
use rayon::prelude::*;
use std::sync::Mutex;

pub(super) struct Structure {
    pub(super) pattern_id: u64,
    pub(super) row_ptr: Vec<usize>,
    pub(super) col: Vec<u32>,
    /// Pair of each off-diagonal entry.
    pub(super) entry_pair: Vec<u32>,
    pub(super) val: Vec<f64>,
    pub(super) inv_diag: Vec<f64>,
    /// Chebyshev and multigrid: Â's off-diagonal entries (f32) and
    /// a_ii^{-½}; Chebyshev only: the coefficients for the current values,
    /// the work vectors.
    pub(super) scaled_val: Vec<f32>,
    pub(super) scale: Vec<f64>,
    pub(super) chebyshev: ChebyshevCoefficients,
    pub(super) work: Mutex<Vec<f64>>,
    pub(super) stack: MemBuffer,
    /// Multigrid only: the hierarchy for the current values.
    pub(super) multigrid: Hierarchy,
}

impl Structure {
    /// Recomputes the multigrid hierarchy for the values last refilled.
    pub(super) fn refresh_multigrid(&mut self, diag: &[f64]) {
        let (fine, hierarchy) = self.fine_and_hierarchy();
        hierarchy.refresh(fine, diag);
    }

    /// Multigrid with a kept hierarchy: only the fine level's diagonal and
    /// smoother follow the values last refilled.
    pub(super) fn refresh_fine_level(&mut self, diag: &[f64]) {
        let (fine, hierarchy) = self.fine_and_hierarchy();
        hierarchy.refresh_fine_level(fine, diag);
    }

    /// The operator's off-diagonal values and the hierarchy, borrowed apart.
    fn fine_and_hierarchy(&mut self) -> (CsrRows<'_, f64>, &mut Hierarchy) {
        let fine = CsrRows {
            row_ptr: &self.row_ptr,
            col: &self.col,
            val: &self.val,
        };
        (fine, &mut self.multigrid)
    }

    pub(super) fn operator<'a>(&'a self, diag: &'a [f64]) -> Operator<'a> {
        Operator {
            off: self.off(&self.val),
            diag,
        }
    }

    /// The off-diagonal `val`ues (of the operator or of Â) on the CSR pattern.
    fn off<'a, V>(&'a self, val: &'a [V]) -> CsrRows<'a, V> {
        CsrRows {
            row_ptr: &self.row_ptr,
            col: &self.col,
            val,
        }
    }

    pub(super) fn precond(&self, kind: Preconditioner) -> CgPrecond<'_> {
        match kind {
            // `Auto` is resolved when the solver is made; not reached.
            Preconditioner::Jacobi | Preconditioner::Auto => CgPrecond::Jacobi {
                inv_diag: &self.inv_diag,
            },
            Preconditioner::Chebyshev { .. } => CgPrecond::Chebyshev {
                matrix: ScaledMatrix {
                    off: self.off(&self.scaled_val),
                    scale: &self.scale,
                },
                coefficients: &self.chebyshev,
                work: &self.work,
            },
            Preconditioner::Multigrid => CgPrecond::Multigrid {
                fine: self.off(&self.val),
                scaled: ScaledMatrix {
                    off: self.off(&self.scaled_val),
                    scale: &self.scale,
                },
                hierarchy: &self.multigrid,
            },
        }
    }

    /// Refills the values from `system` (same pattern), in parallel over
    /// fixed row chunks; for Chebyshev and multigrid also Â. Returns
    /// the Gershgorin radius ρ = max_i Σ_j |a_ij| / a_ii (a max: the same
    /// whatever the chunking).
    pub(super) fn refill(&mut self, system: &SparseSystem<'_>, kind: Preconditioner) -> f64 {
        let with_scaled = matches!(
            kind,
            Preconditioner::Chebyshev { .. } | Preconditioner::Multigrid
        );
        let diag = system.diag;
        let off = system.off;
        for_rows(&mut self.inv_diag, |start, inv| {
            for (k, v) in inv.iter_mut().enumerate() {
                *v = 1.0 / diag[start + k];
            }
        });
        if with_scaled {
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
        let mut scaled_chunks = if with_scaled {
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
                    let row = &mut vals[lo - base..hi - base];
                    let mut sum = 0.0;
                    for (v, &p) in row.iter_mut().zip(&pair[lo..hi]) {
                        *v = off[p as usize];
                        sum += v.abs();
                    }
                    if let Some(sv) = scaled.as_deref_mut() {
                        let (si, entries) = (scale[i], row.iter().zip(&col[lo..hi]));
                        for (s, (&v, &j)) in sv[lo - base..hi - base].iter_mut().zip(entries) {
                            *s = (v * si * scale[j as usize]) as f32;
                        }
                    }
                    worst = worst.max(sum * inv_diag[i]);
                }
                worst
            })
            .reduce(|| 0.0, f64::max)
    }
}
