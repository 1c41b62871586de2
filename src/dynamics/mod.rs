//! Time integration of linear second-order systems M a + C v + K u = f(t): the linearised
//! rotating ring about its stationary state (81), (85), the quarter car, and the two coupled.
//!
//! - [`Method::Newmark`] with beta = 1/4, gamma = 1/2 by default (average acceleration: the
//!   trapezoidal rule, unconditionally stable, no numerical damping, energy-conserving for
//!   symmetric K and skew C); any 2 beta >= gamma >= 1/2 is accepted.
//! - [`Method::GeneralizedAlpha`] (Chung and Hulbert 1993) with spectral radius rho_inf in
//!   [0, 1], which damps the grid-scale modes (tens of kHz) while staying second order.
//!
//! Both are taken in acceleration form: each step solves
//! ((1 - alpha_m) M + (1 - alpha_f) gamma dt C + (1 - alpha_f) beta dt^2 K) a_{n+1} = ..., whose
//! matrix tends to M as dt tends to zero, so that any step down to the smallest positive double
//! is exact (no update divides by dt). The effective matrix is factorised once per step size (and
//! configuration, e.g. a contact open or closed) and kept in a small cache, so a master
//! alternating a few step sizes does not refactor. A request to advance by H is split into
//! ceil(H / maxStep) equal steps. [`Integrator::advance`] interpolates the inputs linearly across
//! H from their previous value to the new one (a signal known at every step's end);
//! [`Integrator::advance_along`] follows an [`InputPath`] from the value at the step's start,
//! after the jump to it ([`Integrator::set_inputs`]): the FMI timing, with the path from the
//! derivatives a master gives or the extrapolation of [`InputSamples`]. The forces proportional
//! to input rates (dampers) act as their exact impulses.

pub mod block;
mod coupled;
mod harmonic;
mod integrator;
mod quarter_car;
mod ring;
mod sampled;

use std::sync::Arc;

pub use coupled::{CoupledOutputs, RingQuarterCar};
pub use harmonic::{fit_harmonic, harmonic_response};
// (`LinearSystem` and `Solve` are defined below.)
pub use integrator::{FLUSH_BELOW, InputPath, Integrator, IntegratorState, MAX_SUBSTEPS, Method};
pub use quarter_car::{QuarterCar, QuarterCarOutputs, QuarterCarParams};
pub use ring::{Contact, LinearRing, Outputs, Rayleigh};
pub use sampled::{Extrapolation, Given, InputSamples};

use crate::error::{Error, Result};

/// The signals driving the systems of this module (vehicle frame: x forward, z up). Each system
/// uses the ones that concern it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Dynamic contact force on the ring's base node, N.
    pub base_fx: f64,
    pub base_fz: f64,
    /// Wheel-centre displacement from its stationary position, m.
    pub hub_x: f64,
    pub hub_z: f64,
    /// Road height under the contact point relative to its stationary level, m.
    pub road_z: f64,
    /// Vertical force of the tyre on the wheel centre (total), N: the quarter car's input.
    pub hub_force_z: f64,
}

impl Inputs {
    /// The inputs as an array (fixed order: base_fx, base_fz, hub_x, hub_z, road_z, hub_force_z).
    pub fn to_array(&self) -> [f64; 6] {
        [self.base_fx, self.base_fz, self.hub_x, self.hub_z, self.road_z, self.hub_force_z]
    }

    pub fn from_array(a: [f64; 6]) -> Self {
        Inputs { base_fx: a[0], base_fz: a[1], hub_x: a[2], hub_z: a[3], road_z: a[4], hub_force_z: a[5] }
    }

    pub fn validate(&self) -> Result<()> {
        let names = ["baseFx", "baseFz", "hubX", "hubZ", "roadZ", "hubFz"];
        for (name, v) in names.iter().zip(self.to_array()) {
            if !v.is_finite() {
                return Err(Error::Invalid(format!("input `{name}` = {v} is not finite")));
            }
        }
        Ok(())
    }

    /// (1 - s) a + s b.
    pub fn lerp(a: &Inputs, b: &Inputs, s: f64) -> Inputs {
        let (x, y) = (a.to_array(), b.to_array());
        Inputs::from_array(std::array::from_fn(|k| x[k] + s * (y[k] - x[k])))
    }

    /// b - a: the increments of the inputs from a to b.
    pub fn delta(a: &Inputs, b: &Inputs) -> Inputs {
        let (x, y) = (a.to_array(), b.to_array());
        Inputs::from_array(std::array::from_fn(|k| y[k] - x[k]))
    }

    /// The input rates (per second) reported after an interval of h seconds over which the inputs
    /// changed by `delta`, with `previous` the rates reported before it: the mean rate over the
    /// last `window` seconds, assuming the previous rates held before the interval. For
    /// h >= window that is delta / h, the slope of the linear interpolation; a shorter interval
    /// gives (delta + (window - h) previous) / window, which stays finite as h tends to zero (an
    /// input jump in a vanishing interval counts as the mean rate delta / window).
    pub fn window_rate(delta: &Inputs, previous: &Inputs, h: f64, window: f64) -> Inputs {
        let (d, r) = (delta.to_array(), previous.to_array());
        Inputs::from_array(std::array::from_fn(|k| {
            if h >= window { d[k] / h } else { (d[k] + (window - h) * r[k]) / window }
        }))
    }
}

/// A factorised matrix.
pub trait Solve: Send + Sync {
    /// Solves A x = b in place.
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()>;
}

impl Solve for block::BlockCyclicLu {
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()> {
        block::BlockCyclicLu::solve_in_place(self, x);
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
    fn forcing_add(&self, mode: u8, s: f64, inputs: &Inputs, y: &mut [f64]);
    /// The velocity jump M^-1 B delta given by the impulse of the forces proportional to the
    /// input rates, B d(inputs)/dt (dampers driven by a moving wheel centre or road), over an
    /// interval in which the inputs change by `delta` at a constant rate, in configuration
    /// `mode`: written into `dv` (every entry) with `true` returned, or `false` with `dv`
    /// untouched when there is none. The integrator applies exactly that impulse, whatever the
    /// interval's length, so that no division by the step size is needed.
    fn velocity_impulse(&self, _mode: u8, _delta: &Inputs, _dv: &mut [f64]) -> bool {
        false
    }
    /// The inputs jump from `from` to `to` at an instant: v += dv, the velocity jump of the
    /// impulse ([`LinearSystem::velocity_impulse`]), and a += M^-1 (f(to) - f(from) - C dv), the
    /// change of the balance. The default composes the other methods (with scratch vectors); a
    /// system may do it in one pass.
    fn jump(&self, mode: u8, from: &Inputs, to: &Inputs, v: &mut [f64], a: &mut [f64]) {
        let n = self.dim();
        let delta = Inputs::delta(from, to);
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
    fn initial_mode(&self, _inputs: &Inputs) -> u8 {
        0
    }
    /// The configuration a trial state (u, v) at the end of a step calls for (`rates`: the
    /// reported input rates, see [`Inputs::window_rate`]).
    fn mode_for(&self, mode: u8, _u: &[f64], _v: &[f64], _inputs: &Inputs, _rates: &Inputs) -> u8 {
        mode
    }
    /// Outputs for a state.
    fn outputs(&self, state: &IntegratorState) -> Self::Outputs;
    /// Rejects a trial state outside the model's range (the step then fails and the state is
    /// left unchanged).
    fn check_state(&self, _u: &[f64], _inputs: &Inputs) -> Result<()> {
        Ok(())
    }
}
