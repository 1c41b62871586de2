//! Fig. 15: the vertical wheel-centre response |H_zz| in dB as a colour map over frequency (x)
//! and rotation speed (y, with the road speed on the right).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use ringtire::analysis::{db, road_speed_kmh};
use ringtire::{Damping, FrfPoint, RingParams};

use crate::util::{self, Axes, finite_range, fmt_num, num, record};
use crate::{DrawResult, Figure};

/// `map[speed][frequency]`, as [`ringtire::analysis::frf_map`] returns it.
#[derive(Clone, Debug)]
pub struct FrfMapFigure {
    /// The load case (its `Omega` is replaced by each speed).
    pub params: RingParams,
    pub damping: Damping,
    /// Rotation speeds, rad/s, increasing.
    pub speeds: Vec<f64>,
    pub map: Vec<Vec<FrfPoint>>,
}

impl FrfMapFigure {
    pub const SIZE: (u32, u32) = (1400, 900);

    /// The colour scale, dB: from the highest value down 60 dB at most.
    pub fn colour_range(&self) -> (f64, f64) {
        let Some((lo, hi)) = finite_range(self.map.iter().flatten().map(|p| db(p.zz().norm()))) else {
            return (-40.0, 40.0);
        };
        let hi = (hi / 5.0).ceil() * 5.0;
        let lo = ((lo / 5.0).floor() * 5.0).max(hi - 60.0);
        if hi - lo < 10.0 { (hi - 10.0, hi) } else { (lo, hi) }
    }
}

/// Cell edges around increasing centres: mid-points inside, the end centres at the ends.
fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0]);
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[n - 1]);
    e
}

impl Figure for FrfMapFigure {
    fn size(&self) -> (u32, u32) {
        Self::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let p = &self.params;
        let load = util::params_label(p);
        let load = load.split(", ").filter(|s| !s.starts_with("Ω") && !s.starts_with("(")).collect::<Vec<_>>();
        let area = util::heading(
            root,
            "Vertical wheel-centre force per unit vertical base force |H_zz| (Fig. 15)",
            &[format!("{}; {}", load.join(", "), util::damping_label(&self.damping))],
        )?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w - 170);
        let freqs: Vec<f64> = self.map.first().map(|r| r.iter().map(|p| p.frequency_hz).collect()).unwrap_or_default();
        if freqs.is_empty() || self.speeds.is_empty() {
            return Ok(());
        }
        let (fe, se) = (edges(&freqs), edges(&self.speeds));
        let (x0, x1, y0, y1) = (fe[0], fe[fe.len() - 1], se[0], se[se.len() - 1]);
        let mut chart = ChartBuilder::on(&main)
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(80)
            .right_y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)?
            .set_secondary_coord(x0..x1, road_speed_kmh(y0, p.R)..road_speed_kmh(y1, p.R));
        let (lo, hi) = self.colour_range();
        let colour = |v: f64| {
            let v = if v.is_finite() { v.clamp(lo, hi) } else { lo };
            ViridisRGB::get_color_normalized(v, lo, hi)
        };
        for (k, row) in self.map.iter().enumerate() {
            chart.draw_series(row.iter().enumerate().map(|(j, pt)| {
                Rectangle::new([(fe[j], se[k]), (fe[j + 1], se[k + 1])], colour(db(pt.zz().norm())).filled())
            }))?;
        }
        chart
            .configure_mesh()
            .x_axis("frequency [Hz]", 12)
            .y_axis("rotation speed Ω [rad/s]", 10)
            .disable_mesh()
            .draw()?;
        chart.configure_secondary_axes().y_axis("road speed ΩR [km/h]", 10).draw()?;
        // The colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(15)
            .margin_bottom(70)
            .margin_left(10)
            .margin_right(10)
            .right_y_label_area_size(95)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        let steps = 200;
        cb.draw_series((0..steps).map(|i| {
            let a = lo + (hi - lo) * i as f64 / steps as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
        }))?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("|H_zz| [dB re 1 N/N]")
            .fonts()
            .y_labels(8)
            .y_label_formatter(&|v| fmt_num(v.round()))
            .draw()?;
        Ok(())
    }

    fn csv(&self) -> String {
        let mut out = String::from("omega_rad_s,road_speed_kmh,frequency_hz,zz_re,zz_im,zz_abs,zz_db\n");
        for (omega, row) in self.speeds.iter().zip(&self.map) {
            for pt in row {
                let zz = pt.zz();
                record(
                    &mut out,
                    &[
                        num(*omega),
                        num(road_speed_kmh(*omega, self.params.R)),
                        num(pt.frequency_hz),
                        num(zz.re),
                        num(zz.im),
                        num(zz.norm()),
                        num(db(zz.norm())),
                    ],
                );
            }
        }
        out
    }
}
