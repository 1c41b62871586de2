//! Dense-block storage of the ring's block-cyclic-tridiagonal matrices, with a matrix-vector
//! product and a sparse LU specialised to that pattern.
//!
//! The LU eliminates the nodes in order 0, 1, ..., N-1 with the last node as a border: the only
//! fill is one block column (rows k, last column) and one block row (last row, columns k). This
//! symbolic structure is fixed by the pattern, so a new step size needs only the numeric
//! factorisation. Pivoting is within the 3x3 diagonal blocks; across blocks there is none, which
//! is stable for the time stepper's effective matrix K + c0 M + c1 C (its symmetric part is
//! positive definite and dominated by the mass term). Every factorisation is checked by a
//! residual test and rejected if inaccurate, so that the caller can fall back to faer's general
//! sparse LU.

use crate::error::{Error, Result};
use crate::sparse::{BlockCyclic, CscMat, DOF};

type Block = [[f64; DOF]; DOF];

const ZERO: Block = [[0.0; DOF]; DOF];

#[inline]
fn mul_vec(b: &Block, x: &[f64; DOF]) -> [f64; DOF] {
    [
        b[0][0] * x[0] + b[0][1] * x[1] + b[0][2] * x[2],
        b[1][0] * x[0] + b[1][1] * x[1] + b[1][2] * x[2],
        b[2][0] * x[0] + b[2][1] * x[1] + b[2][2] * x[2],
    ]
}

