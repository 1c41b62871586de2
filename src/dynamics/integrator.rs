//! Newmark and generalised-alpha time stepping with a factorisation cache and sub-stepping.

use std::sync::Arc;

use super::system::{EndOfStep, IntegratorState, LinearSystem, Signals, Solve};
use crate::error::{Error, Result};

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

/// The inputs over a step as functions of the time tau (s) from its start, a quadratic:
/// x(tau) = value + d1 tau + d2 tau^2 / 2 (units of the input per s and per s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputPath<I: Signals> {
    pub value: I,
    pub d1: I,
    pub d2: I,
}

impl<I: Signals> InputPath<I> {
    /// The inputs held at `value`.
    pub fn hold(value: I) -> Self {
        InputPath { value, d1: I::default(), d2: I::default() }
    }

    /// x(tau).
    pub fn at(&self, tau: f64) -> I {
        I::from_fn(|k| self.value.get(k) + tau * (self.d1.get(k) + 0.5 * tau * self.d2.get(k)))
    }

    /// dx/dtau at tau.
    pub fn rate(&self, tau: f64) -> I {
        I::from_fn(|k| self.d1.get(k) + tau * self.d2.get(k))
    }

    /// Every coefficient must be finite.
    pub fn validate(&self) -> Result<()> {
        self.value.validate()?;
        for (what, c) in [("first", &self.d1), ("second", &self.d2)] {
            if !c.is_finite() {
                return Err(Error::Invalid(format!("the {what} time derivative of an input is not finite")));
            }
        }
        Ok(())
    }
}

struct CacheEntry {
    dt: f64,
    mode: u8,
    factor: Arc<dyn Solve>,
    last_used: u64,
}

/// Magnitudes below this (in SI units: m, m/s, m/s^2, rad, N) are set to zero after each step.
/// A decaying vibration otherwise drifts into subnormal numbers, whose arithmetic is about a
/// hundred times slower on x86: a tyre left to settle slows down by an order of magnitude
/// (measured on the 10^6-step long run of `ringtire-robustness`: 70 µs per step on average
/// without this flush, 6.7 µs with it). 1e-100 m is 65 orders of magnitude
/// below the Planck length, so nothing physical changes; products of two kept values stay far
/// above the subnormal range (2.2e-308).
pub const FLUSH_BELOW: f64 = 1e-100;

/// x, or 0 if |x| < FLUSH_BELOW (branch-free, so that loops over it vectorise).
#[inline]
fn flushed(x: f64) -> f64 {
    if x.abs() < FLUSH_BELOW { 0.0 } else { x }
}

/// The most sub-steps one [`Integrator::advance`] call may take (about 4 s of computing at 128
/// nodes, 40 s at 1024): a longer request is refused rather than left to run for hours.
pub const MAX_SUBSTEPS: f64 = 1e6;

/// Advances a [`LinearSystem`] in time.
///
/// Cloning is cheap: the state vectors are copied, the system and the cached factorisations are
/// shared.
pub struct Integrator<S: LinearSystem> {
    sys: Arc<S>,
    method: Method,
    w: Weights,
    max_step: f64,
    cache: Vec<CacheEntry>,
    clock: u64,
    factorisations: usize,
    state: IntegratorState<S::Inputs>,
    backup: IntegratorState<S::Inputs>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    u_new: Vec<f64>,
    v_new: Vec<f64>,
    a_new: Vec<f64>,
}

impl<S: LinearSystem> Clone for Integrator<S> {
    fn clone(&self) -> Self {
        Self {
            sys: self.sys.clone(),
            method: self.method,
            w: self.w,
            max_step: self.max_step,
            cache: self
                .cache
                .iter()
                .map(|e| CacheEntry { dt: e.dt, mode: e.mode, factor: e.factor.clone(), last_used: e.last_used })
                .collect(),
            clock: self.clock,
            factorisations: self.factorisations,
            state: self.state.clone(),
            backup: self.backup.clone(),
            rhs: self.rhs.clone(),
            tmp: self.tmp.clone(),
            u_new: self.u_new.clone(),
            v_new: self.v_new.clone(),
            a_new: self.a_new.clone(),
        }
    }
}

