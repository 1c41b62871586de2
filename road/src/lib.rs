//! The roads RingTire rolls on, outside the tyre: profiles along the road for the scenarios and
//! the FMU (`shape`: flat, cleat, bump, step, sine, ISO 8608 random, a table; `spec`: the FMU's
//! road parameters), the road files they are read from (two-column tables in `shape`, OpenCRG in
//! `crg`) and the sample roads the FMU ships (`samples`). Nothing here knows of FMI or of vehicles; the tyre sees a road only as the
//! polyline [`ringtire::contact::RoadCurve`] a shape is sampled into.

pub mod crg;
pub mod sampled;
pub mod samples;
pub mod shape;
pub mod spec;

pub use shape::*;
