//! Discretisation of the stationary equations (61) with the internal forces (B.2).
//!
//! Unknowns per node i: u_i (radial, m), w_i (tangential, m), alpha_i (section rotation, rad),
//! stored as `q[3 i..3 i + 3]`. The residual is the sum of the forces per unit length acting on
//! the ring (N/m in the radial and tangential rows, N m/m in the moment row); the stationary
//! state is r(q) = 0 and the linearised stiffness is K = -dr/dq.
//!
//! Two schemes:
//! - [`Scheme::Staggered`] (default): N, V, M at the mid-points between nodes from one-sided
//!   differences and two-point averages; nodes balanced by differences of mid-point fluxes. It is
//!   written in Cartesian form so that every internal, pressure and centripetal force telescopes:
//!   summed over the ring they vanish exactly, so the springs carry exactly the applied load.
//! - [`Scheme::Collocated`]: the paper's eq. (83)-(84), central first and three-point second
//!   differences at the nodes with the fluxes differentiated by the chain rule. It locks on this
//!   thin ring (shear constraint) and is kept so that users can reproduce the paper.
#![allow(non_snake_case)]

use crate::ad::{Dual, Real, value_and_jacobian};
use crate::ring::params::RingParams;

/// The discretisation scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// Mid-point fluxes, forces telescope (converges at second order, balances exactly).
    #[default]
    Staggered,
    /// The paper's collocated central differences, eq. (83)-(84) (locks).
    Collocated,
}

impl std::str::FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "staggered" => Ok(Scheme::Staggered),
            "collocated" => Ok(Scheme::Collocated),
            _ => Err(format!("unknown scheme `{s}` (allowed: staggered, collocated)")),
        }
    }
}

/// Constants of the discrete equations at a load fraction lambda (pressure, load and Omega are
/// scaled by lambda; the centripetal terms therefore by lambda^2).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Coeffs {
    pub R: f64,
    /// Node spacing dtheta, rad.
    pub h: f64,
    /// sin(h/2), cos(h/2).
    pub s: f64,
    pub c: f64,
    /// kappa / h = 1 / (2 sin(h/2)), with kappa = h / (2 sin(h/2)).
    pub kappa_h: f64,
    /// kappa / (R h): the factor of mid-point flux differences.
    pub kappa_Rh: f64,
    /// 1 / (R h).
    pub inv_Rh: f64,
    // (B.2) coefficients.
    pub EA_2R2: f64,
    pub EI3_2R4: f64,
    pub EI2_R3: f64,
    pub EI_2R2: f64,
    pub EI_R3: f64,
    pub EI_R2: f64,
    /// GA/R + GI/R^3.
    pub cV: f64,
    /// p b (lambda-scaled), N/m.
    pub pb: f64,
    /// rho A Omega^2 and rho I Omega^2 (lambda-scaled).
    pub rhoAO2: f64,
    pub rhoIO2: f64,
    /// The load as a force per unit length at the base node, F / (R h), N/m (lambda-scaled).
    pub f_load: f64,
}

impl Coeffs {
    pub fn new(p: &RingParams, lambda: f64) -> Self {
        let (R, E, G, A, I) = (p.R, p.E, p.G(), p.A(), p.I());
        let h = p.dtheta();
        let (s, c) = ((0.5 * h).sin(), (0.5 * h).cos());
        let kappa_h = 0.5 / s;
        let Omega = lambda * p.Omega;
        Self {
            R,
            h,
            s,
            c,
            kappa_h,
            kappa_Rh: kappa_h / R,
            inv_Rh: 1.0 / (R * h),
            EA_2R2: E * A / (2.0 * R * R),
            EI3_2R4: 3.0 * E * I / (2.0 * R.powi(4)),
            EI2_R3: 2.0 * E * I / R.powi(3),
            EI_2R2: E * I / (2.0 * R * R),
            EI_R3: E * I / R.powi(3),
            EI_R2: E * I / (R * R),
            cV: G * A / R + G * I / R.powi(3),
            pb: lambda * p.p * p.b,
            rhoAO2: p.rho * A * Omega * Omega,
            rhoIO2: p.rho * I * Omega * Omega,
            f_load: lambda * p.F / (R * h),
        }
    }
}

