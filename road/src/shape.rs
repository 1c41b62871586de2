//! Roads along their length, for two uses:
//!
//! - [`RoadProfile`]: the road height under the contact point as a function of time, for the
//!   co-simulation scenarios (the base-node contact): a flat road, a (1 - cos) bump, and a random
//!   road of an ISO 8608 roughness class, sampled at x = v t, v the road speed (Omega R for the
//!   rolling ring).
//! - [`RoadShape`]: the road as a curve for the footprint contact
//!   ([`ringtire::contact::RoadCurve`], a polyline (s, z)): flat, a rectangular cleat (its top
//!   corners optionally rounded), a (1 - cos) bump, a step, a sine, the ISO 8608 random road, or
//!   a table read from a file. [`RoadShape::curve`] samples it over a range of s; the corners of
//!   the cleat and the step are vertices exactly, a vertical wall two vertices at one s.

use std::fmt;
use std::path::Path;

use ringtire::contact::RoadCurve;
use ringtire::{Error, Result};

/// A road profile along its length.
#[derive(Clone, Debug, PartialEq)]
pub enum RoadProfile {
    Flat,
    /// z = height (1 - cos(2 pi (x - start) / length)) / 2 for start <= x <= start + length.
    Bump {
        height: f64,
        length: f64,
        start: f64,
    },
    /// Harmonic superposition with the ISO 8608 displacement PSD G(n) = G(n0) (n / n0)^-2,
    /// n0 = 0.1 cycles/m, over 0.011-2.83 cycles/m, faded in over the first `fade` metres so
    /// that the road starts at its stationary level.
    Random(RandomRoad),
}

/// An ISO 8608 random road realisation.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomRoad {
    pub class: char,
    pub seed: u64,
    /// Fade-in length, m.
    pub fade: f64,
    /// (amplitude m, spatial frequency cycles/m, phase rad) of each harmonic.
    harmonics: Vec<(f64, f64, f64)>,
}

