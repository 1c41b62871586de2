//! The linearised dynamics about the stationary state (81): M u'' + C u' + K u = f.
//!
//! - M: lumped, rho A, rho A, rho I per node (per unit length);
//! - C: gyroscopic, from (75)-(76): 2 rho Omega A (u_t' - w_t) radially,
//!   2 rho Omega A (u_t + w_t') tangentially, 2 rho Omega I alpha_t' for the moment;
//! - K = -(Jacobian of the stationary residual), including the centripetal terms.
//!
//! All three live on the ring's one sparsity pattern, so that K + a M + b C is assembled by
//! adding value arrays and refactored with the shared symbolic analysis.
#![allow(non_snake_case)]

use crate::error::Result;
use crate::ring::stationary::StationaryState;
use crate::ring::{Ring, Scheme};
use crate::sparse::{CscMat, DOF, SparseLu};

/// A 2x2 block [[radial from u, radial from w], [tangential from u, tangential from w]].
type Block2 = [[f64; 2]; 2];

/// M, C and K about a stationary state, with the ring they belong to.
#[derive(Clone, Debug)]
pub struct Matrices {
    pub ring: Ring,
    /// The stationary displacement the matrices are linearised about.
    pub q_stationary: Vec<f64>,
    pub M: CscMat<f64>,
    pub C: CscMat<f64>,
    pub K: CscMat<f64>,
}

impl Ring {
    /// Lumped mass matrix: rho A, rho A, rho I on the diagonal (kg/m, kg/m, kg m).
    pub fn mass_matrix(&self) -> CscMat<f64> {
        let p = self.params();
        let mut m = self.layout().zeros();
        for i in 0..self.nodes() {
            let pos = self.layout().block(i, i);
            m.values[pos[0]] = p.rho * p.A();
            m.values[pos[4]] = p.rho * p.A();
            m.values[pos[8]] = p.rho * p.I();
        }
        m
    }

    /// Gyroscopic matrix of (75)-(76), skew-symmetric.
    ///
    /// Staggered scheme: the theta-derivative of the velocity is the central difference of the
    /// Cartesian velocities, kappa (v_{i+1} - v_{i-1}) / (2 h), projected on node i's basis; it
    /// vanishes exactly for a rigid translation. Collocated scheme: the paper's central
    /// differences of the local components.
    pub fn gyroscopic_matrix(&self) -> CscMat<f64> {
        let p = self.params();
        let n = self.nodes();
        let h = p.dtheta();
        let mut c = self.layout().zeros();
        let gI = 2.0 * p.rho * p.I() * p.Omega / (2.0 * h);
        for i in 0..n {
            let (ip, im) = ((i + 1) % n, (i + n - 1) % n);
            // Blocks [[radial from u, radial from w], [tangential from u, tangential from w]].
            let (plus, minus, diag): (Block2, Block2, Block2) = match self.scheme() {
                Scheme::Staggered => {
                    let g = p.rho * p.A() * p.Omega / (2.0 * (0.5 * h).sin());
                    let (ch, sh) = (h.cos(), h.sin());
                    // Local components at i +- 1 seen in node i's basis: rotation by +-h.
                    ([[g * ch, -g * sh], [g * sh, g * ch]], [[-g * ch, -g * sh], [g * sh, -g * ch]], [[0.0; 2]; 2])
                }
                Scheme::Collocated => {
                    let g = 2.0 * p.rho * p.A() * p.Omega / (2.0 * h);
                    let gd = 2.0 * p.rho * p.A() * p.Omega;
                    ([[g, 0.0], [0.0, g]], [[-g, 0.0], [0.0, -g]], [[0.0, -gd], [gd, 0.0]])
                }
            };
            for (j, blk) in [(ip, plus), (im, minus), (i, diag)] {
                let pos = self.layout().block(i, j);
                for a in 0..2 {
                    for b in 0..2 {
                        c.values[pos[DOF * a + b]] += blk[a][b];
                    }
                }
            }
            c.values[self.layout().block(i, ip)[8]] += gI;
            c.values[self.layout().block(i, im)[8]] -= gI;
        }
        c
    }