#[inline]
fn mul(a: &Block, b: &Block) -> Block {
    let mut c = ZERO;
    for i in 0..DOF {
        for j in 0..DOF {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

#[inline]
fn sub_assign(a: &mut Block, b: &Block) {
    for i in 0..DOF {
        for j in 0..DOF {
            a[i][j] -= b[i][j];
        }
    }
}

fn max_abs(b: &Block) -> f64 {
    b.iter().flatten().fold(0.0, |m, x| m.max(x.abs()))
}

/// Inverse of a 3x3 block by Gauss-Jordan elimination with partial pivoting; `None` if a pivot
/// is negligible against the block's scale.
fn invert(b: &Block) -> Option<Block> {
    let scale = max_abs(b);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let mut a = *b;
    let mut inv = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for col in 0..DOF {
        let piv = (col..DOF).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(col, piv);
        inv.swap(col, piv);
        let d = 1.0 / a[col][col];
        for j in 0..DOF {
            a[col][j] *= d;
            inv[col][j] *= d;
        }
        for r in 0..DOF {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for j in 0..DOF {
                        a[r][j] -= f * a[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// A block-cyclic-tridiagonal matrix: block row i holds A(i, i-1), A(i, i), A(i, i+1).
#[derive(Clone, Debug)]
pub struct BlockCyclicMat {
    rows: Vec<[Block; 3]>,
}

impl BlockCyclicMat {
    /// Copies a matrix on the ring's pattern into dense blocks.
    pub fn from_csc(layout: &BlockCyclic, a: &CscMat<f64>) -> Self {
        let n = layout.nodes;
        let rows = (0..n)
            .map(|i| {
                let mut blocks = [ZERO; 3];
                for (o, blk) in blocks.iter_mut().enumerate() {
                    let j = (i + n + o - 1) % n;
                    let pos = layout.block(i, j);
                    for r in 0..DOF {
                        for c in 0..DOF {
                            blk[r][c] = a.values[pos[DOF * r + c]];
                        }
                    }
                }
                blocks
            })
            .collect();
        Self { rows }
    }

    pub fn nodes(&self) -> usize {
        self.rows.len()
    }

    /// y += s A x.
    pub fn mul_add_vec(&self, s: f64, x: &[f64], y: &mut [f64]) {
        let (xs, _) = x.as_chunks::<DOF>();
        self.mul_add_with(s, |j| xs[j], y);
    }

    /// y += s A (x + t v), without forming x + t v.
    pub fn mul_add_vec_sum(&self, s: f64, x: &[f64], t: f64, v: &[f64], y: &mut [f64]) {
        let (xs, _) = x.as_chunks::<DOF>();
        let (vs, _) = v.as_chunks::<DOF>();
        assert_eq!(vs.len(), self.rows.len(), "vector length must be 3 N");
        self.mul_add_with(s, |j| std::array::from_fn(|k| xs[j][k] + t * vs[j][k]), y);
    }

    /// y += s A x with node j's part of x given by `x(j)` (called once per node).
    #[inline]
    fn mul_add_with(&self, s: f64, x: impl Fn(usize) -> [f64; DOF], y: &mut [f64]) {
        let n = self.rows.len();
        let (ys, _) = y.as_chunks_mut::<DOF>();
        assert!(ys.len() == n && n >= 2, "vector length must be 3 N");
        let first = x(0);
        let (mut prev, mut cur) = (x(n - 1), first);
        for (i, (row, yi)) in self.rows.iter().zip(ys.iter_mut()).enumerate() {
            let next = if i + 1 < n { x(i + 1) } else { first };
            let (a, b, c) = (mul_vec(&row[0], &prev), mul_vec(&row[1], &cur), mul_vec(&row[2], &next));
            for k in 0..DOF {
                yi[k] += s * (a[k] + b[k] + c[k]);
            }
            (prev, cur) = (cur, next);
        }
    }
}

/// The in-plane part of a block (radial and tangential rows and columns) and its rotation entry.
type Planar = ([[f64; 2]; 2], f64);

/// A block-cyclic-tridiagonal matrix whose blocks couple the in-plane unknowns (u, w) only with
/// each other and the rotation alpha only with itself: the structure of the gyroscopic matrix
/// (75)-(76). Five of each block's nine entries, so its product costs about half a dense one.
#[derive(Clone, Debug)]
pub struct PlanarBlockCyclicMat {
    rows: Vec<[Planar; 3]>,
}

impl PlanarBlockCyclicMat {
    /// The matrix `a`, or `None` if one of its blocks couples in-plane and rotation unknowns.
    pub fn from_blocks(a: &BlockCyclicMat) -> Option<Self> {
        let planar = |b: &Block| -> Option<Planar> {
            (b[0][2] == 0.0 && b[1][2] == 0.0 && b[2][0] == 0.0 && b[2][1] == 0.0)
                .then_some(([[b[0][0], b[0][1]], [b[1][0], b[1][1]]], b[2][2]))
        };
        let rows = a
            .rows
            .iter()
            .map(|r| Some([planar(&r[0])?, planar(&r[1])?, planar(&r[2])?]))
            .collect::<Option<Vec<_>>>()?;
        Some(Self { rows })
    }

    /// y += s A x.
    pub fn mul_add_vec(&self, s: f64, x: &[f64], y: &mut [f64]) {
        let n = self.rows.len();
        let (xs, _) = x.as_chunks::<DOF>();
        let (ys, _) = y.as_chunks_mut::<DOF>();
        assert!(xs.len() == n && ys.len() == n && n >= 2, "vector length must be 3 N");
        let product = |(b, alpha): &Planar, x: &[f64; DOF]| {
            [b[0][0] * x[0] + b[0][1] * x[1], b[1][0] * x[0] + b[1][1] * x[1], alpha * x[2]]
        };
        let (mut prev, mut cur) = (&xs[n - 1], &xs[0]);
        for (i, (row, yi)) in self.rows.iter().zip(ys.iter_mut()).enumerate() {
            let next = &xs[if i + 1 < n { i + 1 } else { 0 }];
            let (a, b, c) = (product(&row[0], prev), product(&row[1], cur), product(&row[2], next));
            for k in 0..DOF {
                yi[k] += s * (a[k] + b[k] + c[k]);
            }
            (prev, cur) = (cur, next);
        }
    }
}

/// LU factors of a block-cyclic-tridiagonal matrix (see the module documentation).
#[derive(Clone, Debug)]
pub struct BlockCyclicLu {
    n: usize,
    /// Inverses of the pivot blocks D'_k.
    dinv: Vec<Block>,
    /// Multipliers of the sub-diagonal, L_k = A(k, k-1) D'_{k-1}^-1 (k = 1..N-2).
    l: Vec<Block>,
    /// Super-diagonal blocks A(k, k+1) (k = 0..N-3).
    c: Vec<Block>,
    /// Border column: rows k = 0..N-2, last column.
    e: Vec<Block>,
    /// Border row multipliers G_k = F_k D'_k^-1 (k = 0..N-2).
    g: Vec<Block>,
}

impl BlockCyclicLu {
    /// Factors `a`; fails on a singular pivot block or an inaccurate factorisation.
    pub fn factor(a: &BlockCyclicMat) -> Result<Self> {
        let n = a.nodes();
        if n < 3 {
            return Err(Error::Linalg("block cyclic LU needs at least 3 nodes".into()));
        }
        let last = n - 1;
        let sub = |k: usize| a.rows[k][0]; // A(k, k-1)
        let diag = |k: usize| a.rows[k][1];
        let sup = |k: usize| a.rows[k][2]; // A(k, k+1)
        let singular = |k: usize| Error::Linalg(format!("block LU: singular pivot block at node {k}"));
        let mut dinv = Vec::with_capacity(n);
        let mut l = vec![ZERO; n];
        let mut c = vec![ZERO; n];
        let mut e = vec![ZERO; n];
        let mut g = vec![ZERO; n];
        // Row 0: D'_0 = A(0,0), border column starts with A(0, N-1), border row with A(N-1, 0).
        let mut d = diag(0);
        e[0] = sub(0);
        let mut f = sup(last); // F_0 = A(N-1, 0)
        let mut d_last = diag(last);
        for k in 0..last {
            let di = invert(&d).ok_or_else(|| singular(k))?;
            // Border row elimination: G_k = F_k D'_k^-1; D'_{N-1} -= G_k E_k.
            g[k] = mul(&f, &di);
            sub_assign(&mut d_last, &mul(&g[k], &e[k]));
            if k + 1 < last {
                // Row k+1: L = A(k+1, k) D'_k^-1; D'_{k+1} = A(k+1,k+1) - L A(k, k+1);
                // E_{k+1} = A(k+1, N-1) - L E_k; F_{k+1} = A(N-1, k+1) - G_k A(k, k+1).
                c[k] = sup(k);
                let lk = mul(&sub(k + 1), &di);
                d = diag(k + 1);
                sub_assign(&mut d, &mul(&lk, &c[k]));
                let mut ek = if k + 1 == last - 1 { sup(k + 1) } else { ZERO };
                sub_assign(&mut ek, &mul(&lk, &e[k]));
                e[k + 1] = ek;
                let mut fk = if k + 1 == last - 1 { sub(last) } else { ZERO };
                sub_assign(&mut fk, &mul(&g[k], &c[k]));
                f = fk;
                l[k + 1] = lk;
            }
            dinv.push(di);
        }
        dinv.push(invert(&d_last).ok_or_else(|| singular(last))?);
        let lu = Self { n, dinv, l, c, e, g };
        lu.check(a)?;
        Ok(lu)
    }

    /// Residual test of the factorisation on a fixed right-hand side.
    fn check(&self, a: &BlockCyclicMat) -> Result<()> {
        let dim = DOF * self.n;
        let b: Vec<f64> = (0..dim).map(|i| 1.0 + 0.5 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let mut x = b.clone();
        self.solve_in_place(&mut x);
        let mut r = b.clone();
        a.mul_add_vec(-1.0, &x, &mut r);
        let res = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // A backward-stable solve leaves a residual of a few eps |A| |x|; allow element growth up
        // to about 1e5 before declaring the unpivoted elimination unfit.
        let a_norm = a.rows.iter().flatten().fold(0.0f64, |m, b| m.max(max_abs(b)));
        let x_norm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let bound = 1e-10 * (3.0 * DOF as f64 * a_norm * x_norm + 1.5);
        if res.is_finite() && res <= bound {
            Ok(())
        } else {
            Err(Error::Linalg(format!("block LU inaccurate (residual {res:.2e}, bound {bound:.2e})")))
        }
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.n;
        let last = n - 1;
        let (xs, _) = x.as_chunks_mut::<DOF>();
        assert_eq!(xs.len(), n, "vector length must be 3 N");
        let (head, tail) = xs.split_at_mut(last);
        let (l, g, c, e, dinv) =
            (&self.l[..last], &self.g[..last], &self.c[..last], &self.e[..last], &self.dinv[..last]);
        let mut y_last = tail[0];
        // Forward: y_k = b_k - L_k y_{k-1}; y_{N-1} = b_{N-1} - sum_k G_k y_k.
        let mut prev = [0.0; DOF];
        for (k, yk) in head.iter_mut().enumerate() {
            if k > 0 {
                let t = mul_vec(&l[k], &prev);
                for i in 0..DOF {
                    yk[i] -= t[i];
                }
            }
            let t = mul_vec(&g[k], yk);
            for i in 0..DOF {
                y_last[i] -= t[i];
            }
            prev = *yk;
        }
        // Backward: x_{N-1} = D'^-1 y_{N-1}; x_k = D'_k^-1 (y_k - A(k,k+1) x_{k+1} - E_k x_{N-1}).
        let x_last = mul_vec(&self.dinv[last], &y_last);
        tail[0] = x_last;
        let mut next = x_last;
        for (k, yk) in head.iter_mut().enumerate().rev() {
            let te = mul_vec(&e[k], &x_last);
            let mut r = [yk[0] - te[0], yk[1] - te[1], yk[2] - te[2]];
            if k + 1 < last {
                let tc = mul_vec(&c[k], &next);
                for i in 0..DOF {
                    r[i] -= tc[i];
                }
            }
            next = mul_vec(&dinv[k], &r);
            *yk = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn block_lu_solves_a_cyclic_system() {
        for nodes in [3usize, 4, 5, 17] {
            let layout = Arc::new(BlockCyclic::new(nodes));
            let mut a = layout.zeros();
            // Non-symmetric, diagonally dominant values on the whole pattern.
            for (k, v) in a.values.iter_mut().enumerate() {
                *v = ((k * 37 % 11) as f64 - 5.0) / 7.0;
            }
            for i in 0..3 * nodes {
                a.add(i, i, 20.0);
            }
            let blocks = BlockCyclicMat::from_csc(&layout, &a);
            let lu = BlockCyclicLu::factor(&blocks).unwrap();
            let x: Vec<f64> = (0..3 * nodes).map(|i| (i as f64 * 0.3).cos()).collect();
            let mut b = vec![0.0; 3 * nodes];
            a.mul_vec(&x, &mut b);
            let mut b2 = vec![0.0; 3 * nodes];
            blocks.mul_add_vec(1.0, &x, &mut b2);
            // Round-off of sums in another order, |b| ~ 50: measured 7.1e-15, solves 5.6e-16.
            assert!(b.iter().zip(&b2).all(|(p, q)| (p - q).abs() < 1e-13), "block matvec = CSC matvec");
            lu.solve_in_place(&mut b);
            for (xi, bi) in x.iter().zip(&b) {
                assert!((xi - bi).abs() < 5e-15, "N = {nodes}: {xi} vs {bi}");
            }
        }
    }

    #[test]
    fn planar_and_summed_products_equal_the_dense_one() {
        let nodes = 7;
        let layout = Arc::new(BlockCyclic::new(nodes));
        let mut a = layout.zeros();
        for i in 0..nodes {
            for o in 0..3 {
                let j = (i + nodes + o - 1) % nodes;
                for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 2)] {
                    a.values[layout.block(i, j)[DOF * r + c]] = ((i * 31 + o * 7 + r * 3 + c) % 13) as f64 - 6.0;
                }
            }
        }
        let dense = BlockCyclicMat::from_csc(&layout, &a);
        let planar = PlanarBlockCyclicMat::from_blocks(&dense).expect("planar structure");
        let x: Vec<f64> = (0..3 * nodes).map(|i| (i as f64 * 0.7).sin()).collect();
        let v: Vec<f64> = (0..3 * nodes).map(|i| (i as f64 * 0.3).cos()).collect();
        let (mut y1, mut y2, mut y3) = (vec![1.0; 3 * nodes], vec![1.0; 3 * nodes], vec![1.0; 3 * nodes]);
        dense.mul_add_vec(-2.0, &x, &mut y1);
        planar.mul_add_vec(-2.0, &x, &mut y2);
        // A few ulp of |y| ~ 50 (measured 0 and 4.4e-16).
        assert!(y1.iter().zip(&y2).all(|(p, q)| (p - q).abs() < 5e-14), "planar product = dense product");
        let sum: Vec<f64> = x.iter().zip(&v).map(|(p, q)| p + 0.5 * q).collect();
        dense.mul_add_vec(1.5, &sum, &mut y1);
        dense.mul_add_vec_sum(1.5, &x, 0.5, &v, &mut y3);
        dense.mul_add_vec(-2.0, &x, &mut y3);
        assert!(y1.iter().zip(&y3).all(|(p, q)| (p - q).abs() < 5e-14), "A (x + t v) without forming it");
        // A block coupling rotation and displacement is not planar.
        a.values[layout.block(3, 4)[DOF * 2]] = 1.0;
        assert!(PlanarBlockCyclicMat::from_blocks(&BlockCyclicMat::from_csc(&layout, &a)).is_none());
    }

    /// Tiny (but regular) diagonal blocks under O(1) couplings: the unpivoted block elimination
    /// grows the Schur complements by 1e12, and the residual check refuses the factorisation
    /// (the ring then falls back to faer's pivoting sparse LU, which solves the system).
    #[test]
    fn an_inaccurate_elimination_is_refused_and_the_pivoting_lu_solves_it() {
        let nodes = 8;
        let layout = Arc::new(BlockCyclic::new(nodes));
        let mut a = layout.zeros();
        for (k, v) in a.values.iter_mut().enumerate() {
            *v = ((k * 37 % 11) as f64 - 5.0) / 7.0 + 0.1;
        }
        for i in 0..nodes {
            let d = layout.block(i, i);
            for r in 0..DOF {
                for c in 0..DOF {
                    a.values[d[DOF * r + c]] = if r == c { 1e-12 } else { 0.0 };
                }
            }
        }
        let blocks = BlockCyclicMat::from_csc(&layout, &a);
        let Err(e) = BlockCyclicLu::factor(&blocks) else { panic!("the growth must be detected") };
        let e = e.to_string();
        assert!(e.contains("block LU inaccurate"), "{e}");
        let x: Vec<f64> = (0..3 * nodes).map(|i| (i as f64 * 0.3).cos()).collect();
        let mut b = vec![0.0; 3 * nodes];
        a.mul_vec(&x, &mut b);
        let mut lu = crate::sparse::SparseLu::new(&a).unwrap();
        lu.solve_in_place(&mut b).unwrap();
        let err = x.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max);
        // Measured 3.3e-16; bound 5e-15.
        assert!(err < 5e-15, "pivoting LU error {err:e}");
    }

    #[test]
    fn singular_blocks_are_reported() {
        let layout = Arc::new(BlockCyclic::new(6));
        let a = layout.zeros();
        let blocks = BlockCyclicMat::from_csc(&layout, &a);
        assert!(BlockCyclicLu::factor(&blocks).is_err());
    }
}
