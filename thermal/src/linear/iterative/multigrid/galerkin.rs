//! The transfer between two levels: tentative prolongator T (one column per
//! aggregate, the constant on it), smoothed prolongator P = (I − ω D⁻¹A) T,
//! restriction R = Pᵀ, and the Galerkin coarse matrix A_c = R A P (Vaněk,
//! Mandel & Brezina 1996, §2–3).
//!
//! Symbolic part (patterns of P, R, Q = A P and A_c), once per set of
//! aggregates: unions of rows in parallel, each O(columns pushed) plus the
//! sort of its distinct ones; R by a sequential counting sort. Numeric part,
//! every solve: rows in parallel over fixed chunks, each row summed in a fixed
//! order (the entries found by binary search in the row's sorted pattern), so
//! the values do not depend on the thread count. Cost O(nnz(A)·nnz row(P) +
//! nnz(R)·nnz row(Q)).

use super::super::operator::{CsrRows, Operator, ROW_CHUNK, row_chunks};
use super::aggregate::NONE;
use rayon::prelude::*;

/// A CSR pattern with sorted columns per row.
#[derive(Debug, Default)]
pub(super) struct Pattern {
    pub(super) row_ptr: Vec<usize>,
    pub(super) col: Vec<u32>,
}

impl Pattern {
    fn row(&self, i: usize) -> &[u32] {
        &self.col[self.row_ptr[i]..self.row_ptr[i + 1]]
    }

    /// Entry index of column `c` in row `i` (present by construction).
    fn find(&self, i: usize, c: u32) -> usize {
        let lo = self.row_ptr[i];
        match self.row(i).binary_search(&c) {
            Ok(k) => lo + k,
            Err(_) => unreachable!("column {c} outside the pattern of row {i}"),
        }
    }

    /// The rows' unions of the columns (< `cols`) `push` gives (sorted,
    /// deduplicated; `skip_diagonal` leaves column i out of row i). Rows in
    /// parallel over fixed chunks, concatenated in order. Duplicates are
    /// dropped through a marker per column (the last row that took it, one
    /// array per rayon task) before the sort, so a row costs O(pushed + u log u)
    /// for u distinct columns: the coarse pattern's rows push ~400 columns for
    /// ~35 distinct ones.
    fn union(
        rows: usize,
        cols: usize,
        skip_diagonal: bool,
        push: impl Fn(usize, &mut Vec<u32>) + Sync,
    ) -> Self {
        let chunks: Vec<(Vec<usize>, Vec<u32>)> = (0..rows.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map_init(
                || (vec![usize::MAX; cols], Vec::new()),
                |(taken_by, buffer), c| {
                    let mut lens = Vec::with_capacity(ROW_CHUNK);
                    let mut col = Vec::new();
                    for i in c * ROW_CHUNK..((c + 1) * ROW_CHUNK).min(rows) {
                        buffer.clear();
                        push(i, buffer);
                        let before = col.len();
                        for &k in buffer.iter() {
                            let seen = &mut taken_by[k as usize];
                            if *seen != i && !(skip_diagonal && k as usize == i) {
                                *seen = i;
                                col.push(k);
                            }
                        }
                        col[before..].sort_unstable();
                        lens.push(col.len() - before);
                    }
                    (lens, col)
                },
            )
            .collect();
        let mut row_ptr = Vec::with_capacity(rows + 1);
        row_ptr.push(0);
        let mut col = Vec::with_capacity(chunks.iter().map(|c| c.1.len()).sum());
        for (lens, cols) in chunks {
            for len in lens {
                row_ptr.push(row_ptr[row_ptr.len() - 1] + len);
            }
            col.extend_from_slice(&cols);
        }
        Pattern { row_ptr, col }
    }

    fn values<'a>(&'a self, val: &'a [f64]) -> CsrRows<'a, f64> {
        CsrRows {
            row_ptr: &self.row_ptr,
            col: &self.col,
            val,
        }
    }
}

/// A coarse level's matrix: off-diagonal entries on a pattern, the diagonal
/// apart (the layout of the fine operator).
#[derive(Debug, Default)]
pub(super) struct CoarseMatrix {
    pub(super) pattern: Pattern,
    pub(super) val: Vec<f64>,
    pub(super) diag: Vec<f64>,
}

impl CoarseMatrix {
    pub(super) fn operator(&self) -> Operator<'_> {
        Operator {
            off: self.pattern.values(&self.val),
            diag: &self.diag,
        }
    }
}

