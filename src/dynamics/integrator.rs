//! Newmark and generalised-alpha time stepping with a factorisation cache and sub-stepping.

use std::sync::Arc;

use crate::dynamics::block::{BlockCyclicLu, BlockCyclicMat};
use crate::dynamics::system::{Inputs, LinearRing, Outputs};
use crate::error::{Error, Result};
use crate::sparse::{CscMat, SparseLu};

/// The time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Newmark's method; stable without numerical damping for 2 beta >= gamma = 1/2.
    Newmark { beta: f64, gamma: f64 },
    /// Chung-Hulbert generalised-alpha with high-frequency spectral radius `rho_inf`.
    GeneralizedAlpha { rho_inf: f64 },
}

impl Default for Method {
    /// Average acceleration (trapezoidal rule).
    fn default() -> Self {
        Method::Newmark { beta: 0.25, gamma: 0.5 }
    }
}

/// beta, gamma and the weights alpha_m, alpha_f of the balance at t_{n+1-alpha}.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Weights {
    beta: f64,
    gamma: f64,
    alpha_m: f64,
    alpha_f: f64,
}

impl Method {
    /// Checks the parameters: Newmark needs 2 beta >= gamma >= 1/2 (unconditional stability),
    /// generalised-alpha needs rho_inf in [0, 1].
    pub fn validate(&self) -> Result<()> {
        match *self {
            Method::Newmark { beta, gamma } => {
                if !(beta.is_finite() && gamma.is_finite() && gamma >= 0.5 && 2.0 * beta >= gamma && beta <= 1.0) {
                    return Err(Error::Invalid(format!(
                        "Newmark beta = {beta}, gamma = {gamma}: unconditional stability needs \
                         2 beta >= gamma >= 1/2 (and beta <= 1)"
                    )));
                }
            }
            Method::GeneralizedAlpha { rho_inf } => {
                if !(0.0..=1.0).contains(&rho_inf) {
                    return Err(Error::Invalid(format!(
                        "generalised-alpha rho_inf = {rho_inf} is outside the allowed range [0, 1]"
                    )));
                }
            }
        }
        Ok(())
    }

    fn weights(&self) -> Weights {
        match *self {
            Method::Newmark { beta, gamma } => Weights { beta, gamma, alpha_m: 0.0, alpha_f: 0.0 },
            Method::GeneralizedAlpha { rho_inf } => {
                // Chung & Hulbert (1993), eq. (25)-(27), written with x_{n+1-alpha}.
                let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
                let alpha_f = rho_inf / (rho_inf + 1.0);
                let gamma = 0.5 - alpha_m + alpha_f;
                let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
                Weights { beta, gamma, alpha_m, alpha_f }
            }
        }
    }
}

/// A factorised effective matrix for one step size.
enum Factor {
    /// The block-cyclic LU (fast path).
    Block(BlockCyclicLu),
    /// faer's general sparse LU, if the block elimination was rejected.
    General(Box<SparseLu<f64>>),
}

impl Factor {
    fn solve_in_place(&mut self, x: &mut [f64]) -> Result<()> {
        match self {
            Factor::Block(lu) => {
                lu.solve_in_place(x);
                Ok(())
            }
            Factor::General(lu) => lu.solve_in_place(x),
        }
    }
}

struct CacheEntry {
    dt: f64,
    factor: Factor,
    last_used: u64,
}

/// The state of the integrator: everything needed to continue a run bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorState {
    pub time: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// Inputs in effect at `time`.
    pub inputs: Inputs,
    /// Wheel-centre velocity of the last interval, m/s.
    pub hub_velocity: [f64; 2],
}

/// Advances the linearised ring in time.
///
/// Cloning copies the state and the block-LU factorisations (cheap: 360 bytes per node and step
/// size); a general sparse LU fallback is not copied and is recomputed on demand.
pub struct Integrator {
    sys: Arc<LinearRing>,
    method: Method,
    w: Weights,
    max_step: f64,
    cache: Vec<CacheEntry>,
    clock: u64,
    factorisations: usize,
    state: IntegratorState,
    backup: IntegratorState,
    f_now: Vec<f64>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
}

