//! The linearised ring rolling on the road through the footprint contact: the ring's M, C, K
//! about its stationary state on the road (without the contact's stiffness), and the contact
//! forces of the total displacement evaluated at the end of every step.
//!
//! M a + (C + D) v + K u = f(inputs) + E (phi(q_s + u, v, t) - phi_s), with phi the nodal contact
//! forces of the candidate nodes (the lower part of the ring, selected by E) and phi_s their
//! stationary value. With the step's effective matrix A factorised once per step size
//! (without contact), the new acceleration is a = a0 + A^-1 E (phi(a) - phi_s), a0 = A^-1 rhs.
//! Restricted to the candidate dofs S this is a small system, a_S = a0_S + G (phi(a_S) - phi_s)
//! with G = E' A^-1 E (computed once per step size, one solve per candidate dof), solved by
//! semi-smooth Newton from the acceleration at the start of the step: the active set and the
//! normals at each iterate, the Newton matrix I - G Phi (Phi = beta dt^2 dphi/du + gamma dt
//! dphi/dv, non-zero on the active nodes only) reduced by the capacitance form to the active
//! dofs, its factorisation kept for the step's next iterations while the active dofs repeat and
//! the iterations converge fast (a chord iteration), a backtracking line search on the residual.
//! The step is accepted when the residual stands for less than 1e-5 of the tread layer in
//! displacement; then a = a0 + A^-1 E (phi - phi_s), from the columns of A^-1 E kept with G for a
//! small ring, else one more solve. No factorisation of the full matrix after the first step of
//! a step size, whatever the active set; no allocation in a step or in its outputs once their
//! vectors have grown (`fmu/ringtire-cdylib/tests/no_allocation.rs`).
#![allow(non_snake_case)]

use std::sync::{Arc, Mutex, RwLock};

use super::ring::{LinearRing, RingInputs, RingOutputs};
use super::system::{EndOfStep, IntegratorState, LinearSystem, Signals, Solve};
use crate::contact::footprint::{self, Placement, PointForce, Screen};
use crate::contact::road::RoadCurve;
use crate::contact::stationary::RoadState;
use crate::error::{Error, Result};
use crate::sparse::DOF;

/// How far the clearances recorded at a step's first iterate are measured, as a fraction of the
/// tread layer: an element at least this far from the road is skipped by the later iterates
/// while the displacement since the first stays below its clearance (which changes no result).
const SCREEN_MARGIN: f64 = 0.5;

/// Most semi-smooth Newton iterations of the contact in one step.
pub const MAX_CONTACT_ITERATIONS: usize = 50;

/// The ring on the road with the footprint contact, as a [`LinearSystem`].
pub struct FootprintRing {
    pub ring: LinearRing,
    pub state: RoadState,
    /// Road speed v, m/s: the road coordinate under the wheel centre is s0 + v (t - t0).
    pub road_speed: f64,
    /// The time t0 at which the wheel centre is at s0 (the stationary state's place), s.
    pub start_time: f64,
    /// Candidate elements and their nodes; the candidate dofs are (u, w) of those nodes.
    elements: Vec<usize>,
    nodes: Vec<usize>,
    /// Position of a node in `nodes` (usize::MAX if not a candidate).
    local: Vec<usize>,
    /// The stationary contact forces on the candidate dofs.
    phi_static: Vec<f64>,
    /// The elements just outside the candidate zone, watched for contact.
    border: Vec<usize>,
    /// The road the contact sees now: the stationary state's, or one fed while the ring runs
    /// ([`FootprintRing::set_road`]), never higher than `top`.
    road: RwLock<Arc<RoadCurve>>,
    /// The highest road height the candidate zone covers, m.
    top: f64,
    cache: Mutex<Vec<Arc<StepData>>>,
    /// The steps' scratch vectors, one set per step in progress (taken and given back).
    spare: Mutex<Vec<Workspace>>,
}

/// The vectors a step's contact iteration works in, kept between steps (no allocation in a
/// step once they have grown).
#[derive(Default)]
struct Workspace {
    b: Vec<f64>,
    a_s: Vec<f64>,
    a_first: Vec<f64>,
    a_try: Vec<f64>,
    phi: Vec<f64>,
    trial_phi: Vec<f64>,
    rho: Vec<f64>,
    rho_try: Vec<f64>,
    dphi: Vec<f64>,
    clearance: Vec<f64>,
    no_skip: Vec<bool>,
    skip: Vec<bool>,
    contacts: Vec<PointForce>,
    trial_contacts: Vec<PointForce>,
    act: Vec<usize>,
    held: Held,
    psi: Vec<f64>,
    y: Vec<f64>,
    /// The penetration profile of [`FootprintRing::contact_length`].
    profile: Vec<(f64, f64)>,
}

