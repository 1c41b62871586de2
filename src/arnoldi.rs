//! Eigenvalues of largest modulus of a real linear operator, by Arnoldi's method.
//!
//! The Krylov space is built with full re-orthogonalisation (classical Gram-Schmidt applied
//! twice) and extended until the wanted Ritz pairs have converged; with a shift-invert operator
//! the wanted eigenvalues are well separated and converge within a subspace of about twice their
//! number. The projected Hessenberg matrix is solved densely (faer).

use faer::{Mat, c64};

use crate::error::{Error, Result};

/// Ritz pairs (eigenvalue, unit eigenvector) of the `nev` eigenvalues of largest modulus.
///
/// `apply(x, y)` computes y = A x for the n x n operator A. The residual test is
/// ||A x - theta x|| <= `tol` |theta|; conjugate pairs are kept together.
pub fn largest_eigenpairs(
    n: usize,
    nev: usize,
    tol: f64,
    mut apply: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<Vec<(c64, Vec<c64>)>> {
    if nev == 0 || n == 0 {
        return Ok(Vec::new());
    }
    let nev = nev.min(n);
    let mut target = (2 * nev + 20).max(40).min(n);
    // Start vector exciting every component, deterministic.
    let mut v0: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * (i as f64 * 0.618_033_988_75).sin()).collect();
    let norm0 = norm(&v0);
    v0.iter_mut().for_each(|x| *x /= norm0);
    let mut basis: Vec<Vec<f64>> = vec![v0];
    // h[j] holds column j of the Hessenberg matrix (length j + 2).
    let mut h: Vec<Vec<f64>> = Vec::new();
    let mut w = vec![0.0; n];
    loop {
        let mut breakdown = false;
        while h.len() < target {
            let j = h.len();
            apply(&basis[j], &mut w)?;
            if w.iter().any(|x| !x.is_finite()) {
                return Err(Error::Eigen("the operator returned non-finite values".into()));
            }
            let mut col = vec![0.0; j + 2];
            for _pass in 0..2 {
                for (k, v) in basis.iter().enumerate() {
                    let c = dot(v, &w);
                    col[k] += c;
                    for (wi, vi) in w.iter_mut().zip(v) {
                        *wi -= c * vi;
                    }
                }
            }
            let beta = norm(&w);
            col[j + 1] = beta;
            h.push(col);
            let scale = h.iter().flat_map(|c| c.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
            if beta <= 1e-14 * scale {
                // Invariant subspace: the Ritz values are exact.
                breakdown = true;
                break;
            }
            basis.push(w.iter().map(|x| x / beta).collect());
        }
        let m = h.len();
        let mut hm = Mat::<f64>::zeros(m, m);
        for (j, col) in h.iter().enumerate() {
            for (i, &x) in col.iter().enumerate().take(m) {
                hm[(i, j)] = x;
            }
        }
        let beta = h[m - 1][m];
        let evd = hm.eigen().map_err(|e| Error::Eigen(format!("dense eigen of the projected matrix: {e:?}")))?;
        let (values, vectors) = (evd.S(), evd.U());
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| values[b].norm().total_cmp(&values[a].norm()));
        // Take nev values, plus the partner of a conjugate pair cut at the boundary.
        let mut take = nev.min(m);
        if take < m && values[order[take - 1]].im != 0.0 {
            let last = values[order[take - 1]];
            if (values[order[take]] - last.conj()).norm() <= 1e-10 * last.norm() {
                take += 1;
            }
        }
        let converged = order[..take].iter().all(|&k| {
            let y = vectors.col(k);
            let ynorm = (0..m).map(|i| y[i].norm_sqr()).sum::<f64>().sqrt();
            beta * y[m - 1].norm() <= tol * values[k].norm() * ynorm
        });
        if converged || breakdown || m >= n {
            if take < nev {
                return Err(Error::Eigen(format!("the Krylov space holds only {take} of {nev} eigenvalues")));
            }
            if !converged && !breakdown && m < n {
                return Err(Error::Eigen("Arnoldi did not converge".into()));
            }
            let mut out = Vec::with_capacity(take);
            for &k in &order[..take] {
                let y = vectors.col(k);
                let mut x = vec![c64::new(0.0, 0.0); n];
                for (i, v) in basis.iter().enumerate().take(m) {
                    let yi = y[i];
                    for (xj, vj) in x.iter_mut().zip(v) {
                        *xj += yi * *vj;
                    }
                }
                let nx = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                x.iter_mut().for_each(|z| *z /= nx);
                out.push((values[k], x));
            }
            return Ok(out);
        }
        if target >= n {
            return Err(Error::Eigen("Arnoldi did not converge in the full space".into()));
        }
        target = (target + target / 2).min(n);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block-diagonal matrix with known eigenvalues, complex and real: 2x2 rotation-scaling
    /// blocks (a, -b; b, a) with eigenvalues a +- i b, and real diagonal entries of alternating
    /// sign whose moduli fall between those of the blocks. The ten largest come out as the
    /// eigenvalues themselves (not only their moduli), with their eigenvectors.
    #[test]
    fn finds_known_complex_and_real_eigenvalues() {
        let n = 200;
        let blocks = 50;
        let diag: Vec<[f64; 2]> = (0..blocks).map(|k| [0.1 / (1.0 + k as f64), 1.0 / (1.0 + k as f64)]).collect();
        let real: Vec<f64> =
            (0..n - 2 * blocks).map(|j| if j % 2 == 0 { 0.95 } else { -0.95 } / (1.0 + j as f64)).collect();
        let mut expected: Vec<c64> = diag.iter().flat_map(|d| [c64::new(d[0], d[1]), c64::new(d[0], -d[1])]).collect();
        expected.extend(real.iter().map(|&r| c64::new(r, 0.0)));
        expected.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
        let apply = |x: &[f64], y: &mut [f64]| {
            for (k, d) in diag.iter().enumerate() {
                let (a, b) = (d[0], d[1]);
                y[2 * k] = a * x[2 * k] - b * x[2 * k + 1];
                y[2 * k + 1] = b * x[2 * k] + a * x[2 * k + 1];
            }
            for (j, r) in real.iter().enumerate() {
                y[2 * blocks + j] = r * x[2 * blocks + j];
            }
            Ok(())
        };
        let pairs = largest_eigenpairs(n, 10, 1e-10, apply).unwrap();
        // By modulus: 1.005 (pair), 0.95, 0.5025 (pair), 0.475, 0.335 (pair), 0.317, 0.251 (pair):
        // the tenth is half of a pair, which is kept whole, so eleven come back, three real.
        assert_eq!(pairs.len(), 11);
        assert_eq!(pairs.iter().filter(|(v, _)| v.im.abs() < 1e-12).count(), 3);
        for (k, (v, x)) in pairs.iter().enumerate() {
            // Converged to round-off on this exact spectrum (measured 4.1e-15 and, below,
            // residuals 4.7e-15 of |v|); bounds 5e-14, far inside the requested 1e-10.
            assert!(expected[..11].iter().any(|e| (v - e).norm() < 5e-14 * e.norm()), "{k}: {v} is not an eigenvalue");
            // Eigenvector check: A x = v x.
            let xr: Vec<f64> = x.iter().map(|z| z.re).collect();
            let xi: Vec<f64> = x.iter().map(|z| z.im).collect();
            let (mut yr, mut yi) = (vec![0.0; n], vec![0.0; n]);
            apply(&xr, &mut yr).unwrap();
            apply(&xi, &mut yi).unwrap();
            let res: f64 = (0..n).map(|i| (c64::new(yr[i], yi[i]) - *v * x[i]).norm_sqr()).sum::<f64>().sqrt();
            assert!(res < 5e-14 * v.norm(), "{k}: residual {res}");
        }
    }
}
