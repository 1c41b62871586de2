//! A road known only by samples (s_k, z_k), such as the heights a co-simulation master feeds
//! one per communication step, reconstructed as a curve the footprint can roll on.
//!
//! The polyline through the samples is what the samples say, but its slope is the chord's: off
//! by up to z'' ds / 2 within every interval ds. That slope error tilts the contact normals; how
//! much of it cancels over the footprint depends on where the contact points fall within the
//! intervals, so the error jumps with the spacing: over a (1 - cos) bump 10 mm x 0.1 m at 20 km/h
//! the hub force differed from the exact road's by 5.0e-3 of the load at ds = 0.556 mm (1e-4 s),
//! 5.7e-4 at 0.528 mm (9.5e-5 s), 1.2e-3 at 0.583 mm (1.05e-4 s), and by 5.1e-3 again at
//! 0.556 mm reached with another step (9.5e-5 s at 21.05 km/h). The monotone piecewise cubic of
//! Fritsch and Carlson (the PCHIP of SciPy and MATLAB) through the samples has slopes accurate
//! to O(ds^2) where the road is smooth and never overshoots the samples where it is not (the face
//! of a cleat stays between its two neighbouring heights); each interval is then cut into chords
//! until the chords are within a tolerance of the cubic.

/// The chords' largest distance from the cubic, m: 1e-7 m, twice the footprint contact's own
/// tolerance (1e-5 of its 5 mm tread layer). Over the (1 - cos) bump of 10 mm x 0.1 m at 20 km/h
/// fed every 1e-4 s (5 chords per sample interval on it) the hub force is within 1.8e-4 of the
/// load of the exact road's, 9.4e-5 at 5e-5 s; 1e-8 gave 1.8e-4 and 2.2e-5 with 3 times the
/// vertices, which made the FMU's step over the bump 13 % slower (the nearest-point searches).
pub const CHORD_TOLERANCE: f64 = 1e-7;

/// Most chords per interval between two samples.
pub const MAX_CHORDS: usize = 32;