/// Per step size: G = E' A^-1 E, the block of A^-1 on the candidate dofs, row-major (`g`) and
/// column-major (`gt`: its columns contiguous, for the products G x over a few columns), and
/// G phi_s; for a system of at most [`Z_SIZE_MAX`] entries, Z = A^-1 E itself (column-major)
/// and Z phi_s.
struct StepData {
    dt: f64,
    n: usize,
    scale: f64,
    g: Vec<f64>,
    gt: Vec<f64>,
    g_static: Vec<f64>,
    z: Option<(Vec<f64>, Vec<f64>)>,
}

/// Largest A^-1 E kept (entries, 8 bytes each: 1 MiB, within a core's L2 cache).
const Z_SIZE_MAX: usize = 1 << 17;

/// Most non-zero contact forces for which the step's correction A^-1 E (phi - phi_s) is taken
/// as the combination of the columns of Z rather than a solve: a solve of the block-cyclic
/// factors costs about 50 instructions per dof (callgrind, N = 128 and 512), a column of Z
/// about 1.3 per dof.
const Z_COLUMNS_MAX: usize = 32;

/// y += a x.
#[inline]
fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += a * x);
}

/// The outputs: the ring's, and the contact's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintOutputs {
    pub ring: RingOutputs,
    /// Total contact force on the ring (x, z), N.
    pub contact_force: [f64; 2],
    /// Active contact points.
    pub active_points: usize,
    /// Largest penetration of the tread layer, m.
    pub max_penetration: f64,
}

impl FootprintRing {
    /// The ring linearised about `state` (its stationary state on the road) with Rayleigh
    /// damping, rolling at `road_speed` m/s (None: Omega R).
    pub fn new(state: RoadState, rayleigh: super::ring::Rayleigh, road_speed: Option<f64>) -> Result<Self> {
        Self::covering(state, rayleigh, road_speed, f64::NEG_INFINITY)
    }

    /// The same with a candidate zone that covers roads up to `top` m (above the stationary
    /// road's highest point), for a road fed later with [`FootprintRing::set_road`].
    pub fn covering(
        state: RoadState,
        rayleigh: super::ring::Rayleigh,
        road_speed: Option<f64>,
        top: f64,
    ) -> Result<Self> {
        let p = *state.ring.params();
        let v = road_speed.unwrap_or(p.Omega * p.R);
        if !v.is_finite() || v.abs() > 1e3 {
            return Err(Error::Invalid(format!("road speed = {v} m/s is outside the allowed range [-1000, 1000] m/s")));
        }
        let matrices = state.ring.linearise(&state.stationary());
        let ring = LinearRing::new(matrices, rayleigh)?;
        let g = &state.geometry;
        // Candidates: where the road can reach the ring, the road's highest point below the wheel
        // centre plus a margin for the vibration.
        let top = state.on_road.road.height_range().0.max(top);
        if top >= state.height - 0.5 * p.R {
            return Err(Error::Invalid(format!(
                "road height {top} m is outside the allowed range: below the wheel centre's height minus R/2, {} m",
                state.height - 0.5 * p.R
            )));
        }
        let reach = p.R + g.offset - (state.height - top);
        let margin = (0.02 * p.R).max(4.0 * g.offset).max(state.deflection());
        let elements = g.lower_elements(reach + margin);
        let n = p.nodes;
        let mut nodes: Vec<usize> = elements.iter().flat_map(|&l| [l, (l + 1) % n]).collect();
        nodes.sort_unstable();
        nodes.dedup();
        if elements.len() >= n / 2 {
            return Err(Error::Invalid(format!(
                "the road reaches {} of the ring's {n} elements (at most half allowed): the road rises too close to the wheel centre",
                elements.len()
            )));
        }
        let mut local = vec![usize::MAX; n];
        for (k, &i) in nodes.iter().enumerate() {
            local[i] = k;
        }
        let mut all = vec![0.0; n * DOF];
        footprint::add_nodal_forces(g, &state.contacts, &mut all);
        for (i, f) in all.chunks_exact(DOF).enumerate() {
            if local[i] == usize::MAX && (f[0] != 0.0 || f[1] != 0.0) {
                return Err(Error::Invalid(format!("stationary contact at node {i}, outside the candidate zone")));
            }
        }
        let phi_static = nodes.iter().flat_map(|&i| [all[DOF * i], all[DOF * i + 1]]).collect();
        let first = elements.iter().copied().find(|&l| !elements.contains(&((l + n - 1) % n))).unwrap_or(0);
        let last = elements.iter().copied().find(|&l| !elements.contains(&((l + 1) % n))).unwrap_or(0);
        let border = vec![(first + n - 1) % n, (last + 1) % n];
        let road = RwLock::new(state.on_road.road.clone());
        Ok(Self {
            road,
            top,
            ring,
            state,
            road_speed: v,
            start_time: 0.0,
            elements,
            nodes,
            local,
            phi_static,
            border,
            cache: Mutex::new(Vec::new()),
            spare: Mutex::new(Vec::new()),
        })
    }

