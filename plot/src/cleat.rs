//! The cleat test: the forces on the fixed axle (vertical and longitudinal) and the base node's
//! radial displacement against the road position, one curve per speed (and the quasi-static
//! enveloping test).

use plotters::coord::Shift;
use plotters::prelude::*;

use ringtire::RingParams;

use crate::util::{self, Axes, FaintGrid, Mark, finite_range, fmt_num, num, record};
use crate::{DrawResult, Figure};

/// One run over the cleat.
#[derive(Clone, Debug)]
pub struct CleatCurve {
    /// The legend's text, e.g. "20 km/h".
    pub label: String,
    /// A quasi-static sequence of stationary states (drawn dashed, with its points).
    pub quasi_static: bool,
    /// Road position of the wheel centre relative to the cleat's centre, m.
    pub x: Vec<f64>,
    /// Time of each point, s (empty for a quasi-static sequence).
    pub t: Vec<f64>,
    /// Force of the tyre on the wheel centre, N.
    pub fx: Vec<f64>,
    pub fz: Vec<f64>,
    /// Radial displacement of the base node (positive outwards, i.e. down), m.
    pub base_u: Vec<f64>,
}

/// Forces on the fixed axle over a cleat.
#[derive(Clone, Debug)]
pub struct CleatFigure {
    /// The ring (its `Omega` is each curve's).
    pub params: RingParams,
    /// The cleat and the load in words (the subtitle).
    pub description: String,
    /// The static load, N (a reference line on the vertical force).
    pub load: f64,
    /// The road positions drawn, m (None: all).
    pub x_range: Option<(f64, f64)>,
    pub curves: Vec<CleatCurve>,
}

impl CleatFigure {
    pub const SIZE: (u32, u32) = (1400, 1150);
}

impl Figure for CleatFigure {
    fn size(&self) -> (u32, u32) {
        Self::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let p = &self.params;
        let area = util::heading(
            root,
            "Cleat test on a fixed axle: forces on the wheel centre",
            &[
                self.description.clone(),
                format!("p = {} bar, R = {} m, N = {} nodes", fmt_num(p.p / 1e5), fmt_num(p.R), p.nodes),
            ],
        )?;
        let (charts, side) = area.split_horizontally(area.dim_in_pixel().0 - 240);
        let timed = self.curves.iter().any(|c| !c.t.is_empty());
        let cells = charts.split_evenly((3, if timed { 2 } else { 1 }));
        let data = finite_range(self.curves.iter().flat_map(|c| c.x.iter().copied())).unwrap_or((-0.1, 0.1));
        let (x0, x1) = self.x_range.map_or(data, |(a, b)| (a.max(data.0), b.min(data.1)));
        let (x0, x1) = if x0 < x1 { (x0, x1) } else { (x0 - 1e-3, x1 + 1e-3) };
        let t1 = self.curves.iter().filter_map(|c| c.t.last().copied()).fold(0.0, f64::max).max(1e-3);
        type Pick = fn(&CleatCurve) -> Vec<f64>;
        let series: [(&str, Pick, bool); 3] = [
            ("vertical force Fz [N]", |c| c.fz.clone(), true),
            ("longitudinal force Fx [N]", |c| c.fx.clone(), false),
            ("base node u [mm] (+ down)", |c| c.base_u.iter().map(|u| u * 1e3).collect(), false),
        ];
        for (row, (desc, pick, load_line)) in series.iter().enumerate() {
            let values: Vec<Vec<f64>> = self.curves.iter().map(pick).collect();
            for column in 0..if timed { 2 } else { 1 } {
                let cell = &cells[row * if timed { 2 } else { 1 } + column];
                // Abscissae: the road position (mm) within [x0, x1], or the time (ms).
                let points: Vec<Vec<(f64, f64)>> = self
                    .curves
                    .iter()
                    .zip(&values)
                    .map(|(c, v)| {
                        if column == 0 {
                            c.x.iter()
                                .zip(v)
                                .filter(|(x, _)| (x0..=x1).contains(*x))
                                .map(|(x, y)| (x * 1e3, *y))
                                .collect()
                        } else {
                            c.t.iter().zip(v).map(|(t, y)| (t * 1e3, *y)).collect()
                        }
                    })
                    .collect();
                let mut all: Vec<f64> = points.iter().flatten().map(|q| q.1).collect();
                if *load_line {
                    all.push(self.load);
                }
                let (lo, hi) = finite_range(all).unwrap_or((-1.0, 1.0));
                let pad = 0.06 * (hi - lo).max(1e-9 * hi.abs().max(1.0));
                let (a, b) = if column == 0 { (x0 * 1e3, x1 * 1e3) } else { (0.0, t1 * 1e3) };
                let mut chart = ChartBuilder::on(cell)
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(if column == 0 { 85 } else { 60 })
                    .build_cartesian_2d(a..b, lo - pad..hi + pad)?;
                let x_desc = if column == 0 { "wheel centre past the cleat's centre [mm]" } else { "time [ms]" };
                chart
                    .configure_mesh()
                    .x_axis(x_desc, 10)
                    .y_desc(if column == 0 { *desc } else { "" })
                    .y_labels(8)
                    .y_label_formatter(&|v| fmt_num((v * 1e3).round() / 1e3))
                    .faint_grid()
                    .draw()?;
                if *load_line {
                    chart.draw_series(DashedLineSeries::new(
                        [(a, self.load), (b, self.load)],
                        6,
                        4,
                        RGBColor(120, 120, 120).stroke_width(1),
                    ))?;
                }
                for (k, (c, pts)) in self.curves.iter().zip(points).enumerate() {
                    let col = util::colour(k);
                    if c.quasi_static {
                        chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 7, 4, col.stroke_width(2)))?;
                        chart.draw_series(pts.iter().map(|&q| Circle::new(q, 2, col.filled())))?;
                    } else {
                        chart.draw_series(LineSeries::new(pts, col.stroke_width(2)))?;
                    }
                }
            }
        }
        let mut legend = vec![(Mark::Header, "Runs".to_string())];
        for (k, c) in self.curves.iter().enumerate() {
            let col = util::colour(k);
            legend.push((if c.quasi_static { Mark::Dashed(col) } else { Mark::Line(col) }, c.label.clone()));
        }
        legend.push((Mark::Header, String::new()));
        legend.push((Mark::Dashed(RGBColor(120, 120, 120)), format!("static load {} N", fmt_num(self.load))));
        util::legend_column(&side, &legend)?;
        Ok(())
    }

    fn csv(&self) -> String {
        let mut out = String::from("curve,quasi_static,time_s,x_m,hub_fx_n,hub_fz_n,base_u_m\n");
        for c in &self.curves {
            for k in 0..c.x.len() {
                record(
                    &mut out,
                    &[
                        c.label.clone(),
                        c.quasi_static.to_string(),
                        c.t.get(k).map_or(String::new(), |t| num(*t)),
                        num(c.x[k]),
                        num(c.fx[k]),
                        num(c.fz[k]),
                        num(c.base_u[k]),
                    ],
                );
            }
        }
        out
    }
}
