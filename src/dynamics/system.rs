//! The linear system the integrator advances: matrices, damping, and the maps from inputs
//! (base force, wheel-centre displacement) to forces and from the state to outputs.
#![allow(non_snake_case)]

use crate::dynamics::block::BlockCyclicMat;
use crate::error::{Error, Result};
use crate::ring::matrices::Matrices;
use crate::sparse::{CscMat, DOF};

/// Rayleigh damping D = alphaM M + betaK K.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rayleigh {
    /// Mass-proportional coefficient alphaM, 1/s.
    pub alpha_m: f64,
    /// Stiffness-proportional coefficient betaK, s.
    pub beta_k: f64,
}

impl Rayleigh {
    pub fn validate(&self) -> Result<()> {
        for (name, v, max) in [("alphaM", self.alpha_m, 1e6), ("betaK", self.beta_k, 1.0)] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(Error::Invalid(format!("`{name}` = {v} is outside the allowed range [0, {max:e}]")));
            }
        }
        Ok(())
    }
}

/// The inputs of the dynamic problem (vehicle frame: x forward, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Dynamic contact force on the base node, N.
    pub base_fx: f64,
    pub base_fz: f64,
    /// Wheel-centre displacement from its stationary position, m.
    pub hub_x: f64,
    pub hub_z: f64,
}

impl Inputs {
    pub fn validate(&self) -> Result<()> {
        for (name, v) in
            [("baseFx", self.base_fx), ("baseFz", self.base_fz), ("hubX", self.hub_x), ("hubZ", self.hub_z)]
        {
            if !v.is_finite() {
                return Err(Error::Invalid(format!("input `{name}` = {v} is not finite")));
            }
        }
        Ok(())
    }

    /// (1 - s) a + s b.
    pub fn lerp(a: &Inputs, b: &Inputs, s: f64) -> Inputs {
        let l = |x: f64, y: f64| x + s * (y - x);
        Inputs {
            base_fx: l(a.base_fx, b.base_fx),
            base_fz: l(a.base_fz, b.base_fz),
            hub_x: l(a.hub_x, b.hub_x),
            hub_z: l(a.hub_z, b.hub_z),
        }
    }
}

/// Outputs computed from the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Total force the ring exerts on the wheel centre (87): stationary plus dynamic part,
    /// including the sidewall dampers of betaK, N.
    pub hub_fx: f64,
    pub hub_fz: f64,
    /// Total radial and tangential displacement of the base node, m.
    pub base_u: f64,
    pub base_w: f64,
    /// Mechanical energy of the perturbation, (v'Mv + u'Ku) / 2 times R dtheta, J.
    pub energy: f64,
}

/// M, C + D, K of the linearised ring with its input and output maps.
#[derive(Clone, Debug)]
pub struct LinearRing {
    pub matrices: Matrices,
    pub rayleigh: Rayleigh,
    /// C + alphaM M + betaK K on the shared pattern.
    pub(crate) c_damped: CscMat<f64>,
    pub(crate) m_diag: Vec<f64>,
    pub(crate) c_blocks: BlockCyclicMat,
    pub(crate) k_blocks: BlockCyclicMat,
    /// Force per unit length per newton of base force (x, z): non-zero at node 0 only.
    pub(crate) base_unit: [[f64; 2]; 2],
    /// Force per unit length per metre of wheel-centre displacement (x, z).
    pub(crate) hub_unit: [Vec<f64>; 2],
    /// Rows of the hub force map q -> force (x, z), N per unit q.
    pub(crate) g: [Vec<f64>; 2],
    /// Hub force per metre of wheel-centre displacement at zero ring motion, g . hub_unit.
    pub(crate) s_hub: [[f64; 2]; 2],
    pub(crate) hub_static: [f64; 2],
    /// R dtheta: converts per-unit-length nodal quantities to totals.
    pub(crate) r_dtheta: f64,
}

