//! ASAM OpenCRG road files (version 1.x): the curved regular grid of road heights z(u, v) read
//! into what the ring tyre sees, a height profile along the road.
//!
//! # The file
//!
//! An OpenCRG file is a text header of named blocks, each opened by a line `$NAME` and closed by
//! a line starting with `$` and no name (`$`, `$!****`), then a line starting with `$$$$`, then
//! the data section. In the header a `*` as the first character makes the line a comment and a
//! `!` starts a comment to the end of the line; the text of the `$CT` block is all comment. The
//! blocks read here:
//!
//! - `$ROAD_CRG`: `KEYWORD = value` lines (keywords in any case). Used:
//!   `REFERENCE_LINE_START_U` (default 0), `REFERENCE_LINE_END_U`, `REFERENCE_LINE_INCREMENT`
//!   (m; the rows are at u = start + k increment); `LONG_SECTION_V_RIGHT`,
//!   `LONG_SECTION_V_LEFT`, `LONG_SECTION_V_INCREMENT` (m, for numbered long sections);
//!   `REFERENCE_LINE_START_Z`, `REFERENCE_LINE_END_Z` (m), `REFERENCE_LINE_START_S` (the slope,
//!   m/m, when there is no slope channel), `REFERENCE_LINE_START_B` (the banking, m/m, when
//!   there is no banking channel). The other keywords of OpenCRG 1.2 (x, y, heading, offsets,
//!   WGS84 positions) must be numbers if given and are not used; unknown keywords are ignored.
//! - `$KD_DEFINITION`: `#:LRFI`, `#:LDFI`, `#:KRBI` or `#:KDBI` (the data format; KRBI if not
//!   given), the virtual channel `U:reference line u,m,<start>,<increment>` (the u axis when
//!   `$ROAD_CRG` does not give it), and one `D:<name>,<unit>` line per data channel, in the
//!   order of the columns of the data: `long section at v = <v>,m` (a long section at lateral
//!   position v, m, positive to the left) or `long section <k>,m` (the k-th long section,
//!   k = 1, 2, ..., from the right, placed by `LONG_SECTION_V_*`; given only the increment, the
//!   sections are centred on the reference line); `reference line u,m` (u of each row; rows
//!   need not then be evenly spaced), `reference line x,m` and `reference line y,m` (u is then
//!   the length along the polyline (x, y) from `REFERENCE_LINE_START_U`), `reference line
//!   phi,rad` (heading; read, not used), `reference line slope,m/m` (the slope from the
//!   previous row to this one; the first row's value is not used) and `reference line
//!   banking,m/m`. Channels of other names (e.g. friction) are columns that are skipped.
//! - `$ROAD_CRG_OPTS` (evaluation options), `$ROAD_CRG_MODS` (modifiers), `$ROAD_CRG_MPRO`
//!   (map projection) and unknown blocks are skipped: the road is read as stored, with no
//!   modifier applied. `$ROAD_CRG_FILE` (the data in another file) is refused. Text outside the
//!   blocks is ignored, as the OpenCRG tools do.
//!
//! The data section holds one row (cross section) per u, its values in the order of the `D:`
//! channels:
//!
//! - LRFI / LDFI (text): each row starts on a new line; a line holds up to 8 values of 10
//!   characters (LRFI) or 4 of 20 (LDFI), a row wrapping to as many lines as it needs. A value
//!   is a fixed-point or scientific number (a Fortran `D` exponent is accepted); a field whose
//!   first non-blank character is `*` (`*missing*`, `**unused**`) is a missing value (NaN).
//!   Blank lines are skipped; a blank field is an error.
//! - KRBI / KDBI (binary): IEEE 754 big-endian float32 (KRBI) or float64 (KDBI) values, the rows
//!   one after another with no separator, the end padded with NaN to a multiple of 80 bytes
//!   (the padding, less than 80 bytes, is not a row: without `REFERENCE_LINE_END_U`, rows of
//!   only NaN within the last 80 bytes are taken as padding). A NaN is a missing value; blanks
//!   (a newline) after the data are ignored.
//!
//! If the header gives both `REFERENCE_LINE_END_U` and the increment, the number of rows must be
//! (end - start) / increment + 1; a data section with fewer rows (a truncated file) or more is
//! refused. Without an explicit u channel or x/y channels, the increment comes from
//! `REFERENCE_LINE_INCREMENT`, else from the `U:` channel, else from `REFERENCE_LINE_END_U` and
//! the number of rows.
//!
//! # What the ring sees
//!
//! The surface height is z(u, v) = z_grid(u, v) + z_ref(u) + b(u) v: the grid interpolated
//! bilinearly (linear in u between rows, linear in v between long sections), the elevation of
//! the reference line z_ref (`REFERENCE_LINE_START_Z` plus the slope integrated along u: the
//! slope channel row by row, else the constant `REFERENCE_LINE_START_S`; with a slope channel
//! and `REFERENCE_LINE_END_Z`, the integration's closing error is spread linearly in u, as
//! pyopencrg does; the OpenCRG C API blends a forward and a backward integration instead), and
//! the banking b (the banking channel, else the constant `REFERENCE_LINE_START_B`), linear in u
//! between rows. Options and modifiers are not applied; `REFERENCE_LINE_OFFSET_Z` (a global
//! offset for placing the road in the world) is not added.
//!
//! The ring is a plane (2-D) tyre: it sees the road as one profile z(s). [`read`] gives the
//! height averaged over the tyre's width across the road, centred on a lateral offset,
//!
//! z(u) = (1 / width) integral of z(u, v) dv over v = offset - width/2 ... offset + width/2,
//!
//! at each row's u, as a [`TabulatedRoad`] with s = u. The grid is piecewise linear in v, so the
//! integral is exact: trapezoids between the long sections inside the band plus the two clipped
//! end pieces; the banking adds b(u) offset. The reference line is taken as straight: u, the
//! length along it, is the road coordinate s, and its heading and curvature (phi, x, y) are not
//! used. A missing value the band needs (a long section inside the band, or next to a band end)
//! is an error naming its row, u, long section and v; missing values outside the band are
//! ignored.
//!
//! Errors are [`Error::Invalid`] messages naming the file, the line (text) or the byte offset
//! (binary) and what was expected. Nothing here panics on any file.
//!
//! [`write_ldfi`] and [`write()`] turn a [`CrgGrid`] (e.g. [`CrgGrid::from_profile`]) into a file.

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use ringtire::{Error, Result};

use crate::shape::TabulatedRoad;

/// How far (m) the tyre band may reach beyond the outer long sections and still be taken as
/// inside them (it is then clipped to them): rounding in offset +- width / 2.
pub const BAND_TOLERANCE: f64 = 1e-9;

/// The OpenCRG data formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CrgFormat {
    /// Text, single precision: 10 characters a value, 8 values a line.
    Lrfi,
    /// Text, double precision: 20 characters a value, 4 values a line.
    Ldfi,
    /// Binary big-endian float32.
    Krbi,
    /// Binary big-endian float64.
    Kdbi,
}

impl CrgFormat {
    /// The name in the `#:` line: `LRFI`, `LDFI`, `KRBI` or `KDBI`.
    pub fn name(self) -> &'static str {
        match self {
            CrgFormat::Lrfi => "LRFI",
            CrgFormat::Ldfi => "LDFI",
            CrgFormat::Krbi => "KRBI",
            CrgFormat::Kdbi => "KDBI",
        }
    }

    fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_uppercase().as_str() {
            "LRFI" => Some(CrgFormat::Lrfi),
            "LDFI" => Some(CrgFormat::Ldfi),
            "KRBI" => Some(CrgFormat::Krbi),
            "KDBI" => Some(CrgFormat::Kdbi),
            _ => None,
        }
    }

    /// The size of one value: characters (text formats) or bytes (binary formats).
    pub fn value_size(self) -> usize {
        match self {
            CrgFormat::Lrfi => 10,
            CrgFormat::Ldfi => 20,
            CrgFormat::Krbi => 4,
            CrgFormat::Kdbi => 8,
        }
    }

    /// Whether the data section is text (LRFI, LDFI).
    pub fn is_text(self) -> bool {
        matches!(self, CrgFormat::Lrfi | CrgFormat::Ldfi)
    }

    /// The values in one 80-character line (text) or 80-byte record (binary).
    fn per_record(self) -> usize {
        80 / self.value_size()
    }
}

