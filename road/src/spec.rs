//! The road's parameters as the RingTire FMU takes them (the one table of their names,
//! descriptions, units, defaults and ranges, like [`ringtire::spec`] for the ring), and the
//! [`RoadShape`] they describe ([`RoadParams::shape`]).
//!
//! One feature on a level road, chosen by `road`: 1 flat, 2 a rectangular cleat, 3 a (1 - cos)
//! bump, 4 a step, 5 a sine, 6 an ISO 8608 random road, 7 a road file. The road coordinate s is
//! 0 under the wheel centre at the start and grows in the rolling direction.

use ringtire::ParamSpec;
use ringtire::{Error, Result};

use crate::shape::{Cleat, MAX_FEATURE_HEIGHT, MAX_FEATURE_LENGTH, MAX_POSITION, RandomRoad, RoadShape};

const fn integer(spec: ParamSpec) -> ParamSpec {
    ParamSpec { integer: true, ..spec }
}

pub const ROAD: ParamSpec = integer(ParamSpec::real(
    "road",
    "Road under the footprint (contact = 3): 1 flat, 2 cleat, 3 bump (1 - cos), 4 step, 5 sine, 6 ISO 8608 random, 7 the file roadFile, 8 fed by the master (roadZ at roadQueryX ahead of the wheel centre)",
    "",
    1.0,
    1.0,
    8.0,
));
pub const ROAD_HEIGHT: ParamSpec = ParamSpec::real(
    "roadHeight",
    "Height of the cleat (> 0), the bump and the step (negative: down); amplitude of the sine; road = 8: the highest road the master will feed (the contact zone covers it)",
    "m",
    0.01,
    -MAX_FEATURE_HEIGHT,
    MAX_FEATURE_HEIGHT,
);
pub const ROAD_FEATURE_LENGTH: ParamSpec = ParamSpec::real(
    "roadFeatureLength",
    "Length of the cleat and of the bump along the road; wavelength of the sine; must be > 0",
    "m",
    0.02,
    0.0,
    MAX_FEATURE_LENGTH,
)
.above_min();
pub const ROAD_START: ParamSpec = ParamSpec::real(
    "roadStart",
    "Road coordinate where the feature begins (the cleat's front face, the bump's start, the step, the start of the sine and of the random road), ahead of the wheel centre's start",
    "m",
    1.0,
    -MAX_POSITION,
    MAX_POSITION,
);
pub const ROAD_EDGE_RADIUS: ParamSpec = ParamSpec::real(
    "roadEdgeRadius",
    "Radius of the cleat's two rounded top corners (0: sharp), at most half its length and its height",
    "m",
    0.0,
    0.0,
    MAX_FEATURE_HEIGHT,
);
pub const ROAD_FADE: ParamSpec = ParamSpec::real(
    "roadFade",
    "Length over which the sine and the random road fade in (smoothstep) from roadStart",
    "m",
    0.0,
    0.0,
    MAX_POSITION,
);
pub const ROAD_CLASS: ParamSpec = integer(ParamSpec::real(
    "roadClass",
    "ISO 8608 class of the random road: 1 A (smoothest) ... 8 H",
    "",
    2.0,
    1.0,
    8.0,
));
pub const ROAD_SEED: ParamSpec =
    integer(ParamSpec::real("roadSeed", "Seed of the random road's phases", "", 1.0, 0.0, 2147483647.0));
pub const ROAD_LENGTH: ParamSpec = ParamSpec::real(
    "roadLength",
    "Length of road sampled ahead of the start (behind it, 2 R + 1 m): past it the road goes on level at its last height; a road file is taken whole",
    "m",
    100.0,
    0.0,
    MAX_POSITION,
)
.above_min();
pub const ROAD_STEP: ParamSpec = ParamSpec::real(
    "roadStep",
    "Sampling step of the curved roads (bump, sine, random; each rounded cleat corner has at least 32 chords)",
    "m",
    2e-3,
    1e-6,
    1.0,
);

