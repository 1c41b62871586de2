//! The linearised ring as a [`LinearSystem`]: matrices, damping, the maps from inputs (base
//! force, wheel-centre displacement, road height) to forces and from the state to outputs, and
//! an optional road contact at the base.
#![allow(non_snake_case)]

use std::sync::{Arc, Mutex};

use super::block::{BlockCyclicLu, BlockCyclicMat};
use super::system::{IntegratorState, LinearSystem, Signals, Solve};
use crate::error::{Error, Result};
use crate::ring::matrices::Matrices;
use crate::ring::{frame, spec};
use crate::simd;
use crate::sparse::{CscMat, DOF, SparseLu};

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
        spec::ALPHA_M.check(self.alpha_m)?;
        spec::BETA_K.check(self.beta_k)?;
        Ok(())
    }
}

/// A unilateral road contact at the base node: a spring and a damper between the base and the
/// road that carry the stationary load and cannot pull.
///
/// With d = roadZ - (vertical base displacement) the closure of the gap from its stationary
/// value, the contact force is F = load + kContact d + cContact d' while F > 0 and zero
/// otherwise (lift-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Contact stiffness kContact, N/m.
    pub stiffness: f64,
    /// Contact damping cContact, N s/m.
    pub damping: f64,
}

impl Contact {
    pub fn validate(&self) -> Result<()> {
        spec::K_CONTACT.check(self.stiffness)?;
        spec::C_CONTACT.check(self.damping)?;
        Ok(())
    }
}

/// Configurations of a system with a road contact: the contact spring is absent (prescribed
/// base force, or lift-off) or present.
pub const OPEN: u8 = 0;
pub const CLOSED: u8 = 1;

impl Contact {
    /// Vertical displacement (up) of the base node from a state whose first two unknowns are
    /// the base node's (u, w): u_R(0) points down, u_theta(0) is horizontal.
    pub(crate) fn base_up(u: &[f64]) -> f64 {
        let (er, et) = (frame::e_r(0.0), frame::e_theta(0.0));
        u[0] * er[1] + u[1] * et[1]
    }

    /// The contact force load + k d + c d' (not clipped at zero), d = road - base, for the road
    /// height `road_z` (m) rising at `road_rate` (m/s).
    pub fn force(&self, load: f64, u: &[f64], v: &[f64], road_z: f64, road_rate: f64) -> f64 {
        let d = road_z - Self::base_up(u);
        let d_rate = road_rate - Self::base_up(v);
        load + self.stiffness * d + self.damping * d_rate
    }

    /// The configuration a state calls for: closed while the contact pushes.
    pub fn mode_for(&self, load: f64, u: &[f64], v: &[f64], road_z: f64, road_rate: f64) -> u8 {
        if self.force(load, u, v, road_z, road_rate) > 0.0 { CLOSED } else { OPEN }
    }

    /// The configuration at rest (u = v = 0) on a road at height `road_z`.
    pub fn initial_mode(&self, load: f64, road_z: f64) -> u8 {
        if load + self.stiffness * road_z > 0.0 { CLOSED } else { OPEN }
    }

    /// The part of the upward base force that is not proportional to the base motion (which the
    /// contact spring and damper add to K and C while closed) nor to the road's rate: the road
    /// at `road_z` moving the spring's far end (closed), or the stationary load released (open).
    pub fn input_force(&self, mode: u8, load: f64, road_z: f64) -> f64 {
        if mode == CLOSED { self.stiffness * road_z } else { -load }
    }

    /// The impulse of the upward base force of the damper's far end moved by the road by
    /// `road_dz` (closed), N s.
    pub fn input_impulse(&self, mode: u8, road_dz: f64) -> f64 {
        if mode == CLOSED { self.damping * road_dz } else { 0.0 }
    }

    /// Contact spring and damper (N/m, N s/m) in configuration `mode`.
    pub fn terms(contact: Option<Contact>, mode: u8) -> (f64, f64) {
        match (contact, mode) {
            (Some(c), CLOSED) => (c.stiffness, c.damping),
            _ => (0.0, 0.0),
        }
    }
}