/// ISO 8608 geometric-mean displacement PSD at n0 = 0.1 cycles/m for classes A-H, m^3.
pub fn iso8608_gd_n0(class: char) -> Option<f64> {
    let k = "ABCDEFGH".find(class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// SplitMix64: a small deterministic generator (the same phases on every machine).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl RandomRoad {
    /// Spatial frequency band of ISO 8608, cycles/m.
    pub const N_MIN: f64 = 0.011;
    pub const N_MAX: f64 = 2.83;
    /// Number of harmonics.
    pub const COUNT: usize = 2000;

    pub fn new(class: char, seed: u64, fade: f64) -> Result<Self> {
        let gd0 = iso8608_gd_n0(class)
            .ok_or_else(|| Error::Invalid(format!("road class `{class}` is not an ISO 8608 class (A-H)")))?;
        if !(fade.is_finite() && fade >= 0.0) {
            return Err(Error::Invalid(format!("road fade-in length {fade} m must be >= 0")));
        }
        let dn = (Self::N_MAX - Self::N_MIN) / Self::COUNT as f64;
        let mut state = seed;
        let harmonics = (0..Self::COUNT)
            .map(|i| {
                let n = Self::N_MIN + (i as f64 + 0.5) * dn;
                let psd = gd0 * (n / 0.1).powi(-2);
                let phase = 2.0 * std::f64::consts::PI * (splitmix64(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
                ((2.0 * psd * dn).sqrt(), n, phase)
            })
            .collect();
        Ok(Self { class: class.to_ascii_uppercase(), seed, fade, harmonics })
    }

    fn height(&self, x: f64) -> f64 {
        // A smoothstep window over [0, fade]: the road starts at its stationary level with zero
        // slope.
        let w = if x <= 0.0 {
            0.0
        } else if x < self.fade {
            let s = x / self.fade;
            s * s * (3.0 - 2.0 * s)
        } else {
            1.0
        };
        if w == 0.0 {
            return 0.0;
        }
        w * self.harmonics.iter().map(|&(a, n, phi)| a * (2.0 * std::f64::consts::PI * n * x + phi).cos()).sum::<f64>()
    }

    /// Root-mean-square height of the realisation (without the fade-in), m.
    pub fn rms(&self) -> f64 {
        (0.5 * self.harmonics.iter().map(|h| h.0 * h.0).sum::<f64>()).sqrt()
    }
}

impl RoadProfile {
    /// The road height at distance x, m.
    pub fn height_at(&self, x: f64) -> f64 {
        match self {
            RoadProfile::Flat => 0.0,
            RoadProfile::Bump { height, length, start } => {
                let s = (x - start) / length;
                if (0.0..=1.0).contains(&s) {
                    0.5 * height * (1.0 - (2.0 * std::f64::consts::PI * s).cos())
                } else {
                    0.0
                }
            }
            RoadProfile::Random(r) => r.height(x),
        }
    }

    pub fn validate(&self) -> Result<()> {
        if let RoadProfile::Bump { height, length, start } = self
            && !(height.is_finite() && height.abs() <= 1.0 && *length > 0.0 && length.is_finite() && start.is_finite())
        {
            return Err(Error::Invalid(format!(
                "bump height {height} m (|h| <= 1), length {length} m (> 0) and start {start} m must be finite"
            )));
        }
        Ok(())
    }
}

/// The largest |height| of a cleat, bump, step or sine (its amplitude), m.
pub const MAX_FEATURE_HEIGHT: f64 = 1.0;
/// The largest length of a cleat or bump and the largest wavelength of a sine, m.
pub const MAX_FEATURE_LENGTH: f64 = 1000.0;
/// The largest |position| (start of a feature, ends of a sampled range), m.
pub const MAX_POSITION: f64 = 1e6;
/// The most vertices [`RoadShape::curve`] produces.
pub const MAX_VERTICES: usize = 10_000_000;
/// The fewest straight segments of each rounded corner of a cleat (a quarter circle).
pub const MIN_ARC_SEGMENTS: usize = 32;
/// The most straight segments of each rounded corner of a cleat.
pub const MAX_ARC_SEGMENTS: usize = 4096;

/// `[lo, hi] unit` or `(lo, hi] unit`, as the physics' messages write a range.
fn range(lo: f64, lo_open: bool, hi: f64, unit: &str) -> String {
    use ringtire::ring::params::fmt_num;
    format!("{}{}, {}] {unit}", if lo_open { "(" } else { "[" }, fmt_num(lo), fmt_num(hi))
}

/// Checks `lo <= value <= hi` (`lo < value` if `lo_open`), finite; the error names the
/// quantity, its value and the allowed range, and adds `why` (the reason of a bound) if any.
fn check(what: &str, value: f64, (lo, lo_open): (f64, bool), hi: f64, unit: &str, why: &str) -> Result<()> {
    let above = if lo_open { value > lo } else { value >= lo };
    if value.is_finite() && above && value <= hi {
        return Ok(());
    }
    let why = if why.is_empty() { String::new() } else { format!(" ({why})") };
    Err(Error::Invalid(format!(
        "road: {what} = {value} {unit} is outside the allowed range {}{why}",
        range(lo, lo_open, hi, unit)
    )))
}

/// A road position: finite, within +-[`MAX_POSITION`].
fn check_position(what: &str, value: f64) -> Result<()> {
    check(what, value, (-MAX_POSITION, false), MAX_POSITION, "m", "")
}

/// A rectangular cleat across the road: a bar of `height` and `length` whose two top corners
/// are rounded by quarter circles of `edge_radius` (0: sharp corners).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cleat {
    /// Height above the road, m (> 0).
    pub height: f64,
    /// Length along the road, m (> 0).
    pub length: f64,
    /// Radius of the arcs rounding the two top corners, m: 0 (sharp) up to half the length
    /// and up to the height.
    pub edge_radius: f64,
    /// Road coordinate of the front face (the face a wheel rolling towards +s meets first), m.
    pub start: f64,
}

impl Cleat {
    /// A sharp-cornered cleat.
    pub fn new(height: f64, length: f64, start: f64) -> Self {
        Self { height, length, edge_radius: 0.0, start }
    }

    /// Checks the dimensions; the error names the quantity, its value and its allowed range.
    pub fn validate(&self) -> Result<()> {
        check("cleat height", self.height, (0.0, true), MAX_FEATURE_HEIGHT, "m", "")?;
        check("cleat length", self.length, (0.0, true), MAX_FEATURE_LENGTH, "m", "")?;
        check_position("cleat start", self.start)?;
        let limit = (0.5 * self.length).min(self.height);
        check(
            "cleat edge radius",
            self.edge_radius,
            (0.0, false),
            limit,
            "m",
            &format!("at most half the cleat length {} m and at most the cleat height {} m", self.length, self.height),
        )
    }

    /// The road coordinate of the cleat's middle, m.
    pub fn centre(&self) -> f64 {
        self.start + 0.5 * self.length
    }

    /// The cross-section area of the cleat, m^2: height x length less the two corners cut off
    /// by the rounding, 2 (r^2 - pi r^2 / 4) = (4 - pi) r^2 / 2.
    pub fn area(&self) -> f64 {
        let r = self.edge_radius;
        self.height * self.length - 0.5 * (4.0 - std::f64::consts::PI) * r * r
    }

    /// The number of straight segments of each rounded corner when sampled with `step` (m): as
    /// many as keep each chord at most `step` long, at least [`MIN_ARC_SEGMENTS`] (a sagitta
    /// below r (1 - cos(pi / 128)) = 3.0e-4 r) and at most [`MAX_ARC_SEGMENTS`]. Zero for sharp
    /// corners.
    pub fn arc_segments(&self, step: f64) -> usize {
        if self.edge_radius <= 0.0 {
            return 0;
        }
        let quarter = 0.5 * std::f64::consts::PI * self.edge_radius;
        let by_step = if step > 0.0 { (quarter / step).ceil() } else { f64::INFINITY };
        (by_step.min(MAX_ARC_SEGMENTS as f64) as usize).max(MIN_ARC_SEGMENTS)
    }

    /// The height of the cleat's surface at s (0 off the cleat; on a face the higher end, the
    /// top of the face), m.
    pub fn height_at(&self, s: f64) -> f64 {
        let (h, r, a, b) = (self.height, self.edge_radius, self.start, self.start + self.length);
        if s < a || s > b {
            return 0.0;
        }
        let arc = |d: f64| h - r + (r * r - d * d).max(0.0).sqrt();
        if s < a + r {
            arc(a + r - s)
        } else if s > b - r {
            arc(s - (b - r))
        } else {
            h
        }
    }

    /// The outline from the foot of the front face to the foot of the rear face: the faces as
    /// vertical walls (two vertices at one s), each rounded corner as [`Cleat::arc_segments`]
    /// chords between points on the circle, the corners' ends exactly.
    pub fn vertices(&self, step: f64) -> Vec<(f64, f64)> {
        let (h, r, a, b) = (self.height, self.edge_radius, self.start, self.start + self.length);
        if r <= 0.0 {
            return vec![(a, 0.0), (a, h), (b, h), (b, 0.0)];
        }
        let n = self.arc_segments(step);
        let quarter = 0.5 * std::f64::consts::PI;
        let mut out = Vec::with_capacity(2 * n + 4);
        out.push((a, 0.0));
        // Front corner: centre (a + r, h - r), from the face (angle pi) to the top (pi / 2).
        out.push((a, h - r));
        for k in 1..n {
            let phi = std::f64::consts::PI - quarter * k as f64 / n as f64;
            out.push((a + r + r * phi.cos(), h - r + r * phi.sin()));
        }
        out.push((a + r, h));
        // Rear corner: centre (b - r, h - r), from the top (pi / 2) to the face (0).
        out.push((b - r, h));
        for k in 1..n {
            let phi = quarter - quarter * k as f64 / n as f64;
            out.push((b - r + r * phi.cos(), h - r + r * phi.sin()));
        }
        out.push((b, h - r));
        out.push((b, 0.0));
        dedup(out)
    }
}

/// A road profile table (s, z), m: a polyline, level beyond its ends, read from a file or
/// given.
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedRoad {
    /// Where the table came from (the file's path), for messages and descriptions.
    pub source: String,
    points: Vec<(f64, f64)>,
}

impl TabulatedRoad {
    /// Reads a two-column text or CSV file: one point `s, z` (m) per line, the two numbers
    /// separated by a comma (spaces around it allowed), or by spaces or tabs; `#` starts a
    /// comment (to the end of the line); blank lines are skipped; the first line with content
    /// may be a header of two names (`s,z`). s must not decrease; at most two points may share
    /// an s (a vertical wall). Errors name the file, the line and what was expected.
    pub fn read(path: &Path) -> Result<Self> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Invalid(format!("cannot read the road file `{source}`: {e}")))?;
        Self::parse(&text, &source)
    }

    /// The table in `text` (the format of [`TabulatedRoad::read`]); `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let err = |line: usize, what: String| Error::Invalid(format!("road file `{source}`, line {line}: {what}"));
        let mut points: Vec<(f64, f64)> = Vec::new();
        let mut lines: Vec<usize> = Vec::new();
        let mut first = true;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let content = raw.split('#').next().unwrap_or("").trim();
            if content.is_empty() {
                continue;
            }
            let fields: Vec<&str> = if content.contains(',') {
                content.split(',').map(str::trim).collect()
            } else {
                content.split_whitespace().collect()
            };
            let is_first = std::mem::replace(&mut first, false);
            if fields.len() != 2 {
                return Err(err(
                    line,
                    format!(
                        "expected two numbers `s, z` (m) separated by a comma, spaces or a tab, found {} field{} in `{content}`",
                        fields.len(),
                        if fields.len() == 1 { "" } else { "s" }
                    ),
                ));
            }
            let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
            if is_first && numbers.iter().all(Option::is_none) && fields.iter().all(|f| !f.is_empty()) {
                continue; // a header: `s,z`
            }
            let mut value = [0.0; 2];
            for (j, (name, (field, number))) in ["s", "z"].iter().zip(fields.iter().zip(&numbers)).enumerate() {
                let x =
                    number.ok_or_else(|| err(line, format!("expected a number for {name} (m), found `{field}`")))?;
                if !x.is_finite() {
                    return Err(err(line, format!("{name} = {x} m is not finite (allowed: finite numbers)")));
                }
                value[j] = x;
            }
            let [s, z] = value;
            if let (Some(&(s0, _)), Some(&l0)) = (points.last(), lines.last()) {
                if s < s0 {
                    return Err(err(
                        line,
                        format!("s = {s} m is smaller than s = {s0} m on line {l0} (s must not decrease)"),
                    ));
                }
                let n = points.len();
                if n >= 2 && s == s0 && points[n - 2].0 == s0 {
                    return Err(err(
                        line,
                        format!(
                            "a third point at s = {s} m (lines {}, {l0} and {line}); at most two points may share s (a vertical wall)",
                            lines[n - 2]
                        ),
                    ));
                }
            }
            points.push((s, z));
            lines.push(line);
        }
        if points.is_empty() {
            return Err(Error::Invalid(format!(
                "road file `{source}`: no (s, z) points (expected lines `s, z` in metres; `#` starts a comment)"
            )));
        }
        Ok(Self { source: source.to_string(), points })
    }

    /// A table from points (s, z), m; `source` names it in messages.
    pub fn from_points(points: Vec<(f64, f64)>, source: &str) -> Result<Self> {
        let (s, z): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
        RoadCurve::tabulated(s, z).map_err(|e| Error::Invalid(format!("{source}: {e}")))?;
        Ok(Self { source: source.to_string(), points })
    }

    /// The points (s, z), m.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

