//! The ring on the road: the road as a curve, the distributed unilateral contact of the
//! footprint, and the stationary state of the ring standing or rolling on the road.

pub mod footprint;
pub mod road;
pub mod stationary;

pub use footprint::{Footprint, Geometry, Placement, PointForce};
pub use road::{ClosestPoint, RoadCurve};
pub use stationary::{Control, OnRoad, RoadState};
