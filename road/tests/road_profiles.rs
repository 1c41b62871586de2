//! The roads of the footprint contact as curves: the geometry of each shape (heights at known
//! points, corners as vertices, the cleat's area with its rounded corners), the sampling error
//! against the exact shape, the validation messages, and the table reader's errors.

use std::f64::consts::PI;

use ringtire::contact::RoadCurve;
use ringtire_road::{Cleat, RandomRoad, RoadProfile, RoadShape, TabulatedRoad};
use ringtire_road::{MAX_VERTICES, MIN_ARC_SEGMENTS};

/// The vertices of a curve as (s, z) pairs.
fn vertices(c: &RoadCurve) -> Vec<(f64, f64)> {
    c.s().iter().copied().zip(c.z().iter().copied()).collect()
}

/// The area between the polyline and z = 0 over its vertices (trapezoids; exact for a
/// polyline, a vertical wall adds nothing).
fn area(c: &RoadCurve) -> f64 {
    c.s().windows(2).zip(c.z().windows(2)).map(|(s, z)| 0.5 * (z[0] + z[1]) * (s[1] - s[0])).sum()
}

fn message(r: ringtire::Result<RoadCurve>) -> String {
    r.expect_err("refused").to_string()
}

#[test]
fn a_flat_road_is_two_level_vertices() {
    let c = RoadShape::Flat.curve(-1.0, 2.0, 0.01).unwrap();
    assert_eq!(vertices(&c), [(-1.0, 0.0), (2.0, 0.0)]);
    assert_eq!(c.height(0.3), 0.0);
}

#[test]
fn a_sharp_cleat_is_its_four_corners_with_vertical_faces() {
    let cleat = Cleat::new(0.01, 0.02, 0.3);
    let c = RoadShape::Cleat(cleat).curve(-0.5, 1.0, 1e-3).unwrap();
    // The corners exactly, each face two vertices at one s; nothing sampled along the flats.
    assert_eq!(vertices(&c), [(-0.5, 0.0), (0.3, 0.0), (0.3, 0.01), (0.32, 0.01), (0.32, 0.0), (1.0, 0.0)]);
    // Heights: the faces take their top, the flats and the top are exact.
    for (s, z) in [(0.2999, 0.0), (0.3, 0.01), (0.31, 0.01), (0.32, 0.01), (0.3201, 0.0), (-2.0, 0.0), (3.0, 0.0)] {
        assert_eq!(c.height(s), z, "s = {s}");
        assert_eq!(RoadShape::Cleat(cleat).height_at(s), z, "exact shape at s = {s}");
    }
    assert_eq!(c.height_range(), (0.01, 0.0));
    // The area is height x length (two trapezoids of round-off).
    assert!((area(&c) - 2e-4).abs() < 1e-18, "{}", area(&c));
    assert_eq!(cleat.area(), 0.01 * 0.02);
    assert_eq!(cleat.centre(), 0.31);
}