/// The signals that drive the ring (vehicle frame: x forward, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RingInputs {
    /// Dynamic contact force on the ring's base node, N.
    pub base_fx: f64,
    pub base_fz: f64,
    /// Wheel-centre displacement from its stationary position, m.
    pub hub_x: f64,
    pub hub_z: f64,
    /// Road height under the contact point relative to its stationary level, m (with a road
    /// contact).
    pub road_z: f64,
}

impl Signals for RingInputs {
    const NAMES: &'static [&'static str] = &["baseFx", "baseFz", "hubX", "hubZ", "roadZ"];

    fn get(&self, k: usize) -> f64 {
        match k {
            0 => self.base_fx,
            1 => self.base_fz,
            2 => self.hub_x,
            3 => self.hub_z,
            4 => self.road_z,
            _ => panic!("the ring has {} inputs, not {}", Self::NAMES.len(), k + 1),
        }
    }

    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        RingInputs { base_fx: f(0), base_fz: f(1), hub_x: f(2), hub_z: f(3), road_z: f(4) }
    }
}

/// Outputs computed from the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingOutputs {
    /// Total force the ring exerts on the wheel centre (87): stationary plus dynamic part,
    /// including the sidewall dampers of betaK, N.
    pub hub_fx: f64,
    pub hub_fz: f64,
    /// Total radial and tangential displacement of the base node, m.
    pub base_u: f64,
    pub base_w: f64,
    /// Moment of the ring on the rim about the axle (y, positive in the sense of forward
    /// rolling): the tangential sidewall springs and their betaK dampers, N m.
    pub hub_my: f64,
    /// Mechanical energy of the perturbation, (v'Mv + u'Ku) / 2 times R dtheta, J.
    pub energy: f64,
    /// Road contact force (>= 0) with a road contact; the applied vertical base force
    /// (load + baseFz) otherwise, N.
    pub contact_force: f64,
}

/// M, C + D, K of the linearised ring with its input and output maps.
#[derive(Clone, Debug)]
pub struct LinearRing {
    pub matrices: Matrices,
    pub rayleigh: Rayleigh,
    pub contact: Option<Contact>,
    /// C + alphaM M + betaK K on the shared pattern.
    pub(crate) c_damped: CscMat<f64>,
    pub(crate) m_diag: Vec<f64>,
    pub(crate) c_blocks: BlockCyclicMat,
    pub(crate) k_blocks: BlockCyclicMat,
    /// Force per unit length per newton of base force (x, z): non-zero at node 0 only.
    pub(crate) base_unit: [[f64; 2]; 2],
    /// Force per unit length per metre of wheel-centre displacement (x, z).
    pub(crate) hub_unit: [Vec<f64>; 2],
    /// hub_unit divided by the mass per unit length: the velocity jump per metre of a sidewall
    /// damper impulse per unit betaK.
    hub_unit_per_mass: [Vec<f64>; 2],
    /// The damping forces (C + alphaM M + betaK K) of those velocity jumps (x, z), and of the
    /// velocity jump of a unit upward impulse at the base node: what the jump of an input
    /// changes in the balance, in O(n) (see `jump`).
    c_hub_per_mass: [Vec<f64>; 2],
    c_base_up_per_mass: Vec<f64>,
    /// Rows of the hub force map q -> force (x, z), N per unit q.
    pub(crate) g: [Vec<f64>; 2],
    /// The ring's rigid translation by 1 m in x and in z, as fields (d . u_R, d . u_theta, 0).
    pub(crate) translation: [Vec<f64>; 2],
    /// Hub force per metre of wheel-centre displacement at zero ring motion.
    pub(crate) s_hub: [[f64; 2]; 2],
    /// The stationary hub force (x, z), N.
    pub(crate) hub_static: [f64; 2],
    /// The row of the moment on the rim, q -> N m ([`crate::Ring::hub_moment_row`]), and its
    /// stationary value.
    pub(crate) g_my: Vec<f64>,
    pub(crate) hub_my_static: f64,
    /// R dtheta: converts per-unit-length nodal quantities to totals.
    pub(crate) r_dtheta: f64,
    /// The vehicle load (the stationary contact force), N.
    pub(crate) load: f64,
    /// max |u|, |w| of the stationary displacement, m.
    pub(crate) q_max: f64,
}