impl fmt::Display for CrgFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where in a file something is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum At {
    File,
    Line(usize),
    Column(usize, usize),
    Byte(usize),
}

/// An [`Error::Invalid`] "road file `source`, line 12: what".
fn invalid(source: &str, at: At, what: impl fmt::Display) -> Error {
    Error::Invalid(match at {
        At::File => format!("road file `{source}`: {what}"),
        At::Line(line) => format!("road file `{source}`, line {line}: {what}"),
        At::Column(line, column) => format!("road file `{source}`, line {line}, column {column}: {what}"),
        At::Byte(byte) => format!("road file `{source}`, byte {byte}: {what}"),
    })
}

/// Reads the OpenCRG file at `path` and returns the height along its reference line averaged
/// over `width` (m, > 0) across the road centred on the lateral offset `offset` (m, positive to
/// the left of the reference line): the module's "what the ring sees", one point per row.
pub fn read(path: &Path, width: f64, offset: f64) -> Result<TabulatedRoad> {
    read_grid(path)?.to_road(width, offset)
}

/// [`read`] of a file's content `bytes`; `source` names it in messages.
pub fn parse(bytes: &[u8], source: &str, width: f64, offset: f64) -> Result<TabulatedRoad> {
    parse_grid(bytes, source)?.to_road(width, offset)
}

/// Reads the grid of the OpenCRG file at `path`.
pub fn read_grid(path: &Path) -> Result<CrgGrid> {
    let source = path.display().to_string();
    let bytes =
        std::fs::read(path).map_err(|e| Error::Invalid(format!("cannot read the road file `{source}`: {e}")))?;
    parse_grid(&bytes, &source)
}

/// The grid of an OpenCRG file's content `bytes`; `source` names it in messages.
pub fn parse_grid(bytes: &[u8], source: &str) -> Result<CrgGrid> {
    let header = parse_header(bytes, source)?;
    let layout = Layout::new(&header, source)?;
    let axis = UAxis::new(&header, &layout, source)?;
    let table = read_table(bytes, &header, &layout, &axis, source)?;
    assemble(header, layout, axis, table, source)
}

/// The road's curved regular grid as read: heights z_grid (m) at the rows u (m, increasing) and
/// the long sections v (m, increasing, positive to the left), with the reference line's
/// elevation z_ref (m) and banking b (m/m) at each row. Missing heights are NaN.
#[derive(Clone, Debug)]
pub struct CrgGrid {
    source: String,
    format: Option<CrgFormat>,
    u: Vec<f64>,
    v: Vec<f64>,
    /// Row-major: z[i * v.len() + j] at (u[i], v[j]).
    z: Vec<f64>,
    elevation: Vec<f64>,
    banking: Vec<f64>,
    locator: Locator,
}

/// Where the values of a grid read from a file are, for messages.
#[derive(Clone, Debug)]
enum Locator {
    Generated,
    /// The line number of each data line, `lines_per_row` a row; `per_line` values a line.
    Text {
        lines: Vec<usize>,
        lines_per_row: usize,
        per_line: usize,
        columns: Vec<usize>,
    },
    /// The byte offset of the first value and the size of a value.
    Binary {
        start: usize,
        size: usize,
        channels: usize,
        columns: Vec<usize>,
    },
}

impl Locator {
    /// Where the value of row `i` in data channel `channel` is.
    fn value(&self, i: usize, channel: usize) -> At {
        match self {
            Locator::Generated => At::File,
            Locator::Text { lines, lines_per_row, per_line, .. } => {
                let k = i * lines_per_row + channel / per_line;
                lines.get(k).map_or(At::File, |&line| At::Column(line, channel % per_line + 1))
            }
            Locator::Binary { start, size, channels, .. } => At::Byte(start + (i * channels + channel) * size),
        }
    }

    /// Where the height of row `i` at long section `j` is.
    fn height(&self, i: usize, j: usize) -> At {
        match self {
            Locator::Generated => At::File,
            Locator::Text { columns, .. } | Locator::Binary { columns, .. } => {
                columns.get(j).map_or(At::File, |&c| self.value(i, c))
            }
        }
    }
}

/// Checks that `x` is finite, at least 2 long and strictly increasing; `what` names it.
fn check_axis(x: &[f64], what: &str) -> Result<()> {
    if x.len() < 2 {
        return Err(Error::Invalid(format!("road grid: {} values of {what}; at least 2 are needed", x.len())));
    }
    for (k, &xk) in x.iter().enumerate() {
        if !xk.is_finite() {
            return Err(Error::Invalid(format!("road grid: {what}[{k}] = {xk} m is not finite")));
        }
        if k > 0 && xk <= x[k - 1] {
            return Err(Error::Invalid(format!(
                "road grid: {what}[{k}] = {xk} m is not larger than {what}[{}] = {} m ({what} must increase)",
                k - 1,
                x[k - 1]
            )));
        }
    }
    Ok(())
}

impl CrgGrid {
    /// A grid of the heights z_of(u, v) (m) at the rows `u` and long sections `v` (m, each at
    /// least two, finite, strictly increasing), with a level reference line (z_ref = 0, b = 0).
    /// z_of may return NaN (a missing value); an infinite height is refused.
    pub fn from_profile(u: Vec<f64>, v: Vec<f64>, z_of: impl Fn(f64, f64) -> f64) -> Result<Self> {
        check_axis(&u, "u")?;
        check_axis(&v, "v")?;
        let mut z = Vec::with_capacity(u.len() * v.len());
        for &ui in &u {
            for &vj in &v {
                let h = z_of(ui, vj);
                if h.is_infinite() {
                    return Err(Error::Invalid(format!(
                        "road grid: the height at u = {ui} m, v = {vj} m is {h} (allowed: finite, or NaN for a missing value)"
                    )));
                }
                z.push(h);
            }
        }
        let n = u.len();
        Ok(Self {
            source: "generated grid".to_string(),
            format: None,
            u,
            v,
            z,
            elevation: vec![0.0; n],
            banking: vec![0.0; n],
            locator: Locator::Generated,
        })
    }

    /// The grid with the reference line's elevation z_ref (m) and banking b (m/m) at each row
    /// (one finite value per row each).
    pub fn with_reference_line(mut self, elevation: Vec<f64>, banking: Vec<f64>) -> Result<Self> {
        for (what, x) in [("elevation", &elevation), ("banking", &banking)] {
            if x.len() != self.u.len() {
                return Err(Error::Invalid(format!(
                    "road grid: {} values of the reference line {what} for {} rows (one a row)",
                    x.len(),
                    self.u.len()
                )));
            }
            if let Some(k) = x.iter().position(|h| !h.is_finite()) {
                return Err(Error::Invalid(format!("road grid: reference line {what}[{k}] = {} is not finite", x[k])));
            }
        }
        self.elevation = elevation;
        self.banking = banking;
        Ok(self)
    }

    /// An [`Error::Invalid`] about the grid: "road file `source`, line 12: what" for a grid read
    /// from a file, "road grid `source`: what" for a generated one.
    fn error(&self, at: At, what: impl fmt::Display) -> Error {
        match self.locator {
            Locator::Generated => Error::Invalid(format!("road grid `{}`: {what}", self.source)),
            _ => invalid(&self.source, at, what),
        }
    }

