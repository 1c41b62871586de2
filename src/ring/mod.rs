//! The ring model of the paper: parameters, discretisation, stationary state, linearised
//! matrices, modes and frequency response.
#![allow(non_snake_case)]

pub mod frame;
pub mod frf;
pub mod matrices;
pub mod modes;
pub mod params;
pub mod scheme;
pub mod stationary;

use std::sync::Arc;

use faer::sparse::linalg::lu::SymbolicLu;

use crate::error::Result;
use crate::sparse::{BlockCyclic, CscMat, DOF, symbolic_lu};
pub use params::{ParamSpec, RingParams, spec};
pub use scheme::Scheme;
use scheme::{Coeffs, collocated_node, collocated_node_jac, staggered_element, staggered_element_jac};

/// A validated ring model on a mesh: the parameters, the scheme, the sparsity pattern and its
/// symbolic LU analysis (computed once and shared by every factorisation on this mesh).
#[derive(Clone)]
pub struct Ring {
    params: RingParams,
    scheme: Scheme,
    layout: Arc<BlockCyclic>,
    symbolic: Arc<SymbolicLu<usize>>,
}

impl std::fmt::Debug for Ring {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ring").field("params", &self.params).field("scheme", &self.scheme).finish()
    }
}

impl Ring {
    /// Validates the parameters and builds the mesh.
    pub fn new(params: RingParams, scheme: Scheme) -> Result<Self> {
        params.validate()?;
        let layout = Arc::new(BlockCyclic::new(params.nodes));
        let symbolic = symbolic_lu(&layout.pattern)?;
        Ok(Self { params, scheme, layout, symbolic })
    }

    pub fn params(&self) -> &RingParams {
        &self.params
    }

    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    pub fn nodes(&self) -> usize {
        self.params.nodes
    }

    /// Number of unknowns, 3 N.
    pub fn dim(&self) -> usize {
        self.params.nodes * DOF
    }

    pub fn layout(&self) -> &Arc<BlockCyclic> {
        &self.layout
    }

    pub(crate) fn symbolic(&self) -> &Arc<SymbolicLu<usize>> {
        &self.symbolic
    }

    /// Angle of node i, rad (node 0 is the base).
    pub fn theta(&self, i: usize) -> f64 {
        frame::node_angle(i, self.params.nodes)
    }

    /// The same ring with other parameters (same mesh size and scheme: the pattern and its
    /// symbolic analysis are reused).
    pub fn with_params(&self, params: RingParams) -> Result<Self> {
        params.validate()?;
        if params.nodes != self.params.nodes {
            return Ring::new(params, self.scheme);
        }
        Ok(Self { params, ..self.clone() })
    }

    /// Residual r(q) of the stationary equations at load fraction `lambda` (N/m, N m/m).
    pub fn residual(&self, q: &[f64], lambda: f64) -> Vec<f64> {
        self.assemble(q, lambda, false).0
    }

    /// Residual and its exact Jacobian dr/dq (sparse, on the shared pattern).
    pub fn residual_and_jacobian(&self, q: &[f64], lambda: f64) -> (Vec<f64>, CscMat<f64>) {
        let (r, j) = self.assemble(q, lambda, true);
        (r, j.expect("jacobian requested"))
    }

    fn assemble(&self, q: &[f64], lambda: f64, with_jacobian: bool) -> (Vec<f64>, Option<CscMat<f64>>) {
        let n = self.nodes();
        assert_eq!(q.len(), n * DOF, "state vector length");
        let k = Coeffs::new(&self.params, lambda);
        let node = |i: usize| [q[DOF * i], q[DOF * i + 1], q[DOF * i + 2]];
        let mut r = vec![0.0; n * DOF];
        let mut jac = with_jacobian.then(|| self.layout.zeros());
        match self.scheme {
            Scheme::Staggered => {
                for l in 0..n {
                    let rr = (l + 1) % n;
                    let el = if let Some(jm) = jac.as_mut() {
                        let (el, ej) = staggered_element_jac(&k, node(l), node(rr));
                        for (bi, ni) in [(0, l), (1, rr)] {
                            for (bj, nj) in [(0, l), (1, rr)] {
                                let pos = self.layout.block(ni, nj);
                                for a in 0..DOF {
                                    for b in 0..DOF {
                                        jm.values[pos[DOF * a + b]] += ej[DOF * bi + a][DOF * bj + b];
                                    }
                                }
                            }
                        }
                        el
                    } else {
                        staggered_element(&k, node(l), node(rr))
                    };
                    for a in 0..DOF {
                        r[DOF * l + a] += el[a];
                        r[DOF * rr + a] += el[DOF + a];
                    }
                }
            }
            Scheme::Collocated => {
                for i in 0..n {
                    let (im, ip) = ((i + n - 1) % n, (i + 1) % n);
                    let ri = if let Some(jm) = jac.as_mut() {
                        let (ri, ej) = collocated_node_jac(&k, node(im), node(i), node(ip));
                        for (bj, nj) in [(0, im), (1, i), (2, ip)] {
                            let pos = self.layout.block(i, nj);
                            for a in 0..DOF {
                                for b in 0..DOF {
                                    jm.values[pos[DOF * a + b]] += ej[a][DOF * bj + b];
                                }
                            }
                        }
                        ri
                    } else {
                        collocated_node(&k, node(im), node(i), node(ip))
                    };
                    for a in 0..DOF {
                        r[DOF * i + a] += ri[a];
                    }
                }
            }
        }
        // Nodal terms shared by both schemes: sidewall springs -kR u, -ktheta w (57) and the
        // point load at the base, radially inward (towards the wheel centre).
        for i in 0..n {
            r[DOF * i] -= self.params.kR * q[DOF * i];
            r[DOF * i + 1] -= self.params.ktheta * q[DOF * i + 1];
        }
        r[0] -= k.f_load;
        if let Some(jm) = jac.as_mut() {
            for i in 0..n {
                let pos = self.layout.block(i, i);
                jm.values[pos[0]] -= self.params.kR;
                jm.values[pos[4]] -= self.params.ktheta;
            }
        }
        (r, jac)
    }

