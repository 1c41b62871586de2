//! The ring standing (or rolling) on the road with the footprint contact: the deformed ring on
//! the road at true scale, a close-up of the contact patch (true scale, equal axes), and the
//! contact pressure along it.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use ringtire::RingParams;
use ringtire::analysis::displaced_positions;
use ringtire::contact::RoadState;

use crate::util::{self, Axes, FaintGrid, LABEL, LEGEND, closed, equal_ranges, fmt_num, num, record};
use crate::{DrawResult, FONT, Figure};

/// The stationary state on the road, as drawn.
#[derive(Clone, Debug)]
pub struct FootprintFigure {
    /// The ring (its `F` is not used: the contact carries the load).
    pub params: RingParams,
    /// The road in words.
    pub road_label: String,
    /// The neutral fibre's nodes relative to the wheel centre (x, z), m.
    pub fibre: Vec<[f64; 2]>,
    /// The tread's outer surface (e/2 outside the fibre, along the deformed fibre's normal),
    /// relative to the wheel centre (x, z), m.
    pub tread: Vec<[f64; 2]>,
    /// The road's polyline relative to the wheel centre (x, z), m, over |x| <= 1.3 R.
    pub road: Vec<[f64; 2]>,
    /// The contact pressure along x: (x m, pressure Pa), zeros at the patch ends.
    pub pressure: Vec<(f64, f64)>,
    /// The numbers written on the picture (loaded radius, deflection, ...), one per line.
    pub notes: Vec<String>,
}

impl FootprintFigure {
    pub const SIZE: (u32, u32) = (1500, 950);

    /// The figure of a state on the road; `notes` are written on it.
    pub fn from_state(state: &RoadState, road_label: &str, notes: Vec<String>) -> Self {
        let p = *state.ring.params();
        let fibre = displaced_positions(p.R, &state.q, 1.0);
        let n = fibre.len();
        let offset = 0.5 * p.e;
        let tread = (0..n)
            .map(|i| {
                // The outward normal of the deformed fibre: its tangent (along increasing theta)
                // turned by -90 degrees, as u_R is u_theta turned.
                let (a, b) = (fibre[(i + n - 1) % n], fibre[(i + 1) % n]);
                let t = [b[0] - a[0], b[1] - a[1]];
                let len = t[0].hypot(t[1]).max(f64::MIN_POSITIVE);
                [fibre[i][0] - offset * t[1] / len, fibre[i][1] + offset * t[0] / len]
            })
            .collect();
        let road_curve = &state.on_road.road;
        let (s0, h) = (state.on_road.s, state.height);
        let reach = 1.3 * p.R;
        let mut road = vec![[-reach, road_curve.height(s0 - reach) - h]];
        for (&s, &z) in road_curve.s().iter().zip(road_curve.z()) {
            if (s - s0).abs() < reach {
                road.push([s - s0, z - h]);
            }
        }
        road.push([reach, road_curve.height(s0 + reach) - h]);
        Self { params: p, road_label: road_label.to_string(), fibre, tread, road, pressure: state.pressure(), notes }
    }
}

/// The polyline `points` (ordered along x) over [lo, hi], its ends interpolated at lo and hi.
fn clip_x(points: &[[f64; 2]], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let at = |a: [f64; 2], b: [f64; 2], x: f64| a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]);
    let mut out = Vec::new();
    for (k, &q) in points.iter().enumerate() {
        if k > 0 {
            let p = points[k - 1];
            if p[0] < lo && q[0] > lo {
                out.push((lo, at(p, q, lo)));
            }
            if p[0] < hi && q[0] > hi {
                out.push((hi, at(p, q, hi)));
            }
        }
        if q[0] >= lo && q[0] <= hi {
            out.push((q[0], q[1]));
        }
    }
    out
}

/// Millimetres for a tick label.
fn mm(v: &f64) -> String {
    let s = format!("{v:.0}");
    if s == "-0" { "0".into() } else { s }
}