    /// The same with the wheel centre at the stationary state's place at time `t0` (s) instead
    /// of 0.
    pub fn with_start_time(mut self, t0: f64) -> Self {
        self.start_time = t0;
        self
    }

    /// The road the contact sees now.
    pub fn road(&self) -> Arc<RoadCurve> {
        self.road.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Feeds a new road (the same coordinate s as the stationary state's): refused if it rises
    /// above the height the candidate zone covers ([`FootprintRing::covering`]).
    pub fn set_road(&self, road: Arc<RoadCurve>) -> Result<()> {
        let (top, _) = road.height_range();
        if top > self.top {
            return Err(Error::Invalid(format!(
                "road height {top} m is outside the allowed range: at most {} m, the highest road the contact zone \
                 was prepared for",
                self.top
            )));
        }
        *self.road.write().unwrap_or_else(|e| e.into_inner()) = road;
        Ok(())
    }

    /// The range of x (m, from the wheel centre) the candidate elements span at the stationary
    /// state: where the road can touch the ring.
    pub fn reach_x(&self) -> (f64, f64) {
        let (g, q) = (&self.state.geometry, &self.state.q);
        let mut range = (f64::INFINITY, f64::NEG_INFINITY);
        for &l in &self.elements {
            let (a, b) = g.element_nodes(l);
            let (dl, dr) = (g.node_vector(q, a), g.node_vector(q, b));
            for k in 0..=g.points {
                let x = if k < g.points {
                    g.position(l * g.points + k, dl, dr)[0]
                } else {
                    g.position(l * g.points, dr, dr)[0]
                };
                range = (range.0.min(x), range.1.max(x));
            }
        }
        range
    }

    /// Number of candidate dofs (2 per candidate node).
    pub fn candidate_dofs(&self) -> usize {
        2 * self.nodes.len()
    }

    /// Where the road is at time t.
    pub fn placement(&self, t: f64) -> Placement {
        Placement {
            s: self.state.on_road.s + self.road_speed * (t - self.start_time),
            height: self.state.height,
            velocity: [self.road_speed, 0.0],
        }
    }

    /// The contact points of the candidate elements at time t for the vibration (u, v), into
    /// `out` (cleared first).
    pub fn contacts(&self, t: f64, u: &[f64], v: &[f64], out: &mut Vec<PointForce>) {
        let (g, q) = (&self.state.geometry, &self.state.q);
        let total = |i: usize| {
            let a = g.node_vector(q, i);
            let b = g.node_vector(u, i);
            [a[0] + b[0], a[1] + b[1]]
        };
        out.clear();
        self.state.footprint().contacts_with(
            g,
            &self.road(),
            &self.placement(t),
            &total,
            &|i| g.node_vector(v, i),
            &self.elements,
            out,
        );
    }

    /// The total contact force on the ring (x, z) at time t for the vibration (u, v), N.
    pub fn contact_force(&self, t: f64, u: &[f64], v: &[f64]) -> [f64; 2] {
        self.with_workspace(|ws| {
            self.contacts(t, u, v, &mut ws.contacts);
            footprint::total_force(&self.state.geometry, &ws.contacts)
        })
    }

    /// Runs `f` in a workspace from the pool (taken and given back: its vectors keep their
    /// capacity, so that a step and its outputs allocate nothing once they have grown).
    fn with_workspace<R>(&self, f: impl FnOnce(&mut Workspace) -> R) -> R {
        let mut ws = self.spare.lock().unwrap_or_else(|e| e.into_inner()).pop().unwrap_or_default();
        let result = f(&mut ws);
        self.spare.lock().unwrap_or_else(|e| e.into_inner()).push(ws);
        result
    }

    /// The loaded radius at time t with the wheel centre moved by the inputs: its height above
    /// the road under it, m.
    pub fn loaded_radius(&self, t: f64, inputs: &RingInputs) -> f64 {
        let p = self.placement(t);
        p.height + inputs.hub_z - self.road().height(p.s + inputs.hub_x)
    }

    /// The contact patches' length along x at time t for the vibration u, m (as
    /// [`RoadState::contact_length`]: the penetration of the candidate elements' contact
    /// points, each patch end interpolated where it crosses zero).
    pub fn contact_length(&self, t: f64, u: &[f64]) -> f64 {
        let (g, q) = (&self.state.geometry, &self.state.q);
        let placement = self.placement(t);
        let road = self.road();
        let total = |i: usize| {
            let (a, b) = (g.node_vector(q, i), g.node_vector(u, i));
            [a[0] + b[0], a[1] + b[1]]
        };
        let radius = 4.0 * g.offset + self.state.deflection().abs();
        self.with_workspace(|ws| {
            let profile = &mut ws.profile;
            profile.clear();
            for &l in &self.elements {
                let (a, b) = g.element_nodes(l);
                let (dl, dr) = (total(a), total(b));
                for k in 0..g.points {
                    let x = g.position(l * g.points + k, dl, dr);
                    let (s, z) = (placement.s + x[0], placement.height + x[1]);
                    profile.push((x[0], road.closest(s, z, radius).map_or(-radius, |c| g.offset - c.distance)));
                }
            }
            profile.sort_by(|a, b| a.0.total_cmp(&b.0));
            crate::contact::stationary::patch_length(profile)
        })
    }

    /// G for the step `dt` of the system factorised in `factor`, of dimension `n` (the ring's
    /// dofs first), whose ring rows carry the contact forces times `scale`.
    fn step_data(&self, dt: f64, factor: &dyn Solve, n: usize, scale: f64) -> Result<Arc<StepData>> {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(d) = cache.iter().find(|d| d.dt == dt && d.n == n && d.scale == scale) {
            return Ok(d.clone());
        }
        let m = self.candidate_dofs();
        let mut g = vec![0.0; m * m];
        let mut gt = vec![0.0; m * m];
        let mut z = if n * m <= Z_SIZE_MAX { Some(Vec::with_capacity(n * m)) } else { None };
        let mut col = vec![0.0; n];
        for j in 0..m {
            col.iter_mut().for_each(|x| *x = 0.0);
            col[self.dof(j)] = scale;
            factor.solve_in_place(&mut col)?;
            for i in 0..m {
                g[i * m + j] = col[self.dof(i)];
                gt[j * m + i] = col[self.dof(i)];
            }
            if let Some(z) = &mut z {
                z.extend_from_slice(&col);
            }
        }
        let mut g_static = vec![0.0; m];
        let mut z_static = vec![0.0; n];
        for (j, &f) in self.phi_static.iter().enumerate() {
            if f != 0.0 {
                axpy(&mut g_static, f, &gt[j * m..(j + 1) * m]);
                if let Some(z) = &z {
                    axpy(&mut z_static, f, &z[j * n..(j + 1) * n]);
                }
            }
        }
        let z = z.map(|z| (z, z_static));
        let d = Arc::new(StepData { dt, n, scale, g, gt, g_static, z });
        if cache.len() >= 6 {
            cache.remove(0);
        }
        cache.push(d.clone());
        Ok(d)
    }

    /// The global index of candidate dof j.
    #[inline]
    fn dof(&self, j: usize) -> usize {
        DOF * self.nodes[j / 2] + j % 2
    }

    /// The contact forces phi on the candidate dofs of the points `f`.
    fn phi(&self, f: &[PointForce], out: &mut [f64]) {
        let g = &self.state.geometry;
        let w = 1.0 / g.points as f64;
        out.iter_mut().for_each(|x| *x = 0.0);
        for p in f {
            let (l, k) = (p.index / g.points, p.index % g.points);
            let (a, b) = g.element_nodes(l);
            let xi = g.xi(k);
            let fv = [p.force * p.normal[0] * w, p.force * p.normal[1] * w];
            for (node, weight) in [(a, 1.0 - xi), (b, xi)] {
                let c = g.to_node(fv, node);
                let j = 2 * self.local[node];
                out[j] += weight * c[0];
                out[j + 1] += weight * c[1];
            }
        }
    }

    /// The contact forces phi at the candidate dofs' acceleration a_S (into `phi`, with the
    /// contact points into `contacts`) and the residual rho = a_S - a0_S - G (phi - phi_s) =
    /// a_S - b - G phi (into `rho`), for `b` = a0_S - G phi_s and `gt` G column-major.
    #[allow(clippy::too_many_arguments)]
    fn contact_residual<I: Signals>(
        &self,
        step: &EndOfStep<'_, I>,
        gt: &[f64],
        b: &[f64],
        a_s: &[f64],
        placement: &Placement,
        road: &RoadCurve,
        screen: &mut Screen<'_>,
        contacts: &mut Vec<PointForce>,
        phi: &mut [f64],
        rho: &mut [f64],
    ) {
        let m = b.len();
        let (bdt2, gdt) = (step.beta * step.dt * step.dt, step.gamma * step.dt);
        let (geom, q) = (&self.state.geometry, &self.state.q);
        let node_q = |i: usize| {
            let j = 2 * self.local[i];
            let u = step.u_tilde[DOF * i] + bdt2 * a_s[j];
            let w = step.u_tilde[DOF * i + 1] + bdt2 * a_s[j + 1];
            let s = geom.node_vector(q, i);
            let b = geom.basis(i);
            [s[0] + b[0][0] * u + b[0][1] * w, s[1] + b[1][0] * u + b[1][1] * w]
        };
        let node_v = |i: usize| {
            let j = 2 * self.local[i];
            let u = step.v_tilde[DOF * i] + gdt * a_s[j];
            let w = step.v_tilde[DOF * i + 1] + gdt * a_s[j + 1];
            let b = geom.basis(i);
            [b[0][0] * u + b[0][1] * w, b[1][0] * u + b[1][1] * w]
        };
        contacts.clear();
        self.state.footprint().contacts_screened(
            geom,
            road,
            placement,
            &node_q,
            &node_v,
            &self.elements,
            screen,
            contacts,
        );
        self.phi(contacts, phi);
        rho.iter_mut().zip(a_s.iter().zip(b)).for_each(|(r, (x, y))| *r = x - y);
        for (j, &f) in phi.iter().enumerate() {
            if f != 0.0 {
                axpy(rho, -f, &gt[j * m..(j + 1) * m]);
            }
        }
    }
}

impl RoadState {
    /// The footprint contact of this state.
    pub fn footprint(&self) -> &crate::contact::Footprint {
        &self.on_road.footprint
    }
}

/// LU factors of the small dense matrix `a` (n x n, row-major) in place, partial pivoting, the
/// row exchanges into `piv`.
fn lu_factor(a: &mut [f64], n: usize, piv: &mut Vec<usize>) -> Result<()> {
    piv.clear();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs())).unwrap_or(c);
        if !(a[p * n + c].abs() > 0.0 && a[p * n + c].is_finite()) {
            return Err(Error::Linalg("the footprint contact's capacitance matrix is singular".into()));
        }
        piv.push(p);
        if p != c {
            for j in 0..n {
                a.swap(c * n + j, p * n + j);
            }
        }
        let d = 1.0 / a[c * n + c];
        let (top, below) = a.split_at_mut((c + 1) * n);
        let pivot_row = &top[c * n + c + 1..(c + 1) * n];
        for row in below.chunks_exact_mut(n) {
            let f = row[c] * d;
            row[c] = f;
            if f != 0.0 {
                axpy(&mut row[c + 1..], -f, pivot_row);
            }
        }
    }
    Ok(())
}

