//! Figs. 11-12: the Campbell diagram, eigenfrequencies against the rotation speed, the modes of
//! each wave number joined into lines by continuity ([`ringtire::analysis::track_lines`]); the
//! road speed Omega R on the top axis.

use std::collections::BTreeSet;

use plotters::coord::Shift;
use plotters::prelude::*;

use ringtire::RingParams;
use ringtire::analysis::{CampbellPoint, road_speed_kmh, track_lines, tracked_branches};

use crate::util::{self, Axes, CAPTION, FaintGrid, Mark, fmt_num, num, record};
use crate::{DrawResult, FONT, Figure};

/// One panel: the sweep of one load case.
#[derive(Clone, Debug)]
pub struct CampbellPanel {
    /// The panel's heading, e.g. "undeformed (F = 0)".
    pub title: String,
    /// The vehicle load of this sweep, N.
    pub load: f64,
    pub points: Vec<CampbellPoint>,
}

/// Campbell diagrams side by side (same frequency axis), one colour per wave number.
#[derive(Clone, Debug)]
pub struct CampbellFigure {
    /// The load case (its `Omega` and `F` are replaced by each sweep's).
    pub params: RingParams,
    pub panels: Vec<CampbellPanel>,
}

impl CampbellFigure {
    /// Width per panel, the legend, and the height.
    const PANEL_WIDTH: u32 = 720;
    const LEGEND_WIDTH: u32 = 170;
    const HEIGHT: u32 = 900;
}

impl Figure for CampbellFigure {
    fn size(&self) -> (u32, u32) {
        (Self::PANEL_WIDTH * self.panels.len().max(1) as u32 + Self::LEGEND_WIDTH, Self::HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let p = &self.params;
        let area = util::heading(
            root,
            "Campbell diagram: eigenfrequencies against the rotation speed (Figs. 11-12)",
            &[format!(
                "p = {} bar, R = {} m, N = {} nodes; each line follows one mode of wave number n across the speeds",
                fmt_num(p.p / 1e5),
                fmt_num(p.R),
                p.nodes
            )],
        )?;
        let (w, _) = area.dim_in_pixel();
        let (charts, side) = area.split_horizontally(w - Self::LEGEND_WIDTH);
        let all = self.panels.iter().flat_map(|pl| pl.points.iter());
        let (mut s0, mut s1, mut fmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for pt in all {
            s0 = s0.min(pt.omega);
            s1 = s1.max(pt.omega);
            fmax = fmax.max(pt.frequency_hz);
        }
        if s0.partial_cmp(&s1) != Some(std::cmp::Ordering::Less) {
            (s0, s1) = (s0.min(0.0) - 1.0, s1.max(0.0) + 1.0);
        }
        let fmax = if fmax > 0.0 { (fmax * 1.04 / 50.0).ceil() * 50.0 } else { 400.0 };
        let wave_numbers: BTreeSet<usize> =
            self.panels.iter().flat_map(|pl| pl.points.iter().map(|x| x.wave_number)).collect();
        let cells = charts.split_evenly((1, self.panels.len().max(1)));
        for (panel, cell) in self.panels.iter().zip(&cells) {
            let mut chart = ChartBuilder::on(cell)
                .caption(&panel.title, (FONT, CAPTION + 2))
                .margin(15)
                .margin_top(10)
                .x_label_area_size(50)
                .top_x_label_area_size(60)
                .y_label_area_size(70)
                .build_cartesian_2d(s0..s1, 0.0..fmax)?
                .set_secondary_coord(road_speed_kmh(s0, p.R)..road_speed_kmh(s1, p.R), 0.0..fmax);
            chart
                .configure_mesh()
                .x_axis("rotation speed Ω [rad/s]", 10)
                .y_axis("frequency [Hz]", 12)
                .faint_grid()
                .draw()?;
            chart.configure_secondary_axes().x_axis("road speed ΩR [km/h]", 10).draw()?;
            for br in tracked_branches(&panel.points) {
                let col = util::colour(br.wave_number);
                chart.draw_series(LineSeries::new(br.points.iter().copied(), col.stroke_width(2)))?;
                chart.draw_series(br.points.iter().map(|&(x, y)| Circle::new((x, y), 2, col.filled())))?;
            }
        }
        let mut legend = vec![(Mark::Header, "wave number".to_string())];
        legend.extend(wave_numbers.iter().map(|&n| (Mark::Line(util::colour(n)), format!("n = {n}"))));
        util::legend_column(&side, &legend)?;
        Ok(())
    }

    fn csv(&self) -> String {
        let mut out = String::from("load_n,omega_rad_s,road_speed_kmh,frequency_hz,wave_number,branch,line\n");
        for panel in &self.panels {
            for (pt, line) in panel.points.iter().zip(track_lines(&panel.points)) {
                record(
                    &mut out,
                    &[
                        num(panel.load),
                        num(pt.omega),
                        num(pt.road_speed_kmh),
                        num(pt.frequency_hz),
                        pt.wave_number.to_string(),
                        pt.branch.to_string(),
                        line.to_string(),
                    ],
                );
            }
        }
        out
    }
}