impl Figure for FootprintFigure {
    fn size(&self) -> (u32, u32) {
        Self::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let p = &self.params;
        let area = util::heading(
            root,
            "The ring on the road: footprint contact",
            &[
                format!(
                    "p = {} bar, Ω = {} rad/s, R = {} m, N = {} nodes; {}",
                    fmt_num(p.p / 1e5),
                    fmt_num(p.Omega),
                    fmt_num(p.R),
                    p.nodes,
                    self.road_label
                ),
                "true scale; the close-up and the pressure share the x axis (mm from the wheel centre)".to_string(),
            ],
        )?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w * 9 / 20);
        let (zoom_area, pressure_area) = right.split_vertically(right.dim_in_pixel().1 / 2);
        let (grey, blue, red, black) = (RGBColor(120, 120, 120), util::colour(0), util::colour(3), RGBColor(0, 0, 0));
        let road_fill = RGBColor(200, 190, 170);
        let to_mm = |v: &[[f64; 2]]| v.iter().map(|q| [q[0] * 1e3, q[1] * 1e3]).collect::<Vec<_>>();
        let (fibre, tread, road) = (to_mm(&self.fibre), to_mm(&self.tread), to_mm(&self.road));

        // The whole ring.
        let b = util::bounds([tread.as_slice()]);
        let pad = 0.05 * (b.0.1 - b.0.0);
        let (margin, xl, yl) = (15u32, 50u32, 70u32);
        let (lw, lh) = left.dim_in_pixel();
        let bottom = road.iter().map(|q| q[1]).fold(b.1.0, f64::min);
        let (xr, yr) = equal_ranges(
            (b.0.0 - pad, b.0.1 + pad),
            (bottom - pad, b.1.1 + pad),
            lw.saturating_sub(2 * margin + yl),
            lh.saturating_sub(2 * margin + xl),
        );
        let y_low = yr.start;
        let mut chart = ChartBuilder::on(&left)
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc("x, forward [mm]")
            .y_desc("z, up [mm]")
            .fonts()
            .x_label_formatter(&mm)
            .y_label_formatter(&mm)
            .faint_grid()
            .draw()?;
        let ground = |road: &[[f64; 2]], low: f64| {
            let mut poly: Vec<(f64, f64)> = road.iter().map(|q| (q[0], q[1])).collect();
            if let (Some(first), Some(last)) = (road.first(), road.last()) {
                poly.push((last[0], low));
                poly.push((first[0], low));
            }
            poly
        };
        chart.draw_series([Polygon::new(ground(&road, y_low), road_fill.filled())])?;
        chart.draw_series(LineSeries::new(road.iter().map(|q| (q[0], q[1])), black.stroke_width(2)))?;
        chart.draw_series(DashedLineSeries::new(closed(&fibre), 6, 4, grey.stroke_width(1)))?;
        chart.draw_series(LineSeries::new(closed(&tread), blue.stroke_width(2)))?;
        chart.draw_series([Cross::new((0.0, 0.0), 8, BLACK.stroke_width(2))])?;
        let note = TextStyle::from((FONT, LEGEND).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        for (k, line) in self.notes.iter().enumerate() {
            left.draw_text(line, &note, ((margin + yl + 14) as i32, (margin + 10 + k as u32 * (LEGEND + 6)) as i32))?;
        }

        // The close-up of the patch: the pressure's extent, and the ring above it.
        let (px0, px1) = self.pressure.iter().fold((0.0f64, 0.0f64), |(a, b), q| (a.min(q.0), b.max(q.0)));
        let half = 1e3 * (1.5 * px0.abs().max(px1.abs())).max(0.04) + 10.0;
        let lower = -0.5e3 * p.R;
        // The lower arcs of the ring and the road, clipped to the close-up's x range.
        let arc = |points: &[[f64; 2]]| {
            let mut a: Vec<[f64; 2]> = points.iter().copied().filter(|q| q[1] < lower).collect();
            a.sort_by(|u, v| u[0].total_cmp(&v[0]));
            clip_x(&a, -half, half)
        };
        let (tread_arc, fibre_arc, road_part) = (arc(&tread), arc(&fibre), clip_x(&road, -half, half));
        let zlo = road_part.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
        let zhi = tread_arc.iter().chain(&fibre_arc).map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
        let (zlo, zhi) =
            if zlo.is_finite() && zhi.is_finite() { (zlo - 6.0, zhi + 3.0) } else { (bottom - 10.0, bottom + 40.0) };
        let (zw, zh) = zoom_area.dim_in_pixel();
        let (xr, yr) = equal_ranges(
            (-half, half),
            (zlo, zhi),
            zw.saturating_sub(2 * margin + yl),
            zh.saturating_sub(2 * margin + xl),
        );
        let (x_range, z_low) = (xr.clone(), yr.start);
        let mut chart = ChartBuilder::on(&zoom_area)
            .caption("close-up of the contact patch (true scale)", (FONT, util::CAPTION))
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc("x [mm]")
            .y_desc("z [mm]")
            .fonts()
            .x_label_formatter(&mm)
            .y_label_formatter(&mm)
            .faint_grid()
            .draw()?;
        let road_part_points: Vec<[f64; 2]> = road_part.iter().map(|q| [q.0, q.1]).collect();
        chart.draw_series([Polygon::new(ground(&road_part_points, z_low), road_fill.filled())])?;
        chart.draw_series(LineSeries::new(road_part, black.stroke_width(2)))?;
        chart.draw_series(DashedLineSeries::new(fibre_arc, 6, 4, grey.stroke_width(1)))?;
        chart.draw_series(LineSeries::new(tread_arc, blue.stroke_width(2)))?;
        chart.draw_series(
            tread
                .iter()
                .filter(|q| q[0].abs() <= half && q[1] < lower)
                .map(|q| Circle::new((q[0], q[1]), 3, blue.filled())),
        )?;
        let note = TextStyle::from((FONT, LABEL).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        zoom_area.draw_text(
            "blue: the tread surface (nodes dotted), e/2 outside the neutral fibre (dashed);",
            &note,
            ((margin + yl + 10) as i32, (margin + 34) as i32),
        )?;
        zoom_area.draw_text(
            "the road enters it by the tread layer's compression",
            &note,
            ((margin + yl + 10) as i32, (margin + 34 + LABEL + 4) as i32),
        )?;

        // The pressure.
        let pmax = self.pressure.iter().map(|q| q.1).fold(0.0f64, f64::max) * 1e-3;
        let top = if pmax > 0.0 { pmax * 1.12 } else { 1.0 };
        let mut chart = ChartBuilder::on(&pressure_area)
            .caption("contact pressure", (FONT, util::CAPTION))
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(x_range, 0.0..top)?;
        chart
            .configure_mesh()
            .x_axis("x [mm]", 10)
            .y_axis("pressure [kPa]", 8)
            .x_label_formatter(&mm)
            .faint_grid()
            .draw()?;
        let pts: Vec<(f64, f64)> = self.pressure.iter().map(|q| (q.0 * 1e3, q.1 * 1e-3)).collect();
        // Zeros between separate patches are drawn as gaps.
        let mut run: Vec<(f64, f64)> = Vec::new();
        for (k, &q) in pts.iter().enumerate() {
            run.push(q);
            let ends = q.1 == 0.0 && run.len() > 1 && k + 1 < pts.len() && pts[k + 1].1 == 0.0;
            if ends || k + 1 == pts.len() {
                chart.draw_series(LineSeries::new(run.drain(..), red.stroke_width(2)))?;
            }
        }
        chart.draw_series(pts.iter().filter(|q| q.1 > 0.0).map(|&q| Circle::new(q, 2, red.filled())))?;
        Ok(())
    }

    fn csv(&self) -> String {
        let mut out = String::from("series,index,x_m,value\n");
        for (name, points) in [("fibre_z_m", &self.fibre), ("tread_z_m", &self.tread), ("road_z_m", &self.road)] {
            for (k, q) in points.iter().enumerate() {
                record(&mut out, &[name.to_string(), k.to_string(), num(q[0]), num(q[1])]);
            }
        }
        for (k, q) in self.pressure.iter().enumerate() {
            record(&mut out, &["pressure_pa".to_string(), k.to_string(), num(q.0), num(q.1)]);
        }
        out
    }
}
