//! Direct solver: faer's sparse Cholesky A = P Lᵀ... L Pᵀ (supernodal or
//! simplicial, chosen by faer from the symbolic structure).
//!
//! * Once per pattern: the lower triangle's CSC structure and a map from each
//!   pair to its slot, the fill-reducing ordering (AMD, or geometric nested
//!   dissection from the positions, [`crate::ordering`]), the symbolic
//!   factorisation, and the buffers (factor values, faer's scratch stack).
//!   Cost: AMD ~O(nnz(A)) in practice, symbolic ~O(nnz(L)).
//! * Each step: the values are written into the kept structure; if they equal
//!   the last factorised ones the factor is reused, else the numeric
//!   factorisation is redone in place (no allocation). Cost O(Σ_j c_j²),
//!   c_j the column counts of L: ~O(N^1.5) in 2D and ~O(N²) in 3D for graphs
//!   of packings (George 1973; Lipton, Rose & Tarjan 1979).
//! * The solve: two triangular solves, O(nnz(L)).

use crate::error::{RestoreError, ThermalError};
use crate::linear::{
    LinearSolver, LinearState, LinearTimings, SolveInfo, SolverCounters, SolverUsed, SparseSystem,
};
use crate::ordering::nested_dissection;
use crate::setup::FillOrdering;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

struct Analysis {
    pattern_id: u64,
    matrix: SparseColMat<usize, f64>,
    diag_slot: Vec<usize>,
    pair_slot: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    values: Vec<f64>,
    factor_valid: bool,
    stack: MemBuffer,
}

/// faer sparse Cholesky with the symbolic factorisation kept per pattern.
pub struct DirectSolver {
    ordering: FillOrdering,
    max_factor_bytes: u64,
    analysis: Option<Analysis>,
    /// After a restore: the pattern and matrix values of the factor held
    /// then, factorised again (uncounted) at the first use of that pattern.
    restored: Option<(u64, Vec<f64>)>,
    counters: SolverCounters,
    timings: LinearTimings,
}

impl DirectSolver {
    pub fn new(ordering: FillOrdering, max_factor_bytes: u64) -> Self {
        DirectSolver {
            ordering,
            max_factor_bytes,
            analysis: None,
            restored: None,
            counters: SolverCounters::default(),
            timings: LinearTimings::default(),
        }
    }

    /// Whether the next solve of `system` can reuse the current factor: same
    /// pattern and the same values as the last numeric factorisation.
    /// Cost O(nnz(A)).
    pub fn factor_reusable(&mut self, system: &SparseSystem<'_>) -> bool {
        if self.resume(system).is_err() {
            return false;
        }
        match self.analysis.as_mut() {
            Some(a) if a.factor_valid && a.pattern_id == system.pattern_id => {
                a.load(system);
                a.values == a.matrix.val()
            }
            _ => false,
        }
    }

    /// After a restore, at the first solve of the restored pattern: the
    /// analysis and the numeric factorisation of the matrix factorised before
    /// the checkpoint, uncounted (the run before the checkpoint counted them).
    fn resume(&mut self, system: &SparseSystem<'_>) -> Result<(), ThermalError> {
        let Some((id, values)) = self.restored.take() else {
            return Ok(());
        };
        if id != system.pattern_id || self.analysis.is_some() {
            return Ok(());
        }
        let counters = self.counters;
        let timings = self.timings;
        self.analyse(system)?;
        self.counters = counters;
        self.timings = timings;
        let Some(a) = self.analysis.as_mut() else {
            return Ok(());
        };
        if values.len() != a.matrix.val().len() {
            return Err(ThermalError::Backend(
                "the restored factor does not fit the pattern".into(),
            ));
        }
        a.matrix.val_mut().copy_from_slice(&values);
        a.factor_valid = a.factorize().is_ok();
        Ok(())
    }

    /// Frees the factor and its structure if they belong to another pattern.
    pub fn release_if_stale(&mut self, pattern_id: u64) {
        if self
            .analysis
            .as_ref()
            .is_some_and(|a| a.pattern_id != pattern_id)
        {
            self.analysis = None;
        }
    }

    fn analyse(&mut self, system: &SparseSystem<'_>) -> Result<(), ThermalError> {
        let start = Instant::now();
        self.analysis = None;
        system.check_pattern()?;
        let n = system.len();
        let (col_ptr, row_idx, diag_slot, pair_slot) = lower_structure(n, system.pairs);
        let nnz = row_idx.len();
        let structure = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let matrix = SparseColMat::new(structure, vec![0.0; nnz]);
        let perm = match (self.ordering, system.positions) {
            (FillOrdering::Amd, _) | (FillOrdering::Auto, None) => None,
            (FillOrdering::NestedDissection | FillOrdering::Auto, Some(x)) => {
                Some(nested_dissection(n, system.pairs, x)?)
            }
            (FillOrdering::NestedDissection, None) => {
                return Err(ThermalError::invalid(
                    "solver.ordering",
                    "nested dissection needs the particle positions",
                ));
            }
        };
        let symbolic = match &perm {
            None => factorize_symbolic_cholesky(
                matrix.symbolic(),
                Side::Lower,
                SymmetricOrdering::Amd,
                CholeskySymbolicParams::default(),
            ),
            Some((fwd, inv)) => factorize_symbolic_cholesky(
                matrix.symbolic(),
                Side::Lower,
                SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n)),
                CholeskySymbolicParams::default(),
            ),
        }
        .map_err(|e| ThermalError::Backend(format!("symbolic Cholesky: {e:?}")))?;
        let len = symbolic.len_val();
        let bytes = (len as u64).saturating_mul(8);
        if bytes > self.max_factor_bytes {
            return Err(ThermalError::FactorTooLarge {
                bytes,
                limit: self.max_factor_bytes,
            });
        }
        let mut factor = Vec::new();
        factor
            .try_reserve_exact(len)
            .map_err(|e| ThermalError::Backend(format!("Cholesky factor of {bytes} bytes: {e}")))?;
        factor.resize(len, 0.0);
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let stack = MemBuffer::try_new(req)
            .map_err(|e| ThermalError::Backend(format!("Cholesky scratch: {e:?}")))?;
        self.analysis = Some(Analysis {
            pattern_id: system.pattern_id,
            matrix,
            diag_slot,
            pair_slot,
            symbolic,
            factor,
            values: vec![0.0; nnz],
            factor_valid: false,
            stack,
        });
        self.counters.symbolic_factorisations += 1;
        self.timings.symbolic = start.elapsed();
        Ok(())
    }
}