/// Each rounded corner is a quarter circle sampled by n chords between points on it: the
/// polyline lies inside the circle, and the n circular segments between it and the arc,
/// n r^2 (dphi - sin dphi) / 2 with dphi = pi / (2 n), are the only difference from the exact
/// area h L - (4 - pi) r^2 / 2. That is below n r^2 dphi^3 / 12 = pi^3 r^2 / (96 n^2) per corner
/// (dphi - sin dphi < dphi^3 / 6): the bound asserted, with the round-off of the sum (1e-15 m^2:
/// up to 3000 trapezoids at s ~ 0.3 m, whose ulp 5.6e-17 m times z ~ 0.02 m is 1.1e-18 m^2 each).
/// With n = 32 (r = 4 mm, step 1 mm) the deficit is 1.6e-10 m^2, 9.2e-5 of the rounding's area.
#[test]
fn a_rounded_cleat_has_the_area_of_the_rectangle_less_the_rounded_corners() {
    for (h, l, r, step) in
        [(0.01, 0.02, 0.004, 1e-3), (0.01, 0.02, 0.01, 1e-3), (0.02, 0.05, 0.01, 1e-5), (0.01, 0.03, 0.01, 0.1)]
    {
        let cleat = Cleat { height: h, length: l, edge_radius: r, start: 0.3 };
        let n = cleat.arc_segments(step);
        assert!(n >= MIN_ARC_SEGMENTS && (n as f64) >= 0.5 * PI * r / step - 1.0 || n == 4096, "{n}");
        let c = RoadShape::Cleat(cleat).curve(0.0, 1.0, step).unwrap();
        let exact = h * l - 0.5 * (4.0 - PI) * r * r;
        assert_eq!(cleat.area(), exact);
        let dphi = PI / (2.0 * n as f64);
        let deficit = 2.0 * n as f64 * 0.5 * r * r * (dphi - dphi.sin());
        let bound = 2.0 * PI.powi(3) * r * r / (96.0 * (n * n) as f64);
        let a = area(&c);
        assert!(a < exact && exact - a <= bound + 1e-15, "r = {r}: area {a}, exact {exact}, bound {bound}");
        // The deficit is exactly the circular segments' (to round-off).
        assert!((exact - a - deficit).abs() < 1e-15, "r = {r}: {} vs {deficit}", exact - a);
        // The arcs' vertices lie on the circles (centres (a + r, h - r) and (b - r, h - r)).
        for &(s, z) in vertices(&c).iter().filter(|p| p.1 > h - r) {
            let cs = if s < cleat.centre() { 0.3 + r } else { 0.3 + l - r };
            let d = if (0.3 + r..=0.3 + l - r).contains(&s) { r } else { (s - cs).hypot(z - (h - r)) };
            assert!((d - r).abs() < 1e-15, "({s}, {z}) at {d} from the centre");
        }
        // The corners' ends are vertices: the top of each face and the ends of the top.
        let v = vertices(&c);
        for p in [(0.3, h - r), (0.3 + r, h), (0.3 + l - r, h), (0.3 + l, h - r), (0.3, 0.0), (0.3 + l, 0.0)] {
            assert!(v.iter().any(|q| (q.0 - p.0).abs() < 1e-15 && q.1 == p.1), "{p:?} is a vertex");
        }
        // Between the vertices the chords lie inside the circles, by at most the sagitta
        // r (1 - cos(dphi / 2)): every point of the sampled surface over a corner is between
        // r cos(dphi / 2) and r from the corner's centre.
        for (lo, centre) in [(0.3, 0.3 + r), (0.3 + l - r, 0.3 + l - r)] {
            for k in 0..=2000 {
                let s = lo + r * k as f64 / 2000.0;
                let d = (s - centre).hypot(c.height(s) - (h - r));
                assert!(
                    d <= r * (1.0 + 1e-12) && d >= r * (0.5 * dphi).cos() * (1.0 - 1e-12),
                    "s = {s}: {d} from the centre"
                );
                assert!(c.height(s) <= cleat.height_at(s) + 1e-15, "s = {s}: inside the exact shape");
            }
        }
    }
}

#[test]
fn the_cleats_exact_shape_has_its_rounded_corners_where_they_belong() {
    let cleat = Cleat { height: 0.01, length: 0.02, edge_radius: 0.005, start: 0.0 };
    let z = |s: f64| cleat.height_at(s);
    // The face's top is h - r, the corner 45 degrees round at r (1 - 1/sqrt(2)) from the face.
    assert_eq!(
        (z(-1e-9), z(0.0), z(0.005), z(0.01), z(0.015), z(0.02), z(0.020001)),
        (0.0, 0.005, 0.01, 0.01, 0.01, 0.005, 0.0)
    );
    let s45 = 0.005 * (1.0 - 0.5f64.sqrt());
    assert!((z(s45) - (0.005 + 0.005 * 0.5f64.sqrt())).abs() < 1e-17);
    assert!((z(0.02 - s45) - z(s45)).abs() < 1e-17, "symmetric");
}

