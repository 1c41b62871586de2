//! What the integrator integrates: a [`LinearSystem`] M a + C v + K u = f(inputs) with inputs of
//! its own ([`Signals`]), and the factorisation of its effective matrix ([`Solve`]).

use std::sync::Arc;

use super::block::BlockCyclicLu;
use crate::error::{Error, Result};

/// The input signals of a [`LinearSystem`] (its [`LinearSystem::Inputs`]): a fixed list of named
/// real values, which the integrator interpolates, differentiates and checks component by
/// component.
pub trait Signals: Copy + Default + PartialEq + std::fmt::Debug + Send + Sync + 'static {
    /// The signals' names, in the order of [`Signals::get`] (the FMU variable names, which the
    /// error messages use).
    const NAMES: &'static [&'static str];

    /// Signal `k` (`k < NAMES.len()`).
    fn get(&self, k: usize) -> f64;

    /// The signals with the values f(0), f(1), ... (called in that order).
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;

    /// Every signal is finite, or the error names the first that is not.
    fn validate(&self) -> Result<()> {
        for (k, name) in Self::NAMES.iter().enumerate() {
            let v = self.get(k);
            if !v.is_finite() {
                return Err(Error::Invalid(format!("input `{name}` = {v} is not finite")));
            }
        }
        Ok(())
    }

    /// Whether every signal is finite.
    fn is_finite(&self) -> bool {
        (0..Self::NAMES.len()).all(|k| self.get(k).is_finite())
    }

    /// (1 - s) a + s b.
    fn lerp(a: &Self, b: &Self, s: f64) -> Self {
        Self::from_fn(|k| a.get(k) + s * (b.get(k) - a.get(k)))
    }

    /// b - a: the increments of the signals from a to b.
    fn delta(a: &Self, b: &Self) -> Self {
        Self::from_fn(|k| b.get(k) - a.get(k))
    }

    /// The input rates (per second) reported after an interval of h seconds over which the inputs
    /// changed by `delta`, with `previous` the rates reported before it: the mean rate over the
    /// last `window` seconds, assuming the previous rates held before the interval. For
    /// h >= window that is delta / h, the slope of the linear interpolation; a shorter interval
    /// gives (delta + (window - h) previous) / window, which stays finite as h tends to zero (an
    /// input jump in a vanishing interval counts as the mean rate delta / window).
    fn window_rate(delta: &Self, previous: &Self, h: f64, window: f64) -> Self {
        Self::from_fn(|k| {
            let (d, r) = (delta.get(k), previous.get(k));
            if h >= window { d / h } else { (d + (window - h) * r) / window }
        })
    }
}

/// A factorised matrix.
pub trait Solve: Send + Sync {
    /// Solves A x = b in place.
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()>;
}

impl Solve for BlockCyclicLu {
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()> {
        BlockCyclicLu::solve_in_place(self, x);
        Ok(())
    }
}

/// faer's general sparse LU; its solve needs scratch memory, hence the lock (uncontended).
impl Solve for std::sync::Mutex<crate::sparse::SparseLu<f64>> {
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()> {
        self.lock().unwrap_or_else(|e| e.into_inner()).solve_in_place(x)
    }
}