/// The road as a curve for the footprint contact. Heights are relative to the level road
/// (z = 0 at the start); s is the road coordinate, the wheel rolling towards +s.
#[derive(Clone, Debug, PartialEq)]
pub enum RoadShape {
    /// z = 0.
    Flat,
    /// A rectangular cleat, its top corners optionally rounded.
    Cleat(Cleat),
    /// z = height (1 - cos(2 pi (s - start) / length)) / 2 for start <= s <= start + length.
    Bump { height: f64, length: f64, start: f64 },
    /// z = 0 before `position`, `height` from it on: a vertical wall at `position`.
    Step { height: f64, position: f64 },
    /// z = w(s) amplitude sin(2 pi (s - start) / wavelength) from `start` on (zero phase there),
    /// w the smoothstep window of the random road over [start, start + fade] (1 if fade = 0).
    Sine { amplitude: f64, wavelength: f64, start: f64, fade: f64 },
    /// The ISO 8608 random road of [`RandomRoad`] (its own fade-in), its x = 0 at `start`.
    Random { road: RandomRoad, start: f64 },
    /// A table (s, z), level beyond its ends.
    Tabulated(TabulatedRoad),
}

/// The smoothstep window over [0, fade]: 0 before, 1 after, zero slope at both ends.
fn window(x: f64, fade: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x < fade {
        let s = x / fade;
        s * s * (3.0 - 2.0 * s)
    } else {
        1.0
    }
}