impl Analysis {
    /// Writes the system's values into `values`, in the CSC slots.
    /// The numeric factorisation of `matrix` into `factor` (sequential, in
    /// the kept scratch memory). Cost: that of the supernodal LLᵀ.
    fn factorize(&mut self) -> Result<(), LltError> {
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                self.matrix.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.stack),
                Default::default(),
            )
            .map(|_| ())
    }

    fn load(&mut self, system: &SparseSystem<'_>) {
        self.values.fill(0.0);
        for (d, &s) in system.diag.iter().zip(&self.diag_slot) {
            self.values[s] = *d;
        }
        for (o, &s) in system.off.iter().zip(&self.pair_slot) {
            self.values[s] += *o;
        }
    }
}

/// CSC structure of the lower triangle (diagonal first in each column, rows
/// sorted and unique), the slot of each diagonal entry and of each pair.
/// Cost O(pairs log(degree)).
fn lower_structure(
    n: usize,
    pairs: &[[u32; 2]],
) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>) {
    // Counting sort of the pairs by column (the smaller index).
    let mut start = vec![0usize; n + 1];
    for &[a, b] in pairs {
        start[a.min(b) as usize + 1] += 1;
    }
    for c in 0..n {
        start[c + 1] += start[c];
    }
    let mut cursor = start.clone();
    let mut entries = vec![(0u32, 0u32); pairs.len()];
    for (p, &[a, b]) in pairs.iter().enumerate() {
        let c = a.min(b) as usize;
        entries[cursor[c]] = (a.max(b), p as u32);
        cursor[c] += 1;
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(n + pairs.len());
    let mut diag_slot = Vec::with_capacity(n);
    let mut pair_slot = vec![0usize; pairs.len()];
    for c in 0..n {
        col_ptr.push(row_idx.len());
        diag_slot.push(row_idx.len());
        row_idx.push(c);
        let column = &mut entries[start[c]..start[c + 1]];
        column.sort_unstable();
        let mut last = u32::MAX;
        for &(r, p) in column.iter() {
            if r != last {
                row_idx.push(r as usize);
                last = r;
            }
            pair_slot[p as usize] = row_idx.len() - 1;
        }
    }
    col_ptr.push(row_idx.len());
    (col_ptr, row_idx, diag_slot, pair_slot)
}

impl LinearSolver for DirectSolver {
    fn solve(
        &mut self,
        system: &SparseSystem<'_>,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<SolveInfo, ThermalError> {
        let n = system.len();
        let mut info = system.start_solve(b, x, SolverUsed::Direct)?;
        if n == 0 {
            return Ok(info);
        }
        self.resume(system)?;
        if self
            .analysis
            .as_ref()
            .is_none_or(|a| a.pattern_id != system.pattern_id)
        {
            self.analyse(system)?;
            info.symbolic = true;
        }
        let Some(a) = self.analysis.as_mut() else {
            return Err(ThermalError::Backend("no symbolic analysis".into()));
        };
        a.load(system);
        if !a.factor_valid || a.values != a.matrix.val() {
            let start = Instant::now();
            a.matrix.val_mut().copy_from_slice(&a.values);
            a.factor_valid = false;
            match a.factorize() {
                Ok(_) => {}
                Err(LltError::NonPositivePivot { index }) => {
                    return Err(ThermalError::NotPositiveDefinite {
                        pivot: index,
                        size: n,
                    });
                }
            }
            a.factor_valid = true;
            info.numeric = true;
            self.counters.numeric_factorisations += 1;
            self.timings.numeric = start.elapsed();
        }
        let start = Instant::now();
        x.copy_from_slice(b);
        let llt = LltRef::<'_, usize, f64>::new(&a.symbolic, &a.factor);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(x, n, 1),
            Par::Seq,
            MemStack::new(&mut a.stack),
        );
        self.timings.solve = start.elapsed();
        self.counters.direct_solves += 1;
        Ok(info)
    }

    fn save_state(&self) -> LinearState {
        LinearState {
            counters: vec![self.counters],
            factored: self
                .analysis
                .as_ref()
                .filter(|a| a.factor_valid)
                .map(|a| a.matrix.val().to_vec()),
            multigrid: None,
        }
    }

    fn restore_state(&mut self, state: &LinearState, pattern_id: u64) -> Result<(), RestoreError> {
        let [c] = &state.counters[..] else {
            return Err(RestoreError::OtherLinearSolver { solver: "a direct" });
        };
        self.counters = *c;
        self.analysis = None;
        self.restored = state.factored.clone().map(|v| (pattern_id, v));
        Ok(())
    }

    fn counters(&self) -> SolverCounters {
        self.counters
    }

    fn timings(&self) -> LinearTimings {
        self.timings
    }

    /// Entries of the Cholesky factor of the current pattern (0 before the
    /// first analysis); its values take 8 bytes each.
    fn factor_len(&self) -> usize {
        self.analysis.as_ref().map_or(0, |a| a.symbolic.len_val())
    }
}
