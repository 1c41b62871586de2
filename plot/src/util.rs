//! Shared pieces: colours, number formatting, titles, axes, equal-scale ranges, legends.

use std::fmt::Write as _;
use std::ops::Range;

use plotters::chart::{MeshStyle, SecondaryMeshStyle};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use ringtire::{Damping, RingParams};

use crate::{DrawResult, FONT};

/// Distinct line colours (the "tab10" set, then three darker ones).
pub(crate) const COLOURS: [RGBColor; 13] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 0),
    RGBColor(0, 0, 140),
    RGBColor(120, 0, 0),
];

pub(crate) fn colour(k: usize) -> RGBColor {
    COLOURS[k % COLOURS.len()]
}

/// Font sizes.
pub(crate) const TITLE: u32 = 28;
pub(crate) const SUBTITLE: u32 = 18;
pub(crate) const CAPTION: u32 = 20;
pub(crate) const AXIS: u32 = 18;
pub(crate) const LABEL: u32 = 15;
pub(crate) const LEGEND: u32 = 16;

/// A number for a label: at most four decimals, trailing zeros dropped; tiny and huge values in
/// exponent form.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() || x.abs() < 1e-3 || x.abs() >= 1e7 {
        return format!("{x:e}");
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The load case of `p` in one line: pressure, speed (with the road speed), load, mesh.
pub fn params_label(p: &RingParams) -> String {
    format!(
        "p = {} bar, Ω = {} rad/s ({} km/h), load F = {} N, N = {} nodes",
        fmt_num(p.p / 1e5),
        fmt_num(p.Omega),
        fmt_num((ringtire::analysis::road_speed_kmh(p.Omega, p.R) * 10.0).round() / 10.0),
        fmt_num(p.F),
        p.nodes
    )
}

/// The damping of a frequency response in one line.
pub fn damping_label(d: &Damping) -> String {
    let mut parts = Vec::new();
    if d.loss_factor > 0.0 {
        parts.push(format!("loss factor η = {}", fmt_num(d.loss_factor)));
    }
    if d.alpha_m > 0.0 {
        parts.push(format!("αM = {} 1/s", fmt_num(d.alpha_m)));
    }
    if d.beta_k > 0.0 {
        parts.push(format!("βK = {} s", fmt_num(d.beta_k)));
    }
    if parts.is_empty() { "undamped".into() } else { parts.join(", ") }
}

/// Title and subtitle lines at the top of `root`; returns the area below them.
pub(crate) fn heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitles: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = root.dim_in_pixel();
    let height = 14 + TITLE + 8 + subtitles.len() as u32 * (SUBTITLE + 8) + 6;
    let (top, rest) = root.split_vertically(height);
    let centre = Pos::new(HPos::Center, VPos::Top);
    top.draw_text(title, &TextStyle::from((FONT, TITLE).into_font()).pos(centre), (w as i32 / 2, 12))?;
    for (k, s) in subtitles.iter().enumerate() {
        let y = 14 + TITLE as i32 + 8 + k as i32 * (SUBTITLE as i32 + 8);
        top.draw_text(
            s,
            &TextStyle::from((FONT, SUBTITLE).into_font()).color(&RGBColor(60, 60, 60)).pos(centre),
            (w as i32 / 2, y),
        )?;
    }
    Ok(rest)
}

/// A chart with `f64` coordinates on both axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A tick label as a whole number.
fn whole(v: &f64) -> String {
    format!("{v:.0}")
}

/// The axis styling the charts share, on `plotters`' builders of the primary ([`MeshStyle`]) and
/// the secondary ([`SecondaryMeshStyle`]) axes.
pub(crate) trait Axes {
    /// Axis titles and tick labels in the figures' font and sizes.
    fn fonts(&mut self) -> &mut Self;
    /// The x axis titled `desc`, with at most `ticks` tick labels, whole numbers, in the figures' font.
    fn x_axis(&mut self, desc: &str, ticks: usize) -> &mut Self;
    /// The y axis titled `desc`, with at most `ticks` tick labels, whole numbers, in the figures' font.
    fn y_axis(&mut self, desc: &str, ticks: usize) -> &mut Self;
}

// The two builders have these methods under the same names but no trait in common.
macro_rules! impl_axes {
    ($($style:ident),*) => {$(
        impl<DB: DrawingBackend> Axes for $style<'_, '_, RangedCoordf64, RangedCoordf64, DB> {
            fn fonts(&mut self) -> &mut Self {
                self.axis_desc_style((FONT, AXIS)).label_style((FONT, LABEL))
            }
            fn x_axis(&mut self, desc: &str, ticks: usize) -> &mut Self {
                self.x_desc(desc).x_labels(ticks).x_label_formatter(&whole).fonts()
            }
            fn y_axis(&mut self, desc: &str, ticks: usize) -> &mut Self {
                self.y_desc(desc).y_labels(ticks).y_label_formatter(&whole).fonts()
            }
        }
    )*};
}
impl_axes!(MeshStyle, SecondaryMeshStyle);