/// Consecutive equal points merged.
fn dedup(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.dedup();
    points
}

/// The height of the polyline `points` (s non-decreasing, level beyond its ends) at an s that
/// is not one of its vertices' s.
fn between(points: &[(f64, f64)], s: f64) -> f64 {
    let k = points.partition_point(|p| p.0 < s);
    if k == 0 {
        points[0].1
    } else if k == points.len() {
        points[k - 1].1
    } else {
        let ((s0, z0), (s1, z1)) = (points[k - 1], points[k]);
        z0 + (z1 - z0) * (s - s0) / (s1 - s0)
    }
}

/// The part of the polyline `points` (not empty) over [from, to], with end vertices at from
/// and to.
fn clip(points: &[(f64, f64)], from: f64, to: f64) -> Vec<(f64, f64)> {
    let inside: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0 >= from && p.0 <= to).collect();
    let mut out = Vec::with_capacity(inside.len() + 2);
    if inside.first().is_none_or(|p| p.0 > from) {
        out.push((from, between(points, from)));
    }
    out.extend(inside);
    if out.last().is_none_or(|p| p.0 < to) {
        out.push((to, between(points, to)));
    }
    out
}

impl From<RoadProfile> for RoadShape {
    /// The co-simulation profile as a curve: the bump and the random road are the same
    /// functions of s (the random road starting at s = 0).
    fn from(p: RoadProfile) -> Self {
        match p {
            RoadProfile::Flat => RoadShape::Flat,
            RoadProfile::Bump { height, length, start } => RoadShape::Bump { height, length, start },
            RoadProfile::Random(road) => RoadShape::Random { road, start: 0.0 },
        }
    }
}

