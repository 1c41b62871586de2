//! The road as a curve in its vertical plane: the height z(s) (m) along the road coordinate s
//! (m), as a polyline, and the closest point of that curve to a point of the tyre.
//!
//! A polyline is the one representation: a tabulated profile is one, and every analytic profile
//! (cleat, bump, sine, random road; built in `ringtire-vehicle`) is sampled into one, with its
//! corners as vertices. Two consecutive vertices may share s (a vertical wall, the face of a
//! rectangular cleat). Beyond its ends the road continues level at the end heights.

use crate::error::{Error, Result};

/// A road profile: vertices (s, z), s non-decreasing.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadCurve {
    s: Vec<f64>,
    z: Vec<f64>,
    /// The highest and lowest z.
    top: f64,
    bottom: f64,
    /// Whether the polyline turns at each vertex.
    corner: Vec<bool>,
    /// The lowest and highest z of each block of [`BLOCK`] vertices (block j: vertices
    /// j BLOCK .. (j + 1) BLOCK), so that searches over a dense road skip what cannot matter.
    blocks: Vec<(f64, f64)>,
}

/// Vertices per block of [`RoadCurve`]'s height bounds.
const BLOCK: usize = 16;

/// The point of the road curve nearest to a point P = (s, z), with the signed distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// (P - C) . normal: positive above the road (in the air), negative below (inside it), m.
    pub distance: f64,
    /// The nearest point C of the curve (s, z), m.
    pub point: [f64; 2],
    /// Unit normal at C pointing out of the road (into the air), (s, z) components: the
    /// direction in which the road pushes P.
    pub normal: [f64; 2],
    /// Whether C is a vertex (a corner of the polyline) rather than a point inside a segment:
    /// the normal then turns with P, d(normal)/dP = (I - n n') / distance.
    pub at_vertex: bool,
}

impl RoadCurve {
    /// A flat road at height 0.
    pub fn flat() -> Self {
        Self { s: vec![0.0], z: vec![0.0], top: 0.0, bottom: 0.0, corner: vec![false], blocks: vec![(0.0, 0.0)] }
    }