impl LinearRing {
    pub fn new(matrices: Matrices, rayleigh: Rayleigh) -> Result<Self> {
        rayleigh.validate()?;
        let ring = matrices.ring.clone();
        let layout = ring.layout().clone();
        let c_damped = CscMat::linear_combination(&[
            (1.0, &matrices.C),
            (rayleigh.alpha_m, &matrices.M),
            (rayleigh.beta_k, &matrices.K),
        ]);
        let m_diag: Vec<f64> = (0..ring.dim()).map(|i| matrices.M.get(i, i)).collect();
        let bx = ring.base_force_vector(1.0, 0.0);
        let bz = ring.base_force_vector(0.0, 1.0);
        let base_unit = [[bx[0], bx[1]], [bz[0], bz[1]]];
        let hub_unit = [ring.hub_displacement_force(1.0, 0.0), ring.hub_displacement_force(0.0, 1.0)];
        let g = ring.hub_force_rows();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        // The hub force of the spring ends moved by d (ring at rest) is
        // sum (kR (d . u_R) u_R + ktheta (d . u_theta) u_theta) R dtheta = g . q_d, with q_d the
        // field (d . u_R, d . u_theta) at every node.
        let unit_field = |dx: f64, dz: f64| {
            let mut q = vec![0.0; ring.dim()];
            for i in 0..ring.nodes() {
                let (er, et) = (crate::ring::frame::e_r(ring.theta(i)), crate::ring::frame::e_theta(ring.theta(i)));
                q[DOF * i] = dx * er[0] + dz * er[1];
                q[DOF * i + 1] = dx * et[0] + dz * et[1];
            }
            q
        };
        let (ux, uz) = (unit_field(1.0, 0.0), unit_field(0.0, 1.0));
        let s_hub = [[dot(&g[0], &ux), dot(&g[0], &uz)], [dot(&g[1], &ux), dot(&g[1], &uz)]];
        let hub_static = ring.hub_force(&matrices.q_stationary);
        let c_blocks = BlockCyclicMat::from_csc(&layout, &c_damped);
        let k_blocks = BlockCyclicMat::from_csc(&layout, &matrices.K);
        let r_dtheta = ring.params().R * ring.params().dtheta();
        Ok(Self {
            matrices,
            rayleigh,
            c_damped,
            m_diag,
            c_blocks,
            k_blocks,
            base_unit,
            hub_unit,
            g,
            s_hub,
            hub_static,
            r_dtheta,
        })
    }

    pub fn dim(&self) -> usize {
        self.m_diag.len()
    }

    /// The force vector f for `inputs` and wheel-centre velocity `hub_velocity` (m/s): base
    /// force at node 0, spring ends moved by the hub displacement and, with betaK, the sidewall
    /// dampers driven by the hub velocity.
    pub fn forcing(&self, inputs: &Inputs, hub_velocity: [f64; 2], f: &mut [f64]) {
        let bk = self.rayleigh.beta_k;
        let (dx, dz) = (inputs.hub_x + bk * hub_velocity[0], inputs.hub_z + bk * hub_velocity[1]);
        for ((fi, hx), hz) in f.iter_mut().zip(&self.hub_unit[0]).zip(&self.hub_unit[1]) {
            *fi = dx * hx + dz * hz;
        }
        for (k, fk) in f.iter_mut().take(2).enumerate() {
            *fk += inputs.base_fx * self.base_unit[0][k] + inputs.base_fz * self.base_unit[1][k];
        }
    }

    /// Outputs for a state (u, v) of the perturbation with the given inputs.
    pub fn outputs(&self, u: &[f64], v: &[f64], inputs: &Inputs, hub_velocity: [f64; 2]) -> Outputs {
        let bk = self.rayleigh.beta_k;
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (dx, dz) = (inputs.hub_x + bk * hub_velocity[0], inputs.hub_z + bk * hub_velocity[1]);
        let hub = |k: usize| {
            self.hub_static[k] + dot(&self.g[k], u) + bk * dot(&self.g[k], v)
                - self.s_hub[k][0] * dx
                - self.s_hub[k][1] * dz
        };
        let q = &self.matrices.q_stationary;
        Outputs { hub_fx: hub(0), hub_fz: hub(1), base_u: q[0] + u[0], base_w: q[1] + u[1], energy: self.energy(u, v) }
    }

    /// (v'Mv + u'Ku) / 2 R dtheta, J.
    pub fn energy(&self, u: &[f64], v: &[f64]) -> f64 {
        let kinetic: f64 = v.iter().zip(&self.m_diag).map(|(vi, m)| m * vi * vi).sum();
        let mut ku = vec![0.0; u.len()];
        self.k_blocks.mul_add_vec(1.0, u, &mut ku);
        let potential: f64 = u.iter().zip(&ku).map(|(a, b)| a * b).sum();
        0.5 * (kinetic + potential) * self.r_dtheta
    }
}