impl RoadShape {
    /// Checks the parameters; the error names the quantity, its value and its allowed range.
    pub fn validate(&self) -> Result<()> {
        let h = (-MAX_FEATURE_HEIGHT, false);
        match self {
            RoadShape::Flat | RoadShape::Tabulated(_) => Ok(()),
            RoadShape::Cleat(c) => c.validate(),
            RoadShape::Bump { height, length, start } => {
                check("bump height", *height, h, MAX_FEATURE_HEIGHT, "m", "")?;
                check("bump length", *length, (0.0, true), MAX_FEATURE_LENGTH, "m", "")?;
                check_position("bump start", *start)
            }
            RoadShape::Step { height, position } => {
                check("step height", *height, h, MAX_FEATURE_HEIGHT, "m", "")?;
                check_position("step position", *position)
            }
            RoadShape::Sine { amplitude, wavelength, start, fade } => {
                check("sine amplitude", *amplitude, (0.0, false), MAX_FEATURE_HEIGHT, "m", "")?;
                check("sine wavelength", *wavelength, (0.0, true), MAX_FEATURE_LENGTH, "m", "")?;
                check_position("sine start", *start)?;
                check("sine fade-in length", *fade, (0.0, false), MAX_POSITION, "m", "")
            }
            RoadShape::Random { road, start } => {
                check("random road fade-in length", road.fade, (0.0, false), MAX_POSITION, "m", "")?;
                check_position("random road start", *start)
            }
        }
    }

