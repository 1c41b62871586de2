//! The vehicle side of the RingTire scenarios, outside the tyre: a quarter car, the tyre and the
//! quarter car integrated as one system (the monolithic reference for co-simulation), and the
//! roads they drive on.
//!
//! Built on the physics crate (`ringtire`): each system is a [`ringtire::dynamics::LinearSystem`]
//! with inputs of its own, advanced by the same [`ringtire::dynamics::Integrator`]. Nothing here
//! knows of FMI.

pub mod coupled;
pub mod quarter_car;
pub use ringtire_road as road;

pub use coupled::{CoupledInputs, CoupledOutputs, CoupledRun, RingQuarterCar};
pub use quarter_car::{QuarterCar, QuarterCarInputs, QuarterCarOutputs, QuarterCarParams};
pub use road::{Cleat, RandomRoad, RoadProfile, RoadShape, TabulatedRoad, iso8608_gd_n0};