impl LinearRing {
    /// The ring loaded by prescribed base forces.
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
        let hub_unit_per_mass =
            hub_unit.clone().map(|h| h.iter().zip(&m_diag).map(|(f, m)| f / m).collect::<Vec<f64>>());
        let g = ring.hub_force_rows();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        // The hub force of the spring ends moved by d (ring at rest) is
        // sum (kR (d . u_R) u_R + ktheta (d . u_theta) u_theta) R dtheta = g . q_d, with q_d the
        // field (d . u_R, d . u_theta) at every node.
        let unit_field = |dx: f64, dz: f64| {
            let mut q = vec![0.0; ring.dim()];
            for i in 0..ring.nodes() {
                let (er, et) = (frame::e_r(ring.theta(i)), frame::e_theta(ring.theta(i)));
                q[DOF * i] = dx * er[0] + dz * er[1];
                q[DOF * i + 1] = dx * et[0] + dz * et[1];
            }
            q
        };
        let translation = [unit_field(1.0, 0.0), unit_field(0.0, 1.0)];
        let (ux, uz) = (&translation[0], &translation[1]);
        let s_hub = [[dot(&g[0], ux), dot(&g[0], uz)], [dot(&g[1], ux), dot(&g[1], uz)]];
        let hub_static = ring.hub_force(&matrices.q_stationary);
        // A uniform ring: sum over the nodes of d . u_theta vanishes, so moving the spring ends
        // adds no moment.
        let g_my = ring.hub_moment_row();
        let hub_my_static = dot(&g_my, &matrices.q_stationary);
        let c_blocks = BlockCyclicMat::from_csc(&layout, &c_damped);
        let k_blocks = BlockCyclicMat::from_csc(&layout, &matrices.K);
        let r_dtheta = ring.params().R * ring.params().dtheta();
        let load = ring.params().F;
        let q_max = matrices.q_stationary.chunks_exact(DOF).fold(0.0f64, |m, q| m.max(q[0].abs()).max(q[1].abs()));
        let damped = |x: &[f64]| {
            let mut y = vec![0.0; x.len()];
            c_blocks.mul_add_vec(1.0, x, &mut y);
            y
        };
        let c_hub_per_mass = [damped(&hub_unit_per_mass[0]), damped(&hub_unit_per_mass[1])];
        let mut up_per_mass = vec![0.0; m_diag.len()];
        up_per_mass[0] = base_unit[1][0] / m_diag[0];
        up_per_mass[1] = base_unit[1][1] / m_diag[1];
        let c_base_up_per_mass = damped(&up_per_mass);
        Ok(Self {
            matrices,
            rayleigh,
            contact: None,
            c_damped,
            m_diag,
            c_blocks,
            k_blocks,
            base_unit,
            hub_unit_per_mass,
            c_hub_per_mass,
            c_base_up_per_mass,
            hub_unit,
            g,
            translation,
            s_hub,
            hub_static,
            g_my,
            hub_my_static,
            r_dtheta,
            load,
            q_max,
        })
    }

    /// Vertical hub force per metre of vertical wheel-centre displacement with the ring held,
    /// pi R (kR + ktheta), N/m.
    pub fn s_hub_zz(&self) -> f64 {
        self.s_hub[1][1]
    }

    // The maps a system built on the ring (such as a vehicle coupled at the wheel centre) needs.

    /// R dtheta, m: converts the per-unit-length nodal quantities (mass, forces) to totals.
    pub fn r_dtheta(&self) -> f64 {
        self.r_dtheta
    }

    /// The vehicle load, the stationary contact force, N.
    pub fn load(&self) -> f64 {
        self.load
    }

    /// C + alphaM M + betaK K (C the gyroscopic matrix), on the pattern of K.
    pub fn damped_gyroscopic(&self) -> &CscMat<f64> {
        &self.c_damped
    }

    /// The force per unit length per newton of base force in x and in z: non-zero at the base
    /// node's (u, w) only.
    pub fn base_unit(&self) -> [[f64; 2]; 2] {
        self.base_unit
    }

    /// The forces per unit length of the sidewall springs' far ends moved by 1 m in x and in z.
    pub fn hub_unit(&self) -> &[Vec<f64>; 2] {
        &self.hub_unit
    }

    /// The rows of the hub force map (87), q -> force in x and in z, N per unit q.
    pub fn hub_force_rows(&self) -> &[Vec<f64>; 2] {
        &self.g
    }

    /// The stationary hub force (x, z), N.
    pub fn hub_static(&self) -> [f64; 2] {
        self.hub_static
    }

    /// The same ring standing on a road through a unilateral contact spring and damper.
    pub fn with_contact(mut self, contact: Contact) -> Result<Self> {
        contact.validate()?;
        self.contact = Some(contact);
        Ok(self)
    }

    /// The contact spring and damper per unit length at the base node's radial row, or zero.
    fn contact_terms(&self, mode: u8) -> (f64, f64) {
        let (k, c) = Contact::terms(self.contact, mode);
        (k / self.r_dtheta, c / self.r_dtheta)
    }

    /// The effective matrix a M + b C + c K in configuration `mode`, on the shared pattern.
    pub fn effective_matrix(&self, mode: u8, a: f64, b: f64, c: f64) -> CscMat<f64> {
        let m = &self.matrices;
        let mut keff = CscMat::linear_combination(&[(a, &m.M), (b, &self.c_damped), (c, &m.K)]);
        let (kc, cc) = self.contact_terms(mode);
        if kc != 0.0 || cc != 0.0 {
            keff.add(0, 0, c * kc + b * cc);
        }
        keff
    }
}