/// Section forces N, V, M of (B.2) from a = u' - w, b = R + u + w', alpha and alpha'.
/// Also returns gamma = a cos(alpha) + b sin(alpha) and eps = b cos(alpha) - a sin(alpha).
#[inline]
fn section_forces<T: Real>(k: &Coeffs, a: T, b: T, alpha: T, alpha_p: T) -> SectionForces<T> {
    let (ca, sa) = (alpha.cos(), alpha.sin());
    let gamma = a * ca + b * sa;
    let eps = b * ca - a * sa;
    let q2 = a * a + b * b;
    let kp1 = alpha_p + 1.0;
    // (B.2)
    let N = (q2 - k.R * k.R) * k.EA_2R2 + q2 * k.EI3_2R4 - kp1 * eps * k.EI2_R3 + kp1 * kp1 * k.EI_2R2;
    let V = gamma * k.cV;
    let M = -(q2 * k.EI_R3) + kp1 * eps * k.EI_R2;
    SectionForces { N, V, M, ca, sa, gamma, eps, kp1 }
}

struct SectionForces<T> {
    N: T,
    V: T,
    M: T,
    ca: T,
    sa: T,
    gamma: T,
    eps: T,
    kp1: T,
}

/// Staggered scheme: the contribution of the mid-point between nodes l and r = l + 1 to the
/// residuals of both nodes, `[R_l, theta_l, M_l, R_r, theta_r, M_r]`.
///
/// Everything is computed in the mid-point's basis (u_R, u_theta at theta_l + h/2), in which the
/// nodes' bases are turned by -h/2 and +h/2.
#[inline]
pub(crate) fn staggered_element<T: Real>(k: &Coeffs, ql: [T; 3], qr: [T; 3]) -> [T; 6] {
    let [ul, wl, al] = ql;
    let [ur, wr, ar] = qr;
    let (s, c) = (k.s, k.c);
    // Chord x_r - x_l in the mid-point basis.
    let dR = (ur - ul) * c - (wr + wl) * s;
    let dT = (ur + ul) * s + (wr - wl) * c + 2.0 * k.R * s;
    // The chord times kappa/h stands for (u' - w, R + u + w') of (B.2).
    let a = dR * k.kappa_h;
    let b = dT * k.kappa_h;
    let alpha = (al + ar) * 0.5;
    let alpha_p = (ar - al) * (1.0 / k.h);
    let f = section_forces(k, a, b, alpha, alpha_p);
    // Section force (V cos a - N sin a, V sin a + N cos a) of (55), in the mid-point basis.
    let fR = f.V * f.ca - f.N * f.sa;
    let fT = f.V * f.sa + f.N * f.ca;
    // Follower pressure: p b / R times the chord x_{i+1} - x_{i-1} turned outwards, over
    // 2 sin(h) (exact hoop force for the circle); each chord is shared by its two nodes.
    let cp = k.pb / (2.0 * k.R * (k.h).sin());
    // Centripetal force -rho A Omega^2 x'' (59), with x'' = kappa^2 (x_{i+1} - 2 x_i + x_{i-1}) / h^2.
    let cc = k.rhoAO2 * k.kappa_h * k.kappa_h;
    // Forces on node l (+ flux) and node r (- flux), mid-point basis.
    let flR = fR * k.kappa_Rh + dT * cp - dR * cc;
    let flT = fT * k.kappa_Rh - dR * cp - dT * cc;
    let frR = -(fR * k.kappa_Rh) + dT * cp + dR * cc;
    let frT = -(fT * k.kappa_Rh) - dR * cp + dT * cc;
    // Moment: (1/R) M' + (1/R) (dOS'/dtheta ^ f) - rho I Omega^2 alpha'' (61).
    let cross = (a * fT - b * fR) * (0.5 / k.R);
    let m_flux = f.M * k.inv_Rh;
    let m_rot = (ar - al) * (k.rhoIO2 / (k.h * k.h));
    [
        flR * c - flT * s,
        flR * s + flT * c,
        m_flux + cross - m_rot,
        frR * c + frT * s,
        -(frR * s) + frT * c,
        -m_flux + cross + m_rot,
    ]
}