#[test]
fn cleat_parameters_are_checked_by_name_value_and_range() {
    let bad = |h: f64, l: f64, r: f64| {
        message(RoadShape::Cleat(Cleat { height: h, length: l, edge_radius: r, start: 0.0 }).curve(-1.0, 1.0, 1e-3))
    };
    let e = bad(0.01, -0.02, 0.0);
    assert!(e.contains("cleat length = -0.02 m is outside the allowed range (0, 1000] m"), "{e}");
    let e = bad(0.01, 0.0, 0.0);
    assert!(e.contains("cleat length = 0 m is outside the allowed range (0, 1000] m"), "{e}");
    let e = bad(f64::NAN, 0.02, 0.0);
    assert!(e.contains("cleat height = NaN m is outside the allowed range (0, 1] m"), "{e}");
    let e = bad(0.0, 0.02, 0.0);
    assert!(e.contains("cleat height = 0 m"), "{e}");
    // The edge radius: at most half the length, at most the height.
    let e = bad(0.01, 0.02, 0.011);
    assert!(
        e.contains(
            "cleat edge radius = 0.011 m is outside the allowed range [0, 0.01] m (at most half the cleat length 0.02 m"
        ),
        "{e}"
    );
    let e = bad(0.004, 0.02, 0.005);
    assert!(
        e.contains("cleat edge radius = 0.005 m is outside the allowed range [0, 0.004] m")
            && e.contains("cleat height 0.004 m"),
        "{e}"
    );
    let e = bad(0.01, 0.02, -0.001);
    assert!(e.contains("cleat edge radius = -0.001 m"), "{e}");
    // The limits themselves are allowed: a half-round top, a quarter round from the road up.
    assert!(
        RoadShape::Cleat(Cleat { height: 0.01, length: 0.02, edge_radius: 0.01, start: 0.0 })
            .curve(-1.0, 1.0, 1e-3)
            .is_ok()
    );
    let e =
        message(RoadShape::Cleat(Cleat { start: f64::INFINITY, ..Cleat::new(0.01, 0.02, 0.0) }).curve(-1.0, 1.0, 1e-3));
    assert!(e.contains("cleat start = inf m is outside the allowed range [-1e6, 1e6] m"), "{e}");
}

#[test]
fn the_sampling_range_and_step_are_checked() {
    let e = message(RoadShape::Flat.curve(1.0, 1.0, 1e-3));
    assert!(e.contains("range end = 1 m is outside the allowed range"), "{e}");
    let e = message(RoadShape::Flat.curve(0.0, 1.0, 0.0));
    assert!(e.contains("road sampling step = 0 m is outside the allowed range (0, 1] m"), "{e}");
    let e = message(RoadShape::Flat.curve(0.0, f64::NAN, 1e-3));
    assert!(e.contains("road range end = NaN m"), "{e}");
    let bump = RoadShape::Bump { height: 0.01, length: 0.2, start: 0.0 };
    let sine = RoadShape::Sine { amplitude: 0.01, wavelength: 1.0, start: 0.0, fade: 0.0 };
    // Only the curved part is sampled: 2e5 samples of the bump, none of the 2000 m of flats.
    assert_eq!(bump.curve(-1000.0, 1000.0, 1e-6).unwrap().s().len(), 200_003);
    let e = message(sine.curve(0.0, 100.0, 1e-6));
    assert!(e.contains(&format!("[1, {MAX_VERTICES}]")), "{e}");
    let e = message(RoadShape::Bump { height: 0.01, length: -1.0, start: 0.0 }.curve(0.0, 1.0, 1e-3));
    assert!(e.contains("bump length = -1 m is outside the allowed range (0, 1000] m"), "{e}");
    let e = message(RoadShape::Step { height: 2.0, position: 0.0 }.curve(0.0, 1.0, 1e-3));
    assert!(e.contains("step height = 2 m is outside the allowed range [-1, 1] m"), "{e}");
    let e = message(RoadShape::Sine { amplitude: 0.01, wavelength: 0.0, start: 0.0, fade: 0.0 }.curve(0.0, 1.0, 1e-3));
    assert!(e.contains("sine wavelength = 0 m is outside the allowed range (0, 1000] m"), "{e}");
}

#[test]
fn a_step_is_a_vertical_wall_of_two_vertices() {
    let c = RoadShape::Step { height: 0.01, position: 0.2 }.curve(0.0, 1.0, 1e-3).unwrap();
    assert_eq!(vertices(&c), [(0.0, 0.0), (0.2, 0.0), (0.2, 0.01), (1.0, 0.01)]);
    assert_eq!((c.height(0.19), c.height(0.2), c.height(0.5), c.height(5.0)), (0.0, 0.01, 0.01, 0.01));
    // A step down: the wall's higher end (the level before it) at the wall.
    let down = RoadShape::Step { height: -0.01, position: 0.2 };
    let c = down.curve(0.0, 1.0, 1e-3).unwrap();
    assert_eq!((c.height(0.2), down.height_at(0.2), c.height(0.21)), (0.0, 0.0, -0.01));
    // Outside the range the curve is level at its end heights: the step is in it or not.
    let c = RoadShape::Step { height: 0.01, position: 2.0 }.curve(0.0, 1.0, 1e-3).unwrap();
    assert_eq!(vertices(&c), [(0.0, 0.0), (1.0, 0.0)]);
    let c = RoadShape::Step { height: 0.01, position: 0.0 }.curve(0.0, 1.0, 1e-3).unwrap();
    assert_eq!(vertices(&c), [(0.0, 0.0), (0.0, 0.01), (1.0, 0.01)]);
}

