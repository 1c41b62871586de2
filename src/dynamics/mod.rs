//! Time integration of linear second-order systems M a + C v + K u = f(inputs): the linearised
//! rotating ring about its stationary state (81), (85), with its optional road contact. Other
//! systems (the quarter car and the coupled reference of the `ringtire-vehicle` crate) implement
//! [`LinearSystem`] with inputs of their own ([`Signals`]).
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
mod footprint;
mod harmonic;
mod integrator;
mod ring;
mod sampled;
mod system;

pub use footprint::{FootprintOutputs, FootprintRing};
pub use harmonic::{fit_harmonic, harmonic_response};
pub use integrator::{FLUSH_BELOW, InputPath, Integrator, MAX_SUBSTEPS, Method};
pub use ring::{CLOSED, Contact, LinearRing, OPEN, Rayleigh, RingInputs, RingOutputs};
pub use sampled::{Extrapolation, Given, InputSamples};
pub use system::{EndOfStep, IntegratorState, LinearSystem, Signals, Solve};
