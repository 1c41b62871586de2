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
//!
//! The products and the solve keep each block by columns, padded to four lanes: with AVX2 and
//! FMA (chosen when the process runs) a block-vector product is three fused multiply-adds of
//! 256-bit columns (`mod v3`); elsewhere the scalar kernels do the same operations. The SIMD
//! solve also keeps two-node products of the recurrences' blocks (P_k, Q_k), so that each pass
//! runs as two interleaved chains of half the length (the scalar solve steps node by node).

use crate::error::{Error, Result};
use crate::sparse::{BlockCyclic, CscMat, DOF};

type Block = [[f64; DOF]; DOF];

const ZERO: Block = [[0.0; DOF]; DOF];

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

/// A 3x3 block by columns, each padded to four lanes (the fourth zero): one 256-bit register per
/// column, so that a block-vector product is three fused multiply-adds of whole columns.
type Columns = [[f64; 4]; DOF];

fn columns(b: &Block) -> Columns {
    std::array::from_fn(|c| [b[0][c], b[1][c], b[2][c], 0.0])
}

/// The block of a block by columns.
fn block(c: &Columns) -> Block {
    std::array::from_fn(|r| std::array::from_fn(|k| c[k][r]))
}

/// b x for a block by columns, row by row (b_r0 x_0 + b_r1 x_1 + b_r2 x_2).
#[inline]
fn mul_vec_columns(b: &Columns, x: &[f64; DOF]) -> [f64; DOF] {
    std::array::from_fn(|r| b[0][r] * x[0] + b[1][r] * x[1] + b[2][r] * x[2])
}

/// A block-cyclic-tridiagonal matrix: block row i holds A(i, i-1), A(i, i), A(i, i+1).
#[derive(Clone, Debug)]
pub struct BlockCyclicMat {
    /// The blocks by columns.
    cols: Vec<[Columns; 3]>,
}

impl BlockCyclicMat {
    /// Copies a matrix on the ring's pattern into dense blocks.
    pub fn from_csc(layout: &BlockCyclic, a: &CscMat<f64>) -> Self {
        let n = layout.nodes;
        let cols = (0..n)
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
                blocks.each_ref().map(columns)
            })
            .collect();
        Self { cols }
    }

    pub fn nodes(&self) -> usize {
        self.cols.len()
    }

    /// y += s A x.
    pub fn mul_add_vec(&self, s: f64, x: &[f64], y: &mut [f64]) {
        self.check_lengths(x, y);
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = crate::simd::avx2_fma() {
            return v3::mul_add(simd, s, self, x, None, y);
        }
        let (xs, _) = x.as_chunks::<DOF>();
        self.mul_add_scalar(s, y, |i, o, j| mul_vec_columns(&self.cols[i][o], &xs[j]));
    }

    /// y += s (A x + B v), in one pass over the rows (the internal forces K u + C v).
    pub fn mul_add_pair(s: f64, a: &Self, x: &[f64], b: &Self, v: &[f64], y: &mut [f64]) {
        a.check_lengths(x, y);
        b.check_lengths(v, y);
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = crate::simd::avx2_fma() {
            return v3::mul_add(simd, s, a, x, Some((b, v)), y);
        }
        Self::mul_add_pair_scalar(s, a, x, b, v, y);
    }

    /// [`BlockCyclicMat::mul_add_pair`] without SIMD (the fallback on other processors).
    pub(crate) fn mul_add_pair_scalar(s: f64, a: &Self, x: &[f64], b: &Self, v: &[f64], y: &mut [f64]) {
        a.check_lengths(x, y);
        b.check_lengths(v, y);
        let ((xs, _), (vs, _)) = (x.as_chunks::<DOF>(), v.as_chunks::<DOF>());
        a.mul_add_scalar(s, y, |i, o, j| {
            let (p, q) = (mul_vec_columns(&a.cols[i][o], &xs[j]), mul_vec_columns(&b.cols[i][o], &vs[j]));
            [p[0] + q[0], p[1] + q[1], p[2] + q[2]]
        });
    }

    fn check_lengths(&self, x: &[f64], y: &[f64]) {
        let n = self.cols.len();
        assert!(x.len() == DOF * n && y.len() == DOF * n && n >= 2, "vector length must be 3 N");
    }

    /// y += s sum_o p(i, o, j), the products of row i's block o with node j's part of the
    /// vectors (j = i - 1, i, i + 1 cyclically).
    #[inline]
    fn mul_add_scalar(&self, s: f64, y: &mut [f64], p: impl Fn(usize, usize, usize) -> [f64; DOF]) {
        let n = self.cols.len();
        let (ys, _) = y.as_chunks_mut::<DOF>();
        for (i, yi) in ys.iter_mut().enumerate() {
            let (prev, next) = (if i == 0 { n - 1 } else { i - 1 }, if i + 1 < n { i + 1 } else { 0 });
            let (a, b, c) = (p(i, 0, prev), p(i, 1, i), p(i, 2, next));
            for k in 0..DOF {
                yi[k] += s * (a[k] + b[k] + c[k]);
            }
        }
    }
}