/// Solves with the factors of [`lu_factor`], in place.
fn lu_solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for c in 0..n {
        b.swap(c, piv[c]);
        for i in c + 1..n {
            b[i] -= a[i * n + c] * b[c];
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for j in c + 1..n {
            s -= a[c * n + j] * b[j];
        }
        b[c] = s / a[c * n + c];
    }
}

/// The Newton matrix's factorisation within a step (when `valid`), for the active dofs `act` it
/// was made for (`ma` = 2 per node), with the non-zeros (column, value) of each row of Phi_AA
/// (block-tridiagonal; the first `ma` rows), G_AA and the LU factors of I - Phi_AA G_AA.
#[derive(Default)]
struct Held {
    valid: bool,
    act: Vec<usize>,
    ma: usize,
    rows: Vec<Vec<(usize, f64)>>,
    g_aa: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
}

impl LinearSystem for FootprintRing {
    type Inputs = RingInputs;
    type Outputs = FootprintOutputs;

    fn dim(&self) -> usize {
        self.ring.dim()
    }
    fn mass(&self) -> &[f64] {
        self.ring.mass()
    }
    fn damping_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.ring.damping_mul_add(mode, s, x, y)
    }
    fn stiffness_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        self.ring.stiffness_mul_add(mode, s, x, y)
    }
    fn internal_force_add(&self, mode: u8, s: f64, u: &[f64], v: &[f64], y: &mut [f64]) {
        self.ring.internal_force_add(mode, s, u, v, y)
    }
    fn forcing_add(&self, mode: u8, s: f64, inputs: &RingInputs, y: &mut [f64]) {
        self.ring.forcing_add(mode, s, inputs, y)
    }
    fn velocity_impulse(&self, mode: u8, delta: &RingInputs, dv: &mut [f64]) -> bool {
        self.ring.velocity_impulse(mode, delta, dv)
    }
    fn jump(&self, mode: u8, from: &RingInputs, to: &RingInputs, v: &mut [f64], a: &mut [f64]) {
        self.ring.jump(mode, from, to, v, a)
    }
    fn factorise(&self, mode: u8, a: f64, b: f64, c: f64) -> Result<Arc<dyn Solve>> {
        self.ring.factorise(mode, a, b, c)
    }
    fn check_state(&self, u: &[f64], u_max: f64, inputs: &RingInputs) -> Result<()> {
        self.ring.check_state(u, u_max, inputs)
    }

    fn outputs(&self, st: &IntegratorState<RingInputs>) -> FootprintOutputs {
        let o = self.outputs_lean(st);
        FootprintOutputs { ring: RingOutputs { energy: self.ring.energy(&st.u, &st.v, &st.inputs), ..o.ring }, ..o }
    }

    fn outputs_lean(&self, st: &IntegratorState<RingInputs>) -> FootprintOutputs {
        let mut ring = self.ring.outputs_lean(st);
        let g = &self.state.geometry;
        let (contact_force, active_points, max_penetration) = self.with_workspace(|ws| {
            let contacts = &mut ws.contacts;
            self.contacts(st.time, &st.u, &st.v, contacts);
            let max_penetration = contacts.iter().fold(0.0f64, |m, f| m.max(f.penetration));
            (footprint::total_force(g, contacts), contacts.len(), max_penetration)
        });
        ring.contact_force = contact_force[1];
        FootprintOutputs { ring, contact_force, active_points, max_penetration }
    }

    fn end_of_step(&self, step: &EndOfStep<'_, RingInputs>, factor: &dyn Solve, a: &mut [f64]) -> Result<()> {
        self.end_of_step_in(step, factor, a, 1.0)
    }
}