    /// The grid with `source` naming it in messages.
    pub fn with_source(mut self, source: &str) -> Self {
        self.source = source.to_string();
        self
    }

    /// Where the grid came from (the file's path), for messages.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The data format of the file it was read from (None for a generated grid).
    pub fn format(&self) -> Option<CrgFormat> {
        self.format
    }

    /// The rows' u (m, increasing): the length along the reference line.
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// The long sections' v (m, increasing, positive to the left of the reference line).
    pub fn v(&self) -> &[f64] {
        &self.v
    }

    /// The grid height z_grid at row `i`, long section `j` (m, relative to the reference line;
    /// NaN if missing). Panics if out of range.
    pub fn grid_height(&self, i: usize, j: usize) -> f64 {
        assert!(i < self.u.len() && j < self.v.len(), "grid index ({i}, {j}) out of range");
        self.z[i * self.v.len() + j]
    }

    /// The reference line's elevation z_ref at each row (m).
    pub fn elevation(&self) -> &[f64] {
        &self.elevation
    }

    /// The reference line's banking b at each row (m/m, positive: the left side higher).
    pub fn banking(&self) -> &[f64] {
        &self.banking
    }

    /// The interval k and fraction t of x in the increasing `axis` (x within its range).
    fn locate(axis: &[f64], x: f64) -> (usize, f64) {
        let k = axis.partition_point(|&a| a <= x).saturating_sub(1).min(axis.len() - 2);
        (k, ((x - axis[k]) / (axis[k + 1] - axis[k])).clamp(0.0, 1.0))
    }

    /// The surface height z(u, v) = z_grid + z_ref + b v (m), bilinear in the grid; None
    /// outside the grid or where a value it needs is missing.
    pub fn height(&self, u: f64, v: f64) -> Option<f64> {
        let (nu, nv) = (self.u.len(), self.v.len());
        if !(u >= self.u[0] && u <= self.u[nu - 1] && v >= self.v[0] && v <= self.v[nv - 1]) {
            return None;
        }
        let (i, tu) = Self::locate(&self.u, u);
        let (j, tv) = Self::locate(&self.v, v);
        let z = |i: usize, j: usize| self.z[i * nv + j];
        let row = |i: usize| lerp(z(i, j), z(i, j + 1), tv);
        let h = lerp(row(i), row(i + 1), tu)
            + lerp(self.elevation[i], self.elevation[i + 1], tu)
            + lerp(self.banking[i], self.banking[i + 1], tu) * v;
        (!h.is_nan()).then_some(h)
    }

    /// Checks width and offset; returns the band [a, b] (m), clipped to the long sections.
    fn band(&self, width: f64, offset: f64) -> Result<(f64, f64)> {
        let at = At::File;
        if !(width.is_finite() && width > 0.0) {
            return Err(self.error(
                at,
                format!(
                    "width = {width} m is outside the allowed range (0, inf) m (the tyre width the height is averaged over across the road)"
                ),
            ));
        }
        if !offset.is_finite() {
            return Err(self.error(
                at,
                format!("offset = {offset} m is not finite (the lateral position of the tyre's centre, m)"),
            ));
        }
        let (a, b) = (offset - 0.5 * width, offset + 0.5 * width);
        let (lo, hi) = (self.v[0], self.v[self.v.len() - 1]);
        if a < lo - BAND_TOLERANCE || b > hi + BAND_TOLERANCE {
            return Err(self.error(
                at,
                format!(
                    "the tyre band v = offset -+ width/2 = [{a}, {b}] m (offset = {offset} m, width = {width} m) is outside the road's long sections v = [{lo}, {hi}] m"
                ),
            ));
        }
        Ok((a.max(lo), b.min(hi)))
    }

    /// The mean of row i's surface heights over the band [a, b]: the grid's integral (exact,
    /// trapezoids) / width, plus z_ref and b offset. A band narrower than the rounding of v
    /// (a = b) gives the height at the offset.
    fn row_mean(&self, i: usize, (a, b): (f64, f64), width: f64, offset: f64) -> Result<f64> {
        let nv = self.v.len();
        let row = &self.z[i * nv..(i + 1) * nv];
        let v = &self.v;
        let need = |k: usize| -> Result<f64> {
            if !row[k].is_nan() {
                return Ok(row[k]);
            }
            Err(self.error(
                self.locator.height(i, k),
                format!(
                    "row {} (u = {} m), long section {} (v = {} m): the height is missing (NaN, or a `*` placeholder) but the tyre band v = [{}, {}] m (offset = {offset} m, width = {width} m) needs it",
                    i + 1,
                    self.u[i],
                    k + 1,
                    v[k],
                    offset - 0.5 * width,
                    offset + 0.5 * width
                ),
            ))
        };
        let reference = self.elevation[i] + self.banking[i] * offset;
        if b <= a {
            let (j, t) = Self::locate(v, a);
            let z0 = if t < 1.0 { need(j)? } else { 0.0 };
            let z1 = if t > 0.0 { need(j + 1)? } else { 0.0 };
            return Ok(lerp(z0, z1, t) + reference);
        }
        let mut sum = 0.0;
        let first = v.partition_point(|&x| x <= a).saturating_sub(1).min(nv - 2);
        for j in first..nv - 1 {
            let (v0, v1) = (v[j], v[j + 1]);
            if v0 >= b {
                break;
            }
            let (lo, hi) = (a.max(v0), b.min(v1));
            if hi <= lo {
                continue;
            }
            let (z0, z1) = (need(j)?, need(j + 1)?);
            let at = |x: f64| z0 + (z1 - z0) * (x - v0) / (v1 - v0);
            sum += 0.5 * (at(lo) + at(hi)) * (hi - lo);
        }
        Ok(sum / width + reference)
    }

    /// The surface height averaged over `width` (m, > 0) across the road centred on `offset`
    /// (m), at u (m, within the rows): (1 / width) integral of z(u, v) dv, exact for the
    /// bilinear grid (linear in u between the rows' means).
    pub fn mean_height(&self, u: f64, width: f64, offset: f64) -> Result<f64> {
        let band = self.band(width, offset)?;
        let (first, last) = (self.u[0], self.u[self.u.len() - 1]);
        if !(u >= first && u <= last) {
            return Err(self.error(At::File, format!("u = {u} m is outside the road's rows u = [{first}, {last}] m")));
        }
        let (i, t) = Self::locate(&self.u, u);
        let m0 = if t < 1.0 { self.row_mean(i, band, width, offset)? } else { 0.0 };
        let m1 = if t > 0.0 { self.row_mean(i + 1, band, width, offset)? } else { 0.0 };
        Ok(lerp(m0, m1, t))
    }

    /// [`CrgGrid::mean_height`] at every row: the points (u, z) (m).
    pub fn profile(&self, width: f64, offset: f64) -> Result<Vec<(f64, f64)>> {
        let band = self.band(width, offset)?;
        (0..self.u.len()).map(|i| Ok((self.u[i], self.row_mean(i, band, width, offset)?))).collect()
    }

    /// [`CrgGrid::profile`] as a road table, s = u; its source is the grid's.
    pub fn to_road(&self, width: f64, offset: f64) -> Result<TabulatedRoad> {
        TabulatedRoad::from_points(self.profile(width, offset)?, &self.source)
    }
}

/// a + (b - a) t, exactly a at t = 0 and b at t = 1 (so that a missing value with zero weight
/// does not spoil the result).
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    if t <= 0.0 {
        a
    } else if t >= 1.0 {
        b
    } else {
        a + (b - a) * t
    }
}

// ----------------------------------------------------------------------------------------------
// The header
// ----------------------------------------------------------------------------------------------