    /// The height of the road at s, m: the exact shape (the rounded corners as circles); at a
    /// vertical wall the higher end, as [`RoadCurve::height`].
    pub fn height_at(&self, s: f64) -> f64 {
        match self {
            RoadShape::Flat => 0.0,
            RoadShape::Cleat(c) => c.height_at(s),
            RoadShape::Bump { height, length, start } => {
                RoadProfile::Bump { height: *height, length: *length, start: *start }.height_at(s)
            }
            RoadShape::Step { height, position } => {
                if s < *position {
                    0.0
                } else if s == *position {
                    height.max(0.0)
                } else {
                    *height
                }
            }
            RoadShape::Sine { amplitude, wavelength, start, fade } => {
                let x = s - start;
                if x <= 0.0 {
                    return 0.0;
                }
                let w = if *fade > 0.0 { window(x, *fade) } else { 1.0 };
                w * amplitude * (2.0 * std::f64::consts::PI * x / wavelength).sin()
            }
            RoadShape::Random { road, start } => road.height(s - start),
            RoadShape::Tabulated(t) => {
                let p = &t.points;
                let k = p.partition_point(|q| q.0 < s);
                // At a vertex's s (one or two vertices, a wall): the highest there.
                let at: Vec<f64> = p[k..].iter().take_while(|q| q.0 == s).map(|q| q.1).collect();
                if at.is_empty() { between(p, s) } else { at.iter().copied().fold(f64::NEG_INFINITY, f64::max) }
            }
        }
    }

    /// The road over [from, to] as a polyline, sampled every `step` (m) where it is curved:
    /// the flat parts, the cleat's faces and top and the step as their corner vertices exactly
    /// (a vertical wall as two vertices at one s); the cleat's rounded corners as
    /// [`Cleat::arc_segments`] chords; the bump, the sine and the random road at
    /// s = start + k step and at their breakpoints (the bump's ends, the end of a fade-in); a
    /// table as its own vertices. Vertices at `from` and `to` end it (beyond them the curve is
    /// level, as every [`RoadCurve`]).
    pub fn curve(&self, from: f64, to: f64, step: f64) -> Result<RoadCurve> {
        self.validate()?;
        check_position("road range start", from)?;
        check_position("road range end", to)?;
        if to <= from {
            return Err(Error::Invalid(format!(
                "road: range end = {to} m is outside the allowed range (range start {from} m, {MAX_POSITION:e}] m"
            )));
        }
        check("road sampling step", step, (0.0, true), to - from, "m", "at most the range's length")?;
        let points = match self {
            RoadShape::Flat => vec![(from, 0.0), (to, 0.0)],
            RoadShape::Cleat(c) => clip(&c.vertices(step), from, to),
            RoadShape::Step { height, position } => clip(&[(*position, 0.0), (*position, *height)], from, to),
            RoadShape::Tabulated(t) => clip(&t.points, from, to),
            RoadShape::Bump { length, start, .. } => {
                self.sampled(from, to, step, (*start, start + length), &[*start, start + length])?
            }
            RoadShape::Sine { start, fade, .. } => {
                self.sampled(from, to, step, (*start, f64::INFINITY), &[*start, start + fade])?
            }
            RoadShape::Random { road, start } => {
                self.sampled(from, to, step, (*start, f64::INFINITY), &[*start, start + road.fade])?
            }
        };
        let points = dedup(points);
        let (s, z): (Vec<f64>, Vec<f64>) = points.into_iter().unzip();
        RoadCurve::tabulated(s, z)
    }