impl FootprintRing {
    /// The contact of the end of a step of a larger system that contains this ring: its dofs
    /// first in `a` (the system's acceleration without contact, of any length), its rows the
    /// ring's times `scale` (e.g. R dtheta, forces per node), `factor` the system's effective
    /// matrix. [`LinearSystem::end_of_step`] of the ring alone is this with `scale` = 1.
    pub fn end_of_step_in<I: Signals>(
        &self,
        step: &EndOfStep<'_, I>,
        factor: &dyn Solve,
        a: &mut [f64],
        scale: f64,
    ) -> Result<()> {
        if step.alpha_f != 0.0 {
            return Err(Error::Invalid(
                "the footprint contact is integrated with Newmark's method only (generalised-alpha weights the forces \
                 at t_{n+1-alpha_f})"
                    .into(),
            ));
        }
        let data = self.step_data(step.dt, factor, a.len(), scale)?;
        self.with_workspace(|ws| self.contact_step(step, &data, ws, factor, a, scale))
    }

    /// The contact iteration of [`FootprintRing::end_of_step_in`] in the vectors `ws`.
    fn contact_step<I: Signals>(
        &self,
        step: &EndOfStep<'_, I>,
        data: &StepData,
        ws: &mut Workspace,
        factor: &dyn Solve,
        a: &mut [f64],
        scale: f64,
    ) -> Result<()> {
        let m = self.candidate_dofs();
        let ne = self.elements.len();
        let Workspace {
            b,
            a_s,
            a_first,
            a_try,
            phi,
            trial_phi,
            rho,
            rho_try,
            dphi,
            clearance,
            no_skip,
            skip,
            contacts,
            trial_contacts,
            act,
            held,
            psi,
            y,
            profile: _,
        } = ws;
        held.valid = false;
        for v in [&mut *phi, &mut *trial_phi, &mut *rho, &mut *rho_try, &mut *dphi, &mut *a_try] {
            v.clear();
            v.resize(m, 0.0);
        }
        for v in [&mut *no_skip, &mut *skip] {
            v.clear();
            v.resize(ne, false);
        }
        clearance.clear();
        clearance.resize(ne, 0.0);
        let (bdt2, gdt) = (step.beta * step.dt * step.dt, step.gamma * step.dt);
        let g_geom = &self.state.geometry;
        let q = &self.state.q;
        // b = a0_S - G phi_s.
        b.clear();
        b.extend((0..m).map(|j| a[self.dof(j)] - data.g_static[j]));
        // The first iterate: the acceleration at the start of the step (the contact forces as
        // they were, continued; part of the state, so that a restored state continues bit for
        // bit).
        a_s.clear();
        a_s.extend((0..m).map(|j| step.a[self.dof(j)]));
        a_first.clone_from(a_s);
        let placement = self.placement(step.time);
        let road_now = self.road();
        let road: &RoadCurve = &road_now;
        let fp = self.state.footprint();
        // Converged when the displacement the residual stands for, beta dt^2 rho, is below 1e-5 of
        // the tread layer (50 nm for e = 5 mm): a thousandth of the time step's own error. Measured
        // on a 10 x 20 mm cleat at 20 km/h (N = 128, h = 1e-4 s, 0.3 m of road), the hub forces
        // differ from those of a 1000 times tighter tolerance by 4.5e-5 (Fx) and 5.7e-6 (Fz) of
        // their peaks (in proportion to the tolerance: 4.5e-6 and 2.7e-7 at 1e-6), while those of
        // h = 1e-4 s differ from h = 2.5e-5 s's by 6.6e-2 and 4.8e-3. (1e-6 took 2.93 residuals
        // per step, 1e-5 2.48: half of the steps converge after one Newton iteration.)
        let tol = 1e-5 * g_geom.offset;
        let g = &data.g;
        // The candidate elements' clearances at the first iterate: later iterates skip the
        // elements the displacement since then cannot bring into contact.
        let margin = SCREEN_MARGIN * g_geom.offset;
        let gt = &data.gt;
        self.contact_residual(
            step,
            gt,
            b,
            a_s,
            &placement,
            road,
            &mut Screen { margin, skip: no_skip, clearance, record: true },
            contacts,
            phi,
            rho,
        );
        let norm = |r: &[f64]| r.iter().fold(0.0f64, |s, x| if x.is_nan() { f64::NAN } else { s.max(x.abs()) });
        let mut fast = false;
        for it in 0..=MAX_CONTACT_ITERATIONS {
            // Converged when the balance holds for the active set of the iterate itself.
            let size = norm(rho) * bdt2;
            if size <= tol {
                break;
            }
            if it == MAX_CONTACT_ITERATIONS || !size.is_finite() {
                return Err(Error::Invalid(format!(
                    "the footprint contact did not settle within {MAX_CONTACT_ITERATIONS} iterations in the step to t = {} s \
                     (active points {}, largest penetration {:.3e} m of the {:.3e} m tread layer, last residual {size:.3e} m): \
                     shorten the step, or soften the road (a penetration through the layer puts the ring's fibre inside the \
                     road, where the road's normal jumps)",
                    step.time,
                    contacts.len(),
                    contacts.iter().fold(0.0f64, |m, f| m.max(f.penetration)),
                    g_geom.offset
                )));
            }
            // The active dofs (both dofs of every node an active point touches), in candidate
            // numbering, sorted.
            act.clear();
            for f in contacts.iter() {
                let (a1, b1) = g_geom.element_nodes(f.index / g_geom.points);
                for node in [a1, b1] {
                    let j = 2 * self.local[node];
                    if let Err(k) = act.binary_search(&j) {
                        act.insert(k, j);
                    }
                }
            }
            let gl = |act: &[usize], k: usize| act[k / 2] + k % 2; // active index -> candidate index
            // The Newton matrix's factorisation is kept for the next iteration of this step while
            // the active dofs repeat and the last iteration converged fast (a chord iteration:
            // the corner normals turn a little between iterations); otherwise it is made anew
            // from Phi_AA = beta dt^2 dphi/du + gamma dt dphi/dv on the active dofs.
            if !held.valid || held.act != *act || !fast {
                let ma = 2 * act.len();
                held.act.clone_from(act);
                held.ma = ma;
                let pos = |j: usize| 2 * act.binary_search(&j).unwrap_or(0);
                // Phi_AA, block-tridiagonal, row by row: (column, value).
                if held.rows.len() < ma {
                    held.rows.resize_with(ma, Vec::new);
                }
                let rows = &mut held.rows[..ma];
                rows.iter_mut().for_each(Vec::clear);
                let d = |f: &PointForce| -> [[f64; 2]; 2] {
                    std::array::from_fn(|x| {
                        std::array::from_fn(|y| bdt2 * f.dforce_dposition[x][y] + gdt * f.dforce_dvelocity[x][y])
                    })
                };
                footprint::for_each_element_block(g_geom, contacts, d, |r, c, blk| {
                    let (ri, ci) = (pos(2 * self.local[r]), pos(2 * self.local[c]));
                    for (row, values) in rows[ri..ri + 2].iter_mut().zip(blk) {
                        for (y, &value) in values.iter().enumerate() {
                            match row.iter_mut().find(|e| e.0 == ci + y) {
                                Some(e) => e.1 += value,
                                None => row.push((ci + y, value)),
                            }
                        }
                    }
                });
                // G_AA, row-major (no rows when no point is active).
                held.g_aa.clear();
                held.g_aa.resize(ma * ma, 0.0);
                for (k, row) in held.g_aa.chunks_exact_mut(ma.max(1)).enumerate() {
                    let gk = &g[gl(act, k) * m..(gl(act, k) + 1) * m];
                    row.iter_mut().enumerate().for_each(|(c, x)| *x = gk[gl(act, c)]);
                }
                // (I - Phi_AA G_AA) psi = -Phi_AA rho_A.
                held.lu.clear();
                held.lu.resize(ma * ma, 0.0);
                for (r, row) in held.rows[..ma].iter().enumerate() {
                    let out = &mut held.lu[r * ma..(r + 1) * ma];
                    for &(k, v) in row {
                        axpy(out, -v, &held.g_aa[k * ma..(k + 1) * ma]);
                    }
                    out[r] += 1.0;
                }
                lu_factor(&mut held.lu, ma, &mut held.piv)?;
                held.valid = true;
            }
            let ma = held.ma;
            psi.clear();
            psi.extend(held.rows[..ma].iter().map(|row| -row.iter().map(|&(k, v)| v * rho[gl(act, k)]).sum::<f64>()));
            lu_solve(&held.lu, ma, &held.piv, psi);
            // delta = -rho + G_{:,A} psi.
            dphi.iter_mut().zip(rho.iter()).for_each(|(d, r)| *d = -r);
            for (k, &p) in psi.iter().enumerate() {
                let c = gl(act, k);
                axpy(dphi, p, &gt[c * m..(c + 1) * m]);
            }
            // Backtracking on the residual's max-norm: a full step unless it fails to reduce it
            // (an edge point whose damping force changes sign can make the active set cycle).
            let r0 = norm(rho);
            let mut t = 1.0;
            loop {
                a_try.iter_mut().zip(a_s.iter().zip(dphi.iter())).for_each(|(y, (x, d))| *y = x + t * d);
                // An element is skipped while the largest Cartesian displacement of its nodes
                // since the first iterate stays below its clearance.
                for ((s, c), &l) in skip.iter_mut().zip(clearance.iter()).zip(&self.elements) {
                    let (na, nb) = g_geom.element_nodes(l);
                    let (ja, jb) = (2 * self.local[na], 2 * self.local[nb]);
                    let moved =
                        [ja, ja + 1, jb, jb + 1].iter().fold(0.0f64, |m, &j| m.max((a_try[j] - a_first[j]).abs()));
                    *s = *c > std::f64::consts::SQRT_2 * bdt2 * moved;
                }
                self.contact_residual(
                    step,
                    gt,
                    b,
                    a_try,
                    &placement,
                    road,
                    &mut Screen { margin, skip, clearance, record: false },
                    trial_contacts,
                    trial_phi,
                    rho_try,
                );
                let r1 = norm(rho_try);
                if r1 < (1.0 - 1e-4 * t) * r0 || t < 1.0 / 64.0 {
                    fast = t == 1.0 && r1 < 1e-2 * r0;
                    std::mem::swap(a_s, a_try);
                    std::mem::swap(rho, rho_try);
                    std::mem::swap(contacts, trial_contacts);
                    std::mem::swap(phi, trial_phi);
                    break;
                }
                t *= 0.5;
            }
        }
        // a = a0 + A^-1 E (phi - phi_s): nothing to add at the stationary forces (the tyre at rest
        // in the rolling frame), Z phi - Z phi_s for a few forces, else one more solve with the
        // same factorisation.
        let nonzero = phi.iter().filter(|&&x| x != 0.0).count();
        match &data.z {
            _ if *phi == self.phi_static => {}
            Some((z, z_static)) if nonzero <= Z_COLUMNS_MAX => {
                let n = a.len();
                for (j, &f) in phi.iter().enumerate() {
                    if f != 0.0 {
                        axpy(a, f, &z[j * n..(j + 1) * n]);
                    }
                }
                axpy(a, -1.0, z_static);
            }
            _ => {
                y.clear();
                y.resize(a.len(), 0.0);
                for (j, (&f, &f_s)) in phi.iter().zip(&self.phi_static).enumerate() {
                    y[self.dof(j)] = scale * (f - f_s);
                }
                factor.solve_in_place(y)?;
                a.iter_mut().zip(y.iter()).for_each(|(x, d)| *x += d);
            }
        }
        // The border of the candidate zone must stay out of contact.
        let mut outside = Vec::new();
        let total = |i: usize| {
            let a1 = g_geom.node_vector(q, i);
            let b1 = g_geom.node_vector(step.u_tilde, i);
            [a1[0] + b1[0], a1[1] + b1[1]]
        };
        fp.contacts_with(g_geom, road, &placement, &total, &|_| [0.0; 2], &self.border, &mut outside);
        if !outside.is_empty() {
            return Err(Error::Invalid(format!(
                "the road touches the ring outside the contact zone prepared for it (element {}) at t = {} s: \
                 the road rises too far above its level at the start",
                outside[0].index / g_geom.points,
                step.time
            )));
        }
        Ok(())
    }
}