/// Level l → l + 1.
#[derive(Debug, Default)]
pub(super) struct Transfer {
    /// The strong connections the aggregates were built from (one flag per
    /// off-diagonal entry of level l): while they stay the same, so do the
    /// aggregates and every pattern here.
    pub(super) strong: Vec<bool>,
    pub(super) agg: Vec<u32>,
    pub(super) coarse_len: usize,
    pub(super) p: Pattern,
    pub(super) p_val: Vec<f64>,
    pub(super) r: Pattern,
    /// The entry of P each entry of R copies.
    r_src: Vec<u32>,
    pub(super) r_val: Vec<f64>,
    q: Pattern,
    q_val: Vec<f64>,
}

impl Transfer {
    pub(super) fn prolongator(&self) -> CsrRows<'_, f64> {
        self.p.values(&self.p_val)
    }

    pub(super) fn restriction(&self) -> CsrRows<'_, f64> {
        self.r.values(&self.r_val)
    }

    /// Stored entries (P, R, Q), for the memory report.
    pub(super) fn entries(&self) -> usize {
        self.p.col.len() + self.r.col.len() + self.q.col.len()
    }

    /// The patterns for `agg` (with `coarse_len` aggregates) on `op`'s
    /// pattern, and the coarse matrix's pattern.
    pub(super) fn symbolic(
        op: Operator<'_>,
        strong: Vec<bool>,
        agg: Vec<u32>,
        coarse_len: usize,
    ) -> (Self, CoarseMatrix) {
        let off = op.off;
        let n = op.diag.len();
        let p = Pattern::union(n, coarse_len, false, |i, cols| {
            if agg[i] != NONE {
                cols.push(agg[i]);
            }
            let (lo, hi) = (off.row_ptr[i], off.row_ptr[i + 1]);
            for (&k, &s) in off.col[lo..hi].iter().zip(&strong[lo..hi]) {
                if s && agg[k as usize] != NONE {
                    cols.push(agg[k as usize]);
                }
            }
        });
        // R = Pᵀ by a counting sort over the columns (rows of R in
        // increasing fine index).
        let mut r_ptr = vec![0usize; coarse_len + 1];
        for &c in &p.col {
            r_ptr[c as usize + 1] += 1;
        }
        for c in 0..coarse_len {
            r_ptr[c + 1] += r_ptr[c];
        }
        let mut cursor = r_ptr.clone();
        let mut r_col = vec![0u32; p.col.len()];
        let mut r_src = vec![0u32; p.col.len()];
        for i in 0..n {
            for e in p.row_ptr[i]..p.row_ptr[i + 1] {
                let c = p.col[e] as usize;
                r_col[cursor[c]] = i as u32;
                r_src[cursor[c]] = e as u32;
                cursor[c] += 1;
            }
        }
        let r = Pattern {
            row_ptr: r_ptr,
            col: r_col,
        };
        let q = Pattern::union(n, coarse_len, false, |i, cols| {
            cols.extend_from_slice(p.row(i));
            for &k in &off.col[off.row_ptr[i]..off.row_ptr[i + 1]] {
                cols.extend_from_slice(p.row(k as usize));
            }
        });
        let coarse = Pattern::union(coarse_len, coarse_len, true, |c, cols| {
            for &i in r.row(c) {
                cols.extend_from_slice(q.row(i as usize));
            }
        });
        let transfer = Transfer {
            strong,
            agg,
            coarse_len,
            p_val: vec![0.0; p.col.len()],
            r_val: vec![0.0; r.col.len()],
            q_val: vec![0.0; q.col.len()],
            p,
            r,
            r_src,
            q,
        };
        let matrix = CoarseMatrix {
            val: vec![0.0; coarse.col.len()],
            diag: vec![0.0; coarse_len],
            pattern: coarse,
        };
        (transfer, matrix)
    }

    /// P, R, Q and A_c's values for `op`'s current values.
    ///
    /// P is smoothed with the filtered matrix A^F (Vaněk et al. §3: the weak
    /// entries dropped and added to the diagonal, a^F_ii = a_ii + Σ_weak a_ij,
    /// so that A^F 1 = A 1): P = (I − ω D_F⁻¹ A^F) T, ω = (4/3)/β_F, β_F =
    /// 1 + max_i Σ_strong |a_ij| / a^F_ii (Gershgorin). Q = A P and
    /// A_c = R Q use A itself (the Galerkin product).
    pub(super) fn numeric(&mut self, op: Operator<'_>, coarse: &mut CoarseMatrix) {
        let off = op.off;
        let n = op.diag.len();
        let (agg, strong) = (&self.agg, &self.strong);
        let filtered_diag = |i: usize| {
            let (lo, hi) = (off.row_ptr[i], off.row_ptr[i + 1]);
            let mut d = op.diag[i];
            for (&v, &s) in off.val[lo..hi].iter().zip(&strong[lo..hi]) {
                if !s {
                    d += v;
                }
            }
            if d > 0.0 { d } else { op.diag[i] }
        };
        let radius = (0..n.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut worst = 0.0f64;
                for i in c * ROW_CHUNK..((c + 1) * ROW_CHUNK).min(n) {
                    let s: f64 = (off.row_ptr[i]..off.row_ptr[i + 1])
                        .filter(|&e| strong[e])
                        .map(|e| off.val[e].abs())
                        .sum();
                    worst = worst.max(s / filtered_diag(i));
                }
                worst
            })
            .reduce(|| 0.0, f64::max);
        let omega = 4.0 / 3.0 / (1.0 + radius);
        let nc = self.coarse_len;
        // P_iJ = (1 − ω)[agg_i = J] − ω/a^F_ii Σ_{k ≠ i strong, agg_k = J} a_ik.
        let p = &self.p;
        row_chunks(&mut self.p_val, &p.row_ptr)
            .into_par_iter()
            .enumerate()
            .for_each(|(c, vals)| {
                let first = c * ROW_CHUNK;
                let base = p.row_ptr[first];
                for i in first..(first + ROW_CHUNK).min(n) {
                    vals[p.row_ptr[i] - base..p.row_ptr[i + 1] - base].fill(0.0);
                    if agg[i] != NONE {
                        vals[p.find(i, agg[i]) - base] += 1.0 - omega;
                    }
                    let scale = omega / filtered_diag(i);
                    let (lo, hi) = (off.row_ptr[i], off.row_ptr[i + 1]);
                    let row = off.col[lo..hi].iter().zip(&off.val[lo..hi]);
                    for ((&k, &v), &s) in row.zip(&strong[lo..hi]) {
                        if s && agg[k as usize] != NONE {
                            vals[p.find(i, agg[k as usize]) - base] -= scale * v;
                        }
                    }
                }
            });
        let (p_val, r_src) = (&self.p_val, &self.r_src);
        self.r_val
            .par_chunks_mut(ROW_CHUNK)
            .zip(r_src.par_chunks(ROW_CHUNK))
            .for_each(|(vals, src)| {
                for (v, &s) in vals.iter_mut().zip(src) {
                    *v = p_val[s as usize];
                }
            });
        // Q = A P, row by row: a_ii P_i + Σ_k a_ik P_k; `pos` maps a column
        // to its entry in the current row (one map per rayon task).
        let q = &self.q;
        let pr = self.p.values(&self.p_val);
        row_chunks(&mut self.q_val, &q.row_ptr)
            .into_par_iter()
            .enumerate()
            .for_each_init(
                || vec![0usize; nc],
                |pos, (c, vals)| {
                    let first = c * ROW_CHUNK;
                    let base = q.row_ptr[first];
                    for i in first..(first + ROW_CHUNK).min(n) {
                        let (lo, hi) = (q.row_ptr[i], q.row_ptr[i + 1]);
                        for e in lo..hi {
                            pos[q.col[e] as usize] = e - base;
                        }
                        vals[lo - base..hi - base].fill(0.0);
                        let mut add_row = |k: usize, a: f64| {
                            for e in pr.row_ptr[k]..pr.row_ptr[k + 1] {
                                vals[pos[pr.col[e] as usize]] += a * pr.val[e];
                            }
                        };
                        add_row(i, op.diag[i]);
                        for e in off.row_ptr[i]..off.row_ptr[i + 1] {
                            add_row(off.col[e] as usize, off.val[e]);
                        }
                    }
                },
            );
        // A_c = R Q, row by row; the diagonal apart.
        let rr = self.r.values(&self.r_val);
        let qr = self.q.values(&self.q_val);
        let cp = &coarse.pattern;
        row_chunks(&mut coarse.val, &cp.row_ptr)
            .into_par_iter()
            .zip(coarse.diag.par_chunks_mut(ROW_CHUNK))
            .enumerate()
            .for_each_init(
                || vec![0usize; nc],
                |pos, (c, (vals, diag))| {
                    let first = c * ROW_CHUNK;
                    let base = cp.row_ptr[first];
                    for j in first..(first + ROW_CHUNK).min(nc) {
                        let (lo, hi) = (cp.row_ptr[j], cp.row_ptr[j + 1]);
                        for e in lo..hi {
                            pos[cp.col[e] as usize] = e - base;
                        }
                        vals[lo - base..hi - base].fill(0.0);
                        let mut d = 0.0;
                        for e in rr.row_ptr[j]..rr.row_ptr[j + 1] {
                            let (i, rv) = (rr.col[e] as usize, rr.val[e]);
                            for f in qr.row_ptr[i]..qr.row_ptr[i + 1] {
                                let col = qr.col[f] as usize;
                                if col == j {
                                    d += rv * qr.val[f];
                                } else {
                                    vals[pos[col]] += rv * qr.val[f];
                                }
                            }
                        }
                        diag[j - first] = d;
                    }
                },
            );
    }
}