/// Collocated scheme, eq. (83): the residual of node i from nodes i-1, i, i+1, with the
/// equilibrium (61) expanded as in (69) (fluxes differentiated by the chain rule). The springs
/// and the load are nodal terms shared by both schemes and added by the assembly.
#[inline]
pub(crate) fn collocated_node<T: Real>(k: &Coeffs, qm: [T; 3], q0: [T; 3], qp: [T; 3]) -> [T; 3] {
    let (h, R) = (k.h, k.R);
    let d1 = |m: T, p: T| (p - m) * (0.5 / h);
    let d2 = |m: T, z: T, p: T| (p - z * 2.0 + m) * (1.0 / (h * h));
    let (u, w, alpha) = (q0[0], q0[1], q0[2]);
    let (u1, w1, al1) = (d1(qm[0], qp[0]), d1(qm[1], qp[1]), d1(qm[2], qp[2]));
    let (u2, w2, al2) = (d2(qm[0], q0[0], qp[0]), d2(qm[1], q0[1], qp[1]), d2(qm[2], q0[2], qp[2]));
    let a = u1 - w;
    let b = w1 + u + R;
    let a1 = u2 - w1;
    let b1 = u1 + w2;
    let f = section_forces(k, a, b, alpha, al1);
    // theta-derivatives of N, V, M by the chain rule.
    let gamma1 = a1 * f.ca + b1 * f.sa + al1 * f.eps;
    let eps1 = b1 * f.ca - a1 * f.sa - al1 * f.gamma;
    let q2_1 = (a * a1 + b * b1) * 2.0;
    let N1 = q2_1 * (k.EA_2R2 + k.EI3_2R4) - (al2 * f.eps + f.kp1 * eps1) * k.EI2_R3 + f.kp1 * al2 * k.EI_R2;
    let V1 = gamma1 * k.cV;
    let M1 = -(q2_1 * k.EI_R3) + (al2 * f.eps + f.kp1 * eps1) * k.EI_R2;
    let fR = f.V * f.ca - f.N * f.sa;
    let fT = f.V * f.sa + f.N * f.ca;
    let inv_R = 1.0 / R;
    // (69) with the rotation terms of (61).
    let rR = (V1 * f.ca - N1 * f.sa - f.kp1 * fT) * inv_R + b * (k.pb * inv_R) - (u2 - w1 * 2.0 - u - R) * k.rhoAO2;
    let rT = (V1 * f.sa + N1 * f.ca + f.kp1 * fR) * inv_R - a * (k.pb * inv_R) - (w2 + u1 * 2.0 - w) * k.rhoAO2;
    let rM = M1 * inv_R + (a * fT - b * fR) * inv_R - al2 * k.rhoIO2;
    [rR, rT, rM]
}

/// Staggered mid-point residual and its 6x6 Jacobian `jac[row][col]` (exact, forward-mode AD).
pub(crate) fn staggered_element_jac(k: &Coeffs, ql: [f64; 3], qr: [f64; 3]) -> ([f64; 6], [[f64; 6]; 6]) {
    let x = Dual::<6>::seed([ql[0], ql[1], ql[2], qr[0], qr[1], qr[2]]);
    value_and_jacobian(staggered_element(k, [x[0], x[1], x[2]], [x[3], x[4], x[5]]))
}

/// Collocated nodal residual and its 3x9 Jacobian (columns: nodes i-1, i, i+1).
pub(crate) fn collocated_node_jac(k: &Coeffs, qm: [f64; 3], q0: [f64; 3], qp: [f64; 3]) -> ([f64; 3], [[f64; 9]; 3]) {
    let x = Dual::<9>::seed([qm[0], qm[1], qm[2], q0[0], q0[1], q0[2], qp[0], qp[1], qp[2]]);
    value_and_jacobian(collocated_node(k, [x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]))
}