/// The `$ROAD_CRG` keywords of OpenCRG 1.2 and their units.
const KEYWORDS: [(&str, &str); 28] = [
    ("reference_line_start_u", "m"),
    ("reference_line_end_u", "m"),
    ("reference_line_increment", "m"),
    ("long_section_v_right", "m"),
    ("long_section_v_left", "m"),
    ("long_section_v_increment", "m"),
    ("reference_line_start_x", "m"),
    ("reference_line_start_y", "m"),
    ("reference_line_end_x", "m"),
    ("reference_line_end_y", "m"),
    ("reference_line_start_z", "m"),
    ("reference_line_end_z", "m"),
    ("reference_line_start_phi", "rad"),
    ("reference_line_end_phi", "rad"),
    ("reference_line_start_s", "m/m"),
    ("reference_line_end_s", "m/m"),
    ("reference_line_start_b", "m/m"),
    ("reference_line_end_b", "m/m"),
    ("reference_line_offset_x", "m"),
    ("reference_line_offset_y", "m"),
    ("reference_line_offset_z", "m"),
    ("reference_line_offset_phi", "rad"),
    ("reference_line_start_lon", "deg"),
    ("reference_line_start_lat", "deg"),
    ("reference_line_start_alt", "m"),
    ("reference_line_end_lon", "deg"),
    ("reference_line_end_lat", "deg"),
    ("reference_line_end_alt", "m"),
];

/// What a data channel holds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    U,
    X,
    Y,
    Phi,
    Slope,
    Banking,
    /// A long section at this v (m).
    At(f64),
    /// The k-th long section (1, 2, ...).
    Number(usize),
    /// Something else (skipped).
    Other,
}

#[derive(Clone, Debug)]
struct Channel {
    kind: Kind,
    /// The definition as written (after `D:`), for messages.
    name: String,
    line: usize,
}

#[derive(Debug)]
struct Header {
    /// Keyword -> (value, line).
    keys: HashMap<&'static str, (f64, usize)>,
    format: CrgFormat,
    /// `U:reference line u,m,<start>,<increment>`: (start, increment, line).
    virtual_u: Option<(Option<f64>, Option<f64>, usize)>,
    channels: Vec<Channel>,
    /// The byte offset of the data section and the line number of its first line.
    data_start: usize,
    data_line: usize,
}

impl Header {
    fn key(&self, name: &str) -> Option<f64> {
        self.keys.get(name).map(|k| k.0)
    }

    fn line(&self, name: &str) -> usize {
        self.keys.get(name).map_or(0, |k| k.1)
    }
}

/// A number as OpenCRG writes them: fixed-point or scientific, a `D` exponent accepted; finite.
fn parse_number(text: &str) -> Option<f64> {
    let t = text.trim();
    if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit() || b"+-.eEdD".contains(&b)) {
        return None;
    }
    let x: f64 = t.replace(['d', 'D'], "e").parse().ok()?;
    x.is_finite().then_some(x)
}

/// The content of a header line: None for a comment line (`*` first), else the text before a
/// `!`, trimmed.
fn content(line: &str) -> Option<&str> {
    let t = line.trim_start();
    if t.starts_with('*') {
        return None;
    }
    let c = t.split('!').next().unwrap_or("").trim();
    (!c.is_empty()).then_some(c)
}

/// Words separated by single spaces, lower case.
fn normalise(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase()
}

/// At most 60 characters of `text`, for messages.
fn clip(text: &str) -> String {
    let mut out: String = text.chars().take(60).collect();
    if text.chars().nth(60).is_some() {
        out.push_str("...");
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    Outside,
    Comment,
    Road,
    Definition,
    Skipped,
}

fn parse_header(bytes: &[u8], source: &str) -> Result<Header> {
    let mut keys = HashMap::new();
    let mut format = None;
    let mut virtual_u = None;
    let mut channels = Vec::new();
    let mut seen_definition = false;
    let mut block = Block::Outside;
    let (mut pos, mut line) = (0usize, 0usize);
    loop {
        if pos >= bytes.len() {
            return Err(invalid(
                source,
                At::File,
                format!(
                    "no data section: the file ({line} lines) has no line starting with `$$$$` after the header (is it an OpenCRG file?)"
                ),
            ));
        }
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |k| pos + k);
        let next = (end + 1).min(bytes.len());
        line += 1;
        // ISO 8859-1: one byte, one character.
        let text: String = bytes[pos..end].iter().map(|&b| b as char).collect();
        pos = next;
        let text = text.strip_suffix('\r').unwrap_or(&text);
        let t = text.trim_start();
        if t.starts_with("$$$$") {
            if !seen_definition || channels.is_empty() {
                return Err(invalid(
                    source,
                    At::Line(line),
                    "the data section starts, but no data channels were defined (expected a $KD_DEFINITION block with `D:` lines before the `$$$$` line)",
                ));
            }
            return Ok(Header {
                keys,
                format: format.unwrap_or(CrgFormat::Krbi),
                virtual_u,
                channels,
                data_start: next,
                data_line: line + 1,
            });
        }
        if let Some(rest) = t.strip_prefix('$') {
            let name = rest.split([' ', '\t', '!']).next().unwrap_or("").to_ascii_uppercase();
            block = match name.as_str() {
                "" => Block::Outside,
                "CT" => Block::Comment,
                "ROAD_CRG" => Block::Road,
                "KD_DEFINITION" => {
                    seen_definition = true;
                    Block::Definition
                }
                "ROAD_CRG_FILE" => {
                    return Err(invalid(
                        source,
                        At::Line(line),
                        "a $ROAD_CRG_FILE block (the road data in another file) is not supported: read that file instead",
                    ));
                }
                _ => Block::Skipped,
            };
            continue;
        }
        match block {
            Block::Outside | Block::Comment | Block::Skipped => {}
            Block::Road => {
                let Some(c) = content(t) else { continue };
                let Some((key, value)) = c.split_once('=') else {
                    return Err(invalid(
                        source,
                        At::Line(line),
                        format!("expected `KEYWORD = value` in the $ROAD_CRG block, found `{}`", clip(c)),
                    ));
                };
                let key = key.trim().to_ascii_lowercase();
                if let Some(&(name, unit)) = KEYWORDS.iter().find(|k| k.0 == key) {
                    let token = value.split_whitespace().next().unwrap_or("");
                    let x = parse_number(token).ok_or_else(|| {
                        invalid(
                            source,
                            At::Line(line),
                            format!(
                                "expected a finite number ({unit}) after `{} =`, found `{}`",
                                name.to_ascii_uppercase(),
                                clip(value.trim())
                            ),
                        )
                    })?;
                    keys.insert(name, (x, line));
                }
            }
            Block::Definition => {
                let Some(c) = content(t) else { continue };
                let (tag, rest) = match (c.get(..2), c.get(2..)) {
                    (Some(tag), Some(rest)) => (tag.to_ascii_uppercase(), rest),
                    _ => continue,
                };
                match tag.as_str() {
                    "#:" => {
                        let name = rest.split_whitespace().next().unwrap_or("");
                        format = Some(CrgFormat::from_name(name).ok_or_else(|| {
                            invalid(
                                source,
                                At::Line(line),
                                format!(
                                    "unknown data format `{}` (expected `#:LRFI`, `#:LDFI`, `#:KRBI` or `#:KDBI`)",
                                    clip(name)
                                ),
                            )
                        })?);
                    }
                    "U:" => {
                        let items: Vec<&str> = rest.split(',').map(str::trim).collect();
                        if normalise(items[0]) == "reference line u" {
                            let number = |k: usize| -> Result<Option<f64>> {
                                match items.get(k) {
                                    None => Ok(None),
                                    Some(&"") => Ok(None),
                                    Some(s) => parse_number(s).map(Some).ok_or_else(|| {
                                        invalid(
                                            source,
                                            At::Line(line),
                                            format!(
                                                "expected `U:reference line u,m,<start>,<increment>` with numbers (m), found `{}` in item {}",
                                                clip(s),
                                                k + 1
                                            ),
                                        )
                                    }),
                                }
                            };
                            virtual_u = Some((number(2)?, number(3)?, line));
                        }
                    }
                    "D:" => channels.push(parse_channel(rest, line, source)?),
                    _ => {}
                }
            }
        }
    }
}