/// Number of (step size, configuration) pairs whose factorisations are kept.
const CACHE_SIZE: usize = 6;
/// Step sizes within this relative distance of a cached one reuse it (master clocks drift by a
/// few ULPs).
const DT_MATCH: f64 = 1e-9;

impl<S: LinearSystem> Integrator<S> {
    /// An integrator at rest in the reference state (u = v = 0) with the given inputs at
    /// `time`; the initial acceleration is consistent: M a0 = f0 - C v0 - K u0.
    pub fn new(sys: Arc<S>, method: Method, max_step: f64, inputs: S::Inputs, time: f64) -> Result<Self> {
        method.validate()?;
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(Error::Invalid(format!("maxStep = {max_step} s must be finite and > 0")));
        }
        inputs.validate()?;
        let n = sys.dim();
        let mode = sys.initial_mode(&inputs);
        let state = IntegratorState {
            time,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            inputs,
            rates: S::Inputs::default(),
            mode,
            steps: Vec::new(),
        };
        let backup = state.clone();
        let mut it = Self {
            sys,
            method,
            w: method.weights(),
            max_step,
            cache: Vec::new(),
            clock: 0,
            factorisations: 0,
            state,
            backup,
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
            u_new: vec![0.0; n],
            v_new: vec![0.0; n],
            a_new: vec![0.0; n],
        };
        it.set_motion(&vec![0.0; n], &vec![0.0; n])?;
        Ok(it)
    }

    pub fn system(&self) -> &Arc<S> {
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

    pub fn state(&self) -> &IntegratorState<S::Inputs> {
        &self.state
    }

    /// Restores a state saved with [`Integrator::state`] (same system).
    pub fn restore(&mut self, state: &IntegratorState<S::Inputs>) -> Result<()> {
        let n = self.sys.dim();
        if state.u.len() != n || state.v.len() != n || state.a.len() != n {
            return Err(Error::Invalid(format!("state has the wrong size (expected {n} unknowns)")));
        }
        if state.steps.len() > CACHE_SIZE {
            return Err(Error::Invalid(format!(
                "state has {} canonical step sizes, at most {CACHE_SIZE} expected",
                state.steps.len()
            )));
        }
        self.state = state.clone();
        Ok(())
    }

    /// Sets displacement and velocity and the consistent acceleration M a = f - C v - K u (f of
    /// the input values; the rate forces act as impulses during steps).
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
        self.tmp.iter_mut().for_each(|x| *x = 0.0);
        self.sys.forcing_add(s.mode, 1.0, &s.inputs, &mut self.tmp);
        self.sys.internal_force_add(s.mode, -1.0, u, v, &mut self.tmp);
        for ((a, t), m) in s.a.iter_mut().zip(&self.tmp).zip(self.sys.mass()) {
            *a = t / m;
        }
        Ok(())
    }

    /// Outputs at the current state.
    pub fn outputs(&self) -> S::Outputs {
        self.sys.outputs(&self.state)
    }

    /// The outputs without the costly ones ([`LinearSystem::outputs_lean`]).
    pub fn outputs_lean(&self) -> S::Outputs {
        self.sys.outputs_lean(&self.state)
    }

    /// The inputs change at the current time, from the values in effect to `inputs` (an input
    /// set at a communication point, FMI Co-Simulation): the displacements are continuous, the
    /// velocities jump by the impulse of the rate forces, M^-1 B delta (dampers whose far ends
    /// jump), and the acceleration by the change of the forces,
    /// M^-1 (f(inputs) - f(before) - C M^-1 B delta). Nothing changes if the inputs are the ones
    /// in effect; successive jumps add up to the jump to the last value. On error (non-finite
    /// inputs, or a jump out of the model's range) the state is left unchanged.
    pub fn set_inputs(&mut self, inputs: &S::Inputs) -> Result<()> {
        inputs.validate()?;
        if *inputs != self.state.inputs {
            self.sys.check_state(&self.state.u, crate::simd::max_abs(&self.state.u), inputs)?;
            self.jump_to(inputs);
        }
        Ok(())
    }

    /// The jump of [`Integrator::set_inputs`] without the range check (a step checks its end).
    fn jump_to(&mut self, inputs: &S::Inputs) {
        let s = &mut self.state;
        if *inputs != s.inputs {
            self.sys.jump(s.mode, &s.inputs, inputs, &mut s.v, &mut s.a);
            s.inputs = *inputs;
        }
    }

    /// Sets the reported input rates at the current time (they enter the outputs, such as the
    /// damper forces of a moving wheel centre, and the contact's open/closed decisions), for
    /// example those of the path the next step will follow. The motion is not changed.
    pub fn set_rates(&mut self, rates: &S::Inputs) -> Result<()> {
        if !rates.is_finite() {
            return Err(Error::Invalid("an input rate is not finite".into()));
        }
        self.state.rates = *rates;
        Ok(())
    }

    /// Advances by `h` seconds along `path`, the inputs over the step as functions of the time
    /// from its start: first the jump to `path.value` ([`Integrator::set_inputs`], a no-op if
    /// they are in effect already), then ceil(h / maxStep) equal steps to the path's values at
    /// their ends. The rate forces act as their exact impulses B (input change) over each step;
    /// the reported rates are the path's slope at the end of each step. On error the jump, if
    /// any, stays (the inputs at the start are the path's; the steps check the state's range),
    /// the rest of the state is unchanged.
    pub fn advance_along(&mut self, h: f64, path: &InputPath<S::Inputs>) -> Result<()> {
        self.check_step(h)?;
        path.validate()?;
        let at_end = path.at(h);
        at_end.validate()?;
        self.jump_to(&path.value);
        self.advance_by(h, &|s, steps| {
            let tau = h * (s as f64 / steps as f64);
            if s == steps { (at_end, path.rate(h)) } else { (path.at(tau), path.rate(tau)) }
        })
    }

    /// The number of sub-steps for a request of h seconds.
    fn check_step(&self, h: f64) -> Result<usize> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::Invalid(format!("step h = {h} s must be finite and > 0")));
        }
        // A step within DT_MATCH of a multiple of maxStep counts as that multiple: a master's
        // clock computes h as (k + 1) H - k H, which exceeds H by a few ulp of t (2e-12 of
        // 1e-4 s at t = 1 s, as fmpy does), and must not split into two half steps.
        let steps = ((h / self.max_step) * (1.0 - DT_MATCH)).ceil().max(1.0);
        if steps > MAX_SUBSTEPS {
            return Err(Error::Invalid(format!(
                "step h = {h} s needs {steps:e} sub-steps of maxStep = {} s, more than the {MAX_SUBSTEPS:e} allowed in \
                 one call (it would run for minutes): shorten the step or raise maxStep",
                self.max_step
            )));
        }
        Ok(steps as usize)
    }

    /// Takes the sub-steps of a request of h seconds; `point(j, steps)` gives the inputs at the
    /// end of sub-step j (1-based) and the rates reported there.
    fn advance_by(&mut self, h: f64, point: &dyn Fn(usize, usize) -> (S::Inputs, S::Inputs)) -> Result<()> {
        let steps = self.check_step(h)?;
        let dt = h / steps as f64;
        let saved_rates = self.state.rates;
        // A failed first step leaves the motion untouched; later ones roll back to this copy.
        if steps > 1 {
            self.backup.clone_from(&self.state);
        } else {
            self.backup.steps.clone_from(&self.state.steps);
        }
        let t0 = self.state.time;
        for j in 1..=steps {
            let (next, rates) = point(j, steps);
            self.state.rates = rates;
            if let Err(e) = self.step(dt, &next) {
                if j > 1 {
                    self.state.clone_from(&self.backup);
                } else {
                    self.state.steps.clone_from(&self.backup.steps);
                }
                self.state.rates = saved_rates;
                return Err(e);
            }
        }
        self.state.time = t0 + h;
        Ok(())
    }

    /// Advances by `h` seconds (any h > 0, down to the smallest positive double) to the new
    /// `inputs`.
    ///
    /// The request is split into ceil(h / maxStep) equal steps. The inputs are interpolated
    /// linearly across h, from the value in effect at the start (the previous value) to the new
    /// one, which is reached at the end of the interval: the forcing stays continuous (a jump
    /// would ring the undamped stiff modes), and an input that is linear over the interval is
    /// followed exactly. The forces proportional to input rates (dampers driven by a moving
    /// wheel centre or road) have the constant rate of that interpolation over each step; they
    /// are applied as their exact impulse B (input change), so an input that jumps within a
    /// vanishing h gives the velocity impulse it physically is, and no division by h can
    /// overflow. The rates reported afterwards (outputs, contact decisions) are the mean over
    /// the last maxStep ([`Signals::window_rate`]). On error the state is left unchanged.
    pub fn advance(&mut self, h: f64, inputs: &S::Inputs) -> Result<()> {
        self.check_step(h)?;
        inputs.validate()?;
        let start = self.state.inputs;
        let rates = Signals::window_rate(&Signals::delta(&start, inputs), &self.state.rates, h, self.max_step);
        self.advance_by(h, &|j, steps| {
            (if j == steps { *inputs } else { Signals::lerp(&start, inputs, j as f64 / steps as f64) }, rates)
        })
    }

    /// One step of size dt to the inputs `next` (rates as set in the state). A step that ends in
    /// another configuration (a contact opening or closing) is redone once in that configuration.
    fn step(&mut self, dt: f64, next: &S::Inputs) -> Result<()> {
        let dt = self.canonical_step(dt);
        let mut mode = self.state.mode;
        for attempt in 0..2 {
            let u_max = self.trial(dt, next, mode)?;
            self.sys.check_state(&self.u_new, u_max, next)?;
            let s = &self.state;
            let wanted = self.sys.mode_for(mode, &self.u_new, &self.v_new, next, &s.rates);
            if wanted == mode || attempt == 1 {
                break;
            }
            mode = wanted;
        }
        // Accept: the trial state becomes the state.
        let s = &mut self.state;
        std::mem::swap(&mut s.u, &mut self.u_new);
        std::mem::swap(&mut s.v, &mut self.v_new);
        std::mem::swap(&mut s.a, &mut self.a_new);
        s.inputs = *next;
        s.mode = mode;
        s.time += dt;
        Ok(())
    }

    /// Computes the state after a step of dt in configuration `mode` into (u_new, v_new, a_new)
    /// without touching the current state.
    ///
    /// Acceleration form. The impulse p of the rate forces over the step (a constant force p / dt,
    /// integrated exactly) enters the predictors
    ///   u~ = u + dt v + (1/2 - beta) dt^2 a + (dt / 2) M^-1 p,   v~ = v + (1 - gamma) dt a + M^-1 p,
    /// and with u_{n+1} = u~ + beta dt^2 a_{n+1}, v_{n+1} = v~ + gamma dt a_{n+1} the balance at
    /// t_{n+1-alpha}, M a_{n+1-alpha_m} + C v_{n+1-alpha_f} + K u_{n+1-alpha_f} = f_{n+1-alpha_f}, reads
    ///   ((1 - alpha_m) M + (1 - alpha_f) gamma dt C + (1 - alpha_f) beta dt^2 K) a_{n+1}
    ///     = (1 - alpha_f) f_{n+1} + alpha_f f_n - alpha_m M a
    ///       - C ((1 - alpha_f) v~ + alpha_f v) - K ((1 - alpha_f) u~ + alpha_f u).
    /// As dt tends to zero the matrix tends to (1 - alpha_m) M and every update adds a term of
    /// order dt to a value that is kept: no digit is lost (the displacement form divides the
    /// round-off of u by beta dt^2).
    ///
    /// Returns max |u_i| of the new displacement (for [`LinearSystem::check_state`]). The loops
    /// run on the processor's widest SIMD ([`crate::simd::vectorized`]).
    fn trial(&mut self, dt: f64, next: &S::Inputs, mode: u8) -> Result<f64> {
        crate::simd::vectorized(
            #[inline(always)]
            || self.trial_in(dt, next, mode),
        )
    }

    #[inline(always)]
    fn trial_in(&mut self, dt: f64, next: &S::Inputs, mode: u8) -> Result<f64> {
        let Weights { beta, gamma, alpha_m, alpha_f } = self.w;
        let slot = self.factor_for(dt, mode)?;
        let (wf, half_dt2) = (1.0 - alpha_f, 0.5 * dt * dt);
        let sys = &self.sys;
        let s = &self.state;
        let n = s.u.len();
        let (m, u, v, a) = (&sys.mass()[..n], &s.u[..n], &s.v[..n], &s.a[..n]);
        let (rhs, q) = (&mut self.rhs[..n], &mut self.tmp[..n]);
        let (u_new, v_new) = (&mut self.u_new[..n], &mut self.v_new[..n]);
        // q = M^-1 p, p the impulse of the rate forces (none while the inputs hold still).
        let impulse = sys.velocity_impulse(mode, &Signals::delta(&s.inputs, next), q);
        // The predictors u~, v~ into u_new, v_new; rhs starts at -alpha_m M a.
        let (cu, cv) = ((1.0 - 2.0 * beta) * half_dt2, (1.0 - gamma) * dt);
        if impulse {
            for i in 0..n {
                u_new[i] = u[i] + dt * v[i] + cu * a[i] + 0.5 * dt * q[i];
                v_new[i] = v[i] + cv * a[i] + q[i];
                rhs[i] = 0.0;
            }
        } else {
            for i in 0..n {
                u_new[i] = u[i] + dt * v[i] + cu * a[i];
                v_new[i] = v[i] + cv * a[i];
                rhs[i] = 0.0;
            }
        }
        if alpha_m != 0.0 {
            for i in 0..n {
                rhs[i] = -alpha_m * m[i] * a[i];
            }
        }
        // The right-hand side (alpha_m = alpha_f = 0, Newmark: f_{n+1} - C v~ - K u~).
        sys.forcing_add(mode, wf, next, rhs);
        if alpha_f == 0.0 {
            sys.internal_force_add(mode, -1.0, u_new, v_new, rhs);
        } else {
            sys.forcing_add(mode, alpha_f, &s.inputs, rhs);
            let (ut, vt) = (q, &mut self.a_new[..n]);
            for i in 0..n {
                ut[i] = wf * u_new[i] + alpha_f * u[i];
                vt[i] = wf * v_new[i] + alpha_f * v[i];
            }
            sys.internal_force_add(mode, -1.0, ut, vt, rhs);
        }
        let factor = &*self.cache[slot].factor;
        factor.solve_in_place(rhs)?;
        let step = EndOfStep {
            time: s.time + dt,
            dt,
            beta,
            gamma,
            alpha_f,
            u_tilde: u_new,
            v_tilde: v_new,
            a,
            inputs: next,
            rates: &s.rates,
        };
        sys.end_of_step(&step, factor, rhs)?;
        // Newmark updates from the new acceleration, values below FLUSH_BELOW made zeros, in one
        // pass (four independent lanes, so that it vectorises) that also tests the acceleration
        // (0 a is 0 for a finite a, NaN otherwise) and finds max |u| for the range check.
        let (b2, g1) = (beta * dt * dt, gamma * dt);
        let (mut nonfinite, mut u_max) = ([0.0f64; 4], [0.0f64; 4]);
        let ((ac, ar), (uc, ur), (vc, vr)) =
            (rhs.as_chunks_mut::<4>(), u_new.as_chunks_mut::<4>(), v_new.as_chunks_mut::<4>());
        for ((a, u), v) in ac.iter_mut().zip(uc).zip(vc) {
            let ai = a.map(flushed);
            let un: [f64; 4] = std::array::from_fn(|l| flushed(u[l] + b2 * ai[l]));
            let vn: [f64; 4] = std::array::from_fn(|l| flushed(v[l] + g1 * ai[l]));
            nonfinite = std::array::from_fn(|l| nonfinite[l] + 0.0 * ai[l]);
            u_max = std::array::from_fn(|l| crate::simd::max(u_max[l], un[l].abs()));
            (*a, *u, *v) = (ai, un, vn);
        }
        for ((a, u), v) in ar.iter_mut().zip(ur).zip(vr) {
            let ai = flushed(*a);
            nonfinite[0] += 0.0 * ai;
            (*a, *u, *v) = (ai, flushed(*u + b2 * ai), flushed(*v + g1 * ai));
            u_max[0] = crate::simd::max(u_max[0], u.abs());
        }
        if nonfinite[0] + nonfinite[1] + nonfinite[2] + nonfinite[3] != 0.0 {
            return Err(Error::Linalg("time step produced a non-finite state".into()));
        }
        std::mem::swap(&mut self.a_new, &mut self.rhs);
        Ok(u_max.into_iter().fold(0.0, crate::simd::max))
    }

    /// The canonical step size for a requested dt (see [`IntegratorState::steps`]).
    fn canonical_step(&mut self, dt: f64) -> f64 {
        let steps = &mut self.state.steps;
        let dt = match steps.iter().position(|&d| (d - dt).abs() <= DT_MATCH * dt) {
            Some(k) => steps.remove(k),
            None => dt,
        };
        steps.insert(0, dt);
        steps.truncate(CACHE_SIZE);
        dt
    }

    /// Index of the cached factorisation for (dt, mode), computing it if needed. `dt` is
    /// canonical: the cache is keyed by exact values.
    fn factor_for(&mut self, dt: f64, mode: u8) -> Result<usize> {
        self.clock += 1;
        if let Some(k) = self.cache.iter().position(|e| e.mode == mode && e.dt == dt) {
            self.cache[k].last_used = self.clock;
            return Ok(k);
        }
        // The effective matrix of the acceleration form (see `trial`).
        let (a, b, c) = self.effective_weights(dt);
        let factor = self.sys.factorise(mode, a, b, c)?;
        self.factorisations += 1;
        let entry = CacheEntry { dt, mode, factor, last_used: self.clock };
        if self.cache.len() < CACHE_SIZE {
            self.cache.push(entry);
            Ok(self.cache.len() - 1)
        } else {
            let k = (0..self.cache.len()).min_by_key(|&k| self.cache[k].last_used).expect("non-empty cache");
            self.cache[k] = entry;
            Ok(k)
        }
    }

    /// The weights (a, b, c) of the effective matrix a M + b C + c K for step dt (acceleration
    /// form: (1 - alpha_m) M + (1 - alpha_f) gamma dt C + (1 - alpha_f) beta dt^2 K).
    pub fn effective_weights(&self, dt: f64) -> (f64, f64, f64) {
        let Weights { beta, gamma, alpha_m, alpha_f } = self.w;
        (1.0 - alpha_m, (1.0 - alpha_f) * gamma * dt, (1.0 - alpha_f) * beta * dt * dt)
    }

    /// Number of cached factorisations (for tests and diagnostics).
    pub fn cached_factorisations(&self) -> usize {
        self.cache.len()
    }

    /// Number of numeric factorisations computed so far.
    pub fn factorisations(&self) -> usize {
        self.factorisations
    }
}