/// The factors of one node k < N - 1 (see [`BlockCyclicLu`]), by columns.
#[derive(Clone, Debug)]
struct NodeFactors {
    /// The multiplier of the sub-diagonal, L_k = A(k, k-1) D'_{k-1}^-1 (zero for k = 0).
    l: Columns,
    /// The border row's multiplier G_k = F_k D'_k^-1.
    g: Columns,
    /// The border column scaled by the pivot, D'_k^-1 E_k (E_k: row k, last column).
    de: Columns,
    /// The super-diagonal block scaled by the pivot, D'_k^-1 A(k, k+1) (zero for k = N - 2,
    /// whose is in E).
    dc: Columns,
    /// The inverse of the pivot block D'_k.
    dinv: Columns,
    /// Two forward steps in one, P_k = L_k L_{k-1} (zero for k < 2): y_k = b_k - L_k b_{k-1} +
    /// P_k y_{k-2}, for the SIMD solve's two interleaved chains (the scalar solve steps node by
    /// node).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    p: Columns,
    /// Two backward steps in one, Q_k = (D'^-1 A(k,k+1)) (D'^-1 A(k+1,k+2)) (zero for k > N - 4).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    q: Columns,
}

/// LU factors of a block-cyclic-tridiagonal matrix (see the module documentation).
#[derive(Clone, Debug)]
pub struct BlockCyclicLu {
    n: usize,
    /// Nodes 0..N-2.
    nodes: Vec<NodeFactors>,
    /// The inverse of the last pivot block D'_{N-1}.
    dinv_last: Columns,
}

impl BlockCyclicLu {
    /// Factors `a`; fails on a singular pivot block or an inaccurate factorisation.
    pub fn factor(a: &BlockCyclicMat) -> Result<Self> {
        let n = a.nodes();
        if n < 3 {
            return Err(Error::Linalg("block cyclic LU needs at least 3 nodes".into()));
        }
        let last = n - 1;
        let sub = |k: usize| block(&a.cols[k][0]); // A(k, k-1)
        let diag = |k: usize| block(&a.cols[k][1]);
        let sup = |k: usize| block(&a.cols[k][2]); // A(k, k+1)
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
        let dc: Vec<Block> = (0..last).map(|k| mul(&dinv[k], &c[k])).collect();
        let nodes = (0..last)
            .map(|k| NodeFactors {
                l: columns(&l[k]),
                g: columns(&g[k]),
                de: columns(&mul(&dinv[k], &e[k])),
                dc: columns(&dc[k]),
                dinv: columns(&dinv[k]),
                p: columns(&if k >= 2 { mul(&l[k], &l[k - 1]) } else { ZERO }),
                q: columns(&if k + 1 < last { mul(&dc[k], &dc[k + 1]) } else { ZERO }),
            })
            .collect();
        let lu = Self { n, nodes, dinv_last: columns(&dinv[last]) };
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
        let a_norm = a.cols.iter().flatten().flatten().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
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
        assert_eq!(x.len(), DOF * self.n, "vector length must be 3 N");
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = crate::simd::avx2_fma() {
            return v3::solve(simd, self, x);
        }
        self.solve_in_place_scalar(x);
    }