    /// K = -dr/dq at the stationary state (for a linear state: at the undeformed ring).
    pub fn stiffness_matrix(&self, state: &StationaryState) -> CscMat<f64> {
        let q0;
        let q = if state.linear {
            q0 = vec![0.0; self.dim()];
            &q0
        } else {
            &state.q
        };
        let (_, mut j) = self.residual_and_jacobian(q, 1.0);
        j.values.iter_mut().for_each(|v| *v = -*v);
        j
    }

    /// M, C and K about `state`.
    pub fn linearise(&self, state: &StationaryState) -> Matrices {
        Matrices {
            ring: self.clone(),
            q_stationary: state.q.clone(),
            M: self.mass_matrix(),
            C: self.gyroscopic_matrix(),
            K: self.stiffness_matrix(state),
        }
    }
}

impl Matrices {
    /// Static stiffness of the loaded tyre at its contact point, [longitudinal, vertical], N/m:
    /// a point force at the base divided by the displacement of the base node it causes, with
    /// the wheel centre held (K^-1 of the linearised stationary state).
    pub fn contact_stiffness(&self) -> Result<[f64; 2]> {
        let ring = &self.ring;
        let mut lu = SparseLu::with_symbolic(ring.symbolic().clone(), &self.K)?;
        let mut out = [0.0; 2];
        for (k, (fx, fz)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
            let mut x = ring.base_force_vector(fx, fz);
            lu.solve_in_place(&mut x)?;
            // Displacement of the base node along the force, from its (u_R, u_theta) components.
            let (er, et) = (crate::ring::frame::e_r(0.0), crate::ring::frame::e_theta(0.0));
            let along = if k == 0 { x[0] * er[0] + x[1] * et[0] } else { x[0] * er[1] + x[1] * et[1] };
            out[k] = 1.0 / along;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use crate::sparse::SparseLu;
    use crate::{NewtonOptions, Ring, RingParams, Scheme};

    /// The moment of the sidewall springs on the rim (`hub_moment_row`) under a static tangential
    /// base force Fx, against the moment of the external forces about the axle, z_b Fx - x_b Fz
    /// (their change: the stationary load F moves with the base node by -dw). Returns
    /// (spring moment, external moment), N m.
    fn moments(omega: f64, load: f64, pressure: f64) -> (f64, f64) {
        let p = RingParams { Omega: omega, F: load, p: pressure, ..RingParams::paper_load_case() };
        let ring = Ring::new(p, Scheme::Staggered).unwrap();
        let st = ring.stationary(&NewtonOptions::default()).unwrap();
        let m = ring.linearise(&st);
        let mut lu = SparseLu::with_symbolic(ring.symbolic().clone(), &m.K).unwrap();
        let fx = 100.0;
        let mut x = ring.base_force_vector(fx, 0.0);
        lu.solve_in_place(&mut x).unwrap();
        let spring: f64 = ring.hub_moment_row().iter().zip(&x).map(|(a, b)| a * b).sum();
        // The base node is at (-w, -(R + u)); the load acts upwards on it.
        let external = -(p.R + st.q[0]) * fx + x[1] * load;
        (spring, external)
    }

    /// Without prestress (no pressure, no rotation, no load) the ring's stiffness has the rigid
    /// rotation as a zero-energy mode, so the springs carry the whole moment: exact to round-off.
    /// With the paper's follower pressure the linearised pressure work is not invariant under a
    /// rigid rotation and the spring moment differs from the external one by about 3 % (measured
    /// 3.0 % standing at 2.5 bar, 3.1 % in the load case; documented with the output `hubMy`).
    #[test]
    fn the_spring_moment_balances_the_applied_moment() {
        let (spring, external) = moments(0.0, 0.0, 0.0);
        assert!((spring - external).abs() < 1e-9 * external.abs(), "{spring} {external}");
        assert!((external + 0.285 * 100.0).abs() < 1e-12, "{external}");
        for (omega, load, pressure) in [(0.0, 0.0, 2.5e5), (100.0, 2452.5, 2.5e5)] {
            let (spring, external) = moments(omega, load, pressure);
            eprintln!("Omega {omega}, load {load}, p {pressure}: springs {spring:.6} N m, external {external:.6} N m");
            assert!((spring - external).abs() < 0.05 * external.abs(), "{spring} {external}");
        }
    }
}