    /// Samples of [`RoadShape::height_at`] at from, to, the breakpoints within and the grid
    /// lo + k step over [lo, hi] within [from, to] (grid points within step / 10^6 of another
    /// sample dropped).
    fn sampled(&self, from: f64, to: f64, step: f64, (lo, hi): (f64, f64), breaks: &[f64]) -> Result<Vec<(f64, f64)>> {
        let mut fixed = vec![from, to];
        fixed.extend(breaks.iter().copied().filter(|b| (from..=to).contains(b)));
        let (a, b) = (from.max(lo), to.min(hi));
        let mut s = fixed.clone();
        if a < b {
            let (k0, k1) = (((a - lo) / step).ceil(), ((b - lo) / step).floor());
            if k1 - k0 + 1.0 > MAX_VERTICES as f64 {
                return Err(Error::Invalid(format!(
                    "road: {} samples over [{a}, {b}] m every {step} m is outside the allowed range [1, {MAX_VERTICES}] \
                     (a longer sampling step or a shorter range)",
                    k1 - k0 + 1.0
                )));
            }
            let near = step * 1e-6;
            let mut k = k0;
            while k <= k1 {
                let x = lo + k * step;
                if fixed.iter().all(|f| (f - x).abs() > near) {
                    s.push(x);
                }
                k += 1.0;
            }
        }
        s.sort_by(f64::total_cmp);
        s.dedup();
        Ok(s.into_iter().map(|x| (x, self.height_at(x))).collect())
    }
}