    /// [`BlockCyclicLu::solve_in_place`] without SIMD (the fallback on other processors).
    pub(crate) fn solve_in_place_scalar(&self, x: &mut [f64]) {
        let last = self.n - 1;
        let (xs, _) = x.as_chunks_mut::<DOF>();
        assert_eq!(xs.len(), self.n, "vector length must be 3 N");
        let (head, tail) = xs.split_at_mut(last);
        let mut y_last = tail[0];
        // Forward: y_k = b_k - L_k y_{k-1}; y_{N-1} = b_{N-1} - sum_k G_k y_k; z_k = D'_k^-1 y_k
        // into x_k.
        let mut prev = [0.0; DOF];
        for (k, (xk, f)) in head.iter_mut().zip(&self.nodes).enumerate() {
            let mut y = *xk;
            if k > 0 {
                let t = mul_vec_columns(&f.l, &prev);
                for i in 0..DOF {
                    y[i] -= t[i];
                }
            }
            let t = mul_vec_columns(&f.g, &y);
            for i in 0..DOF {
                y_last[i] -= t[i];
            }
            *xk = mul_vec_columns(&f.dinv, &y);
            prev = y;
        }
        // Backward: x_{N-1} = D'^-1 y_{N-1}; x_k = z_k - (D'^-1 A(k,k+1)) x_{k+1} - (D'^-1 E_k) x_{N-1}.
        let x_last = mul_vec_columns(&self.dinv_last, &y_last);
        tail[0] = x_last;
        let mut next = x_last;
        for (k, (xk, f)) in head.iter_mut().zip(&self.nodes).enumerate().rev() {
            let te = mul_vec_columns(&f.de, &x_last);
            let mut r = [xk[0] - te[0], xk[1] - te[1], xk[2] - te[2]];
            if k + 1 < last {
                let tc = mul_vec_columns(&f.dc, &next);
                for i in 0..DOF {
                    r[i] -= tc[i];
                }
            }
            *xk = r;
            next = r;
        }
    }
}

/// The products and the solve with AVX2 and FMA (x86-64-v3, detected at run time by pulp): a
/// block's column is one 256-bit register, a block-vector product three fused multiply-adds.
/// The same operations as the scalar code in another rounding (one per fused multiply-add).
#[cfg(target_arch = "x86_64")]
mod v3 {
    use super::{BlockCyclicLu, BlockCyclicMat, Columns, DOF};
    use pulp::{Simd, f64x4, x86::V3};

    #[inline(always)]
    fn load3(x: &[f64; DOF]) -> f64x4 {
        f64x4(x[0], x[1], x[2], 0.0)
    }

    #[inline(always)]
    fn store3(v: f64x4, x: &mut [f64; DOF]) {
        *x = [v.0, v.1, v.2];
    }

    #[inline(always)]
    fn column(c: &[f64; 4]) -> f64x4 {
        pulp::bytemuck::cast(*c)
    }

    /// A vector's three entries, each broadcast to a register (the operands of a block-vector
    /// product).
    type Lanes = [f64x4; DOF];

    #[inline(always)]
    fn lanes(simd: V3, x: f64x4) -> Lanes {
        [simd.splat_f64x4(x.0), simd.splat_f64x4(x.1), simd.splat_f64x4(x.2)]
    }

    /// The lanes of a vector in memory (broadcast loads, no shuffles).
    #[inline(always)]
    fn lanes_of(simd: V3, x: &[f64; DOF]) -> Lanes {
        [simd.splat_f64x4(x[0]), simd.splat_f64x4(x[1]), simd.splat_f64x4(x[2])]
    }

    /// acc + b x, x by lanes.
    #[inline(always)]
    fn add_mul_lanes(simd: V3, b: &Columns, x: &Lanes, acc: f64x4) -> f64x4 {
        let acc = simd.mul_add_f64x4(column(&b[0]), x[0], acc);
        let acc = simd.mul_add_f64x4(column(&b[1]), x[1], acc);
        simd.mul_add_f64x4(column(&b[2]), x[2], acc)
    }

    /// acc - b x, x by lanes.
    #[inline(always)]
    fn mul_sub_lanes(simd: V3, b: &Columns, x: &Lanes, acc: f64x4) -> f64x4 {
        let acc = simd.negate_mul_add_f64x4(column(&b[0]), x[0], acc);
        let acc = simd.negate_mul_add_f64x4(column(&b[1]), x[1], acc);
        simd.negate_mul_add_f64x4(column(&b[2]), x[2], acc)
    }