/// Sampled smooth shapes: linear interpolation between samples is off by at most
/// max|z''| step^2 / 8.
#[test]
fn the_bump_and_the_sine_are_sampled_within_the_interpolation_error() {
    let (h, l, step) = (0.01, 0.2, 2e-3);
    let bump = RoadShape::Bump { height: h, length: l, start: 1.0 };
    let c = bump.curve(0.0, 2.0, step).unwrap();
    // Its ends and the grid 1 + k step are the vertices, nothing on the flats between.
    assert_eq!(c.s().len(), 2 + 101);
    assert_eq!((c.s()[1], c.z()[1]), (1.0, 0.0));
    assert!((c.height(1.1) - h).abs() < 1e-17 && c.height(0.5) == 0.0 && c.height(1.5) == 0.0);
    let bound = 0.5 * h * (2.0 * PI / l).powi(2) * step * step / 8.0;
    let worst = (0..=20_000)
        .map(|k| 0.9 + 0.4 * k as f64 / 20_000.0)
        .map(|s| (c.height(s) - bump.height_at(s)).abs())
        .fold(0.0, f64::max);
    assert!(worst <= bound && worst > 0.5 * bound, "{worst} vs {bound}");
    // The co-simulation's bump is the same function.
    let profile = RoadProfile::Bump { height: h, length: l, start: 1.0 };
    for s in [0.9, 1.03, 1.1, 1.17, 1.3] {
        assert_eq!(RoadShape::from(profile.clone()).height_at(s), profile.height_at(s));
    }

    let (a, w) = (0.005, 0.5);
    let sine = RoadShape::Sine { amplitude: a, wavelength: w, start: 0.25, fade: 0.0 };
    // Zero phase at the start, the crest a quarter wavelength on.
    assert_eq!((sine.height_at(0.0), sine.height_at(0.25)), (0.0, 0.0));
    assert!((sine.height_at(0.375) - a).abs() < 1e-18 && (sine.height_at(0.625) + a).abs() < 1e-18);
    let c = sine.curve(-1.0, 3.0, 1e-3).unwrap();
    let bound = a * (2.0 * PI / w).powi(2) * 1e-6 / 8.0;
    let worst = (0..=40_000)
        .map(|k| -1.0 + 4.0 * k as f64 / 40_000.0)
        .map(|s| (c.height(s) - sine.height_at(s)).abs())
        .fold(0.0, f64::max);
    assert!(worst <= bound + 1e-18, "{worst} vs {bound}");
    // Faded in: zero height and slope at the start, the full amplitude after the fade.
    let faded = RoadShape::Sine { amplitude: a, wavelength: w, start: 0.0, fade: 1.0 };
    assert!(faded.height_at(1e-4).abs() < 1e-10);
    assert!((faded.height_at(1.125) - a).abs() < 1e-18);
}

#[test]
fn the_random_road_is_sampled_on_its_grid() {
    let road = RandomRoad::new('B', 5, 1.0).unwrap();
    let shape = RoadShape::Random { road: road.clone(), start: 2.0 };
    let c = shape.curve(0.0, 10.0, 0.05).unwrap();
    // from, then the grid from the start (2, 2.05, ..., 10).
    assert_eq!(c.s().len(), 1 + 161);
    assert_eq!(vertices(&c)[..2], [(0.0, 0.0), (2.0, 0.0)]);
    // The same heights as the co-simulation's road, shifted by the start.
    let profile = RoadProfile::Random(road);
    for k in [40usize, 77, 160] {
        let s = c.s()[k];
        assert_eq!(c.z()[k], profile.height_at(s - 2.0), "s = {s}");
    }
    assert!(c.height_range().0 > 1e-4, "a rough road");
}