/// The monotone cubic through the samples (s strictly increasing, z finite), sampled into a
/// polyline: the samples themselves and, between them, vertices on the cubic so that every
/// chord is within `tolerance` (m; the FMU's: [`CHORD_TOLERANCE`]) of it (at most
/// [`MAX_CHORDS`] per interval). The first
/// and last intervals stay straight: the slope at an end sample needs the sample beyond it,
/// which a fed road has not seen yet (so the curve behind the last-but-one sample is final
/// once built). Appends to `s_out`, `z_out`.
pub fn monotone_cubic_polyline(s: &[f64], z: &[f64], tolerance: f64, s_out: &mut Vec<f64>, z_out: &mut Vec<f64>) {
    let n = s.len().min(z.len());
    if n == 0 {
        return;
    }
    // Chord slopes delta_k of the intervals [s_k, s_k+1].
    let delta = |k: usize| (z[k + 1] - z[k]) / (s[k + 1] - s[k]);
    // Fritsch-Carlson slope at an interior sample k: zero at a local extremum or a flat side,
    // otherwise the weighted harmonic mean of the neighbouring chord slopes (Fritsch and
    // Butland's weights for unequal intervals).
    let slope = |k: usize| {
        let (h0, h1) = (s[k] - s[k - 1], s[k + 1] - s[k]);
        let (d0, d1) = (delta(k - 1), delta(k));
        if d0 * d1 <= 0.0 {
            0.0
        } else {
            let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            (w0 + w1) / (w0 / d0 + w1 / d1)
        }
    };
    s_out.reserve(n);
    z_out.reserve(n);
    for k in 0..n {
        s_out.push(s[k]);
        z_out.push(z[k]);
        // The interval [s_k, s_k+1], interior ones only.
        if k == 0 || k + 2 >= n {
            continue;
        }
        let (ds, d) = (s[k + 1] - s[k], delta(k));
        let (m0, m1) = (slope(k) - d, slope(k + 1) - d);
        // The cubic minus the chord, with t = (s - s_k) / ds: ds t (1 - t) (m0 (1 - t) - m1 t),
        // at most b = ds max(|m0|, |m1|) / 4 from the chord. Its second derivative in t is at
        // most 6 ds max(|m0|, |m1|) = 24 b (at an end), so m equal chords are within
        // 24 b / (8 m^2) = 3 b / m^2 of it.
        let bulge = 0.25 * ds * m0.abs().max(m1.abs());
        if bulge.is_nan() || 3.0 * bulge <= tolerance {
            continue;
        }
        let chords = ((3.0 * bulge / tolerance).sqrt().ceil() as usize).clamp(2, MAX_CHORDS);
        for j in 1..chords {
            let t = j as f64 / chords as f64;
            s_out.push(s[k] + t * ds);
            z_out.push(z[k] + ds * t * (d + (1.0 - t) * (m0 * (1.0 - t) - m1 * t)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polyline(s: &[f64], z: &[f64], tolerance: f64) -> (Vec<f64>, Vec<f64>) {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        monotone_cubic_polyline(s, z, tolerance, &mut a, &mut b);
        (a, b)
    }

    /// The height of a polyline at x (linear between vertices).
    fn at(s: &[f64], z: &[f64], x: f64) -> f64 {
        let k = s.partition_point(|&v| v <= x).clamp(1, s.len() - 1);
        z[k - 1] + (z[k] - z[k - 1]) * (x - s[k - 1]) / (s[k] - s[k - 1])
    }

    #[test]
    fn a_smooth_road_is_recovered_to_third_order_and_its_slope_to_second() {
        // z = a sin(2 pi s / L): sampled every ds, the cubic's height error falls as ds^3 (at
        // least a factor 6 per halving; 8 in the limit) and its slope error as ds^2 (at least 3),
        // where the chords' own is ds (a factor 2). The cubic cut into 32 chords per interval
        // (a tolerance of 1e-15 m, never reached), so that the chords show the cubic.
        let (a, wave) = (0.01, 0.1);
        let f = |s: f64| a * (std::f64::consts::TAU * s / wave).sin();
        let df = |s: f64| a * std::f64::consts::TAU / wave * (std::f64::consts::TAU * s / wave).cos();
        let errors = |ds: f64| {
            let s: Vec<f64> = (0..=(0.3 / ds).round() as usize).map(|k| k as f64 * ds).collect();
            let z: Vec<f64> = s.iter().map(|&x| f(x)).collect();
            let (ps, pz) = polyline(&s, &z, 1e-15);
            let (mut height, mut slope, mut chord_slope) = (0.0f64, 0.0f64, 0.0f64);
            // Away from the two straight end intervals and from the extrema (where the monotone
            // slope is zero by construction: measured separately below).
            for k in 0..2000 {
                let x = 0.05 + 0.2 * (k as f64 + 0.5) / 2000.0;
                // The extrema at s = L/4 + j L/2, within L/10.
                let u = 2.0 * (x / wave - 0.25);
                if (u - u.round()).abs() < 0.2 {
                    continue;
                }
                height = height.max((at(&ps, &pz, x) - f(x)).abs());
                let j = ps.partition_point(|&v| v <= x).clamp(1, ps.len() - 1);
                slope = slope.max(((pz[j] - pz[j - 1]) / (ps[j] - ps[j - 1]) - df(x)).abs());
                let i = s.partition_point(|&v| v <= x).clamp(1, s.len() - 1);
                chord_slope = chord_slope.max(((z[i] - z[i - 1]) / (s[i] - s[i - 1]) - df(x)).abs());
            }
            (height, slope, chord_slope)
        };
        let (e1, e2) = (errors(2e-3), errors(1e-3));
        assert!(e1.0 / e2.0 > 6.0, "height {e1:?} {e2:?}");
        assert!(e1.1 / e2.1 > 3.0, "slope {e1:?} {e2:?}");
        assert!(e2.1 < 0.2 * e2.2, "slope against the chords' {e2:?}");
    }

    #[test]
    fn a_cleat_face_never_overshoots() {
        // Samples of a 10 mm cleat every 0.5 mm: the curve stays within [0, 0.01] and is
        // non-decreasing up the front face and non-increasing down the rear one.
        let s: Vec<f64> = (0..200).map(|k| k as f64 * 5e-4).collect();
        let z: Vec<f64> = s.iter().map(|&x| if (0.03..0.05).contains(&x) { 0.01 } else { 0.0 }).collect();
        let (ps, pz) = polyline(&s, &z, CHORD_TOLERANCE);
        assert!(ps.len() > s.len(), "the faces are curved");
        assert!(ps.windows(2).all(|w| w[1] > w[0]));
        assert!(pz.iter().all(|&v| (0.0..=0.01).contains(&v)));
        for w in ps.iter().zip(&pz).collect::<Vec<_>>().windows(2) {
            let (x, dz) = (*w[0].0, w[1].1 - w[0].1);
            if x < 0.04 {
                assert!(dz >= 0.0, "{x}");
            } else {
                assert!(dz <= 0.0, "{x}");
            }
        }
    }

    #[test]
    fn the_chords_are_within_the_tolerance_of_the_cubic_and_the_ends_straight() {
        let s = [0.0, 1e-3, 2e-3, 3.5e-3, 4e-3, 6e-3];
        // Curved enough for 10-20 chords per interval, within MAX_CHORDS (beyond it, on a cleat's
        // face, the chords are as many as allowed and farther from the cubic).
        let z = [0.0, 1e-5, 3e-5, 6e-5, 7e-5, 7.5e-5];
        let tolerance = 1e-8;
        let (ps, pz) = polyline(&s, &z, tolerance);
        // Every sample is a vertex, nothing is added in the end intervals.
        for (x, y) in s.iter().zip(&z) {
            let k = ps.iter().position(|v| v == x).unwrap();
            assert_eq!(pz[k], *y);
        }
        assert_eq!(ps[1], s[1]);
        assert_eq!(ps[ps.len() - 2], s[4]);
        assert!(ps.len() > s.len() + 3 * 8, "{} vertices", ps.len());
        // Halfway along each chord the cubic (evaluated independently by Hermite basis) is
        // within the tolerance.
        let slope = |k: usize| {
            let (d0, d1) = ((z[k] - z[k - 1]) / (s[k] - s[k - 1]), (z[k + 1] - z[k]) / (s[k + 1] - s[k]));
            let (h0, h1) = (s[k] - s[k - 1], s[k + 1] - s[k]);
            let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            if d0 * d1 <= 0.0 { 0.0 } else { (w0 + w1) / (w0 / d0 + w1 / d1) }
        };
        for k in 1..s.len() - 2 {
            let (ds, m0, m1) = (s[k + 1] - s[k], slope(k), slope(k + 1));
            let hermite = |x: f64| {
                let t = (x - s[k]) / ds;
                let (h00, h10, h01, h11) = (
                    2.0 * t.powi(3) - 3.0 * t * t + 1.0,
                    t.powi(3) - 2.0 * t * t + t,
                    -2.0 * t.powi(3) + 3.0 * t * t,
                    t.powi(3) - t * t,
                );
                h00 * z[k] + h10 * ds * m0 + h01 * z[k + 1] + h11 * ds * m1
            };
            for j in 0..ps.len() - 1 {
                if ps[j] >= s[k] && ps[j + 1] <= s[k + 1] {
                    let x = 0.5 * (ps[j] + ps[j + 1]);
                    assert!((hermite(ps[j]) - pz[j]).abs() < 1e-15, "vertex on the cubic");
                    assert!((hermite(x) - 0.5 * (pz[j] + pz[j + 1])).abs() <= tolerance, "{k} {j}");
                }
            }
        }
    }
}