/// A `D:` channel definition (the text after `D:`).
fn parse_channel(definition: &str, line: usize, source: &str) -> Result<Channel> {
    let err = |what: String| invalid(source, At::Line(line), what);
    let mut items = definition.split(',');
    let raw_name = items.next().unwrap_or("").trim();
    let name = normalise(raw_name);
    let unit = items.next().map(str::trim);
    let (kind, want) = if let Some(rest) = name.strip_prefix("long section") {
        let rest = rest.trim();
        if let Some(at) = rest.strip_prefix("at v") {
            let v = at.trim_start().strip_prefix('=').and_then(parse_number).ok_or_else(|| {
                err(format!("expected `long section at v = <v>,m` (v in m), found `{}`", clip(raw_name)))
            })?;
            (Kind::At(v), "m")
        } else {
            let k = parse_number(rest).filter(|k| *k >= 1.0 && k.fract() == 0.0 && *k <= 1e9).ok_or_else(|| {
                err(format!(
                    "expected `long section <k>,m` (k = 1, 2, ...) or `long section at v = <v>,m`, found `{}`",
                    clip(raw_name)
                ))
            })?;
            (Kind::Number(k as usize), "m")
        }
    } else if let Some(rest) = name.strip_prefix("reference line") {
        match rest.trim() {
            "u" => (Kind::U, "m"),
            "x" => (Kind::X, "m"),
            "y" => (Kind::Y, "m"),
            "phi" => (Kind::Phi, "rad"),
            "slope" => (Kind::Slope, "m/m"),
            "banking" => (Kind::Banking, "m/m"),
            other => {
                return Err(err(format!(
                    "unknown reference line channel `reference line {}` (expected u, x, y, phi, slope or banking)",
                    clip(other)
                )));
            }
        }
    } else {
        (Kind::Other, "")
    };
    if kind != Kind::Other {
        let unit = unit.unwrap_or("");
        if !unit.eq_ignore_ascii_case(want) {
            return Err(err(format!(
                "expected the unit `{want}` for the channel `{}` (`D:<name>,<unit>`), found `{}`",
                clip(raw_name),
                clip(unit)
            )));
        }
    }
    Ok(Channel { kind, name: clip(definition.trim()), line })
}

// ----------------------------------------------------------------------------------------------
// The channels
// ----------------------------------------------------------------------------------------------

/// Which data channel holds what.
#[derive(Debug)]
struct Layout {
    /// The long sections' v (m, increasing) and their channels.
    v: Vec<f64>,
    columns: Vec<usize>,
    u: Option<usize>,
    xy: Option<(usize, usize)>,
    slope: Option<usize>,
    banking: Option<usize>,
}

impl Layout {
    fn new(header: &Header, source: &str) -> Result<Self> {
        let chans = &header.channels;
        let mut single: HashMap<&'static str, usize> = HashMap::new();
        let mut at = Vec::new();
        let mut numbered = Vec::new();
        for (c, ch) in chans.iter().enumerate() {
            let name = match ch.kind {
                Kind::U => "u",
                Kind::X => "x",
                Kind::Y => "y",
                Kind::Phi => "phi",
                Kind::Slope => "slope",
                Kind::Banking => "banking",
                Kind::At(v) => {
                    at.push((v, c));
                    continue;
                }
                Kind::Number(k) => {
                    numbered.push((k, c));
                    continue;
                }
                Kind::Other => continue,
            };
            if let Some(&first) = single.get(name) {
                return Err(invalid(
                    source,
                    At::Line(ch.line),
                    format!("a second `reference line {name}` channel (the first on line {})", chans[first].line),
                ));
            }
            single.insert(name, c);
        }
        if !at.is_empty() && !numbered.is_empty() {
            return Err(invalid(
                source,
                At::Line(chans[numbered[0].1].line),
                format!(
                    "long sections are defined both by position (`long section at v = ...`, line {}) and by number (`long section <k>`); use one form",
                    chans[at[0].1].line
                ),
            ));
        }
        let n = at.len() + numbered.len();
        if n < 2 {
            return Err(invalid(
                source,
                At::Line(chans.last().map_or(0, |c| c.line)),
                format!("{n} long section channel(s) defined; at least 2 (`D:long section ...,m`) are needed"),
            ));
        }
        let (v, columns) = if !at.is_empty() {
            at.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in at.windows(2) {
                if w[1].0 == w[0].0 {
                    return Err(invalid(
                        source,
                        At::Line(chans[w[1].1].line),
                        format!("a second long section at v = {} m (the first on line {})", w[1].0, chans[w[0].1].line),
                    ));
                }
            }
            at.into_iter().unzip()
        } else {
            numbered.sort();
            for (k, &(number, c)) in numbered.iter().enumerate() {
                if number != k + 1 {
                    return Err(invalid(
                        source,
                        At::Line(chans[c].line),
                        format!(
                            "the numbered long sections must be 1 to {n}, each once; found `long section {number}` where {} was expected",
                            k + 1
                        ),
                    ));
                }
            }
            let (first, step) = Self::numbered_axis(header, n, source)?;
            (0..n).map(|k| (first + k as f64 * step, numbered[k].1)).unzip()
        };
        let xy = match (single.get("x"), single.get("y")) {
            (Some(&x), Some(&y)) => Some((x, y)),
            (None, None) => None,
            (Some(&c), None) | (None, Some(&c)) => {
                return Err(invalid(
                    source,
                    At::Line(chans[c].line),
                    "a `reference line x` channel needs a `reference line y` channel and vice versa",
                ));
            }
        };
        Ok(Self {
            v,
            columns,
            u: single.get("u").copied(),
            xy,
            slope: single.get("slope").copied(),
            banking: single.get("banking").copied(),
        })
    }

    /// The v of the first numbered long section and the spacing (m), from `$ROAD_CRG`.
    fn numbered_axis(header: &Header, n: usize, source: &str) -> Result<(f64, f64)> {
        let (right, left, inc) = (
            header.key("long_section_v_right"),
            header.key("long_section_v_left"),
            header.key("long_section_v_increment"),
        );
        let gaps = (n - 1) as f64;
        let (first, step) = match (right, left, inc) {
            (Some(r), Some(l), Some(d)) => {
                let end = r + gaps * d;
                if (end - l).abs() > 1e-3 * d.abs() {
                    return Err(invalid(
                        source,
                        At::Line(header.line("long_section_v_left")),
                        format!(
                            "LONG_SECTION_V_LEFT = {l} m is not LONG_SECTION_V_RIGHT + ({n} - 1) LONG_SECTION_V_INCREMENT = {r} + {gaps} x {d} = {end} m ({n} numbered long sections)"
                        ),
                    ));
                }
                (r, d)
            }
            (Some(r), Some(l), None) => (r, (l - r) / gaps),
            (Some(r), None, Some(d)) => (r, d),
            (None, Some(l), Some(d)) => (l - gaps * d, d),
            // Centred on the reference line, as the OpenCRG sample handmade_straight_minimalist.crg.
            (None, None, Some(d)) => (-0.5 * gaps * d, d),
            _ => {
                return Err(invalid(
                    source,
                    At::File,
                    "the long sections are numbered (`long section <k>,m`), so the $ROAD_CRG block must give LONG_SECTION_V_INCREMENT, or LONG_SECTION_V_RIGHT and LONG_SECTION_V_LEFT (m)",
                ));
            }
        };
        if !(step.is_finite() && step > 0.0 && first.is_finite() && (first + gaps * step).is_finite()) {
            let line = if inc.is_some() {
                header.line("long_section_v_increment")
            } else {
                header.line("long_section_v_left")
            };
            return Err(invalid(
                source,
                At::Line(line),
                format!(
                    "the long sections' spacing {step} m is outside the allowed range (0, inf) m (LONG_SECTION_V_RIGHT must be right of, i.e. smaller than, LONG_SECTION_V_LEFT)"
                ),
            ));
        }
        Ok((first, step))
    }
}