#[test]
fn a_table_reads_with_comments_blank_lines_and_any_separator() {
    let text = "# a cleat, m\ns,z\n\n0, 0\n0.3,0 # the front face\n0.3\t0.01\n  0.32 0.01\n0.32 , 0\n\n1e0,0\n";
    let t = TabulatedRoad::parse(text, "cleat.csv").unwrap();
    assert_eq!(t.points(), [(0.0, 0.0), (0.3, 0.0), (0.3, 0.01), (0.32, 0.01), (0.32, 0.0), (1.0, 0.0)]);
    let shape = RoadShape::Tabulated(t);
    let c = shape.curve(-1.0, 2.0, 1e-3).unwrap();
    assert_eq!(vertices(&c)[1..7], [(0.0, 0.0), (0.3, 0.0), (0.3, 0.01), (0.32, 0.01), (0.32, 0.0), (1.0, 0.0)]);
    assert_eq!(
        (shape.height_at(0.3), shape.height_at(0.31), shape.height_at(0.32), shape.height_at(5.0)),
        (0.01, 0.01, 0.01, 0.0)
    );
    assert!(shape.to_string().contains("cleat.csv") && shape.to_string().contains("6 points"));
    // Clipped to a range inside the table: interpolated end vertices.
    let c = shape.curve(0.31, 0.5, 1e-3).unwrap();
    assert_eq!(vertices(&c), [(0.31, 0.01), (0.32, 0.01), (0.32, 0.0), (0.5, 0.0)]);
}

#[test]
fn the_table_readers_errors_name_the_file_the_line_and_what_was_expected() {
    let e = |text: &str| TabulatedRoad::parse(text, "road.txt").unwrap_err().to_string();
    let msg = e("0 0\n# fine\n0.1;0\n");
    assert!(
        msg.contains("road file `road.txt`, line 3: expected two numbers `s, z` (m)")
            && msg.contains("1 field in `0.1;0`"),
        "{msg}"
    );
    let msg = e("0 0\n0.1 0 5\n");
    assert!(msg.contains("line 2") && msg.contains("found 3 fields"), "{msg}");
    let msg = e("0,0\n0.1,abc\n");
    assert!(msg.contains("line 2: expected a number for z (m), found `abc`"), "{msg}");
    let msg = e("0,0\n0.1,\n");
    assert!(msg.contains("line 2: expected a number for z (m), found ``"), "{msg}");
    let msg = e("0 0\n\n1 0\n0.5 0\n");
    assert!(msg.contains("line 4: s = 0.5 m is smaller than s = 1 m on line 3 (s must not decrease)"), "{msg}");
    let msg = e("0 0\n1 0\n1 0.01\n1 0.02\n");
    assert!(msg.contains("line 4: a third point at s = 1 m (lines 2, 3 and 4)"), "{msg}");
    let msg = e("0 0\nnan 0\n");
    assert!(msg.contains("line 2: s = NaN m is not finite"), "{msg}");
    let msg = e("# nothing\n\n");
    assert!(msg.contains("road file `road.txt`: no (s, z) points"), "{msg}");
    // A header is allowed only as the first line with content.
    let msg = e("0 0\ns z\n");
    assert!(msg.contains("line 2: expected a number for s (m), found `s`"), "{msg}");
    // Reading: a missing file is named.
    let missing = std::env::temp_dir().join("ringtire-no-such-road-file.csv");
    let msg = TabulatedRoad::read(&missing).unwrap_err().to_string();
    assert!(msg.contains("cannot read the road file") && msg.contains("ringtire-no-such-road-file.csv"), "{msg}");
    // And a file that exists reads as its text parses, its path in the errors.
    let path = std::env::temp_dir().join(format!("ringtire-road-{}.csv", std::process::id()));
    std::fs::write(&path, "0,0\n1,0.01\n1,x\n").unwrap();
    let msg = TabulatedRoad::read(&path).unwrap_err().to_string();
    assert!(
        msg.contains(&format!("road file `{}`, line 3: expected a number for z (m), found `x`", path.display())),
        "{msg}"
    );
    std::fs::write(&path, "0,0\n1,0.01\n").unwrap();
    assert_eq!(TabulatedRoad::read(&path).unwrap().points(), [(0.0, 0.0), (1.0, 0.01)]);
    let _ = std::fs::remove_file(&path);
}

#[test]
fn shapes_describe_themselves() {
    let c = RoadShape::Cleat(Cleat { height: 0.01, length: 0.02, edge_radius: 0.002, start: 0.3 });
    assert_eq!(c.to_string(), "a 0.01 m high, 0.02 m long cleat (edge radius 0.002 m) from s = 0.3 m");
    assert_eq!(RoadShape::Flat.to_string(), "a flat road");
    assert_eq!(RoadShape::Step { height: 0.01, position: 0.3 }.to_string(), "a 0.01 m step at s = 0.3 m");
    assert_eq!(RoadShape::from(RoadProfile::Flat), RoadShape::Flat);
}