impl LinearSystem for LinearRing {
    type Inputs = RingInputs;
    type Outputs = RingOutputs;

    fn dim(&self) -> usize {
        self.m_diag.len()
    }

    fn mass(&self) -> &[f64] {
        &self.m_diag
    }

    fn damping_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.c_blocks.mul_add_vec(s, x, y);
        let (_, cc) = self.contact_terms(mode);
        y[0] += s * cc * x[0];
    }

    fn stiffness_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.k_blocks.mul_add_vec(s, x, y);
        let (kc, _) = self.contact_terms(mode);
        y[0] += s * kc * x[0];
    }

    /// K u + (C + alphaM M + betaK K) v in one pass over the block rows (both products at once).
    fn internal_force_add(&self, mode: u8, s: f64, u: &[f64], v: &[f64], y: &mut [f64]) {
        BlockCyclicMat::mul_add_pair(s, &self.k_blocks, u, &self.c_blocks, v, y);
        let (kc, cc) = self.contact_terms(mode);
        y[0] += s * (kc * u[0] + cc * v[0]);
    }

    /// Base force at node 0 and the sidewall spring ends moved by the hub displacement; with a
    /// road contact, the road moving the far end of the contact spring (closed) or the
    /// stationary load released (lift-off).
    fn forcing_add(&self, mode: u8, s: f64, inputs: &RingInputs, y: &mut [f64]) {
        self.hub_add(s * inputs.hub_x, s * inputs.hub_z, y);
        for (k, yk) in y.iter_mut().take(2).enumerate() {
            *yk += s * (inputs.base_fx * self.base_unit[0][k] + inputs.base_fz * self.base_unit[1][k]);
        }
        if let Some(c) = self.contact {
            self.base_up_add(s * c.input_force(mode, self.load, inputs.road_z), y);
        }
    }

    /// With betaK, the sidewall dampers' far ends moved with the wheel centre; with a road
    /// contact (closed), the contact damper's far end moved with the road.
    fn velocity_impulse(&self, mode: u8, delta: &RingInputs, dv: &mut [f64]) -> bool {
        let bk = self.rayleigh.beta_k;
        let (dx, dz) = (bk * delta.hub_x, bk * delta.hub_z);
        let road = self.contact.map_or(0.0, |c| c.input_impulse(mode, delta.road_z));
        if dx == 0.0 && dz == 0.0 && road == 0.0 {
            return false;
        }
        let (hx, hz) = (&self.hub_unit_per_mass[0][..dv.len()], &self.hub_unit_per_mass[1][..dv.len()]);
        for i in 0..dv.len() {
            dv[i] = dx * hx[i] + dz * hz[i];
        }
        // The road's impulse is upward at the base node: radially inward, base_unit[1] per N s.
        let up = self.base_unit[1];
        dv[0] += road * up[0] / self.m_diag[0];
        dv[1] += road * up[1] / self.m_diag[1];
        true
    }

    /// The jump in one pass over the unknowns: the sidewall springs' far ends moved by the
    /// change of (hubX, hubZ) and their dampers' impulse, then the base node's share (base
    /// force, contact spring and damper).
    fn jump(&self, mode: u8, from: &RingInputs, to: &RingInputs, v: &mut [f64], a: &mut [f64]) {
        let d = RingInputs::delta(from, to);
        let bk = self.rayleigh.beta_k;
        let (ix, iz) = (bk * d.hub_x, bk * d.hub_z);
        let road = self.contact.map_or(0.0, |c| c.input_impulse(mode, d.road_z));
        let n = v.len();
        let m = &self.m_diag[..n];
        if d.hub_x != 0.0 || d.hub_z != 0.0 || road != 0.0 {
            let (hx, hz) = (&self.hub_unit[0][..n], &self.hub_unit[1][..n]);
            let (px, pz) = (&self.hub_unit_per_mass[0][..n], &self.hub_unit_per_mass[1][..n]);
            let (cx, cz, cr) =
                (&self.c_hub_per_mass[0][..n], &self.c_hub_per_mass[1][..n], &self.c_base_up_per_mass[..n]);
            for i in 0..n {
                v[i] += ix * px[i] + iz * pz[i];
                a[i] += (d.hub_x * hx[i] + d.hub_z * hz[i] - (ix * cx[i] + iz * cz[i] + road * cr[i])) / m[i];
            }
        }
        let (ux, up) = (self.base_unit[0], self.base_unit[1]);
        let mut f = [d.base_fx * ux[0] + d.base_fz * up[0], d.base_fx * ux[1] + d.base_fz * up[1]];
        if let Some(c) = self.contact {
            let df = c.input_force(mode, self.load, to.road_z) - c.input_force(mode, self.load, from.road_z);
            f = [f[0] + df * up[0], f[1] + df * up[1]];
        }
        // The road's impulse is upward at the base node; the contact damper (closed) acts on
        // the radial velocity jump there, as in `damping_mul_add`.
        let dv_road = [road * up[0] / m[0], road * up[1] / m[1]];
        let dv0 = ix * self.hub_unit_per_mass[0][0] + iz * self.hub_unit_per_mass[1][0] + dv_road[0];
        let (_, cc) = self.contact_terms(mode);
        v[0] += dv_road[0];
        v[1] += dv_road[1];
        a[0] += (f[0] - cc * dv0) / m[0];
        a[1] += f[1] / m[1];
    }

    fn factorise(&self, mode: u8, a: f64, b: f64, c: f64) -> Result<Arc<dyn Solve>> {
        let keff = self.effective_matrix(mode, a, b, c);
        let ring = &self.matrices.ring;
        match BlockCyclicLu::factor(&BlockCyclicMat::from_csc(ring.layout(), &keff)) {
            Ok(lu) => Ok(Arc::new(lu)),
            Err(_) => Ok(Arc::new(Mutex::new(SparseLu::with_symbolic(ring.symbolic().clone(), &keff)?))),
        }
    }

    fn initial_mode(&self, inputs: &RingInputs) -> u8 {
        self.contact.map_or(OPEN, |c| c.initial_mode(self.load, inputs.road_z))
    }

    fn mode_for(&self, mode: u8, u: &[f64], v: &[f64], inputs: &RingInputs, rates: &RingInputs) -> u8 {
        self.contact.map_or(mode, |c| c.mode_for(self.load, u, v, inputs.road_z, rates.road_z))
    }

    /// The total deformation (stationary plus vibration, without the rigid translation by the
    /// wheel centre) must stay within R/2, the range of the linear sidewall springs (56).
    fn check_state(&self, u: &[f64], u_max: f64, inputs: &RingInputs) -> Result<()> {
        let limit = 0.5 * self.matrices.ring.params().R;
        // Quick bound: |u - u_d + q| <= max |u| + |d| + max |q|.
        if u_max + inputs.hub_x.abs() + inputs.hub_z.abs() + self.q_max <= limit {
            return Ok(());
        }
        let (deformation, node) = self.deformation(u, inputs, true);
        if deformation.is_finite() && deformation <= limit {
            Ok(())
        } else {
            Err(Error::Invalid(format!(
                "displacement {deformation:.4} m at node {node} exceeds R/2 = {limit:.4} m: outside the model's range \
                 (the inputs, or a growing vibration, are too large for the linearised ring)"
            )))
        }
    }

    fn outputs(&self, st: &IntegratorState<RingInputs>) -> RingOutputs {
        RingOutputs { energy: self.energy(&st.u, &st.v, &st.inputs), ..self.outputs_lean(st) }
    }

    fn outputs_lean(&self, st: &IntegratorState<RingInputs>) -> RingOutputs {
        let (u, v) = (&st.u[..], &st.v[..]);
        let bk = self.rayleigh.beta_k;
        let (dx, dz) = (st.inputs.hub_x + bk * st.rates.hub_x, st.inputs.hub_z + bk * st.rates.hub_z);
        // g . (u + betaK v) for the hub force rows (87) and the moment's, in one pass.
        let rows = [&self.g[0][..], &self.g[1][..], &self.g_my[..]];
        let [gx, gz, gm] = simd::dots_of_sum(rows, u, bk, v);
        let hub = |k: usize, g: f64| self.hub_static[k] + g - self.s_hub[k][0] * dx - self.s_hub[k][1] * dz;
        let q = &self.matrices.q_stationary;
        let contact_force = match self.contact {
            Some(c) if st.mode == CLOSED => c.force(self.load, u, v, st.inputs.road_z, st.rates.road_z).max(0.0),
            Some(_) => 0.0,
            None => self.load + st.inputs.base_fz,
        };
        RingOutputs {
            hub_fx: hub(0, gx),
            hub_fz: hub(1, gz),
            base_u: q[0] + u[0],
            base_w: q[1] + u[1],
            hub_my: self.hub_my_static + gm,
            energy: f64::NAN,
            contact_force,
        }
    }
}