impl Clone for Integrator {
    fn clone(&self) -> Self {
        let cache = self
            .cache
            .iter()
            .filter_map(|e| match &e.factor {
                Factor::Block(lu) => {
                    Some(CacheEntry { dt: e.dt, factor: Factor::Block(lu.clone()), last_used: e.last_used })
                }
                Factor::General(_) => None,
            })
            .collect();
        Self {
            sys: self.sys.clone(),
            method: self.method,
            w: self.w,
            max_step: self.max_step,
            cache,
            clock: self.clock,
            factorisations: self.factorisations,
            state: self.state.clone(),
            backup: self.backup.clone(),
            f_now: self.f_now.clone(),
            rhs: self.rhs.clone(),
            tmp: self.tmp.clone(),
        }
    }
}

/// Number of step sizes whose factorisations are kept.
const CACHE_SIZE: usize = 4;
/// Step sizes within this relative distance of a cached one reuse it (master clocks drift by a
/// few ULPs).
const DT_MATCH: f64 = 1e-9;

impl Integrator {
    /// An integrator at rest in the stationary state (u = v = 0) with the given inputs at
    /// `time`; the initial acceleration is consistent: M a0 = f0 - (C + D) v0 - K u0.
    pub fn new(sys: Arc<LinearRing>, method: Method, max_step: f64, inputs: Inputs, time: f64) -> Result<Self> {
        method.validate()?;
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(Error::Invalid(format!("maxStep = {max_step} s must be finite and > 0")));
        }
        inputs.validate()?;
        let n = sys.dim();
        let state =
            IntegratorState { time, u: vec![0.0; n], v: vec![0.0; n], a: vec![0.0; n], inputs, hub_velocity: [0.0; 2] };
        let backup = state.clone();
        let mut it = Self {
            sys,
            backup,
            method,
            w: method.weights(),
            max_step,
            cache: Vec::new(),
            clock: 0,
            factorisations: 0,
            state,
            f_now: vec![0.0; n],
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
        };
        it.set_motion(&vec![0.0; n], &vec![0.0; n])?;
        Ok(it)
    }

    pub fn system(&self) -> &Arc<LinearRing> {
        &self.sys
    }

    pub fn method(&self) -> Method {
        self.method
    }

    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    pub fn time(&self) -> f64 {
        self.state.time
    }

    pub fn state(&self) -> &IntegratorState {
        &self.state
    }

    /// Restores a state saved with [`Integrator::state`] (same system).
    pub fn restore(&mut self, state: &IntegratorState) -> Result<()> {
        let n = self.sys.dim();
        if state.u.len() != n || state.v.len() != n || state.a.len() != n {
            return Err(Error::Invalid(format!("state has the wrong size (expected {n} unknowns)")));
        }
        self.state = state.clone();
        Ok(())
    }

    /// Sets displacement and velocity of the perturbation and the consistent acceleration
    /// M a = f - (C + D) v - K u.
    pub fn set_motion(&mut self, u: &[f64], v: &[f64]) -> Result<()> {
        let n = self.sys.dim();
        if u.len() != n || v.len() != n {
            return Err(Error::Invalid(format!("motion has the wrong size (expected {n} unknowns)")));
        }
        if u.iter().chain(v).any(|x| !x.is_finite()) {
            return Err(Error::Invalid("initial motion is not finite".into()));
        }
        let s = &mut self.state;
        s.u.copy_from_slice(u);
        s.v.copy_from_slice(v);
        self.sys.forcing(&s.inputs, s.hub_velocity, &mut self.f_now);
        self.tmp.copy_from_slice(&self.f_now);
        self.sys.c_blocks.mul_add_vec(-1.0, v, &mut self.tmp);
        self.sys.k_blocks.mul_add_vec(-1.0, u, &mut self.tmp);
        for ((a, t), m) in s.a.iter_mut().zip(&self.tmp).zip(&self.sys.m_diag) {
            *a = t / m;
        }
        Ok(())
    }

    /// Outputs at the current state.
    pub fn outputs(&self) -> Outputs {
        let s = &self.state;
        self.sys.outputs(&s.u, &s.v, &s.inputs, s.hub_velocity)
    }

    /// Advances by `h` seconds to the new `inputs`.
    ///
    /// The request is split into ceil(h / maxStep) equal steps. The inputs are interpolated
    /// linearly across h, from the value in effect at the start (the previous value) to the new
    /// one, which is reached at the end of the interval: the forcing stays continuous (a jump
    /// would ring the undamped stiff modes), and an input that is linear over the interval is
    /// followed exactly. The wheel-centre velocity seen by the betaK sidewall dampers is the
    /// slope of that interpolation. On error the state is left unchanged.
    pub fn advance(&mut self, h: f64, inputs: &Inputs) -> Result<()> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::Invalid(format!("step h = {h} s must be finite and > 0")));
        }
        inputs.validate()?;
        let steps = ((h / self.max_step) * (1.0 - 1e-12)).ceil().max(1.0);
        if steps > 1e9 {
            return Err(Error::Invalid(format!("step h = {h} s needs {steps:e} sub-steps of maxStep")));
        }
        let steps = steps as usize;
        let dt = h / steps as f64;
        let start = self.state.inputs;
        let saved_velocity = self.state.hub_velocity;
        // A failed first step leaves the state untouched; later ones roll back to this copy.
        if steps > 1 {
            self.backup.clone_from(&self.state);
        }
        let hub_velocity = [(inputs.hub_x - start.hub_x) / h, (inputs.hub_z - start.hub_z) / h];
        self.state.hub_velocity = hub_velocity;
        let t0 = self.state.time;
        for j in 1..=steps {
            let next = if j == steps { *inputs } else { Inputs::lerp(&start, inputs, j as f64 / steps as f64) };
            if let Err(e) = self.step(dt, &next) {
                if j > 1 {
                    self.state.clone_from(&self.backup);
                }
                self.state.hub_velocity = saved_velocity;
                return Err(e);
            }
        }
        self.state.time = t0 + h;
        Ok(())
    }

    /// One step of size dt to the inputs `next` (hub velocity as set in the state).
    fn step(&mut self, dt: f64, next: &Inputs) -> Result<()> {
        let Weights { beta, gamma, alpha_m, alpha_f } = self.w;
        let slot = self.factor_for(dt)?;
        let dt = self.cache[slot].dt;
        let (c0, c1, c2, c3) = (1.0 / (beta * dt * dt), gamma / (beta * dt), 1.0 / (beta * dt), 0.5 / beta - 1.0);
        let (c4, c5) = (gamma / beta - 1.0, dt * (0.5 * gamma / beta - 1.0));
        let sys = &self.sys;
        let s = &mut self.state;
        // Right-hand side of the balance at t_{n+1-alpha} (alpha_m = alpha_f = 0: Newmark), with
        // the forcing f_{n+1} of `LinearRing::forcing` fused into the same pass.
        let bk = sys.rayleigh.beta_k;
        let (dx, dz) = (next.hub_x + bk * s.hub_velocity[0], next.hub_z + bk * s.hub_velocity[1]);
        let (wf, wm) = (1.0 - alpha_f, 1.0 - alpha_m);
        let n = s.u.len();
        let (hx, hz, m) = (&sys.hub_unit[0][..n], &sys.hub_unit[1][..n], &sys.m_diag[..n]);
        let (u, v, a) = (&s.u[..n], &s.v[..n], &s.a[..n]);
        let (rhs, tmp) = (&mut self.rhs[..n], &mut self.tmp[..n]);
        for i in 0..n {
            let f = dx * hx[i] + dz * hz[i];
            rhs[i] = wf * f + m[i] * (wm * (c0 * u[i] + c2 * v[i] + c3 * a[i]) - alpha_m * a[i]);
            tmp[i] = wf * (c1 * u[i] + c4 * v[i] + c5 * a[i]) - alpha_f * v[i];
        }
        for k in 0..2 {
            self.rhs[k] += wf * (next.base_fx * sys.base_unit[0][k] + next.base_fz * sys.base_unit[1][k]);
        }
        sys.c_blocks.mul_add_vec(1.0, &self.tmp, &mut self.rhs);
        if alpha_f != 0.0 {
            sys.forcing(&s.inputs, s.hub_velocity, &mut self.f_now);
            for (r, f) in self.rhs.iter_mut().zip(&self.f_now) {
                *r += alpha_f * f;
            }
            sys.k_blocks.mul_add_vec(-alpha_f, &s.u, &mut self.rhs);
        }
        self.cache[slot].factor.solve_in_place(&mut self.rhs)?;
        // Newmark updates of a and v from the new displacement; the new state is written only
        // if it is finite.
        if !self.rhs.iter().all(|x| x.is_finite()) {
            return Err(Error::Linalg("time step produced a non-finite state".into()));
        }
        let (u, v, a, rhs) = (&mut s.u[..n], &mut s.v[..n], &mut s.a[..n], &self.rhs[..n]);
        for i in 0..n {
            let u_new = rhs[i];
            let a_new = c0 * (u_new - u[i]) - c2 * v[i] - c3 * a[i];
            v[i] += dt * ((1.0 - gamma) * a[i] + gamma * a_new);
            a[i] = a_new;
            u[i] = u_new;
        }
        s.inputs = *next;
        s.time += dt;
        Ok(())
    }

    /// Index of the cached factorisation for dt, computing it if needed.
    fn factor_for(&mut self, dt: f64) -> Result<usize> {
        self.clock += 1;
        if let Some(k) = self.cache.iter().position(|e| (e.dt - dt).abs() <= DT_MATCH * dt) {
            self.cache[k].last_used = self.clock;
            return Ok(k);
        }
        let factor = self.factorise(dt)?;
        self.factorisations += 1;
        let entry = CacheEntry { dt, factor, last_used: self.clock };
        if self.cache.len() < CACHE_SIZE {
            self.cache.push(entry);
            Ok(self.cache.len() - 1)
        } else {
            let k = (0..self.cache.len()).min_by_key(|&k| self.cache[k].last_used).expect("non-empty cache");
            self.cache[k] = entry;
            Ok(k)
        }
    }

    /// The effective matrix (1 - alpha_m) c0 M + (1 - alpha_f) c1 (C + D) + (1 - alpha_f) K.
    pub fn effective_matrix(&self, dt: f64) -> CscMat<f64> {
        let Weights { beta, gamma, alpha_m, alpha_f } = self.w;
        let m = &self.sys.matrices;
        CscMat::linear_combination(&[
            ((1.0 - alpha_m) / (beta * dt * dt), &m.M),
            ((1.0 - alpha_f) * gamma / (beta * dt), &self.sys.c_damped),
            (1.0 - alpha_f, &m.K),
        ])
    }

    fn factorise(&self, dt: f64) -> Result<Factor> {
        let keff = self.effective_matrix(dt);
        let ring = &self.sys.matrices.ring;
        match BlockCyclicLu::factor(&BlockCyclicMat::from_csc(ring.layout(), &keff)) {
            Ok(lu) => Ok(Factor::Block(lu)),
            Err(_) => Ok(Factor::General(Box::new(SparseLu::with_symbolic(ring.symbolic().clone(), &keff)?))),
        }
    }

    /// Number of cached factorisations (for tests and diagnostics).
    pub fn cached_factorisations(&self) -> usize {
        self.cache.len()
    }

    /// Number of numeric factorisations computed so far.
    pub fn factorisations(&self) -> usize {
        self.factorisations
    }

    /// Whether the factorisation for `dt` (if cached) is the block-cyclic fast path.
    pub fn uses_block_lu(&self, dt: f64) -> Option<bool> {
        self.cache.iter().find(|e| (e.dt - dt).abs() <= DT_MATCH * dt).map(|e| matches!(e.factor, Factor::Block(_)))
    }
}