    /// A tabulated profile. `s` must be finite and non-decreasing (at most two vertices at one s,
    /// a vertical wall), `z` finite, both of the same length >= 1.
    pub fn tabulated(s: Vec<f64>, z: Vec<f64>) -> Result<Self> {
        if s.len() != z.len() {
            return Err(Error::Invalid(format!(
                "road profile: {} values of s but {} of z (one height per position)",
                s.len(),
                z.len()
            )));
        }
        if s.is_empty() {
            return Err(Error::Invalid("road profile: no points (at least one (s, z) pair is needed)".into()));
        }
        for (k, (&sk, &zk)) in s.iter().zip(&z).enumerate() {
            if !sk.is_finite() || !zk.is_finite() {
                return Err(Error::Invalid(format!(
                    "road profile: point {k} (s = {sk} m, z = {zk} m) is not finite (allowed: finite numbers)"
                )));
            }
            if k > 0 && sk < s[k - 1] {
                return Err(Error::Invalid(format!(
                    "road profile: s decreases at point {k}: s = {sk} m after {} m (allowed: non-decreasing s)",
                    s[k - 1]
                )));
            }
            if k > 1 && sk == s[k - 1] && sk == s[k - 2] {
                return Err(Error::Invalid(format!(
                    "road profile: three points at s = {sk} m (points {}-{k}); allowed: at most two (a vertical wall)",
                    k - 2
                )));
            }
        }
        let (top, bottom) = z.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), &v| (hi.max(v), lo.min(v)));
        let blocks = z
            .chunks(BLOCK)
            .map(|b| b.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v))))
            .collect();
        let mut road = Self { s, z, top, bottom, corner: Vec::new(), blocks };
        road.corner = (0..road.s.len()).map(|k| road.turns_at(k)).collect();
        Ok(road)
    }

    /// The vertices' positions s, m.
    pub fn s(&self) -> &[f64] {
        &self.s
    }

    /// The vertices' heights z, m.
    pub fn z(&self) -> &[f64] {
        &self.z
    }

    /// The highest and lowest point, m.
    pub fn height_range(&self) -> (f64, f64) {
        (self.top, self.bottom)
    }

    /// Bounds (lowest, highest) of the surface's height over [s0, s1] (s0 <= s1): the extreme
    /// vertices of the segments that cover it (the level continuations beyond the ends at the
    /// end heights), m. Equal bounds: the road is level there.
    pub fn height_bounds(&self, s0: f64, s1: f64) -> (f64, f64) {
        let n = self.s.len();
        let mut k = self.s.partition_point(|&x| x < s0).saturating_sub(1);
        let (mut lo, mut hi) = (self.z[k], self.z[k]);
        // Vertex k + 1 counts while s_k <= s1: a whole block at once when it starts at k + 1 and
        // every vertex before its last is at or before s1 (s does not decrease).
        while k + 1 < n && self.s[k] <= s1 {
            if (k + 1) % BLOCK == 0 && k + BLOCK < n && self.s[k + BLOCK - 1] <= s1 {
                let (a, b) = self.blocks[(k + 1) / BLOCK];
                (lo, hi) = (lo.min(a), hi.max(b));
                k += BLOCK;
            } else {
                k += 1;
                (lo, hi) = (lo.min(self.z[k]), hi.max(self.z[k]));
            }
        }
        (lo, hi)
    }

    /// The height of the road surface at s (linear between vertices; at a vertical wall the
    /// higher of its two ends), m.
    pub fn height(&self, s: f64) -> f64 {
        let n = self.s.len();
        if s <= self.s[0] {
            return if n > 1 && self.s[1] == self.s[0] && s == self.s[0] {
                self.z[0].max(self.z[1])
            } else {
                self.z[0]
            };
        }
        if s >= self.s[n - 1] {
            return if n > 1 && self.s[n - 2] == self.s[n - 1] && s == self.s[n - 1] {
                self.z[n - 1].max(self.z[n - 2])
            } else {
                self.z[n - 1]
            };
        }
        // The first vertex with s_k > s: s lies in [s_{k-1}, s_k).
        let k = self.s.partition_point(|&x| x <= s);
        let (s0, s1, z0, z1) = (self.s[k - 1], self.s[k], self.z[k - 1], self.z[k]);
        let h = z0 + (z1 - z0) * (s - s0) / (s1 - s0);
        // At a wall (two vertices at s_{k-1} = s) the higher end.
        if s == s0 && k >= 2 && self.s[k - 2] == s0 { h.max(self.z[k - 2]) } else { h }
    }

    /// The nearest point of the curve to P = (s, z) among the points within `radius` (m) of
    /// it, or `None` if there is none and P is above the road. Below the road the nearest point
    /// is always found (the search widens to the surface above P).
    pub fn closest(&self, s: f64, z: f64, radius: f64) -> Option<ClosestPoint> {
        // Far above the highest point: nothing within the radius.
        if z - self.top > radius {
            return None;
        }
        let surface = self.height(s);
        let below = z < surface;
        let r = if below { radius.max(surface - z) } else { radius };
        let n = self.s.len();
        let mut best: Option<(f64, [f64; 2], bool)> = None; // (squared distance, point, at vertex)
        // The candidates: the level continuations beyond the ends (the foot of the perpendicular
        // if it lies on them; the end vertices themselves are segment ends), the feet on the
        // segments reaching into [s - r, s + r], their vertices (corners unless the road is
        // straight through them).
        let first = self.s.partition_point(|&x| x < s - r).saturating_sub(1);
        if first + 2 * BLOCK >= n || self.s[first + 2 * BLOCK] > s + r {
            // Few vertices there: every one of them.
            let mut consider = |c: [f64; 2], at_vertex: bool| {
                let d2 = (s - c[0]).powi(2) + (z - c[1]).powi(2);
                if best.is_none_or(|(b, _, _)| d2 < b) {
                    best = Some((d2, c, at_vertex));
                }
            };
            if s < self.s[0] {
                consider([s, self.z[0]], false);
            }
            if s > self.s[n - 1] {
                consider([s, self.z[n - 1]], false);
            }
            let mut k = first;
            while k < n && (k == first || self.s[k] <= s + r) {
                if let Some(c) = self.foot(k, s, z) {
                    consider(c, false);
                }
                consider([self.s[k], self.z[k]], self.corner[k]);
                k += 1;
            }
        } else {
            // A dense road: the road's point (s, surface) is |z - surface| away, so nothing
            // farther horizontally can be nearest, and a block whose bounding box (its vertices
            // and the next block's first, the end of its last segment) is farther than the
            // nearest point so far holds nothing nearer: the same point as the search above.
            let limit = r.min((z - surface).abs());
            let mut limit2 = limit * limit;
            let mut consider = |c: [f64; 2], at_vertex: bool, limit2: &mut f64| {
                let d2 = (s - c[0]).powi(2) + (z - c[1]).powi(2);
                if best.is_none_or(|(b, _, _)| d2 < b) {
                    best = Some((d2, c, at_vertex));
                    *limit2 = limit2.min(d2);
                }
            };
            if s < self.s[0] {
                consider([s, self.z[0]], false, &mut limit2);
            }
            if s > self.s[n - 1] {
                consider([s, self.z[n - 1]], false, &mut limit2);
            }
            let first = self.s.partition_point(|&x| x < s - limit).saturating_sub(1);
            let mut k = first;
            while k < n && (k == first || self.s[k] <= s + limit) {
                if k % BLOCK == 0 && k > first {
                    let last = (k + BLOCK).min(n - 1);
                    let (lo, hi) = self.blocks[k / BLOCK];
                    let (lo, hi) = (lo.min(self.z[last]), hi.max(self.z[last]));
                    let dx = (self.s[k] - s).max(0.0).max(s - self.s[last]);
                    let dz = (lo - z).max(0.0).max(z - hi);
                    if dx * dx + dz * dz > limit2 {
                        k += BLOCK;
                        continue;
                    }
                }
                if let Some(c) = self.foot(k, s, z) {
                    consider(c, false, &mut limit2);
                }
                consider([self.s[k], self.z[k]], self.corner[k], &mut limit2);
                k += 1;
            }
        }
        let (d2, c, at_vertex) = best?;
        let d = d2.sqrt();
        if d > r && !below {
            return None;
        }
        // The outward normal: along P - C in the air, C - P inside; on the surface itself (or a
        // vanishing distance) the normal of the segment through C.
        let normal = if d > 1e-12 * (1.0 + c[0].abs() + c[1].abs()) {
            let sign = if below { -1.0 } else { 1.0 };
            [sign * (s - c[0]) / d, sign * (z - c[1]) / d]
        } else {
            self.segment_normal(c[0])
        };
        let distance = if below { -d } else { d };
        Some(ClosestPoint { distance, point: c, normal, at_vertex: at_vertex && d > 0.0 })
    }

    /// The foot of the perpendicular from (s, z) on segment k (vertices k, k + 1) if it lies
    /// inside it (not at an end; none for the last vertex).
    #[inline(always)]
    fn foot(&self, k: usize, s: f64, z: f64) -> Option<[f64; 2]> {
        if k + 1 >= self.s.len() {
            return None;
        }
        let (a, b) = ([self.s[k], self.z[k]], [self.s[k + 1], self.z[k + 1]]);
        let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dz * dz;
        let t = if len2 > 0.0 { (((s - a[0]) * dx + (z - a[1]) * dz) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (t > 0.0 && t < 1.0).then(|| [a[0] + t * dx, a[1] + t * dz])
    }

    /// Whether the polyline turns at vertex k (the end vertices turn from the level
    /// continuation).
    fn turns_at(&self, k: usize) -> bool {
        let n = self.s.len();
        let dir = |a: usize, b: usize| [self.s[b] - self.s[a], self.z[b] - self.z[a]];
        let before = if k == 0 { [1.0, 0.0] } else { dir(k - 1, k) };
        let after = if k + 1 == n { [1.0, 0.0] } else { dir(k, k + 1) };
        let cross = before[0] * after[1] - before[1] * after[0];
        // |cross| > 1e-12 |before| |after|, squared (no square roots).
        let scale2 = (before[0] * before[0] + before[1] * before[1]) * (after[0] * after[0] + after[1] * after[1]);
        cross * cross > 1e-24 * scale2 || before[0] * after[0] + before[1] * after[1] < 0.0
    }

    /// The upward unit normal of the surface at s (of the segment there; level beyond the ends).
    fn segment_normal(&self, s: f64) -> [f64; 2] {
        let n = self.s.len();
        if n < 2 || s < self.s[0] || s > self.s[n - 1] {
            return [0.0, 1.0];
        }
        let k = self.s.partition_point(|&x| x <= s).clamp(1, n - 1);
        let (dx, dz) = (self.s[k] - self.s[k - 1], self.z[k] - self.z[k - 1]);
        let len = dx.hypot(dz);
        if len > 0.0 { [-dz / len, dx / len] } else { [0.0, 1.0] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nearest point by a search over every segment and vertex (RoadCurve::closest before
    /// its search was limited), for comparison.
    fn closest_everywhere(road: &RoadCurve, s: f64, z: f64, radius: f64) -> Option<ClosestPoint> {
        if z - road.top > radius {
            return None;
        }
        let surface = road.height(s);
        let below = z < surface;
        let r = if below { radius.max(surface - z) } else { radius };
        let n = road.s.len();
        let mut best: Option<(f64, [f64; 2], bool)> = None;
        let mut consider = |c: [f64; 2], at_vertex: bool| {
            let d2 = (s - c[0]).powi(2) + (z - c[1]).powi(2);
            if best.is_none_or(|(b, _, _)| d2 < b) {
                best = Some((d2, c, at_vertex));
            }
        };
        if s < road.s[0] {
            consider([s, road.z[0]], false);
        }
        if s > road.s[n - 1] {
            consider([s, road.z[n - 1]], false);
        }
        for k in 0..n {
            if let Some(c) = road.foot(k, s, z) {
                consider(c, false);
            }
            consider([road.s[k], road.z[k]], road.corner[k]);
        }
        let (d2, c, at_vertex) = best?;
        let d = d2.sqrt();
        if d > r && !below {
            return None;
        }
        let normal = if d > 1e-12 * (1.0 + c[0].abs() + c[1].abs()) {
            let sign = if below { -1.0 } else { 1.0 };
            [sign * (s - c[0]) / d, sign * (z - c[1]) / d]
        } else {
            road.segment_normal(c[0])
        };
        Some(ClosestPoint { distance: if below { -d } else { d }, point: c, normal, at_vertex: at_vertex && d > 0.0 })
    }

    #[test]
    fn the_limited_search_finds_the_nearest_point_of_the_whole_road() {
        // A dense rough road (4000 vertices 0.1 mm apart, a cleat with vertical walls on it) and
        // points above, on and below it: the nearest point, its normal and the height bounds
        // are those of a search over every vertex, bit for bit.
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut s, mut z) = (Vec::new(), Vec::new());
        for k in 0..4000 {
            let x = k as f64 * 1e-4;
            let cleat = if (0.2..0.22).contains(&x) { 0.01 } else { 0.0 };
            if (x - 0.2).abs() < 1e-12 || (x - 0.22).abs() < 1e-12 {
                s.push(x);
                z.push(if x < 0.21 { 0.0 } else { 0.01 });
            }
            s.push(x);
            z.push(cleat + 2e-4 * (rand() - 0.5) + 0.003 * (x * 40.0).sin());
        }
        let road = RoadCurve::tabulated(s, z).unwrap();
        for _ in 0..20_000 {
            let (ps, pz, radius) = (-0.01 + 0.42 * rand(), -0.01 + 0.04 * rand(), 0.03 * rand());
            assert_eq!(road.closest(ps, pz, radius), closest_everywhere(&road, ps, pz, radius), "{ps} {pz} {radius}");
            let (a, b) = (ps, ps + 0.03 * rand());
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let k0 = road.s.partition_point(|&x| x < a).saturating_sub(1);
            let mut k = k0;
            (lo, hi) = (lo.min(road.z[k]), hi.max(road.z[k]));
            while k + 1 < road.s.len() && road.s[k] <= b {
                k += 1;
                (lo, hi) = (lo.min(road.z[k]), hi.max(road.z[k]));
            }
            assert_eq!(road.height_bounds(a, b), (lo, hi), "{a} {b}");
        }
    }

    fn cleat() -> RoadCurve {
        RoadCurve::tabulated(vec![0.0, 1.0, 1.0, 1.02, 1.02, 2.0], vec![0.0, 0.0, 0.01, 0.01, 0.0, 0.0]).unwrap()
    }

    #[test]
    fn flat_road_distance_is_the_height() {
        let r = RoadCurve::flat();
        let c = r.closest(3.0, 0.004, 0.005).unwrap();
        assert_eq!((c.distance, c.normal, c.at_vertex), (0.004, [0.0, 1.0], false));
        assert!(r.closest(3.0, 0.006, 0.005).is_none());
        let c = r.closest(-2.0, -0.02, 0.005).unwrap();
        assert_eq!((c.distance, c.normal), (-0.02, [0.0, 1.0]));
    }

    #[test]
    fn a_cleat_corner_pushes_along_the_corner_to_point_direction() {
        let r = cleat();
        assert_eq!(
            (r.height(0.99), r.height(1.0), r.height(1.01), r.height(1.02), r.height(1.03)),
            (0.0, 0.01, 0.01, 0.01, 0.0)
        );
        // Ahead of the front face and above its top: the corner (1, 0.01) is nearest.
        let c = r.closest(0.997, 0.014, 0.01).unwrap();
        assert!(c.at_vertex);
        assert_eq!(c.point, [1.0, 0.01]);
        assert!((c.distance - 0.005).abs() < 1e-15);
        assert!((c.normal[0] + 0.6).abs() < 1e-12 && (c.normal[1] - 0.8).abs() < 1e-12, "{:?}", c.normal);
        // Above the top face: straight up; in front of the face, below its top: straight back.
        let c = r.closest(1.01, 0.013, 0.01).unwrap();
        assert!(!c.at_vertex && (c.distance - 0.003).abs() < 1e-15 && c.normal == [0.0, 1.0]);
        let c = r.closest(0.996, 0.005, 0.01).unwrap();
        assert!((c.distance - 0.004).abs() < 1e-15 && c.normal == [-1.0, 0.0]);
        // Inside the cleat, nearer its top than its face.
        let c = r.closest(1.01, 0.008, 0.001).unwrap();
        assert!((c.distance + 0.002).abs() < 1e-15 && c.normal == [0.0, 1.0]);
    }

    #[test]
    fn bad_profiles_are_refused_by_name() {
        let e = RoadCurve::tabulated(vec![0.0, 1.0, 0.5], vec![0.0; 3]).unwrap_err().to_string();
        assert!(e.contains("s decreases at point 2: s = 0.5 m after 1 m"), "{e}");
        let e = RoadCurve::tabulated(vec![0.0, f64::NAN], vec![0.0; 2]).unwrap_err().to_string();
        assert!(e.contains("point 1") && e.contains("not finite"), "{e}");
        let e = RoadCurve::tabulated(vec![0.0, 1.0], vec![0.0]).unwrap_err().to_string();
        assert!(e.contains("2 values of s but 1 of z"), "{e}");
        let e = RoadCurve::tabulated(vec![1.0; 3], vec![0.0; 3]).unwrap_err().to_string();
        assert!(e.contains("three points at s = 1 m"), "{e}");
    }
}