impl LinearRing {
    /// y += the forces per unit length of the sidewall springs' far ends moved by (dx, dz) m.
    fn hub_add(&self, dx: f64, dz: f64, y: &mut [f64]) {
        if dx == 0.0 && dz == 0.0 {
            return;
        }
        let (hx, hz) = (&self.hub_unit[0][..y.len()], &self.hub_unit[1][..y.len()]);
        for i in 0..y.len() {
            y[i] += dx * hx[i] + dz * hz[i];
        }
    }

    /// y += an upward force f at the base node, N (radially inward: base_unit[1] per newton).
    fn base_up_add(&self, f: f64, y: &mut [f64]) {
        let up = self.base_unit[1];
        y[0] += f * up[0];
        y[1] += f * up[1];
    }

    /// The time derivative of the hub force (x, z), N/s, in state `st` with the inputs' first
    /// and second derivatives `rates`, `rates2`:
    /// d/dt [g . (u + betaK v) - S (d + betaK d')] = g . (v + betaK a) - S (d' + betaK d''), with
    /// the physical acceleration a = a_state + M^-1 B d' (the state's acceleration excludes the
    /// rate forces, which act as impulses; see [`LinearSystem::velocity_impulse`]). Exact for
    /// Newmark, whose state acceleration is the physical one; for generalised-alpha, a is the
    /// algorithmic acceleration (second-order close).
    pub fn hub_force_rate(
        &self,
        st: &IntegratorState<RingInputs>,
        rates: &RingInputs,
        rates2: &RingInputs,
    ) -> [f64; 2] {
        let bk = self.rayleigh.beta_k;
        let n = st.u.len();
        let mut a = st.a.clone();
        let mut dv = vec![0.0; n];
        if self.velocity_impulse(st.mode, rates, &mut dv) {
            a.iter_mut().zip(&dv).for_each(|(x, d)| *x += d);
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (r, r2) = (rates, rates2);
        std::array::from_fn(|k| {
            dot(&self.g[k], &st.v) + bk * dot(&self.g[k], &a)
                - self.s_hub[k][0] * (r.hub_x + bk * r2.hub_x)
                - self.s_hub[k][1] * (r.hub_z + bk * r2.hub_z)
        })
    }

    /// The largest |u| or |w| of the deformation at any node (the vibration u without the rigid
    /// translation by the wheel-centre inputs; plus the stationary displacement if `total`), m,
    /// and the node.
    pub fn deformation(&self, u: &[f64], inputs: &RingInputs, total: bool) -> (f64, usize) {
        let q = &self.matrices.q_stationary;
        let (tx, tz) = (&self.translation[0][..u.len()], &self.translation[1][..u.len()]);
        let (dx, dz) = (inputs.hub_x, inputs.hub_z);
        let mut worst = (0.0f64, 0usize);
        for i in 0..u.len() / DOF {
            let mut m = 0.0f64;
            for k in DOF * i..DOF * i + 2 {
                let mut d = u[k] - (dx * tx[k] + dz * tz[k]);
                if total {
                    d += q[k];
                }
                m = m.max(d.abs());
            }
            if m.is_nan() || m > worst.0 {
                worst = (m, i);
            }
        }
        worst
    }

    /// An upper bound of [`LinearRing::deformation`] without the stationary part: max |u_i| +
    /// |hubX| + |hubZ| (the translation fields' entries are components of unit vectors), m.
    pub fn deformation_bound(&self, u: &[f64], inputs: &RingInputs) -> f64 {
        let u_max = simd::vectorized(
            #[inline(always)]
            || simd::max_abs(u),
        );
        u_max + inputs.hub_x.abs() + inputs.hub_z.abs()
    }

    /// Mechanical energy of the vibration, J: (v'Mv + (u - u_d)'K(u - u_d)) / 2 R dtheta, with
    /// u_d the rigid translation of the ring by the wheel-centre displacement (hubX, hubZ) (it
    /// leaves every spring, internal and pressure force unchanged: K u_d = f_hub), so that a ring
    /// carried along by its wheel centre has no energy. The contact spring is not included.
    pub fn energy(&self, u: &[f64], v: &[f64], inputs: &RingInputs) -> f64 {
        let kinetic: f64 = v.iter().zip(&self.m_diag).map(|(vi, m)| m * vi * vi).sum();
        let du: Vec<f64> = u
            .iter()
            .zip(&self.translation[0])
            .zip(&self.translation[1])
            .map(|((ui, tx), tz)| ui - inputs.hub_x * tx - inputs.hub_z * tz)
            .collect();
        let mut ku = vec![0.0; u.len()];
        self.k_blocks.mul_add_vec(1.0, &du, &mut ku);
        let potential: f64 = du.iter().zip(&ku).map(|(a, b)| a * b).sum();
        0.5 * (kinetic + potential) * self.r_dtheta
    }
}
