//! The sample roads shipped in the RingTire FMU's `resources/` folder (OpenCRG ASCII, LDFI), for
//! `roadFile` and the examples: a cleat road and an ISO 8608 class B road. Generated here, so
//! that the archive's bytes follow from the code (the packaging writes them).

use ringtire::Result;

use crate::crg::{CrgGrid, write_ldfi};
use crate::shape::{Cleat, RandomRoad, RoadShape};

/// The long sections of the sample roads: a 3 m lane, level across (the tyre sees the same
/// height wherever it runs on it), m.
const LANE: [f64; 3] = [-1.5, 0.0, 1.5];

/// Positions of the cleat road's cleats (front faces), m.
pub const CLEATS_AT: [f64; 2] = [2.0, 7.0];
/// Length of the cleat road, m.
pub const CLEAT_ROAD_LENGTH: f64 = 12.0;
/// Row spacing of the cleat road, m: OpenCRG's rows are evenly spaced (a `reference line u`
/// channel for uneven rows is not read by every tool), so a vertical face is a ramp this wide.
pub const CLEAT_ROAD_STEP: f64 = 1e-3;

/// `cleat-road.crg`: 12 m of level road with a 10 mm high, 20 mm long cleat at 2 m and at 7 m,
/// rows every 1 mm (its faces 1 mm ramps: the top from the front face's row to the rear face's).
pub fn cleat_road() -> Result<CrgGrid> {
    let cleats = CLEATS_AT.map(|s| Cleat::new(0.01, 0.02, s));
    let n = (CLEAT_ROAD_LENGTH / CLEAT_ROAD_STEP).round() as usize;
    let u: Vec<f64> = (0..=n).map(|k| k as f64 * CLEAT_ROAD_STEP).collect();
    // On the rows: the cleat's height from its front face to its rear face (within round-off of
    // the rows' positions).
    let eps = 1e-9;
    let height = |x: f64| {
        cleats
            .iter()
            .map(|c| if x >= c.start - eps && x <= c.start + c.length + eps { c.height } else { 0.0 })
            .fold(0.0, f64::max)
    };
    Ok(CrgGrid::from_profile(u, LANE.to_vec(), |x, _| height(x))?.with_source("cleat-road.crg"))
}

/// Length and sampling step of the random road, m.
pub const RANDOM_ROAD_LENGTH: f64 = 100.0;
pub const RANDOM_ROAD_STEP: f64 = 0.02;

/// `iso8608-class-b.crg`: 100 m of an ISO 8608 class B road (seed 1; the realisation of
/// [`RandomRoad`]: 2000 harmonics over 0.011-2.83 cycles/m), faded in over its first 2 m,
/// sampled every 20 mm (at least 17 samples per wavelength).
pub fn iso8608_class_b_road() -> Result<CrgGrid> {
    let shape = RoadShape::Random { road: RandomRoad::new('B', 1, 2.0)?, start: 0.0 };
    let n = (RANDOM_ROAD_LENGTH / RANDOM_ROAD_STEP).round() as usize;
    let u: Vec<f64> = (0..=n).map(|k| k as f64 * RANDOM_ROAD_STEP).collect();
    Ok(CrgGrid::from_profile(u, LANE.to_vec(), |x, _| shape.height_at(x))?.with_source("iso8608-class-b.crg"))
}

/// The sample roads: (file name, OpenCRG LDFI text).
pub fn files() -> Result<Vec<(&'static str, String)>> {
    Ok(vec![
        ("cleat-road.crg", write_ldfi(&cleat_road()?)),
        ("iso8608-class-b.crg", write_ldfi(&iso8608_class_b_road()?)),
    ])
}
