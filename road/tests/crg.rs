//! The OpenCRG reader and writer (`ringtire_road::crg`): hand-written files with closed-form
//! answers (a plane tilted across the road, a cleat, a sloped and banked reference line), the
//! header forms ($ROAD_CRG increments, $KD_Definition positions, the U: channel, comments), the
//! binary formats, the error messages with their lines and bytes, the writer's round trip, and
//! truncated or damaged files (an error or a road, never a panic).

use std::path::{Path, PathBuf};

use ringtire_road::crg::{self, CrgFormat, CrgGrid};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn message<T: std::fmt::Debug>(r: ringtire::Result<T>) -> String {
    r.expect_err("refused").to_string()
}

/// The header lines, the `$$$$` line and the data lines of an LRFI file with `channels`
/// (`D:` definitions) and rows of values, 8 values of 10 characters a line.
fn lrfi(road_crg: &str, channels: &[&str], rows: &[Vec<f64>]) -> String {
    let mut s = format!("$CT\ntest file\n$\n$ROAD_CRG\n{road_crg}$\n$KD_DEFINITION\n#:LRFI\n");
    for c in channels {
        s += &format!("D:{c}\n");
    }
    s += "$\n$$$$\n";
    for r in rows {
        for chunk in r.chunks(8) {
            for x in chunk {
                s += &if x.is_nan() { " *missing*".to_string() } else { format!("{x:10.7}") };
            }
            s += "\n";
        }
    }
    s
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---------------------------------------------------------------------------------------------
// Hand-written files with closed-form answers
// ---------------------------------------------------------------------------------------------

/// z = 0.002 u + 0.01 v: the mean over any band is the height at the band's centre; s = u.
#[test]
fn a_plane_tilted_across_the_road_averages_to_its_height_at_the_band_centre() {
    let path = data("tilted_plane.crg");
    let grid = crg::read_grid(&path).unwrap();
    assert_eq!(grid.format(), Some(CrgFormat::Lrfi));
    assert_eq!(grid.u(), [0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(grid.v(), [-1.0, -0.5, 0.0, 0.5, 1.0]);
    // The last band is narrower than the rounding of v: the height at the offset.
    for (width, offset) in [(0.8, 0.3), (2.0, 0.0), (0.1, -0.95), (0.35, 0.6), (1.0, 0.5), (1e-300, 0.3)] {
        let road = crg::read(&path, width, offset).unwrap();
        assert_eq!(road.source, path.display().to_string());
        assert_eq!(road.points().len(), 5);
        for &(s, z) in road.points() {
            // The file's 7 decimals hold the plane exactly; the trapezoids round (measured
            // 8.7e-18); bound 1e-15.
            assert!(close(z, 0.002 * s + 0.01 * offset, 1e-15), "width {width}, offset {offset}: z({s}) = {z}");
        }
        // Between the rows, linear in u.
        let z = grid.mean_height(2.25, width, offset).unwrap();
        assert!(close(z, 0.0045 + 0.01 * offset, 1e-15), "{z}");
    }
    // The surface itself, bilinear.
    assert!(close(grid.height(2.5, 0.3).unwrap(), 0.005 + 0.003, 1e-15));
    assert_eq!(grid.height(4.5, 0.0), None);
    assert_eq!(grid.height(1.0, 1.01), None);
}

/// The cleat file: $KD_Definition with `long section at v =` positions (uneven), u from the
/// virtual channel U:, an LDFI row of 5 values on two lines, a missing value at the edge.
#[test]
fn a_cleat_across_the_middle_of_the_road_has_its_exact_trapezoid_mean() {
    let path = data("cleat.crg");
    let grid = crg::read_grid(&path).unwrap();
    assert_eq!(grid.format(), Some(CrgFormat::Ldfi));
    assert_eq!(grid.u(), [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
    assert_eq!(grid.v(), [-1.0, -0.3, 0.0, 0.3, 1.0]);
    assert!(grid.grid_height(6, 0).is_nan());
    let h = 0.01;
    // Band [-0.3, 0.3]: all on the cleat.
    let road = crg::read(&path, 0.6, 0.0).unwrap();
    let z: Vec<f64> = road.points().iter().map(|p| p.1).collect();
    let want = [0.0, 0.0, h, h, 0.0, 0.0, 0.0];
    for (a, b) in z.iter().zip(want) {
        assert!(close(*a, b, 1e-17), "{z:?}");
    }
    // Band [-0.5, 0.5]: the cleat's 0.6 m plus two clipped flanks of 0.2 m from h 5/7 to h:
    // (0.6 h + 2 x 0.2 (5/7 + 1) h / 2) / 1 = 6.6 h / 7. It needs v = -1 m on every row, so
    // the missing value of the last row is an error; the rows before it are exact.
    let e = message(crg::read(&path, 1.0, 0.0));
    assert!(
        e.contains("cleat.crg`, line 31, column 1: row 7 (u = 3 m), long section 1 (v = -1 m): the height is missing"),
        "{e}"
    );
    for u in [1.0, 1.5] {
        let m = grid.mean_height(u, 1.0, 0.0).unwrap();
        // Measured 0.
        assert!(close(m, 6.6 * h / 7.0, 1e-17), "{m}");
    }
    assert_eq!(grid.mean_height(2.0, 1.0, 0.0).unwrap(), 0.0);
    // Half-way between a cleat row and a level row, half the mean.
    assert!(close(grid.mean_height(0.75, 1.0, 0.0).unwrap(), 3.3 * h / 7.0, 1e-17));
}

/// A reference line from z = 1 m with a slope channel (its first value `**unused**`) and a
/// banking channel; 9 channels wrap each LRFI row onto two lines.
#[test]
fn the_reference_line_elevation_and_banking_are_added() {
    let path = data("sloped_banked.crg");
    let grid = crg::read_grid(&path).unwrap();
    assert_eq!(grid.u(), [10.0, 11.0, 12.0, 13.0, 14.0, 15.0]);
    let zr = [1.0, 1.01, 1.03, 1.02, 1.02, 1.05];
    let b = [0.0, 0.01, 0.02, 0.02, 0.01, 0.0];
    for i in 0..6 {
        assert!(close(grid.elevation()[i], zr[i], 1e-15), "{:?}", grid.elevation());
        assert_eq!(grid.banking()[i], b[i]);
    }
    for (width, offset) in [(0.5, 0.0), (0.5, 0.7), (3.0, 0.0), (1.0, -1.0)] {
        let road = crg::read(&path, width, offset).unwrap();
        for (i, &(s, z)) in road.points().iter().enumerate() {
            // The 5 mm bump at v = 0 on row 3 (u = 12 m): a hat of half-width 0.5 m.
            let bump = if i == 2 {
                let (lo, hi) = (offset - 0.5 * width, offset + 0.5 * width);
                // The hat 0.005 (1 - |v| / 0.5) over |v| < 0.5 m; its antiderivative.
                let f = |v: f64| {
                    let c = v.clamp(-0.5, 0.5);
                    0.005 * (c - c * c.abs())
                };
                (f(hi) - f(lo)) / width
            } else {
                0.0
            };
            let want = zr[i] + b[i] * offset + bump;
            assert!(close(z, want, 1e-14), "width {width}, offset {offset}, s {s}: {z} vs {want}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Header forms and comments
// ---------------------------------------------------------------------------------------------

#[test]
fn comments_blank_lines_and_text_outside_the_blocks_are_skipped() {
    let text = "\
* a comment line before everything
free text outside any block is ignored, as the OpenCRG tools do
$CT ! the comment block
Comment text: REFERENCE_LINE_INCREMENT = 7 is no keyword here.
$
$ROAD_CRG                   ! road parameters
* a comment in the block

reference_line_increment = 0.25   ! lower case keywords, an inline comment
REFERENCE_LINE_START_U   = 1.0D+00  ! a Fortran exponent
SOME_FUTURE_KEYWORD      = whatever
LONG_SECTION_V_INCREMENT = 1.0
$!*******************************************
$ROAD_CRG_OPTS
BORDER_MODE_U = 2
$
$KD_DEFINITION
* the channels
#:LRFI  ! text
D:long section 1,m     ! right
D:friction,-           ! another channel: a column that is skipped
D:long section 2,m     ! left
$
$$$$

 0.0100000 0.7000000 0.0300000

 0.0200000 0.7000000 0.0400000
";
    let grid = crg::parse_grid(text.as_bytes(), "comments.crg").unwrap();
    assert_eq!(grid.u(), [1.0, 1.25]);
    // Numbered sections with only the increment: centred on the reference line.
    assert_eq!(grid.v(), [-0.5, 0.5]);
    assert_eq!(grid.grid_height(0, 1), 0.03);
    let road = crg::parse(text.as_bytes(), "comments.crg", 1.0, 0.0).unwrap();
    assert!(close(road.points()[0].1, 0.02, 1e-17) && close(road.points()[1].1, 0.03, 1e-17));
}

#[test]
fn the_road_crg_increments_form_and_the_kd_definition_positions_give_the_same_grid() {
    let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..3).map(|j| 0.001 * (i * 3 + j) as f64).collect()).collect();
    let numbered = lrfi(
        "REFERENCE_LINE_START_U = 2.0\nREFERENCE_LINE_END_U = 3.5\nREFERENCE_LINE_INCREMENT = 0.5\n\
         LONG_SECTION_V_RIGHT = -0.4\nLONG_SECTION_V_LEFT = 0.4\nLONG_SECTION_V_INCREMENT = 0.4\n",
        &["long section 1,m", "long section 2,m", "long section 3,m"],
        &rows,
    );
    // The same by position, in another order of the columns, with u from the U: channel and
    // the end.
    let swapped: Vec<Vec<f64>> = rows.iter().map(|r| vec![r[2], r[0], r[1]]).collect();
    let mut positions = lrfi(
        "REFERENCE_LINE_END_U = 3.5\n",
        &["long section at v = 0.4,m", "long section at v=-0.4,m", "LONG SECTION AT V = 0,M"],
        &swapped,
    );
    positions = positions.replace("#:LRFI\n", "#:LRFI\nU:reference line u,m,2.0,0.5\n");
    // And with right and left only (the increment from the count).
    let right_left = lrfi(
        "REFERENCE_LINE_START_U = 2.0\nREFERENCE_LINE_INCREMENT = 0.5\nLONG_SECTION_V_RIGHT = -0.4\nLONG_SECTION_V_LEFT = 0.4\n",
        &["long section 1,m", "long section 2,m", "long section 3,m"],
        &rows,
    );
    let a = crg::parse_grid(numbered.as_bytes(), "a").unwrap();
    for text in [&positions, &right_left] {
        let b = crg::parse_grid(text.as_bytes(), "b").unwrap();
        assert_eq!(a.u(), b.u());
        assert_eq!(a.v(), [-0.4, 0.0, 0.4]);
        assert!(a.v().iter().zip(b.v()).all(|(x, y)| close(*x, *y, 1e-16)), "{:?}", b.v());
        for i in 0..4 {
            for j in 0..3 {
                assert_eq!(a.grid_height(i, j), b.grid_height(i, j));
            }
        }
    }
    assert_eq!(a.u(), [2.0, 2.5, 3.0, 3.5]);
}

#[test]
fn an_explicit_u_channel_may_space_the_rows_unevenly_and_x_y_give_u_as_the_length() {
    let rows = vec![vec![0.0, 0.0, 0.0], vec![0.5, 0.01, 0.01], vec![2.0, 0.02, 0.02]];
    let text = lrfi(
        "REFERENCE_LINE_INCREMENT = 1.0\nLONG_SECTION_V_INCREMENT = 1.0\n",
        &["reference line u,m", "long section 1,m", "long section 2,m"],
        &rows,
    );
    let road = crg::parse(text.as_bytes(), "u.crg", 0.5, 0.0).unwrap();
    for (p, q) in road.points().iter().zip([(0.0, 0.0), (0.5, 0.01), (2.0, 0.02)]) {
        assert!(p.0 == q.0 && close(p.1, q.1, 1e-17), "{p:?}");
    }
    // x, y on a 3-4-5 polyline: u = 0, 5, 10.
    let rows = vec![vec![0.0, 0.0, 0.0, 0.0], vec![3.0, 4.0, 0.01, 0.01], vec![6.0, 8.0, 0.02, 0.02]];
    let text = lrfi(
        "REFERENCE_LINE_INCREMENT = 5.0\nLONG_SECTION_V_INCREMENT = 1.0\n",
        &["reference line x,m", "reference line y,m", "long section 1,m", "long section 2,m"],
        &rows,
    );
    let grid = crg::parse_grid(text.as_bytes(), "xy.crg").unwrap();
    assert_eq!(grid.u(), [0.0, 5.0, 10.0]);
}

// ---------------------------------------------------------------------------------------------
// Binary formats
// ---------------------------------------------------------------------------------------------

/// A KRBI / KDBI file by hand: the header, then big-endian values padded with NaN to 80 bytes.
fn binary(format: &str, road_crg: &str, channels: &[&str], values: &[f64]) -> Vec<u8> {
    let mut s = format!("$ROAD_CRG\n{road_crg}$\n$KD_DEFINITION\n#:{format}\n");
    for c in channels {
        s += &format!("D:{c}\n");
    }
    s += "$\n$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$\n";
    let mut out = s.into_bytes();
    let double = format == "KDBI";
    let per = if double { 10 } else { 20 };
    let mut all = values.to_vec();
    while !all.len().is_multiple_of(per) {
        all.push(f64::NAN);
    }
    for x in all {
        if double {
            out.extend_from_slice(&x.to_be_bytes());
        } else {
            out.extend_from_slice(&(x as f32).to_be_bytes());
        }
    }
    out
}

#[test]
fn the_binary_formats_are_big_endian_float32_and_float64_records_padded_with_nan() {
    let head = "REFERENCE_LINE_START_U = 0\nREFERENCE_LINE_END_U = 2\nREFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_RIGHT = -1\nLONG_SECTION_V_LEFT = 1\n";
    let chans = ["reference line slope,m/m", "long section 1,m", "long section 2,m", "long section 3,m"];
    let values = [f64::NAN, 0.0, 0.1, 0.2, 0.5, 0.3, 0.4, 0.5, 0.25, f64::NAN, 0.6, 0.8];
    for format in ["KRBI", "KDBI"] {
        let bytes = binary(format, head, &chans, &values);
        let grid = crg::parse_grid(&bytes, "b.crg").unwrap();
        assert_eq!(grid.format().unwrap().name(), format);
        assert_eq!(grid.u(), [0.0, 1.0, 2.0]);
        assert_eq!(grid.v(), [-1.0, 0.0, 1.0]);
        let f = |x: f64| if format == "KRBI" { x as f32 as f64 } else { x };
        assert_eq!(grid.grid_height(1, 2), f(0.5));
        assert!(grid.grid_height(2, 0).is_nan());
        assert_eq!(grid.elevation(), [0.0, f(0.5), f(0.5) + f(0.25)]);
        // The band [0.2, 0.8] m skips the missing value at v = -1 m on the last row.
        let road = crg::parse(&bytes, "b.crg", 0.6, 0.5).unwrap();
        let want = f(0.5) + f(0.25) + 0.5 * (f(0.6) + f(0.8));
        assert!(close(road.points()[2].1, want, 1e-15), "{:?}", road.points());
        // Over [-0.5, 0.5] it is needed: the error gives its byte.
        let e = message(crg::parse(&bytes, "b.crg", 1.0, 0.0));
        let header = bytes.len() - if format == "KRBI" { 80 } else { 160 };
        let byte = header + 9 * if format == "KRBI" { 4 } else { 8 };
        assert!(
            e.contains(&format!("road file `b.crg`, byte {byte}: row 3 (u = 2 m), long section 1 (v = -1 m)")),
            "{e}"
        );
    }
    // Without END_U, the NaN padding (fewer than 80 bytes: here whole rows and a part) is not
    // a row; a row ending in missing values is one.
    let bytes = binary(
        "KRBI",
        "REFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n",
        &["long section 1,m", "long section 2,m", "long section 3,m"],
        &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
    );
    let grid = crg::parse_grid(&bytes, "pad.crg").unwrap();
    assert_eq!(grid.u(), [0.0, 1.0, 2.0]);
    assert!(grid.grid_height(2, 0) == 0.6f32 as f64 && grid.grid_height(2, 1).is_nan());
    // A value after the rows in the padding: a truncated row.
    let mut bytes = bytes;
    let n = bytes.len();
    bytes[n - 4..].copy_from_slice(&1.0f32.to_be_bytes());
    let e = message(crg::parse_grid(&bytes, "pad.crg"));
    assert!(e.contains(&format!("byte {}: the data section ends in the middle of row 7", n - 4)), "{e}");
    let bytes = binary(
        "KRBI",
        "REFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n",
        &["long section 1,m", "long section 2,m", "long section 3,m"],
        &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5],
    );
    assert_eq!(crg::parse_grid(&bytes, "pad.crg").unwrap().u(), [0.0, 1.0]);
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

fn plane_text() -> String {
    std::fs::read_to_string(data("tilted_plane.crg")).unwrap()
}

#[test]
fn a_bad_number_names_its_line_and_column() {
    // The data of tilted_plane.crg start on line 26; its third row is line 28.
    let text = plane_text();
    let bad = text.replacen("-0.0060000-0.0010000 0.0040000", "-0.0060000-0.0010000       abc", 1);
    let e = message(crg::parse(bad.as_bytes(), "x.crg", 1.0, 0.0));
    assert_eq!(
        e,
        "road file `x.crg`, line 28, column 3: expected a number (or a `*` placeholder for a missing value) in column 3 \
         (characters 21-30, channel `long section 3,m`), found `abc`"
    );
    let bad = text.replacen("-0.0060000-0.0010000 0.0040000", "-0.0060000-0.0010000          ", 1);
    assert!(message(crg::parse_grid(bad.as_bytes(), "x.crg")).contains("line 28, column 3: expected a number"));
    // Not fixed width.
    let bad = text.replacen("-0.0060000-0.0010000 0.0040000", "-0.006 -0.001 0.004", 1);
    let e = message(crg::parse_grid(bad.as_bytes(), "x.crg"));
    assert!(
        e.starts_with("road file `x.crg`, line 28: expected 5 values of 10 characters (50 characters) for row 3"),
        "{e}"
    );
    let bad = text.replacen("0.0180000\n", "0.0180000 0.0200000\n", 1);
    let e = message(crg::parse_grid(bad.as_bytes(), "x.crg"));
    assert!(
        e.starts_with("road file `x.crg`, line 30, column 6: unexpected text `0.0200000` after the 5 values"),
        "{e}"
    );
}

#[test]
fn a_truncated_data_section_says_how_many_rows_it_has() {
    let text = plane_text();
    let cut = &text[..text.find("-0.0040000 0.0010000").unwrap()];
    let e = message(crg::parse_grid(cut.as_bytes(), "x.crg"));
    assert_eq!(
        e,
        "road file `x.crg`, line 28: the data section ends after 3 of 5 rows (the header's u from 0 m to 4 m \
         every 1 m gives 5 rows; a truncated file?)"
    );
    // In the middle of a line.
    let cut = &text[..text.find("0.0110000 0.0160000").unwrap()];
    let e = message(crg::parse_grid(cut.as_bytes(), "x.crg"));
    assert!(
        e.starts_with("road file `x.crg`, line 29: expected 5 values of 10 characters (50 characters) for row 4"),
        "{e}"
    );
    // A row more than END_U gives.
    let more = text.clone() + "-0.0020000 0.0030000 0.0080000 0.0130000 0.0180000\n";
    let e = message(crg::parse_grid(more.as_bytes(), "x.crg"));
    assert!(e.starts_with("road file `x.crg`, line 31: the data section has more than the expected 5 rows"), "{e}");
    // An LDFI row on two lines, cut after its first line.
    let cleat = std::fs::read_to_string(data("cleat.crg")).unwrap();
    let cut = cleat.trim_end().rsplit_once('\n').unwrap().0.to_string() + "\n";
    let e = message(crg::parse_grid(cut.as_bytes(), "c.crg"));
    assert!(
        e.starts_with("road file `c.crg`, line 31: the data section ends in the middle of row 7: 1 of its 2 lines"),
        "{e}"
    );
    // Binary, cut inside a value and at a record's end.
    let bytes = binary(
        "KDBI",
        "REFERENCE_LINE_END_U = 3\nREFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n",
        &["long section 1,m", "long section 2,m"],
        &[0.0; 8],
    );
    let e = message(crg::parse_grid(&bytes[..bytes.len() - 5], "k.crg"));
    assert!(
        e.starts_with(&format!("road file `k.crg`, byte {}: the KDBI data section (75 bytes", bytes.len() - 5)),
        "{e}"
    );
    // 4 rows of 3 values padded to 160 bytes; without the last 80: 10 values, 3 whole rows.
    let bytes = binary(
        "KDBI",
        "REFERENCE_LINE_END_U = 3\nREFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n",
        &["long section 1,m", "long section 2,m", "long section 3,m"],
        &[0.0; 12],
    );
    let e = message(crg::parse_grid(&bytes[..bytes.len() - 80], "k.crg"));
    assert!(
        e.starts_with(&format!(
            "road file `k.crg`, byte {}: the data section ends after 3 of 4 rows",
            bytes.len() - 80
        )),
        "{e}"
    );
}

#[test]
fn header_errors_name_the_line_and_what_was_expected() {
    let text = plane_text();
    let check = |bad: String, want: &str| {
        let e = message(crg::parse_grid(bad.as_bytes(), "h.crg"));
        assert!(e.starts_with(want), "{e}\n  expected: {want}");
    };
    check(
        text.replace("#:LRFI", "#:LRXI"),
        "road file `h.crg`, line 18: unknown data format `LRXI` (expected `#:LRFI`, `#:LDFI`, `#:KRBI` or `#:KDBI`)",
    );
    check(
        text.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENT = 1,0"),
        "road file `h.crg`, line 11: expected a finite number (m) after `REFERENCE_LINE_INCREMENT =`, found `1,0",
    );
    check(
        text.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENT 1.0"),
        "road file `h.crg`, line 11: expected `KEYWORD = value`",
    );
    check(
        text.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENT = -1.0"),
        "road file `h.crg`, line 11: the rows' spacing (REFERENCE_LINE_INCREMENT) = -1 m is outside the allowed range (0, inf) m",
    );
    check(
        text.replace("REFERENCE_LINE_END_U     = 4.0", "REFERENCE_LINE_END_U     = 4.3"),
        "road file `h.crg`, line 10: REFERENCE_LINE_END_U = 4.3 m is not the start u = 0 m plus a whole number of increments",
    );
    check(
        text.replace("REFERENCE_LINE_INCREMENT = 1.0 ", "* no increment ")
            .replace("REFERENCE_LINE_END_U     = 4.0", "*"),
        "road file `h.crg`: the rows' spacing is not given: expected REFERENCE_LINE_INCREMENT (m)",
    );
    check(
        text.replace("LONG_SECTION_V_LEFT      =  1.0", "LONG_SECTION_V_LEFT      =  1.5"),
        "road file `h.crg`, line 14: LONG_SECTION_V_LEFT = 1.5 m is not LONG_SECTION_V_RIGHT + (5 - 1) LONG_SECTION_V_INCREMENT",
    );
    check(
        text.replace("D:long section 4,m", "D:long section 6,m"),
        "road file `h.crg`, line 23: the numbered long sections must be 1 to 5",
    );
    check(
        text.replace("D:long section 4,m", "D:long section 4,mm"),
        "road file `h.crg`, line 22: expected the unit `m` for the channel `long section 4`",
    );
    check(
        text.replace("D:long section 4,m", "D:reference line zeta,m"),
        "road file `h.crg`, line 22: unknown reference line channel `reference line zeta`",
    );
    check(
        text.replace("D:long section 4,m", "D:long section at v = 0.5,m"),
        "road file `h.crg`, line 19: long sections are defined both by position",
    );
    check(
        text.replace("$$$$$$$$10", "$!$$$$$$10"),
        "road file `h.crg`: no data section: the file (30 lines) has no line starting with `$$$$`",
    );
    check(
        text.replace("$KD_DEFINITION", "$KD_DEFINITIONS"),
        "road file `h.crg`, line 25: the data section starts, but no data channels were defined",
    );
    check(text.replace("$ROAD_CRG  ", "$ROAD_CRG_FILE  "), "road file `h.crg`, line 7: a $ROAD_CRG_FILE block");
    // Two long sections at one v.
    let rows = vec![vec![0.0, 0.0], vec![0.0, 0.0]];
    let t = lrfi("REFERENCE_LINE_INCREMENT = 1\n", &["long section at v = 1,m", "long section at v = 1.0,m"], &rows);
    assert!(
        message(crg::parse_grid(t.as_bytes(), "d"))
            .contains("line 10: a second long section at v = 1 m (the first on line 9)")
    );
    // One row only.
    let t = lrfi("REFERENCE_LINE_INCREMENT = 1\n", &["long section at v = 0,m", "long section at v = 1,m"], &rows[..1]);
    assert!(
        message(crg::parse_grid(t.as_bytes(), "d"))
            .contains("the data section has 1 row(s); at least 2 cross sections")
    );
}

#[test]
fn u_must_increase() {
    let rows = vec![vec![0.0, 0.0, 0.0], vec![1.0, 0.0, 0.0], vec![1.0, 0.0, 0.0]];
    let t = lrfi(
        "REFERENCE_LINE_INCREMENT = 1\nLONG_SECTION_V_INCREMENT = 1\n",
        &["reference line u,m", "long section 1,m", "long section 2,m"],
        &rows,
    );
    assert_eq!(
        message(crg::parse_grid(t.as_bytes(), "u.crg")),
        "road file `u.crg`, line 17, column 1: row 3: u = 1 m is not larger than u = 1 m of row 2 (the rows' u must increase)"
    );
    let e = message(CrgGrid::from_profile(vec![0.0, 1.0, 0.5], vec![0.0, 1.0], |_, _| 0.0));
    assert_eq!(e, "road grid: u[2] = 0.5 m is not larger than u[1] = 1 m (u must increase)");
    let e = message(CrgGrid::from_profile(vec![0.0, 1.0], vec![0.0], |_, _| 0.0));
    assert_eq!(e, "road grid: 1 values of v; at least 2 are needed");
}

#[test]
fn the_width_and_the_band_are_checked() {
    let path = data("tilted_plane.crg");
    let name = path.display().to_string();
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            message(crg::read(&path, w, 0.0)),
            format!(
                "road file `{name}`: width = {w} m is outside the allowed range (0, inf) m (the tyre width the height is averaged over across the road)"
            )
        );
    }
    assert!(message(crg::read(&path, 0.2, f64::NAN)).contains("offset = NaN m is not finite"));
    assert_eq!(
        message(crg::read(&path, 0.5, 0.8)),
        format!(
            "road file `{name}`: the tyre band v = offset -+ width/2 = [0.55, 1.05] m (offset = 0.8 m, width = 0.5 m) is outside the road's long sections v = [-1, 1] m"
        )
    );
    // At the edge, with rounding: inside.
    assert!(crg::read(&path, 0.3, 0.1 + 0.75).is_ok());
    let grid = crg::read_grid(&path).unwrap();
    assert!(message(grid.mean_height(4.5, 0.2, 0.0)).contains("u = 4.5 m is outside the road's rows u = [0, 4] m"));
    // A generated grid is named as such.
    let generated = CrgGrid::from_profile(vec![0.0, 1.0], vec![-0.5, 0.5], |_, _| 0.0).unwrap();
    assert!(message(generated.profile(2.0, 0.0)).starts_with("road grid `generated grid`: the tyre band v ="));
}

#[test]
fn an_unreadable_file_is_named() {
    let e = message(crg::read(Path::new("/nonexistent/road.crg"), 0.2, 0.0));
    assert!(e.starts_with("cannot read the road file `/nonexistent/road.crg`"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

fn sample_grid() -> CrgGrid {
    let u: Vec<f64> = (0..41).map(|i| 0.05 * i as f64).collect();
    let v = vec![-0.6, -0.45, -0.1, 0.0, 0.2, 0.5, 0.6];
    let z = |u: f64, v: f64| {
        let cleat = if (0.8..=1.0).contains(&u) { 0.012 } else { 0.0 };
        cleat + 0.003 * (7.0 * u).sin() * (1.0 + v) + 1e-4 * v * v
    };
    let n = u.len();
    let elevation = (0..n).map(|i| 5.0 + 0.02 * u[i] - 0.01 * u[i] * u[i]).collect();
    let banking = (0..n).map(|i| 0.03 * (u[i] - 1.0)).collect();
    CrgGrid::from_profile(u, v, z).unwrap().with_reference_line(elevation, banking).unwrap().with_source("sample")
}

fn assert_same(a: &CrgGrid, b: &CrgGrid, tol: f64) {
    assert_eq!(a.u().len(), b.u().len());
    assert_eq!(a.v().len(), b.v().len());
    let max = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(max(a.u(), b.u()) <= tol, "u {}", max(a.u(), b.u()));
    assert!(max(a.v(), b.v()) <= tol, "v");
    assert!(max(a.elevation(), b.elevation()) <= tol, "elevation {}", max(a.elevation(), b.elevation()));
    assert!(max(a.banking(), b.banking()) <= tol, "banking {}", max(a.banking(), b.banking()));
    for i in 0..a.u().len() {
        for j in 0..a.v().len() {
            let (p, q) = (a.grid_height(i, j), b.grid_height(i, j));
            assert!(p.is_nan() && q.is_nan() || (p - q).abs() <= tol, "z({i}, {j}): {p} vs {q}");
        }
    }
}

#[test]
fn write_ldfi_then_parse_gives_the_grid_back() {
    let grid = sample_grid();
    let text = crg::write_ldfi(&grid);
    assert!(text.starts_with("$CT\n") && text.contains("\n$ROAD_CRG\n") && text.contains("\n$KD_DEFINITION\n#:LDFI\n"));
    assert!(text.contains("D:reference line slope,m/m") && text.contains("D:long section at v = -4.5e-1,m"));
    assert!(text.lines().all(|l| l.len() <= 80), "lines of at most 80 characters");
    let back = crg::parse_grid(text.as_bytes(), "back.crg").unwrap();
    // 14 significant digits in 20 characters, the slope integrated back: measured 5.2e-18
    // (heights, banking), 0 (elevation); bound 1e-12.
    assert_same(&grid, &back, 1e-12);
    for (width, offset) in [(0.2, 0.0), (1.2, 0.0), (0.35, -0.3)] {
        let (p, q) = (grid.profile(width, offset).unwrap(), back.profile(width, offset).unwrap());
        for (a, b) in p.iter().zip(&q) {
            assert!(close(a.0, b.0, 1e-12) && close(a.1, b.1, 1e-12), "{a:?} vs {b:?}");
        }
    }
    // Evenly spaced long sections are numbered; missing values are `*` placeholders; a level,
    // unbanked road has no reference line channels.
    let even = CrgGrid::from_profile(vec![0.0, 0.1, 0.2], vec![-0.5, 0.0, 0.5], |u, v| {
        if u > 0.15 && v < 0.0 { f64::NAN } else { u * v }
    })
    .unwrap();
    let text = crg::write_ldfi(&even);
    assert!(text.contains("D:long section 3,m") && text.contains("*missing*") && !text.contains("reference line"));
    assert_same(&even, &crg::parse_grid(text.as_bytes(), "e").unwrap(), 1e-15);
    // Unevenly spaced rows: an explicit u channel.
    let uneven = CrgGrid::from_profile(vec![0.0, 0.1, 0.5], vec![-0.5, 0.5], |u, v| u + v).unwrap();
    let text = crg::write_ldfi(&uneven);
    assert!(text.contains("D:reference line u,m"));
    assert_same(&uneven, &crg::parse_grid(text.as_bytes(), "e").unwrap(), 1e-15);
}

#[test]
fn the_binary_and_lrfi_writers_round_trip_to_their_precision() {
    let grid = sample_grid();
    let kdbi = crg::write(&grid, CrgFormat::Kdbi);
    let back = crg::parse_grid(&kdbi, "k").unwrap();
    // The grid exactly; the reference line through its slopes (measured 0).
    assert_same(&grid, &back, 1e-12);
    for i in 0..grid.u().len() {
        for j in 0..grid.v().len() {
            assert_eq!(grid.grid_height(i, j).to_bits(), back.grid_height(i, j).to_bits());
        }
    }
    let separator = kdbi.windows(5).position(|w| w == b"\n$$$$").unwrap() + 1;
    let data_start = separator + kdbi[separator..].iter().position(|&b| b == b'\n').unwrap() + 1;
    assert_eq!((kdbi.len() - data_start) % 80, 0, "whole 80-byte records");
    // float32: 6e-8 relative (measured 9e-10 on the banking of up to 0.03, 5e-10 on the
    // heights, 4e-11 on the elevation through float32 slopes); bound 1e-8.
    assert_same(&grid, &crg::parse_grid(&crg::write(&grid, CrgFormat::Krbi), "r").unwrap(), 1e-8);
    // LRFI: 10 characters, 7 decimals of these heights (measured 5.0e-8, half the last digit);
    // bound 1e-7.
    assert_same(&grid, &crg::parse_grid(&crg::write(&grid, CrgFormat::Lrfi), "l").unwrap(), 1e-7);
}

// ---------------------------------------------------------------------------------------------
// Damaged files: an error or a road, never a panic
// ---------------------------------------------------------------------------------------------

/// SplitMix64, for reproducible damage.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[test]
fn truncated_or_damaged_files_give_an_error_or_a_road_never_a_panic() {
    let grid = sample_grid();
    let small = CrgGrid::from_profile(vec![0.0, 0.5, 1.0], vec![-0.5, 0.0, 0.5], |u, v| u * v).unwrap();
    let mut files: Vec<Vec<u8>> = vec![
        std::fs::read(data("tilted_plane.crg")).unwrap(),
        std::fs::read(data("cleat.crg")).unwrap(),
        std::fs::read(data("sloped_banked.crg")).unwrap(),
        crg::write(&small, CrgFormat::Kdbi),
        crg::write(&small, CrgFormat::Krbi),
        crg::write(&small, CrgFormat::Lrfi),
    ];
    files.push(crg::write_ldfi(&grid).into_bytes());
    let try_all = |bytes: &[u8]| {
        if let Ok(g) = crg::parse_grid(bytes, "f") {
            let _ = g.profile(0.2, 0.0);
            let _ = g.profile(1e-300, 0.1);
            let _ = g.mean_height(0.3, 0.5, 0.0);
            let _ = g.height(0.3, 0.0);
            let _ = crg::write(&g, CrgFormat::Lrfi);
        }
    };
    let (mut ok, mut err) = (0, 0);
    for file in &files {
        // Every truncation.
        for n in 0..=file.len() {
            match crg::parse(&file[..n], "t", 0.2, 0.0) {
                Ok(_) => ok += 1,
                Err(_) => err += 1,
            }
            try_all(&file[..n]);
        }
        // Random bytes overwritten, and lines duplicated or dropped.
        let mut state = file.len() as u64;
        for _ in 0..2000 {
            let mut f = file.clone();
            for _ in 0..1 + next(&mut state) % 4 {
                let k = (next(&mut state) % f.len() as u64) as usize;
                f[k] = match next(&mut state) % 6 {
                    0 => b'\n',
                    1 => b'$',
                    2 => b'*',
                    3 => b' ',
                    4 => b'9',
                    _ => next(&mut state) as u8,
                };
            }
            try_all(&f);
        }
    }
    // The valid prefixes include the whole files and text cut after whole rows without END_U.
    assert!(ok >= files.len() && err > 0, "{ok} roads, {err} errors");
}