    /// b x, x by lanes.
    #[inline(always)]
    fn mul_lanes(simd: V3, b: &Columns, x: &Lanes) -> f64x4 {
        let p = simd.mul_f64s(column(&b[0]), x[0]);
        let p = simd.mul_add_f64x4(column(&b[1]), x[1], p);
        simd.mul_add_f64x4(column(&b[2]), x[2], p)
    }

    /// acc + b x, x given by its three entries.
    #[inline(always)]
    fn mul_acc(simd: V3, b: &Columns, x: [f64; DOF], acc: f64x4) -> f64x4 {
        add_mul_lanes(simd, b, &lanes_of(simd, &x), acc)
    }

    /// b x.
    #[inline(always)]
    fn mul(simd: V3, b: &Columns, x: f64x4) -> f64x4 {
        mul_lanes(simd, b, &lanes(simd, x))
    }

    /// acc + b x.
    #[inline(always)]
    fn add_mul(simd: V3, b: &Columns, x: f64x4, acc: f64x4) -> f64x4 {
        add_mul_lanes(simd, b, &lanes(simd, x), acc)
    }

    /// acc - b x.
    #[inline(always)]
    fn mul_sub(simd: V3, b: &Columns, x: f64x4, acc: f64x4) -> f64x4 {
        mul_sub_lanes(simd, b, &lanes(simd, x), acc)
    }

    /// y += s (A x + B v) (or s A x without B).
    pub(super) fn mul_add(
        simd: V3,
        s: f64,
        a: &BlockCyclicMat,
        x: &[f64],
        b: Option<(&BlockCyclicMat, &[f64])>,
        y: &mut [f64],
    ) {
        let (xs, _) = x.as_chunks::<DOF>();
        let (ys, _) = y.as_chunks_mut::<DOF>();
        match b {
            None => simd.vectorize(Rows::<false> { simd, s, a: &a.cols, xs, b: &a.cols, vs: xs, ys }),
            Some((b, v)) => {
                simd.vectorize(Rows::<true> { simd, s, a: &a.cols, xs, b: &b.cols, vs: v.as_chunks::<DOF>().0, ys })
            }
        }
    }