/// A linear second-order system M a + C v + K u = f(inputs) with a lumped (diagonal) mass
/// matrix and a few discrete configurations ("modes", e.g. a contact closed or open) that may
/// change C, K and f.
pub trait LinearSystem: Send + Sync + 'static {
    /// The signals that drive the system.
    type Inputs: Signals;
    type Outputs;

    fn dim(&self) -> usize;
    /// The diagonal of M.
    fn mass(&self) -> &[f64];
    /// y += s C x in configuration `mode`.
    fn damping_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]);
    /// y += s K x in configuration `mode`.
    fn stiffness_mul_add(&self, mode: u8, s: f64, x: &[f64], y: &mut [f64]);
    /// y += s (C v + K u) in configuration `mode`: the internal forces of a state, which a
    /// system may compute in fewer operations than the two products.
    fn internal_force_add(&self, mode: u8, s: f64, u: &[f64], v: &[f64], y: &mut [f64]) {
        self.damping_mul_add(mode, s, v, y);
        self.stiffness_mul_add(mode, s, u, y);
    }
    /// y += s f for the input values in configuration `mode`: the forces that depend on the
    /// values (and constant ones), not on the input rates.
    fn forcing_add(&self, mode: u8, s: f64, inputs: &Self::Inputs, y: &mut [f64]);
    /// The velocity jump M^-1 B delta given by the impulse of the forces proportional to the
    /// input rates, B d(inputs)/dt (dampers driven by a moving wheel centre or road), over an
    /// interval in which the inputs change by `delta` at a constant rate, in configuration
    /// `mode`: written into `dv` (every entry) with `true` returned, or `false` with `dv`
    /// untouched when there is none. The integrator applies exactly that impulse, whatever the
    /// interval's length, so that no division by the step size is needed.
    fn velocity_impulse(&self, _mode: u8, _delta: &Self::Inputs, _dv: &mut [f64]) -> bool {
        false
    }
    /// The inputs jump from `from` to `to` at an instant: v += dv, the velocity jump of the
    /// impulse ([`LinearSystem::velocity_impulse`]), and a += M^-1 (f(to) - f(from) - C dv), the
    /// change of the balance. The default composes the other methods (with scratch vectors); a
    /// system may do it in one pass.
    fn jump(&self, mode: u8, from: &Self::Inputs, to: &Self::Inputs, v: &mut [f64], a: &mut [f64]) {
        let n = self.dim();
        let delta = Self::Inputs::delta(from, to);
        let mut df = vec![0.0; n];
        self.forcing_add(mode, 1.0, to, &mut df);
        self.forcing_add(mode, -1.0, from, &mut df);
        let mut dv = vec![0.0; n];
        if self.velocity_impulse(mode, &delta, &mut dv) {
            self.damping_mul_add(mode, -1.0, &dv, &mut df);
            v.iter_mut().zip(&dv).for_each(|(x, d)| *x += d);
        }
        a.iter_mut().zip(&df).zip(self.mass()).for_each(|((x, d), m)| *x += d / m);
    }
    /// A factorisation of a M + b C + c K in configuration `mode`.
    fn factorise(&self, mode: u8, a: f64, b: f64, c: f64) -> Result<Arc<dyn Solve>>;
    /// The configuration at rest in the reference state with these inputs.
    fn initial_mode(&self, _inputs: &Self::Inputs) -> u8 {
        0
    }
    /// The configuration a trial state (u, v) at the end of a step calls for (`rates`: the
    /// reported input rates, see [`Signals::window_rate`]).
    fn mode_for(&self, mode: u8, _u: &[f64], _v: &[f64], _inputs: &Self::Inputs, _rates: &Self::Inputs) -> u8 {
        mode
    }
    /// Outputs for a state.
    fn outputs(&self, state: &IntegratorState<Self::Inputs>) -> Self::Outputs;
    /// The same without those that cost as much as a step (the ring's vibration energy, NaN
    /// here), for a caller that computes them only when they are wanted (the FMU).
    fn outputs_lean(&self, state: &IntegratorState<Self::Inputs>) -> Self::Outputs {
        self.outputs(state)
    }
    /// Forces that depend non-linearly on the state at the end of a step (the footprint contact),
    /// solved together with the step. On entry `a` is the new acceleration without them,
    /// A a = rhs with A the cached factorisation `factor` of the effective matrix; on exit it
    /// includes them. The default has none.
    fn end_of_step(&self, _step: &EndOfStep<'_, Self::Inputs>, _factor: &dyn Solve, _a: &mut [f64]) -> Result<()> {
        Ok(())
    }
    /// Rejects a trial state outside the model's range (the step then fails and the state is
    /// left unchanged). `u_max` >= max |u_i|, from a pass the caller makes anyway (the
    /// integrator's Newmark update), for a quick bound.
    fn check_state(&self, _u: &[f64], _u_max: f64, _inputs: &Self::Inputs) -> Result<()> {
        Ok(())
    }
}

/// What a step gives [`LinearSystem::end_of_step`]: the new state is u = u~ + beta dt^2 a,
/// v = v~ + gamma dt a (Newmark), with the balance at t_{n+1-alpha_f}.
pub struct EndOfStep<'a, I: Signals> {
    /// Time at the end of the step, s, and the step, s.
    pub time: f64,
    pub dt: f64,
    pub beta: f64,
    pub gamma: f64,
    /// The generalised-alpha weight of the forces (0 for Newmark).
    pub alpha_f: f64,
    /// The predictors u~, v~.
    pub u_tilde: &'a [f64],
    pub v_tilde: &'a [f64],
    /// The acceleration at the start of the step (the state's).
    pub a: &'a [f64],
    /// The inputs at the end of the step and the reported rates.
    pub inputs: &'a I,
    pub rates: &'a I,
}

/// The state of the integrator: everything needed to continue a run bit for bit.
#[derive(Debug, PartialEq)]
pub struct IntegratorState<I: Signals> {
    pub time: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// The (algorithmic) acceleration of the forces other than the input-rate forces: with
    /// Newmark, M a = f(inputs) - C v - K u at `time`. The rate forces act as impulses on v.
    pub a: Vec<f64>,
    /// Inputs in effect at `time`.
    pub inputs: I,
    /// The reported input rates (per second): the mean over the last maxStep seconds (see
    /// [`Signals::window_rate`]); they enter the outputs and the contact's open/closed decision,
    /// while the dynamics receive the rate forces as exact impulses.
    pub rates: I,
    /// The system's configuration (e.g. contact closed or open).
    pub mode: u8,
    /// The canonical step sizes, most recently used first: a requested step within 1e-9
    /// relative of one of them is taken as that one (master clocks drift by a few ULPs). Part of
    /// the state, so that a restored run picks the same step sizes bit for bit.
    pub steps: Vec<f64>,
}

/// Clone, with a `clone_from` that copies into the vectors already there (the derived one
/// would allocate new ones): the integrator's backup before a step of several sub-steps is
/// taken without allocating.
impl<I: Signals> Clone for IntegratorState<I> {
    fn clone(&self) -> Self {
        let Self { time, u, v, a, inputs, rates, mode, steps } = self;
        Self {
            time: *time,
            u: u.clone(),
            v: v.clone(),
            a: a.clone(),
            inputs: *inputs,
            rates: *rates,
            mode: *mode,
            steps: steps.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        let Self { time, u, v, a, inputs, rates, mode, steps } = source;
        (self.time, self.inputs, self.rates, self.mode) = (*time, *inputs, *rates, *mode);
        self.u.clone_from(u);
        self.v.clone_from(v);
        self.a.clone_from(a);
        self.steps.clone_from(steps);
    }
}