    /// Force (x, z) the ring exerts on the wheel centre through the sidewall springs (87),
    /// for the displacement `q` and the wheel centre at its nominal position, N.
    pub fn hub_force(&self, q: &[f64]) -> [f64; 2] {
        let g = self.hub_force_rows();
        let fx = g[0].iter().zip(q).map(|(a, b)| a * b).sum();
        let fz = g[1].iter().zip(q).map(|(a, b)| a * b).sum();
        [fx, fz]
    }

    /// The linear map q -> hub force (x row, z row) of (87): sum over the nodes of
    /// (kR u u_R + ktheta w u_theta) R dtheta.
    pub fn hub_force_rows(&self) -> [Vec<f64>; 2] {
        let n = self.nodes();
        let Rh = self.params.R * self.params.dtheta();
        let mut gx = vec![0.0; n * DOF];
        let mut gz = vec![0.0; n * DOF];
        for i in 0..n {
            let (er, et) = (frame::e_r(self.theta(i)), frame::e_theta(self.theta(i)));
            gx[DOF * i] = self.params.kR * er[0] * Rh;
            gz[DOF * i] = self.params.kR * er[1] * Rh;
            gx[DOF * i + 1] = self.params.ktheta * et[0] * Rh;
            gz[DOF * i + 1] = self.params.ktheta * et[1] * Rh;
        }
        [gx, gz]
    }

    /// The linear map q -> moment of the sidewall springs on the rim about the axle (the y axis,
    /// x forward and z up, positive in the sense of forward rolling), N m per unit q: the tangential
    /// spring force ktheta w R dtheta acts along u_theta at R u_R, and (R u_R x u_theta)_y = R, so
    /// M_y = sum over the nodes of R^2 dtheta ktheta w (the radial forces pass through the axle).
    pub fn hub_moment_row(&self) -> Vec<f64> {
        let n = self.nodes();
        let r2h = self.params.R * self.params.R * self.params.dtheta();
        let mut m = vec![0.0; n * DOF];
        for i in 0..n {
            m[DOF * i + 1] = self.params.ktheta * r2h;
        }
        m
    }

    /// The force per unit length, in the nodes' (u_R, u_theta, moment) components, of a point
    /// force (fx, fz) (N, vehicle frame) applied at the base node.
    pub fn base_force_vector(&self, fx: f64, fz: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.dim()];
        let inv_Rh = 1.0 / (self.params.R * self.params.dtheta());
        let (er, et) = (frame::e_r(0.0), frame::e_theta(0.0));
        f[0] = (fx * er[0] + fz * er[1]) * inv_Rh;
        f[1] = (fx * et[0] + fz * et[1]) * inv_Rh;
        f
    }

    /// The force per unit length on the ring when the wheel centre (the far end of every
    /// sidewall spring) moves by (dx, dz) m: kR (d . u_R) radially and ktheta (d . u_theta)
    /// tangentially at each node.
    pub fn hub_displacement_force(&self, dx: f64, dz: f64) -> Vec<f64> {
        let mut f = vec![0.0; self.dim()];
        for i in 0..self.nodes() {
            let (er, et) = (frame::e_r(self.theta(i)), frame::e_theta(self.theta(i)));
            f[DOF * i] = self.params.kR * (dx * er[0] + dz * er[1]);
            f[DOF * i + 1] = self.params.ktheta * (dx * et[0] + dz * et[1]);
        }
        f
    }
}