impl fmt::Display for RoadShape {
    /// The road in words: "a 0.01 m high, 0.02 m long cleat (sharp corners) from s = 0.3 m".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RoadShape::Flat => write!(f, "a flat road"),
            RoadShape::Cleat(c) => {
                write!(f, "a {} m high, {} m long cleat ", c.height, c.length)?;
                if c.edge_radius > 0.0 {
                    write!(f, "(edge radius {} m)", c.edge_radius)?;
                } else {
                    write!(f, "(sharp corners)")?;
                }
                write!(f, " from s = {} m", c.start)
            }
            RoadShape::Bump { height, length, start } => {
                write!(f, "a {height} m high, {length} m long (1 - cos) bump from s = {start} m")
            }
            RoadShape::Step { height, position } => write!(f, "a {height} m step at s = {position} m"),
            RoadShape::Sine { amplitude, wavelength, start, fade } => {
                write!(f, "a sine of amplitude {amplitude} m and wavelength {wavelength} m from s = {start} m")?;
                if *fade > 0.0 { write!(f, ", faded in over {fade} m") } else { write!(f, " (zero phase there)") }
            }
            RoadShape::Random { road, start } => write!(
                f,
                "an ISO 8608 class {} random road (seed {}) from s = {start} m, faded in over {} m",
                road.class, road.seed, road.fade
            ),
            RoadShape::Tabulated(t) => {
                let (a, b) = (t.points[0].0, t.points[t.points.len() - 1].0);
                write!(f, "the road of `{}` ({} points, s from {a} to {b} m)", t.source, t.points.len())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso8608_class_b_has_the_standard_spectrum_and_is_reproducible() {
        assert_eq!(iso8608_gd_n0('B'), Some(64e-6));
        assert_eq!(iso8608_gd_n0('a'), Some(16e-6));
        assert_eq!(iso8608_gd_n0('Z'), None);
        let r = RandomRoad::new('B', 7, 5.0).unwrap();
        // The variance is the PSD integrated over the band: G0 n0^2 (1/n_min - 1/n_max).
        let expected = (64e-6 * 0.01 * (1.0 / RandomRoad::N_MIN - 1.0 / RandomRoad::N_MAX)).sqrt();
        // The harmonics' finite band against the integral: measured 6.8e-4.
        assert!((r.rms() - expected).abs() < 1e-3 * expected, "{} vs {expected}", r.rms());
        // Deterministic for a seed, different for another.
        let r2 = RandomRoad::new('B', 7, 5.0).unwrap();
        let r3 = RandomRoad::new('B', 8, 5.0).unwrap();
        assert_eq!(r.height(12.3), r2.height(12.3));
        assert_ne!(r.height(12.3), r3.height(12.3));
        // Faded in from the stationary level.
        assert_eq!(r.height(0.0), 0.0);
        // Measured 1.8e-10 m at 1 mm; bound 1e-9.
        assert!(r.height(1e-3).abs() < 1e-9);
    }

    /// The generated signal has the ISO 8608 spectrum: Welch's estimate (Hann windows of
    /// 100 m, half overlapping, over 2 km sampled every 5 cm) of the one-sided displacement PSD,
    /// averaged over octave bands of 0.05-2.8 cycles/m, against G_d(n) = G0 (n / n0)^-2 averaged
    /// over the same bins (39 segments, 5 to 120 bins per band). Measured ratios 0.988-1.051;
    /// bound 15 % (3x the largest deviation); a road one class off (4x the PSD) fails in every
    /// band.
    #[test]
    fn the_generated_road_has_the_iso8608_spectrum() {
        let g0 = 64e-6;
        let r = RandomRoad::new('B', 3, 0.0).unwrap();
        let (dx, seg, total) = (0.05, 2000usize, 40_000usize);
        let x: Vec<f64> = (0..total).map(|k| r.height(k as f64 * dx)).collect();
        let w: Vec<f64> =
            (0..seg).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / seg as f64).cos()).collect();
        let w2: f64 = w.iter().map(|v| v * v).sum::<f64>() * dx;
        let length = seg as f64 * dx;
        let bands = [(0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.8), (0.8, 1.6), (1.6, 2.8)];
        for (lo, hi) in bands {
            let bins: Vec<f64> =
                (1..).map(|k| k as f64 / length).skip_while(|n| *n < lo).take_while(|n| *n < hi).collect();
            let (mut measured, mut expected) = (0.0, 0.0);
            for &n in &bins {
                let mut psd = 0.0;
                let mut count = 0;
                for start in (0..=total - seg).step_by(seg / 2) {
                    let (mut re, mut im) = (0.0, 0.0);
                    for k in 0..seg {
                        let phase = 2.0 * std::f64::consts::PI * n * k as f64 * dx;
                        let v = w[k] * x[start + k];
                        re += v * phase.cos();
                        im -= v * phase.sin();
                    }
                    psd += 2.0 * (re * re + im * im) * dx * dx / w2;
                    count += 1;
                }
                measured += psd / count as f64;
                expected += g0 * (n / 0.1).powi(-2);
            }
            let ratio = measured / expected;
            println!("{lo}-{hi} cycles/m ({} bins): Welch / ISO 8608 = {ratio:.3}", bins.len());
            assert!((ratio - 1.0).abs() < 0.15, "band {lo}-{hi}: ratio {ratio}");
        }
    }

    #[test]
    fn the_bump_is_a_raised_cosine() {
        let b = RoadProfile::Bump { height: 0.01, length: 0.2, start: 1.0 };
        assert_eq!(b.height_at(0.99), 0.0);
        // A few ulp (measured 0 and 6.9e-18).
        assert!((b.height_at(1.1) - 0.01).abs() < 2e-17);
        assert!((b.height_at(1.05) - 0.005).abs() < 2e-17);
        assert_eq!(b.height_at(1.21), 0.0);
    }
}
