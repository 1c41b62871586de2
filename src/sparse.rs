//! Sparse matrices with a pattern computed once, and a sparse LU whose symbolic analysis is
//! reused (faer).
//!
//! The ring's matrices (M, C, K and every combination K + a M + b C) share one
//! [`Pattern`]: block-tridiagonal and cyclic with 3x3 blocks, one block row per node.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::traits::ComplexField;
use faer::{MatMut, Par};

use crate::error::{Error, Result};

/// Degrees of freedom per node: u (radial), w (tangential), alpha (section rotation).
pub const DOF: usize = 3;

/// A compressed-sparse-column pattern (sorted row indices).
#[derive(Debug)]
pub struct Pattern {
    symbolic: SymbolicSparseColMat<usize>,
}

impl Pattern {
    /// A pattern from the (unsorted, possibly repeated) list of non-zero positions.
    pub fn from_entries(n: usize, entries: &[(usize, usize)]) -> Self {
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, j) in entries {
            assert!(i < n && j < n, "entry ({i}, {j}) outside a {n}x{n} pattern");
            cols[j].push(i);
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for mut c in cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(&c);
            col_ptr.push(row_idx.len());
        }
        Self { symbolic: SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx) }
    }

    /// Block-tridiagonal cyclic pattern: node i couples to nodes i-1, i, i+1 (mod `nodes`).
    pub fn block_cyclic_tridiagonal(nodes: usize) -> Self {
        assert!(nodes >= 3, "a cyclic tridiagonal pattern needs three nodes");
        let mut entries = Vec::with_capacity(nodes * 3 * DOF * DOF);
        for bi in 0..nodes {
            for bj in [(bi + nodes - 1) % nodes, bi, (bi + 1) % nodes] {
                for r in 0..DOF {
                    for c in 0..DOF {
                        entries.push((DOF * bi + r, DOF * bj + c));
                    }
                }
            }
        }
        Self::from_entries(nodes * DOF, &entries)
    }

    pub fn dim(&self) -> usize {
        self.symbolic.nrows()
    }

    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    pub fn col_ptr(&self) -> &[usize] {
        self.symbolic.col_ptr()
    }

    pub fn row_idx(&self) -> &[usize] {
        self.symbolic.row_idx()
    }

    /// The position of entry (i, j) in the values array, if it is in the pattern.
    pub fn find(&self, i: usize, j: usize) -> Option<usize> {
        let (lo, hi) = (self.col_ptr()[j], self.col_ptr()[j + 1]);
        self.row_idx()[lo..hi].binary_search(&i).ok().map(|k| lo + k)
    }

    /// The pattern restricted to the rows and columns in `keep` (sorted, unique), and for each
    /// kept entry its position in this pattern's values.
    pub fn restrict(&self, keep: &[usize]) -> (Arc<Pattern>, Vec<usize>) {
        let n = self.dim();
        let mut new_index = vec![usize::MAX; n];
        for (k, &i) in keep.iter().enumerate() {
            new_index[i] = k;
        }
        let mut entries = Vec::new();
        let mut source = Vec::new();
        for (jn, &j) in keep.iter().enumerate() {
            for p in self.col_ptr()[j]..self.col_ptr()[j + 1] {
                let i = self.row_idx()[p];
                if new_index[i] != usize::MAX {
                    entries.push((new_index[i], jn));
                    source.push(p);
                }
            }
        }
        // Entries were produced column by column in increasing row order, so their positions in
        // the new pattern are 0, 1, 2, ... in the same order.
        let pattern = Pattern::from_entries(keep.len(), &entries);
        debug_assert_eq!(pattern.nnz(), source.len());
        (Arc::new(pattern), source)
    }
}

/// The block layout of the ring's matrices: 3x3 blocks, node i coupled to i-1, i, i+1 (mod N),
/// with the value positions of every block computed once.
#[derive(Debug)]
pub struct BlockCyclic {
    pub nodes: usize,
    pub pattern: Arc<Pattern>,
    /// `pos[i][o][3 r + c]`: position of entry (3 i + r, 3 j + c) for j = i - 1, i, i + 1 (o = 0, 1, 2).
    pos: Vec<[[usize; DOF * DOF]; 3]>,
}

impl BlockCyclic {
    pub fn new(nodes: usize) -> Self {
        let pattern = Arc::new(Pattern::block_cyclic_tridiagonal(nodes));
        let pos = (0..nodes)
            .map(|i| {
                let mut blocks = [[0; DOF * DOF]; 3];
                for (o, b) in blocks.iter_mut().enumerate() {
                    let j = (i + nodes + o - 1) % nodes;
                    for r in 0..DOF {
                        for c in 0..DOF {
                            b[DOF * r + c] = pattern.find(DOF * i + r, DOF * j + c).expect("block in pattern");
                        }
                    }
                }
                blocks
            })
            .collect();
        Self { nodes, pattern, pos }
    }

    pub fn dim(&self) -> usize {
        self.nodes * DOF
    }