/// How the rows' u is given.
#[derive(Debug)]
enum UAxis {
    /// By a channel (u, or the length along x/y).
    Channel,
    /// u = start + k increment, with the expected number of rows if the header fixes it.
    Even { start: f64, increment: f64, rows: Option<f64> },
    /// u = start + k (end - start) / (rows - 1).
    ToEnd { start: f64, end: f64 },
}

impl UAxis {
    fn new(header: &Header, layout: &Layout, source: &str) -> Result<Self> {
        if layout.u.is_some() || layout.xy.is_some() {
            return Ok(UAxis::Channel);
        }
        let (v_start, v_inc) = header.virtual_u.map_or((None, None), |(s, d, _)| (s, d));
        let start = header.key("reference_line_start_u").or(v_start).unwrap_or(0.0);
        let end = header.key("reference_line_end_u");
        let increment = header.key("reference_line_increment").or(v_inc);
        let Some(increment) = increment else {
            return match end {
                Some(end) if end > start => Ok(UAxis::ToEnd { start, end }),
                Some(end) => Err(invalid(
                    source,
                    At::Line(header.line("reference_line_end_u")),
                    format!("REFERENCE_LINE_END_U = {end} m is not larger than the start u = {start} m"),
                )),
                None => Err(invalid(
                    source,
                    At::File,
                    "the rows' spacing is not given: expected REFERENCE_LINE_INCREMENT (m) in the $ROAD_CRG block",
                )),
            };
        };
        let line = if header.keys.contains_key("reference_line_increment") {
            At::Line(header.line("reference_line_increment"))
        } else {
            header.virtual_u.map_or(At::File, |u| At::Line(u.2))
        };
        if increment <= 0.0 {
            return Err(invalid(
                source,
                line,
                format!(
                    "the rows' spacing (REFERENCE_LINE_INCREMENT) = {increment} m is outside the allowed range (0, inf) m"
                ),
            ));
        }
        let rows = match end {
            None => None,
            Some(end) => {
                let k = (end - start) / increment;
                if !(k.is_finite() && k >= 0.0 && (k - k.round()).abs() <= 1e-3) {
                    return Err(invalid(
                        source,
                        At::Line(header.line("reference_line_end_u")),
                        format!(
                            "REFERENCE_LINE_END_U = {end} m is not the start u = {start} m plus a whole number of increments of {increment} m ((end - start) / increment = {k})"
                        ),
                    ));
                }
                Some(k.round() + 1.0)
            }
        };
        Ok(UAxis::Even { start, increment, rows })
    }

    fn expected_rows(&self) -> Option<f64> {
        match self {
            UAxis::Even { rows, .. } => *rows,
            _ => None,
        }
    }

    /// Says where the expected number of rows comes from.
    fn why(&self) -> String {
        match self {
            UAxis::Even { start, increment, rows: Some(n) } => format!(
                "the header's u from {start} m to {} m every {increment} m gives {n} rows",
                start + (n - 1.0) * increment
            ),
            _ => String::new(),
        }
    }
}

// ----------------------------------------------------------------------------------------------
// The data section
// ----------------------------------------------------------------------------------------------

/// The data section's values, row-major (rows x channels), with where they are.
struct Table {
    values: Vec<f64>,
    rows: usize,
    locator: Locator,
}

fn read_table(bytes: &[u8], header: &Header, layout: &Layout, axis: &UAxis, source: &str) -> Result<Table> {
    let data = bytes.get(header.data_start..).unwrap_or(&[]);
    let expected = axis.expected_rows().map(|n| (n, axis.why()));
    if header.format.is_text() {
        read_text(data, header, layout, expected, source)
    } else {
        read_binary(data, header, layout, expected, source)
    }
}

/// A fixed-width text value: a number, or NaN for a placeholder starting with `*`.
fn parse_field(field: &[u8]) -> std::result::Result<f64, String> {
    let text: String = field.iter().map(|&b| b as char).collect();
    let t = text.trim();
    if t.is_empty() {
        return Err("only blanks".to_string());
    }
    if t.starts_with('*') {
        return Ok(f64::NAN);
    }
    parse_number(t).ok_or_else(|| format!("`{}`", clip(t)))
}

fn read_text(
    data: &[u8],
    header: &Header,
    layout: &Layout,
    expected: Option<(f64, String)>,
    source: &str,
) -> Result<Table> {
    let format = header.format;
    let width = format.value_size();
    let per_line = format.per_record();
    let channels = header.channels.len();
    let lines_per_row = channels.div_ceil(per_line);
    let mut values = Vec::new();
    let mut lines = Vec::new();
    let (mut rows, mut in_row) = (0usize, 0usize);
    let (mut pos, mut line) = (0usize, header.data_line - 1);
    while pos < data.len() {
        let end = data[pos..].iter().position(|&b| b == b'\n').map_or(data.len(), |k| pos + k);
        let mut raw = &data[pos..end];
        pos = end + 1;
        line += 1;
        if let Some(r) = raw.strip_suffix(b"\r") {
            raw = r;
        }
        if raw.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        if in_row == 0
            && let Some((n, why)) = &expected
            && rows as f64 >= *n
        {
            return Err(invalid(
                source,
                At::Line(line),
                format!("the data section has more than the expected {n} rows ({why})"),
            ));
        }
        let first = in_row * per_line;
        let count = per_line.min(channels - first);
        let need = count * width;
        if raw.len() < need {
            return Err(invalid(
                source,
                At::Line(line),
                format!(
                    "expected {count} values of {width} characters ({need} characters) for row {}{}, found {} characters (a truncated or not fixed-width line?)",
                    rows + 1,
                    if lines_per_row > 1 {
                        format!(" (line {} of {lines_per_row} of the row)", in_row + 1)
                    } else {
                        String::new()
                    },
                    raw.len()
                ),
            ));
        }
        if !raw[need..].iter().all(u8::is_ascii_whitespace) {
            let extra: String = raw[need..].iter().map(|&b| b as char).collect();
            return Err(invalid(
                source,
                At::Column(line, count + 1),
                format!(
                    "unexpected text `{}` after the {count} values of {width} characters of row {} ({} channels; a {format} line holds at most {per_line} values)",
                    clip(extra.trim()),
                    rows + 1,
                    channels
                ),
            ));
        }
        for k in 0..count {
            let field = &raw[k * width..(k + 1) * width];
            let x = parse_field(field).map_err(|found| {
                invalid(
                    source,
                    At::Column(line, k + 1),
                    format!(
                        "expected a number (or a `*` placeholder for a missing value) in column {} (characters {}-{}, channel `{}`), found {found}",
                        k + 1,
                        k * width + 1,
                        (k + 1) * width,
                        header.channels[first + k].name
                    ),
                )
            })?;
            values.push(x);
        }
        lines.push(line);
        in_row += 1;
        if in_row == lines_per_row {
            in_row = 0;
            rows += 1;
        }
    }
    if in_row != 0 {
        return Err(invalid(
            source,
            At::Line(line),
            format!(
                "the data section ends in the middle of row {}: {in_row} of its {lines_per_row} lines ({channels} values, {per_line} a line)",
                rows + 1
            ),
        ));
    }
    if let Some((n, why)) = &expected
        && (rows as f64) < *n
    {
        return Err(invalid(
            source,
            At::Line(line),
            format!("the data section ends after {rows} of {n} rows ({why}; a truncated file?)"),
        ));
    }
    Ok(Table {
        values,
        rows,
        locator: Locator::Text { lines, lines_per_row, per_line, columns: layout.columns.clone() },
    })
}

