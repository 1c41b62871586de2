//! RingTire: the nonlinear circular ring tire model with rotating effects of Vu, Duhamel,
//! Abbadi, Yin and Gaudin ("A nonlinear circular ring model with rotating effects for tire
//! vibrations").
//!
//! A Timoshenko ring (tread and belt) on radial and tangential springs (sidewalls), inflated by a
//! follower pressure, rotating at Omega and pressed by the vehicle load at its base. Newton's
//! method finds the stationary (loaded, rotating) state; its linearisation gives M, C
//! (gyroscopic) and K, from which come the modes and the frequency response.
//!
//! This crate is the physics only: it knows nothing of FMI.

pub mod ad;
pub mod analysis;
pub mod arnoldi;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod ring;
pub mod simd;
pub mod sparse;

pub use error::{Error, Result};
pub use faer::c64;
pub use ring::frf::{Damping, FrfPoint};
pub use ring::matrices::Matrices;
pub use ring::modes::{Base, Mode};
pub use ring::stationary::{NewtonOptions, NewtonRecord, StationaryState};
pub use ring::{ParamSpec, Ring, RingParams, Scheme, spec};