    /// The block rows' products: y_i += s (A_i x + B_i v) for every block row i (without B
    /// unless `PAIR`), x and v given by nodes. A struct rather than a closure, whose call the
    /// compiler may leave out of line (outside the AVX2 context, every intrinsic then a call).
    struct Rows<'a, const PAIR: bool> {
        simd: V3,
        s: f64,
        a: &'a [[Columns; 3]],
        xs: &'a [[f64; DOF]],
        b: &'a [[Columns; 3]],
        vs: &'a [[f64; DOF]],
        ys: &'a mut [[f64; DOF]],
    }

    impl<const PAIR: bool> pulp::NullaryFnOnce for Rows<'_, PAIR> {
        type Output = ();

        #[inline(always)]
        fn call(self) {
            let Self { simd, s, a, xs, b, vs, ys } = self;
            rows::<PAIR>(simd, s, a, xs, b, vs, ys)
        }
    }

    /// [`Rows`]: the middle rows read their three neighbours through windows (no index checks).
    #[inline(always)]
    fn rows<const PAIR: bool>(
        simd: V3,
        s: f64,
        a: &[[Columns; 3]],
        xs: &[[f64; DOF]],
        b: &[[Columns; 3]],
        vs: &[[f64; DOF]],
        ys: &mut [[f64; DOF]],
    ) {
        let n = ys.len();
        assert!(n >= 2 && a.len() == n && xs.len() == n && (!PAIR || (b.len() == n && vs.len() == n)));
        let sv = simd.splat_f64x4(s);
        let (first, last) = (0, n - 1);
        // (The calls are written out: a closure around them would not be inlined into this
        // AVX2 context, and its intrinsics would become calls.)
        let (vb, vx) = if PAIR { (b, vs) } else { (a, xs) };
        row::<PAIR>(
            simd,
            sv,
            &mut ys[first],
            &a[first],
            [&xs[last], &xs[first], &xs[1]],
            &vb[first],
            [&vx[last], &vx[first], &vx[1]],
        );
        let middle = ys[1..last].iter_mut().zip(&a[1..last]).zip(xs.windows(3));
        if PAIR {
            for (((yi, ka), x), (kb, v)) in middle.zip(b[1..last].iter().zip(vs.windows(3))) {
                row::<PAIR>(simd, sv, yi, ka, [&x[0], &x[1], &x[2]], kb, [&v[0], &v[1], &v[2]]);
            }
        } else {
            for ((yi, ka), x) in middle {
                let x = [&x[0], &x[1], &x[2]];
                row::<PAIR>(simd, sv, yi, ka, x, ka, x);
            }
        }
        row::<PAIR>(
            simd,
            sv,
            &mut ys[last],
            &a[last],
            [&xs[last - 1], &xs[last], &xs[first]],
            &vb[last],
            [&vx[last - 1], &vx[last], &vx[first]],
        );
    }

    /// y_i += s (A_i x + B_i v) for one block row (s A_i x unless `PAIR`), s given as `sv`.
    #[inline(always)]
    fn row<const PAIR: bool>(
        simd: V3,
        sv: f64x4,
        yi: &mut [f64; DOF],
        ka: &[Columns; 3],
        x: [&[f64; DOF]; 3],
        kb: &[Columns; 3],
        v: [&[f64; DOF]; 3],
    ) {
        let mut p = simd.splat_f64x4(0.0);
        for o in 0..3 {
            p = mul_acc(simd, &ka[o], *x[o], p);
        }
        if PAIR {
            let mut q = simd.splat_f64x4(0.0);
            for o in 0..3 {
                q = mul_acc(simd, &kb[o], *v[o], q);
            }
            p = simd.add_f64s(p, q);
        }
        store3(simd.mul_add_f64x4(sv, p, load3(yi)), yi);
    }

    /// [`BlockCyclicLu::solve_in_place`]. Each pass runs two interleaved chains (the even and
    /// the odd nodes), each advancing two nodes by one block product, P_k or Q_k: the latency
    /// of a block-vector product (a lane broadcast and three dependent multiply-adds) is paid
    /// once per two nodes; the other products are off the chains.
    pub(super) fn solve(simd: V3, lu: &BlockCyclicLu, x: &mut [f64]) {
        simd.vectorize(
            #[inline(always)]
            || {
                let last = lu.n - 1;
                let (xs, _) = x.as_chunks_mut::<DOF>();
                let (head, tail) = xs.split_at_mut(last);
                let zero = simd.splat_f64x4(0.0);
                // Forward: y_k = b_k - L_k y_{k-1} = (b_k - L_k b_{k-1}) + P_k y_{k-2} (L_0 = 0,
                // P_0 = P_1 = 0); y_{N-1} = b_{N-1} - sum_k G_k y_k, the products G_k y_k off its
                // chain; z_k = D'_k^-1 y_k into x_k.
                let mut y_last = load3(&tail[0]);
                let (mut b_prev, mut y1, mut y2) = ([zero; DOF], [zero; DOF], [zero; DOF]);
                for (xk, f) in head.iter_mut().zip(&lu.nodes) {
                    let b = lanes_of(simd, xk);
                    let y = add_mul_lanes(simd, &f.p, &y2, mul_sub_lanes(simd, &f.l, &b_prev, load3(xk)));
                    let y = lanes(simd, y);
                    y_last = simd.sub_f64s(y_last, mul_lanes(simd, &f.g, &y));
                    store3(mul_lanes(simd, &f.dinv, &y), xk);
                    (b_prev, y2, y1) = (b, y1, y);
                }
                // Backward: x_{N-1} = D'^-1 y_{N-1}; r_k = z_k - (D'^-1 E_k) x_{N-1}; x_k = r_k -
                // (D'^-1 A(k,k+1)) x_{k+1} = (r_k - (D'^-1 A(k,k+1)) r_{k+1}) + Q_k x_{k+2} (the
                // products with zero for k = N - 2, Q_k = 0 for k > N - 4).
                let x_last = mul(simd, &lu.dinv_last, y_last);
                store3(x_last, &mut tail[0]);
                let (mut r_next, mut x1, mut x2) = (zero, zero, zero);
                for (xk, f) in head.iter_mut().zip(&lu.nodes).rev() {
                    let r = mul_sub(simd, &f.de, x_last, load3(xk));
                    let x = add_mul(simd, &f.q, x2, mul_sub(simd, &f.dc, r_next, r));
                    store3(x, xk);
                    (r_next, x2, x1) = (r, x1, x);
                }
            },
        )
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

    /// Both kernels (AVX2 with FMA where the processor has them, and the scalar fallback) against
    /// the CSC product, on dense non-symmetric blocks: products y += s (A x + B v) and solves.
    #[test]
    fn the_simd_and_scalar_kernels_agree_with_the_csc_product() {
        for nodes in [3usize, 4, 5, 17, 128] {
            let layout = Arc::new(BlockCyclic::new(nodes));
            let (mut a, mut b) = (layout.zeros(), layout.zeros());
            for (k, (p, q)) in a.values.iter_mut().zip(b.values.iter_mut()).enumerate() {
                *p = ((k * 37 % 11) as f64 - 5.0) / 7.0;
                *q = ((k * 53 % 17) as f64 - 8.0) / 3.0;
            }
            for i in 0..3 * nodes {
                a.add(i, i, 20.0);
            }
            let (ab, bb) = (BlockCyclicMat::from_csc(&layout, &a), BlockCyclicMat::from_csc(&layout, &b));
            let dim = 3 * nodes;
            let x: Vec<f64> = (0..dim).map(|i| (i as f64 * 0.7).sin()).collect();
            let v: Vec<f64> = (0..dim).map(|i| (i as f64 * 0.3).cos()).collect();
            // Reference: y0 - 1.5 (A x + B v) by the CSC products.
            let y0: Vec<f64> = (0..dim).map(|i| 1.0 + (i % 5) as f64).collect();
            let (mut ax, mut bv) = (vec![0.0; dim], vec![0.0; dim]);
            a.mul_vec(&x, &mut ax);
            b.mul_vec(&v, &mut bv);
            let reference: Vec<f64> = (0..dim).map(|i| y0[i] - 1.5 * (ax[i] + bv[i])).collect();
            let single: Vec<f64> = (0..dim).map(|i| y0[i] - 1.5 * ax[i]).collect();
            // |y| reaches about 60: a few ulp of that (measured <= 1.4e-14 on both paths).
            let close = |y: &[f64], r: &[f64], what: &str| {
                let err = y.iter().zip(r).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max);
                assert!(err < 5e-14, "N = {nodes}, {what}: error {err:e}");
            };
            let lu = BlockCyclicLu::factor(&ab).unwrap();
            // (name, y += -1.5 (A x + B v), y += -1.5 A x, solve in place)
            type Kernel<'a> = Box<dyn Fn(&mut [f64]) + 'a>;
            let mut paths: Vec<(&str, Kernel, Kernel, Kernel)> = vec![(
                "scalar",
                Box::new(|y| BlockCyclicMat::mul_add_pair_scalar(-1.5, &ab, &x, &bb, &v, y)),
                Box::new(|y| {
                    let (xs, _) = x.as_chunks::<DOF>();
                    ab.mul_add_scalar(-1.5, y, |i, o, j| mul_vec_columns(&ab.cols[i][o], &xs[j]))
                }),
                Box::new(|y| lu.solve_in_place_scalar(y)),
            )];
            #[cfg(target_arch = "x86_64")]
            if let Some(simd) = pulp::x86::V3::try_new() {
                let (ab, bb, x, v, lu) = (&ab, &bb, &x, &v, &lu);
                paths.push((
                    "AVX2",
                    Box::new(move |y| v3::mul_add(simd, -1.5, ab, x, Some((bb, v)), y)),
                    Box::new(move |y| v3::mul_add(simd, -1.5, ab, x, None, y)),
                    Box::new(move |y| v3::solve(simd, lu, y)),
                ));
            }
            for (name, pair, one, solve) in &paths {
                let mut y = y0.clone();
                pair(&mut y);
                close(&y, &reference, &format!("{name} A x + B v"));
                let mut y = y0.clone();
                one(&mut y);
                close(&y, &single, &format!("{name} A x"));
                // The solve recovers x from A x (measured <= 6.7e-16 for |x| <= 1).
                let mut y = ax.clone();
                solve(&mut y);
                let err = y.iter().zip(&x).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max);
                assert!(err < 5e-15, "N = {nodes}, {name} solve: error {err:e}");
            }
            // The dispatching entry points are one of the two.
            let mut y = y0.clone();
            BlockCyclicMat::mul_add_pair(-1.5, &ab, &x, &bb, &v, &mut y);
            close(&y, &reference, "dispatched A x + B v");
        }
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
