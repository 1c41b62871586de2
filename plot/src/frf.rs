//! Figs. 10, 13, 14: the wheel-centre force per unit base force, magnitude and phase, for one or
//! several rotation speeds.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use ringtire::analysis::{db, road_speed_kmh};
use ringtire::{Damping, FrfPoint, RingParams};

use crate::util::{self, Axes, Chart, FaintGrid, Mark, finite_range, fmt_num, num, record, segments};
use crate::{DrawResult, Figure};

/// The frequency response at one rotation speed.
#[derive(Clone, Debug)]
pub struct FrfCurve {
    /// Rotation speed, rad/s.
    pub omega: f64,
    pub points: Vec<FrfPoint>,
}

/// Magnitude (dB re 1 N/N) and phase of H_zz (vertical hub force per unit vertical base force,
/// solid) and H_xx (horizontal per horizontal, dashed), one colour per speed.
#[derive(Clone, Debug)]
pub struct FrfFigure {
    /// The load case (its `Omega` is replaced by each curve's speed).
    pub params: RingParams,
    pub damping: Damping,
    pub curves: Vec<FrfCurve>,
}

impl FrfFigure {
    pub const SIZE: (u32, u32) = (1400, 1000);
}

/// A dB range showing the peaks and at most 120 dB below the highest.
fn db_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let Some((lo, hi)) = finite_range(values) else {
        return (-40.0, 40.0);
    };
    let lo = lo.max(hi - 120.0);
    let (lo, hi) = ((lo / 10.0).floor() * 10.0, (hi / 10.0).ceil() * 10.0 + 5.0);
    if hi - lo < 20.0 { (lo - 10.0, hi + 10.0) } else { (lo, hi) }
}

/// One of the two stacked charts over the frequencies `f`, with its axes drawn: values `y` on the
/// y axis titled `y_desc`, with at most `y_ticks` tick labels.
fn frequency_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    f: Range<f64>,
    y: Range<f64>,
    y_desc: &str,
    y_ticks: usize,
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart =
        ChartBuilder::on(area).margin(15).x_label_area_size(50).y_label_area_size(80).build_cartesian_2d(f, y)?;
    chart.configure_mesh().x_axis("frequency [Hz]", 12).y_axis(y_desc, y_ticks).faint_grid().draw()?;
    Ok(chart)
}

impl Figure for FrfFigure {
    fn size(&self) -> (u32, u32) {
        Self::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let p =
            ringtire::RingParams { Omega: self.curves.first().map_or(self.params.Omega, |c| c.omega), ..self.params };
        let mut load = util::params_label(&p);
        if self.curves.len() > 1 {
            // The speeds are in the legend.
            load = load.split(", ").filter(|s| !s.starts_with("Ω")).collect::<Vec<_>>().join(", ");
        }
        let area = util::heading(
            root,
            "Wheel-centre force per unit force at the base (Figs. 10, 13, 14)",
            &[format!("{load}; {}", util::damping_label(&self.damping))],
        )?;
        let (charts, side) = area.split_horizontally(area.dim_in_pixel().0 - 330);
        let (top, bottom) = charts.split_vertically(charts.dim_in_pixel().1 / 2);
        let f = self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.frequency_hz));
        let (f0, f1) = f.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let (f0, f1) = if f0 < f1 { (f0, f1) } else { (0.0, 400.0) };
        let (lo, hi) = db_range(
            self.curves.iter().flat_map(|c| c.points.iter().flat_map(|p| [db(p.zz().norm()), db(p.xx().norm())])),
        );
        let mut mag = frequency_chart(&top, f0..f1, lo..hi, "|H| [dB re 1 N/N]", 10)?;
        let mut phase = frequency_chart(&bottom, f0..f1, -180.0..180.0, "phase [degrees]", 9)?;
        let mut legend = vec![(Mark::Header, "Rotation speed Ω".to_string())];
        for (k, c) in self.curves.iter().enumerate() {
            let col = util::colour(k);
            let style = col.stroke_width(2);
            for (series, dashed) in [(0usize, false), (1, true)] {
                let value = |p: &FrfPoint| if series == 0 { p.zz() } else { p.xx() };
                let m = c.points.iter().map(|p| (p.frequency_hz, db(value(p).norm())));
                let a = c.points.iter().map(|p| (p.frequency_hz, value(p).arg().to_degrees()));
                for (chart, segs) in [(&mut mag, segments(m, f64::INFINITY)), (&mut phase, segments(a, 180.0))] {
                    for s in segs {
                        if dashed {
                            chart.draw_series(DashedLineSeries::new(s, 7, 5, style))?;
                        } else {
                            chart.draw_series(LineSeries::new(s, style))?;
                        }
                    }
                }
            }
            legend.push((
                Mark::Line(col),
                format!("{} rad/s ({} km/h)", fmt_num(c.omega), fmt_num(road_speed_kmh(c.omega, p.R).round())),
            ));
        }
        let black = RGBColor(0, 0, 0);
        legend.extend([
            (Mark::Header, String::new()),
            (Mark::Header, "Transfer (hub force / base force)".to_string()),
            (Mark::Line(black), "H_zz vertical / vertical".to_string()),
            (Mark::Dashed(black), "H_xx horizontal / horizontal".to_string()),
        ]);
        util::legend_column(&side, &legend)?;
        Ok(())
    }

    fn csv(&self) -> String {
        let mut out = String::from(
            "omega_rad_s,road_speed_kmh,frequency_hz,zz_re,zz_im,zz_db,zz_phase_deg,xx_re,xx_im,xx_db,xx_phase_deg,\
             xz_re,xz_im,zx_re,zx_im\n",
        );
        for c in &self.curves {
            for p in &c.points {
                let (zz, xx, xz, zx) = (p.zz(), p.xx(), p.xz(), p.zx());
                record(
                    &mut out,
                    &[
                        num(c.omega),
                        num(road_speed_kmh(c.omega, self.params.R)),
                        num(p.frequency_hz),
                        num(zz.re),
                        num(zz.im),
                        num(db(zz.norm())),
                        num(zz.arg().to_degrees()),
                        num(xx.re),
                        num(xx.im),
                        num(db(xx.norm())),
                        num(xx.arg().to_degrees()),
                        num(xz.re),
                        num(xz.im),
                        num(zx.re),
                        num(zx.im),
                    ],
                );
            }
        }
        out
    }
}
