//! Time integration of the linearised rotating ring about its stationary state (81), (85):
//! M a + (C + D) v + K u = f(t), with D = alphaM M + betaK K (Rayleigh damping).
//!
//! - [`Method::Newmark`] with beta = 1/4, gamma = 1/2 by default (average acceleration: the
//!   trapezoidal rule, unconditionally stable, no numerical damping, energy-conserving for
//!   symmetric K and skew C); any 2 beta >= gamma >= 1/2 is accepted.
//! - [`Method::GeneralizedAlpha`] (Chung and Hulbert 1993) with spectral radius rho_inf in
//!   [0, 1], which damps the grid-scale modes (tens of kHz) while staying second order.
//!
//! The effective matrix is factorised once per step size and kept in a small cache, so a master
//! alternating a few step sizes does not refactor. A request to advance by H is split into
//! ceil(H / maxStep) equal steps; the inputs are interpolated linearly across H from their
//! previous value to the new one (see [`Integrator::advance`]).

pub mod block;
mod integrator;
mod system;

pub use integrator::{Integrator, IntegratorState, Method};
pub use system::{Inputs, LinearRing, Outputs, Rayleigh};