    /// Value positions of block (i, j); j must be i - 1, i or i + 1 (mod N).
    #[inline]
    pub fn block(&self, i: usize, j: usize) -> &[usize; DOF * DOF] {
        let n = self.nodes;
        let o = if j == i {
            1
        } else if j == (i + 1) % n {
            2
        } else if j == (i + n - 1) % n {
            0
        } else {
            panic!("block ({i}, {j}) is not in the cyclic tridiagonal pattern")
        };
        &self.pos[i][o]
    }

    pub fn zeros(&self) -> CscMat<f64> {
        CscMat::zeros(self.pattern.clone())
    }
}

/// A square sparse matrix on a shared pattern.
#[derive(Clone, Debug)]
pub struct CscMat<T> {
    pub pattern: Arc<Pattern>,
    pub values: Vec<T>,
}

impl<T: Copy + Default> CscMat<T> {
    pub fn zeros(pattern: Arc<Pattern>) -> Self {
        let nnz = pattern.nnz();
        Self { pattern, values: vec![T::default(); nnz] }
    }

    pub fn dim(&self) -> usize {
        self.pattern.dim()
    }

    /// Entry (i, j), zero outside the pattern.
    pub fn get(&self, i: usize, j: usize) -> T {
        self.pattern.find(i, j).map_or(T::default(), |p| self.values[p])
    }

    pub fn as_faer(&self) -> SparseColMatRef<'_, usize, T> {
        SparseColMatRef::new(self.pattern.symbolic.as_ref(), &self.values)
    }

    /// The matrix restricted to the rows and columns in `keep`.
    pub fn restrict(&self, keep: &[usize]) -> Self {
        let (pattern, source) = self.pattern.restrict(keep);
        Self { pattern, values: source.iter().map(|&p| self.values[p]).collect() }
    }
}

impl CscMat<f64> {
    /// Adds `v` at (i, j); the entry must be in the pattern.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let p = self.pattern.find(i, j).unwrap_or_else(|| panic!("entry ({i}, {j}) not in the pattern"));
        self.values[p] += v;
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        self.mul_add_vec(1.0, x, y);
    }

    /// y += s A x.
    pub fn mul_add_vec(&self, s: f64, x: &[f64], y: &mut [f64]) {
        let (cp, ri) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for (j, &xj) in x.iter().enumerate() {
            let sx = s * xj;
            for p in cp[j]..cp[j + 1] {
                y[ri[p]] += self.values[p] * sx;
            }
        }
    }

    /// The dense copy (tests and small problems only).
    pub fn to_dense(&self) -> faer::Mat<f64> {
        let n = self.dim();
        let mut d = faer::Mat::zeros(n, n);
        let (cp, ri) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                d[(ri[p], j)] += self.values[p];
            }
        }
        d
    }

    /// sum_k s_k A_k, all on this matrix's pattern.
    pub fn linear_combination(terms: &[(f64, &CscMat<f64>)]) -> Self {
        let first = terms.first().expect("at least one term").1;
        let mut out = CscMat::zeros(first.pattern.clone());
        for &(s, m) in terms {
            assert!(Arc::ptr_eq(&m.pattern, &out.pattern), "matrices must share one pattern");
            for (o, v) in out.values.iter_mut().zip(&m.values) {
                *o += s * v;
            }
        }
        out
    }
}

/// A sparse LU factorisation (faer) whose symbolic analysis (column ordering, elimination
/// structure) is computed once per pattern and reused by every numeric factorisation.
pub struct SparseLu<T: ComplexField> {
    symbolic: Arc<SymbolicLu<usize>>,
    pattern: Arc<Pattern>,
    numeric: NumericLu<usize, T>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
}

/// The symbolic analysis of a pattern, shared by all factorisations on it.
pub fn symbolic_lu(pattern: &Pattern) -> Result<Arc<SymbolicLu<usize>>> {
    factorize_symbolic_lu(pattern.symbolic.as_ref(), Default::default())
        .map(Arc::new)
        .map_err(|e| Error::Linalg(format!("symbolic LU analysis: {e:?}")))
}

impl<T: ComplexField + Copy + Default> SparseLu<T> {
    /// Factors `a` with a fresh symbolic analysis.
    pub fn new(a: &CscMat<T>) -> Result<Self> {
        let symbolic = symbolic_lu(&a.pattern)?;
        Self::with_symbolic(symbolic, a)
    }

    /// Factors `a`, reusing `symbolic` (computed on `a`'s pattern).
    pub fn with_symbolic(symbolic: Arc<SymbolicLu<usize>>, a: &CscMat<T>) -> Result<Self> {
        let par = Par::Seq;
        let factor_mem = MemBuffer::new(symbolic.factorize_numeric_lu_scratch::<T>(par, Default::default()));
        let solve_mem = MemBuffer::new(symbolic.solve_in_place_scratch::<T>(1, par));
        let mut lu = Self { symbolic, pattern: a.pattern.clone(), numeric: NumericLu::new(), factor_mem, solve_mem };
        lu.refactor(a)?;
        Ok(lu)
    }