fn read_binary(
    data: &[u8],
    header: &Header,
    layout: &Layout,
    expected: Option<(f64, String)>,
    source: &str,
) -> Result<Table> {
    let format = header.format;
    let size = format.value_size();
    let start = header.data_start;
    let channels = header.channels.len();
    let mut len = data.len();
    if !len.is_multiple_of(size) {
        // A few blanks (a final newline) after the data are harmless.
        let tail = &data[len - len % size..];
        if tail.iter().all(u8::is_ascii_whitespace) {
            len -= len % size;
        } else {
            return Err(invalid(
                source,
                At::Byte(start + len),
                format!(
                    "the {format} data section ({len} bytes from byte {start}) ends in the middle of a {size}-byte value (a truncated file?)"
                ),
            ));
        }
    }
    let value = |k: usize| -> f64 {
        let b = &data[k * size..(k + 1) * size];
        match format {
            CrgFormat::Krbi => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            _ => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    };
    let count = len / size;
    let full = count / channels;
    // The padding: NaN values after the last row, fewer than one 80-byte record.
    let per_record = format.per_record();
    let rows = match expected {
        Some((n, why)) => {
            if (full as f64) < n {
                return Err(invalid(
                    source,
                    At::Byte(start + len),
                    format!(
                        "the data section ends after {full} of {n} rows ({why}; {channels} values of {size} bytes a row; a truncated file?)"
                    ),
                ));
            }
            let n = n as usize;
            if let Some(k) = (n * channels..count).find(|&k| !value(k).is_nan()) {
                return Err(invalid(
                    source,
                    At::Byte(start + k * size),
                    format!(
                        "the data section has more than the expected {n} rows ({why}): a value that is not NaN padding"
                    ),
                ));
            }
            n
        }
        None => {
            if let Some(k) = (full * channels..count).find(|&k| !value(k).is_nan()) {
                return Err(invalid(
                    source,
                    At::Byte(start + k * size),
                    format!(
                        "the data section ends in the middle of row {} ({channels} values of {size} bytes a row; a truncated file?)",
                        full + 1
                    ),
                ));
            }
            let mut rows = full;
            while rows > 0
                && count - (rows - 1) * channels < per_record
                && ((rows - 1) * channels..rows * channels).all(|k| value(k).is_nan())
            {
                rows -= 1;
            }
            rows
        }
    };
    let mut values = Vec::with_capacity(rows * channels);
    for k in 0..rows * channels {
        let x = value(k);
        if x.is_infinite() {
            return Err(invalid(
                source,
                At::Byte(start + k * size),
                format!(
                    "the value of row {}, channel `{}` is {x} (allowed: finite, or NaN for a missing value)",
                    k / channels + 1,
                    header.channels[k % channels].name
                ),
            ));
        }
        values.push(x);
    }
    Ok(Table { values, rows, locator: Locator::Binary { start, size, channels, columns: layout.columns.clone() } })
}

/// The grid from the header, the channels and the data.
fn assemble(header: Header, layout: Layout, axis: UAxis, table: Table, source: &str) -> Result<CrgGrid> {
    let channels = header.channels.len();
    let rows = table.rows;
    let locator = table.locator;
    let values = table.values;
    let at = |i: usize, c: usize| values[i * channels + c];
    let data_at = || match &locator {
        Locator::Text { lines, .. } => At::Line(lines.last().map_or(header.data_line, |l| *l)),
        _ => At::Byte(header.data_start),
    };
    if rows < 2 {
        return Err(invalid(
            source,
            data_at(),
            format!("the data section has {rows} row(s); at least 2 cross sections are needed"),
        ));
    }
    // Finite reference line values, where given.
    let finite = |c: usize, from: usize, what: &str| -> Result<()> {
        for i in from..rows {
            let x = at(i, c);
            if !x.is_finite() {
                return Err(invalid(
                    source,
                    locator.value(i, c),
                    format!("row {}: the reference line {what} is missing (NaN, or a `*` placeholder)", i + 1),
                ));
            }
        }
        Ok(())
    };
    let u: Vec<f64> = match axis {
        UAxis::Channel => {
            let u = if let Some(c) = layout.u {
                finite(c, 0, "u")?;
                (0..rows).map(|i| at(i, c)).collect::<Vec<_>>()
            } else {
                let (cx, cy) = layout.xy.unwrap_or((0, 0));
                finite(cx, 0, "x")?;
                finite(cy, 0, "y")?;
                let mut s = header.key("reference_line_start_u").unwrap_or(0.0);
                let mut u = vec![s];
                for i in 1..rows {
                    s += (at(i, cx) - at(i - 1, cx)).hypot(at(i, cy) - at(i - 1, cy));
                    u.push(s);
                }
                u
            };
            let c = layout.u.unwrap_or(layout.xy.map_or(0, |xy| xy.0));
            for i in 1..rows {
                if u[i] <= u[i - 1] || !u[i].is_finite() {
                    return Err(invalid(
                        source,
                        locator.value(i, c),
                        format!(
                            "row {}: u = {} m is not larger than u = {} m of row {} (the rows' u must increase)",
                            i + 1,
                            u[i],
                            u[i - 1],
                            i
                        ),
                    ));
                }
            }
            u
        }
        UAxis::Even { start, increment, .. } => (0..rows).map(|i| start + i as f64 * increment).collect(),
        UAxis::ToEnd { start, end } => {
            let step = (end - start) / (rows - 1) as f64;
            (0..rows).map(|i| if i + 1 == rows { end } else { start + i as f64 * step }).collect()
        }
    };
    if !u[rows - 1].is_finite() || (1..rows).any(|i| u[i] <= u[i - 1]) {
        return Err(invalid(
            source,
            At::File,
            format!("the rows' u from {} m to {} m do not increase in floating point", u[0], u[rows - 1]),
        ));
    }
    // The reference line's elevation.
    let z0 = header.key("reference_line_start_z").unwrap_or(0.0);
    let elevation = if let Some(c) = layout.slope {
        finite(c, 1, "slope")?;
        let mut zr = vec![z0];
        for i in 1..rows {
            zr.push(zr[i - 1] + at(i, c) * (u[i] - u[i - 1]));
        }
        if let Some(end) = header.key("reference_line_end_z") {
            let (first, length, miss) = (u[0], u[rows - 1] - u[0], end - zr[rows - 1]);
            for i in 0..rows {
                zr[i] += miss * (u[i] - first) / length;
            }
            zr[rows - 1] = end;
        }
        zr
    } else {
        let slope = header.key("reference_line_start_s").unwrap_or(0.0);
        u.iter().map(|ui| z0 + slope * (ui - u[0])).collect()
    };
    let banking = if let Some(c) = layout.banking {
        finite(c, 0, "banking")?;
        (0..rows).map(|i| at(i, c)).collect()
    } else {
        vec![header.key("reference_line_start_b").unwrap_or(0.0); rows]
    };
    if let Some(i) = (0..rows).find(|&i| !(elevation[i].is_finite() && (banking[i] * layout.v[0]).is_finite())) {
        return Err(invalid(
            source,
            At::File,
            format!(
                "row {}: the reference line's elevation {} m or banking {} is not finite",
                i + 1,
                elevation[i],
                banking[i]
            ),
        ));
    }
    let nv = layout.v.len();
    let mut z = Vec::with_capacity(rows * nv);
    for i in 0..rows {
        z.extend(layout.columns.iter().map(|&c| at(i, c)));
    }
    Ok(CrgGrid {
        source: source.to_string(),
        format: Some(header.format),
        u,
        v: layout.v,
        z,
        elevation,
        banking,
        locator,
    })
}

// ----------------------------------------------------------------------------------------------
// Writing
// ----------------------------------------------------------------------------------------------

/// `x` right-aligned in `width` characters, a blank before it unless it is negative,
/// fixed-point or scientific, whichever is closer to x; NaN as `*missing*`.
fn field(x: f64, width: usize) -> String {
    if x.is_nan() {
        return format!("{:>width$}", "*missing*");
    }
    // A blank before a positive value; a negative one may fill the field (its `-` separates it).
    let fits = |s: &String| s.len() < width || (s.len() == width && s.starts_with('-'));
    let mut best: Option<(f64, String)> = None;
    let mut consider = |s: String| {
        let err = s.parse::<f64>().map_or(f64::INFINITY, |y| (y - x).abs());
        if best.as_ref().is_none_or(|b| err < b.0) {
            best = Some((err, s));
        }
    };
    if let Some(s) = (0..width).rev().map(|p| format!("{x:.p$e}")).find(fits) {
        consider(s);
    }
    if x.abs() < 1e18
        && let Some(s) = (0..width).rev().map(|p| format!("{x:.p$}")).find(fits)
    {
        consider(s);
    }
    format!("{:>width$}", best.map_or_else(|| "*missing*".to_string(), |b| b.1))
}

/// Whether x is x[0] + k (x[n-1] - x[0]) / (n - 1) to rounding; that spacing.
fn even_spacing(x: &[f64]) -> Option<f64> {
    let n = x.len();
    let step = (x[n - 1] - x[0]) / (n - 1) as f64;
    let scale = x.iter().fold(step, |m, v| m.max(v.abs()));
    x.iter().enumerate().all(|(k, &xk)| (xk - (x[0] + k as f64 * step)).abs() <= 1e-14 * scale).then_some(step)
}

/// The grid as an ASCII LDFI OpenCRG file: `$CT`, `$ROAD_CRG` (u from start, end and increment
/// if the rows are evenly spaced, else a `reference line u` channel; numbered long sections
/// with `LONG_SECTION_V_*` if they are evenly spaced, else `long section at v = ...`; the
/// reference line's elevation as `REFERENCE_LINE_START_Z` / `_END_Z` and a slope channel, its
/// banking as `REFERENCE_LINE_START_B` if constant, else a banking channel), `$KD_DEFINITION`,
/// `$$$$` and the data, 4 values of 20 characters a line (at least 14 significant digits: a
/// relative rounding below 5e-15; NaN as `*missing*`). [`parse_grid`] reads it back.
pub fn write_ldfi(grid: &CrgGrid) -> String {
    String::from_utf8(write(grid, CrgFormat::Ldfi)).unwrap_or_default()
}

/// The grid as an OpenCRG file in `format` ([`write_ldfi`]'s header and channels): LRFI with 10
/// characters a value (about 7 significant digits), KRBI as float32, KDBI as float64 (exact),
/// the binary data padded with NaN to a multiple of 80 bytes.
pub fn write(grid: &CrgGrid, format: CrgFormat) -> Vec<u8> {
    use std::fmt::Write;
    let (u, v) = (&grid.u, &grid.v);
    let (nu, nv) = (u.len(), v.len());
    let mut h = String::new();
    let source: String = grid.source.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    let _ = writeln!(h, "$CT");
    let _ = writeln!(h, "RingTire road grid ({nu} rows x {nv} long sections) written by ringtire_road::crg");
    let _ = writeln!(h, "from `{}`", clip(&source));
    let _ = writeln!(h, "$");
    let _ = writeln!(h, "$ROAD_CRG");
    let key = |h: &mut String, k: &str, x: f64| {
        let _ = writeln!(h, "{k:<24} = {x:e}");
    };
    let u_step = even_spacing(u);
    key(&mut h, "REFERENCE_LINE_START_U", u[0]);
    key(&mut h, "REFERENCE_LINE_END_U", u[nu - 1]);
    key(&mut h, "REFERENCE_LINE_INCREMENT", u_step.unwrap_or((u[nu - 1] - u[0]) / (nu - 1) as f64));
    let v_step = even_spacing(v);
    key(&mut h, "LONG_SECTION_V_RIGHT", v[0]);
    key(&mut h, "LONG_SECTION_V_LEFT", v[nv - 1]);
    if let Some(d) = v_step {
        key(&mut h, "LONG_SECTION_V_INCREMENT", d);
    }
    let elevated = grid.elevation.iter().any(|&z| z != 0.0);
    if elevated {
        key(&mut h, "REFERENCE_LINE_START_Z", grid.elevation[0]);
        key(&mut h, "REFERENCE_LINE_END_Z", grid.elevation[nu - 1]);
    }
    let b0 = grid.banking[0];
    let constant_banking = grid.banking.iter().all(|&b| b == b0);
    if constant_banking && b0 != 0.0 {
        key(&mut h, "REFERENCE_LINE_START_B", b0);
        key(&mut h, "REFERENCE_LINE_END_B", b0);
    }
    let _ = writeln!(h, "$");
    let _ = writeln!(h, "$KD_DEFINITION");
    let _ = writeln!(h, "#:{format}");
    // The channels: per row, a function of the row index.
    let mut columns: Vec<Box<dyn Fn(usize) -> f64 + '_>> = Vec::new();
    if u_step.is_none() {
        let _ = writeln!(h, "D:reference line u,m");
        columns.push(Box::new(move |i| u[i]));
    }
    if elevated {
        let _ = writeln!(h, "D:reference line slope,m/m");
        let zr = &grid.elevation;
        columns.push(Box::new(move |i| if i == 0 { f64::NAN } else { (zr[i] - zr[i - 1]) / (u[i] - u[i - 1]) }));
    }
    if !constant_banking {
        let _ = writeln!(h, "D:reference line banking,m/m");
        columns.push(Box::new(move |i| grid.banking[i]));
    }
    for (j, vj) in v.iter().enumerate() {
        if v_step.is_some() {
            let _ = writeln!(h, "D:long section {},m", j + 1);
        } else {
            let _ = writeln!(h, "D:long section at v = {vj:e},m");
        }
        columns.push(Box::new(move |i| grid.z[i * nv + j]));
    }
    let _ = writeln!(h, "$");
    let _ = writeln!(h, "$$$$$$$$10$$$$$$$$20$$$$$$$$30$$$$$$$$40$$$$$$$$50$$$$$$$$60$$$$$$$$70$$$$$$$$80");
    let mut out = h.into_bytes();
    let size = format.value_size();
    if format.is_text() {
        let per_line = format.per_record();
        for i in 0..nu {
            for chunk in columns.chunks(per_line) {
                for c in chunk {
                    out.extend_from_slice(field(c(i), size).as_bytes());
                }
                out.push(b'\n');
            }
        }
    } else {
        let push = |out: &mut Vec<u8>, x: f64| {
            if format == CrgFormat::Krbi {
                out.extend_from_slice(&(x as f32).to_be_bytes());
            } else {
                out.extend_from_slice(&x.to_be_bytes());
            }
        };
        for i in 0..nu {
            for c in &columns {
                push(&mut out, c(i));
            }
        }
        let per_record = format.per_record();
        let padding = (per_record - nu * columns.len() % per_record) % per_record;
        for _ in 0..padding {
            push(&mut out, f64::NAN);
        }
    }
    out
}