/// The road's parameters in the order of the table.
pub const SPECS: [ParamSpec; 10] = [
    ROAD,
    ROAD_HEIGHT,
    ROAD_FEATURE_LENGTH,
    ROAD_START,
    ROAD_EDGE_RADIUS,
    ROAD_FADE,
    ROAD_CLASS,
    ROAD_SEED,
    ROAD_LENGTH,
    ROAD_STEP,
];

/// The values of the road's parameters (the file itself is read by the caller, see
/// [`RoadParams::shape`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadParams {
    pub road: i32,
    pub height: f64,
    pub feature_length: f64,
    pub start: f64,
    pub edge_radius: f64,
    pub fade: f64,
    pub class: i32,
    pub seed: i32,
    pub length: f64,
    pub step: f64,
}

impl Default for RoadParams {
    /// The table's defaults.
    fn default() -> Self {
        Self {
            road: ROAD.default as i32,
            height: ROAD_HEIGHT.default,
            feature_length: ROAD_FEATURE_LENGTH.default,
            start: ROAD_START.default,
            edge_radius: ROAD_EDGE_RADIUS.default,
            fade: ROAD_FADE.default,
            class: ROAD_CLASS.default as i32,
            seed: ROAD_SEED.default as i32,
            length: ROAD_LENGTH.default,
            step: ROAD_STEP.default,
        }
    }
}

impl RoadParams {
    /// The kind code of a road read from a file.
    pub const FILE: i32 = 7;
    /// The kind code of a road fed by the master while the tyre runs (level at first).
    pub const FED: i32 = 8;

    /// The shape these values describe; `file` reads the road file (called for road = 7 only).
    /// Every value is checked against its range first; the error names the parameter.
    pub fn shape(&self, file: impl FnOnce() -> Result<RoadShape>) -> Result<RoadShape> {
        let real = [
            (ROAD_HEIGHT, self.height),
            (ROAD_FEATURE_LENGTH, self.feature_length),
            (ROAD_START, self.start),
            (ROAD_EDGE_RADIUS, self.edge_radius),
            (ROAD_FADE, self.fade),
            (ROAD_LENGTH, self.length),
            (ROAD_STEP, self.step),
        ];
        let ints = [(ROAD, self.road), (ROAD_CLASS, self.class), (ROAD_SEED, self.seed)];
        for (s, x) in real.into_iter().chain(ints.map(|(s, x)| (s, f64::from(x)))) {
            s.check(x)?;
        }
        let shape = match self.road {
            1 => RoadShape::Flat,
            2 => RoadShape::Cleat(Cleat {
                height: self.height,
                length: self.feature_length,
                edge_radius: self.edge_radius,
                start: self.start,
            }),
            3 => RoadShape::Bump { height: self.height, length: self.feature_length, start: self.start },
            4 => RoadShape::Step { height: self.height, position: self.start },
            5 => RoadShape::Sine {
                amplitude: self.height,
                wavelength: self.feature_length,
                start: self.start,
                fade: self.fade,
            },
            6 => {
                let class = char::from(b"ABCDEFGH"[(self.class - 1) as usize]);
                RoadShape::Random { road: RandomRoad::new(class, self.seed as u64, self.fade)?, start: self.start }
            }
            Self::FILE => file()?,
            _ => RoadShape::Flat,
        };
        shape.validate().map_err(|e| Error::Invalid(format!("road = {}: {e}", self.road)))?;
        Ok(shape)
    }

    /// The range of s to sample for a ring of free radius `radius` (m): from 2 R + 1 m behind the
    /// start to `length` ahead of it, and a table's whole range.
    pub fn range(&self, shape: &RoadShape, radius: f64) -> (f64, f64) {
        let behind = -(2.0 * radius + 1.0);
        let (mut from, mut to) = (behind, self.length.max(-behind));
        if let RoadShape::Tabulated(t) = shape
            && let (Some(first), Some(last)) = (t.points().first(), t.points().last())
        {
            from = from.min(first.0);
            to = to.max(last.0);
        }
        (from, to)
    }
}