    /// A new numeric factorisation of `a` (same pattern), keeping the symbolic analysis.
    ///
    /// Fails (never panics) on a structurally or numerically singular matrix or non-finite
    /// entries.
    pub fn refactor(&mut self, a: &CscMat<T>) -> Result<()> {
        if !Arc::ptr_eq(&a.pattern, &self.pattern) && a.pattern.nnz() != self.pattern.nnz() {
            return Err(Error::Linalg("matrix pattern differs from the factorised one".into()));
        }
        if a.values.iter().any(|v| !is_finite(v)) {
            return Err(Error::Linalg("matrix has non-finite entries".into()));
        }
        let symbolic = &self.symbolic;
        let numeric = &mut self.numeric;
        let mem = &mut self.factor_mem;
        // faer's simplicial LU may panic on an exact zero pivot: turn that into an error here so
        // that no panic travels further (the FMU boundary must never see one).
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            symbolic
                .factorize_numeric_lu(numeric, a.as_faer(), Par::Seq, MemStack::new(mem), Default::default())
                .map(|_| ())
        }));
        match result {
            Ok(Ok(())) => {
                // An exact zero pivot does not always stop faer: it divides by it. A probe solve
                // exposes the resulting infinities now rather than in the caller's first solve.
                let mut probe: Vec<T> = (0..a.dim()).map(|i| from_f64::<T>(1.0 + 0.25 * (i % 7) as f64)).collect();
                self.solve_in_place(&mut probe)
                    .map_err(|_| Error::Linalg("LU factorisation: zero pivot (singular matrix)".into()))
            }
            Ok(Err(e)) => Err(Error::Linalg(format!("LU factorisation: {e:?}"))),
            Err(_) => Err(Error::Linalg("LU factorisation hit a zero pivot (singular matrix)".into())),
        }
    }

    /// Solves A x = b in place (`rhs` holds b on entry and x on exit).
    pub fn solve_in_place(&mut self, rhs: &mut [T]) -> Result<()> {
        let n = rhs.len();
        let lu = faer::sparse::linalg::lu::LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        lu.solve_in_place_with_conj(faer::Conj::No, mat, Par::Seq, MemStack::new(&mut self.solve_mem));
        if rhs.iter().all(is_finite) {
            Ok(())
        } else {
            Err(Error::Linalg("solution is not finite (matrix numerically singular)".into()))
        }
    }
}

fn from_f64<T: ComplexField>(x: f64) -> T {
    T::from_f64_impl(x)
}

fn is_finite<T: ComplexField>(v: &T) -> bool {
    faer::traits::math_utils::is_finite(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_pattern_and_lu_solve() {
        let n = 10;
        let p = Arc::new(Pattern::block_cyclic_tridiagonal(n));
        assert_eq!(p.nnz(), n * 27);
        let mut a = CscMat::<f64>::zeros(p.clone());
        // A diagonally dominant cyclic matrix.
        let dim = p.dim();
        for i in 0..dim {
            a.add(i, i, 10.0 + i as f64);
            let j = (i + DOF) % dim;
            a.add(i, j, -1.0);
            a.add(j, i, -2.0);
        }
        let x: Vec<f64> = (0..dim).map(|i| (i as f64).sin()).collect();
        let mut b = vec![0.0; dim];
        a.mul_vec(&x, &mut b);
        let mut lu = SparseLu::new(&a).unwrap();
        lu.solve_in_place(&mut b).unwrap();
        for (xi, bi) in x.iter().zip(&b) {
            // Well conditioned: a few ulp (measured 2.2e-16).
            assert!((xi - bi).abs() < 2e-15);
        }
        // Refactoring a scaled copy reuses the symbolic analysis.
        let a2 = CscMat::linear_combination(&[(2.0, &a)]);
        lu.refactor(&a2).unwrap();
        a2.mul_vec(&x, &mut b);
        lu.solve_in_place(&mut b).unwrap();
        assert!(x.iter().zip(&b).all(|(x, b)| (x - b).abs() < 2e-15));
    }

    #[test]
    fn singular_matrix_is_an_error_not_a_panic() {
        let p = Arc::new(Pattern::block_cyclic_tridiagonal(4));
        let a = CscMat::<f64>::zeros(p);
        assert!(matches!(SparseLu::new(&a), Err(Error::Linalg(_))));
    }

    #[test]
    fn restriction_keeps_entries() {
        let p = Arc::new(Pattern::block_cyclic_tridiagonal(5));
        let mut a = CscMat::<f64>::zeros(p.clone());
        for (k, v) in a.values.iter_mut().enumerate() {
            *v = k as f64 + 1.0;
        }
        let keep: Vec<usize> = (2..15).collect();
        let r = a.restrict(&keep);
        for (ni, &i) in keep.iter().enumerate() {
            for (nj, &j) in keep.iter().enumerate() {
                assert_eq!(r.get(ni, nj), a.get(i, j));
            }
        }
    }
}
