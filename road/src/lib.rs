//! The roads RingTire rolls on, outside the tyre: profiles along the road for the scenarios and
//! the FMU (`shape`: flat, cleat, bump, step, sine, ISO 8608 random, a table), and the road files
//! they are read from. Nothing here knows of FMI or of vehicles; the tyre sees a road only as the
//! polyline [`ringtire::contact::RoadCurve`] a shape is sampled into.

pub mod shape;

pub use shape::*;
