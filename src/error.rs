//! Errors of the RingTire library. Every failure is a value, never a panic.

use std::fmt;

/// A parameter outside its allowed range (or not finite).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name, as the CLI and the FMU spell it.
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// The allowed range, with its unit, e.g. `[0, 1e7] Pa`.
    pub allowed: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter `{}` = {} is outside the allowed range {}", self.name, self.value, self.allowed)
    }
}

/// Why the stationary (Newton) solve failed.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonError {
    /// The last load fraction at which an equilibrium was found (0 = undeformed ring).
    pub load_fraction_reached: f64,
    /// The load fraction that could not be reached.
    pub load_fraction_attempted: f64,
    /// Max-norm of the residual at the last iterate, N/m.
    pub last_residual: f64,
    /// The same, relative to the applied force scale.
    pub last_residual_relative: f64,
    /// What went wrong at the last attempt.
    pub reason: String,
}

impl fmt::Display for NewtonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "stationary state not found: reached load fraction {:.6} of 1 (failed at {:.6}); \
             last residual {:.3e} N/m ({:.3e} relative); {}",
            self.load_fraction_reached,
            self.load_fraction_attempted,
            self.last_residual,
            self.last_residual_relative,
            self.reason
        )
    }
}

/// Every error of the library.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    Param(ParamError),
    Newton(NewtonError),
    /// A linear solve failed (singular matrix, non-finite values).
    Linalg(String),
    /// The eigen solver did not deliver what was asked.
    Eigen(String),
    /// An invalid request (bad option combination, empty frequency list, ...).
    Invalid(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Param(e) => e.fmt(f),
            Error::Newton(e) => e.fmt(f),
            Error::Linalg(m) => write!(f, "linear solve failed: {m}"),
            Error::Eigen(m) => write!(f, "eigen solve failed: {m}"),
            Error::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Error::Param(e)
    }
}

impl From<NewtonError> for Error {
    fn from(e: NewtonError) -> Self {
        Error::Newton(e)
    }
}

pub type Result<T> = std::result::Result<T, Error>;