/// The faint grid of the frequency and speed charts.
pub(crate) trait FaintGrid {
    fn faint_grid(&mut self) -> &mut Self;
}

impl<DB: DrawingBackend> FaintGrid for MeshStyle<'_, '_, RangedCoordf64, RangedCoordf64, DB> {
    fn faint_grid(&mut self) -> &mut Self {
        self.bold_line_style(BLACK.mix(0.12)).light_line_style(BLACK.mix(0.04))
    }
}

/// The least and the greatest of the finite `values` (`None` without any).
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// x and y ranges around the box [x0, x1] x [y0, y1] with the same scale on both axes in a
/// plotting area of `pw` x `ph` pixels.
pub(crate) fn equal_ranges(x: (f64, f64), y: (f64, f64), pw: u32, ph: u32) -> (Range<f64>, Range<f64>) {
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    let (pw, ph) = (f64::from(pw.max(1)), f64::from(ph.max(1)));
    // Metres per pixel: the larger of the two needs.
    let s = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph).max(1e-12);
    let (hx, hy) = (0.5 * s * pw, 0.5 * s * ph);
    (cx - hx..cx + hx, cy - hy..cy + hy)
}

/// The bounding box of point sets.
pub(crate) fn bounds<'a>(sets: impl IntoIterator<Item = &'a [[f64; 2]]>) -> ((f64, f64), (f64, f64)) {
    let mut b = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    for p in sets.into_iter().flatten() {
        b.0 = (b.0.0.min(p[0]), b.0.1.max(p[0]));
        b.1 = (b.1.0.min(p[1]), b.1.1.max(p[1]));
    }
    b
}

/// A closed polyline through the points.
pub(crate) fn closed(points: &[[f64; 2]]) -> Vec<(f64, f64)> {
    points.iter().chain(points.first()).map(|p| (p[0], p[1])).collect()
}

/// Splits a curve into the runs of finite points, also breaking where consecutive values jump
/// by more than `jump` (a phase wrapping round).
pub(crate) fn segments(points: impl IntoIterator<Item = (f64, f64)>, jump: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points {
        let cur = out.last_mut().expect("one run at least");
        if !(p.0.is_finite() && p.1.is_finite()) {
            if !cur.is_empty() {
                out.push(Vec::new());
            }
            continue;
        }
        if let Some(last) = cur.last()
            && (p.1 - last.1).abs() > jump
        {
            out.push(Vec::new());
        }
        out.last_mut().expect("one run at least").push(p);
    }
    out.retain(|s| !s.is_empty());
    out
}

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
pub(crate) enum Mark {
    Line(RGBColor),
    Dashed(RGBColor),
    Header,
}

/// A legend drawn in its own area (outside the charts), one entry per line from the top.
pub(crate) fn legend_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(Mark, String)],
) -> DrawResult<DB> {
    let left = Pos::new(HPos::Left, VPos::Center);
    let style = TextStyle::from((FONT, LEGEND).into_font()).pos(left);
    for (k, (mark, text)) in entries.iter().enumerate() {
        let y = 20 + k as i32 * (LEGEND as i32 + 10);
        match *mark {
            Mark::Line(c) => {
                area.draw(&PathElement::new(vec![(8, y), (40, y)], c.stroke_width(3)))?;
            }
            Mark::Dashed(c) => {
                for x in [8, 22, 36] {
                    area.draw(&PathElement::new(vec![(x, y), (x + 7, y)], c.stroke_width(3)))?;
                }
            }
            Mark::Header => {}
        }
        let x = if matches!(mark, Mark::Header) { 8 } else { 48 };
        area.draw_text(text, &style, (x, y))?;
    }
    Ok(())
}

/// Appends one CSV record.
pub(crate) fn record(out: &mut String, fields: &[String]) {
    let _ = writeln!(out, "{}", fields.join(","));
}

/// A number for a CSV field: the shortest form that reads back to the same f64.
pub(crate) fn num(x: f64) -> String {
    format!("{x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_segments_and_equal_ranges() {
        assert_eq!(fmt_num(2.5), "2.5");
        assert_eq!(fmt_num(2452.5), "2452.5");
        assert_eq!(fmt_num(100.0), "100");
        assert_eq!(fmt_num(2e-5), "2e-5");
        assert_eq!(num(0.1 + 0.2).parse::<f64>().unwrap(), 0.1 + 0.2);
        let s = segments([(0.0, 170.0), (1.0, 179.0), (2.0, -179.0), (3.0, f64::NAN), (4.0, 1.0)], 180.0);
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].len(), 2);
        let (x, y) = equal_ranges((-1.0, 1.0), (-1.0, 1.0), 200, 100);
        assert!(((x.end - x.start) / 200.0 - (y.end - y.start) / 100.0).abs() < 1e-12);
        assert!(x.end - x.start >= 2.0 && y.end - y.start >= 2.0);
    }
}
