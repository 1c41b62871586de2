//! Eigenfrequencies and mode shapes of the gyroscopic problem (88)-(90):
//! (lambda^2 M + lambda C + K) u = 0, lambda = i omega.
//!
//! Solved by shift-invert Arnoldi ([`crate::arnoldi`]) on the first-order form
//! z = (u, lambda' u), lambda' = lambda / omega_ref, whose inverse needs only the sparse LU of K:
//! T (x1, x2) = (K^-1 (-omega_ref^2 M x2 - omega_ref C x1), x1), with eigenvalues
//! omega_ref / lambda. The largest of them are the lowest frequencies.

use faer::c64;

use crate::arnoldi::largest_eigenpairs;
use crate::error::{Error, Result};
use crate::ring::matrices::Matrices;
use crate::sparse::{DOF, SparseLu};

/// Boundary condition at the base node for the modes (Figs. 8-9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Base {
    /// Base node free (as loaded): wheel centre fixed, base free.
    #[default]
    Free,
    /// Base node held: its radial and tangential displacements are zero (a pinned contact
    /// point; the section rotation stays free).
    Fixed,
}

impl std::str::FromStr for Base {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "free" => Ok(Base::Free),
            "fixed" => Ok(Base::Fixed),
            _ => Err(format!("unknown base condition `{s}` (allowed: free, fixed)")),
        }
    }
}

/// One vibration mode.
#[derive(Clone, Debug)]
pub struct Mode {
    /// Eigenfrequency omega / (2 pi), Hz.
    pub frequency_hz: f64,
    /// Real part of lambda, 1/s (zero for a conservative gyroscopic system; a small value
    /// comes from the non-symmetric part of the loaded K or from damping).
    pub growth_rate: f64,
    /// Dominant circumferential wave number of the shape.
    pub wave_number: usize,
    /// Complex shape (u, w, alpha per node; zeros at held dofs), scaled so that the largest
    /// displacement component is 1 (real).
    pub shape: Vec<c64>,
}

/// Reference angular frequency scaling the first-order form, rad/s.
const OMEGA_REF: f64 = 2.0 * std::f64::consts::PI * 100.0;

impl Matrices {
    /// The degrees of freedom kept for a base condition.
    pub fn free_dofs(&self, base: Base) -> Vec<usize> {
        let dim = self.K.dim();
        match base {
            Base::Free => (0..dim).collect(),
            Base::Fixed => (2..dim).collect(),
        }
    }

    /// The `count` lowest modes (by frequency), by shift-invert Krylov-Schur.
    pub fn modes(&self, count: usize, base: Base) -> Result<Vec<Mode>> {
        if count == 0 {
            return Ok(Vec::new());
        }
        let keep = self.free_dofs(base);
        let n = keep.len();
        let (M, C, K) = (self.M.restrict(&keep), self.C.restrict(&keep), self.K.restrict(&keep));
        let mut lu = SparseLu::new(&K)?;
        // Shift-invert operator T (x1, x2) = (K^-1 (-omega_ref^2 M x2 - omega_ref C x1), x1).
        let apply = |x: &[f64], y: &mut [f64]| -> Result<()> {
            let (x1, x2) = x.split_at(n);
            let (y1, y2) = y.split_at_mut(n);
            M.mul_vec(x2, y1);
            y1.iter_mut().for_each(|v| *v *= -OMEGA_REF * OMEGA_REF);
            C.mul_add_vec(-OMEGA_REF, x1, y1);
            lu.solve_in_place(y1)?;
            y2.copy_from_slice(x1);
            Ok(())
        };
        // Conjugate pairs: ask for both members of each pair and a margin.
        let nev = (2 * count + 4).min(2 * n);
        let pairs = largest_eigenpairs(2 * n, nev, 1e-12, apply)?;
        let mut modes = Vec::new();
        for (mu, vec) in &pairs {
            // lambda = omega_ref / mu.
            let lambda = c64::new(OMEGA_REF, 0.0) / *mu;
            if lambda.im.is_nan() || lambda.im <= 0.0 {
                continue;
            }
            let mut shape = vec![c64::new(0.0, 0.0); self.K.dim()];
            for (ni, &i) in keep.iter().enumerate() {
                shape[i] = vec[ni];
            }
            normalise_shape(&mut shape);
            let wave_number = dominant_wave_number(&shape);
            modes.push(Mode {
                frequency_hz: lambda.im / (2.0 * std::f64::consts::PI),
                growth_rate: lambda.re,
                wave_number,
                shape,
            });
        }
        modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        if modes.len() < count {
            return Err(Error::Eigen(format!("only {} of {count} modes found", modes.len())));
        }
        modes.truncate(count);
        Ok(modes)
    }
}

/// Scales a shape so that its largest displacement component (u or w) is real and equal to 1.
fn normalise_shape(shape: &mut [c64]) {
    let mut best = c64::new(0.0, 0.0);
    for node in shape.chunks_exact(DOF) {
        for v in &node[..2] {
            if v.norm() > best.norm() {
                best = *v;
            }
        }
    }
    if best.norm() > 0.0 {
        let s = c64::new(1.0, 0.0) / best;
        shape.iter_mut().for_each(|v| *v *= s);
    }
}

/// The wave number n that carries most of the displacement energy sum |u_n|^2 + |w_n|^2
/// (both travelling directions +n and -n together).
pub fn dominant_wave_number(shape: &[c64]) -> usize {
    let nodes = shape.len() / DOF;
    let twiddle: Vec<c64> = (0..nodes)
        .map(|k| {
            let phase = 2.0 * std::f64::consts::PI * k as f64 / nodes as f64;
            c64::new(phase.cos(), phase.sin())
        })
        .collect();
    let mut best = (0, -1.0);
    for n in 0..=nodes / 2 {
        let mut e = 0.0;
        for comp in 0..2 {
            // Sum of x_i e^{-i n theta_i} and x_i e^{+i n theta_i}.
            let (mut minus, mut plus) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
            for i in 0..nodes {
                let t = twiddle[(n * i) % nodes];
                let x = shape[DOF * i + comp];
                minus += x * t.conj();
                plus += x * t;
            }
            e += minus.norm_sqr();
            if n != 0 && 2 * n != nodes {
                e += plus.norm_sqr();
            }
        }
        if e > best.1 {
            best = (n, e);
        }
    }
    best.0
}
